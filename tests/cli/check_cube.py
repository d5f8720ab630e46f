#!/usr/bin/python3
"""The Gaussian cube reader (libisc/src/volume/cube.cpp) against ASE.

    check_cube.py ISC_CLI WORK_DIR

ASE (the Atomic Simulation Environment, Debian python3-ase) writes cube files
of a water molecule's model density, of a signed orbital-like field (the
negative lobe at a negative isovalue), on a skewed cell, and gzip-compressed.
Each is encoded with `isc encode` at m = 8, and then:
1. `isc info --json`: dims (N3, N2, N1: the file's order, axis 3 fastest),
   the value range of the data as ASE reads it, and the affine: the origin
   and the three step vectors as ASE's reader gives them (in angstroms; ASE's
   bohr rescaled to CODATA 2018's, the reader's), to 1e-12 relative;
2. `isc decode`: every decoded vertex lies on a distinct crossed grid edge of
   the data as ASE reads it, within 2^-9 of an edge of its exact crossing.

Prints "SKIPPED: ..." and exits 0 when ASE or numpy is missing.
"""
import gzip
import os
import shutil
import sys

try:
    import numpy as np
    from ase import Atoms
    from ase.build import molecule
    from ase.io.cube import read_cube, write_cube
    from ase.units import Bohr as ASE_BOHR
except ImportError as e:  # pragma: no cover
    print("SKIPPED: %s (Debian: python3-ase python3-numpy)" % e)
    sys.exit(0)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from volume_checks import encode_and_compare  # noqa: E402

ISC, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
failures = []
checked = 0


def fail(name, what):
    failures.append(name)
    print("FAIL %s: %s" % (name, what))


def check(name, path, iso):
    global checked
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        ref = read_cube(f)
    data = ref["data"]  # [i1, i2, i3] (x, y, z loops)
    shape = data.shape
    # Angstroms by ASE's bohr, rescaled to the reader's (CODATA 2018).
    k = 0.529177210903 / ASE_BOHR
    steps = np.array([ref["atoms"].cell[i] / shape[i] for i in range(3)]) * k
    origin = np.array(ref["origin"]) * k
    want = np.column_stack([steps[2], steps[1], steps[0], origin])
    vol = np.transpose(data, (2, 1, 0))  # grid [i, j, k] = file [i3, i2, i1]
    problem, nverts = encode_and_compare(ISC, WORK, name, path, iso, vol, want, "f64")
    if problem:
        fail(name, problem)
        return
    checked += 1
    print("ok %s: %s points, %d vertices" % (name, "x".join(str(k) for k in shape), nverts))


def density(atoms, n):
    cell = atoms.cell.array
    idx = np.stack(np.meshgrid(*(np.arange(k) / k for k in n), indexing="ij"), axis=-1)  # fractional
    pts = idx @ cell
    rho = np.zeros(n)
    for p, z in zip(atoms.positions, atoms.numbers):
        rho += z * np.exp(-((pts - p) ** 2).sum(axis=-1) / 0.5)
    return rho, pts


def main():
    water = molecule("H2O")
    water.center(vacuum=3.0)
    rho, pts = density(water, (40, 44, 36))
    path = os.path.join(WORK, "h2o_density.cube")
    with open(path, "w") as f:
        write_cube(f, water, rho, origin=(0.1, -0.2, 0.3))
    check("density", path, 0.5)
    # An orbital-like field: a lobe of each sign; the negative one at -0.05.
    o = water.positions[0]
    r = pts - o
    orbital = r[..., 2] * np.exp(-(r ** 2).sum(axis=-1) / 1.5)
    path = os.path.join(WORK, "h2o_orbital.cube")
    with open(path, "w") as f:
        write_cube(f, water, orbital)
    check("orbital_positive", path, 0.05)
    check("orbital_negative", path, -0.05)
    # A skewed (monoclinic) cell.
    skew = Atoms("O", positions=[(2.5, 2.5, 2.5)], cell=[[6, 0, 0], [1.5, 6, 0], [0.5, 0.8, 5.5]])
    rho2, _ = density(skew, (30, 32, 28))
    path = os.path.join(WORK, "skewed.cube")
    with open(path, "w") as f:
        write_cube(f, skew, rho2)
    check("skewed", path, 1.0)
    gz = os.path.join(WORK, "h2o_density.cube.gz")
    with open(os.path.join(WORK, "h2o_density.cube"), "rb") as src, gzip.open(gz, "wb") as dst:
        shutil.copyfileobj(src, dst)
    check("gzip", gz, 0.5)
    print("%d cube files checked against ASE, %d failed" % (checked, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

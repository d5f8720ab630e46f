#!/usr/bin/python3
"""The OpenDX reader (libisc/src/volume/dx.cpp) against GridDataFormats.

    check_dx.py ISC_CLI WORK_DIR

GridDataFormats (MDAnalysis's grid library, Debian python3-griddataformats)
writes OpenDX files the way VMD, PyMOL and APBS users meet them: a real X-ray
density (its own 1jzv.ccp4, read and exported as DX), an electrostatic-like
potential of both signs (the negative lobe at a negative isovalue), the data as
float, double, int, short, unsigned short and byte (its `type=`), a
gzip-compressed copy, and the two DX files it ships (test.dx, test.dx.gz).
GridDataFormats reads each file back; for each:
1. `isc info --json`: dims (N3, N2, N1: the file's order, axis 3 fastest),
   the value range, and the affine: the origin and the deltas as its reader
   gives them, to 1e-12 relative;
2. `isc decode`: every decoded vertex lies on a distinct crossed grid edge of
   the data as it reads them, within 2^-9 of its exact crossing.

Prints "SKIPPED: ..." and exits 0 when GridDataFormats or numpy is missing.
"""
import gzip
import os
import shutil
import sys

try:
    import numpy as np
    import gridData
    from gridData import Grid
except ImportError as e:  # pragma: no cover
    print("SKIPPED: %s (Debian: python3-griddataformats python3-numpy)" % e)
    sys.exit(0)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from volume_checks import encode_and_compare  # noqa: E402

ISC, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
DATAFILES = os.path.join(os.path.dirname(gridData.__file__), "tests", "datafiles")
failures = []
checked = 0


def fail(name, what):
    failures.append(name)
    print("FAIL %s: %s" % (name, what))


def check(name, path, iso):
    global checked
    g = Grid(path)
    data = np.asarray(g.grid, dtype=np.float64)  # [x, y, z]: z fastest in the file
    d = np.asarray(g.delta, dtype=np.float64)
    steps = np.diag(d) if d.ndim == 1 else d
    want = np.column_stack([steps[2], steps[1], steps[0], np.asarray(g.origin, dtype=np.float64)])
    vol = np.transpose(data, (2, 1, 0))  # grid [i, j, k] = file [i3, i2, i1]
    problem, nverts = encode_and_compare(ISC, WORK, name, path, iso, vol, want)
    if problem:
        fail(name, problem)
        return
    shape = data.shape
    checked += 1
    print("ok %s: %s points, %d vertices" % (name, "x".join(str(k) for k in shape), nverts))


def main():
    # A real X-ray electron density, as DX.
    xray = Grid(os.path.join(DATAFILES, "1jzv.ccp4"))
    path = os.path.join(WORK, "1jzv.dx")
    xray.export(path, type="double")
    check("xray_1jzv", path, float(np.percentile(xray.grid, 90)))
    # A potential of both signs on an off-origin grid with unequal spacing.
    n = (34, 30, 26)
    x, y, z = np.meshgrid(*(np.arange(k, dtype=np.float64) for k in n), indexing="ij")
    pot = 3.0 * np.exp(-((x - 10) ** 2 + (y - 14) ** 2 + (z - 12) ** 2) / 30.0) \
        - 2.0 * np.exp(-((x - 24) ** 2 + (y - 15) ** 2 + (z - 13) ** 2) / 20.0)
    g = Grid(pot, origin=(-12.5, 3.25, 40.0), delta=(0.75, 0.5, 1.25))
    for t in ("double", "float"):
        path = os.path.join(WORK, "potential_%s.dx" % t)
        g.export(path, type=t)
        check("potential_%s_positive" % t, path, 1.0)
        check("potential_%s_negative" % t, path, -1.0)
    # Integer types: the potential scaled.
    for t, scale, shift, iso in (("int", 100000.0, 0.0, 100000.0), ("short", 1000.0, 0.0, 1000.0),
                                 ("unsigned short", 1000.0, 2500.0, 3500.0), ("byte", 40.0, 100.0, 140.0)):
        gi = Grid(np.round(pot * scale + shift), origin=(-12.5, 3.25, 40.0), delta=(0.75, 0.5, 1.25))
        path = os.path.join(WORK, "potential_%s.dx" % t.replace(" ", "_"))
        gi.export(path, type=t)
        check("potential_%s" % t.replace(" ", "_"), path, iso)
    gz = os.path.join(WORK, "potential_double.dx.gz")
    with open(os.path.join(WORK, "potential_double.dx"), "rb") as src, gzip.open(gz, "wb") as dst:
        shutil.copyfileobj(src, dst)
    check("gzip", gz, 1.0)
    # The files GridDataFormats ships.
    for name in ("test.dx", "test.dx.gz"):
        path = os.path.join(WORK, "shipped_" + name)
        shutil.copyfile(os.path.join(DATAFILES, name), path)
        check("shipped_" + name.replace(".", "_"), path, 0.5)
    print("%d OpenDX files checked against GridDataFormats, %d failed" % (checked, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""The MRC2014/CCP4 reader (libisc/src/volume/mrc.cpp) against third-party tools.

    check_mrc.py ISC_CLI WORK_DIR

Maps come from two sources:
- written by mrcfile (CCP-EM's implementation of MRC2014) from smooth test
  functions, one per voxel mode (int8, int16, float32, uint16, float16), with
  voxel sizes, ORIGIN or start indices, permuted axes (MAPC, MAPR, MAPS), a
  skewed cell, an extended header, big-endian bytes and gzip;
- the real maps of Debian's python3-griddataformats: 1jzv.ccp4 (X-ray
  electron density, MAPC/MAPR = 2/1, start indices) and EMD-3001 (cryo-EM, a
  monoclinic cell, MAPC/MAPR/MAPS = 3/1/2).

Each is encoded with `isc encode` at m = 8, and then:
1. `isc info --json`: the grid's dims and value range are those of the map as
   mrcfile reads it, and the affine takes sample voxels to the positions that
   gemmi's unit cell gives (orthogonalize the fractional coordinates of the
   voxel's grid point, the ORIGIN convention of the reader aside);
2. on the real maps, gemmi's own placement of the map in its unit cell
   (Ccp4Map.setup) holds, at the grid point the affine names, the voxel's value
   (to 1e-5 of the map's range: setup also writes symmetry mates);
3. `isc decode`: every decoded vertex lies on a distinct crossed grid edge of
   the map as mrcfile reads it (exactly one end >= the isovalue), within
   2^-9 of an edge of its exact crossing, and every crossed edge has one.

Prints "SKIPPED: ..." and exits 0 when mrcfile, gemmi or numpy is missing.
"""
import bz2
import gzip
import json
import os
import shutil
import sys

try:
    import numpy as np
    import mrcfile
    import gemmi
except ImportError as e:  # pragma: no cover
    print("SKIPPED: %s (Debian: python3-mrcfile python3-gemmi python3-numpy)" % e)
    sys.exit(0)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from volume_checks import run_isc, vertices_on_crossed_edges  # noqa: E402

ISC, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
DATA = "/usr/lib/python3/dist-packages/gridData/tests/datafiles"
failures = []
checked = 0


def fail(name, what):
    failures.append("%s: %s" % (name, what))
    print("FAIL %s: %s" % (name, what))


def run(*args):
    return run_isc(ISC, *args)


def header_values(path):
    """The map as mrcfile reads it: data (sections, rows, columns) and the header fields."""
    with mrcfile.open(path, permissive=True) as m:
        h = m.header
        return np.array(m.data, dtype=np.float64), {
            "n": [int(h.nx), int(h.ny), int(h.nz)],
            "start": [int(h.nxstart), int(h.nystart), int(h.nzstart)],
            "sampling": [int(h.mx), int(h.my), int(h.mz)],
            "cella": [float(h.cella.x), float(h.cella.y), float(h.cella.z)],
            "cellb": [float(h.cellb.alpha), float(h.cellb.beta), float(h.cellb.gamma)],
            "map": [int(h.mapc), int(h.mapr), int(h.maps)],
            "origin": [float(h.origin.x), float(h.origin.y), float(h.origin.z)],
        }


def expected_position(f, c, r, s):
    """World position of voxel (column c, row r, section s) from gemmi's unit cell."""
    cell = gemmi.UnitCell(*(f["cella"] + f["cellb"])) if all(f["cella"]) else None
    axis = [a - 1 for a in f["map"]]
    idx = [c, r, s]
    g = [0.0, 0.0, 0.0]
    use_origin = any(v != 0 for v in f["origin"])
    for t in range(3):
        g[axis[t]] = idx[t] + (0 if use_origin else f["start"][t])
    if any(v == 0 for v in f["cella"]):  # no cell: one unit per grid interval, orthogonal (the reader's rule)
        p = gemmi.Position(*g)
    else:
        p = cell.orthogonalize(gemmi.Fractional(*(g[a] / f["sampling"][a] for a in range(3))))
    base = f["origin"] if use_origin else [0.0, 0.0, 0.0]
    return np.array([p.x + base[0], p.y + base[1], p.z + base[2]])


def check(name, path, iso, gemmi_setup=False):
    global checked
    data, f = header_values(path)  # data[s, r, c]
    out = os.path.join(WORK, name + ".isc")
    run("encode", path, "-o", out, "--iso", repr(iso), "--tbits", "8", "--force", "--quiet")
    info = json.loads(run("info", out, "--json"))
    grid = info["grid"]
    if grid["dims"] != f["n"]:
        fail(name, "dims %s, the map has %s" % (grid["dims"], f["n"]))
        return
    lo, hi = grid["value_range"]
    if lo != data.min() or hi != data.max():
        fail(name, "value range %r..%r, the map's is %r..%r" % (lo, hi, data.min(), data.max()))
    A = np.array(grid["affine"], dtype=np.float64)
    rng = np.random.default_rng(7)
    n = f["n"]
    corners = [(c, r, s) for c in (0, n[0] - 1) for r in (0, n[1] - 1) for s in (0, n[2] - 1)]
    samples = corners + [tuple(int(rng.integers(0, n[a])) for a in range(3)) for _ in range(40)]
    scale = max(1.0, float(np.abs(A).max()) * max(n))
    for (c, r, s) in samples:
        got = A[:, :3] @ np.array([c, r, s], dtype=np.float64) + A[:, 3]
        want = expected_position(f, c, r, s)
        if np.abs(got - want).max() > 1e-9 * scale:
            fail(name, "voxel (%d, %d, %d) at %s, gemmi's cell puts it at %s" % (c, r, s, got, want))
            return
    if gemmi_setup:
        m = gemmi.read_ccp4_map(path)
        m.setup(float("nan"))
        cell = m.grid.unit_cell
        nu, nv, nw = m.grid.nu, m.grid.nv, m.grid.nw
        for (c, r, s) in samples:
            p = A[:, :3] @ np.array([c, r, s], dtype=np.float64) + A[:, 3]
            fr = cell.fractionalize(gemmi.Position(*p))
            uvw = np.array([fr.x * nu, fr.y * nv, fr.z * nw])
            if np.abs(uvw - np.round(uvw)).max() > 1e-4:
                fail(name, "voxel (%d, %d, %d) is not on gemmi's grid (%s)" % (c, r, s, uvw))
                return
            u, v, w = (int(round(x)) for x in uvw)
            gv = m.grid.get_value(u, v, w)
            # Up to rounding: setup() also writes the symmetry mates of the
            # map's points (1jzv: P4(1)2(1)2), which an FFT gives within 1e-6.
            if not (abs(gv - data[s, r, c]) <= 1e-5 * (data.max() - data.min())):
                fail(name, "voxel (%d, %d, %d) = %r, gemmi's map holds %r at its grid point (%d, %d, %d)" %
                     (c, r, s, data[s, r, c], gv, u, v, w))
                return
    # The decoded mesh: each vertex on its crossed edge.
    problem, nverts = vertices_on_crossed_edges(ISC, out, os.path.join(WORK, name + ".obj"),
                                                np.transpose(data, (2, 1, 0)), iso, A)  # [c, r, s] = (i, j, k)
    if problem:
        fail(name, problem)
        return
    checked += 1
    print("ok %s: %d x %d x %d, %d vertices" % (name, n[0], n[1], n[2], nverts))


def blobs(shape):
    """Two smooth blobs on a grid of (sections, rows, columns)."""
    s, r, c = np.meshgrid(*(np.linspace(-1, 1, k) for k in shape), indexing="ij")
    return np.exp(-((c - 0.3) ** 2 + r ** 2 + (s + 0.2) ** 2) * 3) + 0.7 * np.exp(-((c + 0.4) ** 2 + (r - 0.3) ** 2 + s ** 2) * 6)


def write(name, data, voxel_size=None, origin=None, start=None, mapcrs=None, cellb=None, ext=b"", sampling=None):
    path = os.path.join(WORK, name)
    with mrcfile.new(path, overwrite=True) as m:
        m.set_data(data)
        if ext:
            m.set_extended_header(np.frombuffer(ext, dtype=np.uint8))
        if mapcrs:
            m.header.mapc, m.header.mapr, m.header.maps = mapcrs
        if sampling:
            m.header.mx, m.header.my, m.header.mz = sampling
        if voxel_size:
            m.voxel_size = voxel_size
        if cellb:
            m.header.cellb = cellb
        if origin:
            m.header.origin = origin
        if start:
            m.header.nxstart, m.header.nystart, m.header.nzstart = start
    return path


def to_big_endian(src, dst):
    """Rewrites an mrcfile-written little-endian map big-endian (words 1-56 and the voxels)."""
    with mrcfile.open(src) as m:
        nsymbt = int(m.header.nsymbt)
        dtype = m.data.dtype
        count = m.data.size
    b = bytearray(open(src, "rb").read())
    for w in range(56):
        if 208 <= 4 * w < 216:  # "MAP " and the machine stamp
            continue
        b[4 * w:4 * w + 4] = b[4 * w:4 * w + 4][::-1]
    b[212:216] = bytes([0x11, 0x11, 0, 0])
    off = 1024 + nsymbt
    vox = np.frombuffer(bytes(b[off:off + count * dtype.itemsize]), dtype=dtype.newbyteorder("<"))
    b[off:off + count * dtype.itemsize] = vox.astype(dtype.newbyteorder(">")).tobytes()
    open(dst, "wb").write(bytes(b))
    return dst


def main():
    f = blobs((9, 11, 13))  # sections, rows, columns
    check("float32", write("float32.mrc", f.astype(np.float32), voxel_size=(1.5, 2.0, 2.5)), 0.5)
    check("int16", write("int16.mrc", (f * 1000).astype(np.int16), voxel_size=(0.8, 0.8, 1.2),
                         origin=(10.0, -20.0, 5.5)), 500)
    check("int8", write("int8.map", (f * 120 - 40).astype(np.int8), start=(-3, 4, 7)), 10)
    check("uint16", write("uint16.mrc", (f * 30000).astype(np.uint16), voxel_size=(1.0, 1.0, 1.0)), 15000)
    check("float16", write("float16.mrc", f.astype(np.float16), voxel_size=(2.0, 2.0, 2.0)), 0.45)
    # Permuted axes: columns along Z, rows along X, sections along Y (M: the
    # intervals along X, Y, Z, so the sizes of the rows, sections, columns).
    check("mapc312", write("mapc312.ccp4", f.astype(np.float32), mapcrs=(3, 1, 2), sampling=(11, 9, 13),
                           start=(2, -5, 1), voxel_size=(0.5, 0.6, 0.7)), 0.5)
    check("skewed", write("skewed.ccp4", f.astype(np.float32), voxel_size=(1.0, 1.2, 0.9),
                          cellb=(80.0, 100.0, 110.0), start=(1, 2, 3), ext=bytes(range(80)) * 2), 0.5)
    check("big_endian", to_big_endian(write("le.mrc", (f * 1000).astype(np.int16), voxel_size=(1.1, 1.2, 1.3),
                                            start=(5, 6, 7)), os.path.join(WORK, "be.mrc")), 400)
    gz = os.path.join(WORK, "float32.map.gz")
    with open(os.path.join(WORK, "float32.mrc"), "rb") as src, gzip.open(gz, "wb") as dst:
        shutil.copyfileobj(src, dst)
    check("gzip", gz, 0.5)
    real = os.path.join(DATA, "1jzv.ccp4")
    if os.path.exists(real):
        check("1jzv", real, 1.0, gemmi_setup=True)
    else:
        print("SKIPPED part: %s is absent (Debian: python3-griddataformats)" % real)
    emd = os.path.join(DATA, "EMD-3001.map.bz2")
    if os.path.exists(emd):
        path = os.path.join(WORK, "emd3001.map")
        open(path, "wb").write(bz2.open(emd).read())
        check("emd3001", path, 0.3, gemmi_setup=True)
    print("%d MRC/CCP4 maps checked against mrcfile and gemmi, %d failed" % (checked, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""The VTK legacy reader (libisc/src/volume/vtk_legacy.cpp) against teem and VTK.

    check_vtk.py ISC_CLI WORK_DIR

1. teem (Debian teem-apps, `teem-unu save -f vtk`) writes real volumes as
   STRUCTURED_POINTS files: fuel and CT_pitch from ../shared/data (skipped when
   that folder is absent), the fuel data also converted to every scalar type
   teem writes (char, short, unsigned_short, int, unsigned_int, float,
   double), BINARY and ASCII, and a gzip-compressed copy. teem reads each file
   back (`teem-unu save -f nrrd`): that is the reference.
2. VTK's own writers made tests/cli/vtk_fixtures/ (make_vtk_fixtures.py):
   scalars among cell data, field data, METADATA, vectors, strings and bits; a
   64-bit FIELD array as the volume; a bit mask; a rectilinear grid. Their
   fixtures.json holds what VTK's reader reads back.

For each file, `isc encode` at m = 8 and then:
- `isc info --json`: dims, value range and voxel type, and the affine (the
  reference's spacing on the diagonal, its origin), to 1e-12 relative;
- `isc decode`: every decoded vertex lies on a distinct crossed grid edge of
  the reference data, within 2^-9 of its exact crossing.

Prints "SKIPPED: ..." and exits 0 when numpy is missing; the teem part is
skipped (and said so) without teem-unu.
"""
import gzip
import json
import os
import shutil
import struct
import subprocess
import sys

try:
    import numpy as np
except ImportError as e:  # pragma: no cover
    print("SKIPPED: %s (Debian: python3-numpy)" % e)
    sys.exit(0)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from volume_checks import encode_and_compare  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "data"))
ISC, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
failures = []
checked = 0

NRRD_TYPES = {"signed char": np.int8, "int8": np.int8, "unsigned char": np.uint8, "uchar": np.uint8,
              "short": np.int16, "unsigned short": np.uint16, "int": np.int32, "unsigned int": np.uint32,
              "float": np.float32, "double": np.float64}
ISC_TYPES = {np.int8: "i8", np.uint8: "u8", np.int16: "i16", np.uint16: "u16", np.int32: "i32", np.uint32: "u32",
             np.float32: "f32", np.float64: "f64"}


def fail(name, what):
    failures.append(name)
    print("FAIL %s: %s" % (name, what))


def check(name, path, iso, dims, origin, spacing, values, isc_type):
    """values: the reference data in index order, x fastest."""
    global checked
    want = np.column_stack([np.diag(spacing), origin])
    vol = values.astype(np.float64).reshape(dims[2], dims[1], dims[0]).transpose(2, 1, 0)  # [i, j, k]
    problem, nverts = encode_and_compare(ISC, WORK, name, path, iso, vol, want, isc_type)
    if problem:
        fail(name, problem)
        return
    checked += 1
    print("ok %s: %s %s, %d vertices" % (name, "x".join(str(d) for d in dims), isc_type, nverts))


# --- 1. teem ---------------------------------------------------------------

def nifti(path):
    """(dims, spacing, numpy dtype, vox_offset) of a NIfTI-1 .nii.gz, by its header."""
    with gzip.open(path, "rb") as f:
        h = f.read(352)
    dims = struct.unpack("<8h", h[40:56])[1:4]
    code = struct.unpack("<h", h[70:72])[0]
    pixdim = struct.unpack("<8f", h[76:108])[1:4]
    offset = int(struct.unpack("<f", h[108:112])[0])
    dtype = {2: "uint8", 4: "short", 16: "float", 512: "unsigned short"}[code]
    return dims, pixdim, dtype, offset


def read_nrrd(path):
    """teem's reading of a file, saved as a raw little-endian NRRD: (dims, origin, spacing, values)."""
    with open(path, "rb") as f:
        blob = f.read()
    end = blob.index(b"\n\n")
    fields = {}
    for line in blob[:end].decode("latin-1").split("\n")[1:]:
        if ":" in line and not line.startswith("#"):
            k, v = line.split(":", 1)
            fields[k.strip()] = v.strip()
    assert fields["encoding"] == "raw", fields
    dtype = np.dtype(NRRD_TYPES[fields["type"]]).newbyteorder("<")
    dims = [int(x) for x in fields["sizes"].split()]
    values = np.frombuffer(blob[end + 2:], dtype=dtype, count=int(np.prod(dims)))
    spacing = [float(x) for x in fields["spacings"].split()]
    origin = [float(x) for x in fields["axis mins"].split()] if "axis mins" in fields else [0.0] * 3
    return dims, origin, spacing, values


def teem(*args):
    r = subprocess.run(["teem-unu"] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("teem-unu %s: %s" % (" ".join(args), r.stderr.strip()))


def teem_case(name, nhdr, iso, encoding, gz=False):
    vtk_path = os.path.join(WORK, name + ".vtk")
    teem("save", "-f", "vtk", "-e", encoding, "-i", nhdr, "-o", vtk_path)
    back = os.path.join(WORK, name + ".teem.nrrd")
    teem("save", "-f", "nrrd", "-e", "raw", "-en", "little", "-i", vtk_path, "-o", back)
    dims, origin, spacing, values = read_nrrd(back)
    if gz:
        with open(vtk_path, "rb") as src, gzip.open(vtk_path + ".gz", "wb") as dst:
            shutil.copyfileobj(src, dst)
        vtk_path += ".gz"
    check(name, vtk_path, iso, dims, origin, spacing, values, ISC_TYPES[values.dtype.type])


def write_nhdr(path, dtype, dims, spacing, mins, data_file, skip=0, encoding="raw"):
    with open(path, "w") as f:
        f.write("NRRD0004\ntype: %s\ndimension: 3\nsizes: %d %d %d\n" % ((dtype,) + tuple(dims)))
        f.write("spacings: %r %r %r\naxis mins: %r %r %r\n" % (tuple(spacing) + tuple(mins)))
        f.write("endian: little\nencoding: %s\nbyte skip: %d\ndata file: %s\n" % (encoding, skip, data_file))


def teem_part():
    if shutil.which("teem-unu") is None:
        print("teem part SKIPPED: teem-unu not found (Debian: teem-apps)")
        return
    if not os.path.isdir(DATA):
        print("teem part SKIPPED: %s is absent" % DATA)
        return
    fuel = os.path.join(DATA, "fuel.nii.gz")
    dims, _, dtype, offset = nifti(fuel)
    nhdr = os.path.join(WORK, "fuel.nhdr")
    # fuel with a non-trivial origin and spacing; its real values.
    write_nhdr(nhdr, dtype, dims, (0.8125, 0.9, 1.25), (-10.5, 20.25, 3.0), fuel, offset, "gzip")
    teem_case("teem_fuel_binary", nhdr, 50.0, "raw")
    teem_case("teem_fuel_ascii", nhdr, 50.0, "ascii")
    # The same data in every other type teem writes, binary; char, float and double as ASCII too.
    with gzip.open(fuel, "rb") as f:
        raw = np.frombuffer(f.read()[offset:], dtype=np.uint8, count=int(np.prod(dims))).astype(np.float64)
    for t, np_t, scale, shift, iso in (("signed char", np.int8, 1.0, -128.0, -78.0),
                                       ("short", np.int16, -37.0, 1000.0, 1000.0 - 37 * 50),
                                       ("unsigned short", np.uint16, 200.0, 7.0, 10007.0),
                                       ("int", np.int32, -70001.0, 3.0, 3.0 - 70001 * 50),
                                       ("unsigned int", np.uint32, 9000001.0, 0.0, 9000001.0 * 50),
                                       ("float", np.float32, 0.013, -0.25, 0.013 * 50 - 0.25),
                                       ("double", np.float64, 1.0 / 3.0, 1e-3, 50.0 / 3.0 + 1e-3)):
        typed = (raw * scale + shift).astype(np_t)
        key = t.replace(" ", "_")
        data = os.path.join(WORK, "fuel_%s.raw" % key)
        typed.astype(np.dtype(np_t).newbyteorder("<")).tofile(data)
        h = os.path.join(WORK, "fuel_%s.nhdr" % key)
        write_nhdr(h, t, dims, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), data)
        teem_case("teem_fuel_%s_binary" % key, h, iso, "raw")
        if t in ("signed char", "float", "double"):
            teem_case("teem_fuel_%s_ascii" % key, h, iso, "ascii")
    # A clinical CT with anisotropic slices, gzip-compressed.
    ct = os.path.join(DATA, "CT_pitch.nii.gz")
    dims, spacing, dtype, offset = nifti(ct)
    nhdr = os.path.join(WORK, "CT_pitch.nhdr")
    write_nhdr(nhdr, dtype, dims, spacing, (0.0, 0.0, 0.0), ct, offset, "gzip")
    teem_case("teem_CT_pitch_gzip", nhdr, 180.0, "raw", gz=True)


# --- 2. VTK's writers --------------------------------------------------------

def vtk_part():
    fixtures = os.path.join(HERE, "vtk_fixtures")
    with open(os.path.join(fixtures, "fixtures.json")) as f:
        meta = json.load(f)
    dtypes = {"u8": np.uint8, "i16": np.int16, "i32": np.int32, "f32": np.float32}
    for name, c in sorted(meta["cases"].items()):
        values = np.array(c["values"], dtype=dtypes[c["type"]])
        check("vtk_" + name[:-4], os.path.join(fixtures, name), c["iso"], c["dims"], c["origin"], c["spacing"],
              values, c["type"])
    # One of them gzip-compressed.
    name = "scalars_among_attributes_binary.vtk"
    gz = os.path.join(WORK, name + ".gz")
    with open(os.path.join(fixtures, name), "rb") as src, gzip.open(gz, "wb") as dst:
        shutil.copyfileobj(src, dst)
    c = meta["cases"][name]
    check("vtk_gzip", gz, c["iso"], c["dims"], c["origin"], c["spacing"], np.array(c["values"], dtype=np.float32),
          "f32")


def main():
    teem_part()
    vtk_part()
    print("%d VTK legacy files checked against teem and VTK, %d failed" % (checked, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

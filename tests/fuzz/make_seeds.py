#!/usr/bin/python3
"""Writes the hand-made seed inputs of tests/fuzz/corpus/<target>/seed_*.

Small, valid (or nearly valid) files of every format feature the readers
support, so that fuzzing starts from deep inside each parser. Run from the
repository root: /usr/bin/python3 tests/fuzz/make_seeds.py [--isc PATH]. The
codec2 seeds of encoded volumes (synthetic fields, crops of ../shared/data)
need the isc CLI (--isc, else build/bin/isc; skipped without one); the other
codec2 seeds are the codec-2 conformance vectors in that target's input
format. The committed
corpora hold these seeds, conformance vectors, small real files and the
inputs libFuzzer found (minimized with -merge=1); see the README.
"""
import base64
import gzip
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


def ramp(n, size):
    return bytes((i * 37 + 11) & 0xFF for i in range(n * size))


# ------------------------------------------------------------------ NIfTI-1
def nifti(dims, datatype, bitpix, data, big=False, qform=False, sform=True, vox_offset=352.0,
          slope=0.0, inter=0.0, ndim=3):
    e = ">" if big else "<"
    h = bytearray(348)
    struct.pack_into(e + "i", h, 0, 348)
    dim = [ndim] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into(e + "8h", h, 40, *dim)
    struct.pack_into(e + "h", h, 70, datatype)
    struct.pack_into(e + "h", h, 72, bitpix)
    struct.pack_into(e + "8f", h, 76, 1.0, 1.5, 2.0, 0.5, 1, 1, 1, 1)  # pixdim
    struct.pack_into(e + "f", h, 108, vox_offset)
    struct.pack_into(e + "ff", h, 112, slope, inter)
    h[123] = 2  # xyzt_units: mm
    h[148:148 + 12] = b"fuzz seed   "
    if qform:
        struct.pack_into(e + "h", h, 252, 1)
        struct.pack_into(e + "6f", h, 256, 0.0, 0.0, 0.7071068, -10, 5, 3)
    if sform:
        struct.pack_into(e + "h", h, 254, 2)
        struct.pack_into(e + "12f", h, 280, 1.5, 0, 0, -3, 0, 2, 0, 4, 0, 0, 0.5, 7)
    h[344:348] = b"n+1\0"
    pad = b"\0" * max(0, int(vox_offset) - 348)
    return bytes(h) + pad + data


n = 4 * 3 * 2
put("nifti", "u8.nii", nifti((4, 3, 2), 2, 8, ramp(n, 1)))
put("nifti", "i16_big_qform.nii", nifti((4, 3, 2), 4, 16, ramp(n, 2), big=True, qform=True, sform=False))
put("nifti", "f32_scaled.nii", nifti((4, 3, 2), 16, 32, struct.pack("<24f", *[i * 0.5 - 3 for i in range(n)]),
                                     slope=2.0, inter=1.0))
put("nifti", "f64_4d.nii", nifti((3, 2, 2, 1), 64, 64, struct.pack("<12d", *range(12)), ndim=4))
put("nifti", "u16.nii.gz", gzip.compress(nifti((4, 3, 2), 512, 16, ramp(n, 2)), mtime=0))
put("nifti", "i32_u32_i8.nii.gz", gzip.compress(nifti((2, 2, 2), 8, 32, ramp(8, 4)), mtime=0)
    + gzip.compress(b"", mtime=0))

# ------------------------------------------------------------------ NRRD
hdr = "NRRD0004\n# fuzz seed\ntype: %s\ndimension: 3\nsizes: 4 3 2\nencoding: %s\n%s\n"
put("nrrd", "raw_u8.nrrd", (hdr % ("uint8", "raw", "space: left-posterior-superior\n"
                                   "space directions: (1,0,0) (0,1.5,0) (0,0,2)\nspace origin: (1,2,3)\n")).encode()
    + ramp(n, 1))
put("nrrd", "gz_float_lineskip.nrrd", (hdr % ("float", "gz", "spacings: 1 2 3\nline skip: 1\n")).encode()
    + b"a text line\n" + gzip.compress(ramp(n, 4), mtime=0))
put("nrrd", "gzip_short_big.nrrd", (hdr % ("short", "gzip", "endian: big\nbyte skip: 0\n")).encode()
    + gzip.compress(ramp(n, 2), mtime=0))
put("nrrd", "raw_double_skip.nrrd", (hdr % ("double", "raw", "byte skip: -1\nline skip: 0\n"
                                            "space: ras\nspace units: \"mm\" \"mm\" \"mm\"\n")).encode()
    + ramp(n, 8))
put("nrrd", "4d_singleton.nrrd", b"NRRD0005\ntype: unsigned short\ndimension: 4\nsizes: 1 4 3 2\n"
    b"encoding: raw\nendian: little\n\n" + ramp(n, 2))

# ------------------------------------------------------------------ MetaImage
def mha(etype, data, extra=""):
    return ("ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementType = %s\n%s"
            "ElementDataFile = LOCAL\n" % (etype, extra)).encode() + data


put("metaimage", "uchar.mha", mha("MET_UCHAR", ramp(n, 1), "ElementSpacing = 1 1.5 2\nOffset = 1 2 3\n"))
put("metaimage", "short_msb.mha", mha("MET_SHORT", ramp(n, 2),
                                      "BinaryData = True\nBinaryDataByteOrderMSB = True\n"
                                      "TransformMatrix = 0 1 0 1 0 0 0 0 1\nModality = MET_MOD_CT\n"))
comp = zlib.compress(ramp(n, 4))
put("metaimage", "float_zlib.mha", mha("MET_FLOAT", comp, "CompressedData = True\nCompressedDataSize = %d\n"
                                       % len(comp)))
put("metaimage", "double_headersize.mha", mha("MET_DOUBLE", b"\0" * 5 + ramp(n, 8),
                                              "HeaderSize = -1\nElementNumberOfChannels = 1\n"))

# ------------------------------------------------------------------ VTI
def vti(array, appended="", header_type="UInt32", compressor=False):
    return ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
            'header_type="%s"%s>\n  <ImageData WholeExtent="0 3 0 2 0 1" Origin="1 2 3" Spacing="1 1.5 2">\n'
            '    <Piece Extent="0 3 0 2 0 1">\n      <PointData Scalars="v">\n%s\n      </PointData>\n'
            '    </Piece>\n  </ImageData>\n%s</VTKFile>\n'
            % (header_type, ' compressor="vtkZLibDataCompressor"' if compressor else "", array, appended))


put("vti", "ascii.vti", vti('<DataArray type="Int16" Name="v" format="ascii">%s</DataArray>'
                            % " ".join(str(i - 5) for i in range(n))))
raw = ramp(n, 4)
put("vti", "binary.vti", vti('<DataArray type="Float32" Name="v" format="binary">%s</DataArray>'
                             % base64.b64encode(struct.pack("<I", len(raw)) + raw).decode()))
raw = ramp(n, 2)
blk = zlib.compress(raw)
put("vti", "binary_zlib64.vti", vti('<DataArray type="UInt16" Name="v" format="binary">%s</DataArray>'
                                    % base64.b64encode(struct.pack("<4Q", 1, len(raw), len(raw), len(blk)) + blk)
                                    .decode(), header_type="UInt64", compressor=True))
raw = ramp(n, 1)
put("vti", "appended_raw.vti", vti('<DataArray type="UInt8" Name="v" format="appended" offset="0"/>',
                                   '  <AppendedData encoding="raw">\n   _'.encode().decode()
                                   + raw.decode("latin1") + "\n  </AppendedData>\n").encode("latin1"))
raw = ramp(n, 8)
put("vti", "appended_base64.vti", vti('<DataArray type="Float64" Name="v" format="appended" offset="0"/>',
                                      '  <AppendedData encoding="base64">\n   _%s\n  </AppendedData>\n'
                                      % base64.b64encode(struct.pack("<I", len(raw)) + raw).decode()))

# ------------------------------------------------------------------ MRC2014 / CCP4


def mrc(n, mode, data, big=False, start=(0, 0, 0), m=None, cella=(6.0, 4.5, 5.0), cellb=(90.0, 90.0, 90.0),
        mapcrs=(1, 2, 3), origin=(0.0, 0.0, 0.0), ext=b"", imod=None, labels=(b"seed map",)):
    e = ">" if big else "<"
    h = bytearray(1024)
    struct.pack_into(e + "3i", h, 0, *n)
    struct.pack_into(e + "i", h, 12, mode)
    struct.pack_into(e + "3i", h, 16, *start)
    struct.pack_into(e + "3i", h, 28, *(m or n))
    struct.pack_into(e + "3f", h, 40, *cella)
    struct.pack_into(e + "3f", h, 52, *cellb)
    struct.pack_into(e + "3i", h, 64, *mapcrs)
    struct.pack_into(e + "i", h, 92, len(ext))
    if imod is not None:
        struct.pack_into(e + "2i", h, 152, 1146047817, imod)
    struct.pack_into(e + "3f", h, 196, *origin)
    h[208:212] = b"MAP "
    h[212:216] = bytes([0x11, 0x11, 0, 0]) if big else bytes([0x44, 0x44, 0, 0])
    struct.pack_into(e + "i", h, 220, len(labels))
    for i, l in enumerate(labels):
        h[224 + 80 * i:224 + 80 * i + len(l)] = l
    return bytes(h) + ext + data


n = 4 * 3 * 2
put("mrc", "f32.mrc", mrc((4, 3, 2), 2, struct.pack("<24f", *[i * 0.25 - 2 for i in range(n)])))
put("mrc", "i16_big_origin.mrc", mrc((4, 3, 2), 1, struct.pack(">24h", *[i * 300 - 3000 for i in range(n)]), big=True,
                                     origin=(1.5, -2.0, 3.0)))
put("mrc", "i8_imod_unsigned.mrc", mrc((4, 3, 2), 0, ramp(n, 1), imod=0))
put("mrc", "f16.mrc", mrc((4, 3, 2), 12, struct.pack("<24e", *[i * 0.5 - 4 for i in range(n)])))
put("mrc", "u16_permuted_skewed_ext.ccp4", mrc((4, 3, 2), 6, ramp(n, 2), start=(-1, 2, 5), m=(3, 2, 4),
                                                cellb=(80.0, 100.0, 110.0), mapcrs=(3, 1, 2), ext=bytes(range(64))))
put("mrc", "f32.mrc.gz", gzip.compress(mrc((4, 3, 2), 2, struct.pack("<24f", *range(n))), mtime=0))

# ------------------------------------------------------------------ Gaussian cube


def cube(line3, axes, atoms, extra, values):
    s = "seed cube\nOUTER LOOP: X, MIDDLE LOOP: Y, INNER LOOP: Z\n" + line3 + "\n" + axes
    s += "    8    0.000000    0.000000    0.000000    0.000000\n" * atoms
    return s + extra + values


vals = "".join("%13.5e%s" % (i * 0.01 - 0.1, "\n" if i % 6 == 5 else "") for i in range(24)) + "\n"
put("cube", "bohr.cube", cube("    1    0.000000    0.000000    0.000000", "    2    0.5 0.0 0.0\n    3    0.0 0.5 0.0\n"
                                 "    4    0.0 0.0 0.5\n", 1, "", vals))
put("cube", "angstrom_skewed.cube", cube("    1    0.5   -1.0    2.0", "   -2    0.5 0.0 0.0\n   -3    0.1 0.5 0.0\n"
                                            "   -4    0.0 0.2 0.5\n", 1, "", vals))
put("cube", "orbitals.cube", cube("   -2    0.0    0.0    0.0", "    2 0.5 0 0\n    3 0 0.5 0\n    4 0 0 0.5\n", 2,
                                  "    2   12   13\n", vals + vals))
put("cube", "nval.cube.gz", gzip.compress(cube("    0    0.0    0.0    0.0    2", "    2 0.5 0 0\n    3 0 0.5 0\n"
                                               "    4 0 0 0.5\n", 0, "", vals + vals).encode(), mtime=0))

# ------------------------------------------------------------------ VTK legacy


def vtk_legacy(mode, body):
    return b"# vtk DataFile Version 3.0\nseed\n" + mode + b"\n" + body


geom = b"DATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 2\nORIGIN 1 -2 3\nSPACING 0.5 1 2\n"
ascii_vals = " ".join(str(i * 3 % 17) for i in range(24)).encode() + b"\n"
put("vtk", "ascii_uchar.vtk", vtk_legacy(b"ASCII", geom + b"POINT_DATA 24\nSCALARS s unsigned_char\nLOOKUP_TABLE default\n"
                                         + ascii_vals))
put("vtk", "binary_float_cells.vtk", vtk_legacy(b"BINARY", geom + b"CELL_DATA 6\nSCALARS c int\nLOOKUP_TABLE default\n"
                                                + struct.pack(">6i", *range(6)) + b"\nPOINT_DATA 24\nSCALARS s float 1\n"
                                                b"LOOKUP_TABLE default\n" + struct.pack(">24f", *range(24)) + b"\n"))
put("vtk", "binary_field_int64_strings.vtk", vtk_legacy(
    b"BINARY", geom + b"POINT_DATA 24\nFIELD FieldData 3\nnames 1 2 string\n\xc2ab\x80\x41" + b"x" * 65
    + b"\nbits 2 12 bit\n\xa5\x5a\x0f\nMETADATA\nINFORMATION 0\n\nv 1 24 vtktypeint64\n" + struct.pack(">24q", *range(24))
    + b"\n"))
put("vtk", "rectilinear_short.vtk.gz", gzip.compress(vtk_legacy(
    b"ASCII", b"DATASET RECTILINEAR_GRID\nDIMENSIONS 4 3 2\nX_COORDINATES 4 float\n0 0.5 1 1.5\nY_COORDINATES 3 double\n"
    b"-1 0 1\nZ_COORDINATES 2 int\n3 5\nPOINT_DATA 24\nSCALARS s short\nLOOKUP_TABLE default\n" + ascii_vals), mtime=0))

# ------------------------------------------------------------------ OpenDX


def dx(type_, values, extra=""):
    return ("# seed\nobject 1 class gridpositions counts 2 3 4\norigin 1 -2 3\ndelta 0.5 0 0\ndelta 0 1 0\n"
            "delta 0.1 0 2\nobject 2 class gridconnections counts 2 3 4\n"
            "object 3 class array type %s rank 0 items 24 data follows\n%s\nattribute \"dep\" string \"positions\"\n"
            "object \"density\" class field\ncomponent \"positions\" value 1\n%s" % (type_, values, extra))


put("dx", "double.dx", dx("double", "\n".join("%.6f %.6f %.6f" % (i, i + 0.5, -i) for i in range(8))))
put("dx", "quoted_ushort.dx", dx('"unsigned short"', " ".join(str(i * 3) for i in range(24))))
put("dx", "byte.dx.gz", gzip.compress(dx("byte", "\n".join(str(i * 10) for i in range(24))).encode(), mtime=0))

# ------------------------------------------------------------------ VTK legacy meshes
square = b"POINTS 4 float\n0 0 0 1 0 0 0 1 0 1 1 0\n"
put("vtk_mesh", "polydata_30.vtk", vtk_legacy(b"ASCII", b"DATASET POLYDATA\n" + square
                                            + b"VERTS 1 2\n1 3\nPOLYGONS 2 8\n3 0 1 2\n3 1 3 2\n"))
put("vtk_mesh", "strips_51_binary.vtk", b"# vtk DataFile Version 5.1\nseed\nBINARY\nDATASET POLYDATA\nPOINTS 4 float\n"
    + struct.pack(">12f", 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0) + b"\nTRIANGLE_STRIPS 2 4\nOFFSETS vtktypeint64\n"
    + struct.pack(">2q", 0, 4) + b"\nCONNECTIVITY vtktypeint64\n" + struct.pack(">4q", 0, 1, 2, 3) + b"\n")
put("vtk_mesh", "grid_42.vtk", vtk_legacy(b"ASCII", b"DATASET UNSTRUCTURED_GRID\n" + square
                                        + b"CELLS 4 19\n3 0 1 2\n4 0 1 3 2\n4 0 1 2 3\n4 0 1 2 3\n"
                                        b"CELL_TYPES 4\n5\n9\n8\n10\n"))
put("vtk_mesh", "grid_binary_gzip.vtk", gzip.compress(vtk_legacy(b"BINARY", b"DATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n"
    + struct.pack(">9d", 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\nCELLS 1 4\n" + struct.pack(">4i", 3, 0, 1, 2)
    + b"\nCELL_TYPES 1\n" + struct.pack(">i", 5) + b"\n"), mtime=0))

# ------------------------------------------------------------------ PLY meshes
ply_head = ("ply\nformat %s 1.0\ncomment seed\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nelement face 2\nproperty list uchar int vertex_indices\nelement edge 1\n"
            "property int vertex1\nproperty int vertex2\nend_header\n")
put("ply", "ascii.ply", ply_head % "ascii" + "0 0 0 1\n1 0 0 2\n0 1 0 3\n1 1 0 4\n3 0 1 2\n4 1 3 2 0\n0 1\n")
put("ply", "little.ply", (ply_head % "binary_little_endian").encode()
    + b"".join(struct.pack("<3fB", *v, 9) for v in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)))
    + struct.pack("<B3i", 3, 0, 1, 2) + struct.pack("<B3i", 3, 1, 3, 2) + struct.pack("<2i", 0, 1))
put("ply", "big.ply", (ply_head % "binary_big_endian").encode()
    + b"".join(struct.pack(">3fB", *v, 9) for v in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)))
    + struct.pack(">B3i", 3, 0, 1, 2) + struct.pack(">B3i", 3, 1, 3, 2) + struct.pack(">2i", 0, 1))

# ------------------------------------------------------------------ raw
put("raw", "64", ramp(64, 1))
put("raw", "200", ramp(200, 1))
put("raw", "nan_inf", struct.pack("<2d", float("nan"), float("inf")) + struct.pack(">6f", 1, -1, 0, 2.5, 1e30, -0.0)
    + ramp(64, 1))

# ------------------------------------------------------------------ OBJ
put("obj", "quad_fan.obj", "# seed\nmtllib x.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
    "vt 0 0\nvn 0 0 1\ng side\nusemtl m\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\nf 1//1 2//1 5//1\ns off\n")
put("obj", "continuation.obj", "v 0 0 0 1\nv 1 0 \\\n 0\nv 0 1 0\r\nf 1 2 3\n")

# ------------------------------------------------------------------ STL


def stl_binary(tris, header=b"seed"):
    out = header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *c) for c in t) + b"\0\0"
    return out


def stl_ascii(tris, name="seed"):
    lines = ["solid " + name]
    for t in tris:
        lines += ["  facet normal 0 0 1", "    outer loop"] + ["      vertex %r %r %r" % c for c in t] + \
                 ["    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid " + name, ""])


tetra = [((0, 0, 0), (0, 1, 0), (1, 0, 0)), ((0, 0, 0), (0, 0, 1), (0, 1, 0)),
         ((0, 0, 0), (1, 0, 0), (0, 0, 1)), ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
put("stl", "tetra_binary.stl", stl_binary(tetra))
put("stl", "tetra_binary_solid_header.stl", stl_binary(tetra, b"solid tetra"))
put("stl", "tetra_ascii.stl", stl_ascii(tetra))
put("stl", "two_solids_crlf.stl", (stl_ascii(tetra[:2], "a") + stl_ascii(tetra[2:], "b").upper()).replace("\n", "\r\n"))
put("stl", "negative_zero.stl", stl_binary([((0.0, 0, 0), (1, 0, 0), (0, 1, 0)), ((-0.0, 0, 0), (0, 1, 0), (1, 0, 0))]))

# ------------------------------------------------------------------ VRML97
put("vrml", "transform.wrl", """#VRML V2.0 utf8
# seed
WorldInfo { title "seed" }
DEF T Transform {
  translation 1 2 3 rotation 0 1 0 1.57 scale 1 2 1 scaleOrientation 1 0 0 0.5 center 0.5 0 0
  children [
    Shape {
      appearance Appearance { material Material { diffuseColor 1 0 0 } }
      geometry DEF F IndexedFaceSet {
        ccw FALSE
        coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0.5 0.5 1 ] }
        coordIndex [ 0 1 2 3 -1, 0 1 4 -1, 1 2 4 ]
      }
    }
  ]
}
Group { children [ Shape { geometry USE F } Switch { whichChoice 0 choice [ Shape { geometry IndexedFaceSet {
  coord USE C coordIndex [ 2 3 4 -1 ] } } ] } ] }
LOD { level [ Transform { children [ Shape { geometry Box { } } ] } ] }
ROUTE T.translation TO T.translation
""")
put("vrml", "proto.wrl", """#VRML V2.0 utf8
PROTO P [ field SFVec3f s 1 1 1 ] { Transform { scale IS s } }
Viewpoint { position 0 0 10 }
Billboard { children Collision { children Anchor { children [ Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 ] } } ] } } }
""")

# ------------------------------------------------------------------ glTF
def gltf_doc(uri, nbytes):
    return ('{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],'
            '"nodes":[{"mesh":0,"children":[1]},{"mesh":0,"translation":[1,0,0],"rotation":[0,0,0.7071068,0.7071068],'
            '"scale":[1,2,1]}],'
            '"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":4},'
            '{"attributes":{"POSITION":0},"mode":5}]}],'
            '"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},'
            '{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],'
            '"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],'
            '"buffers":[{%s"byteLength":%d}]}' % (uri, nbytes))


binbuf = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0) + struct.pack("<6H", 0, 1, 2, 0, 2, 3)
put("gltf", "datauri.gltf", gltf_doc('"uri":"data:application/octet-stream;base64,%s",'
                                     % base64.b64encode(binbuf).decode(), len(binbuf)))
js = gltf_doc("", len(binbuf)).encode()
js += b" " * (-len(js) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(binbuf)) + struct.pack("<I4s", len(js), b"JSON") \
    + js + struct.pack("<I4s", len(binbuf), b"BIN\0") + binbuf
put("gltf", "bin.glb", glb)

# ------------------------------------------------------------------ roundtrip
# dims-1 x3, type, m-1, flags, then per isovalue (u16 index, i8 offset), then voxels.
put("roundtrip", "u8_sphere", bytes([4, 4, 4, 0, 7, 0, 62, 0, 0]) + bytes(
    max(0, 200 - 20 * ((x - 2) ** 2 + (y - 2) ** 2 + (z - 2) ** 2)) for z in range(5) for y in range(5)
    for x in range(5)))
put("roundtrip", "f32_close_3iso", bytes([3, 2, 5, 6, 3, 5, 1, 0, 16, 7, 0, 240, 12, 0, 0])
    + struct.pack("<72f", *[((i * 7919) % 97) / 7.0 - 5 for i in range(72)]))
put("roundtrip", "i16_m16_raw_iso", bytes([2, 3, 3, 3, 15, 0, 0, 0, 0x80]) + struct.pack("<d", 0.5)
    + struct.pack("<48h", *[(-1) ** i * (i * 311 % 1000) for i in range(48)]))
put("roundtrip", "f64_nan_inf", bytes([1, 1, 2, 7, 4, 1, 0, 0, 0])
    + struct.pack("<12d", float("nan"), 1, float("inf"), -2, float("-inf"), 3, 0.5, float("nan"), 2, 1e300, -1e300, 0))


# ------------------------------------------------------------------ codec2
# Input of fuzz_codec2 (see fuzz_codec2.cpp): dims - 2 x3, flags (m - 1,
# origin_inside, raw_size[0] given, T given, negative determinant), u16 P,
# E - P, raw_size[0], T, len(stream 0), len(stream 1), then the streams.
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHARED = os.path.join(os.path.dirname(REPO), "shared", "data")


def codec2_input(dims, m, origin_inside, P, E, raw0, T, streams, give_raw0=False, give_T=False, negdet=False,
                 auto_counts=False, voxel_values=0, padded=0):
    flags = (m - 1) | (origin_inside << 4) | (give_raw0 << 5) | (give_T << 6) | (negdet << 7)
    hdr = bytes([dims[0] - 2 + (auto_counts << 7), dims[1] - 2 + (voxel_values << 7), dims[2] - 2 + (padded << 7), flags])
    hdr += struct.pack("<6H", P, E - P, raw0 if give_raw0 else 0, T if give_T else 0, len(streams[0]), len(streams[1]))
    return hdr + streams[0] + streams[1] + streams[2]


def isc_surfaces(data):
    """(dims, padded, [(m, codec, surface_flags, P, E, T, raw_size[0], streams)]) of an .isc file."""
    off, dims, padded, out = 16, None, 0, []
    while off + 12 <= len(data):
        L, = struct.unpack_from("<I", data, off)
        t = data[off + 4:off + 8]
        p = off + 8
        if t == b"GRID":
            dims = struct.unpack_from("<3I", data, p)
            padded = data[p + 13] & 1
        elif t == b"SURF":
            _, m, codec, fl, _, P, E, T = struct.unpack_from("<dBBBBIII", data, p)
            sizes = struct.unpack_from("<6I", data, p + 24)
            q, streams = p + 48, []
            for k in range(3):
                streams.append(data[q:q + sizes[2 * k + 1]])
                q += sizes[2 * k + 1]
            out.append((m, codec, fl, P, E, T, sizes[0], streams))
        off += 12 + L
    return dims, padded, out


def fits_codec2(dims, P, E, raw0, T):
    N = dims[0] * dims[1] * dims[2]
    return (all(2 <= d <= 40 for d in dims) and P <= min(N - 1, 4096) and P <= E <= 3 * P
            and raw0 < 65536 and T < 65536)


def put_codec2_from_isc(name, data, exact=False, auto_counts=False):
    """One fuzz_codec2 seed per codec-2 surface of `data` that fits the input format: with raw_size[0]
    and T found by the harness ("auto"), or as stored (`exact`, e.g. for invalid vectors); with
    `auto_counts`, P and E found by the harness too."""
    dims, padded, surfaces = isc_surfaces(data)
    n = 0
    for i, (m, codec, fl, P, E, T, raw0, streams) in enumerate(surfaces):
        if codec != 2 or not fits_codec2(dims, P, E, raw0, T):
            continue
        put("codec2", "%s%s_%d" % (name, "_auto" if auto_counts else "", i),
            codec2_input(dims, m, fl & 1, P, E, raw0, T, streams, exact, exact, auto_counts=auto_counts,
                         voxel_values=(fl >> 1) & 1, padded=padded))
        n += 1
    return n


for f in sorted(os.listdir(os.path.join(REPO, "conformance", "valid"))):
    if f.startswith("codec2_"):
        with open(os.path.join(REPO, "conformance", "valid", f), "rb") as fh:
            put_codec2_from_isc("valid_" + f[:-4], fh.read())
for f in sorted(os.listdir(os.path.join(REPO, "conformance", "invalid"))):
    if f.startswith("codec2_"):
        with open(os.path.join(REPO, "conformance", "invalid", f), "rb") as fh:
            put_codec2_from_isc("invalid_" + f[:-4], fh.read(), exact=True)
with open(os.path.join(REPO, "conformance", "valid", "codec2_example.isc"), "rb") as fh:
    _dims, _pad, _s = isc_surfaces(fh.read())
    m, _c, fl, P, E, T, raw0, st = _s[0]
    put("codec2", "example_exact", codec2_input(_dims, m, fl & 1, P, E, raw0, T, st, True, True))
    put("codec2", "example_negdet", codec2_input(_dims, m, fl & 1, P, E, raw0, T, st, negdet=True))
    put("codec2", "example_wrong_T", codec2_input(_dims, m, fl & 1, P, E, raw0, T + 1, st, give_T=True))
    put("codec2", "example_wrong_raw0", codec2_input(_dims, m, fl & 1, P, E, raw0 + 1, T, st, give_raw0=True))
    put("codec2", "empty", codec2_input(_dims, m, fl & 1, 0, 0, 0, 0, [b"", b"", b""]))
    put("codec2", "example_auto_counts", codec2_input(_dims, m, fl & 1, P, E, raw0, T, st, auto_counts=True))
with open(os.path.join(REPO, "conformance", "valid", "codec2_blob_m4.isc"), "rb") as fh:
    put_codec2_from_isc("valid_codec2_blob_m4", fh.read(), auto_counts=True)


def encode_with_cli(isc, volume, dims, vtype, isos, tbits, close=False):
    """Codec-2 .isc bytes of a raw volume (numpy array, x fastest), by the isc CLI."""
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        raw = os.path.join(tmp, "v.raw")
        volume.tofile(raw)
        out = os.path.join(tmp, "v.isc")
        cmd = [isc, "encode", raw, "-o", out, "-q", "--codec", "context", "--tbits", str(tbits),
               "--iso", ",".join(repr(float(v)) for v in isos),
               "--raw-dims", ",".join(str(d) for d in dims), "--raw-type", vtype]
        if close:
            cmd.append("--close")
        subprocess.run(cmd, check=True)
        with open(out, "rb") as fh:
            return fh.read()


def codec2_cli_seeds(isc):
    import numpy as np

    def field(nx, ny, nz, f):
        z, y, x = np.mgrid[0:nz, 0:ny, 0:nx].astype(np.float32)
        return f(x, y, z).astype(np.float32)

    vols = {
        "sphere": (field(14, 13, 12, lambda x, y, z: np.sqrt((x - 6.3) ** 2 + (y - 6.1) ** 2 + (z - 5.7) ** 2)),
                   [2.5, 5.2], False),
        "torus": (field(20, 20, 10, lambda x, y, z: np.sqrt((np.sqrt((x - 9.5) ** 2 + (y - 9.5) ** 2) - 6) ** 2
                                                            + (z - 4.5) ** 2)), [2.2], True),
        "gyroid": (field(24, 22, 20, lambda x, y, z: np.sin(x / 2) * np.cos(y / 2) + np.sin(y / 2) * np.cos(z / 2)
                         + np.sin(z / 2) * np.cos(x / 2)), [0.1], False),
        "noise": (np.random.default_rng(7).random((9, 10, 11), dtype=np.float32), [0.5], False),
        "plane_slab": (field(30, 6, 5, lambda x, y, z: 0.37 * x + 0.11 * y - 0.05 * z), [4.0], True),
    }
    for name, (v, isos, close) in vols.items():
        nz, ny, nx = v.shape
        for m in (1, 4, 8, 12, 16):
            data = encode_with_cli(isc, v, (nx, ny, nz), "f32", isos, m, close)
            put_codec2_from_isc("%s_m%d" % (name, m), data, auto_counts=m == 8)
    # Crops of real volumes (../shared/data; skipped when absent).
    fuel = os.path.join(SHARED, "fuel.nii.gz")
    if os.path.exists(fuel):
        b = gzip.open(fuel).read()
        v = np.frombuffer(b[352:], dtype=np.uint8).reshape(32, 33, 64)[:, :, 12:52]  # 40 x 33 x 32
        v = np.ascontiguousarray(v)
        data = encode_with_cli(isc, v, (40, 33, 32), "u8", [50, 150], 8)
        put_codec2_from_isc("real_fuel_crop", data)
        data = encode_with_cli(isc, np.ascontiguousarray(v[8:24, 8:26, 8:30]), (22, 18, 16), "u8", [10, 150], 5, True)
        put_codec2_from_isc("real_fuel_small_closed", data)
    scct = os.path.join(SHARED, "scct.nii")
    if os.path.exists(scct):
        with open(scct, "rb") as fh:
            b = fh.read()
        v = np.frombuffer(b[352:352 + 91 * 109 * 91], dtype=np.uint8).reshape(91, 109, 91)[::3, ::3, ::3]
        v = np.ascontiguousarray(v)  # 31 x 37 x 31
        nz, ny, nx = v.shape
        data = encode_with_cli(isc, v, (nx, ny, nz), "u8", [60, 200], 6)  # stored units (scl_slope 14.88)
        put_codec2_from_isc("real_scct_sub3", data)


def find_isc_cli():
    import sys
    if "--isc" in sys.argv:
        return sys.argv[sys.argv.index("--isc") + 1]
    for cand in ("build/bin/isc",):
        p = os.path.join(REPO, cand)
        if os.path.exists(p):
            return p
    return None


_isc = find_isc_cli()
if _isc:
    codec2_cli_seeds(_isc)
else:
    print("make_seeds.py: no isc CLI (--isc PATH or build/bin/isc): codec-2 seeds of encoded volumes skipped")


# ------------------------------------------------------------------ nifti_pair
# Input of fuzz_nifti_pair: flags (bit 0 upper-case names, bit 1 also read the
# .img path, bits 2-4 the kind of .img: 1 none, 2 FIFO, 3 folder, else a file),
# u16 header length, the .hdr, then the .img.
def pair_input(hdr, img, upper=False, via_img=False, kind=0):
    return bytes([int(upper) | (int(via_img) << 1) | (kind << 2)]) + struct.pack("<H", len(hdr)) + hdr + img


def ni1(single, vox_offset=0.0, big=False):
    """The .hdr of a pair made of the 348-byte header of single-file NIfTI bytes."""
    h = bytearray(single[:348])
    struct.pack_into(">f" if big else "<f", h, 108, vox_offset)
    h[344:348] = b"ni1\0"
    return bytes(h)


def pair_of(single, vox_offset=0, big=False, **kw):
    e = ">" if big else "<"
    data_at = int(struct.unpack_from(e + "f", single, 108)[0])
    return pair_input(ni1(single, float(vox_offset), big), b"\xa5" * vox_offset + single[data_at:], **kw)


n = 4 * 3 * 2
u8 = nifti((4, 3, 2), 2, 8, ramp(n, 1))
put("nifti_pair", "u8", pair_of(u8))
put("nifti_pair", "u8_upper", pair_of(u8, upper=True))
put("nifti_pair", "u8_offset16_via_img", pair_of(u8, 16, via_img=True))
put("nifti_pair", "u8_hdr352", pair_input(ni1(u8) + b"\0\0\0\0", ramp(n, 1)))
put("nifti_pair", "u8_img_missing", pair_of(u8, kind=1))
put("nifti_pair", "u8_img_fifo", pair_of(u8, kind=2))
put("nifti_pair", "u8_img_folder", pair_of(u8, kind=3))
put("nifti_pair", "u8_img_short", pair_input(ni1(u8), ramp(n - 1, 1)))
put("nifti_pair", "i16_big_qform", pair_of(nifti((4, 3, 2), 4, 16, ramp(n, 2), big=True, qform=True, sform=False),
                                           big=True))
put("nifti_pair", "f32_scaled", pair_of(nifti((4, 3, 2), 16, 32, struct.pack("<24f", *[i * 0.5 - 3 for i in range(n)]),
                                              slope=2.0, inter=1.0), 4))
put("nifti_pair", "f64_4d", pair_of(nifti((3, 2, 2, 1), 64, 64, struct.pack("<12d", *range(12)), ndim=4)))
put("nifti_pair", "u16_u32_i8", pair_of(nifti((2, 2, 2), 512, 16, ramp(8, 2))) )
put("nifti_pair", "single_in_hdr", pair_input(u8, b""))  # "n+1" in a .hdr: a single file
put("nifti_pair", "gz_hdr", pair_input(gzip.compress(ni1(u8), mtime=0), ramp(n, 1)))
put("nifti_pair", "img_is_nrrd_via_img", pair_input(ni1(u8), b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                                                   b"encoding: raw\n\n" + ramp(8, 1), via_img=True))
put("nifti_pair", "img_is_nii_via_img", pair_input(ni1(u8), u8, via_img=True))


def nifti_crop(single, box):
    """Single-file NIfTI bytes of a crop (x0, x1, y0, y1, z0, z1) of an uncompressed u8 3-D file."""
    import numpy as np
    nx, ny, nz = struct.unpack_from("<3h", single, 42)
    off = int(struct.unpack_from("<f", single, 108)[0])
    v = np.frombuffer(single[off:off + nx * ny * nz], dtype=np.uint8).reshape(nz, ny, nx)
    x0, x1, y0, y1, z0, z1 = box
    c = np.ascontiguousarray(v[z0:z1, y0:y1, x0:x1])
    h = bytearray(single[:352])
    struct.pack_into("<3h", h, 42, x1 - x0, y1 - y0, z1 - z0)
    struct.pack_into("<f", h, 108, 352.0)
    return bytes(h) + c.tobytes()


if os.path.exists(os.path.join(SHARED, "fuel.nii.gz")):
    fuel = gzip.open(os.path.join(SHARED, "fuel.nii.gz")).read()
    put("nifti_pair", "real_fuel_crop", pair_of(nifti_crop(fuel, (20, 44, 6, 26, 8, 24))))
if os.path.exists(os.path.join(SHARED, "scct.nii")):
    with open(os.path.join(SHARED, "scct.nii"), "rb") as fh:
        scct = fh.read()
    put("nifti_pair", "real_scct_crop", pair_of(nifti_crop(scct, (30, 54, 40, 64, 30, 50)), 8, upper=True))


# ------------------------------------------------------------------ detached
# Input of fuzz_detached: flags (bit 0 MetaImage, else NRRD; bit 1 the other
# header name: .nrrd / .mha; bits 2-4 the kind of input.raw as above), u16
# header length, the header text, then input.raw.
def detached_input(header, data, meta=False, alt=False, kind=0):
    if isinstance(header, str):
        header = header.encode()
    return bytes([int(meta) | (int(alt) << 1) | (kind << 2)]) + struct.pack("<H", len(header)) + header + data


nh = "NRRD0004\n# fuzz seed\ntype: %s\ndimension: 3\nsizes: 4 3 2\nencoding: %s\n%s"
put("detached", "nrrd_raw", detached_input(nh % ("uint8", "raw", "space: lps\nspace directions: (1,0,0) (0,1.5,0) "
                                                 "(0,0,2)\nspace origin: (1,2,3)\ndata file: input.raw\n"), ramp(n, 1)))
put("detached", "nrrd_gzip", detached_input(nh % ("short", "gzip", "endian: big\ndata file: input.raw\n"),
                                            gzip.compress(ramp(n, 2), mtime=0)))
put("detached", "nrrd_gz_byteskip", detached_input(nh % ("float", "gz", "endian: little\nbyte skip: 8\n"
                                                         "data file: ./input.raw\n"),
                                                   gzip.compress(b"skipme!!" + ramp(n, 4), mtime=0)))
put("detached", "nrrd_datafile_lineskip", detached_input(nh % ("double", "raw", "endian: little\nline skip: 2\n"
                                                               "datafile: input.raw\n\n"),
                                                         b"line one\nline two\n" + ramp(n, 8)))
put("detached", "nrrd_byteskip_end", detached_input(nh % ("uint16", "raw", "endian: little\nbyte skip: -1\n"
                                                          "data file: input.raw\n"), b"junk" + ramp(n, 2)))
put("detached", "nrrd_attached_plus_datafile", detached_input(nh % ("uint8", "raw", "data file: input.raw\n\n")
                                                              + "attached bytes are ignored", ramp(n, 1), alt=True))
put("detached", "nrrd_missing", detached_input(nh % ("uint8", "raw", "data file: nonexistent.raw\n"), ramp(n, 1)))
put("detached", "nrrd_companion_missing", detached_input(nh % ("uint8", "raw", "data file: input.raw\n"), b"", kind=1))
put("detached", "nrrd_companion_fifo", detached_input(nh % ("uint8", "raw", "data file: input.raw\n"), b"", kind=2))
put("detached", "nrrd_companion_folder", detached_input(nh % ("uint8", "raw", "data file: input.raw\n"), b"", kind=3))
put("detached", "nrrd_abs_passwd", detached_input("NRRD0005\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                                  "data file: /etc/passwd\n", b""))
put("detached", "nrrd_dotdot_passwd", detached_input("NRRD0005\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                                                     "encoding: raw\ndata file: ../../../../../../etc/passwd\n", b""))
put("detached", "nrrd_dev_zero", detached_input(nh % ("uint8", "raw", "data file: /dev/zero\n"), b""))
put("detached", "nrrd_abs_folder", detached_input(nh % ("uint8", "raw", "data file: /\n"), b""))
put("detached", "nrrd_self", detached_input(nh % ("uint8", "raw", "byte skip: -1\ndata file: input.nhdr\n"), b""))
put("detached", "nrrd_list", detached_input(nh % ("uint8", "raw", "data file: LIST\ninput.raw\ninput.raw\n"),
                                            ramp(n, 1)))
put("detached", "nrrd_list_subdim", detached_input(nh % ("uint8", "raw", "data file: LIST 2\ninput.raw\n"), ramp(n, 1)))
put("detached", "nrrd_format_list", detached_input(nh % ("uint8", "raw", "data file: input%d.raw 0 1 1 2\n"),
                                                   ramp(n, 1)))
put("detached", "nrrd_space_in_name", detached_input(nh % ("uint8", "raw", "data file: input raw\n"), ramp(n, 1)))
put("detached", "nrrd_4d", detached_input("NRRD0005\ntype: unsigned short\ndimension: 4\nsizes: 1 4 3 2\n"
                                          "encoding: raw\nendian: little\ndata file: input.raw\n", ramp(n, 2)))


def mhd(etype, datafile, extra=""):
    return ("ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementType = %s\n%sElementDataFile = %s\n"
            % (etype, extra, datafile))


comp = zlib.compress(ramp(n, 4))
put("detached", "mhd_raw", detached_input(mhd("MET_UCHAR", "input.raw", "ElementSpacing = 1 1.5 2\nOffset = 1 2 3\n"),
                                          ramp(n, 1), meta=True))
put("detached", "mhd_msb", detached_input(mhd("MET_SHORT", "input.raw", "BinaryData = True\nBinaryDataByteOrderMSB = True\n"
                                                                        "TransformMatrix = 0 1 0 1 0 0 0 0 1\n"),
                                          ramp(n, 2), meta=True))
put("detached", "mhd_zlib", detached_input(mhd("MET_FLOAT", "input.raw", "CompressedData = True\nCompressedDataSize = %d\n"
                                                                         % len(comp)), comp, meta=True))
put("detached", "mhd_gzip_nosize", detached_input(mhd("MET_USHORT", "input.raw", "CompressedData = True\n"),
                                                  gzip.compress(ramp(n, 2), mtime=0), meta=True))
put("detached", "mhd_headersize", detached_input(mhd("MET_DOUBLE", "input.raw", "HeaderSize = 5\n"),
                                                 b"\0" * 5 + ramp(n, 8), meta=True))
put("detached", "mhd_headersize_end", detached_input(mhd("MET_INT", "input.raw", "HeaderSize = -1\n"),
                                                     b"junk" + ramp(n, 4), meta=True))
put("detached", "mhd_zlib_headersize_end", detached_input(mhd("MET_FLOAT", "input.raw", "CompressedData = True\n"
                                                              "CompressedDataSize = %d\nHeaderSize = -1\n" % len(comp)),
                                                          b"junk" + comp, meta=True))
put("detached", "mhd_local", detached_input(mhd("MET_CHAR", "LOCAL") + "x" * n, b"", meta=True))
put("detached", "mha_detached", detached_input(mhd("MET_UINT", "input.raw"), ramp(n, 4), meta=True, alt=True))
put("detached", "mhd_missing", detached_input(mhd("MET_UCHAR", "nonexistent.raw"), b"", meta=True))
put("detached", "mhd_companion_missing", detached_input(mhd("MET_UCHAR", "input.raw"), b"", meta=True, kind=1))
put("detached", "mhd_companion_fifo", detached_input(mhd("MET_UCHAR", "input.raw"), b"", meta=True, kind=2))
put("detached", "mhd_companion_folder", detached_input(mhd("MET_UCHAR", "input.raw"), b"", meta=True, kind=3))
put("detached", "mhd_abs_passwd", detached_input(mhd("MET_UCHAR", "/etc/passwd"), b"", meta=True))
put("detached", "mhd_dev_zero", detached_input(mhd("MET_UCHAR", "/dev/zero"), b"", meta=True))
put("detached", "mhd_self", detached_input(mhd("MET_UCHAR", "input.mhd", "HeaderSize = -1\n"), b"", meta=True))
put("detached", "mhd_list", detached_input(mhd("MET_UCHAR", "LIST") + "input.raw\ninput.raw\n", ramp(n, 1), meta=True))
put("detached", "mhd_format_list", detached_input(mhd("MET_UCHAR", "input%03d.raw 1 2 1"), ramp(n, 1), meta=True))
put("detached", "mhd_space_in_name", detached_input(mhd("MET_UCHAR", "input raw"), ramp(n, 1), meta=True))

# ------------------------------------------------------------------ dicom
# Two files of a series written by pydicom (tests/converters/make_dicom_series.py),
# in the TwoFiles layout of fuzz_dicom.cpp; skipped when /usr/bin/python3 has no
# pydicom. Fixed UIDs: the same bytes on every run.

# ------------------------------------------------------------------ transcode
# Mode 0 (byte 0 even): a small u8 volume whose decoded mesh the transcoder
# must re-code exactly: dims - 2, m - 1, the isovalue as a voxel index (u16)
# and an offset / 32, then the voxels (fuzz_transcode.cpp: m = byte % 15 + 1).
def transcode_volume(dims, m, field, iso_target):
    nx, ny, nz = dims
    vox = bytes(max(0, min(255, int(round(field(x, y, z))))) for z in range(nz) for y in range(ny) for x in range(nx))
    index = min(range(len(vox)), key=lambda i: abs(vox[i] - iso_target))
    offset = 16  # isovalue = that voxel's value + 0.5: no voxel equals it
    head = bytes([0, nx - 2, ny - 2, nz - 2, (m - 1) % 15, index & 0xFF, index >> 8, offset & 0xFF])
    return head + vox


put("transcode", "sphere_7_m4", transcode_volume((7, 7, 7), 4,
    lambda x, y, z: 220 - 45 * ((x - 3) ** 2 + (y - 3) ** 2 + (z - 3) ** 2) ** 0.5, 110))
put("transcode", "two_blobs_9x6x5_m8", transcode_volume((9, 6, 5), 8,
    lambda x, y, z: 255 * max(2.7 ** -(((x - 2) ** 2 + (y - 2) ** 2 + (z - 2) ** 2) / 3),
                              2.7 ** -(((x - 6) ** 2 + (y - 3) ** 2 + (z - 2) ** 2) / 3)), 120))
put("transcode", "noise_6_m3", bytes([0, 4, 4, 4, 2, 0, 0, 16]) + ramp(216, 1))
put("transcode", "slab_12x3x4_m15", transcode_volume((12, 3, 4), 15, lambda x, y, z: 20 * x + 7 * y - 5 * z, 100))

# Mode 1 (byte 0 odd): OBJ text. A marching-cubes octahedron around one inside
# grid point, and two small meshes of real volumes by VTK and scikit-image.
put("transcode", "octahedron.obj", b"\x01" + b"""v 1.5 1 1
v 0.5 1 1
v 1 1.5 1
v 1 0.5 1
v 1 1 1.5
v 1 1 0.5
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
""")
FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "converters", "mc_fixtures")
for fixture in ("fuel_ski_iso150_nodegen.obj", "fuel_cf_iso150.obj"):
    with open(os.path.join(FIXTURES, fixture), "rb") as f:
        put("transcode", fixture, b"\x01" + f.read())

def dicom_seeds():
    import shutil
    import subprocess
    import tempfile
    try:
        import numpy  # noqa: F401
        import pydicom  # noqa: F401
    except ImportError:
        print("dicom seeds skipped: no pydicom/numpy")
        return
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "converters", "make_dicom_series.py")
    cases = [("explicit_u8", "uint8", 1, "--syntax explicit"),
             ("implicit_i16", "int16", 2, "--syntax implicit --slope 2 --intercept -1024"),
             ("big_u16", "uint16", 2, "--syntax big --orientation 0,1,0,0,0,-1 --spacing 0.5,0.7,2"),
             ("bits12", "int16", 2, "--bits-stored 12 --garbage-high-bits --step 0,0.2,1.5"),
             ("jpegls", "uint8", 1, "--compressed"),
             ("multiframe_i16", "int16", 2, "--multiframe --slope 0.5 --intercept -1024"),
             ("multiframe_implicit", "uint8", 1, "--multiframe --syntax implicit"),
             ("rle_i16", "int16", 2, "--syntax rle --bits-stored 12 --garbage-high-bits"),
             ("rle_u8", "uint8", 1, "--syntax rle"),
             ("multiframe_rle", "uint16", 2, "--multiframe --syntax rle")]
    with tempfile.TemporaryDirectory() as tmp:
        def series(name, dims, dtype, size, opts):
            """A series of 2 slices by make_dicom_series.py: its folder and sorted file names."""
            raw = os.path.join(tmp, name + ".raw")
            with open(raw, "wb") as f:
                f.write(ramp(dims[0] * dims[1] * 2, size))
            out = os.path.join(tmp, name)
            subprocess.run(["/usr/bin/python3", script, raw, out, "--dims", "%d,%d,2" % dims, "--dtype", dtype,
                            "--uid", "1.2.826.0.1.3680043.10.1234." + str(len(name))] + opts.split(), check=True)
            return out, sorted(os.listdir(out))

        def put_pair(seed, a, b):
            """A dicom seed: a mode byte, the first file's length, the files."""
            put("dicom", seed, bytes([0]) + struct.pack("<H", len(a)) + a + b)

        def compressed(name, tag, argv, out, files):
            """The first two files of a series through an encoder, as one seed."""
            coded = []
            for fname in files[:2]:
                dst = os.path.join(tmp, name + "_" + tag + "_" + fname)
                subprocess.run(argv + [os.path.join(out, fname), dst], check=True)
                coded.append(open(dst, "rb").read())
            return coded[0], coded[1] if len(coded) > 1 else b""

        for name, dtype, size, opts in cases:
            out, files = series(name, (8, 6), dtype, size, opts)
            a = open(os.path.join(out, files[0]), "rb").read()
            b = open(os.path.join(out, files[1]), "rb").read() if len(files) > 1 else b""  # multi-frame: one file
            put_pair(name, a, b)
            # The same files compressed by DCMTK's and GDCM's encoders (Debian
            # dcmtk, libgdcm-tools), when they are here: lossless JPEG, JPEG-LS
            # and JPEG 2000.
            if name in ("explicit_u8", "bits12", "multiframe_i16"):
                # (GDCM's JPEG 2000 encoder aborts on images this small: its seeds
                # are 32 x 32, below.)
                encoders = (("jpeg_sv1", ["dcmcjpeg", "+e1"]), ("jpeg_sv6", ["dcmcjpeg", "+el", "+sv", "6"]),
                            ("jls", ["dcmcjpls"]))
                for tag, argv in encoders:
                    if shutil.which(argv[0]):
                        put_pair(tag + "_" + name, *compressed(name, tag, argv, out, files))
        # JPEG 2000 by GDCM's encoder: two 32 x 32 slices of 8 and of 12-in-16 bits.
        if shutil.which("gdcmconv"):
            for name, dtype, size, opts in (("j2k_u8", "uint8", 1, ""), ("j2k_bits12", "int16", 2, "--bits-stored 12")):
                out, files = series(name, (32, 32), dtype, size, opts)
                put_pair(name, *compressed(name, "j2k", ["gdcmconv", "--j2k"], out, files))

dicom_seeds()

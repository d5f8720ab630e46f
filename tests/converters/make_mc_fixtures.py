#!/usr/bin/python3
"""Generates tests/converters/mc_fixtures/: real marching-cubes meshes written by third-party tools.

The meshes are made from real volumes of ../shared/data by VTK (vtkMarchingCubes, vtkFlyingEdges3D,
vtkContourFilter) and scikit-image (measure.marching_cubes), and written by VTK's own writers
(vtkOBJWriter, vtkSTLWriter, vtkPolyDataWriter, vtkPLYWriter, vtkVRMLExporter, vtkGLTFExporter) or, for
scikit-image, as OBJ
with 9 significant
digits. fixtures.json records, per mesh, the source volume, the crop, the isovalue, the grid
(origin, spacing, dims of the volume the mesh was made from), the generator's inside rule and the
counts the generator reported. tests/converters/test_transcode.cpp transcodes each mesh and
compares it with libisc's own encoder on the same volume.

Run with Debian's interpreter, which has numpy, VTK and scikit-image:
    apt-get install -y python3-vtk9 python3-skimage
    /usr/bin/python3 tests/converters/make_mc_fixtures.py            # regenerate the fixtures
    /usr/bin/python3 tests/converters/make_mc_fixtures.py --measure /usr/share/mricron/templates/ch2.nii.gz 30 OUT.obj
The second form writes one vtkMarchingCubes OBJ of a whole volume (not a fixture) and prints its
counts; it is how the ch2 numbers of the transcode report were measured.

Volumes are read here with gzip + struct (NIfTI-1) or VTK's vtkXMLImageDataReader (VTI), in index
order x fastest, and given to VTK as vtkImageData with the volume's axis-aligned origin and spacing.
scikit-image gets the array indexed [x, y, z] so that its vertices come out as (x, y, z), scaled by
`spacing` and shifted by the origin here.
"""
import argparse
import gzip
import json
import os
import struct
import sys

import numpy as np
import skimage
import skimage.measure
import vtk
from vtk.util import numpy_support

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data"))
OUT = os.path.join(HERE, "mc_fixtures")

NIFTI_TYPES = {2: np.uint8, 4: np.int16, 8: np.int32, 16: np.float32, 64: np.float64, 256: np.int8, 512: np.uint16}


def read_nifti(path):
    """NIfTI-1 (.nii or .nii.gz) -> (array [z][y][x], origin, spacing). Needs an axis-aligned sform/qform
    with positive diagonal, or none (then origin 0, spacing pixdim)."""
    raw = open(path, "rb").read()
    if raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    if struct.unpack("<i", raw[:4])[0] != 348:
        raise SystemExit(path + ": not a little-endian NIfTI-1 file")
    dim = struct.unpack("<8h", raw[40:56])
    datatype = struct.unpack("<h", raw[70:72])[0]
    pixdim = struct.unpack("<8f", raw[76:108])
    vox_offset = int(struct.unpack("<f", raw[108:112])[0])
    sform_code = struct.unpack("<h", raw[254:256])[0]
    srow = [struct.unpack("<4f", raw[280 + 16 * r:296 + 16 * r]) for r in range(3)]
    nx, ny, nz = dim[1:4]
    a = np.frombuffer(raw, dtype=NIFTI_TYPES[datatype], count=nx * ny * nz, offset=vox_offset).reshape(nz, ny, nx)
    if sform_code > 0:
        off_diag = [srow[r][c] for r in range(3) for c in range(3) if r != c]
        diag = [srow[r][r] for r in range(3)]
        if any(v != 0 for v in off_diag) or any(v <= 0 for v in diag):
            raise SystemExit(path + ": sform is not axis-aligned with positive spacing")
        # float32 header fields, widened exactly to binary64 like libisc's reader does.
        return a, [float(srow[r][3]) for r in range(3)], [float(d) for d in diag]
    return a, [0.0, 0.0, 0.0], [float(pixdim[1]), float(pixdim[2]), float(pixdim[3])]


def read_vti(path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    im = r.GetOutput()
    nx, ny, nz = im.GetDimensions()
    a = numpy_support.vtk_to_numpy(im.GetPointData().GetScalars()).reshape(nz, ny, nx)
    return a, list(im.GetOrigin()), list(im.GetSpacing())


def read_volume(path):
    return read_vti(path) if path.endswith(".vti") else read_nifti(path)


def to_image(a, origin, spacing):
    im = vtk.vtkImageData()
    nz, ny, nx = a.shape
    im.SetDimensions(nx, ny, nz)
    im.SetOrigin(*origin)
    im.SetSpacing(*spacing)
    im.GetPointData().SetScalars(numpy_support.numpy_to_vtk(np.ascontiguousarray(a).ravel(), deep=True))
    return im


def vtk_contour(kind, im, iso):
    f = {"vtkMarchingCubes": vtk.vtkMarchingCubes, "vtkFlyingEdges3D": vtk.vtkFlyingEdges3D,
         "vtkContourFilter": vtk.vtkContourFilter}[kind]()
    f.SetInputData(im)
    f.SetValue(0, iso)
    for off in ("ComputeNormalsOff", "ComputeGradientsOff", "ComputeScalarsOff"):
        if hasattr(f, off):
            getattr(f, off)()
    f.Update()
    pd = f.GetOutput()
    return pd, {"points": pd.GetNumberOfPoints(), "triangles": pd.GetNumberOfPolys(), "strips": pd.GetNumberOfStrips()}


def write_vtk(pd, writer, path):
    if writer.startswith("vtkPolyDataWriter"):
        # "vtkPolyDataWriter": BINARY, VTK 9's version 5.1 (OFFSETS + CONNECTIVITY), as 3D Slicer's
        # model export; "vtkPolyDataWriter-strips-4.2-ascii": the triangles joined into strips by
        # vtkStripper, ASCII, the version 4.2 cell layout (a count before each cell).
        w = vtk.vtkPolyDataWriter()
        if writer == "vtkPolyDataWriter":
            w.SetFileTypeToBinary()
        else:
            s = vtk.vtkStripper()
            s.SetInputData(pd)
            s.Update()
            pd = s.GetOutput()
            w.SetFileTypeToASCII()
            w.SetFileVersion(42)
        w.SetInputData(pd)
        w.SetFileName(path)
        w.Write()
        return
    if writer == "vtkPLYWriter-big-endian":
        w = vtk.vtkPLYWriter()
        w.SetFileTypeToBinary()
        w.SetDataByteOrderToBigEndian()
        w.SetInputData(pd)
        w.SetFileName(path)
        w.Write()
        return
    if writer in ("vtkOBJWriter", "vtkSTLWriter"):
        w = vtk.vtkOBJWriter() if writer == "vtkOBJWriter" else vtk.vtkSTLWriter()
        if writer == "vtkSTLWriter":
            w.SetFileTypeToBinary()  # what 3D Slicer's STL export writes
        w.SetInputData(pd)
        w.SetFileName(path)
        w.Write()
        return
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(pd)
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    ren = vtk.vtkRenderer()
    ren.AddActor(actor)
    rw = vtk.vtkRenderWindow()  # never rendered: the exporters only walk the actors
    rw.SetOffScreenRendering(1)
    rw.AddRenderer(ren)
    if writer == "vtkVRMLExporter":
        ex = vtk.vtkVRMLExporter()
    elif writer == "vtkGLTFExporter":
        ex = vtk.vtkGLTFExporter()
        ex.InlineDataOn()  # one self-contained .gltf with base64 data URIs
    else:
        raise SystemExit("unknown writer " + writer)
    ex.SetRenderWindow(rw)
    ex.SetFileName(path)
    ex.Write()


def skimage_obj(a, origin, spacing, iso, path, allow_degenerate):
    vol = np.ascontiguousarray(a.transpose(2, 1, 0)).astype(np.float64)  # [x][y][z]
    verts, faces, _, _ = skimage.measure.marching_cubes(vol, iso, spacing=tuple(spacing),
                                                        allow_degenerate=allow_degenerate)
    with open(path, "w") as f:
        f.write("# scikit-image %s measure.marching_cubes(level=%g, allow_degenerate=%s)\n"
                % (skimage.__version__, iso, allow_degenerate))
        for v in verts.astype(np.float64):
            f.write("v %.9g %.9g %.9g\n" % (v[0] + origin[0], v[1] + origin[1], v[2] + origin[2]))
        for t in faces:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))
    return {"points": int(len(verts)), "triangles": int(len(faces))}


def crossed_edges(a, iso, strict):
    ins = (a > iso) if strict else (a >= iso)
    return int(sum((np.diff(ins.astype(np.int8), axis=k) != 0).sum() for k in range(3)))


# name, volume, crop lo (x,y,z) or None, crop hi, isovalue, generator, writer
FIXTURES = [
    ("fuel_mc_iso50.obj", "fuel.nii.gz", None, None, 50, "vtkMarchingCubes", "vtkOBJWriter"),
    ("fuel_mc_iso50.wrl", "fuel.nii.gz", None, None, 50, "vtkMarchingCubes", "vtkVRMLExporter"),
    ("fuel_mc_iso10.gltf", "fuel.nii.gz", None, None, 10, "vtkMarchingCubes", "vtkGLTFExporter"),
    ("fuel_mc_iso150.obj", "fuel.nii.gz", None, None, 150, "vtkMarchingCubes", "vtkOBJWriter"),
    ("fuel_fe_iso50.gltf", "fuel.nii.gz", None, None, 50, "vtkFlyingEdges3D", "vtkGLTFExporter"),
    ("fuel_fe_iso150.wrl", "fuel.nii.gz", None, None, 150, "vtkFlyingEdges3D", "vtkVRMLExporter"),
    ("fuel_cf_iso150.obj", "fuel.nii.gz", None, None, 150, "vtkContourFilter", "vtkOBJWriter"),
    ("fuel_mc_iso150.stl", "fuel.nii.gz", None, None, 150, "vtkMarchingCubes", "vtkSTLWriter"),
    ("fuel_fe_iso50.vtk", "fuel.nii.gz", None, None, 50, "vtkFlyingEdges3D", "vtkPolyDataWriter"),
    ("fuel_mc_iso150_strips.vtk", "fuel.nii.gz", None, None, 150, "vtkMarchingCubes",
     "vtkPolyDataWriter-strips-4.2-ascii"),
    ("fuel_fe_iso150.ply", "fuel.nii.gz", None, None, 150, "vtkFlyingEdges3D", "vtkPLYWriter-big-endian"),
    ("fuel_ski_iso50.obj", "fuel.nii.gz", None, None, 50, "skimage", "obj9"),
    ("fuel_ski_iso150_nodegen.obj", "fuel.nii.gz", None, None, 150, "skimage-nodegen", "obj9"),
    ("headsq_mc_iso500.obj", "headsq.vti", (0, 0, 0), (32, 32, 40), 500, "vtkMarchingCubes", "vtkOBJWriter"),
    ("headsq_fe_iso500.gltf", "headsq.vti", (0, 0, 0), (32, 32, 40), 500, "vtkFlyingEdges3D", "vtkGLTFExporter"),
    ("headsq_ski_iso500.obj", "headsq.vti", (0, 0, 0), (32, 32, 40), 500, "skimage", "obj9"),
]


def make_fixtures():
    os.makedirs(OUT, exist_ok=True)
    vols = {}
    entries = []
    for name, vname, lo, hi, iso, gen, writer in FIXTURES:
        if vname not in vols:
            vols[vname] = read_volume(os.path.join(DATA, vname))
        a, origin, spacing = vols[vname]
        if lo is not None:
            a = a[lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]]
            origin = [origin[r] + lo[r] * spacing[r] for r in range(3)]
        path = os.path.join(OUT, name)
        if gen.startswith("skimage"):
            counts = skimage_obj(a, origin, spacing, iso, path, allow_degenerate=(gen == "skimage"))
            inside_rule = ">"  # measured: skimage puts v == level with the lower side
            normals = "toward higher values (gradient_direction='descent')"
            tool = "scikit-image " + skimage.__version__
        else:
            pd, counts = vtk_contour(gen, to_image(a, origin, spacing), iso)
            write_vtk(pd, writer, path)
            inside_rule = ">="
            normals = "toward lower values"
            tool = "VTK " + vtk.vtkVersion.GetVTKVersion()
        nz, ny, nx = a.shape
        entries.append({
            "file": name, "volume": vname, "crop_lo": list(lo) if lo else [0, 0, 0],
            "crop_hi": list(hi) if hi else [nx, ny, nz], "dims": [nx, ny, nz],
            "origin": origin, "spacing": spacing, "isovalue": iso, "generator": gen, "writer": writer,
            "tool": tool, "inside_rule": inside_rule, "normals": normals, "reported": counts,
            "crossed_edges": crossed_edges(a, iso, strict=(inside_rule == ">")),
            "bytes": os.path.getsize(path),
        })
        print("%-30s %6d points %6d triangles, crossed edges %6d, %7d bytes" % (
            name, counts["points"], counts["triangles"], entries[-1]["crossed_edges"], entries[-1]["bytes"]))
    with open(os.path.join(OUT, "fixtures.json"), "w") as f:
        json.dump({"generated_by": "tests/converters/make_mc_fixtures.py", "fixtures": entries}, f, indent=1)
        f.write("\n")
    total = sum(os.path.getsize(os.path.join(OUT, n)) for n in os.listdir(OUT))
    print("total %d bytes" % total)
    if total >= 2 * 1024 * 1024:
        raise SystemExit("fixtures exceed 2 MB")


def measure(path, iso, out):
    a, origin, spacing = read_volume(path)
    pd, counts = vtk_contour("vtkMarchingCubes", to_image(a, origin, spacing), iso)
    write_vtk(pd, "vtkOBJWriter", out)
    nz, ny, nx = a.shape
    print(json.dumps({"volume": path, "dims": [nx, ny, nz], "origin": origin, "spacing": spacing, "isovalue": iso,
                      "reported": counts, "crossed_edges": crossed_edges(a, iso, strict=False),
                      "points_equal_to_isovalue": int((a == iso).sum()), "obj": out}))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--measure", nargs=3, metavar=("VOLUME", "ISO", "OUT_OBJ"))
    args = ap.parse_args()
    if args.measure:
        measure(args.measure[0], float(args.measure[1]), args.measure[2])
    else:
        make_fixtures()

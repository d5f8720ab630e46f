#!/usr/bin/python3
"""Generates tests/cli/vtk_fixtures/: legacy VTK files written by VTK itself.

VTK (python3-vtk9) is a 300 MB install, too large for CI, so its output is kept
here as small files, like tests/converters/mc_fixtures. Each file exercises
what VTK's legacy writers put around the scalars (teem, the check's other
writer, writes plain STRUCTURED_POINTS only):
- dataset FIELD data, CELL_DATA (vtkIdType, int) before the POINT_DATA;
- METADATA blocks (component names), VECTORS, string and bit arrays;
- FIELD data holding the volume when no array is the active scalars (after
  cell bits, VECTORS, a 3-component array and strings of each length prefix:
  a 64-bit integer array, which the reader narrows);
- a bit array as the scalars (a mask);
- vtkRectilinearGridWriter with equally spaced coordinates;
each as BINARY (big-endian) and ASCII, in VTK 9's "Version 5.1" files.

fixtures.json records, per file, what VTK's own reader reads back from it:
dims, origin, spacing, the array's name and VTK type, its values in index order
(x fastest), and an isovalue. tests/cli/check_vtk.py compares libisc's reader
with that.

Run with Debian's interpreter, which has numpy and VTK:
    apt-get install -y python3-vtk9
    /usr/bin/python3 tests/cli/make_vtk_fixtures.py
"""
import json
import os

import numpy as np
import vtk
from vtk.util import numpy_support

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "vtk_fixtures")


def field(dims, centre, scale):
    """A smooth blob sampled on the grid, in index order x fastest."""
    k, j, i = np.meshgrid(*(np.arange(n, dtype=np.float64) for n in dims[::-1]), indexing="ij")
    r2 = ((i - centre[0]) / scale[0]) ** 2 + ((j - centre[1]) / scale[1]) ** 2 + ((k - centre[2]) / scale[2]) ** 2
    return (100.0 * np.exp(-r2) + 7.0 * np.sin(0.7 * i) * np.cos(0.5 * j)).ravel()


def named(arr, name):
    arr.SetName(name)
    return arr


def image(dims, origin, spacing):
    img = vtk.vtkImageData()
    img.SetDimensions(*dims)
    img.SetOrigin(*origin)
    img.SetSpacing(*spacing)
    return img


def add_extras(ds, npts, ncells):
    """What VTK writes around the scalars: dataset fields, cell data, vectors, strings, bits."""
    t = vtk.vtkDoubleArray()
    t.InsertNextValue(0.25)
    ds.GetFieldData().AddArray(named(t, "TIME"))
    ids = vtk.vtkIdTypeArray()
    for c in range(ncells):
        ids.InsertNextValue(c * 3)
    ds.GetCellData().AddArray(named(ids, "cell_ids"))
    cs = numpy_support.numpy_to_vtk(np.arange(ncells, dtype=np.int32) - 5)
    ds.GetCellData().SetScalars(named(cs, "cell_label"))
    vec = numpy_support.numpy_to_vtk(np.arange(3 * npts, dtype=np.float32).reshape(npts, 3) * 0.5)
    ds.GetPointData().SetVectors(named(vec, "velocity"))
    s = vtk.vtkStringArray()
    for p in range(npts):
        s.InsertNextValue("point %d" % p if p % 7 else "")
    ds.GetPointData().AddArray(named(s, "labels"))
    b = vtk.vtkBitArray()
    for p in range(npts):
        b.InsertNextValue(p % 3 == 0)
    ds.GetPointData().AddArray(named(b, "flags"))


def write(ds, name, binary, rectilinear=False):
    w = vtk.vtkRectilinearGridWriter() if rectilinear else vtk.vtkStructuredPointsWriter()
    w.SetInputData(ds)
    w.SetFileName(os.path.join(OUT, name))
    w.SetFileType(vtk.VTK_BINARY if binary else vtk.VTK_ASCII)
    w.SetHeader("libisc fixture " + name)
    assert w.Write() == 1, name


def read_back(name, rectilinear, array):
    r = vtk.vtkRectilinearGridReader() if rectilinear else vtk.vtkStructuredPointsReader()
    r.SetFileName(os.path.join(OUT, name))
    r.ReadAllScalarsOn()
    r.ReadAllFieldsOn()
    r.Update()
    ds = r.GetOutput()
    dims = list(ds.GetDimensions())
    if rectilinear:
        coords = [numpy_support.vtk_to_numpy(c) for c in
                  (ds.GetXCoordinates(), ds.GetYCoordinates(), ds.GetZCoordinates())]
        origin = [float(c[0]) for c in coords]
        spacing = [float(c[1] - c[0]) for c in coords]
    else:
        origin, spacing = list(ds.GetOrigin()), list(ds.GetSpacing())
    a = ds.GetPointData().GetAbstractArray(array)
    assert a is not None, (name, array)
    if isinstance(a, vtk.vtkBitArray):
        values = [int(a.GetValue(p)) for p in range(a.GetNumberOfTuples())]
    else:
        values = numpy_support.vtk_to_numpy(a).tolist()
    return {"dims": dims, "origin": origin, "spacing": spacing, "array": array,
            "vtk_type": a.GetDataTypeAsString(), "values": values}


def main():
    os.makedirs(OUT, exist_ok=True)
    cases = {}

    # 1. Scalars among everything VTK writes around them.
    dims, origin, spacing = (12, 10, 9), (-3.5, 2.0, 10.0), (0.5, 0.75, 1.25)
    npts, ncells = 12 * 10 * 9, 11 * 9 * 8
    img = image(dims, origin, spacing)
    dens = numpy_support.numpy_to_vtk(field(dims, (5.5, 4.0, 4.5), (3.0, 2.5, 3.5)).astype(np.float32))
    dens.SetComponentName(0, "rho")  # a METADATA block after the array
    img.GetPointData().SetScalars(named(dens, "density"))
    add_extras(img, npts, ncells)
    for binary in (True, False):
        name = "scalars_among_attributes_%s.vtk" % ("binary" if binary else "ascii")
        write(img, name, binary)
        cases[name] = dict(read_back(name, False, "density"), iso=50.0, type="f32")

    # 2. No active scalars: the volume is the first one-component FIELD array
    # (after cell bits, VECTORS, a 3-component one with component names and
    # strings), a 64-bit integer one.
    dims, origin, spacing = (9, 11, 8), (1.0, -2.0, 0.5), (2.0, 1.5, 1.0)
    npts = 9 * 11 * 8
    img = image(dims, origin, spacing)
    rgb = numpy_support.numpy_to_vtk(np.zeros((npts, 3), dtype=np.uint8))
    for c, cname in enumerate("RGB"):
        rgb.SetComponentName(c, cname)  # METADATA before the volume's array
    img.GetPointData().AddArray(named(rgb, "rgb"))
    vel = numpy_support.numpy_to_vtk(np.ones((npts, 3), dtype=np.float64))
    img.GetPointData().SetVectors(named(vel, "velocity"))
    s = vtk.vtkStringArray()
    for p in range(npts):  # empty, short and long (two-byte length prefix) strings
        s.InsertNextValue("" if p % 5 == 0 else "s%d" % p if p % 5 < 4 else "long string %d " % p + "x" * 70)
    img.GetPointData().AddArray(named(s, "names"))
    b = vtk.vtkBitArray()  # cell bits (VTK's binary writer drops the bits of a 2-component bit array)
    for c in range(8 * 10 * 7):
        b.InsertNextValue(c % 2)
    img.GetCellData().AddArray(named(b, "parity"))
    lab = numpy_support.numpy_to_vtk(np.round(field(dims, (4.0, 5.0, 3.5), (2.5, 3.0, 2.0)) * 1000).astype(np.int64))
    img.GetPointData().AddArray(named(lab, "labels64"))
    for binary in (True, False):
        name = "field_int64_%s.vtk" % ("binary" if binary else "ascii")
        write(img, name, binary)
        cases[name] = dict(read_back(name, False, "labels64"), iso=40000.0, type="i32")

    # 3. A bit mask as the scalars.
    dims = (10, 9, 7)
    img = image(dims, (0, 0, 0), (1, 1, 1))
    bits = vtk.vtkBitArray()
    for v in field(dims, (4.5, 4.0, 3.0), (3.0, 2.5, 2.0)):
        bits.InsertNextValue(int(v > 40))
    img.GetPointData().SetScalars(named(bits, "mask"))
    for binary in (True, False):
        name = "bit_mask_%s.vtk" % ("binary" if binary else "ascii")
        write(img, name, binary)
        cases[name] = dict(read_back(name, False, "mask"), iso=0.5, type="u8")

    # 4. A rectilinear grid with equally spaced coordinates, int16 scalars.
    dims = (11, 8, 10)
    rg = vtk.vtkRectilinearGrid()
    rg.SetDimensions(*dims)
    for setter, start, step, n in ((rg.SetXCoordinates, -1.0, 0.2, 11), (rg.SetYCoordinates, 4.0, 0.25, 8),
                                   (rg.SetZCoordinates, 0.0, 1.5, 10)):
        setter(numpy_support.numpy_to_vtk(start + step * np.arange(n, dtype=np.float64), deep=1))
    sc = numpy_support.numpy_to_vtk(np.round(field(dims, (5.0, 3.5, 4.5), (3.0, 2.0, 3.0)) * 10).astype(np.int16))
    rg.GetPointData().SetScalars(named(sc, "ct"))
    add_extras(rg, 11 * 8 * 10, 10 * 7 * 9)
    for binary in (True, False):
        name = "rectilinear_%s.vtk" % ("binary" if binary else "ascii")
        write(rg, name, binary, rectilinear=True)
        cases[name] = dict(read_back(name, True, "ct"), iso=300.0, type="i16")

    with open(os.path.join(OUT, "fixtures.json"), "w") as f:
        json.dump({"generator": "VTK " + vtk.vtkVersion.GetVTKVersion(), "cases": cases}, f, indent=1)
        f.write("\n")
    print("wrote %d fixtures to %s" % (len(cases), OUT))


if __name__ == "__main__":
    main()

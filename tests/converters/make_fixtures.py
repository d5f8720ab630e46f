#!/usr/bin/python3
"""Generates tests/converters/fixtures/: mesh files written by a third-party tool (VTK), for the
reader tests of tests/converters/test_import.cpp.

The meshes are marching-cubes isosurfaces (vtkMarchingCubes) of ../shared/data/fuel.nii.gz, padded by one layer of zeros so that every surface is closed. They are written by VTK's own
writers and exporters, which exercise different parts of the readers:

  fuel_objwriter.obj     vtkOBJWriter, one surface (isovalue 150) with normals ("f a//a b//b c//c")
  fuel_objexporter.obj   vtkOBJExporter, two actors (isovalue 50; isovalue 150 with normals, moved,
                         turned and scaled: VTK applies the actor matrix to the points), groups, a
                         material library (.mtl beside it)
  fuel_vrml.wrl          vtkVRMLExporter, the same two actors: Transform nodes with translation,
                         rotation and scale, DEF'd Coordinate/Normal nodes, Viewpoint, lights,
                         NavigationInfo, Background, Appearance/Material (skipped by the reader)
  fuel_gltf.gltf         vtkGLTFExporter, the same two actors: node matrices, base64 data URIs

expected.json records, per file, what VTK reports: the number of points (all, and those used by
triangles: vtkMarchingCubes leaves a few unused) and triangles of each actor's polydata (summed),
and the world bounds of the used points with the actor transforms applied. The reader tests
compare the loaded meshes with these numbers (vertex counts with `vertices`, bounds over the vertices
that triangles use).

Run with Debian's interpreter, which has VTK:
    apt-get install -y python3-vtk9
    /usr/bin/python3 tests/converters/make_fixtures.py
"""
import json
import os

import vtk

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data"))
OUT = os.path.join(HERE, "fixtures")


def volume():
    r = vtk.vtkNIFTIImageReader()
    r.SetFileName(os.path.join(DATA, "fuel.nii.gz"))
    r.Update()
    ext = r.GetOutput().GetExtent()
    pad = vtk.vtkImageConstantPad()  # zeros around: every isosurface is closed
    pad.SetInputConnection(r.GetOutputPort())
    pad.SetOutputWholeExtent(ext[0] - 1, ext[1] + 1, ext[2] - 1, ext[3] + 1, ext[4] - 1, ext[5] + 1)
    pad.SetConstant(0)
    pad.Update()
    return pad.GetOutput()


def surface(im, iso, normals):
    mc = vtk.vtkMarchingCubes()
    mc.SetInputData(im)
    mc.SetValue(0, iso)
    mc.SetComputeNormals(1 if normals else 0)
    mc.ComputeGradientsOff()
    mc.ComputeScalarsOff()
    mc.Update()
    return mc.GetOutput()


def actor(pd, moved):
    m = vtk.vtkPolyDataMapper()
    m.SetInputData(pd)
    a = vtk.vtkActor()
    a.SetMapper(m)
    if moved:
        a.SetPosition(40.0, -5.0, 12.5)
        a.SetOrientation(10.0, 30.0, -20.0)
        a.SetScale(1.5, 0.75, 2.0)
    return a


def counts(pds, actors):
    """VTK's numbers for the file: all points, the points that triangles use, triangles, and the
    world bounds of the used points (the actor matrix applied to each; vtkActor.GetBounds() would
    transform the bounding box instead, which is larger for a rotated actor)."""
    lo = [float("inf")] * 3
    hi = [float("-inf")] * 3
    used_total = 0
    for pd, a in zip(pds, actors):
        m = a.GetMatrix()
        used = set()
        ids = vtk.vtkIdList()
        polys = pd.GetPolys()
        polys.InitTraversal()
        while polys.GetNextCell(ids):
            for k in range(ids.GetNumberOfIds()):
                used.add(ids.GetId(k))
        used_total += len(used)
        for i in used:
            p = pd.GetPoint(i)
            w = m.MultiplyPoint((p[0], p[1], p[2], 1.0))
            for c in range(3):
                lo[c] = min(lo[c], w[c])
                hi[c] = max(hi[c], w[c])
    return {
        "vertices": sum(p.GetNumberOfPoints() for p in pds),
        "used_vertices": used_total,
        "triangles": sum(p.GetNumberOfPolys() for p in pds),
        "lo": lo,
        "hi": hi,
    }


def export(exporter, actors, path):
    ren = vtk.vtkRenderer()
    for a in actors:
        ren.AddActor(a)
    rw = vtk.vtkRenderWindow()  # never rendered: the exporters only walk the actors
    rw.SetOffScreenRendering(1)
    rw.AddRenderer(ren)
    exporter.SetRenderWindow(rw)
    exporter.Write()


def main():
    os.makedirs(OUT, exist_ok=True)
    im = volume()
    a_pd = surface(im, 50, normals=False)
    b_pd = surface(im, 150, normals=True)
    expected = {"generated_by": "tests/converters/make_fixtures.py", "vtk": vtk.vtkVersion.GetVTKVersion(),
                "volume": "fuel.nii.gz padded by 1", "files": {}}

    w = vtk.vtkOBJWriter()
    w.SetInputData(b_pd)
    w.SetFileName(os.path.join(OUT, "fuel_objwriter.obj"))
    w.Write()
    expected["files"]["fuel_objwriter.obj"] = counts([b_pd], [actor(b_pd, False)])

    two = [actor(a_pd, False), actor(b_pd, True)]
    ex = vtk.vtkOBJExporter()
    ex.SetFilePrefix(os.path.join(OUT, "fuel_objexporter"))
    export(ex, two, None)
    expected["files"]["fuel_objexporter.obj"] = counts([a_pd, b_pd], two)

    ex = vtk.vtkVRMLExporter()
    ex.SetFileName(os.path.join(OUT, "fuel_vrml.wrl"))
    export(ex, two, None)
    expected["files"]["fuel_vrml.wrl"] = counts([a_pd, b_pd], two)

    ex = vtk.vtkGLTFExporter()
    ex.SetFileName(os.path.join(OUT, "fuel_gltf.gltf"))
    ex.InlineDataOn()
    export(ex, two, None)
    expected["files"]["fuel_gltf.gltf"] = counts([a_pd, b_pd], two)

    with open(os.path.join(OUT, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")
    for name in sorted(os.listdir(OUT)):
        print("%-24s %8d bytes" % (name, os.path.getsize(os.path.join(OUT, name))))
    print(json.dumps(expected["files"], indent=1))


if __name__ == "__main__":
    main()

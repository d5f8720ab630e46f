#!/usr/bin/python3
"""Meshes written by meshio transcode exactly through vtk2isc and ply2isc.

    meshio_third_party.py BIN_DIR IN.isc WORK_DIR

meshio (Debian python3-meshio) reads the decoded mesh of IN.isc from an OBJ
(its own OBJ reader) and writes it
- as VTK legacy UNSTRUCTURED_GRID files, in both of its layouts (version 4.2:
  a count before each cell; 5.1: OFFSETS and CONNECTIVITY) and both encodings
  (BINARY, ASCII), for vtk2isc;
- as PLY, binary and ASCII, for ply2isc.
Each must go through its tool with no vertex error and no cell whose topology
differs from the input's, and decode to the same mesh as obj2isc gives from the
OBJ: the same vertices and triangles, line for line, whose positions are
exactly the decoded ones of IN.isc.

Prints "SKIPPED: ..." and exits 0 without meshio.
"""
import os
import subprocess
import sys

try:
    import meshio
    from meshio.vtk import _main as meshio_vtk
except ImportError as e:  # pragma: no cover
    print("SKIPPED: %s (Debian: python3-meshio)" % e)
    sys.exit(0)

BIN, ISC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(WORK, exist_ok=True)


def run(tool, *args):
    r = subprocess.run([os.path.join(BIN, tool)] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s %s: exit %d: %s" % (tool, " ".join(args), r.returncode, r.stderr.strip()))
    return r.stdout + r.stderr


def mesh_lines(obj):
    with open(obj) as f:
        return [line for line in f if line.startswith(("v ", "f "))]


ref_obj = os.path.join(WORK, "decoded.obj")
run("isc", "decode", ISC, "-o", ref_obj, "--force", "--quiet")
ref_positions = sorted(line for line in mesh_lines(ref_obj) if line.startswith("v "))
via_obj = os.path.join(WORK, "via_obj.isc")
run("obj2isc", ref_obj, via_obj, "--force")
run("isc", "decode", via_obj, "-o", os.path.join(WORK, "via_obj.obj"), "--force", "--quiet")
expected = mesh_lines(os.path.join(WORK, "via_obj.obj"))
if sorted(line for line in expected if line.startswith("v ")) != ref_positions:
    raise SystemExit("FAIL: obj2isc of the decoded OBJ does not give back its vertices")

m = meshio.read(ref_obj)
m = meshio.Mesh(m.points, m.cells)
cases = []
for version in ("4.2", "5.1"):
    for binary in (True, False):
        name = "meshio_vtk%s_%s" % (version.replace(".", ""), "binary" if binary else "ascii")
        path = os.path.join(WORK, name + ".vtk")
        meshio_vtk.write(path, m, fmt_version=version, binary=binary)
        cases.append((name, "vtk2isc", path))
for binary in (True, False):
    name = "meshio_ply_%s" % ("binary" if binary else "ascii")
    path = os.path.join(WORK, name + ".ply")
    meshio.write(path, m, file_format="ply", binary=binary)
    cases.append((name, "ply2isc", path))
failed = checked = 0
for name, tool, path in cases:
    out = os.path.join(WORK, name + ".isc")
    report = run(tool, path, out, "--force")
    obj = os.path.join(WORK, name + ".obj")
    run("isc", "decode", out, "-o", obj, "--force", "--quiet")
    problems = []
    if "max vertex error: 0 " not in report:
        problems.append("a vertex error: " + report)
    if " 0 cells with a topology other than the input's" not in report:
        problems.append("cells with another topology: " + report)
    if mesh_lines(obj) != expected:
        problems.append("decodes to another mesh than obj2isc's")
    if problems:
        failed += 1
        print("FAIL %s: %s" % (name, "; ".join(problems)))
    else:
        checked += 1
        print("ok %s: %d vertices, %d triangles" % (name, len(m.points), len(m.cells[0].data)))
print("%d meshio files transcoded exactly, %d failed" % (checked, failed))
sys.exit(1 if failed else 0)

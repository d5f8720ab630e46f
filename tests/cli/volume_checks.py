"""Shared by the third-party volume reader checks (check_mrc.py, check_cube.py,
check_vtk.py, check_dx.py): the decoded mesh of an .isc file against the exact
crossings of the volume, and one encode-and-compare step."""
import json
import os
import subprocess

import numpy as np


def run_isc(isc_cli, *args):
    """The isc tool's standard output; an exception naming the command when it fails."""
    r = subprocess.run([isc_cli] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("isc %s: exit %d: %s" % (" ".join(args), r.returncode, r.stderr.strip()))
    return r.stdout


def encode_and_compare(isc_cli, work, name, path, iso, vol, A_want, voxel_type=None):
    """Encodes `path` at `iso` (m = 8) into WORK/NAME.isc and compares it with a
    third-party reading: `vol` indexed [i, j, k] like the grid (its shape is the
    dims), its value range, `voxel_type` when given, the 3x4 affine `A_want` (to
    1e-12 relative) and the decoded vertices (vertices_on_crossed_edges).
    Returns (problem or None, detail): the number of vertices when all agree."""
    out = os.path.join(work, name + ".isc")
    try:
        run_isc(isc_cli, "encode", path, "-o", out, "--iso", repr(iso), "--tbits", "8", "--force", "--quiet")
        grid = json.loads(run_isc(isc_cli, "info", out, "--json"))["grid"]
    except RuntimeError as e:
        return str(e), None
    if grid["dims"] != list(vol.shape):
        return "dims %s, the reference has %s" % (grid["dims"], list(vol.shape)), None
    if voxel_type is not None and grid["voxel_type"] != voxel_type:
        return "voxel type %s, expected %s" % (grid["voxel_type"], voxel_type), None
    lo, hi = grid["value_range"]
    if lo != vol.min() or hi != vol.max():
        return "value range %r..%r, the reference's is %r..%r" % (lo, hi, vol.min(), vol.max()), None
    A = np.array(grid["affine"], dtype=np.float64)
    if np.abs(A - A_want).max() > 1e-12 * max(1.0, float(np.abs(A_want).max())):
        return "affine\n%s\nthe reference gives\n%s" % (A, A_want), None
    problem, nverts = vertices_on_crossed_edges(isc_cli, out, os.path.join(work, name + ".obj"), vol, iso, A)
    return problem, nverts


def decoded_vertices(isc_cli, isc_path, obj_path):
    run_isc(isc_cli, "decode", isc_path, "-o", obj_path, "--force", "--quiet")
    return np.array([[float(x) for x in line.split()[1:4]] for line in open(obj_path) if line.startswith("v ")])


def vertices_on_crossed_edges(isc_cli, isc_path, obj_path, vol, iso, A, m=8):
    """None when every decoded vertex lies on a distinct crossed edge of `vol`
    (indexed [i, j, k] like the grid; crossed: exactly one end >= iso), within
    2^-(m+1) of an edge of its exact crossing, and every crossed edge has one;
    else what is wrong. A is the grid's 3x4 affine. Returns (problem, vertices)."""
    verts = decoded_vertices(isc_cli, isc_path, obj_path)
    inside = vol >= iso
    exact = {}
    for a in range(3):
        lo_sl = [slice(None)] * 3
        hi_sl = [slice(None)] * 3
        lo_sl[a] = slice(0, -1)
        hi_sl[a] = slice(1, None)
        crossed = inside[tuple(lo_sl)] != inside[tuple(hi_sl)]
        v0, v1 = vol[tuple(lo_sl)], vol[tuple(hi_sl)]
        for ijk in zip(*np.nonzero(crossed)):
            exact[(int(ijk[0]), int(ijk[1]), int(ijk[2]), a)] = (iso - v0[ijk]) / (v1[ijk] - v0[ijk])
    if len(verts) != len(exact):
        return "%d decoded vertices, the volume has %d crossed edges at %r" % (len(verts), len(exact), iso), len(verts)
    index = np.linalg.solve(A[:, :3], (verts - A[:, 3]).T).T  # back to grid indices
    seen = set()
    for x in index:
        rounded = np.round(x)
        off = np.abs(x - rounded)
        a = int(np.argmax(off))
        others = [b for b in range(3) if b != a]
        if off[others].max() > 1e-3:
            return "vertex at index %s is on no grid edge" % x, len(verts)
        key = [int(v) for v in rounded]
        key[a] = int(np.floor(x[a]))  # t^ is in [2^-(m+1), 1 - 2^-(m+1)]: never on a grid point
        t = x[a] - key[a]
        edge = (key[0], key[1], key[2], a)
        if edge not in exact or edge in seen:
            return "vertex at index %s names edge %s, %s" % (x, edge, "twice" if edge in seen else "not crossed"), \
                len(verts)
        seen.add(edge)
        if abs(t - exact[edge]) > 2.0 ** -(m + 1) + 1e-4:
            return "vertex on edge %s at t = %.6f, the exact crossing is at %.6f" % (edge, t, exact[edge]), len(verts)
    return None, len(verts)

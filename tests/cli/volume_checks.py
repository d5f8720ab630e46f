"""Shared by the third-party volume reader checks (check_mrc.py, check_cube.py):
the decoded mesh of an .isc file against the exact crossings of the volume."""
import subprocess

import numpy as np


def run_isc(isc_cli, *args):
    """The isc tool's standard output; an exception naming the command when it fails."""
    r = subprocess.run([isc_cli] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("isc %s: exit %d: %s" % (" ".join(args), r.returncode, r.stderr.strip()))
    return r.stdout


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

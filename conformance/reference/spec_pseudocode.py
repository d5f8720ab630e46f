#!/usr/bin/env python3
"""Runs the codec-2 pseudocode of spec/isc-format.md (§6.4, the ```python blocks that
define `update`, `RangeDecoder` and `decode_context`, `decode_voxel_values` of §6.4.8, and
`octree_depth` of §10.1) over the codec-2 conformance vectors, so that the normative text
itself is executed:

- every codec-2 surface of a valid vector must decode to the same code list (crossed
  edges and q-values) as the reference decoder isc_ref.py; a surface with voxel_values = 1
  is decoded with vv = (padded, c, origin_inside) (§6.4.8), any other with vv = None;
- every invalid codec-2 vector that fails while decoding must make the pseudocode raise
  the error the manifest names.

Usage: spec_pseudocode.py [REPO_ROOT]. Prints one line per surface or vector and a
summary; exit status 1 on any mismatch. Python 3 standard library only.
"""
import json
import math
import os
import re
import sys


def vv(g, s):
    """The vv argument of the spec's decode_context: (padded, c, origin_inside) when the
    surface has voxel_values = 1 (§6.4.8), else None."""
    return (g.padded, s.isovalue, s.origin_inside) if s.voxel_values else None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    sys.path.insert(0, os.path.join(root, "conformance", "reference"))
    import isc_ref

    with open(os.path.join(root, "spec", "isc-format.md"), encoding="utf-8") as fh:
        spec = fh.read()
    blocks = re.findall(r"```python\n(.*?)```", spec, re.S)
    wanted = [b for b in blocks
              if "def decode_context(" in b or "def octree_depth(" in b or "def decode_voxel_values(" in b]
    if len(wanted) != 3:
        print("spec_pseudocode: expected the §6.4, §6.4.8 and §10.1 pseudocode blocks, found %d" % len(wanted))
        return 1

    class SpecError(Exception):
        pass

    env = {"IscError": SpecError, "math": math}
    for b in wanted:
        exec(compile(b, "spec/isc-format.md", "exec"), env)
    decode_context = env["decode_context"]

    with open(os.path.join(root, "conformance", "manifest.json"), encoding="utf-8") as fh:
        manifest = json.load(fh)
    failures = checked = 0
    for v in manifest["vectors"]:
        name = v["file"]
        if not os.path.basename(name).startswith("codec2_"):
            continue
        with open(os.path.join(root, "conformance", name), "rb") as fh:
            data = fh.read()
        if v["valid"]:
            f = isc_ref.read_file(data)
            g = f.grid
            for i, s in enumerate(f.surfaces):
                if s.codec != 2:
                    continue
                checked += 1
                edges, q = decode_context(s.streams, g.nx, g.ny, g.nz, s.P, s.E, s.m, s.raw_size[0], vv(g, s))
                ref_edges, ref_q = isc_ref.decode_context(s, g)
                got = [(tuple(p), a) for p, a in edges]
                want = [((e[0], e[1], e[2]), e[3]) for e in ref_edges]
                ok = got == want and list(q) == list(ref_q)
                failures += not ok
                print("%s  %s surface %d: %d edges" % ("ok  " if ok else "FAIL", name, i, len(q)))
        elif v.get("stage") == "decode":
            f = isc_ref.read_file(data)
            g = f.grid
            s = f.surfaces[v["surface"]]
            if s.codec != 2:
                continue
            checked += 1
            try:
                decode_context(s.streams, g.nx, g.ny, g.nz, s.P, s.E, s.m, s.raw_size[0], vv(g, s))
                err = None
            except SpecError as e:
                err = e.args[0] if e.args else ""
            # §10.4 and later checks are not part of decode_context; their vectors decode here.
            ok = err == v["error"] or (err is None and v["error"] not in (
                "StreamCorrupt", "OctreeCount", "SurfaceCounts", "OctreePadding", "TValueRange"))
            failures += not ok
            print("%s  %s: %s (manifest: %s)" % ("ok  " if ok else "FAIL", name, err, v["error"]))
    print("%d codec-2 surfaces and vectors checked against the spec's pseudocode, %d failed" % (checked, failures))
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())

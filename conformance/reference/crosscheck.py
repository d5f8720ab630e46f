#!/usr/bin/env python3
"""Cross-check the spec-only reference decoder (isc_ref.py) against the C++ `isc` CLI.

    crosscheck.py [--isc PATH] [--count N] [--seed S] [--fuzz N] [--no-real] [--no-manifest]

1. Random volumes (u8 and f32, dims 2..8, m 1..16, with and without --close, 1..3
   isovalues): encode with `isc encode`, decode with `isc decode` and with isc_ref, and
   compare the OBJ vertex and face lines exactly. Each file is also re-decoded with a
   random affine written into its GRID chunk (CRC fixed), including negative
   determinants, so that §11.4 rounding and §11.5 winding are covered.
   Plus --large bigger elongated volumes (dims up to 40, octree depth up to 6).
2. The real volume shared/data/fuel.nii.gz at --iso 50 --tbits 4.
3. conformance/manifest.json, if present: valid vectors must match vertex/triangle
   counts and sha256, invalid vectors must fail with the listed error name.
5. Hand-made files breaking several rules at once: the ref must report the first rule in
   the order of §1.4, and isc must reject them naming a section that produces that code.
4. Mutation fuzzing (--fuzz N): byte flips, cuts, codec-1 stream edits, codec-2 counts and
   stream ends. Both decoders must agree on accept/reject, on the error code when both
   reject (the code `isc validate -q` names in brackets), and on the mesh when both accept;
   where the CLI names a byte offset, it is compared too (reported, not required).

Exit status 0 if everything matched, 1 otherwise.
"""

import argparse
import json
import math
import os
import random
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import isc_ref  # noqa: E402

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
CANDIDATES = [os.path.join(ROOT, "build-core", "bin", "isc"), os.path.join(ROOT, "build-cli", "bin", "isc"),
              os.path.join(ROOT, "build-ref", "bin", "isc")]


def find_isc(explicit):
    if explicit:
        return explicit
    for c in CANDIDATES:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    sys.exit("crosscheck: no isc binary found (tried %s); pass --isc" % ", ".join(CANDIDATES))


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace")


def vf_lines(text):
    return [l for l in text.splitlines() if l.startswith("v ") or l.startswith("f ")]


def ref_obj_text(path):
    """Decode with isc_ref (in-process) and return the OBJ text, or raise IscError."""
    f, meshes, sel = isc_ref.decode_file(path)
    tmp = path + ".ref.obj"
    isc_ref.write_obj(tmp, f, meshes, sel)
    with open(tmp) as fh:
        t = fh.read()
    os.remove(tmp)
    return t


def cli_obj_text(isc, path, out):
    r = run([isc, "decode", path, "-o", out, "--force", "-q"])
    if r.returncode != 0:
        return None, r.stderr.strip()
    with open(out) as fh:
        return fh.read(), None


def first_diff(a, b):
    for n, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return "line %d: isc %r vs ref %r" % (n, x, y)
    return "line counts %d vs %d" % (len(a), len(b))


def set_affine(data, M):
    """Return a copy of the file bytes with the GRID affine replaced (CRC recomputed)."""
    b = bytearray(data)
    o = 16
    assert b[o + 4:o + 8] == b"GRID"
    p = o + 8
    for r in range(3):
        for c in range(4):
            struct.pack_into("<d", b, p + 16 + 8 * (4 * r + c), M[r][c])
    struct.pack_into("<I", b, o + 8 + 128, zlib.crc32(bytes(b[o + 4:o + 8 + 128])) & 0xFFFFFFFF)
    return bytes(b)


def random_affine(rng):
    kind = rng.random()
    if kind < 0.15:
        # permutation / flips (exact), negative det half the time
        perm = rng.sample(range(3), 3)
        M = [[0.0] * 4 for _ in range(3)]
        for r in range(3):
            M[r][perm[r]] = rng.choice([-1.0, 1.0]) * rng.choice([1.0, 0.5, 0.9765625, 3.0])
            M[r][3] = rng.uniform(-100, 100)
        return M
    if kind < 0.2:
        # huge scale: world coordinates overflow binary32 (-> inf)
        s = rng.choice([1e38, 3e38, 1e300])
        return [[s, 0.0, 0.0, 0.0], [0.0, -s if s < 1e100 else 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, rng.uniform(-1, 1)]]
    while True:
        M = [[rng.uniform(-3, 3) for _ in range(3)] + [rng.uniform(-1000, 1000)] for _ in range(3)]
        d = isc_ref.determinant(M)
        if math.isfinite(d) and abs(d) > 1e-3:
            return M


def random_volume(rng, large=False):
    if large:
        return large_volume(rng)
    dims = [rng.randint(2, 8) for _ in range(3)]
    n = dims[0] * dims[1] * dims[2]
    if rng.random() < 0.8:
        typ = "u8"
        style = rng.random()
        if style < 0.5:
            vals = [rng.randrange(256) for _ in range(n)]
        elif style < 0.8:
            vals = [rng.choice([0, 50, 100, 150, 200, 255]) for _ in range(n)]
        else:
            vals = [rng.choice([0, 255]) if rng.random() < 0.9 else rng.randrange(256) for _ in range(n)]
        data = bytes(vals)
        pool = vals
        isos = []
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            r = rng.random()
            if r < 0.4:
                isos.append(float(rng.choice(pool)))  # ties: v >= c
            elif r < 0.8:
                isos.append(rng.randrange(1, 256) - 0.5)
            else:
                isos.append(round(rng.uniform(0, 256), 3))
    else:
        typ = "f32"
        vals = []
        for _ in range(n):
            r = rng.random()
            if r < 0.03:
                vals.append(rng.choice([float("nan"), float("inf"), float("-inf")]))
            elif r < 0.2:
                vals.append(rng.choice([0.0, 1.0, -1.0, 0.5]))
            else:
                vals.append(rng.uniform(-10, 10))
        data = struct.pack("<%df" % n, *vals)
        finite = [v for v in vals if math.isfinite(v)] or [0.0]
        isos = []
        for _ in range(rng.choice([1, 1, 2])):
            r = rng.random()
            if r < 0.3:
                isos.append(struct.unpack("<f", struct.pack("<f", rng.choice(finite)))[0])
            else:
                isos.append(round(rng.uniform(-8, 8), 4))
    m = rng.randint(1, 16)
    close = rng.random() < 0.5
    return dims, typ, data, isos, m, close


def large_volume(rng):
    """Bigger, elongated grids (octree depth up to 6, many in-grid skips): sum of random blobs
    plus noise, u8."""
    dims = [rng.choice([rng.randint(2, 6), rng.randint(9, 40)]) for _ in range(3)]
    blobs = [([rng.uniform(0, d) for d in dims], rng.uniform(2, 10), rng.uniform(50, 250)) for _ in range(rng.randint(1, 4))]
    noise = rng.choice([0, 5, 40])
    vals = []
    for k in range(dims[2]):
        for j in range(dims[1]):
            for i in range(dims[0]):
                v = 0.0
                for (cx, cy, cz), r, a in blobs:
                    v += a * math.exp(-((i - cx) ** 2 + (j - cy) ** 2 + (k - cz) ** 2) / (r * r))
                v += rng.uniform(-noise, noise)
                vals.append(max(0, min(255, int(v))))
    isos = [float(rng.randint(20, 200)) + rng.choice([0, 0.5]) for _ in range(rng.choice([1, 2]))]
    return dims, "u8", bytes(vals), isos, rng.randint(1, 16), rng.random() < 0.5


def fmt_iso(v):
    return repr(float(v))


class Tally:
    def __init__(self):
        self.same = 0
        self.diff = []
        self.skipped = 0


def check_random(isc, args, work, rng):
    t = Tally()
    ta = Tally()
    cases = []
    for n in range(args.count + args.large):
        dims, typ, data, isos, m, close = random_volume(rng, large=n >= args.count)
        raw = os.path.join(work, "r%d.raw" % n)
        out = os.path.join(work, "r%d.isc" % n)
        with open(raw, "wb") as fh:
            fh.write(data)
        cmd = [isc, "encode", raw, "-o", out, "--iso", ",".join(fmt_iso(v) for v in isos), "--tbits", str(m),
               "--raw-dims", "%d,%d,%d" % tuple(dims), "--raw-type", typ, "--force", "-q"]
        if close:
            cmd.append("--close")
        r = run(cmd)
        if r.returncode != 0:
            t.skipped += 1
            print("  encode failed (skipped): %s: %s" % (" ".join(cmd), r.stderr.strip()))
            continue
        desc = "dims=%s type=%s iso=%s m=%d close=%s" % (dims, typ, isos, m, close)
        cases.append((out, desc))
        compare_file(isc, out, desc, t, work)
        # random affine variant
        with open(out, "rb") as fh:
            fb = fh.read()
        M = random_affine(rng)
        out2 = os.path.join(work, "r%d_aff.isc" % n)
        with open(out2, "wb") as fh:
            fh.write(set_affine(fb, M))
        compare_file(isc, out2, desc + " affine=%r" % M, ta, work)
    return t, ta, cases


def compare_file(isc, path, desc, tally, work):
    cli, err = cli_obj_text(isc, path, os.path.join(work, "cli.obj"))
    try:
        ref = ref_obj_text(path)
        rerr = None
    except isc_ref.IscError as e:
        ref, rerr = None, "%s: %s" % (e.code, e.message)
    if cli is None or ref is None:
        if cli is None and ref is None:
            tally.same += 1
            return True
        tally.diff.append((path, desc, "isc: %s / ref: %s" % (err or "ok", rerr or "ok")))
        return False
    a, b = vf_lines(cli), vf_lines(ref)
    if a == b:
        tally.same += 1
        return True
    tally.diff.append((path, desc, first_diff(a, b)))
    return False


def check_real(isc, work):
    src = os.path.abspath(os.path.join(ROOT, "..", "shared", "data", "fuel.nii.gz"))
    if not os.path.isfile(src):
        print("  real check: %s not found, skipped" % src)
        return None
    out = os.path.join(work, "fuel.isc")
    r = run([isc, "encode", src, "-o", out, "--iso", "50", "--tbits", "4", "--force", "-q"])
    if r.returncode != 0:
        print("  real check: encode failed: %s" % r.stderr.strip())
        return False
    t0 = time.time()
    cli, err = cli_obj_text(isc, out, os.path.join(work, "fuel_cli.obj"))
    t1 = time.time()
    ref = ref_obj_text(out)
    t2 = time.time()
    a, b = vf_lines(cli), vf_lines(ref)
    nv = sum(1 for l in a if l.startswith("v "))
    nf = sum(1 for l in a if l.startswith("f "))
    ok = a == b
    print("  fuel.nii.gz iso 50 m 4: %d vertices, %d triangles: %s (isc %.2f s, ref %.2f s)"
          % (nv, nf, "IDENTICAL" if ok else "MISMATCH " + first_diff(a, b), t1 - t0, t2 - t1))
    return ok


def check_manifest(path):
    with open(path) as fh:
        man = json.load(fh)
    base = os.path.dirname(path)
    ok_v = bad_v = ok_i = bad_i = 0
    fails = []
    for vec in man["vectors"]:
        fp = os.path.join(base, vec["file"])
        if vec["valid"]:
            try:
                f, meshes, sel = isc_ref.decode_file(fp)
                got = [(m.vertex_count, m.triangle_count, m.sha256()) for m in meshes]
                want = [(s["vertices"], s["triangles"], s["sha256"]) for s in vec["surfaces"]]
                if got == want:
                    ok_v += 1
                else:
                    bad_v += 1
                    fails.append((vec["file"], "mesh differs: got %s, want %s" % (got, want)))
            except isc_ref.IscError as e:
                bad_v += 1
                fails.append((vec["file"], "valid but rejected: %s: %s" % (e.code, e.message)))
        else:
            try:
                isc_ref.decode_file(fp)
                bad_i += 1
                fails.append((vec["file"], "accepted, want %s (%s)" % (vec["error"], vec.get("rule", ""))))
            except isc_ref.IscError as e:
                stage_ok = True
                if vec.get("stage") == "decode":
                    stage_ok = e.message.startswith("surface %d:" % vec.get("surface", 0))
                elif vec.get("stage") == "read":
                    stage_ok = not e.message.startswith("surface ")
                if e.code == vec["error"] and stage_ok:
                    ok_i += 1
                else:
                    bad_i += 1
                    fails.append((vec["file"], "got %s (%s), want %s at %s (%s)"
                                  % (e.code, e.message, vec["error"], vec.get("stage"), vec.get("rule", ""))))
    return ok_v, bad_v, ok_i, bad_i, fails


OFFSET_RE = re.compile(r"byte (\d+)")
SECTION_RE = re.compile(r"§([0-9.]+)")

# §12: the sections that produce each error
SECTIONS = {
    "BadMagic": ["3"], "UnsupportedVersion": ["3"], "HeaderReserved": ["3"], "Truncated": ["3", "4"],
    "ChunkLength": ["4"], "ChunkCrc": ["4"], "ChunkOrder": ["4.2"], "UnknownCriticalChunk": ["4.1"],
    "TrailingBytes": ["4.2", "4"], "ChunkSize": ["4.2", "5", "6"], "GridDims": ["5", "9"],
    "GridVoxelType": ["5"], "GridAffine": ["5"], "GridRange": ["5"], "GridReserved": ["5"],
    "SurfaceIsovalue": ["6"], "SurfaceTbits": ["6"], "UnsupportedCodec": ["6"], "SurfaceReserved": ["6"],
    "SurfaceCounts": ["6", "4.2", "9", "10.2", "6.4"], "StreamSize": ["6.1", "6.3", "6"],
    "StreamCorrupt": ["6.1", "6.4.2", "6.4.4"],
    "OctreeTruncated": ["10.1"], "OctreePadding": ["10.1", "6.4.6"], "OctreeCount": ["10.1", "6.4"],
    "SymbolRange": ["10.2"], "SymbolOutsideGrid": ["10.2"], "TValueRange": ["10.3", "6.4.5"], "EdgeSetInconsistent": ["10.4"],
    "TriangleCount": ["11"], "MetaFormat": ["7"],
}


def section_agrees(cli_msg, code):
    secs = SECTION_RE.findall(cli_msg)
    want = SECTIONS.get(code, [])
    return any(sec.rstrip(".") == w or sec.startswith(w + ".") for sec in secs for w in want)


def _surf_chunks(b):
    out = []
    o = 16
    while o + 8 <= len(b):
        L = struct.unpack_from("<I", b, o)[0]
        if o + 12 + L > len(b):
            break
        if bytes(b[o + 4:o + 8]) == b"SURF" and L >= 48:
            out.append((o, L))
        o += 12 + L
    return out


def _nonempty_surfs(b, codec):
    """The SURF chunks (offset, length) with P > 0 of this codec."""
    return [c for c in _surf_chunks(b) if struct.unpack_from("<I", b, c[0] + 8 + 12)[0] > 0 and b[c[0] + 8 + 9] == codec]


def _read_surf(b, o):
    """The 48-byte header and the three stored streams of the SURF chunk at offset o."""
    p = o + 8
    hdr = bytearray(b[p:p + 48])
    q = p + 48
    streams = []
    for k in range(3):
        comp = struct.unpack_from("<I", hdr, 28 + 8 * k)[0]
        streams.append(bytearray(b[q:q + comp]))
        q += comp
    return hdr, streams


def _write_surf(b, o, L, hdr, streams):
    """The file with the SURF chunk at offset o (payload length L) replaced: comp sizes, length, CRC."""
    return _write_surf(b, o, L, hdr, streams)


def mutate_streams(b, rng, apply=False):
    """Inflate the streams of one SURF, mutate the raw bytes or a count, re-deflate, fix sizes and
    CRC. Returns the new file bytes (apply=True) or whether a SURF chunk with P > 0 exists."""
    # codec-1 surfaces only: codec-2 streams (§6.4) are mutated by the byte flips of the caller
    chunks = _nonempty_surfs(b, 1)
    if not apply:
        return True if chunks else None
    o, L = rng.choice(chunks)
    hdr, stored = _read_surf(b, o)
    raw = [bytearray(zlib.decompress(bytes(x))) if x else bytearray() for x in stored]
    r = rng.random()
    if r < 0.6:
        k = rng.choice([k for k in range(3) if raw[k]])
        x = rng.randrange(len(raw[k]))
        if rng.random() < 0.7:
            raw[k][x] ^= 1 << rng.randrange(8)
        else:
            raw[k][x] = rng.randrange(256)
    elif r < 0.62:
        # swap a symbol for another with the same popcount (EdgeSetInconsistent, mostly)
        x = rng.randrange(len(raw[1]))
        same = {1: [2, 4], 2: [1, 4], 4: [1, 2], 3: [5, 6], 5: [3, 6], 6: [3, 5], 7: [7]}
        raw[1][x] = rng.choice(same.get(raw[1][x], [raw[1][x]]))
    elif r < 0.7:
        k = rng.choice([0, 2])
        if rng.random() < 0.5 and raw[k]:
            del raw[k][-1]
        else:
            raw[k].append(rng.choice([0, 0, 1, 0x80]))
        struct.pack_into("<I", hdr, 24 + 8 * k, len(raw[k]))
    elif r < 0.85:
        # change T by a little (TriangleCount or SurfaceCounts)
        T = struct.unpack_from("<I", hdr, 20)[0]
        struct.pack_into("<I", hdr, 20, max(0, T + rng.choice([-2, -1, 1, 2])))
    else:
        # flip origin_inside (always valid, other mesh)
        hdr[10] ^= 1
    return _write_surf(b, o, L, hdr, [zlib.compress(bytes(x), 9) if x else b"" for x in raw])


def mutate_codec2(b, rng, apply=False):
    """Edit one codec-2 SURF (P > 0): point_count or edge_count a little off (raw sizes kept to
    §6.3), and/or a stream cut or extended by a few bytes; sizes and CRC fixed. The count errors
    then meet stream ends near the breaking point (the §6.4.6 order of the walk and the q-values).
    Returns the new file bytes (apply=True) or whether such a SURF exists."""
    chunks = _nonempty_surfs(b, 2)
    if not apply:
        return True if chunks else None
    o, L = rng.choice(chunks)
    hdr, streams = _read_surf(b, o)
    m = hdr[8]
    r = rng.random()
    if r < 0.7:
        field = rng.choice([12, 16])  # point_count P or edge_count E
        v = struct.unpack_from("<I", hdr, field)[0] + rng.choice([-3, -2, -1, -1, 1])
        v = max(v, 1)
        struct.pack_into("<I", hdr, field, v)
        if field == 12:
            struct.pack_into("<I", hdr, 32, v)  # raw_size[1] = P
        else:
            struct.pack_into("<I", hdr, 40, v if m <= 8 else 2 * v)  # raw_size[2] = E or 2E
    if r > 0.4:
        k = rng.choice([1, 2, 2])
        cut = rng.randrange(1, 4)
        if rng.random() < 0.8:
            del streams[k][max(0, len(streams[k]) - cut):]
        else:
            streams[k] += bytes(rng.randrange(256) for _ in range(cut))
    for k in range(3):
        struct.pack_into("<I", hdr, 28 + 8 * k, len(streams[k]))
    payload = bytes(hdr) + b"".join(bytes(x) for x in streams)
    chunk = struct.pack("<I", len(payload)) + b"SURF" + payload
    chunk += struct.pack("<I", zlib.crc32(chunk[4:]) & 0xFFFFFFFF)
    return bytearray(bytes(b[:o]) + chunk + bytes(b[o + 12 + L:]))


CODE_RE = re.compile(r"\[(?:read|decode): (\w+)\]")


def cli_error_code(isc, path):
    """The error code name `isc validate` reports for a file (None when it names none)."""
    r = run([isc, "validate", "-q", path])
    m = CODE_RE.search(r.stderr)
    return m.group(1) if m else None


def fuzz(isc, cases, n, rng, work):
    """Mutate encoded files; compare accept/reject (and the mesh when both accept)."""
    agree = 0
    offs_same = offs_diff = 0
    disagree = []
    offdiffs = []
    codes = {}
    sec_same = sec_diff = 0
    secdiffs = []
    nosec = []
    for x in range(n):
        path, desc = rng.choice(cases)
        with open(path, "rb") as fh:
            b = bytearray(fh.read())
        kind = rng.random()
        if kind < 0.3:
            # flip a byte, keep the CRC wrong
            p = rng.randrange(len(b))
            b[p] ^= 1 << rng.randrange(8)
        elif kind < 0.5:
            b = b[:rng.randrange(len(b))]
        elif kind < 0.65 and mutate_streams(b, rng) is not None:
            b = mutate_streams(b, rng, apply=True)
        elif kind < 0.8 and mutate_codec2(b, rng) is not None:
            b = mutate_codec2(b, rng, apply=True)
        else:
            # flip a byte inside a chunk payload and fix that chunk's CRC
            chunks = []
            o = 16
            while o + 8 <= len(b):
                L = struct.unpack_from("<I", b, o)[0]
                chunks.append((o, L))
                o += 12 + L
            o, L = rng.choice(chunks)
            if L == 0:
                p = o + rng.randrange(8)
            else:
                p = o + 8 + rng.randrange(L)
            if rng.random() < 0.5:
                b[p] ^= 1 << rng.randrange(8)
            else:
                b[p] = rng.choice([0, 1, 2, 7, 8, 0x7F, 0x80, 0xFF, rng.randrange(256)])
            L2 = struct.unpack_from("<I", b, o)[0]
            if o + 12 + L2 <= len(b):
                struct.pack_into("<I", b, o + 8 + L2, zlib.crc32(bytes(b[o + 4:o + 8 + L2])) & 0xFFFFFFFF)
        fp = os.path.join(work, "fz.isc")
        with open(fp, "wb") as fh:
            fh.write(b)
        cli, err = cli_obj_text(isc, fp, os.path.join(work, "fz_cli.obj"))
        try:
            ref = ref_obj_text(fp)
            rerr = None
        except isc_ref.IscError as e:
            ref, rerr = None, e
        if (cli is None) != (ref is None):
            keep = os.path.join(work, "fuzz_disagree_%d.isc" % len(disagree))
            shutil.copy(fp, keep)
            disagree.append((keep, "isc: %s / ref: %s" % (err or "ok", ("%s: %s" % (rerr.code, rerr.message)) if rerr else "ok")))
            continue
        if cli is not None and vf_lines(cli) != vf_lines(ref):
            keep = os.path.join(work, "fuzz_disagree_%d.isc" % len(disagree))
            shutil.copy(fp, keep)
            disagree.append((keep, "both accept, meshes differ: " + first_diff(vf_lines(cli), vf_lines(ref))))
            continue
        if cli is None:
            # Both reject: the first broken rule (§1.4) must be the same one.
            got = cli_error_code(isc, fp)
            if got != rerr.code:
                keep = os.path.join(work, "fuzz_disagree_%d.isc" % len(disagree))
                shutil.copy(fp, keep)
                disagree.append((keep, "both reject, other error codes: isc %s (%s) / ref %s: %s"
                                 % (got, err, rerr.code, rerr.message)))
                continue
        agree += 1
        if cli is None:
            codes[rerr.code] = codes.get(rerr.code, 0) + 1
            if section_agrees(err, rerr.code):
                sec_same += 1
            elif not SECTION_RE.search(err):
                nosec.append((err, rerr.code))
            else:
                sec_diff += 1
                if len(secdiffs) < 10:
                    keep = os.path.join(work, "fuzz_section_%d.isc" % len(secdiffs))
                    shutil.copy(fp, keep)
                    secdiffs.append("%s: isc: %s / ref: %s: %s" % (keep, err, rerr.code, rerr.message))
            m = OFFSET_RE.search(err)
            if m and rerr.offset is not None:
                if int(m.group(1)) == rerr.offset:
                    offs_same += 1
                else:
                    offs_diff += 1
                    if len(offdiffs) < 10:
                        offdiffs.append("isc: %s / ref: %s: %s" % (err, rerr.code, rerr.message))
    return agree, disagree, offs_same, offs_diff, offdiffs, codes, sec_same, sec_diff, secdiffs, nosec



# ---------------------------------------------------------------------------
# [5] Hand-made files that break several rules at once: the error must be the first
# broken rule in the order of §1.4 (the expected codes are this script's reading of the
# spec). isc must reject them too, naming a section that produces that code.


def chunk(ctype, payload, crc=None):
    c = struct.pack("<I", len(payload)) + ctype + payload
    return c + struct.pack("<I", (zlib.crc32(ctype + payload) & 0xFFFFFFFF) if crc is None else crc)


def raw_chunk(length, ctype, payload, crc=None):
    return struct.pack("<I", length) + ctype + payload + (struct.pack("<I", crc) if crc is not None else
                                                          struct.pack("<I", zlib.crc32(ctype + payload) & 0xFFFFFFFF))


HDR = isc_ref.MAGIC + struct.pack("<HHI", 1, 0, 0)
ENDF = chunk(b"ENDF", b"")


def grid_payload(dims=(3, 3, 3), vt=1, flags=0, res=0, M=None, vmin=0.0, vmax=200.0):
    M = M or [[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0]]
    return (struct.pack("<IIIBBH", dims[0], dims[1], dims[2], vt, flags, res)
            + b"".join(struct.pack("<d", M[r][c]) for r in range(3) for c in range(4))
            + struct.pack("<dd", vmin, vmax))


def surf_payload(raw, iso=100.0, m=4, codec=1, flags=0, layout=0, P=None, E=None, T=None, comp=None, rawsz=None,
                 patch=None):
    """raw: the three uncompressed streams; patch(k, zlib bytes) may alter a compressed stream."""
    st = [zlib.compress(bytes(x), 9) if x else b"" for x in raw]
    if patch:
        st = [patch(k, x) for k, x in enumerate(st)]
    P = len(raw[1]) if P is None else P
    E = sum(bin(x).count("1") for x in raw[1]) if E is None else E
    T = 8 if T is None else T
    rawsz = rawsz or [len(x) for x in raw]
    comp = comp or [len(x) for x in st]
    h = struct.pack("<dBBBBIII", iso, m, codec, flags, layout, P, E, T)
    for k in range(3):
        h += struct.pack("<II", rawsz[k], comp[k])
    return h + b"".join(st)


# The worked example of §13: 3x3x3, centre inside.
EX_RAW = [bytes([0x8B, 0x80]), bytes([4, 2, 1, 7]), bytes([8] * 6)]
# The octree illustration of §10.1: 3x2x2, only (2,1,1) inside; 13 bits + 3 padding bits.
ILL_RAW = [bytes([0x80, 0xB0]), bytes([1, 4, 2]), bytes([8] * 3)]


def _flip_adler(k, x):
    return x[:-1] + bytes([x[-1] ^ 1]) if k == 0 else x


def ordering_cases():
    G = chunk(b"GRID", grid_payload())
    S = chunk(b"SURF", surf_payload(EX_RAW))
    G3 = chunk(b"GRID", grid_payload(dims=(3, 2, 2)))
    cases = [
        ("valid worked example", HDR + G + S + ENDF, None),
        ("short header and bad magic", b"\x89ISC\r\n\x1a", "Truncated"),
        ("bad magic and version 2", b"\x89ISC\r\n\x1a\x0b" + struct.pack("<HHI", 2, 0, 1) + G + ENDF, "BadMagic"),
        ("version 2 and header_flags", isc_ref.MAGIC + struct.pack("<HHI", 2, 0, 1) + G + ENDF, "UnsupportedVersion"),
        ("first chunk unknown critical", HDR + chunk(b"ABCD", b"") + G + ENDF, "ChunkOrder"),
        ("first chunk non-letter type", HDR + chunk(b"\0\0\0\0", b"") + G + ENDF, "ChunkOrder"),
        ("first chunk unknown ancillary", HDR + chunk(b"abcd", b"") + G + ENDF, "ChunkOrder"),
        ("first chunk meta", HDR + chunk(b"meta", b"a=b\n") + G + ENDF, "ChunkOrder"),
        ("first chunk ENDF", HDR + ENDF, "ChunkOrder"),
        ("header only", HDR, "Truncated"),
        ("no ENDF", HDR + G + S, "Truncated"),
        ("7 bytes after GRID", HDR + G + b"\0" * 7, "Truncated"),
        ("huge L on short input", HDR + G + struct.pack("<I", 0x80000000) + b"SURF", "ChunkLength"),
        ("L runs past the end", HDR + G + struct.pack("<I", 1000) + b"SURF" + b"\0" * 20, "Truncated"),
        ("bad CRC on first chunk of unknown type", HDR + chunk(b"ABCD", b"", crc=0) + G + ENDF, "ChunkCrc"),
        ("bad CRC on unknown ancillary", HDR + G + chunk(b"abcd", b"xyz", crc=1) + ENDF, "ChunkCrc"),
        ("unknown ancillary skipped", HDR + G + chunk(b"abcd", b"\xff\x00") + S + ENDF, None),
        ("unknown critical after GRID", HDR + G + chunk(b"ABCD", b"") + ENDF, "UnknownCriticalChunk"),
        ("letter+digit type after GRID", HDR + G + chunk(b"ab1d", b"") + ENDF, "UnknownCriticalChunk"),
        ("lowercase-first letters type", HDR + G + chunk(b"eNDF", b"") + ENDF, None),
        ("second GRID with bad payload", HDR + G + chunk(b"GRID", b"") + ENDF, "ChunkOrder"),
        ("second meta with bad payload", HDR + G + chunk(b"meta", b"a=1\n") + chunk(b"meta", b"bad") + ENDF,
         "ChunkOrder"),
        ("ENDF with L=1 and bad CRC", HDR + G + raw_chunk(1, b"ENDF", b"\0", crc=0), "ChunkCrc"),
        ("ENDF with L=1", HDR + G + chunk(b"ENDF", b"\0"), "ChunkSize"),
        ("ENDF L=1 then bytes", HDR + G + chunk(b"ENDF", b"\0") + b"\0", "ChunkSize"),
        ("1 byte after ENDF", HDR + G + ENDF + b"\0", "TrailingBytes"),
        ("ENDF twice", HDR + G + ENDF + ENDF, "TrailingBytes"),
        ("GRID L=127", HDR + chunk(b"GRID", grid_payload()[:127]) + ENDF, "ChunkSize"),
        ("GRID nx=1 and bad voxel type", HDR + chunk(b"GRID", grid_payload(dims=(1, 3, 3), vt=9)) + ENDF, "GridDims"),
        ("GRID nz=32769", HDR + chunk(b"GRID", grid_payload(dims=(3, 3, 32769))) + ENDF, "GridDims"),
        ("GRID nx*ny=2^25+", HDR + chunk(b"GRID", grid_payload(dims=(32768, 1025, 2))) + ENDF, "GridDims"),
        ("GRID nx*ny=2^25", HDR + chunk(b"GRID", grid_payload(dims=(32768, 1024, 2))) + ENDF, None),
        ("GRID voxel type 0 and flags", HDR + chunk(b"GRID", grid_payload(vt=0, flags=2)) + ENDF, "GridVoxelType"),
        ("GRID flags bit 1 and res", HDR + chunk(b"GRID", grid_payload(flags=3, res=1)) + ENDF, "GridReserved"),
        ("GRID padded bit only", HDR + chunk(b"GRID", grid_payload(flags=1)) + ENDF, None),
        ("GRID res and NaN affine", HDR + chunk(b"GRID", grid_payload(res=1, M=[[math.nan, 0, 0, 0], [0, 1, 0, 0],
                                                                                 [0, 0, 1, 0]])) + ENDF,
         "GridReserved"),
        ("GRID inf affine entry", HDR + chunk(b"GRID", grid_payload(M=[[1, 0, 0, math.inf], [0, 1, 0, 0], [0, 0, 1, 0]]))
         + ENDF, "GridAffine"),
        ("GRID singular and bad range", HDR + chunk(b"GRID", grid_payload(M=[[1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]],
                                                                          vmin=2, vmax=1)) + ENDF, "GridAffine"),
        ("GRID det overflows", HDR + chunk(b"GRID", grid_payload(M=[[1e200, 0, 0, 0], [0, 1e200, 0, 0],
                                                                    [0, 0, 1e200, 0]])) + ENDF, "GridAffine"),
        ("GRID det -0.0", HDR + chunk(b"GRID", grid_payload(M=[[1e-200, 0, 0, 0], [0, 1e-200, 0, 0],
                                                               [0, 0, -1e-200, 0]])) + ENDF, "GridAffine"),
        ("GRID vmin > vmax", HDR + chunk(b"GRID", grid_payload(vmin=2, vmax=1)) + ENDF, "GridRange"),
        ("GRID vmax inf", HDR + chunk(b"GRID", grid_payload(vmax=math.inf)) + ENDF, "GridRange"),
        ("SURF L=47", HDR + G + chunk(b"SURF", b"\0" * 47) + ENDF, "ChunkSize"),
        ("SURF NaN iso and m=0", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, iso=math.nan, m=0)) + ENDF,
         "SurfaceIsovalue"),
        ("SURF m=17 and codec 3", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, m=17, codec=3)) + ENDF, "SurfaceTbits"),
        ("SURF codec 3 and flags", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, codec=3, flags=2)) + ENDF,
         "UnsupportedCodec"),
        ("SURF codec 0", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, codec=0)) + ENDF, "UnsupportedCodec"),
        ("SURF flags bit 7 and layout", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, flags=0x80, layout=1)) + ENDF,
         "SurfaceReserved"),
        ("SURF layout 1 and bad counts", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, layout=1, T=1000)) + ENDF,
         "SurfaceReserved"),
        ("SURF T>4E and bad stream sizes", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, T=25, rawsz=[2, 5, 6])) + ENDF,
         "SurfaceCounts"),
        ("SURF P=0 T>0", HDR + G + chunk(b"SURF", surf_payload([b"", b"", b""], T=1)) + ENDF, "SurfaceCounts"),
        ("SURF P>0 T=0", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, T=0)) + ENDF, "SurfaceCounts"),
        ("SURF P = N", HDR + G + chunk(b"SURF", surf_payload([b"\xff" * 4, b"\x01" * 27, b"\x08" * 27], T=8)) + ENDF,
         "SurfaceCounts"),
        ("SURF E > 3P", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, E=13)) + ENDF, "SurfaceCounts"),
        ("SURF empty surface", HDR + G + chunk(b"SURF", surf_payload([b"", b"", b""], T=0)) + ENDF, None),
        ("SURF comp=0 raw>0 and L wrong", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, comp=[0, 12, 14])) + ENDF,
         "StreamSize"),
        ("SURF L != 48 + sum and bad raw", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, rawsz=[2, 5, 6]) + b"\0")
         + ENDF, "ChunkSize"),
        ("SURF raw[1] != P and raw[0] bad", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, rawsz=[99, 5, 6])) + ENDF,
         "StreamSize"),
        ("SURF raw[0] > d*P", HDR + G + chunk(b"SURF", surf_payload([b"\x8b\x80" + b"\0" * 7] + EX_RAW[1:])) + ENDF,
         "StreamSize"),
        ("SURF raw[2] = E for m = 9", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, m=9)) + ENDF, "StreamSize"),
        ("SURF 65536th", HDR + G + chunk(b"SURF", surf_payload([b"", b"", b""], T=0)) * 65536 + ENDF,
         "SurfaceCounts"),
        ("SURF 65535 empty surfaces", HDR + G + chunk(b"SURF", surf_payload([b"", b"", b""], T=0)) * 65535 + ENDF,
         None),
        ("meta without LF", HDR + G + chunk(b"meta", b"a=b") + ENDF, "MetaFormat"),
        ("meta empty line", HDR + G + chunk(b"meta", b"a=b\n\n") + ENDF, "MetaFormat"),
        ("meta empty payload", HDR + G + chunk(b"meta", b"") + ENDF, None),
        ("meta empty value, '=' in value", HDR + G + chunk(b"meta", b"a=\nb==x=\n") + ENDF, None),
        ("meta key 65 chars", HDR + G + chunk(b"meta", b"a" * 65 + b"=1\n") + ENDF, "MetaFormat"),
        ("meta key 64 chars", HDR + G + chunk(b"meta", b"a" * 64 + b"=1\n") + ENDF, None),
        ("meta key uppercase", HDR + G + chunk(b"meta", b"Ab=1\n") + ENDF, "MetaFormat"),
        ("meta empty key", HDR + G + chunk(b"meta", b"=1\n") + ENDF, "MetaFormat"),
        ("meta value CR", HDR + G + chunk(b"meta", b"a=1\r\n") + ENDF, "MetaFormat"),
        ("meta value surrogate", HDR + G + chunk(b"meta", b"a=\xed\xa0\x80\n") + ENDF, "MetaFormat"),
        ("meta value overlong", HDR + G + chunk(b"meta", b"a=\xc0\xaf\n") + ENDF, "MetaFormat"),
        ("meta value U+10FFFF", HDR + G + chunk(b"meta", b"a=\xf4\x8f\xbf\xbf\n") + ENDF, None),
        ("meta value > U+10FFFF", HDR + G + chunk(b"meta", b"a=\xf4\x90\x80\x80\n") + ENDF, "MetaFormat"),
        ("meta repeated key", HDR + G + chunk(b"meta", b"a=1\nb=2\na=3\n") + ENDF, "MetaFormat"),
        ("meta over 1 MiB", HDR + G + chunk(b"meta", b"a=" + b"x" * 1048575 + b"\n") + ENDF, "MetaFormat"),
        ("meta exactly 1 MiB", HDR + G + chunk(b"meta", b"a=" + b"x" * 1048573 + b"\n") + ENDF, None),
        ("read error after a bad surface", HDR + G + chunk(b"SURF", surf_payload([b"\x8b\x81"] + EX_RAW[1:]))
         + chunk(b"GRID", b""), "ChunkOrder"),
        # decode stage
        ("valid octree illustration", HDR + G3 + chunk(b"SURF", surf_payload(ILL_RAW, T=1)) + ENDF, None),
        ("stream 0 bad Adler-32, symbols bad", HDR + G + chunk(b"SURF", surf_payload(
            [EX_RAW[0], b"\x09\x02\x01\x07", EX_RAW[2]], E=6, patch=_flip_adler)) + ENDF, "StreamCorrupt"),
        ("octree padding bits set", HDR + G3 + chunk(b"SURF", surf_payload([b"\x80\xb1"] + ILL_RAW[1:], T=1)) + ENDF,
         "OctreePadding"),
        ("octree extra byte", HDR + G + chunk(b"SURF", surf_payload([b"\x8b\x80\x00"] + EX_RAW[1:])) + ENDF,
         "OctreePadding"),
        ("octree short and bad symbols", HDR + G + chunk(b"SURF", surf_payload([b"\x8b"] + [b"\x00\x02\x01\x07",
                                                                                          EX_RAW[2]], E=6)) + ENDF,
         "OctreeTruncated"),
        ("octree too many points", HDR + G + chunk(b"SURF", surf_payload([b"\x8b\xc0"] + EX_RAW[1:])) + ENDF,
         "OctreeCount"),
        ("octree too few points", HDR + G + chunk(b"SURF", surf_payload([b"\x8b\x80"] + [b"\x04\x02\x01\x07\x01",
                                                                                       b"\x08" * 7], P=5, T=8))
         + ENDF, "OctreeCount"),
        ("outside-grid point 0, range point 1", HDR + G3 + chunk(b"SURF", surf_payload(
            [ILL_RAW[0], b"\x02\x08\x02", b"\x08" * 3], E=3, T=1)) + ENDF, "SymbolOutsideGrid"),
        ("range before outside-grid in one point", HDR + G3 + chunk(b"SURF", surf_payload(
            [ILL_RAW[0], b"\x0a\x04\x02", b"\x08" * 3], E=3, T=1)) + ENDF, "SymbolRange"),
        ("popcount != E and q too big", HDR + G + chunk(b"SURF", surf_payload(
            [EX_RAW[0], b"\x04\x02\x01\x03", b"\xff" * 6], E=6)) + ENDF, "SurfaceCounts"),
        ("q too big and inconsistent", HDR + G + chunk(b"SURF", surf_payload(
            [EX_RAW[0], b"\x04\x02\x02\x07", b"\x08\x08\x08\x08\x08\x10"], E=6)) + ENDF, "TValueRange"),
        ("inconsistent edge set and T wrong", HDR + G + chunk(b"SURF", surf_payload(
            [EX_RAW[0], b"\x04\x02\x02\x07", b"\x08" * 6], E=6, T=9)) + ENDF, "EdgeSetInconsistent"),
        ("T wrong", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, T=9)) + ENDF, "TriangleCount"),
        ("origin_inside flipped", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, flags=1)) + ENDF, None),
        ("surface 0 TriangleCount, surface 1 StreamCorrupt", HDR + G + chunk(b"SURF", surf_payload(EX_RAW, T=9))
         + chunk(b"SURF", surf_payload(EX_RAW)[:48 + 9] + b"\0" + surf_payload(EX_RAW)[48 + 10:]) + ENDF,
         "TriangleCount"),
    ]
    return cases


def check_ordering(isc, work):
    ok = bad = 0
    lines = []
    for name, data, want in ordering_cases():
        fp = os.path.join(work, "order.isc")
        with open(fp, "wb") as fh:
            fh.write(data)
        try:
            isc_ref.decode_file(fp)
            got, msg = None, ""
        except isc_ref.IscError as e:
            got, msg = e.code, e.message
        cli, err = cli_obj_text(isc, fp, os.path.join(work, "order_cli.obj"))
        cli_ok = (cli is not None) if want is None else (cli is None and section_agrees(err, want))
        if got == want and cli_ok:
            ok += 1
        else:
            bad += 1
            keep = os.path.join(work, "order_%d.isc" % bad)
            shutil.copy(fp, keep)
            lines.append("  %s: %s: want %s, ref %s (%s), isc %s" % (name, keep, want or "valid", got or "valid", msg,
                                                                   "ok" if cli is not None else err))
    return ok, bad, lines

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--isc", help="path of the isc CLI")
    ap.add_argument("--count", type=int, default=300, help="random volumes (default 300)")
    ap.add_argument("--large", type=int, default=20, help="extra larger volumes, dims up to 40 (default 20)")
    ap.add_argument("--seed", type=int, default=20261214)
    ap.add_argument("--fuzz", type=int, default=300, help="mutated files (default 300, 0 = off)")
    ap.add_argument("--no-real", action="store_true")
    ap.add_argument("--no-manifest", action="store_true")
    ap.add_argument("--manifest", default=os.path.join(ROOT, "conformance", "manifest.json"))
    ap.add_argument("--keep", help="keep the work files in this folder")
    args = ap.parse_args()
    isc = find_isc(args.isc)
    rng = random.Random(args.seed)
    work = args.keep or tempfile.mkdtemp(prefix="isc_crosscheck_")
    os.makedirs(work, exist_ok=True)
    print("isc: %s\nwork: %s" % (isc, work))
    all_ok = True

    print("[1] random volumes (seed %d): %d small (dims 2..8), %d larger (dims up to 40)"
          % (args.seed, args.count, args.large))
    t, ta, cases = check_random(isc, args, work, rng)
    print("  identity/spacing affine: %d identical, %d mismatches, %d skipped" % (t.same, len(t.diff), t.skipped))
    print("  random affine:           %d identical, %d mismatches" % (ta.same, len(ta.diff)))
    for path, desc, why in (t.diff + ta.diff)[:20]:
        print("  MISMATCH %s (%s): %s" % (path, desc, why))
    all_ok &= not t.diff and not ta.diff

    if not args.no_real:
        print("[2] real volume")
        r = check_real(isc, work)
        if r is False:
            all_ok = False

    if not args.no_manifest:
        print("[3] conformance manifest")
        if os.path.isfile(args.manifest):
            ok_v, bad_v, ok_i, bad_i, fails = check_manifest(args.manifest)
            print("  valid: %d pass, %d fail; invalid: %d pass, %d fail" % (ok_v, bad_v, ok_i, bad_i))
            for fpath, why in fails:
                print("  FAIL %s: %s" % (fpath, why))
            all_ok &= not fails
        else:
            print("  %s not found, skipped" % args.manifest)

    if args.fuzz and cases:
        print("[4] fuzzing (%d mutated files)" % args.fuzz)
        agree, disagree, offs_same, offs_diff, offdiffs, codes, sec_same, sec_diff, secdiffs, nosec = \
            fuzz(isc, cases, args.fuzz, rng, work)
        print("  agree on accept/reject, the error code and the mesh: %d, disagree: %d" % (agree, len(disagree)))
        print("  rejections: section named by isc matches the ref's error code (§12): %d, differs: %d"
              % (sec_same, sec_diff))
        if nosec:
            print("  isc message names no section (%d), e.g. %r (ref: %s)" % (len(nosec), nosec[0][0], nosec[0][1]))
        print("  error byte offsets (where isc names one): %d equal, %d differ" % (offs_same, offs_diff))
        print("  ref error codes seen: " + ", ".join("%s %d" % kv for kv in sorted(codes.items())))
        for s_ in secdiffs:
            print("  section differs: %s" % s_)
        for p, why in disagree[:20]:
            print("  DISAGREE %s: %s" % (p, why))
        for s in offdiffs:
            print("  offset differs: %s" % s)
        all_ok &= not disagree

    print("[5] multi-error ordering cases (§1.4)")
    ok, bad, lines = check_ordering(isc, work)
    print("  %d as expected, %d not" % (ok, bad))
    for l in lines:
        print(l)
    all_ok &= not bad

    print("RESULT: %s" % ("PASS" if all_ok else "FAIL"))
    if not args.keep and all_ok:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())

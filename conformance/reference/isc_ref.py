#!/usr/bin/env python3
"""Independent reference decoder for the .isc v1 format.

Written from spec/isc-format.md alone (no look at libisc). Section numbers in
the comments refer to that document. Standard library only.

    isc_ref.py decode IN.isc OUT.obj [--surface N]
    isc_ref.py hash IN.isc
    isc_ref.py check IN.isc        (read + decode every surface, print OK or the error)

Exit codes: 0 ok, 1 usage error, 2 invalid input (error printed as
"error: <ErrorCodeName>: <message>").
"""

import argparse
import hashlib
import math
import os
import struct
import sys
import zlib

MAGIC = b"\x89ISC\r\n\x1a\n"
U31 = (1 << 31) - 1


class IscError(Exception):
    """An error of the §12 table: .code is the ErrorCode name."""

    def __init__(self, code, message="", offset=None):
        self.code = code
        self.offset = offset
        if offset is not None:
            message = "%s (offset %d)" % (message, offset)
        self.message = message
        super().__init__("%s: %s" % (code, message))


# ---------------------------------------------------------------------------
# Container (§3-§7, §9)


class Grid:
    pass


class Surface:
    pass


class IscFile:
    def __init__(self):
        self.grid = None
        self.surfaces = []
        self.meta = None  # list of (key, value) or None


def _u16(b, o):
    return struct.unpack_from("<H", b, o)[0]


def _u32(b, o):
    return struct.unpack_from("<I", b, o)[0]


def _f64(b, o):
    return struct.unpack_from("<d", b, o)[0]


def _type_class(t):
    """'critical' / 'ancillary' per §4.1 (non-letters count as critical)."""
    def letter(c):
        return 65 <= c <= 90 or 97 <= c <= 122
    if all(letter(c) for c in t):
        return "ancillary" if 97 <= t[0] <= 122 else "critical"
    return "critical"


def octree_depth(nx, ny, nz):
    d = 1
    while (1 << d) < max(nx, ny, nz):
        d += 1
    return d


def determinant(M):
    # §5: exactly this evaluation order, binary64.
    return ((M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1])
             - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]))
            + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))


def _read_grid(b, o, L):
    p = o + 8  # payload offset
    if L != 128:
        raise IscError("ChunkSize", "GRID payload is %d bytes, must be 128 (§5)" % L, o)
    g = Grid()
    dims = []
    for a in range(3):
        v = _u32(b, p + 4 * a)
        if not 2 <= v <= 32768:
            raise IscError("GridDims", "dimension %d is %d, must be 2..32768 (§5)" % (a, v), p + 4 * a)
        dims.append(v)
    g.nx, g.ny, g.nz = dims
    if g.nx * g.ny > (1 << 25):
        raise IscError("GridDims", "nx*ny = %d exceeds 2^25 (§5, §9)" % (g.nx * g.ny), p)
    g.voxel_type = b[p + 12]
    if not 1 <= g.voxel_type <= 8:
        raise IscError("GridVoxelType", "voxel_type %d outside 1..8 (§5)" % g.voxel_type, p + 12)
    g.grid_flags = b[p + 13]
    if g.grid_flags & 0xFE:
        raise IscError("GridReserved", "grid_flags bits 1-7 not zero (§5)", p + 13)
    if _u16(b, p + 14) != 0:
        raise IscError("GridReserved", "reserved u16 not zero (§5)", p + 14)
    g.padded = g.grid_flags & 1
    M = [[0.0] * 4 for _ in range(3)]
    for r in range(3):
        for c in range(4):
            off = p + 16 + 8 * (4 * r + c)
            v = _f64(b, off)
            if not math.isfinite(v):
                raise IscError("GridAffine", "affine m[%d][%d] not finite (§5)" % (r, c), off)
            M[r][c] = v
    g.affine = M
    g.det = determinant(M)
    if not math.isfinite(g.det) or g.det == 0:
        raise IscError("GridAffine", "affine determinant %r not finite and nonzero (§5)" % g.det, p + 16)
    for r in range(3):
        extent = (abs(M[r][0]) * (g.nx - 1) + abs(M[r][1]) * (g.ny - 1)
                  + abs(M[r][2]) * (g.nz - 1) + abs(M[r][3]))
        if not extent <= 2.0 ** 127:
            raise IscError("GridAffine", "affine row %d extent %r exceeds 2^127 (§5)" % (r, extent), p + 16 + 32 * r)
    g.value_min = _f64(b, p + 112)
    if not math.isfinite(g.value_min):
        raise IscError("GridRange", "value_min not finite (§5)", p + 112)
    g.value_max = _f64(b, p + 120)
    if not math.isfinite(g.value_max):
        raise IscError("GridRange", "value_max not finite (§5)", p + 120)
    if g.value_min > g.value_max:
        raise IscError("GridRange", "value_min > value_max (§5)", p + 112)
    g.N = g.nx * g.ny * g.nz
    g.d = octree_depth(g.nx, g.ny, g.nz)
    return g


def _read_surf(b, o, L, g, index):
    p = o + 8
    if L < 48:
        raise IscError("ChunkSize", "SURF payload %d bytes < 48 (§6 rule 1)" % L, o)
    s = Surface()
    s.index = index
    s.offset = o
    s.isovalue = _f64(b, p)
    if not math.isfinite(s.isovalue):
        raise IscError("SurfaceIsovalue", "isovalue not finite (§6 rule 2)", p)
    s.m = b[p + 8]
    if not 1 <= s.m <= 16:
        raise IscError("SurfaceTbits", "tbits %d outside 1..16 (§6 rule 3)" % s.m, p + 8)
    s.codec = b[p + 9]
    if s.codec not in (1, 2):
        raise IscError("UnsupportedCodec", "codec %d, not 1 (deflate) or 2 (context) (§6 rule 4)" % s.codec, p + 9)
    flags = b[p + 10]
    if flags & 0xFC:
        raise IscError("SurfaceReserved", "surface_flags bits 2-7 not zero (§6 rule 5)", p + 10)
    s.origin_inside = flags & 1
    s.voxel_values = (flags >> 1) & 1
    if s.voxel_values and s.codec != 2:
        raise IscError("SurfaceReserved", "voxel_values set with codec %d, allowed only with codec 2 (§6 rule 5)"
                       % s.codec, p + 10)
    if s.voxel_values and not abs(s.isovalue) <= 2.0 ** 31:
        raise IscError("SurfaceIsovalue", "|isovalue| %r > 2^31 with voxel_values (§6 rule 5)" % s.isovalue, p)
    layout = b[p + 11]
    if layout != 0:
        raise IscError("SurfaceReserved", "layout %d, must be 0 (§6 rule 6)" % layout, p + 11)
    P, E, T = _u32(b, p + 12), _u32(b, p + 16), _u32(b, p + 20)
    if E > (1 << 28):
        raise IscError("SurfaceCounts", "E = %d > 2^28 (§6 rule 7)" % E, p + 12)
    if not P <= E <= 3 * P:
        raise IscError("SurfaceCounts", "not P <= E <= 3P (P=%d, E=%d) (§6 rule 7)" % (P, E), p + 12)
    if P > g.N - 1:
        raise IscError("SurfaceCounts", "P = %d > N - 1 (§6 rule 7)" % P, p + 12)
    if T > 4 * E:
        raise IscError("SurfaceCounts", "T = %d > 4E (§6 rule 7)" % T, p + 12)
    if (P == 0) != (T == 0):
        raise IscError("SurfaceCounts", "exactly one of P, T is zero (§6 rule 7)", p + 12)
    s.P, s.E, s.T = P, E, T
    raw = [_u32(b, p + 24 + 8 * k) for k in range(3)]
    comp = [_u32(b, p + 28 + 8 * k) for k in range(3)]
    for k in range(3):
        if (comp[k] == 0) != (raw[k] == 0):
            raise IscError("StreamSize", "stream %d: comp_size %d, raw_size %d (§6 rule 8, §6.1)"
                           % (k, comp[k], raw[k]), p + 24 + 8 * k)
    if L != 48 + comp[0] + comp[1] + comp[2]:
        raise IscError("ChunkSize", "SURF length %d != 48 + sum of comp_size (§6 rule 9)" % L, o)
    # §6.3, order raw_size[1], raw_size[2], raw_size[0]
    if raw[1] != P:
        raise IscError("StreamSize", "symbols raw_size %d != P (§6.3)" % raw[1], p + 32)
    want2 = E if s.m <= 8 else 2 * E
    if raw[2] != want2:
        raise IscError("StreamSize", "t-values raw_size %d != %d (§6.3)" % (raw[2], want2), p + 40)
    if P == 0:
        if raw[0] != 0:
            raise IscError("StreamSize", "octree raw_size %d != 0 for P = 0 (§6.3)" % raw[0], p + 24)
    elif not 1 <= raw[0] <= g.d * P:
        raise IscError("StreamSize", "octree raw_size %d outside 1..d*P (§6.3)" % raw[0], p + 24)
    s.raw_size = raw
    s.comp_size = comp
    q = p + 48
    s.streams = []
    s.stream_offsets = []
    for k in range(3):
        s.stream_offsets.append(q)
        s.streams.append(bytes(b[q:q + comp[k]]))
        q += comp[k]
    return s


def _read_meta(b, o, L):
    p = o + 8
    if L > 1048576:
        raise IscError("MetaFormat", "meta payload over 1 MiB (§7 rule 1)", o)
    data = bytes(b[p:p + L])
    pos = 0
    keys = set()
    out = []
    while pos < L:
        nl = data.find(b"\n", pos)
        if nl < 0:
            raise IscError("MetaFormat", "meta line without LF (§7 rule 2)", p + pos)
        line = data[pos:nl]
        eq = line.find(b"=")
        if eq < 0:
            raise IscError("MetaFormat", "meta line without '=' (§7 rule 3)", p + pos)
        key, value = line[:eq], line[eq + 1:]
        if not 1 <= len(key) <= 64 or any(not (97 <= c <= 122 or 48 <= c <= 57 or c == 95) for c in key):
            raise IscError("MetaFormat", "bad meta key (§7 rule 4)", p + pos)
        try:
            text = value.decode("utf-8", "strict")
        except UnicodeDecodeError:
            raise IscError("MetaFormat", "meta value not UTF-8 (§7 rule 5)", p + pos + eq + 1)
        if "\r" in text or "\x00" in text:
            raise IscError("MetaFormat", "meta value contains CR or NUL (§7 rule 5)", p + pos + eq + 1)
        k = key.decode("ascii")
        if k in keys:
            raise IscError("MetaFormat", "repeated meta key %r (§7 rule 6)" % k, p + pos)
        keys.add(k)
        out.append((k, text))
        pos = nl + 1
    return out


def read_file(b):
    """Parse and check a whole file (§1.4 step 1). Returns an IscFile."""
    b = memoryview(b)
    n = len(b)
    # §3
    if n < 16:
        raise IscError("Truncated", "input is %d bytes, shorter than the 16-byte header (§3)" % n, n)
    if bytes(b[0:8]) != MAGIC:
        raise IscError("BadMagic", "not an .isc file (§3)", 0)
    if _u16(b, 8) != 1:
        raise IscError("UnsupportedVersion", "version_major %d (§3)" % _u16(b, 8), 8)
    if _u32(b, 12) != 0:
        raise IscError("HeaderReserved", "header_flags not zero (§3)", 12)
    f = IscFile()
    f.version_minor = _u16(b, 10)
    o = 16
    endf = False
    nchunks = 0
    seen_meta = False
    while True:
        if o == n:
            if not endf:
                raise IscError("Truncated", "input ends before ENDF (§4, §4.2 rule 7)", o)
            break
        # §4 steps
        if endf:
            raise IscError("TrailingBytes", "bytes after ENDF (§4.2 rule 6)", o)
        if n - o < 8:
            raise IscError("Truncated", "chunk frame runs past the end (§4)", o)
        L = _u32(b, o)
        if L > U31:
            raise IscError("ChunkLength", "chunk length %d > 2^31 - 1 (§4)" % L, o)
        if n - o - 8 < L + 4:
            raise IscError("Truncated", "chunk payload or CRC runs past the end (§4)", o)
        ctype = bytes(b[o + 4:o + 8])
        crc = _u32(b, o + 8 + L)
        if zlib.crc32(b[o + 4:o + 8 + L]) & 0xFFFFFFFF != crc:
            raise IscError("ChunkCrc", "CRC mismatch in chunk %r (§4)" % ctype, o + 8 + L)
        # §4.2 rules 1-4
        if nchunks == 0 and ctype != b"GRID":
            raise IscError("ChunkOrder", "first chunk is %r, not GRID (§4.2 rule 1)" % ctype, o)
        if nchunks > 0 and ctype == b"GRID":
            raise IscError("ChunkOrder", "second GRID chunk (§4.2 rule 2)", o)
        if ctype == b"meta" and seen_meta:
            raise IscError("ChunkOrder", "second meta chunk (§4.2 rule 3)", o)
        if ctype == b"SURF" and len(f.surfaces) == 65535:
            raise IscError("SurfaceCounts", "more than 65535 SURF chunks (§4.2 rule 4, §9)", o)
        # §4.1
        known = ctype in (b"GRID", b"SURF", b"ENDF", b"meta")
        if not known:
            if _type_class(ctype) == "critical":
                raise IscError("UnknownCriticalChunk", "unknown critical chunk %r (§4.1)" % ctype, o)
        elif ctype == b"GRID":
            f.grid = _read_grid(b, o, L)
        elif ctype == b"SURF":
            f.surfaces.append(_read_surf(b, o, L, f.grid, len(f.surfaces)))
        elif ctype == b"meta":
            seen_meta = True
            f.meta = _read_meta(b, o, L)
        elif ctype == b"ENDF":
            if L != 0:
                raise IscError("ChunkSize", "ENDF length %d != 0 (§4.2 rule 5)" % L, o)
            endf = True
        nchunks += 1
        o += 12 + L
    return f


# ---------------------------------------------------------------------------
# Decoding a surface (§6.1, §10, §11)


def inflate(comp, raw_size, k, offset):
    """§6.1: one zlib stream of exactly len(comp) bytes inflating to exactly raw_size bytes."""
    if raw_size == 0:
        return b""
    bad = lambda why: IscError("StreamCorrupt", "stream %d: %s (§6.1)" % (k, why), offset)
    if len(comp) < 2:
        raise bad("too short for a zlib header")
    cmf, flg = comp[0], comp[1]
    if cmf & 0x0F != 8 or (cmf >> 4) > 7 or ((cmf << 8) | flg) % 31 != 0:
        raise bad("invalid zlib header")
    if flg & 0x20:
        raise bad("FDICT set")
    d = zlib.decompressobj(15)
    try:
        # Stops as soon as the output would exceed raw_size.
        out = d.decompress(comp, raw_size + 1)
    except zlib.error as e:
        raise bad("invalid zlib data (%s)" % e)
    if len(out) > raw_size:
        raise bad("inflates to more than raw_size = %d bytes" % raw_size)
    if not d.eof:
        raise bad("zlib stream incomplete")
    if d.unused_data or d.unconsumed_tail:
        raise bad("bytes left after the zlib stream")
    if len(out) != raw_size:
        raise bad("inflates to %d bytes, raw_size is %d" % (len(out), raw_size))
    return out


def decode_octree(data, nx, ny, nz, P):
    """§10.1. Returns the code list as a list of (i, j, k)."""
    if P == 0:
        return []
    d = octree_depth(nx, ny, nz)
    points = []
    nbits = 8 * len(data)
    pos = 0

    def visit(ox, oy, oz, l):
        nonlocal pos
        if l == d:
            if len(points) == P:
                raise IscError("OctreeCount", "octree yields more than P = %d points (§10.1 rule 2)" % P)
            points.append((ox, oy, oz))
            return
        h = 1 << (d - l - 1)
        kids = []
        for c in range(8):
            qx = ox + (h if c & 1 else 0)
            qy = oy + (h if c & 2 else 0)
            qz = oz + (h if c & 4 else 0)
            if qx < nx and qy < ny and qz < nz:
                kids.append((qx, qy, qz))
        last = len(kids) - 1
        seen_one = False
        for n, (qx, qy, qz) in enumerate(kids):
            if n == last and not seen_one:
                bit = 1
            else:
                if pos == nbits:
                    raise IscError("OctreeTruncated", "octree stream ends after %d bits (§10.1 rule 1)" % pos)
                bit = (data[pos >> 3] >> (7 - (pos & 7))) & 1
                pos += 1
            if bit:
                seen_one = True
                visit(qx, qy, qz, l + 1)

    visit(0, 0, 0, 0)
    if len(points) != P:
        raise IscError("OctreeCount", "octree yields %d points, P = %d (§10.1 rule 3)" % (len(points), P))
    if len(data) != (pos + 7) // 8:
        raise IscError("OctreePadding", "octree raw_size %d != ceil(%d bits / 8) (§10.1 rule 4)" % (len(data), pos))
    if pos % 8 and data[-1] & (0xFF >> (pos % 8)):
        raise IscError("OctreePadding", "octree padding bits not zero (§10.1 rule 5)")
    return points


def decode_symbols_and_t(points, sym, tv, g, E, m):
    """§10.2, §10.3. Returns (edges, q): edges[n] = (i, j, k, a)."""
    dims = (g.nx, g.ny, g.nz)
    for n, (p, s) in enumerate(zip(points, sym)):
        if not 1 <= s <= 7:
            raise IscError("SymbolRange", "symbol %d of point %d outside 1..7 (§10.2 rule 1)" % (s, n))
        for a in range(3):
            if (s >> a) & 1 and p[a] == dims[a] - 1:
                raise IscError("SymbolOutsideGrid",
                               "symbol %d of point %r names an edge leaving the grid (§10.2 rule 2)" % (s, p))
    total = sum(bin(s).count("1") for s in sym)
    if total != E:
        raise IscError("SurfaceCounts", "symbols name %d edges, E = %d (§10.2)" % (total, E))
    edges, q = [], []
    lim = 1 << m
    for (i, j, k), s in zip(points, sym):
        for a in range(3):
            if (s >> a) & 1:
                n = len(edges)
                v = tv[n] if m <= 8 else tv[2 * n] | (tv[2 * n + 1] << 8)
                if v >= lim:
                    raise IscError("TValueRange", "q-value %d of vertex %d >= 2^%d (§10.3)" % (v, n, m))
                edges.append((i, j, k, a))
                q.append(v)
    return edges, q


# ---- §6.4 codec 2, "context" --------------------------------------------------

CTX_FAST_LIMIT = 4      # §6.4.1
CTX_SLOW_LIMIT = 128    # §6.4.1


def _ctx_update(model, bit):
    """§6.4.1: model = [p, f, s, n]; f and s estimate the probability of a 0 in
    units of 2^-16, fast and slowly; the coder uses p = (f + s) >> 1."""
    _, f, s, n = model
    wf = 65536 // (min(n, CTX_FAST_LIMIT) + 2)
    ws = 65536 // (min(n, CTX_SLOW_LIMIT) + 2)
    if bit:
        f -= (f * wf) >> 16
        s -= (s * ws) >> 16
    else:
        f += ((65536 - f) * wf) >> 16
        s += ((65536 - s) * ws) >> 16
    model[0], model[1], model[2] = (f + s) >> 1, f, s
    if n < CTX_SLOW_LIMIT:
        model[3] = n + 1


def _ctx_models(count):
    return [[32768, 32768, 32768, 0] for _ in range(count)]


class _RangeDecoder:
    """§6.4.2 binary range decoder over one stream (k = 0, 1, 2)."""

    NAMES = ("octree", "symbol", "t-value")

    def __init__(self, data, k, offset):
        self.data, self.k, self.offset = data, k, offset
        if len(data) < 4:
            raise self.error("is %d bytes, shorter than 4" % len(data), len(data))
        self.code = int.from_bytes(data[:4], "big")
        self.range = 0xFFFFFFFF
        self.pos = 4
        if self.code == 0xFFFFFFFF:
            raise self.error("starts with FF FF FF FF", 0)

    def error(self, why, at):
        return IscError("StreamCorrupt", "%s stream %s (§6.4.2)" % (self.NAMES[self.k], why), self.offset + at)

    def bit(self, model):
        bound = (self.range >> 16) * model[0]
        if self.code < bound:
            self.range = bound
            b = 0
        else:
            self.code -= bound
            self.range -= bound
            b = 1
        _ctx_update(model, b)
        while self.range < (1 << 24):
            if self.pos == len(self.data):
                raise self.error("is cut short: a byte is needed after its last byte", self.pos)
            self.code = (self.code << 8) | self.data[self.pos]
            self.range <<= 8
            self.pos += 1
        return b

    def finish(self):
        if self.pos != len(self.data):
            raise self.error("has %d bytes after the last byte the decoder reads" % (len(self.data) - self.pos),
                             self.pos)


def morton_key(p):
    """§8.1 Morton key of grid point p = (i, j, k), x in the lowest bit."""
    key = 0
    for b in range(16):
        for a in range(3):
            key |= ((p[a] >> b) & 1) << (3 * b + a)
    return key


def decode_context(s, g):
    """§6.4: the code list of a codec-2 surface. Returns (edges, q) as decode_symbols_and_t."""
    if s.P == 0:
        return [], []
    dims = (g.nx, g.ny, g.nz)
    d, m = g.d, s.m
    M = 1 << m
    rd = [_RangeDecoder(s.streams[k], k, s.stream_offsets[k]) for k in range(3)]
    om = _ctx_models(144)                 # §6.4.3
    sm = _ctx_models(192)                 # §6.4.4
    tk = _ctx_models(27 * 17)             # §6.4.5 k, per class
    tm = _ctx_models(27 * 17 * 16)        # §6.4.5 mantissa bits, per class and k
    index = {}                            # grid point -> index in the code list
    points, sym, first, q, edges = [], [], [], [], []
    st = {"bits": 0}                      # node bits of the §10.1 stream of this list

    vv = s.voxel_values                   # §6.4.8: stream 2 holds voxel values, decoded after the walk
    mode = 0 if vv else rd[2].bit(_ctx_models(1)[0])   # §6.4.5 t-value mode
    # §6.4.5 mode 1: nodes 1..15 per (bucket of q^, class), 16..255 per class,
    # from 256 on (m > 8) shared
    top = _ctx_models(16 * 27 * 16) if mode else None
    mid = _ctx_models(27 * 256) if mode else None
    deep = _ctx_models(1 << m) if mode and m > 8 else None

    def add(p, a, delta):
        r = list(p)
        r[a] += delta
        return tuple(r)

    def X(r, a):
        """crossed(r, a) for a point r decoded before: bit a of its symbol, else 0."""
        n = index.get(r)
        return (sym[n] >> a) & 1 if n is not None else 0

    def Q(r, a):
        n = index[r]
        return q[first[n] + bin(sym[n] & ((1 << a) - 1)).count("1")]

    def entering(o):
        """§6.4.3: crossed edges entering the 2-block at o through its lower faces, capped at 3."""
        c = 0
        for a in range(3):
            if o[a] == 0:
                continue
            b, e = (1, 2) if a == 0 else (0, 2) if a == 1 else (0, 1)
            for u in range(2):
                for v in range(2):
                    r = add(add(add(o, a, -1), b, u), e, v)
                    if r[b] < dims[b] and r[e] < dims[e]:
                        c += X(r, a)
        return min(c, 3)

    def node(l, o):
        if l == d - 1:
            return leaves(o)
        h = 1 << (d - l - 1)
        height = d - l - 1
        kids = []
        for c in range(8):
            r = (o[0] + h * (c & 1), o[1] + h * ((c >> 1) & 1), o[2] + h * ((c >> 2) & 1))
            if r[0] < dims[0] and r[1] < dims[1] and r[2] < dims[2]:
                kids.append((c, r))
        ones = 0
        for n, (c, r) in enumerate(kids):
            if n == len(kids) - 1 and ones == 0:
                bit = 1                                   # §10.1 implied
            else:
                if height == 1:
                    ctx = 48 + (c * 3 + min(ones, 2)) * 4 + entering(r)
                else:
                    ctx = ((min(height, 3) - 2) * 8 + c) * 3 + min(ones, 2)
                bit = rd[0].bit(om[ctx])
                st["bits"] += 1
            if bit:
                ones += 1
                node(l + 1, r)

    def leaves(o):
        kids = []
        for c in range(8):
            r = (o[0] + (c & 1), o[1] + ((c >> 1) & 1), o[2] + ((c >> 2) & 1))
            if r[0] < dims[0] and r[1] < dims[1] and r[2] < dims[2]:
                kids.append(r)
        seen = False
        for n, p in enumerate(kids):
            forced = n == len(kids) - 1 and not seen
            if not forced:
                st["bits"] += 1
            if leaf(p, forced):
                seen = True

    def leaf(p, forced):
        kp = morton_key(p)
        kind, dv = [2, 2, 2], [0, 0, 0]
        for a in range(3):
            if p[a] == dims[a] - 1:
                kind[a] = 0                               # the edge leaves the grid
                continue
            for b in range(3):
                if b != a and p[b] > 0:
                    r = add(add(p, a, 1), b, -1)
                    if morton_key(r) < kp:                # square rule
                        pb = add(p, b, -1)
                        dv[a] = X(pb, a) ^ X(pb, b) ^ X(r, b)
                        kind[a] = 1
                        break
        coded = [a for a in range(3) if kind[a] == 2]
        last_coded = coded[-1] if coded else -1
        derived_one = any(kind[a] == 1 and dv[a] for a in range(3))
        low = [add(p, a, -1) for a in range(3)]
        s_ = 0
        for a in range(3):
            if kind[a] == 1:
                bit = dv[a]
            elif kind[a] == 2:
                if forced and s_ == 0 and not derived_one and a == last_coded:
                    bit = 1
                else:
                    c1, c2 = (a + 1) % 3, (a + 2) % 3
                    ctx = ((((a * 2 + X(low[a], a)) * 4 + X(low[c1], a) + 2 * X(low[c2], a)) * 2
                            + (s_ != 0)) * 4 + X(low[c1], c1) + 2 * X(low[c2], c2))
                    bit = rd[1].bit(sm[ctx])
            else:
                bit = 0
            s_ |= bit << a
        if s_ == 0:
            if forced:
                raise IscError("StreamCorrupt", "symbol stream: the last leaf of a node of level d-1 at %r is "
                               "no point (§6.4.4)" % (p,), rd[1].offset + rd[1].pos)
            return False
        if len(points) == s.P:
            raise IscError("OctreeCount", "more than P = %d points (§6.4.4)" % s.P, rd[1].offset + rd[1].pos)
        if len(edges) + bin(s_).count("1") > s.E:
            raise IscError("SurfaceCounts", "symbols name more than E = %d edges (§6.4.4)" % s.E,
                           rd[1].offset + rd[1].pos)
        index[p] = len(points)
        points.append(p)
        sym.append(s_)
        first.append(len(edges))
        for a in range(3):
            if (s_ >> a) & 1:
                if not vv:
                    q.append(tvalue(p, a))
                edges.append((p[0], p[1], p[2], a))
        return True

    def tvalue(p, a):
        b1, b2 = (1, 2) if a == 0 else (0, 2) if a == 1 else (0, 1)
        pa = add(p, a, -1)
        h = [None, None]
        for i, b in enumerate((b1, b2)):
            pb = add(p, b, -1)
            pab = add(pa, b, -1)
            if X(pb, a):
                h[i] = Q(pb, a)
            elif (pa in index or pb in index) and X(pab, a):
                h[i] = Q(pab, a) - M
        if h[0] is not None and h[1] is not None:
            p1, p2 = add(p, b1, -1), add(p, b2, -1)
            dg = add(p1, b2, -1)
            if (p1 in index or p2 in index) and X(dg, a):
                z = Q(dg, a)
                pred = h[0] + h[1] - z
                ctx = 8 + min((abs(h[0] - z) + abs(h[1] - z)).bit_length(), 4)
            else:
                pred = (h[0] + h[1]) >> 1
                ctx = 3 + min(abs(h[0] - h[1]).bit_length(), 4)
        elif h[0] is not None or h[1] is not None:
            i = 0 if h[0] is not None else 1
            b = (b1, b2)[i]
            pred, ctx = h[i], 1
            pb, pbb = add(p, b, -1), add(p, b, -2)
            if X(pb, a) and X(pbb, a):
                pred, ctx = 2 * h[i] - Q(pbb, a), 2
            elif b < a and X(p, b):
                # the line through the column crossing and p's own crossing on (p, b)
                qb = Q(p, b)
                pred = ((2 * h[i] + 1) * (2 * qb + 1)) // (4 * qb + 2 + 4 * M)
                ctx = 13 + min(abs(h[i] - pred).bit_length(), 4)
        else:
            own = [b for b in range(a) if X(p, b)]
            if own:
                pred = Q(p, own[0])
                ctx = 18 + min(abs(pred - (M >> 1)).bit_length(), 4)
            else:
                mirrored = [M - 1 - Q(add(p, b, -1), b) for b in (b1, b2) if X(add(p, b, -1), b)]
                if mirrored:
                    pred = sum(mirrored) >> 1 if len(mirrored) == 2 else mirrored[0]
                    ctx = 23 + 2 * (len(mirrored) == 2) + (pred >= (M >> 1))
                else:
                    pred, ctx = M >> 1, 0
        qh = min(max(pred, 0), M - 1)
        if mode:
            z = (qh >> max(m - 4, 0)) * 27 + ctx
            nd = 1
            for _ in range(m):
                model = top[z * 16 + nd] if nd < 16 else mid[ctx * 256 + nd] if nd < 256 else deep[nd]
                nd = 2 * nd + rd[2].bit(model)
            return nd - M
        lo, hi = qh, M - 1 - qh
        sm_ = min(lo, hi)
        k = 0
        while k < m and rd[2].bit(tk[ctx * 17 + k]):
            k += 1
        v = 1
        for i in range(k - 1, -1, -1):
            v = 2 * v + rd[2].bit(tm[(ctx * 17 + k) * 16 + i])
        u = v - 1
        if u >= M:
            raise IscError("TValueRange", "vertex %d: residual index %d >= 2^m (§6.4.5)" % (len(q), u),
                           rd[2].offset + rd[2].pos)
        if u <= 2 * sm_:
            r = (u + 1) >> 1 if u & 1 else -(u >> 1)
        else:
            r = u - sm_ if hi > lo else sm_ - u
        return qh + r

    node(0, (0, 0, 0))
    if len(points) != s.P:
        raise IscError("OctreeCount", "codec-2 streams yield %d points, P = %d (§6.4.6)" % (len(points), s.P),
                       rd[1].offset + rd[1].pos)
    if len(edges) != s.E:
        raise IscError("SurfaceCounts", "symbols name %d edges, E = %d (§6.4.6)" % (len(edges), s.E),
                       rd[1].offset + rd[1].pos)
    if (st["bits"] + 7) // 8 != s.raw_size[0]:
        raise IscError("OctreePadding", "octree raw_size %d != %d, the bytes of the %d node bits (§6.4.6)"
                       % (s.raw_size[0], (st["bits"] + 7) // 8, st["bits"]), s.offset + 8 + 24)
    rd[0].finish()
    rd[1].finish()
    if vv:
        q = decode_voxel_values(rd[2], edges, g, m, s.isovalue, s.origin_inside)
    rd[2].finish()
    return edges, q


def _prefix_xor(x, nbits):
    sh = 1
    while sh < nbits:
        x ^= x << sh
        sh <<= 1
    return x


def path_signs(g, edges, origin_inside):
    """The signs of §10.4 along its paths (x-edges within a row, y-edges down column 0, z-edges
    down the corner column), with no consistency check, so defined for every edge set (§6.4.8).
    Returns S as recover_signs: S[k][j] is an int whose bit i is s(i, j, k)."""
    nx, ny, nz = g.nx, g.ny, g.nz
    full = (1 << nx) - 1
    cx = [dict() for _ in range(nz)]      # per slice: row j -> bit mask of crossed x-edges
    cy0 = [0] * nz                        # per slice: bit j = crossed((0, j, k), y)
    cz00 = 0                              # bit k = crossed((0, 0, k), z)
    for (i, j, k, a) in edges:
        if a == 0:
            cx[k][j] = cx[k].get(j, 0) | (1 << i)
        elif a == 1:
            if i == 0:
                cy0[k] |= 1 << j
        elif i == 0 and j == 0:
            cz00 |= 1 << k
    S = []
    for k in range(nz):
        s0 = origin_inside if k == 0 else (S[k - 1][0] & 1) ^ ((cz00 >> (k - 1)) & 1)
        cxk, cyk = cx[k], cy0[k]
        rows = [0] * ny
        for j in range(ny):
            if j > 0:
                s0 = (rows[j - 1] & 1) ^ ((cyk >> (j - 1)) & 1)
            mx = cxk.get(j)
            r = (_prefix_xor(mx << 1, nx) & full) if mx else 0
            rows[j] = r ^ full if s0 else r
        S.append(rows)
    return S


def _vv_bucket(x):
    """§6.4.8 H(x): x for x < 2, else two buckets per octave, capped at 31."""
    if x < 2:
        return x
    b = x.bit_length()
    return min(2 * (b - 1) + ((x >> (b - 2)) & 1), 31)


def decode_voxel_values(rd, edges, g, m, c, origin_inside):
    """§6.4.8: stream 2 (range decoder rd) as voxel values. edges: the crossed edges in vertex
    order, (i, j, k, a). Returns their q-values. Slice by slice in raster order: the signs of
    §10.4 along its paths, the end points (row bit masks), their distances."""
    nx, ny, nz = g.nx, g.ny, g.nz
    padded = g.padded
    sz = nx * ny
    S = path_signs(g, edges, origin_inside)
    # End points per slice: ends[k][j] = bit mask over i (padding points removed below).
    ends = [dict() for _ in range(nz)]
    for (i, j, k, a) in edges:
        ek = ends[k]
        if a == 0:
            ek[j] = ek.get(j, 0) | (3 << i)
        else:
            ek[j] = ek.get(j, 0) | (1 << i)
            if a == 1:
                ek[j + 1] = ek.get(j + 1, 0) | (1 << i)
            else:
                ek1 = ends[k + 1]
                ek1[j] = ek1.get(j, 0) | (1 << i)
    full = (1 << nx) - 1
    inner = full & ~1 & ~(1 << (nx - 1)) if padded else full
    vk = _ctx_models(194 * 17)
    vt = _ctx_models(194 * 17 * 4)
    vr = _ctx_models(17 * 16)
    bit = rd.bit
    D = {}                                # linear index (k*ny + j)*nx + i of an end point -> d
    for k in range(nz):
        ek = ends[k]
        if not ek or (padded and (k == 0 or k == nz - 1)):
            continue
        Sk = S[k]
        Sz = S[k - 1] if k > 0 else None
        for j in sorted(ek):
            if padded and (j == 0 or j == ny - 1):
                continue
            mask = ek[j] & inner
            row = Sk[j]
            rowy = Sk[j - 1] if j > 0 else 0
            rowz = Sz[j] if k > 0 else 0
            base = (k * ny + j) * nx
            while mask:
                low = mask & -mask
                mask ^= low
                i = low.bit_length() - 1
                w = base + i
                sw = (row >> i) & 1
                ns = ss = no = so = 0
                # lower neighbours w - e_x, w - e_y, w - e_z that are end points: decoded
                # before w (raster order); (present, linear index, its sign)
                for there, r, sr in ((i > 0, w - 1, (row >> (i - 1)) & 1 if i > 0 else 0),
                                     (j > 0, w - nx, (rowy >> i) & 1),
                                     (k > 0, w - sz, (rowz >> i) & 1)):
                    dn = D.get(r) if there else None
                    if dn is None:
                        continue
                    if sr == sw:
                        ns, ss = ns + 1, ss + dn
                    else:
                        no, so = no + 1, so + dn
                if ns:
                    cls = 1 + 32 * (ns >= 2) + _vv_bucket(ss // ns)
                elif no:
                    cls = 65 + _vv_bucket(so // no)
                else:
                    cls = 0
                ctx17 = (97 * sw + cls) * 17
                kk = 0
                while kk < 16 and bit(vk[ctx17 + kk]):
                    kk += 1
                u = 1                             # u = d + 1 = 2^kk + f
                if kk:
                    vb = (ctx17 + kk) * 4
                    u = 2 + bit(vt[vb + 1])
                    if kk >= 2:
                        u = 2 * u + bit(vt[vb + 2 + (u & 1)])
                        for x in range(kk - 3, -1, -1):
                            u = 2 * u + bit(vr[kk * 16 + x])
                D[w] = u - 1
    # q-values in vertex order (§8.2, §8.3)
    cc = math.ceil(c)
    M = 1 << m
    q = []
    for (i, j, k, a) in edges:
        ri, rj, rk = i + (a == 0), j + (a == 1), k + (a == 2)
        if padded and (i == 0 or j == 0 or k == 0 or i == nx - 1 or j == ny - 1 or k == nz - 1):
            q.append(M - 1)
            continue
        if padded and (ri == nx - 1 or rj == ny - 1 or rk == nz - 1):
            q.append(0)                   # ri, rj, rk >= 1 here
            continue
        sp = (S[k][j] >> i) & 1
        sr = (S[rk][rj] >> ri) & 1
        if sp == sr:
            q.append(0)                   # inconsistent edge set: §10.4 rejects the surface
            continue
        dp = D[(k * ny + j) * nx + i]
        dr = D[(rk * ny + rj) * nx + ri]
        vp = float(cc + dp if sp else cc - 1 - dp)
        vr_ = float(cc + dr if sr else cc - 1 - dr)
        t = (c - vp) / (vr_ - vp)
        q.append(min(math.floor(t * M), M - 1))
    return q


def recover_signs(g, edges, origin_inside):
    """§10.4. Returns S: S[k][j] is an int whose bit i is s(i, j, k).
    Works slice by slice on row bit masks; equal consecutive slices share one list."""
    nx, ny, nz = g.nx, g.ny, g.nz
    full = (1 << nx) - 1
    cx = [dict() for _ in range(nz)]
    cy = [dict() for _ in range(nz)]
    cz = [dict() for _ in range(nz)]
    tabs = (cx, cy, cz)
    for (i, j, k, a) in edges:
        dk = tabs[a][k]
        dk[j] = dk.get(j, 0) | (1 << i)
    bad = lambda where: IscError("EdgeSetInconsistent",
                                 "no sign field produces the edge set (%s) (§10.4)" % where)
    S = [None] * nz
    for k in range(nz):
        cxk, cyk = cx[k], cy[k]
        if k > 0 and not cz[k - 1]:
            # No z-edge between slices k-1 and k: the slices must have equal signs.
            if cxk != cx[k - 1] or cyk != cy[k - 1]:
                raise bad("slice %d" % k)
            S[k] = S[k - 1]
            continue
        rows = [0] * ny
        if k == 0:
            s0 = origin_inside
        else:
            s0 = (S[k - 1][0] & 1) ^ (cz[k - 1].get(0, 0) & 1)
        for j in range(ny):
            if j > 0:
                s0 = (rows[j - 1] & 1) ^ (cyk.get(j - 1, 0) & 1)
            mx = cxk.get(j)
            r = (_prefix_xor(mx << 1, nx) & full) if mx else 0
            if s0:
                r ^= full
            rows[j] = r
        for j in range(ny - 1):
            if rows[j] ^ rows[j + 1] != cyk.get(j, 0):
                raise bad("y-edges of row %d, slice %d" % (j, k))
        if k > 0:
            czk = cz[k - 1]
            prev = S[k - 1]
            for j in range(ny):
                if prev[j] ^ rows[j] != czk.get(j, 0):
                    raise bad("z-edges of row %d, slice %d" % (j, k - 1))
        S[k] = rows
    return S


# --- §11 tables -----------------------------------------------------------

FACES = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]]
FACE_U = [1, 1, 0, 0, 0, 0]
MINUS_FACES = 0b010101


def local_edge(n1, n2):
    lo = min(n1, n2)
    a, b, c = lo & 1, (lo >> 1) & 1, (lo >> 2) & 1
    x = n1 ^ n2
    if x == 1:
        return b + 2 * c
    if x == 2:
        return 4 + a + 2 * c
    return 8 + a + 2 * b


def local_grid_edge(e):
    """(di, dj, dk, axis) of local edge e relative to the cell origin (§11.1)."""
    if e < 4:
        return (0, e & 1, e >> 1, 0)
    if e < 8:
        return ((e - 4) & 1, 0, (e - 4) >> 1, 1)
    return ((e - 8) & 1, (e - 8) >> 1, 0, 2)


def edge_faces(e):
    if e < 4:
        return (1 << (2 + (e & 1))) | (1 << (4 + (e >> 1)))
    if e < 8:
        return (1 << ((e - 4) & 1)) | (1 << (4 + ((e - 4) >> 1)))
    return (1 << ((e - 8) & 1)) | (1 << (2 + ((e - 8) >> 1)))


EDGE_FACES = [edge_faces(e) for e in range(12)]


def allowed(a, b):
    """§11.3 may a cell's loop get the new edge between local edges a and b?"""
    shared = EDGE_FACES[a] & EDGE_FACES[b]
    if shared == 0:
        return True
    parallel = a // 4 == b // 4
    return parallel == (shared & MINUS_FACES == 0)


def clip(P):
    """§11.3 Triangulate(P): local-edge triangles, or None when it fails."""
    n = len(P)
    if n == 3:
        return [(P[0], P[1], P[2])]
    interior = [i for i in range(n) if EDGE_FACES[P[i - 1]] & EDGE_FACES[P[(i + 1) % n]] == 0]
    in_face = [i for i in range(n) if i not in interior and allowed(P[i - 1], P[(i + 1) % n])]
    for i in interior + in_face:
        rest = clip(P[:i] + P[i + 1:])
        if rest is not None:
            return [(P[i - 1], P[i], P[(i + 1) % n])] + rest
    return None


def _face_info(config):
    """Per face: ('seg', entry, exit) for 2 crossings, ('amb', W, C, e_in, e_out) for 4."""
    sc = [(config >> n) & 1 for n in range(8)]
    info = []
    for f in range(6):
        C = FACES[f]
        W = [local_edge(C[r], C[(r + 1) % 4]) for r in range(4)]
        X = [sc[C[r]] != sc[C[(r + 1) % 4]] for r in range(4)]
        ncross = sum(X)
        if ncross == 2:
            entry = next(W[r] for r in range(4) if X[r] and sc[C[r]] == 0)
            exit_ = next(W[r] for r in range(4) if X[r] and sc[C[r]] == 1)
            info.append(("seg", entry, exit_))
        elif ncross == 4:
            U = [r for r in range(4) if W[r] // 4 == FACE_U[f]]
            lower = [min(C[r], C[(r + 1) % 4]) for r in U]
            e_in = next(W[r] for r, lc in zip(U, lower) if sc[lc] == 1)
            e_out = next(W[r] for r, lc in zip(U, lower) if sc[lc] == 0)
            info.append(("amb", W, C, e_in, e_out))
    return sc, info


CONFIG_INFO = [_face_info(c) for c in range(256)]
# Per config: list of (e_in, e_out) of its ambiguous faces, in face order.
CONFIG_AMB = [[(x[3], x[4]) for x in CONFIG_INFO[c][1] if x[0] == "amb"] for c in range(256)]


def _build_cell(config, decisions):
    """Loops of one cell configuration and face decisions (bit n of decisions: n-th ambiguous
    face is inside connected). Returns the local-edge triangles of its loops in order."""
    sc, info = CONFIG_INFO[config]
    nxt = {}
    na = 0
    for x in info:
        if x[0] == "seg":
            nxt[x[1]] = x[2]
        else:
            _, W, C, _, _ = x
            connected = (decisions >> na) & 1
            na += 1
            for r in range(4):
                if connected and sc[C[r]] == 0:
                    nxt[W[r]] = W[(r - 1) % 4]
                if not connected and sc[C[r]] == 1:
                    nxt[W[(r - 1) % 4]] = W[r]
    done = set()
    result = []
    for e0 in sorted(nxt):
        if e0 in done:
            continue
        loop, e = [], e0
        while e not in done:
            done.add(e)
            loop.append(e)
            e = nxt[e]
        tri = clip(loop)
        if tri is None:
            raise AssertionError("§11.3: loop %r of configuration %d has no triangulation" % (loop, config))
        result.extend(tri)
    return result


def to_float32(w):
    """binary64 -> binary32, round to nearest even (§11.4; the §5 extent rule keeps w small)."""
    return struct.unpack("<f", struct.pack("<f", w))[0]


def _world(M, x, y, z):
    return [to_float32(((M[r][0] * x + M[r][1] * y) + M[r][2] * z) + M[r][3]) for r in range(3)]


class Mesh:
    def __init__(self, positions, triangles):
        self.positions = positions  # list of float (float32 values), x y z per vertex
        self.triangles = triangles  # list of int, 3 per triangle

    @property
    def vertex_count(self):
        return len(self.positions) // 3

    @property
    def triangle_count(self):
        return len(self.triangles) // 3

    def canonical_bytes(self):
        out = bytearray(struct.pack("<II", self.vertex_count, self.triangle_count))
        out += struct.pack("<%df" % len(self.positions), *self.positions) if self.positions else b""
        out += struct.pack("<%dI" % len(self.triangles), *self.triangles) if self.triangles else b""
        return bytes(out)

    def sha256(self):
        return hashlib.sha256(self.canonical_bytes()).hexdigest()


def decode_surface(f, s):
    """§1.4 step 2 for one surface. Returns a Mesh."""
    g = f.grid
    nx, ny, nz = g.nx, g.ny, g.nz
    if s.codec == 2:
        edges, q = decode_context(s, g)                 # §6.4
    else:
        st = [inflate(s.streams[k], s.raw_size[k], k, s.stream_offsets[k]) for k in range(3)]
        points = decode_octree(st[0], nx, ny, nz, s.P)
        edges, q = decode_symbols_and_t(points, st[1], st[2], g, s.E, s.m)
    S = recover_signs(g, edges, s.origin_inside)

    # vertex index of each crossed grid edge: key ((k*ny + j)*nx + i)*3 + a
    sx = 3
    sy = 3 * nx
    sz = 3 * nx * ny
    vertex = {}
    cells = set()
    cnx, cny, cnz = nx - 1, ny - 1, nz - 1
    for n, (i, j, k, a) in enumerate(edges):
        vertex[k * sz + j * sy + i * sx + a] = n
        # cells containing the edge
        if a == 0:
            cand = ((i, j, k), (i, j - 1, k), (i, j, k - 1), (i, j - 1, k - 1))
        elif a == 1:
            cand = ((i, j, k), (i - 1, j, k), (i, j, k - 1), (i - 1, j, k - 1))
        else:
            cand = ((i, j, k), (i - 1, j, k), (i, j - 1, k), (i - 1, j - 1, k))
        for (ci, cj, ck) in cand:
            if 0 <= ci < cnx and 0 <= cj < cny and 0 <= ck < cnz:
                cells.add((ck * ny + cj) * nx + ci)

    # local edge -> key offset
    loff = []
    for e in range(12):
        di, dj, dk, a = local_grid_edge(e)
        loff.append(dk * sz + dj * sy + di * sx + a)

    flip = g.det < 0
    cache = {}
    tris = []
    for cid in sorted(cells):
        i = cid % nx
        r = cid // nx
        j = r % ny
        k = r // ny
        Sk, Sk1 = S[k], S[k + 1]
        config = (((Sk[j] >> i) & 3) | (((Sk[j + 1] >> i) & 3) << 2)
                  | (((Sk1[j] >> i) & 3) << 4) | (((Sk1[j + 1] >> i) & 3) << 6))
        if config == 0 or config == 255:
            continue
        base = k * sz + j * sy + i * sx
        dec = 0
        for n, (e_in, e_out) in enumerate(CONFIG_AMB[config]):
            if q[vertex[base + loff[e_in]]] >= q[vertex[base + loff[e_out]]]:
                dec |= 1 << n
        key = (config, dec)
        res = cache.get(key)
        if res is None:
            res = cache[key] = _build_cell(config, dec)
        for (a, b, c) in res:
            va = vertex[base + loff[a]]
            vb = vertex[base + loff[b]]
            vc = vertex[base + loff[c]]
            if flip:
                tris.extend((va, vc, vb))
            else:
                tris.extend((va, vb, vc))
    if len(tris) // 3 != s.T:
        raise IscError("TriangleCount", "polygonization yields %d triangles, T = %d (§11)"
                       % (len(tris) // 3, s.T))

    # §11.4 positions
    M = g.affine
    den = float(1 << s.m)
    pos = []
    for (i, j, k, a), qn in zip(edges, q):
        x = [float(i), float(j), float(k)]
        x[a] += (qn + 0.5) / den
        pos.extend(_world(M, x[0], x[1], x[2]))
    return Mesh(pos, tris)


def load(path):
    with open(path, "rb") as fh:
        data = fh.read()
    return read_file(data)


def decode_file(path, surface=None):
    """Read the file and decode all surfaces (or only `surface`). Returns (IscFile, [Mesh])."""
    f = load(path)
    if surface is not None:
        if not 0 <= surface < len(f.surfaces):
            raise IscError("InvalidArgument", "surface %d does not exist (the file has %d)"
                           % (surface, len(f.surfaces)))
        sel = [surface]
    else:
        sel = range(len(f.surfaces))
    meshes = []
    for n in sel:
        try:
            meshes.append(decode_surface(f, f.surfaces[n]))
        except IscError as e:
            e.message = "surface %d: %s" % (n, e.message)
            raise
    return f, meshes, list(sel)


# ---------------------------------------------------------------------------
# Output


def _fmt(v):
    # '%.9g' round-trips every float32. NaN is written as C's printf does ('nan' / '-nan'
    # by sign bit); §11.4 does not define NaN positions, see README.
    if v != v:
        return "-nan" if math.copysign(1.0, v) < 0 else "nan"
    return "%.9g" % v


def _iso_name(c):
    r = repr(c)
    if r.endswith(".0"):
        r = r[:-2]
    return "iso_" + r


def write_obj(path, f, meshes, sel):
    lines = []
    base = 1
    for n, mesh in zip(sel, meshes):
        lines.append("o %s\n" % _iso_name(f.surfaces[n].isovalue))
        p = mesh.positions
        for v in range(0, len(p), 3):
            lines.append("v %s %s %s\n" % (_fmt(p[v]), _fmt(p[v + 1]), _fmt(p[v + 2])))
        t = mesh.triangles
        for x in range(0, len(t), 3):
            lines.append("f %d %d %d\n" % (t[x] + base, t[x + 1] + base, t[x + 2] + base))
        base += mesh.vertex_count
    tmp = path + ".tmp%d" % os.getpid()
    with open(tmp, "w", newline="\n") as fh:
        fh.write("".join(lines))
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Reference .isc v1 decoder written from the spec alone")
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("decode", help="decode IN.isc to an OBJ file")
    d.add_argument("input")
    d.add_argument("output")
    d.add_argument("--surface", type=int, default=None)
    h = sub.add_parser("hash", help="print per surface: index, vertices, triangles, sha256 of the canonical mesh")
    h.add_argument("input")
    c = sub.add_parser("check", help="read and decode every surface; print OK or the error")
    c.add_argument("input")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "decode":
            f, meshes, sel = decode_file(args.input, args.surface)
            write_obj(args.output, f, meshes, sel)
        elif args.cmd == "hash":
            f, meshes, sel = decode_file(args.input)
            for n, mesh in zip(sel, meshes):
                print("surface %d: vertices %d triangles %d sha256 %s"
                      % (n, mesh.vertex_count, mesh.triangle_count, mesh.sha256()))
        else:
            decode_file(args.input)
            print("OK")
    except IscError as e:
        sys.stderr.write("error: %s: %s\n" % (e.code, e.message))
        return 2
    except OSError as e:
        sys.stderr.write("error: Io: %s\n" % e)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

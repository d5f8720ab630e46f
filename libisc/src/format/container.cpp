// The .isc container (spec §3 header, §4 chunks, §5 GRID, §6 SURF, §7 meta).
// Reading checks every structural rule of those sections; stream contents
// are checked when a surface is decoded (§10, §11).
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "format/bytes.h"
#include "format/container.h"
#include "format/limits.h"
#include "isc/isc.h"
#include "util/atomic_file.h"
#include "util/read_file.h"

namespace isc {
namespace {

using detail::load_f64;
using detail::load_u16;
using detail::load_u32;

constexpr uint8_t kMagic[8] = {0x89, 'I', 'S', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr size_t kHeaderSize = 16;
constexpr size_t kGridPayload = 128;
constexpr size_t kSurfaceHeader = 48;

[[noreturn]] void fail(ErrorCode code, const std::string& name, int64_t offset, const std::string& what) {
  throw Error(code, name + ": byte " + std::to_string(offset) + ": " + what, offset);
}

uint32_t chunk_crc(const char type[4], const uint8_t* payload, size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(type), 4);
  // zlib's crc32 takes uInt lengths; feed in pieces.
  while (n > 0) {
    uInt piece = n > (1u << 30) ? (1u << 30) : uInt(n);
    crc = crc32(crc, payload, piece);
    payload += piece;
    n -= piece;
  }
  return uint32_t(crc);
}

bool is_letter(uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

std::string type_str(const uint8_t* t) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    if (t[i] >= 0x20 && t[i] < 0x7f) s += char(t[i]);
    else { char buf[8]; std::snprintf(buf, sizeof buf, "\\x%02X", t[i]); s += buf; }
  }
  return s;
}

}  // namespace

// §5 extent of row r: bounds |world[r]| over the grid box.
double affine_extent(const Affine& a, const std::array<uint32_t, 3>& dims, int r) {
  return std::fabs(a.m[r][0]) * (dims[0] - 1.0) + std::fabs(a.m[r][1]) * (dims[1] - 1.0) +
         std::fabs(a.m[r][2]) * (dims[2] - 1.0) + std::fabs(a.m[r][3]);
}

namespace {

Grid parse_grid(const uint8_t* p, size_t n, const std::string& name, int64_t off) {
  if (n != kGridPayload)
    fail(ErrorCode::ChunkSize, name, off - 8, "GRID length " + std::to_string(n) + " is not 128 (§5)");
  Grid g;
  uint64_t nxny = 1;
  for (int a = 0; a < 3; ++a) {
    uint32_t d = load_u32(p + 4 * a);
    if (d < limits::kMinDim || d > limits::kMaxDim)
      fail(ErrorCode::GridDims, name, off + 4 * a,
           std::string("GRID field ") + "xyz"[a] + "-dimension = " + std::to_string(d) + " is outside 2..32768 (§5)");
    g.dims[a] = d;
    if (a < 2) nxny *= d;
  }
  if (nxny > limits::kMaxSliceSize)
    fail(ErrorCode::GridDims, name, off, "GRID nx*ny = " + std::to_string(nxny) + " exceeds 2^25 (§9)");
  uint8_t vt = p[12];
  if (vt < 1 || vt > 8)
    fail(ErrorCode::GridVoxelType, name, off + 12, "GRID field voxel_type = " + std::to_string(vt) + " is not 1..8 (§5)");
  g.voxel_type = VoxelType(vt);
  uint8_t flags = p[13];
  if (flags & 0xFE)
    fail(ErrorCode::GridReserved, name, off + 13, "GRID field grid_flags has reserved bits set (§5)");
  g.padded = flags & 1;
  if (load_u16(p + 14) != 0)
    fail(ErrorCode::GridReserved, name, off + 14, "GRID reserved field at offset 14 is not zero (§5)");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      double v = load_f64(p + 16 + 8 * (4 * r + c));
      if (!std::isfinite(v))
        fail(ErrorCode::GridAffine, name, off + 16 + 8 * (4 * r + c), "GRID affine entry is not finite (§5)");
      g.affine.m[r][c] = v;
    }
  double det = g.affine.determinant();
  if (!std::isfinite(det))
    fail(ErrorCode::GridAffine, name, off + 16, "GRID affine determinant is not finite (§5)");
  if (det == 0.0) fail(ErrorCode::GridAffine, name, off + 16, "GRID affine is singular (determinant 0) (§5)");
  for (int r = 0; r < 3; ++r)
    if (!(affine_extent(g.affine, g.dims, r) <= 0x1p127))
      fail(ErrorCode::GridAffine, name, off + 16 + 32 * r,
           "GRID affine row " + std::to_string(r) + " maps the grid beyond 2^127, outside float32 positions (§5)");
  g.value_min = load_f64(p + 112);
  g.value_max = load_f64(p + 120);
  if (!std::isfinite(g.value_min) || !std::isfinite(g.value_max) || g.value_min > g.value_max)
    fail(ErrorCode::GridRange, name, off + 112, "GRID value range is not finite with min <= max (§5)");
  return g;
}

Surface parse_surface(const uint8_t* p, size_t n, const Grid& g, const std::string& name, int64_t off) {
  if (n < kSurfaceHeader)
    fail(ErrorCode::ChunkSize, name, off - 8, "SURF length " + std::to_string(n) + " is shorter than its 48-byte header (§6)");
  Surface s;
  s.isovalue = load_f64(p);
  if (!std::isfinite(s.isovalue)) fail(ErrorCode::SurfaceIsovalue, name, off, "SURF isovalue is not finite (§6)");
  s.tbits = p[8];
  if (s.tbits < 1 || s.tbits > 16)
    fail(ErrorCode::SurfaceTbits, name, off + 8, "SURF field tbits = " + std::to_string(s.tbits) + " is outside 1..16 (§6)");
  uint8_t codec = p[9];
  if (codec != uint8_t(Codec::Deflate) && codec != uint8_t(Codec::Context))  // §6 rule 4
    fail(ErrorCode::UnsupportedCodec, name, off + 9,
         "SURF field codec = " + std::to_string(codec) + " is not a defined codec (1 deflate, 2 context) (§6)");
  s.codec = Codec(codec);
  if (p[10] & 0xFC) fail(ErrorCode::SurfaceReserved, name, off + 10, "SURF field surface_flags has reserved bits set (§6)");
  s.origin_inside = p[10] & 1;
  s.voxel_values = (p[10] >> 1) & 1;
  if (s.voxel_values && s.codec != Codec::Context)  // §6 rule 5
    fail(ErrorCode::SurfaceReserved, name, off + 10,
         "SURF field surface_flags sets voxel_values (bit 1), which only codec 2 defines (§6, §6.4.8)");
  if (s.voxel_values && !(std::fabs(s.isovalue) <= 2147483648.0))  // §6 rule 5
    fail(ErrorCode::SurfaceIsovalue, name, off,
         "SURF isovalue is beyond 2^31 in magnitude, which voxel_values (surface_flags bit 1) does not allow (§6, §6.4.8)");
  if (p[11] != 0)
    fail(ErrorCode::SurfaceReserved, name, off + 11,
         "SURF field layout = " + std::to_string(p[11]) + " is reserved; version 1.0 defines only 0 (§6)");
  s.point_count = load_u32(p + 12);
  s.edge_count = load_u32(p + 16);
  s.triangle_count = load_u32(p + 20);
  uint64_t P = s.point_count, E = s.edge_count, T = s.triangle_count;
  uint64_t grid_points = uint64_t(g.dims[0]) * g.dims[1] * g.dims[2];
  auto counts = [&](const std::string& rule) {
    fail(ErrorCode::SurfaceCounts, name, off + 12,
         "SURF counts points=" + std::to_string(P) + " edges=" + std::to_string(E) + " triangles=" + std::to_string(T) +
             ": " + rule + " (§6)");
  };
  if (E > limits::kMaxEdges) counts("edges exceed 2^28");
  if (P > E || E > 3 * P) counts("need points <= edges <= 3*points");
  if (P > grid_points - 1) counts("more points than the grid has");
  if (T > 4 * E) counts("need triangles <= 4*edges");
  if ((P == 0) != (T == 0)) counts("an empty surface has no points, edges or triangles");
  uint64_t total = 0;
  for (int k = 0; k < 3; ++k) {
    s.raw_size[k] = load_u32(p + 24 + 8 * k);
    uint32_t comp = load_u32(p + 28 + 8 * k);
    if ((s.raw_size[k] == 0) != (comp == 0))
      fail(ErrorCode::StreamSize, name, off + 24 + 8 * k,
           "SURF stream " + std::to_string(k) + ": raw_size " + std::to_string(s.raw_size[k]) + " with comp_size " +
               std::to_string(comp) + "; an empty stream is stored with comp_size 0 and only then (§6.1)");
    total += comp;
  }
  if (kSurfaceHeader + total != n)
    fail(ErrorCode::ChunkSize, name, off - 8,
         "SURF length " + std::to_string(n) + " differs from 48 + stream sizes = " + std::to_string(kSurfaceHeader + total) +
             " (§6)");
  // §6.3 stream sizes follow from the counts.
  int d = 1;
  while ((uint32_t(1) << d) < std::max({g.dims[0], g.dims[1], g.dims[2]})) ++d;
  uint64_t tbytes = E * (s.tbits <= 8 ? 1 : 2);
  if (s.raw_size[1] != P)
    fail(ErrorCode::StreamSize, name, off + 32, "SURF symbols raw_size " + std::to_string(s.raw_size[1]) +
                                                    " differs from point_count " + std::to_string(P) + " (§6.3)");
  if (s.raw_size[2] != tbytes)
    fail(ErrorCode::StreamSize, name, off + 40,
         "SURF t-values raw_size " + std::to_string(s.raw_size[2]) + " differs from " + std::to_string(tbytes) +
             " (edges x " + (s.tbits <= 8 ? "1" : "2") + " bytes) (§6.3)");
  if ((P == 0 && s.raw_size[0] != 0) || (P > 0 && (s.raw_size[0] < 1 || s.raw_size[0] > uint64_t(d) * P)))
    fail(ErrorCode::StreamSize, name, off + 24,
         "SURF octree raw_size " + std::to_string(s.raw_size[0]) + " is outside " + (P ? "1.." + std::to_string(d * P) : "0") +
             " (§6.3)");
  const uint8_t* q = p + kSurfaceHeader;
  for (int k = 0; k < 3; ++k) {
    uint32_t comp = load_u32(p + 28 + 8 * k);
    s.stream[k].assign(q, q + comp);
    s.stream_offset[k] = off + int64_t(q - p);
    q += comp;
  }
  return s;
}

bool valid_utf8(const std::string& s) {
  size_t i = 0, n = s.size();
  while (i < n) {
    unsigned char c = s[i];
    int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > n) return false;
    uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k < len; ++k) {
      unsigned char d = s[i + k];
      if ((d >> 6) != 2) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
        (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += len;
  }
  return true;
}

std::string printable(const std::string& k) {
  std::string out;
  for (unsigned char c : k) {
    if (c >= 0x20 && c < 0x7f) out += char(c);
    else { char buf[8]; std::snprintf(buf, sizeof buf, "\\x%02X", c); out += buf; }
  }
  return out;
}

bool valid_key(const std::string& k) {
  if (k.empty() || k.size() > 64) return false;
  for (char c : k)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::vector<std::pair<std::string, std::string>> parse_meta(const uint8_t* p, size_t n, const std::string& name,
                                                            int64_t off) {
  std::vector<std::pair<std::string, std::string>> out;
  if (n > limits::kMaxMetaBytes)
    fail(ErrorCode::MetaFormat, name, off - 8, "meta length " + std::to_string(n) + " exceeds 1 MiB (§7)");
  std::set<std::string> seen;
  size_t i = 0;
  while (i < n) {
    size_t eol = i;
    while (eol < n && p[eol] != '\n') ++eol;
    if (eol == n) fail(ErrorCode::MetaFormat, name, off + int64_t(i), "meta line is not ended by LF (§7)");
    std::string line(reinterpret_cast<const char*>(p + i), eol - i);
    size_t eq = line.find('=');
    if (eq == std::string::npos) fail(ErrorCode::MetaFormat, name, off + int64_t(i), "meta line has no '=' (§7)");
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (!valid_key(key))
      fail(ErrorCode::MetaFormat, name, off + int64_t(i), "meta key '" + printable(key) + "' is not [a-z0-9_]{1,64} (§7)");
    if (!valid_utf8(value) || value.find('\r') != std::string::npos || value.find('\0') != std::string::npos)
      fail(ErrorCode::MetaFormat, name, off + int64_t(i + eq + 1),
           "meta value of '" + key + "' is not UTF-8 without CR and NUL (§7)");
    if (!seen.insert(key).second)
      fail(ErrorCode::MetaFormat, name, off + int64_t(i), "meta key '" + key + "' appears twice (§7)");
    out.emplace_back(key, value);
    i = eol + 1;
  }
  return out;
}

}  // namespace

const char* codec_name(Codec c) {
  switch (c) {
    case Codec::Deflate: return "deflate";
    case Codec::Context: return "context";
  }
  return "unknown";
}

size_t Surface::chunk_bytes() const {
  return 12 + kSurfaceHeader + stream[0].size() + stream[1].size() + stream[2].size();
}

File read_buffer(const uint8_t* data, size_t size, const std::string& name) {
  // §3 header
  if (size < kHeaderSize)
    fail(ErrorCode::Truncated, name, int64_t(size), "input ends inside the 16-byte file header (§3)");
  if (std::memcmp(data, kMagic, 8) != 0)
    fail(ErrorCode::BadMagic, name, 0, "not an .isc file: magic bytes differ from 89 49 53 43 0D 0A 1A 0A (§3)");
  uint16_t major = load_u16(data + 8);
  if (major != kFormatVersionMajor)
    fail(ErrorCode::UnsupportedVersion, name, 8,
         "format version " + std::to_string(major) + "." + std::to_string(load_u16(data + 10)) +
             " is not supported; this reader implements version 1.x (§3)");
  if (load_u32(data + 12) != 0) fail(ErrorCode::HeaderReserved, name, 12, "header_flags is not zero (§3)");

  File file;
  file.name = name;
  size_t pos = kHeaderSize;
  bool have_grid = false, have_meta = false, have_end = false;
  while (pos < size) {
    if (have_end) fail(ErrorCode::TrailingBytes, name, int64_t(pos), "bytes after the ENDF chunk (§4.2)");
    if (size - pos < 8) fail(ErrorCode::Truncated, name, int64_t(pos), "input ends inside a chunk header (§4)");
    uint32_t len = load_u32(data + pos);
    const uint8_t* type = data + pos + 4;
    if (len > limits::kMaxChunkLength)
      fail(ErrorCode::ChunkLength, name, int64_t(pos),
           "chunk '" + type_str(type) + "' length " + std::to_string(len) + " exceeds 2^31-1 (§4)");
    if (uint64_t(size - pos - 8) < uint64_t(len) + 4)
      fail(ErrorCode::Truncated, name, int64_t(pos),
           "chunk '" + type_str(type) + "' of length " + std::to_string(len) + " runs past the end of the input (§4)");
    const uint8_t* payload = data + pos + 8;
    int64_t poff = int64_t(pos + 8);
    uint32_t stored = load_u32(payload + len);
    if (stored != chunk_crc(reinterpret_cast<const char*>(type), payload, len))
      fail(ErrorCode::ChunkCrc, name, int64_t(pos + 8 + len), "chunk '" + type_str(type) + "' CRC-32 mismatch (§4)");
    bool letters = is_letter(type[0]) && is_letter(type[1]) && is_letter(type[2]) && is_letter(type[3]);
    bool critical = !letters || (type[0] >= 'A' && type[0] <= 'Z');
    std::string t = type_str(type);
    if (!have_grid && t != "GRID")
      fail(ErrorCode::ChunkOrder, name, int64_t(pos), "first chunk is '" + t + "', not GRID (§4.2)");
    if (t == "GRID") {
      if (have_grid) fail(ErrorCode::ChunkOrder, name, int64_t(pos), "second GRID chunk (§4.2)");
      file.grid = parse_grid(payload, len, name, poff);
      have_grid = true;
    } else if (t == "SURF") {
      if (file.surfaces.size() >= limits::kMaxSurfaces)
        fail(ErrorCode::SurfaceCounts, name, int64_t(pos), "more than 65535 surfaces (§9)");
      file.surfaces.push_back(parse_surface(payload, len, file.grid, name, poff));
    } else if (t == "meta") {
      if (have_meta) fail(ErrorCode::ChunkOrder, name, int64_t(pos), "second meta chunk (§4.2)");
      file.metadata = parse_meta(payload, len, name, poff);
      have_meta = true;
    } else if (t == "ENDF") {
      if (len != 0) fail(ErrorCode::ChunkSize, name, int64_t(pos), "ENDF length " + std::to_string(len) + " is not 0 (§4.2)");
      have_end = true;
    } else if (critical) {
      fail(ErrorCode::UnknownCriticalChunk, name, int64_t(pos),
           "unknown critical chunk '" + t + "'; a reader must reject it (§4.1)");
    } else {
      AncillaryChunk a;
      std::memcpy(a.type.data(), type, 4);
      a.payload.assign(payload, payload + len);
      file.ancillary.push_back(std::move(a));
    }
    pos += 12 + size_t(len);
  }
  if (!have_end) fail(ErrorCode::Truncated, name, int64_t(size), "input ends before the ENDF chunk (§4.2)");
  return file;
}

File read_file(const std::string& path) {
  std::vector<uint8_t> bytes = detail::read_whole_file(path);
  return read_buffer(bytes.data(), bytes.size(), path);
}

namespace {
void put_chunk(detail::ByteWriter& w, const char type[4], const std::vector<uint8_t>& payload) {
  if (payload.size() > limits::kMaxChunkLength)
    throw Error(ErrorCode::ChunkLength, std::string("chunk '") + std::string(type, 4) + "' payload exceeds 2^31-1 bytes (§4)");
  w.u32(uint32_t(payload.size()));
  w.raw(type, 4);
  w.raw(payload.data(), payload.size());
  w.u32(chunk_crc(type, payload.data(), payload.size()));
}
}  // namespace

namespace {
// Fields whose in-memory type is wider than the byte written (§5, §6).
void check_representable(const File& file) {
  uint8_t vt = uint8_t(file.grid.voxel_type);
  if (vt < 1 || vt > 8)
    throw Error(ErrorCode::GridVoxelType, "refusing to write: voxel_type " + std::to_string(vt) + " is not 1..8 (§5)");
  for (size_t i = 0; i < file.surfaces.size(); ++i) {
    const Surface& s = file.surfaces[i];
    if (s.tbits < 1 || s.tbits > 16)
      throw Error(ErrorCode::SurfaceTbits, "surface " + std::to_string(i) + ": tbits = " + std::to_string(s.tbits) +
                                               " is outside 1..16 (§6)");
    if (s.codec != Codec::Deflate && s.codec != Codec::Context)
      throw Error(ErrorCode::UnsupportedCodec, "surface " + std::to_string(i) + ": codec " + std::to_string(int(s.codec)) +
                                                   " is not defined by version 1.0 (§6)");
    for (int k = 0; k < 3; ++k)
      if (s.stream[k].size() > limits::kMaxChunkLength)
        throw Error(ErrorCode::ChunkLength, "surface " + std::to_string(i) + ": stream exceeds 2^31-1 bytes (§4)");
  }
  if (file.surfaces.size() > limits::kMaxSurfaces)
    throw Error(ErrorCode::SurfaceCounts, "refusing to write more than 65535 surfaces (§9)");
}

std::vector<uint8_t> serialize(const File& file);
}  // namespace

std::vector<uint8_t> detail::write_buffer_unchecked(const File& file) { return serialize(file); }

// §1.3: a writer fails rather than write a file a reader rejects. The bytes are
// checked by the reader itself, so writer and reader apply the same rules in
// the same order.
std::vector<uint8_t> write_buffer(const File& file) {
  check_representable(file);
  std::vector<uint8_t> bytes = serialize(file);
  try {
    read_buffer(bytes.data(), bytes.size(), "output");
  } catch (const Error& e) {
    throw Error(e.code(), std::string("refusing to write an invalid file: ") + e.what());
  }
  return bytes;
}

// decode() of an in-memory File: the same §3-§6 checks as reading it.
void check_surface_header(const File& file, size_t index) {
  File one;
  one.grid = file.grid;
  one.surfaces.push_back(file.surfaces[index]);
  check_representable(one);
  std::vector<uint8_t> bytes = serialize(one);
  try {
    read_buffer(bytes.data(), bytes.size(), file.name.empty() ? std::string("<memory>") : file.name);
  } catch (const Error& e) {
    throw Error(e.code(), std::string(e.what()) + " [in-memory surface " + std::to_string(index) + "]");
  }
}

namespace {
std::vector<uint8_t> serialize(const File& file) {
  detail::ByteWriter w;
  w.raw(kMagic, 8);
  w.u16(uint16_t(kFormatVersionMajor));
  w.u16(uint16_t(kFormatVersionMinor));
  w.u32(0);
  {
    detail::ByteWriter g;
    for (int a = 0; a < 3; ++a) g.u32(file.grid.dims[a]);
    g.u8(uint8_t(file.grid.voxel_type));
    g.u8(file.grid.padded ? 1 : 0);
    g.u16(0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) g.f64(file.grid.affine.m[r][c]);
    g.f64(file.grid.value_min);
    g.f64(file.grid.value_max);
    put_chunk(w, "GRID", g.bytes());
  }
  for (const Surface& s : file.surfaces) {
    detail::ByteWriter c;
    c.f64(s.isovalue);
    c.u8(uint8_t(s.tbits));
    c.u8(uint8_t(s.codec));
    c.u8(uint8_t((s.origin_inside ? 1 : 0) | (s.voxel_values ? 2 : 0)));
    c.u8(0);
    c.u32(s.point_count);
    c.u32(s.edge_count);
    c.u32(s.triangle_count);
    for (int k = 0; k < 3; ++k) {
      c.u32(s.raw_size[k]);
      c.u32(uint32_t(s.stream[k].size()));
    }
    for (int k = 0; k < 3; ++k) c.raw(s.stream[k].data(), s.stream[k].size());
    put_chunk(w, "SURF", c.bytes());
  }
  if (!file.metadata.empty()) {
    detail::ByteWriter m;
    for (const auto& [k, v] : file.metadata) {
      if (!valid_key(k)) throw Error(ErrorCode::MetaFormat, "meta key '" + k + "' is not [a-z0-9_]{1,64} (§7)");
      if (!valid_utf8(v) || v.find_first_of(std::string("\n\r\0", 3)) != std::string::npos)
        throw Error(ErrorCode::MetaFormat, "meta value of '" + k + "' is not UTF-8 without LF, CR and NUL (§7)");
      m.raw(k.data(), k.size());
      m.u8('=');
      m.raw(v.data(), v.size());
      m.u8('\n');
    }
    put_chunk(w, "meta", m.bytes());
  }
  for (const AncillaryChunk& a : file.ancillary) put_chunk(w, a.type.data(), a.payload);
  put_chunk(w, "ENDF", {});
  return std::move(w.bytes());
}
}  // namespace

void write_file(const std::string& path, const File& file, const WriteOptions& options) {
  std::vector<uint8_t> bytes = write_buffer(file);
  detail::write_file_atomic(path, bytes.data(), bytes.size(), options.overwrite);
}

}  // namespace isc

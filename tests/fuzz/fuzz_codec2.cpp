// Fuzz target: the codec-2 ("context", spec §6.4) decoder and the
// polygonization behind it (§10.4, §11), aimed at directly: the input is not
// an .isc file but a small grid, the surface counts and the three range-coded
// streams, from which the harness builds a complete, CRC-correct file
// (GRID, one SURF with codec 2, ENDF; §3-§6) and reads and decodes it through
// the public API (isc::read_buffer, isc::decode).
//
// Input layout (little-endian; missing bytes read as 0):
//   0..2   nx, ny, nz = 2 + (byte & 127) % 39    (2..40 each); bit 7 of byte 0:
//          "auto" counts, P and E from the decoder (below), bytes 4-7 unused;
//          bit 7 of byte 1: voxel_values (§6.4.8: stream 2 holds voxel values);
//          bit 7 of byte 2: grid_flags.padded (§8.3: padding points, §6.4.8)
//   3      bits 0-3: m - 1 (tbits 1..16); bit 4: origin_inside (§6.2);
//          bit 5: raw_size[0] from bytes 8-9, else "auto" (below);
//          bit 6: triangle_count from bytes 10-11, else "auto";
//          bit 7: an affine with a negative determinant (§11.5 winding)
//   4-5    P = u16 % (min(N - 1, 4096) + 1)      (§6 rule 7: P <= N - 1)
//   6-7    E = P + u16 % (2P + 1)                (P <= E <= 3P)
//   8-9    raw_size[0] when bit 5 is set (taken as is: §6.3 may reject it)
//   10-11  triangle_count T when bit 6 is set (taken as is: §6 rule 7 may reject it)
//   12-13  length of stream 0, 14-15 length of stream 1 (each clamped to what is left)
//   16..   stream 0, stream 1, then stream 2 = the rest
// raw_size[1] = P and raw_size[2] = E or 2E (§6.3), so the reader's size rules
// hold. "auto" raw_size[0]: the file is first built with raw_size[0] = 1; when
// the decoder rejects it with OctreePadding (§6.4.6 rule 3), its message names
// the size the decoded node bits need and the file is built once more with it,
// so that inputs get past rule 3 to rule 4 (every byte read), §10.4 and §11.
// "auto" counts likewise: first P = min(N - 1, 4096), E = 3P, then the point
// and edge counts the decoder names (OctreeCount, SurfaceCounts: rules 1-2),
// and stream ends that fit: a stream the decoder finds cut short is extended
// by zero bytes, one with bytes after its last one is cut there (§6.4.2
// rules 1 and 3), so that mutated streams, which decode to other point sets
// and end elsewhere, still reach the polygonization.
// "auto" T: the triangle count of the decoded code list (count-only
// polygonization), so that accepted inputs reach the full mesh. The retries
// take their numbers from the decoder's messages and error offsets: should a
// message change, such inputs are only rejected earlier (less coverage, no
// false failure).
//
// Properties: the public decoder fails exactly when the internal stages do,
// with the same error code; a decoded surface is a consistent mesh
// (mesh_check.h) with T triangles, and a T other than the polygonization's
// count gives TriangleCount; the decoded code list re-encodes with codec 2
// to a surface that decodes to the same list (and the same raw_size[0]), and
// with codec 1 to a surface that decodes to the same mesh, bit for bit (§6.4:
// the mesh does not depend on the codec).
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <zlib.h>

#include "codec/codelist.h"
#include "format/bytes.h"
#include "fuzz_util.h"
#include "isc/isc.h"
#include "mesh_check.h"

namespace {
const char kTarget[] = "fuzz_codec2";
constexpr uint32_t kMaxPoints = 4096;
constexpr int kMaxAttempts = 24;  // decodes of one input (Stage 1 retries)
constexpr double kIsovalue = 0.5;

struct Params {
  std::array<uint32_t, 3> dims{};
  int tbits = 1;
  bool origin_inside = false, negative_det = false, voxel_values = false, padded = false;
  uint32_t P = 0, E = 0;
  uint32_t raw0 = 1, T = 0;
  bool raw0_given = false, T_given = false, auto_counts = false;
  std::vector<uint8_t> stream[3];
  int grown[3] = {0, 0, 0};  // "auto" stream ends: times a stream was extended
};

// The largest P the input can ask for: §6 rule 7 (P <= N - 1), and a few thousand.
uint32_t max_points(const std::array<uint32_t, 3>& d) {
  return uint32_t(std::min<uint64_t>(uint64_t(d[0]) * d[1] * d[2] - 1, kMaxPoints));
}

void chunk(isc::detail::ByteWriter& w, const char type[4], const std::vector<uint8_t>& payload) {
  w.u32(uint32_t(payload.size()));
  w.raw(type, 4);
  w.raw(payload.data(), payload.size());
  uLong crc = crc32(0, reinterpret_cast<const Bytef*>(type), 4);
  if (!payload.empty()) crc = crc32(crc, payload.data(), uInt(payload.size()));
  w.u32(uint32_t(crc));  // §4: CRC-32 of type + payload
}

// The .isc bytes of the parameters (§3 header, §5 GRID, §6 SURF, §4.2 ENDF).
std::vector<uint8_t> build_file(const Params& p) {
  isc::detail::ByteWriter w;
  static const uint8_t kMagic[8] = {0x89, 'I', 'S', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
  w.raw(kMagic, 8);
  w.u16(1);  // version_major
  w.u16(0);  // version_minor
  w.u32(0);  // header_flags

  isc::detail::ByteWriter g;
  for (int a = 0; a < 3; ++a) g.u32(p.dims[a]);
  g.u8(1);  // voxel_type u8
  g.u8(p.padded ? 1 : 0);  // grid_flags
  g.u16(0);
  const double sx = p.negative_det ? -0.5 : 0.5;
  const double m[12] = {sx, 0, 0, 3, 0, 1.5, 0, -2, 0, 0, 2, 1};
  for (double v : m) g.f64(v);
  g.f64(0);  // value_min
  g.f64(1);  // value_max
  chunk(w, "GRID", g.bytes());

  isc::detail::ByteWriter s;
  s.f64(kIsovalue);
  s.u8(uint8_t(p.tbits));
  s.u8(2);  // codec: context (§6.4)
  s.u8(uint8_t((p.origin_inside ? 1 : 0) | (p.voxel_values ? 2 : 0)));  // surface_flags
  s.u8(0);  // layout
  s.u32(p.P);
  s.u32(p.E);
  s.u32(p.T);
  const uint32_t raw[3] = {p.raw0, p.P, p.tbits <= 8 ? p.E : 2 * p.E};  // §6.3
  for (int k = 0; k < 3; ++k) {
    s.u32(raw[k]);
    s.u32(uint32_t(p.stream[k].size()));
  }
  for (int k = 0; k < 3; ++k) s.raw(p.stream[k].data(), p.stream[k].size());
  chunk(w, "SURF", s.bytes());
  chunk(w, "ENDF", {});
  return std::move(w.bytes());
}

Params parse(const uint8_t* data, size_t size) {
  auto byte = [&](size_t i) -> uint32_t { return i < size ? data[i] : 0; };
  auto u16 = [&](size_t i) -> uint32_t { return byte(i) | (byte(i + 1) << 8); };
  Params p;
  for (int a = 0; a < 3; ++a) p.dims[a] = 2 + (byte(size_t(a)) & 0x7F) % 39;
  p.auto_counts = byte(0) >> 7;
  p.voxel_values = byte(1) >> 7;
  p.padded = byte(2) >> 7;
  const uint32_t f = byte(3);
  p.tbits = int(f & 15) + 1;
  p.origin_inside = (f >> 4) & 1;
  p.raw0_given = (f >> 5) & 1;
  p.T_given = (f >> 6) & 1;
  p.negative_det = (f >> 7) & 1;
  p.P = p.auto_counts ? max_points(p.dims) : u16(4) % (max_points(p.dims) + 1);
  p.E = p.auto_counts ? 3 * p.P : p.P + u16(6) % (2 * p.P + 1);
  p.raw0 = p.P == 0 ? 0 : 1;
  if (p.raw0_given) p.raw0 = u16(8);
  p.T = p.T_given ? u16(10) : p.P == 0 ? 0 : 1;
  size_t pos = std::min<size_t>(size, 16);
  const size_t want[2] = {u16(12), u16(14)};
  for (int k = 0; k < 3; ++k) {
    const size_t n = k < 2 ? std::min(want[k], size - pos) : size - pos;
    p.stream[k].assign(data + pos, data + pos + n);
    pos += n;
  }
  return p;
}

// The number right after `key` in an error message, or 0 when there is none.
uint32_t number_after(const isc::Error& e, const char* key) {
  const char* at = std::strstr(e.what(), key);
  if (!at) return 0;
  const char* digits = at + std::strlen(key);
  if (*digits < '0' || *digits > '9') return 0;
  const unsigned long v = std::strtoul(digits, nullptr, 10);
  return v > 0xFFFFFFFFul ? 0 : uint32_t(v);
}

// For the values the input leaves to the harness: takes the count or size
// the decoder names in its message (OctreeCount "streams yield N points",
// SurfaceCounts "symbols name N crossed edges", OctreePadding "differs from
// N bytes": §6.4.6 rules 1-3, checked in this order) and returns true when
// `p` changed, so that the input gets past that rule. A message that does
// not name the number leaves the input rejected there.
bool adjust(Params* p, const isc::File& file, const isc::Error& e, bool* raw0_fixed) {
  if (e.code() == isc::ErrorCode::OctreeCount && p->auto_counts) {
    const uint32_t n = number_after(e, "streams yield ");
    if (n == 0 || n == p->P || n > max_points(p->dims)) return false;
    p->P = n;
    p->E = 3 * n;  // the decoder then names the edges (each point has 1..3)
    if (!p->raw0_given) p->raw0 = 1;
    if (!p->T_given) p->T = 1;
    return true;
  }
  if (e.code() == isc::ErrorCode::SurfaceCounts && p->auto_counts) {
    const uint32_t n = number_after(e, "symbols name ");
    if (n < p->P || n > 3 * p->P || n == p->E) return false;
    p->E = n;
    return true;
  }
  if (e.code() == isc::ErrorCode::StreamCorrupt && p->auto_counts && e.offset() >= 0) {
    // §6.4.2 rules 1 and 3: a stream cut short gets 64 zero bytes more (at
    // most 8 times), a stream with bytes after the decoder's last byte loses
    // them. The stream is the one the message names; the position is the
    // error's file offset.
    static const char* const kNames[3] = {"octree stream (byte ", "symbol stream (byte ", "t-value stream (byte "};
    for (int k = 0; k < 3; ++k) {
      if (!std::strstr(e.what(), kNames[k]) || file.surfaces[0].stream_offset[k] < 0) continue;
      const int64_t pos = e.offset() - file.surfaces[0].stream_offset[k];
      const int64_t n = int64_t(p->stream[k].size());
      if ((std::strstr(e.what(), "cut short") || std::strstr(e.what(), "shorter than")) && pos == n &&
          p->grown[k] < 8) {
        p->stream[k].resize(size_t(n) + 64, 0);
        ++p->grown[k];
        return true;
      }
      if (std::strstr(e.what(), "after the last byte") && pos >= 4 && pos < n) {
        p->stream[k].resize(size_t(pos));
        return true;
      }
      return false;
    }
    return false;
  }
  if (e.code() == isc::ErrorCode::OctreePadding && !p->raw0_given) {
    const uint32_t n = number_after(e, "differs from ");
    if (n == 0 || n == p->raw0 || n > uint64_t(isc::detail::octree_depth(p->dims)) * p->P) return false;  // §6.3
    p->raw0 = n;
    *raw0_fixed = true;
    return true;
  }
  return false;
}

std::string code_name(isc::ErrorCode c) { return isc::error_code_name(c); }

// The public decoder must fail with `code` (the internal stages did).
void expect_decode_error(const isc::File& file, isc::ErrorCode code, const char* stage) {
  try {
    (void)isc::decode(file, 0);
  } catch (const isc::Error& e) {
    if (e.code() != code) {
      isc_fuzz::fail(kTarget, std::string("isc::decode fails with ") + code_name(e.code()) + ", " + stage + " with " +
                                  code_name(code) + ": " + e.what());
    }
    return;
  }
  isc_fuzz::fail(kTarget, std::string("isc::decode accepts a surface that ") + stage + " rejects (" + code_name(code) + ")");
}

bool same_list(const isc::detail::CodeList& a, const isc::detail::CodeList& b) {
  return a.points == b.points && a.symbols == b.symbols && a.tcodes == b.tcodes;
}

bool same_mesh(const isc::Mesh& a, const isc::Mesh& b) {
  return a.triangles == b.triangles && a.positions.size() == b.positions.size() &&
         (a.positions.empty() ||
          std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(float)) == 0);
}

// Reads the built file; false when the reader rejects it (a reading rule of
// §3-§6 broke, e.g. an empty stream: §6 rule 8).
bool read(const Params& p, isc::File* file) {
  const std::vector<uint8_t> bytes = build_file(p);
  try {
    *file = isc::read_buffer(bytes.data(), bytes.size(), "codec2.isc");
  } catch (const isc::Error&) {
    return false;
  }
  if (file->surfaces.size() != 1) isc_fuzz::fail(kTarget, "the built file does not read back with one surface");
  return true;
}

void check_reencode(const isc::File& file, const isc::detail::CodeList& list, uint64_t triangles,
                    const isc::Mesh& mesh) {
  const isc::Surface& s = file.surfaces[0];
  // Codec 2 again: the same code list, and the same §10.1 octree size.
  isc::File again = file;
  try {
    isc::Surface c2 = isc::detail::pack_surface(file.grid, list, s.isovalue, s.tbits, s.origin_inside, 1,
                                                isc::Codec::Context);
    if (c2.raw_size != s.raw_size) isc_fuzz::fail(kTarget, "codec-2 re-encoding has other raw sizes (§6.3, §6.4)");
    c2.triangle_count = uint32_t(triangles);
    again.surfaces[0] = c2;
    const isc::detail::CodeList back = isc::detail::decode_code_list(again.grid, c2, "re-encoded");
    if (!same_list(back, list)) isc_fuzz::fail(kTarget, "codec-2 re-encoding decodes to another code list");
    if (!same_mesh(isc::decode(again, 0), mesh)) isc_fuzz::fail(kTarget, "codec-2 re-encoding decodes to another mesh");
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("a decoded code list does not re-encode with codec 2: ") + e.what());
  }
  // Codec 1: the same mesh (§6.4: the decoded code list, and so the mesh, is the same with either codec).
  try {
    isc::Surface c1 = isc::detail::pack_surface(file.grid, list, s.isovalue, s.tbits, s.origin_inside, 1,
                                                isc::Codec::Deflate);
    c1.triangle_count = uint32_t(triangles);
    again.surfaces[0] = c1;
    if (!same_mesh(isc::decode(again, 0), mesh)) isc_fuzz::fail(kTarget, "codec-1 re-encoding decodes to another mesh");
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("a decoded code list does not re-encode with codec 1: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Params p = parse(data, size);
  isc::File file;
  if (!read(p, &file)) return 0;

  // Stage 1: the code list (§6.4.6), retried with the counts and the
  // raw_size[0] the decoder names when the input leaves them to the harness.
  isc::detail::CodeList list;
  bool raw0_fixed = false;
  for (int attempt = 0;; ++attempt) {
    try {
      list = isc::detail::decode_code_list(file.grid, file.surfaces[0], "codec2.isc: surface 0");
      break;
    } catch (const isc::Error& e) {
      if (e.code() == isc::ErrorCode::OctreePadding && raw0_fixed) {
        isc_fuzz::fail(kTarget, std::string("OctreePadding again with the size the decoder named: ") + e.what());
      }
      if (attempt == kMaxAttempts || !adjust(&p, file, e, &raw0_fixed)) {
        expect_decode_error(file, e.code(), "the codec-2 decoder");
        return 0;
      }
      if (!read(p, &file)) {
        // A raw_size[0] or T the input gives may not fit the new counts (§6.3,
        // §6 rule 7); the values the decoder names always do.
        if (p.raw0_given || p.T_given) return 0;
        isc_fuzz::fail(kTarget, std::string("the reader rejects the counts the decoder names: ") + e.what());
      }
    }
  }
  if (list.points.size() != p.P || list.symbols.size() != p.P || list.tcodes.size() != p.E) {
    isc_fuzz::fail(kTarget, "the decoder returns a code list of other counts than P and E");
  }

  // Stage 2: signs and triangle count (§10.4, §11).
  uint64_t triangles = 0;
  try {
    const isc::Surface& s = file.surfaces[0];
    triangles = isc::detail::polygonize(file.grid, list, s.origin_inside, s.tbits, true, 0, "codec2.isc: surface 0")
                    .triangles;
  } catch (const isc::Error& e) {
    expect_decode_error(file, e.code(), "count-only polygonization");
    return 0;
  }
  if (p.P > 0 && triangles == 0) isc_fuzz::fail(kTarget, "a non-empty code list polygonizes to no triangle (§6 rule 7)");
  if (triangles > 4ull * p.E) isc_fuzz::fail(kTarget, "more than 4E triangles (§6 rule 7)");

  // Stage 3: the full mesh through the public decoder.
  if (!p.T_given) {
    p.T = uint32_t(triangles);
    if (!read(p, &file)) isc_fuzz::fail(kTarget, "the reader rejects the triangle count polygonization gives");
  }
  isc::Mesh mesh;
  try {
    mesh = isc::decode(file, 0);
  } catch (const isc::Error& e) {
    if (p.T != triangles && e.code() == isc::ErrorCode::TriangleCount) return 0;  // §11
    isc_fuzz::fail(kTarget, std::string("isc::decode rejects a surface whose stages pass: ") + e.what());
  }
  if (p.T != triangles) isc_fuzz::fail(kTarget, "isc::decode accepts T = " + std::to_string(p.T) + ", polygonization gives " +
                                                    std::to_string(triangles));
  isc_fuzz::check_decoded_mesh(kTarget, file.surfaces[0], mesh);
  check_reencode(file, list, triangles, mesh);
  return 0;
}

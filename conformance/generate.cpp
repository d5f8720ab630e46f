// Builds the conformance vectors (see README.md). Valid vectors come from
// isc::encode on synthetic volumes, or from code lists built here where the
// q-values must be chosen exactly (face decisions, ties, centre vertices).
// Invalid vectors start from a valid file and break exactly one rule; every
// CRC is recomputed after the edit unless the CRC is the rule.
//
// Everything here must be deterministic: volumes use exact arithmetic, no
// libm, no clocks, no hash-ordered containers.
#include "generate.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include "codec/codelist.h"
#include "codec/context.h"
#include "codec/context_coder.h"
#include "codec/voxel_values.h"
#include "format/bytes.h"
#include "format/container.h"
#include "sha256.h"

namespace isc::conformance {
namespace {

using Bytes = std::vector<uint8_t>;
using detail::get_f64;  // format/bytes.h
using detail::get_u32;
using detail::put_f64;
using detail::put_u16;
using detail::put_u32;
using Dims = std::array<uint32_t, 3>;

[[noreturn]] void die(const std::string& what) { throw std::runtime_error("isc_conformance_gen: " + what); }

// ---- Little-endian edits (§1.2) ---------------------------------------------

void append_u32(Bytes& b, uint32_t v) {
  for (int s = 0; s < 4; ++s) b.push_back(uint8_t(v >> (8 * s)));
}
Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

// ---- Chunks (§4) ------------------------------------------------------------

struct Chunk {
  std::string type;  // 4 bytes
  Bytes payload;
};

uint32_t chunk_crc(const std::string& type, const Bytes& payload) {
  uLong c = crc32(0L, Z_NULL, 0);
  c = crc32(c, reinterpret_cast<const Bytef*>(type.data()), 4);
  if (!payload.empty()) c = crc32(c, payload.data(), uInt(payload.size()));
  return uint32_t(c);
}

Bytes file_header(uint16_t major = 1, uint16_t minor = 0, uint32_t flags = 0) {
  Bytes h = {0x89, 'I', 'S', 'C', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 0, 0, 0, 0, 0};
  put_u16(h, 8, major);
  put_u16(h, 10, minor);
  put_u32(h, 12, flags);
  return h;
}

Bytes chunk_bytes(const Chunk& c) {
  if (c.type.size() != 4) die("chunk type '" + c.type + "' is not 4 bytes");
  Bytes out;
  append_u32(out, uint32_t(c.payload.size()));
  out.insert(out.end(), c.type.begin(), c.type.end());
  out.insert(out.end(), c.payload.begin(), c.payload.end());
  append_u32(out, chunk_crc(c.type, c.payload));
  return out;
}

Bytes join(const std::vector<Chunk>& chunks, Bytes header = file_header()) {
  for (const Chunk& c : chunks) {
    Bytes b = chunk_bytes(c);
    header.insert(header.end(), b.begin(), b.end());
  }
  return header;
}

// Chunks of a file this program wrote (no checks beyond staying in bounds).
std::vector<Chunk> split(const Bytes& f) {
  std::vector<Chunk> out;
  size_t pos = 16;
  while (pos < f.size()) {
    uint32_t len = get_u32(f, pos);
    if (pos + 12 + size_t(len) > f.size()) die("split: bad input");
    Chunk c;
    c.type.assign(f.begin() + long(pos + 4), f.begin() + long(pos + 8));
    c.payload.assign(f.begin() + long(pos + 8), f.begin() + long(pos + 8 + len));
    out.push_back(std::move(c));
    pos += 12 + size_t(len);
  }
  return out;
}

// Byte offset of chunk `index` in a file.
size_t chunk_offset(const Bytes& f, size_t index) {
  size_t pos = 16;
  for (size_t n = 0; n < index; ++n) pos += 12 + size_t(get_u32(f, pos));
  return pos;
}

size_t find_chunk(const std::vector<Chunk>& chunks, const std::string& type, size_t nth = 0) {
  for (size_t i = 0; i < chunks.size(); ++i)
    if (chunks[i].type == type && nth-- == 0) return i;
  die("no chunk " + type);
}

// ---- Volumes and surfaces -----------------------------------------------------

template <class T, class F>
Volume make_volume(Dims d, VoxelType type, F f) {
  Volume v;
  v.dims = d;
  v.type = type;
  v.data.resize(size_t(d[0]) * d[1] * d[2] * sizeof(T));
  for (uint32_t k = 0; k < d[2]; ++k)
    for (uint32_t j = 0; j < d[1]; ++j)
      for (uint32_t i = 0; i < d[0]; ++i) {
        T x = T(f(i, j, k));
        std::memcpy(&v.data[((size_t(k) * d[1] + j) * d[0] + i) * sizeof(T)], &x, sizeof(T));
      }
  v.source = "conformance";
  return v;
}

// u8 volume of value 0 but 200 at the one grid point p.
Volume one_point(Dims d, Dims p) {
  return make_volume<uint8_t>(d, VoxelType::U8, [p](auto i, auto j, auto k) {
    return (i == p[0] && j == p[1] && k == p[2]) ? 200.0 : 0.0;
  });
}

// Squared distance from the centre c2/2 in doubled (so integer) coordinates.
int64_t d2(uint32_t i, uint32_t j, uint32_t k, int cx2, int cy2, int cz2) {
  int64_t a = 2 * int64_t(i) - cx2, b = 2 * int64_t(j) - cy2, c = 2 * int64_t(k) - cz2;
  return a * a + b * b + c * c;
}

template <class T>
double clampv(double x) {
  return std::min(std::max(x, double(std::numeric_limits<T>::lowest())), double(std::numeric_limits<T>::max()));
}

// §6.1 with fixed settings (zlib level 9, default strategy), so that the
// vectors do not change when the library tunes its own deflate parameters:
// they change only when what the streams mean changes.
Bytes zdeflate(const Bytes& raw) {
  if (raw.empty()) return {};
  uLongf n = compressBound(uLong(raw.size()));
  Bytes out(n);
  if (compress2(out.data(), &n, raw.data(), uLong(raw.size()), 9) != Z_OK) die("compress2 failed");
  out.resize(n);
  return out;
}

Bytes zinflate(const Bytes& comp, uint32_t raw_size) { return detail::inflate_stream(comp, raw_size, "generator"); }

// Other valid ways to write a zlib stream (§6.1): any level and strategy, and
// with `sync`, one Z_SYNC_FLUSH after every input byte (many blocks, each
// followed by an empty stored block).
Bytes zdeflate_with(const Bytes& raw, int level, int strategy, bool sync) {
  if (raw.empty()) return {};
  z_stream zs{};
  if (deflateInit2(&zs, level, Z_DEFLATED, 15, 9, strategy) != Z_OK) die("deflateInit2 failed");
  Bytes out(deflateBound(&zs, uLong(raw.size())) + 6 * raw.size() + 64);
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  int rc = Z_OK;
  for (size_t i = 0; sync && i < raw.size() && rc == Z_OK; ++i) {
    zs.next_in = const_cast<Bytef*>(&raw[i]);
    zs.avail_in = 1;
    rc = deflate(&zs, Z_SYNC_FLUSH);
  }
  if (!sync) {
    zs.next_in = const_cast<Bytef*>(raw.data());
    zs.avail_in = uInt(raw.size());
  }
  if (rc == Z_OK) rc = deflate(&zs, Z_FINISH);
  const size_t n = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) die("deflate failed");
  out.resize(n);
  return out;
}

// The zlib header (CMF, FLG) with the given CINFO and FLEVEL, FDICT = 0 and a valid FCHECK.
Bytes with_zlib_header(Bytes z, int cinfo, int flevel) {
  z.at(0) = uint8_t(cinfo << 4 | 8);
  const int flg = flevel << 6;
  z.at(1) = uint8_t(flg + (31 - (z[0] * 256 + flg) % 31) % 31);
  return z;
}

File enc(const Volume& v, std::vector<double> iso, int m = 8, bool close = false,
         std::vector<std::pair<std::string, std::string>> meta = {}) {
  EncodeOptions o;
  o.isovalues = std::move(iso);
  o.tbits = m;
  o.close = close;
  o.metadata = std::move(meta);
  o.codec = Codec::Deflate;  // these vectors are codec 1 (§6.1); codec 2 has its own (add_codec2)
  File f = encode(v, o);
  for (Surface& s : f.surfaces)
    for (int k = 0; k < 3; ++k) s.stream[k] = zdeflate(zinflate(s.stream[k], s.raw_size[k]));
  return f;
}

uint64_t morton(uint32_t i, uint32_t j, uint32_t k) {  // §8.1, x in the lowest bit
  uint64_t key = 0;
  for (int b = 0; b < 16; ++b)
    key |= uint64_t((i >> b) & 1) << (3 * b) | uint64_t((j >> b) & 1) << (3 * b + 1) |
           uint64_t((k >> b) & 1) << (3 * b + 2);
  return key;
}

using InsideFn = std::function<bool(uint32_t, uint32_t, uint32_t)>;
using QFn = std::function<uint16_t(uint32_t, uint32_t, uint32_t, int)>;

// §8.1 code list of a sign field, with q-values chosen by `q` (point, axis).
detail::CodeList code_list(Dims d, const InsideFn& inside, const QFn& q) {
  struct Entry {
    uint64_t key;
    std::array<uint32_t, 3> p;
    uint8_t sym;
    uint16_t q[3];
  };
  std::vector<Entry> es;
  for (uint32_t k = 0; k < d[2]; ++k)
    for (uint32_t j = 0; j < d[1]; ++j)
      for (uint32_t i = 0; i < d[0]; ++i) {
        Entry e{morton(i, j, k), {i, j, k}, 0, {0, 0, 0}};
        const bool in = inside(i, j, k);
        const uint32_t nb[3][3] = {{i + 1, j, k}, {i, j + 1, k}, {i, j, k + 1}};
        for (int a = 0; a < 3; ++a) {
          if (nb[a][a] >= d[a] || inside(nb[a][0], nb[a][1], nb[a][2]) == in) continue;
          e.sym |= uint8_t(1 << a);
          e.q[a] = q(i, j, k, a);
        }
        if (e.sym) es.push_back(e);
      }
  std::sort(es.begin(), es.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  detail::CodeList l;
  for (const Entry& e : es) {
    l.points.push_back(e.p);
    l.symbols.push_back(e.sym);
    for (int a = 0; a < 3; ++a)
      if (e.sym & (1 << a)) l.tcodes.push_back(e.q[a]);
  }
  return l;
}

Grid plain_grid(Dims d) {
  Grid g;
  g.dims = d;
  g.voxel_type = VoxelType::U8;
  g.value_min = 0;
  g.value_max = 1;
  return g;
}

// The streams of a code list (§10.1-§10.3); triangle_count left 0.
Surface pack(const Grid& g, const detail::CodeList& l, double iso, int m, bool origin_inside) {
  Surface s;
  s.isovalue = iso;
  s.tbits = m;
  s.codec = Codec::Deflate;
  s.origin_inside = origin_inside;
  s.point_count = uint32_t(l.points.size());
  s.edge_count = uint32_t(l.tcodes.size());
  Bytes raw[3];
  raw[0] = detail::octree_encode(g.dims, l.points, nullptr);
  raw[1].assign(l.symbols.begin(), l.symbols.end());
  for (uint16_t q : l.tcodes) {
    raw[2].push_back(uint8_t(q));
    if (m > 8) raw[2].push_back(uint8_t(q >> 8));
  }
  for (int k = 0; k < 3; ++k) {
    s.raw_size[k] = uint32_t(raw[k].size());
    s.stream[k] = zdeflate(raw[k]);
  }
  return s;
}

uint64_t count_triangles(const Grid& g, const detail::CodeList& l, bool origin_inside, int m) {
  return detail::polygonize(g, l, origin_inside, m, /*count_only=*/true, 0, "generator").triangles;
}

// A SURF from a code list, with the triangle count of §11 (as the encoder does).
Surface surface_of(const Grid& g, const detail::CodeList& l, double iso, int m, bool origin_inside) {
  Surface s = pack(g, l, iso, m, origin_inside);
  s.triangle_count = uint32_t(count_triangles(g, l, origin_inside, m));
  return s;
}

// ---- The cube cases of §11 (written from the spec text, independently of polygonize.cpp) ----

constexpr int kFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

int local_edge(int n1, int n2) {  // §11.1
  int lo = std::min(n1, n2), a = lo & 1, b = (lo >> 1) & 1, c = (lo >> 2) & 1;
  if ((n1 ^ n2) == 1) return b + 2 * c;
  if ((n1 ^ n2) == 2) return 4 + a + 2 * c;
  return 8 + a + 2 * b;
}

struct AmbiguousFace {
  int face, e_in, e_out;
};

// §11.2: the ambiguous faces of configuration `cfg` (bit n = corner n inside) in face order.
std::vector<AmbiguousFace> ambiguous_faces(int cfg) {
  std::vector<AmbiguousFace> out;
  for (int f = 0; f < 6; ++f) {
    const int* C = kFaces[f];
    int crossings = 0;
    for (int r = 0; r < 4; ++r) crossings += ((cfg >> C[r]) & 1) != ((cfg >> C[(r + 1) % 4]) & 1);
    if (crossings != 4) continue;
    const int u = f < 2 ? 1 : 0;  // faces ±x: u = y; ±y, ±z: u = x
    AmbiguousFace af{f, -1, -1};
    for (int r = 0; r < 4; ++r) {
      int e = local_edge(C[r], C[(r + 1) % 4]);
      if (e / 4 != u) continue;
      int lower = std::min(C[r], C[(r + 1) % 4]);
      ((cfg >> lower) & 1 ? af.e_in : af.e_out) = e;
    }
    out.push_back(af);
  }
  return out;
}

// The u-edges and their lower corners as tabulated in spec §11.2, to check
// the derivation above: {face, edge, lower corner, edge, lower corner}.
void check_u_edges() {
  const int table[6][4] = {{6, 4, 4, 0}, {5, 1, 7, 5}, {0, 0, 2, 4}, {3, 6, 1, 2}, {1, 2, 0, 0}, {2, 4, 3, 6}};
  for (int f = 0; f < 6; ++f) {
    // Corners c0 and c2 inside make the face ambiguous; E_in is then the u-edge at c0 or c2.
    const int cfg = 1 << kFaces[f][0] | 1 << kFaces[f][2];
    for (const AmbiguousFace& a : ambiguous_faces(cfg)) {
      if (a.face != f) continue;
      const int in_lower = (cfg >> table[f][1]) & 1 ? table[f][1] : table[f][3];
      const int e_in = in_lower == table[f][1] ? table[f][0] : table[f][2];
      const int e_out = e_in == table[f][0] ? table[f][2] : table[f][0];
      if (a.e_in != e_in || a.e_out != e_out) die("u-edges of face " + std::to_string(f) + " differ from spec §11.2");
    }
  }
}

struct CellCase {
  int cfg;
  int decisions;  // bit n: ambiguous face n (face order) is inside connected
  bool tie;       // every ambiguous face decided by a tie
  std::array<uint16_t, 12> q;
};

// q-values (m = 4) for the 12 local edges that make every ambiguous face
// decide as `decisions` says, or false when no q-values can (the
// comparisons of faces that share an edge can contradict each other).
bool solve_case(int cfg, int decisions, bool strict_connected, std::array<uint16_t, 12>* q) {
  struct Ge {
    int a, b, w;  // q[a] >= q[b] + w
  };
  std::vector<Ge> ge;
  auto faces = ambiguous_faces(cfg);
  for (size_t n = 0; n < faces.size(); ++n) {
    if ((decisions >> n) & 1)
      ge.push_back({faces[n].e_in, faces[n].e_out, strict_connected ? 1 : 0});
    else
      ge.push_back({faces[n].e_out, faces[n].e_in, 1});
  }
  int v[12] = {};
  for (int round = 0; round <= 12; ++round) {
    bool changed = false;
    for (const Ge& g : ge)
      if (v[g.a] < v[g.b] + g.w) {
        v[g.a] = v[g.b] + g.w;
        changed = true;
      }
    if (!changed) {
      bool used[12] = {};
      for (const Ge& g : ge) used[g.a] = used[g.b] = true;
      for (int e = 0; e < 12; ++e)
        (*q)[e] = used[e] ? uint16_t(1 + v[e]) : uint16_t((cfg * 5 + e * 7 + decisions * 3) % 16);
      return true;
    }
  }
  return false;
}

struct CaseSet {
  std::vector<CellCase> cases;
  int realizable = 0, unrealizable = 0, ties = 0;
};

CaseSet all_cell_cases() {
  check_u_edges();
  CaseSet s;
  for (int cfg = 0; cfg < 256; ++cfg) {
    const int namb = int(ambiguous_faces(cfg).size());
    for (int d = 0; d < (1 << namb); ++d) {
      CellCase c{cfg, d, false, {}};
      if (solve_case(cfg, d, true, &c.q) || solve_case(cfg, d, false, &c.q)) {
        s.cases.push_back(c);
        ++s.realizable;
      } else {
        ++s.unrealizable;
      }
    }
  }
  for (int cfg = 0; cfg < 256; ++cfg) {
    auto faces = ambiguous_faces(cfg);
    if (faces.empty()) continue;
    CellCase c{cfg, (1 << faces.size()) - 1, true, {}};
    for (int e = 0; e < 12; ++e) c.q[e] = uint16_t((cfg + 3 * e) % 16);
    for (const auto& f : faces) c.q[f.e_in] = c.q[f.e_out] = 7;
    s.cases.push_back(c);
    ++s.ties;
  }
  return s;
}

// One cell case on a 2x2x2 grid.
detail::CodeList single_cell_list(const Grid& g, const CellCase& c) {
  auto inside = [&](uint32_t i, uint32_t j, uint32_t k) { return (c.cfg >> (i + 2 * j + 4 * k)) & 1; };
  auto q = [&](uint32_t i, uint32_t j, uint32_t k, int a) {
    int n = int(i + 2 * j + 4 * k);
    return c.q[local_edge(n, n | (1 << a))];
  };
  return code_list(g.dims, inside, q);
}

Surface single_cell_surface(const Grid& g, const CellCase& c) {
  return surface_of(g, single_cell_list(g, c), 0.5, 4, c.cfg & 1);
}

// ---- The suite ----------------------------------------------------------------

struct ValidVector {
  std::string name, description;
  Bytes bytes;
};

struct InvalidVector {
  std::string name, rule;
  ErrorCode code;
  bool decode_stage;
  size_t surface;
  Bytes bytes;
};

struct Suite {
  std::vector<ValidVector> valid;
  std::vector<InvalidVector> invalid;

  void add(const std::string& name, const std::string& description, const File& f) {
    add(name, description, write_buffer(f));
  }
  void add(const std::string& name, const std::string& description, Bytes b) {
    valid.push_back({name, description, std::move(b)});
  }
  // `rule`: "§N.M text". Read-stage failure.
  void bad(const std::string& name, const std::string& rule, ErrorCode code, Bytes b) {
    invalid.push_back({name, rule, code, false, 0, std::move(b)});
  }
  void bad(const std::string& name, const std::string& rule, ErrorCode code, const File& f) {
    bad(name, rule, code, detail::write_buffer_unchecked(f));  // write_buffer refuses invalid files
  }
  // Decode-stage failure of surface `surface`.
  void bad_decode(const std::string& name, const std::string& rule, ErrorCode code, const File& f, size_t surface = 0) {
    invalid.push_back({name, rule, code, true, surface, write_buffer(f)});
  }
};

// Shortest decimal that reads back as `x` (integers without an exponent).
std::string num(double x) {
  char buf[48];
  if (x == std::floor(x) && std::fabs(x) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

// ---- Valid vectors ---------------------------------------------------------------

// One vector of voxel type T: a 7x6x5 volume f(r2), clamped to T's range,
// where r2 is the squared doubled distance from (3, 2.5, 2).
template <class T, class F>
void add_voxel_type(Suite& s, const char* name, VoxelType type, F f, double iso, const char* formula) {
  Volume v = make_volume<T>(
      {7, 6, 5}, type, [&](uint32_t i, uint32_t j, uint32_t k) { return clampv<T>(f(double(d2(i, j, k, 6, 5, 4)))); });
  s.add(std::string("voxel_") + name + ".isc",
        std::string("voxel_type ") + std::to_string(int(type)) + " (" + name + "): 7x6x5 volume " + formula +
            " clamped to the type's range (r2 = squared doubled distance from (3, 2.5, 2)), isovalue " + num(iso) +
            ", m = 8",
        enc(v, {iso}));
}

void add_voxel_types(Suite& s) {
  add_voxel_type<uint8_t>(
      s, "u8", VoxelType::U8, [](double r) { return 250 - 6 * r; }, 100, "250 - 6*r2");
  add_voxel_type<int8_t>(
      s, "i8", VoxelType::I8, [](double r) { return 120 - 5 * r; }, -10.5, "120 - 5*r2");
  add_voxel_type<uint16_t>(
      s, "u16", VoxelType::U16, [](double r) { return 60000 - 900 * r; }, 20000, "60000 - 900*r2");
  add_voxel_type<int16_t>(
      s, "i16", VoxelType::I16, [](double r) { return 30000 - 800 * r; }, -1000, "30000 - 800*r2");
  add_voxel_type<uint32_t>(
      s, "u32", VoxelType::U32, [](double r) { return 4.0e9 - 5.0e7 * r; }, 3.0e9, "4e9 - 5e7*r2");
  add_voxel_type<int32_t>(
      s, "i32", VoxelType::I32, [](double r) { return 2.0e9 - 6.0e7 * r; }, -5.0e8, "2e9 - 6e7*r2");
  add_voxel_type<float>(
      s, "f32", VoxelType::F32, [](double r) { return 1.5 - 0.0625 * r; }, 0.3, "1.5 - r2/16");
  add_voxel_type<double>(
      s, "f64", VoxelType::F64, [](double r) { return 2.0 - 0.1 * r; }, 0.5, "2 - 0.1*r2");
}

void add_tbits(Suite& s) {
  const Dims d{9, 9, 8};
  Volume v = make_volume<float>(d, VoxelType::F32,
                                [&](auto i, auto j, auto k) { return 40.0 - double(d2(i, j, k, 8, 7, 7)) * 0.75; });
  for (int m = 1; m <= 16; ++m) {
    char name[32];
    std::snprintf(name, sizeof name, "tbits_%02d.isc", m);
    s.add(name,
          "m = " + std::to_string(m) + (m <= 8 ? " (t-values u8)" : " (t-values u16)") +
              ": f32 9x9x8 volume 40 - 0.75*r2 around (4, 3.5, 3.5), isovalue 0.3",
          enc(v, {0.3}, m));
  }
  // Two surfaces with different m in one file: m is per surface.
  File a = enc(v, {0.3}, 3), b = enc(v, {12.0}, 13);
  a.surfaces.push_back(b.surfaces[0]);
  s.add("tbits_mixed.isc", "two surfaces of the tbits volume: isovalue 0.3 with m = 3, isovalue 12 with m = 13", a);
}

void add_surfaces(Suite& s) {
  const Dims d{8, 8, 8};
  Volume v = make_volume<uint8_t>(d, VoxelType::U8, [&](auto i, auto j, auto k) {
    // Two blobs: one around (2.5, 3, 3), one around (5, 4.5, 4.5).
    int64_t a = d2(i, j, k, 5, 6, 6), b = d2(i, j, k, 10, 9, 9);
    return clampv<uint8_t>(std::max(230.0 - 9.0 * double(a), 200.0 - 7.0 * double(b)));
  });
  s.add("multi_surface.isc",
        "u8 8x8x8 volume of two overlapping blobs (maxima 230 and about 200), five surfaces in file order: "
        "isovalues 20, 120, 199, 250 (empty: above every voxel), 60; m = 6",
        enc(v, {20, 120, 199, 250, 60}, 6));
  s.add("empty_surface.isc",
        "the multi_surface volume at isovalue 240 (above every voxel): P = E = T = 0, empty streams", enc(v, {240}));
  File all_in = enc(v, {0});
  s.add("empty_surface_origin_inside.isc",
        "the multi_surface volume at isovalue 0: every point inside, so no crossed edge; origin_inside = 1 with P = 0",
        all_in);
  File none = enc(v, {100});
  none.surfaces.clear();
  s.add("no_surfaces.isc", "GRID and ENDF only: a file without SURF chunks is valid", none);
}

void add_boundary(Suite& s) {
  Volume h = make_volume<uint8_t>({6, 6, 6}, VoxelType::U8, [](auto i, auto j, auto k) { return double(i + j + k); });
  s.add("halfspace.isc",
        "u8 6x6x6, v = i + j + k: isovalue 7.5 cuts a regular hexagon touching all six faces of the grid; 0.5 and "
        "14.5 cut off the corners (0,0,0) and (5,5,5); m = 8",
        enc(h, {7.5, 0.5, 14.5}));
  Volume g =
      make_volume<uint8_t>({6, 6, 6}, VoxelType::U8, [](auto i, auto j, auto k) { return double(15 - (i + j + k)); });
  s.add("halfspace_origin_inside.isc",
        "u8 6x6x6, v = 15 - (i + j + k), isovalues 7.5 and 3.2: the half-space contains grid point (0,0,0) "
        "(origin_inside = 1)",
        enc(g, {7.5, 3.2}));
  Volume c = make_volume<int16_t>({6, 5, 4}, VoxelType::I16, [](auto i, auto j, auto k) {
    return clampv<int16_t>(1000 - 40.0 * double(d2(i, j, k, 5, 4, 3)));
  });
  s.add("close_clipped.isc",
        "--close: i16 6x5x4 ball 1000 - 40*r2 around (2.5, 2, 1.5), cut by the volume's faces at isovalue -200, "
        "closed by the padding layer: grid 8x7x6, padded = 1, crossings at the padding with q = 0 or 2^m - 1; m = 5",
        enc(c, {-200}, 5, true));
  Volume full = make_volume<uint8_t>({3, 2, 2}, VoxelType::U8, [](auto, auto, auto) { return 9.0; });
  s.add("close_full.isc",
        "--close on a 3x2x2 volume whose every voxel is inside: the surface is the box around it; m = 8",
        enc(full, {5}, 8, true));
}

void add_thin(Suite& s) {
  Volume one = make_volume<uint8_t>({3, 3, 3}, VoxelType::U8,
                                    [](auto i, auto j, auto k) { return (i == 1 && j == 1 && k == 1) ? 255.0 : 0.0; });
  s.add("single_voxel.isc",
        "u8 3x3x3, only the centre voxel is 255: isovalue 128 (an octahedron), isovalue 255 (t = 0 and t = 1 exactly: "
        "q = 0 and q = 2^m - 1), isovalue 1; m = 8",
        enc(one, {128, 255, 1}));
  Volume corner = one_point({3, 3, 3}, {0, 0, 0});
  s.add("single_voxel_corner.isc",
        "u8 3x3x3, only voxel (0,0,0) is 200, isovalue 100, m = 4: one triangle on the grid corner, origin_inside = 1",
        enc(corner, {100}, 4));
  s.add("single_voxel_closed.isc", "the single_voxel_corner volume with --close: a closed octahedron in a 5x5x5 grid",
        enc(corner, {100}, 4, true));
  Volume plate =
      make_volume<uint8_t>({5, 4, 3}, VoxelType::U8, [](auto, auto, auto k) { return k == 1 ? 100.0 : 0.0; });
  s.add("plate.isc",
        "u8 5x4x3, the layer k = 1 is 100: a plate one voxel thick, open at the grid boundary; isovalue 50",
        enc(plate, {50}));
  s.add("plate_closed.isc", "the plate volume with --close: a closed slab one voxel thick", enc(plate, {50}, 8, true));
  Volume rod = make_volume<uint8_t>({6, 3, 3}, VoxelType::U8,
                                    [](auto, auto j, auto k) { return (j == 1 && k == 1) ? 80.0 : 0.0; });
  s.add("rod_closed.isc",
        "u8 6x3x3, the voxels (i, 1, 1) are 80: a rod one voxel thick, with --close; isovalue 30, m = 3",
        enc(rod, {30}, 3, true));
}

// Does the mesh of a one-cell grid have an edge used by two triangles whose
// two vertices lie on grid edges sharing a face of the cell? In one cell every
// segment is a border edge (one triangle), so such an edge is a new edge of
// §11.3 lying in a face.
bool has_face_new_edge(const Grid& g, const detail::CodeList& l, bool origin_inside) {
  detail::PolygonizeResult r = detail::polygonize(g, l, origin_inside, 4, false, 64, "generator");
  std::vector<std::array<uint32_t, 4>> edge;  // per vertex: point and axis
  for (size_t p = 0; p < l.points.size(); ++p)
    for (uint32_t a = 0; a < 3; ++a)
      if (l.symbols[p] & (1 << a)) edge.push_back({l.points[p][0], l.points[p][1], l.points[p][2], a});
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  const auto& t = r.mesh.triangles;
  for (size_t k = 0; k < t.size(); k += 3)
    for (int e = 0; e < 3; ++e) {
      uint32_t a = t[k + e], b = t[k + (e + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [ab, n] : uses) {
    if (n != 2) continue;
    const auto &ea = edge[ab.first], &eb = edge[ab.second];
    for (uint32_t axis = 0; axis < 3; ++axis)  // a common face: both edges lie in the plane x[axis] = 0 or 1
      if (axis != ea[3] && axis != eb[3] && ea[axis] == eb[axis]) return true;
  }
  return false;
}

void add_cases(Suite& s) {
  CaseSet cs = all_cell_cases();
  // §11.2 one ambiguous face per configuration, on each of the six faces, in
  // the three ways it can be decided.
  {
    Grid g = plain_grid({2, 2, 2});
    File f;
    f.grid = g;
    for (int face = 0; face < 6; ++face) {
      const int cfg = 1 << kFaces[face][0] | 1 << kFaces[face][2];  // one diagonal of the face inside
      auto amb = ambiguous_faces(cfg);
      if (amb.size() != 1 || amb[0].face != face) die("ambiguous_face: configuration " + std::to_string(cfg));
      for (int how = 0; how < 3; ++how) {  // connected (q_in > q_out), separated, tie
        CellCase c{cfg, how != 1, how == 2, {}};
        c.q.fill(8);
        c.q[amb[0].e_in] = how == 0 ? 10 : how == 1 ? 5 : 7;
        c.q[amb[0].e_out] = how == 0 ? 5 : how == 1 ? 10 : 7;
        f.surfaces.push_back(single_cell_surface(g, c));
      }
    }
    s.add("ambiguous_face.isc",
          "2x2x2 grid, m = 4, 18 surfaces: for each face f = 0..5, the configuration with the two corners c0, c2 of f "
          "inside, decided inside connected (q(E_in) = 10 > q(E_out) = 5), separated (5 < 10) and connected by the "
          "tie rule (7 = 7), in this order; other crossed edges q = 8",
          f);
  }
  // §11.3: every realizable case whose triangulation puts a new edge in an
  // ambiguous face of the cell (the plus-face/minus-face split of new edges).
  {
    Grid g = plain_grid({2, 2, 2});
    File f;
    f.grid = g;
    std::string list;
    for (const CellCase& c : cs.cases) {
      detail::CodeList l = single_cell_list(g, c);
      if (!has_face_new_edge(g, l, c.cfg & 1)) continue;
      f.surfaces.push_back(surface_of(g, l, 0.5, 4, c.cfg & 1));
      list +=
          (list.empty() ? "" : ", ") + std::to_string(c.cfg) + "/" + std::to_string(c.decisions) + (c.tie ? "t" : "");
    }
    if (f.surfaces.empty()) die("no case with a new edge in a face found");
    s.add("face_new_edge.isc",
          "2x2x2 grid, m = 4: one surface per realizable (configuration, face decisions) case whose triangulation "
          "(§11.3) has a new edge lying in an ambiguous face of the cell (straight ones on plus faces, corner ones on "
          "minus faces); cases as configuration/decision bits (t = decided by ties): " +
              list,
          f);
  }
  // Every realizable (configuration, decisions) case, plus a tie case per
  // configuration with ambiguous faces, one 2x2x2 block each.
  {
    const uint32_t BX = 32, BY = 32, n = uint32_t(cs.cases.size());
    const uint32_t BZ = (n + BX * BY - 1) / (BX * BY);
    Grid g = plain_grid({2 * BX, 2 * BY, 2 * BZ});
    auto block = [&](uint32_t i, uint32_t j, uint32_t k) -> const CellCase* {
      uint32_t b = (k / 2 * BY + j / 2) * BX + i / 2;
      return b < n ? &cs.cases[b] : nullptr;
    };
    auto inside = [&](uint32_t i, uint32_t j, uint32_t k) {
      const CellCase* c = block(i, j, k);
      return c && ((c->cfg >> (i % 2 + 2 * (j % 2) + 4 * (k % 2))) & 1);
    };
    auto q = [&](uint32_t i, uint32_t j, uint32_t k, int a) -> uint16_t {
      uint32_t p[3] = {i, j, k};
      if (p[a] % 2 == 1) return uint16_t((3 * i + 5 * j + 7 * k + uint32_t(a)) % 16);  // between blocks
      int c0 = int(i % 2 + 2 * (j % 2) + 4 * (k % 2));
      const CellCase* c = block(i, j, k);
      return c ? c->q[local_edge(c0, c0 | (1 << a))] : uint16_t(0);
    };
    detail::CodeList l = code_list(g.dims, inside, q);
    File f;
    f.grid = g;
    f.surfaces.push_back(surface_of(g, l, 0.5, 4, inside(0, 0, 0)));
    s.add("all_cases.isc",
          "grid " + std::to_string(2 * BX) + "x" + std::to_string(2 * BY) + "x" + std::to_string(2 * BZ) +
              ", m = 4, one surface: the 2x2x2 block with corner (2a, 2b, 2c), taken in order a fastest (32 per "
              "row), then b (32), then c, holds one cube case (configuration 0..255, with bit n = corner n inside, "
              "and a decision per ambiguous face): every one of the " +
              std::to_string(cs.realizable) + " (configuration, decisions) cases that some q-values realize (of the " +
              std::to_string(cs.realizable + cs.unrealizable) +
              " = sum over configurations of 2^(ambiguous faces); "
              "the other " +
              std::to_string(cs.unrealizable) +
              " need contradictory comparisons on faces sharing an edge), in "
              "order of configuration then decision bits, connected faces by q(E_in) > q(E_out) where possible; then " +
              std::to_string(cs.ties) +
              " blocks, one per configuration with an ambiguous face, deciding every such "
              "face by a tie; the remaining blocks are outside. The cells between blocks add further cases.",
          f);
  }
}

void add_spec_examples(Suite& s) {
  Volume w = one_point({3, 3, 3}, {1, 1, 1});
  s.add("spec_worked_example.isc", "the worked example of spec §13: u8 3x3x3, centre 200, isovalue 100, m = 4",
        enc(w, {100}, 4));
  Volume o = one_point({3, 2, 2}, {2, 1, 1});
  s.add(
      "spec_octree_example.isc",
      "the octree illustration of spec §10.1: 3x2x2 grid, only point (2,1,1) inside; octree bytes 80 B0, symbols 1 4 2",
      enc(o, {100}, 4));
}

Affine rotated_affine() {
  // R = Rz(cos 3/5, sin 4/5) * Rx(cos 5/13, sin 12/13), then scale (0.5, 1.25, 2), then translate.
  const double rz[3][3] = {{0.6, -0.8, 0}, {0.8, 0.6, 0}, {0, 0, 1}};
  const double rx[3][3] = {{1, 0, 0}, {0, 5.0 / 13, -12.0 / 13}, {0, 12.0 / 13, 5.0 / 13}};
  const double sc[3] = {0.5, 1.25, 2.0};
  const double t[3] = {-1234.5, 98765.25, 0.001};
  Affine a;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      double x = 0;
      for (int k = 0; k < 3; ++k) x = x + rz[r][k] * rx[k][c];
      a.m[r][c] = x * sc[c];
    }
    a.m[r][3] = t[r];
  }
  return a;
}

void add_affines(Suite& s) {
  Volume v = make_volume<uint8_t>({6, 5, 4}, VoxelType::U8, [](auto i, auto j, auto k) {
    return clampv<uint8_t>(240 - 11.0 * double(d2(i, j, k, 5, 4, 3)));
  });
  v.affine = rotated_affine();
  s.add(
      "affine_rotated.isc",
      "u8 6x5x4 ball, isovalue 90, m = 8; affine = rotation (Rz with cos 3/5, Rx with cos 5/13) x scale (0.5, 1.25, 2) "
      "+ translation (-1234.5, 98765.25, 0.001): binary64 evaluation order and binary32 rounding of §11.4 matter",
      enc(v, {90}));
  v.affine = Affine();
  v.affine.m = {{{0, 1.5, 0.25, 10}, {2, 0, 0, -20}, {0, 0, 0.75, 30}}};
  if (!(v.affine.determinant() < 0)) die("affine_negative_det: determinant is not negative");
  s.add("affine_negative_det.isc",
        "the affine_rotated ball with a mirroring affine (rows (0, 1.5, 0.25, 10), (2, 0, 0, -20), (0, 0, 0.75, 30), "
        "det = -2.25): triangles are written (a, c, b) (§11.5)",
        enc(v, {90}));
  v.affine = Affine::scale(0.5, 0.5, 2.5);
  s.add("close_anisotropic.isc",
        "the ball with --close and affine scale (0.5, 0.5, 2.5): the stored affine is the source's composed with "
        "translate(-1, -1, -1) (§8.3)",
        enc(v, {90}, 8, true));
}

void add_extent(Suite& s) {
  // §5: extent = |m0|*(nx-1) + |m1|*(ny-1) + |m2|*(nz-1) + |m3| exactly 2^127 in rows 0 and 1.
  Volume v = make_volume<uint8_t>({5, 4, 3}, VoxelType::U8, [](auto i, auto j, auto k) {
    return clampv<uint8_t>(200 - 20.0 * double(d2(i, j, k, 4, 3, 2)));
  });
  v.affine.m = {
      {{0x1p100, 0, 0, 0x1p127 - 4 * 0x1p100}, {0, -0x1p90, 0, -(0x1p127 - 3 * 0x1p90)}, {0, 0, 0x1p-20, 0.5}}};
  s.add("affine_extent_limit.isc",
        "u8 5x4x3 ball, isovalue 100, m = 8; affine rows (2^100, 0, 0, 2^127 - 4*2^100), (0, -2^90, 0, "
        "-(2^127 - 3*2^90)), (0, 0, 2^-20, 0.5): the extent of rows 0 and 1 is exactly 2^127 (allowed, §5); "
        "coordinates near 2^127 in binary32; det < 0",
        enc(v, {100}));
}

void add_deflate_variants(Suite& s) {
  Volume w = make_volume<uint8_t>({33, 3, 5}, VoxelType::U8,
                                  [](auto i, auto j, auto k) { return double((i * 7 + j * 13 + k * 5) % 23); });
  File f = enc(w, {11}, 7);
  const Surface base = f.surfaces[0];
  Bytes raw[3];
  for (int k = 0; k < 3; ++k) raw[k] = zinflate(base.stream[k], base.raw_size[k]);
  struct Variant {
    const char* what;
    std::function<Bytes(const Bytes&, int)> make;
  };
  const std::vector<Variant> variants = {
      {"stored blocks (level 0)", [](const Bytes& r, int) { return zdeflate_with(r, 0, Z_DEFAULT_STRATEGY, false); }},
      {"fixed Huffman codes (Z_FIXED)", [](const Bytes& r, int) { return zdeflate_with(r, 9, Z_FIXED, false); }},
      {"Huffman only, no matches", [](const Bytes& r, int) { return zdeflate_with(r, 9, Z_HUFFMAN_ONLY, false); }},
      {"run-length matches (Z_RLE, level 1)", [](const Bytes& r, int) { return zdeflate_with(r, 1, Z_RLE, false); }},
      {"a sync flush after every byte (one block per byte, each followed by an empty stored block)",
       [](const Bytes& r, int) { return zdeflate_with(r, 6, Z_DEFAULT_STRATEGY, true); }},
      {"level 9 with headers CINFO = 0, 3, 7 and FLEVEL = 0, 1, 3 for streams 0, 1, 2 (CINFO 0 declares a "
       "256-byte window; §6.1 checks only CINFO <= 7)",
       [](const Bytes& r, int k) {
         return with_zlib_header(zdeflate(r), k == 0 ? 0 : k == 1 ? 3 : 7, k == 0 ? 0 : k == 1 ? 1 : 3);
       }},
  };
  std::string list;
  f.surfaces.clear();
  for (const Variant& v : variants) {
    Surface x = base;
    for (int k = 0; k < 3; ++k) x.stream[k] = v.make(raw[k], k);
    f.surfaces.push_back(x);
    list += std::string(list.empty() ? "" : "; ") + std::to_string(f.surfaces.size() - 1) + ": " + v.what;
  }
  s.add(
      "deflate_variants.isc",
      "the same surface (nonpow2_dims at isovalue 11, m = 7, raw streams of " + std::to_string(raw[0].size()) + ", " +
          std::to_string(raw[1].size()) + " and " + std::to_string(raw[2].size()) +
          " bytes) six times, its zlib streams written in different valid ways (§6.1), so all six meshes are equal. " +
          list,
      f);
}

void add_container(Suite& s) {
  Volume v = make_volume<uint8_t>({4, 4, 3}, VoxelType::U8, [](auto i, auto j, auto k) {
    return clampv<uint8_t>(200 - 20.0 * double(d2(i, j, k, 3, 3, 2)));
  });
  File f = enc(v, {100}, 4, false,
               {{"source", "conformance/generate.cpp"},
                {"modality", "synthetic"},
                {"units", "mm"},
                {"software", "libisc conformance generator"},
                {"created", "2026-12-14T09:30:00Z"},
                {"description", "ball; value with '=' signs: a=b=c"},
                {"x_custom_key_9", "UTF-8: Größe µm ✓ \xF0\x9D\x84\x9E"},
                {"empty", ""}});
  s.add("metadata.isc",
        "u8 4x4x3 ball with a meta chunk: the six defined keys, a value containing '=', a custom key whose value has "
        "2-, 3- and 4-byte UTF-8, and an empty value; keys in this (non-alphabetical) order",
        f);
  File a = enc(v, {100}, 4);
  AncillaryChunk z;
  std::memcpy(z.type.data(), "zzzz", 4);
  z.payload = {'a', 'n', 'c', 'i', 'l', 'l', 'a', 'r', 'y', 0, 0xFF, 0x80, '\n'};
  a.ancillary.push_back(z);
  s.add("ancillary_chunk.isc",
        "the ball with an unknown ancillary chunk 'zzzz' (13 bytes) before ENDF: a reader skips it", a);

  // Chunks in an unusual order: GRID, aBcD, SURF, meta, zzzz (empty), SURF, ENDF.
  File two = enc(v, {100, 150}, 4, false, {{"source", "chunk order"}});
  auto c = split(write_buffer(two));  // GRID SURF SURF meta ENDF
  std::vector<Chunk> order = {c[0], {"aBcD", text("ancillary with mixed case")}, c[1], c[3], {"zzzz", {}}, c[2], c[4]};
  s.add("chunk_order.isc",
        "chunks GRID, 'aBcD' (ancillary: first letter lower case), SURF (isovalue 100), meta, 'zzzz' (empty), SURF "
        "(isovalue 150), ENDF: surfaces are numbered in file order whatever lies between",
        join(order));
  Bytes minor = write_buffer(a);
  put_u16(minor, 10, 7);
  s.add("version_minor.isc",
        "the ancillary_chunk file with version_minor = 7: a 1.0 reader accepts every minor version", minor);
  auto e = split(write_buffer(a));
  e.insert(e.begin() + 2, Chunk{"meta", {}});
  s.add("meta_empty.isc", "the ball with a meta chunk of length 0 (zero lines): valid, no metadata", join(e));
}

void add_special(Suite& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Volume v = make_volume<float>({5, 4, 4}, VoxelType::F32, [&](auto i, auto j, auto k) -> double {
    if (i == 2 && j == 1 && k == 1) return nan;
    if (i == 1 && j == 2 && k == 2) return inf;
    if (i == 3 && j == 2 && k == 1) return -inf;
    return 8.0 - double(d2(i, j, k, 4, 3, 3)) * 0.5;
  });
  s.add("nan_voxels.isc",
        "f32 5x4x4 ball 8 - r2/2 with NaN at (2,1,1), +inf at (1,2,2), -inf at (3,2,1); isovalue 2.5, m = 6: NaN and "
        "-inf are outside, +inf inside; an undefined t gives q = 0 or 2^m - 1 (design A2, spec §8.2)",
        enc(v, {2.5}, 6));
  Volume w = make_volume<uint8_t>({33, 3, 5}, VoxelType::U8,
                                  [](auto i, auto j, auto k) { return double((i * 7 + j * 13 + k * 5) % 23); });
  s.add("nonpow2_dims.isc",
        "u8 33x3x5 (octree depth 6, most children outside the grid), v = (7i + 13j + 5k) mod 23, isovalues 11 and 3.5, "
        "m = 7",
        enc(w, {11, 3.5}, 7));
}

// ---- Invalid vectors -------------------------------------------------------------

// Base of most invalid vectors: u8 5x4x3, v = i + j + k, isovalue 4.3, m = 4.
// Its code list has points on the last layer of each axis, and its octree
// does not end on a byte boundary.
File base_file() {
  Volume v = make_volume<uint8_t>({5, 4, 3}, VoxelType::U8, [](auto i, auto j, auto k) { return double(i + j + k); });
  return enc(v, {4.3}, 4);
}

// Applies `edit` to the payload of the first chunk of `type` and rewrites the CRC.
Bytes edit_chunk(const Bytes& file, const std::string& type, const std::function<void(Bytes&)>& edit) {
  auto c = split(file);
  edit(c[find_chunk(c, type)].payload);
  return join(c);
}

File with_list(const File& base, const std::function<void(detail::CodeList&, Surface&)>& edit, int m = -1) {
  File f = base;
  Surface& s = f.surfaces[0];
  detail::CodeList l = detail::decode_code_list(f.grid, s, "generator");
  uint32_t T = s.triangle_count;
  Surface t = s;
  edit(l, t);
  Surface packed = pack(f.grid, l, t.isovalue, m > 0 ? m : t.tbits, t.origin_inside);
  packed.triangle_count = T;
  s = packed;
  return f;
}

void add_invalid_container(Suite& s, const Bytes& b) {
  const size_t grid_end = 16 + 12 + 128;
  s.bad("truncated_header.isc", "§3 the input is shorter than the 16-byte header", ErrorCode::Truncated,
        Bytes(b.begin(), b.begin() + 15));
  Bytes x = b;
  x[1] = 'J';
  s.bad("bad_magic.isc", "§3 magic differs from 89 49 53 43 0D 0A 1A 0A", ErrorCode::BadMagic, x);
  x = b;
  x[7] = 0x0D;  // LF -> CR: a line-ending conversion
  s.bad("bad_magic_line_ending.isc", "§3 magic differs from 89 49 53 43 0D 0A 1A 0A (last byte 0A changed)",
        ErrorCode::BadMagic, x);
  x = b;
  put_u16(x, 8, 2);
  s.bad("unsupported_version.isc", "§3 version_major = 2 is not 1", ErrorCode::UnsupportedVersion, x);
  x = b;
  put_u16(x, 8, 0);
  s.bad("unsupported_version_0.isc", "§3 version_major = 0 is not 1", ErrorCode::UnsupportedVersion, x);
  x = b;
  put_u32(x, 12, 0x100);
  s.bad("header_reserved.isc", "§3 header_flags is not zero", ErrorCode::HeaderReserved, x);

  s.bad("truncated_chunk_header.isc", "§4 step 2: the input ends inside a chunk frame header (5 of 8 bytes)",
        ErrorCode::Truncated, Bytes(b.begin(), b.begin() + long(grid_end + 5)));
  s.bad("truncated_payload.isc", "§4 step 4: the SURF payload runs past the end of the input", ErrorCode::Truncated,
        Bytes(b.begin(), b.begin() + long(grid_end + 8 + 30)));
  s.bad("truncated_crc.isc", "§4 step 4: the input ends inside the CRC of ENDF", ErrorCode::Truncated,
        Bytes(b.begin(), b.end() - 2));
  s.bad("missing_endf.isc", "§4.2 rule 7: the input ends at a chunk boundary before ENDF", ErrorCode::Truncated,
        Bytes(b.begin(), b.end() - 12));
  s.bad("grid_only_truncated.isc", "§4.2 rule 7: header and GRID only, no ENDF", ErrorCode::Truncated,
        Bytes(b.begin(), b.begin() + long(grid_end)));
  s.bad("header_only.isc", "§4.2 rule 7: a 16-byte header and no chunk", ErrorCode::Truncated,
        Bytes(b.begin(), b.begin() + 16));

  x = b;
  x[16 + 8 + 12] = 0;  // GRID voxel_type 1 -> 0 without a new CRC
  s.bad("chunk_crc.isc",
        "§4 step 5: the GRID CRC-32 does not match (voxel_type changed to 0 after the CRC was computed; the CRC is "
        "checked before the payload)",
        ErrorCode::ChunkCrc, x);
  x = b;
  x[b.size() - 1] ^= 0x01;
  s.bad("chunk_crc_endf.isc", "§4 step 5: the ENDF CRC-32 does not match", ErrorCode::ChunkCrc, x);
  {
    auto c = split(b);
    c.insert(c.end() - 1, Chunk{"zzzz", text("ancillary")});
    x = join(c);
    x[chunk_offset(x, c.size() - 2) + 4] = 'y';  // type zzzz -> yzzz, CRC unchanged
    s.bad("chunk_crc_ancillary.isc",
          "§4 step 5: an unknown ancillary chunk whose CRC-32 does not match (its type byte was changed; the CRC "
          "covers the type and is checked for ignored chunks too)",
          ErrorCode::ChunkCrc, x);
  }
  x = b;
  put_u32(x, grid_end, 0x80000000u);
  s.bad("chunk_length_over_limit.isc", "§4 step 3: SURF length 2^31 exceeds 2^31 - 1", ErrorCode::ChunkLength, x);
  x = b;
  put_u32(x, grid_end, 0xFFFFFFFFu);
  s.bad("chunk_length_max.isc", "§4 step 3: SURF length 2^32 - 1 exceeds 2^31 - 1", ErrorCode::ChunkLength, x);
  x = b;
  put_u32(x, grid_end, 0x7FFFFFFFu);
  s.bad("chunk_length_past_end.isc", "§4 step 4: SURF length 2^31 - 1 (allowed) runs past the end of the input",
        ErrorCode::Truncated, x);

  auto c = split(b);  // GRID SURF ENDF
  s.bad("first_chunk_not_grid.isc", "§4.2 rule 1: the first chunk is SURF, not GRID", ErrorCode::ChunkOrder,
        join({c[1], c[0], c[2]}));
  s.bad("first_chunk_ancillary.isc", "§4.2 rule 1: the first chunk is the ancillary 'zzzz', not GRID",
        ErrorCode::ChunkOrder, join({{"zzzz", {}}, c[0], c[1], c[2]}));
  s.bad("first_chunk_endf.isc", "§4.2 rule 1: the only chunk is ENDF", ErrorCode::ChunkOrder, join({c[2]}));
  s.bad("second_grid.isc", "§4.2 rule 2: a second GRID chunk", ErrorCode::ChunkOrder, join({c[0], c[1], c[0], c[2]}));
  Chunk meta{"meta", text("source=a\n")};
  s.bad("second_meta.isc", "§4.2 rule 3: a second meta chunk", ErrorCode::ChunkOrder,
        join({c[0], meta, c[1], meta, c[2]}));
  s.bad("unknown_critical_chunk.isc", "§4.1 the unknown critical chunk 'QQQQ'", ErrorCode::UnknownCriticalChunk,
        join({c[0], c[1], {"QQQQ", text("critical")}, c[2]}));
  s.bad("unknown_critical_meta_case.isc", "§4.1 'Meta' is critical (first letter upper case) and unknown",
        ErrorCode::UnknownCriticalChunk, join({c[0], c[1], {"Meta", text("source=a\n")}, c[2]}));
  s.bad("unknown_critical_nonletter.isc",
        "§4.1 type 'zz1z' has a byte that is not a letter, so it is an unknown critical type",
        ErrorCode::UnknownCriticalChunk, join({c[0], c[1], {"zz1z", text("x")}, c[2]}));
  s.bad("unknown_critical_space.isc", "§4.1 type 'zzz ' has a byte that is not a letter (space)",
        ErrorCode::UnknownCriticalChunk, join({c[0], c[1], {"zzz ", {}}, c[2]}));
  x = b;
  x.push_back(0);
  s.bad("trailing_bytes.isc", "§4.2 rule 6: one byte after ENDF", ErrorCode::TrailingBytes, x);
  s.bad("trailing_chunk.isc", "§4.2 rule 6: a complete chunk after ENDF", ErrorCode::TrailingBytes,
        join({c[0], c[1], c[2], {"zzzz", {}}}));
  s.bad("second_endf.isc", "§4.2 rule 6: a second ENDF after ENDF", ErrorCode::TrailingBytes,
        join({c[0], c[1], c[2], c[2]}));
  s.bad("endf_not_empty.isc", "§4.2 rule 5: ENDF has length 1, not 0", ErrorCode::ChunkSize,
        join({c[0], c[1], {"ENDF", {0}}}));
}

void add_invalid_grid(Suite& s, const Bytes& b) {
  auto grid = [&](const std::function<void(Bytes&)>& e) { return edit_chunk(b, "GRID", e); };
  s.bad("grid_size.isc", "§5 GRID payload is 127 bytes, not 128", ErrorCode::ChunkSize,
        grid([](Bytes& p) { p.pop_back(); }));
  s.bad("grid_size_long.isc", "§5 GRID payload is 129 bytes, not 128", ErrorCode::ChunkSize,
        grid([](Bytes& p) { p.push_back(0); }));
  s.bad("grid_dims_too_small.isc", "§5 ny = 1 is outside 2..32768", ErrorCode::GridDims,
        grid([](Bytes& p) { put_u32(p, 4, 1); }));
  s.bad("grid_dims_zero.isc", "§5 nx = 0 is outside 2..32768", ErrorCode::GridDims,
        grid([](Bytes& p) { put_u32(p, 0, 0); }));
  s.bad("grid_dims_too_large.isc", "§5 nz = 32769 is outside 2..32768", ErrorCode::GridDims,
        grid([](Bytes& p) { put_u32(p, 8, 32769); }));
  s.bad("grid_slice_too_large.isc", "§5, §9 nx*ny = 32768*1025 exceeds 2^25", ErrorCode::GridDims, grid([](Bytes& p) {
          put_u32(p, 0, 32768);
          put_u32(p, 4, 1025);
        }));
  s.bad("grid_voxel_type.isc", "§5 voxel_type = 9 is outside 1..8", ErrorCode::GridVoxelType,
        grid([](Bytes& p) { p[12] = 9; }));
  s.bad("grid_voxel_type_0.isc", "§5 voxel_type = 0 is outside 1..8", ErrorCode::GridVoxelType,
        grid([](Bytes& p) { p[12] = 0; }));
  s.bad("grid_flags_reserved.isc", "§5 grid_flags bit 1 (reserved) is set", ErrorCode::GridReserved,
        grid([](Bytes& p) { p[13] = 0x02; }));
  s.bad("grid_flags_reserved_high.isc", "§5 grid_flags bit 7 (reserved) is set, with padded = 1",
        ErrorCode::GridReserved, grid([](Bytes& p) { p[13] = 0x81; }));
  s.bad("grid_reserved_field.isc", "§5 the reserved u16 at offset 14 is 0x0100, not zero", ErrorCode::GridReserved,
        grid([](Bytes& p) { put_u16(p, 14, 0x100); }));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  s.bad("grid_affine_nan.isc", "§5 affine entry m[1][3] is NaN", ErrorCode::GridAffine,
        grid([&](Bytes& p) { put_f64(p, 16 + 8 * (4 * 1 + 3), nan); }));
  s.bad("grid_affine_inf.isc", "§5 affine entry m[0][0] is +infinity", ErrorCode::GridAffine,
        grid([&](Bytes& p) { put_f64(p, 16, inf); }));
  s.bad("grid_affine_singular.isc", "§5 det = 0: the affine's third row is (0, 0, 0, 5)", ErrorCode::GridAffine,
        grid([&](Bytes& p) {
          put_f64(p, 16 + 8 * 10, 0.0);
          put_f64(p, 16 + 8 * 11, 5.0);
        }));
  s.bad("grid_affine_rank2.isc", "§5 det = 0: rows 0 and 1 of the affine are both (1, 0, 0, *)", ErrorCode::GridAffine,
        grid([&](Bytes& p) {
          put_f64(p, 16 + 8 * 4, 1.0);
          put_f64(p, 16 + 8 * 5, 0.0);
        }));
  s.bad("grid_affine_det_overflow.isc",
        "§5 det is not finite: diagonal 1e120, 1e120, 1e120 (finite entries, det overflows binary64)",
        ErrorCode::GridAffine, grid([&](Bytes& p) {
          put_f64(p, 16, 1e120);
          put_f64(p, 16 + 8 * 5, 1e120);
          put_f64(p, 16 + 8 * 10, 1e120);
        }));
  s.bad("grid_affine_det_underflow.isc",
        "§5 det = 0 as evaluated in binary64: diagonal 1e-110, 1e-110, 1e-110 (the product underflows to 0)",
        ErrorCode::GridAffine, grid([&](Bytes& p) {
          put_f64(p, 16, 1e-110);
          put_f64(p, 16 + 8 * 5, 1e-110);
          put_f64(p, 16 + 8 * 10, 1e-110);
        }));
  s.bad("grid_affine_extent.isc", "§5 extent of row 0 = 4 + m[0][3] exceeds 2^127 by one ulp (m[0][3] = 2^127 + 2^75)",
        ErrorCode::GridAffine, grid([&](Bytes& p) { put_f64(p, 16 + 8 * 3, std::nextafter(0x1p127, inf)); }));
  s.bad("grid_affine_extent_scale.isc", "§5 extent of row 1 = 2^126 * (ny - 1) = 3 * 2^126 exceeds 2^127",
        ErrorCode::GridAffine, grid([&](Bytes& p) { put_f64(p, 16 + 8 * 5, 0x1p126); }));
  s.bad("grid_affine_extent_overflow.isc",
        "§5 extent of row 0 is infinite: m[0][0] = 1.7e308, m[0][1] = -1.7e308 (finite entries and det; world "
        "coordinates would be inf - inf)",
        ErrorCode::GridAffine, grid([&](Bytes& p) {
          put_f64(p, 16, 1.7e308);
          put_f64(p, 16 + 8, -1.7e308);
        }));
  s.bad("grid_range_nan.isc", "§5 value_min is NaN", ErrorCode::GridRange,
        grid([&](Bytes& p) { put_f64(p, 112, nan); }));
  s.bad("grid_range_inf.isc", "§5 value_max is +infinity", ErrorCode::GridRange,
        grid([&](Bytes& p) { put_f64(p, 120, inf); }));
  s.bad("grid_range_inverted.isc", "§5 value_min = 10 > value_max = 5", ErrorCode::GridRange, grid([&](Bytes& p) {
          put_f64(p, 112, 10.0);
          put_f64(p, 120, 5.0);
        }));
}

void add_invalid_surf_header(Suite& s, const File& base) {
  const Bytes b = write_buffer(base);
  auto surf = [&](const std::function<void(Bytes&)>& e) { return edit_chunk(b, "SURF", e); };
  const Surface& S = base.surfaces[0];
  const uint32_t P = S.point_count, E = S.edge_count;
  s.bad("surf_too_short.isc", "§6 rule 1: SURF payload is 47 bytes, shorter than its header", ErrorCode::ChunkSize,
        surf([](Bytes& p) { p.resize(47); }));
  s.bad("surf_empty.isc", "§6 rule 1: SURF payload is empty", ErrorCode::ChunkSize, surf([](Bytes& p) { p.clear(); }));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  s.bad("surf_isovalue_nan.isc", "§6 rule 2: isovalue is NaN", ErrorCode::SurfaceIsovalue,
        surf([&](Bytes& p) { put_f64(p, 0, nan); }));
  s.bad("surf_isovalue_inf.isc", "§6 rule 2: isovalue is -infinity", ErrorCode::SurfaceIsovalue,
        surf([&](Bytes& p) { put_f64(p, 0, -inf); }));
  s.bad("surf_tbits_0.isc", "§6 rule 3: m = 0 is outside 1..16", ErrorCode::SurfaceTbits,
        surf([](Bytes& p) { p[8] = 0; }));
  s.bad("surf_tbits_17.isc", "§6 rule 3: m = 17 is outside 1..16", ErrorCode::SurfaceTbits,
        surf([](Bytes& p) { p[8] = 17; }));
  s.bad("codec_unknown.isc", "§6 rule 4: codec 3 is reserved", ErrorCode::UnsupportedCodec,
        surf([](Bytes& p) { p[9] = 3; }));
  s.bad("codec_zero.isc", "§6 rule 4: codec 0 is reserved", ErrorCode::UnsupportedCodec,
        surf([](Bytes& p) { p[9] = 0; }));
  s.bad("surf_flags_reserved.isc", "§6 rule 5: surface_flags bit 1 (voxel_values) is set on a codec-1 surface",
        ErrorCode::SurfaceReserved, surf([](Bytes& p) { p[10] = 0x02; }));
  s.bad("surf_flags_reserved_bit2.isc", "§6 rule 5: surface_flags bit 2 (reserved) is set", ErrorCode::SurfaceReserved,
        surf([](Bytes& p) { p[10] = 0x04; }));
  s.bad("surf_flags_reserved_high.isc", "§6 rule 5: surface_flags bit 7 (reserved) is set, with origin_inside = 1",
        ErrorCode::SurfaceReserved, surf([](Bytes& p) { p[10] = 0x81; }));
  s.bad("surf_layout_reserved.isc", "§6 rule 6: layout = 1 is reserved (bricks)", ErrorCode::SurfaceReserved,
        surf([](Bytes& p) { p[11] = 1; }));

  s.bad("counts_points_gt_edges.isc", "§6 rule 7: point_count > edge_count", ErrorCode::SurfaceCounts,
        surf([&](Bytes& p) { put_u32(p, 12, E + 1); }));
  s.bad("counts_edges_gt_3points.isc", "§6 rule 7: edge_count > 3 * point_count", ErrorCode::SurfaceCounts,
        surf([&](Bytes& p) { put_u32(p, 16, 3 * P + 1); }));
  s.bad("counts_edges_over_limit.isc", "§6 rule 7, §9: edge_count = 2^28 + 1 exceeds 2^28 (point_count 2^27)",
        ErrorCode::SurfaceCounts, surf([&](Bytes& p) {
          put_u32(p, 12, 1u << 27);
          put_u32(p, 16, (1u << 28) + 1);
        }));
  const uint32_t N = base.grid.dims[0] * base.grid.dims[1] * base.grid.dims[2];
  s.bad("counts_points_over_grid.isc", "§6 rule 7: point_count = N (grid points) exceeds N - 1",
        ErrorCode::SurfaceCounts, surf([&](Bytes& p) {
          put_u32(p, 12, N);
          put_u32(p, 16, N);
        }));
  s.bad("counts_triangles_gt_4edges.isc", "§6 rule 7: triangle_count = 4 * edge_count + 1", ErrorCode::SurfaceCounts,
        surf([&](Bytes& p) { put_u32(p, 20, 4 * E + 1); }));
  s.bad("counts_empty_mismatch.isc", "§6 rule 7: triangle_count = 0 with point_count > 0", ErrorCode::SurfaceCounts,
        surf([&](Bytes& p) { put_u32(p, 20, 0); }));
  {
    File e = base;
    Volume v = make_volume<uint8_t>(base.grid.dims, VoxelType::U8, [](auto, auto, auto) { return 0.0; });
    e.surfaces[0] = enc(v, {100}).surfaces[0];  // P = E = T = 0
    s.bad("counts_empty_with_triangles.isc", "§6 rule 7: triangle_count = 1 with point_count = edge_count = 0",
          ErrorCode::SurfaceCounts, edit_chunk(write_buffer(e), "SURF", [](Bytes& p) { put_u32(p, 20, 1); }));
    File o = e;
    o.surfaces[0].raw_size[0] = 1;
    o.surfaces[0].stream[0] = zdeflate({0});
    s.bad("stream_octree_size_empty.isc", "§6.3: octree raw_size = 1 with point_count = 0 (must be 0)",
          ErrorCode::StreamSize, o);
  }

  s.bad("stream_empty_with_bytes.isc", "§6 rule 8, §6.1: octree raw_size = 0 with comp_size > 0", ErrorCode::StreamSize,
        surf([](Bytes& p) { put_u32(p, 24, 0); }));
  {
    File f = base;
    f.surfaces[0].stream[2].clear();
    s.bad("stream_bytes_missing.isc", "§6 rule 8, §6.1: t-value raw_size > 0 with comp_size = 0", ErrorCode::StreamSize,
          f);
  }
  s.bad("surf_length_mismatch.isc", "§6 rule 9: SURF length is 48 + sum of comp_size + 1", ErrorCode::ChunkSize,
        surf([](Bytes& p) { p.push_back(0); }));
  s.bad("surf_length_short.isc", "§6 rule 9: SURF length is 48 + sum of comp_size - 1", ErrorCode::ChunkSize,
        surf([](Bytes& p) { p.pop_back(); }));
  s.bad("stream_symbols_size.isc", "§6.3: symbols raw_size = point_count + 1", ErrorCode::StreamSize,
        surf([&](Bytes& p) { put_u32(p, 32, P + 1); }));
  s.bad("stream_tvalues_size.isc", "§6.3: t-values raw_size = edge_count + 1 (m <= 8: must be edge_count)",
        ErrorCode::StreamSize, surf([&](Bytes& p) { put_u32(p, 40, E + 1); }));
  {
    File f = base;
    f.surfaces[0].tbits = 12;  // t-values stay one byte each
    s.bad("stream_tvalues_size_16.isc", "§6.3: m = 12 with t-values raw_size = edge_count (must be 2 * edge_count)",
          ErrorCode::StreamSize, f);
  }
  const uint32_t d = uint32_t(detail::octree_depth(base.grid.dims));
  s.bad("stream_octree_size.isc", "§6.3: octree raw_size = d * point_count + 1", ErrorCode::StreamSize,
        surf([&](Bytes& p) { put_u32(p, 24, d * P + 1); }));
}

void add_invalid_streams(Suite& s, const File& base) {
  const Surface& S = base.surfaces[0];
  // Stream 1 (symbols) replaced by `comp`.
  auto sym = [&](Bytes comp) {
    File f = base;
    f.surfaces[0].stream[1] = std::move(comp);
    return f;
  };
  const Bytes raw = zinflate(S.stream[1], S.raw_size[1]);
  const Bytes z = zdeflate(raw);
  s.bad_decode("stream_not_zlib.isc", "§6.1: the symbol stream does not start with a zlib header (bytes FF)",
               ErrorCode::StreamCorrupt, sym(Bytes(z.size(), 0xFF)));
  Bytes y = z;
  y[0] = 0x79;  // CM = 9
  y[1] = uint8_t(31 - (0x79 * 256) % 31);
  s.bad_decode("stream_bad_cm.isc", "§6.1: the symbol stream's zlib header has CM = 9, not 8 (header check valid)",
               ErrorCode::StreamCorrupt, sym(y));
  s.bad_decode("stream_bad_cinfo.isc",
               "§6.1: the symbol stream's zlib header has CINFO = 8 (a 64 KiB window), not <= 7",
               ErrorCode::StreamCorrupt, sym(with_zlib_header(z, 8, 2)));
  y = z;
  y[1] = uint8_t(y[1] ^ 0x01);
  s.bad_decode("stream_bad_header_check.isc", "§6.1: the symbol stream's zlib header fails its FCHECK",
               ErrorCode::StreamCorrupt, sym(y));
  {
    // FDICT = 1 with a dictionary id: valid header check, but no dictionary exists.
    Bytes f = {0x78, 0};
    f[1] = 0x20;
    f[1] = uint8_t(f[1] + (31 - (0x78 * 256 + f[1]) % 31) % 31);
    for (int k = 0; k < 4; ++k) f.push_back(0);
    f.insert(f.end(), z.begin() + 2, z.end());
    s.bad_decode("stream_fdict.isc", "§6.1: the symbol stream's zlib header sets FDICT = 1", ErrorCode::StreamCorrupt,
                 sym(f));
  }
  y = z;
  y.back() ^= 0x01;
  s.bad_decode("stream_bad_adler32.isc", "§6.1: the symbol stream's Adler-32 does not match", ErrorCode::StreamCorrupt,
               sym(y));
  Bytes shorter(raw.begin(), raw.end() - 1), longer = raw;
  longer.push_back(raw.back());
  s.bad_decode("stream_inflates_short.isc", "§6.1: the symbol stream is a complete zlib stream of raw_size - 1 bytes",
               ErrorCode::StreamCorrupt, sym(zdeflate(shorter)));
  s.bad_decode("stream_inflates_long.isc", "§6.1: the symbol stream inflates to raw_size + 1 bytes",
               ErrorCode::StreamCorrupt, sym(zdeflate(longer)));
  s.bad_decode("stream_zlib_truncated.isc", "§6.1: the symbol stream ends inside its Adler-32 (last 2 bytes missing)",
               ErrorCode::StreamCorrupt, sym(Bytes(z.begin(), z.end() - 2)));
  y = z;
  y.push_back(0);
  s.bad_decode("stream_trailing_after_zlib.isc", "§6.1: one byte after the end of the symbol stream's zlib stream",
               ErrorCode::StreamCorrupt, sym(y));
  {
    // raw_size 1200 from 1 byte: beyond deflate's 1032:1 (a decoder SHOULD reject it before allocating).
    File f;
    f.grid = plain_grid({16, 16, 8});
    Surface t;
    t.tbits = 8;
    t.point_count = t.edge_count = 1200;
    t.triangle_count = 1;
    t.raw_size = {1, 1200, 1200};
    t.stream = {zdeflate({0x80}), Bytes{0x00}, Bytes{0x00}};
    f.surfaces.push_back(t);
    s.bad_decode("stream_ratio.isc",
                 "§6.1: the symbol stream has raw_size 1200 and comp_size 1, more than deflate's 1032:1 allows",
                 ErrorCode::StreamCorrupt, f);
  }
  {
    File f = base;
    f.surfaces[0].stream[0] = Bytes(S.stream[0].size(), 0xFF);
    s.bad_decode("stream_octree_not_zlib.isc",
                 "§6.1: the octree stream is not zlib data (checked before the other streams)",
                 ErrorCode::StreamCorrupt, f);
    f = base;
    Bytes r2 = zinflate(S.stream[2], S.raw_size[2]);
    r2.pop_back();
    f.surfaces[0].stream[2] = zdeflate(r2);
    s.bad_decode("stream_tvalues_inflates_short.isc", "§6.1: the t-value stream inflates to raw_size - 1 bytes",
                 ErrorCode::StreamCorrupt, f);
  }
}

void add_invalid_octree(Suite& s, const File& base) {
  const Surface& S = base.surfaces[0];
  const Bytes raw = zinflate(S.stream[0], S.raw_size[0]);
  detail::CodeList list = detail::decode_code_list(base.grid, S, "generator");
  uint64_t bits = 0;
  detail::octree_encode(base.grid.dims, list.points, &bits);
  if (bits % 8 == 0 || raw.size() < 2) die("base octree must end inside a byte and have 2+ bytes");
  auto octree = [&](const Bytes& r) {
    File f = base;
    f.surfaces[0].raw_size[0] = uint32_t(r.size());
    f.surfaces[0].stream[0] = zdeflate(r);
    return f;
  };
  s.bad_decode("octree_truncated.isc", "§10.1 rule 1: the octree stream (last byte removed) ends inside the tree",
               ErrorCode::OctreeTruncated, octree(Bytes(raw.begin(), raw.end() - 1)));
  Bytes r = raw;
  r.back() |= 1;
  s.bad_decode("octree_padding_bits.isc", "§10.1 rule 5: a padding bit after the last node is 1",
               ErrorCode::OctreePadding, octree(r));
  r = raw;
  r.push_back(0);
  s.bad_decode("octree_extra_byte.isc", "§10.1 rule 4: the octree stream has one byte more than ceil(bits / 8)",
               ErrorCode::OctreePadding, octree(r));
  // More points: the octree of the code list plus one point, in Morton order.
  {
    auto pts = list.points;
    std::array<uint32_t, 3> extra{0, 0, 0};  // v(0,0,0) = 0 has no crossed edge at isovalue 4.3
    if (std::find(pts.begin(), pts.end(), extra) != pts.end()) die("octree_too_many_points: point exists");
    pts.insert(pts.begin(), extra);
    s.bad_decode("octree_too_many_points.isc", "§10.1 rule 2: the octree holds point_count + 1 points",
                 ErrorCode::OctreeCount, octree(detail::octree_encode(base.grid.dims, pts, nullptr)));
    pts = list.points;
    pts.pop_back();
    s.bad_decode("octree_too_few_points.isc", "§10.1 rule 3: the octree holds point_count - 1 points",
                 ErrorCode::OctreeCount, octree(detail::octree_encode(base.grid.dims, pts, nullptr)));
  }
}

void add_invalid_code_list(Suite& s, const File& base) {
  s.bad_decode("symbol_zero.isc", "§10.2 rule 1: symbol 0", ErrorCode::SymbolRange,
               with_list(base, [](detail::CodeList& l, Surface&) { l.symbols[1] = 0; }));
  s.bad_decode("symbol_eight.isc", "§10.2 rule 1: symbol 8", ErrorCode::SymbolRange,
               with_list(base, [](detail::CodeList& l, Surface&) { l.symbols[1] = 8; }));
  const Dims dims = base.grid.dims;
  for (int a = 0; a < 3; ++a) {
    File f = with_list(base, [&](detail::CodeList& l, Surface&) {
      size_t t = 0;
      for (size_t p = 0; p < l.points.size(); ++p) {
        const uint8_t sym = l.symbols[p];
        if (l.points[p][a] == dims[a] - 1) {
          // Insert the new edge's q-value in x, y, z order within the point.
          size_t at = t + size_t(__builtin_popcount(sym & ((1u << a) - 1)));
          l.symbols[p] = uint8_t(sym | (1 << a));
          l.tcodes.insert(l.tcodes.begin() + long(at), 3);
          return;
        }
        t += size_t(__builtin_popcount(sym));
      }
      die("no point on the last layer");
    });
    const char* ax = a == 0 ? "x" : a == 1 ? "y" : "z";
    const char* ij = a == 0 ? "i = nx - 1" : a == 1 ? "j = ny - 1" : "k = nz - 1";
    s.bad_decode(std::string("symbol_outside_grid") + (a == 0 ? "" : std::string("_") + ax) + ".isc",
                 std::string("§10.2 rule 2: a symbol at ") + ij + " names the +" + ax + " edge, which leaves the grid",
                 ErrorCode::SymbolOutsideGrid, f);
  }
  {
    File f = base;
    detail::CodeList l = detail::decode_code_list(base.grid, base.surfaces[0], "generator");
    l.tcodes.push_back(5);  // one q-value more than the symbols name
    f.surfaces[0] = pack(base.grid, l, base.surfaces[0].isovalue, 4, base.surfaces[0].origin_inside);
    f.surfaces[0].triangle_count = base.surfaces[0].triangle_count;
    s.bad_decode("symbol_edge_count.isc", "§10.2: the symbols name edge_count - 1 crossed edges",
                 ErrorCode::SurfaceCounts, f);
  }
  s.bad_decode("tvalue_range.isc", "§10.3: m = 4 and a q-value is 16 = 2^m", ErrorCode::TValueRange,
               with_list(base, [](detail::CodeList& l, Surface&) { l.tcodes[2] = 16; }));
  s.bad_decode("tvalue_range_u8.isc", "§10.3: m = 1 and a q-value is 255", ErrorCode::TValueRange,
               with_list(
                   base,
                   [](detail::CodeList& l, Surface&) {
                     for (auto& q : l.tcodes) q = uint16_t(q >> 3);
                     l.tcodes.back() = 255;
                   },
                   1));
  s.bad_decode("tvalue_range_16.isc", "§10.3: m = 12 (u16 t-values) and a q-value is 4096 = 2^m",
               ErrorCode::TValueRange,
               with_list(
                   base,
                   [](detail::CodeList& l, Surface&) {
                     for (auto& q : l.tcodes) q = uint16_t(q << 8);
                     l.tcodes[3] = 4096;
                   },
                   12));
  s.bad_decode("tvalue_range_15.isc", "§10.3: m = 15 and a q-value is 65535", ErrorCode::TValueRange,
               with_list(
                   base,
                   [](detail::CodeList& l, Surface&) {
                     for (auto& q : l.tcodes) q = uint16_t(q << 11);
                     l.tcodes[0] = 65535;
                   },
                   15));

  // §10.4: remove one crossed edge of axis a (at a point with i > 0 so the
  // row seeds stay consistent), which leaves some unit square odd.
  for (int a = 0; a < 3; ++a) {
    File f = with_list(base, [&](detail::CodeList& l, Surface&) {
      size_t t = 0;
      for (size_t p = 0; p < l.points.size(); ++p) {
        const uint8_t sym = l.symbols[p];
        if ((sym & (1 << a)) && l.points[p][0] > 0 && sym != (1 << a)) {
          l.tcodes.erase(l.tcodes.begin() + long(t + size_t(__builtin_popcount(sym & ((1u << a) - 1)))));
          l.symbols[p] = uint8_t(sym & ~(1 << a));
          return;
        }
        t += size_t(__builtin_popcount(sym));
      }
      die("edge_set_inconsistent: no candidate point");
    });
    const char* ax = a == 0 ? "x" : a == 1 ? "y" : "z";
    s.bad_decode(std::string("edge_set_inconsistent") + (a == 1 ? "" : std::string("_") + ax) + ".isc",
                 std::string("§10.4: one crossed ") + ax +
                     "-edge is missing, so a unit square has an odd number of crossed edges",
                 ErrorCode::EdgeSetInconsistent, f);
  }
  {
    File f = base;
    ++f.surfaces[0].triangle_count;
    s.bad_decode("triangle_count_mismatch.isc", "§11: triangle_count is one more than polygonization yields",
                 ErrorCode::TriangleCount, f);
    f = base;
    --f.surfaces[0].triangle_count;
    s.bad_decode("triangle_count_low.isc", "§11: triangle_count is one less than polygonization yields",
                 ErrorCode::TriangleCount, f);
    // Surface 0 is valid; surface 1 is the broken one.
    f = base;
    Surface t = base.surfaces[0];
    t.triangle_count += 2;
    f.surfaces.push_back(t);
    s.bad_decode("triangle_count_surface_1.isc", "§11: surface 0 is valid, surface 1 has triangle_count 2 too high",
                 ErrorCode::TriangleCount, f, 1);
  }
}

void add_invalid_meta(Suite& s, const Bytes& b) {
  auto meta = [&](const std::string& payload) {
    auto c = split(b);
    c.insert(c.end() - 1, Chunk{"meta", text(payload)});
    return join(c);
  };
  s.bad("meta_no_lf.isc", "§7 rule 2: the last line 'units=mm' is not ended by LF", ErrorCode::MetaFormat,
        meta("source=x\nunits=mm"));
  s.bad("meta_no_equals.isc", "§7 rule 3: the line 'source' has no '='", ErrorCode::MetaFormat, meta("source\n"));
  s.bad("meta_empty_line.isc", "§7 rule 3: an empty line has no '='", ErrorCode::MetaFormat, meta("source=x\n\n"));
  s.bad("meta_bad_key.isc", "§7 rule 4: key 'Source' has an upper-case letter", ErrorCode::MetaFormat,
        meta("Source=x\n"));
  s.bad("meta_empty_key.isc", "§7 rule 4: empty key", ErrorCode::MetaFormat, meta("=x\n"));
  s.bad("meta_key_too_long.isc", "§7 rule 4: a key of 65 characters", ErrorCode::MetaFormat,
        meta(std::string(65, 'k') + "=x\n"));
  s.bad("meta_key_space.isc", "§7 rule 4: key 'units ' ends with a space", ErrorCode::MetaFormat, meta("units =mm\n"));
  s.bad("meta_bad_utf8.isc", "§7 rule 5: value has the invalid UTF-8 sequence C3 28", ErrorCode::MetaFormat,
        meta("source=a\xC3\x28z\n"));
  s.bad("meta_utf8_overlong.isc", "§7 rule 5: value has the overlong UTF-8 form C0 AF of '/'", ErrorCode::MetaFormat,
        meta("source=\xC0\xAF\n"));
  s.bad("meta_utf8_surrogate.isc", "§7 rule 5: value has the UTF-8 encoded surrogate U+D800 (ED A0 80)",
        ErrorCode::MetaFormat, meta("source=\xED\xA0\x80\n"));
  s.bad("meta_utf8_above_max.isc", "§7 rule 5: value has F4 90 80 80 (above U+10FFFF)", ErrorCode::MetaFormat,
        meta("source=\xF4\x90\x80\x80\n"));
  s.bad("meta_utf8_truncated.isc", "§7 rule 5: value ends inside a 3-byte UTF-8 sequence (E2 9C)",
        ErrorCode::MetaFormat, meta("source=\xE2\x9C\n"));
  s.bad("meta_value_cr.isc", "§7 rule 5: value contains CR (a CR LF line ending)", ErrorCode::MetaFormat,
        meta("source=x\r\n"));
  s.bad("meta_value_nul.isc", "§7 rule 5: value contains NUL", ErrorCode::MetaFormat,
        meta(std::string("source=a\0b\n", 11)));
  s.bad("meta_duplicate_key.isc", "§7 rule 6: key 'units' appears twice", ErrorCode::MetaFormat,
        meta("units=mm\nsource=x\nunits=cm\n"));
}

// ---- Manifest --------------------------------------------------------------------

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += char(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += char(c);
    }
  }
  return o + "\"";
}

// Shortest decimal that gives back `f` when read as binary64 and rounded to binary32.
std::string json_float(float f) {
  char buf[48];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, double(f));
    if (float(std::strtod(buf, nullptr)) == f) break;
  }
  return buf;
}

struct Outcome {
  bool failed = false, decode_stage = false;
  size_t surface = 0;
  ErrorCode code{};
  std::string message;
};

Outcome try_file(const Bytes& b, const std::string& name, std::vector<Mesh>* meshes) {
  Outcome o;
  File f;
  try {
    f = read_buffer(b.data(), b.size(), name);
  } catch (const Error& e) {
    o.failed = true;
    o.code = e.code();
    o.message = e.what();
    return o;
  }
  for (size_t s = 0; s < f.surfaces.size(); ++s) {
    try {
      Mesh m = decode(f, s);
      if (meshes) meshes->push_back(std::move(m));
    } catch (const Error& e) {
      o.failed = o.decode_stage = true;
      o.surface = s;
      o.code = e.code();
      o.message = e.what();
      return o;
    }
  }
  return o;
}

std::string surface_json(const Mesh& m) {
  std::string o = "{\"vertices\": " + std::to_string(m.vertex_count()) +
                  ", \"triangles\": " + std::to_string(m.triangle_count()) + ", \"bbox\": ";
  if (m.vertex_count() == 0) {
    o += "null";
  } else {
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = m.positions[a];
    for (size_t v = 0; v < m.vertex_count(); ++v)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], m.positions[3 * v + a]);
        hi[a] = std::max(hi[a], m.positions[3 * v + a]);
      }
    o += "[[" + json_float(lo[0]) + ", " + json_float(lo[1]) + ", " + json_float(lo[2]) + "], [" + json_float(hi[0]) +
         ", " + json_float(hi[1]) + ", " + json_float(hi[2]) + "]]";
  }
  Bytes c = canonical_mesh_bytes(m);
  return o + ", \"sha256\": \"" + sha256_hex(c.data(), c.size()) + "\"}";
}

}  // namespace

std::vector<uint8_t> canonical_mesh_bytes(const Mesh& m) {
  Bytes o;
  o.reserve(8 + 4 * (m.positions.size() + m.triangles.size()));
  append_u32(o, uint32_t(m.vertex_count()));
  append_u32(o, uint32_t(m.triangle_count()));
  for (float f : m.positions) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    append_u32(o, u);
  }
  for (uint32_t t : m.triangles) append_u32(o, t);
  return o;
}

// ---- Codec 2, "context" (spec §6.4): valid and invalid vectors ----

// Stream 2 by prediction (§6.4.5) unless `values` (§6.4.8 voxel values when shorter).
File codec2_encode(const Volume& v, std::vector<double> iso, int m = 4, bool close = false, bool values = false) {
  EncodeOptions o;
  o.isovalues = std::move(iso);
  o.tbits = m;
  o.close = close;
  o.codec = Codec::Context;
  o.voxel_values = values;
  return encode(v, o);
}

Volume codec2_blob() {  // u8 13x11x9: two blobs, a smooth ramp between them
  return make_volume<uint8_t>({13, 11, 9}, VoxelType::U8, [](auto i, auto j, auto k) {
    int64_t a = d2(i, j, k, 9, 10, 8), b = d2(i, j, k, 17, 12, 10);
    return clampv<uint8_t>(std::max(240.0 - 2.5 * double(a), 210.0 - 3.0 * double(b)) + double((i * 7 + j * 3) % 5));
  });
}

void add_codec2(Suite& s) {
  Volume w = one_point({3, 3, 3}, {1, 1, 1});
  s.add("codec2_example.isc",
        "spec §6.4.7 example: the §13 volume (u8 3x3x3, centre 200, isovalue 100, m = 4) with codec 2; streams "
        "7F FF 80 00, 06 10 53 AB 00, 00 00 00 00",
        codec2_encode(w, {100}, 4));
  const Volume b = codec2_blob();
  for (int m : {1, 4, 8, 12, 16})
    s.add("codec2_blob_m" + std::to_string(m) + ".isc",
          "codec 2: u8 13x11x9 volume of two blobs, isovalues 60, 150 and 230, m = " + std::to_string(m),
          codec2_encode(b, {60, 150, 230}, m));
  s.add("codec2_blob_closed.isc", "codec 2: the codec2_blob volume with --close (15x13x11 grid), isovalue 100, m = 6",
        codec2_encode(b, {100}, 6, true));
  Volume corner = one_point({2, 2, 2}, {0, 0, 0});
  s.add("codec2_depth1.isc",
        "codec 2: u8 2x2x2 grid (d = 1: stream 0 holds no bit, 00 00 00 00), only (0,0,0) inside, m = 4",
        codec2_encode(corner, {100}, 4));
  {
    // §6.4.2: only rules 1-3 check a stream's bytes, so a d = 1 stream 0 (no bit) may be any 4 bytes
    // but FF FF FF FF.
    File any = codec2_encode(corner, {100}, 4);
    any.surfaces[0].stream[0] = {0x12, 0x34, 0x56, 0x78};
    s.add("codec2_depth1_stream0_any.isc",
          "§6.4.2, §6.4.3: codec2_depth1 with stream 0 = 12 34 56 78: a stream with no bit is any 4 bytes but "
          "FF FF FF FF",
          any);
  }
  {
    // §6.4.4: u8 5x5x3, only (4,3,2) inside. Leaf (4,3,1) of the 2-block at (4,2,0) is forced (no
    // other leaf of the block is a point); its x bit is outside, its y bit (0) coded, its z bit (1)
    // derived (b = x). The implied 1 needs every derived bit 0, so y is coded, not implied.
    Volume v = one_point({5, 5, 3}, {4, 3, 2});
    s.add("codec2_forced_later_derived.isc",
          "§6.4.4: u8 5x5x3, only (4,3,2) inside, isovalue 100, m = 4: forced leaf (4,3,1) with its y bit coded "
          "because its later z bit is derived as 1 (the implied 1 needs every derived bit 0)",
          codec2_encode(v, {100}, 4));
  }
  {
    // §6.4.4: a grid two points wide, full of crossings: the look-ups p - e_x at x = 0 are of points
    // outside the grid (X = 0). A decoder that took them as the point before p in a raster-ordered
    // array, (1, j - 1, k), reads a point decided earlier and decodes other symbols.
    Volume v = make_volume<uint8_t>({2, 9, 7}, VoxelType::U8, [](auto i, auto j, auto k) {
      return double((i * 7 + j * 13 + k * 29) * 37 % 256);
    });
    s.add("codec2_two_wide.isc",
          "§6.4.4: u8 2x9x7 volume of scattered values, isovalue 128, m = 4: look-ups of p - e_x at x = 0 are "
          "outside the grid (X = 0), not the point before p in raster order",
          codec2_encode(v, {128}, 4));
  }
  File mixed = enc(b, {150}, 4);  // codec 1
  mixed.surfaces.push_back(codec2_encode(b, {150}, 4).surfaces[0]);
  // §6.4.8: stream 2 as voxel values (the writer keeps them, being shorter, on these surfaces).
  const auto voxels = [](File f) {
    for (const Surface& x : f.surfaces)
      if (!x.voxel_values) die("a codec2_voxels vector has a surface without voxel values");
    return f;
  };
  s.add("codec2_voxels_u8.isc",
        "§6.4.8: the codec2_blob volume at isovalues 60 and 150, m = 8, stream 2 as voxel values",
        voxels(codec2_encode(b, {60, 150}, 8, false, true)));
  // i16 CT-like values around -1000..1400, the grid padded (§8.3): padding points are no end points.
  const Volume ct = make_volume<int16_t>({12, 10, 9}, VoxelType::I16, [](auto i, auto j, auto k) {
    const double r = std::sqrt(double(d2(i, j, k, 11, 9, 8))) / 2.0;
    return -1000.0 + 2400.0 / (1.0 + std::exp(1.6 * (r - 3.2))) + double((i * 37 + j * 11 + k * 5) % 23);
  });
  s.add("codec2_voxels_i16_closed.isc",
        "§6.4.8: i16 12x10x9 ball (values -1000..1422) with --close (14x12x11 grid), isovalue 300.5, m = 16, stream 2 "
        "as voxel values; edges to padding points take q from §8.3",
        voxels(codec2_encode(ct, {300.5}, 16, true, true)));
  {
    File mixed_vv = codec2_encode(ct, {-200}, 4, false, true);  // m = 4: prediction is shorter
    if (mixed_vv.surfaces[0].voxel_values) die("codec2_voxels_mixed: m = 4 should keep prediction");
    mixed_vv.surfaces.push_back(voxels(codec2_encode(ct, {-200}, 16, false, true)).surfaces[0]);
    s.add("codec2_voxels_mixed.isc",
          "§6.4.7: the i16 ball of codec2_voxels_i16_closed without --close, isovalue -200: surface 0 at m = 4 "
          "by prediction, surface 1 at m = 16 as voxel values",
          mixed_vv);
  }
  s.add("codec2_mixed_codecs.isc",
        "the codec2_blob volume at isovalue 150, m = 4, twice: surface 0 with codec 1, surface 1 with codec 2 "
        "(the same mesh)",
        mixed);
}

void add_invalid_codec2(Suite& s) {
  Volume v = make_volume<uint8_t>({5, 4, 3}, VoxelType::U8, [](auto i, auto j, auto k) { return double(i + j + k); });
  const File base = codec2_encode(v, {4.3}, 4);  // the base_file() volume with codec 2
  auto edited = [&](const std::function<void(Surface&)>& edit) {
    File f = base;
    edit(f.surfaces[0]);
    return f;
  };
  s.bad_decode("codec2_stream_short.isc", "§6.4.2 rule 1: stream 0 is 3 bytes, shorter than 4", ErrorCode::StreamCorrupt,
               edited([](Surface& x) { x.stream[0].resize(3); }));
  s.bad_decode("codec2_stream_ff.isc", "§6.4.2 rule 1: stream 1 starts with FF FF FF FF", ErrorCode::StreamCorrupt,
               edited([](Surface& x) {
                 for (int i = 0; i < 4; ++i) x.stream[1][size_t(i)] = 0xFF;
               }));
  s.bad_decode("codec2_cut_short.isc", "§6.4.2 rule 2: stream 2 lacks its last byte, the decoder needs it",
               ErrorCode::StreamCorrupt, edited([](Surface& x) { x.stream[2].pop_back(); }));
  s.bad_decode("codec2_trailing_bytes.isc", "§6.4.2 rule 3, §6.4.6 rule 4: a byte 00 after the end of stream 0",
               ErrorCode::StreamCorrupt, edited([](Surface& x) { x.stream[0].push_back(0); }));
  s.bad_decode("codec2_octree_raw_size.isc",
               "§6.4.6 rule 3: raw_size[0] is one more than the bytes of the decoded list's §10.1 stream",
               ErrorCode::OctreePadding, edited([](Surface& x) { ++x.raw_size[0]; }));
  s.bad_decode("codec2_points_more.isc", "§6.4.4 rule 2: the streams yield more points than P = P' - 1",
               ErrorCode::OctreeCount, edited([](Surface& x) {
                 --x.point_count;
                 --x.raw_size[1];
               }));
  s.bad_decode("codec2_points_fewer.isc", "§6.4.6 rule 1: the streams yield fewer points than P = P' + 1",
               ErrorCode::OctreeCount, edited([](Surface& x) {
                 ++x.point_count;
                 ++x.raw_size[1];
               }));
  s.bad_decode("codec2_edges_more.isc", "§6.4.4 rule 3: the symbols name more edges than E = E' - 1",
               ErrorCode::SurfaceCounts, edited([](Surface& x) {
                 --x.edge_count;
                 --x.raw_size[2];
               }));
  s.bad_decode("codec2_edges_fewer.isc", "§6.4.6 rule 2: the symbols name fewer edges than E = E' + 1",
               ErrorCode::SurfaceCounts, edited([](Surface& x) {
                 ++x.edge_count;
                 ++x.raw_size[2];
               }));
  // §6.4.6 order: a point's q-values come after the point. Blob A in the first
  // octant of a 16^3 grid gives the first c points of the list (the same
  // points, symbols and q-values as a volume of A alone); stream 2 is the
  // writer's stream 2 for A alone, in the file's mode, so it ends where the
  // decisions of the first c points end. Point c breaks the count before its
  // q-values are decoded: the count error, not a stream 2 cut short.
  {
    const auto blobs = [](bool with_b) {
      return make_volume<uint8_t>({16, 16, 16}, VoxelType::U8, [with_b](auto i, auto j, auto k) {
        const auto d = [&](double x, double y, double z) {
          return std::sqrt((i - x) * (i - x) + (j - y) * (j - y) + (k - z) * (k - z));
        };
        double v = 128.0 + 30.0 * (3.0 - d(3.5, 3.6, 3.4));
        if (with_b) v = std::max(v, 128.0 + 30.0 * (1.2 - d(11.5, 11.6, 11.4)));
        return clampv<uint8_t>(v);
      });
    };
    const File both = codec2_encode(blobs(true), {128}, 4), a = codec2_encode(blobs(false), {128}, 4);
    const detail::CodeList first = detail::decode_code_list(a.grid, a.surfaces[0], "a");
    const detail::CodeList full = detail::decode_code_list(both.grid, both.surfaces[0], "both");
    const uint32_t c = uint32_t(first.points.size());
    for (uint32_t n = 0; n < c; ++n)
      if (full.points[n] != first.points[n] || full.symbols[n] != first.symbols[n])
        die("codec2 count order: blob A is not the first points of the list");
    const std::vector<uint8_t>& b2 = both.surfaces[0].stream[2];
    const int mode = b2.size() >= 4 && (uint32_t(b2[0]) << 24 | uint32_t(b2[1]) << 16 | uint32_t(b2[2]) << 8 | b2[3]) >=
                                           0xFFFFu * 0x8000u;  // §6.4.5: the first decision, p = 1/2
    const std::vector<uint8_t> a_only = detail::context_encode_candidates(a.grid.dims, first, 4).tvalues[mode];
    File fp = both, fe = both;
    fp.surfaces[0].stream[2] = a_only;
    fp.surfaces[0].point_count = c;
    fp.surfaces[0].raw_size[1] = c;
    fe.surfaces[0].stream[2] = a_only;
    fe.surfaces[0].edge_count = uint32_t(first.tcodes.size() + size_t(__builtin_popcount(full.symbols[c])) - 1);
    fe.surfaces[0].raw_size[2] = fe.surfaces[0].edge_count;
    s.bad_decode("codec2_points_more_before_tvalues.isc",
                 "§6.4.6: point c = P breaks P before its q-values; stream 2 holds only those of points 0..c-1 "
                 "(blob A of a 16^3 grid, blob B after it)",
                 ErrorCode::OctreeCount, fp);
    s.bad_decode("codec2_edges_more_before_tvalues.isc",
                 "§6.4.6: point c breaks E (one edge short) before its q-values; stream 2 holds only those of "
                 "points 0..c-1 (as codec2_points_more_before_tvalues)",
                 ErrorCode::SurfaceCounts, fe);
  }
  // §6.4.4 rule 1: on a 2x2x2 grid the root is the 2-block; a symbol stream of
  // zero bytes decodes every coded bit as 0, and leaf (1,1,1) has no edge in the grid.
  Volume corner = one_point({2, 2, 2}, {0, 0, 0});
  File forced = codec2_encode(corner, {100}, 4);
  forced.surfaces[0].stream[1].assign(16, 0);
  s.bad_decode("codec2_forced_leaf_empty.isc",
               "§6.4.4 rule 1: 2x2x2 grid, symbol stream 16 zero bytes: the forced leaf (1,1,1) decodes no point",
               ErrorCode::StreamCorrupt, forced);
  // §6.4.5 rule 5: m = 1; every model is fresh at the first q-value: mode 0,
  // k = 1 = m, mantissa bit 1, so u = 2 >= 2^m.
  Volume w = one_point({3, 3, 3}, {1, 1, 1});
  File range = codec2_encode(w, {100}, 1);
  detail::RangeEncoder e;
  detail::BitModel mode, k0, mant;
  e.encode(mode, 0);
  e.encode(k0, 1);
  e.encode(mant, 1);
  range.surfaces[0].stream[2] = e.finish();
  // §6.4.8 stream 2 as voxel values.
  const File vv = codec2_encode(codec2_blob(), {150}, 8, false, true);
  if (!vv.surfaces[0].voxel_values) die("codec2_voxels_*: the base surface has no voxel values");
  auto vv_edited = [&](const std::function<void(Surface&)>& edit) {
    File f = vv;
    edit(f.surfaces[0]);
    return f;
  };
  s.bad_decode("codec2_voxels_cut_short.isc",
               "§6.4.8, §6.4.2 rule 2: stream 2 (voxel values) lacks its last byte, the decoder needs it",
               ErrorCode::StreamCorrupt, vv_edited([](Surface& x) { x.stream[2].pop_back(); }));
  s.bad_decode("codec2_voxels_trailing_bytes.isc",
               "§6.4.6, §6.4.2 rule 3: a byte 00 after the end of stream 2 (voxel values)", ErrorCode::StreamCorrupt,
               vv_edited([](Surface& x) { x.stream[2].push_back(0); }));
  {
    const Bytes vb = write_buffer(vv);
    s.bad("codec2_voxels_isovalue.isc", "§6 rule 5: voxel_values = 1 with isovalue 2^31 + 0.5, beyond 2^31",
          ErrorCode::SurfaceIsovalue, edit_chunk(vb, "SURF", [](Bytes& p) { put_f64(p, 0, 2147483648.5); }));
  }
  s.bad_decode("codec2_residual_range.isc",
               "§6.4.5 rule 5: m = 1, the first q-value decodes k = 1 and mantissa 1: residual index 2 >= 2^m",
               ErrorCode::TValueRange, range);
}

// §6.4.8 with an inconsistent edge set (§10.4): stream 2 is read with the
// signs of §10.4's pseudocode paths, which define them for every edge set, so
// a decoder that takes them along other paths reads it differently. Codec 2
// derives most symbol bits by the square rule (§6.4.4), so only some edge sets
// can be written: the search toggles each edge of the corner ball's list and
// keeps, per path, the one that codec 2 can write and that changes the path
// signs of the most end points (an x-edge within a row, a y-edge of column 0,
// a z-edge of the corner column). The end values are the volume's, mirrored
// about c (the same distance d) where the path signs differ from the volume's,
// and the q-values follow from them (§6.4.8: 0 on an edge whose ends have the
// same sign). The decoder reads stream 2 to its end, then rejects the edge set.
void add_invalid_codec2_voxels_inconsistent(Suite& s) {
  const Volume v = make_volume<uint8_t>({8, 7, 6}, VoxelType::U8, [](auto i, auto j, auto k) {
    return clampv<uint8_t>(230.0 - 9.0 * double(d2(i, j, k, 2, 2, 4)) / 4.0 + double((i * 5 + j * 3 + k) % 7));
  });
  const double c = 150.5, cc = std::ceil(c);
  const int m = 8;
  const File base = codec2_encode(v, {c}, m, false, true);
  const Grid& g = base.grid;
  const bool origin_inside = base.surfaces[0].origin_inside;
  const uint32_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const auto at = [&](uint32_t i, uint32_t j, uint32_t k) { return size_t(i) + nx * (size_t(j) + ny * size_t(k)); };
  const detail::CodeList orig = detail::decode_code_list(g, base.surfaces[0], "generator");
  std::vector<uint8_t> sym0(size_t(nx) * ny * nz, 0);
  for (size_t p = 0; p < orig.points.size(); ++p)
    sym0[at(orig.points[p][0], orig.points[p][1], orig.points[p][2])] = orig.symbols[p];
  const char* names[3] = {"codec2_voxels_inconsistent_row.isc", "codec2_voxels_inconsistent_column.isc",
                          "codec2_voxels_inconsistent_corner.isc"};
  const char* where[3] = {"an x-edge within a row", "a y-edge of column 0", "a z-edge of the corner column"};
  struct Best {
    size_t mirrored = 0;
    std::string at;
    File file;
  } best[3];
  for (uint32_t k = 0; k < nz; ++k)
    for (uint32_t j = 0; j < ny; ++j)
      for (uint32_t i = 0; i < nx; ++i)
        for (int a = 0; a < 3; ++a) {
          const std::array<uint32_t, 3> p0{i, j, k};
          if (p0[size_t(a)] + 1 >= g.dims[size_t(a)]) continue;
          // Which §10.4 path the edge is on (-1: none).
          const int path = a == 0 ? 0 : (a == 1 && i == 0) ? 1 : (a == 2 && i == 0 && j == 0) ? 2 : -1;
          if (path < 0) continue;
          std::vector<uint8_t> sym = sym0;
          sym[at(i, j, k)] ^= uint8_t(1 << a);
          // §10.4 signs along the pseudocode's paths.
          std::vector<uint8_t> S(sym.size(), 0);
          for (uint32_t z = 0; z < nz; ++z)
            for (uint32_t y = 0; y < ny; ++y)
              for (uint32_t x = 0; x < nx; ++x)
                S[at(x, y, z)] = x > 0   ? uint8_t(S[at(x - 1, y, z)] ^ (sym[at(x - 1, y, z)] & 1))
                                 : y > 0 ? uint8_t(S[at(0, y - 1, z)] ^ ((sym[at(0, y - 1, z)] >> 1) & 1))
                                 : z > 0 ? uint8_t(S[at(0, 0, z - 1)] ^ ((sym[at(0, 0, z - 1)] >> 2) & 1))
                                         : uint8_t(origin_inside);
          const detail::VoxelValueFn values = [&](uint32_t x, uint32_t y, uint32_t z) {
            const double w = v.value(at(x, y, z));
            if ((w >= c) == bool(S[at(x, y, z)])) return w;
            return w >= c ? cc - 1 - (w - cc) : cc + (cc - 1 - w);  // the same d on the other side
          };
          // The edited list in octree order, its q-values from the values.
          std::vector<std::pair<uint64_t, std::array<uint32_t, 3>>> order;
          for (uint32_t z = 0; z < nz; ++z)
            for (uint32_t y = 0; y < ny; ++y)
              for (uint32_t x = 0; x < nx; ++x)
                if (sym[at(x, y, z)]) order.push_back({detail::morton_key(x, y, z), {x, y, z}});
          std::sort(order.begin(), order.end());
          detail::CodeList l;
          std::vector<uint8_t> flipped(sym.size(), 0);  // end points whose values are mirrored
          for (const auto& [key, q0] : order) {
            (void)key;
            const uint8_t sp = sym[at(q0[0], q0[1], q0[2])];
            l.points.push_back(q0);
            l.symbols.push_back(sp);
            for (int b = 0; b < 3; ++b) {
              if (!(sp & (1 << b))) continue;
              const uint32_t x1 = q0[0] + (b == 0), y1 = q0[1] + (b == 1), z1 = q0[2] + (b == 2);
              const double v0 = values(q0[0], q0[1], q0[2]), v1 = values(x1, y1, z1);
              flipped[at(q0[0], q0[1], q0[2])] |= uint8_t(v0 != v.value(at(q0[0], q0[1], q0[2])));
              flipped[at(x1, y1, z1)] |= uint8_t(v1 != v.value(at(x1, y1, z1)));
              if (S[at(q0[0], q0[1], q0[2])] == S[at(x1, y1, z1)]) {
                l.tcodes.push_back(0);
                continue;
              }
              const double q = std::floor((c - v0) / (v1 - v0) * double(1u << m));
              l.tcodes.push_back(uint16_t(std::min(q, double((1u << m) - 1))));
            }
          }
          const size_t mirrored = size_t(std::count(flipped.begin(), flipped.end(), uint8_t(1)));
          if (mirrored <= best[path].mirrored) continue;
          Surface x;
          try {
            x = detail::pack_surface(g, l, c, m, origin_inside, 9, Codec::Context);
          } catch (const Error&) {
            continue;  // a derived symbol bit would differ (§6.4.4): codec 2 cannot write this edge set
          }
          x.stream[2] = detail::voxel_values_encode(g, l, c, m, origin_inside, values);
          if (x.stream[2].empty()) die(std::string(names[path]) + ": values not codable");
          x.voxel_values = true;
          x.triangle_count = base.surfaces[0].triangle_count;
          best[path].mirrored = mirrored;
          best[path].at = "(" + std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k) + ")";
          best[path].file = base;
          best[path].file.surfaces[0] = x;
        }
  for (int p = 0; p < 3; ++p) {
    if (best[p].mirrored == 0) die(std::string(names[p]) + ": no edge set that codec 2 can write");
    s.bad_decode(names[p],
                 std::string("§6.4.8, §10.4: u8 8x7x6 ball at the grid's corner, isovalue 150.5, m = 8, stream 2 as "
                             "voxel values; ") +
                     where[p] + ", at " + best[p].at + ", is toggled, so the sides of " +
                     std::to_string(best[p].mirrored) + (best[p].mirrored == 1 ? " end point follow" : " end points follow") +
                     " §10.4's paths and not the volume (values mirrored about c); stream 2 decodes to its end, then "
                     "the edge set is inconsistent" +
                     (p == 2 ? " (a decoder that takes column 0 from the slice below through z-edges reads stream 2 "
                               "differently)"
                             : ""),
                 ErrorCode::EdgeSetInconsistent, best[p].file);
  }
}

std::vector<OutputFile> generate() {
  Suite s;
  add_voxel_types(s);
  add_tbits(s);
  add_surfaces(s);
  add_boundary(s);
  add_thin(s);
  add_cases(s);
  add_spec_examples(s);
  add_affines(s);
  add_extent(s);
  add_container(s);
  add_deflate_variants(s);
  add_special(s);
  add_codec2(s);

  const File base = base_file();
  const Bytes b = write_buffer(base);
  add_invalid_container(s, b);
  add_invalid_grid(s, b);
  add_invalid_surf_header(s, base);
  add_invalid_streams(s, base);
  add_invalid_octree(s, base);
  add_invalid_code_list(s, base);
  add_invalid_meta(s, b);
  add_invalid_codec2(s);
  add_invalid_codec2_voxels_inconsistent(s);

  std::vector<OutputFile> out;
  std::string json = "{\n  \"format_version\": \"" + std::to_string(kFormatVersionMajor) + "." +
                     std::to_string(kFormatVersionMinor) + "\",\n  \"vectors\": [\n";
  bool first = true;
  std::vector<std::string> names;
  for (const ValidVector& v : s.valid) {
    const std::string path = "valid/" + v.name;
    std::vector<Mesh> meshes;
    Outcome o = try_file(v.bytes, path, &meshes);
    if (o.failed) die(path + " should be valid but fails: " + o.message);
    json += std::string(first ? "" : ",\n") + "    {\"file\": " + json_string(path) +
            ", \"valid\": true, \"description\": " + json_string(v.description) + ",\n     \"surfaces\": [";
    for (size_t m = 0; m < meshes.size(); ++m)
      json += std::string(m ? ",\n                  " : "") + surface_json(meshes[m]);
    json += "]}";
    first = false;
    out.push_back({path, v.bytes});
    names.push_back(path);
  }
  for (const InvalidVector& v : s.invalid) {
    const std::string path = "invalid/" + v.name;
    Outcome o = try_file(v.bytes, path, nullptr);
    if (!o.failed) die(path + " should fail (" + v.rule + ") but reads and decodes");
    if (o.code != v.code || o.decode_stage != v.decode_stage || o.surface != v.surface)
      die(path + " should fail with " + error_code_name(v.code) +
          (v.decode_stage ? " when decoding" : " when reading") + " but fails with " + error_code_name(o.code) + ": " +
          o.message);
    if (o.message.find(path) == std::string::npos || o.message.find("§") == std::string::npos)
      die(path + ": the message does not name the file and a section: " + o.message);
    json += ",\n    {\"file\": " + json_string(path) + ", \"valid\": false, \"rule\": " + json_string(v.rule) +
            ", \"error\": " + json_string(error_code_name(v.code)) + ", \"stage\": \"" +
            (v.decode_stage ? "decode" : "read") + "\"" +
            (v.decode_stage ? ", \"surface\": " + std::to_string(v.surface) : std::string()) + "}";
    out.push_back({path, v.bytes});
    names.push_back(path);
  }
  json += "\n  ]\n}\n";
  std::sort(names.begin(), names.end());
  if (std::adjacent_find(names.begin(), names.end()) != names.end()) die("two vectors with the same name");
  out.push_back({"manifest.json", Bytes(json.begin(), json.end())});
  return out;
}

}  // namespace isc::conformance

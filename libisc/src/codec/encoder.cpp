// §8 the encoder: volume -> code list -> streams -> surface.
// Memory: the volume plus O(surface size) — one pass over the volume collects
// the crossed edges, which are then sorted into octree order.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <type_traits>

#include "codec/codelist.h"
#include "codec/context.h"
#include "codec/voxel_values.h"
#include "format/bytes.h"
#include "format/container.h"
#include "format/limits.h"

namespace isc {
namespace detail {

// Spreads the 16 low bits of v to every third bit.
static uint64_t spread3(uint64_t v) {
  v &= 0xFFFF;
  v = (v | (v << 16)) & 0x0000FF0000FFull;
  v = (v | (v << 8)) & 0x00F00F00F00Full;
  v = (v | (v << 4)) & 0x0C30C30C30C3ull;
  v = (v | (v << 2)) & 0x249249249249ull;
  return v;
}

// Inverse of spread3.
uint32_t compact3(uint64_t v) {
  v &= 0x249249249249ull;
  v = (v | (v >> 2)) & 0x0C30C30C30C3ull;
  v = (v | (v >> 4)) & 0x00F00F00F00Full;
  v = (v | (v >> 8)) & 0x0000FF0000FFull;
  v = (v | (v >> 16)) & 0xFFFFull;
  return uint32_t(v);
}

// §10.1: octree preorder is Morton order with x in the lowest bit.
uint64_t morton_key(uint32_t i, uint32_t j, uint32_t k) { return spread3(i) | (spread3(j) << 1) | (spread3(k) << 2); }

// §8.2 quantizer. `t` is NaN when an end is NaN or -inf; the crossing is
// then put at the inside end, like a padding point (§8.3).
uint16_t quantize_t(double t, int m, bool lower_end_inside) {
  const uint32_t levels = uint32_t(1) << m;
  if (std::isnan(t)) return lower_end_inside ? 0 : uint16_t(levels - 1);
  if (t < 0) t = 0;
  double q = std::floor(t * double(levels));
  if (q > double(levels - 1)) q = double(levels - 1);
  return uint16_t(q);
}

namespace {

struct Entry {
  uint64_t key;
  uint32_t first_t;
  uint8_t symbol;
};

// §8.1 classification, one z-slice of the coded grid at a time: bit I of
// word (J, I / 64) of `mask` is set iff grid point (I, J, K) is inside
// (v >= c). Padding points (--close, §8.3) and NaN are outside. For integer
// types v >= c is v >= ceil(c) in T itself (exact: every integer value of T
// is a double), so the comparison of a row vectorizes; 64 results are packed
// into a word eight bytes at a time.
template <class T>
void inside_mask(const Volume& vol, double c, int64_t K, int64_t o, size_t W, std::vector<uint64_t>* mask) {
  std::fill(mask->begin(), mask->end(), 0);
  const int64_t sx = vol.dims[0], sy = vol.dims[1], sz = vol.dims[2];
  const int64_t k = K - o;
  if (k < 0 || k >= sz) return;
  T t0{};
  if constexpr (std::is_integral_v<T>) {
    const double t = std::ceil(c);
    if (t > double(std::numeric_limits<T>::max())) return;  // no value is inside
    t0 = t <= double(std::numeric_limits<T>::min()) ? std::numeric_limits<T>::min() : T(t);
  }
  const T* v = reinterpret_cast<const T*>(vol.data.data());
  uint8_t in[64];
  for (int64_t j = 0; j < sy; ++j) {
    const T* row = v + (k * sy + j) * sx;
    uint64_t* m = mask->data() + size_t(j + o) * W;
    for (int64_t base = 0; base < sx; base += 64) {
      const int n = int(std::min<int64_t>(64, sx - base));
      const T* x = row + base;
      if constexpr (std::is_integral_v<T>) {
        for (int b = 0; b < n; ++b) in[b] = uint8_t(x[b] >= t0);
      } else {
        for (int b = 0; b < n; ++b) in[b] = uint8_t(double(x[b]) >= c);  // NaN: outside
      }
      for (int b = n; b < 64; ++b) in[b] = 0;
      uint64_t bits = 0;
      for (int g = 0; g < 64; g += 8) {
        // in[g + i] (0 or 1) is byte i of `eight` on every host (load_u64 is
        // little-endian); the multiply moves byte i to bit 56 + i, the
        // products land on distinct bits, no carries.
        const uint64_t eight = load_u64(in + g);
        bits |= ((eight * 0x0102040810204080ull) >> 56) << g;
      }
      // Grid point I = base + o: word base / 64, shifted by o (0 or 1).
      const size_t w = size_t(base >> 6);
      m[w] |= bits << o;
      if (o && (bits >> 63)) m[w + 1] |= 1;
    }
  }
}

// §8.1-§8.2: the code-list points of the coded grid in raster order (K, J, I),
// with their symbols and the q-values of their crossed edges. Rows are
// classified into bitmaps, so the crossed edges of 64 points are found with a
// few word operations and only the points with a crossing are visited.
template <class T>
void scan(const Volume& vol, double c, int m, bool close, std::vector<Entry>* entries, std::vector<uint16_t>* tcodes,
          bool* origin_inside) {
  const int64_t o = close ? 1 : 0;
  const int64_t gx = vol.dims[0] + 2 * o, gy = vol.dims[1] + 2 * o, gz = vol.dims[2] + 2 * o;
  const int64_t sx = vol.dims[0], sy = vol.dims[1], sz = vol.dims[2];
  const T* data = reinterpret_cast<const T*>(vol.data.data());
  // The value of grid point (I, J, K) in double; NaN for a padding point.
  const auto value = [&](int64_t I, int64_t J, int64_t K) {
    const int64_t i = I - o, j = J - o, k = K - o;
    if (i < 0 || j < 0 || k < 0 || i >= sx || j >= sy || k >= sz) return std::nan("");
    return double(data[(k * sy + j) * sx + i]);
  };
  const size_t W = size_t(gx + 63) / 64;
  const uint64_t last_x = (gx - 1) % 64 ? (uint64_t(1) << ((gx - 1) % 64)) - 1 : ~uint64_t(0);  // points I < gx - 1 of the last word
  const size_t Wx = size_t(gx - 1 + 63) / 64;  // words holding points I < gx - 1
  std::vector<uint64_t> cur(size_t(gy) * W), nxt(size_t(gy) * W);
  inside_mask<T>(vol, c, 0, o, W, &cur);
  *origin_inside = value(0, 0, 0) >= c;  // §8.1 inside iff v >= c (NaN is outside)
  for (int64_t K = 0; K < gz; ++K) {
    const bool has_z = K + 1 < gz;
    if (has_z) inside_mask<T>(vol, c, K + 1, o, W, &nxt);
    for (int64_t J = 0; J < gy; ++J) {
      const uint64_t* r0 = cur.data() + size_t(J) * W;
      const uint64_t* ry = J + 1 < gy ? r0 + W : nullptr;
      const uint64_t* rz = has_z ? nxt.data() + size_t(J) * W : nullptr;
      for (size_t w = 0; w < W; ++w) {
        // Crossed +x edges: the point and the next one differ (I < gx - 1).
        uint64_t ex = 0;
        if (w < Wx) {
          ex = r0[w] ^ ((r0[w] >> 1) | (w + 1 < W ? r0[w + 1] << 63 : 0));
          if (w + 1 == Wx) ex &= last_x;
        }
        const uint64_t ey = ry ? r0[w] ^ ry[w] : 0;
        const uint64_t ez = rz ? r0[w] ^ rz[w] : 0;
        for (uint64_t any = ex | ey | ez; any; any &= any - 1) {
          const int b = __builtin_ctzll(any);
          const int64_t I = int64_t(w) * 64 + b;
          const uint8_t sym = uint8_t(((ex >> b) & 1) | ((ey >> b) & 1) << 1 | ((ez >> b) & 1) << 2);
          entries->push_back(Entry{morton_key(uint32_t(I), uint32_t(J), uint32_t(K)), uint32_t(tcodes->size()), sym});
          const double vp = value(I, J, K);
          const bool ip = (r0[w] >> b) & 1;
          const double vq[3] = {sym & 1 ? value(I + 1, J, K) : 0.0, sym & 2 ? value(I, J + 1, K) : 0.0,
                                sym & 4 ? value(I, J, K + 1) : 0.0};
          for (int a = 0; a < 3; ++a)
            if (sym & (1 << a)) tcodes->push_back(quantize_t((c - vp) / (vq[a] - vp), m, ip));  // §8.2
        }
      }
    }
    std::swap(cur, nxt);
  }
}

void scan_any(const Volume& vol, double c, int m, bool close, std::vector<Entry>* e, std::vector<uint16_t>* t, bool* oi) {
  switch (vol.type) {
    case VoxelType::U8: return scan<uint8_t>(vol, c, m, close, e, t, oi);
    case VoxelType::I8: return scan<int8_t>(vol, c, m, close, e, t, oi);
    case VoxelType::U16: return scan<uint16_t>(vol, c, m, close, e, t, oi);
    case VoxelType::I16: return scan<int16_t>(vol, c, m, close, e, t, oi);
    case VoxelType::U32: return scan<uint32_t>(vol, c, m, close, e, t, oi);
    case VoxelType::I32: return scan<int32_t>(vol, c, m, close, e, t, oi);
    case VoxelType::F32: return scan<float>(vol, c, m, close, e, t, oi);
    case VoxelType::F64: return scan<double>(vol, c, m, close, e, t, oi);
  }
  throw Error(ErrorCode::InvalidArgument, "volume has an unknown voxel type");
}

// Entries by Morton key (the keys are distinct: one entry per grid point).
// A least-significant-digit radix sort in 11-bit digits over the bits the
// keys use: 3·ceil(log2 n) bits for n points per axis, so two passes up to
// 128, three up to 2048.
void sort_by_key(std::vector<Entry>* entries) {
  std::vector<Entry>& e = *entries;
  uint64_t top = 0;
  for (const Entry& x : e) top |= x.key;
  constexpr int kDigit = 11;
  constexpr size_t kBuckets = size_t(1) << kDigit;
  std::vector<Entry> tmp(e.size());
  std::vector<uint32_t> count(kBuckets);
  for (int shift = 0; shift < 64 && (top >> shift) != 0; shift += kDigit) {
    std::fill(count.begin(), count.end(), 0);
    for (const Entry& x : e) ++count[(x.key >> shift) & (kBuckets - 1)];
    uint32_t sum = 0;
    for (uint32_t& c : count) {
      const uint32_t n = c;
      c = sum;
      sum += n;
    }
    for (const Entry& x : e) tmp[count[(x.key >> shift) & (kBuckets - 1)]++] = x;
    e.swap(tmp);
  }
}

uint32_t checked_u32(size_t n, const char* what) {
  if (n > limits::kMaxEdges)
    throw Error(ErrorCode::SurfaceCounts, std::string("surface has ") + std::to_string(n) + " " + what +
                                              ", more than the 2^28 limit of §9");
  return uint32_t(n);
}

}  // namespace

Surface pack_surface(const Grid& grid, const CodeList& list, double c, int tbits, bool origin_inside, int level,
                     Codec codec, const VoxelValueFn* values) {
  Surface s;
  s.isovalue = c;
  s.tbits = tbits;
  s.codec = codec;
  s.origin_inside = origin_inside;
  s.point_count = checked_u32(list.points.size(), "points");
  s.edge_count = checked_u32(list.tcodes.size(), "crossed edges");
  // §6.3 raw sizes, for both codecs: the §10.1 octree stream's bytes, P, and
  // E or 2E (§10.3: u16 when m > 8).
  s.raw_size[1] = s.point_count;
  s.raw_size[2] = s.edge_count * (tbits <= 8 ? 1u : 2u);
  if (codec == Codec::Context) {
    // The codec-2 walk counts the §10.1 node bits itself; the stream is not built.
    uint64_t bits = 0;
    s.stream = context_encode(grid.dims, list, tbits, &bits);  // §6.4
    s.raw_size[0] = uint32_t((bits + 7) / 8);
    if (values) {
      // §6.4.7: voxel values when they are shorter than the shorter of modes 0 and 1.
      std::vector<uint8_t> vv = voxel_values_encode(grid, list, c, tbits, origin_inside, *values);
      if (!vv.empty() && vv.size() < s.stream[2].size()) {
        s.stream[2] = std::move(vv);
        s.voxel_values = true;
      }
    }
  } else {
    uint64_t bits = 0;
    std::vector<uint8_t> raw[3];
    raw[0] = octree_encode(grid.dims, list.points, &bits);
    raw[1].assign(list.symbols.begin(), list.symbols.end());
    raw[2].reserve(s.raw_size[2]);
    for (uint16_t q : list.tcodes) {
      raw[2].push_back(uint8_t(q));
      if (tbits > 8) raw[2].push_back(uint8_t(q >> 8));  // §10.3 u16 little-endian
    }
    s.raw_size[0] = uint32_t(raw[0].size());
    for (int k = 0; k < 3; ++k) s.stream[k] = deflate_stream(raw[k], level, /*filtered=*/k > 0);
  }
  return s;
}

Surface encode_surface(const Volume& vol, const Grid& grid, double c, const EncodeOptions& opt) {
  std::vector<Entry> entries;
  std::vector<uint16_t> tscan;
  bool origin_inside = false;
  scan_any(vol, c, opt.tbits, opt.close, &entries, &tscan, &origin_inside);
  checked_u32(tscan.size(), "crossed edges");
  // §10.1: the code list is in octree preorder, which is Morton order.
  sort_by_key(&entries);
  CodeList list;
  list.points.reserve(entries.size());
  list.symbols.reserve(entries.size());
  list.tcodes.reserve(tscan.size());
  for (const Entry& e : entries) {
    list.points.push_back({compact3(e.key), compact3(e.key >> 1), compact3(e.key >> 2)});
    list.symbols.push_back(e.symbol);
    int n = (e.symbol & 1) + ((e.symbol >> 1) & 1) + (e.symbol >> 2);
    for (int k = 0; k < n; ++k) list.tcodes.push_back(tscan[e.first_t + k]);
  }
  entries.clear();
  entries.shrink_to_fit();
  tscan.clear();
  tscan.shrink_to_fit();

  // §6.4.8: voxel values need integer voxels within 2^16 of c (types of at most 16 bits).
  const VoxelType t = vol.type;
  const bool small_int = t == VoxelType::U8 || t == VoxelType::I8 || t == VoxelType::U16 || t == VoxelType::I16;
  const int64_t o = opt.close ? 1 : 0;
  const size_t sx = vol.dims[0], sy = vol.dims[1];
  const VoxelValueFn values = [&vol, o, sx, sy](uint32_t i, uint32_t j, uint32_t k) {
    return vol.value(size_t(i - o) + sx * (size_t(j - o) + sy * size_t(k - o)));
  };
  const bool use_values = opt.voxel_values && small_int && opt.codec == Codec::Context && std::fabs(c) <= kVoxelValueMaxIsovalue;
  Surface s = pack_surface(grid, list, c, opt.tbits, origin_inside, opt.deflate_level, opt.codec,
                           use_values ? &values : nullptr);
  PolygonizeResult pr = polygonize(grid, list, origin_inside, opt.tbits, /*count_only=*/true, 0, "encoder");
  if (pr.triangles > 4ull * s.edge_count)
    throw Error(ErrorCode::TriangleCount, "encoder produced more triangles than §6 allows");
  s.triangle_count = uint32_t(pr.triangles);
  return s;
}

}  // namespace detail

bool tbits_reach_voxel_depth(VoxelType type, int tbits) {
  return voxel_type_is_integer(type) && tbits >= voxel_type_bits(type);
}

File encode(const Volume& vol, const EncodeOptions& opt) {
  if (opt.isovalues.empty()) throw Error(ErrorCode::InvalidArgument, "encode: no isovalue given");
  for (double c : opt.isovalues)
    if (!std::isfinite(c)) throw Error(ErrorCode::InvalidArgument, "encode: isovalue is not finite (§6)");
  if (opt.tbits < 1 || opt.tbits > 16)
    throw Error(ErrorCode::InvalidArgument, "encode: tbits = " + std::to_string(opt.tbits) + " is outside 1..16 (§6)");
  if (opt.codec != Codec::Deflate && opt.codec != Codec::Context)
    throw Error(ErrorCode::UnsupportedCodec, "encode: unknown codec " + std::to_string(int(opt.codec)) + " (§6)");
  if (opt.deflate_level < 1 || opt.deflate_level > 9)
    throw Error(ErrorCode::InvalidArgument, "encode: deflate level must be 1..9");
  if (opt.isovalues.size() > limits::kMaxSurfaces)
    throw Error(ErrorCode::InvalidArgument, "encode: more than 65535 isovalues (§9)");
  const std::string src = vol.source.empty() ? std::string("volume") : vol.source;
  if (vol.data.size() != vol.voxel_count() * voxel_size(vol.type))
    throw Error(ErrorCode::InvalidArgument, src + ": voxel data size does not match dims and type");
  File f;
  const uint32_t pad = opt.close ? 2 : 0;
  for (int a = 0; a < 3; ++a) {
    uint64_t d = uint64_t(vol.dims[a]) + pad;
    if (vol.dims[a] < limits::kMinDim || d > limits::kMaxDim)
      throw Error(ErrorCode::GridDims, src + ": " + "xyz"[a] + "-dimension " + std::to_string(vol.dims[a]) +
                                           (opt.close ? " (+2 for --close)" : "") + " is outside 2..32768 (§5, §9)");
    f.grid.dims[a] = uint32_t(d);
  }
  if (uint64_t(f.grid.dims[0]) * f.grid.dims[1] > limits::kMaxSliceSize)
    throw Error(ErrorCode::GridDims, src + ": nx*ny exceeds 2^25 (§9)");
  f.grid.voxel_type = vol.type;
  f.grid.padded = opt.close;
  f.grid.affine = vol.affine;
  if (opt.close)  // §8.3: coded index I is source index I - 1
    for (int r = 0; r < 3; ++r) f.grid.affine.m[r][3] -= vol.affine.m[r][0] + vol.affine.m[r][1] + vol.affine.m[r][2];
  // §5: the range of the finite voxels, 0/0 when there are none.
  vol.value_range(&f.grid.value_min, &f.grid.value_max);
  if (!std::isfinite(f.grid.value_min) || !std::isfinite(f.grid.value_max)) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (size_t n = 0; n < vol.voxel_count(); ++n) {
      double x = vol.value(n);
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    }
    f.grid.value_min = lo <= hi ? lo : 0;
    f.grid.value_max = lo <= hi ? hi : 0;
  }
  double det = f.grid.affine.determinant();
  if (!(det != 0.0) || !std::isfinite(det)) throw Error(ErrorCode::GridAffine, src + ": index-to-world affine is singular");
  for (int r = 0; r < 3; ++r)
    if (!(affine_extent(f.grid.affine, f.grid.dims, r) <= 0x1p127))
      throw Error(ErrorCode::GridAffine, src + ": index-to-world affine maps the grid beyond 2^127 (§5)");
  for (double c : opt.isovalues) f.surfaces.push_back(detail::encode_surface(vol, f.grid, c, opt));
  f.metadata = opt.metadata;
  return f;
}

}  // namespace isc

// §6.4.8 codec 2, stream 2 as voxel values. The end points of the crossed
// edges are visited in raster order (z, then y, then x), one z-slice at a
// time, as §10.4 derives the signs; each value is coded as its distance from
// the isovalue on its own side, with contexts from the values of its lower
// neighbours along x, y and z. Memory: two slices of bitmaps (O(nx*ny/64)
// words each) with their points by row, three rows of distances by x (O(nx))
// plus O(surface), as in polygonization.
#include "codec/voxel_values.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "codec/context_coder.h"
#include "util/bits.h"

namespace isc::detail {
namespace {

constexpr int kMaxVK = 16;                 // u = d + 1 <= 2^16 + ... : k in 0..16
constexpr int kSideContexts = 97;          // §6.4.8 context classes per side
constexpr int kVContexts = 2 * kSideContexts;


inline int bit_length(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }


// §6.4.8 half-octave bucket of a mean distance: 0, 1, then two per octave, at most 31.
inline int half_octave(uint64_t x) {
  if (x < 2) return int(x);
  const int b = bit_length(x);
  return std::min(2 * (b - 1) + int((x >> (b - 2)) & 1), 31);
}

// floor(x / n) for n = 1..3 and x < 2^32, by a multiplication (x * 0xAAAAAAAB >> 33 is x / 3).
inline uint64_t div_small(uint64_t x, int n) {
  static constexpr uint64_t kRecip[4] = {0, uint64_t(1) << 33, uint64_t(1) << 32, 0xAAAAAAABull};
  return (x * kRecip[n]) >> 33;
}

struct SlicePt {
  uint32_t i, j, v, sym;  // coordinates in the slice, first vertex (§10.3), symbol
};

struct VSlice {
  uint32_t k = 0;
  std::vector<uint64_t> X, Y, Z, S, End;  // ny rows of W words
  std::vector<uint32_t> first;            // ny + 1: the end points before row j, raster order
  std::vector<uint32_t> d;                // distance of each end point, raster order
  std::vector<SlicePt> pts;               // the slice's points by row (any order within a row)
  std::vector<uint32_t> row;              // ny + 1: the points of row j are pts[row[j] .. row[j + 1])
};

template <bool kEncode>
class Sweep {
 public:
  Sweep(const Grid& grid, const CodeList& list, double c, int tbits, bool origin_inside)
      : list_(list),
        nx_(grid.dims[0]),
        ny_(grid.dims[1]),
        nz_(grid.dims[2]),
        W_((size_t(grid.dims[0]) + 63) / 64),
        padded_(grid.padded),
        c_(c),
        ceil_c_(int64_t(std::ceil(c))),
        m_(tbits),
        origin_inside_(origin_inside) {}

  RangeEncoder enc;
  RangeDecoder* dec = nullptr;
  const VoxelValueFn* value = nullptr;
  bool eligible = true;      // encoder: every end value is an integer below 2^16 from c
  HugeVector<uint16_t> q;    // per crossed edge, vertex order

  void run() {
    const size_t P = list_.points.size();
    std::vector<uint32_t> start(size_t(nz_) + 1, 0);
    for (size_t p = 0; p < P; ++p) ++start[list_.points[p][2] + 1];
    for (uint32_t k = 0; k < nz_; ++k) start[k + 1] += start[k];
    std::vector<SlicePt> bucket(P);
    {
      std::vector<uint32_t> fill(start.begin(), start.end() - 1);
      uint32_t v = 0;
      for (size_t p = 0; p < P; ++p) {
        const auto& pt = list_.points[p];
        const uint32_t sym = list_.symbols[p] & 7u;
        bucket[fill[pt[2]]++] = SlicePt{pt[0], pt[1], v, sym};
        v += (sym & 1) + ((sym >> 1) & 1) + (sym >> 2);
      }
      q.assign(v, 0);
    }
    for (VSlice& s : sl_) {
      for (auto* b : {&s.X, &s.Y, &s.Z, &s.S, &s.End}) b->assign(size_t(ny_) * W_, 0);
      s.first.assign(size_t(ny_) + 1, 0);
      s.row.assign(size_t(ny_) + 1, 0);
    }
    for (auto* r : {&rowd_[0], &rowd_[1], &rowb_}) r->assign(size_t(W_) * 64 + 1, 0);
    VSlice* cur = &sl_[0];
    VSlice* prev = &sl_[1];
    bool have_prev = false, prev_empty = false;
    for (uint32_t k = 0; k < nz_; ++k) {
      // As in §11's sweep: a slice without points after one without points
      // has no end point and the signs of the one before.
      const bool empty = start[k] == start[k + 1];
      if (k > 0 && empty && prev_empty) continue;
      prev_empty = empty;
      std::swap(cur, prev);
      load(*cur, k, bucket.data() + start[k], bucket.data() + start[k + 1]);
      signs(*cur, have_prev ? prev : nullptr);
      const VSlice* below = have_prev && prev->k + 1 == k ? prev : nullptr;
      ends(*cur, below);
      values(*cur, below);
      if (!eligible) return;
      have_prev = true;
    }
  }

 private:
  void load(VSlice& s, uint32_t k, const SlicePt* b, const SlicePt* e) {
    s.k = k;
    std::fill(s.X.begin(), s.X.end(), 0);
    std::fill(s.Y.begin(), s.Y.end(), 0);
    std::fill(s.Z.begin(), s.Z.end(), 0);
    // A counting sort by row (the crossings of §6.4.8 are taken row by row).
    std::fill(s.row.begin(), s.row.end(), 0);
    for (const SlicePt* p = b; p != e; ++p) ++s.row[p->j + 1];
    for (uint32_t j = 0; j < ny_; ++j) s.row[j + 1] += s.row[j];
    s.pts.resize(size_t(e - b));
    fill_.assign(s.row.begin(), s.row.end() - 1);
    for (const SlicePt* p = b; p != e; ++p) s.pts[fill_[p->j]++] = *p;
    for (const SlicePt& p : s.pts) {
      const size_t w = p.j * W_ + p.i / 64;
      const uint64_t bit = uint64_t(1) << (p.i % 64);
      s.X[w] |= bit & (0 - uint64_t(p.sym & 1));  // masks, not branches on the symbol
      s.Y[w] |= bit & (0 - uint64_t((p.sym >> 1) & 1));
      s.Z[w] |= bit & (0 - uint64_t(p.sym >> 2));
    }
  }

  // §10.4 signs along exactly its paths (§6.4.8 reads them for every edge set,
  // consistent or not): the corner (0, 0, k) from the corner below (or the
  // origin; the slices skipped in between have no crossed edge), column 0
  // from the y-edges down it, the rows from the x-edges.
  void signs(VSlice& s, const VSlice* prev) const {
    const uint64_t last = (nx_ % 64) ? ((uint64_t(1) << (nx_ % 64)) - 1) : ~uint64_t(0);
    for (uint32_t j = 0; j < ny_; ++j) {
      uint64_t seed;
      if (j > 0)
        seed = (s.S[(j - 1) * W_] ^ s.Y[(j - 1) * W_]) & 1;
      else
        seed = prev ? (prev->S[0] ^ prev->Z[0]) & 1 : (origin_inside_ ? 1 : 0);
      row_signs(&s.X[j * W_], &s.S[j * W_], W_, last, seed);
    }
  }

  // §6.4.8: the end points of the crossed edges in slice s (less padding points).
  void ends(VSlice& s, const VSlice* below) const {
    const uint64_t last = (nx_ % 64) ? ((uint64_t(1) << (nx_ % 64)) - 1) : ~uint64_t(0);
    for (uint32_t j = 0; j < ny_; ++j)
      for (size_t w = 0; w < W_; ++w) {
        const size_t at = j * W_ + w;
        uint64_t e = s.X[at] | (s.X[at] << 1) | (w > 0 ? s.X[at - 1] >> 63 : 0) | s.Y[at] | s.Z[at];
        if (j > 0) e |= s.Y[at - W_];
        if (below) e |= below->Z[at];
        if (w + 1 == W_) e &= last;
        if (padded_) {
          if (s.k == 0 || s.k + 1 == nz_ || j == 0 || j + 1 == ny_) e = 0;
          if (w == 0) e &= ~uint64_t(1);
          if (w + 1 == W_) e &= ~(uint64_t(1) << ((nx_ - 1) % 64));
        }
        s.End[at] = e;
      }
    uint32_t n = 0;
    for (uint32_t j = 0; j < ny_; ++j) {
      s.first[j] = n;
      for (size_t w = 0; w < W_; ++w) n += popcount64(s.End[j * W_ + w]);
    }
    s.first[ny_] = n;
    s.d.assign(n, 0);
  }

  static bool end_at(const VSlice& s, size_t W, uint32_t i, uint32_t j) {
    return (s.End[j * W + i / 64] >> (i % 64)) & 1;
  }
  static bool sign_at(const VSlice& s, size_t W, uint32_t i, uint32_t j) { return (s.S[j * W + i / 64] >> (i % 64)) & 1; }

  // §6.4.8: the distances of the end points of slice s, in raster order, and
  // row by row the q-values of the edges whose upper end is in the row. The
  // distances of the row, of the row before and of the same row in the slice
  // below are held by x (rowd_, rowb_); entries of other points are stale
  // and never used (every use is masked by, or is of, an end point).
  void values(VSlice& s, const VSlice* below) {
    uint32_t n = 0;
    for (uint32_t j = 0; j < ny_; ++j) {
      uint32_t* const dc = rowd_[j & 1].data() + 1;
      const uint32_t* const dp = rowd_[(j & 1) ^ 1].data() + 1;
      uint32_t* const db = rowb_.data();
      if (below) {
        uint32_t nb = below->first[j];
        for (size_t w = 0; w < W_; ++w)
          for (uint64_t e = below->End[j * W_ + w]; e; e &= e - 1) db[w * 64 + __builtin_ctzll(e)] = below->d[nb++];
      }
      for (size_t w = 0; w < W_; ++w) {
        const size_t at = j * W_ + w;
        const uint64_t E = s.End[at];
        if (!E) continue;
        // Bit b of these words is about the point i = 64w + b: its sign, and
        // whether its lower neighbour along x, y, z is an end point on the
        // same side (xs, ys, zs) or on the other (xo, yo, zo).
        const uint64_t S = s.S[at];
        const uint64_t Sx = (S << 1) | (w > 0 ? s.S[at - 1] >> 63 : 0);
        const uint64_t Ex = (E << 1) | (w > 0 ? s.End[at - 1] >> 63 : 0);
        const uint64_t Sy = j > 0 ? s.S[at - W_] : 0, Ey = j > 0 ? s.End[at - W_] : 0;
        const uint64_t Sz = below ? below->S[at] : 0, Ez = below ? below->End[at] : 0;
        const uint64_t xs = Ex & ~(Sx ^ S), xo = Ex & (Sx ^ S);
        const uint64_t ys = Ey & ~(Sy ^ S), yo = Ey & (Sy ^ S);
        const uint64_t zs = Ez & ~(Sz ^ S), zo = Ez & (Sz ^ S);
        for (uint64_t e = E; e; e &= e - 1, ++n) {
          const int b = __builtin_ctzll(e);
          const uint32_t i = uint32_t(w * 64) + uint32_t(b);
          const bool side = (S >> b) & 1;
          // Summed with masks, not branches (whether a neighbour is an end
          // point, and on which side, is hard to predict).
          const auto mask = [b](uint64_t word) { return 0u - uint32_t((word >> b) & 1); };
          const uint32_t dx = dc[int64_t(i) - 1], dy = dp[i], dz = db[i];  // dc[-1] exists (rowd_ offset)
          const uint64_t same = uint64_t(dx & mask(xs)) + (dy & mask(ys)) + (dz & mask(zs));
          const uint64_t other = uint64_t(dx & mask(xo)) + (dy & mask(yo)) + (dz & mask(zo));
          const int ns = int(((xs >> b) & 1) + ((ys >> b) & 1) + ((zs >> b) & 1));
          const int no = int(((xo >> b) & 1) + ((yo >> b) & 1) + ((zo >> b) & 1));
          const int cls = ns ? 1 + (ns >= 2 ? 32 : 0) + half_octave(div_small(same, ns))
                             : no ? 65 + half_octave(div_small(other, no)) : 0;
          const int ctx = (side ? kSideContexts : 0) + cls;
          uint32_t d = 0;
          if constexpr (kEncode) {
            const double v = (*value)(i, j, s.k);
            // §10.4's sign is the volume's (the encoder's edge set is consistent).
            if ((v >= c_) != side) throw std::logic_error("voxel values: sign field differs from the volume");
            const double dd = side ? v - double(ceil_c_) : double(ceil_c_) - 1 - v;
            if (!(dd >= 0 && dd < 65536.0) || dd != std::floor(dd)) {
              eligible = false;
              return;
            }
            d = uint32_t(dd);
          }
          d = code_distance(ctx, d);
          s.d[n] = d;
          dc[i] = d;
        }
      }
      // The q-values of the x-edges of row j, the y-edges from row j - 1 and
      // the z-edges from row j of the slice below.
      const uint16_t top = uint16_t((1u << m_) - 1);
      for (uint32_t t = s.row[j]; t < s.row[j + 1]; ++t) {
        const SlicePt& p = s.pts[t];
        if (p.sym & 1) q[p.v] = crossing(s, p.i, j, dc[p.i], s, p.i + 1, j, dc[p.i + 1], top);
      }
      if (j > 0)
        for (uint32_t t = s.row[j - 1]; t < s.row[j]; ++t) {
          const SlicePt& p = s.pts[t];
          if (p.sym & 2) q[p.v + (p.sym & 1)] = crossing(s, p.i, j - 1, dp[p.i], s, p.i, j, dc[p.i], top);
        }
      if (below)
        for (uint32_t t = below->row[j]; t < below->row[j + 1]; ++t) {
          const SlicePt& p = below->pts[t];
          if (p.sym & 4)
            q[p.v + (p.sym & 1) + ((p.sym >> 1) & 1)] = crossing(*below, p.i, j, db[p.i], s, p.i, j, dc[p.i], top);
        }
    }
  }

  // §6.4.8 binarization: u = d + 1 = 2^k + f; k in unary (no stop bit at 16),
  // then the bits of f, the first two in a tree per (class, k), the rest per (k, bit).
  uint32_t code_distance(int ctx, uint32_t d) {
    // The decoder's state in locals for the value (as for the q-values of §6.4.5).
    typename RangeDecoder::Regs rg{};
    if constexpr (!kEncode) rg = dec->regs();
    const auto bit = [&](BitModel& model, int truth) {
      if constexpr (kEncode) {
        enc.encode(model, truth);
        return truth;
      } else {
        (void)truth;
        return dec->decode(rg, model);
      }
    };
    const uint32_t u = d + 1;
    const int kt = bit_length(u) - 1;
    BitModel* const vk = vk_ + ctx * (kMaxVK + 1);
    int k = 0;
    while (k < kMaxVK && bit(vk[k], kt > k)) ++k;
    BitModel* const vt = vt_ + (ctx * (kMaxVK + 1) + k) * 4;
    uint32_t r = 1;
    if (k >= 1) r = 2 | uint32_t(bit(vt[1], int(u >> (k - 1)) & 1));
    if (k >= 2) r = (r << 1) | uint32_t(bit(vt[2 + (r & 1)], int(u >> (k - 2)) & 1));
    for (int i = k - 3; i >= 0; --i) r = (r << 1) | uint32_t(bit(vr_[k * 16 + i], int(u >> i) & 1));
    if constexpr (!kEncode) dec->set(rg);
    return r - 1;
  }

  // The value of an end point as a double (exact: |c| <= 2^31, d < 2^17).
  double value_of(bool side, uint32_t d) const {
    const int64_t mask = -int64_t(side);  // d above ceil(c), or d below ceil(c) - 1
    return double(ceil_c_ + ((int64_t(d) & mask) | ((-1 - int64_t(d)) & ~mask)));
  }
  bool padding(uint32_t i, uint32_t j, uint32_t k) const {
    return padded_ && (i == 0 || j == 0 || k == 0 || i + 1 == nx_ || j + 1 == ny_ || k + 1 == nz_);
  }
  // §6.4.8 q of the edge from (i0, j0) of s0 to (i1, j1) of s1, lower end
  // first, with distances d0 and d1 (not read at padding points).
  uint16_t crossing(const VSlice& s0, uint32_t i0, uint32_t j0, uint32_t d0, const VSlice& s1, uint32_t i1, uint32_t j1,
                    uint32_t d1, uint16_t top) const {
    if (padding(i0, j0, s0.k)) return top;  // §8.3: the inside end is p + e_a
    if (padding(i1, j1, s1.k)) return 0;
    const bool a = sign_at(s0, W_, i0, j0), b = sign_at(s1, W_, i1, j1);
    if (a == b) return 0;  // the edge set is inconsistent; §10.4 rejects the surface
    const double v0 = value_of(a, d0), v1 = value_of(b, d1);
    // §8.2 (t is in [0, 1] here, never NaN): q = min(floor(t * 2^m), 2^m - 1).
    const double q = std::floor((c_ - v0) / (v1 - v0) * double(uint32_t(1) << m_));
    return q >= double(top) ? top : uint16_t(q);
  }

  const CodeList& list_;
  uint32_t nx_, ny_, nz_;
  size_t W_;
  bool padded_;
  double c_;
  int64_t ceil_c_;
  int m_;
  bool origin_inside_;
  VSlice sl_[2];
  std::vector<uint32_t> fill_;           // load(): the counting sort's cursors
  std::vector<uint32_t> rowd_[2], rowb_;  // values(): distances of rows j and j - 1, and of row j below, by x
  BitModel vk_[kVContexts * (kMaxVK + 1)];
  BitModel vt_[kVContexts * (kMaxVK + 1) * 4];
  BitModel vr_[(kMaxVK + 1) * 16];
};

}  // namespace

std::vector<uint8_t> voxel_values_encode(const Grid& grid, const CodeList& list, double c, int tbits,
                                         bool origin_inside, const VoxelValueFn& value) {
  if (list.points.empty() || !(std::fabs(c) <= kVoxelValueMaxIsovalue)) return {};
  auto sw = std::make_unique<Sweep<true>>(grid, list, c, tbits, origin_inside);
  sw->value = &value;
  sw->run();
  if (!sw->eligible) return {};
  if (sw->q != list.tcodes) throw std::logic_error("voxel values: the values do not give the code list's q-values (§8.2)");
  return sw->enc.finish();
}

void voxel_values_decode(const Grid& grid, const Surface& s, RangeDecoder& d2, CodeList* list) {
  auto sw = std::make_unique<Sweep<false>>(grid, *list, s.isovalue, s.tbits, s.origin_inside);
  sw->dec = &d2;
  sw->run();
  d2.finish();
  list->tcodes = std::move(sw->q);
}

}  // namespace isc::detail

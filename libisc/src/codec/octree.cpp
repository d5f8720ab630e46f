// §10.1 the branch-on-need octree of code-list points: one bit per in-grid
// node in depth-first preorder, root bit and forced last-child bits implied.
#include <algorithm>

#include "codec/codelist.h"
#include "util/huge_pages.h"

namespace isc::detail {

int octree_depth(const std::array<uint32_t, 3>& dims) {
  uint32_t m = std::max({dims[0], dims[1], dims[2]});
  int d = 1;
  while ((uint32_t(1) << d) < m) ++d;
  return d;
}

namespace {

struct BitWriter {
  std::vector<uint8_t> bytes;
  uint64_t n = 0;
  void put(bool b) {
    if ((n & 7) == 0) bytes.push_back(0);
    if (b) bytes.back() |= uint8_t(0x80u >> (n & 7));  // §10.1 MSB first
    ++n;
  }
};

// Children of the node at `o` with half side `h` that intersect the grid, in order.
int in_grid_children(const std::array<uint32_t, 3>& dims, const std::array<uint32_t, 3>& o, uint32_t h,
                     std::array<std::array<uint32_t, 3>, 8>* out) {
  int n = 0;
  for (int c = 0; c < 8; ++c) {
    std::array<uint32_t, 3> q{o[0] + (c & 1 ? h : 0), o[1] + (c & 2 ? h : 0), o[2] + (c & 4 ? h : 0)};
    if (q[0] < dims[0] && q[1] < dims[1] && q[2] < dims[2]) (*out)[n++] = q;
  }
  return n;
}

struct Encoder {
  const std::array<uint32_t, 3>& dims;
  const Points& pts;
  int d;
  BitWriter w;

  // Node at level `l`, origin `o`, holding points [lo, hi) (non-empty).
  void node(int l, const std::array<uint32_t, 3>& o, size_t lo, size_t hi) {
    if (l == d) return;
    uint32_t h = uint32_t(1) << (d - l - 1);
    std::array<std::array<uint32_t, 3>, 8> ch;
    int n = in_grid_children(dims, o, h, &ch);
    size_t p = lo;
    bool any = false;
    for (int c = 0; c < n; ++c) {
      // Points of this child: those below its far corner in every axis; the
      // list is in preorder, so they are contiguous from p.
      size_t q = p;
      while (q < hi && pts[q][0] >= ch[c][0] && pts[q][0] < ch[c][0] + h && pts[q][1] >= ch[c][1] &&
             pts[q][1] < ch[c][1] + h && pts[q][2] >= ch[c][2] && pts[q][2] < ch[c][2] + h)
        ++q;
      bool bit = q > p;
      bool implied = (c == n - 1) && !any;
      if (!implied) w.put(bit);
      any |= bit;
      if (bit) node(l + 1, ch[c], p, q);
      p = q;
    }
  }
};

struct Decoder {
  const std::array<uint32_t, 3>& dims;
  const std::vector<uint8_t>& bits;
  uint32_t limit;
  const std::string& name;
  int d;
  uint64_t pos = 0;
  Points out;

  bool get() {
    if (pos >= uint64_t(bits.size()) * 8)
      throw Error(ErrorCode::OctreeTruncated,
                  name + ": octree stream ends after " + std::to_string(pos) + " bits, inside the tree (§10.1)");
    bool b = (bits[pos >> 3] >> (7 - (pos & 7))) & 1;
    ++pos;
    return b;
  }
  void node(int l, const std::array<uint32_t, 3>& o) {
    if (l == d) {
      if (out.size() >= limit)
        throw Error(ErrorCode::OctreeCount, name + ": octree has more than point_count = " + std::to_string(limit) +
                                                " points (§10.1)");
      out.push_back(o);
      return;
    }
    uint32_t h = uint32_t(1) << (d - l - 1);
    std::array<std::array<uint32_t, 3>, 8> ch;
    int n = in_grid_children(dims, o, h, &ch);
    bool any = false;
    for (int c = 0; c < n; ++c) {
      bool bit = (c == n - 1 && !any) ? true : get();
      any |= bit;
      if (bit) node(l + 1, ch[c]);
    }
  }
};

}  // namespace

std::vector<uint8_t> octree_encode(const std::array<uint32_t, 3>& dims,
                                   const Points& points, uint64_t* bit_count) {
  Encoder e{dims, points, octree_depth(dims), {}};
  if (!points.empty()) e.node(0, {0, 0, 0}, 0, points.size());
  if (bit_count) *bit_count = e.w.n;
  // The root always has at least two in-grid children (2^(d-1) < max dim),
  // so a non-empty surface always stores at least one bit (§6.3).
  return std::move(e.w.bytes);
}

Points octree_decode(const std::array<uint32_t, 3>& dims, const std::vector<uint8_t>& bits,
                                                   uint32_t point_count, const std::string& name) {
  Decoder dec{dims, bits, point_count, name, octree_depth(dims), 0, {}};
  if (point_count == 0) return {};
  reserve_huge(dec.out, point_count);
  dec.node(0, {0, 0, 0});
  if (dec.out.size() != point_count)
    throw Error(ErrorCode::OctreeCount, name + ": octree has " + std::to_string(dec.out.size()) +
                                            " points, point_count says " + std::to_string(point_count) + " (§10.1)");
  uint64_t need = (dec.pos + 7) / 8;
  if (bits.size() != need)
    throw Error(ErrorCode::OctreePadding, name + ": octree stream is " + std::to_string(bits.size()) +
                                              " bytes, its " + std::to_string(dec.pos) + " bits need " +
                                              std::to_string(need) + " (§10.1)");
  if (dec.pos & 7) {
    uint8_t pad = uint8_t(bits.back() & (0xFFu >> (dec.pos & 7)));
    if (pad) throw Error(ErrorCode::OctreePadding, name + ": octree padding bits after the last node are not zero (§10.1)");
  }
  return std::move(dec.out);
}

}  // namespace isc::detail

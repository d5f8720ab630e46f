// §6.4 codec 2, "context". One walk of the octree serves the encoder and the
// decoder: stream 0 codes the node bits above the leaves (§6.4.3), stream 1
// the symbol bits of every in-grid leaf of a 1-node of level d-1 (§6.4.4),
// stream 2 the q-values as residuals of a prediction from decoded parallel
// crossings (§6.4.5). The walk is the same on both sides, so the models, the
// contexts and the neighbourhood evolve identically.
#include "codec/context.h"

#include <algorithm>
#include <memory>
#include <unordered_map>

#include "codec/context_coder.h"
#include "codec/voxel_values.h"
#include "util/huge_pages.h"

namespace isc::detail {
namespace {

constexpr int kOctreeContexts = 2 * 8 * 3 + 8 * 3 * 4;  // §6.4.3
constexpr int kSymbolContexts = 3 * 2 * 4 * 2 * 4;      // §6.4.4
constexpr int kTContexts = 27;                          // §6.4.5 prediction classes
constexpr int kMaxK = 17;                               // k = 0..m, m <= 16

// The 2-blocks (the level-(d-1) nodes, §6.4.4) of one block line along an
// axis a share their other two block coordinates. For each block line, the
// last block decoded on it so far (every decoded block holds a point): its
// block coordinate along a + 1 (0 = none), the index of its first point and
// the symbols of its eight leaves (0 where no point). The lower neighbours of
// a block's leaves, the far corners of their squares and the edges entering
// it are then one look-up per axis and block, not one per point. Dense when
// the face of the grid is small enough, otherwise a hash map (very flat grids
// of huge faces).
struct BlockEntry {
  uint32_t first = 0;
  uint16_t coord1 = 0;
  uint8_t mask = 0;  // bit c: leaf c is a point
  uint8_t unused = 0;
  uint8_t sym[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

class BlockLines {
 public:
  // Dense only up to 2^21 block lines (32 MiB) and up to 2^15 + 16 per input
  // byte, so that a short hostile stream on a huge grid allocates little (§6.4.6).
  void init(uint64_t count, uint64_t input_bytes) {
    dense_ = count <= (uint64_t(1) << 21) && count <= (uint64_t(1) << 15) + 16 * input_bytes;
    if (dense_) v_.assign(size_t(count), BlockEntry{});
  }
  [[gnu::always_inline]] const BlockEntry& get(uint64_t line) const {
    if (dense_) return v_[size_t(line)];
    auto it = m_.find(line);
    return it == m_.end() ? kNone : it->second;
  }
  void set(uint64_t line, const BlockEntry& e) {
    if (dense_)
      v_[size_t(line)] = e;
    else
      m_[line] = e;
  }

 private:
  static constexpr BlockEntry kNone{};
  bool dense_ = true;
  std::vector<BlockEntry> v_;
  std::unordered_map<uint64_t, BlockEntry> m_;
};

// Set bits of a byte.
struct Pop8Table {
  uint8_t v[256];
  constexpr Pop8Table() : v() {
    for (int x = 0; x < 256; ++x) v[x] = uint8_t((x & 1) + ((x >> 1) & 1) + ((x >> 2) & 1) + ((x >> 3) & 1) +
                                                 ((x >> 4) & 1) + ((x >> 5) & 1) + ((x >> 6) & 1) + ((x >> 7) & 1));
  }
};
constexpr Pop8Table kPop8{};

inline int popcount3(unsigned s) { return int((s & 1) + ((s >> 1) & 1) + ((s >> 2) & 1)); }
inline int bit_length(uint32_t v) { return v ? 32 - __builtin_clz(v) : 0; }
// The two axes other than a, in x, y, z order: j = 0 the first, j = 1 the second.
constexpr int other_axis(int a, int j) { return j == 0 ? (a == 0 ? 1 : 0) : (a == 2 ? 1 : 2); }

// For each key and child c: per axis a (2 bits at 2a), the axis b whose
// square derives bit a (the first in x, y, z order), or 3 when bit a is
// coded (or outside). 512 x 8 bytes.
struct DerivedTable {
  uint8_t v[512][8];
  constexpr DerivedTable() : v() {
    for (unsigned key = 0; key < 512; ++key)
      for (int c = 0; c < 8; ++c) {
        unsigned packed = 0;
        for (int a = 0; a < 3; ++a) {
          int from = 3;
          for (int j = 0; j < 2 && from == 3; ++j) {
            const int b = other_axis(a, j);
            const int ca = (c >> a) & 1, cb = (c >> b) & 1;
            bool derived = false;
            if (cb)  // p_b odd: its borrow is at 3*0 + b
              derived = !ca && b > a;  // p_a odd carries at >= 3 + a > b
            else if (!((key >> b) & 1))
              derived = false;  // p_b = 0 has no borrow
            else
              derived = ca ? ((key >> (3 + 2 * a + j)) & 1) != 0 : true;  // even p_b borrows at >= 3 + b > a
            if (derived) from = b;
          }
          packed |= unsigned(from) << (2 * a);
        }
        v[key][c] = uint8_t(packed);
      }
  }
};
constexpr DerivedTable kDerived{};

// Per key: bit 3c + a when bit a of child c is coded, not derived (kDerived
// gives 3 for it).
struct CodedTable {
  uint32_t v[512];
  constexpr CodedTable() : v() {
    for (unsigned key = 0; key < 512; ++key)
      for (int c = 0; c < 8; ++c)
        for (int a = 0; a < 3; ++a)
          if (((kDerived.v[key][c] >> (2 * a)) & 3) == 3) v[key] |= 1u << (3 * c + a);
  }
};
constexpr CodedTable kCoded{};

// Which children of a 2-block are in the grid and which of their +e_a edges
// stay in it, by whether the +1 and +2 layers of the block exist along each
// axis (bits 2a and 2a + 1 of the key).
struct BlockShapeTable {
  uint8_t ingrid[64];
  uint32_t edge_in[64];  // bit 3c + a
  constexpr BlockShapeTable() : ingrid(), edge_in() {
    for (unsigned key = 0; key < 64; ++key) {
      unsigned in = 0xFF, edges = 0;
      for (int a = 0; a < 3; ++a) {
        const bool up = (key >> (2 * a)) & 1, up2 = (key >> (2 * a + 1)) & 1;
        for (int c = 0; c < 8; ++c) {
          const bool odd = (c >> a) & 1;
          if (odd && !up) in &= ~(1u << c);
          if (odd ? up2 : up) edges |= 1u << (3 * c + a);
        }
      }
      ingrid[key] = uint8_t(in);
      edge_in[key] = edges;
    }
  }
};
constexpr BlockShapeTable kBlockShape{};

// §6.4.4 context of a coded bit, without the "earlier bit is 1" flag (4):
// indexed by axis a and the symbols of p - e_a, p - e_a1, p - e_a2.
struct SymbolContextTable {
  uint8_t v[3][512];
  constexpr SymbolContextTable() : v() {
    for (int a = 0; a < 3; ++a)
      for (unsigned s = 0; s < 512; ++s) {
        const unsigned sa = s & 7, s1 = (s >> 3) & 7, s2 = s >> 6;
        const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
        v[a][s] = uint8_t(((((a * 2 + ((sa >> a) & 1)) * 4 + ((s1 >> a) & 1) + 2 * ((s2 >> a) & 1)) * 2) * 4) +
                          ((s1 >> a1) & 1) + 2 * ((s2 >> a2) & 1));
      }
  }
};
constexpr SymbolContextTable kSymbolCtx{};

template <bool kEncode>
class Walker {
 public:
  using Pt = std::array<uint32_t, 3>;

  Walker(const std::array<uint32_t, 3>& dims, int tbits, uint32_t point_limit, uint32_t edge_limit,
         uint64_t input_bytes)
      : dims_(dims),
        d_(octree_depth(dims)),
        m_(tbits),
        M_(int32_t(1) << tbits),
        plimit_(point_limit),
        elimit_(edge_limit) {
    const uint64_t b[3] = {(dims[0] + 1) / 2, (dims[1] + 1) / 2, (dims[2] + 1) / 2};  // blocks per axis
    stride_[0] = b[1];
    stride_[1] = b[0];
    stride_[2] = b[0];
    blines_[0].init(b[1] * b[2], input_bytes);
    blines_[1].init(b[0] * b[2], input_bytes);
    blines_[2].init(b[0] * b[1], input_bytes);
    for (auto& m : tk_) m = BitModel{};
  }

  // Encoder inputs / decoder outputs.
  const CodeList* in = nullptr;
  RangeEncoder enc[3];  // streams 0, 1 and 2 in t-value mode 0
  RangeEncoder enc_tree;  // stream 2 in t-value mode 1 (§6.4.5); the writer keeps the shorter
  RangeDecoder* dec[3] = {nullptr, nullptr, nullptr};
  std::string name;

  CodeList out;  // decoded (or re-built) code list
  // Per decoded point: the points p - e_a (-1 if none), its q-values per axis
  // and its symbol, so that a prediction reads one record per neighbour.
  // rec[0] is a sentinel, "no point" (index -1): no crossed edge and no
  // neighbours, so a look-up of index -1 needs no test. Point n is rec[n + 1].
  struct Rec {
    int32_t nb[3];
    uint16_t q[3];
    uint8_t sym;
    uint8_t unused;
  };
  HugeVector<Rec> rec{Rec{{-1, -1, -1}, {0, 0, 0}, 0, 0}};
  uint64_t octree_bits = 0;  // bits the §10.1 stream of this list has
  uint64_t edges() const { return edges_; }  // decoder: edges the symbols name

  void run() {
    if (kEncode ? in->points.empty() : plimit_ == 0) return;
    // §6.4.5 mode 1: nodes 1..15 per (bucket, class), 16..255 per class (only
    // when m > 4), the rest (m > 8) shared.
    const size_t tree_models =
        kTopModels + (m_ > 4 ? size_t(kTContexts) * kMidNodes : 0) + (m_ > 8 ? size_t(1) << m_ : 0);
    if constexpr (kEncode) {
      // §6.4.7: stream 2 in both modes, in one walk (streams 0 and 1 do not
      // depend on the mode, and the prediction is the same in both): each
      // stream starts with its own mode bit in a fresh model.
      BitModel mode0, mode1;
      enc[2].encode(mode0, 0);
      enc_tree.encode(mode1, 1);
      tree_.assign(tree_models, BitModel{});
      node(0, Pt{0, 0, 0});
    } else {
      struct Trim {
        Walker* w;
        ~Trim() { w->trim_points(); }
      } trim{this};
      room_ = uint32_t(std::min(out.points.size(), rec.size() - 1));
      if (!dec[2]) {  // §6.4.8: stream 2 holds voxel values, decoded after the walk
        node(0, Pt{0, 0, 0});
        return;
      }
      BitModel mode_model;
      tmode_ = dec[2]->decode(mode_model);
      if (tmode_) tree_.assign(tree_models, BitModel{}), tree_fn_ = tree_decoder(m_);
      // The decoder walks the structure (streams 0 and 1) first and then the
      // q-values (stream 2) point by point: each pass is a tighter loop, and
      // the streams are independent. The walk of §6.4.6 interleaves them, so
      // when the structure breaks a rule, the q-values of the points decoded
      // before it are decoded first: a stream-2 error there comes first.
      try {
        node(0, Pt{0, 0, 0});
      } catch (const Error&) {
        tvalues();
        throw;
      }
      tvalues();
    }
  }

 private:
  int code(int k, BitModel& model, int truth) {
    if constexpr (kEncode) {
      enc[k].encode(model, truth);
      return truth;
    } else {
      (void)truth;
      return dec[k]->decode(model);
    }
  }

  // Block line along a through the block at o: (o_y, o_z), (o_x, o_z) or (o_x, o_y), in blocks.
  uint64_t bline_of(const Pt& o, int a) const {
    static constexpr int kU[3] = {1, 0, 0}, kV[3] = {2, 2, 1};
    return uint64_t(o[kU[a]] >> 1) + stride_[a] * (o[kV[a]] >> 1);
  }
  // The last block of o's block line along a when it is the block o - 2e_a
  // (then it holds the points p - e_a of o's leaves with p_a = o_a), else none.
  const BlockEntry& before(const Pt& o, int a) const {
    const BlockEntry& e = blines_[a].get(bline_of(o, a));
    return e.coord1 == (o[a] >> 1) ? e : kNoBlock;
  }

  // §10.1 traversal of a node whose bit is 1; children above the leaves are
  // coded in stream 0 (§6.4.3), the leaves of a level-(d-1) node in stream 1.
  void node(int l, const Pt& o) {
    if (l == d_ - 1) {  // d = 1: the root is a 2-block
      const BlockEntry pv[3] = {before(o, 0), before(o, 1), before(o, 2)};
      return leaves(o, pv);
    }
    const uint32_t h = uint32_t(1) << (d_ - l - 1);
    const int height = d_ - l - 1;  // of the children above the leaves, >= 1
    Pt kids[8];
    int kc[8], n = 0;
    for (int c = 0; c < 8; ++c) {
      Pt q{o[0] + (c & 1 ? h : 0), o[1] + (c & 2 ? h : 0), o[2] + (c & 4 ? h : 0)};
      if (q[0] < dims_[0] && q[1] < dims_[1] && q[2] < dims_[2]) kids[n] = q, kc[n++] = c;
    }
    int ones = 0;
    for (int i = 0; i < n; ++i) {
      int bit;
      // The blocks before a 2-block on its three block lines; read after its
      // earlier siblings are decoded, since they can be those blocks.
      BlockEntry pv[3];
      if (height == 1) pv[0] = before(kids[i], 0), pv[1] = before(kids[i], 1), pv[2] = before(kids[i], 2);
      if (i == n - 1 && ones == 0) {
        bit = 1;  // §10.1 implied
      } else {
        int truth = 0;
        if constexpr (kEncode) {
          if (cursor_ < in->points.size()) {
            const Pt& p = in->points[cursor_];
            truth = p[0] >= kids[i][0] && p[0] < kids[i][0] + h && p[1] >= kids[i][1] && p[1] < kids[i][1] + h &&
                    p[2] >= kids[i][2] && p[2] < kids[i][2] + h;
          }
        }
        // §6.4.3 context: height class, child number, earlier 1-siblings; for
        // 2-blocks the crossed edges entering it instead of the height.
        const int oc = height == 1 ? 48 + (kc[i] * 3 + std::min(ones, 2)) * 4 + entering(pv)
                                   : ((std::min(height, 3) - 2) * 8 + kc[i]) * 3 + std::min(ones, 2);
        bit = code(0, om_[oc], truth);
        ++octree_bits;
      }
      if (bit) {
        ++ones;
        if (height == 1)
          leaves(kids[i], pv);
        else
          node(l + 1, kids[i]);
      }
    }
  }

  // §6.4.3: crossed edges entering the 2-block at o through its -x, -y, -z
  // faces (0..3, capped). The four edges (r, a), r = o - e_a + u e_b + v e_c,
  // start at the leaves with bit a set of the block o - 2e_a (pv[a]).
  static int entering(const BlockEntry* pv) {
    const uint8_t* x = pv[0].sym;
    const uint8_t* y = pv[1].sym;
    const uint8_t* z = pv[2].sym;
    const int cx = (x[1] & 1) + (x[3] & 1) + (x[5] & 1) + (x[7] & 1);
    const int cy = ((y[2] >> 1) & 1) + ((y[3] >> 1) & 1) + ((y[6] >> 1) & 1) + ((y[7] >> 1) & 1);
    const int cz = ((z[4] >> 2) & 1) + ((z[5] >> 2) & 1) + ((z[6] >> 2) & 1) + ((z[7] >> 2) & 1);
    const int t = cx + cy + cz;
    return t < 3 ? t : 3;
  }

  // §6.4.4 for the in-grid leaves of the 2-block at o, child numbers in
  // increasing order. Everything that depends only on the block is worked out
  // once: which symbol bits are outside, which are derived and from which axis
  // b (kDerived, from the Morton carry and borrow positions). The child number
  // and the axes are compile-time constants in the leaf code, so a leaf's
  // lower neighbours inside the block are read from the block's own symbols
  // without index arithmetic.
  struct Block {
    Pt o;
    unsigned ingrid = 0xFF;  // child c is in the grid
    unsigned edge_in = 0;    // bit 3c + a: p + e_a is in the grid (the bit is not outside)
    unsigned coded = 0;      // bit 3c + a: the bit is coded (§6.4.4 rule 3)
    unsigned derived = 0;    // bit 3c + a: the bit is derived (§6.4.4 rule 2)
    const uint8_t* dtab = nullptr;
    int last = 0;
    bool any = false;
    unsigned mask = 0;  // bit c: leaf c is a point
    uint8_t sym[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // symbols of the block's leaves so far
    int32_t idx[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
    BlockEntry pv[3];  // the blocks o - 2e_a, or none
  };

  void leaves(const Pt& o, const BlockEntry* pv) {
    Block k;
    k.o = o;
    k.pv[0] = pv[0];
    k.pv[1] = pv[1];
    k.pv[2] = pv[2];
    unsigned key = 0;
    for (int a = 0; a < 3; ++a)  // the +1 and +2 layers of the block exist along a
      key |= unsigned(o[a] + 1 < dims_[a]) << (2 * a) | unsigned(o[a] + 2 < dims_[a]) << (2 * a + 1);
    k.ingrid = kBlockShape.ingrid[key];
    k.edge_in = kBlockShape.edge_in[key];
    const unsigned dkey = derived_key(o);
    k.dtab = kDerived.v[dkey];
    k.coded = kCoded.v[dkey] & k.edge_in;
    k.derived = ~kCoded.v[dkey] & k.edge_in;
    k.last = 31 - __builtin_clz(k.ingrid);
    leaf<0>(k);
    leaf<1>(k);
    leaf<2>(k);
    leaf<3>(k);
    leaf<4>(k);
    leaf<5>(k);
    leaf<6>(k);
    leaf<7>(k);
    // §10.1: a 1-node of level d-1 holds a point (leaf<> throws otherwise).
    BlockEntry e;
    e.first = uint32_t(k.idx[__builtin_ctz(k.mask)]);
    e.mask = uint8_t(k.mask);
    std::copy(k.sym, k.sym + 8, e.sym);
    for (int a = 0; a < 3; ++a) {
      e.coord1 = uint16_t((o[a] >> 1) + 1);
      blines_[a].set(bline_of(o, a), e);
    }
  }

  // §6.4.4 derived bits, per block: key of the comparisons between the Morton
  // carry position of p_a and the borrow position of p_b that do not depend on
  // the leaf. Bit b (0..2): o_b != 0. Bit 3 + 2a + j (j-th axis b != a): the
  // borrow of an even p_b = o_b lies above the carry of an odd p_a = o_a + 1.
  unsigned derived_key(const Pt& o) const {
    unsigned key = 0;
    int carry_odd[3], borrow_even[3];
    for (int a = 0; a < 3; ++a) {
      carry_odd[a] = 3 * __builtin_ctz(~(o[a] + 1)) + a;
      borrow_even[a] = o[a] ? 3 * __builtin_ctz(o[a]) + a : -1;
      if (o[a]) key |= 1u << a;
    }
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 2; ++j) {
        const int b = other_axis(a, j);
        if (borrow_even[b] > carry_odd[a]) key |= 1u << (3 + 2 * a + j);
      }
    return key;
  }

  // Lower neighbour p - e_a of child C: in the block when bit a of C is 1,
  // otherwise leaf C + e_a of the block o - 2e_a. Its symbol (0 when it is
  // not a point) for every leaf; its index (-1 when none) only for a point.
  template <int C, int A>
  static unsigned lower_sym(const Block& k) {
    if constexpr ((C >> A) & 1)
      return k.sym[C - (1 << A)];
    else
      return k.pv[A].sym[C + (1 << A)];
  }
  template <int C, int A>
  static int32_t lower_index(const Block& k) {
    if constexpr ((C >> A) & 1) {
      return k.idx[C - (1 << A)];
    } else {
      constexpr int c = C + (1 << A);
      const BlockEntry& e = k.pv[A];
      // -1 when leaf c is no point: an OR with all ones, not a branch.
      return int32_t(e.first + kPop8.v[e.mask & ((1u << c) - 1)]) | -int32_t(e.sym[c] == 0);
    }
  }

  // Derived bit of axis A of child C (§6.4.4 rule 2), from the square
  // p - e_b, p + e_a - e_b, p + e_a, p (§10.4), b from kDerived: one of the
  // two other axes, dispatched so that the square's cells are constants.
  template <int C, int A>
  int derived_bit(const Block& k, const unsigned* ls) const {
    constexpr int B1 = other_axis(A, 0), B2 = other_axis(A, 1);
    const unsigned b = (k.dtab[C] >> (2 * A)) & 3;
    return b == B1 ? derived_bit_from<C, A, B1>(k, ls) : derived_bit_from<C, A, B2>(k, ls);
  }
  template <int C, int A, int B>
  int derived_bit_from(const Block& k, const unsigned* ls) const {
    int far;
    if constexpr (!((C >> A) & 1) && ((C >> B) & 1)) {
      far = (k.sym[C + (1 << A) - (1 << B)] >> B) & 1;  // p + e_a - e_b is in this block
    } else if constexpr (!((C >> A) & 1)) {
      far = (k.pv[B].sym[C | (1 << A) | (1 << B)] >> B) & 1;  // in the block o - 2e_b (b != a)
    } else {
      // p + e_a - e_b lies in the block t = o + 2e_a (- 2e_b when p_b = o_b),
      // decoded before o (kDerived: o_b > 0 then) and the last of its block
      // line along b when it is decoded.
      Pt t = k.o;
      t[A] += 2;
      if constexpr (!((C >> B) & 1)) t[B] -= 2;
      const BlockEntry& e = blines_[B].get(bline_of(t, B));
      far = (e.sym[(C & ~(1 << A)) ^ (1 << B)] >> B) & int(e.coord1 == (t[B] >> 1) + 1);
    }
    return (int((ls[B] >> A) ^ (ls[B] >> B)) & 1) ^ far;
  }

  // §6.4.4 the leaf of child number C of block k: its symbol, and the point
  // with its q-values when it is one.
  template <int C>
  [[gnu::always_inline]] void leaf(Block& k) {
    if (!((k.ingrid >> C) & 1)) return;
    const bool forced = (C == k.last) & !k.any;  // §10.1: this leaf must be a point
    if (!forced) ++octree_bits;
    const auto pt = [&k] { return Pt{k.o[0] + (C & 1), k.o[1] + ((C >> 1) & 1), k.o[2] + ((C >> 2) & 1)}; };
    const unsigned ls[3] = {lower_sym<C, 0>(k), lower_sym<C, 1>(k), lower_sym<C, 2>(k)};
    int truth = 0;
    if constexpr (kEncode) {
      if (cursor_ < in->points.size()) {
        const Pt& p = in->points[cursor_];
        const Pt q = pt();  // element-wise: std::array's == is a call to memcmp here
        if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) truth = in->symbols[cursor_];
      }
    }
    const int coded = int(k.coded >> (3 * C)) & 7, der = int(k.derived >> (3 * C)) & 7;
    int sym = 0;
    if (der & 1) sym |= derived_bit<C, 0>(k, ls);
    if (der & 2) sym |= derived_bit<C, 1>(k, ls) << 1;
    if (der & 4) sym |= derived_bit<C, 2>(k, ls) << 2;
    if constexpr (kEncode) {
      if ((truth & der) != sym) fail_square(pt());
    }
    // §6.4.4: on a forced leaf with nothing set so far, its last coded bit is 1.
    static constexpr int kHighBit[8] = {0, 1, 2, 2, 4, 4, 4, 4};
    const int implied = kHighBit[coded] & -int(forced & (sym == 0));
    if (coded & 1) sym |= code_symbol_bit<0>(ls, sym, implied, truth);
    if (coded & 2) sym |= code_symbol_bit<1>(ls, sym, implied, truth);
    if (coded & 4) sym |= code_symbol_bit<2>(ls, sym, implied, truth);
    if constexpr (kEncode) {
      if (sym != truth) fail_order();
    }
    if constexpr (kEncode) {
      if (sym == 0) {
        if (forced) fail_forced(pt());
        return;
      }
      k.any = true;
      k.mask |= 1u << C;
      k.sym[C] = uint8_t(sym);
      k.idx[C] = int32_t(out.points.size());
      const int32_t low[3] = {lower_index<C, 0>(k), lower_index<C, 1>(k), lower_index<C, 2>(k)};
      add_point(pt(), sym, low);
    } else {
      // Whether a leaf is a point is as hard to predict as a decoded bit, so
      // the decoder does not branch on it: every leaf is written to the slot
      // of the next point, and the count moves on only for a point.
      const int is_pt = sym != 0;
      if (forced & !is_pt) fail_forced(pt());
      k.any |= is_pt != 0;
      k.mask |= unsigned(is_pt) << C;
      k.sym[C] = uint8_t(sym);
      const uint32_t n = np_;
      k.idx[C] = int32_t(n) | -int32_t(!is_pt);
      const int32_t low[3] = {lower_index<C, 0>(k), lower_index<C, 1>(k), lower_index<C, 2>(k)};
      if (n == room_) grow();
      out.points[n] = pt();
      out.symbols[n] = uint8_t(sym);
      rec[size_t(n) + 1] = Rec{{low[0], low[1], low[2]}, {0, 0, 0}, uint8_t(sym), 0};
      np_ = n + uint32_t(is_pt);
      edges_ += uint32_t(popcount3(unsigned(sym)));
      if ((np_ > plimit_) | (edges_ > elimit_)) fail_counts(n);
    }
  }

  // Decoder: room for the next point's slot, doubling up to the header's
  // point count (and the one slot past it that the check above needs).
  [[gnu::noinline]] void grow() {
    const size_t want = std::max<size_t>(size_t(np_) + 1, std::min<size_t>(2 * size_t(room_) + 64, size_t(plimit_) + 1));
    resize_huge(out.points, want);
    resize_huge(out.symbols, want);
    resize_huge(rec, want + 1);
    room_ = uint32_t(want);
  }
  // Decoder: the point arrays cut to the points decoded.
  void trim_points() {
    out.points.resize(np_);
    out.symbols.resize(np_);
    rec.resize(size_t(np_) + 1);
  }

  // One coded symbol bit (§6.4.4 rule 3), as the bit at position A.
  template <int A>
  int code_symbol_bit(const unsigned* ls, int sym, int implied, int truth) {
    constexpr int a1 = (A + 1) % 3, a2 = (A + 2) % 3;
    const int earlier = sym & ((1 << A) - 1);
    if ((1 << A) == implied && earlier == 0) return 1 << A;
    const int ctx = kSymbolCtx.v[A][ls[A] | ls[a1] << 3 | ls[a2] << 6] + (earlier != 0) * 4;
    return code(1, sm_[ctx], (truth >> A) & 1) << A;
  }

  [[noreturn, gnu::cold, gnu::noinline]] void fail_square(const Pt& p) const {
    throw Error(ErrorCode::EdgeSetInconsistent, "encode: the crossed edges break the square rule at grid point (" +
                                                    std::to_string(p[0]) + "," + std::to_string(p[1]) + "," +
                                                    std::to_string(p[2]) + "): no sign field has them (§10.4)");
  }
  [[noreturn, gnu::cold, gnu::noinline]] void fail_order() const {
    throw Error(ErrorCode::InvalidArgument, "encode: code list is not in octree order (§10.1)");
  }
  [[noreturn, gnu::cold, gnu::noinline]] void fail_forced(const Pt& p) const {
    if constexpr (kEncode) fail_order();
    const int64_t off = dec[1]->offset();
    throw Error(ErrorCode::StreamCorrupt,
                name + ": symbol stream (byte " + std::to_string(off) + "): the last leaf of a level-(d-1) node at (" +
                    std::to_string(p[0] & ~1u) + "," + std::to_string(p[1] & ~1u) + "," +
                    std::to_string(p[2] & ~1u) + ") decodes no point, but the node's bit is 1 (§6.4.4)",
                off);
  }
  // The point that breaks a count is not one of the decoded points, whose
  // q-values are decoded before the error is reported (run()).
  [[noreturn, gnu::cold, gnu::noinline]] void fail_counts(uint32_t before) {
    const bool points = np_ > plimit_;
    np_ = before;
    if (points) fail_points();
    fail_edges();
  }
  [[noreturn, gnu::cold, gnu::noinline]] void fail_points() const {
    throw Error(ErrorCode::OctreeCount,
                name + ": codec-2 streams yield more than point_count = " + std::to_string(plimit_) +
                    " points (§6.4, §10.1)",
                dec[1]->offset());
  }
  [[noreturn, gnu::cold, gnu::noinline]] void fail_edges() const {
    throw Error(ErrorCode::SurfaceCounts,
                name + ": symbols name more than edge_count = " + std::to_string(elimit_) +
                    " crossed edges (§6.4, §10.2)",
                dec[1]->offset());
  }
  [[noreturn, gnu::cold, gnu::noinline]] void fail_residual(uint32_t u) const {
    throw Error(ErrorCode::TValueRange,
                name + ": t-value stream (byte " + std::to_string(dec[2]->offset()) + "): vertex " +
                    std::to_string(out.tcodes.size()) + " decodes residual index " + std::to_string(u) +
                    ", not below 2^m = " + std::to_string(M_) + " (§6.4.5, §10.3)",
                dec[2]->offset());
  }

  // A point: record it, then its q-values (§6.4.5).
  void add_point(const Pt& p, int sym, const int32_t low[3]) {
    const int32_t idx = int32_t(out.points.size());
    out.points.push_back(p);
    out.symbols.push_back(uint8_t(sym));
    rec.push_back(Rec{{low[0], low[1], low[2]}, {0, 0, 0}, uint8_t(sym), 0});
    tvalues_of(idx, unsigned(sym));
    ++cursor_;
  }

  // The decoder's second pass: the q-values of the points decoded so far, in
  // point order and x, y, z within a point (§6.4.5).
  void tvalues() {
    const size_t n = np_;
    for (size_t idx = 0; idx < n; ++idx) tvalues_of(int32_t(idx), rec[idx + 1].sym);
  }
  // The q-values of point idx with symbol sym, x, y, z in this order.
  void tvalues_of(int32_t idx, unsigned sym) {
    if (sym & 1) tvalue<0>(idx);
    if (sym & 2) tvalue<1>(idx);
    if (sym & 4) tvalue<2>(idx);
  }

  // §6.4.5: the surface meets the plane of e_a and e_b along the line through
  // the column crossing (-1, H) and p's own crossing (T, 0), with
  // H = (h + 1/2) / 2^m and T = (qb + 1/2) / 2^m; it crosses (p, a) at
  // H * T / (T + 1). Returned as floor(2^m * H * T / (T + 1)), exactly.
  int32_t line_to_own_crossing(int32_t h, int32_t qb) const {
    const int64_t num = (2 * int64_t(h) + 1) * (2 * int64_t(qb) + 1), den = 4 * int64_t(qb) + 2 + 4 * int64_t(M_);
    return int32_t(num >= 0 ? num / den : -((-num + den - 1) / den));
  }

  // §6.4.5 prediction of the q-value of crossed edge (p, A) of point idx, and
  // its coding. The axis is a template parameter and the records are read
  // through a local pointer, so the neighbour look-ups are fixed offsets.
  template <int A>
  void tvalue(int32_t idx) {
    constexpr int b1 = other_axis(A, 0), b2 = other_axis(A, 1);
    const Rec* const R = rec.data() + 1;  // R[-1] is the sentinel
    const auto crossed_at = [R](int32_t n, int ax) { return (R[n].sym >> ax) & 1; };
    const Rec& r0 = R[idx];
    const int32_t lowa = r0.nb[A], n1[2] = {r0.nb[b1], r0.nb[b2]};
    const unsigned sym0 = r0.sym;
    // Heights of the two neighbouring columns p - e_b along A, relative to
    // edge (p, A): the crossing of (p - e_b, A), else that of
    // (p - e_b - e_A, A) minus 2^m (§6.4.5).
    const auto height = [&](int32_t n, int b, int32_t& h) {
      if (crossed_at(n, A)) {
        h = R[n].q[A];
        return true;
      }
      // p - e_b - e_A through p - e_A or through p - e_b: the same point or
      // -1 either way, so the greater of the two.
      const int32_t below = std::max(R[lowa].nb[b], R[n].nb[A]);
      if (crossed_at(below, A)) {
        h = int32_t(R[below].q[A]) - M_;
        return true;
      }
      return false;
    };
    int32_t h0 = 0, h1 = 0;
    const bool have0 = height(n1[0], b1, h0), have1 = height(n1[1], b2, h1);
    int32_t pred;
    int ctx;
    if (have0 && have1) {
      const int32_t dg = std::max(R[n1[0]].nb[b2], R[n1[1]].nb[b1]);  // p - e_b1 - e_b2, as `below`
      if (crossed_at(dg, A)) {  // plane through three parallel crossings
        const int32_t z = R[dg].q[A];
        pred = h0 + h1 - z;
        ctx = 8 + std::min(bit_length(uint32_t(std::abs(h0 - z) + std::abs(h1 - z))), 4);
      } else {
        pred = (h0 + h1) >> 1;
        ctx = 3 + std::min(bit_length(uint32_t(std::abs(h0 - h1))), 4);
      }
    } else if (have0 || have1) {
      const int b = have0 ? b1 : b2;
      const int32_t n = have0 ? n1[0] : n1[1], hs = have0 ? h0 : h1;
      pred = hs;
      ctx = 1;
      if (crossed_at(n, A) && crossed_at(R[n].nb[b], A)) {  // line through p - e_b, p - 2e_b
        pred = 2 * hs - R[R[n].nb[b]].q[A];
        ctx = 2;
      } else if (b < A && ((sym0 >> b) & 1)) {
        // The crossing of p's own edge (p, b), decoded before (b < A), and
        // that of the column p - e_b span a line in the plane of e_A and e_b.
        pred = line_to_own_crossing(hs, r0.q[b]);
        ctx = 13 + std::min(bit_length(uint32_t(std::abs(hs - pred))), 4);
      }
    } else {
      pred = M_ >> 1;
      ctx = 0;
      const unsigned own = sym0 & ((1u << A) - 1);
      if (own) {
        // p's own crossing on the first earlier axis: as far from p along
        // (p, A) as along it, for a normal at 45 degrees to both.
        pred = r0.q[__builtin_ctz(own)];
        ctx = 18 + std::min(bit_length(uint32_t(std::abs(pred - (M_ >> 1)))), 4);
      } else {
        // The crossings of the edges (p - e_b, b) that end at p, mirrored.
        int32_t sum = 0, cnt = 0;
        if (crossed_at(n1[0], b1)) sum += M_ - 1 - R[n1[0]].q[b1], ++cnt;
        if (crossed_at(n1[1], b2)) sum += M_ - 1 - R[n1[1]].q[b2], ++cnt;
        if (cnt) {
          pred = cnt == 2 ? sum >> 1 : sum;
          ctx = 23 + (cnt == 2) * 2 + (pred >= (M_ >> 1));
        }
      }
    }
    const int32_t qh = std::clamp(pred, int32_t(0), M_ - 1);
    if (kEncode || tmode_) {
      // §6.4.5 mode 1: q itself, most significant bit first, in a bit tree:
      // nodes 1..15 (the top four bits) in the tree of the prediction's
      // bucket (the top four bits of q^) and class, nodes 16..255 in that of
      // the class, the deeper ones (m > 8) shared.
      BitModel* const models = tree_.data();
      const size_t top = size_t((qh >> (m_ > 4 ? m_ - 4 : 0)) * kTContexts + ctx) * 16;
      const size_t mid = kTopModels + size_t(ctx) * kMidNodes, deep = kTopModels + size_t(kTContexts) * kMidNodes;
      if constexpr (kEncode) {
        // The encoder codes the q-value in this mode and then, below, in mode 0.
        const auto model = [&](uint32_t n) -> BitModel& { return models[(n < 16 ? top : n < 256 ? mid : deep) + n]; };
        uint32_t node = 1;
        const uint32_t qt = in->tcodes[out.tcodes.size()];
        for (int i = m_ - 1; i >= 0; --i) {
          const int b = int(qt >> i) & 1;
          enc_tree.encode(model(node), b);
          node = 2 * node + uint32_t(b);
        }
      } else {
        const uint16_t q = tree_fn_(dec[2], models + top, models + mid, models + deep);
        out.tcodes.push_back(q);
        rec[size_t(idx) + 1].q[A] = q;
        return;
      }
    }
    const int32_t lo = qh, hi = M_ - 1 - qh, sm = std::min(lo, hi);
    int32_t q = 0;
    uint32_t u = 0;
    if constexpr (kEncode) {
      q = in->tcodes[out.tcodes.size()];
      const int32_t r = q - qh, ar = std::abs(r);
      u = ar <= sm ? uint32_t(r > 0 ? 2 * r - 1 : -2 * r) : uint32_t(sm + ar);
    }
    // u + 1 = 2^k + mantissa, k in 0..m: k in unary (no stop bit at k = m), then
    // the k mantissa bits, most significant first. The decoder's state stays
    // in locals for the q-value.
    RangeDecoder* const d2 = dec[2];
    typename RangeDecoder::Regs rg{};
    if constexpr (!kEncode) rg = d2->regs();
    const auto bit = [&](BitModel& model, int truth) {
      if constexpr (kEncode) {
        enc[2].encode(model, truth);
        return truth;
      } else {
        (void)truth;
        return d2->decode(rg, model);
      }
    };
    const int kt = bit_length(u + 1) - 1;
    BitModel* const tk = tk_ + ctx * kMaxK;
    int k = 0;
    while (k < m_ && bit(tk[k], kt > k)) ++k;
    BitModel* const tm = tm_ + (ctx * kMaxK + k) * 16;
    uint32_t v = 1;
    for (int i = k - 1; i >= 0; --i) v = (v << 1) | uint32_t(bit(tm[i], int((u + 1) >> i) & 1));
    if constexpr (!kEncode) {
      d2->set(rg);
      u = v - 1;
      if (u >= uint32_t(M_)) fail_residual(u);
      // §6.4.5 step 3 with selects, not branches: u odd -> +(u + 1)/2, even
      // -> -u/2 while u <= 2s; above, u - s on the side with room.
      const int32_t iu = int32_t(u);
      const int32_t in_odd = -int32_t(u & 1), inside = -int32_t(iu <= 2 * sm), up = -int32_t(hi > lo);
      const int32_t r_in = (((iu + 1) >> 1) & in_odd) | (-(iu >> 1) & ~in_odd);
      const int32_t r_out = ((iu - sm) & up) | ((sm - iu) & ~up);
      q = qh + ((r_in & inside) | (r_out & ~inside));
    }
    out.tcodes.push_back(uint16_t(q));
    rec[size_t(idx) + 1].q[A] = uint16_t(q);
  }

  // §6.4.5 mode 1: the q-value's m bits, most significant first. Before bit
  // i the node has i bits below its leading 1, so it is below 16 (the tree of
  // the bucket and class) for i < 4 and below 256 (that of the class) for
  // i < 8; with m a template parameter the loop unrolls into straight code
  // whose model bases are constants.
  template <int kM>
  static uint16_t tree_decode(RangeDecoder* d, BitModel* top, BitModel* mid, BitModel* deep) {
    uint32_t node = 1;
#pragma GCC unroll 16
    for (int i = 0; i < kM; ++i) node = 2 * node + uint32_t(d->decode((i < 4 ? top : i < 8 ? mid : deep)[node]));
    return uint16_t(node - (uint32_t(1) << kM));
  }
  using TreeDecodeFn = uint16_t (*)(RangeDecoder*, BitModel*, BitModel*, BitModel*);
  static TreeDecodeFn tree_decoder(int m) {
    static constexpr TreeDecodeFn kFns[17] = {
        nullptr,          &tree_decode<1>,  &tree_decode<2>,  &tree_decode<3>,  &tree_decode<4>,  &tree_decode<5>,
        &tree_decode<6>,  &tree_decode<7>,  &tree_decode<8>,  &tree_decode<9>,  &tree_decode<10>, &tree_decode<11>,
        &tree_decode<12>, &tree_decode<13>, &tree_decode<14>, &tree_decode<15>, &tree_decode<16>};
    return kFns[m];
  }
  TreeDecodeFn tree_fn_ = nullptr;  // decoder, mode 1: tree_decode<m>

  std::array<uint32_t, 3> dims_;
  int d_, m_;
  int32_t M_;
  uint32_t plimit_, elimit_;
  size_t cursor_ = 0;
  uint64_t edges_ = 0;  // decoder: edges the symbols name so far
  uint32_t np_ = 0;     // decoder: points so far
  uint32_t room_ = 0;   // decoder: slots of out.points, out.symbols and rec (from 1)
  int tmode_ = 0;
  std::vector<BitModel> tree_;  // mode 1 (§6.4.5): top, mid and deep nodes
  static constexpr size_t kTopModels = size_t(16) * kTContexts * 16;  // 16 buckets x 27 classes x nodes 0..15
  static constexpr size_t kMidNodes = 256;                            // per class: nodes 16..255 (0..15 unused)
  BlockLines blines_[3];
  static constexpr BlockEntry kNoBlock{};
  uint64_t stride_[3] = {0, 0, 0};
  BitModel om_[kOctreeContexts];
  BitModel sm_[kSymbolContexts];
  BitModel tk_[kTContexts * kMaxK];
  BitModel tm_[kTContexts * kMaxK * 16];
};

}  // namespace

ContextCandidates context_encode_candidates(const std::array<uint32_t, 3>& dims, const CodeList& list, int tbits) {
  ContextCandidates c;
  if (list.points.empty()) return c;  // §6.4: an empty surface has empty streams
  auto w = std::make_unique<Walker<true>>(dims, tbits, uint32_t(list.points.size()), uint32_t(list.tcodes.size()),
                                          uint64_t(list.points.size()) + list.tcodes.size());
  w->in = &list;
  w->out.points.reserve(list.points.size());
  w->out.symbols.reserve(list.points.size());
  w->out.tcodes.reserve(list.tcodes.size());
  w->run();
  if (w->out.points.size() != list.points.size() || w->out.tcodes != list.tcodes)
    throw Error(ErrorCode::InvalidArgument, "encode: code list is not in octree order (§10.1)");
  c.octree_bits = w->octree_bits;
  c.octree = w->enc[0].finish();
  c.symbols = w->enc[1].finish();
  c.tvalues[0] = w->enc[2].finish();
  c.tvalues[1] = w->enc_tree.finish();
  return c;
}

std::array<std::vector<uint8_t>, 3> context_encode(const std::array<uint32_t, 3>& dims, const CodeList& list,
                                                   int tbits, uint64_t* octree_bits) {
  ContextCandidates c = context_encode_candidates(dims, list, tbits);
  *octree_bits = c.octree_bits;
  // §6.4.7: the shorter stream 2, mode 0 on a tie.
  const int mode = c.tvalues[1].size() < c.tvalues[0].size() ? 1 : 0;
  return {std::move(c.octree), std::move(c.symbols), std::move(c.tvalues[mode])};
}

}  // namespace isc::detail

namespace isc::detail {

CodeList context_decode(const Grid& grid, const Surface& s, const std::string& name) {
  if (s.point_count == 0) return {};  // all streams empty (§6 rule 8, §6.3)
  static const char* const kNames[3] = {"octree stream", "symbol stream", "t-value stream"};
  RangeDecoder d0(s.stream[0].data(), s.stream[0].size(), s.stream_offset[0], name + ": " + kNames[0]);
  RangeDecoder d1(s.stream[1].data(), s.stream[1].size(), s.stream_offset[1], name + ": " + kNames[1]);
  RangeDecoder d2(s.stream[2].data(), s.stream[2].size(), s.stream_offset[2], name + ": " + kNames[2]);
  auto w = std::make_unique<Walker<false>>(grid.dims, s.tbits, s.point_count, s.edge_count,
                                           uint64_t(s.stream[0].size()) + s.stream[1].size() + s.stream[2].size());
  w->dec[0] = &d0;
  w->dec[1] = &d1;
  w->dec[2] = s.voxel_values ? nullptr : &d2;  // §6.4.8: after the walk
  w->name = name;
  // Not reserved from the counts alone: a short stream can name many points,
  // so memory follows the input (§6.4.6). Real surfaces take over 4 bits per
  // point, so 8 points per stream byte covers them without regrowing.
  {
    const uint64_t bytes = uint64_t(s.stream[0].size()) + s.stream[1].size() + s.stream[2].size();
    const size_t np = size_t(std::min<uint64_t>(s.point_count, 8 * bytes + 64));
    const size_t ne = size_t(std::min<uint64_t>(s.edge_count, 3 * uint64_t(np)));
    resize_huge(w->out.points, np + 1);  // + 1: the slot a leaf after the last point writes
    resize_huge(w->out.symbols, np + 1);
    resize_huge(w->rec, np + 2);
    reserve_huge(w->out.tcodes, ne);
  }
  w->run();
  if (w->out.points.size() != s.point_count)
    throw Error(ErrorCode::OctreeCount,
                name + ": codec-2 streams yield " + std::to_string(w->out.points.size()) +
                    " points, point_count says " + std::to_string(s.point_count) + " (§6.4, §10.1)",
                d1.offset());
  if (w->edges() != s.edge_count)
    throw Error(ErrorCode::SurfaceCounts,
                name + ": symbols name " + std::to_string(w->edges()) + " crossed edges, edge_count says " +
                    std::to_string(s.edge_count) + " (§6.4, §10.2)",
                d1.offset());
  const uint64_t need = (w->octree_bits + 7) / 8;
  if (need != s.raw_size[0])
    throw Error(ErrorCode::OctreePadding,
                name + ": octree raw_size " + std::to_string(s.raw_size[0]) + " differs from " + std::to_string(need) +
                    " bytes, the size of the §10.1 stream of the " + std::to_string(w->octree_bits) +
                    " node bits decoded (§6.4.6)",
                s.stream_offset[0] < 0 ? -1 : s.stream_offset[0] - 24);
  d0.finish();
  d1.finish();
  if (s.voxel_values) {
    CodeList list = std::move(w->out);
    w.reset();
    voxel_values_decode(grid, s, d2, &list);  // §6.4.8, then its §6.4.2 rule 3
    return list;
  }
  d2.finish();
  return std::move(w->out);
}

}  // namespace isc::detail

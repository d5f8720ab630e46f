// §10.4 sign recovery and §11 polygonization.
//
// The mesh is built by the table-free construction of §11.2-§11.3 (face
// segments, cell loops, fan triangulation). Running that construction for
// every cell would be slow, so it is run once per (corner configuration,
// ambiguous-face decisions) pair at start-up and cached: the cache is the
// construction, not a hand-written table.
//
// The volume is swept one z-slice at a time; only two slices of sign and
// crossing bitmaps (half a byte per grid point of a slice), their points and
// the vertex indices of four grid rows are held, so memory is
// O(nx*ny/64 + ny + nx + surface), not O(volume). The vertex of a cell's edge
// is one load from a row, so a cell costs no search.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "codec/codelist.h"
#include "format/limits.h"
#include "util/bits.h"
#include "util/huge_pages.h"

namespace isc::detail {
namespace {

// §11.2 faces: corners counter-clockwise seen from outside the cell.
constexpr int kFace[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

// §11.1 local edge joining two corners that differ in one coordinate.
int local_edge(int c1, int c2) {
  int lo = std::min(c1, c2), axis = (c1 ^ c2) == 1 ? 0 : (c1 ^ c2) == 2 ? 1 : 2;
  int a = lo & 1, b = (lo >> 1) & 1, c = (lo >> 2) & 1;
  if (axis == 0) return b + 2 * c;
  if (axis == 1) return 4 + a + 2 * c;
  return 8 + a + 2 * b;
}

// §11.2 the face's two u-edges and their lower-end corners: {edge w=0, corner, edge w=1, corner}.
void face_u_edges(int f, int out[4]) {
  int s = f & 1;
  if (f < 2) { out[0] = 4 + s; out[1] = s; out[2] = 4 + s + 2; out[3] = s + 4; }           // ±x: u = y
  else if (f < 4) { out[0] = s; out[1] = 2 * s; out[2] = s + 2; out[3] = 2 * s + 4; }       // ±y: u = x, w = z
  else { out[0] = 2 * s; out[1] = 4 * s; out[2] = 1 + 2 * s; out[3] = 4 * s + 2; }          // ±z: u = x, w = y
}

struct CaseTable {
  uint8_t namb = 0;
  uint8_t e_in[6], e_out[6];
  uint16_t crossed = 0;        // mask of crossed local edges
  uint32_t offset[64] = {};    // into `tris`, per decision combination
  uint8_t ntri[64] = {};
};

// Triangles every cell writes; the cursor then moves past its own only. Most
// cells have one to three: a loop over their count would be a mispredicted
// branch per cell (3 was faster than 2 or 4 on ch2, heptane and AVM).
constexpr int kWritten = 3;

struct Tables {
  CaseTable cases[256];
  std::vector<std::array<uint8_t, 3>> tris;
  int max_tris = 0;  // most triangles of one cell
};

// Faces of the cell that contain local edge e, as a bit mask over f = 0..5.
int edge_faces(int e) {
  if (e < 4) return (1 << (2 + (e & 1))) | (1 << (4 + (e >> 1)));      // x-edge b+2c: faces ±y(b), ±z(c)
  if (e < 8) return (1 << ((e - 4) & 1)) | (1 << (4 + ((e - 4) >> 1))); // y-edge 4+a+2c: ±x(a), ±z(c)
  return (1 << ((e - 8) & 1)) | (1 << (2 + ((e - 8) >> 1)));           // z-edge 8+a+2b: ±x(a), ±y(b)
}

constexpr int kMinusFaces = (1 << 0) | (1 << 2) | (1 << 4);

int edge_axis(int e) { return e < 4 ? 0 : e < 8 ? 1 : 2; }

// §11.3 may a loop of this cell get the new edge (a, b)? Always when the two
// cube edges share no face (the edge passes through the cell's interior).
// When they share a face, that face is ambiguous and a and b belong to its two
// segments; the neighbour across the face may produce an edge between the same
// two crossings, so the face's possible new edges are split between its two
// cells: straight ones (between parallel cube edges) belong to the cell for
// which it is a plus face, corner ones (between perpendicular cube edges) to
// the cell for which it is a minus face. No edge is then made by both cells.
bool new_edge_allowed(int a, int b) {
  int shared = edge_faces(a) & edge_faces(b);
  if (shared == 0) return true;
  bool plus_face = (shared & kMinusFaces) == 0;
  return (edge_axis(a) == edge_axis(b)) == plus_face;
}

// §11.3 ear clipping with backtracking: the ears of the working loop are tried
// in order, first those whose new edge passes through the interior (by
// position), then the other allowed ones (by position); the result is the
// first complete triangulation in that depth-first order. Every loop of the
// 656 (configuration, decisions) cases has one, found within 13 ear tries; on
// a convex loop it is the fan from L0.
bool clip_loop(const int* loop, int n, std::vector<std::array<uint8_t, 3>>* tri) {
  if (n == 3) {
    tri->push_back({uint8_t(loop[0]), uint8_t(loop[1]), uint8_t(loop[2])});
    return true;
  }
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < n; ++i) {
      int a = loop[(i + n - 1) % n], b = loop[(i + 1) % n];
      bool interior = (edge_faces(a) & edge_faces(b)) == 0;
      if (pass == 0 ? !interior : (interior || !new_edge_allowed(a, b))) continue;
      int rest[12], r = 0;
      for (int k = 0; k < n; ++k)
        if (k != i) rest[r++] = loop[k];
      size_t mark = tri->size();
      tri->push_back({uint8_t(a), uint8_t(loop[i]), uint8_t(b)});
      if (clip_loop(rest, n - 1, tri)) return true;
      tri->resize(mark);
    }
  return false;
}

// The construction of §11.2-§11.3 for one cell. `connected` has one entry per
// ambiguous face, in face order.
void build_cell(int cfg, const bool* connected, std::vector<std::array<uint8_t, 3>>* out) {
  auto in = [&](int n) { return (cfg >> n) & 1; };
  int next[12];
  std::fill(next, next + 12, -1);
  int amb = 0;
  for (int f = 0; f < 6; ++f) {
    const int* c = kFace[f];
    int E[4], ncross = 0;
    for (int r = 0; r < 4; ++r) {
      E[r] = local_edge(c[r], c[(r + 1) & 3]);
      ncross += in(c[r]) != in(c[(r + 1) & 3]);
    }
    if (ncross == 2) {
      int entry = -1, exit = -1;
      for (int r = 0; r < 4; ++r) {
        if (!in(c[r]) && in(c[(r + 1) & 3])) entry = E[r];
        if (in(c[r]) && !in(c[(r + 1) & 3])) exit = E[r];
      }
      next[entry] = exit;
    } else if (ncross == 4) {
      bool conn = connected[amb++];
      for (int r = 0; r < 4; ++r) {
        int prev = E[(r + 3) & 3];
        if (conn && !in(c[r])) next[E[r]] = prev;   // cut off outside corner c_r
        if (!conn && in(c[r])) next[prev] = E[r];   // cut off inside corner c_r
      }
    }
  }
  bool seen[12] = {};
  for (int e = 0; e < 12; ++e) {
    if (next[e] < 0 || seen[e]) continue;
    int loop[12], n = 0;
    for (int x = e; !seen[x]; x = next[x]) {
      seen[x] = true;
      loop[n++] = x;
    }
    if (!clip_loop(loop, n, out)) throw std::logic_error("§11.3: a cell loop has no triangulation");
  }
}

const Tables& tables() {
  static Tables t;
  static std::once_flag once;
  std::call_once(once, [] {
    for (int cfg = 0; cfg < 256; ++cfg) {
      CaseTable& ct = t.cases[cfg];
      for (int e = 0; e < 12; ++e) {
        // corners of local edge e
        int c1, c2;
        if (e < 4) { c1 = ((e & 1) << 1) | ((e >> 1) << 2); c2 = c1 | 1; }
        else if (e < 8) { int x = e - 4; c1 = (x & 1) | ((x >> 1) << 2); c2 = c1 | 2; }
        else { int x = e - 8; c1 = (x & 1) | ((x >> 1) << 1); c2 = c1 | 4; }
        if (((cfg >> c1) & 1) != ((cfg >> c2) & 1)) ct.crossed |= uint16_t(1 << e);
      }
      for (int f = 0; f < 6; ++f) {
        const int* c = kFace[f];
        int ncross = 0;
        for (int r = 0; r < 4; ++r) ncross += ((cfg >> c[r]) & 1) != ((cfg >> c[(r + 1) & 3]) & 1);
        if (ncross != 4) continue;
        int u[4];
        face_u_edges(f, u);
        bool first_in = (cfg >> u[1]) & 1;
        ct.e_in[ct.namb] = uint8_t(first_in ? u[0] : u[2]);
        ct.e_out[ct.namb] = uint8_t(first_in ? u[2] : u[0]);
        ++ct.namb;
      }
      for (int combo = 0; combo < (1 << ct.namb); ++combo) {
        bool conn[6];
        for (int a = 0; a < ct.namb; ++a) conn[a] = (combo >> a) & 1;
        ct.offset[combo] = uint32_t(t.tris.size());
        build_cell(cfg, conn, &t.tris);
        ct.ntri[combo] = uint8_t(t.tris.size() - ct.offset[combo]);
        t.max_tris = std::max(t.max_tris, int(ct.ntri[combo]));
      }
    }
    for (int n = 0; n < kWritten; ++n) t.tris.push_back({0, 0, 0});  // spare: polygonize reads kWritten triangles of every case
  });
  return t;
}

// Bits set in a 3-bit symbol.
constexpr uint8_t kBits3[8] = {0, 1, 1, 2, 1, 2, 2, 3};


// A code-list point of a slice: its x, its first vertex (§10.3) and its symbol.
struct SlicePoint {
  uint32_t i, v, sym;
};

// One z-slice: crossing and sign bitmaps, and the slice's code-list points in
// row order. Its size is O(nx*ny/64 + ny) words plus O(points in the slice),
// not O(nx*ny): a small file that declares a large grid cannot make the
// decoder allocate much.
struct Slice {
  std::vector<uint64_t> X, Y, Z, S;  // ny rows of W words
  std::vector<uint32_t> row;         // ny + 1: the points of row j are pts[row[j] .. row[j + 1])
  std::vector<SlicePoint> pts;       // by row, and by x within a row
};

// The vertex of each crossed +x, +y, +z edge of the points of one grid row,
// by x. Only the entries of the row's points are written; a crossed edge of a
// cell always starts at such a point (§10.4 checks it), so the others are
// never used.
struct RowVertices {
  std::vector<uint32_t> v[3];
  void expand(const Slice& s, uint32_t j) {
    for (uint32_t n = s.row[j]; n < s.row[j + 1]; ++n) {
      const SlicePoint& p = s.pts[n];
      const uint32_t y = p.v + (p.sym & 1);
      v[0][p.i] = p.v;
      v[1][p.i] = y;
      v[2][p.i] = y + ((p.sym >> 1) & 1);
    }
  }
};

}  // namespace

PolygonizeResult polygonize(const Grid& grid, const CodeList& list, bool origin_inside, int tbits, bool count_only,
                            uint64_t expected_triangles, const std::string& name) {
  const Tables& tab = tables();
  const uint32_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const size_t W = (nx + 63) / 64;
  const size_t P = list.points.size();
  PolygonizeResult res;

  // Vertex numbering (§10.3) and, unless counting, positions (§11.4), in one
  // pass over the list that also buckets the points by slice (a stable
  // counting sort on k, so octree order is kept within a slice).
  std::vector<uint32_t> start(size_t(nz) + 1, 0);
  uint64_t V = 0;
  for (size_t p = 0; p < P; ++p) {
    ++start[list.points[p][2] + 1];
    V += kBits3[list.symbols[p] & 7];
  }
  if (V != list.tcodes.size() || V > limits::kMaxEdges)
    throw std::logic_error("polygonize: the code list has one q-value per crossed edge, at most 2^28 (§9)");
  for (uint32_t k = 0; k < nz; ++k) start[k + 1] += start[k];
  const bool flip = grid.affine.determinant() < 0;  // §11.5
  // A point packed in 64 bits: its first vertex (E <= 2^28), symbol, i and j
  // (< 2^15, §9 limits).
  struct Bucketed {
    uint64_t bits;
    uint32_t v() const { return uint32_t(bits & 0xFFFFFFFu); }
    uint32_t sym() const { return uint32_t(bits >> 28) & 7u; }
    uint32_t i() const { return uint32_t(bits >> 31) & 0x7FFFu; }
    uint32_t j() const { return uint32_t(bits >> 46) & 0x7FFFu; }
  };
  static_assert(limits::kMaxEdges <= (uint64_t(1) << 28) && limits::kMaxDim <= (uint32_t(1) << 15), "Bucketed packs v, i and j");
  HugeVector<Bucketed> bucket;
  resize_huge(bucket, P);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    const double tscale = 1.0 / double(uint32_t(1) << tbits);
    const auto& M = grid.affine.m;
    // Every point's three possible vertices are computed and stored, and the
    // cursor moves past those of its crossed edges only: which edges a point
    // has varies point by point, and branching on it costs more than the
    // arithmetic. The last point may store one vertex past the end.
    if (!count_only) resize_huge_prefaulted(res.mesh.positions, size_t(V) * 3 + 3);
    float* out = res.mesh.positions.data();
    const uint16_t* const q = list.tcodes.data();
    const size_t q_last = V ? size_t(V) - 1 : 0;  // reads for edges a point does not have stay in the list
    size_t qi = 0;
    uint32_t v = 0;
    for (size_t p = 0; p < P; ++p) {
      const auto& pt = list.points[p];
      const uint32_t sym = list.symbols[p] & 7u;
      bucket[fill[pt[2]]++] =
          Bucketed{uint64_t(v) | uint64_t(sym) << 28 | uint64_t(pt[0]) << 31 | uint64_t(pt[1]) << 46};
      v += kBits3[sym];
      if (count_only) continue;
      const uint32_t s0 = sym & 1u, s1 = (sym >> 1) & 1u, s2 = sym >> 2;
      const size_t i1 = qi + s0, i2 = i1 + s1;
      // t^ = (q + 1/2) / 2^m, exact, on the edge's own axis.
      const double t0 = (double(q[std::min(qi, q_last)]) + 0.5) * tscale;
      const double t1 = (double(q[std::min(i1, q_last)]) + 0.5) * tscale;
      const double t2 = (double(q[std::min(i2, q_last)]) + 0.5) * tscale;
      qi = i2 + s2;
      const double x0 = double(pt[0]), x1 = double(pt[1]), x2 = double(pt[2]);
      // §11.4 evaluation order, each step rounded, no FMA.
      for (int r = 0; r < 3; ++r) out[r] = float(((M[r][0] * (x0 + t0) + M[r][1] * x1) + M[r][2] * x2) + M[r][3]);
      out += 3 * s0;
      for (int r = 0; r < 3; ++r) out[r] = float(((M[r][0] * x0 + M[r][1] * (x1 + t1)) + M[r][2] * x2) + M[r][3]);
      out += 3 * s1;
      for (int r = 0; r < 3; ++r) out[r] = float(((M[r][0] * x0 + M[r][1] * x1) + M[r][2] * (x2 + t2)) + M[r][3]);
      out += 3 * s2;
    }
    if (!count_only) res.mesh.positions.resize(size_t(V) * 3);
  }

  Slice sl[2];
  for (Slice& s : sl) {
    s.X.assign(ny * W, 0);
    s.Y.assign(ny * W, 0);
    s.Z.assign(ny * W, 0);
    s.S.assign(ny * W, 0);
    s.row.assign(size_t(ny) + 1, 0);
  }
  std::vector<uint32_t> row_fill(ny);
  RowVertices rows[4];  // (slice k-1, row j), (k-1, j+1), (k, j), (k, j+1)
  for (RowVertices& r : rows)
    for (auto& v : r.v) v.assign(size_t(nx) + 1, 0);
  Slice* cur_p = &sl[0];
  Slice* prev_p = &sl[1];
  bool prev_empty = false;
  const uint64_t last_mask = (nx % 64) ? ((uint64_t(1) << (nx % 64)) - 1) : ~uint64_t(0);
  const uint64_t last_cell_mask = ((nx - 1) % 64) ? ((uint64_t(1) << ((nx - 1) % 64)) - 1) : ~uint64_t(0);
  const size_t Wc = (size_t(nx - 1) + 63) / 64;  // words holding cells i < nx-1

  auto inconsistent = [&](char axis, uint32_t j, uint32_t k, uint64_t diff, size_t w) {
    uint32_t i = uint32_t(w * 64 + __builtin_ctzll(diff));
    throw Error(ErrorCode::EdgeSetInconsistent,
                name + ": crossed-edge set is inconsistent at the " + std::string(1, axis) + "-edge of grid point (" +
                    std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k) +
                    "): some unit square around it has an odd number of crossed edges, so no sign field produces "
                    "the edge set (§10.4)");
  };

  // Triangles go through a raw cursor into a buffer sized from the header's
  // count (§6: T <= 4E); vector::push_back costs three times as much here.
  auto& tris = res.mesh.triangles;
  // kWritten triangles' room past the end: a cell always writes kWritten and
  // moves the cursor by its count.
  if (!count_only) resize_huge_prefaulted(tris, size_t(expected_triangles) * 3 + 3 * kWritten);
  uint32_t* tri_out = tris.data();
  uint32_t* const tri_end = tris.data() + (count_only ? 0 : size_t(expected_triangles) * 3);
  // Triangles beyond the header's count: counted, not written (the caller
  // reports TriangleCount, §1.4 order).
  uint64_t dropped = 0;
  const int tb = flip ? 2 : 1, tc = flip ? 1 : 2;
  const uint16_t* const qv = list.tcodes.data();

  for (uint32_t k = 0; k < nz; ++k) {
    // A slice without points next to one without points: no crossed edge
    // has an end in either, so both have one sign everywhere, the same, and
    // the cells between them are all outside or all inside. Skipping such
    // slices keeps the time O(nx*ny/64) per non-empty slice, not per slice.
    const bool empty = start[k] == start[k + 1];
    if (k > 0 && empty && prev_empty) continue;
    prev_empty = empty;
    std::swap(cur_p, prev_p);
    Slice& cur = *cur_p;
    Slice& prev = *prev_p;
    // Load slice k; its points in row order by a stable counting sort on j
    // (within a row, octree order is x order: §10.1 interleaves the bits).
    std::fill(cur.X.begin(), cur.X.end(), 0);
    std::fill(cur.Y.begin(), cur.Y.end(), 0);
    std::fill(cur.Z.begin(), cur.Z.end(), 0);
    std::fill(cur.row.begin(), cur.row.end(), 0);
    for (uint32_t o = start[k]; o < start[k + 1]; ++o) {
      const uint32_t i = bucket[o].i(), j = bucket[o].j(), s = bucket[o].sym();
      const size_t w = j * W + i / 64;
      const uint64_t bit = uint64_t(1) << (i % 64);
      cur.X[w] |= bit & (0 - uint64_t(s & 1));  // masks, not branches on the symbol
      cur.Y[w] |= bit & (0 - uint64_t((s >> 1) & 1));
      cur.Z[w] |= bit & (0 - uint64_t(s >> 2));
      ++cur.row[j + 1];
    }
    for (uint32_t j = 0; j < ny; ++j) {
      row_fill[j] = cur.row[j];
      cur.row[j + 1] += cur.row[j];
    }
    cur.pts.resize(cur.row[ny]);
    for (uint32_t o = start[k]; o < start[k + 1]; ++o) {
      const Bucketed& b = bucket[o];
      cur.pts[row_fill[b.j()]++] = SlicePoint{b.i(), b.v(), b.sym()};
    }
    // §10.4 signs of slice k: column 0 from below (or from the origin), rows from the x-edges.
    for (uint32_t j = 0; j < ny; ++j) {
      uint64_t seed;
      if (k == 0)
        seed = j == 0 ? (origin_inside ? 1 : 0) : ((cur.S[(j - 1) * W] ^ cur.Y[(j - 1) * W]) & 1);
      else
        seed = (prev.S[j * W] ^ prev.Z[j * W]) & 1;
      row_signs(&cur.X[j * W], &cur.S[j * W], W, last_mask, seed);
    }
    // Check every y-edge of the slice and every z-edge from the slice below.
    for (uint32_t j = 0; j + 1 < ny; ++j)
      for (size_t w = 0; w < W; ++w) {
        uint64_t d = cur.Y[j * W + w] ^ cur.S[j * W + w] ^ cur.S[(j + 1) * W + w];
        if (d) inconsistent('y', j, k, d, w);
      }
    if (k > 0)
      for (uint32_t j = 0; j < ny; ++j)
        for (size_t w = 0; w < W; ++w) {
          uint64_t d = prev.Z[j * W + w] ^ prev.S[j * W + w] ^ cur.S[j * W + w];
          if (d) inconsistent('z', j, k - 1, d, w);
        }
    if (k == 0 || ny < 2) continue;

    // §11.1 cells of layer k-1 (between slices k-1 = prev and k = cur), j then i.
    rows[1].expand(prev, 0);
    rows[3].expand(cur, 0);
    for (uint32_t j = 0; j + 1 < ny; ++j) {
      std::swap(rows[0], rows[1]);
      std::swap(rows[2], rows[3]);
      rows[1].expand(prev, j + 1);
      rows[3].expand(cur, j + 1);
      // Where the vertex of each local edge (§11.1 numbering) is found, by x:
      // one load per triangle corner, no search.
      const uint32_t* const at[12] = {
          rows[0].v[0].data(),     rows[1].v[0].data(),     rows[2].v[0].data(),     rows[3].v[0].data(),
          rows[0].v[1].data(),     rows[0].v[1].data() + 1, rows[2].v[1].data(),     rows[2].v[1].data() + 1,
          rows[0].v[2].data(),     rows[0].v[2].data() + 1, rows[1].v[2].data(),     rows[1].v[2].data() + 1};
      const uint64_t* A = &prev.S[j * W];
      const uint64_t* B = &prev.S[(j + 1) * W];
      const uint64_t* C = &cur.S[j * W];
      const uint64_t* D = &cur.S[(j + 1) * W];
      for (size_t w = 0; w < Wc; ++w) {
        auto sh = [&](const uint64_t* R) { return (R[w] >> 1) | (w + 1 < W ? R[w + 1] << 63 : 0); };
        uint64_t a0 = A[w], a1 = sh(A), b0 = B[w], b1 = sh(B), c0 = C[w], c1 = sh(C), d0 = D[w], d1 = sh(D);
        uint64_t any = a0 | a1 | b0 | b1 | c0 | c1 | d0 | d1;
        uint64_t all = a0 & a1 & b0 & b1 & c0 & c1 & d0 & d1;
        uint64_t active = any & ~all;
        if (w + 1 == Wc) active &= last_cell_mask;
        // Room for 64 cells at their most triangles: no test per cell.
        // Otherwise (near or past the header's count, or counting only) each
        // cell is tested.
        const bool room = !count_only && size_t(tri_end - tri_out) >= size_t(3 * 64 * tab.max_tris);
        // Corner bits: grid points i and i + 1 of each row are bits bitpos
        // and bitpos + 1 of its word, except for the word's last cell.
        const int cfg63 = int((a0 >> 63) | (a1 >> 63) << 1 | (b0 >> 63) << 2 | (b1 >> 63) << 3 | (c0 >> 63) << 4 |
                              (c1 >> 63) << 5 | (d0 >> 63) << 6 | (d1 >> 63) << 7);
        while (active) {
          const int bitpos = __builtin_ctzll(active);
          active &= active - 1;
          const uint32_t i = uint32_t(w * 64 + bitpos);
          const int cfg = bitpos < 63 ? int((a0 >> bitpos) & 3) | int((b0 >> bitpos) & 3) << 2 |
                                            int((c0 >> bitpos) & 3) << 4 | int((d0 >> bitpos) & 3) << 6
                                      : cfg63;
          const CaseTable& ct = tab.cases[cfg];
          // The vertex of local edge e is at[e][i] (§11.1 numbering).
          int combo = 0;
          for (int a = 0; a < ct.namb; ++a)  // §11.2 asymptotic decider on q, tie -> connected
            if (qv[at[ct.e_in[a]][i]] >= qv[at[ct.e_out[a]][i]]) combo |= 1 << a;
          const int nt = ct.ntri[combo];
          if (!room) {
            if (count_only || tri_end - tri_out < 3 * nt) {
              dropped += uint64_t(nt);
              continue;
            }
          }
          const auto* t = &tab.tris[ct.offset[combo]];  // the table has kWritten spare triangles at its end
          for (int n = 0; n < kWritten; ++n) {
            tri_out[3 * n] = at[t[n][0]][i];
            tri_out[3 * n + 1] = at[t[n][tb]][i];
            tri_out[3 * n + 2] = at[t[n][tc]][i];
          }
          for (int n = kWritten; n < nt; ++n) {
            tri_out[3 * n] = at[t[n][0]][i];
            tri_out[3 * n + 1] = at[t[n][tb]][i];
            tri_out[3 * n + 2] = at[t[n][tc]][i];
          }
          tri_out += 3 * nt;
        }
      }
    }
  }
  res.triangles = uint64_t(tri_out - tris.data()) / 3 + dropped;
  if (!count_only) tris.resize(size_t(tri_out - tris.data()));  // drops the spare room
  return res;
}

}  // namespace isc::detail

// Transcode, steps 2-3: signs, code list, encode, verify (see transcode.h).
//
// Signs. Let a *strict* crossing be an input vertex strictly inside a grid
// edge and a *grid-point vertex* one that lies on a grid point p (the writer
// found v(p) = c and, like vtkMarchingCubes, merged the vertices of every
// crossed edge at p into one, or, like vtkFlyingEdges3D, wrote several
// coincident ones). Every grid point that is not a grid-point vertex is
// flood-filled over the grid edges: across a strict crossing the sign flips,
// across any other edge between two such points it stays (that edge carries
// no vertex, so it is not crossed). This splits those points into regions,
// each with a sign field known up to one bit. The grid-point vertices all
// have the same sign M (they all have v = c), and an edge from one of them to
// a region point is crossed exactly when the two signs differ, with its
// crossing at the grid point (q = 0 at its lower end, 2^m - 1 at its upper).
//
// The bit of a region that holds strict crossings comes from the triangle
// orientation: at each strict crossing the area-weighted normal of its
// triangles points from the inside end to the outside end (spec §11.5); the
// majority of the region's crossings decides. This makes the file's inside the
// side the input's triangles face away from, whatever the writer's convention
// (VTK: normals towards lower values; scikit-image with its default
// gradient_direction='descent': towards higher values), so the decoded mesh
// has the input's orientation. M, and the bit of a region bounded only by
// grid-point vertices (no strict crossing), cannot be seen in the normals:
// they change which edges are crossed, and so the topology. Each is decided by
// polygonizing both choices (§11, the whole grid for M, a box around the
// region otherwise) and keeping the one whose cells connect the crossings as
// the input's triangles do. A choice that changes no cell is a guess; the
// edges it decides are counted as guessed. With no region holding strict
// crossings (every vertex on a grid point), the orientation comes from the
// normals at the grid-point vertices instead.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "codec/codelist.h"
#include "format/container.h"
#include "util/bits.h"
#include "transcode/transcode.h"

namespace isc::convert::detail {
namespace {

using isc::detail::CodeList;
using isc::detail::morton_key;
using isc::detail::quantize_t;
using isc::detail::decode_code_list;
using isc::detail::pack_surface;
using isc::detail::polygonize;
using isc::detail::PolygonizeResult;

constexpr uint8_t kMergedFlag = 8;     // flags: bit a = strict crossing on the +a edge; bit 3 = grid-point vertex
constexpr int32_t kMergedLabel = -2;   // label of a grid-point vertex

const char* kAxis = "xyz";

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string fmt3(const std::array<double, 3>& v) { return fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]); }


struct EdgeRec {
  double t = 0, tmin = 0, tmax = 0;
  double n[3] = {0, 0, 0};
  uint64_t key = 0;  // p * 3 + a
  uint32_t first = 0, count = 0;
};
struct PointRec {
  double n[3] = {0, 0, 0};
  uint64_t p = 0;
  uint32_t first = 0, count = 0;
};
struct Region {
  uint64_t votes[2] = {0, 0};   // strict crossings whose normal asks for bit 0 / bit 1
  uint64_t merged_edges = 0;    // edges to grid-point vertices
  std::array<uint32_t, 3> lo{}, hi{};
  bool voted = false;
  uint8_t b = 0;    // sign = parity ^ b
  uint8_t rel = 0;  // unvoted regions: b = M ^ rel
};

class Transcoder {
 public:
  Transcoder(const Big<double>& xyz, const std::vector<uint32_t>& tris, const GridFit& fit, int tbits)
      : xyz_(xyz), tris_(tris), fit_(fit), m_(tbits) {
    nx_ = fit.dims[0], ny_ = fit.dims[1], nz_ = fit.dims[2];
    N_ = size_t(nx_) * ny_ * nz_;
  }

  // Returns "" on success, else why the mesh is not a grid-edge mesh.
  std::string run(ToIscReport* rep);
  isc::File file;
  std::vector<std::string> notices;
  size_t guessed = 0, merged_points = 0, merged_input = 0, duplicates = 0, conflicts = 0, strict_edges = 0;
  size_t topology_differences = 0;
  double max_error = 0;

 private:
  size_t index(int64_t i, int64_t j, int64_t k) const { return size_t(i) + size_t(nx_) * (size_t(j) + size_t(ny_) * size_t(k)); }
  void coords(size_t p, uint32_t* c) const {  // p < N <= 2^30 (grid_infer.cpp): 32-bit divisions
    const uint32_t q = uint32_t(p), row = q / nx_;
    c[0] = q - row * nx_;
    c[1] = row % ny_;
    c[2] = row / ny_;
  }
  size_t step(int a) const { return a == 0 ? 1 : a == 1 ? size_t(nx_) : size_t(nx_) * ny_; }
  // The record of strict crossing (p, a) (flags_ bit a) and of grid-point
  // vertex p (kMergedFlag). The records are in key order, so a record's slot
  // is the number of flag bits of its kind before it: a prefix count per 8
  // grid points plus the bits of the points before p in its group of 8.
  void build_ranks();
  size_t rank_before(size_t p, uint64_t mask) const {
    uint64_t w;
    std::memcpy(&w, &flags_[p & ~size_t(7)], 8);  // flags_ has 8 bytes of padding
    const unsigned lane = unsigned(p & 7);
    const uint64_t below = lane ? w & ((uint64_t(1) << (8 * lane)) - 1) : 0;
    return size_t(isc::detail::popcount64(below & mask));
  }
  EdgeRec& edge(size_t p, int a) {
    return edges_[erank_[p >> 3] + rank_before(p, 0x0707070707070707ull) +
                  size_t(isc::detail::popcount64(flags_[p] & ((1u << a) - 1)))];
  }
  const EdgeRec& edge(size_t p, int a) const { return const_cast<Transcoder*>(this)->edge(p, a); }
  PointRec& point(size_t p) { return points_[prank_[p >> 3] + rank_before(p, 0x0808080808080808ull)]; }
  const PointRec& point(size_t p) const { return const_cast<Transcoder*>(this)->point(p); }
  uint8_t sign(size_t p) const {
    int32_t l = label_[p];
    if (l == kMergedLabel) return M_;
    return uint8_t((l & 1) ^ regions_[size_t(l >> 1)].b);
  }
  void set_M(uint8_t M) {
    M_ = M;
    for (Region& r : regions_)
      if (!r.voted) r.b = uint8_t(M_ ^ r.rel);
  }
  uint16_t qcode(size_t p, int a) const;  // crossed edge (p, a)
  std::string collect();
  void flood();
  size_t evaluate(const uint32_t* lo, const uint32_t* hi);
  Big<uint8_t> box_signs(const uint32_t* lo, const uint32_t* hi) const;
  void build_code_list(CodeList* list, bool* origin_inside);
  Big<uint64_t> decoded_ids(const CodeList& list, const Mesh& mesh, const uint32_t* lo) const;

  const Big<double>& xyz_;
  const std::vector<uint32_t>& tris_;
  const GridFit& fit_;
  int m_;
  uint32_t nx_, ny_, nz_;
  size_t N_;
  Big<uint8_t> flags_;
  Big<int32_t> label_;
  std::vector<Region> regions_;
  Big<EdgeRec> edges_;    // strict crossings, by key p*3 + a (edge())
  Big<PointRec> points_;  // grid-point vertices, by p (point())
  Big<uint32_t> erank_, prank_;  // per 8 grid points: records before them
  Big<double> vnormal_;                    // per input vertex, world
  CellTopology input_topology_;
  uint8_t M_ = 1;
  std::string conflict_at_;
};

uint16_t Transcoder::qcode(size_t p, int a) const {
  if (flags_[p] & (1u << a)) return quantize_t(edge(p, a).t, m_, true);
  if (flags_[p] & kMergedFlag) return 0;                     // crossing at the lower end: t = 0
  return uint16_t((uint32_t(1) << m_) - 1);                  // at the upper end: t = 1
}

std::string Transcoder::collect() {
  const size_t V = xyz_.size() / 3, T = tris_.size() / 3;
  vnormal_.assign(3 * V, 0.0);
  for (size_t t = 0; t < T; ++t) {
    const double* a = &xyz_[3 * size_t(tris_[3 * t])];
    const double* b = &xyz_[3 * size_t(tris_[3 * t + 1])];
    const double* c = &xyz_[3 * size_t(tris_[3 * t + 2])];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) vnormal_[3 * size_t(tris_[3 * t + k]) + r] += n[r];
  }
  flags_.assign(N_ + 8, 0);  // + 8: rank_before reads whole groups of 8
  Big<uint64_t> ids(V);
  for (size_t v = 0; v < V; ++v) {
    const VertexClass& c = fit_.vertices[v];
    for (int a = 0; a < 3; ++a) {
      // the far end of its edge, or of its cell, must be a grid point too
      bool upper = c.kind == VertexKind::Interior || (c.kind == VertexKind::Edge && c.axis == a);
      if (c.p[a] < 0 || c.p[a] + (upper ? 1 : 0) >= int64_t(fit_.dims[a]))
        return "vertex " + std::to_string(v) + " lies outside the grid";
    }
    size_t p = index(c.p[0], c.p[1], c.p[2]);
    if (c.kind == VertexKind::Edge) {
      ids[v] = id_edge(p, c.axis);
      flags_[p] |= uint8_t(1u << c.axis);
    } else if (c.kind == VertexKind::Point) {
      ids[v] = id_point(p);
      flags_[p] |= kMergedFlag;
    } else {
      ids[v] = id_cell_centre(p);
    }
  }
  build_ranks();
  for (size_t v = 0; v < V; ++v) {  // in vertex order: `first` is the first vertex of each
    const VertexClass& c = fit_.vertices[v];
    if (c.kind == VertexKind::Interior) continue;
    const size_t p = size_t(ids[v] >> 2);
    if (c.kind == VertexKind::Edge) {
      EdgeRec& e = edge(p, c.axis);
      if (e.count == 0) {
        e.t = e.tmin = e.tmax = c.t;
        e.first = uint32_t(v);
        e.key = uint64_t(p) * 3 + c.axis;
      } else {
        ++duplicates;
        e.tmin = std::min(e.tmin, c.t), e.tmax = std::max(e.tmax, c.t);
      }
      ++e.count;
      for (int r = 0; r < 3; ++r) e.n[r] += vnormal_[3 * v + r];
    } else {
      PointRec& r = point(p);
      if (r.count == 0) r.first = uint32_t(v), r.p = p;
      ++r.count;
      ++merged_input;
      for (int k = 0; k < 3; ++k) r.n[k] += vnormal_[3 * v + k];
    }
  }
  merged_points = points_.size();
  strict_edges = edges_.size();
  for (const EdgeRec& e : edges_) {
    const int a = int(e.key % 3);
    if ((e.tmax - e.tmin) * fit_.spacing[a] > 2 * fit_.point_tolerance)
      return "vertices " + std::to_string(e.first) + " and others lie on one grid edge at different places (t from " +
             fmt(e.tmin) + " to " + fmt(e.tmax) + "): the mesh holds more than one surface";
  }
  // A strict crossing next to a grid-point vertex would need v = c at one end and v != c there.
  for (const EdgeRec& e : edges_) {
    size_t p = size_t(e.key / 3);
    int a = int(e.key % 3);
    if ((flags_[p] & kMergedFlag) || (flags_[p + step(a)] & kMergedFlag))
      return "vertex " + std::to_string(e.first) + " lies strictly inside a grid edge that ends at another vertex";
  }
  Big<uint64_t> tri_ids(tris_.size());
  for (size_t n = 0; n < tris_.size(); ++n) tri_ids[n] = ids[tris_[n]];
  input_topology_ = cell_topology(fit_.dims, tri_ids);
  if (input_topology_.unplaced_triangles > T / 100)
    return std::to_string(input_topology_.unplaced_triangles) + " of " + std::to_string(T) +
           " triangles span more than one grid cell: not a marching-cubes mesh of this grid";
  if (input_topology_.unplaced_triangles)
    notices.push_back(std::to_string(input_topology_.unplaced_triangles) +
                      " input triangles span more than one grid cell (counted as topology differences)");
  return "";
}

void Transcoder::build_ranks() {
  const size_t groups = N_ / 8 + 1;
  erank_.resize(groups);
  prank_.resize(groups);
  uint64_t e = 0, q = 0;
  for (size_t g = 0; g < groups; ++g) {
    erank_[g] = uint32_t(e);
    prank_[g] = uint32_t(q);
    uint64_t w;
    std::memcpy(&w, &flags_[8 * g], 8);
    e += uint64_t(isc::detail::popcount64(w & 0x0707070707070707ull));
    q += uint64_t(isc::detail::popcount64(w & 0x0808080808080808ull));
  }
  edges_.assign(size_t(e), EdgeRec{});
  points_.assign(size_t(q), PointRec{});
}

// The points that are no grid-point vertices, split into regions over the
// grid edges between them (see the top of this file), in runs: a run is a
// maximal interval of such points on one grid row along x, connected along x,
// with the sign flipping at each strict x-crossing. Runs of neighbouring rows
// (+y, +z) that overlap are joined by the edges between them, each of which
// fixes the relation between the two runs' signs. A union-find over runs with
// the parity to the parent keeps those relations; an edge that disagrees with
// the relation already known is a conflict. A region's number is the order of
// its first grid point in raster order, whose sign bit (before b) is 0.
void Transcoder::flood() {
  using isc::detail::popcount64;
  const uint32_t nx = nx_;
  const size_t W = (size_t(nx) + 63) / 64, rows = size_t(ny_) * nz_;
  const uint64_t last = nx % 64 ? (uint64_t(1) << (nx % 64)) - 1 : ~uint64_t(0);
  // Per row: its strict crossings along x, y and z, its grid-point vertices,
  // and PP, the parity of the x-crossings before each point.
  Big<uint64_t> X(rows * W, 0), Y(rows * W, 0), Z(rows * W, 0), Mg(rows * W, 0), PP(rows * W, 0);
  for (size_t r = 0; r < rows; ++r) {
    const uint8_t* f = &flags_[r * nx];
    for (uint32_t i = 0; i < nx; ++i) {
      if (!f[i]) continue;
      const uint64_t bit = uint64_t(1) << (i % 64);
      const size_t w = r * W + i / 64;
      if (f[i] & 1) X[w] |= bit;
      if (f[i] & 2) Y[w] |= bit;
      if (f[i] & 4) Z[w] |= bit;
      if (f[i] & kMergedFlag) Mg[w] |= bit;
    }
    isc::detail::row_signs(&X[r * W], &PP[r * W], W, last, 0);
  }
  // Runs, in raster order: row, first and last point.
  struct Run {
    uint32_t row;
    uint32_t s, e;  // inclusive
  };
  Big<Run> runs;
  Big<uint32_t> row_first(rows + 1);
  for (size_t r = 0; r < rows; ++r) {
    row_first[r] = uint32_t(runs.size());
    const uint64_t* m = &Mg[r * W];
    uint32_t i = 0;
    while (i < nx) {
      // skip grid-point vertices, then take the points up to the next one
      while (i < nx && ((m[i / 64] >> (i % 64)) & 1)) ++i;
      if (i == nx) break;
      uint32_t e = i;
      while (e + 1 < nx && !((m[(e + 1) / 64] >> ((e + 1) % 64)) & 1)) ++e;
      runs.push_back({uint32_t(r), i, e});
      i = e + 1;
    }
  }
  row_first[rows] = uint32_t(runs.size());
  // Bits lo..hi (inclusive) of word w of a row.
  const auto word_mask = [](size_t w, uint32_t lo, uint32_t hi) {
    const uint32_t a = std::max<uint32_t>(lo, uint32_t(w * 64)), b = std::min<uint32_t>(hi, uint32_t(w * 64 + 63));
    if (a > b) return uint64_t(0);
    const uint64_t up = (b % 64 == 63) ? ~uint64_t(0) : (uint64_t(1) << (b % 64 + 1)) - 1;
    return up & ~((uint64_t(1) << (a % 64)) - 1);
  };
  Big<uint32_t> parent(runs.size());
  Big<uint8_t> up(runs.size(), 0);  // sign of the run's PP-relative bit against its parent's
  for (size_t n = 0; n < runs.size(); ++n) parent[n] = uint32_t(n);
  const auto find = [&](uint32_t n, uint8_t* parity) {
    uint32_t root = n;
    uint8_t par = 0;
    while (parent[root] != root) par ^= up[root], root = parent[root];
    // Path compression: every run on the path points at the root.
    uint8_t rest = par;
    while (parent[n] != root && n != root) {
      const uint32_t next = parent[n];
      const uint8_t step = up[n];
      parent[n] = root;
      up[n] = rest;
      rest ^= step;
      n = next;
    }
    *parity = par;
    return root;
  };
  // Runs A of row r and B of row r2 = r + offset overlap on [lo, hi]; C is
  // row r's crossings towards r2. Point i of A has the sign bit
  // rho_A ^ PP_r(i), of B rho_B ^ PP_r2(i), and the edge between them says
  // rho_A ^ rho_B = PP_r(i) ^ PP_r2(i) ^ C(i) =: D(i).
  const auto join = [&](uint32_t a, uint32_t b, uint32_t lo, uint32_t hi, size_t r, size_t r2, const uint64_t* C) {
    uint8_t pa, pb;
    const uint32_t ra = find(a, &pa), rb = find(b, &pb);
    int d = -1;  // the relation the union sets, or the one already known
    if (ra == rb) d = pa ^ pb;
    size_t bad = 0;
    uint32_t first_bad = 0;
    for (size_t w = lo / 64; w <= hi / 64; ++w) {
      const uint64_t m = word_mask(w, lo, hi);
      const uint64_t D = (PP[r * W + w] ^ PP[r2 * W + w] ^ C[r * W + w]) & m;
      if (d < 0) d = int((D >> (std::max<uint32_t>(lo, uint32_t(w * 64)) % 64)) & 1);
      const uint64_t wrong = d ? (~D & m) : D;
      if (wrong && !bad) first_bad = uint32_t(w * 64 + __builtin_ctzll(wrong));
      bad += popcount64(wrong);
    }
    if (bad) {
      if (conflicts == 0) {
        const uint32_t j = uint32_t(r % ny_), k = uint32_t(r / ny_);
        conflict_at_ = "(" + std::to_string(first_bad) + ", " + std::to_string(j) + ", " + std::to_string(k) + ")";
      }
      conflicts += bad;
    }
    if (ra != rb) {  // the smaller root, the earlier run, stays the root
      const uint32_t lo_root = std::min(ra, rb), hi_root = std::max(ra, rb);
      parent[hi_root] = lo_root;
      up[hi_root] = uint8_t(pa ^ pb ^ d);
    }
  };
  for (size_t r = 0; r < rows; ++r) {
    const uint32_t j = uint32_t(r % ny_), k = uint32_t(r / ny_);
    for (int axis = 1; axis <= 2; ++axis) {
      if (axis == 1 ? j + 1 >= ny_ : k + 1 >= nz_) continue;
      const size_t r2 = axis == 1 ? r + 1 : r + ny_;
      const uint64_t* C = axis == 1 ? Y.data() : Z.data();
      uint32_t a = row_first[r], b = row_first[r2];
      while (a < row_first[r + 1] && b < row_first[r2 + 1]) {
        const uint32_t lo = std::max(runs[a].s, runs[b].s), hi = std::min(runs[a].e, runs[b].e);
        if (lo <= hi) join(a, b, lo, hi, r, r2, C);
        if (runs[a].e < runs[b].e) ++a;
        else ++b;
      }
    }
  }
  // Regions and labels.
  label_.assign(N_, kMergedLabel);
  Big<uint32_t> rid(runs.size());
  Big<uint8_t> rho(runs.size());  // the run's sign bit: point i has rho ^ PP(i)
  for (uint32_t n = 0; n < uint32_t(runs.size()); ++n) {
    const Run& u = runs[n];
    const uint32_t j = uint32_t(u.row % ny_), k = uint32_t(u.row / ny_);
    const uint64_t* pp = &PP[size_t(u.row) * W];
    uint8_t par;
    const uint32_t root = find(n, &par);
    if (root == n) {  // its first point is the region's first: sign bit 0
      rid[n] = uint32_t(regions_.size());
      rho[n] = uint8_t((pp[u.s / 64] >> (u.s % 64)) & 1);
      regions_.emplace_back();
      Region& R = regions_.back();
      R.lo = {u.s, j, k};
      R.hi = R.lo;
    } else {
      rid[n] = rid[root];
      rho[n] = uint8_t(rho[root] ^ par);
    }
    Region& R = regions_[rid[n]];
    R.lo = {std::min(R.lo[0], u.s), std::min(R.lo[1], j), std::min(R.lo[2], k)};
    R.hi = {std::max(R.hi[0], u.e), std::max(R.hi[1], j), std::max(R.hi[2], k)};
    // Edges to grid-point vertices: the ends of the run along x (a run ends
    // at one or at the grid's side), and the merged points beside it in the
    // rows +-y, +-z.
    uint64_t merged = (u.s > 0 ? 1 : 0) + (u.e + 1 < nx ? 1 : 0);
    const size_t nb[4] = {j > 0 ? u.row - 1 : rows, j + 1 < ny_ ? u.row + 1 : rows,
                          k > 0 ? u.row - ny_ : rows, k + 1 < nz_ ? u.row + ny_ : rows};
    for (size_t q : nb) {
      if (q == rows) continue;
      for (size_t w = u.s / 64; w <= u.e / 64; ++w) merged += popcount64(Mg[q * W + w] & word_mask(w, u.s, u.e));
    }
    R.merged_edges += merged;
    int32_t* lab = &label_[size_t(u.row) * nx];
    const int32_t base = int32_t(rid[n]) * 2;
    for (uint32_t i = u.s; i <= u.e; ++i) lab[i] = base + int32_t(rho[n] ^ ((pp[i / 64] >> (i % 64)) & 1));
  }
}

// Code list over the box [lo, hi] (grid points, inclusive) in scan order, with
// the current signs; polygonized, and compared with the input cell by cell.
size_t Transcoder::evaluate(const uint32_t* lo, const uint32_t* hi) {
  uint32_t bd[3] = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  const size_t bx = bd[0], bxy = size_t(bd[0]) * bd[1];
  const Big<uint8_t> sg = box_signs(lo, hi);
  CodeList list;
  const size_t bstep[3] = {1, bx, bxy};
  for (uint32_t k = 0; k < bd[2]; ++k)
    for (uint32_t j = 0; j < bd[1]; ++j)
      for (uint32_t i = 0; i < bd[0]; ++i) {
        const size_t b = k * bxy + j * bx + i;
        const uint8_t here = sg[b];
        uint8_t sym = 0;
        const uint32_t c[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          if (c[a] + 1 < bd[a] && sg[b + bstep[a]] != here) sym |= uint8_t(1u << a);
        if (!sym) continue;
        list.points.push_back({i, j, k});
        list.symbols.push_back(sym);
        const size_t p = index(lo[0] + i, lo[1] + j, lo[2] + k);
        for (int a = 0; a < 3; ++a)
          if (sym & (1u << a)) list.tcodes.push_back(qcode(p, a));
      }
  Grid g;
  g.dims = {bd[0], bd[1], bd[2]};
  g.voxel_type = VoxelType::F32;
  Big<uint64_t> ids;
  if (!list.points.empty()) {
    // One pass, into room for the most triangles a surface may have (§6: T <= 4E).
    const bool oi = sg[0] != 0;
    PolygonizeResult r = polygonize(g, list, oi, m_, false, 4 * uint64_t(list.tcodes.size()), "transcode");
    ids = decoded_ids(list, r.mesh, lo);
  }
  CellTopology mine = cell_topology(fit_.dims, ids);
  const bool whole = lo[0] == 0 && lo[1] == 0 && lo[2] == 0 && hi[0] + 1 == nx_ && hi[1] + 1 == ny_ && hi[2] + 1 == nz_;
  if (whole) return count_cell_differences(input_topology_, mine);
  CellTopology theirs;
  const auto& in = input_topology_.cells;
  for (uint32_t k = lo[2]; k < hi[2]; ++k)
    for (uint32_t j = lo[1]; j < hi[1]; ++j) {
      uint64_t row = index(lo[0], j, k), end = index(hi[0], j, k);  // cells lo[0] .. hi[0]-1
      auto it = std::lower_bound(in.begin(), in.end(), std::make_pair(row, uint64_t(0)));
      for (; it != in.end() && it->first < end; ++it) theirs.cells.push_back(*it);
    }
  return count_cell_differences(theirs, mine);
}

// The signs of the box [lo, hi] (grid points, inclusive), once each, in box
// indices (x fastest); for the whole grid the box index is the point's.
Big<uint8_t> Transcoder::box_signs(const uint32_t* lo, const uint32_t* hi) const {
  const size_t bx = size_t(hi[0] - lo[0]) + 1, by = size_t(hi[1] - lo[1]) + 1, bz = size_t(hi[2] - lo[2]) + 1;
  Big<uint8_t> sg(bx * by * bz);
  for (size_t k = 0; k < bz; ++k)
    for (size_t j = 0; j < by; ++j) {
      const size_t p0 = index(lo[0], lo[1] + j, lo[2] + k);
      uint8_t* row = &sg[(k * by + j) * bx];
      for (size_t i = 0; i < bx; ++i) row[i] = sign(p0 + i);
    }
  return sg;
}

// Identity of each decoded vertex (see transcode.h): the crossed edge, or the
// grid-point vertex where a crossing sits on a grid point (the decoded mesh
// has one vertex per crossed edge, §11). `lo` offsets box coordinates into
// the grid.
Big<uint64_t> Transcoder::decoded_ids(const CodeList& list, const Mesh& mesh, const uint32_t* lo) const {
  Big<uint64_t> vid;
  vid.reserve(mesh.vertex_count());
  for (size_t n = 0; n < list.points.size(); ++n) {
    const auto& b = list.points[n];
    size_t p = index(b[0] + lo[0], b[1] + lo[1], b[2] + lo[2]);
    for (int a = 0; a < 3; ++a) {
      if (!(list.symbols[n] & (1u << a))) continue;
      if (flags_[p] & (1u << a)) vid.push_back(id_edge(p, a));
      else if (flags_[p] & kMergedFlag) vid.push_back(id_point(p));
      else vid.push_back(id_point(p + step(a)));
    }
  }
  Big<uint64_t> ids(mesh.triangles.size());
  for (size_t n = 0; n < ids.size(); ++n) ids[n] = vid[mesh.triangles[n]];
  return ids;
}

void Transcoder::build_code_list(CodeList* list, bool* origin_inside) {
  const uint32_t glo[3] = {0, 0, 0}, ghi[3] = {nx_ - 1, ny_ - 1, nz_ - 1};
  const Big<uint8_t> sg = box_signs(glo, ghi);
  struct Entry {
    uint64_t key;
    size_t p;
    uint8_t sym;
  };
  Big<Entry> entries;
  size_t strict_uncrossed = 0, lonely_points = 0;
  for (uint32_t k = 0; k < nz_; ++k)
    for (uint32_t j = 0; j < ny_; ++j)
      for (uint32_t i = 0; i < nx_; ++i) {
        size_t p = index(i, j, k);
        uint32_t c[3] = {i, j, k};
        uint8_t sym = 0;
        for (int a = 0; a < 3; ++a) {
          if (c[a] + 1 >= fit_.dims[a]) continue;
          bool crossed = sg[p] != sg[p + step(a)];
          if (crossed) sym |= uint8_t(1u << a);
          else if (flags_[p] & (1u << a)) ++strict_uncrossed;
        }
        if (sym) entries.push_back({morton_key(i, j, k), p, sym});
      }
  for (const PointRec& r : points_) {
    const size_t p = size_t(r.p);
    uint32_t c[3];
    coords(p, c);
    bool any = false;
    for (int a = 0; a < 3 && !any; ++a) {
      if (c[a] > 0 && sg[p - step(a)] != sg[p]) any = true;
      if (c[a] + 1 < fit_.dims[a] && sg[p + step(a)] != sg[p]) any = true;
    }
    if (!any) ++lonely_points;
  }
  if (strict_uncrossed)  // cannot happen after a conflict-free flood
    notices.push_back(std::to_string(strict_uncrossed) + " strict crossings are not crossed by the sign field");
  if (lonely_points)
    notices.push_back(std::to_string(lonely_points) + " grid-point vertices stand for no crossed edge");
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  list->points.clear(), list->symbols.clear(), list->tcodes.clear();
  for (const Entry& e : entries) {
    uint32_t c[3];
    coords(e.p, c);
    list->points.push_back({c[0], c[1], c[2]});
    list->symbols.push_back(e.sym);
    for (int a = 0; a < 3; ++a)
      if (e.sym & (1u << a)) list->tcodes.push_back(qcode(e.p, a));
  }
  *origin_inside = sg[0] != 0;
}

std::string Transcoder::run(ToIscReport* rep) {
  if (std::string why = collect(); !why.empty()) return why;
  flood();
  if (conflicts)
    return "the crossings of the mesh bound no inside/outside field of the grid: " + std::to_string(conflicts) +
           (conflicts == 1 ? " grid edge conflicts" : " grid edges conflict") + " with the others (first near grid point " + conflict_at_ +
           "), so the mesh is not a complete marching-cubes surface of this grid";

  // Orientation votes of the strict crossings.
  for (const EdgeRec& e : edges_) {
    size_t p = size_t(e.key / 3);
    int a = int(e.key % 3);
    double toward_upper = e.n[a] * fit_.spacing[a];  // world normal as an index-space covector
    if (toward_upper == 0) continue;
    Region& R = regions_[size_t(label_[p] >> 1)];
    int par = label_[p] & 1;
    // Normal towards the upper end: the lower end p is inside, sign(p) = par ^ b = 1.
    int b = toward_upper > 0 ? (par ^ 1) : par;
    ++R.votes[b];
  }
  uint64_t agree = 0, total = 0, voted_regions = 0, tied = 0, isolated = 0;
  for (Region& R : regions_) {
    total += R.votes[0] + R.votes[1];
    if (R.votes[0] + R.votes[1] == 0) {
      if (R.merged_edges) ++isolated;
      continue;
    }
    R.voted = true;
    ++voted_regions;
    R.b = R.votes[1] > R.votes[0] ? 1 : 0;
    agree += std::max(R.votes[0], R.votes[1]);
    if (R.votes[0] == R.votes[1]) {
      ++tied;
      guessed += R.merged_edges;
    }
  }
  if (total)
    notices.push_back("orientation: the normals of " + std::to_string(agree) + " of " + std::to_string(total) +
                      " strict crossings agree with the majority of their region (" + std::to_string(voted_regions) +
                      " region(s)); the .isc inside is the side the input triangles face away from");
  if (total && agree < total - total / 100)
    notices.push_back("orientation: only " + std::to_string(agree) + " of " + std::to_string(total) +
                      " strict crossings agree: the input's triangles are not consistently oriented");
  if (tied) notices.push_back(std::to_string(tied) + " region(s) had tied orientation votes (guessed)");

  // M: the side of the grid-point vertices. By convention the inside (v = c
  // is inside, v >= c, as VTK writes it; scikit-image, v > c above, with its
  // normals towards higher values, gives the same side). Either choice puts
  // the decoded vertex on the same grid point, so the two meshes differ only
  // where a cell connects its crossings differently; where they do, the
  // topology decides.
  set_M(1);
  const uint32_t glo[3] = {0, 0, 0}, ghi[3] = {nx_ - 1, ny_ - 1, nz_ - 1};
  if (!points_.empty() && voted_regions) {
    size_t d1 = evaluate(glo, ghi);
    set_M(0);
    size_t d0 = evaluate(glo, ghi);
    set_M(d0 < d1 ? 0 : 1);
    uint64_t depends = 0;
    for (const Region& R : regions_)
      if (R.voted) depends += R.merged_edges;
    notices.push_back(std::string("grid-point vertices (") + std::to_string(merged_points) + ") are taken to be " +
                      (M_ ? "inside" : "outside") + " the mesh orientation, " +
                      (d0 == d1 ? std::string("by convention (v = c is inside, as VTK's v >= c and scikit-image's "
                                              "v > c with its default normals give): the other side changes no cell")
                                : "by topology: " + std::to_string(std::min(d0, d1)) + " cells differ from the input, " +
                                      std::to_string(std::max(d0, d1)) + " with the other side") +
                      "; " + std::to_string(depends) + " grid edges next to them depend on it");
  }

  // Regions bounded only by grid-point vertices.
  size_t decided = 0, region_guesses = 0, evaluated = 0;
  const size_t kMaxEvaluations = 4096;
  for (Region& R : regions_) {
    if (R.voted || !R.merged_edges) continue;
    if (evaluated++ >= kMaxEvaluations) {
      region_guesses++, guessed += R.merged_edges;
      continue;
    }
    uint32_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = R.lo[a] > 0 ? R.lo[a] - 1 : 0;
      hi[a] = std::min(R.hi[a] + 1, fit_.dims[a] - 1);
      if (hi[a] == lo[a]) (hi[a] + 1 < fit_.dims[a]) ? ++hi[a] : --lo[a];
    }
    R.rel = 0;
    R.b = M_;
    size_t same = evaluate(lo, hi);
    R.rel = 1;
    R.b = uint8_t(M_ ^ 1);
    size_t opposite = evaluate(lo, hi);
    R.rel = opposite < same ? 1 : 0;
    R.b = uint8_t(M_ ^ R.rel);
    if (opposite == same) {
      ++region_guesses;
      guessed += R.merged_edges;
    } else {
      ++decided;
    }
  }
  if (isolated)
    notices.push_back(std::to_string(isolated) + " region(s) are bounded only by grid-point vertices: " +
                      std::to_string(decided) + " decided by topology, " + std::to_string(region_guesses) +
                      " guessed (no crossed edges assumed)");

  // Without strict crossings the orientation comes from the grid-point vertices' normals.
  {
    uint64_t with = 0, against = 0;
    for (const PointRec& r : points_) {
      const size_t p = size_t(r.p);
      uint32_t c[3];
      coords(p, c);
      double dot = 0;
      for (int a = 0; a < 3; ++a) {
        if (c[a] > 0 && sign(p - step(a)) != M_) dot -= r.n[a] * fit_.spacing[a];
        if (c[a] + 1 < fit_.dims[a] && sign(p + step(a)) != M_) dot += r.n[a] * fit_.spacing[a];
      }
      // M inside: the normal points towards the outside neighbours.
      if (dot != 0) ((dot > 0) == (M_ == 1) ? with : against)++;
    }
    if (!voted_regions && against > with) {
      set_M(uint8_t(M_ ^ 1));
      std::swap(with, against);
    }
    if (!voted_regions && !points_.empty())
      notices.push_back("orientation: no strict crossings; the normals of " + std::to_string(with) + " of " +
                        std::to_string(with + against) + " grid-point vertices decide it");
  }

  // Encode (as encoder.cpp encode_surface does).
  file = isc::File{};
  Grid& g = file.grid;
  g.dims = fit_.dims;
  g.voxel_type = VoxelType::F32;
  g.padded = false;
  g.affine = Affine::scale(fit_.spacing[0], fit_.spacing[1], fit_.spacing[2]);
  for (int r = 0; r < 3; ++r) g.affine.m[r][3] = fit_.origin[r];
  g.value_min = g.value_max = 0;
  CodeList list;
  bool origin_inside = false;
  build_code_list(&list, &origin_inside);
  if (list.points.empty()) return "the mesh yields no crossed grid edge";

  Mesh decoded;
  CodeList back;
  for (int attempt = 0; attempt < 2; ++attempt) {
    Surface s = pack_surface(g, list, 0.0, m_, origin_inside, 9);
    PolygonizeResult pr = polygonize(g, list, origin_inside, m_, true, 0, "transcode");
    if (pr.triangles > 4ull * s.edge_count)
      throw Error(ErrorCode::TriangleCount, "transcode produced more triangles than §6 allows");
    s.triangle_count = uint32_t(pr.triangles);
    file.surfaces.assign(1, std::move(s));
    // Decode the packed file again (as isc::decode does, decoding the code
    // list once) and check the orientation against the input.
    isc::check_surface_header(file, 0);
    const Surface& packed = file.surfaces[0];
    back = decode_code_list(file.grid, packed, "transcode");
    PolygonizeResult dr = polygonize(file.grid, back, packed.origin_inside, m_, false, packed.triangle_count, "transcode");
    if (dr.triangles != packed.triangle_count)
      throw Error(ErrorCode::TriangleCount, "transcode: the packed surface decodes to " + std::to_string(dr.triangles) +
                                                " triangles, not " + std::to_string(packed.triangle_count) + " (§11)");
    decoded = std::move(dr.mesh);
    Big<double> dn(3 * decoded.vertex_count(), 0.0);
    for (size_t t = 0; t < decoded.triangle_count(); ++t) {
      const float* a = &decoded.positions[3 * size_t(decoded.triangles[3 * t])];
      const float* b = &decoded.positions[3 * size_t(decoded.triangles[3 * t + 1])];
      const float* c = &decoded.positions[3 * size_t(decoded.triangles[3 * t + 2])];
      double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
      double w[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
      double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r) dn[3 * size_t(decoded.triangles[3 * t + k]) + r] += n[r];
    }
    uint64_t same = 0, flipped = 0;
    size_t n = 0;
    for (size_t i = 0; i < back.points.size(); ++i) {
      size_t p = index(back.points[i][0], back.points[i][1], back.points[i][2]);
      for (int a = 0; a < 3; ++a) {
        if (!(back.symbols[i] & (1u << a))) continue;
        if (flags_[p] & (1u << a)) {
          const EdgeRec& e = edge(p, a);
          double d = e.n[0] * dn[3 * n] + e.n[1] * dn[3 * n + 1] + e.n[2] * dn[3 * n + 2];
          if (d > 0) ++same;
          if (d < 0) ++flipped;
        }
        ++n;
      }
    }
    if (flipped <= same) {
      if (total) notices.push_back("decoded orientation: " + std::to_string(same) + " of " + std::to_string(same + flipped) +
                                   " strict crossings have the input's normal direction");
      break;
    }
    origin_inside = !origin_inside;  // the other bit (§6.2), then check again
    notices.push_back("decoded orientation came out reversed; origin_inside flipped");
  }

  // Vertex errors against the input vertex on the same edge or grid point.
  {
    size_t n = 0;
    for (size_t i = 0; i < back.points.size(); ++i) {
      size_t p = index(back.points[i][0], back.points[i][1], back.points[i][2]);
      for (int a = 0; a < 3; ++a) {
        if (!(back.symbols[i] & (1u << a))) continue;
        uint32_t src;
        if (flags_[p] & (1u << a)) src = edge(p, a).first;
        else if (flags_[p] & kMergedFlag) src = point(p).first;
        else src = point(p + step(a)).first;
        double d2 = 0;
        for (int r = 0; r < 3; ++r) {
          double d = double(decoded.positions[3 * n + r]) - xyz_[3 * size_t(src) + r];
          d2 += d * d;
        }
        max_error = std::max(max_error, std::sqrt(d2));
        ++n;
      }
    }
  }
  // Topology, cell by cell.
  {
    const uint32_t lo[3] = {0, 0, 0};
    Big<uint64_t> ids = decoded_ids(back, decoded, lo);
    CellTopology mine = cell_topology(fit_.dims, ids);
    topology_differences = count_cell_differences(input_topology_, mine);
    const size_t cells = input_topology_.cells.size();
    if (topology_differences > std::max<size_t>(16, cells / 10))
      return "decoded, " + std::to_string(topology_differences) + " of " + std::to_string(cells) +
             " cells connect the crossings otherwise than the input's triangles: not a marching-cubes mesh of this grid";
  }
  if (rep) rep->crossed_edges = list.tcodes.size();
  return "";
}

Big<double> world_positions(const Mesh& m) {
  Big<double> xyz(m.positions.size());
  for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = double(m.positions[i]);
  return xyz;
}

}  // namespace

std::optional<isc::File> transcode(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report) {
  return transcode(in, options, report, TranscodeExtras{});
}

std::optional<isc::File> transcode(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report,
                                   const TranscodeExtras& extras) {
  if (options.tbits < 1 || options.tbits > 16)
    throw Error(ErrorCode::InvalidArgument, "transcode: tbits = " + std::to_string(options.tbits) + " is outside 1..16 (§6)");
  ToIscReport local;
  ToIscReport* rep = report ? report : &local;
  rep->method = Method::Transcode;
  rep->input_vertices = in.mesh.vertex_count();
  const Big<double> xyz = world_positions(in.mesh);
  const std::string name = in.source.empty() ? std::string("mesh") : in.source;

  std::string why;
  for (int attempt = 0; attempt < 2; ++attempt) {
    GridFit fit = fit_grid(xyz, in.mesh.triangles, options.grid, /*extend=*/attempt == 0);
    if (!fit.ok) {
      rep->why = name + ": not a grid-edge mesh: " + fit.why;
      return std::nullopt;
    }
    const bool extended = std::find(fit.extended.begin(), fit.extended.end(), true) != fit.extended.end();
    Transcoder tc(xyz, in.mesh.triangles, fit, options.tbits);
    why = tc.run(rep);
    if (!why.empty()) {
      if (attempt == 0 && extended && tc.conflicts) continue;  // the added layer met an open boundary
      rep->why = name + ": not a grid-edge mesh: " + why;
      return std::nullopt;
    }
    rep->origin = fit.origin;
    rep->spacing = fit.spacing;
    rep->dims = fit.dims;
    rep->merged_vertices = tc.merged_points;
    rep->guessed_edges = tc.guessed;
    rep->topology_differences = tc.topology_differences;
    rep->max_vertex_error = tc.max_error;
    rep->quantization_bound =
        std::ldexp(std::max({fit.spacing[0], fit.spacing[1], fit.spacing[2]}), -(options.tbits + 1));
    rep->why = "vertices lie on the edges of a " + std::to_string(fit.dims[0]) + "x" + std::to_string(fit.dims[1]) + "x" +
               std::to_string(fit.dims[2]) + " grid (origin " + fmt3(fit.origin) + ", spacing " + fmt3(fit.spacing) +
               "): transcoded exactly";
    std::vector<std::string>& nt = rep->notices;
    std::string sides;
    for (int s = 0; s < 6; ++s)
      if (fit.extended[s]) sides += std::string(sides.empty() ? "" : ", ") + (s & 1 ? "+" : "-") + kAxis[s / 2];
    nt.push_back("grid: " + std::string(options.grid.spacing ? "spacing given" : "spacing inferred") +
                 (options.grid.origin ? ", origin given" : ", origin inferred") +
                 (options.grid.dims ? ", dims given" : ", dims from the bounding box") +
                 (sides.empty() ? "" : " plus one layer on " + sides + " (grid-point vertices on the box)") +
                 "; line tolerance " + fmt(fit.line_tolerance) + ", point tolerance " + fmt(fit.point_tolerance) +
                 ", largest on-line residual " + fmt(fit.noise));
    size_t strict = rep->input_vertices - tc.merged_input - fit.interior_vertices;
    nt.push_back("vertices: " + std::to_string(rep->input_vertices) + " input, " + std::to_string(strict) +
                 " strictly inside grid edges, " + std::to_string(tc.merged_input) + " on " +
                 std::to_string(tc.merged_points) + " grid points, " + std::to_string(fit.interior_vertices) +
                 " extra vertices of one cell (MC33-style, not stored)" +
                 (tc.duplicates ? ", " + std::to_string(tc.duplicates) + " repeat an edge already taken" : ""));
    nt.push_back("crossed edges: " + std::to_string(rep->crossed_edges) + ", of which " +
                 std::to_string(rep->crossed_edges - tc.strict_edges) + " at grid-point vertices; " +
                 std::to_string(rep->guessed_edges) + " guessed");
    for (std::string& s : tc.notices) nt.push_back(std::move(s));
    nt.push_back("max vertex error " + fmt(rep->max_vertex_error) + " (quantization bound " + fmt(rep->quantization_bound) +
                 "), " + std::to_string(rep->topology_differences) + " cells with a topology other than the input's");
    nt.push_back("the isovalue is not known from a mesh: the surface stores 0" +
                 std::string(extras.isovalue ? ", meta source_isovalue the one given" : ""));
    isc::File f = std::move(tc.file);
    // `source`, `method` and `software` are the caller's (to_isc adds them).
    f.metadata.push_back({"description", "transcoded from a marching-cubes mesh" +
                                              (in.format.empty() ? std::string() : " (" + in.format + ")") +
                                              "; isovalue unknown, stored as 0"});
    if (extras.isovalue) {
      char b[64];
      std::snprintf(b, sizeof b, "%.17g", *extras.isovalue);
      f.metadata.push_back({"source_isovalue", b});
    }
    return f;
  }
  rep->why = name + ": not a grid-edge mesh: " + why;
  return std::nullopt;
}

}  // namespace isc::convert::detail

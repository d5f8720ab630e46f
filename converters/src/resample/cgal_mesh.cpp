// All CGAL code of the converters: surface checks, signed distance and the
// Hausdorff distance (Epick kernel; CGAL 5.5 is header-only). The distance
// itself is our own point-triangle code, scanned over each triangle's band;
// CGAL decides inside/outside (Side_of_triangle_mesh) and measures the result.
#include "resample/cgal_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "isc/error.h"

namespace isc::convert::detail {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Side = CGAL::Side_of_triangle_mesh<SurfaceMesh, K>;
using Triangle = std::array<size_t, 3>;

std::string plural(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

struct EdgeUse {
  uint32_t count = 0;
  int32_t balance = 0;  // +1 per use as (lo, hi), -1 per use as (hi, lo)
};

// Counts boundary, non-manifold and inconsistently oriented edges, and
// non-manifold vertices (edge-manifold, but two or more fans of triangles
// meet at the vertex).
struct Topology {
  size_t boundary_edges = 0, nonmanifold_edges = 0, misoriented_edges = 0, nonmanifold_vertices = 0;
};

Topology check_topology(size_t nverts, const std::vector<Triangle>& tris) {
  Topology t;
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(tris.size() * 2);
  for (const Triangle& f : tris) {
    for (int e = 0; e < 3; ++e) {
      const uint64_t a = f[size_t(e)], b = f[size_t((e + 1) % 3)];
      EdgeUse& u = edges[a < b ? (a << 32 | b) : (b << 32 | a)];
      ++u.count;
      u.balance += a < b ? 1 : -1;
    }
  }
  for (const auto& [key, u] : edges) {
    if (u.count == 1) ++t.boundary_edges;
    else if (u.count > 2) ++t.nonmanifold_edges;
    else if (u.balance != 0) ++t.misoriented_edges;
  }
  if (t.boundary_edges || t.nonmanifold_edges) return t;
  // Every edge has two triangles, so around a vertex the link edges (b, c)
  // of its triangles (v, b, c) form disjoint cycles; manifold = one cycle.
  std::vector<uint32_t> start(nverts + 1, 0);
  for (const Triangle& f : tris)
    for (size_t v : f) ++start[v + 1];
  for (size_t v = 0; v < nverts; ++v) start[v + 1] += start[v];
  std::vector<std::pair<uint32_t, uint32_t>> link(start[nverts]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (const Triangle& f : tris)
    for (int e = 0; e < 3; ++e) link[fill[f[size_t(e)]]++] = {uint32_t(f[size_t((e + 1) % 3)]), uint32_t(f[size_t((e + 2) % 3)])};
  std::unordered_map<uint32_t, uint32_t> parent;
  for (size_t v = 0; v < nverts; ++v) {
    if (start[v] == start[v + 1]) continue;
    parent.clear();
    auto find = [&](uint32_t x) {
      auto it = parent.find(x);
      if (it == parent.end()) { parent[x] = x; return x; }
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    size_t components = 0;
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
      const uint32_t a = find(link[i].first), b = find(link[i].second);
      if (a != b) parent[a] = b;
    }
    for (const auto& [x, p] : parent)
      if (x == p) ++components;
    if (components > 1) ++t.nonmanifold_vertices;
  }
  return t;
}

// Triangles on the same three vertices. A pair of opposite orientation is
// a sheet of no thickness and bounds nothing: both go (marching cubes makes
// them where the isovalue equals voxel values). Of copies with the same
// orientation one stays.
void remove_coincident_triangles(std::vector<Triangle>* tris, std::vector<std::string>* notices) {
  struct Key {
    std::array<size_t, 3> sorted;
    bool even;  // orientation relative to the sorted order
    size_t index;
  };
  std::vector<Key> keys;
  keys.reserve(tris->size());
  for (size_t t = 0; t < tris->size(); ++t) {
    const Triangle& f = (*tris)[t];
    // Rotate the smallest index first; the orientation is then which of the
    // other two comes next.
    const size_t r = f[0] < f[1] ? (f[0] < f[2] ? 0 : 2) : (f[1] < f[2] ? 1 : 2);
    const size_t a = f[r], b = f[(r + 1) % 3], c = f[(r + 2) % 3];
    keys.push_back({{a, std::min(b, c), std::max(b, c)}, b < c, t});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) { return x.sorted < y.sorted; });
  std::vector<char> drop(tris->size(), 0);
  size_t pairs = 0, copies = 0;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
    if (j - i > 1) {
      std::vector<size_t> even, odd;
      for (size_t k = i; k < j; ++k) (keys[k].even ? even : odd).push_back(keys[k].index);
      const size_t cancel = std::min(even.size(), odd.size());
      pairs += cancel;
      for (size_t k = 0; k < cancel; ++k) drop[even[k]] = drop[odd[k]] = 1;
      std::vector<size_t>& rest = even.size() > odd.size() ? even : odd;
      for (size_t k = cancel + 1; k < rest.size(); ++k, ++copies) drop[rest[k]] = 1;
    }
    i = j;
  }
  if (!pairs && !copies) return;
  size_t w = 0;
  for (size_t t = 0; t < tris->size(); ++t)
    if (!drop[t]) (*tris)[w++] = (*tris)[t];
  tris->resize(w);
  if (pairs) {
    notices->push_back("removed " + plural(pairs, "pair", "pairs") +
                       " of coincident triangles of opposite orientation (sheets of no thickness)");
  }
  if (copies) notices->push_back("removed " + plural(copies, "duplicated triangle", "duplicated triangles"));
}

using Vec3 = std::array<double, 3>;

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double dist2(const Vec3& a, const Vec3& b) { const Vec3 d = sub(a, b); return dot(d, d); }

double squared_distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? dot(sub(p, a), ab) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return dist2(p, {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]});
}

// Squared distance from p to triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5: the Voronoi region of p, then its closest point).
double squared_distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return dot(ap, ap);
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dot(bp, bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return squared_distance_to_segment(p, a, b);
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dot(cp, cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return squared_distance_to_segment(p, a, c);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return squared_distance_to_segment(p, b, c);
  const double sum = va + vb + vc;
  if (!(sum > 0) || !std::isfinite(sum)) {  // degenerate (zero-area) triangle: its edges
    return std::min({squared_distance_to_segment(p, a, b), squared_distance_to_segment(p, b, c),
                     squared_distance_to_segment(p, a, c)});
  }
  const double v = vb / sum, w = vc / sum;
  return dist2(p, {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w});
}

}  // namespace

struct ClosedMesh::Impl {
  SurfaceMesh sm;
  std::unique_ptr<Side> side;
  std::array<double, 3> lo{}, hi{};
  std::vector<double> component_extents;
};

namespace {

// Largest bounding-box side of each connected component (shared vertices).
std::vector<double> extents_of_components(const std::vector<Point>& points, const std::vector<Triangle>& tris) {
  std::vector<size_t> parent(points.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Triangle& f : tris) {
    const size_t a = find(f[0]);
    parent[find(f[1])] = a;
    parent[find(f[2])] = a;
  }
  std::unordered_map<size_t, CGAL::Bbox_3> boxes;
  for (size_t v = 0; v < points.size(); ++v) boxes[find(v)] += points[v].bbox();
  std::vector<double> out;
  for (const auto& [root, b] : boxes) {
    out.push_back(std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()}));
  }
  return out;
}

}  // namespace

ClosedMesh::ClosedMesh(const Mesh& mesh, const std::string& source, std::vector<std::string>* notices)
    : impl_(std::make_unique<Impl>()) {
  const std::string prefix = source + ": cannot resample: ";
  if (mesh.triangle_count() == 0) throw Error(ErrorCode::VolumeData, prefix + "the mesh has no triangles");
  std::vector<Point> points;
  points.reserve(mesh.vertex_count());
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    points.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
  }
  std::vector<Triangle> tris;
  tris.reserve(mesh.triangle_count());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    Triangle f;
    for (int e = 0; e < 3; ++e) {
      f[size_t(e)] = mesh.triangles[3 * t + size_t(e)];
      if (f[size_t(e)] >= points.size()) {
        throw Error(ErrorCode::InvalidArgument, prefix + "triangle " + std::to_string(t) + " has a vertex index out of range");
      }
    }
    tris.push_back(f);
  }
  // Exporters split vertices at seams of normals or texture coordinates:
  // merge exact duplicates, then drop triangles that became degenerate.
  const size_t merged = PMP::merge_duplicate_points_in_polygon_soup(points, tris);
  if (merged) notices->push_back("merged " + plural(merged, "vertex", "vertices") + " at identical positions");
  const size_t before = tris.size();
  tris.erase(std::remove_if(tris.begin(), tris.end(), [](const Triangle& f) { return f[0] == f[1] || f[1] == f[2] || f[0] == f[2]; }),
             tris.end());
  if (tris.size() != before) {
    notices->push_back("dropped " + plural(before - tris.size(), "triangle", "triangles") + " with a repeated vertex");
  }
  remove_coincident_triangles(&tris, notices);
  if (tris.empty()) throw Error(ErrorCode::VolumeData, prefix + "every triangle is degenerate");
  // Unused points would become isolated Surface_mesh vertices: drop them.
  {
    std::vector<size_t> remap(points.size(), SIZE_MAX);
    std::vector<Point> used;
    for (Triangle& f : tris)
      for (size_t& v : f) {
        if (remap[v] == SIZE_MAX) {
          remap[v] = used.size();
          used.push_back(points[v]);
        }
        v = remap[v];
      }
    points.swap(used);
  }

  const Topology topo = check_topology(points.size(), tris);
  std::string problems;
  if (topo.boundary_edges) {
    problems = "the mesh has " + plural(topo.boundary_edges, "boundary edge", "boundary edges") +
               ": it is not closed; resampling needs a closed surface; close the holes first (e.g. CGAL "
               "Polygon_mesh_processing hole filling) or use --method transcode for marching-cubes meshes";
  }
  if (topo.nonmanifold_edges) {
    problems += std::string(problems.empty() ? "" : "; also, ") + "the mesh has " +
                plural(topo.nonmanifold_edges, "edge", "edges") +
                " shared by more than two triangles: it is not 2-manifold; resampling needs a closed 2-manifold "
                "surface (remove internal triangles first, or use --method transcode for marching-cubes meshes)";
  }
  if (topo.nonmanifold_vertices) {
    problems = "the mesh has " + plural(topo.nonmanifold_vertices, "non-manifold vertex", "non-manifold vertices") +
               " (two or more sheets of triangles meet at a single vertex): it is not 2-manifold; resampling needs "
               "a closed 2-manifold surface (split those vertices first, e.g. CGAL "
               "Polygon_mesh_processing::duplicate_non_manifold_vertices, or use --method transcode for "
               "marching-cubes meshes)";
  }
  if (!problems.empty()) throw Error(ErrorCode::VolumeData, prefix + problems);
  if (topo.misoriented_edges) {
    // The sign test does not need an orientation, but a Surface_mesh does.
    std::vector<Triangle> orig = tris;
    if (!PMP::orient_polygon_soup(points, tris)) {
      throw Error(ErrorCode::VolumeData, prefix + "the triangles cannot be oriented consistently (a non-orientable surface)");
    }
    size_t flipped = 0;
    for (size_t i = 0; i < tris.size(); ++i) flipped += tris[i] != orig[i];
    notices->push_back("reoriented " + plural(flipped, "triangle", "triangles") + " for a consistent orientation");
  }
  impl_->component_extents = extents_of_components(points, tris);
  // Closed, edge- and vertex-manifold and oriented: a polygon mesh.
  PMP::polygon_soup_to_polygon_mesh(points, tris, impl_->sm);
  if (!CGAL::is_closed(impl_->sm)) throw Error(ErrorCode::VolumeData, prefix + "the mesh is not closed");

  const CGAL::Bbox_3 b = PMP::bbox(impl_->sm);
  impl_->lo = {b.xmin(), b.ymin(), b.zmin()};
  impl_->hi = {b.xmax(), b.ymax(), b.zmax()};
  impl_->side = std::make_unique<Side>(impl_->sm);
}

ClosedMesh::~ClosedMesh() = default;

std::array<double, 3> ClosedMesh::lo() const { return impl_->lo; }
const std::vector<double>& ClosedMesh::component_extents() const { return impl_->component_extents; }
std::array<double, 3> ClosedMesh::hi() const { return impl_->hi; }
size_t ClosedMesh::vertex_count() const { return impl_->sm.number_of_vertices(); }
size_t ClosedMesh::triangle_count() const { return impl_->sm.number_of_faces(); }

void ClosedMesh::sample_negated_signed_distance(const GridSpec& g, uint8_t* out, SampleStats* stats) const {
  const Side& side = *impl_->side;
  const size_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const double hmax = std::max({g.spacing[0], g.spacing[1], g.spacing[2]});
  const double band = 1.5 * hmax;

  // 1. Unsigned distance within the band, triangle by triangle: every grid
  // point in a triangle's bounding box grown by `band` takes the minimum of
  // its distance to that triangle. A point closer than `band` to the surface
  // is in the box of its nearest triangle, so its value is exact; the others
  // stay at `band`. `out` holds float distances until step 2 signs them.
  const float fband = float(band);
  for (size_t n = 0; n < nx * ny * nz; ++n) std::memcpy(out + 4 * n, &fband, 4);
  const SurfaceMesh& sm = impl_->sm;
  size_t evaluations = 0;
  for (auto f : faces(sm)) {
    std::array<const Point*, 3> v;
    size_t nv = 0;
    for (auto vd : CGAL::vertices_around_face(halfedge(f, sm), sm)) v[nv++] = &sm.point(vd);
    size_t r0[3], r1[3];
    bool empty = false;
    for (int a = 0; a < 3; ++a) {
      const double lo = std::min({(*v[0])[a], (*v[1])[a], (*v[2])[a]});
      const double hi = std::max({(*v[0])[a], (*v[1])[a], (*v[2])[a]});
      const double i0 = std::ceil((lo - band - g.origin[size_t(a)]) / g.spacing[size_t(a)]);
      const double i1 = std::floor((hi + band - g.origin[size_t(a)]) / g.spacing[size_t(a)]);
      const double last = double(g.dims[size_t(a)]) - 1;
      if (i1 < 0 || i0 > last || i1 < i0) empty = true;
      r0[a] = size_t(std::max(0.0, i0));
      r1[a] = size_t(std::min(last, i1));
    }
    if (empty) continue;
    const Vec3 a = {(*v[0])[0], (*v[0])[1], (*v[0])[2]}, b = {(*v[1])[0], (*v[1])[1], (*v[1])[2]},
               c = {(*v[2])[0], (*v[2])[1], (*v[2])[2]};
    for (size_t k = r0[2]; k <= r1[2]; ++k)
      for (size_t j = r0[1]; j <= r1[1]; ++j)
        for (size_t i = r0[0]; i <= r1[0]; ++i) {
          const Vec3 p = {g.origin[0] + double(i) * g.spacing[0], g.origin[1] + double(j) * g.spacing[1],
                          g.origin[2] + double(k) * g.spacing[2]};
          const double d = std::sqrt(squared_distance_to_triangle(p, a, b, c));
          ++evaluations;
          uint8_t* cell = out + 4 * (i + nx * (j + ny * k));
          float cur;
          std::memcpy(&cur, cell, 4);
          if (d < double(cur)) {
            const float fd = float(d);
            std::memcpy(cell, &fd, 4);
          }
        }
  }

  // 2. Signs. Grid points outside the bounding box are outside. Two
  // neighbours p, q at distance h with d(p) + d(q) > h cannot have the
  // surface between them (a crossing point x would give d(p) + d(q) <=
  // |p-x| + |x-q| = h), so they are on the same side: a point takes the side
  // of its -x, -y or -z neighbour when that holds, and only points near the
  // surface need the (costly) ray-shooting inside test. Points off the band
  // have d > band >= h. Distances are floats (clamped: lower bounds); the
  // margin covers their rounding.
  const std::array<double, 3> blo = impl_->lo, bhi = impl_->hi;
  std::array<double, 3> step;
  for (int a = 0; a < 3; ++a) step[size_t(a)] = std::fabs(g.spacing[size_t(a)]) * (1 + 1e-6);
  size_t sq = 0;
  auto value_at = [out](size_t index) {
    float v;
    std::memcpy(&v, out + 4 * index, 4);
    return v;
  };
  const float outside_zero = -std::numeric_limits<float>::denorm_min();  // v < 0 even at d = 0
  std::vector<float> row(nx);
  for (size_t k = 0; k < nz; ++k) {
    for (size_t j = 0; j < ny; ++j) {
      const size_t row_start = nx * (j + ny * k);
      for (size_t i = 0; i < nx; ++i) {
        const Point p(g.origin[0] + double(i) * g.spacing[0], g.origin[1] + double(j) * g.spacing[1],
                      g.origin[2] + double(k) * g.spacing[2]);
        const double d = value_at(row_start + i);  // unsigned, from step 1
        bool inside;
        float q;
        if (p.x() < blo[0] || p.x() > bhi[0] || p.y() < blo[1] || p.y() > bhi[1] || p.z() < blo[2] || p.z() > bhi[2]) {
          inside = false;  // outside the bounding box
        } else if (i > 0 && std::fabs(q = row[i - 1]) + d > step[0]) {
          inside = q >= 0;
        } else if (j > 0 && std::fabs(q = value_at(row_start + i - nx)) + d > step[1]) {
          inside = q >= 0;
        } else if (k > 0 && std::fabs(q = value_at(row_start + i - nx * ny)) + d > step[2]) {
          inside = q >= 0;
        } else {
          ++sq;
          inside = side(p) != CGAL::ON_UNBOUNDED_SIDE;  // on the surface counts as inside (v = 0)
        }
        const float a = float(d);
        row[i] = inside ? a : std::min(-a, outside_zero);
      }
      std::memcpy(out + 4 * row_start, row.data(), 4 * nx);
    }
  }
  if (stats) {
    stats->points = nx * ny * nz;
    stats->distance_evaluations = evaluations;
    stats->side_queries = sq;
    stats->band = band;
  }
}

double ClosedMesh::hausdorff_to(const Mesh& other) const {
  std::vector<Point> points;
  points.reserve(other.vertex_count());
  for (size_t i = 0; i < other.vertex_count(); ++i) {
    points.emplace_back(other.positions[3 * i], other.positions[3 * i + 1], other.positions[3 * i + 2]);
  }
  std::vector<Triangle> tris(other.triangle_count());
  for (size_t t = 0; t < tris.size(); ++t)
    for (int e = 0; e < 3; ++e) tris[t][size_t(e)] = other.triangles[3 * t + size_t(e)];
  SurfaceMesh sm;
  const Topology t = check_topology(points.size(), tris);
  if (t.boundary_edges || t.nonmanifold_edges || t.misoriented_edges || t.nonmanifold_vertices) {
    PMP::orient_polygon_soup(points, tris);  // not expected of a decoded surface (§11.6), but be safe
  }
  PMP::polygon_soup_to_polygon_mesh(points, tris, sm);
  if (sm.is_empty() || impl_->sm.is_empty()) return std::numeric_limits<double>::infinity();
  // Samples: every vertex, plus a random point per two triangles (at least
  // 10k, at most 250k) on each side: a few seconds for 100k triangles.
  auto samples = [](size_t faces) { return std::clamp<size_t>(faces / 2, 10000, 250000); };
  const double ab = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
      impl_->sm, sm,
      CGAL::parameters::number_of_points_on_faces(samples(impl_->sm.number_of_faces())).random_seed(1).do_sample_edges(false));
  const double ba = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
      sm, impl_->sm,
      CGAL::parameters::number_of_points_on_faces(samples(sm.number_of_faces())).random_seed(2).do_sample_edges(false));
  return std::max(ab, ba);
}

}  // namespace isc::convert::detail

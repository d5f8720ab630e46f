// CGAL side of `isc validate --topology` and of --reorient (topology_check.h).
// Epick kernel: exact predicates (collinear, ray shooting in
// orient_to_bound_a_volume / does_bound_a_volume) on the float positions.
#include "validate/topology_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

// `isc validate --topology` checks several meshes at once, one per thread.
// CGAL allows that (different objects in different threads) only when it is
// built for threads: without CGAL_HAS_THREADS it may keep state in plain
// static variables.
#ifndef CGAL_HAS_THREADS
#error "CGAL_HAS_THREADS is not defined: check_topology runs on several threads at once"
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <numeric>
#include <optional>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include "codec/codelist.h"
#include "isc/error.h"

namespace isc::convert {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using VertexIndex = SurfaceMesh::Vertex_index;
using FaceIndex = SurfaceMesh::Face_index;
using Polygon = std::array<size_t, 3>;

uint64_t edge_key(uint64_t a, uint64_t b) { return a < b ? (a << 32 | b) : (b << 32 | a); }

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::vector<Point> points_of(const Mesh& mesh) {
  std::vector<Point> pts;
  pts.reserve(mesh.vertex_count());
  for (size_t i = 0; i < mesh.vertex_count(); ++i)
    pts.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
  return pts;
}

bool valid_face(const Mesh& mesh, size_t f) {
  const uint32_t* t = &mesh.triangles[3 * f];
  const size_t n = mesh.vertex_count();
  return t[0] < n && t[1] < n && t[2] < n && t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

// +1 when (a, b, c) is a rotation of (x, y, z), -1 when of (x, z, y), 0 otherwise.
int cyclic_sign(const Polygon& p, const uint32_t* t) {
  for (int r = 0; r < 3; ++r) {
    if (p[size_t(r)] != t[0]) continue;
    if (p[size_t((r + 1) % 3)] == t[1] && p[size_t((r + 2) % 3)] == t[2]) return 1;
    if (p[size_t((r + 1) % 3)] == t[2] && p[size_t((r + 2) % 3)] == t[1]) return -1;
  }
  return 0;
}

// Vertices where the polygons around them form two or more fans (joined when
// they share an edge at the vertex). (other vertex, polygon) pairs are sorted
// per vertex: O(d log d) for a vertex of d polygons.
size_t count_nonmanifold_vertices(size_t nv, const std::vector<Polygon>& polys) {
  std::vector<uint32_t> start(nv + 1, 0);
  for (const Polygon& p : polys)
    for (size_t v : p) ++start[v + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> incident(start[nv]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < polys.size(); ++i)
    for (size_t v : polys[i]) incident[fill[v]++] = uint32_t(i);
  size_t count = 0;
  std::vector<uint32_t> local;
  std::vector<std::pair<size_t, uint32_t>> spokes;
  for (size_t v = 0; v < nv; ++v) {
    const uint32_t b = start[v], d = start[v + 1] - start[v];
    if (d < 2) continue;
    local.resize(d);
    std::iota(local.begin(), local.end(), 0u);
    auto find = [&](uint32_t x) {
      while (local[x] != x) x = local[x] = local[local[x]];
      return x;
    };
    spokes.clear();
    for (uint32_t i = 0; i < d; ++i)
      for (size_t w : polys[incident[b + i]])
        if (w != v) spokes.emplace_back(w, i);
    std::sort(spokes.begin(), spokes.end());
    for (size_t i = 1; i < spokes.size(); ++i) {
      if (spokes[i].first != spokes[i - 1].first) continue;
      const uint32_t x = find(spokes[i].second), y = find(spokes[i - 1].second);
      if (x != y) local[std::max(x, y)] = std::min(x, y);
    }
    uint32_t fans = 0;
    for (uint32_t i = 0; i < d; ++i) fans += find(i) == i;
    count += fans > 1;
  }
  return count;
}

// Every directed edge once (so every edge in at most two polygons, used once
// in each direction) and one fan per vertex: an oriented 2-manifold soup.
bool soup_is_oriented_manifold(size_t nv, const std::vector<Polygon>& polys) {
  std::unordered_set<uint64_t> directed;
  directed.reserve(3 * polys.size());
  for (const Polygon& p : polys)
    for (int e = 0; e < 3; ++e)
      if (!directed.insert(uint64_t(p[size_t(e)]) << 32 | p[size_t((e + 1) % 3)]).second) return false;
  return count_nonmanifold_vertices(nv, polys) == 0;
}

// Adds an oriented 2-manifold soup to `sm` (vertices vmap[i]) with
// CGAL::Euler::add_faces, linear in its size (add_face one by one searches
// around each vertex: quadratic at a vertex of high degree). Returns the face
// of every polygon, or an empty vector when the soup is not such a soup.
// `checked`: the caller knows the soup is one (skips the test).
std::vector<FaceIndex> add_polygons(SurfaceMesh& sm, const std::vector<VertexIndex>& vmap, const std::vector<Polygon>& polys,
                                    bool checked = false) {
  if (polys.empty() || (!checked && !soup_is_oriented_manifold(vmap.size(), polys))) return {};
  const size_t first = sm.number_of_faces();
  std::vector<std::array<VertexIndex, 3>> faces(polys.size());
  for (size_t p = 0; p < polys.size(); ++p)
    faces[p] = {vmap[polys[p][0]], vmap[polys[p][1]], vmap[polys[p][2]]};
  CGAL::Euler::add_faces(faces, sm);
  if (sm.number_of_faces() != first + polys.size()) return {};
  std::vector<FaceIndex> out(polys.size());
  for (size_t p = 0; p < polys.size(); ++p) {
    out[p] = FaceIndex(SurfaceMesh::size_type(first + p));
    // Faces are appended in order; check it (vertex cycle = the polygon's).
    std::array<VertexIndex, 3> cycle;
    size_t k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(out[p]), sm)) {
      if (k == 3) return {};
      cycle[k++] = v;
    }
    bool same = false;
    for (int r = 0; r < 3 && !same; ++r)
      same = cycle[size_t(r)] == faces[p][0] && cycle[size_t((r + 1) % 3)] == faces[p][1] && cycle[size_t((r + 2) % 3)] == faces[p][2];
    if (k != 3 || !same) return {};
  }
  return out;
}

// Records how orient_polygon_soup duplicates points (the visitor is copied,
// so it holds a pointer).
struct DuplicationVisitor : PMP::Default_orientation_visitor {
  std::vector<size_t>* original = nullptr;  // point index -> original point index
  void duplicated_vertex(std::size_t old_id, std::size_t new_id) {
    if (original->size() <= new_id) original->resize(new_id + 1, size_t(-1));
    (*original)[new_id] = old_id < original->size() && (*original)[old_id] != size_t(-1) ? (*original)[old_id] : old_id;
  }
};

// The orientation that CGAL derives for every face, compared with `mesh`'s.
struct Derived {
  std::vector<int8_t> sign;      // per face: +1 same as the mesh, -1 reversed, 0 not oriented (degenerate)
  std::vector<uint8_t> closed;   // per face: oriented by orient_to_bound_a_volume (else: majority sign)
  bool absolute = false;         // every component is closed
  std::vector<uint32_t> component;  // per face: component of the oriented mesh (faces with sign 0: -1)
  size_t components = 0, closed_components = 0;
  std::vector<uint8_t> component_closed;
  bool no_duplication = true;
};

// Throws the mesh's orientation away (with `scramble`, every face whose hash
// is odd is reversed first), orients the soup with orient_polygon_soup, then
// the closed components with orient_to_bound_a_volume; open components keep
// the sign of the majority of their faces relative to `mesh`.
Derived derive_orientation(const Mesh& mesh, bool scramble, bool closed_only_when_all_closed) {
  const size_t nf = mesh.triangle_count();
  Derived d;
  d.sign.assign(nf, 0);
  d.closed.assign(nf, 0);
  d.component.assign(nf, uint32_t(-1));

  std::vector<Point> points = points_of(mesh);
  const size_t n0 = points.size();
  std::vector<Polygon> polygons;
  std::vector<size_t> face_of;  // polygon -> face of mesh
  polygons.reserve(nf);
  for (size_t f = 0; f < nf; ++f) {
    if (!valid_face(mesh, f)) continue;
    const uint32_t* t = &mesh.triangles[3 * f];
    uint64_t h = (f + 1) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    if (scramble && (h & 1)) polygons.push_back({t[0], t[2], t[1]});
    else polygons.push_back({t[0], t[1], t[2]});
    face_of.push_back(f);
  }
  if (polygons.empty()) return d;

  std::vector<size_t> original(n0);
  std::iota(original.begin(), original.end(), size_t(0));
  DuplicationVisitor visitor;
  visitor.original = &original;
  d.no_duplication = PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(visitor));
  if (original.size() < points.size()) original.resize(points.size(), size_t(-1));
  for (size_t i = n0; i < points.size(); ++i)
    if (original[i] == size_t(-1)) original[i] = i;  // cannot happen; keeps the index valid

  // The oriented soup as a Surface_mesh (after orient_polygon_soup it is a
  // combinatorial manifold; a face that still cannot be added stays unoriented).
  SurfaceMesh sm;
  sm.reserve(points.size(), 3 * polygons.size() / 2, polygons.size());
  std::vector<VertexIndex> vmap(points.size());
  for (size_t i = 0; i < points.size(); ++i) vmap[i] = sm.add_vertex(points[i]);
  std::vector<FaceIndex> poly_face = add_polygons(sm, vmap, polygons);
  const bool poly_face_fallback = poly_face.empty();
  if (poly_face_fallback) {  // not a manifold after orient_polygon_soup (degenerate input): one by one
    sm.clear();
    sm.reserve(points.size(), 3 * polygons.size() / 2, polygons.size());
    for (size_t i = 0; i < points.size(); ++i) vmap[i] = sm.add_vertex(points[i]);
    poly_face.resize(polygons.size());
    for (size_t p = 0; p < polygons.size(); ++p)
      poly_face[p] = sm.add_face(vmap[polygons[p][0]], vmap[polygons[p][1]], vmap[polygons[p][2]]);
  }
  auto orig_polygon = [&](const Polygon& p) {
    return Polygon{original[p[0]], original[p[1]], original[p[2]]};
  };

  // Components of the oriented mesh (faces joined across manifold edges).
  UnionFind uf(polygons.size());
  {
    std::vector<size_t> poly_of_face(sm.number_of_faces(), size_t(-1));
    for (size_t p = 0; p < polygons.size(); ++p)
      if (poly_face[p] != SurfaceMesh::null_face()) poly_of_face[size_t(poly_face[p])] = p;
    for (auto h : sm.halfedges()) {
      const FaceIndex f = sm.face(h), g = sm.face(sm.opposite(h));
      if (f != SurfaceMesh::null_face() && g != SurfaceMesh::null_face())
        uf.unite(uint32_t(poly_of_face[size_t(f)]), uint32_t(poly_of_face[size_t(g)]));
    }
  }
  std::vector<uint32_t> comp_of_root(polygons.size(), uint32_t(-1));
  std::vector<uint32_t> comp(polygons.size(), uint32_t(-1));
  for (size_t p = 0; p < polygons.size(); ++p) {
    if (poly_face[p] == SurfaceMesh::null_face()) continue;
    const uint32_t r = uf.find(uint32_t(p));
    if (comp_of_root[r] == uint32_t(-1)) comp_of_root[r] = uint32_t(d.components++);
    comp[p] = comp_of_root[r];
  }
  d.component_closed.assign(d.components, 1);
  for (size_t p = 0; p < polygons.size(); ++p) {
    if (poly_face[p] == SurfaceMesh::null_face()) continue;
    for (auto h : CGAL::halfedges_around_face(sm.halfedge(poly_face[p]), sm))
      if (sm.is_border(sm.opposite(h))) d.component_closed[comp[p]] = 0;
  }
  for (uint8_t c : d.component_closed) d.closed_components += c;
  d.absolute = d.closed_components == d.components;
  std::vector<uint8_t> outward(d.components, 0);  // oriented by orient_to_bound_a_volume
  for (size_t c = 0; c < d.components; ++c)
    outward[c] = d.component_closed[c] && (d.absolute || !closed_only_when_all_closed);
  const bool any_outward = std::find(outward.begin(), outward.end(), 1) != outward.end();

  // Closed components: a mesh of their own, oriented to bound a volume.
  std::vector<Polygon> final_polygon = polygons;  // original point indices after this step
  for (Polygon& p : final_polygon) p = orig_polygon(p);
  if (any_outward) {
    SurfaceMesh closed;
    std::vector<VertexIndex> cmap(points.size(), SurfaceMesh::null_vertex());
    std::vector<Polygon> sub;
    std::vector<size_t> sub_polygon;
    for (size_t p = 0; p < polygons.size(); ++p) {
      if (comp[p] == uint32_t(-1) || !outward[comp[p]]) continue;
      for (size_t v : polygons[p])
        if (cmap[v] == SurfaceMesh::null_vertex()) cmap[v] = closed.add_vertex(points[v]);
      sub.push_back(polygons[p]);
      sub_polygon.push_back(p);
    }
    // Whole components of a manifold mesh: a manifold mesh again.
    std::vector<FaceIndex> sub_face = add_polygons(closed, cmap, sub, /*checked=*/!poly_face_fallback);
    if (sub_face.empty()) {
      sub_face.resize(sub.size());
      for (size_t i = 0; i < sub.size(); ++i)
        sub_face[i] = closed.add_face(cmap[sub[i][0]], cmap[sub[i][1]], cmap[sub[i][2]]);
    }
    std::vector<std::pair<FaceIndex, size_t>> faces;
    for (size_t i = 0; i < sub.size(); ++i) faces.emplace_back(sub_face[i], sub_polygon[i]);
    std::vector<size_t> point_of(closed.number_of_vertices());
    for (size_t i = 0; i < points.size(); ++i)
      if (cmap[i] != SurfaceMesh::null_vertex()) point_of[size_t(cmap[i])] = i;
    PMP::orient_to_bound_a_volume(closed);
    for (const auto& [f, p] : faces) {
      Polygon q{};
      size_t k = 0;
      for (auto v : CGAL::vertices_around_face(closed.halfedge(f), closed)) q[k++] = original[point_of[size_t(v)]];
      final_polygon[p] = q;
    }
  }

  // Compare with the mesh; open components take their majority sign.
  std::vector<long long> balance(d.components, 0);
  for (size_t p = 0; p < polygons.size(); ++p) {
    const size_t f = face_of[p];
    if (comp[p] == uint32_t(-1)) continue;
    const int s = cyclic_sign(final_polygon[p], &mesh.triangles[3 * f]);
    d.sign[f] = int8_t(s);
    d.component[f] = comp[p];
    d.closed[f] = outward[comp[p]];
    balance[comp[p]] += s;
  }
  for (size_t f = 0; f < nf; ++f) {
    if (d.sign[f] == 0 || d.closed[f]) continue;
    if (balance[d.component[f]] < 0) d.sign[f] = int8_t(-d.sign[f]);
  }
  return d;
}

OrientationCheck orientation_from(const Derived& d, const Mesh& mesh) {
  OrientationCheck o;
  o.soup_oriented_without_duplication = d.no_duplication;
  o.absolute = d.absolute && d.components > 0;
  o.components = d.components;
  o.closed_components = d.closed_components;
  for (size_t f = 0; f < mesh.triangle_count(); ++f) {
    if (d.sign[f] == 0) continue;
    ++o.faces;
    o.evaluated = true;
    if (d.closed[f]) {
      ++o.outward_faces;
      (d.sign[f] > 0 ? o.outward_agree : o.outward_disagree)++;
    } else {
      ++o.up_to_sign_faces;
      (d.sign[f] > 0 ? o.up_to_sign_agree : o.up_to_sign_disagree)++;
    }
  }
  return o;
}

}  // namespace

OrientationCheck check_orientation(const Mesh& mesh) {
  return orientation_from(derive_orientation(mesh, /*scramble=*/true, /*closed_only_when_all_closed=*/true), mesh);
}

ReorientResult reorient_mesh(Mesh* mesh) {
  ReorientResult r;
  const Derived d = derive_orientation(*mesh, /*scramble=*/false, /*closed_only_when_all_closed=*/false);
  for (size_t f = 0; f < mesh->triangle_count(); ++f) {
    if (d.sign[f] >= 0) continue;
    std::swap(mesh->triangles[3 * f + 1], mesh->triangles[3 * f + 2]);
    ++r.reversed;
  }
  r.closed_components = d.closed_components;
  r.open_components = d.components - d.closed_components;
  if (!d.no_duplication)
    r.notices.push_back("reorient: the mesh has non-manifold edges or vertices, or is not orientable; CGAL "
                        "oriented it as if those points were split");
  if (r.open_components)
    r.notices.push_back("reorient: " + std::to_string(r.open_components) +
                        " open component(s) keep the orientation of the majority of their triangles (an open "
                        "surface has no outside)");
  return r;
}

namespace {

struct TriKey {
  uint32_t a, b, c;
  bool operator==(const TriKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct TriKeyHash {
  size_t operator()(const TriKey& k) const {
    uint64_t h = (uint64_t(k.a) << 32 | k.b) * 0x9E3779B97F4A7C15ull ^ (uint64_t(k.c) * 0xC2B2AE3D27D4EB4Full);
    return size_t(h ^ (h >> 29));
  }
};
struct EdgeUse {
  uint32_t count = 0;
  int32_t balance = 0;      // +1 per use as (lo, hi), -1 per use as (hi, lo)
  uint32_t first_face = 0;  // a face of the edge
};

}  // namespace

TopologyReport check_topology(const Mesh& mesh, const TopologyOptions& options) {
  TopologyReport r;
  const size_t nv = mesh.vertex_count(), nf = mesh.triangle_count();
  r.vertices = nv;
  r.faces = nf;
  if (!options.on_grid_boundary.empty() && options.on_grid_boundary.size() != nv) {
    throw Error(ErrorCode::InvalidArgument, "check_topology: " + std::to_string(options.on_grid_boundary.size()) +
                                                " boundary flags for " + std::to_string(nv) + " vertices");
  }
  auto on_boundary = [&](size_t v) { return !options.on_grid_boundary.empty() && options.on_grid_boundary[v] != 0; };
  const std::vector<Point> pts = points_of(mesh);
  std::vector<uint8_t> finite(nv, 1);
  for (size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(mesh.positions[3 * v + size_t(k)])) finite[v] = 0;
    r.nonfinite_vertices += !finite[v];
  }
  // The orientation post-processing reads only `mesh`: with options.parallel
  // it runs beside the checks below (joined before any return or throw).
  const bool orient = options.orientation && r.nonfinite_vertices == 0;
  std::optional<OrientationCheck> orientation;
  std::exception_ptr orientation_error;
  std::thread orienter;
  if (orient && options.parallel) {
    try {
      orienter = std::thread([&] {
        try {
          orientation = check_orientation(mesh);
        } catch (...) {
          orientation_error = std::current_exception();
        }
      });
    } catch (const std::system_error&) {
      // no thread: done below on this one
    }
  }
  struct Join {
    std::thread& t;
    ~Join() {
      if (t.joinable()) t.join();
    }
  } join{orienter};

  // Faces: index range, degeneracy (by index, by area), duplicates.
  std::vector<uint8_t> usable(nf, 0);
  std::unordered_set<TriKey, TriKeyHash> seen;
  seen.reserve(nf);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* t = &mesh.triangles[3 * f];
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
      ++r.index_out_of_range;
      continue;
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++r.repeated_index_faces;
      continue;
    }
    if (finite[t[0]] && finite[t[1]] && finite[t[2]] && CGAL::collinear(pts[t[0]], pts[t[1]], pts[t[2]]))
      ++r.zero_area_faces;
    std::array<uint32_t, 3> s{t[0], t[1], t[2]};
    std::sort(s.begin(), s.end());
    if (!seen.insert(TriKey{s[0], s[1], s[2]}).second) ++r.duplicate_faces;
    usable[f] = 1;
  }
  if (r.index_out_of_range) return r;

  // Edges: border, non-manifold, orientation; face components across edges.
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(nf * 2);
  UnionFind faces_uf(nf);
  std::vector<uint8_t> used(nv, 0);
  for (size_t f = 0; f < nf; ++f) {
    if (!usable[f]) continue;
    const uint32_t* t = &mesh.triangles[3 * f];
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      used[a] = 1;
      EdgeUse& u = edges[edge_key(a, b)];
      if (u.count == 0) u.first_face = uint32_t(f);
      else faces_uf.unite(u.first_face, uint32_t(f));
      ++u.count;
      u.balance += a < b ? 1 : -1;
    }
  }
  r.edges = edges.size();
  for (size_t v = 0; v < nv; ++v) r.isolated_vertices += !used[v];
  for (const auto& [key, u] : edges) {
    if (u.count == 1) {
      ++r.border_edges;
      if (on_boundary(key >> 32) && on_boundary(key & 0xffffffffu)) ++r.border_edges_on_grid_boundary;
    } else if (u.count > 2) {
      ++r.nonmanifold_edges;
    } else if (u.balance != 0) {
      ++r.inconsistent_edges;
    }
  }

  // Vertex manifoldness, then CGAL's view: the faces as a Surface_mesh
  // (Euler::add_faces on a manifold, oriented soup; is_valid_polygon_mesh).
  std::vector<Polygon> polys;
  polys.reserve(nf);
  for (size_t f = 0; f < nf; ++f)
    if (usable[f]) polys.push_back({mesh.triangles[3 * f], mesh.triangles[3 * f + 1], mesh.triangles[3 * f + 2]});
  r.nonmanifold_vertices = count_nonmanifold_vertices(nv, polys);
  SurfaceMesh sm;
  if (r.manifold() && r.consistently_oriented() && r.duplicate_faces == 0 && !polys.empty()) {
    sm.reserve(nv, 3 * nf / 2, nf);
    std::vector<VertexIndex> vmap(nv);
    for (size_t v = 0; v < nv; ++v) vmap[v] = sm.add_vertex(pts[v]);
    // Our checks found it manifold and oriented; CGAL's is_valid_polygon_mesh confirms.
    r.polygon_mesh = !add_polygons(sm, vmap, polys, /*checked=*/true).empty() && CGAL::is_valid_polygon_mesh(sm);
  }

  // Components.
  std::vector<uint32_t> comp(nf, uint32_t(-1));
  std::vector<uint32_t> comp_of_root(nf, uint32_t(-1));
  size_t ncomp = 0;
  for (size_t f = 0; f < nf; ++f) {
    if (!usable[f]) continue;
    const uint32_t root = faces_uf.find(uint32_t(f));
    if (comp_of_root[root] == uint32_t(-1)) comp_of_root[root] = uint32_t(ncomp++);
    comp[f] = comp_of_root[root];
  }
  std::vector<ComponentTopology> cs(ncomp);
  std::vector<uint64_t> comp_vertex;
  comp_vertex.reserve(3 * nf);
  for (size_t f = 0; f < nf; ++f) {
    if (!usable[f]) continue;
    ++cs[comp[f]].faces;
    for (int k = 0; k < 3; ++k) comp_vertex.push_back(uint64_t(comp[f]) << 32 | mesh.triangles[3 * f + size_t(k)]);
  }
  std::sort(comp_vertex.begin(), comp_vertex.end());
  comp_vertex.erase(std::unique(comp_vertex.begin(), comp_vertex.end()), comp_vertex.end());
  for (uint64_t cv : comp_vertex) ++cs[cv >> 32].vertices;
  // Border loops: components of the graph of border edges (a manifold vertex
  // has zero or two border edges).
  UnionFind border_uf(nv);
  std::vector<uint32_t> border_comp_of_vertex(nv, uint32_t(-1));
  for (const auto& [key, u] : edges) {
    ComponentTopology& c = cs[comp[u.first_face]];
    ++c.edges;
    if (u.count == 1) {
      border_uf.unite(uint32_t(key >> 32), uint32_t(key & 0xffffffffu));
      border_comp_of_vertex[key >> 32] = comp[u.first_face];
      border_comp_of_vertex[key & 0xffffffffu] = comp[u.first_face];
    }
  }
  for (size_t v = 0; v < nv; ++v)
    if (border_comp_of_vertex[v] != uint32_t(-1) && border_uf.find(uint32_t(v)) == v) ++cs[border_comp_of_vertex[v]].border_loops;
  const bool oriented_manifold = r.manifold() && r.consistently_oriented() && r.duplicate_faces == 0;
  for (ComponentTopology& c : cs) {
    c.closed = c.border_loops == 0;
    c.euler = (long long)c.vertices - (long long)c.edges + (long long)c.faces;
    const long long twice_genus = 2 - c.euler - (long long)c.border_loops;
    if (oriented_manifold && twice_genus >= 0 && twice_genus % 2 == 0) c.genus = twice_genus / 2;
  }

  // Bounds a volume (in the given orientation), when every component is
  // closed: a closed component inside a region bounded by an open one (a
  // surface that ends on the volume boundary) nests in a way CGAL cannot see.
  const bool all_finite = r.nonfinite_vertices == 0;
  const bool all_closed = std::all_of(cs.begin(), cs.end(), [](const ComponentTopology& c) { return c.closed; });
  if (!r.polygon_mesh) {
    r.bounds_volume_note = "not evaluated: the mesh is not a consistently oriented 2-manifold";
  } else if (!all_finite) {
    r.bounds_volume_note = "not evaluated: non-finite vertex positions";
  } else if (!all_closed) {
    r.bounds_volume_note = "not evaluated: the mesh has open components (ending on the volume boundary; encode with --close to close them)";
  } else {
    sm.collect_garbage();
    r.bounds_volume = PMP::does_bound_a_volume(sm);  // isolated vertices do not matter
  }

  std::stable_sort(cs.begin(), cs.end(), [](const ComponentTopology& a, const ComponentTopology& b) { return a.faces > b.faces; });
  r.components = std::move(cs);
  if (orienter.joinable()) {
    orienter.join();
    if (orientation_error) std::rethrow_exception(orientation_error);
    r.orientation = std::move(orientation);
  } else if (orient) {
    r.orientation = check_orientation(mesh);
  }
  return r;
}

std::vector<uint8_t> grid_boundary_vertices(const File& file, size_t index) {
  if (index >= file.surfaces.size())
    throw Error(ErrorCode::InvalidArgument, "grid_boundary_vertices: surface " + std::to_string(index) + " does not exist");
  const std::string name = (file.name.empty() ? std::string("<memory>") : file.name) + ": surface " + std::to_string(index);
  const detail::CodeList list = detail::decode_code_list(file.grid, file.surfaces[index], name);
  const auto& dims = file.grid.dims;
  std::vector<uint8_t> flags;
  flags.reserve(file.surfaces[index].edge_count);
  for (size_t i = 0; i < list.points.size(); ++i) {
    const auto& p = list.points[i];
    for (int a = 0; a < 3; ++a) {
      if (!(list.symbols[i] >> a & 1)) continue;  // §10.2: bit a = edge along axis a crossed
      bool boundary = false;
      for (int b = 0; b < 3; ++b)
        if (b != a && (p[size_t(b)] == 0 || p[size_t(b)] + 1 == dims[size_t(b)])) boundary = true;
      flags.push_back(boundary);
    }
  }
  return flags;
}

}  // namespace isc::convert

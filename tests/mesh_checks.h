// Topology checks shared by the tests: closed / manifold / oriented meshes.
#ifndef ISC_TESTS_MESH_CHECKS_H
#define ISC_TESTS_MESH_CHECKS_H

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "isc/isc.h"

namespace isc::test {

struct TopologyReport {
  std::string problem;               // empty when all checks pass
  size_t boundary_edges = 0;         // edges used by one triangle only
  size_t components = 0;             // connected components (by shared vertices)
  int64_t euler = 0;                 // V - E + F
};

// Checks: no degenerate triangle (repeated index), every directed edge used at
// most once (consistent orientation, no edge shared by > 2 triangles), every
// vertex used, every vertex's fan is one disk or one half-disk. Edges with one
// triangle are allowed only when `on_boundary(a, b)` is true for them.
template <class OnBoundary>
TopologyReport check_topology(const Mesh& m, OnBoundary on_boundary) {
  TopologyReport r;
  const size_t V = m.vertex_count(), F = m.triangle_count();
  std::unordered_map<uint64_t, uint32_t> directed;  // (a,b) -> count
  directed.reserve(F * 3 * 2);
  auto key = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
  std::vector<uint8_t> used(V, 0);
  for (size_t t = 0; t < F; ++t) {
    uint32_t v[3] = {m.triangles[3 * t], m.triangles[3 * t + 1], m.triangles[3 * t + 2]};
    for (uint32_t x : v)
      if (x >= V) { r.problem = "triangle " + std::to_string(t) + " has index out of range"; return r; }
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) { r.problem = "degenerate triangle " + std::to_string(t); return r; }
    for (int e = 0; e < 3; ++e) {
      uint32_t a = v[e], b = v[(e + 1) % 3];
      if (++directed[key(a, b)] > 1) {
        r.problem = "directed edge " + std::to_string(a) + "->" + std::to_string(b) +
                    " used twice: inconsistent orientation or non-manifold edge";
        return r;
      }
      used[a] = 1;
    }
  }
  for (size_t v = 0; v < V; ++v)
    if (!used[v]) { r.problem = "vertex " + std::to_string(v) + " is used by no triangle"; return r; }
  size_t undirected = 0;
  for (const auto& [k, c] : directed) {
    uint32_t a = uint32_t(k >> 32), b = uint32_t(k);
    bool has_rev = directed.count(key(b, a)) > 0;
    if (!has_rev) {
      ++r.boundary_edges;
      ++undirected;
      if (!on_boundary(a, b)) {
        r.problem = "open edge " + std::to_string(a) + "-" + std::to_string(b) + " away from the volume boundary";
        return r;
      }
    } else if (a < b) {
      ++undirected;
    }
  }
  // Vertex fans: around each vertex, the triangles' opposite edges (b->c) must
  // chain into a single cycle or a single path.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> fan(V);
  for (size_t t = 0; t < F; ++t)
    for (int e = 0; e < 3; ++e)
      fan[m.triangles[3 * t + e]].push_back({m.triangles[3 * t + (e + 1) % 3], m.triangles[3 * t + (e + 2) % 3]});
  for (size_t v = 0; v < V; ++v) {
    std::map<uint32_t, uint32_t> next;
    std::set<uint32_t> has_prev;
    for (auto [b, c] : fan[v]) { next[b] = c; has_prev.insert(c); }
    uint32_t startv = fan[v][0].first;
    for (auto [b, c] : fan[v])
      if (!has_prev.count(b)) { startv = b; break; }
    size_t steps = 0;
    uint32_t x = startv;
    while (next.count(x) && steps <= fan[v].size()) {
      x = next[x];
      ++steps;
      if (x == startv) break;
    }
    if (steps != fan[v].size()) {
      r.problem = "vertex " + std::to_string(v) + " is non-manifold (its triangles form more than one fan)";
      return r;
    }
  }
  // Components by union-find over triangles.
  std::vector<uint32_t> parent(V);
  for (size_t v = 0; v < V; ++v) parent[v] = uint32_t(v);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t t = 0; t < F; ++t) {
    uint32_t a = find(m.triangles[3 * t]), b = find(m.triangles[3 * t + 1]), c = find(m.triangles[3 * t + 2]);
    parent[b] = a;
    parent[find(c)] = find(a);
  }
  for (size_t v = 0; v < V; ++v) r.components += find(uint32_t(v)) == v;
  r.euler = int64_t(V) - int64_t(undirected) + int64_t(F);
  return r;
}

inline TopologyReport check_closed(const Mesh& m) {
  return check_topology(m, [](uint32_t, uint32_t) { return false; });
}

// Signed volume (divergence theorem); positive for outward-facing triangles.
inline double signed_volume(const Mesh& m) {
  double vol = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const float* a = &m.positions[3 * m.triangles[3 * t]];
    const float* b = &m.positions[3 * m.triangles[3 * t + 1]];
    const float* c = &m.positions[3 * m.triangles[3 * t + 2]];
    vol += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
            double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
            double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0])) / 6.0;
  }
  return vol;
}

// A volume of the given type and dims filled by f(i, j, k).
template <class T, class F>
Volume make_volume(uint32_t nx, uint32_t ny, uint32_t nz, VoxelType type, F f) {
  Volume v;
  v.dims = {nx, ny, nz};
  v.type = type;
  v.data.resize(size_t(nx) * ny * nz * sizeof(T));
  T* p = reinterpret_cast<T*>(v.data.data());
  for (uint32_t k = 0; k < nz; ++k)
    for (uint32_t j = 0; j < ny; ++j)
      for (uint32_t i = 0; i < nx; ++i) p[(size_t(k) * ny + j) * nx + i] = T(f(i, j, k));
  v.source = "synthetic";
  return v;
}

}  // namespace isc::test

#endif

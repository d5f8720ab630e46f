// Transcode, step 1: infer the grid of a marching-cubes mesh and classify its
// vertices (see transcode.h).
//
// Spacing: a marching-cubes triangle lies in one cell, so no two vertices of a
// triangle are farther apart than one spacing along any axis, and the distance
// is exactly one spacing when both lie on opposite faces of the cell, which
// happens all over every real surface. The largest coordinate difference
// along a triangle edge is therefore the spacing (to the writer's rounding),
// and both ends of that triangle edge lie on grid lines. The lattice
// origin + k*spacing is then refined by least squares over every coordinate
// that lies on it within the line tolerance (1e-5 of the larger of the extent
// and the largest coordinate magnitude, which absorbs float32 rounding and
// 6-digit printing). Off-grid coordinates (t*spacing away from a line) do not
// disturb this estimate, as they would a histogram of "common values".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "transcode/transcode.h"

namespace isc::convert::detail {
namespace {

const char* kAxis = "xyz";

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string vertex_text(const Big<double>& xyz, size_t v) {
  return "vertex " + std::to_string(v) + " (" + fmt(xyz[3 * v]) + ", " + fmt(xyz[3 * v + 1]) + ", " +
         fmt(xyz[3 * v + 2]) + ")";
}

double ulp32(double x) {
  float f = float(std::fabs(x));
  if (!(f > 0)) f = std::numeric_limits<float>::min();
  return double(std::nextafter(f, std::numeric_limits<float>::infinity())) - double(f);
}

// The first vertex at the same position as each vertex (the same three
// binary64 bit patterns), by open addressing in a table of at least twice as
// many slots as vertices.
Big<uint32_t> weld_groups(const Big<double>& xyz) {
  const size_t V = xyz.size() / 3;
  size_t cap = 16;
  while (cap < 2 * V) cap <<= 1;
  Big<uint32_t> slot(cap, 0);  // vertex + 1, 0 = empty
  Big<uint32_t> group(V);
  for (size_t v = 0; v < V; ++v) {
    const double* x = &xyz[3 * v];
    uint64_t h = 0;
    for (int a = 0; a < 3; ++a) {
      uint64_t b;
      std::memcpy(&b, &x[a], 8);
      h = (h ^ b) * 0x100000001B3ull;
      h ^= h >> 29;
    }
    for (size_t i = size_t(h) & (cap - 1);; i = (i + 1) & (cap - 1)) {
      if (slot[i] == 0) {
        slot[i] = uint32_t(v + 1);
        group[v] = uint32_t(v);
        break;
      }
      const uint32_t w = slot[i] - 1;
      if (std::memcmp(&xyz[3 * size_t(w)], x, 3 * sizeof(double)) == 0) {
        group[v] = w;
        break;
      }
    }
  }
  return group;
}

GridFit fail(GridFit g, std::string why) {
  g.ok = false;
  g.why = std::move(why);
  g.vertices.clear();
  return g;
}

}  // namespace

GridHint grid_hint_of(const isc::Volume& v) {
  GridHint h;
  h.origin = std::array<double, 3>{v.affine.m[0][3], v.affine.m[1][3], v.affine.m[2][3]};
  h.spacing = std::array<double, 3>{v.affine.m[0][0], v.affine.m[1][1], v.affine.m[2][2]};
  h.dims = v.dims;
  return h;
}

GridFit fit_grid(const Big<double>& xyz, const std::vector<uint32_t>& triangles, const GridHint& hint,
                 bool extend) {
  GridFit g;
  const size_t V = xyz.size() / 3, T = triangles.size() / 3;
  if (V == 0 || T == 0) return fail(std::move(g), "the mesh has no triangles");
  for (uint32_t i : triangles)
    if (i >= V) return fail(std::move(g), "a triangle index is out of range");
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}, maxabs = 0;
  for (size_t v = 0; v < V; ++v)
    for (int a = 0; a < 3; ++a) {
      double x = xyz[3 * v + a];
      if (!std::isfinite(x)) return fail(std::move(g), vertex_text(xyz, v) + " is not finite");
      lo[a] = std::min(lo[a], x), hi[a] = std::max(hi[a], x), maxabs = std::max(maxabs, std::fabs(x));
    }
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(extent > 0)) return fail(std::move(g), "all vertices coincide");
  const double tl = 1e-5 * std::max(extent, maxabs);
  g.line_tolerance = tl;

  // Lattice per axis: o + k*s.
  double o[3], s[3];
  for (int a = 0; a < 3; ++a) {
    double best = -1, anchor = 0;
    for (size_t t = 0; t < T; ++t)
      for (int e = 0; e < 3; ++e) {
        double x0 = xyz[3 * size_t(triangles[3 * t + e]) + a], x1 = xyz[3 * size_t(triangles[3 * t + (e + 1) % 3]) + a];
        double d = std::fabs(x1 - x0);
        if (d > best) best = d, anchor = std::min(x0, x1);
      }
    if (hint.spacing) {
      s[a] = (*hint.spacing)[a];
      if (!(s[a] > 0) || !std::isfinite(s[a]))
        return fail(std::move(g), std::string("the given grid spacing along ") + kAxis[a] + " is not positive");
    } else {
      if (best <= tl)
        return fail(std::move(g), std::string("no triangle spans a cell along ") + kAxis[a] +
                                      ": the grid spacing along " + kAxis[a] + " is not determined by the mesh");
      s[a] = best;
    }
    o[a] = hint.origin ? (*hint.origin)[a] : anchor;
    if (!std::isfinite(o[a])) return fail(std::move(g), "the given grid origin is not finite");
    // Refine by least squares over the coordinates on the lattice.
    for (int iter = 0; iter < 3; ++iter) {
      double n = 0, sk = 0, sv = 0, skk = 0, skv = 0;
      for (size_t v = 0; v < V; ++v) {
        double x = xyz[3 * v + a];
        double k = std::nearbyint((x - o[a]) / s[a]);
        if (std::fabs(x - (o[a] + k * s[a])) > tl) continue;
        double dv = x - o[a];  // relative to the current origin, for conditioning
        n += 1, sk += k, sv += dv, skk += k * k, skv += k * dv;
      }
      if (n == 0) break;
      if (!hint.origin && !hint.spacing) {
        double mk = sk / n, mv = sv / n, var = skk - n * mk * mk;
        double ns = var > 0 ? (skv - n * mk * mv) / var : s[a];
        if (ns > 0) s[a] = ns;
        o[a] += mv - s[a] * mk;
      } else if (!hint.spacing) {
        if (skk > 0 && skv / skk > 0) s[a] = skv / skk;
      } else if (!hint.origin) {
        o[a] += (sv - s[a] * sk) / n;
      }
    }
  }

  // Residuals: a vertex on a grid edge has at least two coordinates on grid lines.
  Big<double> idx(3 * V), res(3 * V);
  Big<uint8_t> off(V, 0);  // coordinates off the grid lines (line tolerance)
  double noise = 0;
  for (size_t v = 0; v < V; ++v) {
    double sr[3];
    for (int a = 0; a < 3; ++a) {
      double x = xyz[3 * v + a];
      double f = (x - o[a]) / s[a];
      idx[3 * v + a] = f;
      sr[a] = res[3 * v + a] = std::fabs(x - (o[a] + std::nearbyint(f) * s[a]));
      off[v] = uint8_t(off[v] + (sr[a] > tl));
    }
    std::sort(sr, sr + 3);
    if (off[v] <= 1) noise = std::max(noise, sr[1]);
  }
  g.noise = noise;
  g.point_tolerance = std::min(tl, std::max(4 * noise, 8 * ulp32(maxabs)));
  const double tp = g.point_tolerance;

  // Classify, in lattice indices.
  g.vertices.resize(V);
  const double kMaxIndex = 1e9;
  for (size_t v = 0; v < V; ++v) {
    VertexClass& c = g.vertices[v];
    for (int a = 0; a < 3; ++a)
      if (!(std::fabs(idx[3 * v + a]) < kMaxIndex))
        return fail(std::move(g), vertex_text(xyz, v) + " is too far from the grid");
    if (off[v] >= 2) {  // decided below: an extra vertex of its cell, or no grid-edge mesh
      c.kind = VertexKind::Interior;
      for (int a = 0; a < 3; ++a) c.p[a] = int64_t(std::floor(idx[3 * v + a]));
      continue;
    }
    int a2 = 0;
    for (int a = 1; a < 3; ++a)
      if (res[3 * v + a] > res[3 * v + a2]) a2 = a;
    for (int a = 0; a < 3; ++a) c.p[a] = int64_t(std::nearbyint(idx[3 * v + a]));
    if (res[3 * v + a2] > tp) {
      c.kind = VertexKind::Edge;
      c.axis = uint8_t(a2);
      double f = idx[3 * v + a2];
      c.p[a2] = int64_t(std::floor(f));
      c.t = std::min(std::max(f - double(c.p[a2]), 1e-12), 1 - 1e-12);
    } else {
      c.kind = VertexKind::Point;
    }
  }

  // Extra vertices. MC33-style tables (scikit-image's Lewiner method) add a
  // vertex at the mean of a cell's crossings, whose triangles all lie in that
  // cell. It may fall inside the cell, on a face, or on the line of a cell
  // edge, where it looks like a crossing. A real crossing of an edge is shared
  // by the loops of every cell around the edge, so its star (the vertices of
  // its triangles, with coincident vertices welded) spans two cells across
  // the edge wherever the grid has two. A vertex whose star fits in one cell
  // closure is therefore that cell's extra vertex, unless its edge is one of
  // the four corner edges of the box, which have only the one cell.
  Big<double> smin(idx), smax(idx);
  {
    const Big<uint32_t> group = weld_groups(xyz);
    // The star's box grows by each triangle's box (in lattice indices).
    for (size_t t = 0; t < T; ++t) {
      const uint32_t* tv = &triangles[3 * t];
      double tmin[3], tmax[3];
      for (int a = 0; a < 3; ++a) {
        const double x0 = idx[3 * size_t(tv[0]) + a], x1 = idx[3 * size_t(tv[1]) + a], x2 = idx[3 * size_t(tv[2]) + a];
        tmin[a] = std::min(std::min(x0, x1), x2);
        tmax[a] = std::max(std::max(x0, x1), x2);
      }
      for (int k = 0; k < 3; ++k) {
        const size_t gv = group[tv[k]];
        for (int a = 0; a < 3; ++a) {
          smin[3 * gv + a] = std::min(smin[3 * gv + a], tmin[a]);
          smax[3 * gv + a] = std::max(smax[3 * gv + a], tmax[a]);
        }
      }
    }
    for (size_t v = 0; v < V; ++v)
      if (group[v] != v)
        for (int a = 0; a < 3; ++a) smin[3 * v + a] = smin[3 * size_t(group[v]) + a], smax[3 * v + a] = smax[3 * size_t(group[v]) + a];
  }
  int64_t blo[3], bhi[3];  // the box of the grid lines the vertices touch
  for (int a = 0; a < 3; ++a) {
    blo[a] = int64_t(std::floor((lo[a] - o[a]) / s[a] + tp / s[a]));
    bhi[a] = int64_t(std::ceil((hi[a] - o[a]) / s[a] - tp / s[a]));
  }
  size_t interior = 0;
  for (size_t v = 0; v < V; ++v) {
    VertexClass& c = g.vertices[v];
    if (c.kind == VertexKind::Point) continue;
    int64_t cell[3];
    bool one_cell = true;
    for (int a = 0; a < 3; ++a) {
      const double e = tp / s[a];
      cell[a] = int64_t(std::floor(smin[3 * v + a] + e));
      if (smax[3 * v + a] > double(cell[a]) + 1 + e) one_cell = false;
    }
    if (c.kind == VertexKind::Edge) {
      if (!one_cell) continue;
      bool corner = true;
      for (int a = 0; a < 3; ++a)
        if (a != c.axis && c.p[a] != blo[a] && c.p[a] != bhi[a]) corner = false;
      if (corner) continue;
    } else if (!one_cell) {
      if (off[v] == 3) {  // inside a cell, with triangles beyond it: not a marching-cubes vertex
        return fail(std::move(g), vertex_text(xyz, v) + " lies inside a grid cell but has triangles outside it");
      }
      return fail(std::move(g), vertex_text(xyz, v) + " lies on no grid edge: two of its coordinates are off the grid lines" +
                                    " (spacing " + fmt(s[0]) + ", " + fmt(s[1]) + ", " + fmt(s[2]) + ")");
    }
    c.kind = VertexKind::Interior;
    c.axis = 0;
    c.t = 0;
    for (int a = 0; a < 3; ++a) c.p[a] = cell[a];
    ++interior;
  }
  if (interior > V / 100 + 1)
    return fail(std::move(g), std::to_string(interior) + " of " + std::to_string(V) +
                                  " vertices lie inside grid cells or have all their triangles in one cell, not on grid edges");
  g.interior_vertices = interior;
  int64_t ilo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, ihi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  for (const VertexClass& c : g.vertices)
    for (int a = 0; a < 3; ++a) {
      int64_t top = c.p[a] + ((c.kind == VertexKind::Edge && c.axis == a) || c.kind == VertexKind::Interior ? 1 : 0);
      ilo[a] = std::min(ilo[a], c.p[a]);
      ihi[a] = std::max(ihi[a], top);
    }

  // Grid box: the bounding box of the vertices' edges, plus one layer where a
  // grid-point vertex lies on its face (its edges may leave the box).
  int64_t base[3];
  for (int a = 0; a < 3; ++a) {
    base[a] = hint.origin ? 0 : ilo[a];
    if (hint.origin && ilo[a] < 0)
      return fail(std::move(g), std::string("the mesh extends below the given grid origin along ") + kAxis[a]);
  }
  if (extend && !hint.origin && !hint.dims) {
    // Not where a crossed edge lies in the face: the surface is open there
    // (it reaches the source volume's boundary), and a layer beyond would
    // need crossings the mesh does not have.
    std::array<bool, 6> open{};
    for (const VertexClass& c : g.vertices) {
      for (int a = 0; a < 3; ++a) {
        if (c.kind == VertexKind::Point) {
          if (c.p[a] == ilo[a]) g.extended[2 * a] = true;
          if (c.p[a] == ihi[a]) g.extended[2 * a + 1] = true;
        } else if (c.kind == VertexKind::Edge && c.axis != a) {
          if (c.p[a] == ilo[a]) open[2 * a] = true;
          if (c.p[a] == ihi[a]) open[2 * a + 1] = true;
        }
      }
    }
    for (int side = 0; side < 6; ++side) g.extended[side] = g.extended[side] && !open[side];
    for (int a = 0; a < 3; ++a) {
      if (g.extended[2 * a]) --base[a];
      if (g.extended[2 * a + 1]) ++ihi[a];
    }
  }
  uint64_t total = 1;
  for (int a = 0; a < 3; ++a) {
    int64_t n = ihi[a] - base[a] + 1;
    if (hint.dims) {
      if (n > int64_t((*hint.dims)[a]))
        return fail(std::move(g), std::string("the mesh extends beyond the given grid dims along ") + kAxis[a]);
      n = (*hint.dims)[a];
    }
    if (n < 2) n = 2;
    if (n > 32768)
      return fail(std::move(g), std::string("the inferred grid has ") + std::to_string(n) + " points along " + kAxis[a] +
                                    ", more than the 32768 of spec §9 (spacing " + fmt(s[a]) + ")");
    g.dims[a] = uint32_t(n);
    total *= uint64_t(n);
    g.spacing[a] = s[a];
    g.origin[a] = o[a] + double(base[a]) * s[a];
  }
  if (uint64_t(g.dims[0]) * g.dims[1] > (uint64_t(1) << 25))
    return fail(std::move(g), "the inferred grid has more than 2^25 points per slice (spec §9)");
  if (total > (uint64_t(1) << 30))  // the transcoder holds about 6 bytes per grid point
    return fail(std::move(g), "the grid has " + std::to_string(total) + " points, more than the 2^30 the transcoder handles");
  for (VertexClass& c : g.vertices)
    for (int a = 0; a < 3; ++a) c.p[a] -= base[a];
  g.ok = true;
  return g;
}

}  // namespace isc::convert::detail

// Transcode: per-cell topology of a marching-cubes mesh (see transcode.h).
//
// Each triangle is placed in the cell whose closure holds all three of its
// vertex identities (an edge lies in up to 4 cells, a grid point in up to 8,
// a centre vertex in 1). A triangle that lies in a cell face fits two cells;
// it goes to the one where an already placed triangle shares one of its
// sides (the rest of its loop), else to the first. Per cell, the identities
// are grouped into connected pieces by the triangles; the sorted groups
// (centre vertices left out, they only connect) are hashed.
#include <algorithm>
#include <numeric>

#include "transcode/transcode.h"

namespace isc::convert::detail {
namespace {

struct Ident {
  int kind;  // 0 edge, 1 point, 2 cell centre
  int axis;
  int64_t p[3];
};

uint64_t mix(uint64_t x) {  // splitmix64 finalizer
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

CellTopology cell_topology(const std::array<uint32_t, 3>& dims, const std::vector<uint64_t>& ids) {
  const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const int64_t cx = nx - 1, cy = ny - 1, cz = nz - 1;
  auto decode = [&](uint64_t id) {
    Ident r{};
    uint64_t idx;
    if (id >> 63) {
      r.kind = 2;
      idx = id & ~(uint64_t(1) << 63);
    } else {
      r.kind = (id & 3) == 3 ? 1 : 0;
      r.axis = int(id & 3);
      idx = id >> 2;
    }
    // idx < 2^30 grid points or cells (grid_infer.cpp): 32-bit divisions.
    const uint32_t q = uint32_t(idx), row = q / uint32_t(nx);
    r.p[0] = int64_t(q - row * uint32_t(nx));
    r.p[1] = int64_t(row % uint32_t(ny));
    r.p[2] = int64_t(row / uint32_t(ny));
    return r;
  };
  auto contains = [](const int64_t* c, const Ident& x) {
    for (int b = 0; b < 3; ++b) {
      int64_t d = x.p[b] - c[b];
      if (x.kind == 2 || (x.kind == 0 && b == x.axis)) {
        if (d != 0) return false;
      } else if (d != 0 && d != 1) {
        return false;
      }
    }
    return true;
  };
  auto cell_index = [&](const int64_t* c) { return uint64_t(c[0] + nx * (c[1] + ny * c[2])); };

  CellTopology out;
  const size_t T = ids.size() / 3;
  std::vector<std::pair<uint64_t, uint32_t>> placed;  // (cell, triangle)
  placed.reserve(T);
  struct Pending {
    uint32_t tri;
    uint64_t cand[8];
    int n;
  };
  std::vector<Pending> pending;
  for (size_t t = 0; t < T; ++t) {
    const uint64_t* v = &ids[3 * t];
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;  // degenerate once merged
    Ident x[3] = {decode(v[0]), decode(v[1]), decode(v[2])};
    Pending pd{uint32_t(t), {}, 0};
    // Candidates from the first identity: cells c = p - d, d in {0,1} on its free axes.
    for (int d = 0; d < 8; ++d) {
      int64_t c[3];
      bool ok = true;
      for (int b = 0; b < 3; ++b) {
        int db = (d >> b) & 1;
        bool fixed = x[0].kind == 2 || (x[0].kind == 0 && b == x[0].axis);
        if (fixed && db) { ok = false; break; }
        c[b] = x[0].p[b] - db;
      }
      if (!ok || c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= cx || c[1] >= cy || c[2] >= cz) continue;
      if (!contains(c, x[0]) || !contains(c, x[1]) || !contains(c, x[2])) continue;
      pd.cand[pd.n++] = cell_index(c);
    }
    if (pd.n == 0) {
      ++out.unplaced_triangles;
    } else if (pd.n == 1) {
      placed.push_back({pd.cand[0], uint32_t(t)});
    } else {
      pending.push_back(pd);
    }
  }
  std::sort(placed.begin(), placed.end());
  if (!pending.empty()) {
    // A side (pair of identities) of a triangle already placed in `cell`.
    auto shares = [&](uint64_t cell, uint32_t tri) {
      int n = 0;
      auto r = std::equal_range(placed.begin(), placed.end(), std::make_pair(cell, uint32_t(0)),
                                [](const auto& a, const auto& b) { return a.first < b.first; });
      const uint64_t* u = &ids[3 * size_t(tri)];
      for (auto it = r.first; it != r.second; ++it) {
        const uint64_t* w = &ids[3 * size_t(it->second)];
        int common = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) common += u[a] == w[b];
        n += common >= 2;
      }
      return n;
    };
    const size_t before = placed.size();
    for (const Pending& pd : pending) {
      int best = 0, best_shared = -1;
      for (int c = 0; c < pd.n; ++c) {
        int shared = shares(pd.cand[c], pd.tri);
        if (shared > best_shared) best_shared = shared, best = c;
      }
      placed.push_back({pd.cand[best], pd.tri});
    }
    std::sort(placed.begin() + std::ptrdiff_t(before), placed.end());
    std::inplace_merge(placed.begin(), placed.begin() + std::ptrdiff_t(before), placed.end());
  }

  // Per cell: union-find over its identities; groups in canonical order (by
  // their smallest identity), each sorted, hashed with separators.
  std::vector<uint64_t> local;
  std::vector<int> parent;
  std::vector<std::pair<uint64_t, uint64_t>> keyed;  // (smallest identity of the group, identity)
  std::vector<uint64_t> group_min;
  for (size_t s = 0; s < placed.size();) {
    size_t e = s;
    while (e < placed.size() && placed[e].first == placed[s].first) ++e;
    local.clear();
    for (size_t n = s; n < e; ++n)
      for (int k = 0; k < 3; ++k) local.push_back(ids[3 * size_t(placed[n].second) + k]);
    std::sort(local.begin(), local.end());
    local.erase(std::unique(local.begin(), local.end()), local.end());
    parent.resize(local.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    auto at = [&](uint64_t id) { return int(std::lower_bound(local.begin(), local.end(), id) - local.begin()); };
    for (size_t n = s; n < e; ++n) {
      int a = find(at(ids[3 * size_t(placed[n].second)]));
      for (int k = 1; k < 3; ++k) {
        int b = find(at(ids[3 * size_t(placed[n].second) + k]));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest member
        a = std::min(a, b);
      }
    }
    // Smallest non-centre member of each group (centre vertices, with the top bit, sort last).
    group_min.assign(local.size(), ~uint64_t(0));
    for (size_t n = 0; n < local.size(); ++n) {
      uint64_t& g = group_min[size_t(find(int(n)))];
      if (!(local[n] >> 63)) g = std::min(g, local[n]);
    }
    keyed.clear();
    for (size_t n = 0; n < local.size(); ++n)
      if (!(local[n] >> 63)) keyed.push_back({group_min[size_t(find(int(n)))], local[n]});
    std::sort(keyed.begin(), keyed.end());
    uint64_t h = mix(placed[s].first);
    for (size_t n = 0; n < keyed.size(); ++n) {
      if (n > 0 && keyed[n].first != keyed[n - 1].first) h = mix(h ^ 0xD1B54A32D192ED03ull);  // group separator
      h = mix(h ^ keyed[n].second);
    }
    out.cells.push_back({placed[s].first, h});
    s = e;
  }
  return out;
}

size_t count_cell_differences(const CellTopology& a, const CellTopology& b, std::vector<uint64_t>* cells) {
  size_t i = 0, j = 0, n = 0;
  auto note = [&](uint64_t c) {
    ++n;
    if (cells) cells->push_back(c);
  };
  while (i < a.cells.size() || j < b.cells.size()) {
    if (j == b.cells.size() || (i < a.cells.size() && a.cells[i].first < b.cells[j].first)) {
      note(a.cells[i++].first);
    } else if (i == a.cells.size() || b.cells[j].first < a.cells[i].first) {
      note(b.cells[j++].first);
    } else {
      if (a.cells[i].second != b.cells[j].second) note(a.cells[i].first);
      ++i, ++j;
    }
  }
  return n;
}

}  // namespace isc::convert::detail

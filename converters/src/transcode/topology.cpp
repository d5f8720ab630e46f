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

CellTopology cell_topology(const std::array<uint32_t, 3>& dims, const Big<uint64_t>& ids) {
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
  // The cells whose closure holds identity x span [lo, hi] on axis b: only
  // cell p_b on an axis where x is fixed (a centre, or an edge's own axis),
  // else p_b - 1 and p_b.
  auto narrow = [](const Ident& x, int b, int64_t* lo, int64_t* hi) {
    const bool fixed = x.kind == 2 || (x.kind == 0 && b == x.axis);
    *lo = std::max(*lo, x.p[b] - (fixed ? 0 : 1));
    *hi = std::min(*hi, x.p[b]);
  };
  auto cell_index = [&](const int64_t* c) { return uint64_t(c[0] + nx * (c[1] + ny * c[2])); };

  CellTopology out;
  const size_t T = ids.size() / 3;
  Big<std::pair<uint64_t, uint32_t>> placed;  // (cell, triangle)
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
    // Candidates: the cells c = p - d of the first identity, d in {0,1}^3 in
    // this order, whose closure holds all three (per axis, a range of cells).
    int64_t lo[3] = {0, 0, 0}, hi[3] = {cx - 1, cy - 1, cz - 1};
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < 3; ++k) narrow(x[k], b, &lo[b], &hi[b]);
    for (int d = 0; d < 8; ++d) {
      int64_t c[3];
      bool ok = true;
      for (int b = 0; b < 3 && ok; ++b) {
        c[b] = x[0].p[b] - ((d >> b) & 1);
        ok = c[b] >= lo[b] && c[b] <= hi[b];
      }
      if (ok) pd.cand[pd.n++] = cell_index(c);
    }
    if (pd.n == 0) {
      ++out.unplaced_triangles;
    } else if (pd.n == 1) {
      placed.push_back({pd.cand[0], uint32_t(t)});
    } else {
      pending.push_back(pd);
    }
  }
  // Usually already in order: marching-cubes writers emit cell by cell.
  if (!std::is_sorted(placed.begin(), placed.end())) std::sort(placed.begin(), placed.end());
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
  // their smallest identity), each sorted, hashed with separators. The
  // identities are sorted and the root of a group is its smallest member, so
  // walking the roots in order and each group's members in order gives that
  // canonical order without a sort. Centre vertices (top bit set) sort last
  // and are left out of the hash; a group of centres only has none.
  constexpr size_t kSmall = 64;  // a marching-cubes cell has at most 12 crossings and a few triangles
  uint64_t small_ids[kSmall];
  uint32_t small_root[kSmall];
  std::vector<uint64_t> big_ids;
  std::vector<uint32_t> big_root;
  for (size_t s = 0; s < placed.size();) {
    size_t e = s;
    while (e < placed.size() && placed[e].first == placed[s].first) ++e;
    const size_t n_all = 3 * (e - s);
    uint64_t* local = small_ids;
    uint32_t* root = small_root;
    if (n_all > kSmall) {
      big_ids.resize(n_all);
      big_root.resize(n_all);
      local = big_ids.data();
      root = big_root.data();
    }
    size_t L = 0;
    for (size_t n = s; n < e; ++n)
      for (int k = 0; k < 3; ++k) local[L++] = ids[3 * size_t(placed[n].second) + k];
    std::sort(local, local + L);
    L = size_t(std::unique(local, local + L) - local);
    for (size_t n = 0; n < L; ++n) root[n] = uint32_t(n);
    const auto find = [root](uint32_t a) {
      while (root[a] != a) a = root[a] = root[root[a]];
      return a;
    };
    const auto at = [local, L](uint64_t id) { return uint32_t(std::lower_bound(local, local + L, id) - local); };
    for (size_t n = s; n < e; ++n) {
      const uint64_t* tri = &ids[3 * size_t(placed[n].second)];
      uint32_t a = find(at(tri[0]));
      for (int k = 1; k < 3; ++k) {
        const uint32_t b = find(at(tri[k]));
        if (a != b) root[std::max(a, b)] = std::min(a, b);  // the root is the smallest member
        a = std::min(a, b);
      }
    }
    for (size_t n = 0; n < L; ++n) root[n] = find(uint32_t(n));
    uint64_t h = mix(placed[s].first);
    bool first_group = true;
    for (size_t r = 0; r < L; ++r) {
      if (root[r] != r || (local[r] >> 63)) continue;  // not a root, or a group of centres only
      if (!first_group) h = mix(h ^ 0xD1B54A32D192ED03ull);  // group separator
      first_group = false;
      for (size_t n = r; n < L; ++n)
        if (root[n] == r && !(local[n] >> 63)) h = mix(h ^ local[n]);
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

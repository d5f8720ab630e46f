// The seed's Table 1 / Figure 4 on real data: .isc against the mesh formats and
// mesh coders people use today, side by side in one run, at equal precision.
//
//   build/bin/isc_bench_peers --out build/bench            # every case (slow, minutes)
//   build/bin/isc_bench_peers --out DIR --smoke            # fuel + a small sphere (ctest)
//   bash tests/bench/peers/run_peers.sh [--smoke] [BINARY [OUT_DIR]]   # + report.md + PNG charts
//
// For each case (volume, isovalue) and m in {4, 8}:
//   1. the exact marching-cubes surface: .isc (deflate, m) is encoded and decoded
//      for its connectivity, and every edge vertex is moved onto its exact
//      crossing point, computed from the volume in double precision
//      (t = (iso - a) / (b - a) on the crossed grid edge). This mesh (float32)
//      is what every mesh format and mesh coder below compresses.
//   2. per method: bytes, encode and decode CPU time (decode = to an indexed
//      mesh in memory; wall time is recorded too), peak memory, and the maximum
//      and RMS distance of the decoded vertices from their exact crossing
//      points (grid units = voxel edges), found by matching each decoded vertex
//      to an exact crossing point on a nearby grid edge (a hash of the crossed
//      edges; greedy by distance, then local exchanges), so methods that
//      reorder or merge vertices are measured too.
// Methods: VRML97 ASCII (coordinates + indices, the project's exporter), gzip -9
// of it (the gzip tool), binary glTF (the project's exporter), Draco
// (draco_encoder -qp Q -cl 7 and -cl 10, Q = ceil(log2(max dim)) + m; decoded by
// libdraco in memory), meshopt (npm gltfpack -cc -vp Q where Q <= 16; decoded
// in node by three.js's meshopt decoder; also gzip -9 of it), and .isc with
// every codec the library accepts (probed at start-up, so new codecs are
// picked up without edits).
// Writes results.json into --out; report.py turns it into report.md + PNGs.
//
// The run fails (exit 1) when a decoded mesh does not have the input's triangle
// count (less its degenerate triangles for the coders that merge equal
// positions), when .isc exceeds its error bound 2^-(m+1), or Draco its
// quantization bound: the benchmark checks what it measures.
#include <dirent.h>
#include <fcntl.h>
#include <malloc.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "isc/convert/mesh_export.h"
#include "isc/convert/mesh_import.h"
#include "isc/isc.h"
#include "isc/mesh_io.h"

#ifdef ISC_HAVE_DRACO
#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#endif

extern char** environ;

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of this process (user + system). Every method here runs on one
// thread, and on a shared machine CPU time is what stays comparable; wall
// time is recorded too.
double cpu_seconds() {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

size_t file_size(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 ? size_t(st.st_size) : 0;
}

std::vector<uint8_t> read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_all(const std::string& p, const void* data, size_t n) {
  FILE* f = std::fopen(p.c_str(), "wb");
  if (!f || std::fwrite(data, 1, n, f) != n || std::fclose(f) != 0) {
    std::fprintf(stderr, "isc_bench_peers: cannot write %s\n", p.c_str());
    std::exit(2);
  }
}

// ---- peak memory of this process: /proc/self/clear_refs "5" resets VmHWM ----
long proc_status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0) return std::atol(line.c_str() + n + 1);
  return -1;
}

struct PeakMem {
  long base_kb = 0;
  bool ok = false;
  void start() {
    // Freed memory still resident would be reused without raising the RSS:
    // give it back first (large blocks are mmapped, see main()).
    malloc_trim(0);
    std::ofstream c("/proc/self/clear_refs");
    c << "5";
    c.close();
    ok = bool(c);
    base_kb = proc_status_kb("VmRSS:");
  }
  // MB above the RSS at start() (the input mesh etc. already resident).
  double stop_mb() const {
    if (!ok) return -1;
    return double(std::max(0L, proc_status_kb("VmHWM:") - base_kb)) / 1024.0;
  }
};

// ---- child processes: wall time and the child's peak RSS (wait4) -------------
struct Child {
  int status = -1;
  double seconds = 0;      // CPU time of the child (user + system)
  double wall = 0;
  double max_rss_mb = 0;
};

Child run_child(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Child c;
  pid_t pid;
  const auto t0 = Clock::now();
  if (posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&fa);
    return c;
  }
  posix_spawn_file_actions_destroy(&fa);
  struct rusage ru;
  int st = 0;
  if (wait4(pid, &st, 0, &ru) < 0) return c;
  c.wall = seconds_since(t0);
  c.seconds = double(ru.ru_utime.tv_sec) + double(ru.ru_stime.tv_sec) +
              1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  c.max_rss_mb = double(ru.ru_maxrss) / 1024.0;
  return c;
}

bool on_path(const std::string& tool) {
  if (tool.find('/') != std::string::npos) return access(tool.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && access((dir + "/" + tool).c_str(), X_OK) == 0) return true;
  return false;
}

std::string first_line_of(const std::vector<std::string>& argv, const std::string& tmp) {
  run_child(argv, tmp, tmp + ".err");
  std::ifstream in(tmp), er(tmp + ".err");
  std::string line;
  if (!std::getline(in, line) || line.empty()) std::getline(er, line);
  return line;
}

// ---- exact crossing points ---------------------------------------------------
struct Grid {
  std::array<uint32_t, 3> dims;
  double A[3][4];    // index -> world
  double inv[3][4];  // world -> index
  void set(const isc::Volume& v) {
    dims = v.dims;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) A[r][c] = v.affine.m[r][c];
    const double a = A[0][0], b = A[0][1], c = A[0][2], d = A[1][0], e = A[1][1], f = A[1][2], g = A[2][0],
                 h = A[2][1], i = A[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    const double m[3][3] = {{(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det},
                            {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det},
                            {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det}};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) inv[r][k] = m[r][k];
      inv[r][3] = -(m[r][0] * A[0][3] + m[r][1] * A[1][3] + m[r][2] * A[2][3]);
    }
  }
  void to_world(const double* g, double* w) const {
    for (int r = 0; r < 3; ++r) w[r] = A[r][0] * g[0] + A[r][1] * g[1] + A[r][2] * g[2] + A[r][3];
  }
  void to_grid(const double* w, double* g) const {
    for (int r = 0; r < 3; ++r) g[r] = inv[r][0] * w[0] + inv[r][1] * w[1] + inv[r][2] * w[2] + inv[r][3];
  }
  uint64_t key(int64_t i, int64_t j, int64_t k, int axis) const {
    return ((uint64_t(k) * dims[1] + uint64_t(j)) * dims[0] + uint64_t(i)) * 3 + uint64_t(axis);
  }
};

struct Exact {
  Grid grid;
  std::unordered_map<uint64_t, uint32_t> index;  // crossed edge -> point
  std::vector<double> g;                          // grid coordinates, 3 per point
};

Exact exact_crossings(const isc::Volume& vol, double iso) {
  Exact ex;
  ex.grid.set(vol);
  const auto& d = vol.dims;
  const size_t nx = d[0], ny = d[1], nz = d[2];
  std::vector<double> v(vol.voxel_count());
  for (size_t n = 0; n < v.size(); ++n) v[n] = vol.value(n);
  const size_t step[3] = {1, nx, nx * ny};
  for (size_t k = 0; k < nz; ++k)
    for (size_t j = 0; j < ny; ++j)
      for (size_t i = 0; i < nx; ++i) {
        const size_t n = (k * ny + j) * nx + i;
        const size_t c[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (c[a] + 1 >= d[a]) continue;
          const double va = v[n], vb = v[n + step[a]];
          if ((va >= iso) == (vb >= iso)) continue;  // inside means v >= iso
          const double t = (iso - va) / (vb - va);
          ex.index.emplace(ex.grid.key(int64_t(i), int64_t(j), int64_t(k), a), uint32_t(ex.g.size() / 3));
          double p[3] = {double(i), double(j), double(k)};
          p[a] += t;
          ex.g.insert(ex.g.end(), p, p + 3);
        }
      }
  return ex;
}

// Matches decoded vertices (world, float) to exact crossing points: candidates
// are the crossed edges of nearby grid points (the vertex's off-axis
// coordinates rounded, its on-axis one floored +-1), within `tol` grid units;
// pairs are taken greedily by distance so that no exact point is used twice.
struct MatchResult {
  std::vector<int64_t> exact_of;  // per decoded vertex: exact point or -1
  size_t matched = 0, unmatched = 0;
  double max_err = 0, rms_err = 0;  // grid units
};

MatchResult match(const Exact& ex, const std::vector<float>& pos, double tol) {
  const size_t nv = pos.size() / 3;
  struct Pair {
    float d2;
    uint32_t v, e;
  };
  std::vector<Pair> pairs;
  pairs.reserve(nv * 2);
  const auto& dims = ex.grid.dims;
  for (size_t v = 0; v < nv; ++v) {
    const double w[3] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
    double c[3];
    ex.grid.to_grid(w, c);
    for (int a = 0; a < 3; ++a) {
      int64_t g[3];
      bool ok = true;
      for (int b = 0; b < 3; ++b) {
        g[b] = int64_t(std::llround(c[b]));
        if (b != a && (g[b] < 0 || g[b] >= int64_t(dims[b]))) ok = false;
      }
      if (!ok) continue;
      const int64_t f = int64_t(std::floor(c[a]));
      for (int64_t ga = f - 1; ga <= f + 1; ++ga) {
        if (ga < 0 || ga + 1 >= int64_t(dims[a])) continue;
        g[a] = ga;
        auto it = ex.index.find(ex.grid.key(g[0], g[1], g[2], a));
        if (it == ex.index.end()) continue;
        const double* e = &ex.g[3 * size_t(it->second)];
        const double d2 = (c[0] - e[0]) * (c[0] - e[0]) + (c[1] - e[1]) * (c[1] - e[1]) + (c[2] - e[2]) * (c[2] - e[2]);
        if (d2 <= tol * tol) pairs.push_back({float(d2), uint32_t(v), it->second});
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d2 < y.d2; });
  MatchResult r;
  r.exact_of.assign(nv, -1);
  std::vector<bool> used(ex.g.size() / 3, false);
  double sum = 0;
  for (const Pair& p : pairs) {
    if (r.exact_of[p.v] >= 0 || used[p.e]) continue;
    r.exact_of[p.v] = p.e;
    used[p.e] = true;
  }
  // Greedy can leave crossed pairs: B takes A's point because B is nearer to
  // it, and A is left with a farther one. Local exchanges repair that: A moves
  // to a nearer candidate that is free, or swaps with its holder B when that
  // lowers the larger of the two distances. Repeated until nothing changes.
  {
    std::vector<uint32_t> start(nv + 1, 0);
    for (const Pair& p : pairs) ++start[p.v + 1];
    for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<Pair> cand(pairs.size());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (const Pair& p : pairs) cand[fill[p.v]++] = p;  // per vertex, ascending distance
    std::vector<double> gc(3 * nv);
    for (size_t v = 0; v < nv; ++v) {
      const double w[3] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
      ex.grid.to_grid(w, &gc[3 * v]);
    }
    auto dist = [&](size_t v, int64_t e) {
      if (e < 0) return 1e300;
      const double* c = &gc[3 * v];
      const double* x = &ex.g[3 * size_t(e)];
      return std::sqrt((c[0] - x[0]) * (c[0] - x[0]) + (c[1] - x[1]) * (c[1] - x[1]) + (c[2] - x[2]) * (c[2] - x[2]));
    };
    std::vector<int64_t> owner(ex.g.size() / 3, -1);
    for (size_t v = 0; v < nv; ++v)
      if (r.exact_of[v] >= 0) owner[size_t(r.exact_of[v])] = int64_t(v);
    for (int pass = 0; pass < 20; ++pass) {
      size_t changed = 0;
      for (size_t v = 0; v < nv; ++v) {
        const int64_t ev = r.exact_of[v];
        const double dv = dist(v, ev);
        for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
          const int64_t c = cand[k].e;
          const double dc = dist(v, c);
          if (dc >= dv) break;
          const int64_t b = owner[size_t(c)];
          if (b < 0) {
            if (ev >= 0) owner[size_t(ev)] = -1;
            owner[size_t(c)] = int64_t(v);
            r.exact_of[v] = c;
            ++changed;
            break;
          }
          if (ev < 0) continue;
          const double db_ev = dist(size_t(b), ev);
          if (db_ev <= tol && std::max(dc, db_ev) < std::max(dv, dist(size_t(b), c)) - 1e-12) {
            r.exact_of[v] = c;
            r.exact_of[size_t(b)] = ev;
            owner[size_t(c)] = int64_t(v);
            owner[size_t(ev)] = b;
            ++changed;
            break;
          }
        }
      }
      if (changed == 0) break;
    }
  }
  // Errors recomputed in double for the chosen pairs.
  for (size_t v = 0; v < nv; ++v) {
    if (r.exact_of[v] < 0) {
      ++r.unmatched;
      continue;
    }
    const double w[3] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
    double c[3];
    ex.grid.to_grid(w, c);
    const double* e = &ex.g[3 * size_t(r.exact_of[v])];
    const double d2 = (c[0] - e[0]) * (c[0] - e[0]) + (c[1] - e[1]) * (c[1] - e[1]) + (c[2] - e[2]) * (c[2] - e[2]);
    r.max_err = std::max(r.max_err, std::sqrt(d2));
    sum += d2;
    ++r.matched;
  }
  r.rms_err = r.matched ? std::sqrt(sum / double(r.matched)) : 0;
  return r;
}

// ---- implicit surfaces (the seed's Table 2) ---------------------------------
// Sampled on n^3 over [-1.25, 1.25]^3 (f32, inside = f >= 0).
isc::Volume implicit_volume(const std::string& shape, uint32_t n) {
  isc::Volume v;
  v.dims = {n, n, n};
  v.type = isc::VoxelType::F32;
  v.data.resize(size_t(n) * n * n * 4);
  v.source = shape;
  v.format = "implicit";
  const double h = 2.5 / double(n - 1);
  v.affine = isc::Affine::scale(h, h, h);
  for (int r = 0; r < 3; ++r) v.affine.m[r][3] = -1.25;
  float* out = reinterpret_cast<float*>(v.data.data());
  for (uint32_t k = 0; k < n; ++k)
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t i = 0; i < n; ++i) {
        const double x = -1.25 + h * i, y = -1.25 + h * j, z = -1.25 + h * k;
        double f = 0;
        if (shape == "sphere") {
          f = 1.0 - std::sqrt(x * x + y * y + z * z);
        } else if (shape == "torus") {  // R = 0.75, r = 0.3
          const double q = std::sqrt(x * x + y * y) - 0.75;
          f = 0.3 - std::sqrt(q * q + z * z);
        } else if (shape == "genus3") {
          // a tube (r = 0.15) around a circle of radius 0.95 in z = 0 and two
          // parallel chords x = +-0.3: a thickened graph with 4 nodes and 6
          // arcs, genus 6 - 4 + 1 = 3 (union = min of the distances)
          const double rc = 0.95, c = 0.3, h = std::sqrt(rc * rc - c * c);
          const double q = std::sqrt(x * x + y * y) - rc;
          double dist = std::sqrt(q * q + z * z);
          const double dy = std::max(std::fabs(y) - h, 0.0);
          for (double cx : {-c, c}) dist = std::min(dist, std::sqrt((x - cx) * (x - cx) + dy * dy + z * z));
          f = 0.15 - dist;
        } else if (shape == "lattice") {
          // nodes joined by bars: cos x + cos y + cos z >= 0.9 (3 periods per
          // axis), cut by the box |x|,|y|,|z| <= 1.1 (min = intersection)
          const double w = 3.0 * M_PI;
          const double g = std::cos(w * x) + std::cos(w * y) + std::cos(w * z) - 0.9;
          const double b = 1.1 - std::max({std::fabs(x), std::fabs(y), std::fabs(z)});
          f = std::min(g, 4.0 * b);
        }
        out[(size_t(k) * n + j) * n + i] = float(f);
      }
  return v;
}

// ---- methods -----------------------------------------------------------------
struct Decoded {
  std::vector<float> positions;
  size_t triangles = 0;
};

struct Result {
  std::string method, note;
  bool ran = false;
  size_t bytes = 0;
  double enc_s = 0, dec_s = 0, enc_mb = -1, dec_mb = -1;  // CPU seconds, MB
  double enc_wall = 0, dec_wall = 0;
  bool enc_child = false, dec_child = false;  // times/memory of a whole child process
  size_t dec_vertices = 0, dec_triangles = 0;
  MatchResult err;
};

struct Options {
  std::string out = "build/bench";
  bool smoke = false;
  int repeats = 3;
  std::string node_bin_dir;  // node_modules/.bin
  std::string source_dir;
};

// Best of `repeats` runs (one when a single run takes over 2 s of CPU):
// CPU seconds; the wall seconds of the same run go to g_last_wall.
double g_last_wall = 0;
template <class F>
double best_time(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    f();
    const double s = cpu_seconds() - c0;
    if (s < best) {
      best = s;
      g_last_wall = seconds_since(t0);
    }
    if (s > 2.0) break;
  }
  return best;
}

std::vector<isc::Codec> supported_codecs() {
  isc::Volume tiny;
  tiny.dims = {3, 3, 3};
  tiny.type = isc::VoxelType::U8;
  tiny.data.assign(27, 0);
  tiny.data[13] = 200;
  std::vector<isc::Codec> out;
  for (int id = 1; id < 16; ++id) {
    isc::EncodeOptions o;
    o.isovalues = {100};
    o.codec = isc::Codec(id);
    try {
      std::vector<uint8_t> b = isc::write_buffer(isc::encode(tiny, o));
      isc::Mesh m = isc::decode(isc::read_buffer(b.data(), b.size()), 0);
      if (m.triangle_count() > 0) out.push_back(isc::Codec(id));
    } catch (const isc::Error&) {
    }
  }
  return out;
}

std::string codec_label(isc::Codec c) {
  std::string n = isc::codec_name(c);
  if (n == "unknown") n = "codec" + std::to_string(int(c));
  return n;
}

struct CaseSpec {
  std::string name, table;  // table: "real" or "implicit"
  std::string path;         // volume file, or empty for implicit
  std::string shape;
  uint32_t n = 0;
  double iso = 0;
};

class Bench {
 public:
  Options opt;
  std::string work;  // scratch folder under out
  std::vector<isc::Codec> codecs;
  bool have_gzip = false, have_draco_cli = false, have_draco_lib = false, have_gltfpack = false, have_node = false;
  std::string meshopt_script;
  bool failed = false;

  void check(bool ok, const std::string& what) {
    if (!ok) {
      std::fprintf(stderr, "isc_bench_peers: CHECK FAILED: %s\n", what.c_str());
      failed = true;
    }
  }

  json run_case(const CaseSpec& cs, int m) {
    isc::Volume vol = cs.path.empty() ? implicit_volume(cs.shape, cs.n) : isc::read_volume(cs.path);
    const Exact ex = exact_crossings(vol, cs.iso);
    // The exact marching-cubes mesh: .isc's connectivity, exact positions.
    isc::EncodeOptions eo;
    eo.isovalues = {cs.iso};
    eo.tbits = m;
    isc::File ref = isc::encode(vol, eo);
    isc::Mesh exact_mesh = isc::decode(ref, 0);
    const size_t edge_vertices = ref.surfaces[0].edge_count;
    MatchResult mr = match(ex, exact_mesh.positions, 0.25);
    size_t unplaced = 0;
    for (size_t v = 0; v < exact_mesh.vertex_count(); ++v) {
      if (mr.exact_of[v] < 0) {
        ++unplaced;  // centre vertex (spec §11.3): stays where the decoder put it
        continue;
      }
      double w[3];
      ex.grid.to_world(&ex.g[3 * size_t(mr.exact_of[v])], w);
      for (int a = 0; a < 3; ++a) exact_mesh.positions[3 * v + a] = float(w[a]);
    }
    check(mr.matched == edge_vertices,
          cs.name + ": every .isc edge vertex matches an exact crossing point (" + std::to_string(mr.matched) + " of " +
              std::to_string(edge_vertices) + ")");
    const size_t nv = exact_mesh.vertex_count(), nt = exact_mesh.triangle_count();
    // Triangles with two equal (float) corners: exact crossings at a grid point
    // (t = 0 or 1, a voxel equal to the isovalue). Mesh coders that merge equal
    // positions drop them.
    size_t degenerate = 0;
    {
      const float* P = exact_mesh.positions.data();
      auto same = [&](uint32_t a, uint32_t b) {
        return P[3 * a] == P[3 * b] && P[3 * a + 1] == P[3 * b + 1] && P[3 * a + 2] == P[3 * b + 2];
      };
      for (size_t t = 0; t < nt; ++t) {
        const uint32_t* T = &exact_mesh.triangles[3 * t];
        if (same(T[0], T[1]) || same(T[1], T[2]) || same(T[0], T[2])) ++degenerate;
      }
    }
    const uint32_t maxdim = std::max({vol.dims[0], vol.dims[1], vol.dims[2]});
    const int Q = int(std::ceil(std::log2(double(maxdim)))) + m;
    std::fprintf(stderr, "== %s m=%d: %zu vertices (%zu centre), %zu triangles, Q=%d\n", cs.name.c_str(), m, nv,
                 unplaced, nt, Q);

    const std::string base = work + "/" + cs.name + "_m" + std::to_string(m);
    std::vector<Result> results;
    auto finish = [&](Result& r, const Decoded& d) {
      r.dec_vertices = d.positions.size() / 3;
      r.dec_triangles = d.triangles;
      r.err = match(ex, d.positions, 0.25);
      const bool merges = r.method.rfind("draco", 0) == 0 || r.method == "meshopt";
      check(r.dec_triangles == nt || (merges && r.dec_triangles + degenerate == nt),
            cs.name + " " + r.method + ": decoded triangle count " + std::to_string(r.dec_triangles) +
                " == " + std::to_string(nt) + (merges ? " (or less the " + std::to_string(degenerate) + " degenerate)" : ""));
    };

    // --- VRML97 ASCII, gzip -9 of it, glb: the project's exporters/readers ---
    isc::convert::ExportOptions xo;
    xo.overwrite = true;
    const std::vector<isc::NamedMesh> named = {{"surface", &exact_mesh}};
    const std::string wrl = base + ".wrl", glb = base + ".glb";
    // A format of the project's exporters and readers: export the mesh to
    // `path`, read it back (both timed, with peak memory).
    auto export_and_import = [&](const std::string& method, const std::string& path, const std::string& note) {
      Result r;
      r.method = method;
      r.note = note;
      PeakMem pm;
      pm.start();
      r.enc_s = best_time(opt.repeats, [&] { isc::convert::export_meshes(named, path, xo); });
      r.enc_wall = g_last_wall;
      r.enc_mb = pm.stop_mb();
      r.bytes = file_size(path);
      Decoded d;
      pm.start();
      r.dec_s = best_time(opt.repeats, [&] {
        isc::convert::ImportedMesh im = isc::convert::import_mesh(path);
        d.positions = std::move(im.mesh.positions);
        d.triangles = im.mesh.triangle_count();
      });
      r.dec_wall = g_last_wall;
      r.dec_mb = pm.stop_mb();
      r.ran = true;
      finish(r, d);
      results.push_back(std::move(r));
    };
    export_and_import("vrml", wrl, "");
    if (have_gzip) {
      Result r;
      r.method = "vrml.gz";
      r.note = "gzip -9 -n (tool); encode = VRML export + gzip process; decode = zlib inflate in memory + VRML read";
      const std::string gz = wrl + ".gz";
      double gz_s = 1e300, gz_wall = 0, gz_mb = 0;
      for (int i = 0; i < opt.repeats; ++i) {
        Child c = run_child({"gzip", "-9", "-n", "-c", wrl}, gz, gz + ".err");
        check(c.status == 0, "gzip ran");
        if (c.seconds < gz_s) gz_wall = c.wall;
        gz_s = std::min(gz_s, c.seconds);
        gz_mb = c.max_rss_mb;
        if (c.seconds > 2.0) break;
      }
      r.enc_s = results[0].enc_s + gz_s;
      r.enc_wall = results[0].enc_wall + gz_wall;
      r.enc_mb = gz_mb;
      r.enc_child = true;
      r.bytes = file_size(gz);
      const std::vector<uint8_t> packed = read_all(gz);
      const std::string unz = base + "_gunzip.wrl";
      Decoded d;
      PeakMem pm;
      pm.start();
      r.dec_s = best_time(opt.repeats, [&] {
        std::vector<uint8_t> text(size_t(results[0].bytes));
        z_stream zs{};
        inflateInit2(&zs, 15 + 16);
        zs.next_in = const_cast<Bytef*>(packed.data());
        zs.avail_in = uInt(packed.size());
        zs.next_out = text.data();
        zs.avail_out = uInt(text.size());
        const int zr = inflate(&zs, Z_FINISH);
        inflateEnd(&zs);
        check(zr == Z_STREAM_END && zs.total_out == text.size(), "gunzip restores the VRML file");
        write_all(unz, text.data(), text.size());
        isc::convert::ImportedMesh im = isc::convert::import_mesh(unz);
        d.positions = std::move(im.mesh.positions);
        d.triangles = im.mesh.triangle_count();
      });
      r.dec_wall = g_last_wall;
      r.dec_mb = pm.stop_mb();
      std::remove(unz.c_str());
      r.ran = true;
      finish(r, d);
      results.push_back(std::move(r));
    }
    export_and_import("glb", glb, nv <= 65535 ? "uint16 indices (the exporter's choice for <= 65535 vertices)" : "");

    // --- Draco ---
    const std::string ply = base + ".ply";
    isc::MeshWriteOptions wo;
    wo.overwrite = true;
    isc::write_mesh(ply, {{"surface", &exact_mesh}}, wo);
    for (int cl : {7, 10}) {
      Result r;
      r.method = "draco-cl" + std::to_string(cl);
      if (!have_draco_cli) {
        r.note = "draco_encoder not found";
        results.push_back(std::move(r));
        continue;
      }
      const std::string drc = base + "_cl" + std::to_string(cl) + ".drc";
      Child c = run_child({"draco_encoder", "-i", ply, "-o", drc, "-qp", std::to_string(Q), "-cl", std::to_string(cl)},
                          base + ".draco.out", base + ".draco.err");
      check(c.status == 0, "draco_encoder ran on " + ply);
      if (c.status != 0) continue;
      r.bytes = file_size(drc);
      r.enc_s = c.seconds;
      r.enc_wall = c.wall;
      r.enc_mb = c.max_rss_mb;
      r.enc_child = true;
      r.note = "encode: draco_encoder process (reads the PLY)";
      const std::vector<uint8_t> buf = read_all(drc);
#ifdef ISC_HAVE_DRACO
      // The same encoding in memory (speed = 10 - cl, as draco_encoder does).
      {
        std::unique_ptr<draco::Mesh> dm(new draco::Mesh());
        dm->set_num_points(uint32_t(nv));
        draco::GeometryAttribute ga;
        ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
        const int att = dm->AddAttribute(ga, true, uint32_t(nv));
        for (uint32_t v = 0; v < nv; ++v)
          dm->attribute(att)->SetAttributeValue(draco::AttributeValueIndex(v), &exact_mesh.positions[3 * size_t(v)]);
        for (size_t t = 0; t < nt; ++t) {
          draco::Mesh::Face f;
          for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(exact_mesh.triangles[3 * t + size_t(k)]);
          dm->AddFace(f);
        }
        // As draco_encoder's file readers do: merge equal positions.
        dm->DeduplicateAttributeValues();
        dm->DeduplicatePointIds();
        size_t lib_bytes = 0;
        PeakMem pm;
        pm.start();
        const double s = best_time(opt.repeats, [&] {
          draco::Encoder enc;
          enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, Q);
          enc.SetSpeedOptions(10 - cl, 10 - cl);
          draco::EncoderBuffer eb;
          const draco::Status st = enc.EncodeMeshToBuffer(*dm, &eb);
          check(st.ok(), "libdraco encodes");
          lib_bytes = eb.size();
        });
        const double mb = pm.stop_mb();
        r.note = "encode: libdraco in memory, same options (draco_encoder process: " +
                 std::to_string(int(std::lround(c.seconds * 1000))) + " ms CPU, " + std::to_string(r.bytes) + " B)";
        r.enc_s = s;
        r.enc_wall = g_last_wall;
        r.enc_mb = mb;
        r.enc_child = false;
        if (lib_bytes != r.bytes) r.note += "; libdraco in memory gave " + std::to_string(lib_bytes) + " B";
      }
      Decoded d;
      PeakMem pm;
      pm.start();
      r.dec_s = best_time(opt.repeats, [&] {
        draco::DecoderBuffer db;
        db.Init(reinterpret_cast<const char*>(buf.data()), buf.size());
        draco::Decoder dec;
        auto so = dec.DecodeMeshFromBuffer(&db);
        check(so.ok(), "libdraco decodes " + drc);
        if (!so.ok()) return;
        std::unique_ptr<draco::Mesh> out = std::move(so).value();
        const draco::PointAttribute* pa = out->GetNamedAttribute(draco::GeometryAttribute::POSITION);
        const uint32_t np = out->num_points();
        d.positions.resize(size_t(np) * 3);
        for (uint32_t p = 0; p < np; ++p)
          pa->GetMappedValue(draco::PointIndex(p), &d.positions[3 * size_t(p)]);
        std::vector<uint32_t> tri(size_t(out->num_faces()) * 3);
        for (uint32_t f = 0; f < out->num_faces(); ++f)
          for (int k = 0; k < 3; ++k) tri[3 * size_t(f) + size_t(k)] = out->face(draco::FaceIndex(f))[k].value();
        d.triangles = out->num_faces();
      });
      r.dec_wall = g_last_wall;
      r.dec_mb = pm.stop_mb();
      r.ran = true;
      finish(r, d);
      // Draco quantizes to 2^Q - 1 steps over the largest bounding-box side.
      double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
      for (size_t v = 0; v < nv; ++v)
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], double(exact_mesh.positions[3 * v + a]));
          hi[a] = std::max(hi[a], double(exact_mesh.positions[3 * v + a]));
        }
      const double range = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
      double min_spacing = 1e300;
      for (int a = 0; a < 3; ++a)
        min_spacing = std::min(min_spacing, std::sqrt(ex.grid.A[0][a] * ex.grid.A[0][a] + ex.grid.A[1][a] * ex.grid.A[1][a] +
                                                      ex.grid.A[2][a] * ex.grid.A[2][a]));
      const double bound = std::sqrt(3.0) * 0.5 * range / (std::ldexp(1.0, Q) - 1) / min_spacing * 1.001 + 1e-5;
      check(r.err.max_err <= bound, cs.name + " " + r.method + ": max error " + std::to_string(r.err.max_err) +
                                        " within Draco's quantization bound " + std::to_string(bound));
#else
      r.note += "; not decoded: built without libdraco-dev";
#endif
      results.push_back(std::move(r));
    }

    // --- meshopt through gltfpack ---
    {
      Result r;
      r.method = "meshopt";
      if (!have_gltfpack || !have_node) {
        r.note = "gltfpack (npm) or node not found";
      } else if (Q > 16) {
        r.note = "not run: matched quantization needs -vp " + std::to_string(Q) + ", gltfpack allows at most 16";
      } else {
        const std::string packed = base + "_meshopt.glb";
        double s = 1e300, wall = 0, mb = 0;
        int status = -1;
        for (int i = 0; i < opt.repeats; ++i) {
          Child c = run_child({opt.node_bin_dir + "/gltfpack", "-i", glb, "-o", packed, "-cc", "-vp", std::to_string(Q)},
                              base + ".gltfpack.out", base + ".gltfpack.err");
          status = c.status;
          if (c.seconds < s) wall = c.wall;
          s = std::min(s, c.seconds);
          mb = c.max_rss_mb;
          if (c.status != 0 || c.seconds > 2.0) break;
        }
        check(status == 0, "gltfpack ran on " + glb);
        if (status == 0) {
          r.bytes = file_size(packed);
          r.enc_s = s;
          r.enc_wall = wall;
          r.enc_mb = mb;
          r.enc_child = true;
          const std::string raw = base + "_meshopt.bin", info = base + "_meshopt.json";
          Child c = run_child({"node", meshopt_script, packed, raw, std::to_string(opt.repeats)}, info, info + ".err");
          check(c.status == 0, "meshopt decoder ran on " + packed);
          if (c.status == 0) {
            json j = json::parse(read_all(info));
            r.dec_s = j["decode_cpu_ms"].get<double>() / 1000.0;
            r.dec_wall = j["decode_ms"].get<double>() / 1000.0;
            r.dec_mb = c.max_rss_mb;
            r.dec_child = true;
            const std::vector<uint8_t> b = read_all(raw);
            uint32_t counts[2];
            std::memcpy(counts, b.data(), 8);
            Decoded d;
            d.positions.resize(size_t(counts[0]) * 3);
            const double* p = reinterpret_cast<const double*>(b.data() + 8);
            for (size_t i = 0; i < d.positions.size(); ++i) d.positions[i] = float(p[i]);
            d.triangles = counts[1];
            r.ran = true;
            r.note = "gltfpack -cc -vp " + std::to_string(Q) +
                     " (node process); decode: three.js meshopt decoder in node, dequantized to float32 in memory";
            finish(r, d);
            // meshopt is meant to travel under a general-purpose compressor:
            // the same file through gzip -9, decoded by inflate + the above.
            if (have_gzip) {
              Result z = r;
              z.method = "meshopt.gz";
              const std::string gz = packed + ".gz";
              Child g = run_child({"gzip", "-9", "-n", "-c", packed}, gz, gz + ".err");
              check(g.status == 0, "gzip ran on " + packed);
              z.bytes = file_size(gz);
              z.enc_s = r.enc_s + g.seconds;
              z.enc_wall = r.enc_wall + g.wall;
              z.enc_mb = std::max(r.enc_mb, g.max_rss_mb);
              const std::vector<uint8_t> zb = read_all(gz);
              const double inflate_s = best_time(opt.repeats, [&] {
                std::vector<uint8_t> raw_glb(r.bytes);
                z_stream zs{};
                inflateInit2(&zs, 15 + 16);
                zs.next_in = const_cast<Bytef*>(zb.data());
                zs.avail_in = uInt(zb.size());
                zs.next_out = raw_glb.data();
                zs.avail_out = uInt(raw_glb.size());
                const int zr = inflate(&zs, Z_FINISH);
                inflateEnd(&zs);
                check(zr == Z_STREAM_END && zs.total_out == raw_glb.size(), "gunzip restores the meshopt glb");
              });
              z.dec_s = r.dec_s + inflate_s;
              z.dec_wall = r.dec_wall + g_last_wall;
              z.note = "gzip -9 -n of the meshopt glb; decode = zlib inflate in memory + the meshopt decode time";
              std::remove(gz.c_str());
              results.push_back(r);
              r = z;
            }
          }
        }
      }
      results.push_back(std::move(r));
    }

    // --- .isc, every codec the library accepts ---
    for (isc::Codec codec : codecs) {
      Result r;
      r.method = "isc-" + codec_label(codec);
      isc::EncodeOptions o = eo;
      o.codec = codec;
      std::vector<uint8_t> buf;
      PeakMem pm;
      pm.start();
      r.enc_s = best_time(opt.repeats, [&] { buf = isc::write_buffer(isc::encode(vol, o)); });
      r.enc_wall = g_last_wall;
      r.enc_mb = pm.stop_mb();
      r.bytes = buf.size();
      r.note = "encode from the volume";
      Decoded d;
      pm.start();
      r.dec_s = best_time(opt.repeats, [&] {
        isc::File f = isc::read_buffer(buf.data(), buf.size());
        isc::Mesh mm = isc::decode(f, 0);
        d.positions = std::move(mm.positions);
        d.triangles = mm.triangle_count();
      });
      r.dec_wall = g_last_wall;
      r.dec_mb = pm.stop_mb();
      r.ran = true;
      finish(r, d);
      const double bound = std::ldexp(1.0, -(m + 1)) * 1.0001 + 1e-5;  // float32 rounding of world coordinates
      check(r.err.max_err <= bound, cs.name + " " + r.method + ": max error " + std::to_string(r.err.max_err) +
                                        " <= 2^-(m+1) = " + std::to_string(bound));
      results.push_back(std::move(r));
    }

    json jc;
    jc["case"] = cs.name;
    jc["table"] = cs.table;
    jc["source"] = cs.path.empty() ? ("implicit " + cs.shape + " " + std::to_string(cs.n) + "^3") : cs.path;
    jc["iso"] = cs.iso;
    jc["m"] = m;
    jc["Q"] = Q;
    jc["dims"] = {vol.dims[0], vol.dims[1], vol.dims[2]};
    jc["vertices"] = nv;
    jc["edge_vertices"] = edge_vertices;
    jc["centre_vertices"] = unplaced;
    jc["triangles"] = nt;
    jc["degenerate_triangles"] = degenerate;
    if (cs.table == "implicit") {
      // Euler characteristic of the closed mesh: V - E + F with E = 3F/2.
      const long long chi = (long long)nv - (long long)(3 * nt / 2) + (long long)nt;
      jc["euler"] = chi;
    }
    for (const Result& r : results) {
      json j;
      j["method"] = r.method;
      j["ran"] = r.ran;
      j["note"] = r.note;
      if (r.bytes) {
        j["bytes"] = r.bytes;
        j["bits_per_vertex"] = 8.0 * double(r.bytes) / double(nv);
        j["encode_ms"] = r.enc_s * 1000;
        j["encode_wall_ms"] = r.enc_wall * 1000;
        j["encode_peak_mb"] = r.enc_mb;
        j["encode_process"] = r.enc_child;
      }
      if (r.ran) {
        j["decode_ms"] = r.dec_s * 1000;
        j["decode_wall_ms"] = r.dec_wall * 1000;
        j["decode_peak_mb"] = r.dec_mb;
        j["decode_process"] = r.dec_child;
        j["decoded_vertices"] = r.dec_vertices;
        j["decoded_triangles"] = r.dec_triangles;
        j["matched"] = r.err.matched;
        j["unmatched"] = r.err.unmatched;
        j["max_error"] = r.err.max_err;
        j["rms_error"] = r.err.rms_err;
      }
      jc["methods"].push_back(j);
      if (!r.bytes) {
        std::fprintf(stderr, "  %-14s skipped: %s\n", r.method.c_str(), r.note.c_str());
        continue;
      }
      std::fprintf(stderr, "  %-14s %10zu B  %7.2f bpv  enc %8.1f ms  dec %8.1f ms CPU  err max %.2e rms %.2e  %s\n",
                   r.method.c_str(), r.bytes, 8.0 * double(r.bytes) / double(nv), r.enc_s * 1000, r.dec_s * 1000,
                   r.err.max_err, r.err.rms_err, r.note.c_str());
    }
    // Scratch files of this case are not kept.
    for (const std::string& f : {wrl, wrl + ".gz", glb, ply, base + "_cl7.drc", base + "_cl10.drc",
                                 base + "_meshopt.glb", base + "_meshopt.bin"})
      std::remove(f.c_str());
    return jc;
  }
};

void usage() {
  std::fprintf(stderr,
               "usage: isc_bench_peers [--out DIR] [--smoke] [--repeats N] [--only NAME[,NAME...]]\n"
               "  --out DIR      where results.json goes (default build/bench)\n"
               "  --smoke        only the small fuel volume (if present) and a 24^3 sphere, m = 4 and 8\n"
               "  --repeats N    best of N runs per timing (default 3; 1 with --smoke)\n"
               "  --only NAMES   only these cases (e.g. ch2_skin,torus_64)\n");
}

}  // namespace

int main(int argc, char** argv) {
  // Blocks of 1 MiB and more come from mmap and go back on free, so that each
  // step's peak RSS counts the memory it allocates (PeakMem).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  Bench b;
  b.opt.source_dir = ISC_SOURCE_DIR;
  b.opt.node_bin_dir = b.opt.source_dir + "/node_modules/.bin";
  std::vector<std::string> only;
  bool repeats_set = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      b.opt.out = argv[++i];
    } else if (a == "--smoke") {
      b.opt.smoke = true;
    } else if (a == "--repeats" && i + 1 < argc) {
      b.opt.repeats = std::max(1, std::atoi(argv[++i]));
      repeats_set = true;
    } else if (a == "--only" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string n;
      while (std::getline(ss, n, ',')) only.push_back(n);
    } else {
      usage();
      return a == "--help" || a == "-h" ? 0 : 1;
    }
  }
  if (b.opt.smoke && !repeats_set) b.opt.repeats = 1;
  mkdir(b.opt.out.c_str(), 0755);
  b.work = b.opt.out + "/peers_work";
  mkdir(b.work.c_str(), 0755);

  b.codecs = supported_codecs();
  b.have_gzip = on_path("gzip");
  b.have_draco_cli = on_path("draco_encoder");
#ifdef ISC_HAVE_DRACO
  b.have_draco_lib = true;
#endif
  b.have_node = on_path("node");
  b.have_gltfpack = access((b.opt.node_bin_dir + "/gltfpack").c_str(), X_OK) == 0;
  b.meshopt_script = b.opt.source_dir + "/tests/bench/peers/meshopt_decode.mjs";

  const std::string shared = std::string(ISC_SOURCE_DIR) + "/../shared/data/";
  const std::string mricron = "/usr/share/mricron/templates/";
  std::vector<CaseSpec> cases;
  auto real = [&](const std::string& name, const std::string& path, double iso) {
    if (exists(path)) cases.push_back({name, "real", path, "", 0, iso});
    else std::fprintf(stderr, "isc_bench_peers: skipping %s (%s absent)\n", name.c_str(), path.c_str());
  };
  if (b.opt.smoke) {
    real("fuel_50", shared + "fuel.nii.gz", 50);
    cases.push_back({"sphere_24", "implicit", "", "sphere", 24, 0});
  } else {
    real("ch2_skin_30", mricron + "ch2.nii.gz", 30);
    real("ch2_white_100", mricron + "ch2.nii.gz", 100);
    real("engine_80", shared + "engine.nii.gz", 80);
    real("heptane_30", shared + "heptane.nii.gz", 30);
    real("AVM_40", shared + "AVM.nii.gz", 40);
    real("CT_pitch_30", shared + "CT_pitch.nii.gz", 30);
    real("scct_60", shared + "scct.nii", 60);
    real("headsq_500", shared + "headsq.vti", 500);
    real("fuel_50", shared + "fuel.nii.gz", 50);
    for (const char* shape : {"torus", "genus3", "lattice", "sphere"})
      for (uint32_t n : {64u, 128u})
        cases.push_back({std::string(shape) + "_" + std::to_string(n), "implicit", "", shape, n, 0});
  }
  if (!only.empty()) {
    std::vector<CaseSpec> keep;
    for (const CaseSpec& c : cases)
      if (std::find(only.begin(), only.end(), c.name) != only.end()) keep.push_back(c);
    cases = keep;
  }

  json report;
  report["generator"] = std::string("isc_bench_peers (libisc ") + isc::kLibraryVersion + ")";
  report["smoke"] = b.opt.smoke;
  report["repeats"] = b.opt.repeats;
  for (isc::Codec c : b.codecs) report["isc_codecs"].push_back(codec_label(c));
  json tools;
  const std::string tmp = b.work + "/version.txt";
  tools["gzip"] = b.have_gzip ? first_line_of({"gzip", "--version"}, tmp) : "absent";
  tools["draco"] = b.have_draco_cli ? first_line_of({"sh", "-c", "dpkg-query -W -f '${Version}' draco"}, tmp) : "absent";
  tools["libdraco"] = b.have_draco_lib ? first_line_of({"sh", "-c", "dpkg-query -W -f '${Version}' libdraco-dev"}, tmp)
                                       : "absent (draco decode not measured)";
  tools["node"] = b.have_node ? first_line_of({"node", "--version"}, tmp) : "absent";
  tools["gltfpack"] = b.have_gltfpack ? first_line_of({b.opt.node_bin_dir + "/gltfpack", "-v"}, tmp) : "absent";
  tools["zlib"] = zlibVersion();
  report["tools"] = tools;
  for (const CaseSpec& cs : cases)
    for (int m : {4, 8}) {
      try {
        report["cases"].push_back(b.run_case(cs, m));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "isc_bench_peers: %s m=%d: %s\n", cs.name.c_str(), m, e.what());
        b.failed = true;
      }
    }
  const std::string out = b.opt.out + "/results.json";
  const std::string text = report.dump(1);
  write_all(out + ".tmp", text.data(), text.size());
  std::rename((out + ".tmp").c_str(), out.c_str());
  // The scratch folder held only this run's temporary files and tool logs.
  if (DIR* dir = opendir(b.work.c_str())) {
    while (dirent* e = readdir(dir))
      if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0)
        std::remove((b.work + "/" + e->d_name).c_str());
    closedir(dir);
  }
  rmdir(b.work.c_str());
  std::fprintf(stderr, "isc_bench_peers: wrote %s (%zu cases)\n", out.c_str(), report["cases"].size());
  return b.failed ? 1 : 0;
}

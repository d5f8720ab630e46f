// Encode and decode throughput of codec 1 (deflate) and codec 2 (context) on real volumes;
// from m = 8 also codec 2 with t-values by prediction only ("context-predicted", no
// voxel values, spec §6.4.8), to measure what voxel values cost in time.
//
//   build/bin/isc_bench                       # ch2 skin (30) and white matter (100), headsq, m = 4 and 8
//   build/bin/isc_bench --all                 # also every ../shared/data volume at its README isovalue
//   build/bin/isc_bench --volume F --iso V    # any volume
//   build/bin/isc_bench --codec context       # one codec only (deflate, context; default both)
//   build/bin/isc_bench --smoke               # the small fuel volume only (CI smoke run)
//
// Counters: vertices/s (decode: decoded and polygonized; entropy: the code
// list only, spec §6.1/§6.4 + §10.1-§10.3, with symbols/s = points + q-values
// per second), bits per vertex (whole file / crossed edges), file bytes.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "codec/codelist.h"
#include "isc/isc.h"
#include "isc/mesh_io.h"

namespace {

struct Case {
  std::string name, path;
  double iso;
  int tbits;
  isc::Codec codec = isc::kDefaultCodec;
  bool voxel_values = true;  // codec 2: the writer may code stream 2 as voxel values (§6.4.8)
};

isc::EncodeOptions options(const Case& c) {
  isc::EncodeOptions o;
  o.isovalues = {c.iso};
  o.tbits = c.tbits;
  o.codec = c.codec;
  o.voxel_values = c.voxel_values;
  return o;
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

void run_encode(benchmark::State& state, const isc::Volume* vol, Case c) {
  isc::EncodeOptions o = options(c);
  size_t bytes = 0, edges = 0;
  for (auto _ : state) {
    isc::File f = isc::encode(*vol, o);
    std::vector<uint8_t> b = isc::write_buffer(f);
    bytes = b.size();
    edges = f.surfaces[0].edge_count;
    benchmark::DoNotOptimize(b.data());
  }
  state.counters["voxels/s"] = benchmark::Counter(double(vol->voxel_count()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vertices/s"] = benchmark::Counter(double(edges), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bits/vertex"] = 8.0 * double(bytes) / double(edges ? edges : 1);
  state.counters["file_bytes"] = double(bytes);
}

void run_decode(benchmark::State& state, const isc::Volume* vol, Case c) {
  isc::EncodeOptions o = options(c);
  std::vector<uint8_t> b = isc::write_buffer(isc::encode(*vol, o));
  size_t verts = 0, tris = 0;
  for (auto _ : state) {
    isc::File f = isc::read_buffer(b.data(), b.size(), c.name);
    isc::Mesh m = isc::decode(f, 0);
    verts = m.vertex_count();
    tris = m.triangle_count();
    benchmark::DoNotOptimize(m.triangles.data());
  }
  state.counters["vertices/s"] = benchmark::Counter(double(verts), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["triangles"] = double(tris);
  state.counters["bits/vertex"] = 8.0 * double(b.size()) / double(verts ? verts : 1);
}

// Entropy decoding alone: the three streams into the code list (no polygonization).
void run_entropy(benchmark::State& state, const isc::Volume* vol, Case c) {
  isc::File f = isc::encode(*vol, options(c));
  const isc::Surface& s = f.surfaces[0];
  for (auto _ : state) {
    isc::detail::CodeList list = isc::detail::decode_code_list(f.grid, s, c.name);
    benchmark::DoNotOptimize(list.tcodes.data());
  }
  state.counters["vertices/s"] = benchmark::Counter(double(s.edge_count), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["symbols/s"] =
      benchmark::Counter(double(s.point_count) + double(s.edge_count), benchmark::Counter::kIsIterationInvariantRate);
  const double e = double(s.edge_count ? s.edge_count : 1);
  state.counters["octree_bpv"] = 8.0 * double(s.stream[0].size()) / e;
  state.counters["symbols_bpv"] = 8.0 * double(s.stream[1].size()) / e;
  state.counters["tvalues_bpv"] = 8.0 * double(s.stream[2].size()) / e;
}

// Mesh writers (OBJ with 9 significant digits, binary PLY) on the decoded surface.
void run_write(benchmark::State& state, const isc::Volume* vol, Case c, std::string ext) {
  isc::EncodeOptions o = options(c);
  isc::Mesh m = isc::decode(isc::encode(*vol, o), 0);
  char tmpl[] = "/tmp/isc_bench_XXXXXX";
  const std::string dir = mkdtemp(tmpl) ? tmpl : "/tmp";
  const std::string path = dir + "/mesh" + ext;
  isc::MeshWriteOptions wo;
  wo.overwrite = true;
  for (auto _ : state) isc::write_mesh(path, {{"iso", &m}}, wo);
  std::remove(path.c_str());
  rmdir(dir.c_str());
  state.counters["triangles/s"] =
      benchmark::Counter(double(m.triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool smoke = false, all = false;
  std::string volume_path, codec = "both";
  double iso = 0;
  for (int i = 0; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--smoke")) smoke = true;
    else if (!std::strcmp(argv[i], "--volume") && i + 1 < argc) volume_path = argv[++i];
    else if (!std::strcmp(argv[i], "--iso") && i + 1 < argc) iso = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--codec") && i + 1 < argc) codec = argv[++i];
    else if (!std::strcmp(argv[i], "--all")) all = true;
    else args.push_back(argv[i]);
  }
  std::vector<Case> cases;
  const std::string ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  const std::string fuel = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  if (!volume_path.empty()) {
    for (int m : {4, 8}) cases.push_back({volume_path, volume_path, iso, m});
  } else if (smoke) {
    if (exists(fuel)) cases.push_back({"fuel/50", fuel, 50, 4});
  } else {
    for (int m : {4, 8}) {
      if (exists(ch2)) {
        cases.push_back({"ch2/skin30", ch2, 30, m});
        cases.push_back({"ch2/wm100", ch2, 100, m});
      }
      const std::string hs = std::string(ISC_SHARED_DATA) + "/headsq.vti";
      if (exists(hs)) cases.push_back({"headsq/500", hs, 500, m});
      if (!all) continue;
      // ../shared/data/README.md isovalues (the issue 6 set, with ch2 above).
      const std::pair<const char*, double> shared[] = {{"engine.nii.gz", 80}, {"heptane.nii.gz", 30},
                                                       {"AVM.nii.gz", 40},    {"CT_pitch.nii.gz", 30},
                                                       {"scct.nii", 60},      {"fuel.nii.gz", 50}};
      for (const auto& [file, v] : shared) {
        const std::string path = std::string(ISC_SHARED_DATA) + "/" + file;
        std::string name = file;
        name = name.substr(0, name.find('.')) + "/" + std::to_string(int(v));
        if (exists(path)) cases.push_back({name, path, v, m});
      }
    }
  }
  if (codec != "both" && codec != "deflate" && codec != "context") {
    std::fprintf(stderr, "isc_bench: --codec must be deflate, context or both\n");
    return 1;
  }
  {
    std::vector<Case> both;
    for (Case c : cases) {
      for (isc::Codec k : {isc::Codec::Deflate, isc::Codec::Context}) {
        if (codec != "both" && codec != isc::codec_name(k)) continue;
        c.codec = k;
        both.push_back(c);
        // From m = 8 on the writer may take voxel values (§6.4.8); "context-predicted"
        // is the same surface with stream 2 by prediction only (--no-voxel-values).
        if (k == isc::Codec::Context && c.tbits >= 8) {
          Case p = c;
          p.voxel_values = false;
          both.push_back(p);
        }
      }
    }
    cases = both;
  }
  if (cases.empty()) {
    std::printf("isc_bench: no input volume found (ch2 from mricron-data, or ../shared/data); nothing to measure\n");
    return 0;
  }
  std::vector<isc::Volume*> volumes;
  std::vector<std::string> paths;
  for (const Case& c : cases) {
    isc::Volume* v = nullptr;  // one copy per volume file
    for (size_t i = 0; i < paths.size(); ++i)
      if (paths[i] == c.path) v = volumes[i];
    if (!v) {
      v = new isc::Volume(isc::read_volume(c.path));
      volumes.push_back(v);
      paths.push_back(c.path);
    }
    std::string suffix = c.name + "/m" + std::to_string(c.tbits) + "/" + isc::codec_name(c.codec) +
                         (c.codec == isc::Codec::Context && !c.voxel_values ? "-predicted" : "");
    benchmark::RegisterBenchmark(("encode/" + suffix).c_str(), run_encode, v, c)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("decode/" + suffix).c_str(), run_decode, v, c)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("entropy/" + suffix).c_str(), run_entropy, v, c)->Unit(benchmark::kMillisecond);
    for (std::string ext : {".obj", ".ply"})
      benchmark::RegisterBenchmark(("write" + ext + "/" + suffix).c_str(), run_write, v, c, ext)
          ->Unit(benchmark::kMillisecond);
  }
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (auto* v : volumes) delete v;
  return 0;
}

// Converter throughput on large surfaces: .isc -> .glb / .obj / .wrl (decode
// included) and a marching-cubes OBJ -> .isc (import + transcode + verify).
//
//   build/bin/isc_bench_convert            # ch2 skin (iso 30, m 8): ~0.55 M vertices, 1.1 M triangles
//   build/bin/isc_bench_convert --smoke    # the small fuel volume (CI smoke run)
//
// Counters: triangles/s, output bytes, and peak RSS of the process so far
// (ru_maxrss), to compare memory with the output size.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "isc/convert/mesh_export.h"
#include "isc/convert/mesh_import.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"

namespace {

double peak_rss_mb() {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;
}

size_t file_size(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 ? size_t(st.st_size) : 0;
}

std::string g_dir;

void run_export(benchmark::State& state, const isc::File* f, std::string ext) {
  const std::string out = g_dir + "/out" + ext;
  isc::convert::ExportOptions o;
  o.overwrite = true;
  size_t tris = 0;
  for (const isc::Surface& s : f->surfaces) tris += s.triangle_count;
  for (auto _ : state) isc::convert::export_file(*f, out, o);
  state.counters["triangles/s"] = benchmark::Counter(double(tris), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["output_MB"] = double(file_size(out)) / 1e6;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

void run_transcode(benchmark::State& state, const std::string* obj) {
  size_t tris = 0;
  for (auto _ : state) {
    isc::convert::ImportedMesh in = isc::convert::import_mesh(*obj);
    isc::convert::ToIscOptions o;
    o.method = isc::convert::Method::Transcode;
    isc::convert::ToIscReport r;
    isc::File f = isc::convert::to_isc(in, o, &r);
    tris = in.mesh.triangle_count();
    benchmark::DoNotOptimize(f.surfaces.data());
  }
  state.counters["triangles/s"] = benchmark::Counter(double(tris), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["input_MB"] = double(file_size(*obj)) / 1e6;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool smoke = false;
  for (int i = 0; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--smoke")) smoke = true;
    else args.push_back(argv[i]);
  }
  const std::string ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  const std::string fuel = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  std::string path = smoke ? fuel : ch2;
  double iso = smoke ? 50 : 30;
  if (file_size(path) == 0) {
    std::printf("isc_bench_convert: %s not found; nothing to measure\n", path.c_str());
    return 0;
  }
  char tmpl[] = "/tmp/isc_bench_convert_XXXXXX";
  if (!mkdtemp(tmpl)) return 1;
  g_dir = tmpl;
  isc::EncodeOptions eo;
  eo.isovalues = {iso};
  static isc::File file = isc::encode(isc::read_volume(path), eo);
  // The OBJ that the transcoder reads back: what an external tool would hold.
  static std::string obj = g_dir + "/source.obj";
  isc::convert::ExportOptions xo;
  xo.overwrite = true;
  isc::convert::export_file(file, obj, xo);
  for (std::string ext : {".glb", ".obj", ".wrl"})
    benchmark::RegisterBenchmark(("export" + ext).c_str(), run_export, &file, ext)->Unit(benchmark::kMillisecond);
  // Two surfaces (ch2 skin and white matter; fuel 50 and 150 with --smoke): export_file
  // decodes them on two threads.
  eo.isovalues = {iso, smoke ? 150.0 : 100.0};
  static isc::File two = isc::encode(isc::read_volume(path), eo);
  benchmark::RegisterBenchmark("export.glb/two_surfaces", run_export, &two, std::string(".glb"))
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();  // the helper thread's CPU time is not the main thread's
  benchmark::RegisterBenchmark("obj_to_isc/transcode", run_transcode, &obj)->Unit(benchmark::kMillisecond);
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::system(("rm -rf '" + g_dir + "'").c_str());
  return 0;
}

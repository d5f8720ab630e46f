// The command line of obj2isc, gltf2isc and vrml2isc: one driver, three thin
// entry points (each converters/tools/NAME.cpp calls run_import_tool). The
// work is isc::convert::import_mesh and isc::convert::to_isc; this file only
// parses arguments, maps errors to exit codes and prints the report.
//
//   NAME IN OUT.isc [--method auto|transcode|resample]
//        [--grid-origin X,Y,Z] [--grid-spacing X,Y,Z] [--grid-dims X,Y,Z]
//        [--resolution N | --voxel-size S] [--tbits M] [--reorient] [--force] [--quiet] [--json]
//
// --reorient throws the input's triangle orientation away and re-derives it
// with CGAL before converting (validate/topology_check.h, reorient_mesh):
// orient_polygon_soup, then orient_to_bound_a_volume for closed components;
// an open component keeps the orientation of most of its triangles.
//
// Errors are printed as "NAME: error: MESSAGE". Exit codes (as the isc tool):
// 0 ok, 1 usage (bad argument, wrong extension), 2 input (IN cannot be read,
// or cannot be converted by the chosen method), 3 output (exists without
// --force, cannot be written), 4 internal (a bug, out of memory).
// --json prints the report as one JSON object on stdout instead of text.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "isc/convert/mesh_import.h"
#include "util/path.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"
#include "tool_cli.h"
#include "tool_drivers.h"
#include "validate/topology_check.h"

namespace isc::convert::tool {

namespace {

std::string lower_ext(const std::string& path) { return isc::detail::lower_extension(path); }

const char* method_name(Method m) {
  switch (m) {
    case Method::Transcode: return "transcode";
    case Method::Resample: return "resample";
    default: return "auto";
  }
}

std::string num(double v) {
  if (std::isinf(v)) return "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string triple(const std::array<double, 3>& v) {
  return "(" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + ")";
}

// A one-line status on stderr when it is a terminal and --quiet is not given.
class Status {
 public:
  explicit Status(bool quiet) : on_(!quiet && ::isatty(2)) {}
  ~Status() { clear(); }
  void show(const std::string& s) {
    if (!on_) return;
    std::fprintf(stderr, "\r\033[K%s", s.c_str());
    std::fflush(stderr);
    shown_ = true;
  }
  void clear() {
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  bool on_, shown_ = false;
};

template <class T, size_t N>
bool take_triple(const std::vector<T>& v, const char* option, std::optional<std::array<T, N>>* out, std::string* error) {
  if (v.empty()) return true;
  if (v.size() != N) {
    *error = std::string(option) + " needs three values X,Y,Z";
    return false;
  }
  std::array<T, N> a{};
  std::copy(v.begin(), v.end(), a.begin());
  *out = a;
  return true;
}

}  // namespace

int run_import_tool(int argc, char** argv, const ImportToolSpec& spec) {
  const std::string tool = spec.name;
  auto print_error = [&](const std::string& message) { print_tool_error(spec.name, message); };

  CLI::App app{spec.description, tool};
  set_up_app(app, tool);
  app.footer(
      "Methods: 'transcode' re-codes a marching-cubes mesh whose vertices lie on the edges of a\n"
      "regular grid (inferred, or given by --grid-*); 'resample' samples the signed distance of a\n"
      "closed 2-manifold mesh on a grid (--resolution cells along the longest side, default 128,\n"
      "or --voxel-size) padded by 2 cells, and encodes its zero level set; 'auto' (default)\n"
      "transcodes when it can and resamples otherwise.\n"
      "Exit codes: 0 ok, 1 usage error, 2 input error (unreadable, or not convertible by the\n"
      "method), 3 output error (exists without --force, cannot write), 4 internal error.");

  std::string input, output, method = "auto";
  std::vector<double> origin, spacing;
  std::vector<uint32_t> dims;
  uint32_t resolution = 0;
  double voxel_size = 0;
  int tbits = isc::kDefaultTbits;
  bool force = false, quiet = false, json = false, reorient = false;
  app.add_option("input", input, spec.input_help)->required();
  app.add_option("output", output, "Output .isc file")->required();
  app.add_option("--method", method, "auto, transcode or resample")
      ->check(CLI::IsMember({"auto", "transcode", "resample"}))
      ->capture_default_str();
  app.add_option("--grid-origin", origin, "Grid origin X,Y,Z (world units)")->delimiter(',')->type_name("X,Y,Z");
  app.add_option("--grid-spacing", spacing, "Grid spacing X,Y,Z (world units)")->delimiter(',')->type_name("X,Y,Z");
  app.add_option("--grid-dims", dims, "Grid points X,Y,Z")->delimiter(',')->type_name("X,Y,Z");
  auto* res = app.add_option("--resolution", resolution, "Resample: cells along the longest side (default 128)")
                  ->check(CLI::Range(1u, 32763u))
                  ->type_name("N");
  auto* vox = app.add_option("--voxel-size", voxel_size, "Resample: voxel size (world units)")->type_name("S");
  res->excludes(vox);
  app.add_option("--tbits", tbits, "Bits per crossing parameter, 1..16")->check(CLI::Range(1, 16))->capture_default_str();
  app.add_flag("--reorient", reorient,
               "Re-derive the triangle orientation with CGAL before converting (orient_polygon_soup, "
               "orient_to_bound_a_volume for closed parts)");
  app.add_flag("-f,--force", force, "Overwrite an existing output");
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors (--json still prints its report)");
  app.add_flag("--json", json, "Print the report as JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  try {
    const std::string ext = lower_ext(input);
    if (std::find(spec.extensions.begin(), spec.extensions.end(), ext) == spec.extensions.end()) {
      std::string exts;
      for (const std::string& e : spec.extensions) exts += (exts.empty() ? "" : " or ") + e;
      print_error(input + ": " + tool + " reads " + exts + " files");
      return kExitUsage;
    }
    ToIscOptions options;
    options.method = method == "transcode" ? Method::Transcode : method == "resample" ? Method::Resample : Method::Auto;
    std::string bad;
    if (!take_triple(origin, "--grid-origin", &options.grid.origin, &bad) ||
        !take_triple(spacing, "--grid-spacing", &options.grid.spacing, &bad) ||
        !take_triple(dims, "--grid-dims", &options.grid.dims, &bad)) {
      print_error(bad);
      return kExitUsage;
    }
    if (options.grid.origin)
      for (double v : *options.grid.origin)
        if (!std::isfinite(v)) bad = "--grid-origin: values must be finite";
    if (options.grid.spacing)
      for (double v : *options.grid.spacing)
        if (!std::isfinite(v) || !(v > 0)) bad = "--grid-spacing: values must be finite and positive";
    if (options.grid.dims)
      for (uint32_t v : *options.grid.dims)
        if (v < 2 || v > 32768) bad = "--grid-dims: values must be 2..32768";
    if (res->count()) options.resolution = resolution;
    if (vox->count()) {
      if (!std::isfinite(voxel_size) || !(voxel_size > 0)) bad = "--voxel-size must be finite and positive";
      options.voxel_size = voxel_size;
    }
    if (options.method == Method::Transcode && (options.resolution || options.voxel_size)) {
      bad = "--resolution and --voxel-size apply to --method resample (or auto) only";
    }
    if (!bad.empty()) {
      print_error(bad);
      return kExitUsage;
    }
    options.tbits = tbits;
    if (!force) {  // fail before the (possibly long) conversion
      struct stat st;
      if (::lstat(output.c_str(), &st) == 0) {
        print_error(output + ": output exists; use --force to overwrite");
        return kExitOutput;
      }
    }

    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    Status status(quiet || json);
    const auto t0 = Clock::now();
    status.show("reading " + input + " ...");
    ImportedMesh mesh;
    try {
      mesh = import_mesh(input);
    } catch (const Error& e) {
      status.clear();
      const std::string msg = e.what();
      print_error(naming(input, msg));
      return e.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitInput;
    }
    std::optional<ReorientResult> reoriented;
    if (reorient) {
      status.show("reorienting " + input + " ...");
      reoriented = reorient_mesh(&mesh.mesh);
      mesh.notices.push_back("--reorient: reversed " + std::to_string(reoriented->reversed) + " of " +
                             std::to_string(mesh.mesh.triangle_count()) + " triangles");
      for (const std::string& n : reoriented->notices) mesh.notices.push_back(n);
    }
    const auto t1 = Clock::now();
    status.show("converting " + input + " ...");
    ToIscReport report;
    File file;
    try {
      file = to_isc(mesh, options, &report);
    } catch (const Error& e) {
      status.clear();
      const std::string msg = e.what();
      print_error(naming(input, msg));
      return e.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitInput;
    }
    const auto t2 = Clock::now();
    status.show("writing " + output + " ...");
    WriteOptions wo;
    wo.overwrite = force;
    try {
      write_file(output, file, wo);
    } catch (const Error& e) {
      status.clear();
      const std::string msg = e.what();
      print_error(naming(output, msg));
      return e.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitOutput;
    }
    const auto t3 = Clock::now();
    status.clear();
    struct stat st;
    const long long bytes = ::stat(output.c_str(), &st) == 0 ? (long long)st.st_size : -1;
    const Surface* s = file.surfaces.empty() ? nullptr : &file.surfaces[0];

    if (json) {
      nlohmann::json j;
      j["input"] = {{"path", input},
                    {"format", mesh.format},
                    {"vertices", mesh.mesh.vertex_count()},
                    {"triangles", mesh.mesh.triangle_count()},
                    {"notices", mesh.notices}};
      if (reoriented) {
        j["reorient"] = {{"reversed", reoriented->reversed},
                         {"closed_components", reoriented->closed_components},
                         {"open_components", reoriented->open_components}};
      } else {
        j["reorient"] = nullptr;
      }
      j["method"] = method_name(report.method);
      j["why"] = report.why;
      j["grid"] = {{"dims", report.dims}, {"origin", report.origin}, {"spacing", report.spacing}};
      if (report.method == Method::Transcode) {
        j["transcode"] = {{"input_vertices", report.input_vertices},
                          {"crossed_edges", report.crossed_edges},
                          {"guessed_edges", report.guessed_edges},
                          {"merged_vertices", report.merged_vertices},
                          {"topology_differences", report.topology_differences},
                          {"max_vertex_error", report.max_vertex_error}};
      } else {
        j["resample"] = {{"hausdorff", report.hausdorff}};
      }
      j["quantization_bound"] = report.quantization_bound;
      j["notices"] = report.notices;
      nlohmann::json out = {{"path", output}, {"bytes", bytes}};
      if (s) {
        out["vertices"] = s->edge_count;
        out["triangles"] = s->triangle_count;
        out["tbits"] = s->tbits;
      }
      j["output"] = out;
      j["seconds"] = {{"import", seconds(t0, t1)}, {"convert", seconds(t1, t2)}, {"write", seconds(t2, t3)}};
      std::printf("%s\n", j.dump(2).c_str());
    } else if (!quiet) {
      std::printf("%s: %s, %zu vertices, %zu triangles\n", input.c_str(), mesh.format.c_str(),
                  mesh.mesh.vertex_count(), mesh.mesh.triangle_count());
      for (const std::string& n : mesh.notices) std::printf("  notice: %s\n", n.c_str());
      std::printf("method: %s: %s\n", method_name(report.method), report.why.c_str());
      std::printf("grid: %u x %u x %u points, origin %s, spacing %s\n", report.dims[0], report.dims[1],
                  report.dims[2], triple(report.origin).c_str(), triple(report.spacing).c_str());
      if (report.method == Method::Transcode) {
        std::printf(
            "transcode: %zu input vertices, %zu crossed edges (%zu guessed), %zu merged vertices, "
            "%zu cells with other topology\n",
            report.input_vertices, report.crossed_edges, report.guessed_edges, report.merged_vertices,
            report.topology_differences);
        std::printf("max vertex error: %s (quantization bound %s)\n", num(report.max_vertex_error).c_str(),
                    num(report.quantization_bound).c_str());
      } else {
        const double h = std::max({report.spacing[0], report.spacing[1], report.spacing[2]});
        std::printf("hausdorff distance: %s (%s voxels); quantization bound %s\n", num(report.hausdorff).c_str(),
                    num(h > 0 ? report.hausdorff / h : 0).c_str(), num(report.quantization_bound).c_str());
      }
      for (const std::string& n : report.notices) std::printf("  notice: %s\n", n.c_str());
      if (s) {
        std::printf("%s: %lld bytes, %u vertices, %u triangles, tbits %d", output.c_str(), bytes, s->edge_count,
                    s->triangle_count, s->tbits);
        if (s->edge_count > 0 && bytes > 0) std::printf(", %.2f bits/vertex", 8.0 * double(bytes) / s->edge_count);
        std::printf("\n");
      }
      std::printf("time: import %.2f s, convert %.2f s, write %.2f s\n", seconds(t0, t1), seconds(t1, t2),
                  seconds(t2, t3));
    }
    return kExitOk;
  } catch (const std::bad_alloc&) {
    print_error("out of memory");
    return kExitInternal;
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
    return kExitInternal;
  }
}

}  // namespace isc::convert::tool


// isc validate: every structural rule of the spec (reading, §3-§7, and
// decoding every surface, §10-§11; the library raises one isc::ErrorCode per
// rule, §12), then with --topology the decoded meshes checked with CGAL
// (converters/src/validate/topology_check.h). Report and JSON keys: README.md.
// Several inputs are checked one after the other, each on its own; the exit
// code is the worst over them. The surfaces of a file are decoded (and, with
// --topology, checked) in parallel and reported in file order.
// Exit codes: 0 valid, 2 a structural rule is broken (the file is not valid),
// 5 a topology check failed, 1 usage (also --topology without the converters,
// --surface with several inputs).
#include <algorithm>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "isc/isc.h"
#include "util/parallel.h"
#ifdef ISC_HAVE_CONVERT
#include "validate/topology_check.h"
#endif

namespace isc::cli {
namespace {

using Json = nlohmann::ordered_json;

struct Failure {
  std::optional<size_t> surface;  // none: the file as a whole
  std::string check;              // stable identifier (README.md)
  std::string error;              // ErrorCode name (structural rules), empty for topology checks
  std::string message;
};

Json error_json(const isc::Error& e) {
  Json j;
  j["code"] = error_code_name(e.code());
  j["message"] = e.what();
  if (e.offset() >= 0) j["offset"] = e.offset();
  else j["offset"] = nullptr;
  return j;
}

struct SurfaceResult {
  size_t index = 0;
  double isovalue = 0;
  uint32_t edge_count = 0, triangle_count = 0;
  bool decoded = false;
  std::optional<isc::Error> error;
  size_t vertices = 0, triangles = 0;
#ifdef ISC_HAVE_CONVERT
  std::optional<convert::TopologyReport> topology;
#endif
};

#ifdef ISC_HAVE_CONVERT
// The topology checks of one surface, as failures; `counts` compares with the
// SURF chunk's edge_count (E) and triangle_count (T).
void topology_failures(const SurfaceResult& s, std::vector<Failure>* out) {
  const convert::TopologyReport& t = *s.topology;
  auto fail = [&](const char* check, const std::string& message) { out->push_back({s.index, check, "", message}); };
  if (t.vertices != s.edge_count)
    fail("vertex_count", format("%zu decoded vertices, edge_count E = %u (one vertex per crossed edge, §6, §11)",
                                t.vertices, s.edge_count));
  if (t.faces != s.triangle_count)
    fail("triangle_count", format("%zu decoded triangles, triangle_count T = %u (§6, §11)", t.faces, s.triangle_count));
  if (t.index_out_of_range) fail("index_range", format("%zu triangles index past the %zu vertices", t.index_out_of_range, t.vertices));
  if (t.repeated_index_faces)
    fail("degenerate_index", format("%zu degenerate triangles (a repeated vertex index)", t.repeated_index_faces));
  if (t.duplicate_faces) fail("duplicate_faces", format("%zu duplicate triangles (same three vertices)", t.duplicate_faces));
  if (t.isolated_vertices) fail("isolated_vertices", format("%zu vertices are in no triangle", t.isolated_vertices));
  if (!t.closed_except_on_boundary())
    fail("closed", format("%zu border edges (of one triangle) away from the boundary of the grid",
                          t.border_edges_off_boundary()));
  if (t.nonmanifold_edges) fail("manifold_edges", format("%zu edges of three or more triangles", t.nonmanifold_edges));
  if (t.nonmanifold_vertices)
    fail("manifold_vertices", format("%zu vertices where two or more fans of triangles meet", t.nonmanifold_vertices));
  if (t.inconsistent_edges)
    fail("orientation_consistent",
         format("%zu edges used twice in the same direction (inconsistent orientation)", t.inconsistent_edges));
  if (t.bounds_volume && !*t.bounds_volume)
    fail("bounds_volume", "the closed components do not bound a volume (CGAL does_bound_a_volume)");
  if (t.orientation && t.orientation->disagree())
    fail("orientation_agreement",
         format("CGAL's re-derived orientation disagrees on %zu of %zu triangles (%zu of %zu against the outward "
                "orientation of orient_to_bound_a_volume, %zu of %zu up to one sign per component)",
                t.orientation->disagree(), t.orientation->faces, t.orientation->outward_disagree,
                t.orientation->outward_faces, t.orientation->up_to_sign_disagree, t.orientation->up_to_sign_faces));
}

Json topology_json(const convert::TopologyReport& t, bool counts_match) {
  Json j;
  j["vertices"] = t.vertices;
  j["triangles"] = t.faces;
  j["edges"] = t.edges;
  j["counts_match"] = counts_match;
  j["nonfinite_vertices"] = t.nonfinite_vertices;
  j["index_out_of_range"] = t.index_out_of_range;
  j["repeated_index_faces"] = t.repeated_index_faces;
  j["zero_area_faces"] = t.zero_area_faces;
  j["duplicate_faces"] = t.duplicate_faces;
  j["isolated_vertices"] = t.isolated_vertices;
  j["border_edges"] = t.border_edges;
  j["border_edges_on_grid_boundary"] = t.border_edges_on_grid_boundary;
  j["border_edges_off_boundary"] = t.border_edges_off_boundary();
  j["closed"] = t.closed();
  j["closed_except_on_boundary"] = t.closed_except_on_boundary();
  j["nonmanifold_edges"] = t.nonmanifold_edges;
  j["nonmanifold_vertices"] = t.nonmanifold_vertices;
  j["manifold"] = t.manifold();
  j["inconsistent_edges"] = t.inconsistent_edges;
  j["consistently_oriented"] = t.consistently_oriented();
  j["polygon_mesh"] = t.polygon_mesh;
  if (t.bounds_volume) j["bounds_volume"] = *t.bounds_volume;
  else j["bounds_volume"] = nullptr;
  j["bounds_volume_note"] = t.bounds_volume_note;
  j["component_count"] = t.components.size();
  Json cs = Json::array();
  for (const convert::ComponentTopology& c : t.components) {
    Json cj;
    cj["vertices"] = c.vertices;
    cj["edges"] = c.edges;
    cj["triangles"] = c.faces;
    cj["border_loops"] = c.border_loops;
    cj["closed"] = c.closed;
    cj["euler"] = c.euler;
    if (c.genus) cj["genus"] = *c.genus;
    else cj["genus"] = nullptr;
    cs.push_back(cj);
  }
  j["components"] = cs;
  if (t.orientation) {
    const convert::OrientationCheck& o = *t.orientation;
    Json oj;
    oj["evaluated"] = o.evaluated;
    oj["triangles"] = o.faces;
    oj["agree"] = o.agree();
    oj["disagree"] = o.disagree();
    oj["absolute"] = o.absolute;
    oj["outward_triangles"] = o.outward_faces;
    oj["outward_agree"] = o.outward_agree;
    oj["outward_disagree"] = o.outward_disagree;
    oj["up_to_sign_triangles"] = o.up_to_sign_faces;
    oj["up_to_sign_agree"] = o.up_to_sign_agree;
    oj["up_to_sign_disagree"] = o.up_to_sign_disagree;
    oj["soup_oriented_without_duplication"] = o.soup_oriented_without_duplication;
    j["orientation"] = oj;
  } else {
    j["orientation"] = nullptr;
  }
  return j;
}

const char* ok(bool good) { return good ? "ok  " : "FAIL"; }

void print_topology(const SurfaceResult& s) {
  const convert::TopologyReport& t = *s.topology;
  std::printf("  counts      %s %zu vertices (edge_count E = %u), %zu triangles (triangle_count T = %u)\n",
              ok(t.vertices == s.edge_count && t.faces == s.triangle_count), t.vertices, s.edge_count, t.faces,
              s.triangle_count);
  if (t.index_out_of_range) {
    std::printf("  indices     FAIL %zu triangles index past the vertices (nothing else checked)\n", t.index_out_of_range);
    return;
  }
  std::printf("  degenerate  %s %zu with a repeated index\n", ok(t.repeated_index_faces == 0), t.repeated_index_faces);
  std::printf("  zero area   %s %zu triangles with collinear float positions (a warning: geometry, not topology)\n",
              t.zero_area_faces ? "warn" : "ok  ", t.zero_area_faces);
  std::printf("  duplicates  %s %zu duplicate triangles\n", ok(t.duplicate_faces == 0), t.duplicate_faces);
  std::printf("  isolated    %s %zu vertices in no triangle\n", ok(t.isolated_vertices == 0), t.isolated_vertices);
  std::printf("  closed      %s %zu border edges: %zu on the boundary of the grid (allowed), %zu elsewhere\n",
              ok(t.closed_except_on_boundary()), t.border_edges, t.border_edges_on_grid_boundary,
              t.border_edges_off_boundary());
  std::printf("  manifold    %s %zu non-manifold edges, %zu non-manifold vertices\n", ok(t.manifold()),
              t.nonmanifold_edges, t.nonmanifold_vertices);
  std::printf("  oriented    %s %zu inconsistently oriented edges\n", ok(t.consistently_oriented()), t.inconsistent_edges);
  if (t.bounds_volume)
    std::printf("  volume      %s the closed components %s a volume (CGAL does_bound_a_volume)\n", ok(*t.bounds_volume),
                *t.bounds_volume ? "bound" : "do not bound");
  else
    std::printf("  volume      -    %s\n", t.bounds_volume_note.c_str());
  size_t closed = 0;
  for (const auto& c : t.components) closed += c.closed;
  std::printf("  components  %zu (%zu closed, %zu open)%s\n", t.components.size(), closed, t.components.size() - closed,
              t.components.empty() ? "" : ", largest first:");
  const size_t shown = std::min<size_t>(t.components.size(), 5);
  for (size_t i = 0; i < shown; ++i) {
    const auto& c = t.components[i];
    std::printf("              %zu: %zu triangles, V %zu, E %zu, euler %lld, %s%s\n", i, c.faces, c.vertices, c.edges,
                c.euler, c.closed ? "closed" : format("open (%zu border loops)", c.border_loops).c_str(),
                c.genus ? format(", genus %lld", *c.genus).c_str() : "");
  }
  if (t.components.size() > shown) std::printf("              ... %zu more\n", t.components.size() - shown);
  if (t.orientation) {
    const auto& o = *t.orientation;
    if (o.absolute)
      std::printf("  reoriented  %s CGAL's re-derived orientation (orient_polygon_soup, orient_to_bound_a_volume) agrees "
                  "on %zu of %zu triangles\n",
                  ok(o.disagree() == 0), o.agree(), o.faces);
    else
      std::printf("  reoriented  %s CGAL's re-derived orientation (orient_polygon_soup) agrees on %zu of %zu triangles "
                  "up to one sign per component (open components: no outward orientation)\n",
                  ok(o.disagree() == 0), o.agree(), o.faces);
  } else if (t.nonfinite_vertices) {
    std::printf("  reoriented  -    not evaluated: %zu vertices with non-finite positions\n", t.nonfinite_vertices);
  }
}
#endif

}  // namespace

namespace {

// Threads for --topology. CGAL's structures for a mesh take about 750 bytes
// per triangle (ch2 skin, 1.09 M triangles: 817 MB peak), so at most as many
// surfaces are checked at once as fit, at 1 KiB per triangle of the largest
// and 64 MiB more each, in three quarters of the memory available
// (MemAvailable, Linux); at least one, at most one per core.
// When every surface has its own thread and a core is left for each, and
// twice the memory fits, each check also runs its orientation part on a
// second thread (TopologyOptions::parallel).
struct TopologyPlan {
  size_t workers;
  bool orientation_thread;
};
TopologyPlan topology_plan(const File& file, const std::vector<SurfaceResult>& results) {
  uint64_t largest = 0;
  for (const SurfaceResult& s : results) largest = std::max<uint64_t>(largest, file.surfaces[s.index].triangle_count);
  const uint64_t each = largest * 1024 + (uint64_t(64) << 20);
  uint64_t available_kib = 0;
  if (FILE* f = std::fopen("/proc/meminfo", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "MemAvailable: %" SCNu64 " kB", &available_kib) == 1) break;
    std::fclose(f);
  }
  const size_t n = results.size(), cores = std::max(1u, std::thread::hardware_concurrency());
  if (available_kib == 0) return {n, 2 * n <= cores};  // unknown: one per core
  const uint64_t budget = available_kib / 4 * 3 * 1024;
  const size_t workers = detail::workers_within_memory(n, each, budget);
  return {workers, workers == n && 2 * n <= cores && detail::workers_within_memory(2 * n, each, budget) == 2 * n};
}

// One input: its report (text on stdout, or its JSON object in *json), its
// first failure on stderr, and its exit code.
int validate_file(const std::string& input, const ValidateArgs& a, Json* json) {
  std::vector<Failure> failures;
  std::optional<isc::Error> read_error;
  File file;
  try {
    file = read_file(input);
  } catch (const isc::Error& e) {
    read_error = e;
    failures.push_back({std::nullopt, "read", error_code_name(e.code()), e.what()});
  }

  std::vector<SurfaceResult> results;
  if (!read_error) {
    const size_t count = file.surfaces.size();
    if (a.surface >= 0 && static_cast<size_t>(a.surface) >= count) {
      usage_error(format("--surface %d: %s has %zu surface%s", a.surface, input.c_str(), count, count == 1 ? "" : "s"));
    }
    Progress progress(a.quiet || a.json);
    for (size_t i = 0; i < count; ++i) {
      if (a.surface >= 0 && static_cast<size_t>(a.surface) != i) continue;
      SurfaceResult s;
      s.index = i;
      s.isovalue = file.surfaces[i].isovalue;
      s.edge_count = file.surfaces[i].edge_count;
      s.triangle_count = file.surfaces[i].triangle_count;
      results.push_back(std::move(s));
    }
    // Each surface on its own: decoded and, with --topology, its mesh checked,
    // on up to one thread per core (fewer with --topology when the meshes of
    // that many would not fit in memory), and reported in file order as one
    // after the other would be.
    const TopologyPlan plan = a.topology ? topology_plan(file, results) : TopologyPlan{results.size(), false};
    if (results.size() > 1)
      progress.show(format(a.topology ? "decoding and checking the topology of %zu surfaces ..." : "decoding %zu surfaces ...",
                           results.size()));
    else if (!results.empty())
      progress.show(format(a.topology ? "decoding and checking the topology of surface %zu/%zu ..." : "decoding surface %zu/%zu ...",
                           results[0].index + 1, count));
    // Anything but an isc::Error (out of memory, an internal error) goes to
    // the caller: the first one in file order.
    const std::vector<std::exception_ptr> other = detail::for_each_parallel(
        results.size(),
        [&](size_t n) {
          SurfaceResult& s = results[n];
          try {
            const Mesh mesh = decode(file, s.index);
            s.decoded = true;
            s.vertices = mesh.vertex_count();
            s.triangles = mesh.triangle_count();
#ifdef ISC_HAVE_CONVERT
            if (a.topology) {
              convert::TopologyOptions options;
              options.on_grid_boundary = convert::grid_boundary_vertices(file, s.index);
              options.on_grid_boundary.resize(mesh.vertex_count(), 0);  // vertices past E lie on no grid edge
              options.parallel = plan.orientation_thread;
              s.topology = convert::check_topology(mesh, options);
            }
#endif
          } catch (const isc::Error& e) {
            s.error = e;
          }
        },
        plan.workers);
    for (const std::exception_ptr& e : other)
      if (e) std::rethrow_exception(e);
    for (const SurfaceResult& s : results) {
      if (s.error) failures.push_back({s.index, "decode", error_code_name(s.error->code()), s.error->what()});
#ifdef ISC_HAVE_CONVERT
      if (s.topology) topology_failures(s, &failures);
#endif
    }
  }
  const bool structural_ok = !read_error && [&] {
    for (const auto& s : results)
      if (s.error) return false;
    return true;
  }();
  const bool valid = failures.empty();

  if (a.json) {
    Json& j = *json;
    j["file"] = input;
    j["valid"] = valid;
    j["structure_valid"] = structural_ok;
    j["topology_checked"] = a.topology;
    j["read"] = read_error ? error_json(*read_error) : Json(nullptr);
    Json surfaces = Json::array();
    for (const auto& s : results) {
      Json sj;
      sj["index"] = s.index;
      sj["isovalue"] = s.isovalue;
      sj["edge_count"] = s.edge_count;
      sj["triangle_count"] = s.triangle_count;
      sj["decoded"] = s.decoded;
      sj["error"] = s.error ? error_json(*s.error) : Json(nullptr);
      sj["vertices"] = s.vertices;
      sj["triangles"] = s.triangles;
#ifdef ISC_HAVE_CONVERT
      if (s.topology)
        sj["topology"] = topology_json(*s.topology, s.vertices == s.edge_count && s.triangles == s.triangle_count);
      else
        sj["topology"] = nullptr;
#else
      sj["topology"] = nullptr;
#endif
      surfaces.push_back(sj);
    }
    j["surfaces"] = surfaces;
    Json fj = Json::array();
    for (const Failure& f : failures) {
      Json x;
      x["surface"] = f.surface ? Json(*f.surface) : Json(nullptr);
      x["check"] = f.check;
      x["error"] = f.error.empty() ? Json(nullptr) : Json(f.error);
      x["message"] = f.message;
      fj.push_back(x);
    }
    j["failures"] = fj;
  } else if (!a.quiet) {
    std::printf("file %s\n", sanitize_text(input).c_str());
    if (read_error) {
      std::printf("read       FAIL %s: %s\n", error_code_name(read_error->code()), sanitize_text(read_error->what()).c_str());
    } else {
      std::printf("read       ok   grid %u x %u x %u, %zu surface%s, metadata and chunks valid (§3-§7)\n",
                  file.grid.dims[0], file.grid.dims[1], file.grid.dims[2], file.surfaces.size(),
                  file.surfaces.size() == 1 ? "" : "s");
    }
    for (const auto& s : results) {
      if (s.error) {
        std::printf("surface %zu  FAIL iso %s: %s: %s\n", s.index, shortest(s.isovalue).c_str(),
                    error_code_name(s.error->code()), sanitize_text(s.error->what()).c_str());
        continue;
      }
      std::printf("surface %zu  ok   iso %s: decodes (§10-§11) to %zu vertices, %zu triangles\n", s.index,
                  shortest(s.isovalue).c_str(), s.vertices, s.triangles);
#ifdef ISC_HAVE_CONVERT
      if (s.topology) print_topology(s);
#endif
    }
    if (valid) {
      std::printf("result     VALID%s\n", a.topology ? " (structure and topology)" : " (structure; --topology checks the meshes)");
    } else {
      std::printf("result     INVALID: %zu failure%s\n", failures.size(), failures.size() == 1 ? "" : "s");
      for (const Failure& f : failures) {
        std::printf("  %s%s%s%s: %s\n", f.surface ? format("surface %zu: ", *f.surface).c_str() : "", f.check.c_str(),
                    f.error.empty() ? "" : " ", f.error.empty() ? "" : ("(" + f.error + ")").c_str(),
                    sanitize_text(f.message).c_str());
      }
    }
  }
  std::fflush(stdout);
  if (!failures.empty()) {
    const Failure& f = failures.front();
    // The library's messages name the file, the field or offset and the rule (§N); the check and the
    // error code name follow in brackets.
    const std::string where = f.surface && f.error.empty() ? format("surface %zu: ", *f.surface) : std::string();
    std::fprintf(stderr, "isc: error: %s [%s%s%s]%s\n", with_path(input, where + f.message).c_str(), f.check.c_str(),
                 f.error.empty() ? "" : ": ", f.error.c_str(),
                 failures.size() > 1 ? format(" (and %zu more failures)", failures.size() - 1).c_str() : "");
  }
  if (!structural_ok) return kExitInput;
  if (!valid) return kExitCheck;
  return kExitOk;
}

}  // namespace

int run_validate(const ValidateArgs& a) {
#ifndef ISC_HAVE_CONVERT
  if (a.topology) {
    usage_error("--topology needs the converters (CGAL): this isc was built without them "
                "(configure with -DISC_BUILD_CONVERTERS=ON)");
  }
#endif
  if (a.surface >= 0 && a.inputs.size() > 1) {
    usage_error(format("--surface %d applies to one input; %zu were given", a.surface, a.inputs.size()));
  }
  // Every input is checked, whatever the others give. The exit code is the
  // worst over the inputs: 2 when any breaks a structural rule, else 5 when
  // any fails a topology check.
  Json reports = Json::array();
  size_t invalid = 0, check_failed = 0;
  for (size_t k = 0; k < a.inputs.size(); ++k) {
    if (k > 0 && !a.json && !a.quiet) std::printf("\n");
    Json j;
    const int rc = validate_file(a.inputs[k], a, &j);
    if (a.json) reports.push_back(std::move(j));
    invalid += rc == kExitInput;
    check_failed += rc == kExitCheck;
  }
  if (a.json) {
    // One input: its object; several: an array of their objects, in the order given.
    const Json& out = a.inputs.size() == 1 ? reports[0] : reports;
    std::printf("%s\n", out.dump(2, ' ', false, Json::error_handler_t::replace).c_str());
  } else if (!a.quiet && a.inputs.size() > 1) {
    const size_t n = a.inputs.size();
    std::printf("\nsummary    %zu files: %zu valid, %zu invalid (a structural rule broken)%s\n", n,
                n - invalid - check_failed, invalid,
                a.topology ? format(", %zu failing a topology check", check_failed).c_str() : "");
  }
  std::fflush(stdout);
  if (invalid) return kExitInput;
  if (check_failed) return kExitCheck;
  return kExitOk;
}

}  // namespace isc::cli

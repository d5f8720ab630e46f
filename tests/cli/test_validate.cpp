// `isc validate FILE... [--json] [--topology] [--surface N]` (README.md): every
// conformance vector (valid ones pass, invalid ones fail naming the manifest's
// rule; all in one run, as a user checks a folder), several inputs, the JSON
// report's keys, exit codes, and the "done when": the
// decoded isosurfaces of the real volumes are closed, manifold and
// consistently oriented, and CGAL's re-derived orientation agrees.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_util.h"
#include "isc/isc.h"

using namespace isc::clitest;
using Json = nlohmann::ordered_json;

namespace {

Json manifest() {
  std::ifstream in(std::string(ISC_SOURCE_DIR) + "/conformance/manifest.json");
  std::stringstream s;
  s << in.rdbuf();
  return Json::parse(s.str());
}

std::string vector_path(const Json& v) { return std::string(ISC_SOURCE_DIR) + "/conformance/" + v["file"].get<std::string>(); }

std::vector<std::string> keys_of(const Json& j) {
  std::vector<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.push_back(it.key());
  return k;
}

class Validate : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test_dir(); }
  RunResult isc(const std::vector<std::string>& args) const { return run(ISC_CLI, args, dir_); }
  std::string dir_;
};

// The vectors of the manifest, valid or invalid, and their paths.
std::vector<Json> vectors(bool valid) {
  std::vector<Json> out;
  const Json m = manifest();
  for (const Json& v : m["vectors"])
    if (v["valid"].get<bool>() == valid) out.push_back(v);
  return out;
}

std::vector<std::string> validate_args(const std::vector<Json>& vs, std::vector<std::string> options) {
  std::vector<std::string> args = {"validate"};
  for (const Json& v : vs) args.push_back(vector_path(v));
  args.insert(args.end(), options.begin(), options.end());
  return args;
}

// The text report of several inputs: one section per input, each starting
// "file PATH", in the order given, then the summary line.
std::vector<std::string> sections(const std::string& out) {
  std::vector<std::string> s;
  size_t at = out.rfind("file ", 0) == 0 ? 0 : out.find("\nfile ");
  while (at != std::string::npos) {
    const size_t begin = out[at] == '\n' ? at + 1 : at;
    const size_t next = out.find("\nfile ", begin);
    s.push_back(out.substr(begin, next == std::string::npos ? std::string::npos : next - begin));
    at = next;
  }
  return s;
}

// The text report of the vectors vs, all valid or all invalid: one section
// per vector in order, naming its file and the result (and, invalid, the
// manifest's error), then the summary line.
void expect_text_report(const std::string& out, const std::vector<Json>& vs, bool valid) {
  const std::vector<std::string> sec = sections(out);
  ASSERT_EQ(sec.size(), vs.size()) << out;
  for (size_t k = 0; k < vs.size(); ++k) {
    EXPECT_EQ(sec[k].rfind("file " + vector_path(vs[k]) + "\n", 0), 0u) << sec[k];
    EXPECT_NE(sec[k].find(valid ? "result     VALID" : "result     INVALID"), std::string::npos) << sec[k];
    if (!valid) {
      EXPECT_NE(sec[k].find(vs[k]["error"].get<std::string>()), std::string::npos) << sec[k];
    }
  }
  const std::string n = std::to_string(vs.size());
  EXPECT_NE(out.find("summary    " + n + " files: " + (valid ? n : "0") + " valid, " + (valid ? "0" : n) + " invalid"),
            std::string::npos)
      << out;
}

// The stderr line of one input's first failure: "isc: error: MESSAGE [CHECK: ERROR]".
std::string error_line(const std::string& err, const std::string& file) {
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("isc: error: " + file + ":", 0) == 0) return line;
  return "";
}

// All valid vectors in one run (each is checked on its own, README.md), as
// text and as JSON.
TEST_F(Validate, ValidVectorsPass) {
  const std::vector<Json> vs = vectors(true);
  ASSERT_GT(vs.size(), 40u);
  const RunResult text = isc(validate_args(vs, {}));
  EXPECT_EQ(text.rc, 0) << text.out << text.err;
  EXPECT_EQ(text.err, "");
  expect_text_report(text.out, vs, true);

  const RunResult r = isc(validate_args(vs, {"--json"}));
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json all = Json::parse(r.out);
  ASSERT_TRUE(all.is_array());
  ASSERT_EQ(all.size(), vs.size());
  for (size_t k = 0; k < vs.size(); ++k) {
    const Json& v = vs[k];
    const Json& j = all[k];
    const std::string file = vector_path(v);
    EXPECT_EQ(j["file"], file);
    EXPECT_TRUE(j["valid"].get<bool>()) << file;
    EXPECT_TRUE(j["failures"].empty()) << file;
    ASSERT_EQ(j["surfaces"].size(), v["surfaces"].size()) << file;
    for (size_t i = 0; i < j["surfaces"].size(); ++i) {
      EXPECT_EQ(j["surfaces"][i]["vertices"], v["surfaces"][i]["vertices"]) << file << " surface " << i;
      EXPECT_EQ(j["surfaces"][i]["triangles"], v["surfaces"][i]["triangles"]) << file << " surface " << i;
    }
  }
}

// All invalid vectors in one run: each fails with the manifest's rule, in
// its JSON object, its text section and its own stderr line.
TEST_F(Validate, InvalidVectorsFailNamingTheRule) {
  const std::vector<Json> vs = vectors(false);
  ASSERT_GT(vs.size(), 100u);
  const RunResult r = isc(validate_args(vs, {"--json"}));
  EXPECT_EQ(r.rc, 2) << "the files break structural rules";
  const Json all = Json::parse(r.out);
  ASSERT_TRUE(all.is_array());
  ASSERT_EQ(all.size(), vs.size());
  for (size_t k = 0; k < vs.size(); ++k) {
    const Json& v = vs[k];
    const Json& j = all[k];
    const std::string file = vector_path(v);
    const std::string error = v["error"].get<std::string>();
    EXPECT_EQ(j["file"], file);
    // stderr: the library's message (naming the file and the §) and [check: ErrorName].
    const std::string line = error_line(r.err, file);
    EXPECT_NE(line.find(": " + error + "]"), std::string::npos) << file << ": " << r.err;
    EXPECT_NE(line.find("§"), std::string::npos) << file << ": " << line;
    EXPECT_FALSE(j["valid"].get<bool>());
    EXPECT_FALSE(j["structure_valid"].get<bool>());
    ASSERT_FALSE(j["failures"].empty()) << file;
    const Json& f = j["failures"][0];
    EXPECT_EQ(f["error"], error) << file;
    if (v["stage"] == "read") {
      EXPECT_EQ(f["check"], "read") << file;
      EXPECT_TRUE(f["surface"].is_null());
      ASSERT_TRUE(j["read"].is_object()) << file;
      EXPECT_EQ(j["read"]["code"], error);
      EXPECT_TRUE(j["surfaces"].empty());
    } else {
      EXPECT_EQ(f["check"], "decode") << file;
      EXPECT_EQ(f["surface"], v["surface"]) << file;
      EXPECT_TRUE(j["read"].is_null());
      const size_t s = v["surface"].get<size_t>();
      ASSERT_GT(j["surfaces"].size(), s);
      ASSERT_TRUE(j["surfaces"][s]["error"].is_object()) << file;
      EXPECT_EQ(j["surfaces"][s]["error"]["code"], error);
      for (size_t i = 0; i < s; ++i) EXPECT_TRUE(j["surfaces"][i]["decoded"].get<bool>()) << file << " surface " << i;
    }
  }
  // The readable report names the rule too, in each file's section.
  const RunResult t = isc(validate_args(vs, {}));
  EXPECT_EQ(t.rc, 2);
  expect_text_report(t.out, vs, false);
}

// One input gives its object, as it always did; valid and invalid inputs
// mixed give the worst exit code, every file's report, and one stderr line
// per failing file; --surface applies to one input only.
TEST_F(Validate, SeveralInputs) {
  const std::string good = std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc";
  const std::string bad = std::string(ISC_SOURCE_DIR) + "/conformance/invalid/chunk_crc.isc";
  const std::string missing = dir_ + "/missing.isc";
  const RunResult one = isc({"validate", good, "--json"});
  ASSERT_EQ(one.rc, 0) << one.err;
  EXPECT_TRUE(Json::parse(one.out).is_object());
  const RunResult single_array = isc({"validate", good, good, "--json"});
  ASSERT_EQ(single_array.rc, 0) << single_array.err;
  const Json two = Json::parse(single_array.out);
  ASSERT_TRUE(two.is_array());
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], two[1]);
  EXPECT_EQ(two[0], Json::parse(one.out));

  const RunResult mixed = isc({"validate", bad, good, missing});
  EXPECT_EQ(mixed.rc, 2) << "one broken file makes the run fail, whatever its position";
  const std::vector<std::string> sec = sections(mixed.out);
  ASSERT_EQ(sec.size(), 3u) << mixed.out;
  EXPECT_NE(sec[0].find("result     INVALID"), std::string::npos) << sec[0];
  EXPECT_NE(sec[1].find("result     VALID"), std::string::npos) << sec[1];
  EXPECT_NE(sec[2].find("result     INVALID"), std::string::npos) << sec[2];
  EXPECT_NE(mixed.out.find("summary    3 files: 1 valid, 2 invalid"), std::string::npos) << mixed.out;
  EXPECT_NE(error_line(mixed.err, bad).find("[read: ChunkCrc]"), std::string::npos) << mixed.err;
  EXPECT_NE(error_line(mixed.err, missing).find("[read: Io]"), std::string::npos) << mixed.err;
  EXPECT_EQ(error_line(mixed.err, good), "") << mixed.err;
  EXPECT_EQ(isc({"validate", good, bad}).rc, 2);
  EXPECT_EQ(isc({"validate", good, good}).rc, 0);

  const RunResult quiet = isc({"validate", good, bad, "--quiet"});
  EXPECT_EQ(quiet.rc, 2);
  EXPECT_EQ(quiet.out, "");
  EXPECT_NE(error_line(quiet.err, bad), "") << quiet.err;

  const RunResult surface = isc({"validate", good, good, "--surface", "0"});
  EXPECT_EQ(surface.rc, 1);
  EXPECT_NE(surface.err.find("--surface 0 applies to one input; 2 were given"), std::string::npos) << surface.err;
  EXPECT_EQ(surface.out, "");
}

// The surfaces of a file are decoded in parallel (without --topology) and
// reported in file order, each as when it is checked alone (--surface N, one
// surface, decoded on the calling thread). Two of five surfaces of
// multi_surface.isc are broken (one triangle more in triangle_count: a
// decode error, §6 rule 7 still holds); the first failure named is the
// lower one.
TEST_F(Validate, SurfacesDecodedInParallelReportAsAlone) {
  isc::File f = isc::read_file(std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc");
  ASSERT_EQ(f.surfaces.size(), 5u);
  ASSERT_GT(f.surfaces[4].edge_count, 0u);
  for (size_t k : {size_t(1), size_t(4)}) f.surfaces[k].triangle_count += 1;
  const std::string path = dir_ + "/two_bad.isc";
  {
    const std::vector<uint8_t> bytes = isc::write_buffer(f);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  const auto surface_line = [](const std::string& out, size_t k) {
    const std::string key = "surface " + std::to_string(k) + "  ";
    const size_t at = out.find(key);
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  const RunResult all = isc({"validate", path});
  EXPECT_EQ(all.rc, 2) << all.err;
  for (size_t k = 0; k < 5; ++k) {
    const RunResult alone = isc({"validate", path, "--surface", std::to_string(k)});
    EXPECT_EQ(alone.rc, k == 1 || k == 4 ? 2 : 0) << alone.err;
    const std::string line = surface_line(all.out, k);
    EXPECT_NE(line, "") << all.out;
    EXPECT_EQ(line, surface_line(alone.out, k)) << all.out;
    EXPECT_EQ(line.find("ok"), k == 1 || k == 4 ? std::string::npos : size_t(11)) << line;
  }
  EXPECT_NE(all.err.find("surface 1"), std::string::npos) << all.err;
  EXPECT_NE(all.err.find("[decode: TriangleCount] (and 1 more failures)"), std::string::npos) << all.err;
  const Json j = Json::parse(isc({"validate", path, "--json"}).out);
  ASSERT_EQ(j["surfaces"].size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(j["surfaces"][k]["index"], k);
    EXPECT_EQ(j["surfaces"][k]["error"].is_null(), k != 1 && k != 4) << j["surfaces"][k].dump();
  }
  EXPECT_EQ(j["surfaces"][1]["error"]["code"], "TriangleCount");
  EXPECT_EQ(j["surfaces"][4]["error"]["code"], "TriangleCount");
  EXPECT_EQ(j["failures"].size(), 2u);
  EXPECT_EQ(j["failures"][0]["surface"], 1);
  EXPECT_EQ(j["failures"][1]["surface"], 4);
}

// With --topology too, the surfaces of a file are decoded and checked in
// parallel and each reported as when it is checked alone.
TEST_F(Validate, TopologyCheckedInParallelReportsAsAlone) {
  isc::File f = isc::read_file(std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc");
  ASSERT_EQ(f.surfaces.size(), 5u);
  f.surfaces[1].triangle_count += 1;
  const std::string path = dir_ + "/one_bad.isc";
  {
    const std::vector<uint8_t> bytes = isc::write_buffer(f);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  const RunResult all = isc({"validate", path, "--topology", "--json"});
  EXPECT_EQ(all.rc, 2) << all.err;
  const Json j = Json::parse(all.out);
  ASSERT_EQ(j["surfaces"].size(), 5u);
  size_t checked = 0;
  for (size_t k = 0; k < 5; ++k) {
    const RunResult alone = isc({"validate", path, "--topology", "--json", "--surface", std::to_string(k)});
    EXPECT_EQ(alone.rc, k == 1 ? 2 : 0) << alone.err;
    const Json a = Json::parse(alone.out);
    ASSERT_EQ(a["surfaces"].size(), 1u);
    EXPECT_EQ(j["surfaces"][k], a["surfaces"][0]) << "surface " << k;
    EXPECT_EQ(j["surfaces"][k]["topology"].is_object(), k != 1) << "surface " << k;
    checked += j["surfaces"][k]["topology"].is_object();
  }
  EXPECT_EQ(checked, 4u);
  ASSERT_EQ(j["failures"].size(), 1u);
  EXPECT_EQ(j["failures"][0]["surface"], 1);
  EXPECT_EQ(j["failures"][0]["error"], "TriangleCount");
  const RunResult text = isc({"validate", path, "--topology"});
  EXPECT_EQ(text.rc, 2);
  EXPECT_NE(text.err.find("surface 1"), std::string::npos) << text.err;
}

TEST_F(Validate, JsonKeys) {
  const std::string file = std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc";
  const RunResult r = isc({"validate", file, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(keys_of(j), (std::vector<std::string>{"file", "valid", "structure_valid", "topology_checked", "read",
                                                   "surfaces", "failures"}));
  EXPECT_EQ(j["file"], file);
  EXPECT_FALSE(j["topology_checked"].get<bool>());
  ASSERT_GE(j["surfaces"].size(), 2u);
  EXPECT_EQ(keys_of(j["surfaces"][0]), (std::vector<std::string>{"index", "isovalue", "edge_count", "triangle_count",
                                                                  "decoded", "error", "vertices", "triangles",
                                                                  "topology"}));
  EXPECT_TRUE(j["surfaces"][0]["topology"].is_null());

  const RunResult bad = isc({"validate", std::string(ISC_SOURCE_DIR) + "/conformance/invalid/chunk_crc.isc", "--json"});
  ASSERT_EQ(bad.rc, 2);
  const Json b = Json::parse(bad.out);
  EXPECT_EQ(keys_of(b["read"]), (std::vector<std::string>{"code", "message", "offset"}));
  EXPECT_TRUE(b["read"]["offset"].is_number_integer());
  EXPECT_EQ(keys_of(b["failures"][0]), (std::vector<std::string>{"surface", "check", "error", "message"}));
}

TEST_F(Validate, SurfaceOptionAndUsageErrors) {
  const std::string file = std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc";
  const RunResult one = isc({"validate", file, "--json", "--surface", "1"});
  ASSERT_EQ(one.rc, 0) << one.err;
  const Json j = Json::parse(one.out);
  ASSERT_EQ(j["surfaces"].size(), 1u);
  EXPECT_EQ(j["surfaces"][0]["index"], 1);
  const RunResult beyond = isc({"validate", file, "--surface", "99"});
  EXPECT_EQ(beyond.rc, 1);
  EXPECT_NE(beyond.err.find("--surface 99"), std::string::npos) << beyond.err;
  EXPECT_EQ(isc({"validate"}).rc, 1);
  const RunResult missing = isc({"validate", dir_ + "/missing.isc"});
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.err.find("missing.isc"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("Io]"), std::string::npos) << missing.err;
  const RunResult quiet = isc({"validate", file, "--quiet"});
  EXPECT_EQ(quiet.rc, 0);
  EXPECT_EQ(quiet.out, "");
}

#ifdef ISC_CLI_HAS_TOPOLOGY

const std::vector<std::string> kTopologyKeys = {
    "vertices", "triangles", "edges", "counts_match", "nonfinite_vertices", "index_out_of_range",
    "repeated_index_faces", "zero_area_faces", "duplicate_faces", "isolated_vertices", "border_edges",
    "border_edges_on_grid_boundary", "border_edges_off_boundary", "closed", "closed_except_on_boundary",
    "nonmanifold_edges", "nonmanifold_vertices", "manifold", "inconsistent_edges", "consistently_oriented",
    "polygon_mesh", "bounds_volume", "bounds_volume_note", "component_count", "components", "orientation"};

// The decoded mesh of every valid vector passes the topology checks: closed
// except on the grid boundary, manifold, oriented, exactly E vertices and T
// triangles, CGAL's orientation agrees.
TEST_F(Validate, TopologyOfValidVectors) {
  size_t checked = 0;
  const std::vector<Json> vs = vectors(true);
  const RunResult r = isc(validate_args(vs, {"--topology", "--json"}));
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json all = Json::parse(r.out);
  ASSERT_EQ(all.size(), vs.size());
  for (size_t k = 0; k < vs.size(); ++k) {
    const std::string file = vector_path(vs[k]);
    const Json& j = all[k];
    EXPECT_EQ(j["file"], file);
    EXPECT_TRUE(j["valid"].get<bool>()) << file;
    EXPECT_TRUE(j["topology_checked"].get<bool>());
    for (const Json& s : j["surfaces"]) {
      const Json& t = s["topology"];
      ASSERT_TRUE(t.is_object()) << file;
      EXPECT_EQ(keys_of(t), kTopologyKeys);
      EXPECT_TRUE(t["counts_match"].get<bool>()) << file;
      EXPECT_EQ(t["vertices"], s["edge_count"]) << file;
      EXPECT_EQ(t["triangles"], s["triangle_count"]) << file;
      EXPECT_TRUE(t["closed_except_on_boundary"].get<bool>()) << file;
      EXPECT_TRUE(t["manifold"].get<bool>()) << file;
      EXPECT_TRUE(t["consistently_oriented"].get<bool>()) << file;
      EXPECT_EQ(t["duplicate_faces"], 0) << file;
      EXPECT_EQ(t["repeated_index_faces"], 0) << file;
      if (t["triangles"].get<size_t>() > 0 && t["nonfinite_vertices"] == 0) {
        ASSERT_TRUE(t["orientation"].is_object()) << file;
        EXPECT_EQ(t["orientation"]["disagree"], 0) << file;
        EXPECT_EQ(t["orientation"]["agree"], t["triangles"]) << file;
      }
      size_t faces = 0;
      for (const Json& c : t["components"]) faces += c["triangles"].get<size_t>();
      EXPECT_EQ(faces, t["triangles"].get<size_t>()) << file;
      EXPECT_EQ(t["component_count"], t["components"].size());
      ++checked;
    }
  }
  EXPECT_GT(checked, 50u);
}

TEST_F(Validate, TopologyReportOfAClosedSurface) {
  // single_voxel_closed: one octahedron-like closed component of genus 0.
  const std::string file = std::string(ISC_SOURCE_DIR) + "/conformance/valid/single_voxel_closed.isc";
  const RunResult r = isc({"validate", file, "--topology", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json t = Json::parse(r.out)["surfaces"][0]["topology"];
  EXPECT_TRUE(t["closed"].get<bool>());
  EXPECT_EQ(t["border_edges"], 0);
  EXPECT_EQ(t["bounds_volume"], true);
  ASSERT_EQ(t["components"].size(), 1u);
  EXPECT_EQ(t["components"][0]["euler"], 2);
  EXPECT_EQ(t["components"][0]["genus"], 0);
  EXPECT_EQ(t["components"][0]["closed"], true);
  EXPECT_EQ(keys_of(t["components"][0]),
            (std::vector<std::string>{"vertices", "edges", "triangles", "border_loops", "closed", "euler", "genus"}));
  const Json& o = t["orientation"];
  EXPECT_EQ(keys_of(o), (std::vector<std::string>{"evaluated", "triangles", "agree", "disagree", "absolute",
                                                  "outward_triangles", "outward_agree", "outward_disagree",
                                                  "up_to_sign_triangles", "up_to_sign_agree", "up_to_sign_disagree",
                                                  "soup_oriented_without_duplication"}));
  EXPECT_TRUE(o["absolute"].get<bool>());
  EXPECT_EQ(o["outward_agree"], t["triangles"]);
  const RunResult text = isc({"validate", file, "--topology"});
  EXPECT_EQ(text.rc, 0);
  EXPECT_NE(text.out.find("orient_to_bound_a_volume) agrees"), std::string::npos) << text.out;
}

// An open surface: border edges only on the grid boundary, orientation up to
// one sign per component, no bounds-volume verdict.
TEST_F(Validate, TopologyReportOfASurfaceOnTheGridBoundary) {
  const std::string file = std::string(ISC_SOURCE_DIR) + "/conformance/valid/halfspace.isc";
  const RunResult r = isc({"validate", file, "--topology", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json t = Json::parse(r.out)["surfaces"][0]["topology"];
  EXPECT_FALSE(t["closed"].get<bool>());
  EXPECT_GT(t["border_edges"].get<size_t>(), 0u);
  EXPECT_EQ(t["border_edges_on_grid_boundary"], t["border_edges"]);
  EXPECT_TRUE(t["bounds_volume"].is_null());
  EXPECT_FALSE(t["orientation"]["absolute"].get<bool>());
  EXPECT_EQ(t["orientation"]["up_to_sign_agree"], t["triangles"]);
}

// The "done when": real volumes, encoded with --close (and the small
// ones without, where surfaces end on the volume boundary).
struct RealVolume {
  const char* name;
  std::string path;
  const char* iso;
  bool close;
};

void PrintTo(const RealVolume& v, std::ostream* os) { *os << v.name << " (" << v.path << ", iso " << v.iso << ")"; }

class ValidateReal : public Validate, public ::testing::WithParamInterface<RealVolume> {};

TEST_P(ValidateReal, ClosedManifoldOrientedAndCgalAgrees) {
  const RealVolume& p = GetParam();
  if (!exists(p.path)) GTEST_SKIP() << p.path << " is absent";
  const std::string out = dir_ + "/" + p.name + ".isc";
  std::vector<std::string> args = {"encode", p.path, "--iso", p.iso, "-o", out, "--quiet", "--force"};
  if (p.close) args.push_back("--close");
  const RunResult e = isc(args);
  ASSERT_EQ(e.rc, 0) << e.err;
  const RunResult r = isc({"validate", out, "--topology", "--json"});
  ASSERT_EQ(r.rc, 0) << r.out.substr(0, 2000) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_TRUE(j["valid"].get<bool>());
  ASSERT_EQ(j["surfaces"].size(), 1u);
  const Json& t = j["surfaces"][0]["topology"];
  EXPECT_GT(t["triangles"].get<size_t>(), 1000u);
  EXPECT_TRUE(t["counts_match"].get<bool>());
  EXPECT_TRUE(t["manifold"].get<bool>());
  EXPECT_TRUE(t["consistently_oriented"].get<bool>());
  EXPECT_TRUE(t["polygon_mesh"].get<bool>());
  EXPECT_EQ(t["duplicate_faces"], 0);
  EXPECT_EQ(t["repeated_index_faces"], 0);
  EXPECT_EQ(t["isolated_vertices"], 0);
  EXPECT_TRUE(t["closed_except_on_boundary"].get<bool>());
  EXPECT_EQ(t["orientation"]["disagree"], 0);
  EXPECT_EQ(t["orientation"]["agree"], t["triangles"]);
  if (p.close) {
    EXPECT_TRUE(t["closed"].get<bool>());
    EXPECT_EQ(t["bounds_volume"], true);
    EXPECT_TRUE(t["orientation"]["absolute"].get<bool>()) << "orient_to_bound_a_volume applies to a closed mesh";
    for (const Json& c : t["components"]) {
      EXPECT_TRUE(c["closed"].get<bool>());
      EXPECT_FALSE(c["genus"].is_null());
      EXPECT_EQ(c["euler"].get<long long>(), 2 - 2 * c["genus"].get<long long>());
    }
  }
}

const std::string kData = ISC_SHARED_DATA;
INSTANTIATE_TEST_SUITE_P(
    Data, ValidateReal,
    ::testing::Values(RealVolume{"ch2_close", "/usr/share/mricron/templates/ch2.nii.gz", "30", true},
                      RealVolume{"headsq_close", kData + "/headsq.vti", "500", true},
                      RealVolume{"headsq", kData + "/headsq.vti", "500", false},
                      RealVolume{"engine_close", kData + "/engine.nii.gz", "80", true},
                      RealVolume{"heptane_close", kData + "/heptane.nii.gz", "30", true},
                      RealVolume{"fuel_close", kData + "/fuel.nii.gz", "50", true},
                      RealVolume{"fuel", kData + "/fuel.nii.gz", "50", false},
                      RealVolume{"AVM_close", kData + "/AVM.nii.gz", "40", true},
                      RealVolume{"CT_pitch_close", kData + "/CT_pitch.nii.gz", "30", true},
                      RealVolume{"scct_close", kData + "/scct.nii", "60", true},
                      RealVolume{"scct", kData + "/scct.nii", "60", false}),
    [](const ::testing::TestParamInfo<RealVolume>& info) { return std::string(info.param.name); });

#else

TEST_F(Validate, TopologyNeedsTheConverters) {
  const RunResult r = isc({"validate", std::string(ISC_SOURCE_DIR) + "/conformance/valid/voxel_u8.isc", "--topology"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("converters"), std::string::npos) << r.err;
}

#endif

}  // namespace

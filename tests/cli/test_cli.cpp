// Tests of the `isc` command line tool (build/bin/isc), run as a separate
// process: exit codes, messages, refusal to overwrite, and agreement between
// `isc info --json` and the decoded meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "isc/isc.h"

using namespace isc::clitest;
using Json = nlohmann::json;

namespace {

// A blob in a 16 x 14 x 12 u8 volume: 255 at the centre, falling off with the
// distance, so isovalues 100 and 180 give two nested closed surfaces.
std::string blob_u8() {
  std::string v;
  for (int k = 0; k < 12; ++k) {
    for (int j = 0; j < 14; ++j) {
      for (int i = 0; i < 16; ++i) {
        const double dx = i - 7.3, dy = (j - 6.6) * 1.2, dz = k - 5.4;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        v += static_cast<char>(static_cast<unsigned char>(std::clamp(255.0 - 28.0 * r, 0.0, 255.0)));
      }
    }
  }
  return v;
}

// `isc info` counts E crossed edges; the decoded mesh has exactly one vertex
// per crossed edge (§11).
::testing::AssertionResult vertex_count_fits(uint64_t decoded, const Json& surface) {
  const uint64_t e = surface["vertices"].get<uint64_t>();
  if (decoded == e) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << decoded << " decoded vertices for " << e << " crossed edges";
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_dir();
    raw_ = path("blob.raw");
    write_bytes(raw_, blob_u8());
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  RunResult isc(const std::vector<std::string>& args) const { return run(ISC_CLI, args, dir_); }
  // Encodes the blob at the given isovalues into `out`; asserts success.
  void encode_blob(const std::string& out, const std::string& iso = "100,180",
                   std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8",
                                      "--iso",  iso,  "-o",         out,        "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = isc(args);
    ASSERT_EQ(r.rc, 0) << r.err;
    ASSERT_EQ(r.out, "");
    ASSERT_EQ(r.err, "");
  }
  Json info_json(const std::string& file) const {
    const RunResult r = isc({"info", file, "--json"});
    EXPECT_EQ(r.rc, 0) << r.err;
    return Json::parse(r.out);
  }

  std::string dir_, raw_;
};

TEST_F(Cli, Version) {
  const RunResult r = isc({"--version"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find(std::string("libisc ") + isc::kLibraryVersion), std::string::npos) << r.out;
}

TEST_F(Cli, HelpExitsZero) {
  const RunResult r = isc({"--help"});
  EXPECT_EQ(r.rc, 0);
  for (const char* cmd : {"encode", "decode", "info"}) EXPECT_NE(r.out.find(cmd), std::string::npos);
  EXPECT_EQ(isc({"encode", "--help"}).rc, 0);
}

TEST_F(Cli, EncodePrintsSummaryPerSurface) {
  const RunResult r = isc({"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "100,180", "-o",
                           path("a.isc")});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("surface 0: iso 100"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("surface 1: iso 180"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bits per vertex"), std::string::npos) << r.out;
  // stderr is not a terminal: no progress, nothing at all.
  EXPECT_EQ(r.err, "");
}

// --array picks a point array of a VTK file (VTK's own fixture: the bit array
// "flags" behind the active scalars); a wrong one, or --array where a format
// holds one array, is a usage error (exit 1).
TEST_F(Cli, EncodeArrayOption) {
  const std::string vtk = std::string(ISC_VTK_FIXTURES) + "/scalars_among_attributes_binary.vtk";
  RunResult r = isc({"encode", vtk, "--array", "flags", "--iso", "0.5", "-o", path("flags.isc")});
  ASSERT_EQ(r.rc, 0) << r.err;
  r = isc({"info", path("flags.isc")});
  EXPECT_NE(r.out.find("voxel type u8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("array 'flags'"), std::string::npos) << r.out;
  r = isc({"encode", vtk, "--array", "velocity", "--iso", "0.5", "-o", path("v.isc")});
  EXPECT_EQ(r.rc, 1);  // a wrong argument: usage
  EXPECT_NE(r.err.find("'velocity' is not a one-component numeric array (3 components)"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("v.isc")));
  r = isc({"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--array", "a", "--iso", "1", "-o",
           path("r.isc")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--array is for VTK (.vti, .vtk) and Gaussian cube files, not for raw voxels"),
            std::string::npos)
      << r.err;
}

// Progress appears only on a terminal: run under script(1), which gives the
// command a pseudo-terminal and copies what it prints to our stdout.
TEST_F(Cli, ProgressOnlyOnTerminal) {
  if (!exists("/usr/bin/script")) GTEST_SKIP() << "script(1) not installed";
  const std::string cmd = std::string("'") + ISC_CLI + "' encode '" + raw_ +
                          "' --raw-dims 16,14,12 --raw-type u8 --iso 100,180 --force -o '" + path("tty.isc") + "'";
  RunResult r = run("/usr/bin/script", {"-q", "-e", "-c", cmd, "/dev/null"}, dir_);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("isc: encoding surface 1/2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("isc: encoding surface 2/2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("surface 1: iso 180"), std::string::npos) << r.out;
  r = run("/usr/bin/script", {"-q", "-e", "-c", cmd + " --quiet", "/dev/null"}, dir_);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("isc:"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("surface"), std::string::npos) << r.out;
}

TEST_F(Cli, DecodeAllFormatsAgreeWithInfo) {
  const std::string isc_file = path("blob.isc");
  encode_blob(isc_file);
  const Json info = info_json(isc_file);
  ASSERT_EQ(info["surfaces"].size(), 2u);

  std::vector<ParsedMesh> meshes;
  for (const char* ext : {"obj", "ply", "off"}) {
    const std::string out = path(std::string("blob.") + ext);
    const RunResult r = isc({"decode", isc_file, "-o", out});
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("2 objects"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
    meshes.push_back(parse_mesh_file(out));
    ASSERT_EQ(meshes.back().error, "") << out;
  }
  const ParsedMesh& obj = meshes[0];
  const ParsedMesh& ply = meshes[1];
  const ParsedMesh& off = meshes[2];

  // One object per surface, named iso_<value>, with the header's counts.
  ASSERT_EQ(obj.objects.size(), 2u);
  ASSERT_EQ(ply.objects.size(), 2u);
  uint64_t total_v = 0, total_t = 0;
  for (size_t s = 0; s < 2; ++s) {
    const Json& sj = info["surfaces"][s];
    const std::string name = s == 0 ? "iso_100" : "iso_180";
    EXPECT_EQ(obj.objects[s].name, name);
    EXPECT_EQ(ply.objects[s].name, name);
    EXPECT_TRUE(vertex_count_fits(obj.objects[s].vertices, sj));
    EXPECT_EQ(obj.objects[s].triangles, sj["triangles"].get<uint64_t>());
    EXPECT_EQ(ply.objects[s].vertices, obj.objects[s].vertices);
    EXPECT_EQ(ply.objects[s].triangles, sj["triangles"].get<uint64_t>());
    EXPECT_EQ(sj["edges"], sj["vertices"]);
    EXPECT_GT(sj["triangles"].get<uint64_t>(), 0u);
    total_v += obj.objects[s].vertices;
    total_t += sj["triangles"].get<uint64_t>();
  }
  for (const ParsedMesh* m : {&obj, &ply, &off}) {
    EXPECT_EQ(m->vertex_count(), total_v);
    EXPECT_EQ(m->triangle_count(), total_t);
  }
  // Text coordinates (%.9g) read back to the very floats of the binary PLY.
  ASSERT_EQ(obj.positions.size(), ply.positions.size());
  EXPECT_EQ(std::memcmp(obj.positions.data(), ply.positions.data(), 4 * obj.positions.size()), 0);
  EXPECT_EQ(std::memcmp(off.positions.data(), ply.positions.data(), 4 * off.positions.size()), 0);
  EXPECT_EQ(obj.triangles, ply.triangles);
  EXPECT_EQ(off.triangles, ply.triangles);
  // The second object's indices are offset past the first object's vertices.
  const size_t first = 3 * obj.objects[1].first_triangle;
  const uint64_t lowest = *std::min_element(obj.triangles.begin() + first, obj.triangles.end());
  EXPECT_GE(lowest, obj.objects[1].first_vertex);
}

TEST_F(Cli, DecodeOneSurface) {
  const std::string isc_file = path("blob.isc");
  encode_blob(isc_file);
  const Json info = info_json(isc_file);
  const RunResult r = isc({"decode", isc_file, "--surface", "1", "-o", path("one.obj"), "--quiet"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const ParsedMesh m = parse_mesh_file(path("one.obj"));
  ASSERT_EQ(m.error, "");
  ASSERT_EQ(m.objects.size(), 1u);
  EXPECT_EQ(m.objects[0].name, "iso_180");
  EXPECT_TRUE(vertex_count_fits(m.vertex_count(), info["surfaces"][1]));
  EXPECT_EQ(m.triangle_count(), info["surfaces"][1]["triangles"].get<uint64_t>());

  const RunResult bad = isc({"decode", isc_file, "--surface", "2", "-o", path("two.obj")});
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("2 surfaces"), std::string::npos) << bad.err;
  EXPECT_FALSE(exists(path("two.obj")));
}

TEST_F(Cli, InfoJsonKeys) {
  const std::string isc_file = path("blob.isc");
  encode_blob(isc_file);
  const Json j = info_json(isc_file);
  EXPECT_EQ(j["file"], isc_file);
  EXPECT_EQ(j["file_bytes"].get<uint64_t>(), read_bytes(isc_file).size());
  EXPECT_EQ(j["format_version"], "1.0");
  const Json& g = j["grid"];
  EXPECT_EQ(g["dims"], Json::parse("[16,14,12]"));
  EXPECT_EQ(g["voxel_type"], "u8");
  EXPECT_EQ(g["padded"], false);
  ASSERT_EQ(g["affine"].size(), 3u);
  for (const Json& row : g["affine"]) EXPECT_EQ(row.size(), 4u);
  EXPECT_EQ(g["determinant_sign"], 1);
  EXPECT_EQ(g["spacing"], Json::parse("[1,1,1]"));
  ASSERT_EQ(g["value_range"].size(), 2u);
  EXPECT_LE(g["value_range"][0].get<double>(), g["value_range"][1].get<double>());
  const std::string blob = blob_u8();
  const auto [lo, hi] = std::minmax_element(blob.begin(), blob.end(), [](char a, char b) {
    return static_cast<unsigned char>(a) < static_cast<unsigned char>(b);
  });
  EXPECT_EQ(g["value_range"][0].get<double>(), static_cast<unsigned char>(*lo));
  EXPECT_EQ(g["value_range"][1].get<double>(), static_cast<unsigned char>(*hi));
  EXPECT_EQ(j["metadata"]["source"], "blob.raw");
  EXPECT_EQ(j["metadata"]["software"], std::string("libisc ") + isc::kLibraryVersion);

  uint64_t vertices = 0;
  for (size_t s = 0; s < j["surfaces"].size(); ++s) {
    const Json& sj = j["surfaces"][s];
    EXPECT_EQ(sj["index"], s);
    EXPECT_EQ(sj["tbits"], 8);
    EXPECT_EQ(sj["codec"], isc::kDefaultCodec == isc::Codec::Context ? "context" : "deflate");
    EXPECT_EQ(sj["lossless_setting"], true);  // m = 8 on u8 voxels
    EXPECT_TRUE(sj["origin_inside"].is_boolean());
    EXPECT_GT(sj["points"].get<uint64_t>(), 0u);
    EXPECT_LE(sj["points"].get<uint64_t>(), sj["edges"].get<uint64_t>());
    const uint64_t bytes = sj["bytes"].get<uint64_t>();
    const uint64_t v = sj["vertices"].get<uint64_t>();
    EXPECT_DOUBLE_EQ(sj["bits_per_vertex"].get<double>(), 8.0 * bytes / v);
    uint64_t stream_bytes = 0;
    for (const char* name : {"octree", "symbols", "tvalues"}) {
      const Json& st = sj["streams"][name];
      ASSERT_TRUE(st.is_object()) << name;
      stream_bytes += st["bytes"].get<uint64_t>();
      EXPECT_DOUBLE_EQ(st["bits_per_vertex"].get<double>(), 8.0 * st["bytes"].get<uint64_t>() / v);
    }
    EXPECT_EQ(sj["streams"]["symbols"]["raw_bytes"], sj["points"]);  // §6.3
    EXPECT_EQ(sj["streams"]["tvalues"]["raw_bytes"], sj["edges"]);   // m <= 8
    EXPECT_GE(bytes, 48 + stream_bytes);                              // §6 header + streams
    vertices += v;
  }
  EXPECT_DOUBLE_EQ(j["total_bits_per_vertex"].get<double>(), 8.0 * j["file_bytes"].get<uint64_t>() / vertices);
}

TEST_F(Cli, InfoText) {
  const std::string isc_file = path("blob.isc");
  encode_blob(isc_file, "100", {"--tbits", "4"});
  encode_blob(path("m8.isc"), "100");
  const RunResult r4 = isc({"info", isc_file});
  ASSERT_EQ(r4.rc, 0) << r4.err;
  EXPECT_NE(r4.out.find("16 x 14 x 12"), std::string::npos) << r4.out;
  EXPECT_NE(r4.out.find("m=4 is below the 8-bit voxel depth"), std::string::npos) << r4.out;
  EXPECT_NE(r4.out.find("bits per vertex"), std::string::npos);
  const RunResult r8 = isc({"info", path("m8.isc")});
  ASSERT_EQ(r8.rc, 0) << r8.err;
  EXPECT_NE(r8.out.find("m=8 reaches the 8-bit voxel depth: the seed's lossless setting (spec §8.2): signs and crossed edges exact, "
                        "vertices within 2^-9 of an edge"),
            std::string::npos)
      << r8.out;
  EXPECT_EQ(info_json(isc_file)["surfaces"][0]["lossless_setting"], false);
}

TEST_F(Cli, RawLayoutOptions) {
  // i16 big-endian behind a 10-byte header, anisotropic spacing.
  const std::string u8 = blob_u8();
  std::string data(10, 'H');
  int hi = 0;
  for (char c : u8) {
    hi = std::max(hi, static_cast<unsigned char>(c) * 10 - 600);
    const int v = static_cast<unsigned char>(c) * 10 - 600;
    data += static_cast<char>((v >> 8) & 0xff);
    data += static_cast<char>(v & 0xff);
  }
  write_bytes(path("blob16.raw"), data);
  const std::string out = path("blob16.isc");
  const RunResult r = isc({"encode", path("blob16.raw"), "--raw-dims", "16,14,12", "--raw-type", "i16",
                           "--raw-endian", "big", "--raw-offset", "10", "--raw-spacing", "0.5,0.5,2", "--iso", "400",
                           "-o", out, "--quiet"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json j = info_json(out);
  EXPECT_EQ(j["grid"]["voxel_type"], "i16");
  EXPECT_EQ(j["grid"]["spacing"], Json::parse("[0.5,0.5,2]"));
  EXPECT_EQ(j["grid"]["value_range"][0].get<double>(), -600.0);
  EXPECT_EQ(j["grid"]["value_range"][1].get<double>(), hi);
  EXPECT_EQ(j["surfaces"][0]["lossless_setting"], false);  // m = 8 < 16 bits
  // Same surface as the u8 blob at 100 (400 = 100 * 10 - 600).
  encode_blob(path("blob8.isc"), "100");
  EXPECT_EQ(j["surfaces"][0]["triangles"], info_json(path("blob8.isc"))["surfaces"][0]["triangles"]);
}

TEST_F(Cli, CloseMakesPaddedGrid) {
  // Every voxel inside: without --close there is no surface at all.
  write_bytes(path("full.raw"), std::string(4 * 4 * 4, static_cast<char>(200)));
  const std::string open_isc = path("open.isc"), closed_isc = path("closed.isc");
  ASSERT_EQ(isc({"encode", path("full.raw"), "--raw-dims", "4,4,4", "--raw-type", "u8", "--iso", "100", "-o",
                 open_isc, "-q"}).rc, 0);
  ASSERT_EQ(isc({"encode", path("full.raw"), "--raw-dims", "4,4,4", "--raw-type", "u8", "--iso", "100", "--close",
                 "-o", closed_isc, "-q"}).rc, 0);
  const Json jo = info_json(open_isc), jc = info_json(closed_isc);
  EXPECT_EQ(jo["surfaces"][0]["triangles"], 0);
  EXPECT_TRUE(jo["surfaces"][0]["bits_per_vertex"].is_null());
  EXPECT_EQ(jc["grid"]["padded"], true);
  EXPECT_EQ(jc["grid"]["dims"], Json::parse("[6,6,6]"));
  EXPECT_GT(jc["surfaces"][0]["triangles"].get<uint64_t>(), 0u);
  const RunResult r = isc({"decode", closed_isc, "-o", path("closed.off")});
  ASSERT_EQ(r.rc, 0) << r.err;
  const ParsedMesh m = parse_mesh_file(path("closed.off"));
  ASSERT_EQ(m.error, "");
  EXPECT_EQ(m.triangle_count(), jc["surfaces"][0]["triangles"].get<uint64_t>());
}

TEST_F(Cli, RefusesToOverwriteWithoutForce) {
  const std::string isc_file = path("blob.isc");
  encode_blob(isc_file, "100");
  for (const std::string& name : {std::string("taken.isc"), std::string("taken.obj")}) {
    const std::string target = path(name);
    write_bytes(target, "precious");
    const bool is_mesh = name.find(".obj") != std::string::npos;
    const std::vector<std::string> args =
        is_mesh ? std::vector<std::string>{"decode", isc_file, "-o", target}
                : std::vector<std::string>{"encode", raw_,  "--raw-dims", "16,14,12", "--raw-type", "u8",
                                           "--iso",  "100", "-o",         target};
    const RunResult r = isc(args);
    EXPECT_EQ(r.rc, 3) << name;
    EXPECT_NE(r.err.find("isc: error: " + target + ": output exists; use --force to overwrite"), std::string::npos)
        << r.err;
    EXPECT_EQ(read_bytes(target), "precious");

    std::vector<std::string> forced = args;
    forced.push_back("--force");
    const RunResult f = isc(forced);
    EXPECT_EQ(f.rc, 0) << f.err;
    EXPECT_NE(read_bytes(target), "precious");
    if (is_mesh) {
      EXPECT_EQ(parse_mesh_file(target).error, "");
    } else {
      EXPECT_EQ(read_bytes(target), read_bytes(isc_file));  // same input, same options: same bytes
    }
  }
  EXPECT_EQ(temp_files_in(dir_), std::vector<std::string>{});
}

TEST_F(Cli, BadInputExitsTwoNamingTheFile) {
  const std::string missing = path("no-such-volume.nii");
  RunResult r = isc({"encode", missing, "--iso", "1", "-o", path("x.isc")});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_EQ(r.err.rfind("isc: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("no-such-volume.nii"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("x.isc")));

  const std::string garbage = path("garbage.isc");
  write_bytes(garbage, "this is not an isc file at all");
  r = isc({"decode", garbage, "-o", path("x.obj")});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("garbage.isc"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("x.obj")));
  r = isc({"info", garbage});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("garbage.isc"), std::string::npos) << r.err;
  r = isc({"info", garbage, "--json"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.out, "");

  // A valid file cut short.
  encode_blob(path("blob.isc"), "100");
  const std::string whole = read_bytes(path("blob.isc"));
  write_bytes(path("cut.isc"), whole.substr(0, whole.size() / 2));
  r = isc({"decode", path("cut.isc"), "-o", path("cut.ply")});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("cut.isc"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("cut.ply")));

  // Raw data shorter than its declared dims.
  write_bytes(path("short.raw"), std::string(100, 'x'));
  r = isc({"encode", path("short.raw"), "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "1", "-o",
           path("y.isc")});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("short.raw"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("y.isc")));
  EXPECT_EQ(temp_files_in(dir_), std::vector<std::string>{});
}

TEST_F(Cli, UnwritableOutputExitsThree) {
  const std::string out = path("no-such-folder/out.isc");
  const RunResult r = isc({"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "100", "-o", out});
  EXPECT_EQ(r.rc, 3) << r.err;
  EXPECT_NE(r.err.find(out), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
}

TEST_F(Cli, UsageErrorsExitOne) {
  const std::string out = path("u.isc");
  const std::vector<std::vector<std::string>> cases = {
      {},
      {"frobnicate"},
      {"encode", raw_, "-o", out},                                               // no --iso
      {"encode", raw_, "--iso", "1"},                                            // no -o
      {"encode", raw_, "--iso", "1", "-o", out, "--bogus"},
      {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "1", "--tbits", "17", "-o", out},
      {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "1", "--tbits", "0", "-o", out},
      {"encode", raw_, "--raw-dims", "16,14,12", "--iso", "1", "-o", out},       // no --raw-type
      {"encode", raw_, "--raw-dims", "16,14", "--raw-type", "u8", "--iso", "1", "-o", out},
      {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u7", "--iso", "1", "-o", out},
      {"encode", raw_, "--raw-type", "u8", "--iso", "1", "-o", out},             // no --raw-dims
      {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "x", "-o", out},
      {"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "1", "--codec", "lzma", "-o", out},
      {"decode", path("a.isc"), "-o", path("a.3mf")},
      {"decode", path("a.isc"), "-o", path("a.obj"), "--surface", "-1"},
      {"info"},
  };
  for (const auto& args : cases) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    const RunResult r = isc(args);
    EXPECT_EQ(r.rc, 1) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find("isc: error: "), std::string::npos) << joined << "\n" << r.err;
  }
  EXPECT_FALSE(exists(out));
}

// --codec deflate|context (spec §6.1, §6.4): both decode to the same mesh;
// isc info names the codec; an unknown name lists the supported ones.
TEST_F(Cli, CodecSelectsDeflateOrContext) {
  std::string obj[2];
  const char* names[2] = {"deflate", "context"};
  for (int c = 0; c < 2; ++c) {
    const std::string f = path(std::string("c_") + names[c] + ".isc");
    encode_blob(f, "100,180", {"--codec", names[c], "--tbits", "4"});
    const Json j = info_json(f);
    ASSERT_EQ(j["surfaces"].size(), 2u);
    for (const Json& sj : j["surfaces"]) {
      EXPECT_EQ(sj["codec"], names[c]);
      EXPECT_GT(sj["streams"]["tvalues"]["bytes"].get<uint64_t>(), 0u);
    }
    obj[c] = path(std::string("c_") + names[c] + ".obj");
    const RunResult r = isc({"decode", f, "-o", obj[c], "--quiet"});
    ASSERT_EQ(r.rc, 0) << r.err;
  }
  auto body = [&](const std::string& p) {  // all but the generator comment
    std::string t = read_bytes(p), out;
    size_t at = 0;
    while (at < t.size()) {
      size_t e = t.find('\n', at);
      if (e == std::string::npos) e = t.size();
      if (t[at] != '#') out += t.substr(at, e - at + 1);
      at = e + 1;
    }
    return out;
  };
  EXPECT_EQ(body(obj[0]), body(obj[1]));
  const RunResult r = isc({"encode", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "--iso", "100", "--codec",
                           "lzma", "-o", path("c.isc")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("supported: deflate, context"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(path("c.isc")));
}

TEST_F(Cli, UnsupportedMeshFormatListsSupported) {
  encode_blob(path("blob.isc"), "100");
  const RunResult r = isc({"decode", path("blob.isc"), "-o", path("blob.3mf")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(".obj, .ply, .off"), std::string::npos) << r.err;
}

TEST_F(Cli, IsovalueSpellings) {
  // Repeated --iso, --iso before INPUT, and --iso=V all give the same file.
  encode_blob(path("ref.isc"), "100,180");
  const std::vector<std::vector<std::string>> spellings = {
      {"encode", "--iso", "100", "--iso", "180", raw_},
      {"encode", "--iso", "100,180", raw_},
      {"encode", raw_, "--iso=100,180"},
  };
  for (auto args : spellings) {
    for (const char* a : {"--raw-dims", "16,14,12", "--raw-type", "u8", "-o"}) args.push_back(a);
    args.push_back(path("alt.isc"));
    args.push_back("--force");
    const RunResult r = isc(args);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(read_bytes(path("alt.isc")), read_bytes(path("ref.isc")));
  }
  // A space-separated list is not taken: "180" is not an input file name.
  const RunResult r = isc({"encode", "--iso", "100", "180", raw_, "--raw-dims", "16,14,12", "--raw-type", "u8", "-o",
                           path("bad.isc")});
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_FALSE(exists(path("bad.isc")));
}

TEST_F(Cli, NegativeIsovalue) {
  // i8 voxels: isovalues below zero must parse as values, not as options.
  std::string data;
  for (char c : blob_u8()) data += static_cast<char>(static_cast<unsigned char>(c) / 2 - 100);
  write_bytes(path("s8.raw"), data);
  const RunResult r = isc({"encode", path("s8.raw"), "--raw-dims", "16,14,12", "--raw-type", "i8", "--iso", "-50",
                           "-o", path("s8.isc"), "-q"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json j = info_json(path("s8.isc"));
  EXPECT_EQ(j["surfaces"][0]["isovalue"], -50.0);
  ASSERT_EQ(isc({"decode", path("s8.isc"), "-o", path("s8.obj"), "-q"}).rc, 0);
  EXPECT_EQ(parse_mesh_file(path("s8.obj")).objects.at(0).name, "iso_-50");
}

// A real scan, when ../shared/data is present.
TEST_F(Cli, RealVolumeFuel) {
  const std::string fuel = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  if (!exists(fuel)) GTEST_SKIP() << fuel << " not present";
  const std::string out = path("fuel.isc");
  const RunResult r = isc({"encode", fuel, "--iso", "10,50,150", "-o", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Json j = info_json(out);
  EXPECT_EQ(j["grid"]["dims"], Json::parse("[64,33,32]"));
  EXPECT_EQ(j["metadata"]["source"], "fuel.nii.gz");
  ASSERT_EQ(isc({"decode", out, "-o", path("fuel.ply"), "-q"}).rc, 0);
  const ParsedMesh m = parse_mesh_file(path("fuel.ply"));
  ASSERT_EQ(m.error, "");
  ASSERT_EQ(m.objects.size(), 3u);
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_TRUE(vertex_count_fits(m.objects[s].vertices, j["surfaces"][s]));
    EXPECT_EQ(m.objects[s].triangles, j["surfaces"][s]["triangles"].get<uint64_t>());
  }
}

// The quick start's main job: the skin of the Colin27 MRI (mricron-data).
TEST_F(Cli, MainJobCh2) {
  const std::string ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  if (!exists(ch2)) GTEST_SKIP() << ch2 << " not present (apt-get install mricron-data)";
  const std::string out = path("ch2.isc");
  RunResult r = isc({"encode", ch2, "--iso", "30", "-o", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("181 x 217 x 181 u8"), std::string::npos) << r.out;
  const Json j = info_json(out);
  const Json& s = j["surfaces"][0];
  EXPECT_GT(s["triangles"].get<uint64_t>(), 1000000u);
  EXPECT_EQ(j["metadata"]["source"], "ch2.nii.gz");
  r = isc({"decode", out, "-o", path("ch2.ply")});
  ASSERT_EQ(r.rc, 0) << r.err;
  const ParsedMesh m = parse_mesh_file(path("ch2.ply"));
  ASSERT_EQ(m.error, "");
  EXPECT_EQ(m.triangle_count(), s["triangles"].get<uint64_t>());
  EXPECT_TRUE(vertex_count_fits(m.vertex_count(), s));
  // Every vertex is used by a triangle (§11).
  std::vector<char> used(m.vertex_count(), 0);
  for (uint64_t v : m.triangles) used[v] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

}  // namespace

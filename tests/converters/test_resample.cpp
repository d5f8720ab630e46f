// Meshes -> .isc by resampling (isc::convert::to_isc with Method::Resample
// and Auto), its input checks, and the obj2isc / gltf2isc / vrml2isc tools.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "isc/convert/mesh_import.h"
#include "isc/convert/mesh_to_isc.h"

namespace {

using isc::ErrorCode;
using isc::Mesh;
using isc::convert::ImportedMesh;
using isc::convert::Method;
using isc::convert::ToIscOptions;
using isc::convert::ToIscReport;
using isc::convert::to_isc;

// ---- meshes -------------------------------------------------------------------

// Icosphere: icosahedron subdivided `levels` times, outward.
Mesh icosphere(int levels, double radius, std::array<double, 3> c = {0, 0, 0}) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto middle = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<std::array<uint32_t, 3>> g;
    for (const auto& tri : f) {
      const uint32_t a = middle(tri[0], tri[1]), b = middle(tri[1], tri[2]), cc = middle(tri[2], tri[0]);
      g.push_back({tri[0], a, cc});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], cc, b});
      g.push_back({a, b, cc});
    }
    f.swap(g);
  }
  Mesh m;
  for (const auto& p : v) {
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int a = 0; a < 3; ++a) m.positions.push_back(float(c[a] + radius * p[a] / n));
  }
  for (const auto& tri : f) m.triangles.insert(m.triangles.end(), tri.begin(), tri.end());
  return m;
}

// Torus around z, outward.
Mesh torus(double R, double r, int nu, int nv) {
  Mesh m;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, w = 2 * pi * j / nv;
      m.positions.push_back(float((R + r * std::cos(w)) * std::cos(u)));
      m.positions.push_back(float((R + r * std::cos(w)) * std::sin(u)));
      m.positions.push_back(float(r * std::sin(w)));
    }
  auto id = [&](int i, int j) { return uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
    }
  return m;
}

// A tetrahedron with corner `o` and edge `s`, outward.
void add_tetra(Mesh* m, std::array<float, 3> o, float s) {
  const uint32_t b = uint32_t(m->vertex_count());
  const float p[] = {o[0], o[1], o[2], o[0] + s, o[1], o[2], o[0], o[1] + s, o[2], o[0], o[1], o[2] + s};
  m->positions.insert(m->positions.end(), p, p + 12);
  for (uint32_t i : {0u, 2u, 1u, 0u, 1u, 3u, 0u, 3u, 2u, 1u, 2u, 3u}) m->triangles.push_back(b + i);
}

ImportedMesh imported(Mesh m, const std::string& name = "test_mesh.obj") {
  ImportedMesh im;
  im.mesh = std::move(m);
  im.source = name;
  im.format = "obj";
  return im;
}

double volume(const Mesh& m) {
  double v = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const float* a = &m.positions[3 * m.triangles[3 * t]];
    const float* b = &m.positions[3 * m.triangles[3 * t + 1]];
    const float* c = &m.positions[3 * m.triangles[3 * t + 2]];
    v += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
          double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0])) / 6;
  }
  return v;
}

struct EdgeCounts {
  size_t edges = 0, boundary = 0, nonmanifold = 0, misoriented = 0;
};
EdgeCounts edge_counts(const Mesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> e;  // count, balance
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.triangles[3 * t + k], b = m.triangles[3 * t + (k + 1) % 3];
      auto& u = e[std::minmax(a, b)];
      ++u.first;
      u.second += a < b ? 1 : -1;
    }
  EdgeCounts c;
  c.edges = e.size();
  for (const auto& [k, u] : e) {
    c.boundary += u.first == 1;
    c.nonmanifold += u.first > 2;
    c.misoriented += u.first == 2 && u.second != 0;
  }
  return c;
}

std::string notices(const ToIscReport& r) {
  std::string s;
  for (const std::string& n : r.notices) s += "\n  " + n;
  return s;
}

bool has_notice(const ToIscReport& r, const std::string& text) {
  for (const std::string& n : r.notices)
    if (n.find(text) != std::string::npos) return true;
  return false;
}

ToIscOptions resample_options(uint32_t resolution) {
  ToIscOptions o;
  o.method = Method::Resample;
  o.resolution = resolution;
  return o;
}

struct Failure {
  ErrorCode code = ErrorCode::Io;
  std::string message;
};
Failure to_isc_error(const ImportedMesh& in, const ToIscOptions& o) {
  try {
    ToIscReport r;
    to_isc(in, o, &r);
  } catch (const isc::Error& e) {
    return {e.code(), e.what()};
  }
  ADD_FAILURE() << "expected an error";
  return {};
}

// Resamples, decodes and checks the decoded surface: closed, manifold,
// consistently oriented, outward, volume within `vol_tol` of the input's,
// Hausdorff distance reported and below one voxel.
Mesh check_resample(const ImportedMesh& in, const ToIscOptions& o, double vol_tol, ToIscReport* report_out = nullptr,
                    double reference_volume = 0, double max_voxels = 1.0) {
  ToIscReport r;
  const isc::File f = to_isc(in, o, &r);
  EXPECT_EQ(r.method, Method::Resample);
  EXPECT_FALSE(r.why.empty());
  EXPECT_EQ(f.surfaces.size(), 1u);
  const Mesh d = isc::decode(f, 0);
  EXPECT_GT(d.triangle_count(), 0u);
  const EdgeCounts ec = edge_counts(d);
  EXPECT_EQ(ec.boundary, 0u) << "decoded surface is not closed";
  EXPECT_EQ(ec.nonmanifold, 0u);
  EXPECT_EQ(ec.misoriented, 0u);
  const double vin = reference_volume > 0 ? reference_volume : std::fabs(volume(in.mesh)), vout = volume(d);
  EXPECT_NEAR(vout, vin, vol_tol * vin) << "decoded volume " << vout << " vs input " << vin;
  const double h = std::max({r.spacing[0], r.spacing[1], r.spacing[2]});
  EXPECT_GT(r.hausdorff, 0.0);
  EXPECT_LT(r.hausdorff, max_voxels * h) << "Hausdorff distance over " << max_voxels << " voxel (" << h << ")" << notices(r);
  EXPECT_GT(r.quantization_bound, 0.0);
  if (report_out) *report_out = r;
  return d;
}

// ---- resample -----------------------------------------------------------------

TEST(Resample, Icosphere) {
  const ImportedMesh in = imported(icosphere(4, 10.0, {1, 2, 3}));
  ToIscReport r;
  check_resample(in, resample_options(64), 0.02, &r);
  // 64 cells along 20 units, plus 1 point, plus 2 cells of padding per side.
  EXPECT_EQ(r.dims, (std::array<uint32_t, 3>{69, 69, 69}));
  EXPECT_NEAR(r.spacing[0], 20.0 / 64, 1e-3);
  EXPECT_NEAR(r.origin[0] + 34 * r.spacing[0], 1.0, 1e-3);  // centred on the sphere
  EXPECT_EQ(r.input_vertices, in.mesh.vertex_count());
  EXPECT_TRUE(has_notice(r, "grid points")) << notices(r);
}

TEST(Resample, TorusKeepsItsGenus) {
  const ImportedMesh in = imported(torus(10, 4, 96, 48));
  const Mesh d = check_resample(in, resample_options(80), 0.02);
  const EdgeCounts ec = edge_counts(d);
  EXPECT_EQ(int64_t(d.vertex_count()) - int64_t(ec.edges) + int64_t(d.triangle_count()), 0) << "Euler characteristic";
}

TEST(Resample, DefaultResolutionAndVoxelSize) {
  const ImportedMesh in = imported(icosphere(3, 5.0));
  ToIscOptions o;
  o.method = Method::Resample;
  ToIscReport r;
  to_isc(in, o, &r);
  EXPECT_EQ(std::max({r.dims[0], r.dims[1], r.dims[2]}), 128u + 5u);
  o.voxel_size = 0.5;
  to_isc(in, o, &r);
  EXPECT_EQ(r.dims, (std::array<uint32_t, 3>{25, 25, 25}));  // 20 cells + 1 + 4
  EXPECT_DOUBLE_EQ(r.spacing[1], 0.5);
}

TEST(Resample, Tbits) {
  ToIscOptions o = resample_options(32);
  o.tbits = 4;
  ToIscReport r;
  const isc::File f = to_isc(imported(icosphere(3, 5.0)), o, &r);
  EXPECT_EQ(f.surfaces[0].tbits, 4);
  EXPECT_DOUBLE_EQ(r.quantization_bound, r.spacing[0] / 32);
}

TEST(Resample, SplitVerticesAreMerged) {
  const Mesh m = icosphere(3, 5.0);
  Mesh soup;  // every triangle with its own three vertices, as exporters write seams
  for (uint32_t i : m.triangles) {
    soup.positions.insert(soup.positions.end(), &m.positions[3 * i], &m.positions[3 * i] + 3);
    soup.triangles.push_back(uint32_t(soup.triangles.size()));
  }
  ToIscReport r;
  check_resample(imported(soup), resample_options(48), 0.03, &r);
  EXPECT_TRUE(has_notice(r, "merged")) << notices(r);
}

TEST(Resample, InconsistentOrInwardOrientation) {
  const Mesh sphere = icosphere(3, 5.0);
  const double v = volume(sphere);
  Mesh m = sphere;
  for (size_t t = 0; t < m.triangle_count(); t += 7) std::swap(m.triangles[3 * t + 1], m.triangles[3 * t + 2]);
  ToIscReport r;
  check_resample(imported(m), resample_options(48), 0.03, &r, v);
  EXPECT_TRUE(has_notice(r, "reoriented")) << notices(r);
  // All inward: the inside is still the interior (ray parity, not orientation).
  Mesh inward = sphere;
  for (size_t t = 0; t < inward.triangle_count(); ++t) std::swap(inward.triangles[3 * t + 1], inward.triangles[3 * t + 2]);
  check_resample(imported(inward), resample_options(48), 0.03, nullptr, v);
}

TEST(Resample, TwoComponentsAndACavity) {
  Mesh m = icosphere(3, 10.0);
  const Mesh inner = icosphere(3, 5.0);  // a cavity: inward-facing inner sphere
  const uint32_t base = uint32_t(m.vertex_count());
  m.positions.insert(m.positions.end(), inner.positions.begin(), inner.positions.end());
  for (size_t t = 0; t < inner.triangle_count(); ++t) {
    m.triangles.insert(m.triangles.end(), {base + inner.triangles[3 * t], base + inner.triangles[3 * t + 2],
                                           base + inner.triangles[3 * t + 1]});
  }
  const Mesh d = check_resample(imported(m), resample_options(64), 0.03);
  EXPECT_GT(d.vertex_count(), 0u);
}

TEST(Resample, OpenMeshIsRejected) {
  Mesh m = icosphere(2, 5.0);
  m.triangles.resize(m.triangles.size() - 3);  // a hole: one triangle removed
  const Failure f = to_isc_error(imported(m, "open.obj"), resample_options(32));
  EXPECT_EQ(f.code, ErrorCode::VolumeData);
  for (const char* s : {"open.obj", "3 boundary edges", "not closed", "hole", "--method transcode"})
    EXPECT_NE(f.message.find(s), std::string::npos) << s << ": " << f.message;
}

TEST(Resample, NonManifoldEdgeIsRejected) {
  Mesh m;
  add_tetra(&m, {0, 0, 0}, 1);
  // A second tetrahedron sharing the edge (0,0,0)-(1,0,0), on the other side.
  const uint32_t b = uint32_t(m.vertex_count());
  const float p[] = {0, 0, 0, 1, 0, 0, 0, -1, 0, 0, 0, -1};
  m.positions.insert(m.positions.end(), p, p + 12);
  for (uint32_t i : {0u, 1u, 2u, 0u, 3u, 1u, 0u, 2u, 3u, 1u, 3u, 2u}) m.triangles.push_back(b + i);
  const Failure f = to_isc_error(imported(m, "nm_edge.obj"), resample_options(32));
  EXPECT_EQ(f.code, ErrorCode::VolumeData);
  EXPECT_NE(f.message.find("more than two triangles"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("nm_edge.obj"), std::string::npos) << f.message;
}

TEST(Resample, NonManifoldVertexIsRejected) {
  Mesh m;
  add_tetra(&m, {0, 0, 0}, 1);
  add_tetra(&m, {0, 0, 0}, -1);  // touches the first at the origin only
  const Failure f = to_isc_error(imported(m, "nm_vertex.obj"), resample_options(32));
  EXPECT_EQ(f.code, ErrorCode::VolumeData);
  EXPECT_NE(f.message.find("1 non-manifold vertex"), std::string::npos) << f.message;
}

TEST(Resample, BadOptions) {
  const ImportedMesh in = imported(icosphere(2, 5.0));
  ToIscOptions o = resample_options(32);
  o.voxel_size = 0.5;
  EXPECT_EQ(to_isc_error(in, o).code, ErrorCode::InvalidArgument);  // both
  o = resample_options(0);
  EXPECT_EQ(to_isc_error(in, o).code, ErrorCode::InvalidArgument);
  o = ToIscOptions{};
  o.method = Method::Resample;
  o.voxel_size = -1;
  EXPECT_EQ(to_isc_error(in, o).code, ErrorCode::InvalidArgument);
  o.voxel_size = 1e-4;  // 10^5 cells per side
  const Failure big = to_isc_error(in, o);
  EXPECT_EQ(big.code, ErrorCode::InvalidArgument);
  EXPECT_NE(big.message.find("voxel size"), std::string::npos) << big.message;
  o = resample_options(32);
  o.tbits = 17;
  EXPECT_EQ(to_isc_error(in, o).code, ErrorCode::InvalidArgument);
}

TEST(Resample, GivenGrid) {
  ToIscOptions o;
  o.method = Method::Resample;
  o.grid.origin = std::array<double, 3>{-6, -6, -6};
  o.grid.spacing = std::array<double, 3>{0.5, 0.4, 0.3};
  o.grid.dims = std::array<uint32_t, 3>{25, 31, 41};
  ToIscReport r;
  const isc::File f = to_isc(imported(icosphere(3, 5.0)), o, &r);
  EXPECT_EQ(r.dims, (std::array<uint32_t, 3>{25, 31, 41}));
  EXPECT_EQ(f.grid.dims, r.dims);
  EXPECT_DOUBLE_EQ(f.grid.affine.m[1][1], 0.4);
  EXPECT_DOUBLE_EQ(f.grid.affine.m[2][3], -6);
  EXPECT_FALSE(has_notice(r, "cut open")) << notices(r);
  o.grid.dims = std::array<uint32_t, 3>{10, 31, 41};  // ends at x = -1.5: cuts the sphere
  to_isc(imported(icosphere(3, 5.0)), o, &r);
  EXPECT_TRUE(has_notice(r, "cut open")) << notices(r);
}

// ---- dispatch (Auto / Transcode) on meshes that are not on a grid ----------------

TEST(ToIsc, AutoResamplesAMeshOffTheGrid) {
  ToIscOptions o;
  o.resolution = 48;
  ToIscReport r;
  const isc::File f = to_isc(imported(icosphere(3, 5.0)), o, &r);
  EXPECT_EQ(r.method, Method::Resample);
  EXPECT_NE(r.why.find("cannot transcode"), std::string::npos) << r.why;
  bool has_method = false;
  for (const auto& kv : f.metadata) has_method = has_method || (kv.first == "method" && kv.second == "resample");
  EXPECT_TRUE(has_method);
}

TEST(ToIsc, TranscodeOfAMeshOffTheGridFails) {
  ToIscOptions o;
  o.method = Method::Transcode;
  const Failure f = to_isc_error(imported(icosphere(3, 5.0), "sphere.obj"), o);
  EXPECT_EQ(f.code, ErrorCode::VolumeData);
  EXPECT_NE(f.message.find("cannot transcode"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("sphere.obj"), std::string::npos) << f.message;
}

TEST(ToIsc, AutoOnAnOpenMeshOffTheGridSaysBoth) {
  Mesh m = icosphere(2, 5.0);
  m.triangles.resize(m.triangles.size() - 3);
  ToIscOptions o;
  o.resolution = 32;
  const Failure f = to_isc_error(imported(m, "open.obj"), o);
  EXPECT_EQ(f.code, ErrorCode::VolumeData);
  EXPECT_NE(f.message.find("not closed"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("cannot be transcoded"), std::string::npos) << f.message;
}

// ---- a real mesh: VTK marching cubes, written by vtkOBJWriter --------------------

TEST(Resample, RealMarchingCubesMesh) {
  const ImportedMesh in =
      isc::convert::import_mesh(std::string(ISC_SOURCE_DIR) + "/tests/converters/fixtures/fuel_objwriter.obj");
  // Its creases and one-voxel features are rounded off by the resampling:
  // allow 1.5 voxels there.
  ToIscReport r;
  check_resample(in, resample_options(96), 0.05, &r, 0, 1.5);
  std::printf("fuel_objwriter.obj at resolution 96: Hausdorff %.3f = %.2f voxels\n", r.hausdorff, r.hausdorff / r.spacing[0]);
}

// ---- the tools ----------------------------------------------------------------

std::string tool_dir() { return std::string(ISC_BIN_DIR); }

struct ToolRun {
  int code = -1;
  std::string out, err;
};

ToolRun run(const std::string& tool, const std::string& args) {
  static int n = 0;
  const std::string base = "/tmp/isc_import_tool_" + std::to_string(::getpid()) + "_" + std::to_string(n++);
  const std::string cmd = tool_dir() + "/" + tool + " " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  ToolRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    std::remove(p.c_str());
    return s.str();
  };
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

class ImportTools : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* t : {"obj2isc", "gltf2isc", "vrml2isc"})
      if (::access((tool_dir() + "/" + t).c_str(), X_OK) != 0) GTEST_SKIP() << t << " is not built";
    char tmpl[] = "/tmp/isc_import_tools_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    const Mesh m = icosphere(2, 5.0);
    std::ofstream obj(dir_ + "/sphere.obj");
    for (size_t i = 0; i < m.vertex_count(); ++i)
      obj << "v " << m.positions[3 * i] << ' ' << m.positions[3 * i + 1] << ' ' << m.positions[3 * i + 2] << '\n';
    for (size_t t = 0; t < m.triangle_count(); ++t)
      obj << "f " << m.triangles[3 * t] + 1 << ' ' << m.triangles[3 * t + 1] + 1 << ' ' << m.triangles[3 * t + 2] + 1 << '\n';
    std::ofstream wrl(dir_ + "/sphere.wrl");
    wrl << "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [\n";
    for (size_t i = 0; i < m.vertex_count(); ++i)
      wrl << m.positions[3 * i] << ' ' << m.positions[3 * i + 1] << ' ' << m.positions[3 * i + 2] << ",\n";
    wrl << "] } coordIndex [\n";
    for (size_t t = 0; t < m.triangle_count(); ++t)
      wrl << m.triangles[3 * t] << ' ' << m.triangles[3 * t + 1] << ' ' << m.triangles[3 * t + 2] << " -1\n";
    wrl << "] } }\n";
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_F(ImportTools, Obj2iscResampleJson) {
  const ToolRun r = run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/a.isc --method resample --resolution 32 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "resample");
  EXPECT_EQ(j["input"]["triangles"], 320);
  EXPECT_EQ(j["grid"]["dims"][0], 37);
  EXPECT_GT(j["resample"]["hausdorff"].get<double>(), 0);
  EXPECT_GT(j["output"]["triangles"].get<int>(), 0);
  const isc::File f = isc::read_file(dir_ + "/a.isc");
  EXPECT_EQ(f.surfaces.size(), 1u);
}

TEST_F(ImportTools, Vrml2iscAutoText) {
  const ToolRun r = run("vrml2isc", dir_ + "/sphere.wrl " + dir_ + "/b.isc --resolution 24 --tbits 6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("method: resample"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hausdorff distance"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tbits 6"), std::string::npos) << r.out;
}

TEST_F(ImportTools, ExitCodes) {
  // 3: output exists without --force; with --force it is replaced.
  ASSERT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/c.isc --resolution 16 -q").code, 0);
  const ToolRun exists = run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/c.isc --resolution 16");
  EXPECT_EQ(exists.code, 3);
  EXPECT_NE(exists.err.find("--force"), std::string::npos) << exists.err;
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/c.isc --resolution 16 --force -q").code, 0);
  // 1: usage.
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc --method guess").code, 1);
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc --resolution 8 --voxel-size 1").code, 1);
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc --grid-origin 1,2").code, 1);
  EXPECT_EQ(run("gltf2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc").code, 1);  // wrong extension
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc --method transcode --resolution 8").code, 1);
  // 2: input.
  const ToolRun missing = run("obj2isc", dir_ + "/nope.obj " + dir_ + "/d.isc");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("obj2isc: error: "), std::string::npos) << missing.err;
  EXPECT_EQ(run("obj2isc", dir_ + "/sphere.obj " + dir_ + "/d.isc --method transcode").code, 2);
  {
    std::ofstream open(dir_ + "/open.obj");
    open << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  const ToolRun open = run("obj2isc", dir_ + "/open.obj " + dir_ + "/d.isc --method resample");
  EXPECT_EQ(open.code, 2);
  EXPECT_NE(open.err.find("not closed"), std::string::npos) << open.err;
  EXPECT_NE(access((dir_ + "/d.isc").c_str(), F_OK), 0) << "no output on failure";
}

TEST_F(ImportTools, Gltf2iscReadsVtkExport) {
  const ToolRun r = run("gltf2isc", std::string(ISC_SOURCE_DIR) + "/tests/converters/fixtures/fuel_gltf.gltf " + dir_ +
                                    "/e.isc --method resample --resolution 48 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["input"]["vertices"], 3429);
  EXPECT_EQ(j["input"]["triangles"], 6814);
}

}  // namespace

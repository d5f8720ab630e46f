// Mesh readers (isc::convert::import_mesh): glTF/GLB, OBJ, VRML97, STL. Each
// feature on a small file written here, each error path with its code and a
// message naming the file, and real files written by VTK
// (tests/converters/fixtures, made by make_fixtures.py) against the counts
// and bounds VTK reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "isc/convert/mesh_import.h"
#include "zlib_util.h"

namespace {

using isc::ErrorCode;
using isc::convert::ImportedMesh;
using isc::convert::import_mesh;

constexpr int kUByte = 5121, kUShort = 5123, kUInt = 5125, kFloat = 5126, kShort = 5122;

// One scratch folder for the whole run, removed at exit.
std::string temp_dir() {
  struct Dir {
    std::string path;
    Dir() {
      char tmpl[] = "/tmp/isc_import_test_XXXXXX";
      if (::mkdtemp(tmpl)) path = tmpl;
    }
    ~Dir() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary);
  f << text;
  return path;
}

std::string write_bytes(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return path;
}

// The error of import_mesh(path); fails the test when there is none.
struct Failure {
  ErrorCode code = ErrorCode::Io;
  std::string message;
};
Failure import_error(const std::string& path) {
  try {
    import_mesh(path);
  } catch (const isc::Error& e) {
    return {e.code(), e.what()};
  }
  ADD_FAILURE() << path << ": expected an error";
  return {};
}

#define EXPECT_IMPORT_ERROR(path, code_, ...)                                                   \
  do {                                                                                          \
    const std::string p_ = (path);                                                              \
    const Failure f_ = import_error(p_);                                                        \
    EXPECT_EQ(int(f_.code), int(code_)) << f_.message;                                          \
    EXPECT_NE(f_.message.find(p_), std::string::npos) << "message does not name the file: " << f_.message; \
    for (const char* s_ : std::initializer_list<const char*>{__VA_ARGS__}) EXPECT_NE(f_.message.find(s_), std::string::npos) << f_.message; \
  } while (0)

std::array<float, 3> vertex(const ImportedMesh& m, size_t i) {
  return {m.mesh.positions[3 * i], m.mesh.positions[3 * i + 1], m.mesh.positions[3 * i + 2]};
}

std::array<uint32_t, 3> tri(const ImportedMesh& m, size_t t) {
  return {m.mesh.triangles[3 * t], m.mesh.triangles[3 * t + 1], m.mesh.triangles[3 * t + 2]};
}

void expect_vertex(const ImportedMesh& m, size_t i, double x, double y, double z, double tol = 1e-5) {
  const auto v = vertex(m, i);
  EXPECT_NEAR(v[0], x, tol) << "vertex " << i;
  EXPECT_NEAR(v[1], y, tol) << "vertex " << i;
  EXPECT_NEAR(v[2], z, tol) << "vertex " << i;
}

bool has_notice(const ImportedMesh& m, const std::string& text) {
  for (const std::string& n : m.notices)
    if (n.find(text) != std::string::npos) return true;
  return false;
}

std::string notices_of(const ImportedMesh& m) {
  std::string s;
  for (const std::string& n : m.notices) s += "\n  " + n;
  return s;
}

// Signed volume (divergence theorem): positive for outward triangles.
double signed_volume(const ImportedMesh& m) {
  double v = 0;
  for (size_t t = 0; t < m.mesh.triangle_count(); ++t) {
    const auto a = vertex(m, m.mesh.triangles[3 * t]), b = vertex(m, m.mesh.triangles[3 * t + 1]),
               c = vertex(m, m.mesh.triangles[3 * t + 2]);
    v += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
          double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0])) / 6;
  }
  return v;
}

// ---- glTF builder -------------------------------------------------------------

class Gltf {
 public:
  nlohmann::json j;
  std::vector<uint8_t> bin;

  Gltf() {
    j["asset"] = {{"version", "2.0"}};
    j["bufferViews"] = nlohmann::json::array();
    j["accessors"] = nlohmann::json::array();
    j["meshes"] = nlohmann::json::array();
    j["nodes"] = nlohmann::json::array();
  }
  int view(const void* data, size_t n, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", n}};
    if (stride) v["byteStride"] = stride;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + n);
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size() - 1);
  }
  int accessor(int view, int component_type, size_t count, const char* type, size_t offset = 0, bool normalized = false) {
    nlohmann::json a = {{"componentType", component_type}, {"count", count}, {"type", type}};
    if (view >= 0) a["bufferView"] = view, a["byteOffset"] = offset;
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size() - 1);
  }
  int positions(const std::vector<float>& xyz) {
    return accessor(view(xyz.data(), xyz.size() * 4), kFloat, xyz.size() / 3, "VEC3");
  }
  int indices(const std::vector<uint32_t>& idx, int component_type) {
    std::vector<uint8_t> raw;
    for (uint32_t i : idx) {
      const int size = component_type == kUByte ? 1 : component_type == kUShort ? 2 : 4;
      for (int b = 0; b < size; ++b) raw.push_back(uint8_t(i >> (8 * b)));
    }
    return accessor(view(raw.data(), raw.size()), component_type, idx.size(), "SCALAR");
  }
  int mesh(nlohmann::json primitives) {
    j["meshes"].push_back({{"primitives", primitives}});
    return int(j["meshes"].size() - 1);
  }
  int node(nlohmann::json n) {
    j["nodes"].push_back(n);
    return int(j["nodes"].size() - 1);
  }
  void scene(std::vector<int> roots) {
    j["scenes"] = {{{"nodes", roots}}};
    j["scene"] = 0;
  }
  std::string write_glb(const std::string& name) {
    nlohmann::json jj = j;
    while (bin.size() % 4) bin.push_back(0);
    jj["buffers"] = {{{"byteLength", bin.size()}}};
    std::string text = jj.dump();
    while (text.size() % 4) text.push_back(' ');
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int b = 0; b < 4; ++b) out.push_back(uint8_t(v >> (8 * b)));
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(uint32_t(text.size()));
    out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), text.begin(), text.end());
    u32(uint32_t(bin.size()));
    out.insert(out.end(), {'B', 'I', 'N', '\0'});
    out.insert(out.end(), bin.begin(), bin.end());
    return write_bytes(name, out);
  }
  // .gltf with the buffer in NAME.bin beside it.
  std::string write_gltf(const std::string& name) {
    nlohmann::json jj = j;
    const std::string bin_name = name + ".bin";
    jj["buffers"] = {{{"byteLength", bin.size()}, {"uri", bin_name}}};
    write_bytes(bin_name, bin);
    return write_text(name, jj.dump(1));
  }
};

// A tetrahedron, outward.
const std::vector<float> kTetra = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<uint32_t> kTetraIdx = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

Gltf tetra_gltf(int index_type) {
  Gltf g;
  const int pos = g.positions(kTetra);
  const int idx = g.indices(kTetraIdx, index_type);
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}});
  g.scene({g.node({{"mesh", m}})});
  return g;
}

// ---- glTF ---------------------------------------------------------------------

class GltfIndexTypes : public ::testing::TestWithParam<int> {};

TEST_P(GltfIndexTypes, TrianglesWithIndices) {
  const std::string path = tetra_gltf(GetParam()).write_glb("tetra_" + std::to_string(GetParam()) + ".glb");
  const ImportedMesh m = import_mesh(path);
  EXPECT_EQ(m.format, "gltf");
  EXPECT_EQ(m.source, path);
  ASSERT_EQ(m.mesh.vertex_count(), 4u);
  ASSERT_EQ(m.mesh.triangle_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, kTetraIdx);
  EXPECT_EQ(std::vector<float>(m.mesh.positions), kTetra);
  EXPECT_NEAR(signed_volume(m), 1.0 / 6, 1e-9);
}
INSTANTIATE_TEST_SUITE_P(ImportGltf, GltfIndexTypes, ::testing::Values(kUByte, kUShort, kUInt));

TEST(ImportGltf, AsciiWithExternalBuffer) {
  const std::string path = tetra_gltf(kUShort).write_gltf("tetra_ext.gltf");
  const ImportedMesh m = import_mesh(path);
  EXPECT_EQ(m.mesh.vertex_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, kTetraIdx);
}

TEST(ImportGltf, NonIndexed) {
  Gltf g;
  const int pos = g.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5, 6, 5, 5, 5, 6, 5});
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("nonindexed.glb"));
  ASSERT_EQ(m.mesh.triangle_count(), 2u);
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST(ImportGltf, TriangleStripAlternatesWinding) {
  Gltf g;
  const int pos = g.positions({0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0});
  const int idx = g.indices({0, 1, 2, 3, 4}, kUByte);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 5}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("strip.glb"));
  ASSERT_EQ(m.mesh.triangle_count(), 3u);
  // glTF 3.7.2.1: p_i = {v_i, v_(i+(1+i%2)), v_(i+(2-i%2))}
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{1, 3, 2}));
  EXPECT_EQ(tri(m, 2), (std::array<uint32_t, 3>{2, 3, 4}));
}

TEST(ImportGltf, TriangleStripDropsDegenerateJoins) {
  Gltf g;
  const int pos = g.positions({0, 0, 0, 0, 1, 0, 1, 0, 0, 5, 0, 0, 5, 1, 0, 6, 0, 0});
  // Two strips joined by repeating 2 and 3: the 4 joining triangles are degenerate.
  const int idx = g.indices({0, 1, 2, 2, 3, 3, 4, 5}, kUShort);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 5}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("strip_joined.glb"));
  EXPECT_EQ(m.mesh.triangle_count(), 2u);
  EXPECT_TRUE(has_notice(m, "degenerate strip/fan triangles")) << notices_of(m);
}

TEST(ImportGltf, TriangleFan) {
  Gltf g;
  const int pos = g.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0});
  const int idx = g.indices({0, 1, 2, 3, 4}, kUInt);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 6}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("fan.glb"));
  ASSERT_EQ(m.mesh.triangle_count(), 3u);
  // glTF 3.7.2.1: p_i = {v_(i+1), v_(i+2), v_0}
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{1, 2, 0}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{2, 3, 0}));
  EXPECT_EQ(tri(m, 2), (std::array<uint32_t, 3>{3, 4, 0}));
}

TEST(ImportGltf, PointsAndLinesSkippedWithNotice) {
  Gltf g;
  const int pos = g.positions(kTetra);
  const int idx = g.indices(kTetraIdx, kUByte);
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 0}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 1}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 3}}});
  g.scene({g.node({{"mesh", m}})});
  const ImportedMesh im = import_mesh(g.write_glb("points_lines.glb"));
  EXPECT_EQ(im.mesh.triangle_count(), 4u);
  EXPECT_EQ(im.mesh.vertex_count(), 4u);
  EXPECT_TRUE(has_notice(im, "skipped primitive of mode POINTS")) << notices_of(im);
  EXPECT_TRUE(has_notice(im, "skipped primitive of mode LINES")) << notices_of(im);
  EXPECT_TRUE(has_notice(im, "skipped primitive of mode LINE_STRIP")) << notices_of(im);
}

TEST(ImportGltf, NodeTransformsComposeDownTheHierarchy) {
  Gltf g;
  const int pos = g.positions({1, 0, 0, 0, 1, 0, 0, 0, 1});
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}}}});
  const double s = std::sqrt(0.5);
  // child: rotate 90 degrees about z, scale 2; parent: translate (10, 20, 30).
  const int child = g.node({{"mesh", m}, {"rotation", {0, 0, s, s}}, {"scale", {2, 2, 2}}});
  // matrix node (column-major): x -> y, y -> -x, translate (0, 0, 5)
  const int mat = g.node({{"mesh", m}, {"matrix", {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}});
  const int parent = g.node({{"translation", {10, 20, 30}}, {"children", {child}}});
  g.scene({parent, mat});
  const ImportedMesh im = import_mesh(g.write_glb("transforms.glb"));
  ASSERT_EQ(im.mesh.vertex_count(), 6u);
  ASSERT_EQ(im.mesh.triangle_count(), 2u);
  // (1,0,0) -> rot (0,1,0) -> scale (0,2,0) -> +t
  expect_vertex(im, 0, 10, 22, 30);
  expect_vertex(im, 1, 8, 20, 30);
  expect_vertex(im, 2, 10, 20, 32);
  expect_vertex(im, 3, 0, 1, 5);
  expect_vertex(im, 4, -1, 0, 5);
  expect_vertex(im, 5, 0, 0, 6);
  EXPECT_EQ(tri(im, 1), (std::array<uint32_t, 3>{3, 4, 5}));
}

TEST(ImportGltf, MirroringTransformFlipsWinding) {
  Gltf g;
  const int pos = g.positions(kTetra);
  const int idx = g.indices(kTetraIdx, kUByte);
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}});
  g.scene({g.node({{"mesh", m}, {"scale", {-1, 1, 1}}})});
  const ImportedMesh im = import_mesh(g.write_glb("mirror.glb"));
  EXPECT_NEAR(signed_volume(im), 1.0 / 6, 1e-9);  // still outward
  EXPECT_EQ(tri(im, 0), (std::array<uint32_t, 3>{0, 1, 2}));
}

TEST(ImportGltf, ByteStrideInterleaved) {
  Gltf g;
  // position + normal interleaved, 24 bytes per vertex
  std::vector<float> inter;
  for (size_t i = 0; i < 4; ++i) {
    inter.insert(inter.end(), {kTetra[3 * i], kTetra[3 * i + 1], kTetra[3 * i + 2], 9, 9, 9});
  }
  const int v = g.view(inter.data(), inter.size() * 4, 24);
  const int pos = g.accessor(v, kFloat, 4, "VEC3", 0);
  const int nrm = g.accessor(v, kFloat, 4, "VEC3", 12);
  const int idx = g.indices(kTetraIdx, kUShort);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", idx}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("stride.glb"));
  EXPECT_EQ(std::vector<float>(m.mesh.positions), kTetra);
}

TEST(ImportGltf, SparseAccessor) {
  Gltf g;
  // Base positions: the tetrahedron with vertex 3 at (0,0,9); sparse sets it to (0,0,1).
  std::vector<float> base = kTetra;
  base[11] = 9;
  const int bv = g.view(base.data(), base.size() * 4);
  const uint8_t sidx[] = {3, 0, 0, 0};
  const float sval[] = {0, 0, 1};
  const int iv = g.view(sidx, 4);
  const int vv = g.view(sval, 12);
  const int pos = g.accessor(bv, kFloat, 4, "VEC3");
  g.j["accessors"][size_t(pos)]["sparse"] = {
      {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", kUByte}}}, {"values", {{"bufferView", vv}}}};
  const int idx = g.indices(kTetraIdx, kUByte);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("sparse.glb"));
  EXPECT_EQ(std::vector<float>(m.mesh.positions), kTetra);
}

TEST(ImportGltf, SparseAccessorWithoutBufferView) {
  Gltf g;
  const uint8_t sidx[] = {1, 2, 3, 0};
  const float sval[] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const int iv = g.view(sidx, 3);
  const int vv = g.view(sval, sizeof sval);
  const int pos = g.accessor(-1, kFloat, 4, "VEC3");
  g.j["accessors"][size_t(pos)]["sparse"] = {
      {"count", 3}, {"indices", {{"bufferView", iv}, {"componentType", kUByte}}}, {"values", {{"bufferView", vv}}}};
  const int idx = g.indices(kTetraIdx, kUByte);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("sparse_noview.glb"));
  EXPECT_EQ(std::vector<float>(m.mesh.positions), kTetra);
}

TEST(ImportGltf, QuantizedNormalizedShortPositions) {
  Gltf g;
  // 8-byte stride (attributes are aligned to 4 bytes): x, y, z, padding
  const int16_t q[] = {0, 0, 0, 0, 32767, 0, 0, 0, 0, 32767, 0, 0, 0, 0, 32767, 0};
  const int pos = g.accessor(g.view(q, sizeof q, 8), kShort, 4, "VEC3", 0, true);
  const int idx = g.indices(kTetraIdx, kUByte);
  g.j["extensionsUsed"] = {"KHR_mesh_quantization"};
  g.j["extensionsRequired"] = {"KHR_mesh_quantization"};
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}})});
  const ImportedMesh m = import_mesh(g.write_glb("quantized.glb"));
  EXPECT_EQ(std::vector<float>(m.mesh.positions), kTetra);
}

TEST(ImportGltf, DefaultSceneAndRootNodes) {
  Gltf g;
  const int pos = g.positions(kTetra);
  const int idx = g.indices(kTetraIdx, kUByte);
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}});
  const int a = g.node({{"mesh", m}});
  const int b = g.node({{"mesh", m}, {"translation", {5, 0, 0}}});
  const int c = g.node({{"mesh", m}, {"translation", {9, 0, 0}}});
  g.j["scenes"] = {{{"nodes", {a}}}, {{"nodes", {b, c}}}};
  g.j["scene"] = 1;
  ImportedMesh im = import_mesh(g.write_glb("scenes.glb"));
  EXPECT_EQ(im.mesh.triangle_count(), 8u);
  expect_vertex(im, 0, 5, 0, 0);
  // Without scenes: every root node.
  g.j.erase("scenes");
  g.j.erase("scene");
  im = import_mesh(g.write_glb("noscene.glb"));
  EXPECT_EQ(im.mesh.triangle_count(), 12u);
  EXPECT_TRUE(has_notice(im, "no scene")) << notices_of(im);
}

TEST(ImportGltf, DracoRequiredIsRejected) {
  Gltf g = tetra_gltf(kUByte);
  g.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  g.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  EXPECT_IMPORT_ERROR(g.write_glb("draco.glb"), ErrorCode::VolumeFormat, "KHR_draco_mesh_compression", "decompress");
  EXPECT_IMPORT_ERROR(g.write_gltf("draco.gltf"), ErrorCode::VolumeFormat, "KHR_draco_mesh_compression", "decompress");
}

TEST(ImportGltf, MeshoptRequiredIsRejected) {
  Gltf g = tetra_gltf(kUByte);
  g.j["extensionsUsed"] = {"EXT_meshopt_compression"};
  g.j["extensionsRequired"] = {"EXT_meshopt_compression"};
  EXPECT_IMPORT_ERROR(g.write_glb("meshopt.glb"), ErrorCode::VolumeFormat, "EXT_meshopt_compression", "decompress",
                      "gltfpack");
}

TEST(ImportGltf, DracoPrimitiveWithoutFallbackIsRejected) {
  Gltf g;
  const int pos = g.accessor(-1, kFloat, 4, "VEC3");  // data only in the Draco stream
  const uint8_t fake[8] = {};
  const int dv = g.view(fake, sizeof fake);
  const int m = g.mesh({{{"attributes", {{"POSITION", pos}}},
                         {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", dv}, {"attributes", {{"POSITION", 0}}}}}}}}});
  g.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  g.scene({g.node({{"mesh", m}})});
  EXPECT_IMPORT_ERROR(g.write_glb("draco_prim.glb"), ErrorCode::VolumeFormat, "KHR_draco_mesh_compression", "decompress");
}

TEST(ImportGltf, DracoPrimitiveWithFallbackUsesIt) {
  Gltf g = tetra_gltf(kUByte);
  const uint8_t fake[8] = {};
  const int dv = g.view(fake, sizeof fake);
  g.j["meshes"][0]["primitives"][0]["extensions"] = {
      {"KHR_draco_mesh_compression", {{"bufferView", dv}, {"attributes", {{"POSITION", 0}}}}}};
  g.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  const ImportedMesh m = import_mesh(g.write_glb("draco_fallback.glb"));
  EXPECT_EQ(m.mesh.triangle_count(), 4u);
  EXPECT_TRUE(has_notice(m, "uncompressed fallback")) << notices_of(m);
}

TEST(ImportGltf, UnknownRequiredExtensionIsRejected) {
  Gltf g = tetra_gltf(kUByte);
  g.j["extensionsUsed"] = {"EXT_something_new"};
  g.j["extensionsRequired"] = {"EXT_something_new"};
  EXPECT_IMPORT_ERROR(g.write_glb("unknown_ext.glb"), ErrorCode::VolumeFormat, "EXT_something_new");
}

TEST(ImportGltf, IndexOutOfRange) {
  Gltf g;
  const int pos = g.positions(kTetra);
  const int idx = g.indices({0, 1, 4}, kUByte);
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}})});
  EXPECT_IMPORT_ERROR(g.write_glb("bad_index.glb"), ErrorCode::VolumeData, "index 4", "vertex count 4");
}

TEST(ImportGltf, AccessorPastItsBufferView) {
  Gltf g;
  const int v = g.view(kTetra.data(), kTetra.size() * 4);
  const int pos = g.accessor(v, kFloat, 5, "VEC3");  // 5 vertices in a 4-vertex view
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}}})}})});
  EXPECT_IMPORT_ERROR(g.write_glb("past_view.glb"), ErrorCode::VolumeData, "runs past the end of bufferView");
}

TEST(ImportGltf, StrideTooSmall) {
  Gltf g;
  const int v = g.view(kTetra.data(), kTetra.size() * 4, 8);
  const int pos = g.accessor(v, kFloat, 4, "VEC3");
  g.scene({g.node({{"mesh", g.mesh({{{"attributes", {{"POSITION", pos}}}}})}})});
  EXPECT_IMPORT_ERROR(g.write_glb("small_stride.glb"), ErrorCode::VolumeData, "byteStride");
}

TEST(ImportGltf, NodeCycle) {
  Gltf g = tetra_gltf(kUByte);
  g.j["nodes"][0]["children"] = {1};
  g.node({{"children", {0}}});
  EXPECT_IMPORT_ERROR(g.write_glb("cycle.glb"), ErrorCode::VolumeData, "cycle");
}

TEST(ImportGltf, TruncatedGlb) {
  const std::string full = tetra_gltf(kUByte).write_glb("whole.glb");
  std::ifstream f(full, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::vector<size_t> keeps = {bytes.size() - 20, 30, 10};
  for (size_t keep : keeps) {
    bytes.resize(keep);
    EXPECT_IMPORT_ERROR(write_bytes("truncated_" + std::to_string(keep) + ".glb", bytes), ErrorCode::VolumeData);
  }
}

TEST(ImportGltf, MalformedJson) {
  EXPECT_IMPORT_ERROR(write_text("bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {"), ErrorCode::VolumeData);
}

TEST(ImportGltf, MissingFile) {
  EXPECT_IMPORT_ERROR(temp_dir() + "/does_not_exist.glb", ErrorCode::Io);
}

TEST(ImportMesh, UnknownExtension) {
  EXPECT_IMPORT_ERROR(write_text("mesh.3mf", "3mf\n"), ErrorCode::VolumeFormat, ".3mf", ".obj", ".stl", ".vtk", ".ply");
}

// ---- STL ----------------------------------------------------------------------

void put_le32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void put_lef32(std::vector<uint8_t>& b, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  put_le32(b, u);
}

// A binary STL of the given triangles (9 floats each), normals (1, 2, 3) (not used by readers).
std::vector<uint8_t> binary_stl(const std::vector<float>& corners, const std::string& header = "test") {
  std::vector<uint8_t> b(80, ' ');
  std::memcpy(b.data(), header.data(), std::min<size_t>(80, header.size()));
  put_le32(b, uint32_t(corners.size() / 9));
  for (size_t t = 0; t < corners.size(); t += 9) {
    put_lef32(b, 1), put_lef32(b, 2), put_lef32(b, 3);
    for (size_t k = 0; k < 9; ++k) put_lef32(b, corners[t + k]);
    b.push_back(0), b.push_back(0);
  }
  return b;
}

// Two triangles sharing the edge (1,0,0)-(0,1,0); the shared corners are
// repeated, one of them with -0 for +0.
const std::vector<float> kTwo = {0, 0, 0, 1, 0, 0, 0, 1, 0, /**/ 1, -0.0f, 0, 1, 1, 0, 0, 1, 0};

// ---- VTK legacy ------------------------------------------------------------

std::string vtk_text(const std::string& version, const std::string& body, const std::string& mode = "ASCII") {
  return "# vtk DataFile Version " + version + "\nmesh\n" + mode + "\n" + body;
}
const char* const kVtkSquare = "POINTS 4 float\n0 0 0  1 0 0  0 1 0  1 1 0\n";

TEST(ImportVtk, PolydataBothCellLayouts) {
  // Version 3.0: a count before each cell; a quad becomes a fan; VERTS and LINES are skipped.
  const ImportedMesh a = import_mesh(write_text(
      "old.vtk", vtk_text("3.0", std::string("DATASET POLYDATA\nFIELD FieldData 1\nt 1 1 double\n0.5\n") + kVtkSquare +
                                     "VERTS 1 2\n1 3\nLINES 1 3\n2 0 1\nPOLYGONS 2 8\n3 0 1 2\n3 1 3 2\n"
                                     "POINT_DATA 4\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4\n")));
  EXPECT_EQ(a.format, "vtk");
  ASSERT_EQ(a.mesh.vertex_count(), 4u);
  EXPECT_EQ(a.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  EXPECT_EQ(a.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  ASSERT_EQ(a.notices.size(), 2u);
  EXPECT_NE(a.notices[0].find("VERTS cell"), std::string::npos) << a.notices[0];
  // Version 5.1: OFFSETS and CONNECTIVITY; one quad as a fan.
  const ImportedMesh b = import_mesh(write_text(
      "new.vtk", vtk_text("5.1", std::string("DATASET POLYDATA\n") + kVtkSquare +
                                     "POLYGONS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 3 2\n")));
  EXPECT_EQ(b.mesh.triangles, (std::vector<uint32_t>{0, 1, 3, 0, 3, 2}));
  EXPECT_TRUE(b.notices.empty());
  // Triangle strips: the second triangle flipped to keep the winding.
  const ImportedMesh c = import_mesh(
      write_text("strip.vtk", vtk_text("4.2", std::string("DATASET POLYDATA\n") + kVtkSquare +
                                                  "TRIANGLE_STRIPS 1 5\n4 0 1 2 3\n")));
  EXPECT_EQ(c.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
}

TEST(ImportVtk, BinaryAndGzip) {
  // BINARY version 5.1 with double points and int32 offsets, as a big-endian byte stream.
  std::string b = vtk_text("5.1", "DATASET POLYDATA\nPOINTS 3 double\n", "BINARY");
  const auto be = [&](uint64_t u, int bytes) {
    for (int k = bytes - 1; k >= 0; --k) b += char((u >> (8 * k)) & 0xff);
  };
  for (double d : {0.0, 0.0, 0.0, 2.5, 0.0, 0.0, 0.0, -1.0, 0.0}) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    be(u, 8);
  }
  b += "\nPOLYGONS 2 3\nOFFSETS int\n";
  be(0, 4);
  be(3, 4);
  b += "\nCONNECTIVITY vtktypeint64\n";
  for (int i : {0, 1, 2}) be(uint64_t(i), 8);
  b += "\n";
  const ImportedMesh m = import_mesh(write_text("bin.vtk", b));
  EXPECT_EQ(m.mesh.positions, (std::vector<float>{0, 0, 0, 2.5f, 0, 0, 0, -1, 0}));
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
  const std::vector<uint8_t> raw(b.begin(), b.end());
  EXPECT_EQ(import_mesh(write_bytes("bin_gz.vtk", isc::test::gzip_bytes(raw, 6))).mesh.triangles, m.mesh.triangles);
}

TEST(ImportVtk, UnstructuredGridCellTypes) {
  // meshio's layout: CELLS and CELL_TYPES. Triangle, quad, pixel (corners row by row), strip; a line and a tetra skipped.
  const std::string grid = std::string("DATASET UNSTRUCTURED_GRID\n") + kVtkSquare +
                           "CELLS 6 27\n3 0 1 2\n4 0 1 3 2\n4 0 1 2 3\n4 0 1 2 3\n2 0 1\n4 0 1 2 3\n"
                           "CELL_TYPES 6\n5\n9\n8\n6\n3\n10\n";
  const ImportedMesh m = import_mesh(write_text("grid.vtk", vtk_text("4.2", grid)));
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 1, 3, 0, 3, 2, 0, 1, 3, 0, 3, 2, 0, 1, 2, 1, 3, 2}));
  ASSERT_EQ(m.notices.size(), 2u);
  EXPECT_NE(m.notices[0].find("VTK type 3"), std::string::npos) << m.notices[0];
  EXPECT_NE(m.notices[1].find("VTK type 10"), std::string::npos) << m.notices[1];
}

TEST(ImportVtk, Errors) {
  const std::string pd = std::string("DATASET POLYDATA\n") + kVtkSquare;
  EXPECT_IMPORT_ERROR(write_text("volume.vtk", vtk_text("3.0", "DATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n")),
                      ErrorCode::VolumeFormat, "STRUCTURED_POINTS is a volume, not a mesh", "isc encode");
  EXPECT_IMPORT_ERROR(write_text("sgrid.vtk", vtk_text("3.0", "DATASET STRUCTURED_GRID\n")), ErrorCode::VolumeFormat,
                      "STRUCTURED_GRID is not supported");
  EXPECT_IMPORT_ERROR(write_text("notvtk.vtk", "solid x\n"), ErrorCode::VolumeFormat, "not a legacy VTK file");
  EXPECT_IMPORT_ERROR(write_text("order.vtk", vtk_text("3.0", "DATASET POLYDATA\nPOLYGONS 1 4\n3 0 1 2\n")),
                      ErrorCode::VolumeData, "line 5", "POLYGONS comes before POINTS");
  EXPECT_IMPORT_ERROR(write_text("range.vtk", vtk_text("3.0", pd + "POLYGONS 1 4\n3 0 1 4\n")), ErrorCode::VolumeData,
                      "POLYGONS cell 0 names point 4, outside the 4 POINTS");
  EXPECT_IMPORT_ERROR(write_text("count.vtk", vtk_text("3.0", pd + "POLYGONS 2 8\n3 0 1 2\n9 1 3 2\n")),
                      ErrorCode::VolumeData, "POLYGONS cell 1 declares 9 points");
  EXPECT_IMPORT_ERROR(write_text("spare.vtk", vtk_text("3.0", pd + "POLYGONS 1 5\n3 0 1 2 7\n")), ErrorCode::VolumeData,
                      "its 1 cells use 4 of the 5 integers");
  EXPECT_IMPORT_ERROR(write_text("two.vtk", vtk_text("3.0", pd + "POLYGONS 1 3\n2 0 1\n")), ErrorCode::VolumeData,
                      "POLYGONS cell 0 has 2 points (at least 3)");
  EXPECT_IMPORT_ERROR(
      write_text("offsets.vtk", vtk_text("5.1", pd + "POLYGONS 2 3\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY "
                                                     "vtktypeint64\n0 1 2\n")),
      ErrorCode::VolumeData, "OFFSETS run from 0 to 4, not from 0 to the 3 CONNECTIVITY values");
  EXPECT_IMPORT_ERROR(write_text("layout.vtk", vtk_text("5.1", pd + "POLYGONS 2 3\n3 0 1 2\n")), ErrorCode::VolumeData,
                      "'3' where OFFSETS was expected");
  EXPECT_IMPORT_ERROR(write_text("nan.vtk", vtk_text("3.0", "DATASET POLYDATA\nPOINTS 1 float\n0 nan 0\n")),
                      ErrorCode::VolumeData, "vertex 1");
  EXPECT_IMPORT_ERROR(write_text("word.vtk", vtk_text("3.0", "DATASET POLYDATA\nPOINTS 2 float\n0 1 2 3 x 5\n")),
                      ErrorCode::VolumeData, "POINTS value 5 = 'x' is not a number");
  EXPECT_IMPORT_ERROR(write_text("types.vtk", vtk_text("4.2", std::string("DATASET UNSTRUCTURED_GRID\n") + kVtkSquare +
                                                                  "CELLS 1 4\n3 0 1 2\nCELL_TYPES 2\n5 5\n")),
                      ErrorCode::VolumeData, "CELL_TYPES 2 differs from the 1 cells of CELLS");
  EXPECT_IMPORT_ERROR(write_text("tri4.vtk", vtk_text("4.2", std::string("DATASET UNSTRUCTURED_GRID\n") + kVtkSquare +
                                                                 "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n5\n")),
                      ErrorCode::VolumeData, "CELLS cell 0 of type 5 has 4 points, not 3");
  EXPECT_IMPORT_ERROR(write_text("key.vtk", vtk_text("3.0", pd + "NORMALS n float\n")), ErrorCode::VolumeData,
                      "'NORMALS' is not a DATASET POLYDATA keyword");
  EXPECT_IMPORT_ERROR(write_text("nopoints.vtk", vtk_text("3.0", "DATASET POLYDATA\n")), ErrorCode::VolumeData,
                      "no POINTS");
  // A count far beyond the file allocates nothing.
  EXPECT_IMPORT_ERROR(write_text("huge.vtk", vtk_text("3.0", "DATASET POLYDATA\nPOINTS 200000000 float\n0 0 0\n")),
                      ErrorCode::VolumeData, "declares 600000000 values, more than the rest of the file can hold");
}

// ---- PLY -------------------------------------------------------------------

TEST(ImportPly, AsciiWithExtraPropertiesAndElements) {
  // Normals and colours skipped, a quad as a fan, an 'edge' element skipped with a notice.
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nproperty float nx\r\nproperty uchar red\r\nproperty list uchar float extra\r\n"
      "element face 2\r\nproperty uchar flags\r\nproperty list uchar int vertex_indices\r\nelement edge 1\r\n"
      "property int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
      "0 0 0 1 255 2 0.5 0.5\r\n1 0 0 1 255 0\r\n0 1 0 1 255 1 7\r\n1 1 0 1 255 0\r\n"
      "9 3 0 1 2\r\n9 4 1 3 2 0\r\n0 1\r\n";
  const ImportedMesh m = import_mesh(write_text("extra.ply", text));
  EXPECT_EQ(m.format, "ply");
  EXPECT_EQ(m.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 1, 2, 0}));
  ASSERT_EQ(m.notices.size(), 1u);
  EXPECT_NE(m.notices[0].find("'edge' element"), std::string::npos) << m.notices[0];
}

TEST(ImportPly, BinaryBothByteOrders) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    std::string b = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                    "element face 1\nproperty list uint8 uint32 vertex_index\nend_header\n";
    const auto put = [&](uint64_t u, int n) {
      for (int k = 0; k < n; ++k) b += char((u >> (8 * (big ? n - 1 - k : k))) & 0xff);
    };
    for (double d : {0.0, 0.0, 0.0, 2.5, 0.0, 0.0, 0.0, -1.0, 0.0}) {
      uint64_t u;
      std::memcpy(&u, &d, 8);
      put(u, 8);
    }
    b += char(3);
    for (int i : {0, 1, 2}) put(uint64_t(i), 4);
    const ImportedMesh m = import_mesh(write_text(big ? "be.ply" : "le.ply", b));
    EXPECT_EQ(m.mesh.positions, (std::vector<float>{0, 0, 0, 2.5f, 0, 0, 0, -1, 0}));
    EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
  }
}

TEST(ImportPly, Errors) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_IMPORT_ERROR(write_text("magic.ply", "plx\n"), ErrorCode::VolumeFormat, "not a PLY file");
  EXPECT_IMPORT_ERROR(write_text("format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"),
                      ErrorCode::VolumeData, "header line 2", "binary_middle_endian");
  EXPECT_IMPORT_ERROR(write_text("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), ErrorCode::VolumeData,
                      "ends before 'end_header'");
  EXPECT_IMPORT_ERROR(write_text("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\n"),
                      ErrorCode::VolumeData, "header line 4", "'half' is not a PLY type");
  EXPECT_IMPORT_ERROR(write_text("prop.ply", "ply\nformat ascii 1.0\nproperty float x\n"), ErrorCode::VolumeData,
                      "header line 3", "a property before any element");
  EXPECT_IMPORT_ERROR(write_text("key.ply", "ply\nformat ascii 1.0\nelements vertex 1\n"), ErrorCode::VolumeData,
                      "'elements' is not a PLY header keyword");
  EXPECT_IMPORT_ERROR(write_text("noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                            "property float y\nend_header\n0 0\n"),
                      ErrorCode::VolumeData, "header line 3", "no property z");
  EXPECT_IMPORT_ERROR(write_text("noidx.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                              "property float y\nproperty float z\nelement face 1\nproperty int a\n"
                                              "end_header\n" + verts + "1\n"),
                      ErrorCode::VolumeData, "header line 7", "no list property vertex_indices");
  EXPECT_IMPORT_ERROR(write_text("range.ply", head + verts + "3 0 1 3\n"), ErrorCode::VolumeData,
                      "face 0 names vertex 3, outside the 3 vertices", "line 13");
  EXPECT_IMPORT_ERROR(write_text("two.ply", head + verts + "2 0 1\n"), ErrorCode::VolumeData,
                      "face 0 has 2 points (at least 3)");
  EXPECT_IMPORT_ERROR(write_text("word.ply", head + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"), ErrorCode::VolumeData,
                      "vertex 1 y: 'x' is not a number", "line 11");
  EXPECT_IMPORT_ERROR(write_text("short.ply", head + verts + "3 0 1"), ErrorCode::VolumeData,
                      "the file ends within face 0 index");
  EXPECT_IMPORT_ERROR(write_text("nan.ply", head + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"), ErrorCode::VolumeData,
                      "vertex 2");
  // A header that ends the file without its newline, and data on the end_header line (fuzz_ply).
  EXPECT_IMPORT_ERROR(write_text("eoh.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                                            "property float y\nproperty float z\nend_header"),
                      ErrorCode::VolumeData, "the file ends within vertex 0 x");
  EXPECT_IMPORT_ERROR(write_text("eoh2.ply", "ply\nformat binary_little_endian 1.0\nend_header\t\x01\x02\n"),
                      ErrorCode::VolumeData, "header line 3", "'end_header' must be alone on its line");
  EXPECT_IMPORT_ERROR(write_text("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 200000000\n"
                                             "property float x\nproperty float y\nproperty float z\nend_header\n1234"),
                      ErrorCode::VolumeData, "header line 3", "more than the 4 bytes after the header can hold");
}

TEST(ImportStl, BinaryCornersAreWeldedInFirstUseOrder) {
  const ImportedMesh m = import_mesh(write_bytes("two.stl", binary_stl(kTwo)));
  EXPECT_EQ(m.format, "stl");
  ASSERT_EQ(m.mesh.vertex_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  EXPECT_EQ(m.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
}

TEST(ImportStl, BinaryWhoseHeaderSaysSolid) {
  // Many binary writers start the header with "solid": the size decides.
  const ImportedMesh m = import_mesh(write_bytes("solid_header.stl", binary_stl(kTwo, "solid from a CAD tool")));
  EXPECT_EQ(m.mesh.triangle_count(), 2u);
}

TEST(ImportStl, AsciiSolidsFacetsAndKeywordCase) {
  const std::string text =
      "solid first\r\n"
      "  facet normal 0 0 1\r\n    outer loop\r\n      vertex 0 0 0\r\n      vertex 1 0 0\r\n"
      "      vertex 0 1 0\r\n    endloop\r\n  endfacet\r\nendsolid first\r\n"
      "SOLID second\n FACET NORMAL 0 0 1 OUTER LOOP VERTEX 1 0 0 VERTEX 1.0 1e0 0 VERTEX 0 +1 0 ENDLOOP ENDFACET\n"
      "ENDSOLID\n";
  const ImportedMesh m = import_mesh(write_text("two_solids.stl", text));
  ASSERT_EQ(m.mesh.vertex_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  bool merged = false;
  for (const std::string& n : m.notices) merged = merged || n.find("merged 2 solids") != std::string::npos;
  EXPECT_TRUE(merged);
}

TEST(ImportStl, EmptyFilesHaveANotice) {
  const ImportedMesh b = import_mesh(write_bytes("empty.stl", binary_stl({})));
  EXPECT_EQ(b.mesh.triangle_count(), 0u);
  ASSERT_FALSE(b.notices.empty());
  EXPECT_NE(b.notices.back().find("no triangles"), std::string::npos);
  const ImportedMesh a = import_mesh(write_text("empty_ascii.stl", "solid nothing\nendsolid nothing\n"));
  EXPECT_EQ(a.mesh.triangle_count(), 0u);
}

TEST(ImportStl, BinaryErrors) {
  std::vector<uint8_t> b = binary_stl(kTwo);
  b.pop_back();
  EXPECT_IMPORT_ERROR(write_bytes("short.stl", b), ErrorCode::VolumeData, "declares 2 triangles", "84 + 50 x 2 = 184 bytes",
                   "has 183");
  EXPECT_IMPORT_ERROR(write_bytes("tiny.stl", std::vector<uint8_t>(10, 1)), ErrorCode::VolumeFormat, "10 bytes", "neither ASCII STL");
  std::vector<float> nan = kTwo;
  nan[13] = std::nanf("");
  EXPECT_IMPORT_ERROR(write_bytes("nan.stl", binary_stl(nan)), ErrorCode::VolumeData, "triangle 2", "corner 2", "not finite");
  std::vector<float> inf = kTwo;
  inf[0] = INFINITY;
  EXPECT_IMPORT_ERROR(write_bytes("inf.stl", binary_stl(inf)), ErrorCode::VolumeData, "triangle 1", "corner 1");
}

TEST(ImportStl, AsciiErrorsNameTheLine) {
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  EXPECT_IMPORT_ERROR(write_text("no_outer.stl", "solid x\nfacet normal 0 0 1\nloop\n"), ErrorCode::VolumeData, "line 3",
                   "expected 'outer'", "'loop'");
  EXPECT_IMPORT_ERROR(write_text("bad_number.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n"),
                   ErrorCode::VolumeData, "line 4", "expected a number", "'zero'");
  EXPECT_IMPORT_ERROR(write_text("quad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                     "vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"),
                   ErrorCode::VolumeData, "line 7", "more than 3 vertices");
  EXPECT_IMPORT_ERROR(write_text("open_facet.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
                   ErrorCode::VolumeData, "ends where 'vertex' was expected");
  EXPECT_IMPORT_ERROR(write_text("open_solid.stl", "solid x\n" + facet), ErrorCode::VolumeData, "ends inside a solid");
  EXPECT_IMPORT_ERROR(write_text("junk.stl", "solid x\n" + facet + "endsolid x\nfacet\n"), ErrorCode::VolumeData, "line 10",
                   "expected 'solid'");
  EXPECT_IMPORT_ERROR(write_text("big.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\n"),
                   ErrorCode::VolumeData, "line 5", "not a finite float32");
  EXPECT_IMPORT_ERROR(write_text("endloop.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                        "vertex 0 1 0\nendfacet\n"),
                   ErrorCode::VolumeData, "line 7", "expected 'endloop'");
}

// ---- OBJ ----------------------------------------------------------------------

TEST(ImportObj, TrianglesPolygonsAndIndexForms) {
  const std::string path = write_text("forms.obj",
                                      "# comment line\n"
                                      "mtllib x.mtl\n"
                                      "o first\n"
                                      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0   # trailing comment\n"
                                      "vt 0 0\nvn 0 0 1\n"
                                      "g quad\nusemtl m\ns 1\n"
                                      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"  // quad -> 2 triangles
                                      "o second\n"
                                      "v 0 0 1\nv 1 0 1\nv 2 1 1\nv 1 2 1\nv 0 1 1\n"
                                      "f 5//1 6//1 7//1 8//1 9//1\n"  // pentagon -> 3
                                      "f 5/1 6/1 \\\n 7/1\n");          // continued line
  const ImportedMesh m = import_mesh(path);
  EXPECT_EQ(m.format, "obj");
  ASSERT_EQ(m.mesh.vertex_count(), 9u);
  ASSERT_EQ(m.mesh.triangle_count(), 6u);
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(tri(m, 4), (std::array<uint32_t, 3>{4, 7, 8}));
  EXPECT_EQ(tri(m, 5), (std::array<uint32_t, 3>{4, 5, 6}));
  expect_vertex(m, 6, 2, 1, 1);
}

TEST(ImportObj, NegativeIndicesAreRelative) {
  const ImportedMesh m = import_mesh(write_text("relative.obj",
                                                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                                                "v 5 0 0\nv 6 0 0\nv 5 1 0\nf -3/-1 -2/-1 -1/-1\n"
                                                "f 1 -2 -1\n"));
  ASSERT_EQ(m.mesh.triangle_count(), 3u);
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{3, 4, 5}));
  EXPECT_EQ(tri(m, 2), (std::array<uint32_t, 3>{0, 4, 5}));
}

TEST(ImportObj, ForwardReferenceAndCrlf) {
  const ImportedMesh m = import_mesh(write_text("forward.obj", "f 1 2 3\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\n"));
  EXPECT_EQ(m.mesh.triangle_count(), 1u);
}

TEST(ImportObj, LinesPointsAndShortFacesSkipped) {
  const ImportedMesh m = import_mesh(write_text("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 1\nf 1 2\nf 1 2 3\nfoo bar\n"));
  EXPECT_EQ(m.mesh.triangle_count(), 1u);
  EXPECT_TRUE(has_notice(m, "line element (l) at line 4")) << notices_of(m);
  EXPECT_TRUE(has_notice(m, "point element (p) at line 5")) << notices_of(m);
  EXPECT_TRUE(has_notice(m, "face with fewer than 3 vertices at line 6")) << notices_of(m);
  EXPECT_TRUE(has_notice(m, "unknown statement 'foo'")) << notices_of(m);
}

TEST(ImportObj, IndexOutOfRangeNamesTheLine) {
  EXPECT_IMPORT_ERROR(write_text("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"), ErrorCode::VolumeData,
                      "line 5", "index 4", "3 vertices");
}

TEST(ImportObj, RelativeIndexBeforeTheFirstVertex) {
  EXPECT_IMPORT_ERROR(write_text("bad_rel.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n"), ErrorCode::VolumeData, "line 3",
                      "-3");
}

TEST(ImportObj, IndexZero) {
  EXPECT_IMPORT_ERROR(write_text("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), ErrorCode::VolumeData, "line 4",
                      "index 0");
}

TEST(ImportObj, BadNumbers) {
  EXPECT_IMPORT_ERROR(write_text("bad_v.obj", "v 0 0 zero\n"), ErrorCode::VolumeData, "line 1", "zero");
  EXPECT_IMPORT_ERROR(write_text("short_v.obj", "v 0 0\n"), ErrorCode::VolumeData, "line 1");
  EXPECT_IMPORT_ERROR(write_text("bad_f.obj", "v 0 0 0\nf 1 x 1\n"), ErrorCode::VolumeData, "line 2");
  EXPECT_IMPORT_ERROR(write_text("nan_v.obj", "v 0 nan 0\n"), ErrorCode::VolumeData, "line 1");
}

TEST(ImportObj, CoordinateBeyondFloat32NamesTheVertex) {
  // 1e39 is a finite double but no float32: the importer names the vertex by its number in the file.
  EXPECT_IMPORT_ERROR(write_text("huge_v.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n"), ErrorCode::VolumeData,
                      "vertex 3", "float32 range");
}

TEST(ImportObj, TruncatedFile) {
  // Cut inside a face: the last face refers to a vertex that never comes.
  EXPECT_IMPORT_ERROR(write_text("truncated.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3"), ErrorCode::VolumeData, "line 3");
}

TEST(ImportObj, MissingFile) { EXPECT_IMPORT_ERROR(temp_dir() + "/missing.obj", ErrorCode::Io); }

// ---- VRML97 ---------------------------------------------------------------------

const char* const kHeader = "#VRML V2.0 utf8\n";

TEST(ImportVrml, IndexedFaceSetPolygonsCommentsCommas) {
  const std::string path = write_text("basic.wrl", std::string(kHeader) +
                                                       "# a comment { with brackets [\n"
                                                       "Shape {\n"
                                                       "  geometry IndexedFaceSet {\n"
                                                       "    coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, # c\n"
                                                       "                              2 0 0 ] }\n"
                                                       "    coordIndex [ 0, 1, 2, 3, -1, 1 4 2 ]\n"  // last lacks -1
                                                       "  }\n"
                                                       "}\n");
  const ImportedMesh m = import_mesh(path);
  EXPECT_EQ(m.format, "vrml");
  ASSERT_EQ(m.mesh.vertex_count(), 5u);
  ASSERT_EQ(m.mesh.triangle_count(), 3u);
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{0, 2, 3}));
  expect_vertex(m, tri(m, 2)[1], 2, 0, 0);
}

TEST(ImportVrml, TransformFields) {
  // rotation 90 degrees about z, scale 2 1 1, center 1 0 0, translation 0 0 5:
  // p -> T C R S -C p
  const std::string path =
      write_text("transform.wrl", std::string(kHeader) +
                                      "Transform { translation 0 0 5 rotation 0 0 1 1.5707963267948966 scale 2 1 1 "
                                      "center 1 0 0 children [\n"
                                      "  Shape { geometry IndexedFaceSet { coord Coordinate { point [ 2 0 0, 1 1 0, 1 0 1 ] }"
                                      " coordIndex [ 0 1 2 -1 ] } }\n"
                                      "] }\n");
  const ImportedMesh m = import_mesh(path);
  ASSERT_EQ(m.mesh.vertex_count(), 3u);
  // (2,0,0): -C (1,0,0) S (2,0,0) R (0,2,0) C (1,2,0) T (1,2,5)
  expect_vertex(m, 0, 1, 2, 5);
  // (1,1,0): -C (0,1,0) S (0,1,0) R (-1,0,0) C (0,0,0) T (0,0,5)
  expect_vertex(m, 1, 0, 0, 5);
  // (1,0,1): -C (0,0,1) S (0,0,1) R (0,0,1) C (1,0,1) T (1,0,6)
  expect_vertex(m, 2, 1, 0, 6);
}

TEST(ImportVrml, ScaleOrientation) {
  // scaleOrientation 90 degrees about z with scale 2 1 1 scales along y.
  const ImportedMesh m = import_mesh(write_text(
      "scaleorient.wrl", std::string(kHeader) +
                             "Transform { scale 2 1 1 scaleOrientation 0 0 1 1.5707963267948966 children Shape {"
                             " geometry IndexedFaceSet { coord Coordinate { point [ 1 0 0, 0 1 0, 0 0 1 ] } coordIndex [ 0 1 2 ] } } }\n"));
  expect_vertex(m, 0, 1, 0, 0);
  expect_vertex(m, 1, 0, 2, 0);
  expect_vertex(m, 2, 0, 0, 1);
}

TEST(ImportVrml, NestedGroupsAndDefUse) {
  const std::string path = write_text(
      "defuse.wrl", std::string(kHeader) +
                        "DEF TRI Shape { geometry IndexedFaceSet {\n"
                        "  coord DEF C Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } }\n"
                        "Transform { translation 10 0 0 children [ USE TRI\n"
                        "  Group { children [ Transform { translation 0 10 0 children USE TRI } ] } ] }\n"
                        "Shape { geometry IndexedFaceSet { coord USE C coordIndex [ 2 1 0 ] } }\n");
  const ImportedMesh m = import_mesh(path);
  ASSERT_EQ(m.mesh.triangle_count(), 4u);
  // "coord USE C" under the same (identity) transform shares C's vertices.
  ASSERT_EQ(m.mesh.vertex_count(), 9u);
  expect_vertex(m, 3, 10, 0, 0);   // second instance
  expect_vertex(m, 6, 10, 10, 0);  // third, under both transforms
  EXPECT_EQ(tri(m, 3), (std::array<uint32_t, 3>{2, 1, 0}));
}

TEST(ImportVrml, CcwFalseAndMirrorFlipWinding) {
  const std::string shape =
      "geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 ] ";
  const ImportedMesh m = import_mesh(write_text(
      "ccw.wrl", std::string(kHeader) + "Shape { " + shape + "ccw FALSE } }\n" +
                     "Transform { scale 1 1 -1 children Shape { " + shape + "} } }\n" +
                     "Transform { scale 1 1 -1 children Shape { " + shape + "ccw FALSE } } }\n"));
  ASSERT_EQ(m.mesh.triangle_count(), 3u);
  EXPECT_EQ(tri(m, 0), (std::array<uint32_t, 3>{0, 2, 1}));
  EXPECT_EQ(tri(m, 1), (std::array<uint32_t, 3>{3, 5, 4}));
  EXPECT_EQ(tri(m, 2), (std::array<uint32_t, 3>{6, 7, 8}));
}

TEST(ImportVrml, SkippedNodesHaveNotices) {
  const std::string path = write_text(
      "skipped.wrl", std::string(kHeader) +
                         "WorldInfo { title \"a } tricky [ title\" info [ \"x\" ] }\n"  // line 2
                         "Background { skyColor [ 0 0 0 ] }\n"                          // line 3
                         "Viewpoint { position 0 0 10 description \"v\" }\n"            // line 4
                         "NavigationInfo { type [ \"EXAMINE\" \"ANY\" ] }\n"            // line 5
                         "DirectionalLight { direction 0 0 -1 }\n"                      // line 6
                         "PointLight { location 0 0 0 }\n"                              // line 7
                         "Shape {\n"                                                    // line 8
                         "  appearance Appearance { material Material { diffuseColor 1 0 0 } }\n"  // line 9
                         "  geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 ] }\n"
                         "}\n"
                         "Shape { geometry Box { size 1 1 1 } }\n"  // line 12
                         "ROUTE A.b TO C.d\n"
                         "PROTO Thing [ field SFVec3f p 0 0 0 ] { Group { children [ ] } }\n"
                         "Thing { p 1 2 3 }\n"                               // line 15
                         "FancyNode { nested [ { } ] other Sub { x [ 1 ] } }\n"  // line 16
                         "Switch { whichChoice 1 choice [ Shape { } Group { } ] }\n");
  const ImportedMesh m = import_mesh(path);
  EXPECT_EQ(m.mesh.triangle_count(), 1u);
  for (const char* n : {"skipped WorldInfo node at line 2", "skipped Background node at line 3",
                        "skipped Viewpoint node at line 4", "skipped NavigationInfo node at line 5",
                        "skipped DirectionalLight node at line 6", "skipped PointLight node at line 7",
                        "skipped Appearance node at line 9", "skipped Box node at line 12",
                        "skipped instance of PROTO Thing at line 15", "skipped unknown node type FancyNode at line 16"}) {
    EXPECT_TRUE(has_notice(m, n)) << n << notices_of(m);
  }
}

TEST(ImportVrml, SwitchAndLod) {
  const std::string tri_shape =
      "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 ] } }";
  const ImportedMesh m = import_mesh(write_text(
      "switch.wrl", std::string(kHeader) + "Switch { whichChoice 1 choice [ Group { } " + tri_shape + " ] }\n" +
                        "Switch { choice [ " + tri_shape + " ] }\n" +  // whichChoice -1: nothing
                        "LOD { level [ " + tri_shape + " Group { } ] }\n"));
  EXPECT_EQ(m.mesh.triangle_count(), 2u);
  EXPECT_TRUE(has_notice(m, "first (most detailed) level")) << notices_of(m);
}

// Found by fuzz_vrml (corpus/vrml/regression_switch_whichchoice_huge.wrl): a
// whichChoice of 1e110 was converted to int64 (undefined behaviour).
TEST(ImportVrml, SwitchWhichChoiceMustBeAnSFInt32) {
  for (const char* v : {"1e110", "-1e300", "2147483648", "-2147483649", "1.5", "1 2", "nan", "inf"}) {
    EXPECT_IMPORT_ERROR(write_text("which.wrl", std::string(kHeader) + "\nSwitch { whichChoice " + v + " choice [ ] }\n"),
                        ErrorCode::VolumeData, "line 3", "Switch.whichChoice", "SFInt32");
  }
  // The extremes of SFInt32 are valid and choose nothing here.
  for (const char* v : {"2147483647", "-2147483648"}) {
    const ImportedMesh m = import_mesh(
        write_text("which_ok.wrl", std::string(kHeader) + "Switch { whichChoice " + v + " choice [ ] }\n"));
    EXPECT_EQ(m.mesh.triangle_count(), 0u) << v;
  }
}

TEST(ImportVrml, UseOfDefInsideSkippedNode) {
  const ImportedMesh m = import_mesh(write_text(
      "skipped_def.wrl", std::string(kHeader) + "Unknown { geometry DEF G Sphere { } }\nShape { geometry USE G }\n"));
  EXPECT_EQ(m.mesh.triangle_count(), 0u);
}

TEST(ImportVrml, Vrml1IsRejected) {
  EXPECT_IMPORT_ERROR(write_text("v1.wrl", "#VRML V1.0 ascii\nSeparator { }\n"), ErrorCode::VolumeFormat, "VRML 1.0");
}

TEST(ImportVrml, MissingHeader) {
  EXPECT_IMPORT_ERROR(write_text("noheader.wrl", "Shape { }\n"), ErrorCode::VolumeFormat, "#VRML V2.0 utf8");
}

TEST(ImportVrml, Truncated) {
  EXPECT_IMPORT_ERROR(write_text("truncated.wrl", std::string(kHeader) + "Transform {\n children [\n  Shape {\n"),
                      ErrorCode::VolumeData, "end of file", "line");
  EXPECT_IMPORT_ERROR(write_text("truncated2.wrl", std::string(kHeader) + "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0"),
                      ErrorCode::VolumeData, "end of file");
  EXPECT_IMPORT_ERROR(write_text("truncated3.wrl", std::string(kHeader) + "WorldInfo { title \"abc"),
                      ErrorCode::VolumeData, "line 2", "string");
}

TEST(ImportVrml, CoordIndexOutOfRangeNamesTheLine) {
  EXPECT_IMPORT_ERROR(write_text("bad_index.wrl", std::string(kHeader) +
                                                      "Shape { geometry IndexedFaceSet {\n"
                                                      "  coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] }\n"
                                                      "  coordIndex [ 0 1 2 -1\n"
                                                      "    0 1 3 -1 ]\n"  // line 5
                                                      "} }\n"),
                      ErrorCode::VolumeData, "line 5", "(3)", "3 points");
}

TEST(ImportVrml, UseWithoutDef) {
  EXPECT_IMPORT_ERROR(write_text("nodef.wrl", std::string(kHeader) + "\nShape { geometry USE NOPE }\n"),
                      ErrorCode::VolumeData, "line 3", "NOPE");
}

TEST(ImportVrml, BadFieldValues) {
  EXPECT_IMPORT_ERROR(write_text("bad_translation.wrl", std::string(kHeader) + "Transform { translation 1 2 }\n"),
                      ErrorCode::VolumeData, "line 2", "translation");
  EXPECT_IMPORT_ERROR(write_text("bad_points.wrl", std::string(kHeader) +
                                                       "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 ] } coordIndex [ ] } }"),
                      ErrorCode::VolumeData, "point");
  EXPECT_IMPORT_ERROR(write_text("bad_token.wrl", std::string(kHeader) + "Shape { ] }\n"), ErrorCode::VolumeData, "line 2");
}

TEST(ImportVrml, DeepNestingIsAnError) {
  std::string s = kHeader;
  for (int i = 0; i < 2000; ++i) s += "Group { children [\n";
  EXPECT_IMPORT_ERROR(write_text("deep.wrl", s), ErrorCode::VolumeData, "deeper");
}

// ---- Real files written by VTK (make_fixtures.py) -----------------------------------

class VtkFixtures : public ::testing::TestWithParam<const char*> {};

TEST_P(VtkFixtures, CountsAndBoundsMatchVtk) {
  const std::string dir = std::string(ISC_SOURCE_DIR) + "/tests/converters/fixtures/";
  std::ifstream jf(dir + "expected.json");
  ASSERT_TRUE(jf) << "missing " << dir << "expected.json; run /usr/bin/python3 tests/converters/make_fixtures.py";
  const nlohmann::json expected = nlohmann::json::parse(jf)["files"][GetParam()];
  const ImportedMesh m = import_mesh(dir + GetParam());
  const bool vrml = std::string(GetParam()).find(".wrl") != std::string::npos;
  // Every reader keeps every vertex, used by a triangle or not.
  EXPECT_EQ(m.mesh.vertex_count(), expected["vertices"].get<size_t>());
  EXPECT_EQ(m.mesh.triangle_count(), expected["triangles"].get<size_t>());
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (uint32_t i : m.mesh.triangles)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(m.mesh.positions[3 * i + a]));
      hi[a] = std::max(hi[a], double(m.mesh.positions[3 * i + a]));
    }
  for (int a = 0; a < 3; ++a) {
    // VTK writes 6 to 17 significant digits depending on the writer.
    EXPECT_NEAR(lo[a], expected["lo"][a].get<double>(), 1e-3) << "axis " << a;
    EXPECT_NEAR(hi[a], expected["hi"][a].get<double>(), 1e-3) << "axis " << a;
  }
  if (vrml) {
    for (const char* n : {"Viewpoint node", "NavigationInfo node", "DirectionalLight node", "Appearance node"})
      EXPECT_TRUE(has_notice(m, n)) << n << notices_of(m);
  }
}

INSTANTIATE_TEST_SUITE_P(ImportReal, VtkFixtures,
                         ::testing::Values("fuel_objwriter.obj", "fuel_objexporter.obj", "fuel_vrml.wrl", "fuel_gltf.gltf"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string s = p.param;
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace

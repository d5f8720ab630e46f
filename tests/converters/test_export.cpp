// Mesh export (converters/include/isc/convert/mesh_export.h): glTF read back through
// tinygltf's own loader, OBJ and VRML text, binary STL byte for byte, atomic output, and the exit
// codes of isc2gltf / isc2obj / isc2vrml. The third-party reader checks
// (Khronos glTF-Validator, three.js) are the CTest tests converters.readers.*.
#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "isc/convert/mesh_export.h"
#include "isc/isc.h"

namespace {

using isc::Error;
using isc::ErrorCode;
using isc::Mesh;
using isc::NamedMesh;
using isc::convert::ExportOptions;
using isc::convert::ExportSummary;

// ---- helpers -------------------------------------------------------------------------
class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/isc_export_test_XXXXXX";
    if (::mkdtemp(name) == nullptr) std::abort();
    path_ = name;
  }
  ~TempDir() {
    ::chmod(path_.c_str(), 0700);
    remove_tree(path_);
  }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

  static std::vector<std::string> list(const std::string& dir) {
    std::vector<std::string> names;
    if (DIR* d = ::opendir(dir.c_str())) {
      while (const dirent* e = ::readdir(d)) {
        if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
      }
      ::closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::vector<std::string> list() const { return list(path_); }

 private:
  static void remove_tree(const std::string& p) {
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
      for (const std::string& n : list(p)) remove_tree(p + "/" + n);
      ::rmdir(p.c_str());
    } else {
      ::unlink(p.c_str());
    }
  }
  std::string path_;
};

bool exists(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool has_temp_files(const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    if (n.find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

// A sphere of radius 7 voxels in a 24^3 u8 volume, 0.5 mm voxels, offset origin.
isc::File sphere_file(std::vector<double> isovalues = {128}) {
  isc::Volume v;
  v.dims = {24, 24, 24};
  v.type = isc::VoxelType::U8;
  v.data.resize(v.voxel_count());
  for (uint32_t k = 0; k < 24; ++k) {
    for (uint32_t j = 0; j < 24; ++j) {
      for (uint32_t i = 0; i < 24; ++i) {
        const double r = std::sqrt((i - 11.3) * (i - 11.3) + (j - 11.6) * (j - 11.6) + (k - 11.8) * (k - 11.8));
        v.data[(size_t(k) * 24 + j) * 24 + i] = static_cast<uint8_t>(std::clamp(128.0 + 18.0 * (7.0 - r), 0.0, 255.0));
      }
    }
  }
  v.affine = isc::Affine::scale(0.5, 0.5, 0.5);
  v.affine.m[0][3] = -10.25;
  v.affine.m[1][3] = 3.5;
  v.affine.m[2][3] = 100.125;
  isc::EncodeOptions o;
  o.isovalues = std::move(isovalues);
  o.tbits = 8;
  isc::File f = isc::encode(v, o);
  f.name = "sphere.isc";
  return f;
}

// World-space centre of sphere_file().
constexpr double kSphereCentre[3] = {-10.25 + 0.5 * 11.3, 3.5 + 0.5 * 11.6, 100.125 + 0.5 * 11.8};

// A triangle strip of n vertices (n - 2 triangles), every vertex used.
Mesh strip_mesh(size_t n) {
  Mesh m;
  for (size_t i = 0; i < n; ++i) {
    m.positions.push_back(static_cast<float>(i) * 0.25f);
    m.positions.push_back(static_cast<float>(i % 2));
    m.positions.push_back(0.0f);
  }
  for (size_t i = 0; i + 2 < n; ++i) {
    const uint32_t a = static_cast<uint32_t>(i);
    if (i % 2 == 0) {
      m.triangles.insert(m.triangles.end(), {a, a + 1, a + 2});
    } else {
      m.triangles.insert(m.triangles.end(), {a + 1, a, a + 2});
    }
  }
  return m;
}

tinygltf::Model load_gltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  EXPECT_TRUE(ok) << path << ": " << err;
  EXPECT_EQ(warn, "") << path;
  return model;
}

// The elements of an accessor (tightly packed, as the exporter writes them).
template <class T>
std::vector<T> accessor_data(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors.at(index);
  const tinygltf::BufferView& v = model.bufferViews.at(a.bufferView);
  const tinygltf::Buffer& b = model.buffers.at(v.buffer);
  const size_t components = a.type == TINYGLTF_TYPE_VEC3 ? 3 : 1;
  std::vector<T> out(a.count * components);
  EXPECT_LE(v.byteOffset + a.byteOffset + out.size() * sizeof(T), b.data.size());
  EXPECT_EQ(v.byteLength, out.size() * sizeof(T));
  std::memcpy(out.data(), b.data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(T));
  return out;
}

std::vector<uint32_t> index_data(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors.at(index);
  std::vector<uint32_t> out;
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
    for (uint16_t x : accessor_data<uint16_t>(model, index)) out.push_back(x);
  } else {
    out = accessor_data<uint32_t>(model, index);
  }
  return out;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

ExportOptions overwrite() {
  ExportOptions o;
  o.overwrite = true;
  return o;
}

// ---- format selection ------------------------------------------------------------------
TEST(ExportFormat, ChosenByExtensionAnyCase) {
  using isc::convert::ExportFormat;
  ExportFormat f;
  ASSERT_TRUE(isc::convert::export_format_from_path("a/b.GLB", &f));
  EXPECT_EQ(f, ExportFormat::Glb);
  ASSERT_TRUE(isc::convert::export_format_from_path("b.gltf", &f));
  EXPECT_EQ(f, ExportFormat::Gltf);
  ASSERT_TRUE(isc::convert::export_format_from_path("b.Obj", &f));
  EXPECT_EQ(f, ExportFormat::Obj);
  ASSERT_TRUE(isc::convert::export_format_from_path("b.wrl", &f));
  EXPECT_EQ(f, ExportFormat::Vrml);
  ASSERT_TRUE(isc::convert::export_format_from_path("b.STL", &f));
  EXPECT_EQ(f, ExportFormat::Stl);
  EXPECT_FALSE(isc::convert::export_format_from_path("b.ply", nullptr));
  EXPECT_FALSE(isc::convert::export_format_from_path("dir.glb/b", nullptr));
}

TEST(ExportFormat, UnsupportedExtensionIsInvalidArgumentNamingIt) {
  TempDir dir;
  const isc::File f = sphere_file();
  try {
    isc::convert::export_file(f, dir / "x.3mf", overwrite());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("'.3mf'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".glb, .gltf, .obj, .wrl, .stl"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(dir.list().empty());
}

TEST(ExportFormat, OutputPaths) {
  ExportOptions o;
  EXPECT_EQ(isc::convert::export_output_paths("d/s.gltf", o), (std::vector<std::string>{"d/s.gltf", "d/s.bin"}));
  o.embed_buffer = true;
  EXPECT_EQ(isc::convert::export_output_paths("d/s.gltf", o), (std::vector<std::string>{"d/s.gltf"}));
  EXPECT_EQ(isc::convert::export_output_paths("d/s.glb", {}), (std::vector<std::string>{"d/s.glb"}));
}

// ---- glTF ----------------------------------------------------------------------------------
TEST(ExportGltf, GlbRoundTripThroughTinygltf) {
  TempDir dir;
  const isc::File f = sphere_file();
  const Mesh mesh = isc::decode(f, 0);
  ASSERT_GT(mesh.triangle_count(), 100u);
  const ExportSummary s = isc::convert::export_file(f, dir / "s.glb", {});
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "iso_128");
  EXPECT_EQ(s.objects[0].vertices, mesh.vertex_count());
  EXPECT_EQ(s.objects[0].triangles, mesh.triangle_count());
  EXPECT_EQ(s.files, std::vector<std::string>{dir / "s.glb"});
  EXPECT_EQ(dir.list(), std::vector<std::string>{"s.glb"});

  const tinygltf::Model m = load_gltf(dir / "s.glb");
  EXPECT_EQ(m.asset.version, "2.0");
  EXPECT_EQ(m.asset.generator, std::string("libisc ") + isc::kLibraryVersion);
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.nodes.size(), 1u);
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.defaultScene, 0);
  EXPECT_EQ(m.scenes[0].nodes, std::vector<int>{0});
  EXPECT_EQ(m.nodes[0].name, "iso_128");
  EXPECT_EQ(m.meshes[0].name, "iso_128");
  EXPECT_EQ(m.nodes[0].mesh, 0);
  ASSERT_EQ(m.buffers.size(), 1u);
  EXPECT_TRUE(m.buffers[0].uri.empty());
  EXPECT_EQ(m.buffers[0].data.size() % 4, 0u);
  for (const tinygltf::BufferView& v : m.bufferViews) {
    EXPECT_EQ(v.byteOffset % 4, 0u);
    EXPECT_EQ(v.byteStride, 0u);
    EXPECT_TRUE(v.target == TINYGLTF_TARGET_ARRAY_BUFFER || v.target == TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }

  const tinygltf::Primitive& p = m.meshes[0].primitives.at(0);
  EXPECT_EQ(p.mode, TINYGLTF_MODE_TRIANGLES);
  EXPECT_EQ(p.attributes.count("NORMAL"), 0u);
  const int pos_index = p.attributes.at("POSITION");
  const tinygltf::Accessor& pos = m.accessors.at(pos_index);
  EXPECT_EQ(pos.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(pos.type, TINYGLTF_TYPE_VEC3);
  EXPECT_EQ(pos.count, mesh.vertex_count());
  EXPECT_EQ(m.bufferViews.at(pos.bufferView).target, TINYGLTF_TARGET_ARRAY_BUFFER);
  const std::vector<float> positions = accessor_data<float>(m, pos_index);
  ASSERT_EQ(positions.size(), mesh.positions.size());
  for (size_t i = 0; i < positions.size(); ++i) ASSERT_TRUE(same_bits(positions[i], mesh.positions[i])) << i;

  // min/max: exactly the extremes of the float values in the buffer.
  ASSERT_EQ(pos.minValues.size(), 3u);
  ASSERT_EQ(pos.maxValues.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    float lo = positions[k], hi = positions[k];
    for (size_t v = 0; v < pos.count; ++v) {
      lo = std::min(lo, positions[3 * v + k]);
      hi = std::max(hi, positions[3 * v + k]);
    }
    EXPECT_EQ(pos.minValues[k], static_cast<double>(lo)) << k;
    EXPECT_EQ(pos.maxValues[k], static_cast<double>(hi)) << k;
  }

  const tinygltf::Accessor& idx = m.accessors.at(p.indices);
  EXPECT_EQ(idx.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_EQ(idx.type, TINYGLTF_TYPE_SCALAR);
  EXPECT_EQ(idx.count, mesh.triangles.size());
  EXPECT_EQ(m.bufferViews.at(idx.bufferView).target, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  EXPECT_EQ(index_data(m, p.indices), mesh.triangles);
}

TEST(ExportGltf, IndexComponentTypeFollowsVertexCount) {
  TempDir dir;
  struct Case {
    size_t vertices;
    int component;
  } cases[] = {{65535, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
               {65536, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
               {70001, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT}};
  for (const Case& c : cases) {
    const Mesh mesh = strip_mesh(c.vertices);
    const std::string out = dir / ("strip" + std::to_string(c.vertices) + ".glb");
    isc::convert::export_meshes({{"strip", &mesh}}, out, {});
    const tinygltf::Model m = load_gltf(out);
    const tinygltf::Primitive& p = m.meshes.at(0).primitives.at(0);
    EXPECT_EQ(m.accessors.at(p.indices).componentType, c.component) << c.vertices;
    EXPECT_EQ(m.accessors.at(p.attributes.at("POSITION")).count, c.vertices);
    EXPECT_EQ(index_data(m, p.indices), mesh.triangles) << c.vertices;
  }
}

TEST(ExportGltf, NormalsAreUnitLengthAndPointOutOfTheSolid) {
  TempDir dir;
  const isc::File f = sphere_file();
  ExportOptions o;
  o.normals = true;
  isc::convert::export_file(f, dir / "n.glb", o);
  const tinygltf::Model m = load_gltf(dir / "n.glb");
  const tinygltf::Primitive& p = m.meshes.at(0).primitives.at(0);
  ASSERT_EQ(p.attributes.count("NORMAL"), 1u);
  const tinygltf::Accessor& na = m.accessors.at(p.attributes.at("NORMAL"));
  EXPECT_EQ(na.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(na.type, TINYGLTF_TYPE_VEC3);
  const std::vector<float> n = accessor_data<float>(m, p.attributes.at("NORMAL"));
  const std::vector<float> x = accessor_data<float>(m, p.attributes.at("POSITION"));
  ASSERT_EQ(n.size(), x.size());
  for (size_t v = 0; v < n.size() / 3; ++v) {
    const double len = std::sqrt(double(n[3 * v]) * n[3 * v] + double(n[3 * v + 1]) * n[3 * v + 1] +
                                 double(n[3 * v + 2]) * n[3 * v + 2]);
    ASSERT_NEAR(len, 1.0, 1e-6) << v;
    // Inside is the bright ball, so normals (counter-clockwise triangles,
    // spec §11.5) point away from its centre.
    double dot = 0;
    for (int k = 0; k < 3; ++k) dot += n[3 * v + k] * (x[3 * v + k] - kSphereCentre[k]);
    ASSERT_GT(dot, 0) << v;
  }
}

TEST(ExportGltf, ScaleMultipliesPositionsAndBounds) {
  TempDir dir;
  const isc::File f = sphere_file();
  const Mesh mesh = isc::decode(f, 0);
  ExportOptions o;
  o.scale = 0.001;
  isc::convert::export_file(f, dir / "mm.glb", o);
  const tinygltf::Model m = load_gltf(dir / "mm.glb");
  const int pi = m.meshes.at(0).primitives.at(0).attributes.at("POSITION");
  const std::vector<float> x = accessor_data<float>(m, pi);
  ASSERT_EQ(x.size(), mesh.positions.size());
  float lo = x[2];
  for (size_t i = 0; i < x.size(); ++i) {
    ASSERT_TRUE(same_bits(x[i], static_cast<float>(double(mesh.positions[i]) * 0.001))) << i;
    if (i % 3 == 2) lo = std::min(lo, x[i]);
  }
  EXPECT_EQ(m.accessors.at(pi).minValues.at(2), double(lo));
  EXPECT_NEAR(m.accessors.at(pi).minValues.at(2), 0.1, 0.01);  // z around 100 mm = 0.1 m
}

TEST(ExportGltf, SeparateBinWithRelativeUri) {
  TempDir dir;
  const isc::File f = sphere_file();
  const Mesh mesh = isc::decode(f, 0);
  const ExportSummary s = isc::convert::export_file(f, dir / "head.gltf", {});
  EXPECT_EQ(s.files, (std::vector<std::string>{dir / "head.gltf", dir / "head.bin"}));
  EXPECT_EQ(dir.list(), (std::vector<std::string>{"head.bin", "head.gltf"}));
  const std::string json = read_text(dir / "head.gltf");
  EXPECT_NE(json.find("\"uri\": \"head.bin\""), std::string::npos) << json;
  const tinygltf::Model m = load_gltf(dir / "head.gltf");
  ASSERT_EQ(m.buffers.size(), 1u);
  EXPECT_EQ(m.buffers[0].uri, "head.bin");
  struct stat st;
  ASSERT_EQ(::stat((dir / "head.bin").c_str(), &st), 0);
  EXPECT_EQ(size_t(st.st_size), m.buffers[0].data.size());
  EXPECT_EQ(index_data(m, m.meshes.at(0).primitives.at(0).indices), mesh.triangles);
}

TEST(ExportGltf, EmbeddedBufferIsADataUri) {
  TempDir dir;
  const isc::File f = sphere_file();
  const Mesh mesh = isc::decode(f, 0);
  ExportOptions o;
  o.embed_buffer = true;
  o.normals = true;
  const ExportSummary s = isc::convert::export_file(f, dir / "e.gltf", o);
  EXPECT_EQ(s.files, std::vector<std::string>{dir / "e.gltf"});
  EXPECT_EQ(dir.list(), std::vector<std::string>{"e.gltf"});
  EXPECT_NE(read_text(dir / "e.gltf").find("\"uri\": \"data:application/octet-stream;base64,"), std::string::npos);
  const tinygltf::Model m = load_gltf(dir / "e.gltf");
  const tinygltf::Primitive& p = m.meshes.at(0).primitives.at(0);
  EXPECT_EQ(p.attributes.count("NORMAL"), 1u);
  EXPECT_EQ(index_data(m, p.indices), mesh.triangles);
}

TEST(ExportGltf, EmptySurfacesAreOmittedAndNamesStayUnique) {
  TempDir dir;
  // 128 twice, 300 is above every voxel (no triangle), 100.
  const isc::File f = sphere_file({128, 300, 128, 100});
  const ExportSummary s = isc::convert::export_file(f, dir / "multi.glb", {});
  EXPECT_EQ(s.skipped_empty, 1u);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "iso_128");
  EXPECT_EQ(s.objects[1].name, "iso_128_2");
  EXPECT_EQ(s.objects[1].source, 2u);
  EXPECT_EQ(s.objects[2].name, "iso_100");
  const tinygltf::Model m = load_gltf(dir / "multi.glb");
  ASSERT_EQ(m.meshes.size(), 3u);
  EXPECT_EQ(m.scenes.at(0).nodes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.nodes[2].name, "iso_100");

  // Only the empty surface: a valid glTF with no mesh and no buffer.
  ExportOptions only_empty;
  only_empty.surface = 1;
  const ExportSummary e = isc::convert::export_file(f, dir / "empty.glb", only_empty);
  EXPECT_TRUE(e.objects.empty());
  EXPECT_EQ(e.skipped_empty, 1u);
  const tinygltf::Model em = load_gltf(dir / "empty.glb");
  EXPECT_TRUE(em.meshes.empty());
  EXPECT_TRUE(em.buffers.empty());
  EXPECT_EQ(em.scenes.size(), 1u);
  // .gltf: no .bin either.
  isc::convert::export_file(f, dir / "empty.gltf", only_empty);
  EXPECT_FALSE(exists(dir / "empty.bin"));
}

// export_file decodes the surfaces in parallel; the result and the error are
// those of decoding them in order: the first failing surface is reported.
TEST(ExportGltf, SurfacesDecodedInParallelAsInOrder) {
  TempDir dir;
  isc::File f = sphere_file({100, 128, 160, 200});
  const ExportSummary s = isc::convert::export_file(f, dir / "all.glb", {});
  ASSERT_EQ(s.objects.size(), 4u);
  const tinygltf::Model m = load_gltf(dir / "all.glb");
  ASSERT_EQ(m.meshes.size(), 4u);
  for (size_t k = 0; k < 4; ++k)
    EXPECT_EQ(index_data(m, m.meshes[k].primitives.at(0).indices), isc::decode(f, k).triangles) << k;

  // Surfaces 1 and 3 claim one point more than their streams hold.
  for (size_t k : {size_t(1), size_t(3)}) ++f.surfaces[k].point_count;
  for (size_t k : {size_t(1), size_t(3)}) EXPECT_THROW(isc::decode(f, k), Error) << k;
  for (int run = 0; run < 20; ++run) {  // whichever thread finishes first
    try {
      isc::convert::export_file(f, dir / "bad.glb", {});
      FAIL() << "no error";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("surface 1"), std::string::npos) << what;
      EXPECT_EQ(what.find("surface 3"), std::string::npos) << what;
    }
  }
  EXPECT_FALSE(exists(dir / "bad.glb"));
}

// The sRGB transfer function decoded (IEC 61966-2-1), for the expected factors.
double linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// Appearance (mesh_export.h): one material per object; the surfaces are
// nested (inside is v >= c), so the highest isovalue is the innermost: opaque
// ivory; the others see-through with ExportOptions::opacity, in the palette's
// colours from the inside out; all double-sided, metallic 0, roughness 0.5.
TEST(ExportGltf, MaterialsFollowTheNesting) {
  TempDir dir;
  const isc::File f = sphere_file({100, 160, 128, 160});  // not in order; 160 twice
  const ExportSummary s = isc::convert::export_file(f, dir / "nested.glb", {});
  ASSERT_EQ(s.objects.size(), 4u);
  const tinygltf::Model m = load_gltf(dir / "nested.glb");
  ASSERT_EQ(m.materials.size(), 4u);
  const double ivory[3] = {0.929, 0.890, 0.812}, sky[3] = {0.337, 0.706, 0.914}, orange[3] = {0.902, 0.624, 0.0};
  const double* want[4] = {orange, ivory, sky, ivory};  // 100: two levels out, 160: innermost, 128: one out
  for (size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const tinygltf::Primitive& p = m.meshes.at(k).primitives.at(0);
    ASSERT_EQ(p.material, int(k));
    const tinygltf::Material& mat = m.materials[k];
    EXPECT_EQ(mat.name, m.meshes[k].name);
    EXPECT_TRUE(mat.doubleSided);
    EXPECT_EQ(mat.pbrMetallicRoughness.metallicFactor, 0.0);
    EXPECT_EQ(mat.pbrMetallicRoughness.roughnessFactor, 0.5);
    const std::vector<double>& c = mat.pbrMetallicRoughness.baseColorFactor;
    ASSERT_EQ(c.size(), 4u);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c[size_t(a)], linear(want[k][a]), 1e-12);
    const bool inner = f.surfaces[k].isovalue == 160;
    ASSERT_TRUE(m.nodes.at(k).extras.Has("isovalue"));
    EXPECT_EQ(m.nodes[k].extras.Get("isovalue").GetNumberAsDouble(), f.surfaces[k].isovalue);
    EXPECT_EQ(c[3], inner ? 1.0 : 0.4);
    EXPECT_EQ(mat.alphaMode, inner ? "OPAQUE" : "BLEND");  // tinygltf reads a missing alphaMode as OPAQUE
  }

  // --opacity 1: every object opaque; the colours stay.
  ExportOptions opaque;
  opaque.opacity = 1;
  isc::convert::export_file(f, dir / "opaque.glb", opaque);
  const tinygltf::Model o = load_gltf(dir / "opaque.glb");
  for (const tinygltf::Material& mat : o.materials) {
    EXPECT_EQ(mat.alphaMode, "OPAQUE");
    EXPECT_EQ(mat.pbrMetallicRoughness.baseColorFactor.at(3), 1.0);
  }
  EXPECT_NEAR(o.materials[0].pbrMetallicRoughness.baseColorFactor[0], linear(orange[0]), 1e-12);

  // One surface alone is the innermost.
  ExportOptions one;
  one.surface = 0;
  isc::convert::export_file(f, dir / "one.glb", one);
  const tinygltf::Model single = load_gltf(dir / "one.glb");
  ASSERT_EQ(single.materials.size(), 1u);
  EXPECT_EQ(single.materials[0].alphaMode, "OPAQUE");
  EXPECT_NEAR(single.materials[0].pbrMetallicRoughness.baseColorFactor[0], linear(ivory[0]), 1e-12);

  // Meshes without isovalues: opaque, coloured in list order; with them, nested.
  const Mesh a = strip_mesh(5), b = strip_mesh(7);
  isc::convert::export_meshes({{"a", &a}, {"b", &b}}, dir / "plain.glb", {});
  const tinygltf::Model plain = load_gltf(dir / "plain.glb");
  ASSERT_EQ(plain.materials.size(), 2u);
  EXPECT_FALSE(plain.nodes.at(0).extras.Has("isovalue"));
  EXPECT_EQ(plain.materials[0].alphaMode, "OPAQUE");
  EXPECT_EQ(plain.materials[1].alphaMode, "OPAQUE");
  EXPECT_NEAR(plain.materials[1].pbrMetallicRoughness.baseColorFactor[0], linear(sky[0]), 1e-12);
  ExportOptions with_levels;
  with_levels.isovalues = {5, 2};
  isc::convert::export_meshes({{"a", &a}, {"b", &b}}, dir / "levels.glb", with_levels);
  const tinygltf::Model levels = load_gltf(dir / "levels.glb");
  EXPECT_EQ(levels.materials.at(0).alphaMode, "OPAQUE");
  EXPECT_EQ(levels.materials.at(1).alphaMode, "BLEND");
  with_levels.isovalues = {5};
  try {
    isc::convert::export_meshes({{"a", &a}, {"b", &b}}, dir / "bad.glb", with_levels);
    ADD_FAILURE() << "accepted one isovalue for two meshes";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("1 isovalues for 2 meshes"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(exists(dir / "bad.glb"));
}

TEST(ExportGltf, OpacityOutsideZeroToOneIsRejected) {
  TempDir dir;
  const isc::File f = sphere_file({100, 128});
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    SCOPED_TRACE(bad);
    ExportOptions o;
    o.opacity = bad;
    for (const char* out : {"x.glb", "x.wrl"}) {
      try {
        isc::convert::export_file(f, dir / out, o);
        ADD_FAILURE() << "accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find("opacity"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_TRUE(dir.list().empty());
}

// --z-up: one root node "z_up" whose matrix maps world (x, y, z) to glTF
// (-x, z, y), a rotation; the surfaces are its children and their accessors
// keep the world coordinates.
TEST(ExportGltf, ZUpRootNodeTurnsWorldZIntoY) {
  TempDir dir;
  const isc::File f = sphere_file({100, 128});
  isc::convert::export_file(f, dir / "flat.glb", {});
  ExportOptions up;
  up.z_up = true;
  isc::convert::export_file(f, dir / "up.glb", up);
  const tinygltf::Model flat = load_gltf(dir / "flat.glb"), m = load_gltf(dir / "up.glb");
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.scenes.at(0).nodes, (std::vector<int>{0}));
  EXPECT_EQ(m.nodes[0].name, "z_up");
  EXPECT_EQ(m.nodes[0].children, (std::vector<int>{1, 2}));
  EXPECT_EQ(m.nodes[0].mesh, -1);
  const std::vector<double>& M = m.nodes[0].matrix;  // column-major
  ASSERT_EQ(M.size(), 16u);
  const double world[3] = {1.5, -2.0, 7.25};
  double gltf[3];
  for (int r = 0; r < 3; ++r) gltf[r] = M[size_t(r)] * world[0] + M[size_t(4 + r)] * world[1] + M[size_t(8 + r)] * world[2];
  EXPECT_EQ(gltf[0], -1.5);
  EXPECT_EQ(gltf[1], 7.25);  // world +z is up
  EXPECT_EQ(gltf[2], -2.0);  // world +y is forward
  EXPECT_EQ(M[12], 0.0);
  EXPECT_EQ(M[15], 1.0);
  for (int k = 0; k < 2; ++k) {
    const int pos = m.meshes.at(size_t(k)).primitives.at(0).attributes.at("POSITION");
    EXPECT_EQ(accessor_data<float>(m, pos), accessor_data<float>(flat, pos));
    EXPECT_EQ(m.accessors[size_t(pos)].minValues, flat.accessors[size_t(pos)].minValues);
  }
}

TEST(ExportVrml, MaterialsFollowTheNesting) {
  TempDir dir;
  const isc::File f = sphere_file({100, 128});
  ExportOptions o;
  o.opacity = 0.25;
  isc::convert::export_file(f, dir / "n.wrl", o);
  const std::string text = read_text(dir / "n.wrl");
  EXPECT_NE(text.find("DEF iso_100 Shape {\n  appearance Appearance { material Material { diffuseColor 0.337 0.706 "
                      "0.914 transparency 0.75 } }"),
            std::string::npos)
      << text.substr(0, 300);
  EXPECT_NE(text.find("DEF iso_128 Shape {\n  appearance Appearance { material Material { diffuseColor 0.929 0.890 "
                      "0.812 } }"),
            std::string::npos);
}

TEST(ExportGltf, SurfaceSelection) {
  TempDir dir;
  const isc::File f = sphere_file({128, 100});
  ExportOptions o;
  o.surface = 1;
  const ExportSummary s = isc::convert::export_file(f, dir / "one.glb", o);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "iso_100");
  EXPECT_EQ(s.objects[0].source, 1u);
  EXPECT_EQ(s.objects[0].triangles, isc::decode(f, 1).triangle_count());

  o.surface = 2;
  try {
    isc::convert::export_file(f, dir / "none.glb", o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("surface 2: sphere.isc has 2 surfaces (indices 0..1)"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(exists(dir / "none.glb"));
}

TEST(ExportGltf, NamesAreValidUtf8) {
  TempDir dir;
  const Mesh mesh = strip_mesh(5);
  isc::convert::export_meshes({{"bad\xff name\x01 \xc3\xa9", &mesh}}, dir / "n.gltf", {});
  const tinygltf::Model m = load_gltf(dir / "n.gltf");
  EXPECT_EQ(m.nodes.at(0).name, "bad_ name_ \xc3\xa9");
}

// ---- normals -------------------------------------------------------------------------------
TEST(ExportNormals, AreaWeightedAndUnitLength) {
  // Two triangles at vertex 0: a large one in z = 0 (normal +z) and a small
  // one in x = 0 (normal +x); the sum leans to +z by the area ratio 4.
  const std::vector<float> pos = {0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, -1, 0, 1, 0};
  const std::vector<uint32_t> tri = {0, 1, 2, 0, 3, 4};
  const std::vector<float> n = isc::convert::vertex_normals(pos, tri);
  ASSERT_EQ(n.size(), pos.size());
  const double len = std::sqrt(4.0 * 4.0 + 1.0 * 1.0);
  // cross((2,0,0),(0,2,0)) = (0,0,4); cross((0,0,-1),(0,1,0)) = (1,0,0)
  EXPECT_NEAR(n[0], 1.0 / len, 1e-7);
  EXPECT_NEAR(n[1], 0.0, 1e-7);
  EXPECT_NEAR(n[2], 4.0 / len, 1e-7);
  EXPECT_NEAR(n[3 * 1 + 2], 1.0, 1e-7);  // vertex 1: only the big face
  EXPECT_NEAR(n[3 * 3 + 0], 1.0, 1e-7);  // vertex 3: only the small face
}

TEST(ExportNormals, ZeroLengthSumFallsBack) {
  // Vertices 0..2 carry a triangle and its reverse: the sums cancel, so each
  // takes its first incident face's normal (+z). Vertices 3..5 form a
  // collinear triangle with no area: (0, 0, 1).
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5, 6, 6, 6, 7, 7, 7};
  const std::vector<uint32_t> tri = {0, 1, 2, 0, 2, 1, 3, 4, 5};
  const std::vector<float> n = isc::convert::vertex_normals(pos, tri);
  const std::vector<float> want = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  EXPECT_EQ(n, want);
  // The reverse first: -z.
  const std::vector<float> r = isc::convert::vertex_normals(pos, {0, 2, 1, 0, 1, 2});
  EXPECT_EQ(r[2], -1.0f);
}

// ---- OBJ -----------------------------------------------------------------------------------
TEST(ExportObj, NineSignificantDigitsRoundTripEveryFloat) {
  TempDir dir;
  Mesh m;
  m.positions = {0.1f, 1.0f / 3.0f, -2.5e-7f, 123456.789f, 1e30f, -0.0f, 7.0f, 16777215.0f, 3.14159274f};
  m.triangles = {0, 1, 2};
  isc::convert::export_meshes({{"t", &m}}, dir / "d.obj", {});
  const std::string text = read_text(dir / "d.obj");
  EXPECT_NE(text.find("v 0.100000001 0.333333343 -2.49999999e-07\n"), std::string::npos) << text;
  std::istringstream in(text);
  std::string line;
  std::vector<float> read;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream ls(line.substr(2));
    std::string tok;
    while (ls >> tok) read.push_back(std::strtof(tok.c_str(), nullptr));
  }
  ASSERT_EQ(read.size(), m.positions.size());
  for (size_t i = 0; i < read.size(); ++i) EXPECT_TRUE(same_bits(read[i], m.positions[i])) << i;
}

TEST(ExportObj, DecodedSurfaceParsesBackToTheSameFloats) {
  TempDir dir;
  const isc::File f = sphere_file({128, 100});
  const Mesh a = isc::decode(f, 0), b = isc::decode(f, 1);
  ExportOptions o;
  o.normals = true;
  isc::convert::export_file(f, dir / "s.obj", o);
  std::ifstream in(dir / "s.obj");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("# libisc", 0), 0u) << line;
  std::vector<std::string> objects;
  std::vector<float> v, vn;
  std::vector<uint32_t> faces;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "o") {
      std::string name;
      ls >> name;
      objects.push_back(name);
    } else if (tag == "v" || tag == "vn") {
      std::string t;
      while (ls >> t) (tag == "v" ? v : vn).push_back(std::strtof(t.c_str(), nullptr));
    } else if (tag == "f") {
      std::string t;
      while (ls >> t) {
        const size_t slash = t.find("//");
        ASSERT_NE(slash, std::string::npos) << line;
        ASSERT_EQ(t.substr(0, slash), t.substr(slash + 2)) << line;
        faces.push_back(static_cast<uint32_t>(std::stoul(t.substr(0, slash))));
      }
    }
  }
  EXPECT_EQ(objects, (std::vector<std::string>{"iso_128", "iso_100"}));
  ASSERT_EQ(v.size(), a.positions.size() + b.positions.size());
  EXPECT_EQ(vn.size(), v.size());
  for (size_t i = 0; i < a.positions.size(); ++i) ASSERT_TRUE(same_bits(v[i], a.positions[i])) << i;
  for (size_t i = 0; i < b.positions.size(); ++i) {
    ASSERT_TRUE(same_bits(v[a.positions.size() + i], b.positions[i])) << i;
  }
  ASSERT_EQ(faces.size(), a.triangles.size() + b.triangles.size());
  for (size_t i = 0; i < a.triangles.size(); ++i) ASSERT_EQ(faces[i], a.triangles[i] + 1) << i;
  const uint32_t offset = static_cast<uint32_t>(a.vertex_count()) + 1;  // 1-based, running on
  for (size_t i = 0; i < b.triangles.size(); ++i) {
    ASSERT_EQ(faces[a.triangles.size() + i], b.triangles[i] + offset) << i;
  }
}

TEST(ExportObj, FacesWithoutNormals) {
  TempDir dir;
  const Mesh m = strip_mesh(4);
  isc::convert::export_meshes({{"my strip", &m}}, dir / "s.obj", {});
  const std::string text = read_text(dir / "s.obj");
  EXPECT_NE(text.find("o my_strip\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nf 1 2 3\nf 3 2 4\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("vn "), std::string::npos);
}

// ---- VRML ----------------------------------------------------------------------------------
TEST(ExportVrml, Structure) {
  TempDir dir;
  const Mesh m = strip_mesh(5);  // 3 triangles
  ExportOptions o;
  o.normals = true;
  isc::convert::export_meshes({{"iso_50.5", &m}, {"9lives", &m}}, dir / "s.wrl", o);
  const std::string text = read_text(dir / "s.wrl");
  EXPECT_EQ(text.rfind("#VRML V2.0 utf8\n", 0), 0u);
  EXPECT_NE(text.find("DEF iso_50_5 Shape {\n"), std::string::npos) << text;
  EXPECT_NE(text.find("DEF _9lives Shape {\n"), std::string::npos) << text;
  const char* expected_parts[] = {"appearance Appearance { material Material { diffuseColor 0.929 0.890 0.812 } }",
                                  "geometry IndexedFaceSet {",
                                  "ccw TRUE", "solid FALSE", "coord Coordinate {", "point [",
                                  "        0.25 1 0,\n", "coordIndex [", "      0, 1, 2, -1,\n",
                                  "      2, 1, 3, -1,\n", "normal Normal {", "vector [", "normalPerVertex TRUE"};
  for (const char* part : expected_parts) EXPECT_NE(text.find(part), std::string::npos) << part;
  size_t shapes = 0, terminators = 0;
  for (size_t at = 0; (at = text.find(" Shape {", at)) != std::string::npos; ++at) ++shapes;
  for (size_t at = 0; (at = text.find(", -1,", at)) != std::string::npos; ++at) ++terminators;
  EXPECT_EQ(shapes, 2u);
  EXPECT_EQ(terminators, 6u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '{'), std::count(text.begin(), text.end(), '}'));
  EXPECT_EQ(std::count(text.begin(), text.end(), '['), std::count(text.begin(), text.end(), ']'));
}

TEST(ExportVrml, NoNormalNodeWithoutNormals) {
  TempDir dir;
  const isc::File f = sphere_file();
  isc::convert::export_file(f, dir / "s.wrl", {});
  const std::string text = read_text(dir / "s.wrl");
  EXPECT_NE(text.find("DEF iso_128 Shape"), std::string::npos);
  EXPECT_EQ(text.find("normal"), std::string::npos);
}

// ---- atomic output ---------------------------------------------------------------------------
TEST(ExportAtomic, ExistingOutputIsRefusedWithoutOverwrite) {
  TempDir dir;
  const isc::File f = sphere_file();
  for (const char* name : {"x.glb", "x.gltf", "x.obj", "x.wrl"}) {
    write_text(dir / name, "keep");
    try {
      isc::convert::export_file(f, dir / name, {});
      FAIL() << name << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::OutputExists) << name;
      EXPECT_NE(std::string(e.what()).find("use --force to overwrite"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_text(dir / name), "keep") << name;
  }
  EXPECT_FALSE(exists(dir / "x.bin"));
  EXPECT_FALSE(has_temp_files(dir.list()));

  // .gltf: an existing NAME.bin alone is refused too, and stays untouched.
  write_text(dir / "y.bin", "old");
  EXPECT_THROW(
      {
        try {
          isc::convert::export_file(f, dir / "y.gltf", {});
        } catch (const Error& e) {
          EXPECT_EQ(e.code(), ErrorCode::OutputExists);
          EXPECT_NE(std::string(e.what()).find("y.bin"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  EXPECT_FALSE(exists(dir / "y.gltf"));
  EXPECT_EQ(read_text(dir / "y.bin"), "old");
  // ...but not when the buffer is embedded.
  ExportOptions embed;
  embed.embed_buffer = true;
  isc::convert::export_file(f, dir / "y.gltf", embed);
  EXPECT_EQ(read_text(dir / "y.bin"), "old");
  EXPECT_FALSE(has_temp_files(dir.list()));
}

TEST(ExportAtomic, OverwriteReplacesAndLeavesNoTemporaryFiles) {
  TempDir dir;
  const isc::File f = sphere_file();
  for (const char* name : {"x.glb", "x.gltf", "x.obj", "x.wrl"}) write_text(dir / name, "old");
  write_text(dir / "x.bin", "old");
  for (const char* name : {"x.glb", "x.gltf", "x.obj", "x.wrl"}) {
    isc::convert::export_file(f, dir / name, overwrite());
    EXPECT_NE(read_text(dir / name), "old") << name;
  }
  EXPECT_NE(read_text(dir / "x.bin"), "old");
  EXPECT_EQ(dir.list(), (std::vector<std::string>{"x.bin", "x.glb", "x.gltf", "x.obj", "x.wrl"}));
  load_gltf(dir / "x.gltf");
  load_gltf(dir / "x.glb");
}

TEST(ExportAtomic, UnwritableFolderIsIoAndLeavesNothing) {
  TempDir dir;
  const isc::File f = sphere_file();
  write_text(dir / "file", "x");
  for (const char* name : {"x.glb", "x.gltf", "x.obj", "x.wrl"}) {
    for (const std::string& out : {dir / "missing/" + name, dir / "file/" + name}) {
      try {
        isc::convert::export_file(f, out, {});
        FAIL() << out << ": no error";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Io) << out << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find(out), std::string::npos) << e.what();
      }
    }
  }
  // A read-only folder stops everyone but root.
  if (::geteuid() != 0) {
    const std::string ro = dir / "ro";
    ASSERT_EQ(::mkdir(ro.c_str(), 0500), 0);
    for (const char* name : {"x.glb", "x.gltf", "x.obj", "x.wrl"}) {
      try {
        isc::convert::export_file(f, ro + "/" + name, {});
        FAIL() << name << ": no error";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Io) << e.what();
      }
    }
    EXPECT_TRUE(TempDir::list(ro).empty());
  }
  EXPECT_EQ(dir.list(), (std::vector<std::string>{"file"})) << "temporary files left";
}

// A full disk, simulated with RLIMIT_FSIZE (writes past it fail with EFBIG):
// every glTF output is an Io error naming its path, and nothing is left, not
// even the .bin of a .gltf whose buffer was written first.
TEST(ExportAtomic, FullDiskIsIoAndLeavesNothing) {
  TempDir dir;
  struct rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  if (old.rlim_cur != RLIM_INFINITY && old.rlim_cur < (1 << 20)) GTEST_SKIP() << "file size limit already low";
  // A strip of 40,000 triangles: 480 kB of positions and indices.
  Mesh m;
  for (uint32_t i = 0; i < 20002; ++i) {
    m.positions.insert(m.positions.end(), {float(i / 2), float(i % 2), 0.5f});
    if (i >= 2) m.triangles.insert(m.triangles.end(), {i - 2 + i % 2, i - 1 - i % 2, i});
  }
  struct Case {
    const char* name;
    bool embed;
    std::string failing;  // the file whose write fails
  };
  const std::vector<Case> cases = {
      {"a.glb", false, "a.glb"}, {"b.gltf", false, "b.bin"}, {"c.gltf", true, "c.gltf"}};
  void (*old_handler)(int) = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit low = old;
  low.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &low), 0);
  std::vector<std::pair<ErrorCode, std::string>> got;
  for (const Case& c : cases) {
    ExportOptions o;
    o.embed_buffer = c.embed;
    try {
      isc::convert::export_meshes({{"strip", &m}}, dir / c.name, o);
      got.push_back({ErrorCode::OutputExists, "no error"});  // not Io: reported below
    } catch (const Error& e) {
      got.push_back({e.code(), e.what()});
    }
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  for (size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(got[k].first, ErrorCode::Io) << cases[k].name << ": " << got[k].second;
    EXPECT_NE(got[k].second.find(dir / cases[k].failing), std::string::npos) << got[k].second;
  }
  EXPECT_EQ(dir.list(), std::vector<std::string>{}) << "partial or temporary files left";
  // The same exports without the limit: valid files.
  for (const Case& c : cases) {
    ExportOptions o;
    o.embed_buffer = c.embed;
    isc::convert::export_meshes({{"strip", &m}}, dir / c.name, o);
    const tinygltf::Model g = load_gltf(dir / c.name);
    EXPECT_EQ(index_data(g, g.meshes.at(0).primitives.at(0).indices), m.triangles) << c.name;
  }
}

// ---- argument checks -------------------------------------------------------------------------
TEST(ExportOptions, RejectedArguments) {
  TempDir dir;
  const isc::File f = sphere_file();
  auto code_of = [&](const std::vector<NamedMesh>& meshes, const std::string& out, const ExportOptions& o) {
    try {
      isc::convert::export_meshes(meshes, out, o);
    } catch (const Error& e) {
      return e.code();
    }
    return ErrorCode::Io;  // "no error" marker, never expected below
  };
  const Mesh good = strip_mesh(4);
  for (double s : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    ExportOptions o;
    o.scale = s;
    EXPECT_EQ(code_of({{"a", &good}}, dir / "a.obj", o), ErrorCode::InvalidArgument) << s;
  }
  ExportOptions huge;
  huge.scale = 1e300;  // finite, but positions leave the float range
  Mesh big = strip_mesh(4);
  big.positions[3] = 1e30f;
  EXPECT_EQ(code_of({{"a", &big}}, dir / "a.glb", huge), ErrorCode::InvalidArgument);
  Mesh bad_index = strip_mesh(4);
  bad_index.triangles[4] = 4;
  EXPECT_EQ(code_of({{"a", &bad_index}}, dir / "a.glb", {}), ErrorCode::InvalidArgument);
  Mesh ragged = strip_mesh(4);
  ragged.positions.pop_back();
  EXPECT_EQ(code_of({{"a", &ragged}}, dir / "a.obj", {}), ErrorCode::InvalidArgument);
  EXPECT_EQ(code_of({{"a", nullptr}}, dir / "a.wrl", {}), ErrorCode::InvalidArgument);
  EXPECT_TRUE(dir.list().empty());
}

TEST(ExportOptions, UnnamedMeshes) {
  TempDir dir;
  const Mesh m = strip_mesh(4);
  const ExportSummary one = isc::convert::export_meshes({{"", &m}}, dir / "one.obj", {});
  EXPECT_EQ(one.objects.at(0).name, "mesh");
  const ExportSummary two = isc::convert::export_meshes({{"", &m}, {"b", &m}, {"", &m}}, dir / "two.obj", {});
  EXPECT_EQ(two.objects.at(0).name, "mesh_0");
  EXPECT_EQ(two.objects.at(1).name, "b");
  EXPECT_EQ(two.objects.at(2).name, "mesh_2");
}

// ---- the tools -------------------------------------------------------------------------------
// Runs a shell command; returns its exit status and its stdout + stderr.
int run(const std::string& command, std::string* output) {
  output->clear();
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string tool_path(const std::string& name) { return std::string(ISC_BIN_DIR) + "/" + name; }

TEST(ExportTools, ExitCodesAndMessages) {
  for (const char* t : {"isc2gltf", "isc2obj", "isc2vrml"}) {
    if (!exists(tool_path(t))) GTEST_SKIP() << tool_path(t) << " not built";
  }
  TempDir dir;
  isc::write_file(dir / "s.isc", sphere_file({128, 100}));
  const std::string in = dir / "s.isc";
  std::string out;
  const std::string gltf = tool_path("isc2gltf");

  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "a.glb"), &out), 0) << out;
  EXPECT_NE(out.find("a.glb: 2 objects"), std::string::npos) << out;
  EXPECT_NE(out.find("iso_100 (surface 1)"), std::string::npos) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "a.glb"), &out), 3) << out;  // exists
  EXPECT_NE(out.find("isc2gltf: error: "), std::string::npos) << out;
  EXPECT_NE(out.find("--force"), std::string::npos) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "a.glb") + " --force --quiet", &out), 0) << out;
  EXPECT_EQ(out, "");
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "b.gltf") + " --normals --scale 0.001 --surface 1 -q", &out), 0) << out;
  EXPECT_TRUE(exists(dir / "b.bin"));
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "c.gltf") + " --embed -q", &out), 0) << out;
  EXPECT_FALSE(exists(dir / "c.bin"));
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "d.gltf") + " --z-up --opacity 0.3 -q", &out), 0) << out;
  const std::string d = read_text(dir / "d.gltf");
  EXPECT_NE(d.find("\"name\": \"z_up\""), std::string::npos);
  EXPECT_NE(d.find("0.3"), std::string::npos);
  EXPECT_EQ(run(tool_path("isc2vrml") + " " + in + " " + (dir / "d.wrl") + " --opacity 0.5 -q", &out), 0) << out;
  EXPECT_NE(read_text(dir / "d.wrl").find("transparency 0.5"), std::string::npos);

  // Usage errors: 1.
  EXPECT_EQ(run(gltf + " " + in, &out), 1) << out;
  EXPECT_NE(out.find("isc2gltf: error: "), std::string::npos) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.obj"), &out), 1) << out;
  EXPECT_NE(out.find(".glb or .gltf"), std::string::npos) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.glb") + " --scale 0", &out), 1) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.glb") + " --scale abc", &out), 1) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.glb") + " --surface 2", &out), 1) << out;
  EXPECT_NE(out.find("has 2 surfaces"), std::string::npos) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.glb") + " --embed", &out), 1) << out;
  EXPECT_EQ(run(gltf + " " + in + " " + (dir / "x.glb") + " --opacity 1.5", &out), 1) << out;
  EXPECT_NE(out.find("opacity 1.5: must be greater than 0 and at most 1"), std::string::npos) << out;
  EXPECT_EQ(run(tool_path("isc2obj") + " " + in + " " + (dir / "x.obj") + " --opacity 0.5", &out), 1) << out;
  EXPECT_EQ(run(tool_path("isc2vrml") + " " + in + " " + (dir / "x.wrl") + " --z-up", &out), 1) << out;
  EXPECT_EQ(run(tool_path("isc2obj") + " " + in + " " + (dir / "x.obj") + " --embed", &out), 1) << out;
  EXPECT_EQ(run(tool_path("isc2obj") + " " + in + " " + (dir / "x.wrl"), &out), 1) << out;
  EXPECT_EQ(run(tool_path("isc2vrml") + " " + in + " " + (dir / "x.glb"), &out), 1) << out;

  // Input errors: 2.
  EXPECT_EQ(run(gltf + " " + (dir / "missing.isc") + " " + (dir / "x.glb"), &out), 2) << out;
  EXPECT_NE(out.find("missing.isc"), std::string::npos) << out;
  write_text(dir / "junk.isc", "not an isc file at all");
  EXPECT_EQ(run(tool_path("isc2obj") + " " + (dir / "junk.isc") + " " + (dir / "x.obj"), &out), 2) << out;

  // Output errors: 3.
  EXPECT_EQ(run(tool_path("isc2vrml") + " " + in + " " + (dir / "missing/x.wrl"), &out), 3) << out;
  EXPECT_NE(out.find("isc2vrml: error: "), std::string::npos) << out;

  EXPECT_EQ(run(tool_path("isc2obj") + " " + in + " " + (dir / "o.obj") + " --normals -q", &out), 0) << out;
  EXPECT_EQ(run(tool_path("isc2vrml") + " " + in + " " + (dir / "v.wrl") + " -q", &out), 0) << out;
  EXPECT_EQ(run(gltf + " --help", &out), 0) << out;
  EXPECT_NE(out.find("--embed"), std::string::npos) << out;
  EXPECT_FALSE(has_temp_files(dir.list()));
  EXPECT_FALSE(exists(dir / "x.glb"));
}

// ---- STL ------------------------------------------------------------------------

// Little-endian fields of a binary file read into memory.
uint32_t get_u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}
float get_f32(const std::vector<uint8_t>& b, size_t at) {
  const uint32_t u = get_u32(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

TEST(ExportStl, LayoutByteForByte) {
  TempDir dir;
  const isc::File f = sphere_file({100, 180});
  const isc::Mesh a = isc::decode(f, 0), b = isc::decode(f, 1);
  const std::string path = dir / "two.stl";
  isc::convert::ExportOptions o;
  o.scale = 0.5;
  const auto summary = isc::convert::export_meshes({{"outer", &a}, {"inner", &b}}, path, o);
  EXPECT_EQ(summary.format, isc::convert::ExportFormat::Stl);
  const std::string text = read_text(path);
  const std::vector<uint8_t> s(text.begin(), text.end());
  const size_t nt = a.triangle_count() + b.triangle_count();
  ASSERT_EQ(s.size(), 84 + 50 * nt);
  const std::string header(s.begin(), s.begin() + 80);
  EXPECT_EQ(header.rfind("binary STL, libisc ", 0), 0u) << header;
  EXPECT_NE(header.find("outer inner"), std::string::npos) << header;
  EXPECT_EQ(get_u32(s, 80), nt);
  size_t at = 84, zero_normals = 0;
  for (const isc::Mesh* m : {&a, &b}) {
    for (size_t t = 0; t < m->triangle_count(); ++t, at += 50) {
      double c[3][3];
      for (int k = 0; k < 3; ++k)
        for (int x = 0; x < 3; ++x) {
          const float want = float(m->positions[3 * m->triangles[3 * t + k] + x] * 0.5);
          ASSERT_EQ(get_f32(s, at + 12 + 12 * k + 4 * x), want) << "triangle " << t;
          c[k][x] = want;
        }
      const double u[3] = {c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]};
      const double v[3] = {c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]};
      double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const float got[3] = {get_f32(s, at), get_f32(s, at + 4), get_f32(s, at + 8)};
      if (len == 0) {
        ++zero_normals;
        EXPECT_EQ(got[0], 0.0f);
        EXPECT_EQ(got[1], 0.0f);
        EXPECT_EQ(got[2], 0.0f);
      } else {
        for (int x = 0; x < 3; ++x) EXPECT_NEAR(got[x], n[x] / len, 1e-6) << "triangle " << t;
      }
      EXPECT_EQ(s[at + 48], 0);
      EXPECT_EQ(s[at + 49], 0);
    }
  }
  EXPECT_LT(zero_normals, nt);
}


uint32_t get_u32_be(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
}
float get_f32_be(const std::vector<uint8_t>& b, size_t at) {
  const uint32_t u = get_u32_be(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// Expects `line` + '\n' at `*at` and moves past it.
void expect_line(const std::vector<uint8_t>& s, size_t* at, const std::string& line) {
  ASSERT_LE(*at + line.size() + 1, s.size());
  EXPECT_EQ(std::string(s.begin() + long(*at), s.begin() + long(*at + line.size())), line);
  EXPECT_EQ(s[*at + line.size()], '\n') << line;
  *at += line.size() + 1;
}

TEST(ExportVtk, LayoutByteForByte) {
  TempDir dir;
  const isc::File f = sphere_file({100, 180});
  const isc::Mesh a = isc::decode(f, 0), b = isc::decode(f, 1);
  for (bool normals : {false, true}) {
    SCOPED_TRACE(normals ? "with normals" : "without normals");
    const std::string path = dir / (normals ? "n.vtk" : "two.vtk");
    isc::convert::ExportOptions o;
    o.scale = 0.5;
    o.normals = normals;
    o.isovalues = {100, 180};
    const auto summary = isc::convert::export_meshes({{"outer", &a}, {"inner", &b}}, path, o);
    EXPECT_EQ(summary.format, isc::convert::ExportFormat::Vtk);
    const std::string text = read_text(path);
    const std::vector<uint8_t> s(text.begin(), text.end());
    const size_t nv = a.vertex_count() + b.vertex_count(), nt = a.triangle_count() + b.triangle_count();
    size_t at = 0;
    expect_line(s, &at, "# vtk DataFile Version 3.0");
    expect_line(s, &at, std::string("libisc ") + isc::kLibraryVersion + ": outer inner");
    expect_line(s, &at, "BINARY");
    expect_line(s, &at, "DATASET POLYDATA");
    expect_line(s, &at, "POINTS " + std::to_string(nv) + " float");
    for (const isc::Mesh* m : {&a, &b})
      for (size_t k = 0; k < 3 * m->vertex_count(); ++k, at += 4)
        ASSERT_EQ(get_f32_be(s, at), float(m->positions[k] * 0.5)) << k;
    ASSERT_EQ(s[at++], '\n');
    expect_line(s, &at, "POLYGONS " + std::to_string(nt) + " " + std::to_string(4 * nt));
    uint32_t base = 0;
    for (const isc::Mesh* m : {&a, &b}) {
      for (size_t t = 0; t < m->triangle_count(); ++t, at += 16) {
        ASSERT_EQ(get_u32_be(s, at), 3u);
        for (int k = 0; k < 3; ++k) ASSERT_EQ(get_u32_be(s, at + 4 + 4 * size_t(k)), base + m->triangles[3 * t + size_t(k)]);
      }
      base += uint32_t(m->vertex_count());
    }
    ASSERT_EQ(s[at++], '\n');
    if (normals) {
      expect_line(s, &at, "POINT_DATA " + std::to_string(nv));
      expect_line(s, &at, "NORMALS Normals float");
      std::vector<float> pa(a.positions.size()), pb(b.positions.size());
      for (size_t k = 0; k < pa.size(); ++k) pa[k] = float(a.positions[k] * 0.5);
      for (size_t k = 0; k < pb.size(); ++k) pb[k] = float(b.positions[k] * 0.5);
      for (const std::vector<float>& n :
           {isc::convert::vertex_normals(pa, a.triangles), isc::convert::vertex_normals(pb, b.triangles)})
        for (size_t k = 0; k < n.size(); ++k, at += 4) ASSERT_EQ(get_f32_be(s, at), n[k]) << k;
      ASSERT_EQ(s[at++], '\n');
    }
    expect_line(s, &at, "CELL_DATA " + std::to_string(nt));
    expect_line(s, &at, "SCALARS surface int 1");
    expect_line(s, &at, "LOOKUP_TABLE default");
    for (size_t t = 0; t < nt; ++t, at += 4) ASSERT_EQ(get_u32_be(s, at), t < a.triangle_count() ? 0u : 1u) << t;
    ASSERT_EQ(s[at++], '\n');
    expect_line(s, &at, "FIELD FieldData 1");
    expect_line(s, &at, "isovalue 1 " + std::to_string(nt) + " double");
    for (size_t t = 0; t < nt; ++t, at += 8) {
      const uint64_t bits = uint64_t(get_u32_be(s, at)) << 32 | get_u32_be(s, at + 4);
      double v;
      std::memcpy(&v, &bits, 8);
      ASSERT_EQ(v, t < a.triangle_count() ? 100.0 : 180.0) << t;
    }
    ASSERT_EQ(s[at++], '\n');
    EXPECT_EQ(at, s.size());
  }
  // Without isovalues there is no isovalue array.
  const std::string path = dir / "plain.vtk";
  isc::convert::export_meshes({{"m", &a}}, path, {});
  EXPECT_EQ(read_text(path).find("isovalue"), std::string::npos);
}

}  // namespace

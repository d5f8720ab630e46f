// STL: the binary writer (isc2stl, `isc decode -o x.stl`, export_meshes) and
// the binary and ASCII reader (stl2isc, import_mesh): the layout byte for byte,
// corner welding, every reader error path with a message naming the file and
// the place, and .isc -> STL -> .isc through the transcoder giving back the
// same mesh bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "isc/convert/mesh_export.h"
#include "isc/convert/mesh_import.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"
#include "mesh_checks.h"
#include "transcode/transcode.h"

namespace {

using isc::ErrorCode;
using isc::convert::ImportedMesh;
using Bytes = std::vector<uint8_t>;

std::string temp_dir() {
  struct Dir {
    std::string path;
    Dir() {
      char tmpl[] = "/tmp/isc_stl_test_XXXXXX";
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

std::string write(const std::string& name, const Bytes& b) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
  return path;
}
std::string write(const std::string& name, const std::string& s) { return write(name, Bytes(s.begin(), s.end())); }

Bytes slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(f)), {});
}

void put_u32(Bytes& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void put_f32(Bytes& b, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  put_u32(b, u);
}
uint32_t get_u32(const Bytes& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}
float get_f32(const Bytes& b, size_t at) {
  const uint32_t u = get_u32(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// A binary STL of the given triangles (9 floats each), normals (1, 2, 3) (not used by readers).
Bytes binary_stl(const std::vector<float>& corners, const std::string& header = "test") {
  Bytes b(80, ' ');
  std::memcpy(b.data(), header.data(), std::min<size_t>(80, header.size()));
  put_u32(b, uint32_t(corners.size() / 9));
  for (size_t t = 0; t < corners.size(); t += 9) {
    put_f32(b, 1), put_f32(b, 2), put_f32(b, 3);
    for (size_t k = 0; k < 9; ++k) put_f32(b, corners[t + k]);
    b.push_back(0), b.push_back(0);
  }
  return b;
}

struct Failure {
  ErrorCode code = ErrorCode::Io;
  std::string message;
};
Failure import_error(const std::string& path) {
  try {
    isc::convert::import_mesh(path);
  } catch (const isc::Error& e) {
    return {e.code(), e.what()};
  }
  ADD_FAILURE() << path << ": no error";
  return {};
}
#define EXPECT_STL_ERROR(path, code_, ...)                                                                    \
  do {                                                                                                        \
    const std::string p_ = (path);                                                                            \
    const Failure f_ = import_error(p_);                                                                      \
    EXPECT_EQ(int(f_.code), int(code_)) << f_.message;                                                        \
    EXPECT_NE(f_.message.find(p_), std::string::npos) << "message does not name the file: " << f_.message;    \
    for (const char* s_ : std::initializer_list<const char*>{__VA_ARGS__})                                   \
      EXPECT_NE(f_.message.find(s_), std::string::npos) << "'" << s_ << "' not in: " << f_.message;           \
  } while (0)

// Two triangles sharing the edge (1,0,0)-(0,1,0); the shared corners are
// repeated, one of them with -0 for +0.
const std::vector<float> kTwo = {0, 0, 0, 1, 0, 0, 0, 1, 0, /**/ 1, -0.0f, 0, 1, 1, 0, 0, 1, 0};

TEST(ImportStl, BinaryCornersAreWeldedInFirstUseOrder) {
  const ImportedMesh m = isc::convert::import_mesh(write("two.stl", binary_stl(kTwo)));
  EXPECT_EQ(m.format, "stl");
  ASSERT_EQ(m.mesh.vertex_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  EXPECT_EQ(m.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
}

TEST(ImportStl, BinaryWhoseHeaderSaysSolid) {
  // Many binary writers start the header with "solid": the size decides.
  const ImportedMesh m = isc::convert::import_mesh(write("solid_header.stl", binary_stl(kTwo, "solid from a CAD tool")));
  EXPECT_EQ(m.mesh.triangle_count(), 2u);
}

TEST(ImportStl, AsciiSolidsFacetsAndKeywordCase) {
  const std::string text =
      "solid first\r\n"
      "  facet normal 0 0 1\r\n    outer loop\r\n      vertex 0 0 0\r\n      vertex 1 0 0\r\n"
      "      vertex 0 1 0\r\n    endloop\r\n  endfacet\r\nendsolid first\r\n"
      "SOLID second\n FACET NORMAL 0 0 1 OUTER LOOP VERTEX 1 0 0 VERTEX 1.0 1e0 0 VERTEX 0 +1 0 ENDLOOP ENDFACET\n"
      "ENDSOLID\n";
  const ImportedMesh m = isc::convert::import_mesh(write("two_solids.stl", text));
  ASSERT_EQ(m.mesh.vertex_count(), 4u);
  EXPECT_EQ(m.mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  bool merged = false;
  for (const std::string& n : m.notices) merged = merged || n.find("merged 2 solids") != std::string::npos;
  EXPECT_TRUE(merged);
}

TEST(ImportStl, EmptyFilesHaveANotice) {
  const ImportedMesh b = isc::convert::import_mesh(write("empty.stl", binary_stl({})));
  EXPECT_EQ(b.mesh.triangle_count(), 0u);
  ASSERT_FALSE(b.notices.empty());
  EXPECT_NE(b.notices.back().find("no triangles"), std::string::npos);
  const ImportedMesh a = isc::convert::import_mesh(write("empty_ascii.stl", "solid nothing\nendsolid nothing\n"));
  EXPECT_EQ(a.mesh.triangle_count(), 0u);
}

TEST(ImportStl, BinaryErrors) {
  Bytes b = binary_stl(kTwo);
  b.pop_back();
  EXPECT_STL_ERROR(write("short.stl", b), ErrorCode::VolumeData, "declares 2 triangles", "84 + 50 x 2 = 184 bytes",
                   "has 183");
  EXPECT_STL_ERROR(write("tiny.stl", Bytes(10, 1)), ErrorCode::VolumeFormat, "10 bytes", "neither ASCII STL");
  std::vector<float> nan = kTwo;
  nan[13] = std::nanf("");
  EXPECT_STL_ERROR(write("nan.stl", binary_stl(nan)), ErrorCode::VolumeData, "triangle 2", "corner 2", "not finite");
  std::vector<float> inf = kTwo;
  inf[0] = INFINITY;
  EXPECT_STL_ERROR(write("inf.stl", binary_stl(inf)), ErrorCode::VolumeData, "triangle 1", "corner 1");
}

TEST(ImportStl, AsciiErrorsNameTheLine) {
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  EXPECT_STL_ERROR(write("no_outer.stl", "solid x\nfacet normal 0 0 1\nloop\n"), ErrorCode::VolumeData, "line 3",
                   "expected 'outer'", "'loop'");
  EXPECT_STL_ERROR(write("bad_number.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n"),
                   ErrorCode::VolumeData, "line 4", "expected a number", "'zero'");
  EXPECT_STL_ERROR(write("quad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                     "vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"),
                   ErrorCode::VolumeData, "line 7", "more than 3 vertices");
  EXPECT_STL_ERROR(write("open_facet.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
                   ErrorCode::VolumeData, "ends where 'vertex' was expected");
  EXPECT_STL_ERROR(write("open_solid.stl", "solid x\n" + facet), ErrorCode::VolumeData, "ends inside a solid");
  EXPECT_STL_ERROR(write("junk.stl", "solid x\n" + facet + "endsolid x\nfacet\n"), ErrorCode::VolumeData, "line 10",
                   "expected 'solid'");
  EXPECT_STL_ERROR(write("big.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\n"),
                   ErrorCode::VolumeData, "line 5", "not a finite float32");
  EXPECT_STL_ERROR(write("endloop.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                        "vertex 0 1 0\nendfacet\n"),
                   ErrorCode::VolumeData, "line 7", "expected 'endloop'");
}

// The volume of the converter CLI test: a ball.
isc::Volume ball() {
  return isc::test::make_volume<uint8_t>(12, 11, 10, isc::VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    const double x = i - 5.5, y = j - 5.0, z = k - 4.5;
    return uint8_t(std::max(0.0, 250 - 12 * (x * x + y * y + z * z)));
  });
}

TEST(ExportStl, LayoutByteForByte) {
  isc::EncodeOptions eo;
  eo.isovalues = {100, 180};
  const isc::File f = isc::encode(ball(), eo);
  const isc::Mesh a = isc::decode(f, 0), b = isc::decode(f, 1);
  const std::string path = temp_dir() + "/two.stl";
  isc::convert::ExportOptions o;
  o.scale = 0.5;
  const auto summary = isc::convert::export_meshes({{"outer", &a}, {"inner", &b}}, path, o);
  EXPECT_EQ(summary.format, isc::convert::ExportFormat::Stl);
  const Bytes s = slurp(path);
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

TEST(ExportStl, ThroughTheTranscoderTheSameMeshComesBack) {
  // Written by the exporter, read back by the STL reader (corners welded), the
  // transcoder on the volume's grid gives the decoded mesh bit for bit, at
  // several m (q-values near both ends of an edge included).
  const isc::Volume v = ball();
  for (int m : {4, 8, 12}) {
    SCOPED_TRACE("m = " + std::to_string(m));
    isc::EncodeOptions eo;
    eo.isovalues = {100};
    eo.tbits = m;
    const isc::File ref = isc::encode(v, eo);
    const isc::Mesh mesh = isc::decode(ref, 0);
    const std::string path = temp_dir() + "/rt" + std::to_string(m) + ".stl";
    isc::convert::ExportOptions o;
    o.overwrite = true;
    isc::convert::export_meshes({{"ball", &mesh}}, path, o);
    const ImportedMesh in = isc::convert::import_mesh(path);
    EXPECT_EQ(in.mesh.vertex_count(), mesh.vertex_count());  // one vertex per crossed edge, welded
    isc::convert::ToIscOptions opt;
    opt.tbits = m;
    opt.grid = isc::convert::detail::grid_hint_of(v);
    isc::convert::ToIscReport rep;
    const std::optional<isc::File> f = isc::convert::detail::transcode(in, opt, &rep);
    ASSERT_TRUE(f.has_value()) << rep.why;
    EXPECT_EQ(rep.topology_differences, 0u);
    const isc::Mesh again = isc::decode(*f, 0);
    EXPECT_EQ(again.positions, mesh.positions);
    EXPECT_EQ(again.triangles, mesh.triangles);
  }
}

TEST(ExportStl, ChosenByExtension) {
  isc::convert::ExportFormat f;
  EXPECT_TRUE(isc::convert::export_format_from_path("a/B.STL", &f));
  EXPECT_EQ(f, isc::convert::ExportFormat::Stl);
  EXPECT_STREQ(isc::convert::export_format_name(f), "stl");
  EXPECT_NE(std::string(isc::convert::supported_export_extensions()).find(".stl"), std::string::npos);
}

}  // namespace

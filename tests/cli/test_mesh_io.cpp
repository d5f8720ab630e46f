// Mesh writers (isc/mesh_io.h) and atomic output (util/atomic_file.h).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "cli_test_util.h"
#include "isc/mesh_io.h"
#include "util/atomic_file.h"

using namespace isc::clitest;

namespace {

isc::Mesh tetrahedron(float shift) {
  isc::Mesh m;
  m.positions = {0 + shift, 0, 0, 1 + shift, 0, 0, 0, 1, 0, 0, 0, 1};
  m.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  return m;
}

template <class F>
isc::ErrorCode error_code_of(F&& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const isc::Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  ADD_FAILURE() << "no isc::Error thrown";
  return isc::ErrorCode::Io;
}

TEST(MeshIo, FormatFromPath) {
  isc::MeshFormat f;
  EXPECT_TRUE(isc::mesh_format_from_path("a/b.OBJ", &f));
  EXPECT_EQ(f, isc::MeshFormat::Obj);
  EXPECT_TRUE(isc::mesh_format_from_path("x.ply", &f));
  EXPECT_EQ(f, isc::MeshFormat::Ply);
  EXPECT_TRUE(isc::mesh_format_from_path("x.Off", &f));
  EXPECT_EQ(f, isc::MeshFormat::Off);
  EXPECT_FALSE(isc::mesh_format_from_path("x.stl", &f));
  EXPECT_FALSE(isc::mesh_format_from_path("dir.obj/mesh", &f));
  EXPECT_FALSE(isc::mesh_format_from_path("obj", &f));
}

TEST(MeshIo, ObjTwoObjectsRunningOffsets) {
  const std::string dir = test_dir();
  const isc::Mesh a = tetrahedron(0), b = tetrahedron(5);
  const std::string path = dir + "/two.obj";
  isc::write_mesh(path, {{"iso_30", &a}, {"iso 100\n", &b}});
  const std::string text = read_bytes(path);
  EXPECT_EQ(text.rfind("# generator libisc ", 0), 0u) << text;
  EXPECT_NE(text.find("\no iso_30\nv 0 0 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\no iso_100_\nv 5 0 0\n"), std::string::npos) << text;  // white space sanitized
  EXPECT_NE(text.find("\nf 1 3 2\n"), std::string::npos);
  EXPECT_NE(text.find("\nf 5 7 6\n"), std::string::npos);  // second object's indices offset by 4
  const ParsedMesh m = parse_obj(text);
  ASSERT_EQ(m.error, "");
  EXPECT_EQ(m.vertex_count(), 8u);
  EXPECT_EQ(m.triangle_count(), 8u);
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_EQ(m.objects[1].first_vertex, 4u);
}

TEST(MeshIo, TextRoundTripsEveryFloatBit) {
  const std::string dir = test_dir();
  isc::Mesh m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-1000, 1000);
  const float special[] = {0.1f, 1.0f / 3.0f, 16777217.0f, 1e-30f, -0.0f, 3.4028235e38f, 1.17549435e-38f,
                           std::nextafter(1.0f, 2.0f), 123456.789f};
  for (float f : special) m.positions.push_back(f);
  while (m.positions.size() < 3000) m.positions.push_back(d(rng));
  m.triangles = {0, 1, 2};
  for (const char* ext : {".obj", ".off", ".ply"}) {
    const std::string path = dir + "/bits" + ext;
    isc::write_mesh(path, {{"", &m}});
    const ParsedMesh p = parse_mesh_file(path);
    ASSERT_EQ(p.error, "") << ext;
    ASSERT_EQ(p.positions.size(), m.positions.size());
    EXPECT_EQ(std::memcmp(p.positions.data(), m.positions.data(), 4 * m.positions.size()), 0) << ext;
  }
  // %.9g: nine significant digits.
  EXPECT_NE(read_bytes(dir + "/bits.obj").find("v 0.100000001 0.333333343 16777216\n"), std::string::npos);
}

TEST(MeshIo, PlyLayout) {
  const std::string dir = test_dir();
  const isc::Mesh a = tetrahedron(0), b = tetrahedron(2);
  const std::string path = dir + "/t.ply";
  isc::write_mesh(path, {{"a", &a}, {"b", &b}});
  const std::string bytes = read_bytes(path);
  const std::string header_end = "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                                 "element face 8\nproperty list uchar uint vertex_indices\nend_header\n";
  const size_t data = bytes.find(header_end);
  ASSERT_NE(data, std::string::npos) << bytes;
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\ncomment generator libisc ", 0), 0u);
  EXPECT_NE(bytes.find("comment object b first_vertex 4 vertices 4 first_face 4 faces 4\n"), std::string::npos);
  const size_t body = data + header_end.size();
  ASSERT_EQ(bytes.size(), body + 8 * 12 + 8 * 13);
  // Vertex 4 = (2, 0, 0) as little-endian float32.
  float x;
  std::memcpy(&x, bytes.data() + body + 4 * 12, 4);
  EXPECT_EQ(x, 2.0f);
  // Face 4 = b's (0, 2, 1) + 4.
  const unsigned char* f = reinterpret_cast<const unsigned char*>(bytes.data() + body + 8 * 12 + 4 * 13);
  EXPECT_EQ(f[0], 3);
  EXPECT_EQ(f[1], 4);
  EXPECT_EQ(f[5], 6);
  EXPECT_EQ(f[9], 5);
  EXPECT_EQ(f[2] | f[3] | f[4], 0);
}

TEST(MeshIo, OffLayout) {
  const std::string dir = test_dir();
  const isc::Mesh a = tetrahedron(0), b = tetrahedron(2);
  isc::write_mesh(dir + "/t.off", {{"a", &a}, {"b", &b}});
  const std::string text = read_bytes(dir + "/t.off");
  EXPECT_EQ(text.rfind("OFF\n8 8 0\n0 0 0\n1 0 0\n", 0), 0u) << text;
  EXPECT_NE(text.find("\n3 4 6 5\n"), std::string::npos);
  const ParsedMesh m = parse_off(text);
  ASSERT_EQ(m.error, "");
  EXPECT_EQ(m.triangle_count(), 8u);
}

TEST(MeshIo, EmptyMeshes) {
  const std::string dir = test_dir();
  const isc::Mesh empty;
  for (const char* ext : {".obj", ".off", ".ply"}) {
    const std::string path = dir + "/empty" + ext;
    isc::write_mesh(path, {{"iso_300", &empty}});
    const ParsedMesh m = parse_mesh_file(path);
    EXPECT_EQ(m.error, "") << ext;
    EXPECT_EQ(m.vertex_count(), 0u);
  }
}

TEST(MeshIo, UnsupportedExtension) {
  const std::string dir = test_dir();
  const isc::Mesh a = tetrahedron(0);
  std::string msg;
  EXPECT_EQ(error_code_of([&] { isc::write_mesh(dir + "/a.stl", {{"a", &a}}); }, &msg),
            isc::ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("'.stl'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".obj, .ply, .off"), std::string::npos) << msg;
  EXPECT_FALSE(exists(dir + "/a.stl"));
}

TEST(MeshIo, InvalidMeshesWriteNothing) {
  const std::string dir = test_dir();
  isc::Mesh bad = tetrahedron(0);
  bad.triangles.push_back(4);
  bad.triangles.push_back(0);
  bad.triangles.push_back(1);
  std::string msg;
  EXPECT_EQ(error_code_of([&] { isc::write_mesh(dir + "/bad.obj", {{"a", &bad}}); }, &msg),
            isc::ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  EXPECT_EQ(error_code_of([&] { isc::write_mesh(dir + "/null.obj", {{"a", nullptr}}); }),
            isc::ErrorCode::InvalidArgument);
  isc::Mesh ragged = tetrahedron(0);
  ragged.positions.pop_back();
  EXPECT_EQ(error_code_of([&] { isc::write_mesh(dir + "/ragged.ply", {{"a", &ragged}}); }),
            isc::ErrorCode::InvalidArgument);
  EXPECT_FALSE(exists(dir + "/bad.obj"));
  EXPECT_FALSE(exists(dir + "/null.obj"));
  EXPECT_FALSE(exists(dir + "/ragged.ply"));
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

TEST(MeshIo, RefusesExistingOutput) {
  const std::string dir = test_dir();
  const std::string path = dir + "/taken.obj";
  write_bytes(path, "precious");
  const isc::Mesh a = tetrahedron(0);
  std::string msg;
  EXPECT_EQ(error_code_of([&] { isc::write_mesh(path, {{"a", &a}}); }, &msg), isc::ErrorCode::OutputExists);
  EXPECT_EQ(msg, path + ": output exists; use --force to overwrite");
  EXPECT_EQ(read_bytes(path), "precious");
  isc::MeshWriteOptions o;
  o.overwrite = true;
  isc::write_mesh(path, {{"a", &a}}, o);
  EXPECT_EQ(parse_mesh_file(path).triangle_count(), 4u);
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

TEST(MeshIo, DefaultObjectNames) {
  const std::string dir = test_dir();
  const isc::Mesh a = tetrahedron(0);
  isc::write_mesh(dir + "/one.obj", {{"", &a}});
  EXPECT_EQ(parse_mesh_file(dir + "/one.obj").objects.at(0).name, "mesh");
  isc::MeshWriteOptions o;
  o.object_name = "head";
  isc::write_mesh(dir + "/two.obj", {{"", &a}, {"", &a}}, o);
  const ParsedMesh m = parse_mesh_file(dir + "/two.obj");
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_EQ(m.objects[0].name, "head_0");
  EXPECT_EQ(m.objects[1].name, "head_1");
}

// Millions of triangles must write in about a second, not minutes.
// ---- atomic output ------------------------------------------------------

TEST(AtomicFile, WritesAndRespectsUmask) {
  const std::string dir = test_dir();
  const std::string path = dir + "/out.bin";
  isc::detail::write_file_atomic(path, "abc", 3, false);
  EXPECT_EQ(read_bytes(path), "abc");
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  const mode_t mask = ::umask(022);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  EXPECT_EQ(error_code_of([&] { isc::detail::write_file_atomic(path, "xyz", 3, false); }),
            isc::ErrorCode::OutputExists);
  EXPECT_EQ(read_bytes(path), "abc");
  isc::detail::write_file_atomic(path, "xyz", 3, true, true);
  EXPECT_EQ(read_bytes(path), "xyz");
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

TEST(AtomicFile, UncommittedWriterLeavesNothing) {
  const std::string dir = test_dir();
  const std::string path = dir + "/never.bin";
  {
    isc::detail::AtomicWriter w(path, false);
    w.write("partial", 7);
    EXPECT_TRUE(exists(w.temp_path()));
    EXPECT_EQ(w.temp_path().rfind(path + ".tmp-", 0), 0u);
    EXPECT_FALSE(exists(path));
  }
  EXPECT_FALSE(exists(path));
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

TEST(AtomicFile, OutputAppearingMeanwhileIsNotReplaced) {
  const std::string dir = test_dir();
  const std::string path = dir + "/race.bin";
  isc::detail::AtomicWriter w(path, false);
  w.write("new", 3);
  write_bytes(path, "someone else's");
  EXPECT_EQ(error_code_of([&] { w.commit(); }), isc::ErrorCode::OutputExists);
  EXPECT_EQ(read_bytes(path), "someone else's");
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

TEST(AtomicFile, MissingFolderIsIoError) {
  const std::string path = test_dir() + "/missing/out.bin";
  std::string msg;
  EXPECT_EQ(error_code_of([&] { isc::detail::write_file_atomic(path, "a", 1, true); }, &msg), isc::ErrorCode::Io);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
}

// A full disk, simulated with RLIMIT_FSIZE (writes past it fail with EFBIG).
TEST(AtomicFile, FullDiskIsIoErrorAndLeavesNothing) {
  const std::string dir = test_dir();
  const std::string path = dir + "/big.obj";
  struct rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  if (old.rlim_cur != RLIM_INFINITY && old.rlim_cur < (1 << 20)) GTEST_SKIP() << "file size limit already low";
  void (*old_handler)(int) = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit low = old;
  low.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &low), 0);
  isc::Mesh m;
  m.positions.assign(3 * 100000, 1.25f);
  std::string msg;
  const isc::ErrorCode code = error_code_of([&] { isc::write_mesh(path, {{"m", &m}}); }, &msg);
  std::string msg2;
  const std::vector<char> blob(1 << 20, 'x');
  const isc::ErrorCode code2 =
      error_code_of([&] { isc::detail::write_file_atomic(dir + "/blob.bin", blob.data(), blob.size(), false); }, &msg2);
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(code, isc::ErrorCode::Io);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("write failed"), std::string::npos) << msg;
  EXPECT_EQ(code2, isc::ErrorCode::Io);
  EXPECT_FALSE(exists(path));
  EXPECT_FALSE(exists(dir + "/blob.bin"));
  EXPECT_EQ(temp_files_in(dir), std::vector<std::string>{});
}

}  // namespace

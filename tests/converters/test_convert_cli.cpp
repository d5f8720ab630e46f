// `isc convert IN OUT`: picks the converter by extension, and a round trip
// .isc -> OBJ -> .isc through the transcoder gives back the same mesh.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "isc/isc.h"
#include "mesh_checks.h"

namespace {

std::string tmpdir() {
  char t[] = "/tmp/isc_convert_cli_XXXXXX";
  return mkdtemp(t) ? t : "/tmp";
}

int run(const std::string& args) {
  std::string cmd = std::string(ISC_BIN_DIR) + "/isc " + args + " > /dev/null 2>&1";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

TEST(ConvertCli, ChoosesByExtensionAndRoundTripsThroughObj) {
  const std::string d = tmpdir();
  isc::Volume v = isc::test::make_volume<uint8_t>(12, 11, 10, isc::VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    double x = i - 5.5, y = j - 5.0, z = k - 4.5;
    return (x * x + y * y + z * z) < 14.0 ? 200 : 10;
  });
  isc::EncodeOptions o;
  o.isovalues = {100};
  isc::write_file(d + "/a.isc", isc::encode(v, o));
  ASSERT_EQ(run("convert " + d + "/a.isc " + d + "/a.glb"), 0);
  EXPECT_TRUE(exists(d + "/a.glb"));
  ASSERT_EQ(run("convert " + d + "/a.isc " + d + "/a.obj"), 0);
  ASSERT_EQ(run("convert " + d + "/a.obj " + d + "/b.isc"), 0);
  isc::Mesh a = isc::decode(isc::read_file(d + "/a.isc"), 0);
  isc::Mesh b = isc::decode(isc::read_file(d + "/b.isc"), 0);
  EXPECT_EQ(a.triangle_count(), b.triangle_count());
  EXPECT_EQ(a.vertex_count(), b.vertex_count());
  EXPECT_EQ(run("convert " + d + "/a.isc " + d + "/a.obj"), 3) << "existing output without --force";
  EXPECT_EQ(run("convert " + d + "/a.isc " + d + "/a.ply"), 1) << "unsupported extension";
  // STL both ways; `isc decode -o` writes it too.
  ASSERT_EQ(run("convert " + d + "/a.isc " + d + "/a.stl"), 0);
  ASSERT_EQ(run("convert " + d + "/a.stl " + d + "/s.isc"), 0);
  isc::Mesh s = isc::decode(isc::read_file(d + "/s.isc"), 0);
  EXPECT_EQ(a.triangle_count(), s.triangle_count());
  EXPECT_EQ(a.vertex_count(), s.vertex_count());
  ASSERT_EQ(run("decode " + d + "/a.isc -o " + d + "/d.stl"), 0);
  EXPECT_TRUE(exists(d + "/d.stl"));
  EXPECT_EQ(run("convert " + d + "/missing.isc " + d + "/m.glb"), 2) << "unreadable input";
  // Options before the files, with values: IN and OUT are found by their extensions.
  EXPECT_EQ(run("convert --opacity 0.3 --scale 0.001 " + d + "/a.isc " + d + "/c.gltf --z-up"), 0);
  EXPECT_TRUE(exists(d + "/c.gltf"));
  EXPECT_EQ(run("convert --tbits 6 " + d + "/a.obj " + d + "/c.isc"), 0);
  EXPECT_EQ(isc::read_file(d + "/c.isc").surfaces.at(0).tbits, 6);
  std::system(("rm -rf '" + d + "'").c_str());
}

}  // namespace

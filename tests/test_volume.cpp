// Tests of the volume readers (libisc/src/volume): real files from
// ../shared/data and the mricron-data package (skipped when absent),
// synthetic files of every type, byte order and encoding written to a
// temporary directory, and one test per reader error path.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "isc/error.h"
#include "isc/volume.h"
#include "zlib_util.h"

namespace {

using isc::Affine;
using isc::Endian;
using isc::Error;
using isc::ErrorCode;
using isc::RawLayout;
using isc::Volume;
using isc::VolumeReadOptions;
using isc::VoxelType;
using Bytes = std::vector<uint8_t>;

const std::string kShared = ISC_SHARED_DATA;
const std::string kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

constexpr VoxelType kAllTypes[] = {VoxelType::U8,  VoxelType::I8,  VoxelType::U16, VoxelType::I16,
                                   VoxelType::U32, VoxelType::I32, VoxelType::F32, VoxelType::F64};

// ------------------------------------------------------------ helpers

// Test pattern: value of voxel i for type t (exactly representable).
double pattern(VoxelType t, size_t i) {
  const double k = double((i * 37 + 11) % 251);
  switch (t) {
    case VoxelType::U8: return k;
    case VoxelType::I8: return k - 125;
    case VoxelType::U16: return k * 250 + 3;
    case VoxelType::I16: return k * 250 - 31000;
    case VoxelType::U32: return k * 17000000 + 7;
    case VoxelType::I32: return k * 17000000 - 2100000000.0;
    case VoxelType::F32: return k * 0.5 - 60.25;
    case VoxelType::F64: return k * 1e-3 - 0.1 + 1e-12 * double(i);
  }
  return 0;
}

// Encodes v as type t in the given byte order.
void put_value(Bytes& out, VoxelType t, double v, bool big) {
  uint8_t b[8];
  size_t n = 0;
  switch (t) {
    case VoxelType::U8: { uint8_t x = uint8_t(v); std::memcpy(b, &x, n = 1); break; }
    case VoxelType::I8: { int8_t x = int8_t(v); std::memcpy(b, &x, n = 1); break; }
    case VoxelType::U16: { uint16_t x = uint16_t(v); std::memcpy(b, &x, n = 2); break; }
    case VoxelType::I16: { int16_t x = int16_t(v); std::memcpy(b, &x, n = 2); break; }
    case VoxelType::U32: { uint32_t x = uint32_t(v); std::memcpy(b, &x, n = 4); break; }
    case VoxelType::I32: { int32_t x = int32_t(v); std::memcpy(b, &x, n = 4); break; }
    case VoxelType::F32: { float x = float(v); std::memcpy(b, &x, n = 4); break; }
    case VoxelType::F64: { double x = v; std::memcpy(b, &x, n = 8); break; }
  }
  const uint16_t one = 1;
  const bool host_little = *reinterpret_cast<const uint8_t*>(&one) == 1;
  if (big == host_little) std::reverse(b, b + n);
  out.insert(out.end(), b, b + n);
}

Bytes pattern_bytes(VoxelType t, size_t n, bool big) {
  Bytes out;
  for (size_t i = 0; i < n; ++i) put_value(out, t, pattern(t, i), big);
  return out;
}

void expect_pattern(const Volume& v, VoxelType t, size_t n) {
  ASSERT_EQ(v.type, t);
  ASSERT_EQ(v.voxel_count(), n);
  ASSERT_EQ(v.data.size(), n * isc::voxel_size(t));
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(v.value(i), pattern(t, i)) << "voxel " << i << " type " << isc::voxel_type_name(t);
  }
}

template <typename T>
void put(Bytes& b, size_t off, T v, bool big) {
  if (b.size() < off + sizeof v) b.resize(off + sizeof v);
  uint8_t t[sizeof v];
  std::memcpy(t, &v, sizeof v);
  const uint16_t one = 1;
  const bool host_little = *reinterpret_cast<const uint8_t*>(&one) == 1;
  if (big == host_little) std::reverse(t, t + sizeof v);
  std::memcpy(b.data() + off, t, sizeof v);
}

Bytes gzip(const Bytes& in) { return isc::test::gzip_bytes(in, 6); }
Bytes zlib(const Bytes& in) { return isc::test::zlib_bytes(in, 6); }

// Independent inflate of a whole .gz file (for checking the reader).
Bytes gunzip_file(const std::string& path) {
  gzFile g = gzopen(path.c_str(), "rb");
  Bytes out;
  if (!g) return out;
  uint8_t buf[1 << 16];
  int n;
  while ((n = gzread(g, buf, sizeof buf)) > 0) out.insert(out.end(), buf, buf + n);
  gzclose(g);
  return out;
}

Bytes slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string base64(const Bytes& in) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = uint32_t(in[i]) << 16 | uint32_t(in[i + 1]) << 8 | in[i + 2];
    out += a[v >> 18];
    out += a[(v >> 12) & 63];
    out += a[(v >> 6) & 63];
    out += a[v & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint32_t(in[i]) << 16;
    out += a[v >> 18];
    out += a[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = uint32_t(in[i]) << 16 | uint32_t(in[i + 1]) << 8;
    out += a[v >> 18];
    out += a[(v >> 12) & 63];
    out += a[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// Strict standard base64 decoder, independent of the library's.
Bytes unbase64(const std::string& s) {
  Bytes out;
  uint32_t acc = 0;
  int n = 0;
  for (char c : s) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else continue;  // whitespace and '='
    acc = acc << 6 | uint32_t(v);
    if (++n == 4) {
      out.push_back(uint8_t(acc >> 16));
      out.push_back(uint8_t(acc >> 8));
      out.push_back(uint8_t(acc));
      acc = 0;
      n = 0;
    }
  }
  if (n == 2) out.push_back(uint8_t(acc >> 4));
  if (n == 3) {
    out.push_back(uint8_t(acc >> 10));
    out.push_back(uint8_t(acc >> 2));
  }
  return out;
}

void expect_affine(const Affine& a, const double (&m)[3][4], double tol = 1e-9) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(a.m[r][c], m[r][c], tol) << "m[" << r << "][" << c << "]";
  }
}

// Checks that f throws isc::Error with `code` and a message holding every part.
void expect_error(const std::function<void()>& f, ErrorCode code, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const Error& e) {
    EXPECT_EQ(int(e.code()), int(code)) << "message: " << e.what();
    for (const std::string& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "'" << p << "' not in message: " << e.what();
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception type: " << e.what();
  }
}
#define EXPECT_VOLUME_ERROR(path, code, ...)                                         \
  do {                                                                               \
    SCOPED_TRACE(path);                                                              \
    expect_error([&] { isc::read_volume(path); }, code, {__VA_ARGS__});              \
  } while (0)

// A temporary directory per test.
class VolumeReaders : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (std::filesystem::temp_directory_path() / "isc_volume_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const Bytes& b) {
    const std::string p = dir_ + "/" + name;
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    return p;
  }
  std::string write(const std::string& name, const std::string& s) { return write(name, Bytes(s.begin(), s.end())); }
  std::string dir_;
};

// ------------------------------------------------------------ NIfTI builder

struct Nii {
  int32_t sizeof_hdr = 348;
  int16_t dim[8] = {3, 4, 3, 2, 1, 1, 1, 1};
  int16_t datatype = 2, bitpix = 8;
  float pixdim[8] = {1, 1.5f, 2, 2.5f, 1, 1, 1, 1};
  float vox_offset = 352;
  float slope = 0, inter = 0;
  uint8_t xyzt = 2;
  std::string descrip;
  int16_t qform_code = 0, sform_code = 0;
  float quat[6] = {0, 0, 0, 0, 0, 0};
  float srow[12] = {0};
  std::string magic = std::string("n+1\0", 4);
  bool big = false;

  static int16_t code(VoxelType t) {
    switch (t) {
      case VoxelType::U8: return 2;
      case VoxelType::I16: return 4;
      case VoxelType::I32: return 8;
      case VoxelType::F32: return 16;
      case VoxelType::F64: return 64;
      case VoxelType::I8: return 256;
      case VoxelType::U16: return 512;
      case VoxelType::U32: return 768;
    }
    return 0;
  }
  void set_type(VoxelType t) {
    datatype = code(t);
    bitpix = int16_t(isc::voxel_type_bits(t));
  }
  // 348-byte header plus 4 zero extension bytes, then padding to vox_offset.
  Bytes header() const {
    Bytes b(352, 0);
    put(b, 0, sizeof_hdr, big);
    for (int i = 0; i < 8; ++i) put(b, size_t(40 + 2 * i), dim[i], big);
    put(b, 70, datatype, big);
    put(b, 72, bitpix, big);
    for (int i = 0; i < 8; ++i) put(b, size_t(76 + 4 * i), pixdim[i], big);
    put(b, 108, vox_offset, big);
    put(b, 112, slope, big);
    put(b, 116, inter, big);
    b[123] = xyzt;
    std::memcpy(b.data() + 148, descrip.data(), std::min<size_t>(descrip.size(), 80));
    put(b, 252, qform_code, big);
    put(b, 254, sform_code, big);
    for (int i = 0; i < 6; ++i) put(b, size_t(256 + 4 * i), quat[i], big);
    for (int i = 0; i < 12; ++i) put(b, size_t(280 + 4 * i), srow[i], big);
    std::memcpy(b.data() + 344, magic.data(), std::min<size_t>(magic.size(), 4));
    if (vox_offset > 352 && vox_offset < 1e6) b.resize(size_t(vox_offset), 0);
    return b;
  }
  size_t voxels() const {
    size_t n = 1;
    for (int i = 1; i <= dim[0] && i <= 7; ++i) n *= size_t(dim[i] > 0 ? dim[i] : 0);
    return n;
  }
  Bytes file(VoxelType t) const {
    Bytes b = header();
    const Bytes d = pattern_bytes(t, voxels(), big);
    b.insert(b.end(), d.begin(), d.end());
    return b;
  }
};

// ================================================================ common

TEST(VolumeCommon, VoxelTypes) {
  const char* names[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64"};
  const size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  for (int i = 0; i < 8; ++i) {
    const VoxelType t = kAllTypes[i];
    EXPECT_STREQ(isc::voxel_type_name(t), names[i]);
    EXPECT_EQ(isc::voxel_size(t), sizes[i]);
    EXPECT_EQ(isc::voxel_type_bits(t), int(sizes[i] * 8));
    EXPECT_EQ(isc::voxel_type_is_integer(t), i < 6);
    VoxelType p = VoxelType::U8;
    ASSERT_TRUE(isc::parse_voxel_type(names[i], &p));
    EXPECT_EQ(p, t);
  }
  const std::pair<const char*, VoxelType> aliases[] = {
      {"uint8", VoxelType::U8},     {"int8", VoxelType::I8},    {"UINT16", VoxelType::U16},
      {"int16", VoxelType::I16},    {"uint32", VoxelType::U32}, {"int32", VoxelType::I32},
      {"float32", VoxelType::F32},  {"float", VoxelType::F32},  {"double", VoxelType::F64},
      {"float64", VoxelType::F64},  {"uchar", VoxelType::U8},   {"short", VoxelType::I16},
      {"unsigned short", VoxelType::U16}};
  for (const auto& a : aliases) {
    VoxelType p = VoxelType::U8;
    EXPECT_TRUE(isc::parse_voxel_type(a.first, &p)) << a.first;
    EXPECT_EQ(p, a.second) << a.first;
  }
  VoxelType p = VoxelType::I16;
  EXPECT_FALSE(isc::parse_voxel_type("int64", &p));
  EXPECT_FALSE(isc::parse_voxel_type("", &p));
  EXPECT_FALSE(isc::parse_voxel_type("u9", &p));
  EXPECT_EQ(p, VoxelType::I16);  // untouched on failure
}

TEST(VolumeCommon, Affine) {
  const Affine id;
  EXPECT_EQ(id.determinant(), 1.0);
  const Affine s = Affine::scale(2, -3, 0.5);
  EXPECT_EQ(s.determinant(), -3.0);
  const double m[3][4] = {{2, 0, 0, 0}, {0, -3, 0, 0}, {0, 0, 0.5, 0}};
  expect_affine(s, m, 0);
  Affine r;
  r.m = {{{0, 1, 0, 5}, {-1, 0, 0, 6}, {0, 0, 2, 7}}};
  EXPECT_EQ(r.determinant(), 2.0);
}

TEST(VolumeCommon, ValueAndRange) {
  for (VoxelType t : kAllTypes) {
    Volume v;
    v.dims = {5, 3, 2};
    v.type = t;
    uint16_t one = 1;
    const bool little = *reinterpret_cast<uint8_t*>(&one) == 1;
    v.data = pattern_bytes(t, 30, !little);
    double lo = 0, hi = 0;
    v.value_range(&lo, &hi);
    double elo = pattern(t, 0), ehi = elo;
    for (size_t i = 0; i < 30; ++i) {
      EXPECT_EQ(v.value(i), pattern(t, i));
      elo = std::min(elo, pattern(t, i));
      ehi = std::max(ehi, pattern(t, i));
    }
    EXPECT_EQ(lo, elo) << isc::voxel_type_name(t);
    EXPECT_EQ(hi, ehi) << isc::voxel_type_name(t);
  }
  // Extremes of the integer types are exact.
  Volume u;
  u.dims = {2, 1, 1};
  u.type = VoxelType::U32;
  u.data.resize(8);
  const uint32_t big[2] = {0xFFFFFFFFu, 0};
  std::memcpy(u.data.data(), big, 8);
  EXPECT_EQ(u.value(0), 4294967295.0);
  double lo, hi;
  u.value_range(&lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 4294967295.0);
  EXPECT_THROW(u.value(2), Error);
}

TEST(VolumeCommon, RangeSkipsNaN) {
  Volume v;
  v.dims = {4, 1, 1};
  v.type = VoxelType::F32;
  const float vals[4] = {std::numeric_limits<float>::quiet_NaN(), 2.5f, -1.0f, std::numeric_limits<float>::quiet_NaN()};
  v.data.resize(16);
  std::memcpy(v.data.data(), vals, 16);
  double lo, hi;
  v.value_range(&lo, &hi);
  EXPECT_EQ(lo, -1.0);
  EXPECT_EQ(hi, 2.5);
  EXPECT_TRUE(std::isnan(v.value(0)));
  // All NaN: both ends NaN.
  const float nan4[4] = {NAN, NAN, NAN, NAN};
  std::memcpy(v.data.data(), nan4, 16);
  v.value_range(&lo, &hi);
  EXPECT_TRUE(std::isnan(lo));
  EXPECT_TRUE(std::isnan(hi));
  // Infinities count.
  Volume d;
  d.dims = {3, 1, 1};
  d.type = VoxelType::F64;
  const double dv[3] = {NAN, -INFINITY, 4.0};
  d.data.resize(24);
  std::memcpy(d.data.data(), dv, 24);
  d.value_range(&lo, &hi);
  EXPECT_EQ(lo, -INFINITY);
  EXPECT_EQ(hi, 4.0);
}

// ================================================================ real files

// Reads `name` from ../shared/data with the reader and independently (zlib,
// bytes at vox_offset 352) and compares every voxel.
Volume check_real_nifti(const std::string& path, uint32_t nx, uint32_t ny, uint32_t nz) {
  const Volume v = isc::read_volume(path);
  EXPECT_EQ(v.format, "nifti");
  EXPECT_EQ(v.source, path);
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{nx, ny, nz}));
  EXPECT_EQ(v.type, VoxelType::U8);
  const Bytes raw = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0 ? gunzip_file(path) : slurp(path);
  EXPECT_EQ(raw.size(), 352 + size_t(nx) * ny * nz);
  if (raw.size() == 352 + v.data.size()) {
    EXPECT_TRUE(std::equal(v.data.begin(), v.data.end(), raw.begin() + 352)) << path;
  }
  return v;
}

uint64_t sum_u8(const Volume& v) {
  uint64_t s = 0;
  for (uint8_t b : v.data) s += b;
  return s;
}

// Hard-coded values below were obtained with Debian's /usr/bin/python3 and its
// standard library only (gzip.open(...).read(), then indexing the bytes after
// vox_offset 352 as x + nx*(y + ny*z); struct.unpack for header fields).
TEST(VolumeNifti, Ch2Template) {
  if (!exists(kCh2)) GTEST_SKIP() << kCh2 << " absent (Debian package mricron-data)";
  const Volume v = check_real_nifti(kCh2, 181, 217, 181);
  // sform_code 4: srow_x/y/z = (1,0,0,-90) (0,1,0,-125) (0,0,1,-71).
  const double m[3][4] = {{1, 0, 0, -90}, {0, 1, 0, -125}, {0, 0, 1, -71}};
  expect_affine(v.affine, m);
  EXPECT_EQ(v.scale_slope, 1.0);
  EXPECT_EQ(v.scale_inter, 0.0);
  EXPECT_EQ(v.units, "");  // xyzt_units = 0
  EXPECT_EQ(v.description, "spm - algebra");
  auto at = [&](size_t i, size_t j, size_t k) { return v.value((k * 217 + j) * 181 + i); };
  EXPECT_EQ(at(90, 108, 90), 33);
  EXPECT_EQ(at(60, 100, 80), 113);
  EXPECT_EQ(at(100, 150, 120), 92);
  EXPECT_EQ(at(0, 0, 0), 0);
  double lo, hi;
  v.value_range(&lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 254);
  EXPECT_EQ(sum_u8(v), 317151210u);
}

TEST(VolumeNifti, SharedDataFiles) {
  if (!exists(kShared + "/fuel.nii.gz")) GTEST_SKIP() << kShared << " absent";
  {
    const Volume v = check_real_nifti(kShared + "/fuel.nii.gz", 64, 33, 32);
    EXPECT_EQ(sum_u8(v), 509815u);
    const double m[3][4] = {{1, 0, 0, -31}, {0, 1, 0, -16}, {0, 0, 1, -16}};
    expect_affine(v.affine, m);
    EXPECT_EQ(v.units, "mm");
  }
  {
    const Volume v = check_real_nifti(kShared + "/AVM.nii.gz", 337, 319, 154);
    EXPECT_EQ(sum_u8(v), 37963473u);
    EXPECT_NEAR(v.scale_slope, 2.208627462387085, 1e-12);
    EXPECT_EQ(v.scale_inter, 0.0);
    EXPECT_NEAR(v.affine.m[0][0], 0.5468999743461609, 1e-12);
    EXPECT_NEAR(v.affine.m[1][1], 0.5468999743461609, 1e-12);
    EXPECT_NEAR(v.affine.m[2][2], 1.0, 1e-12);
  }
  {
    const Volume v = check_real_nifti(kShared + "/CT_pitch.nii.gz", 175, 248, 58);
    EXPECT_EQ(sum_u8(v), 95678796u);
    // sform (code 2), an oblique affine.
    const double m[3][4] = {{0.8125, 0, 0, -69.02075958251953},
                            {0, 0.779041051864624, 0.6807987689971924, -134.38560485839844},
                            {0, -0.23076248168945312, 2.2983384132385254, -13.56882095336914}};
    expect_affine(v.affine, m, 1e-6);
  }
  {
    const Volume v = check_real_nifti(kShared + "/scct.nii", 91, 109, 91);  // uncompressed
    EXPECT_EQ(sum_u8(v), 87787535u);
    EXPECT_NEAR(v.scale_slope, 14.880134582519531, 1e-9);
    const double m[3][4] = {{-2, 0, 0, 90}, {0, 2, 0, -126}, {0, 0, 2, -72}};
    expect_affine(v.affine, m);
    EXPECT_EQ(v.value(v.voxel_count() / 2), 156);
  }
  {
    const Volume v = check_real_nifti(kShared + "/engine.nii.gz", 256, 256, 128);
    EXPECT_EQ(sum_u8(v), 173590544u);
  }
  {
    const Volume v = check_real_nifti(kShared + "/heptane.nii.gz", 302, 302, 302);
    EXPECT_EQ(sum_u8(v), 213899765u);
  }
}

// The qform path, checked against CT_pitch's own sform: same header with
// sform_code set to 0 must give (nearly) the same affine from the quaternion.
TEST_F(VolumeReaders, NiftiQformMatchesRealSform) {
  const std::string src = kShared + "/CT_pitch.nii.gz";
  if (!exists(src)) GTEST_SKIP() << src << " absent";
  Bytes raw = gunzip_file(src);
  ASSERT_GT(raw.size(), 352u);
  const Volume ref = isc::read_volume(src);
  put<int16_t>(raw, 254, 0, false);  // sform_code = 0 (file is little-endian)
  const std::string p = write("ct_qform.nii", raw);
  const Volume q = isc::read_volume(p);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(q.affine.m[r][c], ref.affine.m[r][c], 1e-4) << r << "," << c;
  }
  EXPECT_EQ(q.data, ref.data);
}

TEST(VolumeVti, HeadsqReal) {
  const std::string path = kShared + "/headsq.vti";
  if (!exists(path)) GTEST_SKIP() << path << " absent";
  const Volume v = isc::read_volume(path);
  EXPECT_EQ(v.format, "vti");
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{64, 64, 93}));
  EXPECT_EQ(v.type, VoxelType::I16);
  const double m[3][4] = {{3.2, 0, 0, 0}, {0, 3.2, 0, 0}, {0, 0, 1.5, 0}};
  expect_affine(v.affine, m);
  double lo, hi;
  v.value_range(&lo, &hi);
  EXPECT_EQ(lo, 0);     // the file's RangeMin
  EXPECT_EQ(hi, 3926);  // the file's RangeMax
  // Values from /usr/bin/python3 (base64 + struct '<h', 8-byte UInt64 header skipped).
  auto at = [&](size_t i, size_t j, size_t k) { return v.value((k * 64 + j) * 64 + i); };
  EXPECT_EQ(at(32, 32, 46), 669);
  EXPECT_EQ(at(20, 40, 10), 1071);
  EXPECT_EQ(at(10, 10, 80), 137);
  // Independent decode of the whole array.
  const Bytes file = slurp(path);
  const std::string text(file.begin(), file.end());
  const size_t a = text.find('>', text.find("<DataArray")) + 1;
  const Bytes b = unbase64(text.substr(a, text.find('<', a) - a));
  ASSERT_EQ(b.size(), 8 + v.data.size());
  int64_t sum = 0;
  for (size_t i = 0; i < v.voxel_count(); ++i) {
    const int16_t x = int16_t(b[8 + 2 * i] | b[9 + 2 * i] << 8);
    ASSERT_EQ(v.value(i), x) << i;
    sum += x;
  }
  EXPECT_EQ(sum, 193392317);
}

// ================================================================ NIfTI synthetic

TEST_F(VolumeReaders, NiftiAllTypesBothEndians) {
  for (bool big : {false, true}) {
    for (VoxelType t : kAllTypes) {
      Nii n;
      n.big = big;
      n.set_type(t);
      const std::string name = std::string("t_") + isc::voxel_type_name(t) + (big ? "_be" : "_le");
      const Volume v = isc::read_volume(write(name + ".nii", n.file(t)));
      SCOPED_TRACE(name);
      EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
      expect_pattern(v, t, 24);
      const double m[3][4] = {{1.5, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2.5, 0}};
      expect_affine(v.affine, m);
      EXPECT_EQ(v.units, "mm");
      const Volume g = isc::read_volume(write(name + ".nii.gz", gzip(n.file(t))));
      EXPECT_EQ(g.data, v.data);
    }
  }
}

TEST_F(VolumeReaders, NiftiHeaderFields) {
  Nii n;
  n.set_type(VoxelType::I16);
  n.slope = 0.5f;
  n.inter = -10;
  n.xyzt = 3 | 8;  // um, seconds
  n.descrip = "  CT head  ";
  n.vox_offset = 400;
  n.sform_code = 1;
  const float srow[12] = {0, -2, 0, 10, 3, 0, 0, 20, 0, 0, 4, 30};
  std::memcpy(n.srow, srow, sizeof srow);
  const Volume v = isc::read_volume(write("fields.nii", n.file(VoxelType::I16)));
  expect_pattern(v, VoxelType::I16, 24);
  EXPECT_EQ(v.scale_slope, 0.5);
  EXPECT_EQ(v.scale_inter, -10);
  EXPECT_EQ(v.units, "um");
  EXPECT_EQ(v.description, "CT head");
  const double m[3][4] = {{0, -2, 0, 10}, {3, 0, 0, 20}, {0, 0, 4, 30}};
  expect_affine(v.affine, m);
  // scl_slope 0 means no scaling, whatever scl_inter says.
  n.slope = 0;
  n.inter = 5;
  const Volume w = isc::read_volume(write("noscale.nii", n.file(VoxelType::I16)));
  EXPECT_EQ(w.scale_slope, 1.0);
  EXPECT_EQ(w.scale_inter, 0.0);
}

TEST_F(VolumeReaders, NiftiQform) {
  Nii n;
  n.qform_code = 1;
  // 90 degrees about z: b = c = 0, d = sin(45 deg); qfac -1 flips k.
  n.quat[2] = float(std::sqrt(0.5));
  n.quat[3] = 5;
  n.quat[4] = 6;
  n.quat[5] = 7;
  n.pixdim[0] = -1;
  const Volume v = isc::read_volume(write("qform.nii", n.file(VoxelType::U8)));
  const double m[3][4] = {{0, -2, 0, 5}, {1.5, 0, 0, 6}, {0, 0, -2.5, 7}};
  expect_affine(v.affine, m, 1e-6);
  // No qform or sform: diag(pixdim), zero pixdim meaning 1.
  Nii d;
  d.pixdim[2] = 0;
  const Volume w = isc::read_volume(write("pixdim.nii", d.file(VoxelType::U8)));
  const double m2[3][4] = {{1.5, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 2.5, 0}};
  expect_affine(w.affine, m2);
}

TEST_F(VolumeReaders, NiftiDimVariants) {
  Nii n2;  // 2-D image: nz = 1; dim[3] beyond dim[0] is ignored
  n2.dim[0] = 2;
  n2.dim[3] = 7;
  Volume v = isc::read_volume(write("d2.nii", n2.file(VoxelType::U8)));
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 1}));
  expect_pattern(v, VoxelType::U8, 12);
  Nii n4;  // 4-D with a single volume
  n4.dim[0] = 4;
  n4.dim[4] = 1;
  v = isc::read_volume(write("d4.nii", n4.file(VoxelType::U8)));
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
  Nii n1;  // dims of 1 are allowed
  n1.dim[1] = 1;
  n1.dim[2] = 1;
  n1.dim[3] = 1;
  v = isc::read_volume(write("d1.nii", n1.file(VoxelType::U8)));
  EXPECT_EQ(v.voxel_count(), 1u);
}

TEST_F(VolumeReaders, NiftiPair) {
  for (bool big : {false, true}) {
    Nii n;
    n.big = big;
    n.magic = std::string("ni1\0", 4);
    n.vox_offset = 0;
    n.set_type(VoxelType::F32);
    Bytes hdr = n.header();
    hdr.resize(348);
    const std::string base = big ? "pair_be" : "pair_le";
    const std::string h = write(base + ".hdr", hdr);
    write(base + ".img", pattern_bytes(VoxelType::F32, 24, big));
    const Volume v = isc::read_volume(h);
    expect_pattern(v, VoxelType::F32, 24);
    EXPECT_EQ(v.format, "nifti");
  }
}

TEST_F(VolumeReaders, NiftiGzipBombIsBounded) {
  // The gzip stream holds 16 MiB of zeros after the voxels; only the declared
  // 24 bytes are inflated.
  Nii n;
  Bytes b = n.file(VoxelType::U8);
  b.resize(b.size() + (size_t(16) << 20), 0);
  const Volume v = isc::read_volume(write("bomb.nii.gz", gzip(b)));
  expect_pattern(v, VoxelType::U8, 24);
  // A header declaring far more than the compressed bytes can hold fails
  // before any allocation.
  Nii big;
  big.dim[1] = big.dim[2] = big.dim[3] = 2000;
  expect_error([&] { isc::read_volume(write("declares_8GB.nii.gz", gzip(big.header()))); }, ErrorCode::VolumeData,
               {"declares_8GB.nii.gz", "vox_offset"});
}

TEST_F(VolumeReaders, NiftiErrors) {
  const Nii good;
  {
    Nii n = good;
    n.datatype = 1234;
    EXPECT_VOLUME_ERROR(write("dt.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "dt.nii", "'datatype'",
                        "1234", "supported: 2,4,8,16,64,256,512,768");
    n.datatype = 128;  // RGB24
    EXPECT_VOLUME_ERROR(write("rgb.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "rgb.nii", "'datatype'");
    n.datatype = 1024;  // int64
    EXPECT_VOLUME_ERROR(write("i64.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "i64.nii", "'datatype'");
  }
  {
    Nii n = good;
    n.bitpix = 16;
    EXPECT_VOLUME_ERROR(write("bitpix.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "bitpix.nii", "'bitpix'");
  }
  {
    Nii n = good;
    n.sizeof_hdr = 1234;
    EXPECT_VOLUME_ERROR(write("sizeof.nii", n.file(VoxelType::U8)), ErrorCode::VolumeFormat, "sizeof.nii",
                        "'sizeof_hdr'");
    n.sizeof_hdr = 540;
    EXPECT_VOLUME_ERROR(write("nifti2.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "nifti2.nii",
                        "'sizeof_hdr'", "NIfTI-2");
  }
  {
    Nii n = good;
    n.magic = std::string("abc\0", 4);
    EXPECT_VOLUME_ERROR(write("magic.nii", n.file(VoxelType::U8)), ErrorCode::VolumeFormat, "magic.nii", "'magic'");
    n.magic = std::string("ni1\0", 4);  // pair magic in a .nii
    EXPECT_VOLUME_ERROR(write("ni1.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "ni1.nii", "'magic'");
  }
  {
    Nii n = good;
    n.dim[2] = 0;
    EXPECT_VOLUME_ERROR(write("dim0.nii", n.header()), ErrorCode::VolumeHeader, "dim0.nii", "'dim[2]'");
    n = good;
    n.dim[0] = 9;
    EXPECT_VOLUME_ERROR(write("ndim.nii", n.header()), ErrorCode::VolumeHeader, "ndim.nii", "'dim[0]'");
    n = good;
    n.dim[0] = 4;
    n.dim[4] = 5;
    EXPECT_VOLUME_ERROR(write("dim4.nii", n.header()), ErrorCode::VolumeHeader, "dim4.nii", "'dim[4]'");
    n = good;
    n.dim[1] = n.dim[2] = n.dim[3] = 32767;  // 3.5e13 voxels > 2^34
    EXPECT_VOLUME_ERROR(write("huge.nii", n.header()), ErrorCode::VolumeHeader, "huge.nii", "'dim'", "2^34");
    n = good;
    n.dim[1] = -4;
    EXPECT_VOLUME_ERROR(write("neg.nii", n.header()), ErrorCode::VolumeHeader, "neg.nii", "'dim[1]'");
  }
  {
    Nii n = good;
    n.vox_offset = 100;
    EXPECT_VOLUME_ERROR(write("voxoff.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "voxoff.nii",
                        "'vox_offset'");
    n.vox_offset = 352.5f;
    EXPECT_VOLUME_ERROR(write("voxoff2.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "voxoff2.nii",
                        "'vox_offset'");
  }
  {
    Nii n = good;
    n.sform_code = 2;  // all-zero srow: singular
    EXPECT_VOLUME_ERROR(write("sform.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "sform.nii", "'srow_x'");
    n.srow[0] = NAN;
    EXPECT_VOLUME_ERROR(write("sform_nan.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "sform_nan.nii",
                        "'srow_x[0]'");
    n = good;
    n.qform_code = 1;
    n.quat[4] = INFINITY;
    EXPECT_VOLUME_ERROR(write("qform_inf.nii", n.file(VoxelType::U8)), ErrorCode::VolumeHeader, "qform_inf.nii",
                        "'qoffset_y'");
  }
  {
    Bytes b = good.file(VoxelType::U8);
    b.resize(b.size() - 1);
    EXPECT_VOLUME_ERROR(write("trunc.nii", b), ErrorCode::VolumeData, "trunc.nii", "vox_offset", "375", "376");
    EXPECT_VOLUME_ERROR(write("trunc.nii.gz", gzip(b)), ErrorCode::VolumeData, "trunc.nii.gz", "truncated");
    b.resize(200);
    EXPECT_VOLUME_ERROR(write("short.nii", b), ErrorCode::VolumeFormat, "short.nii", "348");
    EXPECT_VOLUME_ERROR(write("short.nii.gz", gzip(b)), ErrorCode::VolumeHeader, "short.nii.gz", "348");
  }
  {
    // Corrupt gzip: valid magic, garbage deflate data.
    Bytes z = gzip(good.file(VoxelType::U8));
    for (size_t i = 10; i < z.size(); ++i) z[i] = uint8_t(0xff ^ i);
    EXPECT_VOLUME_ERROR(write("bad.nii.gz", z), ErrorCode::VolumeData, "bad.nii.gz", "corrupt");
    // Truncated gzip stream (cut in the middle of the compressed data).
    Nii n = good;
    n.dim[1] = 100;
    n.dim[2] = 100;
    n.dim[3] = 10;
    n.set_type(VoxelType::U16);
    Bytes zz = gzip(n.file(VoxelType::U16));
    zz.resize(zz.size() / 2);
    EXPECT_VOLUME_ERROR(write("cut.nii.gz", zz), ErrorCode::VolumeData, "cut.nii.gz", "truncated");
  }
  EXPECT_VOLUME_ERROR(dir_ + "/missing.nii", ErrorCode::Io, "missing.nii");
  EXPECT_VOLUME_ERROR(dir_, ErrorCode::Io, dir_, "not a regular file");
  std::filesystem::create_directory(dir_ + "/dir.nii");
  EXPECT_VOLUME_ERROR(dir_ + "/dir.nii", ErrorCode::Io, "dir.nii", "not a regular file");
  {
    Nii n;
    n.magic = std::string("ni1\0", 4);
    n.vox_offset = 0;
    Bytes hdr = n.header();
    hdr.resize(348);
    // .img missing
    EXPECT_VOLUME_ERROR(write("lonely.hdr", hdr), ErrorCode::Io, "lonely.img");
    write("short_img.hdr", hdr);
    write("short_img.img", Bytes(10, 0));
    EXPECT_VOLUME_ERROR(dir_ + "/short_img.hdr", ErrorCode::VolumeData, "short_img.img", "24");
  }
}

// ================================================================ NRRD

std::string nrrd_type_name(VoxelType t) {
  switch (t) {
    case VoxelType::U8: return "uchar";
    case VoxelType::I8: return "signed char";
    case VoxelType::U16: return "unsigned short";
    case VoxelType::I16: return "short";
    case VoxelType::U32: return "uint";
    case VoxelType::I32: return "int32";
    case VoxelType::F32: return "float";
    case VoxelType::F64: return "double";
  }
  return "";
}

TEST_F(VolumeReaders, NrrdAttachedAllTypes) {
  for (bool gz : {false, true}) {
    for (bool big : {false, true}) {
      for (VoxelType t : kAllTypes) {
        const std::string hdr = "NRRD0004\n# a comment\ntype: " + nrrd_type_name(t) +
                                "\ndimension: 3\nsizes: 4 3 2\nendian: " + (big ? "big" : "little") +
                                "\nencoding: " + (gz ? "gzip" : "raw") +
                                "\nspace: left-posterior-superior\n"
                                "space directions: (0.5,0,0) (0,0.75,0) (0,0,2)\n"
                                "space origin: (10,-20,30.5)\nspace units: \"mm\" \"mm\" \"mm\"\n"
                                "my key:=some value: with colon\n\n";
        Bytes file(hdr.begin(), hdr.end());
        const Bytes data = gz ? gzip(pattern_bytes(t, 24, big)) : pattern_bytes(t, 24, big);
        file.insert(file.end(), data.begin(), data.end());
        const std::string name = std::string("a_") + isc::voxel_type_name(t) + (big ? "_be" : "_le") + (gz ? "_gz" : "");
        SCOPED_TRACE(name);
        const Volume v = isc::read_volume(write(name + ".nrrd", file));
        EXPECT_EQ(v.format, "nrrd");
        EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
        expect_pattern(v, t, 24);
        // LPS coordinates kept as given.
        const double m[3][4] = {{0.5, 0, 0, 10}, {0, 0.75, 0, -20}, {0, 0, 2, 30.5}};
        expect_affine(v.affine, m);
        EXPECT_EQ(v.units, "mm");
      }
    }
  }
}

TEST_F(VolumeReaders, NrrdDetachedAndSkips) {
  // Detached raw data with line skip and byte skip.
  std::string pre = "first line\nsecond line\n";
  Bytes data(pre.begin(), pre.end());
  data.insert(data.end(), 5, 0xEE);
  const Bytes vox = pattern_bytes(VoxelType::I16, 24, true);
  data.insert(data.end(), vox.begin(), vox.end());
  write("det.raw", data);
  Volume v = isc::read_volume(write("det.nhdr",
                                    "NRRD0005\ntype: int16\ndimension: 3\nsizes: 4 3 2\nendian: big\n"
                                    "encoding: raw\ndata file: det.raw\nline skip: 2\nbyte skip: 5\n"
                                    "spacings: 1.5 NaN 3\n"));
  expect_pattern(v, VoxelType::I16, 24);
  const double m[3][4] = {{1.5, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 3, 0}};
  expect_affine(v.affine, m);
  // byte skip -1: data at the end of the file.
  v = isc::read_volume(write("end.nhdr",
                             "NRRD0004\ntype: int16\ndimension: 3\nsizes: 4 3 2\nendian: big\n"
                             "encoding: raw\ndata file: ./det.raw\nbyte skip: -1\n"));
  expect_pattern(v, VoxelType::I16, 24);
  // Detached gzip, with byte skip applied after decompression.
  Bytes plain(7, 0x11);
  const Bytes f32 = pattern_bytes(VoxelType::F32, 24, false);
  plain.insert(plain.end(), f32.begin(), f32.end());
  write("det.raw.gz", gzip(plain));
  v = isc::read_volume(write("detgz.nhdr",
                             "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
                             "encoding: gz\ndatafile: det.raw.gz\nbyte skip: 7\n"));
  expect_pattern(v, VoxelType::F32, 24);
}

TEST_F(VolumeReaders, NrrdFourDimensionalWithSingleton) {
  const std::string hdr =
      "NRRD0004\r\ntype: uint8\r\ndimension: 4\r\nsizes: 1 4 3 2\r\nencoding: raw\r\n"
      "kinds: scalar domain domain domain\r\nspace: RAS\r\n"
      "space directions: none (0,-1,0) (2,0,0) (0,0,3)\r\nspace origin: (1,2,3)\r\n\r\n";
  Bytes file(hdr.begin(), hdr.end());
  const Bytes d = pattern_bytes(VoxelType::U8, 24, false);
  file.insert(file.end(), d.begin(), d.end());
  const Volume v = isc::read_volume(write("four.nrrd", file));
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
  expect_pattern(v, VoxelType::U8, 24);
  const double m[3][4] = {{0, 2, 0, 1}, {-1, 0, 0, 2}, {0, 0, 3, 3}};
  expect_affine(v.affine, m);
}

TEST_F(VolumeReaders, NrrdErrors) {
  const std::string base = "type: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n";
  const Bytes d = pattern_bytes(VoxelType::U8, 24, false);
  auto attached = [&](const std::string& name, const std::string& header, const Bytes& data) {
    Bytes f(header.begin(), header.end());
    f.insert(f.end(), data.begin(), data.end());
    return write(name, f);
  };
  EXPECT_VOLUME_ERROR(attached("magic.nrrd", "NRRD9\n" + base + "\n", d), ErrorCode::VolumeFormat, "magic.nrrd",
                      "magic");
  EXPECT_VOLUME_ERROR(attached("enc.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: bzip2\n\n", d),
                      ErrorCode::VolumeHeader, "enc.nrrd", "'encoding'", "bzip2");
  EXPECT_VOLUME_ERROR(attached("ascii.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: ascii\n\n", d),
                      ErrorCode::VolumeHeader, "ascii.nrrd", "'encoding'");
  EXPECT_VOLUME_ERROR(attached("nosizes.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "nosizes.nrrd", "'sizes'", "missing");
  EXPECT_VOLUME_ERROR(attached("notype.nrrd", "NRRD0004\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "notype.nrrd", "'type'", "missing");
  EXPECT_VOLUME_ERROR(attached("i64.nrrd", "NRRD0004\ntype: int64\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "i64.nrrd", "'type'", "64-bit");
  EXPECT_VOLUME_ERROR(attached("block.nrrd", "NRRD0004\ntype: block\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "block.nrrd", "'type'");
  EXPECT_VOLUME_ERROR(attached("noendian.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 1\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "noendian.nrrd", "'endian'");
  EXPECT_VOLUME_ERROR(attached("size0.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 0 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "size0.nrrd", "'sizes'");
  EXPECT_VOLUME_ERROR(attached("sizebig.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 40000 3 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "sizebig.nrrd", "'sizes'", "32768");
  EXPECT_VOLUME_ERROR(attached("toomany.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 32768 32768 32768\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "toomany.nrrd", "'sizes'", "2^34");
  EXPECT_VOLUME_ERROR(attached("count.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "count.nrrd", "'sizes'");
  EXPECT_VOLUME_ERROR(attached("dim5.nrrd", "NRRD0004\ntype: uint8\ndimension: 5\nsizes: 1 1 4 3 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "dim5.nrrd", "'dimension'");
  EXPECT_VOLUME_ERROR(attached("vec.nrrd", "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 3 4 3 2\nencoding: raw\n\n", d),
                      ErrorCode::VolumeHeader, "vec.nrrd", "'sizes'");
  EXPECT_VOLUME_ERROR(attached("dirs.nrrd", "NRRD0004\n" + base + "space: RAS\nspace directions: (1,0,0) (0,1,0)\n\n", d),
                      ErrorCode::VolumeHeader, "dirs.nrrd", "'space directions'");
  EXPECT_VOLUME_ERROR(attached("dirs2.nrrd", "NRRD0004\n" + base + "space: RAS\nspace directions: (1,0,0) (0,1,0) (0,0,x)\n\n", d),
                      ErrorCode::VolumeHeader, "dirs2.nrrd", "'space directions'");
  EXPECT_VOLUME_ERROR(attached("sing.nrrd", "NRRD0004\n" + base + "space: RAS\nspace directions: (1,0,0) (2,0,0) (0,0,1)\n\n", d),
                      ErrorCode::VolumeHeader, "sing.nrrd", "'space directions'", "singular");
  EXPECT_VOLUME_ERROR(attached("space.nrrd", "NRRD0004\n" + base + "space: RAST\n\n", d), ErrorCode::VolumeHeader,
                      "space.nrrd", "'space'");
  EXPECT_VOLUME_ERROR(attached("origin.nrrd", "NRRD0004\n" + base + "space: LPS\nspace origin: (1,2)\n\n", d),
                      ErrorCode::VolumeHeader, "origin.nrrd", "'space origin'");
  EXPECT_VOLUME_ERROR(attached("dup.nrrd", "NRRD0004\n" + base + "sizes: 4 3 2\n\n", d), ErrorCode::VolumeHeader,
                      "dup.nrrd", "'sizes'", "twice");
  EXPECT_VOLUME_ERROR(attached("junk.nrrd", "NRRD0004\n" + base + "this is not a field\n\n", d),
                      ErrorCode::VolumeHeader, "junk.nrrd", "line 6");
  EXPECT_VOLUME_ERROR(attached("skip.nrrd", "NRRD0004\n" + base + "byte skip: -2\n\n", d), ErrorCode::VolumeHeader,
                      "skip.nrrd", "'byte skip'");
  EXPECT_VOLUME_ERROR(attached("gzskip.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: gzip\nbyte skip: -1\n\n", gzip(d)),
                      ErrorCode::VolumeHeader, "gzskip.nrrd", "'byte skip'");
  // Data problems.
  EXPECT_VOLUME_ERROR(attached("trunc.nrrd", "NRRD0004\n" + base + "\n", Bytes(d.begin(), d.end() - 1)),
                      ErrorCode::VolumeData, "trunc.nrrd", "truncated", "24");
  EXPECT_VOLUME_ERROR(attached("noblank.nrrd", "NRRD0004\n" + base, {}), ErrorCode::VolumeHeader, "noblank.nrrd",
                      "'data file'");
  Bytes bad = gzip(d);
  for (size_t i = 10; i < bad.size(); ++i) bad[i] ^= 0x5A;
  EXPECT_VOLUME_ERROR(attached("badgz.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: gzip\n\n", bad),
                      ErrorCode::VolumeData, "badgz.nrrd");
  const Bytes big = gzip(pattern_bytes(VoxelType::U16, 4000, false));
  EXPECT_VOLUME_ERROR(attached("cutgz.nrrd", "NRRD0004\ntype: uint16\nendian: little\ndimension: 3\nsizes: 40 10 10\nencoding: gzip\n\n",
                               Bytes(big.begin(), big.begin() + long(big.size() / 2))),
                      ErrorCode::VolumeData, "cutgz.nrrd", "truncated");
  EXPECT_VOLUME_ERROR(write("nodata.nhdr", "NRRD0004\n" + base + "data file: nowhere.raw\n"), ErrorCode::Io,
                      "nowhere.raw");
  EXPECT_VOLUME_ERROR(write("list.nhdr", "NRRD0004\n" + base + "data file: LIST\na.raw\n"), ErrorCode::VolumeHeader,
                      "list.nhdr", "'data file'");
  write("short.raw", Bytes(5, 0));
  EXPECT_VOLUME_ERROR(write("linesk.nhdr", "NRRD0004\n" + base + "data file: short.raw\nline skip: 3\n"),
                      ErrorCode::VolumeData, "short.raw", "'line skip'");
}

// ================================================================ MetaImage

std::string met_type(VoxelType t) {
  switch (t) {
    case VoxelType::U8: return "MET_UCHAR";
    case VoxelType::I8: return "MET_CHAR";
    case VoxelType::U16: return "MET_USHORT";
    case VoxelType::I16: return "MET_SHORT";
    case VoxelType::U32: return "MET_UINT";
    case VoxelType::I32: return "MET_INT";
    case VoxelType::F32: return "MET_FLOAT";
    case VoxelType::F64: return "MET_DOUBLE";
  }
  return "";
}

TEST_F(VolumeReaders, MetaImageAllTypes) {
  for (int mode = 0; mode < 3; ++mode) {  // 0 raw, 1 zlib with size, 2 zlib without size
    for (bool big : {false, true}) {
      for (VoxelType t : kAllTypes) {
        const Bytes raw = pattern_bytes(t, 24, big);
        const Bytes data = mode ? zlib(raw) : raw;
        std::string hdr = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = " +
                          std::string(big ? "True" : "False") + "\nCompressedData = " + (mode ? "True" : "False") +
                          "\n" + (mode == 1 ? "CompressedDataSize = " + std::to_string(data.size()) + "\n" : "") +
                          "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 1 2 3\nCenterOfRotation = 0 0 0\n"
                          "ElementSpacing = 0.5 2 3\nDimSize = 4 3 2\nElementType = " + met_type(t) +
                          "\nElementDataFile = LOCAL\n";
        Bytes file(hdr.begin(), hdr.end());
        file.insert(file.end(), data.begin(), data.end());
        const std::string name = "m_" + std::to_string(mode) + isc::voxel_type_name(t) + (big ? "_be" : "_le");
        SCOPED_TRACE(name);
        const Volume v = isc::read_volume(write(name + ".mha", file));
        EXPECT_EQ(v.format, "metaimage");
        EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
        expect_pattern(v, t, 24);
        // Axis i's direction is TransformMatrix[3i..3i+2] (ITK's convention).
        const double m[3][4] = {{0, -2, 0, 1}, {0.5, 0, 0, 2}, {0, 0, 3, 3}};
        expect_affine(v.affine, m);
      }
    }
  }
}

TEST_F(VolumeReaders, MetaImageDetached) {
  Bytes data(16, 0x77);  // HeaderSize = 16 bytes to skip
  const Bytes vox = pattern_bytes(VoxelType::U16, 24, false);
  data.insert(data.end(), vox.begin(), vox.end());
  write("sub dir.raw", data);
  Volume v = isc::read_volume(write("det.mhd",
                                    "NDims = 3\r\nDimSize = 4 3 2\r\nElementType = MET_USHORT\r\nHeaderSize = 16\r\n"
                                    "Position = -1 -2 -3\r\nElementSize = 1 1 1\r\nModality = MET_MOD_CT\r\n"
                                    "DistanceUnits = mm\r\nElementDataFile = sub dir.raw\r\n"));
  expect_pattern(v, VoxelType::U16, 24);
  EXPECT_EQ(v.modality, "CT");
  EXPECT_EQ(v.units, "mm");
  const double m[3][4] = {{1, 0, 0, -1}, {0, 1, 0, -2}, {0, 0, 1, -3}};
  expect_affine(v.affine, m);
  // HeaderSize = -1: data at the end.
  v = isc::read_volume(write("end.mhd", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_USHORT\nHeaderSize = -1\n"
                                        "ElementDataFile = sub dir.raw\n"));
  expect_pattern(v, VoxelType::U16, 24);
  // 2-D image.
  write("two.raw", pattern_bytes(VoxelType::U8, 12, false));
  v = isc::read_volume(write("two.mhd", "NDims = 2\nDimSize = 4 3\nElementSpacing = 2 3\nElementType = MET_UCHAR\n"
                                        "ElementDataFile = two.raw\n"));
  EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 1}));
  const double m2[3][4] = {{2, 0, 0, 0}, {0, 3, 0, 0}, {0, 0, 1, 0}};
  expect_affine(v.affine, m2);
}

TEST_F(VolumeReaders, MetaImageErrors) {
  const std::string body = "DimSize = 4 3 2\nElementType = MET_UCHAR\n";
  const Bytes d = pattern_bytes(VoxelType::U8, 24, false);
  auto mha = [&](const std::string& name, const std::string& header, const Bytes& data) {
    Bytes f(header.begin(), header.end());
    f.insert(f.end(), data.begin(), data.end());
    return write(name, f);
  };
  EXPECT_VOLUME_ERROR(mha("notmeta.mha", "hello world\n", d), ErrorCode::VolumeFormat, "notmeta.mha");
  EXPECT_VOLUME_ERROR(mha("nondims.mha", body + "ElementDataFile = LOCAL\n", d), ErrorCode::VolumeFormat,
                      "nondims.mha", "'NDims'");
  EXPECT_VOLUME_ERROR(mha("noedf.mha", "NDims = 3\n" + body, {}), ErrorCode::VolumeHeader, "noedf.mha",
                      "'ElementDataFile'");
  EXPECT_VOLUME_ERROR(mha("nodim.mha", "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "nodim.mha", "'DimSize'");
  EXPECT_VOLUME_ERROR(mha("type.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "type.mha", "'ElementType'", "MET_LONG_LONG");
  EXPECT_VOLUME_ERROR(mha("dim0.mha", "NDims = 3\nDimSize = 4 0 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "dim0.mha", "'DimSize'");
  EXPECT_VOLUME_ERROR(mha("dimbig.mha", "NDims = 3\nDimSize = 4 99999 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "dimbig.mha", "'DimSize'");
  EXPECT_VOLUME_ERROR(mha("dimcount.mha", "NDims = 3\nDimSize = 4 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "dimcount.mha", "'DimSize'");
  EXPECT_VOLUME_ERROR(mha("ndims.mha", "NDims = 7\n" + body + "ElementDataFile = LOCAL\n", d), ErrorCode::VolumeHeader,
                      "ndims.mha", "'NDims'");
  EXPECT_VOLUME_ERROR(mha("chan.mha", "NDims = 3\n" + body + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "chan.mha", "'ElementNumberOfChannels'");
  EXPECT_VOLUME_ERROR(mha("ascii.mha", "NDims = 3\n" + body + "BinaryData = False\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "ascii.mha", "'BinaryData'");
  EXPECT_VOLUME_ERROR(mha("msb.mha", "NDims = 3\n" + body + "BinaryDataByteOrderMSB = maybe\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "msb.mha", "'BinaryDataByteOrderMSB'");
  EXPECT_VOLUME_ERROR(mha("spacing.mha", "NDims = 3\n" + body + "ElementSpacing = 1 x 1\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "spacing.mha", "'ElementSpacing'");
  EXPECT_VOLUME_ERROR(mha("tm.mha", "NDims = 3\n" + body + "TransformMatrix = 1 0 0 1\nElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "tm.mha", "'TransformMatrix'");
  EXPECT_VOLUME_ERROR(mha("obj.mha", "ObjectType = Mesh\nNDims = 3\n" + body + "ElementDataFile = LOCAL\n", d),
                      ErrorCode::VolumeHeader, "obj.mha", "'ObjectType'");
  EXPECT_VOLUME_ERROR(mha("trunc.mha", "NDims = 3\n" + body + "ElementDataFile = LOCAL\n", Bytes(d.begin(), d.end() - 3)),
                      ErrorCode::VolumeData, "trunc.mha", "truncated", "24");
  const Bytes z = zlib(d);
  EXPECT_VOLUME_ERROR(mha("cds.mha", "NDims = 3\n" + body + "CompressedData = True\nCompressedDataSize = 9999\nElementDataFile = LOCAL\n", z),
                      ErrorCode::VolumeData, "cds.mha", "'CompressedDataSize'");
  Bytes badz = z;
  for (size_t i = 2; i < badz.size(); ++i) badz[i] ^= 0xA5;
  EXPECT_VOLUME_ERROR(mha("badz.mha", "NDims = 3\n" + body + "CompressedData = True\nElementDataFile = LOCAL\n", badz),
                      ErrorCode::VolumeData, "badz.mha");
  const Bytes z2 = zlib(pattern_bytes(VoxelType::U8, 24, false));
  EXPECT_VOLUME_ERROR(mha("cutz.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n",
                          Bytes(z2.begin(), z2.begin() + 6)),
                      ErrorCode::VolumeData, "cutz.mha", "truncated");
  EXPECT_VOLUME_ERROR(mha("list.mhd", "NDims = 3\n" + body + "ElementDataFile = LIST\n", {}), ErrorCode::VolumeHeader,
                      "list.mhd", "'ElementDataFile'");
  EXPECT_VOLUME_ERROR(mha("gone.mhd", "NDims = 3\n" + body + "ElementDataFile = gone.raw\n", {}), ErrorCode::Io,
                      "gone.raw");
}

// ================================================================ VTI

std::string vtk_type_name(VoxelType t) {
  switch (t) {
    case VoxelType::U8: return "UInt8";
    case VoxelType::I8: return "Int8";
    case VoxelType::U16: return "UInt16";
    case VoxelType::I16: return "Int16";
    case VoxelType::U32: return "UInt32";
    case VoxelType::I32: return "Int32";
    case VoxelType::F32: return "Float32";
    case VoxelType::F64: return "Float64";
  }
  return "";
}

struct Vti {
  std::string byte_order = "LittleEndian";
  std::string header_type = "UInt32";
  std::string compressor;
  std::string extent = "0 3 0 2 0 1";
  std::string piece_extent;  // defaults to extent
  std::string image_extra = "Origin=\"0 0 0\" Spacing=\"1 1 1\"";
  std::string scalars;
  std::vector<std::string> arrays;  // full <DataArray ...>...</DataArray> elements
  std::string appended_encoding;    // empty: no AppendedData
  std::string appended;             // bytes after '_'

  std::string text() const {
    std::string s = "<?xml version=\"1.0\"?>\n<!-- synthetic test file -->\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"" +
                    byte_order + "\" header_type=\"" + header_type + "\"" +
                    (compressor.empty() ? "" : " compressor=\"" + compressor + "\"") + ">\n  <ImageData WholeExtent=\"" +
                    extent + "\" " + image_extra + ">\n  <Piece Extent=\"" +
                    (piece_extent.empty() ? extent : piece_extent) + "\">\n    <PointData" +
                    (scalars.empty() ? "" : " Scalars=\"" + scalars + "\"") + ">\n";
    for (const std::string& a : arrays) s += "      " + a + "\n";
    s += "    </PointData>\n    <CellData>\n    </CellData>\n  </Piece>\n  </ImageData>\n";
    if (!appended_encoding.empty()) s += "  <AppendedData encoding=\"" + appended_encoding + "\">\n   _" + appended + "\n  </AppendedData>\n";
    return s + "</VTKFile>\n";
  }
};

// VTK's binary layouts: [nbytes] data, or [nblocks bsize last csize...] blocks.
Bytes vtk_word(uint64_t v, bool u64, bool big) {
  Bytes b;
  if (u64) put<uint64_t>(b, 0, v, big);
  else put<uint32_t>(b, 0, uint32_t(v), big);
  return b;
}
void append(Bytes& a, const Bytes& b) { a.insert(a.end(), b.begin(), b.end()); }

struct VtkBinary {
  Bytes header, body;
};
VtkBinary vtk_binary(const Bytes& data, bool compressed, bool u64, bool big, size_t block = 10) {
  VtkBinary r;
  if (!compressed) {
    r.header = vtk_word(data.size(), u64, big);
    r.body = data;
    return r;
  }
  const size_t nblocks = (data.size() + block - 1) / block;
  std::vector<Bytes> blocks;
  for (size_t i = 0; i < nblocks; ++i) {
    const size_t n = std::min(block, data.size() - i * block);
    blocks.push_back(zlib(Bytes(data.begin() + long(i * block), data.begin() + long(i * block + n))));
  }
  append(r.header, vtk_word(nblocks, u64, big));
  append(r.header, vtk_word(block, u64, big));
  append(r.header, vtk_word(data.size() % block, u64, big));
  for (const Bytes& b : blocks) append(r.header, vtk_word(b.size(), u64, big));
  for (const Bytes& b : blocks) append(r.body, b);
  return r;
}

TEST_F(VolumeReaders, VtiBinaryAllTypes) {
  int n = 0;
  for (bool compressed : {false, true}) {
    for (bool u64 : {false, true}) {
      for (bool big : {false, true}) {
        for (VoxelType t : kAllTypes) {
          const Bytes data = pattern_bytes(t, 24, big);
          const VtkBinary b = vtk_binary(data, compressed, u64, big);
          Vti v;
          v.byte_order = big ? "BigEndian" : "LittleEndian";
          v.header_type = u64 ? "UInt64" : "UInt32";
          if (compressed) v.compressor = "vtkZLibDataCompressor";
          v.scalars = "values";
          // VTK encodes the header on its own for compressed data; both ways must work.
          Bytes all = b.header;
          append(all, b.body);
          const std::string payload = (compressed || n % 2) ? base64(b.header) + base64(b.body) : base64(all);
          v.arrays = {"<DataArray type=\"Float32\" Name=\"other\" format=\"ascii\">1 2 3</DataArray>",
                      "<DataArray type=\"" + vtk_type_name(t) + "\" Name=\"values\" format=\"binary\">\n        " +
                          payload + "\n      </DataArray>"};
          const std::string name = "v" + std::to_string(n++) + "_" + isc::voxel_type_name(t) + ".vti";
          SCOPED_TRACE(name);
          const Volume vol = isc::read_volume(write(name, v.text()));
          EXPECT_EQ(vol.format, "vti");
          EXPECT_EQ(vol.dims, (std::array<uint32_t, 3>{4, 3, 2}));
          expect_pattern(vol, t, 24);
        }
      }
    }
  }
}

TEST_F(VolumeReaders, VtiInt64NarrowedWhenEveryValueFits) {
  // NumPy's default integer: Int64 / UInt64 arrays become int32 / uint32, binary (both byte
  // orders, compressed or not) and ASCII.
  for (bool is_unsigned : {false, true}) {
    std::vector<int64_t> values(24);
    for (size_t i = 0; i < 24; ++i) values[i] = is_unsigned ? int64_t(i) * 150000000 : int64_t(i) * 90000000 - 1000000000;
    for (bool big : {false, true}) {
      for (bool compressed : {false, true}) {
        Bytes data;
        for (int64_t x : values) {
          Bytes b = vtk_word(uint64_t(x), true, big);
          append(data, b);
        }
        const VtkBinary bin = vtk_binary(data, compressed, false, big);
        Vti v;
        v.byte_order = big ? "BigEndian" : "LittleEndian";
        if (compressed) v.compressor = "vtkZLibDataCompressor";
        v.arrays = {std::string("<DataArray type=\"") + (is_unsigned ? "UInt64" : "Int64") +
                    "\" Name=\"labels\" format=\"binary\">" + base64(bin.header) + base64(bin.body) + "</DataArray>"};
        const std::string name = std::string("i64_") + (is_unsigned ? "u" : "s") + (big ? "_be" : "_le") +
                                 (compressed ? "_z" : "") + ".vti";
        SCOPED_TRACE(name);
        const Volume vol = isc::read_volume(write(name, v.text()));
        EXPECT_EQ(vol.type, is_unsigned ? VoxelType::U32 : VoxelType::I32);
        EXPECT_EQ(vol.data.size(), 24u * 4);
        for (size_t i = 0; i < 24; ++i) EXPECT_EQ(vol.value(i), double(values[i])) << i;
      }
    }
    std::string text;
    for (int64_t x : values) text += std::to_string(x) + " ";
    Vti a;
    a.arrays = {std::string("<DataArray type=\"") + (is_unsigned ? "UInt64" : "Int64") + "\" Name=\"l\" format=\"ascii\">" +
                text + "</DataArray>"};
    const Volume vol = isc::read_volume(write(is_unsigned ? "u64_ascii.vti" : "i64_ascii.vti", a.text()));
    EXPECT_EQ(vol.type, is_unsigned ? VoxelType::U32 : VoxelType::I32);
    for (size_t i = 0; i < 24; ++i) EXPECT_EQ(vol.value(i), double(values[i])) << i;
  }
  // A value beyond 32 bits is an error naming it.
  Bytes data;
  for (int i = 0; i < 24; ++i) append(data, vtk_word(i == 5 ? (uint64_t(1) << 33) : uint64_t(i), true, false));
  const VtkBinary bin = vtk_binary(data, false, false, false);
  Vti v;
  v.arrays = {"<DataArray type=\"Int64\" Name=\"big\" format=\"binary\">" + base64(bin.header) + base64(bin.body) +
              "</DataArray>"};
  EXPECT_VOLUME_ERROR(write("i64_big.vti", v.text()), ErrorCode::VolumeData, "i64_big.vti", "value 6 = 8589934592",
                      "does not fit in int32");
  Vti a;
  a.arrays = {"<DataArray type=\"UInt64\" Name=\"l\" format=\"ascii\">1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 "
              "21 22 23 4294967296</DataArray>"};
  EXPECT_VOLUME_ERROR(write("u64_big.vti", a.text()), ErrorCode::VolumeData, "u64_big.vti", "'4294967296'", "u32");
}

TEST_F(VolumeReaders, VtiAscii) {
  for (VoxelType t : kAllTypes) {
    std::ostringstream os;
    os.precision(17);
    for (size_t i = 0; i < 24; ++i) os << pattern(t, i) << (i % 7 == 6 ? "\n" : " ");
    Vti v;
    v.arrays = {"<DataArray type=\"" + vtk_type_name(t) + "\" Name=\"a\" NumberOfComponents=\"1\" format=\"ascii\">\n" +
                os.str() + "</DataArray>"};
    const std::string name = std::string("ascii_") + isc::voxel_type_name(t) + ".vti";
    SCOPED_TRACE(name);
    const Volume vol = isc::read_volume(write(name, v.text()));
    if (t == VoxelType::F32) {
      for (size_t i = 0; i < 24; ++i) EXPECT_EQ(vol.value(i), double(float(pattern(t, i))));
    } else {
      expect_pattern(vol, t, 24);
    }
  }
}

TEST_F(VolumeReaders, VtiAppended) {
  for (bool compressed : {false, true}) {
    // Raw appended: the wanted array is second, at a non-zero offset.
    const Bytes first = pattern_bytes(VoxelType::U8, 24, false);
    const Bytes data = pattern_bytes(VoxelType::I32, 24, false);
    const VtkBinary a = vtk_binary(first, compressed, true, false);
    const VtkBinary b = vtk_binary(data, compressed, true, false, 32);
    Bytes blob = a.header;
    append(blob, a.body);
    const size_t off = blob.size();
    append(blob, b.header);
    append(blob, b.body);
    Vti v;
    v.header_type = "UInt64";
    if (compressed) v.compressor = "vtkZLibDataCompressor";
    v.scalars = "second";
    v.arrays = {"<DataArray type=\"UInt8\" Name=\"first\" format=\"appended\" offset=\"0\"/>",
                "<DataArray type=\"Int32\" Name=\"second\" format=\"appended\" offset=\"" + std::to_string(off) + "\"/>"};
    v.appended_encoding = "raw";
    v.appended = std::string(blob.begin(), blob.end());
    Volume vol = isc::read_volume(write(compressed ? "app_raw_z.vti" : "app_raw.vti", v.text()));
    expect_pattern(vol, VoxelType::I32, 24);
    // Base64 appended: offsets count encoded characters.
    std::string enc;
    size_t off64 = 0;
    if (compressed) {
      enc = base64(a.header) + base64(a.body);
      off64 = enc.size();
      enc += base64(b.header) + base64(b.body);
    } else {
      Bytes fa = a.header;
      append(fa, a.body);
      Bytes fb = b.header;
      append(fb, b.body);
      enc = base64(fa);
      off64 = enc.size();
      enc += base64(fb);
    }
    v.arrays[1] = "<DataArray type=\"Int32\" Name=\"second\" format=\"appended\" offset=\"" + std::to_string(off64) + "\"/>";
    v.appended_encoding = "base64";
    v.appended = enc;
    vol = isc::read_volume(write(compressed ? "app_b64_z.vti" : "app_b64.vti", v.text()));
    expect_pattern(vol, VoxelType::I32, 24);
  }
}

TEST_F(VolumeReaders, VtiGeometry) {
  Vti v;
  v.extent = "2 5 -1 1 10 11";
  v.image_extra = "Origin=\"1 2 3\" Spacing=\"0.5 2 4\" Direction=\"0 -1 0 1 0 0 0 0 1\"";
  const Bytes data = pattern_bytes(VoxelType::F64, 24, false);
  Bytes all = vtk_word(data.size(), false, false);
  append(all, data);
  v.arrays = {"<DataArray type='Float64' Name='d' format='binary'>" + base64(all) + "</DataArray>"};
  const Volume vol = isc::read_volume(write("geom.vti", v.text()));
  expect_pattern(vol, VoxelType::F64, 24);
  // world = Origin + Direction * (Spacing .* (ijk + extent start)).
  const double m[3][4] = {{0, -2, 0, 1 - 2 * -1.0}, {0.5, 0, 0, 2 + 0.5 * 2}, {0, 0, 4, 3 + 4 * 10}};
  expect_affine(vol.affine, m);
}

TEST_F(VolumeReaders, VtiErrors) {
  const Bytes data = pattern_bytes(VoxelType::I16, 24, false);
  Bytes all = vtk_word(data.size(), false, false);
  append(all, data);
  const std::string good_array = "<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(all) + "</DataArray>";
  auto with = [&](const std::function<void(Vti&)>& edit) {
    Vti v;
    v.arrays = {good_array};
    edit(v);
    return v.text();
  };
  EXPECT_VOLUME_ERROR(write("notvtk.vti", "<?xml version=\"1.0\"?><foo/>"), ErrorCode::VolumeFormat, "notvtk.vti",
                      "VTKFile");
  {
    std::string s = with([](Vti&) {});
    s.replace(s.find("type=\"ImageData\""), 16, "type=\"PolyData\"");
    EXPECT_VOLUME_ERROR(write("poly.vti", s), ErrorCode::VolumeHeader, "poly.vti", "'type'", "PolyData");
  }
  EXPECT_VOLUME_ERROR(write("bo.vti", with([](Vti& v) { v.byte_order = "Middle"; })), ErrorCode::VolumeHeader,
                      "bo.vti", "'byte_order'");
  EXPECT_VOLUME_ERROR(write("ht.vti", with([](Vti& v) { v.header_type = "UInt16"; })), ErrorCode::VolumeHeader,
                      "ht.vti", "'header_type'");
  EXPECT_VOLUME_ERROR(write("lz4.vti", with([](Vti& v) { v.compressor = "vtkLZ4DataCompressor"; })),
                      ErrorCode::VolumeHeader, "lz4.vti", "'compressor'");
  EXPECT_VOLUME_ERROR(write("ext.vti", with([](Vti& v) { v.extent = "0 3 0 2"; })), ErrorCode::VolumeHeader,
                      "ext.vti", "'WholeExtent'");
  EXPECT_VOLUME_ERROR(write("ext0.vti", with([](Vti& v) { v.extent = "0 3 2 1 0 1"; v.piece_extent = v.extent; })),
                      ErrorCode::VolumeHeader, "ext0.vti", "'WholeExtent'");
  EXPECT_VOLUME_ERROR(write("extbig.vti", with([](Vti& v) { v.extent = "0 40000 0 2 0 1"; v.piece_extent = v.extent; })),
                      ErrorCode::VolumeHeader, "extbig.vti", "'WholeExtent'", "32768");
  EXPECT_VOLUME_ERROR(write("piece.vti", with([](Vti& v) { v.piece_extent = "0 1 0 2 0 1"; })),
                      ErrorCode::VolumeHeader, "piece.vti", "'Extent'");
  EXPECT_VOLUME_ERROR(write("spacing.vti", with([](Vti& v) { v.image_extra = "Spacing=\"1 1\""; })),
                      ErrorCode::VolumeHeader, "spacing.vti", "'Spacing'");
  EXPECT_VOLUME_ERROR(write("sing.vti", with([](Vti& v) { v.image_extra = "Spacing=\"1 0 1\""; })),
                      ErrorCode::VolumeHeader, "sing.vti", "'Spacing'", "singular");
  EXPECT_VOLUME_ERROR(write("noarr.vti", with([](Vti& v) { v.arrays.clear(); })), ErrorCode::VolumeHeader,
                      "noarr.vti", "DataArray");
  EXPECT_VOLUME_ERROR(write("scal.vti", with([](Vti& v) { v.scalars = "nope"; })), ErrorCode::VolumeHeader,
                      "scal.vti", "'Scalars'", "nope");
  EXPECT_VOLUME_ERROR(write("i128.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int128\" Name=\"s\" format=\"ascii\">1</DataArray>"}; })),
                      ErrorCode::VolumeHeader, "i128.vti", "'type'", "Int128", "Int64, UInt64 whose values fit in 32 bits");
  EXPECT_VOLUME_ERROR(write("comp.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" NumberOfComponents=\"3\" format=\"binary\">AAAA</DataArray>"}; })),
                      ErrorCode::VolumeHeader, "comp.vti", "'NumberOfComponents'");
  EXPECT_VOLUME_ERROR(write("fmt.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"hex\">AAAA</DataArray>"}; })),
                      ErrorCode::VolumeHeader, "fmt.vti", "'format'");
  EXPECT_VOLUME_ERROR(write("b64.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">AAAA*AAA</DataArray>"}; })),
                      ErrorCode::VolumeData, "b64.vti", "base64", "'*'");
  {
    Bytes wrong = vtk_word(data.size() + 2, false, false);
    append(wrong, data);
    EXPECT_VOLUME_ERROR(write("nbytes.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(wrong) + "</DataArray>"}; })),
                        ErrorCode::VolumeData, "nbytes.vti", "50", "48");
    const Bytes cut(all.begin(), all.end() - 4);
    EXPECT_VOLUME_ERROR(write("cut.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(cut) + "</DataArray>"}; })),
                        ErrorCode::VolumeData, "cut.vti", "truncated");
  }
  {
    // Compressed: a corrupt block, and blocks missing.
    VtkBinary b = vtk_binary(data, true, false, false);
    Bytes body = b.body;
    for (size_t i = 3; i < body.size(); i += 5) body[i] ^= 0x3C;
    EXPECT_VOLUME_ERROR(write("badblock.vti", with([&](Vti& v) {
                          v.compressor = "vtkZLibDataCompressor";
                          v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(b.header) + base64(body) + "</DataArray>"};
                        })),
                        ErrorCode::VolumeData, "badblock.vti", "block");
    EXPECT_VOLUME_ERROR(write("noblocks.vti", with([&](Vti& v) {
                          v.compressor = "vtkZLibDataCompressor";
                          v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(b.header) + "</DataArray>"};
                        })),
                        ErrorCode::VolumeData, "noblocks.vti", "truncated");
    Bytes hdr = b.header;
    put<uint32_t>(hdr, 0, 1000000, false);  // absurd block count
    EXPECT_VOLUME_ERROR(write("nblocks.vti", with([&](Vti& v) {
                          v.compressor = "vtkZLibDataCompressor";
                          v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(hdr) + base64(b.body) + "</DataArray>"};
                        })),
                        ErrorCode::VolumeData, "nblocks.vti", "blocks");
  }
  EXPECT_VOLUME_ERROR(write("asciicount.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"ascii\">1 2 3</DataArray>"}; })),
                      ErrorCode::VolumeData, "asciicount.vti", "3 values", "24");
  {
    std::string vals;
    for (int i = 0; i < 23; ++i) vals += "1 ";
    vals += "70000";
    EXPECT_VOLUME_ERROR(write("asciirange.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"ascii\">" + vals + "</DataArray>"}; })),
                        ErrorCode::VolumeData, "asciirange.vti", "'70000'");
  }
  EXPECT_VOLUME_ERROR(write("noapp.vti", with([&](Vti& v) { v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"appended\" offset=\"0\"/>"}; })),
                      ErrorCode::VolumeHeader, "noapp.vti", "AppendedData");
  EXPECT_VOLUME_ERROR(write("appoff.vti", with([&](Vti& v) {
                        v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"appended\" offset=\"99999\"/>"};
                        v.appended_encoding = "raw";
                        v.appended = std::string(all.begin(), all.end());
                      })),
                      ErrorCode::VolumeData, "appoff.vti", "'offset'");
  EXPECT_VOLUME_ERROR(write("appenc.vti", with([&](Vti& v) {
                        v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"appended\" offset=\"0\"/>"};
                        v.appended_encoding = "hex";
                        v.appended = "00";
                      })),
                      ErrorCode::VolumeHeader, "appenc.vti", "'encoding'");
  {
    std::string s = with([](Vti&) {});
    const size_t p = s.find("  </ImageData>");
    s.insert(p, "  <Piece Extent=\"0 3 0 2 0 1\"></Piece>\n");
    EXPECT_VOLUME_ERROR(write("pieces.vti", s), ErrorCode::VolumeHeader, "pieces.vti", "Piece");
  }
  EXPECT_VOLUME_ERROR(write("xml.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 1 0 1\"></Piece>"),
                      ErrorCode::VolumeHeader, "xml.vti", "malformed XML");
  EXPECT_VOLUME_ERROR(write("xml2.vti", "<VTKFile type=\"ImageData\" byte_order=LittleEndian>"),
                      ErrorCode::VolumeHeader, "xml2.vti", "'byte_order'");
}

// ================================================================ MRC2014 / CCP4

// A map header and its data; the fields are those of MRC2014 (word n at byte 4 (n - 1)).
struct Mrc {
  int32_t n[3] = {4, 3, 2}, mode = 2, start[3] = {0, 0, 0}, m[3] = {4, 3, 2};
  float cella[3] = {6, 4.5f, 5}, cellb[3] = {90, 90, 90};
  int32_t mapcrs[3] = {1, 2, 3}, nsymbt = 0;
  float origin[3] = {0, 0, 0};
  uint8_t machst[4] = {0x44, 0x44, 0, 0};
  std::string map = "MAP ";
  std::vector<std::string> labels = {"test map"};
  int32_t imod_stamp = 0, imod_flags = 0;
  bool big = false;

  Bytes header() const {
    Bytes b(1024, 0);
    for (int a = 0; a < 3; ++a) {
      put<int32_t>(b, size_t(4 * a), n[a], big);
      put<int32_t>(b, size_t(16 + 4 * a), start[a], big);
      put<int32_t>(b, size_t(28 + 4 * a), m[a], big);
      put<float>(b, size_t(40 + 4 * a), cella[a], big);
      put<float>(b, size_t(52 + 4 * a), cellb[a], big);
      put<int32_t>(b, size_t(64 + 4 * a), mapcrs[a], big);
      put<float>(b, size_t(196 + 4 * a), origin[a], big);
    }
    put<int32_t>(b, 12, mode, big);
    put<int32_t>(b, 92, nsymbt, big);
    put<int32_t>(b, 152, imod_stamp, big);
    put<int32_t>(b, 156, imod_flags, big);
    std::memcpy(b.data() + 208, map.data(), std::min<size_t>(4, map.size()));
    std::memcpy(b.data() + 212, machst, 4);
    put<int32_t>(b, 220, int32_t(labels.size()), big);
    for (size_t l = 0; l < labels.size() && l < 10; ++l) std::memcpy(b.data() + 224 + 80 * l, labels[l].data(), labels[l].size());
    return b;
  }
  // Header, NSYMBT bytes of extended header (a pattern) and the voxels.
  Bytes file(const Bytes& voxels) const {
    Bytes b = header();
    for (int32_t i = 0; i < nsymbt; ++i) b.push_back(uint8_t(i * 7 + 1));
    b.insert(b.end(), voxels.begin(), voxels.end());
    return b;
  }
  static Mrc big_endian() {
    Mrc r;
    r.big = true;
    r.machst[0] = r.machst[1] = 0x11;
    return r;
  }
};

TEST_F(VolumeReaders, MrcAllModesBothByteOrders) {
  const std::pair<int32_t, VoxelType> modes[] = {
      {0, VoxelType::I8}, {1, VoxelType::I16}, {2, VoxelType::F32}, {6, VoxelType::U16}};
  for (bool big : {false, true}) {
    for (const auto& [mode, type] : modes) {
      SCOPED_TRACE("mode " + std::to_string(mode) + (big ? " big-endian" : " little-endian"));
      Mrc h = big ? Mrc::big_endian() : Mrc();
      h.mode = mode;
      h.labels = {"  first label ", "", "second"};
      const Volume v = isc::read_volume(write("m.mrc", h.file(pattern_bytes(type, 24, big))));
      EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
      expect_pattern(v, type, 24);
      EXPECT_EQ(v.format, "mrc");
      EXPECT_EQ(v.units, "angstrom");
      EXPECT_EQ(v.description, "first label; second");
      // Voxel size CELLA / M along X, Y, Z: 1.5, 1.5, 2.5.
      const double want[3][4] = {{1.5, 0, 0, 0}, {0, 1.5, 0, 0}, {0, 0, 2.5, 0}};
      expect_affine(v.affine, want, 0);
    }
  }
}

TEST_F(VolumeReaders, MrcFloat16IsWidenedExactly) {
  // binary16: 0, 1, -2, 0.5, 65504 (largest), 2^-24 (least subnormal), 2^-14
  // (least normal), 3 * 2^-24, +inf, -0, 1 + 2^-10, -65504.
  const uint16_t halves[12] = {0x0000, 0x3C00, 0xC000, 0x3800, 0x7BFF, 0x0001,
                               0x0400, 0x0003, 0x7C00, 0x8000, 0x3C01, 0xFBFF};
  const double want[12] = {0, 1, -2, 0.5, 65504, std::ldexp(1.0, -24), std::ldexp(1.0, -14), 3 * std::ldexp(1.0, -24),
                           std::numeric_limits<double>::infinity(), 0, 1 + std::ldexp(1.0, -10), -65504};
  for (bool big : {false, true}) {
    Mrc h = big ? Mrc::big_endian() : Mrc();
    h.mode = 12;
    h.n[0] = 3, h.n[1] = 2, h.n[2] = 2;
    Bytes data;
    for (uint16_t x : halves) {
      const size_t at = data.size();
      data.resize(at + 2);
      put<uint16_t>(data, at, x, big);
    }
    const Volume v = isc::read_volume(write("half.mrc", h.file(data)));
    ASSERT_EQ(v.type, VoxelType::F32);
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(v.value(i), want[i]) << "voxel " << i;
    EXPECT_TRUE(std::signbit(v.value(9)));
  }
  // A NaN stays a NaN.
  Mrc h;
  h.mode = 12;
  h.n[0] = 1, h.n[1] = 1, h.n[2] = 2;
  Bytes data(4, 0);
  put<uint16_t>(data, 0, 0x7E00, false);
  put<uint16_t>(data, 2, 0x3C00, false);
  const Volume v = isc::read_volume(write("nan.mrc", h.file(data)));
  EXPECT_TRUE(std::isnan(v.value(0)));
  EXPECT_EQ(v.value(1), 1.0);
}

TEST_F(VolumeReaders, MrcImodBytesAreUnsignedUnlessFlagged) {
  Mrc h;
  h.mode = 0;
  const Bytes data = pattern_bytes(VoxelType::U8, 24, false);  // values up to 250
  h.imod_stamp = 1146047817;
  h.imod_flags = 0;  // IMOD, bit 0 clear: unsigned
  expect_pattern(isc::read_volume(write("imod.mrc", h.file(data))), VoxelType::U8, 24);
  h.imod_flags = 1;  // IMOD, bit 0 set: signed
  const Volume s = isc::read_volume(write("imod_signed.mrc", h.file(data)));
  EXPECT_EQ(s.type, VoxelType::I8);
  h.imod_stamp = 0;  // not IMOD: MRC2014's signed bytes
  EXPECT_EQ(isc::read_volume(write("plain.mrc", h.file(data))).type, VoxelType::I8);
}

TEST_F(VolumeReaders, MrcGeometry) {
  const Bytes data = pattern_bytes(VoxelType::F32, 24, false);
  {
    // Columns along Z, rows along X, sections along Y; starts in grid
    // intervals along those axes. M is per X, Y, Z.
    Mrc h;
    h.mapcrs[0] = 3, h.mapcrs[1] = 1, h.mapcrs[2] = 2;
    h.m[0] = 6, h.m[1] = 4, h.m[2] = 10;      // X, Y, Z intervals
    h.cella[0] = 3, h.cella[1] = 2, h.cella[2] = 5;  // voxel 0.5, 0.5, 0.5
    h.start[0] = 2, h.start[1] = -3, h.start[2] = 7;  // first column (Z), row (X), section (Y)
    const Volume v = isc::read_volume(write("perm.ccp4", h.file(data)));
    const double want[3][4] = {{0, 0.5, 0, -1.5}, {0, 0, 0.5, 3.5}, {0.5, 0, 0, 1.0}};
    expect_affine(v.affine, want, 1e-12);
    EXPECT_DOUBLE_EQ(v.affine.determinant(), 0.125);  // an even permutation of the axes: right-handed
  }
  {
    // ORIGIN, when set, places the first voxel and the starts are not used.
    Mrc h;
    h.start[0] = 100;
    h.origin[0] = -10, h.origin[1] = 20.5f, h.origin[2] = 3;
    const Volume v = isc::read_volume(write("origin.mrc", h.file(data)));
    const double want[3][4] = {{1.5, 0, 0, -10}, {0, 1.5, 0, 20.5}, {0, 0, 2.5, 3}};
    expect_affine(v.affine, want, 0);
  }
  {
    // A skewed cell: the affine's axes have the cell's lengths / M and angles.
    Mrc h;
    h.cella[0] = 8, h.cella[1] = 6, h.cella[2] = 4;
    h.cellb[0] = 75, h.cellb[1] = 100, h.cellb[2] = 115;
    h.start[0] = 1, h.start[1] = 2, h.start[2] = 3;
    const Volume v = isc::read_volume(write("skew.map", h.file(data)));
    double col[3][3];
    for (int t = 0; t < 3; ++t)
      for (int r = 0; r < 3; ++r) col[t][r] = v.affine.m[r][t];
    const auto dot = [&](int a, int b) { return col[a][0] * col[b][0] + col[a][1] * col[b][1] + col[a][2] * col[b][2]; };
    const double len[3] = {std::sqrt(dot(0, 0)), std::sqrt(dot(1, 1)), std::sqrt(dot(2, 2))};
    EXPECT_NEAR(len[0], 8.0 / 4, 1e-12);
    EXPECT_NEAR(len[1], 6.0 / 3, 1e-12);
    EXPECT_NEAR(len[2], 4.0 / 2, 1e-12);
    const double deg = 180 / std::acos(-1.0);
    EXPECT_NEAR(std::acos(dot(1, 2) / (len[1] * len[2])) * deg, 75, 1e-9);   // alpha: b, c
    EXPECT_NEAR(std::acos(dot(0, 2) / (len[0] * len[2])) * deg, 100, 1e-9);  // beta: a, c
    EXPECT_NEAR(std::acos(dot(0, 1) / (len[0] * len[1])) * deg, 115, 1e-9);  // gamma: a, b
    EXPECT_EQ(col[0][1], 0.0);  // a along x, b in the xy plane
    EXPECT_EQ(col[0][2], 0.0);
    EXPECT_EQ(col[1][2], 0.0);
    // The first voxel: start (1, 2, 3) grid intervals = 1 a + 2 b + 3 c in voxel steps.
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(v.affine.m[r][3], col[0][r] + 2 * col[1][r] + 3 * col[2][r], 1e-12);
  }
  {
    // Unset fields: MAPC, MAPR, MAPS all 0 (X, Y, Z), CELLB all 0 (90
    // degrees), M of 0 (the map's own size), CELLA of 0 (one unit per grid
    // interval, no units).
    Mrc h;
    h.mapcrs[0] = h.mapcrs[1] = h.mapcrs[2] = 0;
    h.cellb[0] = h.cellb[1] = h.cellb[2] = 0;
    h.m[1] = 0;
    h.cella[1] = 9;
    Volume v = isc::read_volume(write("unset.mrc", h.file(data)));
    const double want[3][4] = {{1.5, 0, 0, 0}, {0, 3, 0, 0}, {0, 0, 2.5, 0}};
    expect_affine(v.affine, want, 0);
    EXPECT_EQ(v.units, "angstrom");
    h.cella[2] = 0;
    h.start[0] = -2;
    v = isc::read_volume(write("nocell.mrc", h.file(data)));
    const double unit[3][4] = {{1, 0, 0, -2}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    expect_affine(v.affine, unit, 0);
    EXPECT_EQ(v.units, "");
  }
}

TEST_F(VolumeReaders, MrcByteOrderWithoutAUsableStamp) {
  // Big-endian data with no stamp, or with a little-endian stamp: MODE and
  // the sizes fit only big-endian.
  for (uint8_t stamp : {uint8_t(0), uint8_t(0x44)}) {
    Mrc h = Mrc::big_endian();
    h.machst[0] = h.machst[1] = stamp;
    h.mode = 1;
    expect_pattern(isc::read_volume(write("be.mrc", h.file(pattern_bytes(VoxelType::I16, 24, true)))), VoxelType::I16, 24);
  }
  // Little-endian data with a big-endian stamp.
  Mrc h;
  h.machst[0] = h.machst[1] = 0x11;
  h.mode = 6;
  expect_pattern(isc::read_volume(write("le.mrc", h.file(pattern_bytes(VoxelType::U16, 24, false)))), VoxelType::U16, 24);
}

TEST_F(VolumeReaders, MrcExtendedHeaderGzipAndDispatch) {
  Mrc h;
  h.nsymbt = 160;
  const Bytes file = h.file(pattern_bytes(VoxelType::F32, 24, false));
  expect_pattern(isc::read_volume(write("ext.mrc", file)), VoxelType::F32, 24);
  expect_pattern(isc::read_volume(write("ext.map.gz", gzip(file))), VoxelType::F32, 24);
  for (const char* name : {"a.mrcs", "a.ccp4", "a.rec", "A.MRC", "a.ccp4.gz"}) {
    SCOPED_TRACE(name);
    const std::string n = name;
    const Volume v = isc::read_volume(write(n, n.size() > 3 && n.substr(n.size() - 3) == ".gz" ? gzip(file) : file));
    EXPECT_EQ(v.format, "mrc");
  }
  // Another extension: recognised by "MAP " at byte 208.
  EXPECT_EQ(isc::read_volume(write("density.bin", file)).format, "mrc");
}

TEST_F(VolumeReaders, MrcErrors) {
  const Mrc good;
  const Bytes data = pattern_bytes(VoxelType::F32, 24, false);
  EXPECT_VOLUME_ERROR(write("short.mrc", Bytes(1000, 0)), ErrorCode::VolumeFormat, "short.mrc", "1000 bytes",
                      "1024-byte");
  {
    Mrc h = good;
    h.n[1] = 0;
    EXPECT_VOLUME_ERROR(write("ny.mrc", h.file({})), ErrorCode::VolumeHeader, "ny.mrc", "NY (byte 4) = 0",
                        "not positive in either byte order");
    h.map = "XXXX";
    EXPECT_VOLUME_ERROR(write("nomap.mrc", h.file({})), ErrorCode::VolumeHeader, "nomap.mrc", "no 'MAP ' at byte 208");
    h = good;
    h.n[0] = 40000;
    EXPECT_VOLUME_ERROR(write("big.mrc", h.file({})), ErrorCode::VolumeHeader, "big.mrc", "NX, NY, NZ");
  }
  {
    Mrc h = good;
    h.mode = 3;
    EXPECT_VOLUME_ERROR(write("cplx.mrc", h.file(data)), ErrorCode::VolumeHeader, "cplx.mrc", "MODE (byte 12) = 3",
                        "complex");
    h.mode = 4;
    EXPECT_VOLUME_ERROR(write("cplx4.mrc", h.file(data)), ErrorCode::VolumeHeader, "cplx4.mrc", "complex");
    h.mode = 101;
    EXPECT_VOLUME_ERROR(write("4bit.mrc", h.file(data)), ErrorCode::VolumeHeader, "4bit.mrc", "4-bit");
    h.mode = 7;
    EXPECT_VOLUME_ERROR(write("mode7.mrc", h.file(data)), ErrorCode::VolumeHeader, "mode7.mrc", "MODE (byte 12) = 7",
                        "not an MRC2014 mode");
  }
  {
    Mrc h = good;
    h.mapcrs[1] = 1;
    EXPECT_VOLUME_ERROR(write("mapr.mrc", h.file(data)), ErrorCode::VolumeHeader, "mapr.mrc", "MAPR (byte 68) = 1",
                        "permutation");
    h.mapcrs[1] = 2, h.mapcrs[2] = 4;
    EXPECT_VOLUME_ERROR(write("maps.mrc", h.file(data)), ErrorCode::VolumeHeader, "maps.mrc", "MAPS (byte 72) = 4");
  }
  {
    Mrc h = good;
    h.cella[1] = -1;
    EXPECT_VOLUME_ERROR(write("cella.mrc", h.file(data)), ErrorCode::VolumeHeader, "cella.mrc", "CELLA.Y (byte 44)");
    h.cella[1] = std::numeric_limits<float>::infinity();
    EXPECT_VOLUME_ERROR(write("cellinf.mrc", h.file(data)), ErrorCode::VolumeHeader, "cellinf.mrc", "CELLA.Y");
    h = good;
    h.cellb[0] = 0;
    EXPECT_VOLUME_ERROR(write("alpha.mrc", h.file(data)), ErrorCode::VolumeHeader, "alpha.mrc", "CELLB.alpha (byte 52)",
                        "(0, 180)");
    h.cellb[0] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_VOLUME_ERROR(write("alphanan.mrc", h.file(data)), ErrorCode::VolumeHeader, "alphanan.mrc", "CELLB.alpha",
                        "not finite");
    h.cellb[0] = h.cellb[1] = h.cellb[2] = 120;  // flat: zero volume
    EXPECT_VOLUME_ERROR(write("flat.mrc", h.file(data)), ErrorCode::VolumeHeader, "flat.mrc", "CELLB",
                        "positive volume");
  }
  {
    Mrc h = good;
    h.origin[2] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_VOLUME_ERROR(write("orig.mrc", h.file(data)), ErrorCode::VolumeHeader, "orig.mrc", "ORIGIN.Z (byte 204)");
  }
  {
    Mrc h = good;
    h.nsymbt = -4;
    EXPECT_VOLUME_ERROR(write("nsym.mrc", h.header()), ErrorCode::VolumeHeader, "nsym.mrc", "NSYMBT (byte 92) = -4");
    h.nsymbt = 0;
    Bytes cut = h.file(data);
    cut.resize(cut.size() - 1);
    EXPECT_VOLUME_ERROR(write("cut.mrc", cut), ErrorCode::VolumeData, "cut.mrc", "truncated", "1119 bytes",
                        "96 bytes of voxel data");
    h.nsymbt = 100000;  // the extended header runs past the end
    EXPECT_VOLUME_ERROR(write("ext.mrc", h.header()), ErrorCode::VolumeData, "ext.mrc", "NSYMBT = 100000");
  }
  {
    Bytes full = good.file(data);
    Bytes gz = gzip(Bytes(full.begin(), full.end() - 8));
    EXPECT_VOLUME_ERROR(write("cut.mrc.gz", gz), ErrorCode::VolumeData, "cut.mrc.gz", "gzip data is truncated");
    EXPECT_VOLUME_ERROR(write("head.mrc.gz", gzip(Bytes(full.begin(), full.begin() + 600))), ErrorCode::VolumeHeader,
                        "head.mrc.gz", "inside the 1024-byte MRC/CCP4 header");
    Mrc h = good;
    h.n[0] = h.n[1] = h.n[2] = 2000;  // 32 GB declared in a few bytes of gzip
    EXPECT_VOLUME_ERROR(write("bomb.mrc.gz", gzip(h.header())), ErrorCode::VolumeData, "bomb.mrc.gz",
                        "more than");
  }
}

// ================================================================ Gaussian cube

// A cube file: two comments, line 3, the axes, one atom line per entry of
// `atoms`, `extra` (the orbital line), then the values as given.
std::string cube_text(const std::string& line3, const std::string& axes, int atoms, const std::string& extra,
                      const std::string& values) {
  std::string s = "comment one\n  comment two  \n" + line3 + "\n" + axes;
  for (int a = 0; a < atoms; ++a) s += "    8    0.0  0.0  0.0  1.0\n";
  return s + extra + values;
}
const char* const kCubeAxes = "    2   0.5 0.0 0.0\n    3   0.0 1.0 0.0\n    4   0.1 0.0 2.0\n";

std::string cube_values(int count, int per_point = 1) {
  std::string v;
  for (int p = 0; p < count; ++p)
    for (int k = 0; k < per_point; ++k) v += std::to_string(p * 10 + k) + ((p % 5) == 4 ? "\n" : " ");
  return v + "\n";
}

TEST_F(VolumeReaders, CubeOrderUnitsAndValues) {
  // 2 x 3 x 4 points (axis 1 slowest, axis 3 fastest), bohr (positive N),
  // values broken across lines arbitrarily: value (i1, i2, i3) = 100 i1 + 10 i2 + i3.
  std::string v;
  for (int i1 = 0; i1 < 2; ++i1)
    for (int i2 = 0; i2 < 3; ++i2)
      for (int i3 = 0; i3 < 4; ++i3) v += std::to_string(100 * i1 + 10 * i2 + i3) + ((i3 % 3) == 2 ? "\r\n" : "  ");
  const Volume vol = isc::read_volume(write("order.cube", cube_text("    1   0.5  -1.0   2.0", kCubeAxes, 1, "", v)));
  EXPECT_EQ(vol.format, "cube");
  EXPECT_EQ(vol.units, "angstrom");
  ASSERT_EQ(vol.dims, (std::array<uint32_t, 3>{4, 3, 2}));  // i along axis 3, k along axis 1
  ASSERT_EQ(vol.type, VoxelType::F64);
  for (uint32_t k = 0; k < 2; ++k)
    for (uint32_t j = 0; j < 3; ++j)
      for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(vol.value(i + 4 * (j + 3 * k)), 100.0 * k + 10 * j + i);
  const double b = 0.529177210903;
  const double want[3][4] = {{0.1 * b, 0, 0.5 * b, 0.5 * b}, {0, 1.0 * b, 0, -1.0 * b}, {2.0 * b, 0, 0, 2.0 * b}};
  expect_affine(vol.affine, want, 1e-15);
  EXPECT_EQ(vol.description, "comment one; comment two");
  // The same file gzip-compressed, as .cub.gz.
  const std::string text = cube_text("    1   0.5  -1.0   2.0", kCubeAxes, 1, "", v);
  const Volume gz = isc::read_volume(write("order.cub.gz", gzip(Bytes(text.begin(), text.end()))));
  EXPECT_EQ(gz.data, vol.data);
}

TEST_F(VolumeReaders, CubeAngstromAxesOrbitalsAndNval) {
  // Negative N: that axis in angstroms; the origin follows axis 1.
  const std::string axes = "   -2   0.5 0.0 0.0\n    3   0.0 1.0 0.0\n   -4   0.0 0.0 0.25\n";
  const double b = 0.529177210903;
  const double want[3][4] = {{0, 0, 0.5, 0.5}, {0, 1.0 * b, 0, -1.0}, {0.25, 0, 0, 2.0}};
  // NATOMS < 0: the orbital line; two values per point, the first is read.
  const Volume mo = isc::read_volume(
      write("mo.cube", cube_text("   -2   0.5  -1.0   2.0", axes, 2, "    2   12   13\n", cube_values(24, 2))));
  expect_affine(mo.affine, want, 1e-15);
  for (size_t p = 0; p < 24; ++p) EXPECT_EQ(mo.value(p), double(10 * p));
  EXPECT_NE(mo.description.find("first of 2 values per point (orbital 12)"), std::string::npos) << mo.description;
  // NVAL on line 3: the same rule, without orbital numbers.
  const Volume nv =
      isc::read_volume(write("nval.cube", cube_text("    0   0.5  -1.0   2.0   3", axes, 0, "", cube_values(24, 3))));
  for (size_t p = 0; p < 24; ++p) EXPECT_EQ(nv.value(p), double(10 * p));
  EXPECT_NE(nv.description.find("first of 3 values per point"), std::string::npos) << nv.description;
}

TEST_F(VolumeReaders, CubeErrors) {
  const std::string l3 = "    1   0.5  -1.0   2.0";
  const std::string v = cube_values(24);
  EXPECT_VOLUME_ERROR(write("short.cube", "only one line\n"), ErrorCode::VolumeFormat, "short.cube", "comment lines");
  EXPECT_VOLUME_ERROR(write("line3.cube", cube_text("    1   0.5  -1.0", kCubeAxes, 1, "", v)),
                      ErrorCode::VolumeFormat, "line3.cube", "line 3", "NATOMS X0 Y0 Z0");
  EXPECT_VOLUME_ERROR(write("origin.cube", cube_text("    1   0.5  nan   2.0", kCubeAxes, 1, "", v)),
                      ErrorCode::VolumeHeader, "origin.cube", "line 3", "Y0", "finite");
  EXPECT_VOLUME_ERROR(write("nvalbad.cube", cube_text(l3 + "   0", kCubeAxes, 1, "", v)), ErrorCode::VolumeHeader,
                      "nvalbad.cube", "NVAL");
  EXPECT_VOLUME_ERROR(write("axis.cube", cube_text(l3, "    2   0.5 0.0\n    3 0 1 0\n    4 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeHeader, "axis.cube", "line 4", "axis 1", "'N X Y Z'");
  EXPECT_VOLUME_ERROR(write("axisnum.cube", cube_text(l3, "    2 0.5 0 0\n    3 0 one 0\n    4 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeHeader, "axisnum.cube", "line 5", "axis 2 step Y");
  EXPECT_VOLUME_ERROR(write("zero.cube", cube_text(l3, "    2 0.5 0 0\n    0 0 1 0\n    4 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeHeader, "zero.cube", "axis 2 has N = 0");
  EXPECT_VOLUME_ERROR(write("big.cube", cube_text(l3, "    2 0.5 0 0\n 40000 0 1 0\n    4 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeHeader, "big.cube", "N3, N2, N1");
  EXPECT_VOLUME_ERROR(write("atoms.cube", cube_text("    3   0.5  -1.0   2.0", kCubeAxes, 1, "", "")),
                      ErrorCode::VolumeHeader, "atoms.cube", "line 8", "after 1 of the 3 atom lines");
  EXPECT_VOLUME_ERROR(write("atomline.cube", cube_text(l3, kCubeAxes, 0, "    8 0.0 1.0 2.0\n", v)),
                      ErrorCode::VolumeHeader, "atomline.cube", "line 7", "atom 1", "'Z charge x y z'");
  EXPECT_VOLUME_ERROR(write("mos.cube", cube_text("   -1   0.5  -1.0   2.0", kCubeAxes, 1, "    2  12  x\n", v)),
                      ErrorCode::VolumeHeader, "mos.cube", "orbital number 2 of 2", "'x'");
  EXPECT_VOLUME_ERROR(write("few.cube", cube_text(l3, kCubeAxes, 1, "", cube_values(20))), ErrorCode::VolumeData,
                      "few.cube", "ends after 20 of the 24 values");
  EXPECT_VOLUME_ERROR(write("bad.cube", cube_text(l3, kCubeAxes, 1, "", "1 2 3\n4 five 6\n")), ErrorCode::VolumeData,
                      "bad.cube", "line 9", "value 5", "'five'");
  EXPECT_VOLUME_ERROR(write("extra.cube", cube_text(l3, kCubeAxes, 1, "", v + "99\n")), ErrorCode::VolumeData,
                      "extra.cube", "'99' follows the 24 values");
  EXPECT_VOLUME_ERROR(write("flat.cube", cube_text(l3, "    2 1 0 0\n    3 2 0 0\n    4 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeHeader, "flat.cube", "linearly dependent");
  // A header declaring more values than the text could hold: refused before allocating.
  EXPECT_VOLUME_ERROR(write("huge.cube", cube_text(l3, "  2000 1 0 0\n  2000 0 1 0\n  2000 0 0 1\n", 1, "", v)),
                      ErrorCode::VolumeData, "huge.cube", "8000000000 values", "bytes of text can hold");
}

// ================================================================ VTK legacy

// A legacy VTK file: the three lines, then `body` (DATASET ... and the data).
std::string vtk_file(const std::string& mode, const std::string& body) {
  return "# vtk DataFile Version 3.0\n  a title  \n" + mode + "\n" + body;
}

// value(i, j, k) = i + 10 j + 100 k on 4 x 3 x 2 points, as text.
std::string vtk_ascii_values() {
  std::string v;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) v += std::to_string(i + 10 * j + 100 * k) + (i == 3 ? "\n" : " ");
  return v;
}

// The same values as big-endian int16.
std::string vtk_binary_shorts() {
  std::string v;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const int x = i + 10 * j + 100 * k;
        v += char(x >> 8);
        v += char(x & 0xff);
      }
  return v;
}

void expect_vtk_values(const Volume& vol) {
  ASSERT_EQ(vol.dims, (std::array<uint32_t, 3>{4, 3, 2}));
  for (uint32_t k = 0; k < 2; ++k)
    for (uint32_t j = 0; j < 3; ++j)
      for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(vol.value(i + 4 * (j + 3 * k)), double(i + 10 * j + 100 * k));
}

const char* const kVtkGeometry = "DATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 2\nSPACING 0.5 2 -1.5\nORIGIN 1 -2 3.25\n";

TEST_F(VolumeReaders, VtkLegacyStructuredPoints) {
  const double want[3][4] = {{0.5, 0, 0, 1}, {0, 2, 0, -2}, {0, 0, -1.5, 3.25}};
  // ASCII, float scalars.
  const std::string ascii = vtk_file("ASCII", std::string(kVtkGeometry) +
                                                  "POINT_DATA 24\nSCALARS density float 1\nLOOKUP_TABLE default\n" +
                                                  vtk_ascii_values());
  const Volume a = isc::read_volume(write("a.vtk", ascii));
  EXPECT_EQ(a.format, "vtk");
  EXPECT_EQ(a.type, VoxelType::F32);
  expect_vtk_values(a);
  expect_affine(a.affine, want, 0);
  EXPECT_EQ(a.description, "a title; array 'density'");
  // BINARY big-endian int16; keywords in lower case, ORIGIN before the older ASPECT_RATIO.
  const std::string binary = vtk_file("BINARY",
                                      "dataset structured_points\norigin 1 -2 3.25\ndimensions 4 3 2\n"
                                      "aspect_ratio 0.5 2 -1.5\npoint_data 24\nscalars ct short\nlookup_table default\n" +
                                          vtk_binary_shorts() + "\n");
  const Volume b = isc::read_volume(write("b.vtk", binary));
  EXPECT_EQ(b.type, VoxelType::I16);
  expect_vtk_values(b);
  expect_affine(b.affine, want, 0);
  // The same bytes gzip-compressed (.vtk.gz), and recognised by content under another name.
  EXPECT_EQ(isc::read_volume(write("b.vtk.gz", gzip(Bytes(binary.begin(), binary.end())))).data, b.data);
  EXPECT_EQ(isc::read_volume(write("b.data", binary)).data, b.data);
}

TEST_F(VolumeReaders, VtkLegacyArraySelectionAndSkipping) {
  // CELL_DATA first (6 cells: a lookup table, colour scalars, int scalars),
  // then POINT_DATA with 3-component SCALARS, TENSORS and METADATA; the volume
  // is the first one-component FIELD array, after a NULL_ARRAY and a 2-component one.
  std::string ascii_body = std::string(kVtkGeometry) +
                           "FIELD FieldData 1\nTIME 1 1 double\n0.5\n"
                           "CELL_DATA 6\nLOOKUP_TABLE cmap 2\n0 0 0 1 1 1 1 1\n"
                           "COLOR_SCALARS rgb 3\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                           "SCALARS cells int\nLOOKUP_TABLE default\n1 2 3 4 5 6\n"
                           "POINT_DATA 24\nSCALARS color unsigned_char 3\nLOOKUP_TABLE default\n";
  for (int p = 0; p < 72; ++p) ascii_body += "7 ";
  ascii_body += "\nMETADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\nTENSORS stress double\n";
  for (int p = 0; p < 24 * 9; ++p) ascii_body += "0.5 ";
  ascii_body += "\nFIELD FieldData 3\nNULL_ARRAY\npair 2 24 float\n";
  for (int p = 0; p < 48; ++p) ascii_body += "1.5 ";
  ascii_body += "\nMETADATA\nCOMPONENT_NAMES\na\nb\n\nlevel 1 24 unsigned_short\n" + vtk_ascii_values();
  const Volume a = isc::read_volume(write("sel.vtk", vtk_file("ASCII", ascii_body)));
  EXPECT_EQ(a.type, VoxelType::U16);
  expect_vtk_values(a);
  EXPECT_EQ(a.description, "a title; array 'level'");

  // BINARY: cell bits and strings of each length prefix are skipped; the
  // volume is a 64-bit FIELD array, read as int32.
  std::string bin = std::string(kVtkGeometry) + "CELL_DATA 6\nFIELD FieldData 2\nflags 1 6 bit\n";
  bin += char(0xA8);  // 6 bits, most significant first
  bin += "\nnames 1 3 string\n";
  bin += char(0xC0 | 2);
  bin += "ab";
  bin += char(0x80);
  bin += char(70);  // a two-byte prefix: 70 bytes
  bin += std::string(70, 'x');
  bin += char(0xC0);  // an empty string
  bin += "\nPOINT_DATA 24\nFIELD FieldData 1\nlabels 1 24 vtktypeint64\n";
  std::string int64s;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const int64_t x = i + 10 * j + 100 * k;
        for (int b = 7; b >= 0; --b) int64s += char((uint64_t(x) >> (8 * b)) & 0xff);
      }
  const Volume b = isc::read_volume(write("sel64.vtk", vtk_file("BINARY", bin + int64s + "\n")));
  EXPECT_EQ(b.type, VoxelType::I32);
  expect_vtk_values(b);

  // A bit array as the scalars: unsigned 0/1.
  std::string bits = std::string(kVtkGeometry) + "POINT_DATA 24\nSCALARS mask bit\nLOOKUP_TABLE default\n";
  bits += char(0x80);
  bits += char(0x01);
  bits += char(0x00);
  const Volume m = isc::read_volume(write("mask.vtk", vtk_file("BINARY", bits)));
  EXPECT_EQ(m.type, VoxelType::U8);
  for (size_t p = 0; p < 24; ++p) EXPECT_EQ(m.value(p), (p == 0 || p == 15) ? 1.0 : 0.0) << p;
}

TEST_F(VolumeReaders, VtkLegacyRectilinearGrid) {
  const std::string pd = "POINT_DATA 24\nSCALARS v short\nLOOKUP_TABLE default\n" + vtk_ascii_values();
  const Volume r = isc::read_volume(write(
      "rect.vtk", vtk_file("ASCII", "DATASET RECTILINEAR_GRID\nDIMENSIONS 4 3 2\nX_COORDINATES 4 float\n"
                                    "-1 -0.9 -0.8 -0.7\nY_COORDINATES 3 double\n2 2.25 2.5\nZ_COORDINATES 2 int\n5 8\n" +
                                        pd)));
  expect_vtk_values(r);
  EXPECT_NEAR(r.affine.m[0][0], 0.1, 1e-7);
  EXPECT_EQ(r.affine.m[0][3], double(-1.0f));
  const double rest[3] = {0.25, 3, 0};
  EXPECT_EQ(r.affine.m[1][1], rest[0]);
  EXPECT_EQ(r.affine.m[2][2], rest[1]);
  EXPECT_EQ(r.affine.m[1][3], 2.0);
  EXPECT_EQ(r.affine.m[2][3], 5.0);
  EXPECT_VOLUME_ERROR(
      write("uneven.vtk", vtk_file("ASCII", "DATASET RECTILINEAR_GRID\nDIMENSIONS 4 3 2\nX_COORDINATES 4 double\n"
                                            "0 1 2.5 3\nY_COORDINATES 3 double\n0 1 2\nZ_COORDINATES 2 double\n0 1\n" +
                                                pd)),
      ErrorCode::VolumeHeader, "uneven.vtk", "X_COORDINATES are not equally spaced", "coordinate 2 is 2.5");
  EXPECT_VOLUME_ERROR(
      write("count.vtk", vtk_file("ASCII", "DATASET RECTILINEAR_GRID\nDIMENSIONS 4 3 2\nX_COORDINATES 3 double\n")),
      ErrorCode::VolumeHeader, "count.vtk", "X_COORDINATES has 3 values but DIMENSIONS gives 4");
}

TEST_F(VolumeReaders, VtkLegacyErrors) {
  const std::string g = kVtkGeometry;
  const std::string sc = "POINT_DATA 24\nSCALARS v unsigned_char\nLOOKUP_TABLE default\n";
  EXPECT_VOLUME_ERROR(write("nov.vtk", "# vtk something\n"), ErrorCode::VolumeFormat, "nov.vtk", "line 1",
                      "not a legacy VTK file");
  EXPECT_VOLUME_ERROR(write("mode.vtk", vtk_file("TEXT", g)), ErrorCode::VolumeHeader, "mode.vtk", "line 3",
                      "neither ASCII nor BINARY");
  EXPECT_VOLUME_ERROR(write("poly.vtk", vtk_file("ASCII", "DATASET POLYDATA\nPOINTS 3 float\n")),
                      ErrorCode::VolumeHeader, "poly.vtk", "line 4", "'POLYDATA' is a mesh, not a volume", "isc convert");
  EXPECT_VOLUME_ERROR(write("sgrid.vtk", vtk_file("ASCII", "DATASET STRUCTURED_GRID\n")), ErrorCode::VolumeHeader,
                      "sgrid.vtk", "is not a regular grid");
  EXPECT_VOLUME_ERROR(write("key.vtk", vtk_file("ASCII", g + "EXTENT 1 2 3\n")), ErrorCode::VolumeHeader,
                      "key.vtk", "line 8", "'EXTENT' is not a DATASET structured_points keyword");
  EXPECT_VOLUME_ERROR(write("dims.vtk", vtk_file("ASCII", "DATASET STRUCTURED_POINTS\nDIMENSIONS 4 0 2\n")),
                      ErrorCode::VolumeHeader, "dims.vtk", "DIMENSIONS y");
  EXPECT_VOLUME_ERROR(write("spacing.vtk", vtk_file("ASCII", g + "SPACING 1 nan 1\n")), ErrorCode::VolumeHeader,
                      "spacing.vtk", "SPACING y", "not a finite number");
  EXPECT_VOLUME_ERROR(write("zero.vtk", vtk_file("ASCII", g + "SPACING 1 0 1\n" + sc + vtk_ascii_values())),
                      ErrorCode::VolumeHeader, "zero.vtk", "has a zero");
  EXPECT_VOLUME_ERROR(write("count.vtk", vtk_file("ASCII", g + "POINT_DATA 25\n")), ErrorCode::VolumeHeader,
                      "count.vtk", "POINT_DATA 25 differs from the 24 points");
  EXPECT_VOLUME_ERROR(write("lut.vtk", vtk_file("ASCII", g + "POINT_DATA 24\nSCALARS v float 1\nv 1 2\n")),
                      ErrorCode::VolumeHeader, "lut.vtk", "is not followed by LOOKUP_TABLE");
  EXPECT_VOLUME_ERROR(write("type.vtk", vtk_file("ASCII", g + "POINT_DATA 24\nSCALARS v float16\n")),
                      ErrorCode::VolumeHeader, "type.vtk", "data type 'float16'");
  EXPECT_VOLUME_ERROR(write("attr.vtk", vtk_file("ASCII", g + "POINT_DATA 24\nWEIGHTS w\n")),
                      ErrorCode::VolumeHeader, "attr.vtk", "'WEIGHTS' is not a POINT_DATA attribute keyword");
  std::string zeros;
  for (int p = 0; p < 72; ++p) zeros += "0 ";
  EXPECT_VOLUME_ERROR(write("none.vtk", vtk_file("ASCII", g + "POINT_DATA 24\nVECTORS v float\n" + zeros + "\n")),
                      ErrorCode::VolumeHeader, "none.vtk", "no one-component numeric point array");
  EXPECT_VOLUME_ERROR(write("nopd.vtk", vtk_file("ASCII", g)), ErrorCode::VolumeHeader, "nopd.vtk",
                      "ends before POINT_DATA");
  // Values.
  std::string v = vtk_ascii_values();
  EXPECT_VOLUME_ERROR(write("range.vtk", vtk_file("ASCII", g + sc + "300\n" + v)), ErrorCode::VolumeData,
                      "range.vtk", "value 1 = '300' is outside 0..255", "line 11");
  const std::string pad(64, ' ');  // enough bytes for 24 values, so the counts are checked value by value
  EXPECT_VOLUME_ERROR(write("word.vtk", vtk_file("ASCII", g + sc + "1 2 x\n" + pad)), ErrorCode::VolumeData, "word.vtk",
                      "value 3 = 'x' is not an integer");
  EXPECT_VOLUME_ERROR(write("few.vtk", vtk_file("ASCII", g + sc + "1 2 3\n" + pad)), ErrorCode::VolumeData, "few.vtk",
                      "ends after 3 of the 24 values");
  EXPECT_VOLUME_ERROR(write("trunc.vtk", vtk_file("BINARY", g + "POINT_DATA 24\nSCALARS v short\nLOOKUP_TABLE default\n" +
                                                                vtk_binary_shorts().substr(0, 40))),
                      ErrorCode::VolumeData, "trunc.vtk", "more than the rest of the file can hold");
  std::string i64 = g + "POINT_DATA 24\nFIELD f 1\nbig 1 24 long\n";
  for (int p = 0; p < 24 * 8; ++p) i64 += char(p == 3 ? 1 : 0);  // value 1 = 2^32
  EXPECT_VOLUME_ERROR(write("i64.vtk", vtk_file("BINARY", i64)), ErrorCode::VolumeData, "i64.vtk",
                      "value 1 = 4294967296 does not fit in int32");
  EXPECT_VOLUME_ERROR(write("str.vtk", vtk_file("BINARY", g + "POINT_DATA 24\nFIELD f 1\ns 1 2 string\n\xC1x\xC9" "ab")),
                      ErrorCode::VolumeData, "str.vtk", "string 2", "past the end of the file");
  EXPECT_VOLUME_ERROR(write("skip.vtk", vtk_file("BINARY", g + "CELL_DATA 6\nSCALARS c double\nLOOKUP_TABLE t\n1234")),
                      ErrorCode::VolumeData, "skip.vtk", "ends within the 48 bytes of CELL_DATA SCALARS 'c'");
  // A header declaring far more values than the file holds allocates nothing.
  EXPECT_VOLUME_ERROR(write("huge.vtk", vtk_file("ASCII", "DATASET STRUCTURED_POINTS\nDIMENSIONS 2000 2000 2000\n"
                                                          "POINT_DATA 8000000000\nSCALARS v float\nLOOKUP_TABLE default\n1\n")),
                      ErrorCode::VolumeData, "huge.vtk", "declares 8000000000 values");
}

// ================================================================ OpenDX

// An OpenDX file of 2 x 3 x 4 points (N1 N2 N3) with `array` as the array line and `values` after it.
std::string dx_text(const std::string& array, const std::string& values,
                    const std::string& head = "object 1 class gridpositions counts 2 3 4\norigin 1 -2 3\n"
                                              "delta 0.5 0 0\ndelta 0 1 0\ndelta 0.1 0 2\n") {
  return "# APBS-like comment\n# second comment\n" + head + "object 2 class gridconnections counts 2 3 4\n" + array +
         "\n" + values + "\nattribute \"dep\" string \"positions\"\nobject \"pot\" class field\n"
         "component \"positions\" value 1\ncomponent \"data\" value 3\n";
}

// value(i1, i2, i3) = 100 i1 + 10 i2 + i3, axis 3 fastest, three per line.
std::string dx_values() {
  std::string v;
  int n = 0;
  for (int i1 = 0; i1 < 2; ++i1)
    for (int i2 = 0; i2 < 3; ++i2)
      for (int i3 = 0; i3 < 4; ++i3) v += std::to_string(100 * i1 + 10 * i2 + i3) + (++n % 3 == 0 ? "\n" : "\t");
  return v;
}

TEST_F(VolumeReaders, DxOrderTypesAndAffine) {
  const std::string arr = "object 3 class array type double rank 0 items 24 data follows";
  const Volume v = isc::read_volume(write("pot.dx", dx_text(arr, dx_values())));
  EXPECT_EQ(v.format, "dx");
  ASSERT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));  // i along axis 3, k along axis 1
  EXPECT_EQ(v.type, VoxelType::F64);
  for (uint32_t k = 0; k < 2; ++k)
    for (uint32_t j = 0; j < 3; ++j)
      for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(v.value(i + 4 * (j + 3 * k)), 100.0 * k + 10 * j + i);
  const double want[3][4] = {{0.1, 0, 0.5, 1}, {0, 1, 0, -2}, {2, 0, 0, 3}};  // columns: deltas 3, 2, 1
  expect_affine(v.affine, want, 0);
  EXPECT_EQ(v.description, "APBS-like comment; second comment");
  EXPECT_TRUE(v.units.empty());
  // Quoted two-word types, gzip, and a file recognised by its content.
  const std::string quoted =
      dx_text("object 3 class array type \"unsigned short\" rank 0 items 24 data follows", dx_values());
  const Volume u = isc::read_volume(write("u.dx.gz", gzip(Bytes(quoted.begin(), quoted.end()))));
  EXPECT_EQ(u.type, VoxelType::U16);
  for (size_t p = 0; p < 24; ++p) EXPECT_EQ(u.value(p), v.value(p));
  const Volume s = isc::read_volume(write("pot.data", dx_text("object 3 class array type \"signed byte\" rank 0 "
                                                               "items 24 data follows",
                                                               "0 1 2 3 4 5 6 7 8 9 10 11 -1 -2 -3 -4 -5 -6 -7 -8 -9 "
                                                               "-10 -11 -128")));
  EXPECT_EQ(s.type, VoxelType::I8);
  EXPECT_EQ(s.value(23), -128.0);
}

TEST_F(VolumeReaders, DxErrors) {
  const std::string arr = "object 3 class array type float rank 0 items 24 data follows";
  const std::string v = dx_values();
  EXPECT_VOLUME_ERROR(write("none.dx", "# only a comment\n"), ErrorCode::VolumeFormat, "none.dx",
                      "no 'object ... class gridpositions'");
  EXPECT_VOLUME_ERROR(write("counts.dx", dx_text(arr, v, "object 1 class gridpositions counts 2 0 4\n")),
                      ErrorCode::VolumeHeader, "counts.dx", "line 3", "count 2 = '0'");
  EXPECT_VOLUME_ERROR(write("conn.dx", "object 1 class gridpositions counts 2 3 4\norigin 0 0 0\ndelta 1 0 0\n"
                                       "delta 0 1 0\ndelta 0 0 1\nobject 2 class gridconnections counts 2 3 5\n"),
                      ErrorCode::VolumeHeader, "conn.dx", "line 6", "differ from the gridpositions counts");
  EXPECT_VOLUME_ERROR(write("delta.dx", dx_text(arr, v, "object 1 class gridpositions counts 2 3 4\norigin 0 0 0\n"
                                                        "delta 1 0 0\ndelta 0 1 0\n")),
                      ErrorCode::VolumeHeader, "delta.dx", "after 2 of the 3 delta lines");
  EXPECT_VOLUME_ERROR(write("nan.dx", dx_text(arr, v, "object 1 class gridpositions counts 2 3 4\norigin 0 nan 0\n")),
                      ErrorCode::VolumeHeader, "nan.dx", "origin component 2", "finite");
  EXPECT_VOLUME_ERROR(write("flat.dx", dx_text(arr, v, "object 1 class gridpositions counts 2 3 4\norigin 0 0 0\n"
                                                       "delta 1 0 0\ndelta 2 0 0\ndelta 0 0 1\n")),
                      ErrorCode::VolumeHeader, "flat.dx", "linearly dependent");
  EXPECT_VOLUME_ERROR(write("type.dx", dx_text("object 3 class array type hyper rank 0 items 24 data follows", v)),
                      ErrorCode::VolumeHeader, "type.dx", "array type 'hyper'");
  EXPECT_VOLUME_ERROR(write("rank.dx", dx_text("object 3 class array type float rank 1 shape 3 items 24 data follows", v)),
                      ErrorCode::VolumeHeader, "rank.dx", "vectors or tensors");
  EXPECT_VOLUME_ERROR(write("items.dx", dx_text("object 3 class array type float rank 0 items 23 data follows", v)),
                      ErrorCode::VolumeHeader, "items.dx", "items 23 differ from the 24 grid points");
  EXPECT_VOLUME_ERROR(write("bin.dx", dx_text("object 3 class array type float rank 0 items 24 binary data follows", v)),
                      ErrorCode::VolumeHeader, "bin.dx", "binary OpenDX arrays are not supported");
  EXPECT_VOLUME_ERROR(write("file.dx", dx_text("object 3 class array type float rank 0 items 24 data file x.bin,0", v)),
                      ErrorCode::VolumeHeader, "file.dx", "'data follows' is");
  EXPECT_VOLUME_ERROR(write("few.dx", dx_text(arr, "1 2 3") + std::string(64, ' ')), ErrorCode::VolumeData, "few.dx",
                      "value 4 = 'attribute'");
  EXPECT_VOLUME_ERROR(write("range.dx", dx_text("object 3 class array type byte rank 0 items 24 data follows", "1 300 2" + v)),
                      ErrorCode::VolumeData, "range.dx", "value 2 = '300'", "type u8");
  EXPECT_VOLUME_ERROR(write("key.dx", dx_text(arr, v) + "frobnicate 1\n"), ErrorCode::VolumeHeader, "key.dx",
                      "'frobnicate' is not an OpenDX keyword");
  EXPECT_VOLUME_ERROR(write("nodata.dx", "object 1 class gridpositions counts 2 3 4\norigin 0 0 0\ndelta 1 0 0\n"
                                         "delta 0 1 0\ndelta 0 0 1\n"),
                      ErrorCode::VolumeHeader, "nodata.dx", "no 'object ... class array'");
}

// ================================================================ choosing the array (VolumeReadOptions::array)

Volume read_array(const std::string& path, const std::string& array) {
  VolumeReadOptions o;
  o.array = array;
  return isc::read_volume(path, o);
}
#define EXPECT_ARRAY_ERROR(path, array, ...) \
  expect_error([&] { read_array(path, array); }, ErrorCode::InvalidArgument, {__VA_ARGS__})

TEST_F(VolumeReaders, ArrayByNameInVti) {
  Vti v;
  v.scalars = "values";
  std::string other = "<DataArray type=\"Float32\" Name=\"other\" format=\"ascii\">";
  for (int i = 0; i < 24; ++i) other += std::to_string(100 + i) + " ";
  v.arrays = {other + "</DataArray>",
              "<DataArray type=\"Int16\" Name=\"values\" format=\"ascii\">0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 "
              "18 19 20 21 22 23</DataArray>"};
  const std::string p = write("two.vti", v.text());
  EXPECT_EQ(isc::read_volume(p).type, VoxelType::I16);  // Scalars=
  const Volume o = read_array(p, "other");
  EXPECT_EQ(o.type, VoxelType::F32);
  EXPECT_EQ(o.value(5), 105.0);
  EXPECT_ARRAY_ERROR(p, "nope", "two.vti", "no <DataArray> named 'nope'", "'other', 'values'");
}

TEST_F(VolumeReaders, ArrayByNameInVtkLegacy) {
  // Point data: 3-component SCALARS, GLOBAL_IDS, then a FIELD with a 2-component and two 1-component arrays.
  std::string body = std::string(kVtkGeometry) + "CELL_DATA 6\nSCALARS cells int\nLOOKUP_TABLE default\n1 2 3 4 5 6\n"
                     "POINT_DATA 24\nSCALARS color unsigned_char 3\nLOOKUP_TABLE default\n";
  for (int p = 0; p < 72; ++p) body += "7 ";
  body += "\nGLOBAL_IDS ids int\n";
  for (int p = 0; p < 24; ++p) body += std::to_string(1000 + p) + " ";
  body += "\nFIELD FieldData 3\npair 2 24 float\n";
  for (int p = 0; p < 48; ++p) body += "1.5 ";
  body += "\nlevel 1 24 unsigned_short\n" + vtk_ascii_values() + "second 1 24 double\n";
  for (int p = 0; p < 24; ++p) body += std::to_string(p * 0.5) + " ";
  body += "\n";
  const std::string p = write("arrays.vtk", vtk_file("ASCII", body));
  EXPECT_EQ(isc::read_volume(p).description, "a title; array 'level'");  // the default
  const Volume s = read_array(p, "second");
  EXPECT_EQ(s.type, VoxelType::F64);
  EXPECT_EQ(s.value(3), 1.5);
  EXPECT_EQ(s.description, "a title; array 'second'");
  EXPECT_EQ(read_array(p, "ids").value(7), 1007.0);
  EXPECT_ARRAY_ERROR(p, "color", "arrays.vtk", "POINT_DATA SCALARS 'color' is not a one-component numeric array",
                     "3 components");
  EXPECT_ARRAY_ERROR(p, "pair", "POINT_DATA FIELD array 'pair'", "2 components");
  EXPECT_ARRAY_ERROR(p, "cells", "no SCALARS or FIELD array named 'cells'",
                     "'color', 'ids', 'pair', 'level', 'second'");
}

TEST_F(VolumeReaders, ArrayAsOrbitalInCube) {
  const std::string axes = "    2   0.5 0.0 0.0\n    3   0.0 1.0 0.0\n    4   0.1 0.0 2.0\n";
  const std::string p = write("mo.cube", cube_text("   -1   0.5  -1.0   2.0", axes, 1, "    2   12   13\n",
                                                   cube_values(24, 2)));
  const Volume first = isc::read_volume(p);
  const Volume second = read_array(p, "13");
  for (size_t i = 0; i < 24; ++i) {
    EXPECT_EQ(first.value(i), double(10 * i));
    EXPECT_EQ(second.value(i), double(10 * i + 1));
  }
  EXPECT_NE(second.description.find("value 2 of 2 values per point (orbital 13)"), std::string::npos)
      << second.description;
  EXPECT_ARRAY_ERROR(p, "14", "mo.cube", "no orbital '14'", "lists 12 13");
  // NVAL without orbital numbers: a position.
  const std::string n = write("nval.cube", cube_text("    1   0.5  -1.0   2.0   3", axes, 1, "", cube_values(24, 3)));
  EXPECT_EQ(read_array(n, "3").value(4), 42.0);
  EXPECT_ARRAY_ERROR(n, "4", "nval.cube", "3 values per point and no orbital numbers", "position 1..3");
}

TEST_F(VolumeReaders, ArrayForSingleArrayFormats) {
  const std::string dx = write("one.dx", dx_text("object 3 class array type double rank 0 items 24 data follows",
                                                 dx_values()));
  EXPECT_ARRAY_ERROR(dx, "x", "one.dx", "is for VTK (.vti, .vtk) and Gaussian cube files, not for OpenDX files");
  VolumeReadOptions o;
  o.array = "x";
  o.raw = RawLayout{{2, 2, 1}, VoxelType::U8, {1, 1, 1}, Endian::Little, 0};
  expect_error([&] { isc::read_volume(write("r.raw", Bytes(4, 1)), o); }, ErrorCode::InvalidArgument,
               {"not for raw files"});
}

// ================================================================ raw + dispatch

TEST_F(VolumeReaders, Raw) {
  for (bool big : {false, true}) {
    for (VoxelType t : kAllTypes) {
      Bytes b(13, 0xAB);
      append(b, pattern_bytes(t, 24, big));
      b.push_back(0);  // trailing bytes are allowed
      VolumeReadOptions o;
      o.raw = RawLayout{{4, 3, 2}, t, {0.5, 1, 2}, big ? Endian::Big : Endian::Little, 13};
      // The raw layout wins over the .nii extension.
      const Volume v = isc::read_volume(write(std::string("raw_") + isc::voxel_type_name(t) + ".nii", b), o);
      expect_pattern(v, t, 24);
      EXPECT_EQ(v.format, "raw");
      const double m[3][4] = {{0.5, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 2, 0}};
      expect_affine(v.affine, m);
    }
  }
}

TEST_F(VolumeReaders, RawErrors) {
  const std::string p = write("small.raw", Bytes(100, 1));
  VolumeReadOptions o;
  o.raw = RawLayout{{10, 10, 1}, VoxelType::U16, {1, 1, 1}, Endian::Little, 0};
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::VolumeData, {"small.raw", "100", "200"});
  o.raw->type = VoxelType::U8;
  o.raw->offset = 1;
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::VolumeData, {"small.raw", "101"});
  o.raw->offset = 0;
  o.raw->dims = {10, 0, 1};
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::InvalidArgument, {"small.raw", "'dims[1]'"});
  o.raw->dims = {40000, 1, 1};
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::InvalidArgument, {"small.raw", "'dims[0]'"});
  o.raw->dims = {32768, 32768, 32768};
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::InvalidArgument, {"small.raw", "2^34"});
  o.raw->dims = {10, 10, 1};
  o.raw->spacing = {1, 0, 1};
  expect_error([&] { isc::read_volume(p, o); }, ErrorCode::InvalidArgument, {"small.raw", "'spacing[1]'"});
  o.raw->spacing = {1, 1, 1};
  expect_error([&] { isc::read_volume(dir_ + "/absent.raw", o); }, ErrorCode::Io, {"absent.raw"});
}

TEST_F(VolumeReaders, DispatchBySniffing) {
  // Unknown extensions: the contents decide.
  Nii n;
  Volume v = isc::read_volume(write("nifti.dat", n.file(VoxelType::U8)));
  EXPECT_EQ(v.format, "nifti");
  v = isc::read_volume(write("nifti_gz.bin", gzip(n.file(VoxelType::U8))));
  EXPECT_EQ(v.format, "nifti");
  v = isc::read_volume(write("plain.NII", n.file(VoxelType::U8)));  // extension case
  EXPECT_EQ(v.format, "nifti");
  const std::string nh = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n";
  Bytes f(nh.begin(), nh.end());
  append(f, pattern_bytes(VoxelType::U8, 24, false));
  v = isc::read_volume(write("nrrd.data", f));
  EXPECT_EQ(v.format, "nrrd");
  EXPECT_VOLUME_ERROR(write("mystery.xyz", "just some text\n"), ErrorCode::VolumeFormat, "mystery.xyz", "unknown");
  EXPECT_VOLUME_ERROR(write("empty.nii", Bytes{}), ErrorCode::VolumeFormat, "empty.nii");
  // Mismatch between extension and contents.
  EXPECT_VOLUME_ERROR(write("nrrd_as.nii", f), ErrorCode::VolumeFormat, "nrrd_as.nii");
  EXPECT_VOLUME_ERROR(write("nii_as.nrrd", n.file(VoxelType::U8)), ErrorCode::VolumeFormat, "nii_as.nrrd", "magic");
  EXPECT_VOLUME_ERROR(write("nii_as.vti", n.file(VoxelType::U8)), ErrorCode::VolumeFormat, "nii_as.vti");
  EXPECT_VOLUME_ERROR(write("nii_as.mha", n.file(VoxelType::U8)), ErrorCode::VolumeFormat, "nii_as.mha");
}

#ifndef ISC_VOLUME_FUZZ_ITERATIONS
#define ISC_VOLUME_FUZZ_ITERATIONS 250  // per seed file; raise for a longer local run
#endif
// Random corruptions of small valid files of every format and encoding: the
// readers must either succeed or throw isc::Error (never crash, hang, throw
// anything else or allocate without bound). Deterministic seed.
TEST_F(VolumeReaders, FuzzMutatedFilesNeverCrash) {
  std::vector<std::pair<std::string, Bytes>> seeds;
  Nii n;
  n.set_type(VoxelType::I16);
  seeds.push_back({"f.nii", n.file(VoxelType::I16)});
  seeds.push_back({"f.nii.gz", gzip(n.file(VoxelType::I16))});
  n.big = true;
  n.qform_code = 1;
  seeds.push_back({"g.nii", n.file(VoxelType::I16)});
  const Bytes d = pattern_bytes(VoxelType::I16, 24, false);
  auto cat = [](const std::string& h, const Bytes& b) {
    Bytes f(h.begin(), h.end());
    append(f, b);
    return f;
  };
  const std::string nh = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nendian: little\nspace: RAS\n"
                         "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,0)\nbyte skip: 0\n";
  seeds.push_back({"f.nrrd", cat(nh + "encoding: raw\n\n", d)});
  seeds.push_back({"g.nrrd", cat(nh + "encoding: gzip\n\n", gzip(d))});
  const std::string mh = "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSpacing = 1 1 1\nOffset = 0 0 0\n"
                         "TransformMatrix = 1 0 0 0 1 0 0 0 1\nElementType = MET_SHORT\n";
  seeds.push_back({"f.mha", cat(mh + "ElementDataFile = LOCAL\n", d)});
  const Bytes z = zlib(d);
  seeds.push_back({"g.mha", cat(mh + "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) +
                                    "\nElementDataFile = LOCAL\n",
                                z)});
  for (int mode = 0; mode < 4; ++mode) {
    const bool compressed = mode & 1;
    const VtkBinary b = vtk_binary(d, compressed, mode >= 2, false);
    Vti v;
    if (compressed) v.compressor = "vtkZLibDataCompressor";
    if (mode >= 2) v.header_type = "UInt64";
    if (mode == 3) {
      Bytes blob = b.header;
      append(blob, b.body);
      v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"appended\" offset=\"0\"/>"};
      v.appended_encoding = "raw";
      v.appended = std::string(blob.begin(), blob.end());
    } else {
      v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"binary\">" + base64(b.header) + base64(b.body) +
                  "</DataArray>"};
    }
    const std::string t = v.text();
    seeds.push_back({"f" + std::to_string(mode) + ".vti", Bytes(t.begin(), t.end())});
  }
  {
    Vti v;
    std::string vals;
    for (int i = 0; i < 24; ++i) vals += std::to_string(i * 100 - 1000) + " ";
    v.arrays = {"<DataArray type=\"Int16\" Name=\"s\" format=\"ascii\">" + vals + "</DataArray>"};
    const std::string t = v.text();
    seeds.push_back({"a.vti", Bytes(t.begin(), t.end())});
  }
  std::mt19937 rng(20240611);
  const char* text_bytes = "0123456789 -.\n:=()9999";
  int ok = 0, errors = 0;
  for (const auto& [name, seed] : seeds) {
    ASSERT_NO_THROW(isc::read_volume(write(name, seed))) << name;  // the seed itself is valid
    for (int it = 0; it < ISC_VOLUME_FUZZ_ITERATIONS; ++it) {
      Bytes b = seed;
      if (rng() % 5 == 0) {
        b.resize(rng() % b.size());
      } else {
        const int flips = 1 + int(rng() % 4);
        for (int k = 0; k < flips; ++k) {
          const size_t limit = (rng() % 2) ? std::min<size_t>(b.size(), 400) : b.size();
          const size_t pos = rng() % limit;
          b[pos] = (rng() % 2) ? uint8_t(rng()) : uint8_t(text_bytes[rng() % std::strlen(text_bytes)]);
        }
      }
      // A new name each time: rewriting a truncated file is slow on ext4.
      const std::string fname = "fz" + std::to_string(it) + "_" + name;
      const std::string p = write(fname, b);
      try {
        isc::read_volume(p);
        ++ok;
      } catch (const Error& e) {
        ++errors;
        EXPECT_NE(std::string(e.what()).find(fname), std::string::npos) << e.what();
      }
      std::filesystem::remove(p);
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(ok, 0);
}

}  // namespace

// A header may name any path as its data file. A FIFO, a folder or a device is
// refused as "not a regular file" before it is opened: opening a FIFO for
// reading would block until a writer appears (found by fuzz_detached; the
// regression inputs are in tests/fuzz/corpus/detached and nifti_pair).
TEST_F(VolumeReaders, DataFileThatIsNotARegularFileIsRefusedWithoutBlocking) {
  const std::string fifo = dir_ + "/pipe.raw";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::filesystem::create_directory(dir_ + "/folder.raw");
  const std::string base = "type: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n";
  EXPECT_VOLUME_ERROR(write("fifo.nhdr", "NRRD0004\n" + base + "data file: pipe.raw\n"), ErrorCode::Io, "pipe.raw",
                      "not a regular file");
  EXPECT_VOLUME_ERROR(write("folder.nhdr", "NRRD0004\n" + base + "data file: folder.raw\n"), ErrorCode::Io,
                      "folder.raw", "not a regular file");
  EXPECT_VOLUME_ERROR(write("fifo.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\n"
                                        "ElementDataFile = pipe.raw\n"),
                      ErrorCode::Io, "pipe.raw", "not a regular file");
  EXPECT_VOLUME_ERROR(fifo, ErrorCode::Io, "pipe.raw", "not a regular file");
}

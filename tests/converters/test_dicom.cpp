// The DICOM series reader (isc/convert/dicom.h) against series written by a
// third-party writer (pydicom, tests/converters/make_dicom_series.py) from a
// real MRI volume (ch2 of Debian's mricron-data), and against real CT slices
// that ship with pydicom. Skips when /usr/bin/python3 has no pydicom or the
// volume is absent.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "isc/convert/dicom.h"
#include "isc/error.h"
#include "isc/isc.h"

namespace {

const char* const kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";
const char* const kPydicomCt = "/usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N";

bool have_pydicom() { return std::system("/usr/bin/python3 -c 'import pydicom, numpy' > /dev/null 2>&1") == 0; }
bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}
std::string tmpdir() {
  char t[] = "/tmp/isc_dicom_XXXXXX";
  return mkdtemp(t) ? t : "/tmp";
}
int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

#define REQUIRE_INPUTS()                                                          \
  do {                                                                            \
    if (!have_pydicom()) GTEST_SKIP() << "/usr/bin/python3 has no pydicom/numpy"; \
    if (!exists(kCh2)) GTEST_SKIP() << kCh2 << " is absent (Debian mricron-data)"; \
  } while (0)

// Slices z0 .. z0 + nz - 1 of ch2 (real MRI, u8), as `type` by v -> a*v + b.
isc::Volume ch2_part(uint32_t z0, uint32_t nz, isc::VoxelType type = isc::VoxelType::U8, double a = 1, double b = 0) {
  const isc::Volume full = isc::read_volume(kCh2);
  isc::Volume v;
  v.dims = {full.dims[0], full.dims[1], nz};
  v.type = type;
  const size_t size = isc::voxel_size(type), per = size_t(v.dims[0]) * v.dims[1];
  v.data.resize(per * nz * size);
  for (size_t k = 0; k < nz; ++k)
    for (size_t i = 0; i < per; ++i) {
      const double x = a * full.value((z0 + k) * per + i) + b;
      if (type == isc::VoxelType::U8) {
        const uint8_t u = uint8_t(x);
        std::memcpy(&v.data[(k * per + i) * size], &u, size);
      } else if (type == isc::VoxelType::I16) {
        const int16_t s = int16_t(x);
        std::memcpy(&v.data[(k * per + i) * size], &s, size);
      } else {
        const uint16_t u = uint16_t(x);
        std::memcpy(&v.data[(k * per + i) * size], &u, size);
      }
    }
  return v;
}

const char* dtype_of(isc::VoxelType t) {
  switch (t) {
    case isc::VoxelType::U8: return "uint8";
    case isc::VoxelType::I8: return "int8";
    case isc::VoxelType::U16: return "uint16";
    case isc::VoxelType::I16: return "int16";
    case isc::VoxelType::U32: return "uint32";
    default: return "int32";
  }
}

// Writes `v` as a series into `dir` with make_dicom_series.py OPTIONS.
void write_series(const isc::Volume& v, const std::string& dir, const std::string& options) {
  const std::string raw = dir + ".raw";
  ASSERT_EQ(sh("mkdir -p '" + dir.substr(0, dir.find_last_of('/')) + "'"), 0);
  {
    std::ofstream out(raw, std::ios::binary);
    out.write(reinterpret_cast<const char*>(v.data.data()), std::streamsize(v.data.size()));
  }
  const std::string cmd = std::string("/usr/bin/python3 ") + ISC_SOURCE_DIR + "/tests/converters/make_dicom_series.py " +
                          raw + " " + dir + " --dims " + std::to_string(v.dims[0]) + "," + std::to_string(v.dims[1]) +
                          "," + std::to_string(v.dims[2]) + " --dtype " + dtype_of(v.type) + " " + options;
  ASSERT_EQ(sh(cmd), 0) << cmd;
  std::remove(raw.c_str());
}

std::array<double, 3> world(const isc::Affine& m, double i, double j, double k) {
  std::array<double, 3> w{};
  for (int r = 0; r < 3; ++r) w[r] = m.m[r][0] * i + m.m[r][1] * j + m.m[r][2] * k + m.m[r][3];
  return w;
}

std::string error_of(const std::string& path, const isc::convert::DicomReadOptions& o = {}) {
  try {
    isc::convert::read_dicom_series(path, o);
  } catch (const isc::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Dicom, ObliqueSeriesReadsVoxelForVoxelWithTheRasAffine) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(70, 12);
  // Rows along (cos 30, sin 30, 0), columns along (-sin 30 cos 20, cos 30 cos 20, sin 20) in LPS.
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6), c20 = std::cos(M_PI / 9), s20 = std::sin(M_PI / 9);
  const std::array<double, 3> row{c30, s30, 0}, col{-s30 * c20, c30 * c20, s20};
  char orient[256];
  std::snprintf(orient, sizeof orient, "%.12f,%.12f,%.12f,%.12f,%.12f,%.12f", row[0], row[1], row[2], col[0], col[1],
                col[2]);
  write_series(v, d + "/s", std::string("--orientation ") + orient +
                                " --spacing 0.8,0.9,1.5 --origin 10,-20,30 --modality MR --description 'ch2 part'");
  const isc::Volume r = isc::convert::read_dicom_series(d + "/s");
  ASSERT_EQ(r.dims, v.dims);
  ASSERT_EQ(r.type, isc::VoxelType::U8);
  EXPECT_TRUE(r.data == v.data) << "voxels differ";
  EXPECT_EQ(r.modality, "MR");
  EXPECT_EQ(r.description, "ch2 part");
  EXPECT_EQ(r.format, "dicom");
  EXPECT_EQ(r.units, "mm");
  EXPECT_EQ(r.source, "s");
  EXPECT_GT(r.affine.determinant(), 0);
  // Voxel (i, j, k) is at LPS origin + 0.8 i row + 0.9 j col + 1.5 k (row x col); RAS negates x and y.
  const std::array<double, 3> n{row[1] * col[2] - row[2] * col[1], row[2] * col[0] - row[0] * col[2],
                                row[0] * col[1] - row[1] * col[0]};
  for (const std::array<double, 3>& ijk : {std::array<double, 3>{0, 0, 0}, {180, 0, 0}, {0, 216, 0}, {0, 0, 11},
                                          {45, 100, 7}}) {
    const std::array<double, 3> got = world(r.affine, ijk[0], ijk[1], ijk[2]);
    const double o[3] = {10, -20, 30}, sign[3] = {-1, -1, 1};
    for (int a = 0; a < 3; ++a) {
      const double lps = o[a] + 0.8 * ijk[0] * row[a] + 0.9 * ijk[1] * col[a] + 1.5 * ijk[2] * n[a];
      EXPECT_NEAR(got[a], sign[a] * lps, 1e-6) << "voxel " << ijk[0] << "," << ijk[1] << "," << ijk[2] << " axis " << a;
    }
  }
  // One file of the series stands for the whole series.
  const isc::Volume one = isc::convert::read_dicom_series(d + "/s/IM00003");
  EXPECT_EQ(one.dims, v.dims);
  EXPECT_TRUE(one.data == v.data);
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, ImplicitAndBigEndianSyntaxesAndTheRescale) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(90, 6, isc::VoxelType::I16, 10, -700);
  for (const char* syntax : {"implicit", "big", "explicit"}) {
    const std::string dir = d + "/" + syntax;
    write_series(v, dir, std::string("--syntax ") + syntax + " --slope 0.5 --intercept -1024");
    const isc::Volume r = isc::convert::read_dicom_series(dir);
    ASSERT_EQ(r.dims, v.dims) << syntax;
    EXPECT_EQ(r.type, isc::VoxelType::I16) << syntax;
    EXPECT_TRUE(r.data == v.data) << syntax << ": voxels differ";
    EXPECT_EQ(r.scale_slope, 0.5) << syntax;
    EXPECT_EQ(r.scale_inter, -1024) << syntax;
  }
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, GantryTiltGivesAShearedAffine) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(60, 5);
  // Slices stepped by (0, 0.3, 1.2) in LPS: a tilted gantry; the normal is +z.
  write_series(v, d + "/t", "--step 0,0.3,1.2 --origin 5,6,7");
  const isc::Volume r = isc::convert::read_dicom_series(d + "/t");
  ASSERT_EQ(r.dims, v.dims);
  EXPECT_TRUE(r.data == v.data);
  EXPECT_NEAR(r.affine.m[0][2], 0, 1e-9);
  EXPECT_NEAR(r.affine.m[1][2], -0.3, 1e-9);
  EXPECT_NEAR(r.affine.m[2][2], 1.2, 1e-9);
  EXPECT_NEAR(r.affine.m[0][0], -1, 1e-12);
  EXPECT_NEAR(r.affine.m[1][1], -1, 1e-12);
  EXPECT_NEAR(r.affine.m[0][3], -5, 1e-9);
  EXPECT_NEAR(r.affine.m[1][3], -6, 1e-9);
  EXPECT_NEAR(r.affine.m[2][3], 7, 1e-9);
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, BitsAboveBitsStoredAreNotTheValue) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  // 12-bit signed values (ch2 * 16 - 2048 spans -2048..2032) with junk in bits 12..15.
  const isc::Volume v = ch2_part(80, 4, isc::VoxelType::I16, 16, -2048);
  write_series(v, d + "/b", "--bits-stored 12 --garbage-high-bits");
  const isc::Volume r = isc::convert::read_dicom_series(d + "/b");
  ASSERT_EQ(r.dims, v.dims);
  EXPECT_TRUE(r.data == v.data) << "12-bit values not masked and sign-extended";
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, PerSliceRescaleGivesPhysicalFloats) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(85, 3, isc::VoxelType::U16);
  write_series(v, d + "/p", "--slope 2 --per-slice-slope --intercept 5");
  const isc::Volume r = isc::convert::read_dicom_series(d + "/p");
  ASSERT_EQ(r.type, isc::VoxelType::F32);
  EXPECT_EQ(r.scale_slope, 1);
  EXPECT_EQ(r.scale_inter, 0);
  const size_t per = size_t(v.dims[0]) * v.dims[1];
  for (size_t k = 0; k < 3; ++k)
    for (size_t i = 0; i < per; i += 997)
      ASSERT_EQ(r.value(k * per + i), float(v.value(k * per + i) * 2.0 * double(k + 1) + 5)) << k << " " << i;
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, BrokenSeriesAreRefusedNamingTheFileAndTheRule) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(75, 6);
  write_series(v, d + "/gap", "--drop 3");
  std::string e = error_of(d + "/gap");
  EXPECT_NE(e.find("evenly spaced"), std::string::npos) << e;
  EXPECT_NE(e.find(d + "/gap/IM"), std::string::npos) << e;

  write_series(v, d + "/dup", "--duplicate 2");
  e = error_of(d + "/dup");
  EXPECT_NE(e.find("same position"), std::string::npos) << e;

  write_series(v, d + "/two/a", "--uid 1.2.3.4.1 --description first");
  write_series(v, d + "/two/b", "--uid 1.2.3.4.2 --description second");
  e = error_of(d + "/two");
  EXPECT_NE(e.find("holds 2 series"), std::string::npos) << e;
  EXPECT_NE(e.find("1.2.3.4.1 (6 files, CT, first)"), std::string::npos) << e;
  isc::convert::DicomReadOptions pick;
  pick.series_uid = "1.2.3.4.2";
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/two", pick).data == v.data);
  pick.series_uid = "9.9";
  EXPECT_NE(error_of(d + "/two", pick).find("no series with SeriesInstanceUID 9.9"), std::string::npos);

  // A transfer syntax that is not read (lossy baseline JPEG): named, with the way out.
  write_series(v, d + "/jpeg", "--compressed --compressed-syntax 1.2.840.10008.1.2.4.50");
  e = error_of(d + "/jpeg");
  EXPECT_NE(e.find("TransferSyntaxUID (0002,0010) is 1.2.840.10008.1.2.4.50"), std::string::npos) << e;
  EXPECT_NE(e.find("gdcmconv --raw"), std::string::npos) << e;
  // Raw samples under the JPEG-LS transfer syntax: not a JPEG-LS stream.
  write_series(v, d + "/jls", "--compressed");
  e = error_of(d + "/jls");
  EXPECT_NE(e.find("(JPEG-LS, byte "), std::string::npos) << e;
  EXPECT_NE(e.find("(CharLS)"), std::string::npos) << e;

  // A file cut short inside its pixel data, among the others: named, with the byte count.
  write_series(v, d + "/cut", "");
  const std::string victim = d + "/cut/IM00002";
  ASSERT_EQ(sh("truncate -s -5000 '" + victim + "'"), 0);
  e = error_of(d + "/cut");
  EXPECT_NE(e.find("IM00002"), std::string::npos) << e;
  EXPECT_NE(e.find("PixelData (7FE0,0010)"), std::string::npos) << e;
  // Alone, the same file is refused the same way.
  e = error_of(victim);
  EXPECT_NE(e.find(victim + ": byte "), std::string::npos) << e;

  // Not DICOM at all, and an empty directory.
  ASSERT_EQ(sh("mkdir -p '" + d + "/none' && echo hello > '" + d + "/none/a.txt'"), 0);
  EXPECT_NE(error_of(d + "/none").find("no DICOM image files found"), std::string::npos);
  EXPECT_NE(error_of(d + "/none/a.txt").find("not a DICOM image file"), std::string::npos);
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, EveryTruncationOfAFileIsAnErrorNotACrash) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(75, 2, isc::VoxelType::I16, 3, -100);
  write_series(v, d + "/s", "--syntax implicit --slope 1 --intercept -1024");
  std::ifstream in(d + "/s/IM00000", std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  // Every prefix of the header and a few of the pixel data.
  size_t refused = 0;
  for (size_t n = 0; n < bytes.size(); n += n < 1200 ? 1 : 4099) {
    std::ofstream out(d + "/cut.dcm", std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(n));
    out.close();
    try {
      isc::convert::find_dicom_series(d + "/cut.dcm");
    } catch (const isc::Error& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find(d + "/cut.dcm"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(refused, 1000u);
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, RealCtSlicesShippedWithPydicomMatchItsPixelArrays) {
  if (!have_pydicom()) GTEST_SKIP() << "/usr/bin/python3 has no pydicom/numpy";
  if (!exists(kPydicomCt)) GTEST_SKIP() << kPydicomCt << " is absent (Debian python3-pydicom)";
  const std::string d = tmpdir();
  // pydicom's reading: the slices by position along the normal, each pixel_array.
  const std::string py =
      "import glob, numpy, pydicom, sys\n"
      "fs = [pydicom.dcmread(f) for f in glob.glob(sys.argv[1] + '/*')]\n"
      "n = numpy.cross(numpy.array(fs[0].ImageOrientationPatient[:3], float), "
      "numpy.array(fs[0].ImageOrientationPatient[3:], float))\n"
      "fs.sort(key=lambda s: float(numpy.dot(numpy.array(s.ImagePositionPatient, float), n)))\n"
      "open(sys.argv[2], 'wb').write(numpy.stack([f.pixel_array.astype('<i4') for f in fs]).tobytes())\n"
      "print(fs[0].Columns, fs[0].Rows, len(fs), float(fs[0].RescaleSlope), float(fs[0].RescaleIntercept))\n";
  {
    std::ofstream f(d + "/dump.py");
    f << py;
  }
  ASSERT_EQ(sh("/usr/bin/python3 " + d + "/dump.py " + kPydicomCt + " " + d + "/ref.raw > " + d + "/ref.txt"), 0);
  std::ifstream txt(d + "/ref.txt");
  uint32_t nx = 0, ny = 0, nz = 0;
  double slope = 0, inter = 0;
  txt >> nx >> ny >> nz >> slope >> inter;
  const isc::Volume r = isc::convert::read_dicom_series(kPydicomCt);
  ASSERT_EQ(r.dims, (std::array<uint32_t, 3>{nx, ny, nz}));
  EXPECT_EQ(r.modality, "CT");
  EXPECT_EQ(r.scale_slope, slope);
  EXPECT_EQ(r.scale_inter, inter);
  std::ifstream raw(d + "/ref.raw", std::ios::binary);
  std::vector<int32_t> ref(size_t(nx) * ny * nz);
  raw.read(reinterpret_cast<char*>(ref.data()), std::streamsize(ref.size() * 4));
  ASSERT_TRUE(raw);
  for (size_t i = 0; i < ref.size(); ++i) ASSERT_EQ(r.value(i), double(ref[i])) << "voxel " << i;
  sh("rm -rf '" + d + "'");
}

// dcm2niix (Debian dcm2niix), the converter most DICOM users go through,
// writes the series as NIfTI; every voxel of our volume must be where its
// volume puts the same value, in world coordinates (it may flip or reorder
// the axes).
void expect_same_as_dcm2niix(const std::string& series, const std::string& work) {
  ASSERT_EQ(sh("mkdir -p '" + work + "' && dcm2niix -z n -b n -o '" + work + "' -f ref '" + series + "' > /dev/null 2>&1"),
            0);
  const isc::Volume ours = isc::convert::read_dicom_series(series);
  const isc::Volume ref = isc::read_volume(work + "/ref.nii");
  ASSERT_EQ(ours.voxel_count(), ref.voxel_count());
  // The inverse of ref's affine, by Cramer's rule.
  double a[3][3], inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = ref.affine.m[r][c];
  const double det = ref.affine.determinant();
  ASSERT_NE(det, 0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
    }
  const uint32_t nx = ours.dims[0], ny = ours.dims[1], nz = ours.dims[2];
  size_t checked = 0;
  for (uint32_t k = 0; k < nz; ++k)
    for (uint32_t j = 0; j < ny; j += 1 + ny / 40)
      for (uint32_t i = 0; i < nx; i += 1 + nx / 40) {
        const std::array<double, 3> w = world(ours.affine, i, j, k);
        double x[3];
        for (int r = 0; r < 3; ++r)
          x[r] = inv[r][0] * (w[0] - ref.affine.m[0][3]) + inv[r][1] * (w[1] - ref.affine.m[1][3]) +
                 inv[r][2] * (w[2] - ref.affine.m[2][3]);
        long idx[3];
        for (int r = 0; r < 3; ++r) {
          idx[r] = std::lround(x[r]);
          ASSERT_NEAR(x[r], double(idx[r]), 1e-3) << "voxel " << i << "," << j << "," << k << " is off ref's grid";
          ASSERT_GE(idx[r], 0);
          ASSERT_LT(idx[r], long(ref.dims[r]));
        }
        const size_t o = (size_t(idx[2]) * ref.dims[1] + size_t(idx[1])) * ref.dims[0] + size_t(idx[0]);
        ASSERT_EQ(ours.value((size_t(k) * ny + j) * nx + i) * ours.scale_slope + ours.scale_inter,
                  ref.value(o) * (ref.scale_slope == 0 ? 1 : ref.scale_slope) + ref.scale_inter)
            << "voxel " << i << "," << j << "," << k;
        ++checked;
      }
  EXPECT_GT(checked, 100u);
}

TEST(Dicom, AgreesWithDcm2niixVoxelForVoxelInWorldCoordinates) {
  if (sh("command -v dcm2niix > /dev/null") != 0) GTEST_SKIP() << "dcm2niix is not installed (Debian dcm2niix)";
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  if (exists(kPydicomCt)) expect_same_as_dcm2niix(kPydicomCt, d + "/ct5n");  // real CT slices
  // An oblique series of real MRI data, with a rescale.
  const isc::Volume v = ch2_part(70, 10, isc::VoxelType::I16, 4, -300);
  write_series(v, d + "/obl",
               "--orientation 0.866025403784,0.5,0,-0.469846310393,0.813797681349,0.342020143326 "
               "--spacing 0.8,0.9,1.5 --origin 10,-20,30 --slope 0.5 --intercept -1024 --modality MR");
  expect_same_as_dcm2niix(d + "/obl", d + "/obl_nii");
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, EnhancedMultiFrameFileReadsLikeItsSeries) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(72, 9, isc::VoxelType::I16, 3, -200);
  const std::string geometry =
      "--orientation 0.866025403784,0.5,0,-0.469846310393,0.813797681349,0.342020143326 --spacing 0.8,0.9,1.5 "
      "--origin 10,-20,30 --slope 0.5 --intercept -1024";
  for (const char* syntax : {"explicit", "implicit", "big"}) {
    const std::string dir = d + "/mf_" + syntax;
    write_series(v, dir, geometry + " --multiframe --syntax " + syntax);
    const isc::Volume r = isc::convert::read_dicom_series(dir);  // frames stored in shuffled order
    ASSERT_EQ(r.dims, v.dims) << syntax;
    EXPECT_TRUE(r.data == v.data) << syntax << ": voxels differ";
    EXPECT_EQ(r.scale_slope, 0.5) << syntax;
    EXPECT_EQ(r.scale_inter, -1024) << syntax;
    EXPECT_EQ(r.modality, "MR");
    // The same volume as the single-frame series of the same geometry.
    const std::string sf = d + "/sf_" + syntax;
    write_series(v, sf, geometry + " --syntax " + syntax);
    const isc::Volume q = isc::convert::read_dicom_series(sf);
    EXPECT_TRUE(q.data == r.data) << syntax;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) EXPECT_NEAR(q.affine.m[i][j], r.affine.m[i][j], 1e-9) << syntax;
  }
  if (sh("command -v dcm2niix > /dev/null") == 0) expect_same_as_dcm2niix(d + "/mf_explicit", d + "/mf_nii");
  // The single file names itself.
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_explicit/ENHANCED").data == v.data);
  // A frame count the functional groups do not match, and frames cut short.
  std::ifstream in(d + "/mf_explicit/ENHANCED", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(sh("mkdir -p '" + d + "/short'"), 0);
  {
    std::ofstream out(d + "/short/ENHANCED", std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size() - 3000));
  }
  std::string e = error_of(d + "/short/ENHANCED");
  EXPECT_NE(e.find("PixelData (7FE0,0010)"), std::string::npos) << e;
  sh("rm -rf '" + d + "'");
}

// A w x h crop (from column x0, row y0) of every slice of v.
isc::Volume crop(const isc::Volume& v, uint32_t x0, uint32_t y0, uint32_t w, uint32_t h) {
  isc::Volume c = v;
  c.dims = {w, h, v.dims[2]};
  const size_t size = isc::voxel_size(v.type);
  c.data.assign(size_t(w) * h * v.dims[2] * size, 0);
  for (uint32_t k = 0; k < v.dims[2]; ++k)
    for (uint32_t j = 0; j < h; ++j)
      std::memcpy(&c.data[((size_t(k) * h + j) * w) * size],
                  &v.data[((size_t(k) * v.dims[1] + y0 + j) * v.dims[0] + x0) * size], size_t(w) * size);
  return c;
}

std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void put_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(b.data(), std::streamsize(b.size()));
}
uint32_t le32(const std::vector<char>& b, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | uint8_t(b[at + size_t(i)]);
  return v;
}
void put_le32(std::vector<char>* b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + size_t(i)] = char(uint8_t(v >> (8 * i)));
}
// The offset of the first RLE fragment (its 64-byte header) of a file:
// PixelData (7FE0,0010) OB or OW of undefined length, the Basic Offset Table
// item, then the fragment item (PS3.5 A.4).
size_t first_fragment(const std::vector<char>& b, size_t* length) {
  const char tag[] = {'\xE0', '\x7F', '\x10', '\x00'};
  const auto it = std::search(b.begin(), b.end(), tag, tag + sizeof tag);
  if (it == b.end() || b.end() - it < 12 || le32(b, size_t(it - b.begin()) + 8) != 0xFFFFFFFFu) return 0;
  const size_t table = size_t(it - b.begin()) + 12;
  const size_t item = table + 8 + le32(b, table + 4);
  *length = le32(b, item + 4);
  return item + 8;
}

// One file of the series in `dir`, to be broken: error() reads the series
// with the file changed by `change`, then puts its bytes back.
struct Victim {
  std::string dir, file;
  std::vector<char> good;
  std::string error(const std::function<void(std::vector<char>*)>& change) const {
    std::vector<char> b = good;
    change(&b);
    put_bytes(file, b);
    const std::string e = error_of(dir);
    put_bytes(file, good);
    return e;
  }
  // Every truncation from `from` on (every 13th before it), and every byte of
  // [first, last) set to each of `values`: each is read or refused with an
  // error naming the series, never a crash. Counts in *refused and *read.
  void truncate_and_overwrite(size_t from, size_t first, size_t last, std::initializer_list<char> values,
                              size_t* refused, size_t* read) const {
    const auto count = [&](const std::string& m) {
      if (m.empty()) {
        ++*read;
      } else {
        ++*refused;
        EXPECT_NE(m.find(dir), std::string::npos) << m;
      }
    };
    for (size_t n = 0; n < good.size(); n += n < from ? 13 : 1) {
      put_bytes(file, std::vector<char>(good.begin(), good.begin() + std::ptrdiff_t(n)));
      count(error_of(dir));
    }
    put_bytes(file, good);
    for (size_t i = first; i < last; ++i)
      for (const char x : values) count(error([&](std::vector<char>* b) { (*b)[i] = x; }));
  }
};

// RLE Lossless (PS3.5 Annex G), as pydicom's encoder and GDCM's write it: the
// same voxels as the uncompressed series, single-frame and multi-frame, 8 and
// 16 bits, with junk above BitsStored.
TEST(Dicom, RleLosslessSeriesReadLikeTheirUncompressedSeries) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v8 = ch2_part(75, 5);
  write_series(v8, d + "/u8", "");
  write_series(v8, d + "/u8_rle", "--syntax rle");
  const isc::Volume plain8 = isc::convert::read_dicom_series(d + "/u8");
  const isc::Volume rle8 = isc::convert::read_dicom_series(d + "/u8_rle");
  ASSERT_EQ(rle8.dims, plain8.dims);
  EXPECT_TRUE(rle8.data == v8.data) << "8-bit RLE voxels differ from the volume written";
  EXPECT_TRUE(rle8.data == plain8.data);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(rle8.affine.m[i][j], plain8.affine.m[i][j]);

  const isc::Volume v16 = ch2_part(70, 4, isc::VoxelType::I16, 13, -1500);
  const std::string opts16 = "--bits-stored 12 --garbage-high-bits --slope 2 --intercept -1024";
  write_series(v16, d + "/i16", opts16);
  write_series(v16, d + "/i16_rle", opts16 + " --syntax rle");
  const isc::Volume plain16 = isc::convert::read_dicom_series(d + "/i16");
  const isc::Volume rle16 = isc::convert::read_dicom_series(d + "/i16_rle");
  EXPECT_TRUE(rle16.data == plain16.data) << "16-bit RLE voxels differ from the uncompressed series";
  EXPECT_EQ(rle16.scale_slope, 2);
  EXPECT_EQ(rle16.scale_inter, -1024);

  write_series(v16, d + "/mf_rle", "--multiframe --syntax rle");
  write_series(v16, d + "/mf", "--multiframe");
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_rle").data == isc::convert::read_dicom_series(d + "/mf").data);
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_rle").data == v16.data);

  // GDCM's RLE encoder, file by file from the uncompressed series.
  if (sh("command -v gdcmconv > /dev/null") == 0) {
    ASSERT_EQ(sh("mkdir -p '" + d + "/gdcm' && for f in '" + d + "/i16'/*; do gdcmconv --rle \"$f\" '" + d +
                 "/gdcm/'$(basename \"$f\") || exit 1; done"),
              0);
    EXPECT_TRUE(isc::convert::read_dicom_series(d + "/gdcm").data == plain16.data) << "GDCM's RLE";
  } else {
    std::printf("  gdcmconv (Debian libgdcm-tools) absent: GDCM's RLE not checked\n");
  }
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, BrokenRleDataIsAnErrorNamingTheFileAndTheRule) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = crop(ch2_part(80, 2, isc::VoxelType::I16, 7, -300), 60, 70, 24, 20);
  write_series(v, d + "/s", "--syntax rle");
  const std::string victim = d + "/s/IM00001";
  const Victim vf{d + "/s", victim, file_bytes(victim)};
  const std::vector<char>& good = vf.good;
  size_t length = 0;
  const size_t frag = first_fragment(good, &length);
  ASSERT_GT(frag, 0u);
  ASSERT_EQ(le32(good, frag), 2u) << "two segments, the high and the low bytes";
  ASSERT_EQ(le32(good, frag + 4), 64u);
  std::string e = vf.error([&](std::vector<char>* b) { put_le32(b, frag, 1); });
  EXPECT_NE(e.find(victim + ": the RLE fragment of frame 1"), std::string::npos) << e;
  EXPECT_NE(e.find("has 1 segments; BitsAllocated 16 with one sample per pixel needs 2 (PS3.5 G.2)"), std::string::npos) << e;
  e = vf.error([&](std::vector<char>* b) { put_le32(b, frag + 8, uint32_t(length + 10)); });
  EXPECT_NE(e.find("outside the fragment's"), std::string::npos) << e;
  e = vf.error([&](std::vector<char>* b) { put_le32(b, frag + 8, uint32_t(length - 2)); });
  EXPECT_NE(e.find("segment 2 is 2 bytes, fewer than the 8 that Rows x Columns = 480 bytes need"), std::string::npos) << e;
  // Segment 1 all no-op control bytes (-128): it codes nothing.
  e = vf.error([&](std::vector<char>* b) {
    for (size_t i = frag + 64; i < frag + le32(good, frag + 8); ++i) (*b)[i] = char(0x80);
  });
  EXPECT_NE(e.find(victim + ": RLE segment 1 (byte " + std::to_string(frag + 64)), std::string::npos) << e;
  EXPECT_NE(e.find("ends after 0 of its 480 bytes (Rows x Columns, PS3.5 G.3.2)"), std::string::npos) << e;
  // The pixel data not encapsulated, under the RLE transfer syntax.
  e = vf.error([&](std::vector<char>* b) {
    const char ts[] = "1.2.840.10008.1.2.1";  // explicit VR LE, same length padded with NUL
    const std::string rle = "1.2.840.10008.1.2.5";
    const auto it = std::search(b->begin(), b->end(), rle.begin(), rle.end());
    std::copy(ts, ts + sizeof ts - 1, it);
  });
  EXPECT_NE(e.find("encapsulated"), std::string::npos) << e;
  // Truncations (every one in the pixel data) and every byte of the pixel
  // data set to 0x80 or 0xFF: read or refused with an error naming the
  // file, never a crash.
  size_t refused = 0, read = 0;
  vf.truncate_and_overwrite(frag - 24, frag - 24, good.size(), {char(0x80), char(0xFF)}, &refused, &read);
  EXPECT_GT(refused, good.size() - frag);
  std::printf("  %zu broken files refused, %zu read\n", refused, read);
  sh("rm -rf '" + d + "'");
}

// Each file of series `from` compressed by `tool ARGS IN OUT` into `to`.
bool compress_series(const std::string& tool, const std::string& from, const std::string& to) {
  return sh("mkdir -p '" + to + "' && for f in '" + from + "'/*; do " + tool + " \"$f\" '" + to +
            "/'$(basename \"$f\") || exit 1; done") == 0;
}

// The two series the compressed-syntax tests start from, in d/u8 and d/i16:
// 3 slices of ch2 in 8 bits, and in 12-in-16 bits with junk high bits and a
// rescale; and what the reader makes of them uncompressed.
struct CodecSeries {
  isc::Volume v8, v16, plain8, plain16;
};
CodecSeries codec_series(const std::string& d) {
  CodecSeries c;
  c.v8 = ch2_part(75, 3);
  c.v16 = ch2_part(70, 3, isc::VoxelType::I16, 13, -1500);
  write_series(c.v8, d + "/u8", "");
  write_series(c.v16, d + "/i16", "--bits-stored 12 --garbage-high-bits --slope 2 --intercept -1024");
  c.plain8 = isc::convert::read_dicom_series(d + "/u8");
  c.plain16 = isc::convert::read_dicom_series(d + "/i16");
  return c;
}

// Lossless JPEG (ITU-T T.81 process 14) as DCMTK's and GDCM's encoders write
// it: every predictor, 8 and 12-in-16 bits with junk high bits, a point
// transform, an enhanced multi-frame file.
TEST(Dicom, LosslessJpegSeriesReadLikeTheirUncompressedSeries) {
  REQUIRE_INPUTS();
  if (sh("command -v dcmcjpeg > /dev/null") != 0) GTEST_SKIP() << "dcmcjpeg (Debian dcmtk) is absent";
  const std::string d = tmpdir();
  const CodecSeries cs = codec_series(d);
  const isc::Volume &v16 = cs.v16, &plain8 = cs.plain8, &plain16 = cs.plain16;
  const std::vector<std::string> options = {"+e1",         "+el +sv 1", "+el +sv 2", "+el +sv 3",
                                            "+el +sv 4",   "+el +sv 5", "+el +sv 6", "+el +sv 7"};
  for (size_t n = 0; n < options.size(); ++n) {
    const std::string o = options[n];
    ASSERT_TRUE(compress_series("dcmcjpeg " + o, d + "/u8", d + "/u8_" + std::to_string(n))) << o;
    ASSERT_TRUE(compress_series("dcmcjpeg " + o, d + "/i16", d + "/i16_" + std::to_string(n))) << o;
    EXPECT_TRUE(isc::convert::read_dicom_series(d + "/u8_" + std::to_string(n)).data == plain8.data) << o;
    const isc::Volume j16 = isc::convert::read_dicom_series(d + "/i16_" + std::to_string(n));
    EXPECT_TRUE(j16.data == plain16.data) << o;
    EXPECT_EQ(j16.scale_slope, 2) << o;
  }
  // Point transform 2: the low two bits are dropped by the encoder.
  ASSERT_TRUE(compress_series("dcmcjpeg +el +sv 7 +pt 2", d + "/u8", d + "/u8_pt"));
  const isc::Volume pt = isc::convert::read_dicom_series(d + "/u8_pt");
  ASSERT_EQ(pt.data.size(), plain8.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < pt.data.size(); ++i) differ += pt.data[i] != (plain8.data[i] & 0xFC);
  EXPECT_EQ(differ, 0u) << "point transform 2";
  EXPECT_EQ(pt.lossy, "lossless JPEG with point transform 2 (the low 2 bits dropped)");
  EXPECT_EQ(plain8.lossy, "");
  // An enhanced multi-frame file: one JPEG fragment per frame.
  write_series(v16, d + "/mf", "--multiframe");
  ASSERT_TRUE(compress_series("dcmcjpeg +el +sv 6", d + "/mf", d + "/mf_jpeg"));
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_jpeg").data == v16.data);
  if (sh("command -v gdcmconv > /dev/null") == 0) {
    ASSERT_TRUE(compress_series("gdcmconv -J", d + "/i16", d + "/gdcm"));
    EXPECT_TRUE(isc::convert::read_dicom_series(d + "/gdcm").data == plain16.data) << "GDCM's lossless JPEG";
  }
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, BrokenLosslessJpegIsAnErrorNamingTheFileAndTheRule) {
  REQUIRE_INPUTS();
  if (sh("command -v dcmcjpeg > /dev/null") != 0) GTEST_SKIP() << "dcmcjpeg (Debian dcmtk) is absent";
  const std::string d = tmpdir();
  const isc::Volume v = crop(ch2_part(80, 2, isc::VoxelType::I16, 7, -300), 60, 70, 24, 20);
  write_series(v, d + "/u", "");
  ASSERT_TRUE(compress_series("dcmcjpeg +el +sv 4", d + "/u", d + "/s"));
  const std::string victim = d + "/s/IM00001";
  const Victim vf{d + "/s", victim, file_bytes(victim)};
  const std::vector<char>& good = vf.good;
  size_t length = 0;
  const size_t frag = first_fragment(good, &length);
  ASSERT_GT(frag, 0u);
  ASSERT_EQ(uint8_t(good[frag]), 0xFF);
  ASSERT_EQ(uint8_t(good[frag + 1]), 0xD8) << "the fragment starts with SOI";
  const auto find = [&](uint8_t m) {
    for (size_t i = frag; i + 1 < frag + length; ++i)
      if (uint8_t(good[i]) == 0xFF && uint8_t(good[i + 1]) == m) return i;
    return size_t(0);
  };
  const size_t sof = find(0xC3), sos = find(0xDA), dht = find(0xC4);
  ASSERT_GT(sof, 0u);
  ASSERT_GT(sos, 0u);
  ASSERT_GT(dht, 0u);
  std::string e = vf.error([&](std::vector<char>* b) { (*b)[sof + 1] = char(0xC0); });
  EXPECT_NE(e.find(victim + ": JPEG (byte " + std::to_string(sof) + ") has frame header SOF0, not SOF3"), std::string::npos) << e;
  e = vf.error([&](std::vector<char>* b) { (*b)[sof + 6] = 0; });  // Y (lines) 20 -> 0
  EXPECT_NE(e.find("but Columns x Rows is 24 x 20"), std::string::npos) << e;
  // SOS: FF DA, Ls (2 bytes), Ns, Cs, Td/Ta, Ss, Se, Ah/Al.
  e = vf.error([&](std::vector<char>* b) { (*b)[sos + 7] = 0; });
  EXPECT_NE(e.find("has predictor (Ss) 0, not 1..7 (T.81 Table H.1)"), std::string::npos) << e;
  e = vf.error([&](std::vector<char>* b) { (*b)[sos + 6] = 0x30; });
  EXPECT_NE(e.find("uses Huffman table 3, which no DHT segment defines"), std::string::npos) << e;
  e = vf.error([&](std::vector<char>* b) { (*b)[frag + 1] = char(0xD9); });
  EXPECT_NE(e.find("does not start with the SOI marker"), std::string::npos) << e;
  // Truncations (every one in the JPEG data) and every JPEG byte set to 0x00
  // or 0xFF: read or refused with an error naming the file, never a crash.
  size_t refused = 0, read = 0;
  vf.truncate_and_overwrite(frag - 24, frag, frag + length, {char(0x00), char(0xFF)}, &refused, &read);
  EXPECT_GT(refused, length);
  std::printf("  %zu broken files refused, %zu read\n", refused, read);
  sh("rm -rf '" + d + "'");
}

// JPEG-LS (ISO/IEC 14495-1) and JPEG 2000 (ISO/IEC 15444-1) as DCMTK's and
// GDCM's encoders write them: lossless, the same voxels as the uncompressed
// series (8 and 12-in-16 bits with junk high bits, an enhanced multi-frame
// file); near-lossless JPEG-LS within its NEAR; lossy JPEG 2000 read.
TEST(Dicom, JpegLsAndJpeg2000SeriesReadLikeTheirUncompressedSeries) {
  REQUIRE_INPUTS();
  if (sh("command -v dcmcjpls > /dev/null && command -v gdcmconv > /dev/null") != 0)
    GTEST_SKIP() << "dcmcjpls (Debian dcmtk) or gdcmconv (libgdcm-tools) is absent";
  const std::string d = tmpdir();
  const CodecSeries cs = codec_series(d);
  const isc::Volume &v16 = cs.v16, &plain8 = cs.plain8, &plain16 = cs.plain16;
  ASSERT_TRUE(plain8.data == cs.v8.data);
  const std::vector<std::pair<std::string, std::string>> tools = {
      {"dcmcjpls", "DCMTK JPEG-LS"}, {"gdcmconv --jpegls", "GDCM JPEG-LS"}, {"gdcmconv --j2k", "GDCM JPEG 2000"}};
  for (size_t n = 0; n < tools.size(); ++n) {
    const std::string& t = tools[n].first;
    const std::string& what = tools[n].second;
    ASSERT_TRUE(compress_series(t, d + "/u8", d + "/u8_" + std::to_string(n))) << what;
    ASSERT_TRUE(compress_series(t, d + "/i16", d + "/i16_" + std::to_string(n))) << what;
    const isc::Volume c8 = isc::convert::read_dicom_series(d + "/u8_" + std::to_string(n));
    EXPECT_TRUE(c8.data == plain8.data) << what;
    EXPECT_EQ(c8.lossy, "") << what << ": lossless";
    const isc::Volume c16 = isc::convert::read_dicom_series(d + "/i16_" + std::to_string(n));
    EXPECT_TRUE(c16.data == plain16.data) << what;
    EXPECT_EQ(c16.scale_slope, 2) << what;
    EXPECT_EQ(c16.scale_inter, -1024) << what;
    EXPECT_EQ(c16.lossy, "") << what << ": lossless";
  }
  // An enhanced multi-frame file: one fragment per frame.
  write_series(v16, d + "/mf", "--multiframe");
  ASSERT_TRUE(compress_series("dcmcjpls", d + "/mf", d + "/mf_jls"));
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_jls").data == v16.data) << "multi-frame JPEG-LS";
  ASSERT_TRUE(compress_series("gdcmconv --j2k", d + "/mf", d + "/mf_j2k"));
  EXPECT_TRUE(isc::convert::read_dicom_series(d + "/mf_j2k").data == v16.data) << "multi-frame JPEG 2000";
  // Near-lossless JPEG-LS (transfer syntax .81), NEAR = 3: every voxel within 3.
  ASSERT_TRUE(compress_series("dcmcjpls +en +md 3", d + "/u8", d + "/u8_near"));
  const isc::Volume near = isc::convert::read_dicom_series(d + "/u8_near");
  ASSERT_EQ(near.data.size(), plain8.data.size());
  int worst = 0;
  size_t changed = 0;
  for (size_t i = 0; i < near.data.size(); ++i) {
    worst = std::max(worst, std::abs(int(near.data[i]) - int(plain8.data[i])));
    changed += near.data[i] != plain8.data[i];
  }
  EXPECT_LE(worst, 3) << "near-lossless JPEG-LS, NEAR 3";
  EXPECT_GT(changed, 0u) << "NEAR 3 changes some voxels";
  EXPECT_EQ(near.lossy, "JPEG-LS near-lossless (NEAR 3)");
  // Lossy JPEG 2000 (.91, the 9-7 wavelet): read, close to the voxels.
  ASSERT_TRUE(compress_series("gdcmconv --j2k --lossy -q 40", d + "/u8", d + "/u8_lossy"));
  const isc::Volume lossy = isc::convert::read_dicom_series(d + "/u8_lossy");
  ASSERT_EQ(lossy.data.size(), plain8.data.size());
  double sum = 0;
  for (size_t i = 0; i < lossy.data.size(); ++i) sum += std::abs(int(lossy.data[i]) - int(plain8.data[i]));
  EXPECT_LT(sum / double(lossy.data.size()), 4.0) << "lossy JPEG 2000 at 40 dB PSNR";
  // GDCM truncates the 5-3 wavelet's layers (the codestream alone cannot
  // tell), and says so in LossyImageCompression.
  EXPECT_EQ(lossy.lossy.rfind("LossyImageCompression (0028,2110) is 01", 0), 0u) << lossy.lossy;
  EXPECT_EQ(plain8.lossy, "");
  // isc encode names it on stderr and in the file's meta chunk (lossy_source).
  const std::string enc = "'" + std::string(ISC_BIN_DIR) + "/isc' encode '" + d + "/u8_near' --iso 60 -o '" + d +
                          "/near.isc' 2> '" + d + "/note.txt' > /dev/null";
  ASSERT_EQ(sh(enc), 0) << enc;
  std::ifstream note_in(d + "/note.txt");
  const std::string note((std::istreambuf_iterator<char>(note_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(note.find("isc: note: " + d + "/u8_near: the voxel values went through lossy compression (JPEG-LS "
                      "near-lossless (NEAR 3))"),
            std::string::npos)
      << note;
  const isc::File nf = isc::read_file(d + "/near.isc");
  bool tagged = false;
  for (const auto& kv : nf.metadata) tagged = tagged || (kv.first == "lossy_source" && kv.second == near.lossy);
  EXPECT_TRUE(tagged) << "meta lossy_source";
  sh("rm -rf '" + d + "'");
}

// A fragment's first byte pair m0 m1 at or after `from`, or 0.
size_t find_marker(const std::vector<char>& b, size_t from, size_t end, uint8_t m0, uint8_t m1) {
  for (size_t i = from; i + 1 < end; ++i)
    if (uint8_t(b[i]) == m0 && uint8_t(b[i + 1]) == m1) return i;
  return 0;
}

TEST(Dicom, BrokenJpegLsAndJpeg2000AreErrorsNamingTheFileAndTheRule) {
  REQUIRE_INPUTS();
  if (sh("command -v dcmcjpls > /dev/null && command -v gdcmconv > /dev/null") != 0)
    GTEST_SKIP() << "dcmcjpls (Debian dcmtk) or gdcmconv (libgdcm-tools) is absent";
  const std::string d = tmpdir();
  const isc::Volume v = crop(ch2_part(80, 2, isc::VoxelType::I16, 7, -300), 60, 70, 24, 20);
  write_series(v, d + "/u", "");
  struct Case {
    const char* tool;
    const char* codec;
    uint8_t m0, m1;  // the frame header marker: JPEG-LS SOF55, JPEG 2000 SIZ
    size_t y_at;     // the offset of the number of rows from it
  };
  // SOF55: FF F7, Lf (2), P (1), Y (2). SIZ: FF 51, Lsiz, Rsiz, Xsiz (4), Ysiz (4).
  for (const Case& c : {Case{"dcmcjpls", "JPEG-LS", 0xFF, 0xF7, 5}, Case{"gdcmconv --j2k", "JPEG 2000", 0xFF, 0x51, 10}}) {
    SCOPED_TRACE(c.codec);
    const std::string s = d + "/" + std::string(c.codec[5] == 'L' ? "jls" : "j2k");
    ASSERT_TRUE(compress_series(c.tool, d + "/u", s));
    const std::string victim = s + "/IM00001";
    const Victim vf{s, victim, file_bytes(victim)};
    const std::vector<char>& good = vf.good;
    size_t length = 0;
    const size_t frag = first_fragment(good, &length);
    ASSERT_GT(frag, 0u);
    const size_t hdr = find_marker(good, frag, frag + length, c.m0, c.m1);
    ASSERT_GT(hdr, 0u);
    // Rows 20 -> 21 in the frame header: not the frame the attributes announce.
    std::string e = vf.error([&](std::vector<char>* b) { (*b)[hdr + c.y_at + (c.m1 == 0x51 ? 3 : 1)] = 21; });
    EXPECT_NE(e.find(victim + " (" + c.codec + ", byte " + std::to_string(frag) + ")"), std::string::npos) << e;
    EXPECT_NE(e.find("not Columns x Rows = 24 x 20"), std::string::npos) << e;
    e = vf.error([&](std::vector<char>* b) { (*b)[frag] = 0; (*b)[frag + 1] = 0; });
    EXPECT_NE(e.find(victim), std::string::npos) << e;
    EXPECT_NE(e.find(c.m1 == 0x51 ? "starts with neither SOC and SIZ" : "(CharLS)"), std::string::npos) << e;
    // The pixel data cut to a few bytes: fewer than the bound allows.
    e = vf.error([&](std::vector<char>* b) {
      put_le32(b, frag - 4, 2);
      b->resize(frag + 2);
      const char end[] = {'\xFE', '\xFF', '\xDD', '\xE0', 0, 0, 0, 0};
      b->insert(b->end(), end, end + 8);
    });
    EXPECT_NE(e.find(victim), std::string::npos) << e;
    // Truncations (every one in the frame) and every byte of the frame set
    // to 0x00 or 0xFF: read or refused with an error naming the file, never
    // a crash.
    size_t refused = 0, read = 0;
    vf.truncate_and_overwrite(frag - 24, frag, frag + length, {char(0x00), char(0xFF)}, &refused, &read);
    EXPECT_GT(refused, length);
    std::printf("  %s: %zu broken files refused, %zu read\n", c.codec, refused, read);
  }
  sh("rm -rf '" + d + "'");
}

TEST(Dicom, EveryPydicomTestFileReadsOrIsRefusedWithAnError) {
  // pydicom's test files: real and crafted ones (big endian, implicit VR,
  // compressed, truncated, DICOMDIRs, reports, RT objects, private
  // sequences). Each one alone is a volume, or an isc::Error naming it.
  const std::string root = "/usr/lib/python3/dist-packages/pydicom/data/test_files";
  if (!exists(root)) GTEST_SKIP() << root << " is absent (Debian python3-pydicom)";
  const std::string list = tmpdir() + "/files.txt";
  ASSERT_EQ(sh("find '" + root + "' -type f | sort > '" + list + "'"), 0);
  std::ifstream in(list);
  size_t files = 0, volumes = 0;
  for (std::string f; std::getline(in, f);) {
    ++files;
    try {
      const isc::Volume v = isc::convert::read_dicom_series(f);
      EXPECT_GE(v.dims[2], 2u) << f;
      EXPECT_EQ(v.data.size(), v.voxel_count() * isc::voxel_size(v.type)) << f;
      ++volumes;
    } catch (const isc::Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(root, 0), 0u) << f << ": the message does not start with a file name: " << m;
    }
  }
  EXPECT_GT(files, 100u);
  EXPECT_GT(volumes, 0u) << "the CT5N and MR series of dicomdirtests read";
  std::printf("  %zu files: %zu read as volumes, the others refused\n", files, volumes);
  sh("rm -rf '" + list.substr(0, list.find_last_of('/')) + "'");
}

TEST(Dicom, EncodeTakesADirectoryAndPhysicalIsovalues) {
  REQUIRE_INPUTS();
  const std::string d = tmpdir();
  const isc::Volume v = ch2_part(70, 20, isc::VoxelType::I16, 1, 0);
  write_series(v, d + "/s", "--slope 1 --intercept -1024 --modality MR --description 'ch2 slab'");
  const std::string isc = std::string(ISC_BIN_DIR) + "/isc";
  ASSERT_EQ(sh(isc + " encode " + d + "/s -o " + d + "/a.isc --iso -994 --physical --quiet"), 0);
  const isc::File f = isc::read_file(d + "/a.isc");
  ASSERT_EQ(f.surfaces.size(), 1u);
  EXPECT_EQ(f.surfaces[0].isovalue, 30) << "-994 physical = 30 stored (intercept -1024)";
  EXPECT_EQ(f.grid.dims, v.dims);
  bool modality = false, description = false, source = false;
  for (const auto& kv : f.metadata) {
    modality |= kv.first == "modality" && kv.second == "MR";
    description |= kv.first == "description" && kv.second == "ch2 slab";
    source |= kv.first == "source" && kv.second == "s";
  }
  EXPECT_TRUE(modality && description && source);
  // The same surface as the volume itself gives (same voxels; the affine only differs in sign conventions).
  isc::EncodeOptions o;
  o.isovalues = {30};
  const isc::File g = isc::encode(v, o);
  EXPECT_EQ(f.surfaces[0].edge_count, g.surfaces[0].edge_count);
  EXPECT_EQ(f.surfaces[0].point_count, g.surfaces[0].point_count);
  EXPECT_EQ(f.surfaces[0].stream[0], g.surfaces[0].stream[0]);
  EXPECT_EQ(f.surfaces[0].stream[2], g.surfaces[0].stream[2]);
  // --series on a volume file is a usage error; an unknown series an input error.
  EXPECT_EQ(sh(isc + " encode " + kCh2 + " -o " + d + "/b.isc --iso 30 --series 1.2 --quiet 2> /dev/null"), 1);
  EXPECT_EQ(sh(isc + " encode " + d + "/s -o " + d + "/c.isc --iso 30 --series 1.2 --quiet 2> /dev/null"), 2);
  sh("rm -rf '" + d + "'");
}

}  // namespace

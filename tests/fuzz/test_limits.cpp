// Resource limits of the readers (issue 7, spec §9 and §1.3): a small hostile
// input cannot make a reader allocate more than a stated bound.
//
// This executable replaces the global operator new/delete (all non-aligned
// forms) with counting versions and records the peak of live heap bytes while
// a reader runs. The bounds, for an input of n bytes:
//   - volume readers (NIfTI, NRRD, MetaImage, VTI): at most
//       kVolumeBound(n) = 2 MiB + 1040 n bytes
//     The voxel buffer is allocated only after the declared size has been
//     checked against the input: at most n bytes for uncompressed data, at
//     most 1032 n + 4096 for zlib/gzip data (deflate cannot expand more than
//     1032:1); headers are capped at 1 MiB and held once.
//   - the .isc reader + decoder, for a grid whose slices are small
//     (10 nx ny bytes, the per-slice term of §9, is the decoder's and is not
//     exercised here): every stream's raw_size is checked against 1032 x its
//     compressed size before it is inflated, so a declared E or P far beyond
//     the data costs nothing: kIscBound(n) = 2 MiB + 1100 n here.
//   - mesh readers (glTF, OBJ, VRML): accessor, buffer and index sizes are
//     checked against the bytes at hand, and instancing (glTF nodes, VRML
//     USE) is budgeted: at most max(2^22, 16 n) vertices + triangles for glTF
//     (accessors without a bufferView: at most max(2^20, 16 n) elements) and
//     64 (n + 1024) for VRML, so kMeshBound(n) = 256 MiB + 2048 n (12-byte
//     vertices and triangles, 24-byte transient accessor values, vector growth).
//   - the DICOM series reader (converters): every file's pixel data is checked
//     against its Rows x Columns x BitsAllocated before the volume is
//     allocated, and one file is held at a time: kVolumeBound(n) of the
//     files' total n bytes.
// Every hostile input must also be rejected with isc::Error (never a crash).
#include <gtest/gtest.h>
#include <zlib.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "format/bytes.h"
#include "format/container.h"
#include "isc/isc.h"
#include "isc/volume.h"
#include "../zlib_util.h"
#ifdef ISC_HAVE_CONVERT
#include "isc/convert/dicom.h"
#include "isc/convert/mesh_import.h"
#endif

// ------------------------------------------------------------ counting heap
namespace {
std::atomic<size_t> g_live{0}, g_peak{0};
constexpr size_t kHeader = 16;  // keeps malloc's 16-byte alignment

void* counted_alloc(size_t n, bool nothrow) {
  void* raw = std::malloc(n + kHeader);
  if (!raw) {
    if (nothrow) return nullptr;
    throw std::bad_alloc();
  }
  std::memcpy(raw, &n, sizeof n);
  const size_t live = g_live.fetch_add(n) + n;
  size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return static_cast<char*>(raw) + kHeader;
}

void counted_free(void* p) noexcept {
  if (!p) return;
  void* raw = static_cast<char*>(p) - kHeader;
  size_t n;
  std::memcpy(&n, raw, sizeof n);
  g_live.fetch_sub(n);
  std::free(raw);
}
}  // namespace

void* operator new(size_t n) { return counted_alloc(n, false); }
void* operator new[](size_t n) { return counted_alloc(n, false); }
void* operator new(size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, true); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, true); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, size_t) noexcept { counted_free(p); }
void operator delete[](void* p, size_t) noexcept { counted_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_free(p); }

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

constexpr size_t kMiB = size_t(1) << 20;
size_t kVolumeBound(size_t n) { return 2 * kMiB + 1040 * n; }
size_t kIscBound(size_t n) { return 2 * kMiB + 1100 * n; }
size_t kMeshBound(size_t n) { return 256 * kMiB + 2048 * n; }

// Runs f, which must throw isc::Error, and returns the peak of heap bytes
// allocated on top of what was live when it started.
size_t peak_of_failing(const std::function<void()>& f, std::string* message) {
  const size_t base = g_live.load();
  g_peak.store(base);
  bool threw = false;
  try {
    f();
  } catch (const isc::Error& e) {
    threw = true;
    *message = e.what();
  }
  EXPECT_TRUE(threw) << "the hostile input was accepted";
  return g_peak.load() - base;
}

class Limits : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ISC_LIMITS_TMP) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string write(const std::string& name, const Bytes& b) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    return p;
  }
  std::string write(const std::string& name, const std::string& s) { return write(name, Bytes(s.begin(), s.end())); }

  // The file at `path` (n bytes) must be rejected within `bound` bytes of heap.
  void expect_bounded(const std::string& path, size_t bound, const std::function<void()>& read,
                      const std::string& must_mention) {
    const size_t n = size_t(fs::file_size(path));
    std::string msg;
    const size_t peak = peak_of_failing(read, &msg);
    EXPECT_LE(peak, bound) << path << " (" << n << " bytes) made the reader allocate " << peak << " bytes; " << msg;
    EXPECT_NE(msg.find(must_mention), std::string::npos) << msg;
    std::printf("  %s: %zu bytes in, peak heap %zu bytes (bound %zu): %s\n", fs::path(path).filename().c_str(), n,
                peak, bound, msg.substr(0, 160).c_str());
  }
  void expect_volume_bounded(const std::string& path, const std::string& must_mention) {
    const size_t n = size_t(fs::file_size(path));
    expect_bounded(path, kVolumeBound(n), [&] { (void)isc::read_volume(path); }, must_mention);
  }

  fs::path dir_;
};

Bytes gzip_bytes(const Bytes& in) { return isc::test::gzip_bytes(in, 9); }
Bytes zlib_bytes(const Bytes& in) { return isc::test::zlib_bytes(in, 9); }

// A NIfTI-1 single-file header (348 bytes + 4 bytes extension flag) with the given dims, u8.
Bytes nifti_header(int16_t nx, int16_t ny, int16_t nz) {
  Bytes h(352, 0);
  isc::detail::put_u32(h, 0, 348);
  const int16_t dim[8] = {3, nx, ny, nz, 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) isc::detail::put_u16(h, 40 + 2 * i, uint16_t(dim[i]));
  isc::detail::put_u16(h, 70, 2);  // datatype u8
  isc::detail::put_u16(h, 72, 8);  // bitpix
  const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1}, vox_offset = 352;
  std::memcpy(&h[76], pixdim, sizeof pixdim);
  std::memcpy(&h[108], &vox_offset, 4);
  std::memcpy(&h[344], "n+1", 4);
  return h;
}

TEST_F(Limits, NiftiDeclaringSixteenGiB) {
  // 32768 x 32768 x 16 u8 = 2^34 voxels (the reader's limit), no data.
  expect_volume_bounded(write("huge.nii", nifti_header(32767, 32767, 16)), "bytes");
}

TEST_F(Limits, NiftiGzipDeclaringSixteenGiB) {
  expect_volume_bounded(write("huge.nii.gz", gzip_bytes(nifti_header(32767, 32767, 16))), "gzip");
}

TEST_F(Limits, NiftiGzipDeclaringWhatTheDataCouldHold) {
  // 64^3 u8 = 256 KiB declared; the gzip data is short, so the reader may
  // allocate the voxels (within 1032:1 of the input) but must then fail.
  Bytes raw = nifti_header(64, 64, 64);
  raw.resize(raw.size() + 200000, 0);
  Bytes gz = gzip_bytes(raw);
  gz.resize(gz.size() / 2);  // truncated stream
  expect_volume_bounded(write("short.nii.gz", gz), "gzip");
}

// An MRC2014 header (1024 bytes, little-endian) with the given sizes and mode
// and `nsymbt` bytes of extended header declared.
Bytes mrc_header(int32_t nx, int32_t ny, int32_t nz, int32_t mode, int32_t nsymbt = 0) {
  Bytes h(1024, 0);
  const int32_t w[] = {nx, ny, nz, mode};
  for (int i = 0; i < 4; ++i) isc::detail::put_u32(h, size_t(4 * i), uint32_t(w[i]));
  const float cella[3] = {10, 10, 10}, cellb[3] = {90, 90, 90};
  std::memcpy(&h[40], cella, sizeof cella);
  std::memcpy(&h[52], cellb, sizeof cellb);
  for (int i = 0; i < 3; ++i) isc::detail::put_u32(h, size_t(64 + 4 * i), uint32_t(i + 1));
  isc::detail::put_u32(h, 92, uint32_t(nsymbt));
  std::memcpy(&h[208], "MAP ", 4);
  h[212] = h[213] = 0x44;
  return h;
}

TEST_F(Limits, MrcDeclaringSixtyFourGiB) {
  // 32767 x 32767 x 16 float32 (the reader's voxel limit), no data.
  expect_volume_bounded(write("huge.mrc", mrc_header(32767, 32767, 16, 2)), "truncated");
}

TEST_F(Limits, MrcFloat16DeclaringHuge) {
  // binary16 needs a second buffer: neither may be allocated for data that is not there.
  expect_volume_bounded(write("huge_half.mrc", mrc_header(32767, 32767, 16, 12)), "truncated");
}

TEST_F(Limits, MrcExtendedHeaderPastTheEnd) {
  expect_volume_bounded(write("ext.mrc", mrc_header(4, 4, 4, 2, 0x7FFFFFFF)), "NSYMBT");
}

TEST_F(Limits, MrcGzipDeclaringHuge) {
  expect_volume_bounded(write("huge.mrc.gz", gzip_bytes(mrc_header(32767, 32767, 16, 2))), "gzip");
}

TEST_F(Limits, CubeDeclaringHuge) {
  // 2000^3 points declared in a 200-byte cube file: refused before the voxels are allocated.
  const std::string text = "c\nc\n    1 0 0 0\n 2000 1 0 0\n 2000 0 1 0\n 2000 0 0 1\n    8 0 0 0 0\n1 2 3\n";
  expect_volume_bounded(write("huge.cube", Bytes(text.begin(), text.end())), "bytes of text can hold");
}

TEST_F(Limits, VtkLegacyDeclaringHuge) {
  // 32768 x 32768 x 16 doubles declared in a 150-byte file, plain and gzip: refused before allocating.
  const std::string text =
      "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 32768 32768 16\n"
      "POINT_DATA 17179869184\nSCALARS s double\nLOOKUP_TABLE default\n1234";
  expect_volume_bounded(write("huge.vtk", Bytes(text.begin(), text.end())), "rest of the file can hold");
  expect_volume_bounded(write("huge.vtk.gz", gzip_bytes(Bytes(text.begin(), text.end()))), "gzip data can hold");
}

TEST_F(Limits, DxDeclaringHuge) {
  // 32768 x 32768 x 16 points declared in a 200-byte OpenDX file: refused before allocating.
  const std::string text =
      "object 1 class gridpositions counts 32768 32768 16\norigin 0 0 0\ndelta 1 0 0\ndelta 0 1 0\ndelta 0 0 1\n"
      "object 3 class array type float rank 0 items 17179869184 data follows\n1 2 3\n";
  expect_volume_bounded(write("huge.dx", Bytes(text.begin(), text.end())), "rest of the file can hold");
}

TEST_F(Limits, NrrdDeclaringHugeRaw) {
  expect_volume_bounded(
      write("huge.nrrd", std::string("NRRD0004\ntype: double\ndimension: 3\nsizes: 32768 32768 16\nencoding: raw\nendian: little\n\n") +
                             std::string(64, 'x')),
      "truncated");
}

TEST_F(Limits, NrrdDeclaringHugeGzip) {
  std::string s = "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 30000 30000 10\nencoding: gzip\nendian: big\n\n";
  const Bytes gz = gzip_bytes(Bytes(1000, 0));
  s.append(gz.begin(), gz.end());
  expect_volume_bounded(write("huge_gz.nrrd", s), "gzip");
}

TEST_F(Limits, NrrdHugeByteSkip) {
  expect_volume_bounded(write("skip.nrrd", std::string("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                                                       "encoding: gzip\nbyte skip: 9000000000000\n\n") +
                                               std::string(32, '\0')),
                        "skip");
}

TEST_F(Limits, MetaImageDeclaringHugeRaw) {
  expect_volume_bounded(write("huge.mha", "ObjectType = Image\nNDims = 3\nDimSize = 32768 32768 16\n"
                                          "ElementType = MET_DOUBLE\nElementDataFile = LOCAL\n" +
                                              std::string(100, '\1')),
                        "truncated");
}

TEST_F(Limits, MetaImageDeclaringHugeCompressed) {
  const Bytes z = zlib_bytes(Bytes(2000, 7));
  std::string s = "ObjectType = Image\nNDims = 3\nDimSize = 20000 20000 20\nElementType = MET_FLOAT\n"
                  "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) +
                  "\nElementDataFile = LOCAL\n";
  s.append(z.begin(), z.end());
  expect_volume_bounded(write("huge_z.mha", s), "zlib");
}

std::string vti_doc(const std::string& extent, const std::string& array, const std::string& attrs = "") {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\"" + attrs +
         ">\n<ImageData WholeExtent=\"" + extent + "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"" +
         extent + "\">\n<PointData Scalars=\"v\">\n" + array + "\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
}

TEST_F(Limits, VtiAsciiDeclaringHuge) {
  expect_volume_bounded(
      write("huge_ascii.vti", vti_doc("0 32767 0 32767 0 15", "<DataArray type=\"Float64\" Name=\"v\" format=\"ascii\">"
                                                              "1 2 3 4 5 6 7 8</DataArray>")),
      "values");
}

TEST_F(Limits, VtiBinaryDeclaringHuge) {
  // base64 of a UInt32 header declaring 2^32 - 1 bytes, then 8 bytes.
  expect_volume_bounded(write("huge_bin.vti", vti_doc("0 32767 0 32767 0 3", "<DataArray type=\"UInt8\" Name=\"v\" "
                                                                              "format=\"binary\">/////wAAAAAAAAAA"
                                                                              "</DataArray>")),
                        "declares");
}

TEST_F(Limits, VtiCompressedDeclaringHugeBlocks) {
  // header_type UInt64: nblocks = 1, block size = 2^34, last = 0, csize = 8, then 8 bytes.
  Bytes h;
  for (uint64_t w : {uint64_t(1), uint64_t(1) << 34, uint64_t(0), uint64_t(8), uint64_t(0)}) {
    for (int s = 0; s < 8; ++s) h.push_back(uint8_t(w >> (8 * s)));
  }
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (size_t i = 0; i < h.size(); i += 3) {
    const uint32_t v = uint32_t(h[i]) << 16 | uint32_t(i + 1 < h.size() ? h[i + 1] : 0) << 8 |
                       uint32_t(i + 2 < h.size() ? h[i + 2] : 0);
    enc += b64[v >> 18 & 63];
    enc += b64[v >> 12 & 63];
    enc += i + 1 < h.size() ? b64[v >> 6 & 63] : '=';
    enc += i + 2 < h.size() ? b64[v & 63] : '=';
  }
  expect_volume_bounded(
      write("huge_zlib.vti", vti_doc("0 32767 0 32767 0 15",
                                     "<DataArray type=\"UInt8\" Name=\"v\" format=\"binary\">" + enc + "</DataArray>",
                                     " header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"")),
      "zlib");
}

// ---- .isc: declared counts and raw sizes far beyond the bytes at hand.
isc::File small_file() {
  isc::Volume v;
  v.dims = {4, 4, 4};
  v.type = isc::VoxelType::U8;
  v.data.resize(64);
  for (size_t i = 0; i < 64; ++i) v.data[i] = uint8_t((i * 37) & 0xff);
  isc::EncodeOptions o;
  o.isovalues = {100};
  o.codec = isc::Codec::Deflate;  // the bounds below are those of codec 1 (§6.1)
  return isc::encode(v, o);
}

void expect_isc_bounded(const isc::File& f, const std::string& must_mention) {
  const Bytes bytes = isc::detail::write_buffer_unchecked(f);
  std::string msg;
  const size_t peak = peak_of_failing(
      [&] {
        const isc::File g = isc::read_buffer(bytes.data(), bytes.size(), "hostile.isc");
        for (size_t i = 0; i < g.surfaces.size(); ++i) (void)isc::decode(g, i);
      },
      &msg);
  EXPECT_LE(peak, kIscBound(bytes.size())) << msg;
  EXPECT_NE(msg.find(must_mention), std::string::npos) << msg;
  std::printf("  %zu bytes in, peak heap %zu bytes (bound %zu): %s\n", bytes.size(), peak, kIscBound(bytes.size()),
              msg.substr(0, 160).c_str());
}

TEST(LimitsIsc, DeclaredEdgeCountFarBeyondTheStreams) {
  isc::File f = small_file();
  // A grid with small slices but 2^27 points (64 x 64 x 32768), so that the
  // counts below pass the header rules of §6 and only the streams can refute them.
  f.grid.dims = {64, 64, 32768};
  isc::Surface& s = f.surfaces.at(0);
  s.point_count = (uint32_t(1) << 27) - 1;  // P <= N - 1 (§6)
  s.edge_count = uint32_t(1) << 28;          // E = 2^28 <= 3P, the limit of §9
  s.triangle_count = uint32_t(1) << 29;      // T <= 4E
  s.raw_size[1] = s.point_count;             // §6.3: one symbol per point
  s.raw_size[2] = s.edge_count;              // one t-value byte per edge (m = 8)
  expect_isc_bounded(f, "raw_size");
}

TEST(LimitsIsc, DeclaredOctreeFarBeyondItsStream) {
  isc::File f = small_file();
  isc::Surface& s = f.surfaces.at(0);
  s.raw_size[0] = 0x7fffffff;
  expect_isc_bounded(f, "octree");
}

#ifdef ISC_HAVE_CONVERT
void expect_mesh_bounded(Limits* t, const std::string& path, const std::string& must_mention) {
  (void)t;
  const size_t n = size_t(fs::file_size(path));
  std::string msg;
  const size_t peak = peak_of_failing([&] { (void)isc::convert::import_mesh(path); }, &msg);
  EXPECT_LE(peak, kMeshBound(n)) << path << ": " << msg;
  EXPECT_NE(msg.find(must_mention), std::string::npos) << msg;
  std::printf("  %s: %zu bytes in, peak heap %zu bytes (bound %zu): %s\n", fs::path(path).filename().c_str(), n, peak,
              kMeshBound(n), msg.substr(0, 160).c_str());
}

// A DICOM file (explicit VR little endian) of a slice at z claiming Rows x
// Columns 32-bit pixels, with only four bytes of pixel data.
Bytes dicom_slice(double z, uint16_t rows, uint16_t columns) {
  Bytes b(128, 0);
  const auto add = [&b](const std::string& s) { b.insert(b.end(), s.begin(), s.end()); };
  const auto el = [&](uint16_t g, uint16_t e, const char* vr, std::string value) {
    if (value.size() % 2) value.push_back(std::string(vr) == "UI" ? '\0' : ' ');
    const uint8_t h[8] = {uint8_t(g), uint8_t(g >> 8), uint8_t(e), uint8_t(e >> 8), uint8_t(vr[0]), uint8_t(vr[1]),
                          uint8_t(value.size()), uint8_t(value.size() >> 8)};
    b.insert(b.end(), h, h + 8);
    add(value);
  };
  const auto us = [](uint16_t v) { return std::string{char(v & 0xFF), char(v >> 8)}; };
  add("DICM");
  el(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1");
  el(0x0020, 0x000E, "UI", "1.2.3");
  el(0x0020, 0x0032, "DS", "0\\0\\" + std::to_string(z));
  el(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
  el(0x0028, 0x0010, "US", us(rows));
  el(0x0028, 0x0011, "US", us(columns));
  el(0x0028, 0x0030, "DS", "1\\1");
  el(0x0028, 0x0100, "US", us(32));
  el(0x0028, 0x0103, "US", us(0));
  const uint8_t px[12] = {0xE0, 0x7F, 0x10, 0x00, 'O', 'W', 0, 0, 4, 0, 0, 0};
  b.insert(b.end(), px, px + 12);
  b.insert(b.end(), 4, 0x11);
  return b;
}

TEST_F(Limits, DicomRowsAndColumnsFarBeyondThePixelData) {
  // Two slices of 32768 x 1024 32-bit pixels claimed (256 MiB for the
  // volume), four bytes each there.
  write("a.dcm", dicom_slice(0, 1024, 32768));
  const std::string b = write("b.dcm", dicom_slice(1, 1024, 32768));
  const size_t n = 2 * size_t(fs::file_size(b));
  std::string msg;
  const std::string folder = fs::path(b).parent_path().string();
  const size_t peak = peak_of_failing([&] { (void)isc::convert::read_dicom_series(folder); }, &msg);
  EXPECT_LE(peak, kVolumeBound(n)) << msg;
  EXPECT_NE(msg.find("PixelData (7FE0,0010) has 4 bytes"), std::string::npos) << msg;
  std::printf("  %zu bytes in, peak heap %zu bytes (bound %zu): %s\n", n, peak, kVolumeBound(n), msg.substr(0, 160).c_str());
}

const char* kGltfHead =
    "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],";

TEST_F(Limits, GltfAccessorCountFarBeyondItsBuffer) {
  const std::string doc = std::string(kGltfHead) +
                          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1000000000,"
                          "\"type\":\"VEC3\"}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":12}],"
                          "\"buffers\":[{\"uri\":\"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA\","
                          "\"byteLength\":12}]}";
  expect_mesh_bounded(this, write("count.gltf", doc), "accessor");
}

TEST_F(Limits, GltfSparseOrViewlessAccessorFarBeyondTheFile) {
  // An accessor without a bufferView is all zeros (glTF 3.6.2.1): its count
  // is not backed by any bytes and must still be bounded.
  const std::string doc = std::string(kGltfHead) +
                          "\"accessors\":[{\"componentType\":5126,\"count\":1000000000,\"type\":\"VEC3\"}]}";
  expect_mesh_bounded(this, write("viewless.gltf", doc), "accessor");
}

TEST_F(Limits, GltfBufferLengthFarBeyondTheFile) {
  const std::string doc = std::string(kGltfHead) +
                          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1,\"type\":\"VEC3\"}],"
                          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":12}],"
                          "\"buffers\":[{\"uri\":\"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA\","
                          "\"byteLength\":2000000000}]}";
  expect_mesh_bounded(this, write("buffer.gltf", doc), "");
}

TEST_F(Limits, GltfInstancingManyVerticesOneTriangle) {
  // Regression (found by the limits review, fixed in gltf_reader.cpp): a mesh
  // of 2^20 vertices (an accessor without bufferView) and one triangle,
  // instanced by 200 nodes, once expanded a 3 KB file to 200 x 2^20 vertices
  // (2.4 GiB of positions): the instancing budget counted triangles only.
  std::string nodes, refs;
  for (int i = 0; i < 200; ++i) {
    nodes += std::string(i ? "," : "") + "{\"mesh\":0}";
    refs += std::string(i ? "," : "") + std::to_string(i);
  }
  const std::string doc =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[" + refs + "]}],\"nodes\":[" + nodes +
      "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
      "\"accessors\":[{\"componentType\":5126,\"count\":1048576,\"type\":\"VEC3\"},"
      "{\"bufferView\":0,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteLength\":6}],"
      "\"buffers\":[{\"uri\":\"data:application/octet-stream;base64,AAABAAIA\",\"byteLength\":6}]}";
  expect_mesh_bounded(this, write("instancing.gltf", doc), "instancing");
}

TEST_F(Limits, VrmlUseInstancing) {
  // DEF/USE doubling: each level USEs the previous one twice (2^24 copies).
  std::string s = "#VRML V2.0 utf8\nDEF L0 Shape { geometry IndexedFaceSet { coord Coordinate { point [ "
                  "0 0 0, 1 0 0, 0 1 0, 1 1 0 ] } coordIndex [ 0 1 2 -1, 1 3 2 -1 ] } }\n";
  for (int i = 1; i <= 24; ++i) {
    s += "DEF L" + std::to_string(i) + " Transform { translation 1 0 0 children [ USE L" + std::to_string(i - 1) +
         " Transform { translation 0 1 0 children USE L" + std::to_string(i - 1) + " } ] }\n";
  }
  expect_mesh_bounded(this, write("use.wrl", s), "instancing");
}

TEST_F(Limits, VrmlIndexFarBeyondTheCoordinates) {
  expect_mesh_bounded(this,
                      write("index.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { "
                                         "point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2000000000 -1 ] } }\n"),
                      "2000000000");
}

TEST_F(Limits, StlBinaryCountFarBeyondTheFile) {
  // A binary header declaring 2^28 triangles over a 134-byte file: refused by
  // the size rule before anything is allocated for the triangles.
  Bytes b(84, ' ');
  isc::detail::put_u32(b, 80, uint32_t(1) << 28);
  b.resize(134, 0);
  expect_mesh_bounded(this, write("count.stl", b), "268435456 triangles");
}

TEST_F(Limits, VtkMeshCountsFarBeyondTheFile) {
  // 2^28 points, and 2^40 connectivity values, declared in files of a hundred bytes.
  expect_mesh_bounded(this, write("points.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n"
                                                "POINTS 268435456 double\n0123456789"),
                      "rest of the file can hold");
  expect_mesh_bounded(this, write("cells.vtk", "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\n"
                                               "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 1099511627776\n"
                                               "OFFSETS vtktypeint64\n0 1099511627776\nCONNECTIVITY vtktypeint64\n0 1 2\n"),
                      "rest of the file can hold");
}

TEST_F(Limits, PlyCountsFarBeyondTheFile) {
  // 2^28 vertices, and a face of 2^32 - 1 indices, declared in files of a few hundred bytes.
  expect_mesh_bounded(this, write("count.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 268435456\n"
                                               "property float x\nproperty float y\nproperty float z\nend_header\n1234"),
                      "bytes after the header can hold");
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  b += std::string(36, '\0') + "\xff\xff\xff\xff" + std::string(12, '\0');
  expect_mesh_bounded(this, write("face.ply", b), "ends within face 0 index");
}

TEST_F(Limits, ObjIndexFarBeyondTheVertices) {
  expect_mesh_bounded(this, write("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2000000000\n"), "2000000000");
}
#endif

}  // namespace

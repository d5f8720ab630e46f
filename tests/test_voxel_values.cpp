// Codec 2 with stream 2 as voxel values (spec §6.4.8, surface_flags bit 1):
// the values at the ends of the crossed edges decode to the volume's q-values
// for every small integer type, m and --close; the writer keeps them exactly
// when they are shorter (§6.4.7) and only for sources that allow them; every
// reading and decoding rule of §6 rule 5, §6.4.6 and §6.4.8 is checked.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>

#include "codec/codelist.h"
#include "codec/voxel_values.h"
#include "format/container.h"
#include "codelist_checks.h"
#include "mesh_checks.h"

namespace isc {
namespace {

using test::make_volume;

EncodeOptions opts(double iso, int m, bool close, bool values, Codec codec = Codec::Context) {
  EncodeOptions o;
  o.isovalues = {iso};
  o.tbits = m;
  o.codec = codec;
  o.close = close;
  o.voxel_values = values;
  return o;
}

// A ball and a slab of type T spanning [lo, hi], with uniform noise of
// `noise` (in units of the range) so that the end values are not smooth.
template <class T>
Volume field(VoxelType type, double lo, double hi, double noise, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  return make_volume<T>(14, 11, 9, type, [&](uint32_t i, uint32_t j, uint32_t k) {
    const double r = std::sqrt((i - 6.2) * (i - 6.2) + (j - 5.1) * (j - 5.1) + (k - 4.3) * (k - 4.3));
    double f = std::max(1.0 / (1.0 + std::exp(1.3 * (r - 3.5))), k == 8 ? 0.9 : 0.0);
    f = std::clamp(f + noise * u(rng), 0.0, 1.0);
    return std::round(lo + f * (hi - lo));
  });
}

struct Source {
  const char* name;
  Volume vol;
  double iso;  // between lo and hi
};

std::vector<Source> sources(double noise) {
  std::mt19937 rng(uint32_t(17 + noise * 1000));
  return {{"u8", field<uint8_t>(VoxelType::U8, 0, 255, noise, rng), 127.5},
          {"i8", field<int8_t>(VoxelType::I8, -128, 127, noise, rng), -3},
          {"u16", field<uint16_t>(VoxelType::U16, 100, 64000, noise, rng), 30000.25},
          {"i16", field<int16_t>(VoxelType::I16, -1024, 3071, noise, rng), 300}};
}

// The source value at coded grid point (i, j, k), as the encoder reads it.
detail::VoxelValueFn values_of(const Volume& vol, bool close) {
  const int64_t o = close ? 1 : 0;
  return [&vol, o](uint32_t i, uint32_t j, uint32_t k) {
    return vol.value(size_t(i - o) + size_t(vol.dims[0]) * (size_t(j - o) + size_t(vol.dims[1]) * size_t(k - o)));
  };
}

File through_bytes(const File& f) {
  const std::vector<uint8_t> b = write_buffer(f);
  return read_buffer(b.data(), b.size(), "vv.isc");
}

// §6.4.8: stream 2 as voxel values, used whether or not it is the shorter,
// decodes to the code list and the mesh of the prediction modes.
TEST(VoxelValues, DecodeToTheVolumesQValues) {
  int cases = 0;
  for (double noise : {0.0, 0.3})
    for (const Source& src : sources(noise))
      for (int m : {1, 4, 8, 12, 16})
        for (bool close : {false, true}) {
          SCOPED_TRACE(std::string(src.name) + " noise " + std::to_string(noise) + " m=" + std::to_string(m) +
                       (close ? " --close" : ""));
          const File fp = encode(src.vol, opts(src.iso, m, close, false));
          const Surface& sp = fp.surfaces[0];
          ASSERT_GT(sp.point_count, 0u);
          const detail::CodeList list = detail::decode_code_list(fp.grid, sp, "prediction");
          const std::vector<uint8_t> vv = detail::voxel_values_encode(fp.grid, list, src.iso, m, sp.origin_inside,
                                                                      values_of(src.vol, close));
          ASSERT_FALSE(vv.empty());
          File fv = fp;
          fv.surfaces[0].stream[2] = vv;
          fv.surfaces[0].voxel_values = true;
          const File g = through_bytes(fv);
          ASSERT_TRUE(g.surfaces[0].voxel_values);
          const detail::CodeList d = detail::decode_code_list(g.grid, g.surfaces[0], "voxel values");
          test::expect_same_code_list(d, list);
          const Mesh a = decode(fp, 0), b = decode(g, 0);
          test::expect_same_mesh(b, a);
          ++cases;
        }
  EXPECT_EQ(cases, 80);
}

// §6.4.7: the writer sets voxel_values exactly when that stream is shorter
// than the kept prediction mode; streams 0 and 1 and the mesh do not change.
TEST(VoxelValues, WriterKeepsThemExactlyWhenShorter) {
  int kept[2] = {0, 0};
  for (double noise : {0.0, 0.3})
    for (const Source& src : sources(noise))
      for (int m : {2, 4, 8, 16})
        for (bool close : {false, true}) {
          SCOPED_TRACE(std::string(src.name) + " m=" + std::to_string(m) + (close ? " --close" : ""));
          const File fp = encode(src.vol, opts(src.iso, m, close, false));
          const File fv = encode(src.vol, opts(src.iso, m, close, true));
          const Surface &sp = fp.surfaces[0], &sv = fv.surfaces[0];
          EXPECT_FALSE(sp.voxel_values);
          EXPECT_EQ(sv.stream[0], sp.stream[0]);
          EXPECT_EQ(sv.stream[1], sp.stream[1]);
          EXPECT_EQ(sv.raw_size, sp.raw_size);
          const detail::CodeList list = detail::decode_code_list(fp.grid, sp, "prediction");
          const std::vector<uint8_t> vv = detail::voxel_values_encode(fp.grid, list, src.iso, m, sp.origin_inside,
                                                                      values_of(src.vol, close));
          if (vv.size() < sp.stream[2].size()) {
            EXPECT_TRUE(sv.voxel_values);
            EXPECT_EQ(sv.stream[2], vv);
          } else {
            EXPECT_FALSE(sv.voxel_values);
            EXPECT_EQ(sv.stream[2], sp.stream[2]);
          }
          ++kept[sv.voxel_values];
          const Mesh a = decode(fp, 0), b = decode(through_bytes(fv), 0);
          test::expect_same_mesh(b, a);
        }
  // Both outcomes occur (prediction wins at small m, voxel values at m = 16).
  EXPECT_GT(kept[0], 0);
  EXPECT_GT(kept[1], 0);
}

// §6.4.7: only codec 2, only integer sources of at most 16 bits, and not with
// voxel_values = false; the encoder gives up on values that are not integers.
TEST(VoxelValues, OnlyForSmallIntegerSources) {
  std::mt19937 rng(5);
  const Volume u8 = field<uint8_t>(VoxelType::U8, 0, 255, 0.3, rng);
  ASSERT_TRUE(encode(u8, opts(127.5, 16, false, true)).surfaces[0].voxel_values);  // the control
  EXPECT_FALSE(encode(u8, opts(127.5, 16, false, false)).surfaces[0].voxel_values);
  EXPECT_FALSE(encode(u8, opts(127.5, 16, false, true, Codec::Deflate)).surfaces[0].voxel_values);
  const Volume u32 = field<uint32_t>(VoxelType::U32, 0, 255, 0.3, rng);
  const Volume i32 = field<int32_t>(VoxelType::I32, 0, 255, 0.3, rng);
  const Volume f32 = field<float>(VoxelType::F32, 0, 255, 0.3, rng);
  for (const Volume* v : {&u32, &i32, &f32}) EXPECT_FALSE(encode(*v, opts(127.5, 16, false, true)).surfaces[0].voxel_values);
  // Values that are not integers (a float source) cannot be coded as distances.
  const File f = encode(f32, opts(127.5, 16, false, false));
  const detail::CodeList list = detail::decode_code_list(f.grid, f.surfaces[0], "f32");
  const detail::VoxelValueFn whole = values_of(f32, false);
  const detail::VoxelValueFn quarter = [&](uint32_t i, uint32_t j, uint32_t k) { return whole(i, j, k) + 0.25; };
  EXPECT_FALSE(detail::voxel_values_encode(f.grid, list, 127.5, 16, f.surfaces[0].origin_inside, whole).empty());
  EXPECT_TRUE(detail::voxel_values_encode(f.grid, list, 127.5, 16, f.surfaces[0].origin_inside, quarter).empty());
}

// Recomputes the CRC of the chunk whose frame starts at `at` (§4).
void fix_chunk_crc(std::vector<uint8_t>& b, size_t at) {
  const uint32_t len = uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
  const uint32_t crc = uint32_t(crc32(0L, b.data() + at + 4, uInt(len + 4)));
  for (int n = 0; n < 4; ++n) b[at + 8 + len + size_t(n)] = uint8_t(crc >> (8 * n));
}

struct Failure {
  ErrorCode code = ErrorCode::Io;
  int64_t offset = -1;
  std::string what;
};

Failure failure(const std::vector<uint8_t>& bytes, bool decode_too) {
  try {
    const File f = read_buffer(bytes.data(), bytes.size(), "edited.isc");
    if (decode_too) decode(f, 0);
  } catch (const Error& e) {
    return {e.code(), e.offset(), e.what()};
  }
  ADD_FAILURE() << "no error";
  return {};
}

File voxel_file() {
  std::mt19937 rng(9);
  const File f = encode(field<uint8_t>(VoxelType::U8, 0, 255, 0.3, rng), opts(127.5, 16, false, true));
  EXPECT_TRUE(f.surfaces[0].voxel_values);
  return f;
}

// §6 rule 5: the flag needs codec 2 and |c| <= 2^31; bits 2-7 stay reserved.
TEST(VoxelValues, ReadingRules) {
  const File base = voxel_file();
  const std::vector<uint8_t> bytes = write_buffer(base);
  const int64_t surf = int64_t(std::search(bytes.begin(), bytes.end(), std::begin("SURF"), std::end("SURF") - 1) -
                               bytes.begin()) + 4;  // the SURF payload
  auto edited = [&](const std::function<void(std::vector<uint8_t>&)>& e) {
    std::vector<uint8_t> b = bytes;
    e(b);
    fix_chunk_crc(b, size_t(surf) - 8);
    return b;
  };
  Failure f = failure(edited([&](std::vector<uint8_t>& b) { b[size_t(surf) + 9] = 1; }), false);
  EXPECT_EQ(f.code, ErrorCode::SurfaceReserved);
  EXPECT_EQ(f.offset, surf + 10);
  EXPECT_NE(f.what.find("voxel_values"), std::string::npos) << f.what;
  f = failure(edited([&](std::vector<uint8_t>& b) { b[size_t(surf) + 10] |= 4; }), false);
  EXPECT_EQ(f.code, ErrorCode::SurfaceReserved);
  for (double c : {2147483648.5, -2147483649.0, 1e300}) {
    f = failure(edited([&](std::vector<uint8_t>& b) {
                  uint64_t u;
                  std::memcpy(&u, &c, 8);
                  for (int n = 0; n < 8; ++n) b[size_t(surf) + size_t(n)] = uint8_t(u >> (8 * n));
                }),
                false);
    EXPECT_EQ(f.code, ErrorCode::SurfaceIsovalue) << c;
    EXPECT_EQ(f.offset, surf);
  }
  // |c| = 2^31 itself is allowed (the surface then has no crossing of these values, and decodes).
  File at = base;
  at.surfaces[0].isovalue = -2147483648.0;
  EXPECT_NO_THROW(read_buffer(write_buffer(at).data(), write_buffer(at).size()));
}

// §6.4.6 and §6.4.8: stream 2 is decoded after the structure; its range
// decoder's errors name the t-value stream and its byte.
TEST(VoxelValues, DecodingRules) {
  const File base = voxel_file();
  File cut = base;
  cut.surfaces[0].stream[2].pop_back();
  Failure f = failure(write_buffer(cut), true);
  EXPECT_EQ(f.code, ErrorCode::StreamCorrupt);
  EXPECT_NE(f.what.find("t-value stream"), std::string::npos) << f.what;
  EXPECT_NE(f.what.find("cut short"), std::string::npos) << f.what;
  File extra = base;
  extra.surfaces[0].stream[2].push_back(0);
  f = failure(write_buffer(extra), true);
  EXPECT_EQ(f.code, ErrorCode::StreamCorrupt);
  EXPECT_NE(f.what.find("after the last byte"), std::string::npos) << f.what;
  const File r = read_buffer(write_buffer(extra).data(), write_buffer(extra).size());
  EXPECT_EQ(f.offset, r.surfaces[0].stream_offset[2] + int64_t(extra.surfaces[0].stream[2].size()) - 1);
  // §6.4.2 rule 1 still comes first: the range decoder of stream 2 starts before the walk.
  File tiny = base;
  tiny.surfaces[0].stream[2].resize(3);
  tiny.surfaces[0].stream[0].push_back(0);  // a stream-0 error the walk would report later
  f = failure(write_buffer(tiny), true);
  EXPECT_EQ(f.code, ErrorCode::StreamCorrupt);
  EXPECT_NE(f.what.find("t-value stream"), std::string::npos) << f.what;
  // A structure error comes before every error inside stream 2 (decoded after the walk).
  File both = cut;
  ++both.surfaces[0].point_count;
  ++both.surfaces[0].raw_size[1];
  f = failure(write_buffer(both), true);
  EXPECT_EQ(f.code, ErrorCode::OctreeCount) << f.what;
  // The voxel-value stream read as a prediction stream (flag cleared) is not
  // the same surface: it fails or decodes other q-values, never silently the same.
  File flagless = base;
  flagless.surfaces[0].voxel_values = false;
  try {
    const detail::CodeList a = detail::decode_code_list(base.grid, base.surfaces[0], "a");
    const detail::CodeList b = detail::decode_code_list(flagless.grid, flagless.surfaces[0], "b");
    EXPECT_NE(a.tcodes, b.tcodes);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::StreamCorrupt) << e.what();
  }
}

// §6.4.8 sides on an inconsistent edge set (the three codec2_voxels_inconsistent
// vectors of conformance/): stream 2 is read to its end with the signs of
// §10.4's paths; an edge whose ends have the same path sign gets q = 0; then
// §10.4 rejects the edge set. In the corner vector some crossed edges have
// ends of the same path sign, and the path signs of column 0 (from the
// y-edges) differ from those through the z-edges from the slice below, which
// a decoder must not use.
TEST(VoxelValues, InconsistentEdgeSetsTakeTheSidesOfTheSpecPaths) {
  for (const char* name : {"row", "column", "corner"}) {
    SCOPED_TRACE(name);
    const std::string path =
        std::string(ISC_SOURCE_DIR) + "/conformance/invalid/codec2_voxels_inconsistent_" + name + ".isc";
    const File f = read_file(path);
    ASSERT_TRUE(f.surfaces[0].voxel_values);
    const detail::CodeList l = detail::decode_code_list(f.grid, f.surfaces[0], path);  // stream 2 to its end
    const uint32_t nx = f.grid.dims[0], ny = f.grid.dims[1], nz = f.grid.dims[2];
    const auto at = [&](uint32_t i, uint32_t j, uint32_t k) { return size_t(i) + nx * (size_t(j) + ny * size_t(k)); };
    std::vector<uint8_t> sym(size_t(nx) * ny * nz, 0), S(sym.size(), 0), Z(sym.size(), 0);
    for (size_t p = 0; p < l.points.size(); ++p) sym[at(l.points[p][0], l.points[p][1], l.points[p][2])] = l.symbols[p];
    for (uint32_t k = 0; k < nz; ++k)
      for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
          S[at(i, j, k)] = i > 0   ? uint8_t(S[at(i - 1, j, k)] ^ (sym[at(i - 1, j, k)] & 1))
                           : j > 0 ? uint8_t(S[at(0, j - 1, k)] ^ ((sym[at(0, j - 1, k)] >> 1) & 1))
                           : k > 0 ? uint8_t(S[at(0, 0, k - 1)] ^ (sym[at(0, 0, k - 1)] >> 2))
                                   : uint8_t(f.surfaces[0].origin_inside);
          // Column 0 through z-edges instead (rows as before).
          Z[at(i, j, k)] = i > 0   ? uint8_t(Z[at(i - 1, j, k)] ^ (sym[at(i - 1, j, k)] & 1))
                           : k > 0 ? uint8_t(Z[at(0, j, k - 1)] ^ (sym[at(0, j, k - 1)] >> 2))
                           : j > 0 ? uint8_t(Z[at(0, j - 1, k)] ^ ((sym[at(0, j - 1, k)] >> 1) & 1))
                                   : uint8_t(f.surfaces[0].origin_inside);
        }
    size_t t = 0, same_side = 0;
    for (size_t p = 0; p < l.points.size(); ++p)
      for (int a = 0; a < 3; ++a) {
        if (!(l.symbols[p] & (1 << a))) continue;
        const auto& q = l.points[p];
        const size_t w0 = at(q[0], q[1], q[2]), w1 = at(q[0] + (a == 0), q[1] + (a == 1), q[2] + (a == 2));
        if (S[w0] == S[w1]) {
          ++same_side;
          EXPECT_EQ(l.tcodes[t], 0) << "edge " << t;
        } else {
          EXPECT_GT(l.tcodes[t], 0) << "edge " << t;  // the ball's values never cross at t = 0 exactly
        }
        ++t;
      }
    if (std::string(name) == "corner") {
      EXPECT_GT(same_side, 0u);
      EXPECT_NE(S, Z);
    }
    try {
      decode(f, 0);
      ADD_FAILURE() << "decodes";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::EdgeSetInconsistent) << e.what();
    }
  }
}

// Real volumes (skipped without them): the 16-bit CT at m = 16 and the 8-bit
// MRI at m = 8 take voxel values, and decode to the volume's code list.
TEST(VoxelValues, RealVolumesAtTheirBitDepth) {
  struct Case {
    std::string path;
    double iso;
    int m;
  };
  const std::string shared = ISC_SHARED_DATA;
  const Case cases[] = {{shared + "/headsq.vti", 500, 16}, {"/usr/share/mricron/templates/ch2.nii.gz", 30, 8}};
  int tested = 0;
  for (const Case& c : cases) {
    if (!std::ifstream(c.path)) continue;
    SCOPED_TRACE(c.path);
    const Volume vol = read_volume(c.path);
    for (bool close : {false, true}) {
      const File f1 = encode(vol, opts(c.iso, c.m, close, false, Codec::Deflate));
      const File f2 = through_bytes(encode(vol, opts(c.iso, c.m, close, true)));
      EXPECT_TRUE(f2.surfaces[0].voxel_values);
      const detail::CodeList a = detail::decode_code_list(f1.grid, f1.surfaces[0], "deflate");
      const detail::CodeList b = detail::decode_code_list(f2.grid, f2.surfaces[0], "voxel values");
      test::expect_same_code_list(b, a);
      ++tested;
    }
  }
  if (tested == 0) GTEST_SKIP() << "no real volume present (mricron-data, ../shared/data)";
}

}  // namespace
}  // namespace isc

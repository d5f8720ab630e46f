// Codec 2, "context" (spec §6.4): round trips against codec 1 for every m,
// golden bytes of a tiny file, the t-value mode of lossless real volumes, and
// every error path of the codec-2 decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "codec/codelist.h"
#include "codec/context.h"
#include "codec/context_coder.h"
#include "format/container.h"
#include "codelist_checks.h"
#include "mesh_checks.h"

namespace isc {
namespace {

using test::make_volume;

// Stream 2 by prediction only (§6.4.5): these tests are about modes 0 and 1;
// tests/test_voxel_values.cpp covers §6.4.8.
EncodeOptions opts(double iso, int tbits, Codec codec, bool close = false) {
  EncodeOptions o;
  o.isovalues = {iso};
  o.tbits = tbits;
  o.codec = codec;
  o.close = close;
  o.voxel_values = false;
  return o;
}

// Smooth blobs plus noise: surfaces with large flat parts, thin parts and
// several components, so that every prediction class of §6.4.5 occurs.
Volume blobs(uint32_t nx, uint32_t ny, uint32_t nz, std::mt19937& rng, double noise) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double cx[3], cy[3], cz[3], r[3];
  for (int b = 0; b < 3; ++b) {
    cx[b] = u(rng) * nx, cy[b] = u(rng) * ny, cz[b] = u(rng) * nz;
    r[b] = 1.5 + u(rng) * 0.4 * std::min({nx, ny, nz});
  }
  return make_volume<uint8_t>(nx, ny, nz, VoxelType::U8, [&](uint32_t i, uint32_t j, uint32_t k) {
    double v = 0;
    for (int b = 0; b < 3; ++b) {
      double d = std::sqrt((i - cx[b]) * (i - cx[b]) + (j - cy[b]) * (j - cy[b]) + (k - cz[b]) * (k - cz[b]));
      v = std::max(v, 128.0 + 30.0 * (r[b] - d));
    }
    return std::clamp(v + noise * (u(rng) - 0.5), 0.0, 255.0);
  });
}

// File offset of the first byte of stream k of surface 0 in `bytes`.
int64_t stream_offset(const std::vector<uint8_t>& bytes, int k) {
  File f = read_buffer(bytes.data(), bytes.size());
  return f.surfaces[0].stream_offset[k];
}

// §6.4.5 the t-value mode of a non-empty codec-2 surface: the first decision
// of stream 2, with a fresh model (p = 1/2), is 1 iff the stream's first four
// bytes, big-endian, are at least 0xFFFF * 0x8000 (§6.4.2). -1 when stream 2
// is shorter than the 4 bytes it must have.
int tvalue_mode(const Surface& s) {
  const std::vector<uint8_t>& b = s.stream[2];
  if (b.size() < 4) return -1;
  const uint32_t code = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | b[3];
  return code >= 0xFFFFu * 0x8000u ? 1 : 0;
}

// Rewrites a file whose surface 0 was edited (streams, sizes, counts); the
// framing (lengths, CRC) is recomputed, every other rule is left as edited.
std::vector<uint8_t> rewrite(const File& f) { return detail::write_buffer_unchecked(f); }

struct Failure {
  ErrorCode code;
  int64_t offset;
  std::string what;
};

Failure decode_failure(const std::vector<uint8_t>& bytes) {
  try {
    File f = read_buffer(bytes.data(), bytes.size(), "edited.isc");
    decode(f, 0);
  } catch (const Error& e) {
    return {e.code(), e.offset(), e.what()};
  }
  ADD_FAILURE() << "decoding succeeded";
  return {ErrorCode::Io, -1, ""};
}

// §6.4: the same volume through both codecs gives the same code list and the
// same mesh, for every m, with and without --close.
TEST(Context, RoundTripEqualsDeflateForEveryM) {
  std::mt19937 rng(2026);
  int modes[2] = {0, 0};
  for (int m = 1; m <= 16; ++m) {
    for (int rep = 0; rep < 6; ++rep) {
      const bool close = rep % 2 == 1;
      uint32_t nx = 2 + rng() % 14, ny = 2 + rng() % 14, nz = 2 + rng() % 14;
      if (rep == 4) nx = 2, ny = 2 + rng() % 3, nz = 2;  // depth 1..2: few or no node bits
      Volume vol = blobs(nx, ny, nz, rng, rep == 5 ? 255.0 : 20.0);
      const double iso = 128.0;
      File f1 = encode(vol, opts(iso, m, Codec::Deflate, close));
      File f2 = encode(vol, opts(iso, m, Codec::Context, close));
      const Surface& s1 = f1.surfaces[0];
      const Surface& s2 = f2.surfaces[0];
      SCOPED_TRACE("m=" + std::to_string(m) + " rep=" + std::to_string(rep) + " dims " + std::to_string(nx) + "x" +
                   std::to_string(ny) + "x" + std::to_string(nz));
      EXPECT_EQ(s2.codec, Codec::Context);
      EXPECT_EQ(s2.point_count, s1.point_count);
      EXPECT_EQ(s2.edge_count, s1.edge_count);
      EXPECT_EQ(s2.triangle_count, s1.triangle_count);
      EXPECT_EQ(s2.raw_size, s1.raw_size) << "raw sizes are those of §6.3 for both codecs";
      std::vector<uint8_t> bytes = write_buffer(f2);
      File g = read_buffer(bytes.data(), bytes.size());
      EXPECT_EQ(write_buffer(g), bytes);
      detail::CodeList a = detail::decode_code_list(f1.grid, s1, "deflate");
      detail::CodeList b = detail::decode_code_list(g.grid, g.surfaces[0], "context");
      test::expect_same_code_list(b, a);
      Mesh ma = decode(f1, 0), mb = decode(g, 0);
      EXPECT_EQ(mb.positions, ma.positions);
      EXPECT_EQ(mb.triangles, ma.triangles);
      if (s2.point_count > 0) {
        const int mode = tvalue_mode(s2);
        ASSERT_GE(mode, 0) << "stream 2 is shorter than 4 bytes";
        modes[mode]++;
      } else {
        EXPECT_EQ(s2.stream[0].size() + s2.stream[1].size() + s2.stream[2].size(), 0u);
      }
    }
  }
  EXPECT_GT(modes[0], 0) << "t-value mode 0 (prediction) never chosen";
  EXPECT_GT(modes[1], 0) << "t-value mode 1 (bit tree) never chosen";
}

// §6.4.5 mode 1 on real 8-bit volumes: the bit trees chosen by the
// prediction learn the shape of each distribution, skew included, and at
// m = 8 (lossless t-values) keep the frequent values that a zero background
// makes; the residual of mode 0 does neither, so the writer picks mode 1 at
// m = 4 and at m = 8 (with one tree for all q-values it picked mode 0 at
// m = 4). The decoded code list is the volume's.
TEST(Context, RealEightBitVolumesTakeThePredictedTreeMode) {
  struct Case {
    std::string path;
    double iso;
  };
  const std::string shared = ISC_SHARED_DATA;
  const Case cases[] = {{"/usr/share/mricron/templates/ch2.nii.gz", 30}, {shared + "/fuel.nii.gz", 50}};
  int tested = 0;
  for (const Case& c : cases) {
    if (!std::ifstream(c.path)) continue;
    const Volume vol = read_volume(c.path);
    for (int m : {4, 8}) {
      SCOPED_TRACE(c.path + " m=" + std::to_string(m));
      const File f1 = encode(vol, opts(c.iso, m, Codec::Deflate));
      const File f2 = encode(vol, opts(c.iso, m, Codec::Context));
      const Surface& s2 = f2.surfaces[0];
      EXPECT_EQ(tvalue_mode(s2), 1) << "mode bit 0: the writer found mode 0 shorter";
      const std::vector<uint8_t> bytes = write_buffer(f2);
      const File g = read_buffer(bytes.data(), bytes.size());
      const detail::CodeList a = detail::decode_code_list(f1.grid, f1.surfaces[0], "deflate");
      const detail::CodeList b = detail::decode_code_list(g.grid, g.surfaces[0], "context");
      test::expect_same_code_list(b, a);
      ++tested;
    }
  }
  if (tested == 0) GTEST_SKIP() << "no real 8-bit volume present (mricron-data, ../shared/data)";
}

// §6.4.7: the writer codes stream 2 in both t-value modes and keeps the
// shorter, mode 0 on a tie. Each candidate is a valid stream 2 on its own:
// with streams 0 and 1 it decodes to the code list, and its mode bit names its
// mode. raw_size[0] (§6.3) comes from the walk's count of §10.1 node bits and
// equals codec 1's.
TEST(Context, WriterKeepsTheShorterOfBothModes) {
  std::mt19937 rng(11);
  int kept[2] = {0, 0};
  for (double noise : {0.0, 6.0, 40.0})
    for (int m : {1, 3, 4, 8, 12, 16}) {
      SCOPED_TRACE("noise " + std::to_string(noise) + " m=" + std::to_string(m));
      const Volume vol = blobs(23, 19, 17, rng, noise);
      const File f1 = encode(vol, opts(128.0, m, Codec::Deflate));
      const File f2 = encode(vol, opts(128.0, m, Codec::Context));
      const detail::CodeList list = detail::decode_code_list(f1.grid, f1.surfaces[0], "deflate");
      ASSERT_GT(list.points.size(), 0u);
      const detail::ContextCandidates c = detail::context_encode_candidates(f1.grid.dims, list, m);
      const Surface& s2 = f2.surfaces[0];
      EXPECT_EQ(s2.stream[0], c.octree);
      EXPECT_EQ(s2.stream[1], c.symbols);
      const int keep = c.tvalues[1].size() < c.tvalues[0].size() ? 1 : 0;
      EXPECT_EQ(s2.stream[2], c.tvalues[keep]);
      EXPECT_EQ(tvalue_mode(s2), keep);
      ++kept[keep];
      EXPECT_EQ(s2.raw_size, f1.surfaces[0].raw_size);
      EXPECT_EQ(uint64_t(s2.raw_size[0]), (c.octree_bits + 7) / 8);
      for (int mode = 0; mode < 2; ++mode) {
        Surface s = s2;
        s.stream[2] = c.tvalues[mode];
        EXPECT_EQ(tvalue_mode(s), mode);
        const detail::CodeList d = detail::decode_code_list(f2.grid, s, "mode " + std::to_string(mode));
        test::expect_same_code_list(d, list);
      }
    }
  // Both outcomes occur on these surfaces, so the comparison is exercised both ways.
  EXPECT_GT(kept[0], 0);
  EXPECT_GT(kept[1], 0);
}

TEST(Context, EncodingIsDeterministicAndSmallerThanDeflate) {
  std::mt19937 rng(7);
  Volume vol = blobs(40, 36, 30, rng, 4.0);
  std::vector<uint8_t> x = write_buffer(encode(vol, opts(128.0, 4, Codec::Context)));
  std::vector<uint8_t> y = write_buffer(encode(vol, opts(128.0, 4, Codec::Context)));
  EXPECT_EQ(x, y);
  std::vector<uint8_t> z = write_buffer(encode(vol, opts(128.0, 4, Codec::Deflate)));
  EXPECT_LT(x.size(), z.size());
}

// Grids whose faces are too large for the dense block-line tables use the
// sparse ones (libisc/src/codec/context.cpp; here 1025 x 1025 block lines
// along x against a budget of 2^15 + 16 per stream byte); the result is the same.
TEST(Context, HugeFaceGrid) {
  Volume vol = make_volume<uint8_t>(2, 2049, 2049, VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    double d = std::sqrt(double(i) * i + (j - 1000.0) * (j - 1000.0) + (k - 7.0) * (k - 7.0));
    return d < 5.3 ? 200 : 0;
  });
  File f1 = encode(vol, opts(100.0, 4, Codec::Deflate));
  File f2 = encode(vol, opts(100.0, 4, Codec::Context));
  ASSERT_GT(f2.surfaces[0].edge_count, 0u);
  Mesh a = decode(f1, 0), b = decode(f2, 0);
  EXPECT_EQ(b.positions, a.positions);
  EXPECT_EQ(b.triangles, a.triangles);
}

// The decoder sizes its point arrays from the stream bytes (8 points per
// byte, §6.4.6) and grows them when a surface needs more: a flat surface
// costs far less than a bit per point, so its 90,000 points take many
// doublings from the first guess. Points, symbols and mesh are those of
// codec 1.
TEST(Context, PointArraysGrowPastTheFirstGuess) {
  Volume vol = make_volume<uint8_t>(300, 300, 40, VoxelType::U8,
                                    [](uint32_t, uint32_t, uint32_t k) { return k >= 20 ? 200 : 0; });
  File f1 = encode(vol, opts(100.0, 4, Codec::Deflate));
  File f2 = encode(vol, opts(100.0, 4, Codec::Context));
  const Surface& s = f2.surfaces[0];
  ASSERT_EQ(s.point_count, 90000u);
  const size_t bytes = s.stream[0].size() + s.stream[1].size() + s.stream[2].size();
  ASSERT_LT(8 * bytes + 64, size_t(s.point_count) / 8) << "the first guess must be far too small";
  detail::CodeList a = detail::decode_code_list(f1.grid, f1.surfaces[0], "deflate");
  detail::CodeList b = detail::decode_code_list(f2.grid, s, "context");
  EXPECT_EQ(b.points, a.points);
  EXPECT_EQ(b.symbols, a.symbols);
  EXPECT_EQ(b.tcodes, a.tcodes);
  Mesh ma = decode(f1, 0), mb = decode(f2, 0);
  EXPECT_EQ(mb.positions, ma.positions);
  EXPECT_EQ(mb.triangles, ma.triangles);
}

// §6.4.7 golden bytes: the §13 example volume with codec 2. The Python
// reference decoder (conformance/reference/isc_ref.py) decodes these same
// bytes; the conformance vector valid/codec2_example.isc holds them.
TEST(Context, GoldenBytesOfTheWorkedExample) {
  Volume v = make_volume<uint8_t>(3, 3, 3, VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    return (i == 1 && j == 1 && k == 1) ? 200 : 0;
  });
  File f = encode(v, opts(100.0, 4, Codec::Context));
  const Surface& s = f.surfaces[0];
  EXPECT_EQ(s.raw_size, (std::array<uint32_t, 3>{2, 4, 6}));
  EXPECT_EQ(s.stream[0], (std::vector<uint8_t>{0x7F, 0xFF, 0x80, 0x00}));
  EXPECT_EQ(s.stream[1], (std::vector<uint8_t>{0x06, 0x10, 0x53, 0xAB, 0x00}));
  EXPECT_EQ(s.stream[2], (std::vector<uint8_t>{0x13, 0xFF, 0x80, 0x00}));
  Mesh m = decode(f, 0);
  Mesh ref = decode(encode(v, opts(100.0, 4, Codec::Deflate)), 0);
  EXPECT_EQ(m.positions, ref.positions);
  EXPECT_EQ(m.triangles, ref.triangles);
}

// §6.4.2 range coder: an encoded bit sequence decodes to itself, reading
// exactly the bytes written; the first byte of the classic coder is dropped.
TEST(Context, RangeCoderRoundTripAndExactLength) {
  std::mt19937 rng(99);
  for (int len : {0, 1, 7, 1000, 100000}) {
    std::vector<int> bits(static_cast<size_t>(len)), ctx(static_cast<size_t>(len));
    for (int i = 0; i < len; ++i) {
      ctx[size_t(i)] = int(rng() % 5);
      bits[size_t(i)] = int(rng() % 100) < 3 + 20 * ctx[size_t(i)];  // skewed, per context
    }
    detail::RangeEncoder enc;
    detail::BitModel em[5], dm[5];
    for (int i = 0; i < len; ++i) enc.encode(em[ctx[size_t(i)]], bits[size_t(i)]);
    std::vector<uint8_t> out = enc.finish();
    ASSERT_GE(out.size(), 4u);
    detail::RangeDecoder dec(out.data(), out.size(), 100, "test stream");
    for (int i = 0; i < len; ++i) ASSERT_EQ(dec.decode(dm[ctx[size_t(i)]]), bits[size_t(i)]) << "bit " << i;
    EXPECT_NO_THROW(dec.finish());
    EXPECT_EQ(dec.offset(), int64_t(100 + out.size()));
    for (int k = 0; k < 5; ++k) EXPECT_EQ(dm[k].p, em[k].p);
  }
}

// §6.4.1: the probability stays in 1..65535 whatever the input.
TEST(Context, ModelStaysInRange) {
  // §6.4.1: both estimates and their mean stay in 1..65535 however long a run
  // of one bit lasts; the fast estimate follows a change within a few bits.
  detail::BitModel a, b;
  for (int i = 0; i < 100000; ++i) {
    detail::update_model(a, 0);
    detail::update_model(b, 1);
    ASSERT_GE(b.p, 1);
    ASSERT_GE(b.f, 1);
    ASSERT_GE(b.s, 1);
    ASSERT_EQ(a.p, (uint32_t(a.f) + a.s) >> 1);
  }
  EXPECT_EQ(a.n, detail::kSlowLimit);
  EXPECT_GT(a.p, 65000);
  EXPECT_LT(b.p, 600);
  // After a long run of 0s, four 1s bring the fast estimate below one half:
  // weight 1/6 per bit from the fifth update on.
  for (int i = 0; i < 4; ++i) detail::update_model(a, 1);
  EXPECT_LT(a.f, 32768);
  EXPECT_GT(a.s, 32768);
  EXPECT_EQ(a.p, (uint32_t(a.f) + a.s) >> 1);
}

// §6.4.1 as the spec writes it, against the branch-free update of the coder:
// every estimate 1..65535 (as f, with s running the other way) at every
// count n and after either bit.
TEST(Context, ModelUpdateIsThePseudocodeForEveryState) {
  for (int n = 0; n <= detail::kSlowLimit; ++n)
    for (uint32_t f = 1; f <= 65535; ++f)
      for (int b = 0; b < 2; ++b) {
        const uint32_t s = 65536 - f;
        detail::BitModel m;
        m.f = uint16_t(f);
        m.s = uint16_t(s);
        m.p = uint16_t((f + s) >> 1);
        m.n = uint8_t(n);
        detail::update_model(m, b);
        const uint32_t wf = 65536 / uint32_t(std::min(n, 4) + 2), ws = 65536 / uint32_t(n + 2);
        uint32_t ef = f, es = s;
        if (b == 1) {
          ef = ef - ((ef * wf) >> 16);
          es = es - ((es * ws) >> 16);
        } else {
          ef = ef + (((65536 - ef) * wf) >> 16);
          es = es + (((65536 - es) * ws) >> 16);
        }
        ASSERT_EQ(m.f, ef) << "n " << n << " f " << f << " bit " << b;
        ASSERT_EQ(m.s, es) << "n " << n << " s " << s << " bit " << b;
        ASSERT_EQ(m.p, (ef + es) >> 1) << "n " << n << " f " << f << " bit " << b;
        ASSERT_EQ(m.n, std::min(n + 1, 128)) << "n " << n;
      }
}

class ContextErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(5);
    vol_ = blobs(12, 11, 10, rng, 10.0);
    file_ = encode(vol_, opts(128.0, 4, Codec::Context));
    ASSERT_GT(file_.surfaces[0].point_count, 20u);
    bytes_ = write_buffer(file_);
    for (int k = 0; k < 3; ++k) off_[k] = stream_offset(bytes_, k);
  }
  // The error lies inside stream k (or at its end).
  void expect_in_stream(const Failure& f, const std::vector<uint8_t>& edited, int k) {
    int64_t lo = stream_offset(edited, k);
    File g = read_buffer(edited.data(), edited.size());
    EXPECT_GE(f.offset, lo) << f.what;
    EXPECT_LE(f.offset, lo + int64_t(g.surfaces[0].stream[k].size())) << f.what;
    EXPECT_NE(f.what.find("edited.isc"), std::string::npos) << f.what;
    EXPECT_NE(f.what.find("§6.4"), std::string::npos) << f.what;
  }
  Volume vol_;
  File file_;
  std::vector<uint8_t> bytes_;
  int64_t off_[3] = {0, 0, 0};
};

TEST_F(ContextErrors, TruncatedStream) {
  for (int k = 0; k < 3; ++k) {
    File f = file_;
    f.surfaces[0].stream[k].pop_back();
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
    EXPECT_NE(e.what.find("cut short"), std::string::npos) << e.what;
    expect_in_stream(e, b, k);
  }
}

// §6.4.6: the first rule broken in the walk is reported, and the walk takes
// each point's q-values right after its symbol. The decoder reads the
// structure first and the q-values after; when both break, the one the walk
// meets first must win: stream 2 cut to half against stream 1 cut at its
// end, and the other way round.
TEST_F(ContextErrors, WalkOrderDecidesBetweenStructureAndQValueErrors) {
  ASSERT_GE(file_.surfaces[0].stream[1].size(), 8u);
  ASSERT_GE(file_.surfaces[0].stream[2].size(), 8u);
  for (int early : {2, 1}) {
    const int late = early == 2 ? 1 : 2;
    File f = file_;
    auto& se = f.surfaces[0].stream[early];
    se.resize(se.size() / 2);
    f.surfaces[0].stream[late].pop_back();
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
    EXPECT_NE(e.what.find("cut short"), std::string::npos) << e.what;
    EXPECT_NE(e.what.find(early == 2 ? "t-value stream" : "symbol stream"), std::string::npos) << e.what;
    expect_in_stream(e, b, early);
  }
}

TEST_F(ContextErrors, TrailingBytes) {
  for (int k = 0; k < 3; ++k) {
    File f = file_;
    f.surfaces[0].stream[k].push_back(0);
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
    EXPECT_NE(e.what.find("after the last byte"), std::string::npos) << e.what;
    EXPECT_EQ(e.offset, stream_offset(b, k) + int64_t(f.surfaces[0].stream[k].size()) - 1) << e.what;
  }
}

TEST_F(ContextErrors, StreamShorterThanFourBytesOrStartingWithFF) {
  for (int k = 0; k < 3; ++k) {
    File f = file_;
    f.surfaces[0].stream[k].resize(3);
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
    EXPECT_NE(e.what.find("shorter than the 4 bytes"), std::string::npos) << e.what;
    EXPECT_EQ(e.offset, stream_offset(b, k) + 3);

    f = file_;
    for (int i = 0; i < 4; ++i) f.surfaces[0].stream[k][size_t(i)] = 0xFF;
    b = rewrite(f);
    e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
    EXPECT_EQ(e.offset, stream_offset(b, k));
  }
}

// Sizes and counts that the streams contradict.
TEST_F(ContextErrors, OctreeRawSizeDiffers) {
  File f = file_;
  f.surfaces[0].raw_size[0] += 1;  // still within 1..d*P (§6.3)
  std::vector<uint8_t> b = rewrite(f);
  Failure e = decode_failure(b);
  EXPECT_EQ(e.code, ErrorCode::OctreePadding) << e.what;
  EXPECT_EQ(e.offset, stream_offset(b, 0) - 24) << "the raw_size[0] field";
}

TEST_F(ContextErrors, PointCountTooSmallOrTooLarge) {
  for (int delta : {-1, +1}) {
    File f = file_;
    Surface& s = f.surfaces[0];
    s.point_count = uint32_t(int64_t(s.point_count) + delta);
    s.raw_size[1] = s.point_count;
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::OctreeCount) << e.what;
    expect_in_stream(e, b, 1);
  }
}

TEST_F(ContextErrors, EdgeCountTooSmallOrTooLarge) {
  for (int delta : {-1, +1}) {
    File f = file_;
    Surface& s = f.surfaces[0];
    s.edge_count = uint32_t(int64_t(s.edge_count) + delta);
    s.raw_size[2] = s.edge_count;
    std::vector<uint8_t> b = rewrite(f);
    Failure e = decode_failure(b);
    EXPECT_EQ(e.code, ErrorCode::SurfaceCounts) << e.what;
    expect_in_stream(e, b, 1);
  }
}

// §6.4.6 order: the point that breaks point_count or edge_count comes after
// the q-values of the points before it and before its own. Two blobs, A in the
// first octant of a 16^3 grid and B in the last: A's points are the first c
// points of the code list, with the same symbols, neighbours and q-values as
// in a volume of A alone. Stream 2 is A's alone, in the file's mode: it ends
// where the decisions of the first c points end. With the count one short
// (or the edges of point c one short), the count error is reported, not a
// stream 2 cut short by decoding point c's q-values.
TEST(Context, CountErrorComesBeforeTheBreakingPointsQValues) {
  int checked = 0;
  for (const double ra : {2.4, 2.6, 2.8, 3.0, 3.2}) {
    const auto field = [ra](bool with_b) {
      return make_volume<uint8_t>(16, 16, 16, VoxelType::U8, [ra, with_b](uint32_t i, uint32_t j, uint32_t k) {
        const auto d = [&](double x, double y, double z) { return std::sqrt((i - x) * (i - x) + (j - y) * (j - y) + (k - z) * (k - z)); };
        double v = 128.0 + 30.0 * (ra - d(3.5, 3.6, 3.4));
        if (with_b) v = std::max(v, 128.0 + 30.0 * (1.2 - d(11.5, 11.6, 11.4)));
        return std::clamp(v, 0.0, 255.0);
      });
    };
    const File both = encode(field(true), opts(128.0, 4, Codec::Context));
    const File a = encode(field(false), opts(128.0, 4, Codec::Context));
    const detail::CodeList full = detail::decode_code_list(both.grid, both.surfaces[0], "both");
    const detail::CodeList first = detail::decode_code_list(a.grid, a.surfaces[0], "a");
    const uint32_t c = uint32_t(first.points.size());
    SCOPED_TRACE("ra=" + std::to_string(ra) + " c=" + std::to_string(c));
    ASSERT_GT(full.points.size(), size_t(c));
    for (uint32_t n = 0; n < c; ++n) {
      ASSERT_EQ(full.points[n], first.points[n]);
      ASSERT_EQ(full.symbols[n], first.symbols[n]);
    }
    const int mode = tvalue_mode(both.surfaces[0]);
    ASSERT_GE(mode, 0);
    const detail::ContextCandidates cand = detail::context_encode_candidates(a.grid.dims, first, 4);
    for (const bool points : {true, false}) {
      File f = both;
      Surface& s = f.surfaces[0];
      s.stream[2] = cand.tvalues[mode];
      if (points) {
        s.point_count = c;
        s.raw_size[1] = c;
      } else {
        s.edge_count = uint32_t(first.tcodes.size()) + uint32_t(__builtin_popcount(full.symbols[c])) - 1;
        s.raw_size[2] = s.edge_count;
      }
      Failure e = decode_failure(rewrite(f));
      EXPECT_EQ(e.code, points ? ErrorCode::OctreeCount : ErrorCode::SurfaceCounts) << e.what;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 10);
}

// §6.4.5: a residual index of 2^m or more (k = m with a mantissa bit 1).
TEST_F(ContextErrors, TValueOutOfRange) {
  Volume v = make_volume<uint8_t>(3, 3, 3, VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    return (i == 1 && j == 1 && k == 1) ? 200 : 0;
  });
  File f = encode(v, opts(100.0, 1, Codec::Context));
  // Every model is fresh at the first q-value: mode 0, k = 1 = m, mantissa 1.
  detail::RangeEncoder enc;
  detail::BitModel mode, k0, mant;
  enc.encode(mode, 0);
  enc.encode(k0, 1);
  enc.encode(mant, 1);
  for (int i = 0; i < 64; ++i) enc.encode(mant, 0);  // further decisions the decoder may read
  f.surfaces[0].stream[2] = enc.finish();
  std::vector<uint8_t> b = rewrite(f);
  Failure e = decode_failure(b);
  EXPECT_EQ(e.code, ErrorCode::TValueRange) << e.what;
  expect_in_stream(e, b, 2);
}

// §6.4.4: the last leaf of a 1-node must be a point. On a 2x2x2 grid the root
// is that node; a symbol stream of zero bytes decodes every coded bit as 0, and
// leaf (1,1,1) has no edge inside the grid.
TEST_F(ContextErrors, ForcedLeafWithoutPoint) {
  Volume v = make_volume<uint8_t>(2, 2, 2, VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    return (i + j + k == 0) ? 200 : 0;
  });
  File f = encode(v, opts(100.0, 4, Codec::Context));
  ASSERT_EQ(f.surfaces[0].point_count, 1u);
  f.surfaces[0].stream[1].assign(16, 0);
  std::vector<uint8_t> b = rewrite(f);
  Failure e = decode_failure(b);
  EXPECT_EQ(e.code, ErrorCode::StreamCorrupt) << e.what;
  EXPECT_NE(e.what.find("decodes no point"), std::string::npos) << e.what;
  expect_in_stream(e, b, 1);
}

// An edge set that breaks the square rule cannot be coded (the derived bits
// of §6.4.4 hold for every sign field): the encoder or, when no derived bit
// meets the broken square, the decoder's §10.4 rejects it.
TEST(Context, RejectsEdgeSetNoSignFieldProduces) {
  std::mt19937 rng(3);
  Volume vol = blobs(12, 12, 12, rng, 0.0);
  File f = encode(vol, opts(128.0, 4, Codec::Deflate));
  detail::CodeList list = detail::decode_code_list(f.grid, f.surfaces[0], "t");
  size_t n = list.points.size() / 2;
  uint8_t s = list.symbols[n];
  int low = __builtin_ctz(s);
  size_t first = 0;
  for (size_t i = 0; i < n; ++i) first += size_t(__builtin_popcount(list.symbols[i]));
  list.symbols[n] = uint8_t(s & ~(1 << low));
  list.tcodes.erase(list.tcodes.begin() + long(first));
  if (list.symbols[n] == 0) {
    list.symbols.erase(list.symbols.begin() + long(n));
    list.points.erase(list.points.begin() + long(n));
  }
  try {
    File g = f;
    g.surfaces[0] = detail::pack_surface(f.grid, list, 128.0, 4, f.surfaces[0].origin_inside, 9, Codec::Context);
    g.surfaces[0].triangle_count = 1;
    decode(g, 0);
    FAIL() << "inconsistent edge set accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::EdgeSetInconsistent) << e.what();
  }
}

}  // namespace
}  // namespace isc

// Encoder/decoder behaviour: round trips, the quantization bound, closed,
// manifold and oriented meshes over every cube configuration, sign recovery,
// and rejection of edge sets that no sign field produces.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <random>
#include <thread>

#include "codec/codelist.h"
#include "util/parallel.h"
#include "codelist_checks.h"
#include "mesh_checks.h"

namespace isc {
namespace {

using test::check_closed;
using test::check_topology;
using test::make_volume;
using test::signed_volume;

Volume sphere(uint32_t n, double r) {
  double c = (n - 1) / 2.0;
  return make_volume<uint8_t>(n, n, n, VoxelType::U8, [&](uint32_t i, uint32_t j, uint32_t k) {
    double d = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
    return std::clamp(128.0 + 40.0 * (r - d), 0.0, 255.0);
  });
}

EncodeOptions opts(std::vector<double> iso, int tbits = 8, bool close = false) {
  EncodeOptions o;
  o.isovalues = std::move(iso);
  o.tbits = tbits;
  o.close = close;
  return o;
}

// Exact crossing point (index space) of every crossed edge, in vertex order.
std::vector<std::array<double, 3>> exact_crossings(const Volume& vol, const File& f, size_t s) {
  detail::CodeList list = detail::decode_code_list(f.grid, f.surfaces[s], "test");
  std::vector<std::array<double, 3>> out;
  const double c = f.surfaces[s].isovalue;
  auto at = [&](uint32_t i, uint32_t j, uint32_t k) {
    return vol.value((size_t(k) * vol.dims[1] + j) * vol.dims[0] + i);
  };
  for (size_t p = 0; p < list.points.size(); ++p)
    for (int a = 0; a < 3; ++a) {
      if (!(list.symbols[p] & (1 << a))) continue;
      auto q = list.points[p];
      double vp = at(q[0], q[1], q[2]);
      auto r = q;
      r[a] += 1;
      double vq = at(r[0], r[1], r[2]);
      std::array<double, 3> x{double(q[0]), double(q[1]), double(q[2])};
      x[a] += (c - vp) / (vq - vp);
      out.push_back(x);
    }
  return out;
}

TEST(Codec, SphereIsClosedOrientedAndWithinQuantizationBound) {
  Volume vol = sphere(24, 8.3);
  for (int m : {1, 4, 8, 12, 16}) {
    File f = encode(vol, opts({128.0}, m));
    ASSERT_EQ(f.surfaces.size(), 1u);
    Mesh mesh = decode(f, 0);
    EXPECT_EQ(mesh.vertex_count(), f.surfaces[0].edge_count) << "one vertex per crossed edge";
    EXPECT_EQ(mesh.triangle_count(), f.surfaces[0].triangle_count);
    auto rep = check_closed(mesh);
    EXPECT_EQ(rep.problem, "") << "m=" << m;
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.euler, 2) << "a sphere has genus 0";
    double vol_expected = 4.0 / 3.0 * M_PI * 8.3 * 8.3 * 8.3;
    EXPECT_NEAR(signed_volume(mesh), vol_expected, 0.05 * vol_expected) << "outward normals, m=" << m;
    auto exact = exact_crossings(vol, f, 0);
    ASSERT_EQ(exact.size(), mesh.vertex_count());
    double bound = std::ldexp(1.0, -(m + 1)) + 1e-5;  // 1e-5: float32 rounding at coordinates < 32
    for (size_t v = 0; v < exact.size(); ++v)
      for (int a = 0; a < 3; ++a) ASSERT_LE(std::abs(mesh.positions[3 * v + a] - exact[v][a]), bound) << "vertex " << v;
  }
}

TEST(Codec, ContainerRoundTripIsByteIdentical) {
  Volume vol = sphere(17, 5.0);
  EncodeOptions o = opts({100.0, 128.0, 150.0}, 6);
  o.metadata = {{"source", "sphere"}, {"units", "mm"}};
  File f = encode(vol, o);
  std::vector<uint8_t> bytes = write_buffer(f);
  File g = read_buffer(bytes.data(), bytes.size(), "mem");
  EXPECT_EQ(write_buffer(g), bytes);
  ASSERT_EQ(g.surfaces.size(), 3u);
  EXPECT_EQ(g.metadata, o.metadata);
  for (size_t s = 0; s < 3; ++s) {
    Mesh a = decode(f, s), b = decode(g, s);
    test::expect_same_mesh(b, a);
  }
}

TEST(Codec, EncodingIsDeterministic) {
  Volume vol = sphere(20, 6.5);
  EXPECT_EQ(write_buffer(encode(vol, opts({128.0}))), write_buffer(encode(vol, opts({128.0}))));
}

TEST(Codec, EmptySurface) {
  Volume vol = sphere(8, 2.0);
  File f = encode(vol, opts({1000.0}));
  EXPECT_EQ(f.surfaces[0].point_count, 0u);
  EXPECT_EQ(f.surfaces[0].stream[0].size(), 0u);
  std::vector<uint8_t> bytes = write_buffer(f);
  File g = read_buffer(bytes.data(), bytes.size());
  Mesh m = decode(g, 0);
  EXPECT_EQ(m.vertex_count(), 0u);
  EXPECT_EQ(m.triangle_count(), 0u);
}

// Random volumes: signs drawn per grid point so that every one of the 256
// cube configurations and both decisions on ambiguous faces occur.
TEST(Codec, RandomVolumesAreClosedManifoldOriented) {
  std::mt19937 rng(12345);
  std::vector<int> seen(256, 0);
  size_t volumes = 0;
  for (int seed = 0; seed < 3000; ++seed) {
    uint32_t nx = 2 + rng() % 5, ny = 2 + rng() % 5, nz = 2 + rng() % 5;
    int m = 1 + int(rng() % 8);
    std::uniform_int_distribution<int> val(0, 255);
    Volume vol = make_volume<uint8_t>(nx, ny, nz, VoxelType::U8, [&](uint32_t, uint32_t, uint32_t) { return val(rng); });
    const uint8_t* d = vol.data.data();
    for (uint32_t k = 0; k + 1 < nz; ++k)
      for (uint32_t j = 0; j + 1 < ny; ++j)
        for (uint32_t i = 0; i + 1 < nx; ++i) {
          int cfg = 0;
          for (int n = 0; n < 8; ++n)
            cfg |= (d[((k + (n >> 2 & 1)) * ny + j + (n >> 1 & 1)) * nx + i + (n & 1)] >= 128) << n;
          seen[cfg]++;
        }
    for (bool close : {false, true}) {
      File f = encode(vol, opts({128.0}, m, close));
      std::vector<uint8_t> bytes = write_buffer(f);
      File g = read_buffer(bytes.data(), bytes.size());
      Mesh mesh = decode(g, 0);
      // One vertex per crossed edge (§11), no other.
      ASSERT_EQ(mesh.vertex_count(), g.surfaces[0].edge_count);
      const uint32_t gx = g.grid.dims[0] - 1, gy = g.grid.dims[1] - 1, gz = g.grid.dims[2] - 1;
      const double off = close ? -1.0 : 0.0;  // padded grid index = source index + 1
      auto on_face = [&](uint32_t v, int axis, double lim) {
        return std::abs(mesh.positions[3 * v + axis] - off - lim) < 1e-6 ||
               std::abs(mesh.positions[3 * v + axis] - off) < 1e-6;
      };
      auto rep = check_topology(mesh, [&](uint32_t a, uint32_t b) {
        if (close) return false;
        return (on_face(a, 0, gx) && on_face(b, 0, gx)) || (on_face(a, 1, gy) && on_face(b, 1, gy)) ||
               (on_face(a, 2, gz) && on_face(b, 2, gz));
      });
      ASSERT_EQ(rep.problem, "") << "seed " << seed << " close " << close << " dims " << nx << "x" << ny << "x" << nz;
      if (close) {
        EXPECT_EQ(rep.boundary_edges, 0u);
        EXPECT_GT(signed_volume(mesh), 0.0) << "seed " << seed;
      }
      ++volumes;
    }
  }
  for (int cfg = 0; cfg < 256; ++cfg) EXPECT_GT(seen[cfg], 0) << "configuration " << cfg << " never tested";
  EXPECT_EQ(volumes, 6000u);
}

TEST(Codec, SignRecoveryFlipsWithTheOrientationBit) {
  Volume vol = sphere(20, 6.0);
  File f = encode(vol, opts({128.0}, 8, true));
  Mesh a = decode(f, 0);
  f.surfaces[0].origin_inside = !f.surfaces[0].origin_inside;
  // The flipped sign field is just as consistent; ties aside the surface is
  // the same one with every triangle reversed, so its signed volume negates.
  detail::CodeList list = detail::decode_code_list(f.grid, f.surfaces[0], "t");
  auto r = detail::polygonize(f.grid, list, f.surfaces[0].origin_inside, 8, false, f.surfaces[0].triangle_count, "t");
  EXPECT_NEAR(signed_volume(r.mesh), -signed_volume(a), 1e-3 * std::abs(signed_volume(a)));
  EXPECT_EQ(r.mesh.positions, a.positions);
}

TEST(Codec, RejectsEdgeSetNoSignFieldProduces) {
  Volume vol = sphere(12, 3.7);
  File f = encode(vol, opts({128.0}, 4));
  detail::CodeList list = detail::decode_code_list(f.grid, f.surfaces[0], "t");
  // Drop the first crossed edge: its unit squares now hold an odd number.
  ASSERT_GT(list.symbols.size(), 0u);
  uint8_t s = list.symbols[0];
  int low = __builtin_ctz(s);
  list.symbols[0] = uint8_t(s & ~(1 << low));
  list.tcodes.erase(list.tcodes.begin());
  if (list.symbols[0] == 0) {
    list.symbols.erase(list.symbols.begin());
    list.points.erase(list.points.begin());
  }
  f.surfaces[0] = detail::pack_surface(f.grid, list, 128.0, 4, f.surfaces[0].origin_inside, 9, Codec::Deflate);
  f.surfaces[0].triangle_count = 1;
  try {
    decode(f, 0);
    FAIL() << "inconsistent edge set accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::EdgeSetInconsistent);
    EXPECT_NE(std::string(e.what()).find("§10.4"), std::string::npos) << e.what();
  }
}

TEST(Codec, NegativeDeterminantKeepsOutwardNormals) {
  Volume vol = sphere(16, 5.0);
  vol.affine = Affine::scale(-1.0, 2.0, 0.5);
  File f = encode(vol, opts({128.0}, 8, true));
  Mesh m = decode(f, 0);
  EXPECT_GT(signed_volume(m), 0.0);
  EXPECT_EQ(check_closed(m).problem, "");
}

// §8.1-§8.2 and §10.1, checked against a direct reading of the rules: every
// grid point with a crossed +x, +y or +z edge (exactly one end v >= c; NaN and
// --close padding outside), in Morton order, with its q-values. Widths around
// the 64-point words of the encoder's row bitmaps, with and without the
// padding layer that shifts a row by one point, and isovalues inside, at and
// beyond the range of the voxel type.
template <class T>
void expect_code_list_of_the_grid(const Volume& v, double c, int m, bool close) {
  SCOPED_TRACE(std::string(voxel_type_name(v.type)) + " dims " + std::to_string(v.dims[0]) + "x" +
               std::to_string(v.dims[1]) + "x" + std::to_string(v.dims[2]) + " c=" + std::to_string(c) +
               " m=" + std::to_string(m) + (close ? " --close" : ""));
  const int64_t o = close ? 1 : 0;
  const int64_t gx = v.dims[0] + 2 * o, gy = v.dims[1] + 2 * o, gz = v.dims[2] + 2 * o;
  const T* d = reinterpret_cast<const T*>(v.data.data());
  auto val = [&](int64_t I, int64_t J, int64_t K) {
    const int64_t i = I - o, j = J - o, k = K - o;
    if (i < 0 || j < 0 || k < 0 || i >= v.dims[0] || j >= v.dims[1] || k >= v.dims[2]) return std::nan("");
    return double(d[(k * v.dims[1] + j) * v.dims[0] + i]);
  };
  auto key = [](uint32_t i, uint32_t j, uint32_t k) {
    uint64_t r = 0;
    for (int b = 0; b < 16; ++b)
      r |= uint64_t((i >> b) & 1) << (3 * b) | uint64_t((j >> b) & 1) << (3 * b + 1) | uint64_t((k >> b) & 1) << (3 * b + 2);
    return r;
  };
  struct P {
    uint64_t key;
    std::array<uint32_t, 3> p;
    uint8_t sym;
    std::vector<uint16_t> q;
  };
  std::vector<P> want;
  const double levels = double(1 << m);
  for (int64_t K = 0; K < gz; ++K)
    for (int64_t J = 0; J < gy; ++J)
      for (int64_t I = 0; I < gx; ++I) {
        const double a = val(I, J, K);
        const bool in = a >= c;
        P pt{key(uint32_t(I), uint32_t(J), uint32_t(K)), {uint32_t(I), uint32_t(J), uint32_t(K)}, 0, {}};
        const int64_t nb[3][3] = {{I + 1, J, K}, {I, J + 1, K}, {I, J, K + 1}};
        const int64_t lim[3] = {gx, gy, gz};
        for (int ax = 0; ax < 3; ++ax) {
          if (nb[ax][ax] >= lim[ax]) continue;
          const double b = val(nb[ax][0], nb[ax][1], nb[ax][2]);
          if ((b >= c) == in) continue;
          pt.sym |= uint8_t(1 << ax);
          const double t = (c - a) / (b - a);
          double q = std::isnan(t) ? (in ? 0 : levels - 1) : std::floor(std::max(t, 0.0) * levels);
          pt.q.push_back(uint16_t(std::min(q, levels - 1)));
        }
        if (pt.sym) want.push_back(pt);
      }
  std::sort(want.begin(), want.end(), [](const P& x, const P& y) { return x.key < y.key; });
  EncodeOptions op = opts({c}, m, close);
  op.codec = Codec::Deflate;  // the code list as stored, unmodelled
  const File f = encode(v, op);
  ASSERT_EQ(f.surfaces.size(), 1u);
  EXPECT_EQ(f.surfaces[0].origin_inside, val(0, 0, 0) >= c);
  const detail::CodeList got = detail::decode_code_list(f.grid, f.surfaces[0], "test");
  ASSERT_EQ(got.points.size(), want.size());
  std::vector<uint16_t> wq;
  for (size_t n = 0; n < want.size(); ++n) {
    EXPECT_EQ(got.points[n], want[n].p) << "point " << n;
    EXPECT_EQ(got.symbols[n], want[n].sym) << "point " << n;
    wq.insert(wq.end(), want[n].q.begin(), want[n].q.end());
  }
  EXPECT_EQ(std::vector<uint16_t>(got.tcodes.begin(), got.tcodes.end()), wq);
}

TEST(Codec, CodeListIsTheClassifiedGrid) {
  std::mt19937 rng(23);
  for (uint32_t nx : {2u, 62u, 63u, 64u, 65u, 127u, 129u})
    for (bool close : {false, true}) {
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      // A smooth field plus noise, so that rows have runs of inside and outside points.
      const auto field = [&](uint32_t i, uint32_t j, uint32_t k) {
        return 100.0 * std::sin(0.21 * i + 0.5 * j) * std::cos(0.37 * k) + 20.0 * u(rng);
      };
      const Volume u8 = make_volume<uint8_t>(nx, 5, 4, VoxelType::U8, [&](uint32_t i, uint32_t j, uint32_t k) {
        return std::clamp(128.0 + field(i, j, k), 0.0, 255.0);
      });
      for (double c : {127.5, 128.0, 0.0, 255.0, 255.5, -3.0}) expect_code_list_of_the_grid<uint8_t>(u8, c, 8, close);
      const Volume i16 = make_volume<int16_t>(nx, 4, 3, VoxelType::I16, [&](uint32_t i, uint32_t j, uint32_t k) {
        return std::clamp(300.0 * field(i, j, k), -32768.0, 32767.0);
      });
      for (double c : {0.0, -0.5, 32767.0, -32768.0, 40000.0}) expect_code_list_of_the_grid<int16_t>(i16, c, 16, close);
      Volume f32 = make_volume<float>(nx, 4, 3, VoxelType::F32, [&](uint32_t i, uint32_t j, uint32_t k) {
        return field(i, j, k);
      });
      float* fp = reinterpret_cast<float*>(f32.data.data());
      for (size_t n = 0; n < size_t(nx) * 12; n += 7) fp[n] = std::nanf("");
      for (double c : {0.0, 12.25}) expect_code_list_of_the_grid<float>(f32, c, 4, close);
    }
}

TEST(Codec, AllVoxelTypesGiveTheSameSurface) {
  auto f = [](uint32_t i, uint32_t j, uint32_t k) { return double((i * 7 + j * 13 + k * 5) % 23); };
  Volume u8 = make_volume<uint8_t>(9, 8, 7, VoxelType::U8, f);
  Mesh ref = decode(encode(u8, opts({11.0}, 8)), 0);
  ASSERT_GT(ref.triangle_count(), 0u);
  std::vector<Volume> vols = {make_volume<int8_t>(9, 8, 7, VoxelType::I8, f),
                              make_volume<uint16_t>(9, 8, 7, VoxelType::U16, f),
                              make_volume<int16_t>(9, 8, 7, VoxelType::I16, f),
                              make_volume<uint32_t>(9, 8, 7, VoxelType::U32, f),
                              make_volume<int32_t>(9, 8, 7, VoxelType::I32, f),
                              make_volume<float>(9, 8, 7, VoxelType::F32, f),
                              make_volume<double>(9, 8, 7, VoxelType::F64, f)};
  for (const Volume& v : vols) {
    File file = encode(v, opts({11.0}, 8));
    EXPECT_EQ(file.grid.voxel_type, v.type);
    Mesh m = decode(file, 0);
    EXPECT_EQ(m.positions, ref.positions) << voxel_type_name(v.type);
    EXPECT_EQ(m.triangles, ref.triangles) << voxel_type_name(v.type);
  }
}

TEST(Codec, RejectsBadOptions) {
  Volume vol = sphere(8, 2.0);
  EXPECT_THROW(encode(vol, opts({})), Error);
  EXPECT_THROW(encode(vol, opts({NAN})), Error);
  EXPECT_THROW(encode(vol, opts({1.0}, 0)), Error);
  EXPECT_THROW(encode(vol, opts({1.0}, 17)), Error);
  EncodeOptions o = opts({1.0});
  o.codec = Codec(3);  // §6 rule 4: only 1 (deflate) and 2 (context) are defined
  try {
    encode(vol, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::UnsupportedCodec);
  }
}

}  // namespace
}  // namespace isc

namespace isc {
namespace {
TEST(Codec, ValueRangeIsOverFiniteVoxels) {
  Volume v = test::make_volume<float>(4, 4, 4, VoxelType::F32, [](uint32_t i, uint32_t j, uint32_t k) {
    if (i == 0 && j == 0 && k == 0) return double(INFINITY);
    if (i == 1 && j == 0 && k == 0) return double(NAN);
    return double(i + j + k);
  });
  EncodeOptions o;
  o.isovalues = {4.5};
  File f = encode(v, o);
  EXPECT_EQ(f.grid.value_min, 1.0);
  EXPECT_EQ(f.grid.value_max, 9.0);
  Mesh m = decode(f, 0);
  EXPECT_GT(m.triangle_count(), 0u);
}

// Real volumes (skipped when absent): with --close every surface is closed,
// 2-manifold and consistently oriented (outward: positive signed volume), and
// the decoded mesh has exactly one vertex per crossed edge (§11).
TEST(Codec, RealSurfacesAreClosedManifoldOrientedWithOneVertexPerEdge) {
  struct Case {
    std::string path;
    double iso;
  };
  const std::string shared = ISC_SHARED_DATA;
  const Case cases[] = {{"/usr/share/mricron/templates/ch2.nii.gz", 30},
                        {shared + "/headsq.vti", 500},
                        {shared + "/engine.nii.gz", 80},
                        {shared + "/fuel.nii.gz", 50},
                        {shared + "/scct.nii", 60}};
  int tested = 0;
  for (const Case& c : cases) {
    if (!std::ifstream(c.path)) continue;
    SCOPED_TRACE(c.path);
    Volume vol = read_volume(c.path);
    File f = encode(vol, opts({c.iso}, 4, true));
    std::vector<uint8_t> bytes = write_buffer(f);
    File g = read_buffer(bytes.data(), bytes.size());
    Mesh mesh = decode(g, 0);
    EXPECT_EQ(mesh.vertex_count(), g.surfaces[0].edge_count);
    EXPECT_EQ(mesh.triangle_count(), g.surfaces[0].triangle_count);
    auto rep = check_closed(mesh);
    EXPECT_EQ(rep.problem, "");
    EXPECT_EQ(rep.boundary_edges, 0u);
    EXPECT_GT(signed_volume(mesh), 0.0);
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no real volume present (mricron-data, ../shared/data)";
}

// The decoder's large buffers (util/huge_pages.h): whole 2 MiB pages at a
// 2 MiB boundary from 1 MiB on (Linux without AddressSanitizer), ordinary
// blocks below; growing keeps the elements.
TEST(Codec, LargeDecoderBuffersAreWholeHugePages) {
  detail::HugeVector<uint32_t> small(1000);
  for (uint32_t n = 0; n < small.size(); ++n) small[n] = n;
  detail::HugeVector<uint32_t> v;
  for (uint32_t n = 0; n < 3u << 20; ++n) v.push_back(n * 7u);  // 12 MiB, grown through every size
  for (uint32_t n = 0; n < v.size(); n += 4099) ASSERT_EQ(v[n], n * 7u);
  ASSERT_EQ(v.back(), ((3u << 20) - 1) * 7u);
  EXPECT_EQ(small[999], 999u);
  if (!ISC_HUGE_ALLOC) GTEST_SKIP() << "huge-page blocks are off in this build (not Linux, or AddressSanitizer)";
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % detail::kHugePage, 0u);
  detail::HugeVector<uint8_t> just(detail::kHugeAllocMin);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(just.data()) % detail::kHugePage, 0u);
  just[just.size() - 1] = 1;  // the block is at least the size asked for
  // A block just over one huge page: two, aligned.
  detail::HugeVector<uint8_t> odd(detail::kHugePage + 1);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(odd.data()) % detail::kHugePage, 0u);
  odd.back() = 2;
}

// Freed blocks of 64 KiB and more are kept by their thread for the next
// decode (util/huge_pages.h): the next block of the same size class is the
// same memory; another class, another thread or more than kCacheCap in all
// get their own; and a decode after others gives the same mesh.
// decode_surfaces(): the meshes of decode() in the order asked for, decoded
// on several threads; the error of the first failing surface in that order.
TEST(Codec, DecodeSurfacesIsDecodeOfEachAndReportsTheFirstFailure) {
  File f = encode(sphere(40, 12), opts({80, 100, 128, 150, 170, 200}, 4));
  const std::vector<size_t> order = {5, 0, 3, 1, 4, 2, 0};
  const std::vector<Mesh> got = decode_surfaces(f, order);
  ASSERT_EQ(got.size(), order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const Mesh want = decode(f, order[k]);
    EXPECT_EQ(got[k].positions, want.positions) << k;
    EXPECT_EQ(got[k].triangles, want.triangles) << k;
  }
  EXPECT_TRUE(decode_surfaces(f, {}).empty());

  // Surfaces 2 and 4 claim one triangle more than they decode to.
  for (size_t i : {size_t(2), size_t(4)}) ++f.surfaces[i].triangle_count;
  const auto first_error = [&](const std::vector<size_t>& which) {
    try {
      decode_surfaces(f, which);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (int run = 0; run < 10; ++run) {  // whichever thread fails first
    EXPECT_NE(first_error({0, 1, 2, 3, 4, 5}).find("surface 2"), std::string::npos);
    EXPECT_NE(first_error({5, 4, 3, 2}).find("surface 4"), std::string::npos);
  }
  try {
    decode_surfaces(f, {1, 4});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TriangleCount) << e.what();
  }
}

TEST(Codec, FreedDecoderBuffersAreReusedByTheirThreadUpToTheCap) {
  if (!ISC_HUGE_ALLOC) GTEST_SKIP() << "the block cache is off in this build (not Linux, or AddressSanitizer)";
  EXPECT_EQ(detail::block_class(detail::kCacheMin), detail::kCacheMin);
  EXPECT_EQ(detail::block_class(detail::kCacheMin + 1), 2 * detail::kCacheMin);
  EXPECT_EQ(detail::block_class(detail::kHugeAllocMin), detail::kHugePage);
  EXPECT_EQ(detail::block_class(detail::kHugePage + 1), 2 * detail::kHugePage);
  const void* first;
  {
    detail::HugeVector<uint8_t> a(300000);  // class 512 KiB
    first = a.data();
    a.back() = 7;
  }
  {
    detail::HugeVector<uint8_t> b(400000);  // the same class: the same block, written before
    EXPECT_EQ(static_cast<const void*>(b.data()), first);
    detail::HugeVector<uint8_t> c(100000);  // another class: not that block
    EXPECT_NE(static_cast<const void*>(c.data()), first);
    const void* other = nullptr;
    std::thread([&] {
      detail::HugeVector<uint8_t> t(400000);  // another thread's cache has nothing
      other = t.data();
    }).join();
    EXPECT_NE(other, static_cast<const void*>(b.data()));
  }
  // Blocks beyond the cap are given back: after freeing 3 x the cap in
  // 8 MiB blocks, the thread keeps at most the cap.
  const size_t block = size_t(8) << 20;
  {
    std::vector<detail::HugeVector<uint8_t>> big;
    for (size_t n = 0; n < 3 * detail::kCacheCap / block; ++n) {
      big.emplace_back(block);
      big.back()[0] = 1;
    }
  }
  EXPECT_LE(detail::cached_block_bytes(), detail::kCacheCap);
  EXPECT_GE(detail::cached_block_bytes(), detail::kCacheCap - block);
  {
    // Taking the kept 8 MiB blocks back empties the cache of them.
    const size_t before = detail::cached_block_bytes();
    std::vector<detail::HugeVector<uint8_t>> again;
    for (size_t n = 0; n < detail::kCacheCap / block; ++n) again.emplace_back(block);
    const size_t taken = before - detail::cached_block_bytes();
    EXPECT_GE(taken, block);
    EXPECT_EQ(taken % block, 0u) << "only 8 MiB blocks were taken";
  }
  // Decodes after one another, and after other sizes, give the same mesh.
  const std::string path = std::string(ISC_SOURCE_DIR) + "/conformance/valid/multi_surface.isc";
  const File f = read_file(path);
  std::vector<Mesh> meshes;
  for (int r = 0; r < 3; ++r)
    for (size_t i = 0; i < f.surfaces.size(); ++i) meshes.push_back(decode(f, i));
  for (size_t k = f.surfaces.size(); k < meshes.size(); ++k) {
    EXPECT_EQ(meshes[k].positions, meshes[k % f.surfaces.size()].positions);
    EXPECT_EQ(meshes[k].triangles, meshes[k % f.surfaces.size()].triangles);
  }
}
// detail::for_each_parallel (decode_surfaces, isc validate): every index
// once, what each threw kept by index, and no more threads at once than
// max_workers.
TEST(Parallel, EachIndexOnceWithItsError) {
  constexpr size_t n = 50;
  std::vector<std::atomic<int>> calls(n);
  const std::vector<std::exception_ptr> errors = detail::for_each_parallel(n, [&](size_t k) {
    calls[k].fetch_add(1);
    if (k % 7 == 3) throw std::runtime_error("item " + std::to_string(k));
  });
  ASSERT_EQ(errors.size(), n);
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(calls[k].load(), 1) << k;
    EXPECT_EQ(errors[k] != nullptr, k % 7 == 3) << k;
    if (errors[k]) {
      try {
        std::rethrow_exception(errors[k]);
      } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), "item " + std::to_string(k));
      }
    }
  }
}

TEST(Parallel, MaxWorkersBoundsTheThreadsAtOnce) {
  for (size_t limit : {size_t(1), size_t(2)}) {
    std::atomic<int> active{0}, most{0};
    std::mutex m;
    std::set<std::thread::id> ids;
    (void)detail::for_each_parallel(
        24,
        [&](size_t) {
          const int now = active.fetch_add(1) + 1;
          for (int seen = most.load(); now > seen && !most.compare_exchange_weak(seen, now);) {
          }
          {
            std::lock_guard<std::mutex> lock(m);
            ids.insert(std::this_thread::get_id());
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(2));  // overlap, where threads are allowed to
          active.fetch_sub(1);
        },
        limit);
    EXPECT_LE(most.load(), int(limit));
    EXPECT_LE(ids.size(), limit);
    if (limit == 1) {
      EXPECT_EQ(*ids.begin(), std::this_thread::get_id()) << "one worker: the calling thread";
    }
  }
}

TEST(Parallel, WorkersWithinMemory) {
  EXPECT_EQ(detail::workers_within_memory(5, 100, 250), 2u);
  EXPECT_EQ(detail::workers_within_memory(5, 100, 99), 1u) << "one at a time always runs";
  EXPECT_EQ(detail::workers_within_memory(3, 100, 1u << 20), 3u) << "no more than the jobs";
  EXPECT_EQ(detail::workers_within_memory(4, 0, 0), 4u);
}
}  // namespace
}  // namespace isc

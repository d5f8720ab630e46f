// The CGAL topology checks and the orientation post-processing of
// `isc validate --topology` (converters/src/validate/topology_check.h) on
// hand-made meshes: closed, open, flipped, non-manifold, duplicate and
// degenerate faces, nested shells; reorient_mesh on partly flipped meshes; the
// grid-boundary flags of a decoded surface; and obj2isc --reorient.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "isc/isc.h"
#include "isc/mesh_io.h"
#include "mesh_checks.h"
#include "validate/topology_check.h"

namespace {

using isc::Mesh;
using isc::convert::check_orientation;
using isc::convert::check_topology;
using isc::convert::TopologyOptions;
using isc::convert::TopologyReport;

// push_back, not insert(end, {...}): GCC 12 warns falsely (-Wstringop-overflow) on the latter.
void add_point(Mesh* m, double x, double y, double z) {
  m->positions.push_back(float(x));
  m->positions.push_back(float(y));
  m->positions.push_back(float(z));
}
void add_tri(Mesh* m, uint32_t a, uint32_t b, uint32_t c) {
  m->triangles.push_back(a);
  m->triangles.push_back(b);
  m->triangles.push_back(c);
}

Mesh make_mesh(const std::vector<float>& positions, const std::vector<uint32_t>& triangles) {
  Mesh m;
  m.positions = positions;
  m.triangles = triangles;
  return m;
}

// Octahedron of radius r around c, triangles counter-clockwise seen from outside.
Mesh octahedron(float r = 1, std::array<float, 3> c = {0, 0, 0}) {
  Mesh m;
  const float p[6][3] = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  for (const auto& v : p)
    for (int k = 0; k < 3; ++k) m.positions.push_back(v[k] + c[size_t(k)]);
  for (int sx = 0; sx < 2; ++sx)
    for (int sy = 0; sy < 2; ++sy)
      for (int sz = 0; sz < 2; ++sz) {
        const uint32_t a = uint32_t(sx), b = uint32_t(2 + sy), d = uint32_t(4 + sz);
        if ((sx + sy + sz) % 2 == 0) add_tri(&m, a, b, d);
        else add_tri(&m, a, d, b);
      }
  return m;
}

void flip(Mesh* m, size_t f) { std::swap(m->triangles[3 * f + 1], m->triangles[3 * f + 2]); }

Mesh append(const Mesh& a, const Mesh& b) {
  Mesh m = a;
  const uint32_t off = uint32_t(a.vertex_count());
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  for (uint32_t i : b.triangles) m.triangles.push_back(i + off);
  return m;
}

// A UV sphere (closed, outward), fine enough that flipped faces are a minority.
Mesh uv_sphere(int rings, int segments, float r = 1) {
  Mesh m;
  const double pi = std::acos(-1.0);
  add_point(&m, 0, 0, r);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = pi * i / rings, ph = 2 * pi * j / segments;
      add_point(&m, float(r * std::sin(th) * std::cos(ph)), float(r * std::sin(th) * std::sin(ph)),
                                             float(r * std::cos(th)));
    }
  add_point(&m, 0, 0, -r);
  const uint32_t south = uint32_t(m.vertex_count() - 1);
  auto at = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) add_tri(&m, 0, at(1, j), at(1, j + 1));
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < segments; ++j) {
      add_tri(&m, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      add_tri(&m, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  for (int j = 0; j < segments; ++j) add_tri(&m, south, at(rings - 1, j + 1), at(rings - 1, j));
  return m;
}

TEST(TopologyCheck, ClosedOctahedronPassesEverything) {
  const TopologyReport r = check_topology(octahedron());
  EXPECT_EQ(r.vertices, 6u);
  EXPECT_EQ(r.faces, 8u);
  EXPECT_EQ(r.edges, 12u);
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.manifold());
  EXPECT_TRUE(r.consistently_oriented());
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_EQ(r.duplicate_faces + r.repeated_index_faces + r.zero_area_faces + r.isolated_vertices, 0u);
  ASSERT_TRUE(r.bounds_volume.has_value());
  EXPECT_TRUE(*r.bounds_volume);
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].euler, 2);
  ASSERT_TRUE(r.components[0].genus.has_value());
  EXPECT_EQ(*r.components[0].genus, 0);
  ASSERT_TRUE(r.orientation.has_value());
  EXPECT_TRUE(r.orientation->absolute);
  EXPECT_EQ(r.orientation->outward_agree, 8u);
  EXPECT_EQ(r.orientation->disagree(), 0u);
}

TEST(TopologyCheck, OpenMeshBorderEdgesAllowedOnlyOnTheGridBoundary) {
  Mesh m = octahedron();
  m.triangles.resize(m.triangles.size() - 3);  // drop the last face (-x, -y, -z octant)
  TopologyReport r = check_topology(m);
  EXPECT_EQ(r.border_edges, 3u);
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.border_edges_off_boundary(), 3u);
  EXPECT_FALSE(r.closed_except_on_boundary());
  EXPECT_FALSE(r.bounds_volume.has_value()) << "not evaluated on an open mesh";
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].border_loops, 1u);
  EXPECT_EQ(r.components[0].euler, 1);  // a disc
  EXPECT_EQ(*r.components[0].genus, 0);
  // Flags on two of the three border vertices: one border edge is allowed.
  TopologyOptions o;
  o.on_grid_boundary.assign(6, 0);
  o.on_grid_boundary[1] = o.on_grid_boundary[3] = 1;  // -x, -y
  r = check_topology(m, o);
  EXPECT_EQ(r.border_edges_on_grid_boundary, 1u);
  EXPECT_EQ(r.border_edges_off_boundary(), 2u);
  o.on_grid_boundary[5] = 1;  // -z: all three
  r = check_topology(m, o);
  EXPECT_TRUE(r.closed_except_on_boundary());
  ASSERT_TRUE(r.orientation.has_value());
  EXPECT_FALSE(r.orientation->absolute);
  EXPECT_EQ(r.orientation->up_to_sign_agree, 7u);
  o.on_grid_boundary.resize(5);
  EXPECT_THROW(check_topology(m, o), isc::Error);
}

TEST(TopologyCheck, FlippedFaceIsInconsistentAndCgalDisagreesOnIt) {
  Mesh m = octahedron();
  flip(&m, 2);
  const TopologyReport r = check_topology(m);
  EXPECT_EQ(r.inconsistent_edges, 3u);
  EXPECT_FALSE(r.consistently_oriented());
  EXPECT_FALSE(r.polygon_mesh);
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.manifold());
  EXPECT_FALSE(r.bounds_volume.has_value());
  ASSERT_TRUE(r.orientation.has_value());
  EXPECT_TRUE(r.orientation->absolute);
  EXPECT_EQ(r.orientation->outward_disagree, 1u);
  EXPECT_EQ(r.orientation->outward_agree, 7u);
}

TEST(TopologyCheck, InsideOutClosedMeshDisagreesWithCgal) {
  Mesh m = octahedron();
  for (size_t f = 0; f < m.triangle_count(); ++f) flip(&m, f);
  const TopologyReport r = check_topology(m);
  EXPECT_TRUE(r.consistently_oriented());
  // CGAL: an inward-oriented outer component bounds the unbounded complement,
  // which is a volume too; the orientation post-processing catches it.
  ASSERT_TRUE(r.bounds_volume.has_value());
  EXPECT_TRUE(*r.bounds_volume);
  EXPECT_EQ(r.orientation->outward_disagree, 8u);
  EXPECT_EQ(r.orientation->agree(), 0u);
}

TEST(TopologyCheck, NestedShellsOrientAlternately) {
  // A hollow ball: outer surface outward, inner surface (a cavity) inward.
  Mesh inner = octahedron(0.5f);
  for (size_t f = 0; f < inner.triangle_count(); ++f) flip(&inner, f);
  const Mesh shell = append(octahedron(2.0f), inner);
  TopologyReport r = check_topology(shell);
  EXPECT_EQ(r.components.size(), 2u);
  ASSERT_TRUE(r.bounds_volume.has_value());
  EXPECT_TRUE(*r.bounds_volume);
  EXPECT_EQ(r.orientation->outward_agree, 16u);
  EXPECT_EQ(r.orientation->disagree(), 0u);
  // Both outward: CGAL orients the inner one inward, so its 8 faces disagree.
  const Mesh wrong = append(octahedron(2.0f), octahedron(0.5f));
  r = check_topology(wrong);
  EXPECT_FALSE(*r.bounds_volume);
  EXPECT_EQ(r.orientation->outward_disagree, 8u);
}

TEST(TopologyCheck, NonManifoldEdge) {
  // Three triangles on one edge (0, 1).
  const Mesh m = make_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1}, {0, 1, 2, 1, 0, 3, 0, 1, 4});
  const TopologyReport r = check_topology(m);
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_FALSE(r.manifold());
  EXPECT_FALSE(r.polygon_mesh);
  EXPECT_EQ(r.components.size(), 1u);
  EXPECT_FALSE(r.components[0].genus.has_value());
}

TEST(TopologyCheck, NonManifoldVertex) {
  // Two closed octahedra touching at one vertex (+x of the first = -x of the second).
  const Mesh two = append(octahedron(1, {0, 0, 0}), octahedron(1, {2, 0, 0}));
  Mesh m = two;
  for (uint32_t& i : m.triangles)
    if (i == 6 + 1) i = 0;  // merge the second's -x into the first's +x
  const TopologyReport r = check_topology(m);
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.isolated_vertices, 1u) << "the merged-away vertex";
  EXPECT_TRUE(r.closed());
  EXPECT_FALSE(r.manifold());
  EXPECT_FALSE(r.polygon_mesh);
  EXPECT_EQ(r.components.size(), 2u) << "components are joined across edges";
  // The separate octahedra are fine.
  EXPECT_TRUE(check_topology(two).manifold());
}

TEST(TopologyCheck, DuplicateFace) {
  Mesh m = octahedron();
  add_tri(&m, m.triangles[0], m.triangles[1], m.triangles[2]);
  TopologyReport r = check_topology(m);
  EXPECT_EQ(r.duplicate_faces, 1u);
  EXPECT_EQ(r.nonmanifold_edges, 3u);
  EXPECT_FALSE(r.polygon_mesh);
  // The same vertex set in the other orientation is a duplicate too.
  m = octahedron();
  add_tri(&m, m.triangles[0], m.triangles[2], m.triangles[1]);
  r = check_topology(m);
  EXPECT_EQ(r.duplicate_faces, 1u);
}

TEST(TopologyCheck, DegenerateFacesByIndexAndByArea) {
  Mesh m = octahedron();
  add_tri(&m, 0, 0, 2);  // repeated index
  TopologyReport r = check_topology(m);
  EXPECT_EQ(r.repeated_index_faces, 1u);
  EXPECT_EQ(r.zero_area_faces, 0u);
  // Three collinear points: zero area without a repeated index.
  const Mesh flat = make_mesh({0, 0, 0, 1, 1, 1, 2, 2, 2, 0, 1, 0}, {0, 1, 2, 0, 3, 1});
  r = check_topology(flat);
  EXPECT_EQ(r.zero_area_faces, 1u);
  EXPECT_EQ(r.repeated_index_faces, 0u);
  // Out-of-range indices stop the checks.
  r = check_topology(make_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3}));
  EXPECT_EQ(r.index_out_of_range, 1u);
  EXPECT_TRUE(r.components.empty());
}

TEST(TopologyCheck, TorusHasGenusOne) {
  // A triangulated torus: 8 x 6 grid of quads on a torus, genus 1, euler 0.
  Mesh m;
  const int nu = 8, nv = 6;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
      add_point(&m, float((2 + std::cos(v)) * std::cos(u)), float((2 + std::cos(v)) * std::sin(u)),
                                             float(std::sin(v)));
    }
  auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      add_tri(&m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add_tri(&m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  const TopologyReport r = check_topology(m);
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_EQ(r.components[0].euler, 0);
  EXPECT_EQ(*r.components[0].genus, 1);
  EXPECT_TRUE(*r.bounds_volume);
  EXPECT_EQ(r.orientation->disagree(), 0u);
}

// One vertex in 20000 triangles (a disc fan): manifold, one border loop, one
// flipped triangle found and fixed. (Our checks are O(d log d) at a vertex of
// degree d; CGAL's orient_polygon_soup keeps a flat_map per vertex and is
// quadratic there: 100000 triangles take about 13 s.)
TEST(TopologyCheck, HighDegreeVertexFan) {
  Mesh m;
  const int n = 20000;
  add_point(&m, 0, 0, 0);
  for (int i = 0; i < n; ++i) add_point(&m, std::cos(2 * 3.14159265358979 * i / n), std::sin(2 * 3.14159265358979 * i / n), 0);
  for (int i = 0; i < n; ++i) add_tri(&m, 0, uint32_t(1 + i), uint32_t(1 + (i + 1) % n));
  flip(&m, 7);
  const TopologyReport r = check_topology(m);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.border_edges, size_t(n));
  EXPECT_EQ(r.inconsistent_edges, 2u);
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].border_loops, 1u);
  EXPECT_EQ(r.components[0].euler, 1);
  ASSERT_TRUE(r.orientation.has_value());
  EXPECT_EQ(r.orientation->up_to_sign_disagree, 1u);
  EXPECT_EQ(isc::convert::reorient_mesh(&m).reversed, 1u);
  EXPECT_TRUE(check_topology(m).consistently_oriented());
}

TEST(Reorient, RestoresAPartlyFlippedClosedMesh) {
  const Mesh good = uv_sphere(12, 16);
  ASSERT_TRUE(check_topology(good).consistently_oriented());
  Mesh m = good;
  size_t flipped = 0;
  for (size_t f = 0; f < m.triangle_count(); f += 3) flip(&m, f), ++flipped;
  ASSERT_FALSE(check_topology(m).consistently_oriented());
  const isc::convert::ReorientResult r = isc::convert::reorient_mesh(&m);
  EXPECT_EQ(r.reversed, flipped);
  EXPECT_EQ(r.closed_components, 1u);
  EXPECT_EQ(m.triangles, good.triangles);
  // Entirely inside out: closed components are made to bound a volume.
  for (size_t f = 0; f < m.triangle_count(); ++f) flip(&m, f);
  EXPECT_EQ(isc::convert::reorient_mesh(&m).reversed, m.triangle_count());
  EXPECT_EQ(m.triangles, good.triangles);
  EXPECT_EQ(check_orientation(m).disagree(), 0u);
}

TEST(Reorient, OpenMeshKeepsTheMajority) {
  Mesh good = uv_sphere(12, 16);
  good.triangles.resize(3 * 16 * 6);  // the northern cap and some rings: open
  Mesh m = good;
  flip(&m, 5);
  flip(&m, 40);
  const isc::convert::ReorientResult r = isc::convert::reorient_mesh(&m);
  EXPECT_EQ(r.reversed, 2u);
  EXPECT_EQ(r.open_components, 1u);
  EXPECT_FALSE(r.notices.empty());
  EXPECT_EQ(m.triangles, good.triangles);
}

// The grid-boundary flags of a decoded surface: a flagged vertex lies on a
// face of the grid (identity affine: a coordinate 0 or dims - 1 on another
// axis than its edge's), a --close surface has none.
TEST(TopologyCheck, GridBoundaryVerticesOfADecodedSurface) {
  isc::Volume v = isc::test::make_volume<uint8_t>(9, 8, 7, isc::VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    return (i + j + k) < 9 ? 200 : 10;  // a corner cut off: the surface ends on three grid faces
  });
  isc::EncodeOptions o;
  o.isovalues = {100};
  const isc::File f = isc::encode(v, o);
  const Mesh mesh = isc::decode(f, 0);
  const std::vector<uint8_t> flags = isc::convert::grid_boundary_vertices(f, 0);
  ASSERT_EQ(flags.size(), mesh.vertex_count());
  size_t flagged = 0;
  for (size_t i = 0; i < flags.size(); ++i) {
    if (!flags[i]) continue;
    ++flagged;
    int on_face = 0;
    for (int a = 0; a < 3; ++a) {
      const float c = mesh.positions[3 * i + size_t(a)];
      on_face += c == 0.0f || c == float(f.grid.dims[size_t(a)] - 1);
    }
    EXPECT_GE(on_face, 1) << "vertex " << i;
  }
  EXPECT_GT(flagged, 0u);
  TopologyOptions options;
  options.on_grid_boundary = flags;
  const TopologyReport r = check_topology(mesh, options);
  EXPECT_GT(r.border_edges, 0u);
  EXPECT_TRUE(r.closed_except_on_boundary());
  EXPECT_EQ(check_topology(mesh).border_edges_off_boundary(), r.border_edges) << "without flags nothing is allowed";

  o.close = true;
  const isc::File closed = isc::encode(v, o);
  for (uint8_t b : isc::convert::grid_boundary_vertices(closed, 0)) EXPECT_EQ(b, 0);
  EXPECT_TRUE(check_topology(isc::decode(closed, 0)).closed());
}

// TopologyOptions::parallel runs the orientation part on a second thread and
// gives the same report: on meshes that pass, that fail (flipped faces, an
// inside-out cavity, a non-manifold edge), with non-finite positions (no
// orientation part), empty, and with an index out of range (the report ends
// early; the second thread's result is dropped).
TEST(TopologyCheck, ParallelOrientationGivesTheSameReport) {
  Mesh flipped = uv_sphere(24, 32);
  for (size_t f = 0; f < flipped.triangle_count(); f += 7) flip(&flipped, f);
  Mesh nonfinite = octahedron();
  nonfinite.positions[4] = std::nanf("");
  Mesh out_of_range = octahedron();
  out_of_range.triangles[5] = 6;  // nothing else is checked: the report ends there, without orientation
  const std::vector<Mesh> meshes = {
      octahedron(), flipped, append(octahedron(2.0f), octahedron(0.5f)),
      make_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1}, {0, 1, 2, 1, 0, 3, 0, 1, 4}), nonfinite, Mesh{},
      out_of_range};
  for (size_t k = 0; k < meshes.size(); ++k) {
    SCOPED_TRACE("mesh " + std::to_string(k));
    TopologyOptions one, two;
    two.parallel = true;
    const TopologyReport a = check_topology(meshes[k], one), b = check_topology(meshes[k], two);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_EQ(a.border_edges, b.border_edges);
    EXPECT_EQ(a.nonmanifold_edges, b.nonmanifold_edges);
    EXPECT_EQ(a.inconsistent_edges, b.inconsistent_edges);
    EXPECT_EQ(a.polygon_mesh, b.polygon_mesh);
    EXPECT_EQ(a.bounds_volume, b.bounds_volume);
    EXPECT_EQ(a.components.size(), b.components.size());
    ASSERT_EQ(a.orientation.has_value(), b.orientation.has_value());
    EXPECT_EQ(a.index_out_of_range, b.index_out_of_range);
    EXPECT_EQ(a.orientation.has_value(), k != 4 && k != 6) << "not evaluated with non-finite positions or bad indices";
    if (!a.orientation) continue;
    const auto& x = *a.orientation;
    const auto& y = *b.orientation;
    EXPECT_EQ(x.evaluated, y.evaluated);
    EXPECT_EQ(x.faces, y.faces);
    EXPECT_EQ(x.absolute, y.absolute);
    EXPECT_EQ(x.outward_faces, y.outward_faces);
    EXPECT_EQ(x.outward_agree, y.outward_agree);
    EXPECT_EQ(x.outward_disagree, y.outward_disagree);
    EXPECT_EQ(x.up_to_sign_faces, y.up_to_sign_faces);
    EXPECT_EQ(x.up_to_sign_agree, y.up_to_sign_agree);
    EXPECT_EQ(x.up_to_sign_disagree, y.up_to_sign_disagree);
    EXPECT_EQ(x.components, y.components);
    EXPECT_EQ(x.closed_components, y.closed_components);
    EXPECT_EQ(x.soup_oriented_without_duplication, y.soup_oriented_without_duplication);
  }
}

// obj2isc --reorient: a closed marching-cubes mesh with two thirds of its
// triangles flipped is re-oriented before transcoding and gives back the
// original, outward surface; without --reorient the transcoder follows the
// majority of the input's normals and the surface comes back inside out.
TEST(Reorient, Obj2iscReorientsBeforeTranscoding) {
  char t[] = "/tmp/isc_reorient_XXXXXX";
  ASSERT_NE(mkdtemp(t), nullptr);
  const std::string d = t;
  isc::Volume v = isc::test::make_volume<uint8_t>(14, 13, 12, isc::VoxelType::U8, [](uint32_t i, uint32_t j, uint32_t k) {
    const double x = i - 6.3, y = j - 6.1, z = k - 5.7;
    return uint8_t(std::max(0.0, 250.0 - 6.0 * (x * x + y * y + z * z)));  // iso 100: radius 5, inside the grid
  });
  isc::EncodeOptions o;
  o.isovalues = {100};
  const isc::File f = isc::encode(v, o);
  Mesh mesh = isc::decode(f, 0);
  ASSERT_GT(mesh.triangle_count(), 100u);
  const Mesh original = mesh;
  size_t flipped = 0;
  for (size_t i = 0; i < mesh.triangle_count(); ++i)
    if (i % 3 != 0) flip(&mesh, i), ++flipped;
  isc::write_mesh(d + "/flipped.obj", {{"flipped", &mesh}});
  const std::string cmd = std::string(ISC_BIN_DIR) + "/obj2isc " + d + "/flipped.obj " + d +
                          "/out.isc --method transcode --reorient --json > " + d + "/report.json 2> " + d + "/err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(d + "/report.json");
  std::stringstream s;
  s << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(s.str());
  ASSERT_TRUE(j["reorient"].is_object()) << s.str();
  EXPECT_EQ(j["reorient"]["reversed"].get<size_t>(), flipped);
  const Mesh back = isc::decode(isc::read_file(d + "/out.isc"), 0);
  EXPECT_EQ(back.triangle_count(), original.triangle_count());
  EXPECT_EQ(back.vertex_count(), original.vertex_count());
  const TopologyReport r = check_topology(back);
  EXPECT_TRUE(r.consistently_oriented());
  EXPECT_TRUE(r.closed());
  ASSERT_TRUE(r.orientation.has_value());
  EXPECT_TRUE(r.orientation->absolute);
  EXPECT_EQ(r.orientation->outward_agree, back.triangle_count()) << "outward, as the original";
  // Without --reorient: inside out.
  const std::string plain = std::string(ISC_BIN_DIR) + "/obj2isc " + d + "/flipped.obj " + d +
                            "/plain.isc --method transcode --quiet 2> " + d + "/err_plain.txt";
  ASSERT_EQ(std::system(plain.c_str()), 0);
  const Mesh inverted = isc::decode(isc::read_file(d + "/plain.isc"), 0);
  EXPECT_EQ(check_orientation(inverted).outward_disagree, inverted.triangle_count());
  // The same through `isc convert` (and the text report mentions it).
  const std::string cmd2 = std::string(ISC_BIN_DIR) + "/isc convert " + d + "/flipped.obj " + d +
                           "/out2.isc --reorient > " + d + "/report.txt 2>&1";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  std::ifstream in2(d + "/report.txt");
  std::stringstream s2;
  s2 << in2.rdbuf();
  EXPECT_NE(s2.str().find("--reorient: reversed " + std::to_string(flipped)), std::string::npos) << s2.str();
  std::system(("rm -rf '" + d + "'").c_str());
}

}  // namespace

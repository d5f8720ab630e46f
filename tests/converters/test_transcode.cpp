// Transcode path (converters/src/transcode): marching-cubes meshes written by
// VTK and scikit-image (tests/converters/mc_fixtures, made by
// make_mc_fixtures.py from the real volumes of ../shared/data) are re-coded
// without resampling. For each one: it transcodes; every vertex is within the
// quantization bound; and the crossed-edge set is exactly the one libisc's
// own encoder finds in the same volume at the same isovalue (points and
// symbols equal, q within one step), with the grid inferred and with the grid
// given.
//
// The fixtures are read through isc::convert::import_mesh, and also by the
// small readers below (OBJ, the VRML97 that vtkVRMLExporter writes, glTF with
// data URIs), which check it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "codec/codelist.h"
#include "isc/convert/mesh_export.h"
#include "isc/convert/mesh_import.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"
#include "isc/mesh_io.h"
#include "transcode/transcode.h"

#ifndef ISC_SOURCE_DIR
#define ISC_SOURCE_DIR "."
#endif
#ifndef ISC_SHARED_DATA
#define ISC_SHARED_DATA ISC_SOURCE_DIR "/../shared/data"
#endif

namespace {

using isc::convert::ImportedMesh;
using isc::convert::ToIscOptions;
using isc::convert::ToIscReport;
using isc::convert::detail::transcode;
using nlohmann::json;

const std::string kFixtures = std::string(ISC_SOURCE_DIR) + "/tests/converters/mc_fixtures";

bool exists(const std::string& p) { return std::ifstream(p).good(); }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// ---- Small mesh readers (test-local) ------------------------------------

void add_polygon(const std::vector<int64_t>& poly, isc::Mesh* m) {
  for (size_t k = 1; k + 1 < poly.size(); ++k)
    for (int64_t v : {poly[0], poly[k], poly[k + 1]}) m->triangles.push_back(uint32_t(v));
}

ImportedMesh read_obj(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "obj";
  std::istringstream in(slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      double x, y, z;
      ls >> x >> y >> z;
      for (double c : {x, y, z}) out.mesh.positions.push_back(float(c));
    } else if (tag == "f") {
      std::vector<int64_t> poly;
      std::string tok;
      const int64_t nv = int64_t(out.mesh.positions.size() / 3);
      while (ls >> tok) {
        int64_t i = std::stoll(tok.substr(0, tok.find('/')));
        poly.push_back(i < 0 ? nv + i : i - 1);
      }
      add_polygon(poly, &out.mesh);
    }
  }
  return out;
}

// The IndexedFaceSet shapes of vtkVRMLExporter: `point [ x y z, ... ]` and
// `coordIndex [ a, b, c, -1, ... ]`; the exporter's Transform is the identity.
ImportedMesh read_vrml(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "vrml";
  const std::string s = slurp(path);
  auto numbers = [&](size_t from, std::vector<double>* v) {
    size_t open = s.find('[', from), close = s.find(']', open);
    std::string body = s.substr(open + 1, close - open - 1);
    std::replace(body.begin(), body.end(), ',', ' ');
    std::istringstream in(body);
    double x;
    while (in >> x) v->push_back(x);
    return close;
  };
  size_t pos = 0;
  while ((pos = s.find("point [", pos)) != std::string::npos) {
    const int64_t base = int64_t(out.mesh.positions.size() / 3);
    std::vector<double> p, idx;
    pos = numbers(pos, &p);
    for (double c : p) out.mesh.positions.push_back(float(c));
    size_t ci = s.find("coordIndex", pos);
    if (ci == std::string::npos) break;
    pos = numbers(ci, &idx);
    std::vector<int64_t> poly;
    for (double d : idx) {
      if (d < 0) {
        add_polygon(poly, &out.mesh);
        poly.clear();
      } else {
        poly.push_back(base + int64_t(d));
      }
    }
    add_polygon(poly, &out.mesh);
  }
  return out;
}

std::vector<uint8_t> base64(const std::string& s) {
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char ch : s) {
    int v;
    if (ch >= 'A' && ch <= 'Z') v = ch - 'A';
    else if (ch >= 'a' && ch <= 'z') v = ch - 'a' + 26;
    else if (ch >= '0' && ch <= '9') v = ch - '0' + 52;
    else if (ch == '+') v = 62;
    else if (ch == '/') v = 63;
    else continue;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
    }
  }
  return out;
}

// glTF 2.0 with data-URI buffers (vtkGLTFExporter with InlineDataOn), mode 4
// primitives, node matrices applied (VTK writes none on mesh nodes).
ImportedMesh read_gltf(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "gltf";
  json j = json::parse(slurp(path));
  std::vector<std::vector<uint8_t>> buffers;
  for (const auto& b : j["buffers"]) {
    std::string uri = b["uri"];
    buffers.push_back(base64(uri.substr(uri.find(',') + 1)));
  }
  auto accessor = [&](int i, std::vector<double>* v) {
    const json& a = j["accessors"][i];
    const json& bv = j["bufferViews"][a["bufferView"].get<int>()];
    const std::vector<uint8_t>& buf = buffers[bv["buffer"].get<int>()];
    size_t off = bv.value("byteOffset", 0) + a.value("byteOffset", 0);
    int comps = a["type"] == "VEC3" ? 3 : 1;
    int ct = a["componentType"];
    size_t size = ct == 5126 || ct == 5125 ? 4 : ct == 5123 ? 2 : 1;
    size_t stride = bv.value("byteStride", size_t(comps) * size);
    for (size_t n = 0; n < a["count"].get<size_t>(); ++n)
      for (int c = 0; c < comps; ++c) {
        const uint8_t* p = buf.data() + off + n * stride + size_t(c) * size;
        if (ct == 5126) {
          float f;
          std::memcpy(&f, p, 4);
          v->push_back(f);
        } else if (ct == 5125) {
          uint32_t u;
          std::memcpy(&u, p, 4);
          v->push_back(u);
        } else if (ct == 5123) {
          uint16_t u;
          std::memcpy(&u, p, 2);
          v->push_back(u);
        } else {
          v->push_back(*p);
        }
      }
  };
  for (const auto& node : j["nodes"]) {
    if (!node.contains("mesh")) continue;
    double M[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // column-major
    if (node.contains("matrix"))
      for (int k = 0; k < 16; ++k) M[k] = node["matrix"][k];
    for (const auto& prim : j["meshes"][node["mesh"].get<int>()]["primitives"]) {
      if (prim.value("mode", 4) != 4) continue;
      const uint32_t base = uint32_t(out.mesh.positions.size() / 3);
      std::vector<double> p, idx;
      accessor(prim["attributes"]["POSITION"], &p);
      for (size_t n = 0; n < p.size(); n += 3)
        for (int r = 0; r < 3; ++r)
          out.mesh.positions.push_back(float(M[r] * p[n] + M[4 + r] * p[n + 1] + M[8 + r] * p[n + 2] + M[12 + r]));
      accessor(prim["indices"], &idx);
      for (double d : idx) out.mesh.triangles.push_back(base + uint32_t(d));
    }
  }
  return out;
}

// Binary STL (vtkSTLWriter): three corners per triangle, not welded (the
// comparison below is by corner positions).
ImportedMesh read_stl(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "stl";
  const std::string b = slurp(path);
  uint32_t n;
  std::memcpy(&n, b.data() + 80, 4);
  if (b.size() != 84 + 50 * size_t(n)) throw std::runtime_error(path + ": not a binary STL");
  for (uint32_t t = 0; t < n; ++t) {
    for (int k = 0; k < 9; ++k) {
      float f;
      std::memcpy(&f, b.data() + 84 + 50 * size_t(t) + 12 + 4 * k, 4);
      out.mesh.positions.push_back(f);
    }
    for (uint32_t k = 0; k < 3; ++k) out.mesh.triangles.push_back(3 * t + k);
  }
  return out;
}

// VTK legacy POLYDATA, the two layouts the fixtures use: vtkPolyDataWriter's
// BINARY version 5.1 (big-endian float32 POINTS, POLYGONS as OFFSETS and
// CONNECTIVITY in vtktypeint64) and its ASCII version 4.2 TRIANGLE_STRIPS
// (a count before each strip; odd triangles flipped).
ImportedMesh read_vtk_polydata(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "vtk";
  const std::string b = slurp(path);
  const auto after = [&](const std::string& key) {
    const size_t at = b.find(key);
    if (at == std::string::npos) throw std::runtime_error(path + ": no '" + key + "'");
    return at + key.size();
  };
  const auto be = [&](size_t at, int bytes) {
    uint64_t u = 0;
    for (int k = 0; k < bytes; ++k) u = (u << 8) | uint8_t(b[at + size_t(k)]);
    return u;
  };
  const size_t n = std::stoul(b.substr(after("\nPOINTS ")));
  if (b.find("\nBINARY\n") != std::string::npos) {
    size_t at = b.find('\n', after("\nPOINTS ")) + 1;
    for (size_t k = 0; k < 3 * n; ++k, at += 4) {
      const uint32_t u = uint32_t(be(at, 4));
      float f;
      std::memcpy(&f, &u, 4);
      out.mesh.positions.push_back(f);
    }
    const size_t cells = std::stoul(b.substr(after("\nPOLYGONS "))) - 1;
    size_t off = after("OFFSETS vtktypeint64\n"), conn = after("CONNECTIVITY vtktypeint64\n");
    for (size_t c = 0; c < cells; ++c) {
      const uint64_t lo = be(off + 8 * c, 8), hi = be(off + 8 * (c + 1), 8);
      if (hi - lo != 3) throw std::runtime_error(path + ": a polygon that is not a triangle");
      for (uint64_t k = lo; k < hi; ++k) out.mesh.triangles.push_back(uint32_t(be(conn + 8 * k, 8)));
    }
    return out;
  }
  std::istringstream in(b.substr(b.find('\n', after("\nPOINTS ")) + 1));
  for (size_t k = 0; k < 3 * n; ++k) {
    double v;
    in >> v;
    out.mesh.positions.push_back(float(v));
  }
  std::istringstream st(b.substr(after("\nTRIANGLE_STRIPS ")));
  size_t strips, size;
  st >> strips >> size;
  for (size_t s = 0; s < strips; ++s) {
    size_t k;
    st >> k;
    std::vector<uint32_t> v(k);
    for (uint32_t& x : v) st >> x;
    for (size_t j = 0; j + 2 < k; ++j) {
      const uint32_t t[3] = {v[j], j % 2 ? v[j + 2] : v[j + 1], j % 2 ? v[j + 1] : v[j + 2]};
      out.mesh.triangles.insert(out.mesh.triangles.end(), t, t + 3);
    }
  }
  if (!st) throw std::runtime_error(path + ": short TRIANGLE_STRIPS");
  return out;
}

// Binary PLY as the fixture's vtkPLYWriter writes it: float x y z (the only
// vertex properties), faces as "list uchar int vertex_indices", either byte order.
ImportedMesh read_ply_binary(const std::string& path) {
  ImportedMesh out;
  out.source = path;
  out.format = "ply";
  const std::string b = slurp(path);
  const size_t end = b.find("end_header\n");
  if (end == std::string::npos) throw std::runtime_error(path + ": no end_header");
  const std::string head = b.substr(0, end);
  const bool big = head.find("format binary_big_endian 1.0") != std::string::npos;
  if (!big && head.find("format binary_little_endian 1.0") == std::string::npos) {
    throw std::runtime_error(path + ": not binary PLY");
  }
  const size_t nv = std::stoul(head.substr(head.find("element vertex ") + 15));
  const size_t nf = std::stoul(head.substr(head.find("element face ") + 13));
  size_t at = end + 11;
  const auto u32 = [&](size_t p) {
    uint32_t u = 0;
    for (int k = 0; k < 4; ++k) u = (u << 8) | uint8_t(b[p + size_t(big ? k : 3 - k)]);
    return u;
  };
  for (size_t k = 0; k < 3 * nv; ++k, at += 4) {
    const uint32_t u = u32(at);
    float f;
    std::memcpy(&f, &u, 4);
    out.mesh.positions.push_back(f);
  }
  for (size_t f = 0; f < nf; ++f) {
    const size_t n = uint8_t(b[at++]);
    if (n != 3) throw std::runtime_error(path + ": a face that is not a triangle");
    for (size_t k = 0; k < 3; ++k, at += 4) out.mesh.triangles.push_back(u32(at));
  }
  return out;
}

ImportedMesh read_mesh_locally(const std::string& path) {
  auto ends = [&](const char* e) {
    return path.size() >= std::strlen(e) && path.compare(path.size() - std::strlen(e), std::string::npos, e) == 0;
  };
  if (ends(".obj")) return read_obj(path);
  if (ends(".wrl")) return read_vrml(path);
  if (ends(".gltf")) return read_gltf(path);
  if (ends(".stl")) return read_stl(path);
  if (ends(".vtk")) return read_vtk_polydata(path);
  if (ends(".ply")) return read_ply_binary(path);
  throw std::runtime_error("no test reader for " + path);
}

// Fixtures go through the converters' own readers; the test-local ones
// above check them (ImportMeshMatchesTestReader) and stand in where
// import_mesh loses vertices the transcoder needs.
ImportedMesh read_mesh(const std::string& path) { return isc::convert::import_mesh(path); }

// ---- Comparison ------------------------------------------------------------

struct Crossings {
  std::map<std::array<uint32_t, 3>, std::pair<uint8_t, std::vector<uint16_t>>> at;  // point -> symbol, q values
  size_t edges = 0;
};

Crossings crossings(const isc::File& f, std::array<int64_t, 3> shift = {0, 0, 0}) {
  isc::detail::CodeList l = isc::detail::decode_code_list(f.grid, f.surfaces.at(0), "test");
  Crossings c;
  size_t n = 0;
  for (size_t i = 0; i < l.points.size(); ++i) {
    std::array<uint32_t, 3> p;
    for (int a = 0; a < 3; ++a) p[a] = uint32_t(int64_t(l.points[i][a]) + shift[a]);
    auto& e = c.at[p];
    e.first = l.symbols[i];
    for (int a = 0; a < 3; ++a)
      if (l.symbols[i] & (1 << a)) e.second.push_back(l.tcodes[n++]);
  }
  c.edges = n;
  return c;
}

// Points and symbols equal, q within one step; returns a description of the first difference.
std::string compare(const Crossings& a, const Crossings& b, int* max_dq) {
  *max_dq = 0;
  if (a.at.size() != b.at.size())
    return "point counts differ: " + std::to_string(a.at.size()) + " vs " + std::to_string(b.at.size());
  for (auto ia = a.at.begin(), ib = b.at.begin(); ia != a.at.end(); ++ia, ++ib) {
    auto pt = [](const std::array<uint32_t, 3>& p) {
      return "(" + std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2]) + ")";
    };
    if (ia->first != ib->first) return "point " + pt(ia->first) + " vs " + pt(ib->first);
    if (ia->second.first != ib->second.first)
      return "symbol at " + pt(ia->first) + ": " + std::to_string(ia->second.first) + " vs " + std::to_string(ib->second.first);
    for (size_t k = 0; k < ia->second.second.size(); ++k)
      *max_dq = std::max(*max_dq, std::abs(int(ia->second.second[k]) - int(ib->second.second[k])));
  }
  return "";
}

isc::Volume crop(const isc::Volume& v, const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi) {
  isc::Volume out = v;
  const size_t vs = isc::voxel_size(v.type);
  for (int a = 0; a < 3; ++a) out.dims[a] = hi[a] - lo[a];
  out.data.assign(out.voxel_count() * vs, 0);
  for (uint32_t k = 0; k < out.dims[2]; ++k)
    for (uint32_t j = 0; j < out.dims[1]; ++j) {
      size_t src = ((size_t(k + lo[2]) * v.dims[1] + (j + lo[1])) * v.dims[0] + lo[0]) * vs;
      size_t dst = ((size_t(k) * out.dims[1] + j) * out.dims[0]) * vs;
      std::memcpy(out.data.data() + dst, v.data.data() + src, size_t(out.dims[0]) * vs);
    }
  for (int r = 0; r < 3; ++r)
    out.affine.m[r][3] = v.affine.m[r][3] + v.affine.m[r][0] * lo[0] + v.affine.m[r][1] * lo[1] + v.affine.m[r][2] * lo[2];
  return out;
}

std::vector<double> vertex_normals(const isc::Mesh& m) {
  std::vector<double> n(m.positions.size(), 0.0);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const float* a = &m.positions[3 * size_t(m.triangles[3 * t])];
    const float* b = &m.positions[3 * size_t(m.triangles[3 * t + 1])];
    const float* c = &m.positions[3 * size_t(m.triangles[3 * t + 2])];
    double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    double w[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) n[3 * size_t(m.triangles[3 * t + k]) + r] += x[r];
  }
  return n;
}

double max_abs(const isc::Mesh& m) {
  double r = 0;
  for (float f : m.positions) r = std::max(r, double(std::fabs(f)));
  return r;
}

// The decoded mesh has the input's orientation: vertex normals on the same
// position point the same way (positions matched to within the bound).
double orientation_agreement(const isc::Mesh& in, const isc::Mesh& out, double tol) {
  std::vector<double> ni = vertex_normals(in), no = vertex_normals(out);
  std::map<std::array<long long, 3>, size_t> grid;  // input vertices by rounded position
  auto key = [&](const float* p) {
    return std::array<long long, 3>{std::llround(p[0] / tol), std::llround(p[1] / tol), std::llround(p[2] / tol)};
  };
  for (size_t v = 0; v < in.vertex_count(); ++v) grid[key(&in.positions[3 * v])] = v;
  size_t same = 0, total = 0;
  for (size_t v = 0; v < out.vertex_count(); ++v) {
    auto it = grid.find(key(&out.positions[3 * v]));
    if (it == grid.end()) continue;
    double d = 0;
    for (int r = 0; r < 3; ++r) d += ni[3 * it->second + r] * no[3 * v + r];
    if (d == 0) continue;
    ++total;
    if (d > 0) ++same;
  }
  return total ? double(same) / double(total) : 0.0;
}

json fixtures() { return json::parse(slurp(kFixtures + "/fixtures.json"))["fixtures"]; }

std::string describe(const ToIscReport& r) {
  char b[512];
  std::snprintf(b, sizeof b,
                "vertices %zu, crossed edges %zu, merged %zu, guessed %zu, max error %.3g (bound %.3g), topology "
                "differences %zu",
                r.input_vertices, r.crossed_edges, r.merged_vertices, r.guessed_edges, r.max_vertex_error,
                r.quantization_bound, r.topology_differences);
  std::string s = b;
  for (const std::string& n : r.notices) s += "\n    " + n;
  return s;
}

class McFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(McFixture, TranscodesExactly) {
  json fx;
  for (const json& f : fixtures())
    if (f["file"] == GetParam()) fx = f;
  ASSERT_FALSE(fx.is_null());
  const std::string path = kFixtures + "/" + GetParam();
  ImportedMesh mesh = read_mesh(path);
  ASSERT_GT(mesh.mesh.triangle_count(), 0u);
  // Every vertex the writer wrote, used or not: vtkMarchingCubes leaves the
  // grid-point vertices whose triangles all collapsed as unused points, and
  // they stand for crossed edges.
  EXPECT_EQ(mesh.mesh.vertex_count(), fx["reported"]["points"].get<size_t>())
      << "import_mesh dropped vertices of " << GetParam() << "; continuing with the test's reader";
  if (mesh.mesh.vertex_count() != fx["reported"]["points"].get<size_t>()) mesh = read_mesh_locally(path);
  EXPECT_EQ(mesh.mesh.triangle_count(), fx["reported"]["triangles"].get<size_t>());

  const int m = 8;
  ToIscOptions opt;
  opt.tbits = m;
  ToIscReport rep;
  std::optional<isc::File> f = transcode(mesh, opt, &rep);
  ASSERT_TRUE(f.has_value()) << rep.why;
  std::printf("[ %s ] %s\n", GetParam().c_str(), describe(rep).c_str());
  EXPECT_EQ(rep.method, isc::convert::Method::Transcode);
  EXPECT_EQ(rep.input_vertices, mesh.mesh.vertex_count());
  EXPECT_EQ(rep.crossed_edges, fx["crossed_edges"].get<size_t>());
  EXPECT_EQ(rep.guessed_edges, 0u);
  // Every vertex within the quantization bound (plus float32 rounding).
  const double slack = 8 * double(FLT_EPSILON) * max_abs(mesh.mesh);
  EXPECT_LE(rep.max_vertex_error, rep.quantization_bound + slack);
  double smax = 0;
  for (int a = 0; a < 3; ++a) smax = std::max(smax, fx["spacing"][a].get<double>());
  EXPECT_NEAR(rep.quantization_bound, std::ldexp(smax, -(m + 1)), 1e-6 * std::ldexp(smax, -(m + 1)));

  // The inferred grid is the volume's, up to a whole number of cells.
  std::array<int64_t, 3> shift;
  for (int a = 0; a < 3; ++a) {
    const double s = fx["spacing"][a], o = fx["origin"][a];
    EXPECT_NEAR(rep.spacing[a], s, 1e-6 * s) << "axis " << a;
    double k = (rep.origin[a] - o) / s;
    EXPECT_NEAR(k, std::nearbyint(k), 1e-5) << "axis " << a;
    shift[a] = int64_t(std::nearbyint(k));
  }

  // The file decodes to a mesh with the input's orientation.
  isc::File back = isc::read_buffer(isc::write_buffer(*f).data(), isc::write_buffer(*f).size());
  isc::Mesh dec = isc::decode(back, 0);
  EXPECT_GE(dec.vertex_count(), rep.crossed_edges);
  EXPECT_GT(orientation_agreement(mesh.mesh, dec, 1e-3 * smax), 0.99);
  EXPECT_EQ(back.surfaces[0].isovalue, 0.0);
  EXPECT_EQ(back.grid.voxel_type, isc::VoxelType::F32);

  // Against libisc's own encoder on the real volume.
  const std::string vol_path = std::string(ISC_SHARED_DATA) + "/" + fx["volume"].get<std::string>();
  if (!exists(vol_path)) GTEST_SKIP() << vol_path << " is absent: encoder comparison skipped";
  isc::Volume vol = isc::read_volume(vol_path);
  std::array<uint32_t, 3> lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = fx["crop_lo"][a], hi[a] = fx["crop_hi"][a];
  if (lo != std::array<uint32_t, 3>{0, 0, 0} || hi != vol.dims) vol = crop(vol, lo, hi);
  isc::EncodeOptions eo;
  double iso = fx["isovalue"];
  // scikit-image puts v == level with the lower side: libisc's surface just above the level.
  if (fx["inside_rule"] == ">") iso = std::nextafter(iso, HUGE_VAL);
  eo.isovalues = {iso};
  eo.tbits = m;
  isc::File ref = isc::encode(vol, eo);
  Crossings want = crossings(ref);
  int dq = 0;
  std::string diff = compare(crossings(*f, shift), want, &dq);
  EXPECT_EQ(diff, "") << "inferred grid";
  EXPECT_LE(dq, 1) << "inferred grid";
  EXPECT_EQ(want.edges, rep.crossed_edges);

  // With the grid given (origin, spacing, dims of the volume).
  ToIscOptions given = opt;
  std::array<double, 3> o, s;
  for (int a = 0; a < 3; ++a) o[a] = fx["origin"][a], s[a] = fx["spacing"][a];
  given.grid.origin = o;
  given.grid.spacing = s;
  given.grid.dims = vol.dims;
  ToIscReport rep2;
  std::optional<isc::File> g = transcode(mesh, given, &rep2);
  ASSERT_TRUE(g.has_value()) << rep2.why;
  EXPECT_EQ(g->grid.dims, vol.dims);
  diff = compare(crossings(*g), want, &dq);
  EXPECT_EQ(diff, "") << "given grid";
  EXPECT_LE(dq, 1) << "given grid";
  EXPECT_EQ(rep2.guessed_edges, 0u);
  EXPECT_LE(rep2.max_vertex_error, rep2.quantization_bound + slack);
  // The encoder's inside is v >= c; the transcoded one is the mesh's inside.
  // For VTK (normals to lower values) they agree; for scikit-image they are complements.
  const bool same_side = fx["inside_rule"] == ">=";
  EXPECT_EQ(g->surfaces[0].origin_inside, same_side ? ref.surfaces[0].origin_inside : !ref.surfaces[0].origin_inside);
}

// import_mesh reads the fixtures as the test's own readers do: the same
// triangles, corner positions bit for bit (vertex numbering may differ).
TEST_P(McFixture, ImportMeshMatchesTestReader) {
  const std::string path = kFixtures + "/" + GetParam();
  ImportedMesh a = isc::convert::import_mesh(path), b = read_mesh_locally(path);
  ASSERT_EQ(a.mesh.triangle_count(), b.mesh.triangle_count());
  auto corners = [](const isc::Mesh& m) {
    std::vector<std::array<float, 9>> t(m.triangle_count());
    for (size_t n = 0; n < t.size(); ++n)
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r) t[n][3 * k + r] = m.positions[3 * size_t(m.triangles[3 * n + k]) + r];
    std::sort(t.begin(), t.end());
    return t;
  };
  EXPECT_TRUE(corners(a.mesh) == corners(b.mesh));
}

std::vector<std::string> fixture_names() {
  std::vector<std::string> names;
  try {
    for (const json& f : fixtures()) names.push_back(f["file"]);
  } catch (const std::exception&) {
  }
  return names;
}

INSTANTIATE_TEST_SUITE_P(Transcode, McFixture, ::testing::ValuesIn(fixture_names()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// ---- Without the fixtures -----------------------------------------------

// A libisc-decoded mesh is a grid-edge mesh: transcoding it gives back the
// same code list, q for q (t^ = (q + 1/2) / 2^m recovers q), and the same
// orientation bit.
isc::Volume worked_example() {  // spec §13
  isc::Volume v;
  v.dims = {3, 3, 3};
  v.type = isc::VoxelType::U8;
  v.data.assign(27, 0);
  v.data[13] = 200;
  return v;
}

// The decoded mesh, transcoded on the volume's grid, gives the same crossings
// and the same mesh bit for bit. With `via` (a mesh file name such as
// "x.stl"), the mesh goes through that file first: written by the exporter,
// read back by import_mesh.
void expect_roundtrip(const isc::Volume& vol, double iso, int m, const std::string& via = "") {
  isc::EncodeOptions eo;
  eo.isovalues = {iso};
  eo.tbits = m;
  isc::File ref = isc::encode(vol, eo);
  const isc::Mesh decoded = isc::decode(ref, 0);
  ImportedMesh in;
  in.mesh = decoded;
  in.source = "decoded";
  if (!via.empty()) {
    const std::string path =
        (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + via)).string();
    isc::convert::ExportOptions o;
    o.overwrite = true;
    if (isc::mesh_format_from_path(path, nullptr)) {
      isc::MeshWriteOptions w;  // .ply: libisc's own writer (isc decode -o x.ply)
      w.overwrite = true;
      isc::write_mesh(path, {{"surface", &decoded}}, w);
    } else {
      isc::convert::export_meshes({{"surface", &decoded}}, path, o);
    }
    in = isc::convert::import_mesh(path);
    std::filesystem::remove(path);
    EXPECT_EQ(in.mesh.vertex_count(), decoded.vertex_count()) << via << ": one vertex per crossed edge";
  }
  ToIscOptions opt;
  opt.tbits = m;
  opt.grid = isc::convert::detail::grid_hint_of(vol);
  ToIscReport rep;
  std::optional<isc::File> f = transcode(in, opt, &rep);
  ASSERT_TRUE(f.has_value()) << rep.why;
  int dq = 0;
  EXPECT_EQ(compare(crossings(*f), crossings(ref), &dq), "");
  EXPECT_EQ(dq, 0);
  EXPECT_EQ(f->surfaces[0].origin_inside, ref.surfaces[0].origin_inside);
  EXPECT_EQ(f->surfaces[0].triangle_count, ref.surfaces[0].triangle_count);
  EXPECT_EQ(rep.topology_differences, 0u);
  EXPECT_EQ(rep.merged_vertices, 0u);
  isc::Mesh again = isc::decode(*f, 0);
  EXPECT_EQ(again.positions, decoded.positions);
  EXPECT_EQ(again.triangles, decoded.triangles);
}

TEST(Transcode, WorkedExampleRoundTrip) { expect_roundtrip(worked_example(), 100, 4); }

TEST(Transcode, RealVolumeRoundTrip) {
  const std::string p = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  if (!exists(p)) GTEST_SKIP() << p << " is absent";
  isc::Volume v = isc::read_volume(p);
  for (int m : {4, 8, 12}) expect_roundtrip(v, 50, m);
}

// The worked example and fuel at m = 4, 8, 12 through a mesh file `via`.
void expect_roundtrips_via(const std::string& via) {
  for (int m : {4, 8, 12}) {
    SCOPED_TRACE("m = " + std::to_string(m));
    expect_roundtrip(worked_example(), 100, m, via);
  }
  const std::string p = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  if (!exists(p)) GTEST_SKIP() << p << " is absent";
  isc::Volume v = isc::read_volume(p);
  for (int m : {4, 8, 12}) expect_roundtrip(v, 50, m, via);
}

// Through binary STL (a triangle soup: the reader welds the corners back).
TEST(Transcode, StlRoundTrip) { expect_roundtrips_via("isc_transcode_roundtrip.stl"); }

// Through VTK legacy polydata (isc2vtk's BINARY file, read by vtk2isc's reader).
TEST(Transcode, VtkRoundTrip) { expect_roundtrips_via("isc_transcode_roundtrip.vtk"); }

// Through PLY (isc decode's binary_little_endian file, read by ply2isc's reader).
TEST(Transcode, PlyRoundTrip) { expect_roundtrips_via("isc_transcode_roundtrip.ply"); }

TEST(Transcode, InferredGridOfDecodedMesh) {
  const std::string p = std::string(ISC_SHARED_DATA) + "/headsq.vti";
  if (!exists(p)) GTEST_SKIP() << p << " is absent";
  isc::Volume v = isc::read_volume(p);
  isc::EncodeOptions eo;
  eo.isovalues = {1150};
  isc::File ref = isc::encode(v, eo);
  ImportedMesh in;
  in.mesh = isc::decode(ref, 0);
  ToIscReport rep;
  std::optional<isc::File> f = transcode(in, ToIscOptions{}, &rep);
  ASSERT_TRUE(f.has_value()) << rep.why;
  EXPECT_NEAR(rep.spacing[0], 3.2, 1e-6);
  EXPECT_NEAR(rep.spacing[1], 3.2, 1e-6);
  EXPECT_NEAR(rep.spacing[2], 1.5, 1e-6);
  std::array<int64_t, 3> shift;
  for (int a = 0; a < 3; ++a) shift[a] = std::llround((rep.origin[a] - v.affine.m[a][3]) / rep.spacing[a]);
  int dq = 0;
  EXPECT_EQ(compare(crossings(*f, shift), crossings(ref), &dq), "");
  EXPECT_EQ(dq, 0);
}

TEST(Transcode, ReversedOrientationFlipsTheInside) {
  // A libisc-decoded mesh, every triangle reversed: the same edges, the other side inside.
  const std::string p = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  isc::Volume vol = exists(p) ? isc::read_volume(p) : worked_example();
  isc::EncodeOptions eo;
  eo.isovalues = {exists(p) ? 50.0 : 100.0};
  isc::File ref = isc::encode(vol, eo);
  ImportedMesh in;
  in.mesh = isc::decode(ref, 0);
  for (size_t t = 0; t < in.mesh.triangle_count(); ++t) std::swap(in.mesh.triangles[3 * t + 1], in.mesh.triangles[3 * t + 2]);
  ToIscOptions opt;
  opt.grid = isc::convert::detail::grid_hint_of(vol);
  ToIscReport r;
  std::optional<isc::File> f = transcode(in, opt, &r);
  ASSERT_TRUE(f.has_value()) << r.why;
  int dq = 0;
  EXPECT_EQ(compare(crossings(*f), crossings(ref), &dq), "");
  EXPECT_EQ(dq, 0);
  EXPECT_NE(f->surfaces[0].origin_inside, ref.surfaces[0].origin_inside);
  EXPECT_GT(orientation_agreement(in.mesh, isc::decode(*f, 0), 1e-3), 0.99);
}

TEST(Transcode, ReversedVtkMesh) {
  // A VTK mesh reversed: grid-point vertices now lie on the mesh's outside.
  // Where no cell tells, they are still taken to be inside; the decoded mesh
  // is the input's either way, cell for cell.
  for (const char* name : {"fuel_mc_iso10.gltf", "fuel_mc_iso50.obj"}) {
    const std::string path = kFixtures + "/" + name;
    if (!exists(path)) GTEST_SKIP() << "no fixtures";
    ImportedMesh in = read_mesh(path);
    ToIscReport r1, r2;
    std::optional<isc::File> a = transcode(in, ToIscOptions{}, &r1);
    ASSERT_TRUE(a.has_value()) << r1.why;
    for (size_t t = 0; t < in.mesh.triangle_count(); ++t) std::swap(in.mesh.triangles[3 * t + 1], in.mesh.triangles[3 * t + 2]);
    std::optional<isc::File> b = transcode(in, ToIscOptions{}, &r2);
    ASSERT_TRUE(b.has_value()) << r2.why;
    std::printf("[ %s reversed ] %s\n", name, describe(r2).c_str());
    EXPECT_EQ(r2.topology_differences, r1.topology_differences) << name;
    EXPECT_LE(r2.max_vertex_error, r2.quantization_bound * (1 + 1e-6)) << name;
    EXPECT_GT(orientation_agreement(in.mesh, isc::decode(*b, 0), 1e-3), 0.99) << name;
  }
}

TEST(Transcode, Deterministic) {
  const std::string path = kFixtures + "/fuel_mc_iso10.gltf";
  if (!exists(path)) GTEST_SKIP() << "no fixtures";
  ImportedMesh in = read_mesh(path);
  ToIscReport r;
  auto a = transcode(in, ToIscOptions{}, &r), b = transcode(in, ToIscOptions{}, &r);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(isc::write_buffer(*a), isc::write_buffer(*b));
}

TEST(Transcode, IsovalueGoesToMetadata) {
  ImportedMesh in;
  in.mesh = isc::decode(isc::encode(worked_example(), [] {
    isc::EncodeOptions o;
    o.isovalues = {100};
    return o;
  }()), 0);
  in.source = "dir/example.obj";
  in.format = "obj";
  ToIscReport r;
  isc::convert::detail::TranscodeExtras x;
  x.isovalue = 100;
  std::optional<isc::File> f = transcode(in, ToIscOptions{}, &r, x);
  ASSERT_TRUE(f.has_value()) << r.why;
  std::map<std::string, std::string> meta(f->metadata.begin(), f->metadata.end());
  EXPECT_EQ(meta.count("source"), 0u);  // to_isc adds it
  EXPECT_NE(meta["description"].find("marching-cubes mesh (obj)"), std::string::npos);
  EXPECT_EQ(meta["source_isovalue"], "100");
  EXPECT_EQ(f->surfaces[0].isovalue, 0.0);
}

TEST(Transcode, TriangleSoup) {
  // Every triangle with its own three vertices (as some writers store them):
  // coincident vertices on one edge are one crossing; the same file results.
  const std::string path = kFixtures + "/fuel_mc_iso10.gltf";
  if (!exists(path)) GTEST_SKIP() << "no fixtures";
  ImportedMesh in = read_mesh(path), soup = in;
  soup.mesh.triangles.clear();
  for (size_t n = 0; n < in.mesh.triangles.size(); ++n) {
    for (int r = 0; r < 3; ++r) soup.mesh.positions.push_back(in.mesh.positions[3 * size_t(in.mesh.triangles[n]) + r]);
    soup.mesh.triangles.push_back(uint32_t(soup.mesh.positions.size() / 3 - 1));
  }
  ToIscReport r1, r2;
  std::optional<isc::File> a = transcode(in, ToIscOptions{}, &r1), b = transcode(soup, ToIscOptions{}, &r2);
  ASSERT_TRUE(a && b) << r1.why << " / " << r2.why;
  EXPECT_EQ(isc::write_buffer(*a), isc::write_buffer(*b));
  EXPECT_EQ(r2.topology_differences, r1.topology_differences);
}

TEST(Transcode, BoxMeshIsAMarchingCubesSurface) {
  // An axis-aligned cube, every vertex on a grid point: exactly what
  // vtkMarchingCubes writes for a 2x2x2 block at v = c in v < c (the face
  // cells give the quads, the edge and corner cells collapse). Its 24 crossed
  // edges are recovered from the 8 grid-point vertices alone.
  ImportedMesh in;
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 3; ++a) in.mesh.positions.push_back(float(2 * ((c >> a) & 1)));
  in.mesh.triangles = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                       2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  ToIscReport r;
  std::optional<isc::File> f = transcode(in, ToIscOptions{}, &r);
  ASSERT_TRUE(f.has_value()) << r.why;
  EXPECT_EQ(r.crossed_edges, 24u);
  EXPECT_EQ(r.merged_vertices, 8u);
  EXPECT_EQ(r.guessed_edges, 0u);
  EXPECT_EQ(r.dims, (std::array<uint32_t, 3>{4, 4, 4}));  // one layer around the box
  EXPECT_LE(r.max_vertex_error, r.quantization_bound * (1 + 1e-9));
  auto volume = [](const isc::Mesh& m) {  // signed: > 0 when the normals point out
    double v = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const float* a = &m.positions[3 * size_t(m.triangles[3 * t])];
      const float* b = &m.positions[3 * size_t(m.triangles[3 * t + 1])];
      const float* c = &m.positions[3 * size_t(m.triangles[3 * t + 2])];
      v += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
            double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0])) / 6;
    }
    return v;
  };
  EXPECT_DOUBLE_EQ(volume(in.mesh), 8.0);
  EXPECT_NEAR(volume(isc::decode(*f, 0)), 8.0, 0.1);
}

TEST(Transcode, RejectsMeshesOffTheGrid) {
  ImportedMesh in;  // a tetrahedron at arbitrary positions
  in.mesh.positions = {0.1f, 0.2f, 0.3f, 1.7f, 0.4f, 0.9f, 0.5f, 1.9f, 0.2f, 0.6f, 0.7f, 1.8f};
  in.mesh.triangles = {0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0};
  in.source = "tetra.obj";
  ToIscReport r;
  EXPECT_FALSE(transcode(in, ToIscOptions{}, &r).has_value());
  EXPECT_NE(r.why.find("tetra.obj: not a grid-edge mesh"), std::string::npos) << r.why;

  ImportedMesh none;
  EXPECT_FALSE(transcode(none, ToIscOptions{}, &r).has_value());
  EXPECT_NE(r.why.find("no triangles"), std::string::npos) << r.why;
}

TEST(Transcode, RejectsAMissingCrossing) {
  // A libisc-decoded mesh without one of its vertices (and that vertex's
  // triangles): one crossed grid edge is missing, so no inside/outside field
  // has the remaining crossings, and the error names a grid point next to it.
  const std::string p = std::string(ISC_SHARED_DATA) + "/fuel.nii.gz";
  isc::Volume vol = exists(p) ? isc::read_volume(p) : worked_example();
  isc::EncodeOptions eo;
  eo.isovalues = {exists(p) ? 50.0 : 100.0};
  const isc::Mesh full = isc::decode(isc::encode(vol, eo), 0);
  const uint32_t gone = uint32_t(full.vertex_count() / 2);
  ImportedMesh in;
  in.source = "holed.obj";
  for (size_t v = 0; v < full.vertex_count(); ++v)
    if (v != gone) in.mesh.positions.insert(in.mesh.positions.end(), &full.positions[3 * v], &full.positions[3 * v + 3]);
  for (size_t t = 0; t < full.triangle_count(); ++t) {
    const uint32_t* c = &full.triangles[3 * t];
    if (c[0] == gone || c[1] == gone || c[2] == gone) continue;
    for (int k = 0; k < 3; ++k) in.mesh.triangles.push_back(c[k] - (c[k] > gone ? 1 : 0));
  }
  ToIscOptions opt;  // the volume's grid, so that the named point is in its indices
  opt.grid = isc::convert::detail::grid_hint_of(vol);
  ToIscReport r;
  EXPECT_FALSE(transcode(in, opt, &r).has_value());
  EXPECT_NE(r.why.find("holed.obj: not a grid-edge mesh"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("bound no inside/outside field"), std::string::npos) << r.why;
  const size_t at = r.why.find(" conflict");
  ASSERT_NE(at, std::string::npos) << r.why;
  const size_t pt = r.why.find("(first near grid point (", at);
  ASSERT_NE(pt, std::string::npos) << r.why;
  long n = 0;
  int x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(r.why.c_str() + r.why.rfind(':', at) + 2, "%ld", &n), 1) << r.why;
  EXPECT_GE(n, 1);
  ASSERT_EQ(std::sscanf(r.why.c_str() + pt, "(first near grid point (%d, %d, %d)", &x, &y, &z), 3) << r.why;
  const int named[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {  // the removed vertex lies on an edge of grid point floor(its index position)
    const double idx = (double(full.positions[3 * gone + a]) - vol.affine.m[a][3]) / vol.affine.m[a][a];
    EXPECT_LE(std::abs(named[a] - int(std::floor(idx))), 2) << r.why << " axis " << a << " index " << idx;
  }
}

TEST(Transcode, PartialGridHints) {
  // Spacing given, or origin given: the rest is inferred; the same crossings.
  const std::string path = kFixtures + "/headsq_mc_iso500.obj";
  if (!exists(path)) GTEST_SKIP() << "no fixtures";
  ImportedMesh in = read_mesh(path);
  ToIscReport r0, r1, r2;
  std::optional<isc::File> a = transcode(in, ToIscOptions{}, &r0);
  ASSERT_TRUE(a.has_value()) << r0.why;
  ToIscOptions spacing, origin;
  spacing.grid.spacing = std::array<double, 3>{3.2, 3.2, 1.5};
  origin.grid.origin = std::array<double, 3>{0, 0, 0};
  std::optional<isc::File> b = transcode(in, spacing, &r1), c = transcode(in, origin, &r2);
  ASSERT_TRUE(b && c) << r1.why << " / " << r2.why;
  EXPECT_EQ(r1.spacing, (std::array<double, 3>{3.2, 3.2, 1.5}));
  EXPECT_EQ(r2.origin, (std::array<double, 3>{0, 0, 0}));
  std::array<int64_t, 3> shift;
  for (int k = 0; k < 3; ++k) shift[k] = std::llround(r0.origin[k] / r0.spacing[k]);
  int dq = 0;
  EXPECT_EQ(compare(crossings(*a), crossings(*b), &dq), "");
  EXPECT_EQ(compare(crossings(*a, shift), crossings(*c), &dq), "");
  EXPECT_LE(dq, 1);
}

TEST(Transcode, RejectsAWrongGridHint) {
  const std::string path = kFixtures + "/headsq_mc_iso500.obj";
  if (!exists(path)) GTEST_SKIP() << "no fixtures";
  ImportedMesh in = read_mesh(path);
  ToIscOptions opt;
  opt.grid.spacing = std::array<double, 3>{3.2, 3.2, 3.0};  // z is 1.5
  ToIscReport r;
  EXPECT_FALSE(transcode(in, opt, &r).has_value());
  EXPECT_NE(r.why.find("lies on no grid edge"), std::string::npos) << r.why;
}

TEST(Transcode, RejectsBadTbits) {
  ImportedMesh in;
  ToIscOptions opt;
  opt.tbits = 17;
  EXPECT_THROW(transcode(in, opt, nullptr), isc::Error);
}

}  // namespace

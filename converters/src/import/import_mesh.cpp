// import_mesh(): picks the reader by extension; shared reader helpers.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include "util/path.h"
#include "import/import_internal.h"
#include "util/huge_pages.h"

namespace isc::convert {
namespace detail {

Xform Xform::translate(double x, double y, double z) {
  Xform t;
  t.m[0][3] = x;
  t.m[1][3] = y;
  t.m[2][3] = z;
  return t;
}

Xform Xform::scale(double x, double y, double z) {
  Xform t;
  t.m[0][0] = x;
  t.m[1][1] = y;
  t.m[2][2] = z;
  return t;
}

Xform Xform::axis_angle(double x, double y, double z, double angle) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0) || !std::isfinite(len)) return Xform();
  const double s = std::sin(angle / 2) / len;
  return quaternion(x * s, y * s, z * s, std::cos(angle / 2));
}

Xform Xform::quaternion(double x, double y, double z, double w) {
  const double len = std::sqrt(x * x + y * y + z * z + w * w);
  if (!(len > 0) || !std::isfinite(len)) return Xform();
  x /= len, y /= len, z /= len, w /= len;
  Xform t;
  t.m[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 0};
  t.m[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 0};
  t.m[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), 0};
  return t;
}

Xform Xform::operator*(const Xform& b) const {
  Xform r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = j == 3 ? m[i][3] : 0.0;
      for (int k = 0; k < 3; ++k) s += m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  }
  return r;
}

void Xform::apply(const double in[3], double out[3]) const {
  for (int i = 0; i < 3; ++i) out[i] = m[i][0] * in[0] + m[i][1] * in[1] + m[i][2] * in[2] + m[i][3];
}

double Xform::determinant() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

void Notices::add(const std::string& what, const std::string& where, const std::string& verb,
                  const std::string& plural) {
  const std::string key = verb + '\0' + what;
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    Entry e;
    e.verb = verb;
    e.what = what;
    e.plural = plural.empty() ? what + "s" : plural;
    e.where = where;
    e.order = entries_.size() + free_.size();
    it = entries_.emplace(key, e).first;
  }
  ++it->second.count;
}

std::vector<std::string> Notices::lines() const {
  std::vector<std::pair<size_t, std::string>> out;
  for (const auto& [key, e] : entries_) {
    std::string s = e.count == 1 ? e.verb + " " + e.what + (e.where.empty() ? "" : " at " + e.where)
                                 : e.verb + " " + std::to_string(e.count) + " " + e.plural +
                                       (e.where.empty() ? "" : " (first at " + e.where + ")");
    out.emplace_back(e.order, s);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> r;
  for (auto& p : out) r.push_back(std::move(p.second));
  r.insert(r.end(), free_.begin(), free_.end());
  return r;
}

uint32_t MeshSink::begin_part(const Xform& x, bool flip, uint64_t vertex_count, const std::string& where) {
  const uint64_t have = mesh_->vertex_count();
  if (vertex_count > kMaxImportVertices || have + vertex_count > kMaxImportVertices) {
    throw Error(kMeshDataError, source_ + ": " + where + ": more than " + std::to_string(kMaxImportVertices) +
                                    " vertices in total (limit of the importer)");
  }
  xform_ = x;
  const double det = x.determinant();
  if (!std::isfinite(det) || det == 0) {
    throw Error(kMeshDataError, source_ + ": " + where + ": transform is singular or not finite");
  }
  // A mirroring transform turns counter-clockwise triangles clockwise.
  flip_ = flip != (det < 0);
  base_ = uint32_t(have);
  const size_t need = size_t(3 * (have + vertex_count));
  if (need > mesh_->positions.capacity()) {
    mesh_->positions.reserve(std::max(need, 2 * mesh_->positions.capacity()));
    isc::detail::advise_huge_pages(mesh_->positions.data(), mesh_->positions.capacity() * sizeof(float));
  }
  return base_;
}

void MeshSink::reuse_part(uint32_t base, const Xform& x, bool flip) {
  xform_ = x;
  flip_ = flip != (x.determinant() < 0);
  base_ = base;
}

template <class Where>
void MeshSink::add_vertex(double x, double y, double z, const Where& where) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    throw Error(kMeshDataError, source_ + ": " + where() + ": vertex coordinate is not finite");
  }
  const double in[3] = {x, y, z};
  double out[3];
  xform_.apply(in, out);
  for (double v : out) {
    if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max())) {
      throw Error(kMeshDataError, source_ + ": " + where() + ": transformed vertex is beyond the float32 range");
    }
    mesh_->positions.push_back(float(v));
  }
}

void MeshSink::vertex(double x, double y, double z, const std::string& where) {
  add_vertex(x, y, z, [&where] { return where; });
}

void MeshSink::vertex(double x, double y, double z, uint64_t number) {
  add_vertex(x, y, z, [number] { return "vertex " + std::to_string(number); });
}

void MeshSink::reserve_triangles(uint64_t more) {
  const uint64_t want = mesh_->triangles.size() + 3 * std::min<uint64_t>(more, kMaxImportTriangles);
  if (want <= mesh_->triangles.capacity()) return;
  mesh_->triangles.reserve(size_t(std::max<uint64_t>(want, 2 * mesh_->triangles.capacity())));
  isc::detail::advise_huge_pages(mesh_->triangles.data(), mesh_->triangles.capacity() * sizeof(uint32_t));
}

void MeshSink::check_triangle_budget(uint64_t more) {
  if (mesh_->triangle_count() + more > kMaxImportTriangles) {
    throw Error(kMeshDataError, source_ + ": more than " + std::to_string(kMaxImportTriangles) +
                                    " triangles in total (limit of the importer)");
  }
}

void MeshSink::triangle(uint32_t a, uint32_t b, uint32_t c) {
  check_triangle_budget(1);
  if (flip_) std::swap(b, c);
  mesh_->triangles.push_back(base_ + a);
  mesh_->triangles.push_back(base_ + b);
  mesh_->triangles.push_back(base_ + c);
}

void MeshSink::polygon(const uint32_t* idx, size_t n) {
  check_triangle_budget(n >= 2 ? n - 2 : 0);
  for (size_t i = 1; i + 1 < n; ++i) triangle(idx[0], idx[i], idx[i + 1]);
}

bool parse_double(const char* begin, const char* end, double* out) {
  if (begin < end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto r = std::from_chars(begin, end, *out);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_int64(const char* begin, const char* end, int64_t* out) {
  if (begin < end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto r = std::from_chars(begin, end, *out);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace detail

namespace {

using isc::detail::lower_extension;  // util/path.h

}  // namespace

ImportedMesh import_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".glb" || ext == ".gltf") return detail::read_gltf(path);  // GLB or JSON: by the magic
  if (ext == ".obj") return detail::read_obj(path);
  if (ext == ".wrl" || ext == ".vrml") return detail::read_vrml(path);
  if (ext == ".stl") return detail::read_stl(path);
  if (ext == ".vtk") return detail::read_vtk(path);
  if (ext == ".ply") return detail::read_ply(path);
  throw Error(detail::kMeshFormatError,
              path + ": unknown mesh file extension '" + ext + "'; supported: .glb .gltf .obj .wrl .vrml .stl .vtk .ply");
}

}  // namespace isc::convert

// Shared pieces of the mesh readers (glTF, OBJ, VRML97, STL, VTK legacy, PLY): error codes, the
// transform type, notices and the triangle sink that enforces the limits.
#ifndef ISC_CONVERT_IMPORT_INTERNAL_H
#define ISC_CONVERT_IMPORT_INTERNAL_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "isc/convert/mesh_import.h"
#include "isc/error.h"

namespace isc::convert::detail {

// error.h has no mesh-specific codes yet; the readers use these two, so that
// a later MeshFormat / MeshData code is a change of these two lines.
//   kMeshFormatError: unknown extension, unsupported variant of a format
//     (VRML 1.0, Draco / meshopt compressed glTF, a required glTF extension
//     we do not implement).
//   kMeshDataError: the file is malformed: syntax error, truncated, an index
//     or accessor out of range, a non-finite coordinate.
// Unreadable files are ErrorCode::Io.
inline constexpr ErrorCode kMeshFormatError = ErrorCode::VolumeFormat;
inline constexpr ErrorCode kMeshDataError = ErrorCode::VolumeData;

// Hard limits of one imported mesh (untrusted input must not make us
// allocate without bound). Vertices are addressed by uint32; the triangle
// limit is that of decoded surfaces (§9: T <= 4E, E <= 2^28).
inline constexpr uint64_t kMaxImportVertices = uint64_t(1) << 28;
inline constexpr uint64_t kMaxImportTriangles = uint64_t(1) << 28;
// Nesting depth of glTF node trees and VRML node/field nesting.
inline constexpr int kMaxNestingDepth = 256;

// Affine transform, row-major 3x4: world = M * (x, y, z, 1).
struct Xform {
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
  static Xform translate(double x, double y, double z);
  static Xform scale(double x, double y, double z);
  // Rotation by `angle` radians about the axis (x, y, z) (normalized here;
  // a zero axis is the identity).
  static Xform axis_angle(double x, double y, double z, double angle);
  // Unit quaternion (x, y, z, w), normalized here.
  static Xform quaternion(double x, double y, double z, double w);
  Xform operator*(const Xform& b) const;  // this after b
  void apply(const double in[3], double out[3]) const;
  double determinant() const;  // of the linear part
};

// Notices grouped by kind: "skipped 3 Viewpoint nodes (first at line 12)".
class Notices {
 public:
  // `what` names the thing in the singular ("Viewpoint node"), `where` the
  // first place it happened ("line 12"); `plural` defaults to what + "s".
  void add(const std::string& what, const std::string& where, const std::string& verb = "skipped",
           const std::string& plural = "");
  void add_text(const std::string& text) { free_.push_back(text); }
  std::vector<std::string> lines() const;

 private:
  struct Entry {
    std::string verb, what, plural, where;
    size_t count = 0;
    size_t order = 0;
  };
  std::map<std::string, Entry> entries_;
  std::vector<std::string> free_;
};

// Appends vertices and triangles to a Mesh with transform, winding and
// limit checks. `source` names the file in error messages.
class MeshSink {
 public:
  MeshSink(Mesh* mesh, std::string source) : mesh_(mesh), source_(std::move(source)) {}
  // Starts a new part (a primitive, an OBJ file, an IndexedFaceSet):
  // positions are transformed by `x`; triangles are flipped when `flip`
  // (ccw FALSE, or a mirroring transform). Returns the index of its first vertex.
  uint32_t begin_part(const Xform& x, bool flip, uint64_t vertex_count, const std::string& where);
  // Starts a part on vertices already added (at `base`, by an earlier part
  // with the same transform).
  void reuse_part(uint32_t base, const Xform& x, bool flip);
  // Position of the part's next vertex; throws on non-finite input or output,
  // naming it by `where`, or as "vertex `number`" (OBJ: 1-based, so that a
  // file of millions of vertices builds no label unless one is wrong).
  void vertex(double x, double y, double z, const std::string& where);
  void vertex(double x, double y, double z, uint64_t number);
  // Room for `more` triangles (a hint; the budget is checked per triangle).
  void reserve_triangles(uint64_t more);
  // Triangle of part-local indices (already checked against the part's count).
  void triangle(uint32_t a, uint32_t b, uint32_t c);
  // Polygon as a fan around its first vertex (convex polygons); at least 3.
  void polygon(const uint32_t* idx, size_t n);

 private:
  void check_triangle_budget(uint64_t more);
  template <class Where>
  void add_vertex(double x, double y, double z, const Where& where);
  Mesh* mesh_;
  std::string source_;
  Xform xform_;
  bool flip_ = false;
  uint32_t base_ = 0;
};

// Locale-independent number parsing. Accepts a leading '+'. Whole token only.
bool parse_double(const char* begin, const char* end, double* out);
bool parse_int64(const char* begin, const char* end, int64_t* out);

// The readers. Each throws isc::Error naming `path`.
ImportedMesh read_gltf(const std::string& path);
ImportedMesh read_obj(const std::string& path);
ImportedMesh read_vrml(const std::string& path);
ImportedMesh read_stl(const std::string& path);
ImportedMesh read_vtk(const std::string& path);
ImportedMesh read_ply(const std::string& path);

// From memory (tests, and the file readers after loading the bytes).
ImportedMesh read_obj_text(const std::string& text, const std::string& name);
ImportedMesh read_vrml_text(const std::string& text, const std::string& name);
ImportedMesh read_stl_bytes(const uint8_t* data, size_t size, const std::string& name);

}  // namespace isc::convert::detail

#endif

// Wavefront OBJ reader: v and f (fo) statements; everything else is skipped.
// Our own parser rather than tinyobjloader: it reports the line of every
// error and checks every index before use (tinyobjloader's triangulation
// reads vertices through unchecked indices).
//
// - Faces "f v", "f v/vt", "f v//vn", "f v/vt/vn"; indices 1-based, or
//   negative = relative to the vertices defined so far (-1 is the last one).
// - Positive indices may refer to vertices defined later in the file; they
//   are checked against the final vertex count, and an error names the line.
// - Polygons are triangulated as fans around their first vertex.
// - Objects (o), groups (g), materials, smoothing groups are merged/ignored;
//   lines (l), points (p) and free-form geometry are skipped with a notice.
// - A backslash at the end of a line continues it on the next line.
#include <cmath>
#include <cstring>
#include <string_view>

#include "import/import_internal.h"
#include "util/huge_pages.h"
#include "util/read_file.h"

namespace isc::convert::detail {
namespace {

struct Face {
  size_t first;  // into the index list
  uint32_t count;
  uint32_t line;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

class ObjParser {
 public:
  ObjParser(const char* text, size_t size, const std::string& name) : text_(text), size_(size), name_(name) {}

  ImportedMesh parse() {
    size_t pos = 0;
    const size_t n = size_;
    std::string joined;
    while (pos < n) {
      ++line_;
      const uint32_t first_line = line_;
      size_t eol = next_eol(pos);
      const char* b = text_ + pos;
      const char* e = text_ + eol;
      pos = eol + 1;
      // Line continuation: join with the following lines.
      if (ends_with_backslash(b, e)) {
        joined.assign(b, trim_right(b, e) - 1);
        while (pos < n) {
          ++line_;
          size_t eol2 = next_eol(pos);
          const char* b2 = text_ + pos;
          const char* e2 = text_ + eol2;
          pos = eol2 + 1;
          joined.push_back(' ');
          if (ends_with_backslash(b2, e2)) {
            joined.append(b2, trim_right(b2, e2) - 1);
          } else {
            joined.append(b2, e2);
            break;
          }
        }
        statement(joined.data(), joined.data() + joined.size(), first_line);
      } else {
        statement(b, e, first_line);
      }
    }
    return finish();
  }

 private:
  // The end of the line that starts at pos: its '\n', or the end of the text.
  size_t next_eol(size_t pos) const {
    const void* nl = std::memchr(text_ + pos, '\n', size_ - pos);
    return nl ? size_t(static_cast<const char*>(nl) - text_) : size_;
  }
  static const char* trim_right(const char* b, const char* e) {
    while (e > b && is_space(e[-1])) --e;
    return e;
  }
  static bool ends_with_backslash(const char* b, const char* e) {
    e = trim_right(b, e);
    return e > b && e[-1] == '\\';
  }

  [[noreturn]] void fail(uint32_t line, const std::string& what) const {
    throw Error(kMeshDataError, name_ + ": line " + std::to_string(line) + ": " + what);
  }

  // Next white-space separated token of [*p, e); false at the end.
  static bool token(const char** p, const char* e, const char** tb, const char** te) {
    const char* s = *p;
    while (s < e && is_space(*s)) ++s;
    if (s == e) return false;
    const char* t = s;
    while (t < e && !is_space(*t)) ++t;
    *tb = s;
    *te = t;
    *p = t;
    return true;
  }

  void statement(const char* b, const char* e, uint32_t line) {
    // Comments start anywhere with '#'.
    if (const void* hash = std::memchr(b, '#', size_t(e - b))) e = static_cast<const char*>(hash);
    const char *kb, *ke;
    const char* p = b;
    if (!token(&p, e, &kb, &ke)) return;
    const std::string_view key(kb, size_t(ke - kb));
    if (key == "v") {
      double xyz[3];
      for (int i = 0; i < 3; ++i) {
        const char *tb, *te;
        if (!token(&p, e, &tb, &te)) fail(line, "'v' needs three coordinates");
        if (!parse_double(tb, te, &xyz[i])) fail(line, "'" + std::string(tb, te) + "' is not a number");
        if (!std::isfinite(xyz[i])) fail(line, "vertex coordinate is not finite");
      }
      // An optional fourth (w) and vertex colours (three more) are ignored.
      if (positions_.size() / 3 >= kMaxImportVertices) fail(line, "too many vertices (limit of the importer)");
      positions_.insert(positions_.end(), xyz, xyz + 3);
    } else if (key == "f" || key == "fo") {
      Face f{indices_.size(), 0, line};
      const char *tb, *te;
      while (token(&p, e, &tb, &te)) {
        const char* slash = static_cast<const char*>(std::memchr(tb, '/', size_t(te - tb)));
        const char* ie = slash ? slash : te;
        int64_t v;
        if (!parse_int64(tb, ie, &v)) fail(line, "face vertex '" + std::string(tb, te) + "' is not an index");
        const int64_t defined = int64_t(positions_.size() / 3);
        if (v == 0) fail(line, "face vertex index 0 (OBJ indices start at 1)");
        if (v < 0) {
          if (-v > defined) {
            fail(line, "relative face vertex index " + std::to_string(v) + " refers before the first vertex (" +
                           std::to_string(defined) + " defined so far)");
          }
          v = defined + v;  // 0-based
        } else {
          if (v > int64_t(kMaxImportVertices)) fail(line, "face vertex index " + std::to_string(v) + " is too large");
          v = v - 1;
          if (v >= defined) forward_ = true;
        }
        indices_.push_back(uint32_t(v));
        ++f.count;
      }
      if (f.count < 3) {
        notices_.add("face with fewer than 3 vertices", "line " + std::to_string(line), "skipped",
                     "faces with fewer than 3 vertices");
        indices_.resize(f.first);
        return;
      }
      faces_.push_back(f);
      triangles_ += f.count - 2;
      if (triangles_ > kMaxImportTriangles) fail(line, "too many triangles (limit of the importer)");
    } else if (key == "l" || key == "p") {
      notices_.add(key == "l" ? "line element (l)" : "point element (p)", "line " + std::to_string(line));
    } else if (key == "curv" || key == "curv2" || key == "surf" || key == "cstype") {
      notices_.add("free-form geometry statement", "line " + std::to_string(line));
    } else if (key == "vt" || key == "vn" || key == "vp" || key == "o" || key == "g" || key == "s" ||
               key == "usemtl" || key == "mtllib" || key == "mg" || key == "lod" || key == "usemap" ||
               key == "maplib" || key == "shadow_obj" || key == "trace_obj" || key == "bevel" ||
               key == "c_interp" || key == "d_interp" || key == "deg" || key == "bmat" || key == "step" ||
               key == "parm" || key == "trim" || key == "hole" || key == "scrv" || key == "sp" ||
               key == "end" || key == "con" || key == "ctech" || key == "stech") {
      // Attributes and grouping: nothing to do for a position-only mesh.
    } else {
      const std::string shown(key.substr(0, 32));
      notices_.add("unknown statement '" + shown + "'", "line " + std::to_string(line), "ignored",
                   "unknown statements '" + shown + "'");
    }
  }

  ImportedMesh finish() {
    ImportedMesh out;
    out.source = name_;
    out.format = "obj";
    const uint64_t nv = positions_.size() / 3;
    if (forward_) {
      for (const Face& f : faces_) {
        for (uint32_t i = 0; i < f.count; ++i) {
          if (indices_[f.first + i] >= nv) {
            fail(f.line, "face vertex index " + std::to_string(uint64_t(indices_[f.first + i]) + 1) +
                             " is out of range: the file has " + std::to_string(nv) + " vertices");
          }
        }
      }
    }
    MeshSink sink(&out.mesh, name_);
    sink.begin_part(Xform(), false, nv, "vertices");
    for (size_t i = 0; i < positions_.size(); i += 3) {
      sink.vertex(positions_[i], positions_[i + 1], positions_[i + 2], i / 3 + 1);
    }
    positions_ = {};
    sink.reserve_triangles(triangles_);
    for (const Face& f : faces_) sink.polygon(&indices_[f.first], f.count);
    if (out.mesh.triangles.empty()) notices_.add_text("the file has no faces");
    out.notices = notices_.lines();
    return out;
  }

  const char* text_;
  size_t size_;
  const std::string& name_;
  uint32_t line_ = 0;
  // In 2 MiB pages (util/huge_pages.h): they grow to tens of megabytes.
  isc::detail::HugeVector<double> positions_;
  isc::detail::HugeVector<uint32_t> indices_;
  isc::detail::HugeVector<Face> faces_;
  uint64_t triangles_ = 0;
  bool forward_ = false;
  Notices notices_;
};

}  // namespace

ImportedMesh read_obj_text(const std::string& text, const std::string& name) {
  return ObjParser(text.data(), text.size(), name).parse();
}

ImportedMesh read_obj(const std::string& path) {
  const std::vector<uint8_t> bytes = isc::detail::read_whole_file(path);
  return ObjParser(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path).parse();
}

}  // namespace isc::convert::detail

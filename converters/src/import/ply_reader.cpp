// PLY reader (Stanford polygon files): ASCII, binary_little_endian and
// binary_big_endian 1.0, as isc decode, VTK's vtkPLYWriter, MeshLab, Open3D,
// trimesh, meshio, Blender and three.js's PLYExporter write them.
//
// - Header: "ply", "format F 1.0", then "element NAME COUNT" each followed by
//   its "property TYPE NAME" and "property list COUNT_TYPE ITEM_TYPE NAME"
//   lines, "comment" and "obj_info" lines anywhere, up to "end_header". Types:
//   char, uchar, short, ushort, int, uint, float, double, or their sized
//   names int8, uint8, int16, uint16, int32, uint32, float32, float64.
// - Element "vertex" must have float or integer properties x, y, z; "face" a
//   list property vertex_indices (or vertex_index, as VTK and Blender write).
//   A face of more than three points becomes a fan around its first. Every
//   other property and element (normals, colours, edges, materials) is
//   skipped; elements other than vertex and face get a notice.
// - Binary data start right after the newline of "end_header".
// Every error names the file and the header line, or the element, its index
// and the byte offset (binary) or line (ASCII).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "import/import_internal.h"
#include "util/read_file.h"
#include "volume/volume_internal.h"  // split_ws

namespace isc::convert::detail {
namespace {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool ply_type(const std::string& name, PlyType* t) {
  static const struct {
    const char* name;
    PlyType type;
  } names[] = {{"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},   {"uint8", PlyType::U8},
               {"short", PlyType::I16},  {"int16", PlyType::I16},   {"ushort", PlyType::U16}, {"uint16", PlyType::U16},
               {"int", PlyType::I32},    {"int32", PlyType::I32},   {"uint", PlyType::U32},   {"uint32", PlyType::U32},
               {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64}, {"float64", PlyType::F64}};
  for (const auto& n : names) {
    if (name == n.name) {
      *t = n.type;
      return true;
    }
  }
  return false;
}

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8: return 1;
    case PlyType::I16:
    case PlyType::U16: return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32: return 4;
    case PlyType::F64: return 8;
  }
  return 0;
}

bool is_integer(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

struct Property {
  std::string name;
  bool list = false;
  PlyType count = PlyType::U8, type = PlyType::F32;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
  uint32_t line = 0;  // of its "element" line
};

class PlyReader {
 public:
  PlyReader(const std::string& path, std::vector<uint8_t> bytes) : path_(path), b_(std::move(bytes)) {}

  ImportedMesh read() {
    header();
    ImportedMesh out;
    out.source = path_;
    out.format = "ply";
    MeshSink sink(&out.mesh, path_);
    Notices notices;
    bool have_vertices = false;
    for (const Element& e : elements_) {
      if (e.name == "vertex") {
        vertices(e, sink);
        have_vertices = true;
      } else if (e.name == "face") {
        if (!have_vertices) fail_header(e.line, "element face comes before element vertex");
        faces(e, sink);
      } else {
        skip_element(e);
        if (e.count > 0) notices.add("'" + e.name + "' element", "header line " + std::to_string(e.line), "skipped");
      }
    }
    if (!have_vertices) fail_header(end_line_, "the header declares no element vertex");
    if (out.mesh.triangles.empty()) notices.add_text("the file has no triangles");
    out.notices = notices.lines();
    return out;
  }

 private:
  [[noreturn]] void fail_header(uint32_t line, const std::string& what) const {
    throw Error(kMeshDataError, path_ + ": header line " + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void fail_data(const std::string& what) const {
    throw Error(kMeshDataError,
                path_ + ": " + what + (ascii_ ? " (line " + std::to_string(line_ + 1) + ")"
                                              : " (byte offset " + std::to_string(pos_) + ")"));
  }

  // The next header line, without its end.
  bool header_line(std::string* out) {
    if (pos_ >= b_.size()) return false;
    size_t e = pos_;
    while (e < b_.size() && b_[e] != '\n') ++e;
    out->assign(reinterpret_cast<const char*>(b_.data()) + pos_, e - pos_);
    if (!out->empty() && out->back() == '\r') out->pop_back();
    pos_ = e < b_.size() ? e + 1 : e;  // a last line without its newline ends the file
    ++line_;
    return true;
  }

  void header() {
    std::string l;
    if (!header_line(&l) || l != "ply") {
      throw Error(kMeshFormatError, path_ + ": line 1 is not 'ply': not a PLY file");
    }
    bool have_format = false;
    for (;;) {
      if (!header_line(&l)) fail_header(line_ + 1, "the file ends before 'end_header'");
      if (line_ > 100000) fail_header(line_, "a header of more than 100000 lines");
      const std::vector<std::string> w = isc::volume_detail::split_ws(l);
      if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
      if (w[0] == "end_header") {
        if (w.size() != 1) fail_header(line_, "'end_header' must be alone on its line");
        break;
      }
      if (w[0] == "format") {
        if (w.size() != 3 || w[2] != "1.0") fail_header(line_, "'format ... 1.0' expected, found '" + l + "'");
        if (w[1] == "ascii") ascii_ = true;
        else if (w[1] == "binary_little_endian") big_ = false;
        else if (w[1] == "binary_big_endian") big_ = true;
        else fail_header(line_, "format '" + w[1] + "' is none of ascii, binary_little_endian, binary_big_endian");
        have_format = true;
      } else if (w[0] == "element") {
        int64_t n = -1;
        if (w.size() != 3 || !parse_int64(w[2].data(), w[2].data() + w[2].size(), &n) || n < 0) {
          fail_header(line_, "'element NAME COUNT' expected, found '" + l + "'");
        }
        elements_.push_back({w[1], uint64_t(n), {}, line_});
      } else if (w[0] == "property") {
        if (elements_.empty()) fail_header(line_, "a property before any element");
        Property p;
        if (w.size() == 5 && w[1] == "list") {
          p.list = true;
          if (!ply_type(w[2], &p.count) || !ply_type(w[3], &p.type)) {
            fail_header(line_, "list types '" + w[2] + "' '" + w[3] + "': not PLY types");
          }
          if (!is_integer(p.count)) fail_header(line_, "a list count of type '" + w[2] + "' (an integer type is needed)");
          p.name = w[4];
        } else if (w.size() == 3) {
          if (!ply_type(w[1], &p.type)) fail_header(line_, "property type '" + w[1] + "' is not a PLY type");
          p.name = w[2];
        } else {
          fail_header(line_, "'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME' expected, found '" + l + "'");
        }
        elements_.back().props.push_back(p);
      } else {
        fail_header(line_, "'" + w[0] + "' is not a PLY header keyword");
      }
    }
    end_line_ = line_;
    if (!have_format) fail_header(line_, "no 'format' line before end_header");
  }

  // One scalar of type t at the cursor.
  double value(PlyType t, const std::string& what) {
    if (ascii_) {
      while (pos_ < b_.size() && (b_[pos_] == ' ' || b_[pos_] == '\t' || b_[pos_] == '\r' || b_[pos_] == '\n')) {
        if (b_[pos_] == '\n') ++line_;
        ++pos_;
      }
      const size_t s = pos_;
      while (pos_ < b_.size() && !(b_[pos_] == ' ' || b_[pos_] == '\t' || b_[pos_] == '\r' || b_[pos_] == '\n')) ++pos_;
      if (s == pos_) fail_data("the file ends within " + what);
      const char* p = reinterpret_cast<const char*>(b_.data());
      double d;
      int64_t i;
      if (is_integer(t) ? !parse_int64(p + s, p + pos_, &i) : !parse_double(p + s, p + pos_, &d)) {
        fail_data(what + ": '" + std::string(p + s, std::min<size_t>(pos_ - s, 40)) + "' is not " +
                  (is_integer(t) ? "an integer" : "a number"));
      }
      return is_integer(t) ? double(i) : d;
    }
    const size_t n = type_size(t);
    if (b_.size() - pos_ < n) fail_data("the file ends within " + what);
    uint64_t u = 0;
    for (size_t k = 0; k < n; ++k) {
      const uint8_t c = b_[pos_ + (big_ ? k : n - 1 - k)];
      u = (u << 8) | c;
    }
    pos_ += n;
    switch (t) {
      case PlyType::I8: return double(int8_t(uint8_t(u)));
      case PlyType::U8: return double(uint8_t(u));
      case PlyType::I16: return double(int16_t(uint16_t(u)));
      case PlyType::U16: return double(uint16_t(u));
      case PlyType::I32: return double(int32_t(uint32_t(u)));
      case PlyType::U32: return double(uint32_t(u));
      case PlyType::F32: {
        const uint32_t w = uint32_t(u);
        float f;
        std::memcpy(&f, &w, 4);
        return double(f);
      }
      case PlyType::F64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0;
  }

  // Each value takes at least one byte (binary) or two (ASCII): a count
  // beyond what is left of the file allocates nothing.
  void check_room(const Element& e, uint64_t min_bytes_per_item) {
    const uint64_t left = b_.size() - pos_;
    if (min_bytes_per_item > 0 && e.count > left / min_bytes_per_item + 1) {
      fail_header(e.line, "element " + e.name + " declares " + std::to_string(e.count) +
                              " items, more than the " + std::to_string(left) + " bytes after the header can hold");
    }
  }
  uint64_t min_item_bytes(const Element& e) const {
    uint64_t m = 0;
    for (const Property& p : e.props) m += ascii_ ? 2 : type_size(p.list ? p.count : p.type);
    return m;
  }

  void skip_property(const Property& p, const std::string& what) {
    if (!p.list) {
      value(p.type, what);
      return;
    }
    const double n = value(p.count, what + " count");
    if (n < 0) fail_data(what + " has a negative count");
    for (double k = 0; k < n; ++k) value(p.type, what);
  }

  void skip_element(const Element& e) {
    check_room(e, min_item_bytes(e));
    for (uint64_t i = 0; i < e.count; ++i)
      for (const Property& p : e.props) skip_property(p, e.name + " " + std::to_string(i) + " " + p.name);
  }

  void vertices(const Element& e, MeshSink& sink) {
    int at[3] = {-1, -1, -1};
    for (size_t k = 0; k < e.props.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        if (e.props[k].name == std::string(1, char('x' + a))) {
          if (e.props[k].list) fail_header(e.line, "vertex property " + e.props[k].name + " is a list");
          at[a] = int(k);
        }
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (at[a] < 0) fail_header(e.line, "element vertex has no property " + std::string(1, char('x' + a)));
    }
    if (e.count > kMaxImportVertices) {
      fail_header(e.line, std::to_string(e.count) + " vertices, more than " + std::to_string(kMaxImportVertices) +
                              " (limit of the importer)");
    }
    check_room(e, min_item_bytes(e));
    vertex_count_ = e.count;
    sink.begin_part(Xform(), false, e.count, "element vertex");
    for (uint64_t v = 0; v < e.count; ++v) {
      double xyz[3] = {0, 0, 0};
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (int(k) == at[0] || int(k) == at[1] || int(k) == at[2]) {
          const int a = int(k) == at[0] ? 0 : int(k) == at[1] ? 1 : 2;
          xyz[a] = value(p.type, "vertex " + std::to_string(v) + " " + p.name);
        } else {
          skip_property(p, "vertex " + std::to_string(v) + " " + p.name);
        }
      }
      sink.vertex(xyz[0], xyz[1], xyz[2], v + 1);
    }
  }

  void faces(const Element& e, MeshSink& sink) {
    int at = -1;
    for (size_t k = 0; k < e.props.size(); ++k)
      if (e.props[k].list && (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index")) at = int(k);
    if (at < 0) fail_header(e.line, "element face has no list property vertex_indices (or vertex_index)");
    if (!is_integer(e.props[size_t(at)].type)) fail_header(e.line, "face indices of a floating-point type");
    check_room(e, min_item_bytes(e));
    sink.reserve_triangles(e.count);
    std::vector<uint32_t> idx;
    for (uint64_t f = 0; f < e.count; ++f) {
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (int(k) != at) {
          skip_property(p, "face " + std::to_string(f) + " " + p.name);
          continue;
        }
        const double n = value(p.count, "face " + std::to_string(f) + " count");
        if (n < 3) fail_data("face " + std::to_string(f) + " has " + std::to_string(int64_t(n)) + " points (at least 3)");
        idx.clear();
        for (double i = 0; i < n; ++i) {
          const double v = value(p.type, "face " + std::to_string(f) + " index");
          if (!(v >= 0 && v < double(vertex_count_))) {
            fail_data("face " + std::to_string(f) + " names vertex " + std::to_string(int64_t(v)) + ", outside the " +
                      std::to_string(vertex_count_) + " vertices");
          }
          idx.push_back(uint32_t(v));
        }
        sink.polygon(idx.data(), idx.size());
      }
    }
  }

  std::string path_;
  std::vector<uint8_t> b_;
  size_t pos_ = 0;
  uint32_t line_ = 0, end_line_ = 0;
  bool ascii_ = false, big_ = false;
  std::vector<Element> elements_;
  uint64_t vertex_count_ = 0;
};

}  // namespace

ImportedMesh read_ply(const std::string& path) {
  PlyReader r(path, isc::detail::read_whole_file(path));
  return r.read();
}

}  // namespace isc::convert::detail

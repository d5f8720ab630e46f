// STL reader, binary and ASCII: the triangle soups of 3D printing software and
// of the segmentation exports of 3D Slicer, ITK-SNAP and VTK (vtkSTLWriter).
//
// - Binary: an 80-byte header, a uint32 triangle count N and N records of 50
//   bytes (normal, three corners, all float32 little-endian, and a 2-byte
//   attribute word). A file is binary when its size is exactly 84 + 50 N,
//   whatever its header says (many binary writers start it with "solid").
// - ASCII: "solid NAME", facets "facet normal nx ny nz / outer loop / vertex
//   x y z (three times) / endloop / endfacet", "endsolid NAME"; several solids
//   may follow each other. Keywords are case-insensitive.
// - The stored normals are not used: the triangles' winding is (outward by
//   the right-hand rule, as the format asks).
// - STL repeats every corner in each triangle; corners with the same three
//   coordinates (bit for bit, +0 and -0 alike) become one vertex, numbered in
//   the order of their first use.
#include <cmath>
#include <cstring>
#include <string>

#include "import/import_internal.h"
#include "util/huge_pages.h"
#include "util/read_file.h"

namespace isc::convert::detail {
namespace {

[[noreturn]] void fail_data(const std::string& file, const std::string& what) {
  throw Error(kMeshDataError, file + ": " + what);
}

// Corner positions (float32 bits) to vertex numbers: open addressing on a
// power-of-two table in 2 MiB pages, at most half full.
class Welder {
 public:
  // `corners`: the expected number of distinct positions (the table grows past it).
  explicit Welder(uint64_t corners) {
    uint64_t cap = 16;
    while (cap < 2 * corners) cap <<= 1;
    rehash(cap);
  }
  // The vertex of corner (x, y, z), a new one when the position is new.
  uint32_t vertex(float x, float y, float z) {
    const uint32_t k[3] = {bits(x), bits(y), bits(z)};
    for (uint64_t i = hash(k) & mask_;; i = (i + 1) & mask_) {
      const uint32_t v = slots_[size_t(i)];
      if (v == kEmpty) {
        const uint32_t n = uint32_t(keys_.size() / 3);
        slots_[size_t(i)] = n;
        keys_.push_back(k[0]);
        keys_.push_back(k[1]);
        keys_.push_back(k[2]);
        if (2 * (uint64_t(n) + 1) > mask_ + 1) rehash(2 * (mask_ + 1));
        return n;
      }
      const uint32_t* c = &keys_[3 * size_t(v)];
      if (c[0] == k[0] && c[1] == k[1] && c[2] == k[2]) return v;
    }
  }
  size_t count() const { return keys_.size() / 3; }
  float coordinate(size_t v, int a) const {
    float f;
    std::memcpy(&f, &keys_[3 * v + size_t(a)], 4);
    return f;
  }

 private:
  static constexpr uint32_t kEmpty = 0xFFFFFFFFu;
  static uint64_t hash(const uint32_t k[3]) {
    uint64_t h = (uint64_t(k[0]) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(k[1]) * 0xC2B2AE3D27D4EB4Full) ^
                 (uint64_t(k[2]) * 0x165667B19E3779F9ull);
    return h ^ (h >> 29);
  }
  void rehash(uint64_t cap) {
    isc::detail::resize_huge(slots_, size_t(cap));
    std::memset(slots_.data(), 0xFF, slots_.size() * sizeof(uint32_t));
    mask_ = cap - 1;
    for (size_t v = 0; v < keys_.size() / 3; ++v) {
      uint64_t i = hash(&keys_[3 * v]) & mask_;
      while (slots_[size_t(i)] != kEmpty) i = (i + 1) & mask_;
      slots_[size_t(i)] = uint32_t(v);
    }
  }
  static uint32_t bits(float f) {
    if (f == 0) f = 0;  // -0 and +0 are one position
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
  }
  isc::detail::HugeVector<uint32_t> slots_;
  isc::detail::HugeVector<uint32_t> keys_;
  uint64_t mask_ = 0;
};

// The welded corners into a mesh. `where(t)` names triangle t (0-based) for
// the error of a non-finite corner.
template <class Where>
ImportedMesh build(const std::string& path, const Welder& w, const isc::detail::HugeVector<uint32_t>& corners,
                   Notices& notices, const Where& where) {
  ImportedMesh out;
  out.source = path;
  out.format = "stl";
  for (size_t v = 0; v < w.count(); ++v) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(w.coordinate(v, a))) {
        size_t t = 0;
        while (t < corners.size() && corners[t] != v) ++t;
        fail_data(path, where(t / 3) + ": corner " + std::to_string(t % 3 + 1) + " is not finite");
      }
    }
  }
  MeshSink sink(&out.mesh, path);
  sink.begin_part(Xform(), false, w.count(), "vertices");
  for (size_t v = 0; v < w.count(); ++v) sink.vertex(w.coordinate(v, 0), w.coordinate(v, 1), w.coordinate(v, 2), v + 1);
  sink.reserve_triangles(corners.size() / 3);
  for (size_t i = 0; i < corners.size(); i += 3) sink.triangle(corners[i], corners[i + 1], corners[i + 2]);
  if (out.mesh.triangles.empty()) notices.add_text("the file has no triangles");
  out.notices = notices.lines();
  return out;
}

ImportedMesh read_binary(const std::string& path, const uint8_t* b, uint64_t count) {
  if (count > kMaxImportTriangles) {
    fail_data(path, "binary STL declares " + std::to_string(count) + " triangles, more than " +
                        std::to_string(kMaxImportTriangles) + " (limit of the importer)");
  }
  Welder w(count / 2 + 16);  // a closed surface has about half as many vertices as triangles (the table grows)
  isc::detail::HugeVector<uint32_t> corners;
  isc::detail::resize_huge(corners, size_t(3 * count));
  for (uint64_t t = 0; t < count; ++t) {
    const uint8_t* r = b + 84 + 50 * t + 12;  // past the stored normal
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      for (int a = 0; a < 3; ++a) {
        const uint8_t* p = r + 12 * c + 4 * a;
        const uint32_t u = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
        std::memcpy(&xyz[a], &u, 4);
      }
      corners[size_t(3 * t) + size_t(c)] = w.vertex(xyz[0], xyz[1], xyz[2]);
    }
  }
  Notices notices;
  return build(path, w, corners, notices, [](size_t t) { return "triangle " + std::to_string(t + 1); });
}

class AsciiParser {
 public:
  AsciiParser(const char* text, size_t size, const std::string& path) : p_(text), end_(text + size), path_(path) {}

  ImportedMesh parse() {
    Welder w(size_t(end_ - p_) / 200 + 16);  // about a vertex per facet (the table grows)
    isc::detail::HugeVector<uint32_t> corners;
    isc::detail::HugeVector<uint32_t> lines;  // line of each facet, for errors
    int solids = 0;
    std::string word;
    while (next(&word)) {
      if (!iequals(word, "solid")) fail("expected 'solid', found " + shown(word));
      ++solids;
      skip_line();  // the solid's name
      for (;;) {
        if (!next(&word)) fail("the file ends inside a solid (no 'endsolid')");
        if (iequals(word, "endsolid")) {
          skip_line();
          break;
        }
        if (!iequals(word, "facet")) fail("expected 'facet' or 'endsolid', found " + shown(word));
        const uint32_t facet_line = line_;
        expect("normal");
        for (int a = 0; a < 3; ++a) number();  // not used
        expect("outer");
        expect("loop");
        if (corners.size() / 3 >= kMaxImportTriangles) {
          fail("more than " + std::to_string(kMaxImportTriangles) + " triangles (limit of the importer)");
        }
        for (int c = 0; c < 3; ++c) {
          expect("vertex");
          const double x = number(), y = number(), z = number();
          const float fx = float(x), fy = float(y), fz = float(z);
          if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(fx) || !std::isfinite(fy) ||
              !std::isfinite(fz)) {
            fail("vertex " + std::to_string(c + 1) + " of the facet is not a finite float32 position");
          }
          corners.push_back(w.vertex(fx, fy, fz));
        }
        if (!next(&word)) fail("the file ends inside a facet");
        if (iequals(word, "vertex")) fail("a facet with more than 3 vertices (STL facets are triangles)");
        if (!iequals(word, "endloop")) fail("expected 'endloop', found " + shown(word));
        expect("endfacet");
        lines.push_back(facet_line);
      }
    }
    if (solids == 0) fail("the file is empty: no 'solid'");
    Notices notices;
    if (solids > 1) notices.add_text("merged " + std::to_string(solids) + " solids into one mesh");
    return build(path_, w, corners, notices, [&](size_t t) { return "line " + std::to_string(lines[t]); });
  }

 private:
  static bool iequals(const std::string& a, const char* b) {
    const size_t n = std::strlen(b);
    if (a.size() != n) return false;
    for (size_t i = 0; i < n; ++i) {
      char c = a[i];
      if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
      if (c != b[i]) return false;
    }
    return true;
  }
  static std::string shown(const std::string& w) {
    std::string s;
    for (char c : w.substr(0, 32)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
    return "'" + s + "'" + (w.size() > 32 ? "..." : "");
  }
  [[noreturn]] void fail(const std::string& what) const { fail_data(path_, "line " + std::to_string(line_) + ": " + what); }
  // The next white-space separated word; false at the end of the text.
  bool next(std::string* w) {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n' || *p_ == '\f' || *p_ == '\v')) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ == end_) return false;
    const char* b = p_;
    while (p_ < end_ && !(*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n' || *p_ == '\f' || *p_ == '\v')) ++p_;
    w->assign(b, p_);
    return true;
  }
  void skip_line() {
    while (p_ < end_ && *p_ != '\n') ++p_;
  }
  void expect(const char* keyword) {
    std::string w;
    if (!next(&w)) fail(std::string("the file ends where '") + keyword + "' was expected");
    if (!iequals(w, keyword)) fail(std::string("expected '") + keyword + "', found " + shown(w));
  }
  double number() {
    std::string w;
    if (!next(&w)) fail("the file ends where a number was expected");
    double v;
    if (!parse_double(w.data(), w.data() + w.size(), &v)) fail("expected a number, found " + shown(w));
    return v;
  }

  const char* p_;
  const char* end_;
  const std::string& path_;
  uint32_t line_ = 1;
};

}  // namespace

ImportedMesh read_stl_bytes(const uint8_t* b, size_t size, const std::string& path) {
  if (size >= 84) {
    const uint64_t count = uint64_t(b[80]) | uint64_t(b[81]) << 8 | uint64_t(b[82]) << 16 | uint64_t(b[83]) << 24;
    if (84 + 50 * count == size) return read_binary(path, b, count);
  }
  size_t i = 0;
  while (i < size && (b[i] == ' ' || b[i] == '\t' || b[i] == '\r' || b[i] == '\n')) ++i;
  if (size - i >= 5 && std::memcmp(b + i, "solid", 5) == 0) {
    return AsciiParser(reinterpret_cast<const char*>(b), size, path).parse();
  }
  if (size < 84) {
    throw Error(kMeshFormatError, path + ": " + std::to_string(size) +
                                      " bytes: neither ASCII STL (which starts with 'solid') nor binary STL (at "
                                      "least 84 bytes)");
  }
  const uint64_t count = uint64_t(b[80]) | uint64_t(b[81]) << 8 | uint64_t(b[82]) << 16 | uint64_t(b[83]) << 24;
  throw Error(kMeshDataError, path + ": binary STL declares " + std::to_string(count) + " triangles (bytes 80-83), " +
                                  "which take 84 + 50 x " + std::to_string(count) + " = " +
                                  std::to_string(84 + 50 * count) + " bytes, but the file has " +
                                  std::to_string(size) + " (and it is not ASCII STL, which starts with 'solid')");
}

ImportedMesh read_stl(const std::string& path) {
  const std::vector<uint8_t> bytes = isc::detail::read_whole_file(path);
  return read_stl_bytes(bytes.data(), bytes.size(), path);
}

}  // namespace isc::convert::detail

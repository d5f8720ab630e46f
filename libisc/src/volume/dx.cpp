// OpenDX scalar fields on regular grids (.dx, also gzip-compressed .dx.gz):
// what APBS writes for electrostatic potentials, and VMD, PyMOL, Chimera,
// GridDataFormats (MDAnalysis) and many MD analysis tools for densities.
//
// Layout (lines; '#' starts a comment line):
//   object 1 class gridpositions counts N1 N2 N3
//   origin X0 Y0 Z0
//   delta  D1x D1y D1z      (three lines: the step along axes 1, 2, 3)
//   object 2 class gridconnections counts N1 N2 N3
//   object 3 class array type T rank 0 items N1*N2*N3 [ascii|text] data follows
//   V V V ...               (axis 3 fastest, white-space separated)
//   attribute ... / object "name" class field / component ...  (ignored)
// T is one of byte (= unsigned byte), signed byte, unsigned short, short
// (= signed short), unsigned int, int (= signed int), float, double, with
// or without double quotes. Binary arrays and data in other files are
// refused by name.
//
// The grid is the file's own order, as for cube files: index i runs along
// axis 3, j along 2, k along 1, and the affine's columns are the deltas of
// axes 3, 2, 1. DX has no units (APBS and MD tools use angstroms); the
// leading comment lines become the description.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "volume/vtk_legacy_io.h"

namespace isc {
namespace volume_detail {

namespace {

struct DxType {
  const char* name;
  VoxelType type;
};
const DxType kDxTypes[] = {
    {"byte", VoxelType::U8},           {"unsigned byte", VoxelType::U8}, {"signed byte", VoxelType::I8},
    {"unsigned short", VoxelType::U16}, {"short", VoxelType::I16},       {"signed short", VoxelType::I16},
    {"unsigned int", VoxelType::U32},  {"int", VoxelType::I32},          {"signed int", VoxelType::I32},
    {"float", VoxelType::F32},         {"double", VoxelType::F64},
};

// The words of a line; a double-quoted string ("unsigned short") is one word, without its quotes.
std::vector<std::string> dx_words(const std::string& t) {
  std::vector<std::string> w;
  size_t i = 0;
  while (i < t.size()) {
    while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\r')) ++i;
    if (i >= t.size()) break;
    if (t[i] == '"') {
      const size_t e = t.find('"', i + 1);
      const size_t end = e == std::string::npos ? t.size() : e;
      w.push_back(t.substr(i + 1, end - i - 1));
      i = end + 1;
    } else {
      const size_t b = i;
      while (i < t.size() && t[i] != ' ' && t[i] != '\t' && t[i] != '\r') ++i;
      w.push_back(t.substr(b, i - b));
    }
  }
  return w;
}

class DxReader {
 public:
  explicit DxReader(const std::string& path) : s_(path), path_(path) {}

  Volume read() {
    std::string line;
    bool have_positions = false, have_data = false, comments_done = false;
    std::string description;
    int deltas = 0;
    while (s_.read_line(&line)) {
      line_ = s_.line() - 1;
      const std::string t = trim(line);
      if (t.empty()) continue;
      if (t[0] == '#') {
        const std::string c = trim(t.substr(1));
        if (!comments_done && !c.empty() && description.size() < 512) {
          description += (description.empty() ? "" : "; ") + c;
        }
        continue;
      }
      comments_done = true;
      const std::vector<std::string> w = dx_words(t);
      const std::string key = to_lower(w[0]);
      if (key == "object") {
        if (w.size() < 4 || to_lower(w[2]) != "class") header_error("'object ID class NAME ...' expected, found " + quote(t));
        const std::string cls = to_lower(w[3]);
        if (cls == "gridpositions") {
          if (have_positions) header_error("a second gridpositions object");
          counts(w, "gridpositions", n_);
          have_positions = true;
        } else if (cls == "gridconnections") {
          int64_t c[3];
          counts(w, "gridconnections", c);
          if (have_positions && (c[0] != n_[0] || c[1] != n_[1] || c[2] != n_[2])) {
            header_error("gridconnections counts " + std::to_string(c[0]) + " " + std::to_string(c[1]) + " " +
                         std::to_string(c[2]) + " differ from the gridpositions counts " + std::to_string(n_[0]) + " " +
                         std::to_string(n_[1]) + " " + std::to_string(n_[2]));
          }
        } else if (cls == "array") {
          if (have_data) header_error("a second array object (one scalar field is read)");
          if (!have_positions) header_error("the array comes before the gridpositions object");
          if (deltas != 3) header_error("the array comes after " + std::to_string(deltas) + " of the 3 delta lines");
          array(w, t);
          have_data = true;
        }
        // Other classes (field, ...) describe the objects: nothing to read.
      } else if (key == "origin") {
        if (!have_positions || deltas > 0) header_error("'origin' must follow the gridpositions object line");
        numbers(w, "origin", origin_);
      } else if (key == "delta") {
        if (!have_positions) header_error("'delta' before the gridpositions object");
        if (deltas == 3) header_error("a fourth delta line (a 3-D grid has three)");
        numbers(w, "delta " + std::to_string(deltas + 1), delta_[deltas]);
        ++deltas;
      } else if (key == "attribute" || key == "component") {
        // Metadata of the objects.
      } else {
        header_error(quote(w[0]) + " is not an OpenDX keyword here (object, origin, delta, attribute, component)");
      }
    }
    if (!have_positions) fail(ErrorCode::VolumeFormat, path_, "no 'object ... class gridpositions' line: not an OpenDX grid file");
    if (!have_data) fail(ErrorCode::VolumeHeader, path_, "no 'object ... class array' with the data");
    // Affine: columns = the deltas of axes 3, 2, 1.
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) vol_.affine.m[r][c] = delta_[2 - c][r];
    for (int r = 0; r < 3; ++r) vol_.affine.m[r][3] = origin_[r];
    if (vol_.affine.determinant() == 0) {
      fail(ErrorCode::VolumeHeader, path_, "the three delta vectors are linearly dependent");
    }
    std::string clean;
    for (char c : description) clean += (c >= 0x20 && c < 0x7f) ? c : '?';
    vol_.description = clean;
    vol_.source = path_;
    vol_.format = "dx";
    return std::move(vol_);
  }

 private:
  [[noreturn]] void header_error(const std::string& what) const {
    fail(ErrorCode::VolumeHeader, path_, "line " + std::to_string(line_) + ": " + what);
  }

  void counts(const std::vector<std::string>& w, const std::string& what, int64_t out[3]) {
    size_t at = 4;
    if (w.size() < at + 4 || to_lower(w[at]) != "counts") header_error(what + ": 'counts N1 N2 N3' expected");
    for (int a = 0; a < 3; ++a) {
      if (!parse_int(w[at + 1 + size_t(a)], &out[a]) || out[a] < 1 || out[a] > kMaxDim) {
        header_error(what + " count " + std::to_string(a + 1) + " = " + quote(w[at + 1 + size_t(a)]) +
                     " is not in 1.." + std::to_string(kMaxDim));
      }
    }
  }

  void numbers(const std::vector<std::string>& w, const std::string& what, double out[3]) {
    if (w.size() != 4) header_error(what + ": three numbers expected");
    for (int a = 0; a < 3; ++a) {
      if (!parse_double(w[1 + size_t(a)], &out[a]) || !std::isfinite(out[a])) {
        header_error(what + " component " + std::to_string(a + 1) + " = " + quote(w[1 + size_t(a)]) +
                     " is not a finite number");
      }
    }
  }

  // "object ID class array type T rank 0 items N [ascii|text] data follows".
  void array(const std::vector<std::string>& w, const std::string& text) {
    std::string type;
    int64_t rank = -1, items = -1;
    bool follows = false;
    for (size_t i = 4; i < w.size(); ++i) {
      const std::string k = to_lower(w[i]);
      if (k == "type" && i + 1 < w.size()) {
        type = to_lower(w[++i]);
        // Two-word types: "unsigned byte", "signed short", ...
        if ((type == "unsigned" || type == "signed") && i + 1 < w.size()) type += " " + to_lower(w[++i]);
      } else if (k == "rank" && i + 1 < w.size()) {
        if (!parse_int(w[++i], &rank)) header_error("array rank " + quote(w[i]) + " is not an integer");
      } else if (k == "items" && i + 1 < w.size()) {
        if (!parse_int(w[++i], &items)) header_error("array items " + quote(w[i]) + " is not an integer");
      } else if (k == "ascii" || k == "text") {
      } else if (k == "binary" || k == "msb" || k == "lsb" || k == "ieee") {
        header_error("binary OpenDX arrays are not supported (only text data)");
      } else if (k == "data") {
        if (i + 1 < w.size() && to_lower(w[i + 1]) == "follows") {
          follows = true;
          ++i;
        } else {
          header_error("array data in another place (" + quote(text) + ") is not supported: 'data follows' is");
        }
      } else if (k == "shape") {
        header_error("array 'shape' (vectors or tensors) is not supported: one value per point (rank 0) is");
      }
    }
    bool known = false;
    for (const DxType& d : kDxTypes) {
      if (type == d.name) {
        vol_.type = d.type;
        known = true;
      }
    }
    if (!known) {
      header_error("array type " + quote(type) +
                   " is not one of byte, signed byte, unsigned short, short, unsigned int, int, float, double");
    }
    if (rank != 0) header_error("array rank " + std::to_string(rank) + ": one value per point (rank 0) is supported");
    if (!follows) header_error("array without 'data follows'");
    const int64_t dims[3] = {n_[2], n_[1], n_[0]};
    const uint64_t points = check_dims(path_, "gridpositions counts", dims);
    if (items < 0 || uint64_t(items) != points) {
      header_error("array items " + std::to_string(items) + " differ from the " + std::to_string(points) +
                   " grid points");
    }
    vol_.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
    // Every value takes at least two bytes of text.
    if (2 * points - 1 > s_.remaining_bound()) {
      fail(ErrorCode::VolumeData, path_,
           "the array declares " + std::to_string(points) + " values, more than the " +
               (s_.gzip() ? "gzip data" : "rest of the file") + " can hold");
    }
    allocate_data(vol_, path_);
    uint8_t* out = vol_.data.data();
    const size_t vs = voxel_size(vol_.type);
    std::string tok;
    for (uint64_t v = 0; v < points; ++v) {
      if (!s_.token(&tok)) {
        fail(ErrorCode::VolumeData, path_,
             "the file ends after " + std::to_string(v) + " of the " + std::to_string(points) + " values");
      }
      if (!store(tok, out + v * vs)) {
        fail(ErrorCode::VolumeData, path_,
             "line " + std::to_string(s_.line()) + ": value " + std::to_string(v + 1) + " = " + quote(tok) +
                 " is not " + (voxel_type_is_integer(vol_.type) ? "an integer in the range of " : "a number of ") +
                 "type " + voxel_type_name(vol_.type),
             int64_t(s_.offset()));
      }
    }
  }

  bool store(const std::string& tok, uint8_t* p) const {
    switch (vol_.type) {
      case VoxelType::F32: {
        float f;
        if (!vtk::parse_as(tok, &f)) return false;
        std::memcpy(p, &f, 4);
        return true;
      }
      case VoxelType::F64: {
        double d;
        if (!vtk::parse_as(tok, &d)) return false;
        std::memcpy(p, &d, 8);
        return true;
      }
      default: break;
    }
    int64_t v;
    if (!parse_int(tok, &v)) return false;
    switch (vol_.type) {
      case VoxelType::U8: return put<uint8_t>(v, p);
      case VoxelType::I8: return put<int8_t>(v, p);
      case VoxelType::U16: return put<uint16_t>(v, p);
      case VoxelType::I16: return put<int16_t>(v, p);
      case VoxelType::U32: return put<uint32_t>(v, p);
      default: return put<int32_t>(v, p);
    }
  }
  template <typename T>
  static bool put(int64_t v, uint8_t* p) {
    if (v < int64_t(std::numeric_limits<T>::min()) || v > int64_t(std::numeric_limits<T>::max())) return false;
    const T x = T(v);
    std::memcpy(p, &x, sizeof x);
    return true;
  }

  vtk::Source s_;
  std::string path_;
  uint32_t line_ = 0;
  Volume vol_;
  int64_t n_[3] = {0, 0, 0};
  double origin_[3] = {0, 0, 0};
  double delta_[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};

}  // namespace

Volume read_dx(const std::string& path) {
  DxReader r(path);
  return r.read();
}

}  // namespace volume_detail
}  // namespace isc

// VTK legacy reader (.vtk, also gzip-compressed .vtk.gz): the "# vtk DataFile
// Version x.y" files of vtkStructuredPointsWriter / vtkDataSetWriter,
// ParaView's "Legacy VTK" export, PyVista, MeVisLab, Amira, simulation codes.
//
// Layout: the version line; a title line; "ASCII" or "BINARY"; "DATASET
// STRUCTURED_POINTS" with DIMENSIONS, ORIGIN and SPACING (or the older
// ASPECT_RATIO) in any order, or "DATASET RECTILINEAR_GRID" with DIMENSIONS and
// X_, Y_, Z_COORDINATES; then CELL_DATA and POINT_DATA sections of attributes
// (SCALARS, COLOR_SCALARS, LOOKUP_TABLE, VECTORS, NORMALS,
// TEXTURE_COORDINATES, TENSORS, TENSORS6, GLOBAL_IDS, PEDIGREE_IDS,
// EDGE_FLAGS, FIELD arrays), each array optionally followed by a METADATA
// block ending at a blank line. Keywords are case-insensitive. BINARY data are
// big-endian and start right after the line that introduces them; "bit"
// arrays pack 8 values per byte, most significant bit first; strings carry a
// length prefix whose top two bits give its size.
//
// The volume is the POINT_DATA's SCALARS array when it has one component,
// else the first one-component numeric array of the POINT_DATA's FIELD data.
// x runs fastest, as in VTK. A rectilinear grid is accepted when its
// coordinates are equally spaced (to the precision of their type). 64-bit
// integer arrays are read as 32-bit when every value fits; bit arrays as
// unsigned 8-bit 0/1.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

// The file's bytes, plain or inflated, read forward through a buffer.
class Source {
 public:
  explicit Source(const std::string& path) : file_(path), buf_(size_t(1) << 20) {
    uint8_t magic[2] = {0, 0};
    if (file_.size() >= 2) file_.read_at(0, magic, 2);
    if (magic[0] == 0x1f && magic[1] == 0x8b) inf_ = std::make_unique<FileInflater>(file_, 0, file_.size());
  }
  const std::string& path() const { return file_.path(); }
  bool gzip() const { return inf_ != nullptr; }
  uint64_t offset() const { return base_ + pos_; }  // of the next byte, in the (inflated) stream
  uint32_t line() const { return line_ + 1; }      // of the next byte
  // An upper bound on the bytes left in the stream.
  uint64_t remaining_bound() const {
    const uint64_t total = inf_ ? max_inflated_size(file_.size()) : file_.size();
    return total > offset() ? total - offset() : 0;
  }

  int peek() {
    if (pos_ == len_ && !refill()) return -1;
    return buf_[pos_];
  }
  int get() {
    const int c = peek();
    if (c >= 0) {
      ++pos_;
      if (c == '\n') ++line_;
    }
    return c;
  }
  // The rest of the current line, without its end; false at the end of the stream.
  bool read_line(std::string* out, size_t max = size_t(1) << 20) {
    out->clear();
    int c = get();
    if (c < 0) return false;
    while (c >= 0 && c != '\n') {
      if (out->size() >= max) {
        fail(ErrorCode::VolumeHeader, path(), "line " + std::to_string(line()) + " is longer than " +
                                                  std::to_string(max) + " bytes");
      }
      *out += char(c);
      c = get();
    }
    if (!out->empty() && out->back() == '\r') out->pop_back();
    return true;
  }
  // The next white-space separated word; false at the end of the stream.
  bool token(std::string* out) {
    out->clear();
    int c = peek();
    while (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
      get();
      c = peek();
    }
    if (c < 0) return false;
    while (c >= 0 && !(c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v')) {
      if (out->size() >= 4096) {
        fail(ErrorCode::VolumeHeader, path(), "line " + std::to_string(line()) + ": a word longer than 4096 bytes");
      }
      *out += char(c);
      ++pos_;
      c = peek();
    }
    return true;
  }
  // Reads up to n bytes; returns the number read (< n only at the end).
  uint64_t read(uint8_t* out, uint64_t n) {
    uint64_t got = 0;
    while (got < n) {
      if (pos_ == len_ && !refill()) break;
      const size_t k = size_t(std::min<uint64_t>(n - got, len_ - pos_));
      if (out) std::memcpy(out + got, buf_.data() + pos_, k);
      pos_ += k;
      got += k;
    }
    return got;
  }

 private:
  bool refill() {
    base_ += len_;
    pos_ = len_ = 0;
    if (inf_) {
      len_ = size_t(inf_->read(buf_.data(), buf_.size()));
    } else if (base_ < file_.size()) {
      len_ = size_t(std::min<uint64_t>(buf_.size(), file_.size() - base_));
      file_.read_at(base_, buf_.data(), len_);
    }
    return len_ > 0;
  }

  InputFile file_;
  std::unique_ptr<FileInflater> inf_;
  std::vector<uint8_t> buf_;
  uint64_t base_ = 0;  // stream offset of buf_[0]
  size_t pos_ = 0, len_ = 0;
  uint32_t line_ = 0;
};

// A VTK data type name (lower case) and how the reader takes it.
enum class Kind { Bit, I8, U8, I16, U16, I32, U32, I64, U64, F32, F64, String };

bool kind_of(const std::string& name, Kind* k, size_t* size) {
  struct Name {
    const char* name;
    Kind kind;
    size_t size;
  };
  static const Name names[] = {
      {"bit", Kind::Bit, 0},           {"char", Kind::I8, 1},
      {"signed_char", Kind::I8, 1},    {"unsigned_char", Kind::U8, 1},
      {"short", Kind::I16, 2},         {"unsigned_short", Kind::U16, 2},
      {"int", Kind::I32, 4},           {"unsigned_int", Kind::U32, 4},
      {"vtkidtype", Kind::I32, 4},  // vtkDataWriter writes vtkIdType as int
      {"long", Kind::I64, 8},          {"unsigned_long", Kind::U64, 8},
      {"vtktypeint64", Kind::I64, 8},  {"vtktypeuint64", Kind::U64, 8},
      {"long_long", Kind::I64, 8},     {"unsigned_long_long", Kind::U64, 8},
      {"float", Kind::F32, 4},         {"double", Kind::F64, 8},
      {"string", Kind::String, 0},     {"utf8_string", Kind::String, 0},
  };
  for (const Name& n : names) {
    if (name == n.name) {
      *k = n.kind;
      *size = n.size;
      return true;
    }
  }
  return false;
}

VoxelType voxel_type_of(Kind k) {
  switch (k) {
    case Kind::Bit:
    case Kind::U8: return VoxelType::U8;
    case Kind::I8: return VoxelType::I8;
    case Kind::I16: return VoxelType::I16;
    case Kind::U16: return VoxelType::U16;
    case Kind::I32:
    case Kind::I64: return VoxelType::I32;
    case Kind::U32:
    case Kind::U64: return VoxelType::U32;
    case Kind::F32: return VoxelType::F32;
    case Kind::F64:
    case Kind::String: break;
  }
  return VoxelType::F64;
}

constexpr uint64_t kMaxValues = uint64_t(1) << 40;  // per array, before anything is read

class Reader {
 public:
  explicit Reader(const std::string& path) : s_(path), path_(path) {}
  Volume read();

 private:
  [[noreturn]] void header_error(const std::string& what) const {
    fail(ErrorCode::VolumeHeader, path_, "line " + std::to_string(s_.line()) + ": " + what);
  }
  [[noreturn]] void data_error(const std::string& what) const {
    fail(ErrorCode::VolumeData, path_,
         what + " (line " + std::to_string(s_.line()) + ", byte offset " + std::to_string(s_.offset()) + ")",
         int64_t(s_.offset()));
  }
  std::string word(const std::string& what) {
    std::string w;
    if (!s_.token(&w)) header_error("the file ends where " + what + " was expected");
    return w;
  }
  std::string keyword(const std::string& what) { return to_lower(word(what)); }
  int64_t integer(const std::string& what, int64_t lo, int64_t hi) {
    const std::string w = word(what);
    int64_t v;
    if (!parse_int(w, &v) || v < lo || v > hi) {
      header_error(what + " = " + quote(w) + " is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return v;
  }
  double real(const std::string& what) {
    const std::string w = word(what);
    double v;
    if (!parse_double(w, &v) || !std::isfinite(v)) header_error(what + " = " + quote(w) + " is not a finite number");
    return v;
  }
  Kind type(const std::string& what, size_t* size) {
    const std::string w = word(what + " data type");
    Kind k;
    if (!kind_of(to_lower(w), &k, size)) {
      header_error(what + " data type " + quote(w) +
                   " is not one of bit, char, signed_char, unsigned_char, short, unsigned_short, int, unsigned_int, "
                   "long, unsigned_long, vtktypeint64, vtktypeuint64, vtkIdType, float, double, string");
    }
    return k;
  }
  // Binary data start after the line that introduces them.
  void end_line() {
    std::string rest;
    s_.read_line(&rest, 4096);
  }

  void skip_array(const std::string& what, Kind k, size_t size, uint64_t count);
  void skip_strings(const std::string& what, uint64_t count);
  void skip_metadata();
  void read_array(const std::string& what, Kind k, size_t size, Volume& vol);
  std::vector<double> coordinates(const std::string& what, int64_t n);
  void attributes(bool point_data, uint64_t n, Volume* vol, bool* found);
  bool field(const std::string& section, bool point_data, uint64_t n, Volume* vol);
  uint64_t count(uint64_t a, uint64_t b, const std::string& what) {
    if (a > kMaxValues || b > kMaxValues || a * b > kMaxValues) {
      header_error(what + " declares " + std::to_string(a) + " x " + std::to_string(b) + " values, more than " +
                   std::to_string(kMaxValues));
    }
    return a * b;
  }

  Source s_;
  std::string path_;
  bool binary_ = false;
  std::string array_name_, skipped_scalars_;
};

void Reader::skip_metadata() {
  // METADATA: lines (COMPONENT_NAMES, INFORMATION ...) up to a blank one.
  end_line();
  std::string l;
  while (s_.read_line(&l)) {
    if (trim(l).empty()) return;
  }
}

void Reader::skip_strings(const std::string& what, uint64_t count) {
  if (!binary_) {
    // One string per line (spaces escaped as %20), after the header line.
    end_line();
    std::string l;
    for (uint64_t i = 0; i < count; ++i) {
      if (!s_.read_line(&l)) data_error("the file ends after " + std::to_string(i) + " of the " +
                                        std::to_string(count) + " strings of " + what);
    }
    return;
  }
  end_line();
  for (uint64_t i = 0; i < count; ++i) {
    // Length prefix: top bits 11 -> 6-bit length in 1 byte, 10 -> 14 bits in 2,
    // 01 -> 30 bits in 4, 00 -> 62 bits in 8 (big-endian).
    const int c = s_.get();
    if (c < 0) data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(count) +
                          " strings of " + what);
    const int tag = c >> 6;
    const int extra = tag == 3 ? 0 : tag == 2 ? 1 : tag == 1 ? 3 : 7;
    uint64_t len = uint64_t(c & 0x3f);
    for (int b = 0; b < extra; ++b) {
      const int d = s_.get();
      if (d < 0) data_error("the file ends within the length of string " + std::to_string(i + 1) + " of " + what);
      len = (len << 8) | uint64_t(d);
    }
    if (len > s_.remaining_bound() || s_.read(nullptr, len) < len) {
      data_error("string " + std::to_string(i + 1) + " of " + what + " declares " + std::to_string(len) +
                 " bytes, past the end of the file");
    }
  }
}

void Reader::skip_array(const std::string& what, Kind k, size_t size, uint64_t count) {
  if (k == Kind::String) return skip_strings(what, count);
  if (binary_) {
    end_line();
    const uint64_t bytes = k == Kind::Bit ? (count + 7) / 8 : count * size;
    if (s_.read(nullptr, bytes) < bytes) {
      data_error("the file ends within the " + std::to_string(bytes) + " bytes of " + what);
    }
    return;
  }
  std::string w;
  for (uint64_t i = 0; i < count; ++i) {
    if (!s_.token(&w)) {
      data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(count) + " values of " +
                 what);
    }
  }
}

template <typename T>
bool parse_as(const std::string& w, T* out) {
  const char* b = w.data();
  if (!w.empty() && w[0] == '+') ++b;
  const char* e = w.data() + w.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

template <typename T>
void store(uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

void Reader::read_array(const std::string& what, Kind k, size_t size, Volume& vol) {
  const uint64_t n = vol.voxel_count();
  vol.type = voxel_type_of(k);
  // Every value takes at least one byte (binary; an eighth for bits) or two
  // (text), so a header that lies about the count allocates nothing.
  const uint64_t need = binary_ ? (k == Kind::Bit ? (n + 7) / 8 : n * size) : 2 * n - 1;
  if (need > s_.remaining_bound()) {
    data_error(what + " declares " + std::to_string(n) + " values, more than the " +
               (s_.gzip() ? "gzip data can hold" : "rest of the file can hold"));
  }
  allocate_data(vol, path_);
  uint8_t* out = vol.data.data();
  const size_t vs = voxel_size(vol.type);
  if (binary_) {
    end_line();
    const auto short_read = [&](uint64_t got, uint64_t want) {
      if (got < want) {
        data_error("the file ends after " + std::to_string(got) + " of the " + std::to_string(want) + " bytes of " +
                   what);
      }
    };
    if (k == Kind::Bit) {
      std::vector<uint8_t> packed(size_t((n + 7) / 8));
      short_read(s_.read(packed.data(), packed.size()), packed.size());
      for (uint64_t i = 0; i < n; ++i) out[i] = uint8_t((packed[size_t(i / 8)] >> (7 - i % 8)) & 1);
      return;
    }
    if (k == Kind::I64 || k == Kind::U64) {
      uint8_t b[8];
      for (uint64_t i = 0; i < n; ++i) {
        short_read(s_.read(b, 8), 8);
        uint64_t u = 0;
        for (int j = 0; j < 8; ++j) u = (u << 8) | b[j];
        const bool fits = k == Kind::I64 ? (int64_t(u) >= INT32_MIN && int64_t(u) <= INT32_MAX) : u <= UINT32_MAX;
        if (!fits) {
          data_error(what + " value " + std::to_string(i + 1) + " = " +
                     (k == Kind::I64 ? std::to_string(int64_t(u)) : std::to_string(u)) + " does not fit in " +
                     (k == Kind::I64 ? "int32" : "uint32") +
                     " (64-bit integer arrays are read as 32-bit when every value fits)");
        }
        if (k == Kind::I64) store(out + i * 4, int32_t(int64_t(u)));
        else store(out + i * 4, uint32_t(u));
      }
      return;
    }
    short_read(s_.read(out, n * size), n * size);
    data_to_host(vol, Endian::Big);
    return;
  }
  std::string w;
  for (uint64_t i = 0; i < n; ++i) {
    if (!s_.token(&w)) {
      data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " values of " + what);
    }
    bool ok = true;
    uint8_t* p = out + i * vs;
    switch (vol.type) {
      case VoxelType::F32: {
        float f;
        ok = parse_as(w, &f);
        if (ok) store(p, f);
        break;
      }
      case VoxelType::F64: {
        double d;
        ok = parse_as(w, &d);
        if (ok) store(p, d);
        break;
      }
      default: {
        int64_t v = 0;
        if (k == Kind::U64) {
          uint64_t u = 0;
          ok = parse_as(w, &u);
          v = u > UINT32_MAX ? INT64_MAX : int64_t(u);
        } else {
          ok = parse_int(w, &v);
        }
        int64_t lo = 0, hi = 0;
        switch (k) {
          case Kind::Bit: hi = 1; break;
          case Kind::I8: lo = INT8_MIN, hi = INT8_MAX; break;
          case Kind::U8: hi = UINT8_MAX; break;
          case Kind::I16: lo = INT16_MIN, hi = INT16_MAX; break;
          case Kind::U16: hi = UINT16_MAX; break;
          default:
            if (vol.type == VoxelType::I32) lo = INT32_MIN, hi = INT32_MAX;
            else hi = UINT32_MAX;
            break;
        }
        if (ok && (v < lo || v > hi)) {
          data_error(what + " value " + std::to_string(i + 1) + " = " + quote(w) + " is outside " +
                     std::to_string(lo) + ".." + std::to_string(hi) +
                     ((k == Kind::I64 || k == Kind::U64) ? " (64-bit integer arrays are read as 32-bit when every "
                                                           "value fits)"
                                                         : std::string(" for its type")));
        }
        if (!ok) break;
        switch (vol.type) {
          case VoxelType::U8: p[0] = uint8_t(v); break;
          case VoxelType::I8: store(p, int8_t(v)); break;
          case VoxelType::I16: store(p, int16_t(v)); break;
          case VoxelType::U16: store(p, uint16_t(v)); break;
          case VoxelType::I32: store(p, int32_t(v)); break;
          default: store(p, uint32_t(v)); break;
        }
        break;
      }
    }
    if (!ok) {
      data_error(what + " value " + std::to_string(i + 1) + " = " + quote(w) + " is not " +
                 (vol.type == VoxelType::F32 || vol.type == VoxelType::F64 ? "a number" : "an integer"));
    }
  }
}

std::vector<double> Reader::coordinates(const std::string& what, int64_t n) {
  const int64_t m = integer(what + " count", 0, kMaxDim);
  if (m != n) header_error(what + " has " + std::to_string(m) + " values but DIMENSIONS gives " + std::to_string(n));
  size_t size;
  const Kind k = type(what, &size);
  if (k == Kind::String || k == Kind::Bit) header_error(what + " has a non-numeric type");
  std::vector<double> c(static_cast<size_t>(n));
  Volume tmp;  // read through the array reader: n x 1 x 1
  tmp.dims = {uint32_t(n), 1, 1};
  read_array(what, k, size, tmp);
  for (int64_t i = 0; i < n; ++i) c[size_t(i)] = tmp.value(size_t(i));
  // Equally spaced, to the precision of the type: the volume's grid is affine.
  const double eps = k == Kind::F32 ? 0x1p-23 : k == Kind::F64 ? 0x1p-52 : 0.0;
  const double h = n > 1 ? (c[size_t(n - 1)] - c[0]) / double(n - 1) : 1.0;
  double big = 0;
  for (double v : c) {
    if (!std::isfinite(v)) data_error(what + " holds a non-finite coordinate");
    big = std::max(big, std::fabs(v));
  }
  const double tol = 1e-6 * std::fabs(h) + 4 * eps * big;
  for (int64_t i = 1; i + 1 < n; ++i) {
    const double expect = c[0] + double(i) * h;
    if (std::fabs(c[size_t(i)] - expect) > tol) {
      fail(ErrorCode::VolumeHeader, path_,
           what + " are not equally spaced: coordinate " + std::to_string(i) + " is " + format_number(c[size_t(i)]) +
               ", the even spacing from " + format_number(c[0]) + " to " + format_number(c[size_t(n - 1)]) +
               " puts it at " + format_number(expect) + " (a volume needs a regular grid)");
    }
  }
  if (n > 1 && h == 0) fail(ErrorCode::VolumeHeader, path_, what + " are all equal: a zero grid spacing");
  return {c[0], h};
}

// FIELD name count, then its arrays "name components tuples type" with their
// data (NULL_ARRAY for an empty one; METADATA blocks between them). In a
// POINT_DATA section the first one-component numeric array of n tuples is read
// into *vol (returns true); everything else is skipped.
bool Reader::field(const std::string& section, bool point_data, uint64_t n, Volume* vol) {
  word("FIELD name");
  const int64_t arrays = integer("FIELD array count", 0, 1 << 20);
  for (int64_t a = 0; a < arrays; ++a) {
    std::string name = word("a FIELD array name");
    while (to_lower(name) == "metadata") {
      skip_metadata();
      name = word("a FIELD array name");
    }
    if (to_lower(name) == "null_array") continue;
    const std::string what = section + " FIELD array " + quote(name);
    const int64_t comps = integer(what + " component count", 1, 1 << 20);
    const int64_t tuples = integer(what + " tuple count", 0, int64_t(kMaxValues));
    size_t size;
    const Kind k = type(what, &size);
    if (point_data && comps == 1 && k != Kind::String) {
      if (uint64_t(tuples) != n) {
        header_error(what + " has " + std::to_string(tuples) + " tuples, not the " + std::to_string(n) + " points");
      }
      array_name_ = name;
      read_array(what, k, size, *vol);
      return true;
    }
    skip_array(what, k, size, count(uint64_t(comps), uint64_t(tuples), what));
  }
  return false;
}

void Reader::attributes(bool point_data, uint64_t n, Volume* vol, bool* found) {
  // Attributes of one CELL_DATA or POINT_DATA section, up to the next section or the end.
  std::string section = point_data ? "POINT_DATA" : "CELL_DATA";
  for (;;) {
    std::string w;
    if (!s_.token(&w)) return;
    const std::string key = to_lower(w);
    if (key == "point_data" || key == "cell_data") {
      // The next section.
      point_data = key == "point_data";
      section = point_data ? "POINT_DATA" : "CELL_DATA";
      n = uint64_t(integer(w + " count", 0, int64_t(kMaxValues)));
      if (point_data && n != vol->voxel_count()) {
        header_error("POINT_DATA " + std::to_string(n) + " differs from the " + std::to_string(vol->voxel_count()) +
                     " points of DIMENSIONS");
      }
      continue;
    }
    if (key == "metadata") {
      skip_metadata();
      continue;
    }
    size_t size = 0;
    Kind k;
    if (key == "scalars") {
      const std::string name = word("SCALARS name");
      k = type("SCALARS " + quote(name), &size);
      std::string t = keyword("LOOKUP_TABLE");
      int64_t comps = 1;
      if (t != "lookup_table") {
        if (!parse_int(t, &comps) || comps < 1 || comps > 4) {
          header_error("SCALARS " + quote(name) + ": " + quote(t) + " is neither LOOKUP_TABLE nor a component count 1..4");
        }
        t = keyword("LOOKUP_TABLE");
      }
      if (t != "lookup_table") header_error("SCALARS " + quote(name) + " is not followed by LOOKUP_TABLE");
      word("the LOOKUP_TABLE name");
      const std::string what = section + " SCALARS " + quote(name);
      if (point_data && !*found && comps == 1 && k != Kind::String) {
        array_name_ = name;
        read_array(what, k, size, *vol);
        *found = true;
        return;
      }
      if (point_data && comps != 1 && skipped_scalars_.empty()) {
        skipped_scalars_ = quote(name) + " has " + std::to_string(comps) + " components";
      }
      skip_array(what, k, size, count(n, uint64_t(comps), what));
    } else if (key == "color_scalars") {
      const std::string name = word("COLOR_SCALARS name");
      const int64_t c = integer("COLOR_SCALARS " + quote(name) + " component count", 1, 4);
      skip_array(section + " COLOR_SCALARS " + quote(name), binary_ ? Kind::U8 : Kind::F32, 1,
                 count(n, uint64_t(c), "COLOR_SCALARS"));
    } else if (key == "lookup_table") {
      const std::string name = word("LOOKUP_TABLE name");
      const int64_t c = integer("LOOKUP_TABLE " + quote(name) + " size", 0, int64_t(kMaxValues));
      skip_array("LOOKUP_TABLE " + quote(name), binary_ ? Kind::U8 : Kind::F32, 1, count(uint64_t(c), 4, "LOOKUP_TABLE"));
    } else if (key == "vectors" || key == "normals" || key == "tensors" || key == "tensors6" ||
               key == "global_ids" || key == "pedigree_ids" || key == "edge_flags") {
      const std::string name = word(w + " name");
      const std::string what = section + " " + w + " " + quote(name);
      k = type(what, &size);
      const uint64_t per = key == "vectors" || key == "normals" ? 3 : key == "tensors" ? 9 : key == "tensors6" ? 6 : 1;
      skip_array(what, k, size, count(n, per, what));
    } else if (key == "texture_coordinates") {
      const std::string name = word("TEXTURE_COORDINATES name");
      const std::string what = section + " TEXTURE_COORDINATES " + quote(name);
      const int64_t dim = integer(what + " dimension", 1, 3);
      k = type(what, &size);
      skip_array(what, k, size, count(n, uint64_t(dim), what));
    } else if (key == "field") {
      if (field(section, point_data, n, vol)) {
        *found = true;
        return;
      }
    } else {
      header_error(quote(w) + " is not a " + section + " attribute keyword (SCALARS, COLOR_SCALARS, LOOKUP_TABLE, "
                   "VECTORS, NORMALS, TEXTURE_COORDINATES, TENSORS, FIELD, ...)");
    }
  }
}

Volume Reader::read() {
  std::string l;
  if (!s_.read_line(&l, 4096) || to_lower(l).rfind("# vtk datafile version", 0) != 0) {
    fail(ErrorCode::VolumeFormat, path_,
         "line 1 = " + quote(l) + " is not '# vtk DataFile Version x.y': not a legacy VTK file");
  }
  std::string title;
  if (!s_.read_line(&title, 4096)) header_error("the file ends before the title line");
  if (!s_.read_line(&l, 4096)) header_error("the file ends before the ASCII or BINARY line");
  const std::string mode = to_lower(trim(l));
  if (mode == "binary") binary_ = true;
  else if (mode != "ascii") fail(ErrorCode::VolumeHeader, path_, "line 3 = " + quote(l) + " is neither ASCII nor BINARY");

  // File-level FIELD data may come before DATASET.
  std::string key = keyword("DATASET");
  bool found = false;
  Volume vol;
  while (key == "field") {
    field("FIELD", false, 0, &vol);
    key = keyword("DATASET");
  }
  if (key != "dataset") header_error(quote(key) + " where DATASET was expected");
  const std::string ds = to_lower(word("the DATASET type"));
  const bool rectilinear = ds == "rectilinear_grid";
  if (ds != "structured_points" && !rectilinear) {
    const bool mesh = ds == "polydata" || ds == "unstructured_grid";
    header_error("DATASET " + quote(ds) + (mesh ? " is a mesh, not a volume" : " is not a regular grid") +
                 ": a volume is DATASET STRUCTURED_POINTS, or a RECTILINEAR_GRID with equally spaced coordinates");
  }

  int64_t dims[3] = {0, 0, 0};
  double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
  bool have_dims = false;
  for (;;) {
    std::string w;
    if (!s_.token(&w)) header_error("the file ends before POINT_DATA (point scalars are required)");
    key = to_lower(w);
    if (key == "dimensions") {
      for (int a = 0; a < 3; ++a) dims[a] = integer("DIMENSIONS " + std::string(1, char('x' + a)), 1, kMaxDim);
      check_dims(path_, "DIMENSIONS", dims);
      have_dims = true;
    } else if (!rectilinear && key == "origin") {
      for (int a = 0; a < 3; ++a) origin[a] = real("ORIGIN " + std::string(1, char('x' + a)));
    } else if (!rectilinear && (key == "spacing" || key == "aspect_ratio")) {
      for (int a = 0; a < 3; ++a) spacing[a] = real(w + " " + std::string(1, char('x' + a)));
    } else if (rectilinear && (key == "x_coordinates" || key == "y_coordinates" || key == "z_coordinates")) {
      if (!have_dims) header_error(w + " comes before DIMENSIONS");
      const int a = key[0] - 'x';
      const std::vector<double> c = coordinates(w, dims[a]);
      origin[a] = c[0];
      spacing[a] = c[1];
    } else if (key == "field") {
      field("FIELD", false, 0, &vol);
    } else if (key == "point_data" || key == "cell_data") {
      if (!have_dims) header_error(w + " comes before DIMENSIONS");
      const bool pd = key == "point_data";
      const uint64_t m = uint64_t(integer(w + " count", 0, int64_t(kMaxValues)));
      vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
      if (pd && m != vol.voxel_count()) {
        header_error("POINT_DATA " + std::to_string(m) + " differs from the " + std::to_string(vol.voxel_count()) +
                     " points of DIMENSIONS");
      }
      attributes(pd, m, &vol, &found);
      break;
    } else {
      header_error(quote(w) + " is not a DATASET " + to_lower(ds) + " keyword (" +
                   (rectilinear ? "DIMENSIONS, X_COORDINATES, Y_COORDINATES, Z_COORDINATES"
                                : "DIMENSIONS, ORIGIN, SPACING") +
                   ", FIELD, CELL_DATA, POINT_DATA)");
    }
  }
  if (!found) {
    fail(ErrorCode::VolumeHeader, path_,
         "no one-component numeric point array: the POINT_DATA has no SCALARS with one component and no "
         "one-component FIELD array" +
             (skipped_scalars_.empty() ? std::string() : " (SCALARS " + skipped_scalars_ + ")"));
  }
  for (int a = 0; a < 3; ++a) {
    vol.affine.m[a][a] = spacing[a];
    vol.affine.m[a][3] = origin[a];
  }
  if (vol.affine.determinant() == 0) {
    fail(ErrorCode::VolumeHeader, path_,
         "the grid spacing " + format_number(spacing[0]) + " " + format_number(spacing[1]) + " " +
             format_number(spacing[2]) + " has a zero");
  }
  std::string d;
  for (char c : trim(title)) d += (c >= 0x20 && c < 0x7f) ? c : '?';
  d += (d.empty() ? "" : "; ") + std::string("array ") + quote(array_name_);
  vol.description = d;
  vol.source = path_;
  vol.format = "vtk";
  return vol;
}

}  // namespace

Volume read_vtk_legacy(const std::string& path) {
  Reader r(path);
  return r.read();
}

}  // namespace volume_detail
}  // namespace isc

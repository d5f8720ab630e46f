// The lexer of VTK's legacy files (see vtk_legacy_io.h).
#include "volume/vtk_legacy_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace isc {
namespace volume_detail {
namespace vtk {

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

bool is_integer(Kind k) { return k != Kind::F32 && k != Kind::F64 && k != Kind::String; }

Lexer::Lexer(const std::string& path, ErrorCode header_code, ErrorCode data_code)
    : s_(path), path_(path), header_code_(header_code), data_code_(data_code) {}

std::string Lexer::read_preamble() {
  std::string l;
  if (!s_.read_line(&l, 4096) || to_lower(l).rfind("# vtk datafile version", 0) != 0) {
    fail(ErrorCode::VolumeFormat, path_,
         "line 1 = " + quote(l) + " is not '# vtk DataFile Version x.y': not a legacy VTK file");
  }
  {
    // "# vtk DataFile Version 5.1": the major version.
    const std::vector<std::string> w = split_ws(l);
    int64_t v = 0;
    if (w.size() >= 5) {
      const std::string num = w[4].substr(0, w[4].find('.'));
      if (!parse_int(num, &v)) v = 0;
    }
    major_ = int(std::min<int64_t>(std::max<int64_t>(v, 0), 100));
  }
  std::string title;
  if (!s_.read_line(&title, 4096)) header_error("the file ends before the title line");
  if (!s_.read_line(&l, 4096)) header_error("the file ends before the ASCII or BINARY line");
  const std::string mode = to_lower(trim(l));
  if (mode == "binary") binary_ = true;
  else if (mode != "ascii") fail(header_code_, path_, "line 3 = " + quote(l) + " is neither ASCII nor BINARY");
  std::string t;
  for (char c : trim(title)) t += (c >= 0x20 && c < 0x7f) ? c : '?';
  return t;
}

void Lexer::header_error(const std::string& what) const {
  fail(header_code_, path_, "line " + std::to_string(s_.line()) + ": " + what);
}

void Lexer::data_error(const std::string& what) const {
  fail(data_code_, path_,
       what + " (line " + std::to_string(s_.line()) + ", byte offset " + std::to_string(s_.offset()) + ")",
       int64_t(s_.offset()));
}

std::string Lexer::word(const std::string& what) {
  std::string w;
  if (!s_.token(&w)) header_error("the file ends where " + what + " was expected");
  return w;
}

std::string Lexer::keyword(const std::string& what) { return to_lower(word(what)); }

int64_t Lexer::integer(const std::string& what, int64_t lo, int64_t hi) {
  const std::string w = word(what);
  int64_t v;
  if (!parse_int(w, &v) || v < lo || v > hi) {
    header_error(what + " = " + quote(w) + " is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return v;
}

double Lexer::real(const std::string& what) {
  const std::string w = word(what);
  double v;
  if (!parse_double(w, &v) || !std::isfinite(v)) header_error(what + " = " + quote(w) + " is not a finite number");
  return v;
}

Kind Lexer::type(const std::string& what, size_t* size) {
  const std::string w = word(what + " data type");
  Kind k;
  if (!kind_of(to_lower(w), &k, size)) {
    header_error(what + " data type " + quote(w) +
                 " is not one of bit, char, signed_char, unsigned_char, short, unsigned_short, int, unsigned_int, "
                 "long, unsigned_long, vtktypeint64, vtktypeuint64, vtkIdType, float, double, string");
  }
  return k;
}

uint64_t Lexer::count(uint64_t a, uint64_t b, const std::string& what) {
  if (a > kMaxValues || b > kMaxValues || a * b > kMaxValues) {
    header_error(what + " declares " + std::to_string(a) + " x " + std::to_string(b) + " values, more than " +
                 std::to_string(kMaxValues));
  }
  return a * b;
}

void Lexer::end_line() {
  std::string rest;
  s_.read_line(&rest, 4096);
}

void Lexer::skip_metadata() {
  // METADATA: lines (COMPONENT_NAMES, INFORMATION ...) up to a blank one.
  end_line();
  std::string l;
  while (s_.read_line(&l)) {
    if (trim(l).empty()) return;
  }
}

void Lexer::skip_strings(const std::string& what, uint64_t count) {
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

void Lexer::skip_array(const std::string& what, Kind k, size_t size, uint64_t count) {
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

bool Lexer::field(const std::string& section, const std::function<bool(const FieldArray&)>& take) {
  word("FIELD name");
  const int64_t arrays = integer("FIELD array count", 0, 1 << 20);
  for (int64_t a = 0; a < arrays; ++a) {
    FieldArray f;
    f.name = word("a FIELD array name");
    while (to_lower(f.name) == "metadata") {
      skip_metadata();
      f.name = word("a FIELD array name");
    }
    if (to_lower(f.name) == "null_array") continue;
    const std::string what = section + " FIELD array " + quote(f.name);
    f.components = integer(what + " component count", 1, 1 << 20);
    f.tuples = integer(what + " tuple count", 0, int64_t(kMaxValues));
    f.kind = type(what, &f.size);
    if (take(f)) return true;
    skip_array(what, f.kind, f.size, count(uint64_t(f.components), uint64_t(f.tuples), what));
  }
  return false;
}

void Lexer::read_doubles(const std::string& what, Kind k, size_t size, uint64_t n, std::vector<double>* out) {
  if (k == Kind::Bit || k == Kind::String) header_error(what + " must be numeric");
  const uint64_t need = binary_ ? n * size : (n == 0 ? 0 : 2 * n - 1);
  if (need > s_.remaining_bound()) {
    data_error(what + " declares " + std::to_string(n) + " values, more than the " +
               (s_.gzip() ? "gzip data can hold" : "rest of the file can hold"));
  }
  out->resize(size_t(n));
  if (binary_) {
    end_line();
    uint8_t b[8];
    for (uint64_t i = 0; i < n; ++i) {
      if (s_.read(b, size) < size) {
        data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " values of " + what);
      }
      uint64_t u = 0;
      for (size_t j = 0; j < size; ++j) u = (u << 8) | b[j];
      double v = 0;
      switch (k) {
        case Kind::I8: v = double(int8_t(uint8_t(u))); break;
        case Kind::U8: v = double(uint8_t(u)); break;
        case Kind::I16: v = double(int16_t(uint16_t(u))); break;
        case Kind::U16: v = double(uint16_t(u)); break;
        case Kind::I32: v = double(int32_t(uint32_t(u))); break;
        case Kind::U32: v = double(uint32_t(u)); break;
        case Kind::I64: v = double(int64_t(u)); break;
        case Kind::U64: v = double(u); break;
        case Kind::F32: {
          const uint32_t w = uint32_t(u);
          float f;
          std::memcpy(&f, &w, 4);
          v = double(f);
          break;
        }
        default: std::memcpy(&v, &u, 8); break;
      }
      (*out)[size_t(i)] = v;
    }
    return;
  }
  std::string w;
  for (uint64_t i = 0; i < n; ++i) {
    if (!s_.token(&w)) {
      data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " values of " + what);
    }
    double v;
    bool ok;
    if (k == Kind::F32) {
      float f;
      ok = parse_as(w, &f);
      v = double(f);
    } else if (k == Kind::F64) {
      ok = parse_as(w, &v);
    } else {
      int64_t x;
      ok = parse_int(w, &x);
      v = double(x);
    }
    if (!ok) {
      data_error(what + " value " + std::to_string(i + 1) + " = " + quote(w) + " is not " +
                 (is_integer(k) ? "an integer" : "a number"));
    }
    (*out)[size_t(i)] = v;
  }
}

}  // namespace vtk
}  // namespace volume_detail
}  // namespace isc

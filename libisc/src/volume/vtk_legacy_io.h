// The lexer of VTK's legacy file format ("# vtk DataFile Version x.y"), shared
// by the volume reader (vtk_legacy.cpp: STRUCTURED_POINTS, RECTILINEAR_GRID)
// and the converters' polydata reader (converters/src/import/vtk_reader.cpp).
// Not part of the public API.
//
// What it knows of the format: the three first lines (version, title, ASCII or
// BINARY); white-space separated words, keywords in any case; the data type
// names and their sizes; BINARY arrays, big-endian, starting right after the
// line that introduces them, "bit" arrays 8 values per byte, most significant
// bit first, strings with a length prefix whose top two bits give its size;
// ASCII arrays as words (strings one per line); METADATA blocks up to a blank
// line; FIELD data ("FIELD name count", then per array "name components
// tuples type" and its data, NULL_ARRAY for none).
#ifndef ISC_SRC_VOLUME_VTK_LEGACY_IO_H
#define ISC_SRC_VOLUME_VTK_LEGACY_IO_H

#include <charconv>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {
namespace vtk {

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

// A VTK data type and how it is read.
enum class Kind { Bit, I8, U8, I16, U16, I32, U32, I64, U64, F32, F64, String };
// `name` in lower case; *size is the bytes per value in BINARY (0 for bit and string).
bool kind_of(const std::string& name, Kind* k, size_t* size);
bool is_integer(Kind k);

constexpr uint64_t kMaxValues = uint64_t(1) << 40;  // per array, before anything is read

// One FIELD array's header.
struct FieldArray {
  std::string name;
  int64_t components = 0, tuples = 0;
  Kind kind = Kind::F32;
  size_t size = 0;
};

class Lexer {
 public:
  // Errors: header_code for the structure (a keyword, a count), data_code for
  // the arrays' contents and the end of the file within them.
  Lexer(const std::string& path, ErrorCode header_code, ErrorCode data_code);

  // Lines 1-3. Throws VolumeFormat when line 1 is not "# vtk DataFile Version".
  // Returns the title (line 2), printable ASCII.
  std::string read_preamble();
  bool binary() const { return binary_; }
  int version_major() const { return major_; }  // of "Version x.y": 5 and up store cells as OFFSETS + CONNECTIVITY
  Source& source() { return s_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void header_error(const std::string& what) const;
  [[noreturn]] void data_error(const std::string& what) const;
  bool next_word(std::string* w) { return s_.token(w); }  // false at the end of the file
  std::string word(const std::string& what);              // header_error at the end of the file
  std::string keyword(const std::string& what);           // lower case
  int64_t integer(const std::string& what, int64_t lo, int64_t hi);
  double real(const std::string& what);                   // finite
  Kind type(const std::string& what, size_t* size);       // a data type name
  uint64_t count(uint64_t a, uint64_t b, const std::string& what);  // a * b, at most kMaxValues
  // Binary data start after the line that introduces them.
  void end_line();

  void skip_array(const std::string& what, Kind k, size_t size, uint64_t count);
  void skip_metadata();  // after the METADATA keyword
  // After the FIELD keyword: its name, count and arrays. `take` gets each
  // array's header and returns true when it read the data itself (and
  // field() returns true at once); other arrays are skipped.
  bool field(const std::string& section, const std::function<bool(const FieldArray&)>& take);
  // Reads `n` numeric values of kind k (not bit or string) as doubles.
  // Integers beyond 2^53 are not exact; the callers read coordinates and
  // cell indices, which are checked after.
  void read_doubles(const std::string& what, Kind k, size_t size, uint64_t n, std::vector<double>* out);

 private:
  void skip_strings(const std::string& what, uint64_t count);

  Source s_;
  std::string path_;
  ErrorCode header_code_, data_code_;
  bool binary_ = false;
  int major_ = 0;
};

// Strict parsing of a whole word (a leading '+' allowed), locale-independent.
template <typename T>
bool parse_as(const std::string& w, T* out) {
  const char* b = w.data();
  if (!w.empty() && w[0] == '+') ++b;
  const char* e = w.data() + w.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace vtk
}  // namespace volume_detail
}  // namespace isc

#endif  // ISC_SRC_VOLUME_VTK_LEGACY_IO_H

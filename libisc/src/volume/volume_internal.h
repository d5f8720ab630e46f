// Internal helpers shared by the volume readers (libisc/src/volume).
// Not part of the public API.
#ifndef ISC_SRC_VOLUME_VOLUME_INTERNAL_H
#define ISC_SRC_VOLUME_VOLUME_INTERNAL_H

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <zlib.h>

#include "isc/error.h"
#include "isc/volume.h"

namespace isc {
namespace volume_detail {

// Limits applied to every reader before anything is allocated.
constexpr int64_t kMaxDim = 32768;                  // per axis
constexpr uint64_t kMaxVoxels = uint64_t(1) << 34;  // total
// Text headers (NRRD, MetaImage) longer than this are rejected.
constexpr size_t kMaxTextHeader = size_t(1) << 20;
// Deflate cannot expand more than 1032:1; a declared inflated size above
// this bound cannot be produced by the compressed bytes at hand.
constexpr uint64_t kMaxDeflateRatio = 1032;
uint64_t max_inflated_size(uint64_t compressed_bytes);

// Throws isc::Error(code, "<file>: <what>", offset).
[[noreturn]] void fail(ErrorCode code, const std::string& file, const std::string& what,
                       int64_t offset = -1);

// Checks dims (each 1..kMaxDim, product <= kMaxVoxels) and throws
// VolumeHeader naming `field` otherwise. Returns the voxel count.
uint64_t check_dims(const std::string& file, const std::string& field, const int64_t dims[3]);

// Resizes vol.data to voxel_count * voxel_size; dims and type must be set
// and checked. Throws VolumeData if the allocation fails.
void allocate_data(Volume& vol, const std::string& file);

// A regular file opened for reading. All reads are bounds-checked by the
// caller against size(); read_at throws Io on a short read.
class InputFile {
 public:
  // `label` names the file in error messages (default: the path), e.g.
  // "scan.nhdr (data file scan.raw)" for a detached data file.
  explicit InputFile(const std::string& path, const std::string& label = std::string());
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& label() const { return label_; }
  uint64_t size() const { return size_; }
  // Reads exactly n bytes at `offset`; offset + n must be <= size().
  void read_at(uint64_t offset, void* out, size_t n);
  // Reads min(size() - offset, max) bytes at offset.
  std::vector<uint8_t> read_prefix(uint64_t offset, size_t max);

 private:
  std::string path_, label_;
  FILE* f_ = nullptr;
  uint64_t size_ = 0;
};

// Streaming zlib/gzip inflater (windowBits 15+32: both wrappers) over a byte
// range of a file. read() never produces more than asked, so inflated size is
// bounded by what the caller requests (gzip-bomb guard). Concatenated gzip
// members are followed.
class FileInflater {
 public:
  FileInflater(InputFile& file, uint64_t offset, uint64_t length);
  ~FileInflater();
  FileInflater(const FileInflater&) = delete;
  FileInflater& operator=(const FileInflater&) = delete;
  // Inflates up to n bytes into out; returns the number produced (< n only
  // at the end of the stream). Throws VolumeData on corrupt data.
  uint64_t read(uint8_t* out, uint64_t n);
  // Inflates and discards n bytes; returns the number skipped.
  uint64_t skip(uint64_t n);
  uint64_t produced() const { return produced_; }

 private:
  bool refill();
  InputFile& file_;
  uint64_t pos_, end_;
  std::vector<uint8_t> buf_;
  z_stream zs_{};
  bool done_ = false;
  uint64_t produced_ = 0;
};

// Inflates a complete zlib (or gzip) stream held in memory into exactly
// out_len bytes. Throws VolumeData naming `what` when the stream is corrupt,
// ends early, or holds more than out_len bytes.
void inflate_buffer(const std::string& file, const std::string& what, const uint8_t* in,
                    size_t in_len, uint8_t* out, size_t out_len);

// A binary volume file that starts with a fixed-size header and holds its
// voxels at an offset after it, plain or gzip-compressed as a whole (by the
// gzip magic): NIfTI-1 single files, MRC/CCP4 maps.
class HeaderedFile {
 public:
  // Opens `path` and reads its first `header_size` bytes into `header`.
  // `header_name` names the header in errors, e.g. "348-byte NIfTI-1 header".
  HeaderedFile(const std::string& path, uint8_t* header, size_t header_size, const std::string& header_name);
  bool gzip() const { return inf_ != nullptr; }
  InputFile& file() { return file_; }
  // Reads the `nbytes` of voxel data at `offset` (>= the header size, in the
  // inflated stream for gzip) into the buffer `buffer()` returns; `buffer` is
  // called only once the data is known to be there (plain) or possible
  // (gzip: within the deflate ratio), so that a lying header allocates
  // nothing. `layout` describes the data in errors ("N bytes of voxel data at
  // vox_offset K").
  void read_data(uint64_t offset, uint64_t nbytes, const std::function<uint8_t*()>& buffer, const std::string& layout);

 private:
  InputFile file_;
  size_t header_size_;
  std::unique_ptr<FileInflater> inf_;
};

// The plain-file half of HeaderedFile::read_data, for a data file of its own
// (a NIfTI .img): VolumeData naming file.label() when the file is too short.
void read_plain_data(InputFile& file, uint64_t offset, uint64_t nbytes, const std::function<uint8_t*()>& buffer,
                     const std::string& layout);

bool host_is_little_endian();

// Reverses the bytes of each of `count` elements of `elem_size` bytes.
void swap_bytes(uint8_t* data, size_t count, size_t elem_size);
// Converts vol.data from `file_order` to host order.
void data_to_host(Volume& vol, Endian file_order);

// Text helpers.
std::string to_lower(std::string s);
std::string trim(std::string_view s);
std::vector<std::string> split_ws(std::string_view s);
bool ends_with(std::string_view s, std::string_view suffix);
bool iequals(std::string_view a, std::string_view b);
// Strict number parsing of a whole token (locale-independent).
bool parse_int(std::string_view s, int64_t* out);
bool parse_double(std::string_view s, double* out);  // accepts nan/inf
std::string quote(std::string_view s);  // printable, truncated, in single quotes
// Directory of `path` (with trailing '/'), or "" for a bare file name.
std::string dir_of(const std::string& path);
// `name` relative to the directory of `header_path`, unless absolute.
std::string resolve_relative(const std::string& header_path, const std::string& name);

// Base64: decodes `s`, skipping whitespace; '=' padding ends a quantum and
// decoding resumes after it (so separately encoded segments concatenate).
// Returns false on any other character (position in *bad_pos).
bool base64_decode(std::string_view s, std::vector<uint8_t>* out, size_t* bad_pos);

// Label for a data file named by header `header_path`.
std::string data_file_label(const std::string& header_path, const std::string& data_path);

// A fixed-size binary header (NIfTI-1, MRC) with its fields read in the
// file's byte order: `swap` when it is not the host's.
template <size_t N>
struct BinaryHeader {
  uint8_t b[N];
  bool swap = false;
  int16_t i16(size_t off) const { return field<int16_t>(off); }
  int32_t i32(size_t off) const { return field<int32_t>(off); }
  double f32(size_t off) const { return double(field<float>(off)); }
  // Text of at most `max` bytes at `off`, up to a NUL; bytes outside
  // printable ASCII become '?', and the result is trimmed.
  std::string text(size_t off, size_t max) const {
    std::string s;
    for (size_t i = 0; i < max && off + i < N && b[off + i] != 0; ++i) {
      const uint8_t c = b[off + i];
      s += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
    }
    return trim(s);
  }

 private:
  template <class T>
  T field(size_t off) const {
    uint8_t t[sizeof(T)];
    std::memcpy(t, b + off, sizeof(T));
    if (swap) swap_bytes(t, 1, sizeof(T));
    T v;
    std::memcpy(&v, t, sizeof(T));
    return v;
  }
};

// A number as %.9g (every float32 and most doubles read back the same), for messages.
std::string format_number(double v);

// The readers.
Volume read_nifti(const std::string& path);
Volume read_nrrd(const std::string& path);
Volume read_metaimage(const std::string& path);
// `array`: VolumeReadOptions::array (empty: the format's default choice).
Volume read_vti(const std::string& path, const std::string& array = std::string());
Volume read_mrc(const std::string& path);
Volume read_cube(const std::string& path, const std::string& array = std::string());
Volume read_vtk_legacy(const std::string& path, const std::string& array = std::string());
Volume read_dx(const std::string& path);
Volume read_raw(const std::string& path, const RawLayout& layout);

}  // namespace volume_detail
}  // namespace isc

#endif  // ISC_SRC_VOLUME_VOLUME_INTERNAL_H

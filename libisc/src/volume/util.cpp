// Shared helpers of the volume readers: errors, checked files, zlib, byte
// order, text and base64.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cstring>
#include <new>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

HeaderedFile::HeaderedFile(const std::string& path, uint8_t* header, size_t header_size,
                           const std::string& header_name)
    : file_(path), header_size_(header_size) {
  uint8_t magic[2] = {0, 0};
  if (file_.size() >= 2) file_.read_at(0, magic, 2);
  if (magic[0] == 0x1f && magic[1] == 0x8b) {
    inf_ = std::make_unique<FileInflater>(file_, 0, file_.size());
    const uint64_t got = inf_->read(header, header_size);
    if (got < header_size) {
      fail(ErrorCode::VolumeHeader, path,
           "gzip data ends after " + std::to_string(got) + " bytes, inside the " + header_name);
    }
    return;
  }
  if (file_.size() < header_size) {
    fail(ErrorCode::VolumeFormat, path,
         "file is " + std::to_string(file_.size()) + " bytes, shorter than a " + header_name);
  }
  file_.read_at(0, header, header_size);
}

void read_plain_data(InputFile& file, uint64_t offset, uint64_t nbytes, const std::function<uint8_t*()>& buffer,
                     const std::string& layout) {
  if (file.size() < offset || file.size() - offset < nbytes) {
    fail(ErrorCode::VolumeData, file.label(),
         "file is truncated: " + std::to_string(file.size()) + " bytes, but the header declares " + layout + " (" +
             std::to_string(offset + nbytes) + " bytes expected)");
  }
  uint8_t* const dst = buffer();
  file.read_at(offset, dst, size_t(nbytes));
}

void HeaderedFile::read_data(uint64_t offset, uint64_t nbytes, const std::function<uint8_t*()>& buffer,
                             const std::string& layout) {
  if (!inf_) return read_plain_data(file_, offset, nbytes, buffer, layout);
  const std::string& path = file_.label();
  if (offset + nbytes > max_inflated_size(file_.size())) {
    fail(ErrorCode::VolumeData, path,
         "header declares " + layout + ", more than " + std::to_string(file_.size()) + " bytes of gzip data can hold");
  }
  uint8_t* const dst = buffer();
  const uint64_t skipped = inf_->skip(offset - header_size_);
  const uint64_t got = skipped == offset - header_size_ ? inf_->read(dst, nbytes) : 0;
  if (got < nbytes) {
    fail(ErrorCode::VolumeData, path,
         "gzip data is truncated: it inflates to " + std::to_string(inf_->produced()) +
             " bytes, but the header declares " + layout + " (" + std::to_string(offset + nbytes) + " bytes expected)");
  }
}

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

uint64_t max_inflated_size(uint64_t compressed_bytes) {
  if (compressed_bytes > (UINT64_MAX - 4096) / kMaxDeflateRatio) return UINT64_MAX;
  return compressed_bytes * kMaxDeflateRatio + 4096;
}

void fail(ErrorCode code, const std::string& file, const std::string& what, int64_t offset) {
  throw Error(code, file + ": " + what, offset);
}

uint64_t check_dims(const std::string& file, const std::string& field, const int64_t dims[3]) {
  uint64_t total = 1;
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 1 || dims[a] > kMaxDim) {
      fail(ErrorCode::VolumeHeader, file,
           "header field '" + field + "': size of axis " + std::to_string(a) + " = " +
               std::to_string(dims[a]) + " is outside 1.." + std::to_string(kMaxDim));
    }
    total *= uint64_t(dims[a]);
  }
  if (total > kMaxVoxels) {
    fail(ErrorCode::VolumeHeader, file,
         "header field '" + field + "': " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
             "x" + std::to_string(dims[2]) + " = " + std::to_string(total) +
             " voxels exceeds the limit of 2^34");
  }
  return total;
}

void allocate_data(Volume& vol, const std::string& file) {
  const uint64_t n = uint64_t(vol.voxel_count()) * voxel_size(vol.type);
  try {
    vol.data.assign(size_t(n), 0);
  } catch (const std::bad_alloc&) {
    fail(ErrorCode::VolumeData, file, "cannot allocate " + std::to_string(n) + " bytes for the voxels");
  } catch (const std::length_error&) {
    fail(ErrorCode::VolumeData, file, "cannot allocate " + std::to_string(n) + " bytes for the voxels");
  }
}

// ---------------------------------------------------------------- InputFile

std::string data_file_label(const std::string& header_path, const std::string& data_path) {
  return header_path + " (data file " + data_path + ")";
}

InputFile::InputFile(const std::string& path, const std::string& label)
    : path_(path), label_(label.empty() ? path : label) {
  // Headers name their data files, so `path` may come from a hostile file:
  // anything but a regular file is refused before it is opened (opening a
  // FIFO blocks until a writer appears, opening some devices has side
  // effects), and the open itself does not block (O_NONBLOCK) in case the
  // path changed in between; fstat then checks what was really opened.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    fail(ErrorCode::Io, label_, std::string("cannot open for reading: ") + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) fail(ErrorCode::Io, label_, "not a regular file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail(ErrorCode::Io, label_, std::string("cannot open for reading: ") + std::strerror(errno));
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const int e = errno;
    ::close(fd);
    fail(ErrorCode::Io, label_, S_ISREG(st.st_mode) ? std::string("cannot stat: ") + std::strerror(e)
                                                    : std::string("not a regular file"));
  }
  const int fl = fcntl(fd, F_GETFL);
  if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0 || !(f_ = fdopen(fd, "rb"))) {
    const int e = errno;
    ::close(fd);
    fail(ErrorCode::Io, label_, std::string("cannot open for reading: ") + std::strerror(e));
  }
  size_ = uint64_t(st.st_size);
}

InputFile::~InputFile() {
  if (f_) std::fclose(f_);
}

void InputFile::read_at(uint64_t offset, void* out, size_t n) {
  if (n == 0) return;
  if (offset > size_ || n > size_ - offset) {
    fail(ErrorCode::VolumeData, label_,
         "read of " + std::to_string(n) + " bytes at byte offset " + std::to_string(offset) +
             " runs past the end of the file (" + std::to_string(size_) + " bytes)",
         int64_t(offset));
  }
  if (fseeko(f_, off_t(offset), SEEK_SET) != 0) {
    fail(ErrorCode::Io, label_, "cannot seek to byte offset " + std::to_string(offset), int64_t(offset));
  }
  uint8_t* p = static_cast<uint8_t*>(out);
  size_t done = 0;
  while (done < n) {
    const size_t want = std::min<size_t>(n - done, size_t(1) << 30);
    const size_t got = std::fread(p + done, 1, want, f_);
    done += got;
    if (got < want) {
      fail(ErrorCode::Io, label_,
           "read failed at byte offset " + std::to_string(offset + done) +
               (std::ferror(f_) ? std::string(": ") + std::strerror(errno) : std::string(": unexpected end of file")),
           int64_t(offset + done));
    }
  }
}

std::vector<uint8_t> InputFile::read_prefix(uint64_t offset, size_t max) {
  std::vector<uint8_t> out;
  if (offset >= size_) return out;
  const size_t n = size_t(std::min<uint64_t>(size_ - offset, max));
  out.resize(n);
  read_at(offset, out.data(), n);
  return out;
}

// ------------------------------------------------------------------ zlib

FileInflater::FileInflater(InputFile& file, uint64_t offset, uint64_t length)
    : file_(file), pos_(offset), end_(offset), buf_(size_t(1) << 16) {
  if (offset <= file.size()) end_ = offset + std::min<uint64_t>(length, file.size() - offset);
  if (inflateInit2(&zs_, 15 + 32) != Z_OK) {
    fail(ErrorCode::VolumeData, file.label(), "cannot initialise zlib");
  }
  zs_.next_in = buf_.data();
  zs_.avail_in = 0;
}

FileInflater::~FileInflater() { inflateEnd(&zs_); }

bool FileInflater::refill() {
  if (pos_ >= end_) return false;
  const size_t keep = zs_.avail_in;
  if (keep > 0 && zs_.next_in != buf_.data()) std::memmove(buf_.data(), zs_.next_in, keep);
  const size_t room = buf_.size() - keep;
  if (room == 0) return false;
  const size_t n = size_t(std::min<uint64_t>(room, end_ - pos_));
  file_.read_at(pos_, buf_.data() + keep, n);
  pos_ += n;
  zs_.next_in = buf_.data();
  zs_.avail_in = uInt(keep + n);
  return true;
}

uint64_t FileInflater::read(uint8_t* out, uint64_t n) {
  uint64_t got = 0;
  while (got < n && !done_) {
    if (zs_.avail_in == 0 && !refill()) break;  // input exhausted: truncated stream
    const uInt want = uInt(std::min<uint64_t>(n - got, UINT_MAX));
    zs_.next_out = out + got;
    zs_.avail_out = want;
    const int ret = inflate(&zs_, Z_NO_FLUSH);
    got += want - zs_.avail_out;
    if (ret == Z_STREAM_END) {
      // Another gzip member may follow; anything else ends the data.
      if (zs_.avail_in < 2) refill();
      if (zs_.avail_in >= 2 && zs_.next_in[0] == 0x1f && zs_.next_in[1] == 0x8b) {
        inflateReset(&zs_);
      } else {
        done_ = true;
      }
    } else if (ret == Z_BUF_ERROR) {
      // No progress possible: more input is needed.
      if (!refill()) break;
    } else if (ret != Z_OK) {
      fail(ErrorCode::VolumeData, file_.label(),
           std::string("compressed data is corrupt near byte offset ") + std::to_string(pos_ - zs_.avail_in) +
               ": " + (zs_.msg ? zs_.msg : "zlib error " + std::to_string(ret)),
           int64_t(pos_ - zs_.avail_in));
    }
  }
  produced_ += got;
  return got;
}

uint64_t FileInflater::skip(uint64_t n) {
  std::vector<uint8_t> scratch(size_t(std::min<uint64_t>(n, uint64_t(1) << 16)));
  uint64_t done = 0;
  while (done < n) {
    const uint64_t want = std::min<uint64_t>(n - done, scratch.size());
    const uint64_t got = read(scratch.data(), want);
    done += got;
    if (got < want) break;
  }
  return done;
}

void inflate_buffer(const std::string& file, const std::string& what, const uint8_t* in, size_t in_len,
                    uint8_t* out, size_t out_len) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(ErrorCode::VolumeData, file, "cannot initialise zlib");
  size_t in_used = 0, out_done = 0;
  int ret = Z_OK;
  uint8_t extra = 0;
  bool overflow = false;
  for (;;) {
    if (zs.avail_in == 0 && in_used < in_len) {
      const uInt n = uInt(std::min<size_t>(in_len - in_used, UINT_MAX));
      zs.next_in = const_cast<Bytef*>(in + in_used);
      zs.avail_in = n;
      in_used += n;
    }
    uInt want;
    if (out_done < out_len) {
      want = uInt(std::min<size_t>(out_len - out_done, UINT_MAX));
      zs.next_out = out + out_done;
    } else {
      want = 1;  // probe: the stream must end here
      zs.next_out = &extra;
    }
    zs.avail_out = want;
    ret = inflate(&zs, Z_NO_FLUSH);
    const size_t produced = want - zs.avail_out;
    if (out_done < out_len) {
      out_done += produced;
    } else if (produced > 0) {
      overflow = true;
      break;
    }
    if (ret == Z_STREAM_END) break;
    if (ret == Z_BUF_ERROR && zs.avail_in == 0 && in_used >= in_len) break;  // input exhausted
    if (ret != Z_OK && ret != Z_BUF_ERROR) break;
  }
  const std::string msg = zs.msg ? zs.msg : "";
  inflateEnd(&zs);
  if (overflow) {
    fail(ErrorCode::VolumeData, file, what + ": zlib data inflates to more than the expected " +
                                          std::to_string(out_len) + " bytes");
  }
  if (ret != Z_STREAM_END) {
    if (ret == Z_OK || ret == Z_BUF_ERROR) {
      fail(ErrorCode::VolumeData, file,
           what + ": zlib data is truncated: inflated " + std::to_string(out_done) + " of " +
               std::to_string(out_len) + " expected bytes");
    }
    fail(ErrorCode::VolumeData, file,
         what + ": zlib data is corrupt" + (msg.empty() ? std::string() : ": " + msg));
  }
  if (out_done != out_len) {
    fail(ErrorCode::VolumeData, file,
         what + ": zlib data inflates to " + std::to_string(out_done) + " bytes, expected " +
             std::to_string(out_len));
  }
}

// ------------------------------------------------------------- byte order

bool host_is_little_endian() {
  const uint16_t one = 1;
  uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

void swap_bytes(uint8_t* data, size_t count, size_t elem_size) {
  switch (elem_size) {
    case 0:
    case 1: return;
    case 2:
      for (size_t i = 0; i < count; ++i) {
        uint16_t v;
        std::memcpy(&v, data + 2 * i, 2);
        v = __builtin_bswap16(v);
        std::memcpy(data + 2 * i, &v, 2);
      }
      return;
    case 4:
      for (size_t i = 0; i < count; ++i) {
        uint32_t v;
        std::memcpy(&v, data + 4 * i, 4);
        v = __builtin_bswap32(v);
        std::memcpy(data + 4 * i, &v, 4);
      }
      return;
    case 8:
      for (size_t i = 0; i < count; ++i) {
        uint64_t v;
        std::memcpy(&v, data + 8 * i, 8);
        v = __builtin_bswap64(v);
        std::memcpy(data + 8 * i, &v, 8);
      }
      return;
    default:
      for (size_t i = 0; i < count; ++i) std::reverse(data + i * elem_size, data + (i + 1) * elem_size);
  }
}

void data_to_host(Volume& vol, Endian file_order) {
  const bool file_little = file_order == Endian::Little;
  if (file_little != host_is_little_endian()) swap_bytes(vol.data.data(), vol.voxel_count(), voxel_size(vol.type));
}

// ------------------------------------------------------------------ text

std::string to_lower(std::string s) {
  for (char& c : s) c = char((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
  return s;
}

static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split_ws(std::string_view s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && iequals(s.substr(s.size() - suffix.size()), suffix);
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = char(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = char(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

bool parse_int(std::string_view s, int64_t* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

bool parse_double(std::string_view s, double* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

std::string quote(std::string_view s) {
  std::string out = "'";
  const size_t n = std::min<size_t>(s.size(), 64);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
  }
  if (s.size() > n) out += "...";
  return out + "'";
}

std::string dir_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string resolve_relative(const std::string& header_path, const std::string& name) {
  if (!name.empty() && name[0] == '/') return name;
  return dir_of(header_path) + name;
}

// ---------------------------------------------------------------- base64

bool base64_decode(std::string_view s, std::vector<uint8_t>* out, size_t* bad_pos) {
  static const auto table = [] {
    std::array<int8_t, 256> t{};
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(alphabet[i])] = int8_t(i);
    return t;
  }();
  out->clear();
  out->reserve(s.size() / 4 * 3 + 3);
  uint32_t acc = 0;
  int n = 0;             // sextets in the current quantum
  bool padding = false;  // inside a run of '='
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (is_space(c)) continue;
    if (c == '=') {
      if (n == 2) {
        out->push_back(uint8_t(acc >> 4));
      } else if (n == 3) {
        out->push_back(uint8_t(acc >> 10));
        out->push_back(uint8_t(acc >> 2));
      } else if (!(n == 0 && padding)) {
        if (bad_pos) *bad_pos = i;
        return false;
      }
      acc = 0;
      n = 0;
      padding = true;
      continue;
    }
    const int8_t v = table[static_cast<unsigned char>(c)];
    if (v < 0) {
      if (bad_pos) *bad_pos = i;
      return false;
    }
    padding = false;
    acc = (acc << 6) | uint32_t(v);
    if (++n == 4) {
      out->push_back(uint8_t(acc >> 16));
      out->push_back(uint8_t(acc >> 8));
      out->push_back(uint8_t(acc));
      acc = 0;
      n = 0;
    }
  }
  // Unpadded tail.
  if (n == 1) {
    if (bad_pos) *bad_pos = s.size();
    return false;
  }
  if (n == 2) out->push_back(uint8_t(acc >> 4));
  if (n == 3) {
    out->push_back(uint8_t(acc >> 10));
    out->push_back(uint8_t(acc >> 2));
  }
  return true;
}

}  // namespace volume_detail
}  // namespace isc

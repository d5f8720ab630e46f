// Little-endian byte helpers shared by the container reader and writer (§1).
#ifndef ISC_FORMAT_BYTES_H
#define ISC_FORMAT_BYTES_H

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace isc::detail {

inline uint16_t load_u16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }
inline uint32_t load_u32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}
inline uint64_t load_u64(const uint8_t* p) { return uint64_t(load_u32(p)) | (uint64_t(load_u32(p + 4)) << 32); }
inline double load_f64(const uint8_t* p) {
  uint64_t u = load_u64(p);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

// Checked little-endian edits of a byte buffer (test-vector generation and
// tests); out-of-range offsets throw std::out_of_range.
inline void put_u16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
  b.at(at) = uint8_t(v);
  b.at(at + 1) = uint8_t(v >> 8);
}
inline void put_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int s = 0; s < 4; ++s) b.at(at + s) = uint8_t(v >> (8 * s));
}
inline void put_f64(std::vector<uint8_t>& b, size_t at, double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  for (int s = 0; s < 8; ++s) b.at(at + s) = uint8_t(u >> (8 * s));
}
inline uint32_t get_u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b.at(at)) | uint32_t(b.at(at + 1)) << 8 | uint32_t(b.at(at + 2)) << 16 | uint32_t(b.at(at + 3)) << 24;
}
inline double get_f64(const std::vector<uint8_t>& b, size_t at) {
  uint64_t u = uint64_t(get_u32(b, at)) | uint64_t(get_u32(b, at + 4)) << 32;
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

class ByteWriter {
 public:
  std::vector<uint8_t>& bytes() { return out_; }
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { u8(uint8_t(v)); u8(uint8_t(v >> 8)); }
  void u32(uint32_t v) { for (int s = 0; s < 32; s += 8) u8(uint8_t(v >> s)); }
  void u64(uint64_t v) { u32(uint32_t(v)); u32(uint32_t(v >> 32)); }
  void f64(double d) { uint64_t u; std::memcpy(&u, &d, 8); u64(u); }
  void raw(const void* p, size_t n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  void put_u32_at(size_t at, uint32_t v) { for (int s = 0; s < 4; ++s) out_[at + s] = uint8_t(v >> (8 * s)); }
  size_t size() const { return out_.size(); }

 private:
  std::vector<uint8_t> out_;
};

}  // namespace isc::detail

#endif

// Number formatting shared by the mesh writers of the core (OBJ/OFF, and
// PLY's binary records) and of the converters (OBJ/VRML, and STL's).
#ifndef ISC_UTIL_TEXT_OUT_H
#define ISC_UTIL_TEXT_OUT_H

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace isc::detail {

// %.9g: nine significant digits round-trip every float32. At most 15 bytes.
inline char* put_float(char* p, float v) {
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  return std::to_chars(p, p + 32, v, std::chars_format::general, 9).ptr;
#else
  return p + std::snprintf(p, 32, "%.9g", static_cast<double>(v));
#endif
}

// At most 20 bytes.
inline char* put_uint(char* p, uint64_t v) { return std::to_chars(p, p + 24, v).ptr; }

// Binary records: little-endian, whatever the host's byte order. 4 bytes each.
inline char* put_u32_le(char* p, uint32_t v) {
  p[0] = static_cast<char>(v & 0xff);
  p[1] = static_cast<char>((v >> 8) & 0xff);
  p[2] = static_cast<char>((v >> 16) & 0xff);
  p[3] = static_cast<char>((v >> 24) & 0xff);
  return p + 4;
}
inline char* put_f32_le(char* p, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return put_u32_le(p, bits);
}

// Big-endian, for VTK's legacy binary files.
inline char* put_u32_be(char* p, uint32_t v) {
  p[0] = static_cast<char>((v >> 24) & 0xff);
  p[1] = static_cast<char>((v >> 16) & 0xff);
  p[2] = static_cast<char>((v >> 8) & 0xff);
  p[3] = static_cast<char>(v & 0xff);
  return p + 4;
}
inline char* put_f32_be(char* p, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return put_u32_be(p, bits);
}
inline char* put_f64_be(char* p, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  p = put_u32_be(p, uint32_t(bits >> 32));
  return put_u32_be(p, uint32_t(bits & 0xffffffffu));
}

}  // namespace isc::detail

#endif

// Number formatting shared by the mesh writers of the core (OBJ/OFF) and of
// the converters (OBJ/VRML).
#ifndef ISC_UTIL_TEXT_OUT_H
#define ISC_UTIL_TEXT_OUT_H

#include <charconv>
#include <cstdint>
#include <cstdio>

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

}  // namespace isc::detail

#endif

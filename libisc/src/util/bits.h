// Word-level bit helpers shared by the slice sweeps (§10.4 signs, §6.4.8 end points).
#ifndef ISC_UTIL_BITS_H
#define ISC_UTIL_BITS_H

#include <cstdint>

namespace isc::detail {

// Bit i of the result: the parity of bits 0..i of x.
inline uint64_t prefix_xor(uint64_t x) {
  x ^= x << 1;
  x ^= x << 2;
  x ^= x << 4;
  x ^= x << 8;
  x ^= x << 16;
  x ^= x << 32;
  return x;
}

// Set bits of a word without a library call (the build targets x86-64
// without POPCNT, where __builtin_popcountll is a call).
inline uint32_t popcount64(uint64_t x) {
  x -= (x >> 1) & 0x5555555555555555ull;
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return uint32_t((x * 0x0101010101010101ull) >> 56);
}

}  // namespace isc::detail

#endif

// Word-level bit helpers shared by the slice sweeps (§10.4 signs, §6.4.8 end points).
#ifndef ISC_UTIL_BITS_H
#define ISC_UTIL_BITS_H

#include <cstddef>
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

// §10.4 signs of one grid row of W words from its crossed x-edges X: bit i
// of S is the sign of point i, that of point 0 being `seed` (0 or 1); bits
// at and past `last` (the mask of the row's last word) stay 0.
inline void row_signs(const uint64_t* X, uint64_t* S, size_t W, uint64_t last, uint64_t seed) {
  uint64_t carry = seed;
  for (size_t w = 0; w < W; ++w) {
    const uint64_t px = prefix_xor(X[w]);  // bit i: parity of the x-crossings 0..i
    uint64_t s = (px << 1) ^ (carry ? ~uint64_t(0) : 0);
    if (w + 1 == W) s &= last;
    S[w] = s;
    carry ^= px >> 63;
  }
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

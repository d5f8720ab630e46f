// SHA-256 (FIPS 180-4), for the mesh hashes of conformance/manifest.json.
// Small and dependency-free on purpose: the conformance suite must not need
// a crypto library, and anyone checking a decoder can use any SHA-256.
#ifndef ISC_CONFORMANCE_SHA256_H
#define ISC_CONFORMANCE_SHA256_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace isc::conformance {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t n);
  std::array<uint8_t, 32> finish();  // the object is spent afterwards

 private:
  void block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  uint8_t buf_[64];
  size_t fill_ = 0;
  uint64_t total_ = 0;  // bytes
};

std::array<uint8_t, 32> sha256(const void* data, size_t n);
std::string sha256_hex(const void* data, size_t n);  // 64 lowercase hex digits

}  // namespace isc::conformance

#endif

// §6.4 codec 2, "context": the binary range coder and its adaptive bit
// models. Everything is integer arithmetic, so every decoder follows the
// encoder bit for bit.
#ifndef ISC_CODEC_CONTEXT_CODER_H
#define ISC_CODEC_CONTEXT_CODER_H

#include <cstdint>
#include <string>
#include <vector>

#include "isc/error.h"

namespace isc::detail {

// §6.4.1 adaptive bit model: two estimates of the probability of a 0, in
// units of 2^-16 and kept in 1..65535, one that adapts fast (f) and one that
// adapts slowly (s); the coder uses their mean p. n counts the updates up to
// kSlowLimit. Each estimate moves by weight floor(65536 / (min(n, L) + 2)):
// a counting estimator for the first updates, then exponential forgetting
// with weight 1/(L + 2), L = kFastLimit or kSlowLimit.
inline constexpr int kFastLimit = 4;
inline constexpr int kSlowLimit = 128;

struct BitModel {
  uint16_t p = 32768;  // (f + s) >> 1, the probability the coder uses
  uint16_t f = 32768;
  uint16_t s = 32768;
  uint8_t n = 0;
};

struct RateTable {
  uint32_t fast[kSlowLimit + 1], slow[kSlowLimit + 1];
  uint8_t next[kSlowLimit + 1];  // n + 1, up to kSlowLimit
  constexpr RateTable() : fast(), slow(), next() {
    for (int n = 0; n <= kSlowLimit; ++n) {
      fast[n] = uint32_t(65536 / ((n < kFastLimit ? n : kFastLimit) + 2));
      slow[n] = uint32_t(65536 / (n + 2));
      next[n] = uint8_t(n < kSlowLimit ? n + 1 : kSlowLimit);
    }
  }
};
inline constexpr RateTable kRates{};

[[gnu::always_inline]] inline void update_model(BitModel& m, int bit) {
  const unsigned n = m.n;
  const uint32_t wf = kRates.fast[n], ws = kRates.slow[n];
  const uint32_t f = m.f, s = m.s;
  // §6.4.1 without a branch on the bit (decoded bits are hard to predict, and
  // a mispredicted branch costs more than the arithmetic): each estimate
  // moves towards its target, 0 after a 1 and 65536 after a 0, by
  // floor(distance * w / 65536). The distance is x after a 1 and
  // 65536 - x = ~x + 65537 (mod 2^32) after a 0: x ^ zero + (zero & 65537),
  // zero all ones after a 0; the step is negated after a 1 by `one`.
  const uint32_t zero = uint32_t(bit) - 1u, one = ~zero, to65536 = zero & 65537u;
  const uint32_t df = (f ^ zero) + to65536;
  const uint32_t ds = (s ^ zero) + to65536;
  const uint32_t nf = f + ((((df * wf) >> 16) ^ one) - one);
  const uint32_t ns = s + ((((ds * ws) >> 16) ^ one) - one);
  m.f = uint16_t(nf);
  m.s = uint16_t(ns);
  m.p = uint16_t((nf + ns) >> 1);
  m.n = kRates.next[n];
}

// §6.4.2 encoder: low is 33 bits (carry in bit 32), range 32 bits.
class RangeEncoder {
 public:
  void encode(BitModel& m, int bit) {
    const uint32_t bound = (range_ >> 16) * m.p;
    // bit 1: low += bound, range -= bound; bit 0: range = bound. Masks, as in
    // the decoder: the bits of a q-value are as hard to predict here.
    const uint32_t mask = 0u - uint32_t(bit);
    low_ += bound & mask;
    range_ = bound + ((range_ - bound - bound) & mask);
    update_model(m, bit);
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  // Flush: the 4 bytes of low; the stream is then complete.
  std::vector<uint8_t> finish() {
    for (int i = 0; i < 5; ++i) shift_low();
    return std::move(out_);
  }

 private:
  void shift_low() {
    if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const uint8_t carry = uint8_t(low_ >> 32);
      uint8_t temp = cache_;
      do {
        // The very first byte is always 0 and is not stored (§6.4.2).
        if (started_) out_.push_back(uint8_t(temp + carry));
        started_ = true;
        temp = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = uint8_t(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  bool started_ = false;
  std::vector<uint8_t> out_;
};

// §6.4.2 decoder over one stream. `base` is the file offset of the stream's
// first byte (-1 when unknown) for error offsets.
class RangeDecoder {
 public:
  // The decoder's state as a value. A hot loop may copy it into locals, which
  // the compiler can keep in registers across the loop instead of loading and
  // storing the members on every decision, and copy it back before anything
  // reads the offset.
  struct Regs {
    uint32_t code, range;
    const uint8_t* at;   // next byte
    const uint8_t* end;  // one past the stream's last byte
  };

  RangeDecoder(const uint8_t* data, size_t size, int64_t base, std::string what)
      : p_(data), base_(base), what_(std::move(what)) {
    r_ = Regs{0, 0xFFFFFFFFu, p_, p_ + size};
    if (size < 4) fail(size, "is " + std::to_string(size) + " bytes, shorter than the 4 bytes the range decoder starts with");
    r_.code = uint32_t(p_[0]) << 24 | uint32_t(p_[1]) << 16 | uint32_t(p_[2]) << 8 | p_[3];
    r_.at = p_ + 4;
    if (r_.code == 0xFFFFFFFFu) fail(0, "starts with FF FF FF FF, which no encoder produces");
  }
  Regs regs() const { return r_; }
  void set(const Regs& r) { r_ = r; }
  [[gnu::always_inline]] int decode(Regs& r, BitModel& m) const {
    const uint32_t bound = (r.range >> 16) * m.p;
    // Bit 1 iff code >= bound; then code -= bound, range -= bound, else
    // range = bound. Masks instead of a branch, as in update_model.
    const int bit = r.code >= bound;
    const uint32_t mask = 0u - uint32_t(bit);
    r.code -= bound & mask;
    r.range = bound + ((r.range - bound - bound) & mask);
    update_model(m, bit);
    while (r.range < (1u << 24)) {
      if (r.at == r.end) fail(size(), "is cut short: the range decoder needs a byte after its last byte");
      r.code = (r.code << 8) | *r.at++;
      r.range <<= 8;
    }
    return bit;
  }
  [[gnu::always_inline]] int decode(BitModel& m) { return decode(r_, m); }
  // §6.4.2: the decoder must have read exactly the stream's bytes.
  void finish() const {
    if (r_.at != r_.end)
      fail(pos(), "has " + std::to_string(size() - pos()) + " bytes after the last byte the range decoder reads");
  }
  int64_t offset() const { return base_ < 0 ? -1 : base_ + int64_t(pos()); }
  int64_t base() const { return base_; }
  const std::string& what() const { return what_; }

 private:
  size_t pos() const { return size_t(r_.at - p_); }
  size_t size() const { return size_t(r_.end - p_); }
  [[noreturn, gnu::cold, gnu::noinline]] void fail(size_t at, const std::string& why) const {
    const int64_t off = base_ < 0 ? -1 : base_ + int64_t(at);
    throw Error(ErrorCode::StreamCorrupt,
                what_ + (off >= 0 ? " (byte " + std::to_string(off) + ")" : std::string()) + " " + why + " (§6.4.2)",
                off);
  }
  const uint8_t* p_;
  int64_t base_;
  std::string what_;
  Regs r_;
};

}  // namespace isc::detail

#endif

// Lossless JPEG decoding (ITU-T T.81 Annex H), see jpeg_lossless.h.
#include "jpeg_lossless.h"

#include <vector>

#include "isc/error.h"

namespace isc::convert {
namespace {

// T.81 Annex C / F.2.2.3: a Huffman table as its canonical code, by length,
// and for the codes of up to kLookup bits a table by the next kLookup bits:
// length << 8 | value, 0 for a longer code.
constexpr int kLookup = 9;
struct Huffman {
  bool defined = false;
  uint16_t lookup[1 << kLookup] = {};
  int32_t maxcode[18] = {};  // largest code of length l, -1 when none; maxcode[17] ends the search
  int32_t mincode[17] = {};
  int valptr[17] = {};
  uint8_t values[256] = {};
};

class Decoder {
 public:
  Decoder(const uint8_t* d, size_t n, const std::string& where, size_t base) : d_(d), n_(n), where_(where), base_(base) {}

  JpegLosslessInfo run(uint32_t rows, uint32_t columns, int bytes, uint8_t* out) {
    if (n_ < 2 || d_[0] != 0xFF || d_[1] != 0xD8) fail(0, "does not start with the SOI marker FF D8 (T.81 B.2.1)");
    at_ = 2;
    bool frame = false;
    for (;;) {
      const size_t m_at = at_;
      const int m = marker();
      if (m == 0xC3) {  // SOF3: lossless, Huffman, sequential (T.81 B.2.2)
        if (frame) fail(m_at, "has a second frame header (SOF) in one frame (T.81 B.2)");
        frame_header(rows, columns, bytes);
        frame = true;
      } else if ((m >= 0xC0 && m <= 0xCF) && m != 0xC4 && m != 0xC8 && m != 0xCC) {
        fail(m_at, "has frame header SOF" + std::to_string(m - 0xC0) +
                       ", not SOF3: not lossless JPEG of process 14 (T.81 Table B.1)");
      } else if (m == 0xC4) {
        tables();
      } else if (m == 0xDD) {  // DRI
        const size_t len = segment_length();
        if (len != 4) fail(m_at, "has a DRI segment of length " + std::to_string(len) + ", not 4 (T.81 B.2.4.4)");
        if (be16(at_)) fail(m_at, "has a restart interval (DRI " + std::to_string(be16(at_)) + "): not read here");
        at_ += 2;
      } else if (m == 0xDA) {
        if (!frame) fail(m_at, "has a scan (SOS) before the frame header (SOF3) (T.81 B.2.1)");
        scan_header();
        scan(rows, columns, bytes, out);
        // After the last sample: the EOI marker (DICOM pads a fragment to
        // even length after it).
        const size_t e_at = at_;
        if (marker() != 0xD9) fail(e_at, "does not end with the EOI marker FF D9 after its scan (T.81 B.2.1)");
        return info_;
      } else if (m == 0xD8 || m == 0xD9 || (m >= 0xD0 && m <= 0xD7) || m == 0x01) {
        fail(m_at, std::string("has marker FF ") + hex(m) + " before its scan (T.81 B.2.1)");
      } else {  // APPn, COM, DQT, DNL and other segments with a length
        at_ += segment_length() - 2;
      }
    }
  }

 private:
  [[noreturn]] void fail(size_t at, const std::string& why) const {
    throw Error(ErrorCode::VolumeData, where_ + ": JPEG (byte " + std::to_string(base_ + at) + ") " + why);
  }
  static std::string hex(int v) {
    const char* k = "0123456789ABCDEF";
    return std::string(1, k[(v >> 4) & 15]) + k[v & 15];
  }
  uint32_t be16(size_t at) const {
    if (at + 2 > n_) fail(at, "ends inside a marker segment (T.81 B.1.1.4)");
    return uint32_t(d_[at]) << 8 | d_[at + 1];
  }
  // The next marker's code (T.81 B.1.1.2: FF, any fill FFs, then the code).
  int marker() {
    if (at_ >= n_) fail(at_, "ends before its EOI marker (T.81 B.2.1)");
    if (d_[at_] != 0xFF) fail(at_, "has byte " + hex(d_[at_]) + " where a marker (FF) belongs (T.81 B.1.1.2)");
    while (at_ < n_ && d_[at_] == 0xFF) ++at_;
    if (at_ >= n_) fail(at_, "ends inside a marker (T.81 B.1.1.2)");
    const int m = d_[at_++];
    if (m == 0) fail(at_ - 2, "has a stuffed FF 00 outside entropy-coded data (T.81 B.1.1.5)");
    return m;
  }
  // The length field of a marker segment, at_ then after it (T.81 B.1.1.4).
  size_t segment_length() {
    const size_t len = be16(at_);
    if (len < 2 || at_ + len > n_)
      fail(at_, "has a marker segment of length " + std::to_string(len) + ", outside the " +
                    std::to_string(n_ - at_) + " bytes left (T.81 B.1.1.4)");
    at_ += 2;
    return len;
  }

  void frame_header(uint32_t rows, uint32_t columns, int bytes) {
    const size_t start = at_, len = segment_length();
    if (len < 8) fail(start, "has an SOF3 segment of length " + std::to_string(len) + " (T.81 B.2.2)");
    const int p = d_[at_], nf = d_[at_ + 5];
    const uint32_t y = be16(at_ + 1), x = be16(at_ + 3);
    if (len != 8 + 3 * size_t(nf))
      fail(start, "has an SOF3 segment of length " + std::to_string(len) + " for " + std::to_string(nf) +
                      " components (T.81 B.2.2: 8 + 3 Nf)");
    if (nf != 1) fail(start, "has " + std::to_string(nf) + " components; a volume slice has one (SamplesPerPixel 1)");
    if (p < 2 || p > 16) fail(start, "has sample precision " + std::to_string(p) + ", not 2..16 (T.81 Table B.2)");
    if (p > 8 * bytes)
      fail(start, "has sample precision " + std::to_string(p) + ", more than BitsAllocated " + std::to_string(8 * bytes));
    if (y != rows || x != columns)
      fail(start, "is " + std::to_string(x) + " x " + std::to_string(y) + " samples, but Columns x Rows is " +
                      std::to_string(columns) + " x " + std::to_string(rows));
    component_ = d_[at_ + 6];
    info_.precision = p;
    at_ += len - 2;
  }

  // DHT (T.81 B.2.4.2): one or more tables; lossless JPEG uses class 0.
  void tables() {
    const size_t start = at_, len = segment_length(), end = start + len;
    while (at_ < end) {
      const int tc = d_[at_] >> 4, th = d_[at_] & 15;
      if (tc != 0 || th > 3)
        fail(at_, "defines Huffman table class " + std::to_string(tc) + " id " + std::to_string(th) +
                      "; lossless JPEG uses class 0, ids 0..3 (T.81 B.2.4.2, H.2.2)");
      if (at_ + 17 > end) fail(at_, "has a Huffman table cut short by its DHT segment (T.81 B.2.4.2)");
      Huffman& h = huff_[th];
      h = Huffman{};
      int count[17] = {}, total = 0;
      for (int l = 1; l <= 16; ++l) total += count[l] = d_[at_ + size_t(l)];
      if (total > 256 || at_ + 17 + size_t(total) > end)
        fail(at_, "has a Huffman table of " + std::to_string(total) + " codes, past its DHT segment (T.81 B.2.4.2)");
      for (int k = 0; k < total; ++k) {
        h.values[k] = d_[at_ + 17 + size_t(k)];
        if (h.values[k] > 16)
          fail(at_ + 17 + size_t(k), "has difference category " + std::to_string(h.values[k]) +
                                         " in a Huffman table; lossless JPEG has 0..16 (T.81 Table H.2)");
      }
      // T.81 Annex C (canonical codes) and F.2.2.3 (MINCODE, MAXCODE, VALPTR).
      int32_t code = 0;
      int k = 0;
      for (int l = 1; l <= 16; ++l) {
        if (count[l]) {
          h.valptr[l] = k;
          h.mincode[l] = code;
          code += count[l];
          k += count[l];
          h.maxcode[l] = code - 1;
          if (code > (int32_t(1) << l))
            fail(at_, "has more Huffman codes of length " + std::to_string(l) + " or less than there are (T.81 Annex C)");
        } else {
          h.maxcode[l] = -1;
        }
        code <<= 1;
      }
      h.maxcode[17] = INT32_MAX;
      for (int l = 1; l <= kLookup; ++l)
        for (int32_t c = h.mincode[l]; count[l] && c <= h.maxcode[l]; ++c) {
          const int v = h.values[h.valptr[l] + c - h.mincode[l]];
          const uint32_t first = uint32_t(c) << (kLookup - l), span = uint32_t(1) << (kLookup - l);
          for (uint32_t x = first; x < first + span; ++x) h.lookup[x] = uint16_t(l << 8 | v);
        }
      h.defined = true;
      at_ += 17 + size_t(total);
    }
    if (at_ != end) fail(start, "has a DHT segment whose tables do not end at its length (T.81 B.2.4.2)");
  }

  void scan_header() {
    const size_t start = at_, len = segment_length();
    if (len != 8) fail(start, "has an SOS segment of length " + std::to_string(len) + "; one component needs 8 (T.81 B.2.3)");
    const int ns = d_[at_], cs = d_[at_ + 1], td = d_[at_ + 2] >> 4, ss = d_[at_ + 3], se = d_[at_ + 4],
              ah = d_[at_ + 5] >> 4, al = d_[at_ + 5] & 15;
    if (ns != 1) fail(start, "has a scan of " + std::to_string(ns) + " components, not 1 (T.81 B.2.3)");
    if (cs != component_) fail(start, "scans component " + std::to_string(cs) + ", not the frame's " + std::to_string(component_));
    if (td > 3 || !huff_[td].defined)
      fail(start, "uses Huffman table " + std::to_string(td) + ", which no DHT segment defines (T.81 B.2.4.2)");
    if (ss < 1 || ss > 7) fail(start, "has predictor (Ss) " + std::to_string(ss) + ", not 1..7 (T.81 Table H.1)");
    if (se != 0 || ah != 0) fail(start, "has Se or Ah not 0 (T.81 H.2.3: set to zero for lossless)");
    if (al >= info_.precision)
      fail(start, "has point transform " + std::to_string(al) + ", not below the precision " +
                      std::to_string(info_.precision) + " (T.81 H.1.2.1)");
    table_ = &huff_[td];
    info_.predictor = ss;
    info_.point_transform = al;
    at_ += len - 2;
  }

  // Entropy-coded data (T.81 F.2.2.5): bytes, FF 00 standing for FF; a
  // marker ends it. Up to 8 bytes ahead are held in acc_ (nacc_ bits); at_
  // stops at the marker or the end of the data.
  void fill() {
    while (nacc_ <= 56 && !ended_) {
      if (at_ >= n_) {
        ended_ = true;
        break;
      }
      uint8_t b = d_[at_];
      if (b == 0xFF) {
        if (at_ + 1 >= n_ || d_[at_ + 1] != 0x00) {
          ended_ = true;  // a marker (or FF at the very end)
          break;
        }
        ++at_;
      }
      ++at_;
      acc_ = acc_ << 8 | b;
      nacc_ += 8;
      after_[pushed_++ % 16] = at_;
    }
  }
  [[noreturn]] void ran_out() const {
    if (at_ >= n_) fail(at_, "ends inside its scan, after " + std::to_string(done_) + " samples (T.81 H.2)");
    fail(at_, "has a marker inside its scan, after " + std::to_string(done_) + " of " + std::to_string(total_) +
                  " samples (T.81 B.1.1.5)");
  }
  // The next n <= 16 bits.
  uint32_t bits(int n) {
    if (nacc_ < n) {
      fill();
      if (nacc_ < n) ran_out();
    }
    nacc_ -= n;
    return uint32_t(acc_ >> nacc_) & ((uint32_t(1) << n) - 1);
  }
  // T.81 F.2.2.3 DECODE: one difference category; codes of up to kLookup
  // bits by one look-up, longer ones bit by bit.
  int category() {
    const Huffman& h = *table_;
    if (nacc_ < 16) fill();
    if (nacc_ >= kLookup) {
      const uint16_t e = h.lookup[uint32_t(acc_ >> (nacc_ - kLookup)) & ((1u << kLookup) - 1)];
      if (e) {
        nacc_ -= e >> 8;
        return e & 0xFF;
      }
    }
    int32_t code = int32_t(bits(1));
    int l = 1;
    while (code > h.maxcode[l]) {
      code = (code << 1) | int32_t(bits(1));
      if (++l > 16) fail(at_, "has a Huffman code no table entry has, at sample " + std::to_string(done_) + " (T.81 F.2.2.3)");
    }
    return h.values[h.valptr[l] + code - h.mincode[l]];
  }
  // T.81 H.1.2.2: the difference of category t (16: 32768, no extra bits).
  int32_t difference(int t) {
    if (t == 0) return 0;
    if (t == 16) return 32768;
    const int32_t v = int32_t(bits(t));
    return v < (int32_t(1) << (t - 1)) ? v - (int32_t(1) << t) + 1 : v;
  }

  // T.81 H.1.1-H.1.2: samples row by row; the first row predicted from the
  // left (its first sample from 2^(P - Pt - 1)), the first column from
  // above, the others by the predictor; all modulo 2^16, then << Pt.
  void scan(uint32_t rows, uint32_t columns, int bytes, uint8_t* out) {
    total_ = uint64_t(rows) * columns;
    scan_start_ = at_;
    std::vector<int32_t> prev(columns), cur(columns);
    const int ss = info_.predictor, pt = info_.point_transform;
    const int32_t initial = int32_t(1) << (info_.precision - pt - 1);
    const auto half = [](int32_t v) { return v >= 0 ? v / 2 : -((-v + 1) / 2); };  // floor(v / 2)
    for (uint32_t j = 0; j < rows; ++j) {
      for (uint32_t i = 0; i < columns; ++i) {
        int32_t px;
        if (j == 0) {
          px = i == 0 ? initial : cur[i - 1];
        } else if (i == 0) {
          px = prev[0];
        } else {
          const int32_t ra = cur[i - 1], rb = prev[i], rc = prev[i - 1];
          switch (ss) {
            case 1: px = ra; break;
            case 2: px = rb; break;
            case 3: px = rc; break;
            case 4: px = ra + rb - rc; break;
            case 5: px = ra + half(rb - rc); break;
            case 6: px = rb + half(ra - rc); break;
            default: px = half(ra + rb); break;
          }
        }
        const int32_t x = (px + difference(category())) & 0xFFFF;
        cur[i] = x;
        const uint32_t v = uint32_t(x) << pt;
        uint8_t* o = out + (size_t(j) * columns + i) * size_t(bytes);
        o[0] = uint8_t(v);
        if (bytes > 1) o[1] = uint8_t(v >> 8);
        ++done_;
      }
      prev.swap(cur);
    }
    // The rest of the last byte is fill (T.81 F.1.2.3). Bytes read ahead of
    // it are not the scan's: at_ goes back to the byte after the last one
    // used, where the EOI marker must be.
    const uint32_t unused = uint32_t(nacc_ / 8);
    if (unused) at_ = pushed_ > unused ? after_[(pushed_ - unused - 1) % 16] : scan_start_;
    nacc_ = 0;
  }

  const uint8_t* d_;
  size_t n_;
  std::string where_;
  size_t base_;
  size_t at_ = 0;
  Huffman huff_[4];
  const Huffman* table_ = nullptr;
  int component_ = -1;
  JpegLosslessInfo info_;
  uint64_t acc_ = 0;
  int nacc_ = 0;
  bool ended_ = false;
  uint32_t pushed_ = 0;     // bytes taken into acc_
  size_t after_[16] = {};   // at_ after each of the last 16
  size_t scan_start_ = 0;
  uint64_t done_ = 0, total_ = 0;
};

}  // namespace

JpegLosslessInfo decode_jpeg_lossless(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                                      uint8_t* out, const std::string& where, size_t base) {
  return Decoder(data, size, where, base).run(rows, columns, bytes, out);
}

}  // namespace isc::convert

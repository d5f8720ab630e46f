// §6.1 codec 1, "deflate": each stream is one zlib (RFC 1950) stream.
#include <zlib.h>

#include "codec/codelist.h"

namespace isc::detail {

std::vector<uint8_t> deflate_stream(const std::vector<uint8_t>& raw, int level, bool filtered) {
  if (raw.empty()) return {};  // §6.1: an empty stream is stored with comp_size 0
  z_stream zs{};
  // Z_FILTERED favours Huffman coding over short matches: 2-9 % smaller on
  // symbol and t-value streams of real volumes; the octree bits prefer the
  // default strategy (measured on ch2 and engine, see tests/bench).
  if (deflateInit2(&zs, level, Z_DEFLATED, 15, 9, filtered ? Z_FILTERED : Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error(ErrorCode::InvalidArgument, "zlib deflateInit2 failed");
  std::vector<uint8_t> out(deflateBound(&zs, uLong(raw.size())));
  zs.next_in = const_cast<Bytef*>(raw.data());
  zs.avail_in = uInt(raw.size());
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  int rc = deflate(&zs, Z_FINISH);
  size_t n = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw Error(ErrorCode::InvalidArgument, "zlib deflate failed with code " + std::to_string(rc));
  out.resize(n);
  return out;
}

std::vector<uint8_t> inflate_stream(const std::vector<uint8_t>& comp, uint32_t raw_size, const std::string& what) {
  if (raw_size == 0) return {};
  // Deflate cannot expand more than 1032:1 (a 258-byte match per 2 bits), so a
  // raw_size beyond that is rejected before anything is allocated (§9).
  if (uint64_t(raw_size) > uint64_t(comp.size()) * 1032 + 64)
    throw Error(ErrorCode::StreamCorrupt, what + ": raw_size " + std::to_string(raw_size) + " cannot come from " +
                                              std::to_string(comp.size()) + " deflate bytes (at most 1032:1) (§6.1)");
  std::vector<uint8_t> out(raw_size);
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) throw Error(ErrorCode::StreamCorrupt, what + ": zlib inflateInit failed");
  zs.next_in = const_cast<Bytef*>(comp.data());
  zs.avail_in = uInt(comp.size());
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  int rc = inflate(&zs, Z_FINISH);
  size_t produced = zs.total_out, consumed = zs.total_in;
  const uInt zs_avail_in = zs.avail_in;
  const char* msg = zs.msg;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) {
    const bool full = produced == raw_size;
    std::string why = rc == Z_BUF_ERROR && full && zs_avail_in > 0 ? "inflates to more than raw_size bytes"
                      : rc == Z_BUF_ERROR                          ? "is cut short: it ends before its end-of-stream"
                                                                : std::string("is not valid zlib data") + (msg ? std::string(" (") + msg + ")" : "");
    throw Error(ErrorCode::StreamCorrupt, what + " " + why + " (§6.1)");
  }
  if (produced != raw_size)
    throw Error(ErrorCode::StreamCorrupt, what + " inflates to " + std::to_string(produced) + " bytes, not raw_size " +
                                              std::to_string(raw_size) + " (§6.1)");
  if (consumed != comp.size())
    throw Error(ErrorCode::StreamCorrupt, what + " has " + std::to_string(comp.size() - consumed) +
                                              " bytes after the end of its zlib stream (§6.1)");
  return out;
}

}  // namespace isc::detail

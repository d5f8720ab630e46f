#include "util/read_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "isc/error.h"

namespace isc::detail {

std::vector<uint8_t> read_whole_file(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> out;
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  bool bad = std::ferror(f);
  int err = errno;
  std::fclose(f);
  if (bad) throw Error(ErrorCode::Io, path + ": read error: " + std::strerror(err));
  return out;
}

}  // namespace isc::detail

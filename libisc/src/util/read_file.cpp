#include "util/read_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <sys/stat.h>

#include "isc/error.h"
#include "util/huge_pages.h"

namespace isc::detail {

std::vector<uint8_t> read_whole_file(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  // A regular file is read straight into a buffer of its size: growing the
  // vector 64 KiB at a time copied it over and over (a DICOM series read each
  // of its files so, four times slower than the raw voxels). Anything else,
  // or a file that turns out longer, goes on in 64 KiB steps.
  std::vector<uint8_t> out;
  struct stat st;
  if (::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    // In 2 MiB pages where the kernel takes the hint: a mesh file of tens of
    // megabytes is otherwise a page fault per 4 KiB on its first touch.
    out.reserve(size_t(st.st_size));
    advise_huge_pages(out.data(), out.capacity());
    out.resize(size_t(st.st_size));
    out.resize(std::fread(out.data(), 1, out.size(), f));
  }
  uint8_t buf[1 << 16];
  size_t n;
  while (!std::ferror(f) && (n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  bool bad = std::ferror(f);
  int err = errno;
  std::fclose(f);
  if (bad) throw Error(ErrorCode::Io, path + ": read error: " + std::strerror(err));
  return out;
}

}  // namespace isc::detail

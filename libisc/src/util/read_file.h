#ifndef ISC_UTIL_READ_FILE_H
#define ISC_UTIL_READ_FILE_H

#include <cstdint>
#include <string>
#include <vector>

namespace isc::detail {
// Whole file into memory; throws isc::Error(Io) naming the path and the OS error.
std::vector<uint8_t> read_whole_file(const std::string& path);
}  // namespace isc::detail

#endif

// File-name helpers shared by the core, the converters and their tools.
#ifndef ISC_UTIL_PATH_H
#define ISC_UTIL_PATH_H

#include <cctype>
#include <string>

namespace isc::detail {

// The extension of the last path component, with its dot, in lower case
// ("x/A.GLB" -> ".glb"); empty when there is none.
inline std::string lower_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace isc::detail

#endif

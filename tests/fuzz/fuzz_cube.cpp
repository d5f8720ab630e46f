// Fuzz target: the Gaussian cube reader (libisc/src/volume/cube.cpp) through the
// public isc::read_volume. The input is written to a scratch file first (the
// readers take a path): input.cube, or input.cube.gz when it starts with the
// gzip magic. Any input must either throw isc::Error or give a consistent
// volume (volume_check.h).
#include <cstdint>
#include <cstring>

#include "fuzz_util.h"
#include "isc/volume.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string path = isc_fuzz::write_scratch(gz ? "input.cube.gz" : "input.cube", data, size);
  isc::Volume v;
  try {
    v = isc::read_volume(path);
  } catch (const isc::Error&) {
    return 0;
  }
  isc_fuzz::check_volume("fuzz_cube", v);
  return 0;
}

// Fuzz target: the OpenDX reader (libisc/src/volume/dx.cpp) through the
// public isc::read_volume. The input is written to a scratch file first (the
// readers take a path): input.dx, or input.dx.gz when it starts with the
// gzip magic. Any input must either throw isc::Error or give a consistent
// volume (volume_check.h).
#include <cstdint>

#include "fuzz_util.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return isc_fuzz::fuzz_volume_file("fuzz_dx", data, size, "input.dx", "input.dx.gz");
}

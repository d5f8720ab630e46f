// Fuzz target: the MetaImage reader (libisc/src/volume/metaimage.cpp) through the public
// isc::read_volume. The input is written to a scratch file input.mha first (the
// readers take a path); any input must either throw isc::Error or give a
// consistent volume (volume_check.h).
#include <cstdint>

#include "fuzz_util.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return isc_fuzz::fuzz_volume_file("fuzz_metaimage", data, size, "input.mha");
}

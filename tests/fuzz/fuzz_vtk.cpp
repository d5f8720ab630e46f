// Fuzz target: the VTK legacy reader (libisc/src/volume/vtk_legacy.cpp) through the
// public isc::read_volume. The input is written to a scratch file first (the
// readers take a path): input.vtk, or input.vtk.gz when it starts with the
// gzip magic. Any input must either throw isc::Error or give a consistent
// volume (volume_check.h).
#include <cstdint>

#include "fuzz_util.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return isc_fuzz::fuzz_volume_file("fuzz_vtk", data, size, "input.vtk", "input.vtk.gz");
}

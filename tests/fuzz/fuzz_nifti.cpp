// Fuzz target: the NIfTI-1 reader (libisc/src/volume/nifti.cpp) through the public
// isc::read_volume. The input is written to a scratch file first (the
// readers take a path): input.nii, or input.nii.gz when it starts with the
// gzip magic (the reader then inflates it, streaming). Any input must either throw isc::Error or give a
// consistent volume (volume_check.h).
#include <cstdint>

#include "fuzz_util.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return isc_fuzz::fuzz_volume_file("fuzz_nifti", data, size, "input.nii", "input.nii.gz");
}

// Fuzz target: headers whose voxels are in a separate file, read through the
// public isc::read_volume on the header: detached NRRD ("data file:" field,
// libisc/src/volume/nrrd.cpp) and MetaImage .mhd (ElementDataFile,
// libisc/src/volume/metaimage.cpp).
//
// Input layout:
//   0     bit 0: 0 = NRRD, 1 = MetaImage;
//         bit 1: header name: NRRD input.nhdr / input.nrrd, MetaImage
//         input.mhd / input.mha (both readers also take attached data);
//         bits 2-4: the kind of the companion input.raw (fuzz_util.h
//         companion_kind: a regular file, none, a FIFO, a folder)
//   1-2   header length L (u16 little-endian, clamped to what is left)
//   3..   L bytes of header text, then the companion's bytes (the rest)
// Both files are written to a scratch folder that is emptied first; the
// header names its data file as it likes (input.raw, a missing file, an
// absolute path such as /etc/passwd, itself, "LIST" forms): the readers only
// read, so nothing outside the scratch folder is written, and a name that is
// not a regular file (a FIFO, a device, a folder) must be rejected without
// blocking.
//
// Property: every input either throws isc::Error or gives a consistent
// volume (volume_check.h).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "isc/volume.h"
#include "volume_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  isc_fuzz::TwoFiles in;
  if (!isc_fuzz::split_two_files(data, size, &in)) return 0;
  const bool meta = in.flags & 1, alt_name = in.flags & 2;

  isc_fuzz::clear_scratch();
  const char* name = meta ? (alt_name ? "input.mha" : "input.mhd") : (alt_name ? "input.nrrd" : "input.nhdr");
  const std::string path = isc_fuzz::write_scratch(name, in.head, in.head_size);
  isc_fuzz::write_companion(in.kind, "input.raw", in.rest, in.rest_size);
  isc::Volume v;
  try {
    v = isc::read_volume(path);
  } catch (const isc::Error&) {
    return 0;
  }
  isc_fuzz::check_volume(meta ? "fuzz_detached (MetaImage)" : "fuzz_detached (NRRD)", v);
  return 0;
}

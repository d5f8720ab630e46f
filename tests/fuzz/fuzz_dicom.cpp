// Fuzz target: the DICOM series reader (converters/src/import/dicom_reader.cpp)
// through the public isc::convert::read_dicom_series on a folder of two files.
//
// Input layout (fuzz_util.h TwoFiles): byte 0 flags (bits 2.. the kind of the
// second file: regular, missing, FIFO or folder), bytes 1-2 the length of the
// first file, its bytes, then the second file's. Both are written to the
// emptied scratch folder as a.dcm and b.dcm, and the folder is read.
//
// Properties: every read either throws isc::Error or gives a consistent
// volume (volume_check.h) of at least two slices: two single-frame files, or
// one multi-frame file (the other not an image).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "isc/convert/dicom.h"
#include "isc/error.h"
#include "volume_check.h"

namespace {
const char kTarget[] = "fuzz_dicom";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  isc_fuzz::TwoFiles in;
  if (!isc_fuzz::split_two_files(data, size, &in)) return 0;
  isc_fuzz::clear_scratch();
  const std::string a = isc_fuzz::write_scratch("a.dcm", in.head, in.head_size);
  isc_fuzz::write_companion(in.kind, "b.dcm", in.rest, in.rest_size);
  const std::string dir = a.substr(0, a.find_last_of('/'));
  isc::Volume v;
  try {
    v = isc::convert::read_dicom_series(dir);
  } catch (const isc::Error&) {
    return 0;
  }
  isc_fuzz::check_volume(kTarget, v);
  if (v.dims[2] < 2) isc_fuzz::fail(kTarget, "a volume of " + std::to_string(v.dims[2]) + " slice");
  if (v.format != "dicom") isc_fuzz::fail(kTarget, "format is not dicom");
  return 0;
}

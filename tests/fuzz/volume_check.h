// Invariants of a volume that a reader returned (libisc/include/isc/volume.h),
// and a small encode of it: reader output must be valid encoder input or be
// rejected with isc::Error (e.g. a singular affine), never crash.
#ifndef ISC_TESTS_FUZZ_VOLUME_CHECK_H
#define ISC_TESTS_FUZZ_VOLUME_CHECK_H

#include <cmath>
#include <string>

#include "fuzz_util.h"
#include "isc/isc.h"
#include "isc/volume.h"

namespace isc_fuzz {

inline void check_volume(const char* target, const isc::Volume& v) {
  for (int a = 0; a < 3; ++a) {
    if (v.dims[a] < 1 || v.dims[a] > 32768) fail(target, "dims out of 1..32768");
  }
  if (v.data.size() != v.voxel_count() * isc::voxel_size(v.type)) {
    fail(target, "data holds " + std::to_string(v.data.size()) + " bytes for " + std::to_string(v.voxel_count()) +
                     " voxels of " + isc::voxel_type_name(v.type));
  }
  double lo, hi;
  v.value_range(&lo, &hi);  // touches every voxel (ASan: the buffer is what it claims)
  if (v.voxel_count() > 4096 || !std::isfinite(lo) || !std::isfinite(hi)) return;
  isc::EncodeOptions options;
  options.isovalues = {lo + (hi - lo) / 2};
  options.close = v.voxel_count() <= 512;
  try {
    isc::File file = isc::encode(v, options);
    const std::vector<uint8_t> bytes = isc::write_buffer(file);
    (void)isc::read_buffer(bytes.data(), bytes.size(), "encoded.isc");
  } catch (const isc::Error&) {
    // e.g. dims of 1, or an affine §5 refuses
  }
}

// The body of a single-file volume reader target: the input is written to a
// scratch file named `name` (readers take a path), or `gz_name` when it starts
// with the gzip magic and the reader inflates such files; then it must either
// throw isc::Error or give a consistent volume.
inline int fuzz_volume_file(const char* target, const uint8_t* data, size_t size, const char* name,
                            const char* gz_name = nullptr) {
  const bool gz = gz_name != nullptr && size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string path = write_scratch(gz ? gz_name : name, data, size);
  isc::Volume v;
  try {
    v = isc::read_volume(path);
  } catch (const isc::Error&) {
    return 0;
  }
  check_volume(target, v);
  return 0;
}

}  // namespace isc_fuzz

#endif

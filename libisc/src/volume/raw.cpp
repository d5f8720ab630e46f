// Raw voxels with a caller-given layout (RawLayout).
#include <cmath>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

Volume read_raw(const std::string& path, const RawLayout& layout) {
  // The layout is an API argument: out-of-range values are InvalidArgument.
  for (int a = 0; a < 3; ++a) {
    if (layout.dims[a] < 1 || layout.dims[a] > kMaxDim) {
      fail(ErrorCode::InvalidArgument, path,
           "raw layout field 'dims[" + std::to_string(a) + "]' = " + std::to_string(layout.dims[a]) +
               " is outside 1.." + std::to_string(kMaxDim));
    }
    if (!std::isfinite(layout.spacing[a]) || layout.spacing[a] == 0) {
      fail(ErrorCode::InvalidArgument, path,
           "raw layout field 'spacing[" + std::to_string(a) + "]' is zero or not finite");
    }
  }
  const uint64_t voxels = uint64_t(layout.dims[0]) * layout.dims[1] * layout.dims[2];
  if (voxels > kMaxVoxels) {
    fail(ErrorCode::InvalidArgument, path,
         "raw layout field 'dims': " + std::to_string(voxels) + " voxels exceeds the limit of 2^34");
  }
  if (voxel_size(layout.type) == 0) {
    fail(ErrorCode::InvalidArgument, path, "raw layout field 'type' is not a valid voxel type");
  }
  Volume vol;
  vol.dims = layout.dims;
  vol.type = layout.type;
  const uint64_t nbytes = voxels * voxel_size(layout.type);
  InputFile f(path);
  if (f.size() < layout.offset || f.size() - layout.offset < nbytes) {
    fail(ErrorCode::VolumeData, path,
         "raw file is " + std::to_string(f.size()) + " bytes, but the layout needs " +
             std::to_string(nbytes) + " bytes of " + voxel_type_name(layout.type) + " voxels at offset " +
             std::to_string(layout.offset) + " (expected at least " +
             std::to_string(layout.offset + nbytes) + " bytes)");
  }
  allocate_data(vol, path);
  f.read_at(layout.offset, vol.data.data(), size_t(nbytes));
  data_to_host(vol, layout.endian);
  vol.affine = Affine::scale(layout.spacing[0], layout.spacing[1], layout.spacing[2]);
  vol.source = path;
  vol.format = "raw";
  return vol;
}

}  // namespace volume_detail
}  // namespace isc

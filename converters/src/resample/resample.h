// The resample path of to_isc: any closed 2-manifold triangle mesh -> signed
// distance on a regular grid -> the zero level set encoded as one surface.
#ifndef ISC_CONVERT_RESAMPLE_RESAMPLE_H
#define ISC_CONVERT_RESAMPLE_RESAMPLE_H

#include "isc/convert/mesh_to_isc.h"

namespace isc::convert::detail {

inline constexpr uint32_t kDefaultResolution = 128;  // cells along the longest bounding-box side
inline constexpr uint32_t kResamplePadding = 2;      // cells added on every side
inline constexpr uint64_t kMaxResamplePoints = uint64_t(1) << 30;  // grid points (4 GiB of f32)

// Grid: options.grid fields when set; otherwise spacing from voxel_size or
// resolution (default 128), dims covering the bounding box plus 2 cells of
// padding per side, origin centring the box. Samples v = -signed distance
// (positive inside), encodes {v >= 0} with options.tbits, decodes it and
// fills report: method = Resample, grid, quantization bound, Hausdorff
// distance between the input and the decoded surface, notices. report->why
// is left to the caller.
// Throws isc::Error: VolumeData when the mesh is not closed or not
// 2-manifold (the message says what is wrong), InvalidArgument for options
// out of range (resolution 0, voxel size not positive, a grid over the limits).
isc::File resample(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report);

}  // namespace isc::convert::detail

#endif

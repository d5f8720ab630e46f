// §6.4.8 codec 2, stream 2 as voxel values: the source values at the ends of
// the crossed edges, in raster order, from which the q-values follow by §8.2.
#ifndef ISC_CODEC_VOXEL_VALUES_H
#define ISC_CODEC_VOXEL_VALUES_H

#include <cstdint>
#include <string>
#include <vector>

#include "codec/codelist.h"

namespace isc::detail {

// §6.4.8: |c| bound of a surface with voxel values (the decoded values are
// then exact integers in binary64).
inline constexpr double kVoxelValueMaxIsovalue = 2147483648.0;  // 2^31

// Stream 2 of `list` in voxel values, or an empty vector when some end value
// is not an integer at a distance below 2^16 from the isovalue (§6.4.8: then
// the surface cannot use them). Checks that the values give list.tcodes.
std::vector<uint8_t> voxel_values_encode(const Grid& grid, const CodeList& list, double c, int tbits,
                                         bool origin_inside, const VoxelValueFn& value);

class RangeDecoder;

// §6.4.8: the q-values of `list` (points and symbols decoded, tcodes empty)
// from stream 2 of `surface`, read by `d2`; checks §6.4.2 rule 3 at the end.
void voxel_values_decode(const Grid& grid, const Surface& surface, RangeDecoder& d2, CodeList* list);

}  // namespace isc::detail

#endif

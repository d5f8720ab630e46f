// §9 limits: every declared size is checked against these before allocation.
#ifndef ISC_FORMAT_LIMITS_H
#define ISC_FORMAT_LIMITS_H

#include <array>
#include <cstdint>

namespace isc::limits {
inline constexpr uint32_t kMinDim = 2;
inline constexpr uint32_t kMaxDim = 32768;
inline constexpr uint64_t kMaxSliceSize = uint64_t(1) << 25;  // nx*ny
inline constexpr uint64_t kMaxEdges = uint64_t(1) << 28;
inline constexpr uint32_t kMaxChunkLength = 0x7FFFFFFFu;
inline constexpr uint32_t kMaxSurfaces = 65535;
inline constexpr uint32_t kMaxMetaBytes = 1u << 20;
}  // namespace isc::limits

#endif

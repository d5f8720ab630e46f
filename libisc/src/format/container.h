// Container internals shared with the codec, the conformance generator and tests.
#ifndef ISC_FORMAT_CONTAINER_H
#define ISC_FORMAT_CONTAINER_H

#include <array>
#include <cstdint>
#include <vector>

#include "isc/isc.h"

namespace isc {

// §5 extent of affine row r over a grid of `dims` points: bounds |world[r]|.
double affine_extent(const Affine& a, const std::array<uint32_t, 3>& dims, int r);

// Re-applies the reading rules of §3-§6 to surface `index` of an in-memory file.
void check_surface_header(const File& file, size_t index);

namespace detail {
// The bytes of `file` without the writer's checks: only for building invalid
// test vectors. Fields are truncated to their stored width.
std::vector<uint8_t> write_buffer_unchecked(const File& file);
}  // namespace detail

}  // namespace isc

#endif

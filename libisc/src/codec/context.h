// §6.4 codec 2, "context": the three streams of a surface coded by adaptive
// binary range coding with contexts from the already decoded neighbourhood.
#ifndef ISC_CODEC_CONTEXT_H
#define ISC_CODEC_CONTEXT_H

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "codec/codelist.h"

namespace isc::detail {

// §6.4: the three codec-2 streams of a code list (in octree order, as the
// encoder builds it). Throws EdgeSetInconsistent when a symbol bit breaks the
// square rule of §6.4.4 (the list has no sign field, §10.4). *octree_bits
// gets the number of node bits of the list's §10.1 stream (for raw_size[0],
// §6.3), counted by the walk.
std::array<std::vector<uint8_t>, 3> context_encode(const std::array<uint32_t, 3>& dims, const CodeList& list,
                                                   int tbits, uint64_t* octree_bits);

// The writer's candidates (§6.4.7), from one walk: streams 0 and 1, stream 2
// in t-value mode 0 and in mode 1. context_encode keeps the shorter stream 2,
// mode 0 when both are the same length.
struct ContextCandidates {
  std::vector<uint8_t> octree, symbols;
  std::vector<uint8_t> tvalues[2];  // [mode]
  uint64_t octree_bits = 0;
};
ContextCandidates context_encode_candidates(const std::array<uint32_t, 3>& dims, const CodeList& list, int tbits);

// §6.4: the code list of a codec-2 surface; checks every rule of §6.4 and
// §10.1-§10.3 that applies. `name` for messages.
CodeList context_decode(const Grid& grid, const Surface& surface, const std::string& name);

}  // namespace isc::detail

#endif

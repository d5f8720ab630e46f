// The code list (§8.1, §10): grid points with at least one crossed +x/+y/+z
// edge, in octree (Morton) order, with their edge symbols and quantized
// crossing parameters. Both the encoder and the decoder meet here.
#ifndef ISC_CODEC_CODELIST_H
#define ISC_CODEC_CODELIST_H

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "isc/isc.h"
#include "util/huge_pages.h"

namespace isc::detail {

// In huge pages when large (util/huge_pages.h): a decoder writes them once and
// reads them back in the polygonization.
using Points = HugeVector<std::array<uint32_t, 3>>;

struct CodeList {
  Points points;  // (i, j, k), octree order
  HugeVector<uint8_t> symbols;                 // 1..7: bit0 x, bit1 y, bit2 z crossed
  HugeVector<uint16_t> tcodes;                 // q per crossed edge, point order then x, y, z
};

// §10.1: octree preorder is Morton order, x in the lowest bit (16 bits per axis).
uint64_t morton_key(uint32_t i, uint32_t j, uint32_t k);
uint32_t compact3(uint64_t key);  // one axis of a Morton key: compact3(key >> axis)

// §8.2 quantizer: q = min(floor(t * 2^m), 2^m - 1), t < 0 as 0; a NaN t (an
// end NaN or padding, §8.3) is put at the inside end.
uint16_t quantize_t(double t, int m, bool lower_end_inside);

// §10.1 octree depth: smallest d >= 1 with 2^d >= max dimension.
int octree_depth(const std::array<uint32_t, 3>& dims);

// §10.1: octree bits of a code list already sorted in octree order.
std::vector<uint8_t> octree_encode(const std::array<uint32_t, 3>& dims,
                                   const Points& points, uint64_t* bit_count);
// §10.1: points of the octree stream; `name` for messages. Throws on every rule.
Points octree_decode(const std::array<uint32_t, 3>& dims, const std::vector<uint8_t>& bits,
                                                   uint32_t point_count, const std::string& name);

// §6.1 codec 1.
std::vector<uint8_t> deflate_stream(const std::vector<uint8_t>& raw, int level, bool filtered);
std::vector<uint8_t> inflate_stream(const std::vector<uint8_t>& comp, uint32_t raw_size, const std::string& what);

// The source value at coded grid point (i, j, k) (never asked for a padding point).
using VoxelValueFn = std::function<double(uint32_t i, uint32_t j, uint32_t k)>;

// The surface of a code list: streams compressed, triangle_count left 0.
// With `values` (codec 2, the source at hand), stream 2 also in voxel values
// (§6.4.8), kept when it is shorter (§6.4.7).
Surface pack_surface(const Grid& grid, const CodeList& list, double isovalue, int tbits, bool origin_inside, int level,
                     Codec codec = kDefaultCodec, const VoxelValueFn* values = nullptr);

// §10: all three streams of a surface into a code list (checks §10.1-§10.3).
CodeList decode_code_list(const Grid& grid, const Surface& surface, const std::string& name);

// §10.4 + §11: signs and the canonical mesh. With `count_only`, only counts
// triangles (positions and triangles stay empty). Otherwise at most
// `expected_triangles` are produced (TriangleCount beyond). Throws
// EdgeSetInconsistent.
struct PolygonizeResult {
  Mesh mesh;
  uint64_t triangles = 0;
};
PolygonizeResult polygonize(const Grid& grid, const CodeList& list, bool origin_inside, int tbits, bool count_only,
                            uint64_t expected_triangles, const std::string& name);

}  // namespace isc::detail

#endif

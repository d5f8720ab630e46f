// §10 container streams -> code list, then §10.4/§11 -> mesh.
#include <algorithm>
#include <exception>

#include "codec/codelist.h"
#include "codec/context.h"
#include "format/container.h"
#include "format/limits.h"
#include "util/huge_pages.h"
#include "util/parallel.h"

namespace isc {
namespace detail {

CodeList decode_code_list(const Grid& grid, const Surface& s, const std::string& name) {
  if (s.codec == Codec::Context) return context_decode(grid, s, name);  // §6.4
  if (s.codec != Codec::Deflate)
    throw Error(ErrorCode::UnsupportedCodec, name + ": codec " + std::to_string(int(s.codec)) + " is not supported (§6)");
  const char* stream_names[3] = {"octree", "symbol", "t-value"};
  std::vector<uint8_t> raw[3];
  for (int k = 0; k < 3; ++k)
    raw[k] = inflate_stream(s.stream[k], s.raw_size[k], name + ": " + stream_names[k] + " stream");
  CodeList list;
  list.points = octree_decode(grid.dims, raw[0], s.point_count, name);
  // §10.2 symbols
  list.symbols.assign(raw[1].begin(), raw[1].end());
  uint64_t edges = 0;
  for (size_t p = 0; p < list.symbols.size(); ++p) {
    uint8_t sym = list.symbols[p];
    const auto& pt = list.points[p];
    if (sym < 1 || sym > 7)
      throw Error(ErrorCode::SymbolRange, name + ": symbol " + std::to_string(p) + " = " + std::to_string(sym) +
                                              " is outside 1..7 (§10.2)");
    for (int a = 0; a < 3; ++a)
      if ((sym & (1 << a)) && pt[a] + 1 >= grid.dims[a])
        throw Error(ErrorCode::SymbolOutsideGrid,
                    name + ": symbol " + std::to_string(p) + " at grid point (" + std::to_string(pt[0]) + "," +
                        std::to_string(pt[1]) + "," + std::to_string(pt[2]) + ") names its +" + "xyz"[a] +
                        " edge, which leaves the grid (§10.2)");
    edges += (sym & 1) + ((sym >> 1) & 1) + (sym >> 2);
  }
  if (edges != s.edge_count)
    throw Error(ErrorCode::SurfaceCounts, name + ": symbols name " + std::to_string(edges) + " crossed edges, edge_count says " +
                                              std::to_string(s.edge_count) + " (§10.2)");
  // §10.3 t-values
  const uint32_t levels = uint32_t(1) << s.tbits;
  resize_huge(list.tcodes, s.edge_count);
  for (size_t n = 0; n < s.edge_count; ++n) {
    uint32_t q = s.tbits <= 8 ? raw[2][n] : uint32_t(raw[2][2 * n] | (raw[2][2 * n + 1] << 8));
    if (q >= levels)
      throw Error(ErrorCode::TValueRange, name + ": t-value " + std::to_string(n) + " = " + std::to_string(q) +
                                              " is not below 2^m = " + std::to_string(levels) + " (§10.3)");
    list.tcodes[n] = uint16_t(q);
  }
  return list;
}

}  // namespace detail

Mesh decode(const File& file, size_t index) {
  if (index >= file.surfaces.size())
    throw Error(ErrorCode::InvalidArgument, "decode: surface " + std::to_string(index) + " does not exist (the file has " +
                                                std::to_string(file.surfaces.size()) + ")");
  check_surface_header(file, index);  // an in-memory File may break §5-§6
  const Surface& s = file.surfaces[index];
  std::string name = (file.name.empty() ? std::string("<memory>") : file.name) + ": surface " + std::to_string(index);
  detail::CodeList list = detail::decode_code_list(file.grid, s, name);
  detail::PolygonizeResult r = detail::polygonize(file.grid, list, s.origin_inside, s.tbits, false, s.triangle_count, name);
  if (r.triangles != s.triangle_count)
    throw Error(ErrorCode::TriangleCount, name + ": polygonization yields " + std::to_string(r.triangles) +
                                              " triangles, triangle_count says " + std::to_string(s.triangle_count) + " (§11)");
  return std::move(r.mesh);
}

std::vector<Mesh> decode_surfaces(const File& file, const std::vector<size_t>& indices) {
  std::vector<Mesh> decoded(indices.size());
  const std::vector<std::exception_ptr> errors =
      detail::for_each_parallel(indices.size(), [&](size_t k) { decoded[k] = decode(file, indices[k]); });  // reads `file` only
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return decoded;
}

}  // namespace isc

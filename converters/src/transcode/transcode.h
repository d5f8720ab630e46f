// Transcode: a marching-cubes mesh whose vertices lie on the edges of a
// regular axis-aligned grid (what vtkMarchingCubes, vtkFlyingEdges3D,
// vtkContourFilter, ParaView, 3D Slicer or scikit-image's marching_cubes
// write) is re-coded exactly as an .isc surface, without resampling:
//
//   1. grid inference (grid_infer.cpp): spacing, origin and dims per axis from
//      the vertex coordinates; every vertex is classified as lying strictly
//      inside a grid edge (t in (0,1)), on a grid point (t = 0 or 1, where a
//      writer merged the vertices of several crossed edges), or as the extra
//      vertex of one cell (MC33-style tables such as scikit-image's Lewiner
//      method: all its triangles lie in that cell; it is not stored);
//   2. sign recovery (transcode.cpp): the sign field of the grid points is
//      flood-filled from the crossed edges; the side of each connected region
//      comes from the triangle orientation (area-weighted vertex normals point
//      from inside to outside, spec §11.5), and the crossed edges at grid-point
//      vertices follow from the signs of their neighbours, decided where the
//      normals cannot by comparing the decoded cell topology with the input's
//      (topology.cpp);
//   3. the code list (§8.1, §8.2) is packed into a surface, decoded again and
//      compared vertex by vertex and cell by cell with the input.
//
// The file's isovalue is 0 (a mesh does not know it); TranscodeExtras::isovalue
// goes to the meta chunk as `source_isovalue`. voxel_type is f32 and the value
// range 0..0: the grid has no source values, and no lossless claim is made.
#ifndef ISC_CONVERT_TRANSCODE_TRANSCODE_H
#define ISC_CONVERT_TRANSCODE_TRANSCODE_H

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isc/convert/mesh_import.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"
#include "util/huge_pages.h"

namespace isc::convert::detail {

// The transcoder's large arrays (per grid point, per vertex, per triangle):
// in 2 MiB pages, as the decoder's (util/huge_pages.h). A fresh 4 KiB page
// costs a page fault on first touch, and the transcoder touches hundreds of
// megabytes once each. Their resize(n) leaves trivial elements unset: each
// is written before it is read.
template <class T>
using Big = isc::detail::HugeVector<T>;

// Inputs that ToIscOptions does not (yet) carry.
struct TranscodeExtras {
  std::optional<double> isovalue;  // the isovalue the mesh was made at, stored as meta `source_isovalue`
};

// The transcode path. Returns nullopt, with report->why saying why (e.g.
// "vertex 123 (x, y, z) lies on no grid edge"), when the mesh is not a
// grid-edge mesh; the caller then resamples. Throws isc::Error for invalid
// options (tbits outside 1..16) and when the encoder itself fails.
std::optional<isc::File> transcode(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report);
std::optional<isc::File> transcode(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report,
                                   const TranscodeExtras& extras);

// ---- Internals, exposed for tests -----------------------------------------

// §1.2 grid edge ((i, j, k), a) and grid point (i, j, k) of a grid.
enum class VertexKind : uint8_t { Edge, Point, Interior };

struct VertexClass {
  VertexKind kind = VertexKind::Edge;
  uint8_t axis = 0;                 // Edge: the axis of its edge
  std::array<int64_t, 3> p{0, 0, 0};  // Edge: lower end; Point: the point; Interior: the cell
  double t = 0;                     // Edge: crossing parameter from the lower end, in (0, 1)
};

struct GridFit {
  bool ok = false;
  std::string why;                 // when !ok
  std::array<double, 3> origin{};  // world position of grid point (0, 0, 0)
  std::array<double, 3> spacing{};
  std::array<uint32_t, 3> dims{};
  double line_tolerance = 0;   // world units: a coordinate this close to a grid line lies on it
  double point_tolerance = 0;  // world units: a crossing this close to a grid point lies on it
  double noise = 0;            // largest distance of an on-line coordinate from its grid line
  std::array<bool, 6> extended{};  // one layer added below (2a) / above (2a+1) the bounding box on axis a
  Big<VertexClass> vertices;  // per input vertex, indices relative to `origin`
  size_t interior_vertices = 0;
};

// The grid of an axis-aligned volume as a hint (origin, spacing, dims), to
// re-code a mesh made from that volume on exactly its grid.
GridHint grid_hint_of(const isc::Volume& volume);

// `xyz`: world positions (3 per vertex); `triangles`: 3 indices per triangle.
// `extend`: add a layer on a side where a grid-point vertex lies on the
// bounding box (ignored where the hint fixes origin or dims).
GridFit fit_grid(const Big<double>& xyz, const std::vector<uint32_t>& triangles, const GridHint& hint,
                 bool extend);

// Per-cell topology of a triangle soup whose vertices are given by identity:
// id_edge(point index, axis), id_point(point index) or id_cell_centre(cell
// index), all with point/cell index i + nx*(j + ny*k) of the grid. Triangles
// whose identities are not distinct are dropped (they are degenerate once
// merged vertices stand for several edges). For every cell holding a
// triangle, the partition of its edge/point identities into connected pieces
// (loops) is hashed; this does not depend on how a writer triangulated its
// polygons, only on which crossings it connected.
inline uint64_t id_edge(uint64_t point, int axis) { return (point << 2) | uint64_t(axis); }
inline uint64_t id_point(uint64_t point) { return (point << 2) | 3u; }
inline uint64_t id_cell_centre(uint64_t cell) { return (uint64_t(1) << 63) | cell; }

struct CellTopology {
  Big<std::pair<uint64_t, uint64_t>> cells;  // (cell index, partition hash), sorted by cell
  size_t unplaced_triangles = 0;                     // triangles that fit in no single cell
};
CellTopology cell_topology(const std::array<uint32_t, 3>& dims, const Big<uint64_t>& triangle_ids);
// Cells (by index) whose partitions differ, or that hold triangles in only one of the two.
size_t count_cell_differences(const CellTopology& a, const CellTopology& b, std::vector<uint64_t>* cells = nullptr);

}  // namespace isc::convert::detail

#endif

// The CGAL side of the resample path, behind a CGAL-free interface (all
// CGAL code is in cgal_mesh.cpp, the one heavy translation unit).
#ifndef ISC_CONVERT_RESAMPLE_CGAL_MESH_H
#define ISC_CONVERT_RESAMPLE_CGAL_MESH_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "isc/isc.h"

namespace isc::convert::detail {

struct GridSpec {
  std::array<uint32_t, 3> dims{};
  std::array<double, 3> origin{}, spacing{};
};

struct SampleStats {
  size_t points = 0;                // grid points
  size_t distance_evaluations = 0;  // point-triangle distances computed (grid points near each triangle)
  size_t side_queries = 0;          // points close enough to the surface to need an inside test
  double band = 0;                  // |v| is clamped to this (world units)
};

// A closed, 2-manifold triangle mesh (a CGAL Surface_mesh) that can sample
// its signed distance on a grid and measure its distance to another mesh.
// Construction checks the input and throws isc::Error (ErrorCode::VolumeData)
// saying what is wrong: no triangles, boundary edges (not closed), edges of
// more than two triangles, non-manifold vertices, or no consistent
// orientation (then the triangles are reoriented, with a notice). Before
// checking, with notices: vertices at identical positions are merged,
// triangles with a repeated vertex dropped, coincident triangles of opposite
// orientation removed in pairs and duplicated triangles removed. Inside and
// outside come from ray parity (CGAL Side_of_triangle_mesh), so a mesh
// oriented inwards works too; a self-intersecting mesh gives unreliable signs.
class ClosedMesh {
 public:
  ClosedMesh(const Mesh& mesh, const std::string& source, std::vector<std::string>* notices);
  ~ClosedMesh();
  ClosedMesh(const ClosedMesh&) = delete;
  ClosedMesh& operator=(const ClosedMesh&) = delete;

  std::array<double, 3> lo() const;  // bounding box
  std::array<double, 3> hi() const;
  size_t vertex_count() const;
  size_t triangle_count() const;
  // Largest bounding-box side of each connected component.
  const std::vector<double>& component_extents() const;

  // Narrow-band negated signed distance at the grid points, as f32 in host
  // byte order: out[4 * (i + nx*(j + ny*k))] holds v = -signed distance of
  // point (i, j, k), positive inside the mesh, negative outside, so that the
  // isc inside (v >= 0, §8.1) is the mesh's interior. |v| is exact up to
  // band = 1.5 * max spacing and clamped to band beyond: the encoded surface
  // depends only on the signs and on the values at the ends of crossed
  // edges (§8.1, §8.2), which lie within one spacing of the surface.
  // `out` has 4 * dims[0]*dims[1]*dims[2] bytes.
  void sample_negated_signed_distance(const GridSpec& grid, uint8_t* out, SampleStats* stats) const;

  // Approximate symmetric Hausdorff distance to `other` (CGAL PMP, random
  // uniform sampling of both surfaces, fixed seed, both directions).
  double hausdorff_to(const Mesh& other) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace isc::convert::detail

#endif

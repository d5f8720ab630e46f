// Meshes -> .isc: transcode (a marching-cubes mesh whose vertices lie on grid
// edges is re-coded exactly) or resample (any closed oriented mesh: signed
// distance on a grid, zero level set encoded). `to_isc` chooses automatically.
#ifndef ISC_CONVERT_MESH_TO_ISC_H
#define ISC_CONVERT_MESH_TO_ISC_H

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "isc/convert/mesh_import.h"

namespace isc::convert {

struct GridHint {  // --grid-origin / --grid-spacing / --grid-dims; unset fields are inferred
  std::optional<std::array<double, 3>> origin, spacing;
  std::optional<std::array<uint32_t, 3>> dims;
};

enum class Method { Auto, Transcode, Resample };

struct ToIscOptions {
  Method method = Method::Auto;
  GridHint grid;
  int tbits = isc::kDefaultTbits;
  // Resample only: grid resolution along the longest bounding-box side, or voxel size.
  std::optional<uint32_t> resolution;
  std::optional<double> voxel_size;
  bool reorient = false;  // re-derive orientation before converting (issue 4)
};

struct ToIscReport {
  Method method = Method::Auto;      // the path actually taken
  std::string why;                   // why that path (e.g. "vertices lie on grid edges")
  // Transcode
  std::array<double, 3> origin{}, spacing{};
  std::array<uint32_t, 3> dims{};
  size_t input_vertices = 0, crossed_edges = 0, guessed_edges = 0, merged_vertices = 0;
  size_t topology_differences = 0;   // cells whose decoded topology differs from the input's
  double max_vertex_error = 0;       // world units, decoded vs input
  double quantization_bound = 0;     // world units: 2^-(m+1) * max spacing
  // Resample
  double hausdorff = 0;              // world units, input vs decoded (CGAL)
  std::vector<std::string> notices;
};

isc::File to_isc(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report);

}  // namespace isc::convert

#endif

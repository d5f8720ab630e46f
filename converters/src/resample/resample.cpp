// Resample: closed mesh -> signed distance grid -> .isc surface at 0.
#include "resample/resample.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "resample/cgal_mesh.h"

namespace isc::convert::detail {
namespace {

[[noreturn]] void bad_option(const std::string& what) { throw Error(ErrorCode::InvalidArgument, "resample: " + what); }

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

GridSpec choose_grid(const ToIscOptions& o, const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  GridSpec g;
  double extent_max = 0;
  for (int a = 0; a < 3; ++a) extent_max = std::max(extent_max, hi[size_t(a)] - lo[size_t(a)]);
  if (o.grid.spacing) {
    for (double s : *o.grid.spacing)
      if (!std::isfinite(s) || !(s > 0)) bad_option("grid spacing must be finite and positive");
    if (o.resolution || o.voxel_size) bad_option("give a grid spacing, a voxel size or a resolution, not several");
    g.spacing = *o.grid.spacing;
  } else {
    if (o.resolution && o.voxel_size) bad_option("give either a resolution or a voxel size, not both");
    double h;
    if (o.voxel_size) {
      h = *o.voxel_size;
      if (!std::isfinite(h) || !(h > 0)) bad_option("voxel size must be finite and positive");
    } else {
      const uint32_t n = o.resolution.value_or(kDefaultResolution);
      if (n < 1 || n > 32768 - 2 * kResamplePadding - 1) {
        bad_option("resolution " + std::to_string(n) + " is outside 1.." + std::to_string(32768 - 2 * kResamplePadding - 1));
      }
      if (!(extent_max > 0)) bad_option("the mesh has an empty bounding box; give a voxel size");
      h = extent_max / n;
    }
    g.spacing = {h, h, h};
  }
  for (int a = 0; a < 3; ++a) {
    const size_t i = size_t(a);
    if (o.grid.dims) {
      g.dims[i] = (*o.grid.dims)[i];
    } else {
      const double cells = std::ceil((hi[i] - lo[i]) / g.spacing[i] * (1 - 1e-12));
      const double n = cells + 1 + 2 * kResamplePadding;
      if (!(n <= 32768)) {
        bad_option("the grid would have " + fmt(n) + " points along axis " + std::to_string(a) +
                   " (limit 32768, §9); use a lower resolution or a larger voxel size");
      }
      g.dims[i] = uint32_t(n);
    }
    if (g.dims[i] < 2 || g.dims[i] > 32768) bad_option("grid dims must be 2..32768 (§9)");
    if (o.grid.origin) {
      g.origin[i] = (*o.grid.origin)[i];
      if (!std::isfinite(g.origin[i])) bad_option("grid origin must be finite");
    } else {
      g.origin[i] = 0.5 * (lo[i] + hi[i]) - 0.5 * double(g.dims[i] - 1) * g.spacing[i];
    }
  }
  const uint64_t slice = uint64_t(g.dims[0]) * g.dims[1];
  const uint64_t total = slice * g.dims[2];
  if (slice > (uint64_t(1) << 25) || total > kMaxResamplePoints) {
    bad_option("the grid " + std::to_string(g.dims[0]) + " x " + std::to_string(g.dims[1]) + " x " +
               std::to_string(g.dims[2]) + " is too large (at most 2^25 points per slice, §9, and 2^30 in all); "
               "use a lower resolution or a larger voxel size");
  }
  return g;
}

// True when a point of the grid's outer layer is inside: the surface is cut
// open there (only possible with a grid given by the caller).
bool boundary_inside(const GridSpec& g, const std::vector<uint8_t>& f32) {
  const size_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  for (size_t k = 0; k < nz; ++k)
    for (size_t j = 0; j < ny; ++j) {
      const bool face = k == 0 || k == nz - 1 || j == 0 || j == ny - 1;
      for (size_t i = 0; i < nx; i += (face || i == nx - 1) ? 1 : nx - 1) {
        float v;
        std::memcpy(&v, &f32[4 * (i + nx * (j + ny * k))], 4);
        if (v >= 0) return true;
      }
    }
  return false;
}

}  // namespace

isc::File resample(const ImportedMesh& in, const ToIscOptions& o, ToIscReport* r) {
  if (o.tbits < 1 || o.tbits > 16) bad_option("tbits " + std::to_string(o.tbits) + " is outside 1..16 (§6)");
  const ClosedMesh mesh(in.mesh, in.source, &r->notices);
  const GridSpec g = choose_grid(o, mesh.lo(), mesh.hi());

  Volume vol;
  vol.dims = g.dims;
  vol.type = VoxelType::F32;
  vol.data.resize(size_t(g.dims[0]) * g.dims[1] * g.dims[2] * sizeof(float));
  SampleStats stats;
  mesh.sample_negated_signed_distance(g, vol.data.data(), &stats);
  if ((o.grid.origin || o.grid.dims) && boundary_inside(g, vol.data)) {
    r->notices.push_back("the grid does not enclose the mesh: the surface is cut open at the grid boundary");
  }
  vol.affine = Affine::scale(g.spacing[0], g.spacing[1], g.spacing[2]);
  for (int a = 0; a < 3; ++a) vol.affine.m[size_t(a)][3] = g.origin[size_t(a)];
  vol.source = in.source;
  vol.format = "mesh";

  EncodeOptions eo;
  eo.isovalues = {0.0};
  eo.tbits = o.tbits;
  isc::File file = isc::encode(vol, eo);
  const Mesh decoded = isc::decode(file, 0);

  r->method = Method::Resample;
  r->origin = g.origin;
  r->spacing = g.spacing;
  r->dims = g.dims;
  r->input_vertices = in.mesh.vertex_count();
  const double hmax = std::max({g.spacing[0], g.spacing[1], g.spacing[2]});
  r->quantization_bound = std::ldexp(1.0, -(o.tbits + 1)) * hmax;
  r->notices.push_back("sampled the signed distance at " + std::to_string(stats.points) + " grid points (exact within " +
                       fmt(stats.band) + " = 1.5 voxels of the surface, clamped beyond; " +
                       std::to_string(stats.distance_evaluations) + " point-triangle distances, " +
                       std::to_string(stats.side_queries) + " inside tests)");
  size_t small = 0;
  for (double e : mesh.component_extents()) small += e < hmax;
  if (small > 0) {
    r->notices.push_back(std::to_string(small) + " of the mesh's " + std::to_string(mesh.component_extents().size()) +
                         " connected components are smaller than a voxel and may vanish; the Hausdorff distance "
                         "then includes their distance to the nearest surface that remains");
  }
  if (decoded.triangle_count() == 0) {
    r->hausdorff = std::numeric_limits<double>::infinity();
    r->notices.push_back("the surface vanished at this resolution: the mesh is thinner than a voxel everywhere");
  } else {
    r->hausdorff = mesh.hausdorff_to(decoded);
  }
  return file;
}

}  // namespace isc::convert::detail

// Uses the installed headers and library: encodes a 3 x 3 x 3 volume with one
// inside voxel, round-trips the file through write_buffer / read_buffer,
// decodes it and writes the mesh. Exit status 0 when everything agrees.
#include <cstdio>
#include <vector>

#include <isc/isc.h>
#include <isc/mesh_io.h>

int main() {
  try {
    isc::Volume volume;
    volume.dims = {3, 3, 3};
    volume.type = isc::VoxelType::U8;
    volume.data.assign(27, 0);
    volume.data[13] = 200;  // the centre (1, 1, 1)

    isc::EncodeOptions options;
    options.isovalues = {100};
    const isc::File file = isc::encode(volume, options);
    const std::vector<uint8_t> bytes = isc::write_buffer(file);
    const isc::File back = isc::read_buffer(bytes.data(), bytes.size(), "consumer");
    if (back.surfaces.size() != 1) {
      std::fprintf(stderr, "expected 1 surface, got %zu\n", back.surfaces.size());
      return 1;
    }
    const isc::Mesh mesh = isc::decode(back, 0);
    // Six crossed edges around the centre, one triangle in each of the 8 cells: an octahedron.
    std::printf("libisc %s: %zu bytes, %zu vertices, %zu triangles\n", isc::kLibraryVersion, bytes.size(),
                mesh.vertex_count(), mesh.triangle_count());
    if (mesh.vertex_count() != 6 || mesh.triangle_count() != 8 || back.surfaces[0].triangle_count != 8) {
      std::fprintf(stderr, "expected an octahedron (6 vertices, 8 triangles)\n");
      return 1;
    }
    isc::MeshWriteOptions w;
    w.overwrite = true;
    isc::write_mesh("octahedron.obj", {{"iso_100", &mesh}}, w);
    return 0;
  } catch (const isc::Error& e) {
    std::fprintf(stderr, "isc error (%s): %s\n", isc::error_code_name(e.code()), e.what());
    return 1;
  }
}

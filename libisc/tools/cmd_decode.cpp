// isc decode: .isc -> OBJ / PLY / OFF (and through the converters glTF, VRML, STL, VTK)
#include <sys/stat.h>

#include <cstdio>
#include <set>

#include "cli_common.h"
#include "isc/isc.h"
#include "isc/mesh_io.h"
#ifdef ISC_HAVE_CONVERT
#include "isc/convert/mesh_export.h"  // .glb .gltf .wrl (and .obj) through the converters
#endif

namespace isc::cli {

int run_decode(const DecodeArgs& a) {
  bool via_convert = false;
#ifdef ISC_HAVE_CONVERT
  via_convert = !mesh_format_from_path(a.output, nullptr) && convert::export_format_from_path(a.output, nullptr);
#endif
  if (!via_convert && !mesh_format_from_path(a.output, nullptr)) {
    std::string supported = supported_mesh_extensions();
#ifdef ISC_HAVE_CONVERT
    supported += ", .glb, .gltf, .wrl, .stl, .vtk";
#endif
    usage_error(a.output + ": unsupported mesh format; supported: " + supported);
  }
  if (!a.force) {
    struct stat st;
    if (::lstat(a.output.c_str(), &st) == 0) {
      throw CliError(kExitOutput, a.output + ": output exists; use --force to overwrite");
    }
  }

  Progress progress(a.quiet);
  progress.show("reading " + a.input + " ...");
  const File file = input_step(a.input, [&] { return read_file(a.input); });
  const size_t count = file.surfaces.size();

  std::vector<size_t> indices;
  if (a.surface >= 0) {
    if (static_cast<size_t>(a.surface) >= count) {
      const std::string has = count == 0   ? std::string("no surfaces")
                              : count == 1 ? std::string("1 surface (index 0)")
                                           : format("%zu surfaces (indices 0..%zu)", count, count - 1);
      usage_error(format("--surface %d: %s has %s", a.surface, a.input.c_str(), has.c_str()));
    }
    indices.push_back(static_cast<size_t>(a.surface));
  } else {
    for (size_t i = 0; i < count; ++i) indices.push_back(i);
  }

  progress.show(indices.size() == 1 ? std::string("decoding ...") : format("decoding %zu surfaces ...", indices.size()));
  std::vector<Mesh> meshes = input_step(a.input, [&] { return decode_surfaces(file, indices); });
  std::vector<NamedMesh> named(indices.size());
  std::set<std::string> used;
  for (size_t k = 0; k < indices.size(); ++k) {
    const size_t i = indices[k];
    std::string name = "iso_" + shortest(file.surfaces[i].isovalue);
    if (!used.insert(name).second) {
      name += "_" + std::to_string(i);  // two surfaces at the same isovalue
      used.insert(name);
    }
    named[k].name = name;
    named[k].mesh = &meshes[k];
  }

  progress.show("writing " + a.output + " ...");
  output_step(a.output, [&] {
#ifdef ISC_HAVE_CONVERT
    if (via_convert) {
      convert::ExportOptions o;
      o.overwrite = a.force;
      for (size_t i : indices) o.isovalues.push_back(file.surfaces[i].isovalue);  // the nesting (materials)
      convert::export_meshes(named, a.output, o);
      return;
    }
#endif
    MeshWriteOptions w;
    w.overwrite = a.force;
    write_mesh(a.output, named, w);
  });
  progress.clear();

  if (!a.quiet) {
    uint64_t vertices = 0, triangles = 0;
    for (const Mesh& m : meshes) {
      vertices += m.vertex_count();
      triangles += m.triangle_count();
    }
    std::printf("%s: %zu object%s, %llu vertices, %llu triangles\n", a.output.c_str(), named.size(),
                named.size() == 1 ? "" : "s", static_cast<unsigned long long>(vertices),
                static_cast<unsigned long long>(triangles));
    for (size_t k = 0; k < named.size(); ++k) {
      // §11: one vertex per crossed edge.
      std::printf("  %s (surface %zu): %zu vertices, %zu triangles\n", named[k].name.c_str(), indices[k],
                  meshes[k].vertex_count(), meshes[k].triangle_count());
    }
  }
  return kExitOk;
}

}  // namespace isc::cli

// The named converter commands and `isc convert`, which picks one of them
// by the file extensions: one table, so the named commands and `isc convert`
// cannot drift apart.
#include <cstdio>
#include <string>
#include <vector>

#include "tool_drivers.h"
#include "util/path.h"

namespace isc::convert::tool {

ToolSpec isc2gltf_spec() {
  return {"isc2gltf", "isc2gltf: write the isosurfaces of an .isc file as glTF 2.0 (one mesh and node per surface)",
          {ExportFormat::Glb, ExportFormat::Gltf}, "Output .glb (binary) or .gltf (JSON with NAME.bin, or --embed)",
          /*embed_option=*/true, /*opacity_option=*/true, /*up_option=*/true};
}
ToolSpec isc2obj_spec() {
  return {"isc2obj", "isc2obj: write the isosurfaces of an .isc file as Wavefront OBJ", {ExportFormat::Obj},
          "Output .obj", /*embed_option=*/false};
}
ToolSpec isc2vrml_spec() {
  return {"isc2vrml", "isc2vrml: write the isosurfaces of an .isc file as VRML97", {ExportFormat::Vrml},
          "Output .wrl", /*embed_option=*/false, /*opacity_option=*/true, /*up_option=*/false};
}
ToolSpec isc2stl_spec() {
  return {"isc2stl", "isc2stl: write the isosurfaces of an .isc file as binary STL (3D printing)", {ExportFormat::Stl},
          "Output .stl", /*embed_option=*/false, /*opacity_option=*/false, /*up_option=*/false};
}
ToolSpec isc2vtk_spec() {
  return {"isc2vtk", "isc2vtk: write the isosurfaces of an .isc file as VTK legacy polydata (3D Slicer, ParaView)",
          {ExportFormat::Vtk}, "Output .vtk", /*embed_option=*/false, /*opacity_option=*/false, /*up_option=*/false};
}
ImportToolSpec obj2isc_spec() {
  return {"obj2isc", "obj2isc: convert a Wavefront OBJ mesh into an .isc file", {".obj"}, "Input .obj file"};
}
ImportToolSpec gltf2isc_spec() {
  return {"gltf2isc", "gltf2isc: convert the meshes of a glTF 2.0 scene into an .isc file", {".gltf", ".glb"},
          "Input .gltf or .glb file"};
}
ImportToolSpec vrml2isc_spec() {
  return {"vrml2isc", "vrml2isc: convert the IndexedFaceSets of a VRML97 world into an .isc file", {".wrl", ".vrml"},
          "Input .wrl or .vrml file"};
}
ImportToolSpec stl2isc_spec() {
  return {"stl2isc", "stl2isc: convert an STL mesh (binary or ASCII) into an .isc file", {".stl"},
          "Input .stl file"};
}

ImportToolSpec vtk2isc_spec() {
  return {"vtk2isc", "vtk2isc: convert a VTK legacy mesh (POLYDATA or UNSTRUCTURED_GRID, ASCII or BINARY) into an .isc file",
          {".vtk"}, "Input .vtk file"};
}

ImportToolSpec ply2isc_spec() {
  return {"ply2isc", "ply2isc: convert a PLY mesh (ASCII or binary) into an .isc file", {".ply"}, "Input .ply file"};
}

int run_convert(int argc, char** argv) {
  // IN and OUT are the first two arguments with a mesh or .isc extension, so
  // that options may come first (their values, numbers and words, have none).
  auto ext = [](const std::string& p) { return isc::detail::lower_extension(p); };
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    const std::string e = ext(argv[i]);
    const bool file =
        e == ".isc" || e == ".glb" || e == ".gltf" || e == ".obj" || e == ".wrl" || e == ".vrml" || e == ".stl" ||
                      e == ".vtk" || e == ".ply";
    if (argv[i][0] != '-' && file) pos.push_back(argv[i]);
  }
  if (pos.size() >= 2) {
    const std::string in = ext(pos[0]), out = ext(pos[1]);
    if (in == ".isc") {
      if (out == ".glb" || out == ".gltf") return run_export_tool(argc, argv, isc2gltf_spec());
      if (out == ".obj") return run_export_tool(argc, argv, isc2obj_spec());
      if (out == ".wrl") return run_export_tool(argc, argv, isc2vrml_spec());
      if (out == ".stl") return run_export_tool(argc, argv, isc2stl_spec());
      if (out == ".vtk") return run_export_tool(argc, argv, isc2vtk_spec());
    } else if (out == ".isc") {
      if (in == ".obj") return run_import_tool(argc, argv, obj2isc_spec());
      if (in == ".gltf" || in == ".glb") return run_import_tool(argc, argv, gltf2isc_spec());
      if (in == ".wrl" || in == ".vrml") return run_import_tool(argc, argv, vrml2isc_spec());
      if (in == ".stl") return run_import_tool(argc, argv, stl2isc_spec());
      if (in == ".vtk") return run_import_tool(argc, argv, vtk2isc_spec());
      if (in == ".ply") return run_import_tool(argc, argv, ply2isc_spec());
    }
  }
  std::fprintf(stderr,
               "isc convert: error: need IN OUT with one side .isc and the other .glb, .gltf, .obj, .wrl/.vrml, .stl,\n"
               "  .vtk (a VTK volume is encoded with isc encode) or (input only; isc decode writes it) .ply\n"
               "  isc convert IN.isc OUT.glb|.gltf|.obj|.wrl|.stl|.vtk [--normals] [--scale S] [--surface N] [--opacity A]\n"
               "      [--z-up] [--force]\n"
               "  isc convert IN.obj|.gltf|.glb|.wrl|.stl|.vtk|.ply OUT.isc [--method auto|transcode|resample] [--tbits M] [--reorient]\n"
               "      [--force]\n");
  return kExitUsage;
}

}  // namespace isc::convert::tool

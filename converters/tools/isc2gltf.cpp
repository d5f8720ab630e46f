// isc2gltf: .isc -> glTF 2.0 (.glb, or .gltf with NAME.bin or an embedded buffer).
#include "export_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_export_tool(
      argc, argv,
      {"isc2gltf", "isc2gltf: write the isosurfaces of an .isc file as glTF 2.0 (one mesh and node per surface)",
       {ExportFormat::Glb, ExportFormat::Gltf}, "Output .glb (binary) or .gltf (JSON with NAME.bin, or --embed)",
       /*embed_option=*/true});
}

// gltf2isc: glTF 2.0 / GLB mesh -> .isc (transcode or resample).
#include "import_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_import_tool(argc, argv,
                               {"gltf2isc", "gltf2isc: convert the meshes of a glTF 2.0 scene into an .isc file",
                                {".gltf", ".glb"}, "Input .gltf or .glb file"});
}

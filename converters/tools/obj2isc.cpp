// obj2isc: Wavefront OBJ mesh -> .isc (transcode or resample).
#include "import_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_import_tool(argc, argv,
                               {"obj2isc", "obj2isc: convert a Wavefront OBJ mesh into an .isc file", {".obj"},
                                "Input .obj file"});
}

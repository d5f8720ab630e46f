// vrml2isc: VRML97 mesh -> .isc (transcode or resample).
#include "import_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_import_tool(argc, argv,
                               {"vrml2isc", "vrml2isc: convert the IndexedFaceSets of a VRML97 world into an .isc file",
                                {".wrl", ".vrml"}, "Input .wrl or .vrml file"});
}

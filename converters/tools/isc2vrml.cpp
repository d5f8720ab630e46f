// isc2vrml: .isc -> VRML97 (one Shape per surface).
#include "export_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_export_tool(argc, argv,
                               {"isc2vrml", "isc2vrml: write the isosurfaces of an .isc file as VRML97",
                                {ExportFormat::Vrml}, "Output .wrl", /*embed_option=*/false});
}

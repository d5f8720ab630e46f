// isc2obj: .isc -> Wavefront OBJ (one object per surface).
#include "export_tool.h"

int main(int argc, char** argv) {
  using namespace isc::convert;
  return tool::run_export_tool(argc, argv,
                               {"isc2obj", "isc2obj: write the isosurfaces of an .isc file as Wavefront OBJ",
                                {ExportFormat::Obj}, "Output .obj", /*embed_option=*/false});
}

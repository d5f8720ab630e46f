// isc2vtk: thin entry point; the driver is export_tool.cpp, the spec tool_specs.cpp.
#include "tool_drivers.h"

int main(int argc, char** argv) { return isc::convert::tool::run_export_tool(argc, argv, isc::convert::tool::isc2vtk_spec()); }

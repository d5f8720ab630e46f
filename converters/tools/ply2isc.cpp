// ply2isc: thin entry point; the driver is import_tool.cpp, the spec tool_specs.cpp.
#include "tool_drivers.h"

int main(int argc, char** argv) { return isc::convert::tool::run_import_tool(argc, argv, isc::convert::tool::ply2isc_spec()); }

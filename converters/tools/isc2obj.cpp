// isc2obj: thin entry point; the driver is export_tool.h, the spec tool_specs.h.
#include "tool_specs.h"

int main(int argc, char** argv) { return isc::convert::tool::run_export_tool(argc, argv, isc::convert::tool::isc2obj_spec()); }

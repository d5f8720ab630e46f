// vrml2isc: thin entry point; the driver is import_tool.h, the spec tool_specs.h.
#include "tool_specs.h"

int main(int argc, char** argv) { return isc::convert::tool::run_import_tool(argc, argv, isc::convert::tool::vrml2isc_spec()); }

// The command-line drivers of the six converter commands (isc2gltf, isc2obj,
// isc2vrml, obj2isc, gltf2isc, vrml2isc) and of `isc convert`. Each command's
// converters/tools/NAME.cpp is one line calling its driver with its spec.
//
// The drivers are compiled once, into the static library isc_convert_tools
// (export_tool.cpp, import_tool.cpp, tool_specs.cpp), not in every command:
// CLI11 is header-only, and each translation unit that parses a command line
// with it compiles its parser again (about 20 s under the CI's sanitizers).
#ifndef ISC_CONVERT_TOOLS_TOOL_DRIVERS_H
#define ISC_CONVERT_TOOLS_TOOL_DRIVERS_H

#include <string>
#include <vector>

#include "isc/convert/mesh_export.h"

namespace isc::convert::tool {

// Exit codes, as the isc tool's: 0 ok, 1 usage (bad argument, wrong
// extension), 2 input (cannot be read, decoded or converted), 3 output
// (exists without --force, cannot be written), 4 internal (a bug, out of memory).
enum ExitCode : int { kExitOk = 0, kExitUsage = 1, kExitInput = 2, kExitOutput = 3, kExitInternal = 4 };

// isc2gltf, isc2obj, isc2vrml (export_tool.cpp).
struct ToolSpec {
  const char* name;                   // "isc2gltf"
  const char* description;            // one line for --help
  std::vector<ExportFormat> formats;  // the output formats this tool writes
  const char* output_help;            // help text of OUT
  bool embed_option = false;          // offers --embed (.gltf)
  bool opacity_option = false;        // offers --opacity (glTF, VRML: materials)
  bool up_option = false;             // offers --z-up (glTF)
};

// obj2isc, gltf2isc, vrml2isc (import_tool.cpp).
struct ImportToolSpec {
  const char* name;                     // "obj2isc"
  const char* description;              // one line for --help
  std::vector<std::string> extensions;  // accepted input extensions, lower case: {".obj"}
  const char* input_help;               // help text of IN
};

int run_export_tool(int argc, char** argv, const ToolSpec& spec);
int run_import_tool(int argc, char** argv, const ImportToolSpec& spec);

// The six commands' specs: one table (tool_specs.cpp), so the named commands
// and `isc convert` cannot drift apart.
ToolSpec isc2gltf_spec();
ToolSpec isc2obj_spec();
ToolSpec isc2vrml_spec();
ToolSpec isc2stl_spec();
ToolSpec isc2vtk_spec();
ImportToolSpec obj2isc_spec();
ImportToolSpec gltf2isc_spec();
ImportToolSpec vrml2isc_spec();
ImportToolSpec stl2isc_spec();
ImportToolSpec vtk2isc_spec();
ImportToolSpec ply2isc_spec();

// `isc convert IN OUT [options]`: argv[0] is "convert". .isc input -> the
// exporter of OUT's extension; mesh input -> the importer of IN's extension.
int run_convert(int argc, char** argv);

}  // namespace isc::convert::tool

#endif  // ISC_CONVERT_TOOLS_TOOL_DRIVERS_H

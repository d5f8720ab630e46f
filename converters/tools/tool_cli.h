// What the export and import drivers (export_tool.cpp, import_tool.cpp) share
// about their command lines: the app's failure message and --version, the
// error line, and a message that names its file once.
#ifndef ISC_CONVERT_TOOLS_TOOL_CLI_H
#define ISC_CONVERT_TOOLS_TOOL_CLI_H

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "isc/isc.h"

namespace isc::convert::tool {

// "TOOL: error: WHAT" and a pointer to --help for parse errors; --version.
inline void set_up_app(CLI::App& app, const std::string& tool) {
  app.failure_message([tool](const CLI::App*, const CLI::Error& e) {
    return tool + ": error: " + e.what() + "\nRun '" + tool + " --help' for more information.\n";
  });
  app.set_version_flag("--version", tool + " (libisc " + isc::kLibraryVersion + ")");
}

// "TOOL: error: MESSAGE" on stderr, after what stdout holds.
inline void print_tool_error(const char* tool, const std::string& message) {
  std::fflush(stdout);
  std::fprintf(stderr, "%s: error: %s\n", tool, message.c_str());
}

// The message, preceded by "PATH: " unless it names the path already.
inline std::string naming(const std::string& path, const std::string& message) {
  return message.find(path) == std::string::npos ? path + ": " + message : message;
}

}  // namespace isc::convert::tool

#endif  // ISC_CONVERT_TOOLS_TOOL_CLI_H

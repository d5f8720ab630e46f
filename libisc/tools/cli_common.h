// Shared pieces of the `isc` command line tool: exit codes, error mapping,
// progress and formatting helpers. The tool is a thin layer over the public
// API (isc/isc.h, isc/mesh_io.h); it holds no codec logic.
#ifndef ISC_TOOLS_CLI_COMMON_H
#define ISC_TOOLS_CLI_COMMON_H

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "isc/error.h"

namespace isc::cli {

// Documented in README.md ("Exit codes").
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,     // command line parse error or argument out of range
  kExitInput = 2,     // an input could not be read, decoded or validated
  kExitOutput = 3,    // an output exists (without --force) or cannot be written
  kExitInternal = 4,  // anything else (a bug, out of memory)
  kExitCheck = 5,     // isc validate: the file is valid but a topology check of a decoded mesh failed
};

// Thrown by the commands; main() prints "isc: error: <message>" and exits
// with `exit_code`.
class CliError : public std::runtime_error {
 public:
  CliError(int exit_code, const std::string& message) : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

[[noreturn]] void usage_error(const std::string& message);

// Run `f`, turning an isc::Error into a CliError: InvalidArgument is a usage
// error, anything else an input error. The message gets "<path>: " in front
// when it does not name the input already.
template <class F>
auto input_step(const std::string& path, F&& f) -> decltype(f());
// Same for writing `path`: InvalidArgument -> usage, anything else -> output.
template <class F>
auto output_step(const std::string& path, F&& f) -> decltype(f());

std::string with_path(const std::string& path, const std::string& message);
int exit_code_for(const isc::Error& e, int phase_code);

// A one-line status on stderr, shown only when stderr is a terminal and
// --quiet is not given; cleared when done or destroyed (so an error message
// starts on a clean line).
class Progress {
 public:
  explicit Progress(bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void show(const std::string& message);
  void clear();

 private:
  bool enabled_ = false;
  bool shown_ = false;
};

// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
// Shortest decimal text that reads back as the same double: 30, 0.5, 1e+20.
std::string shortest(double v);
// "-" when the count is zero.
std::string bits_per_vertex_text(uint64_t bytes, uint64_t vertices, int decimals = 2);
// The last component of a path.
std::string basename_of(const std::string& path);
// Valid UTF-8 with control characters replaced by '?' (for metadata values
// and for echoing untrusted text to a terminal).
std::string sanitize_text(const std::string& s);
// File size in bytes, or -1.
int64_t file_size(const std::string& path);

// ---- template definitions ---------------------------------------------------
template <class F>
auto input_step(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const isc::Error& e) {
    throw CliError(exit_code_for(e, kExitInput), with_path(path, e.what()));
  }
}

template <class F>
auto output_step(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const isc::Error& e) {
    throw CliError(exit_code_for(e, kExitOutput), with_path(path, e.what()));
  }
}

// The subcommands (cmd_*.cpp).
struct EncodeArgs {
  std::string input, output;
  std::vector<double> isovalues;
  int tbits = 8;
  std::string codec = "context";  // isc::kDefaultCodec
  bool close = false;
  bool no_voxel_values = false;
  bool physical = false;   // --iso in physical units: (v - scale_inter) / scale_slope stored
  std::string series;      // DICOM SeriesInstanceUID
  std::string array;       // --array: VTK point array by name, cube orbital by number
  std::vector<uint32_t> raw_dims;
  std::string raw_type;
  std::vector<double> raw_spacing;
  std::string raw_endian = "little";
  uint64_t raw_offset = 0;
  bool force = false, quiet = false;
};
int run_encode(const EncodeArgs& args);

struct DecodeArgs {
  std::string input, output;
  int surface = -1;  // -1: all
  bool force = false, quiet = false;
};
int run_decode(const DecodeArgs& args);

struct InfoArgs {
  std::string input;
  bool json = false;
};
int run_info(const InfoArgs& args);

struct ValidateArgs {
  std::vector<std::string> inputs;  // one or more .isc files, each checked on its own
  bool json = false, topology = false, quiet = false;
  int surface = -1;  // -1: all
};
int run_validate(const ValidateArgs& args);

}  // namespace isc::cli

#endif  // ISC_TOOLS_CLI_COMMON_H

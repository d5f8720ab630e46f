// The command line of isc2gltf, isc2obj and isc2vrml: one driver, three thin
// entry points (each converters/tools/NAME.cpp calls run_export_tool). The
// work is isc::convert::export_file; this file only parses arguments, maps
// errors to exit codes and prints the summary.
//
//   NAME IN.isc OUT.EXT [--normals] [--scale S] [--surface N] [--embed] [--opacity A] [--z-up]
//        [--force] [--quiet]
//
// Errors are printed as "NAME: error: MESSAGE". Exit codes (as the isc tool):
// 0 ok, 1 usage (bad argument, wrong extension), 2 input (IN cannot be read
// or decoded), 3 output (exists without --force, cannot be written),
// 4 internal (a bug, out of memory).
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "isc/convert/mesh_export.h"
#include "isc/isc.h"
#include "tool_cli.h"
#include "tool_drivers.h"

namespace isc::convert::tool {

int run_export_tool(int argc, char** argv, const ToolSpec& spec) {
  const std::string tool = spec.name;
  auto print_error = [&](const std::string& message) { print_tool_error(spec.name, message); };

  CLI::App app{spec.description, tool};
  set_up_app(app, tool);
  app.footer(
      "Exit codes: 0 ok, 1 usage error, 2 input error, 3 output error (exists without --force,\n"
      "cannot write), 4 internal error. Errors are printed as '" + tool + ": error: MESSAGE'.");

  std::string input, output;
  ExportOptions options;
  int64_t surface = -1;
  bool quiet = false;
  app.add_option("input", input, "Input .isc file")->required();
  app.add_option("output", output, spec.output_help)->required();
  app.add_flag("--normals", options.normals, "Write area-weighted unit vertex normals");
  app.add_option("--scale", options.scale, "Multiply world coordinates by S (e.g. 0.001: mm to m)")
      ->type_name("S")
      ->capture_default_str();
  app.add_option("--surface", surface, "Export only surface N (0-based, as listed by isc info)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("N");
  if (spec.embed_option) {
    app.add_flag("--embed", options.embed_buffer, ".gltf: embed the buffer as a data URI instead of NAME.bin");
  }
  if (spec.opacity_option) {
    app.add_option("--opacity", options.opacity,
                   "Opacity of the surfaces around the innermost one (the highest isovalue), 0 < A <= 1; "
                   "1: all opaque")
        ->type_name("A")
        ->capture_default_str();
  }
  if (spec.up_option) {
    app.add_flag("--z-up", options.z_up,
                 "The world's +z is up (NIfTI, DICOM, NRRD): a root node turns it into glTF's +Y");
  }
  app.add_flag("-f,--force", options.overwrite, "Overwrite existing outputs");
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // help and version to stdout, errors to stderr
    return rc == 0 ? kExitOk : kExitUsage;
  }

  try {
    ExportFormat format;
    bool allowed = export_format_from_path(output, &format);
    if (allowed) {
      allowed = false;
      for (ExportFormat f : spec.formats) allowed = allowed || f == format;
    }
    if (!allowed) {
      std::string exts;
      for (ExportFormat f : spec.formats) exts += std::string(exts.empty() ? "" : " or ") + "." + export_format_name(f);
      print_error(output + ": " + tool + " writes " + exts + " files");
      return kExitUsage;
    }
    if (!std::isfinite(options.scale) || !(options.scale > 0)) {
      char text[64];
      std::snprintf(text, sizeof text, "%g", options.scale);
      print_error(std::string("--scale ") + text + ": must be a finite number greater than 0");
      return kExitUsage;
    }
    if (options.embed_buffer && format != ExportFormat::Gltf) {
      print_error("--embed applies to .gltf only (a .glb holds its buffer anyway)");
      return kExitUsage;
    }
    if (surface >= 0) options.surface = static_cast<size_t>(surface);
    if (!options.overwrite) {  // fail before reading and decoding
      for (const std::string& path : export_output_paths(output, options)) {
        struct stat st;
        if (::lstat(path.c_str(), &st) == 0) {
          print_error(path + ": output exists; use --force to overwrite");
          return kExitOutput;
        }
      }
    }

    File file;
    try {
      file = read_file(input);
    } catch (const Error& e) {
      const std::string msg = e.what();
      print_error(naming(input, msg));
      return e.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitInput;
    }

    ExportSummary summary;
    try {
      summary = export_file(file, output, options);
    } catch (const Error& e) {
      print_error(e.what());
      switch (e.code()) {
        case ErrorCode::InvalidArgument: return kExitUsage;
        case ErrorCode::OutputExists:
        case ErrorCode::Io: return kExitOutput;  // export_file reads nothing: Io is the output's
        default: return kExitInput;              // the decoder's rules (spec §12)
      }
    }

    if (!quiet) {
      size_t vertices = 0, triangles = 0;
      for (const ExportedObject& o : summary.objects) {
        vertices += o.vertices;
        triangles += o.triangles;
      }
      std::printf("%s: %zu object%s, %zu vertices, %zu triangles\n", output.c_str(), summary.objects.size(),
                  summary.objects.size() == 1 ? "" : "s", vertices, triangles);
      for (const ExportedObject& o : summary.objects) {
        std::printf("  %s (surface %zu): %zu vertices, %zu triangles\n", o.name.c_str(), o.source, o.vertices,
                    o.triangles);
      }
      for (size_t i = 1; i < summary.files.size(); ++i) std::printf("  buffer: %s\n", summary.files[i].c_str());
    }
    return kExitOk;
  } catch (const std::bad_alloc&) {
    print_error("out of memory");
    return kExitInternal;
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
    return kExitInternal;
  }
}

}  // namespace isc::convert::tool


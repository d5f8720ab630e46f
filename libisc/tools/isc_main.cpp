// isc — command line tool of libisc: encode, decode, info.
// Exit codes: see cli_common.h and README.md.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "isc/isc.h"
#ifdef ISC_HAVE_CONVERT
#include "tool_drivers.h"  // converters/tools: `isc convert`
#endif

namespace {

using namespace isc::cli;

std::string version_text() {
  return std::string("isc ") + isc::kLibraryVersion + " (libisc " + isc::kLibraryVersion + ", .isc format " +
         std::to_string(isc::kFormatVersionMajor) + "." + std::to_string(isc::kFormatVersionMinor) + ")";
}

void print_error(const std::string& message) { std::fprintf(stderr, "isc: error: %s\n", message.c_str()); }

}  // namespace

int main(int argc, char** argv) {
#ifdef ISC_HAVE_CONVERT
  // `isc convert IN OUT ...`: the same drivers as isc2gltf, obj2isc, ... chosen by extension.
  if (argc >= 2 && std::string(argv[1]) == "convert") return isc::convert::tool::run_convert(argc - 1, argv + 1);
#endif
  CLI::App app{"isc: compressed isosurfaces of regular-grid volumes (.isc files)", "isc"};
  // Before any subcommand is added: subcommands copy it.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("isc: error: ") + e.what() +
           "\nRun 'isc --help' or 'isc COMMAND --help' for more information.\n";
  });
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
#ifdef ISC_HAVE_CONVERT
  app.add_subcommand("convert",
                     "Convert IN OUT by extension: .isc -> .glb/.gltf/.obj/.wrl/.stl/.vtk, or .obj/.gltf/.glb/.wrl/.stl/.vtk/.ply -> .isc "
                     "(see 'isc convert --help')")
      ->allow_extras();
#endif
  app.footer("Exit codes: 0 ok, 1 usage error, 2 input error, 3 output error (exists without --force,\n"
             "cannot write), 4 internal error, 5 'isc validate --topology': a check of a decoded mesh\n"
             "failed. Errors are printed as 'isc: error: MESSAGE'.");

  EncodeArgs enc;
  CLI::App* encode = app.add_subcommand("encode", "Encode isosurfaces of a volume into an .isc file");
  encode->add_option("input", enc.input,
                     "Volume: .nii, .nii.gz, .nrrd, .nhdr, .mhd, .mha, .vti, MRC/CCP4 maps (.mrc, .mrcs, .map, .ccp4, "
                     ".rec, also .gz), Gaussian cube (.cube, .cub, also .gz), VTK legacy (.vtk, also .gz), OpenDX (.dx, also .gz), a DICOM series (its directory or one of its files), or raw voxels with "
                     "--raw-dims")
      ->required();
  encode->add_option("-o,--output", enc.output, "Output .isc file")->required();
  encode->add_option("--iso", enc.isovalues, "Isovalue(s) in stored units, comma separated (one surface each)")
      ->required()
      ->delimiter(',')
      ->expected(1)  // one argument per --iso (repeatable), so INPUT is never taken for an isovalue
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("V[,V...]");
  encode->add_flag("--physical", enc.physical,
                   "The --iso values are in physical units (NIfTI scl_slope/scl_inter, DICOM RescaleSlope/"
                   "RescaleIntercept: Hounsfield units for CT), not stored units");
  encode->add_option("--series", enc.series, "DICOM: the SeriesInstanceUID to read when the directory holds several")
      ->type_name("UID");
  encode->add_option("--array", enc.array,
                     "VTK (.vti, .vtk): the point array to read, by name (default: the active scalars, else the first "
                     "one-component array); Gaussian cube: the orbital, by its number (default: the first)")
      ->type_name("NAME");
  encode->add_option("--tbits", enc.tbits, "Bits per crossing parameter t, m = 1..16 (spec §8.2)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  encode->add_option("--codec", enc.codec, "Stream codec: deflate (id 1) or context (id 2, spec §6.4)")->capture_default_str();
  encode->add_flag("--close", enc.close, "Pad the volume with one outside layer so that surfaces are closed (§8.3)");
  encode->add_flag("--no-voxel-values", enc.no_voxel_values,
                   "Codec context: code the t-values only by prediction, never as the voxel values at the edge ends (§6.4.8)");
  CLI::Option* raw_dims = encode->add_option("--raw-dims", enc.raw_dims, "Read INPUT as raw voxels of these sizes")
                              ->delimiter(',')
                              ->expected(3)
                              ->type_name("X,Y,Z");
  encode->add_option("--raw-type", enc.raw_type, "Raw voxel type: u8 i8 u16 i16 u32 i32 f32 f64")
      ->needs(raw_dims)
      ->type_name("T");
  encode->add_option("--raw-spacing", enc.raw_spacing, "Raw voxel spacing (default 1,1,1)")
      ->delimiter(',')
      ->expected(3)
      ->needs(raw_dims)
      ->type_name("SX,SY,SZ");
  encode->add_option("--raw-endian", enc.raw_endian, "Raw byte order")
      ->check(CLI::IsMember({"little", "big"}))
      ->needs(raw_dims)
      ->capture_default_str();
  encode->add_option("--raw-offset", enc.raw_offset, "Bytes to skip before the raw voxels")
      ->needs(raw_dims)
      ->type_name("N");
  encode->add_flag("-f,--force", enc.force, "Overwrite an existing output");
  encode->add_flag("-q,--quiet", enc.quiet, "Print nothing but errors");

  DecodeArgs dec;
  CLI::App* decode = app.add_subcommand("decode", "Decode the surfaces of an .isc file into a mesh file");
  decode->add_option("input", dec.input, "Input .isc file")->required();
#ifdef ISC_HAVE_CONVERT
  decode->add_option("-o,--output", dec.output,
                     "Output mesh: .obj, .ply, .off, .glb, .gltf, .wrl, .stl or .vtk (one object per surface; STL, VTK: "
                     "one after the other)")
#else
  decode->add_option("-o,--output", dec.output, "Output mesh: .obj, .ply or .off (one object per surface)")
#endif
      ->required();
  decode->add_option("--surface", dec.surface, "Decode only surface N (0-based, as listed by isc info)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("N");
  decode->add_flag("-f,--force", dec.force, "Overwrite an existing output");
  decode->add_flag("-q,--quiet", dec.quiet, "Print nothing but errors");

  InfoArgs inf;
  CLI::App* info = app.add_subcommand("info", "Describe an .isc file: grid, metadata, surfaces, sizes");
  info->add_option("input", inf.input, "Input .isc file")->required();
  info->add_flag("--json", inf.json, "Print one JSON object (keys: README.md)");

  ValidateArgs val;
  CLI::App* validate = app.add_subcommand(
      "validate", "Check every rule of the spec (read + decode every surface); --topology: the meshes with CGAL");
  validate->add_option("input", val.inputs, "Input .isc files (each is checked; the exit code is the worst)")
      ->required();
  validate->add_flag("--json", val.json,
                     "Print the report as one JSON object (keys: README.md); several inputs: an array of them");
  validate->add_flag("--topology", val.topology,
                     "Also check the decoded meshes with CGAL: closed, manifold, oriented, volume, components, "
                     "orientation re-derived");
  validate->add_option("--surface", val.surface, "Check only surface N (0-based; one input only)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("N");
  validate->add_flag("-q,--quiet", val.quiet, "Print nothing but errors (the exit code tells)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version to stdout, errors to stderr
    return rc == 0 ? kExitOk : kExitUsage;
  }

  try {
    if (encode->parsed()) return run_encode(enc);
    if (decode->parsed()) return run_decode(dec);
    if (info->parsed()) return run_info(inf);
    if (validate->parsed()) return run_validate(val);
    print_error("no command given");
    return kExitUsage;
  } catch (const CliError& e) {
    std::fflush(stdout);
    print_error(e.what());
    return e.exit_code();
  } catch (const isc::Error& e) {
    std::fflush(stdout);
    print_error(e.what());
    return kExitInput;
  } catch (const std::bad_alloc&) {
    std::fflush(stdout);
    print_error("out of memory");
    return kExitInternal;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    print_error(std::string("internal error: ") + e.what());
    return kExitInternal;
  }
}

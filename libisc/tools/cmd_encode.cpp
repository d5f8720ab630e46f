// isc encode: volume -> .isc
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "cli_common.h"
#include "isc/isc.h"
#ifdef ISC_HAVE_CONVERT
#include "isc/convert/dicom.h"
#endif

namespace isc::cli {
namespace {

void refuse_existing_output(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0) {
    throw CliError(kExitOutput, path + ": output exists; use --force to overwrite");
  }
}

Codec parse_codec(const std::string& name) {
  if (name == "deflate" || name == "1") return Codec::Deflate;
  if (name == "context" || name == "2") return Codec::Context;
  usage_error("unknown codec '" + name + "'; supported: deflate, context");
}

VoxelType parse_raw_type(const std::string& name) {
  static const std::map<std::string, std::string> aliases = {
      {"uint8", "u8"},   {"int8", "i8"},    {"uint16", "u16"},  {"int16", "i16"},   {"uint32", "u32"},
      {"int32", "i32"},  {"float", "f32"},  {"float32", "f32"}, {"double", "f64"},  {"float64", "f64"},
      {"uchar", "u8"},   {"char", "i8"},    {"ushort", "u16"},  {"short", "i16"},   {"uint", "u32"},
      {"int", "i32"}};
  const auto it = aliases.find(name);
  VoxelType t;
  if (!parse_voxel_type(it == aliases.end() ? name : it->second, &t)) {
    usage_error("--raw-type: unknown voxel type '" + name + "'; supported: u8 i8 u16 i16 u32 i32 f32 f64");
  }
  return t;
}

VolumeReadOptions read_options(const EncodeArgs& a) {
  VolumeReadOptions options;
  options.array = a.array;
  if (a.raw_dims.empty()) return options;
  if (a.raw_dims.size() != 3) usage_error("--raw-dims needs three sizes X,Y,Z");
  if (a.raw_type.empty()) usage_error("--raw-dims needs --raw-type (u8 i8 u16 i16 u32 i32 f32 f64)");
  RawLayout raw;
  for (int i = 0; i < 3; ++i) raw.dims[i] = a.raw_dims[i];
  raw.type = parse_raw_type(a.raw_type);
  if (!a.raw_spacing.empty()) {
    if (a.raw_spacing.size() != 3) usage_error("--raw-spacing needs three values SX,SY,SZ");
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(a.raw_spacing[i]) || a.raw_spacing[i] == 0) {
        usage_error("--raw-spacing: values must be finite and non-zero");
      }
      raw.spacing[i] = a.raw_spacing[i];
    }
  }
  raw.endian = a.raw_endian == "big" ? Endian::Big : Endian::Little;
  raw.offset = a.raw_offset;
  options.raw = raw;
  return options;
}

// Metadata values must be UTF-8 without control characters (§7).
void add_meta(EncodeOptions& options, const std::string& key, const std::string& value) {
  if (!value.empty()) options.metadata.emplace_back(key, sanitize_text(value));
}

}  // namespace

int run_encode(const EncodeArgs& a) {
  // Check every argument before reading anything.
  const Codec codec = parse_codec(a.codec);
  if (a.isovalues.empty()) usage_error("--iso needs at least one value");
  for (double v : a.isovalues) {
    if (!std::isfinite(v)) usage_error("--iso: isovalues must be finite");
  }
  if (a.raw_dims.empty() && (!a.raw_type.empty() || !a.raw_spacing.empty() || a.raw_offset != 0)) {
    usage_error("--raw-type, --raw-spacing, --raw-endian and --raw-offset need --raw-dims");
  }
  const VolumeReadOptions read_opts = read_options(a);
  if (!a.force) refuse_existing_output(a.output);

  Progress progress(a.quiet);
  progress.show("reading " + a.input + " ...");
#ifdef ISC_HAVE_CONVERT
  const bool dicom = !read_opts.raw && convert::is_dicom_input(a.input);
#else
  const bool dicom = false;
#endif
  if (!a.series.empty() && !dicom) usage_error("--series is for DICOM input (a directory or a DICOM file)");
  if (!a.array.empty() && (dicom || read_opts.raw)) {
    usage_error("--array is for VTK (.vti, .vtk) and Gaussian cube files, not for " +
                std::string(dicom ? "a DICOM series" : "raw voxels"));
  }
  const Volume volume = input_step(a.input, [&] {
#ifdef ISC_HAVE_CONVERT
    if (dicom) {
      convert::DicomReadOptions o;
      o.series_uid = a.series;
      return convert::read_dicom_series(a.input, o);
    }
#endif
    return read_volume(a.input, read_opts);
  });
  // --physical: v = slope * stored + inter, so the stored isovalue is (v - inter) / slope.
  std::vector<double> isovalues = a.isovalues;
  if (a.physical) {
    for (double& v : isovalues) {
      v = (v - volume.scale_inter) / volume.scale_slope;
      if (!std::isfinite(v)) usage_error("--physical: an isovalue is not finite in stored units");
    }
  }

  if (!volume.lossy.empty() && !a.quiet) {
    progress.clear();
    std::fprintf(stderr, "isc: note: %s: the voxel values went through lossy compression (%s); the surfaces are "
                         "those of the decoded image (meta lossy_source)\n",
                 a.input.c_str(), sanitize_text(volume.lossy).c_str());
  }

  EncodeOptions options;
  options.tbits = a.tbits;
  options.codec = codec;
  options.close = a.close;
  options.voxel_values = !a.no_voxel_values;
  add_meta(options, "source", dicom ? volume.source : basename_of(a.input));
  add_meta(options, "modality", volume.modality);
  add_meta(options, "description", volume.description);
  add_meta(options, "units", volume.units);
  add_meta(options, "lossy_source", volume.lossy);
  add_meta(options, "software", std::string("libisc ") + kLibraryVersion);

  // One surface per call, so that progress can be shown per surface; the
  // surfaces of a file are encoded independently anyway (§8).
  File file;
  const size_t n = isovalues.size();
  for (size_t i = 0; i < n; ++i) {
    progress.show(format("encoding surface %zu/%zu (iso %s) ...", i + 1, n, shortest(isovalues[i]).c_str()));
    EncodeOptions one = options;
    one.isovalues = {isovalues[i]};
    File part = input_step(a.input, [&] { return encode(volume, one); });
    if (part.surfaces.size() != 1) {
      throw CliError(kExitInternal, format("encode returned %zu surfaces for one isovalue", part.surfaces.size()));
    }
    if (i == 0) {
      file = std::move(part);
    } else {
      if (part.grid.dims != file.grid.dims || part.grid.padded != file.grid.padded) {
        throw CliError(kExitInternal, "encode returned different grids for the same volume");
      }
      file.surfaces.push_back(std::move(part.surfaces[0]));
    }
  }

  progress.show("writing " + a.output + " ...");
  output_step(a.output, [&] {
    WriteOptions w;
    w.overwrite = a.force;
    write_file(a.output, file, w);
  });
  progress.clear();

  if (!a.quiet) {
    const Grid& g = file.grid;
    const int64_t bytes = file_size(a.output);
    uint64_t vertices = 0;
    for (const Surface& s : file.surfaces) vertices += s.edge_count;
    std::printf("%s: %u x %u x %u %s%s, %zu surface%s, %lld bytes, %s bits per vertex\n", a.output.c_str(), g.dims[0],
                g.dims[1], g.dims[2], voxel_type_name(g.voxel_type), g.padded ? " (padded)" : "",
                file.surfaces.size(), file.surfaces.size() == 1 ? "" : "s", static_cast<long long>(bytes),
                bits_per_vertex_text(bytes < 0 ? 0 : static_cast<uint64_t>(bytes), vertices).c_str());
    for (size_t i = 0; i < file.surfaces.size(); ++i) {
      const Surface& s = file.surfaces[i];
      const size_t chunk = s.chunk_bytes();
      std::printf("  surface %zu: iso %s, m=%d: %u points, %u edge vertices, %u triangles, %zu bytes, "
                  "%s bits per vertex\n",
                  i, shortest(s.isovalue).c_str(), s.tbits, s.point_count, s.edge_count, s.triangle_count, chunk,
                  bits_per_vertex_text(chunk, s.edge_count).c_str());
    }
  }
  return kExitOk;
}

}  // namespace isc::cli

// Voxel types, Affine, Volume accessors and the read_volume dispatcher.
#include <cmath>
#include <algorithm>
#include <type_traits>
#include <cstring>
#include <initializer_list>
#include <limits>

#include "volume/volume_internal.h"

namespace isc {

using namespace volume_detail;

size_t voxel_size(VoxelType t) {
  switch (t) {
    case VoxelType::U8:
    case VoxelType::I8: return 1;
    case VoxelType::U16:
    case VoxelType::I16: return 2;
    case VoxelType::U32:
    case VoxelType::I32:
    case VoxelType::F32: return 4;
    case VoxelType::F64: return 8;
  }
  return 0;
}

const char* voxel_type_name(VoxelType t) {
  switch (t) {
    case VoxelType::U8: return "u8";
    case VoxelType::I8: return "i8";
    case VoxelType::U16: return "u16";
    case VoxelType::I16: return "i16";
    case VoxelType::U32: return "u32";
    case VoxelType::I32: return "i32";
    case VoxelType::F32: return "f32";
    case VoxelType::F64: return "f64";
  }
  return "?";
}

bool parse_voxel_type(const std::string& name, VoxelType* out) {
  struct Alias {
    const char* name;
    VoxelType type;
  };
  // Case-insensitive; the short names first, then C and NumPy-style names.
  static const Alias aliases[] = {
      {"u8", VoxelType::U8},        {"i8", VoxelType::I8},          {"u16", VoxelType::U16},
      {"i16", VoxelType::I16},      {"u32", VoxelType::U32},        {"i32", VoxelType::I32},
      {"f32", VoxelType::F32},      {"f64", VoxelType::F64},        {"uint8", VoxelType::U8},
      {"int8", VoxelType::I8},      {"uint16", VoxelType::U16},     {"int16", VoxelType::I16},
      {"uint32", VoxelType::U32},   {"int32", VoxelType::I32},      {"float32", VoxelType::F32},
      {"float64", VoxelType::F64},  {"uint8_t", VoxelType::U8},     {"int8_t", VoxelType::I8},
      {"uint16_t", VoxelType::U16}, {"int16_t", VoxelType::I16},    {"uint32_t", VoxelType::U32},
      {"int32_t", VoxelType::I32},  {"uchar", VoxelType::U8},       {"unsigned char", VoxelType::U8},
      {"schar", VoxelType::I8},     {"signed char", VoxelType::I8}, {"ushort", VoxelType::U16},
      {"unsigned short", VoxelType::U16}, {"short", VoxelType::I16}, {"uint", VoxelType::U32},
      {"unsigned int", VoxelType::U32},   {"int", VoxelType::I32},   {"float", VoxelType::F32},
      {"single", VoxelType::F32},   {"double", VoxelType::F64},
  };
  const std::string t = trim(name);
  for (const Alias& a : aliases) {
    if (iequals(t, a.name)) {
      if (out) *out = a.type;
      return true;
    }
  }
  return false;
}

bool voxel_type_is_integer(VoxelType t) { return t != VoxelType::F32 && t != VoxelType::F64; }

int voxel_type_bits(VoxelType t) { return int(voxel_size(t) * 8); }

double Affine::determinant() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

Affine Affine::scale(double sx, double sy, double sz) {
  Affine a;
  a.m = {{{sx, 0, 0, 0}, {0, sy, 0, 0}, {0, 0, sz, 0}}};
  return a;
}

namespace {

template <typename T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename T>
void range_of(const uint8_t* p, size_t n, double* lo, double* hi) {
  bool any = false;
  T mn{}, mx{};
  for (size_t i = 0; i < n; ++i) {
    const T v = load<T>(p + i * sizeof(T));
    if constexpr (std::is_floating_point_v<T>) {
      if (std::isnan(v)) continue;
    }
    if (!any) {
      mn = mx = v;
      any = true;
    } else if (v < mn) {
      mn = v;
    } else if (v > mx) {
      mx = v;
    }
  }
  if (!any) {
    *lo = *hi = std::numeric_limits<double>::quiet_NaN();
  } else {
    *lo = double(mn);
    *hi = double(mx);
  }
}

}  // namespace

double Volume::value(size_t index) const {
  const size_t sz = voxel_size(type);
  if (index >= voxel_count() || (index + 1) * sz > data.size()) {
    throw Error(ErrorCode::InvalidArgument, source + ": voxel index " + std::to_string(index) +
                                                " is outside the volume (" + std::to_string(voxel_count()) +
                                                " voxels)");
  }
  const uint8_t* p = data.data() + index * sz;
  switch (type) {
    case VoxelType::U8: return double(load<uint8_t>(p));
    case VoxelType::I8: return double(load<int8_t>(p));
    case VoxelType::U16: return double(load<uint16_t>(p));
    case VoxelType::I16: return double(load<int16_t>(p));
    case VoxelType::U32: return double(load<uint32_t>(p));
    case VoxelType::I32: return double(load<int32_t>(p));
    case VoxelType::F32: return double(load<float>(p));
    case VoxelType::F64: return load<double>(p);
  }
  return 0;
}

// Min and max over all voxels, in stored units. NaN voxels are skipped;
// infinities count. When there is no non-NaN voxel (all NaN, or no voxels),
// both are NaN, which the grid writer rejects as a non-finite range.
void Volume::value_range(double* lo, double* hi) const {
  double a, b;
  const size_t n = std::min(voxel_count(), data.size() / voxel_size(type));
  const uint8_t* p = data.data();
  switch (type) {
    case VoxelType::U8: range_of<uint8_t>(p, n, &a, &b); break;
    case VoxelType::I8: range_of<int8_t>(p, n, &a, &b); break;
    case VoxelType::U16: range_of<uint16_t>(p, n, &a, &b); break;
    case VoxelType::I16: range_of<int16_t>(p, n, &a, &b); break;
    case VoxelType::U32: range_of<uint32_t>(p, n, &a, &b); break;
    case VoxelType::I32: range_of<int32_t>(p, n, &a, &b); break;
    case VoxelType::F32: range_of<float>(p, n, &a, &b); break;
    case VoxelType::F64: range_of<double>(p, n, &a, &b); break;
    default: a = b = std::numeric_limits<double>::quiet_NaN(); break;
  }
  if (lo) *lo = a;
  if (hi) *hi = b;
}

namespace {

// Guesses the format of a file whose extension is not recognised.
enum class Sniffed { Unknown, Nifti, Nrrd, MetaImage, Vti, Mrc, VtkLegacy, Dx };

Sniffed sniff(const std::string& path) {
  InputFile f(path);
  const std::vector<uint8_t> head = f.read_prefix(0, 4096);
  const std::string s(head.begin(), head.end());
  if (s.compare(0, 7, "NRRD000") == 0) return Sniffed::Nrrd;
  if (to_lower(s.substr(0, 22)) == "# vtk datafile version") return Sniffed::VtkLegacy;
  if (head.size() >= 2 && head[0] == 0x1f && head[1] == 0x8b) return Sniffed::Nifti;  // the first gzip reader
  if (head.size() >= 1024 && s.compare(208, 4, "MAP ") == 0) return Sniffed::Mrc;      // MRC2014 / CCP4
  if (head.size() >= 348) {
    int32_t sz;
    std::memcpy(&sz, head.data(), 4);
    if (sz == 348 || sz == 0x5C010000) return Sniffed::Nifti;
  }
  if (s.find("<VTKFile") != std::string::npos) return Sniffed::Vti;
  if (s.find("class gridpositions") != std::string::npos) return Sniffed::Dx;  // OpenDX
  const std::string t = trim(s.substr(0, 64));
  for (const char* key : {"ObjectType", "NDims", "Comment", "TransformType"}) {
    if (t.compare(0, std::strlen(key), key) == 0) return Sniffed::MetaImage;
  }
  return Sniffed::Unknown;
}

}  // namespace

Volume read_volume(const std::string& path, const VolumeReadOptions& options) {
  const std::string& array = options.array;
  // Formats with one array per file take no VolumeReadOptions::array.
  const auto no_array = [&](const char* format) {
    if (!array.empty()) {
      fail(ErrorCode::InvalidArgument, path,
           std::string("an array to read (") + quote(array) + ") is for VTK (.vti, .vtk) and Gaussian cube files, "
           "not for " + format + " files, which hold one");
    }
  };
  const auto single = [&](Volume (*reader)(const std::string&), const char* format) {
    no_array(format);
    return reader(path);
  };
  if (options.raw) {
    no_array("raw");
    return read_raw(path, *options.raw);
  }
  if (ends_with(path, ".nii") || ends_with(path, ".nii.gz") || ends_with(path, ".hdr")) return single(read_nifti, "NIfTI");
  if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr")) return single(read_nrrd, "NRRD");
  if (ends_with(path, ".mhd") || ends_with(path, ".mha")) return single(read_metaimage, "MetaImage");
  if (ends_with(path, ".vti")) return read_vti(path, array);
  // Formats named in any case, each also gzip-compressed (.gz).
  const std::string lower = to_lower(path);
  const auto named = [&](std::initializer_list<const char*> exts) {
    for (const char* ext : exts)
      if (ends_with(lower, ext) || ends_with(lower, std::string(ext) + ".gz")) return true;
    return false;
  };
  if (named({".cube", ".cub"})) return read_cube(path, array);
  if (named({".vtk"})) return read_vtk_legacy(path, array);
  if (named({".dx"})) return single(read_dx, "OpenDX");
  if (named({".mrc", ".mrcs", ".map", ".ccp4", ".rec"})) return single(read_mrc, "MRC/CCP4");
  switch (sniff(path)) {
    case Sniffed::Nifti: return single(read_nifti, "NIfTI");
    case Sniffed::Nrrd: return single(read_nrrd, "NRRD");
    case Sniffed::MetaImage: return single(read_metaimage, "MetaImage");
    case Sniffed::Vti: return read_vti(path, array);
    case Sniffed::Mrc: return single(read_mrc, "MRC/CCP4");
    case Sniffed::VtkLegacy: return read_vtk_legacy(path, array);
    case Sniffed::Dx: return single(read_dx, "OpenDX");
    case Sniffed::Unknown: break;
  }
  fail(ErrorCode::VolumeFormat, path,
       "unknown volume format: the extension is none of .nii, .nii.gz, .hdr, .nrrd, .nhdr, .mhd, .mha, "
       ".vti, .vtk, .dx, .mrc, .mrcs, .map, .ccp4, .rec, .cube, .cub (each of the last nine also .gz) and the contents match "
       "none of them (use a raw layout to read raw voxels)");
}

}  // namespace isc

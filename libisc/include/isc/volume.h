// Regular-grid volumes and their readers (NIfTI-1, NRRD, MetaImage, VTK XML
// ImageData, VTK legacy, OpenDX, MRC2014/CCP4 maps, Gaussian cube files, raw). Readers are safe for untrusted input: every header field
// is checked before allocation, and a malformed header throws isc::Error with
// ErrorCode::VolumeHeader naming the file and the field.
#ifndef ISC_VOLUME_H
#define ISC_VOLUME_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace isc {

// Voxel types. The numeric values are the codes of spec §5.
enum class VoxelType : uint8_t { U8 = 1, I8 = 2, U16 = 3, I16 = 4, U32 = 5, I32 = 6, F32 = 7, F64 = 8 };
size_t voxel_size(VoxelType t);
const char* voxel_type_name(VoxelType t);       // "u8", "i16", "f32", ...
bool parse_voxel_type(const std::string& name, VoxelType* out);  // accepts the names above
bool voxel_type_is_integer(VoxelType t);
int voxel_type_bits(VoxelType t);  // 8, 16, 32 or 64

// Index (i, j, k) -> world (x, y, z): world[r] = m[r][0]*i + m[r][1]*j + m[r][2]*k + m[r][3].
struct Affine {
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
  double determinant() const;  // of the 3x3 linear part
  static Affine scale(double sx, double sy, double sz);
};

struct Volume {
  std::array<uint32_t, 3> dims{0, 0, 0};  // x, y, z; x fastest in `data`
  VoxelType type = VoxelType::U8;
  std::vector<uint8_t> data;  // dims[0]*dims[1]*dims[2]*voxel_size(type) bytes, host byte order
  Affine affine;              // index -> world (mm for medical formats)
  // Linear scaling to physical units (NIfTI scl_slope/scl_inter); values
  // stay in stored units, isovalues are given in stored units.
  double scale_slope = 1.0, scale_inter = 0.0;
  std::string source;    // file name the volume came from
  std::string format;    // "nifti", "nrrd", "metaimage", "vti", "vtk", "dx", "mrc", "cube", "raw"
  std::string units;     // spatial units, e.g. "mm" ("angstrom" for MRC and cube files), or empty when unknown
  std::string modality;     // when the header names one (MetaImage Modality), else empty
  std::string description;  // free-text header description (NIfTI descrip), else empty
  // When the source says its values went through lossy compression, how (e.g.
  // "JPEG 2000 irreversible (9-7 wavelet)", from a DICOM series' frames or its
  // LossyImageCompression attribute); else empty. The values are then those of
  // the decoded image, not the scanner's.
  std::string lossy;

  size_t voxel_count() const { return size_t(dims[0]) * dims[1] * dims[2]; }
  double value(size_t index) const;  // voxel `index` as double (exact for all types but i64-range)
  void value_range(double* lo, double* hi) const;
};

enum class Endian { Little, Big };

struct RawLayout {
  std::array<uint32_t, 3> dims{0, 0, 0};
  VoxelType type = VoxelType::U8;
  std::array<double, 3> spacing{1, 1, 1};
  Endian endian = Endian::Little;
  uint64_t offset = 0;  // bytes to skip before the voxels
};

struct VolumeReadOptions {
  // When set, the input is read as raw voxels with this layout, whatever its
  // name. Otherwise the format is chosen by extension (.nii, .nii.gz, .nrrd,
  // .nhdr, .mhd, .mha, .vti; VTK legacy .vtk, OpenDX .dx, MRC2014/CCP4 .mrc, .mrcs, .map,
  // .ccp4, .rec and Gaussian cube .cube, .cub, each also with .gz) and checked against the
  // file's magic; a file with another extension is recognised by its contents
  // (not a cube file: its text has no magic).
  std::optional<RawLayout> raw;
  // The array to read, for formats that hold several (CLI: --array); empty:
  // the format's default. VTK XML ImageData and VTK legacy: a point-data array
  // by name, which must have one numeric component (default: the active
  // scalars, else the first such array). Gaussian cube: an orbital by its
  // number on the orbital line, or, with NVAL values per point and no orbital
  // line, a position 1..NVAL (default: the first). For other formats a
  // non-empty array is an error (InvalidArgument), as is a name the file does
  // not have (the message lists those it has).
  std::string array;
};

Volume read_volume(const std::string& path, const VolumeReadOptions& options = {});

}  // namespace isc

#endif  // ISC_VOLUME_H

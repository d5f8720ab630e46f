// MRC2014 / CCP4 map reader: cryo-EM maps and tomograms (.mrc, .mrcs, .rec,
// .map) and crystallographic density maps (.ccp4, .map), each also gzip
// compressed (.gz, as EMDB ships them). Either byte order.
//
// The grid is the file's own order: index i runs along the columns, j along
// the rows, k along the sections, so the voxels are read as they lie. The
// affine carries the rest: which crystal axis the columns, rows and sections
// run along (MAPC, MAPR, MAPS), the sampling of the unit cell (MX, MY, MZ),
// the cell (CELLA, CELLB; a skewed cell gives a skewed affine) and where the
// first voxel lies (ORIGIN when it is not zero, else NXSTART, NYSTART,
// NZSTART in grid intervals). World units are angstroms.
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <string>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

constexpr size_t kHeaderSize = 1024;

// Byte offsets of the 4-byte header words used here (MRC2014 word n is at 4 (n - 1)).
enum : size_t {
  kNx = 0,           // NX, NY, NZ: columns, rows, sections
  kMode = 12,
  kStart = 16,       // NXSTART, NYSTART, NZSTART: first column, row, section
  kSampling = 28,    // MX, MY, MZ: intervals of the unit cell along X, Y, Z
  kCella = 40,       // cell lengths X, Y, Z (angstroms)
  kCellb = 52,       // cell angles alpha, beta, gamma (degrees)
  kMapc = 64,        // MAPC, MAPR, MAPS: axis (1 = X, 2 = Y, 3 = Z) of columns, rows, sections
  kNsymbt = 92,      // bytes of extended header after the 1024
  kImodStamp = 152,  // IMOD: 1146047817 when the next word holds IMOD's flags
  kImodFlags = 156,  // bit 0: bytes (mode 0) are signed
  kOrigin = 196,     // ORIGIN X, Y, Z (angstroms)
  kMap = 208,        // "MAP "
  kMachst = 212,     // machine stamp: 44 44 00 00 or 44 41 00 00 little-endian, 11 11 00 00 big-endian
  kNlabl = 220,
  kLabel = 224,      // 10 labels of 80 characters
};
constexpr int32_t kImodMagic = 1146047817;
constexpr double kPi = 3.14159265358979323846;

using Header = BinaryHeader<kHeaderSize>;


[[noreturn]] void bad_field(const std::string& file, const std::string& field, size_t offset, const std::string& value,
                            const std::string& rule) {
  fail(ErrorCode::VolumeHeader, file,
       "header field " + field + " (byte " + std::to_string(offset) + ") = " + value + " " + rule, int64_t(offset));
}

bool known_mode(int32_t mode) {
  return mode == 0 || mode == 1 || mode == 2 || mode == 3 || mode == 4 || mode == 6 || mode == 12 || mode == 101;
}

// A byte order is plausible when it reads a known MODE and positive NX, NY, NZ.
bool plausible(Header& h, bool swap) {
  h.swap = swap;
  return known_mode(h.i32(kMode)) && h.i32(kNx) > 0 && h.i32(kNx + 4) > 0 && h.i32(kNx + 8) > 0;
}

// cos and sin of an angle in degrees, exact at the right angle (cells are
// mostly orthogonal, and cos(pi/2) in binary64 is 6e-17, not 0).
double cos_deg(double a) { return a == 90 ? 0.0 : a == 60 ? 0.5 : a == 120 ? -0.5 : std::cos(a * (kPi / 180)); }
double sin_deg(double a) { return a == 90 ? 1.0 : std::sin(a * (kPi / 180)); }

// IEEE 754 binary16 to binary32 (exact).
float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h >> 15) << 31, e = (h >> 10) & 0x1F, m = h & 0x3FF;
  uint32_t bits;
  if (e == 0x1F) {
    bits = sign | 0x7F800000u | (m << 13);  // inf, NaN
  } else if (e != 0) {
    bits = sign | ((e + 112) << 23) | (m << 13);
  } else if (m == 0) {
    bits = sign;  // +-0
  } else {        // subnormal: m * 2^-24
    int shift = 0;
    uint32_t mm = m;
    while (!(mm & 0x400)) mm <<= 1, ++shift;
    bits = sign | (uint32_t(113 - shift) << 23) | ((mm & 0x3FF) << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

Volume read_mrc(const std::string& path) {
  Header h;
  HeaderedFile f(path, h.b, kHeaderSize, "1024-byte MRC/CCP4 header");

  // Byte order: the machine stamp, unless MODE and NX, NY, NZ make sense only
  // in the other order (writers that leave the stamp zero, or write the
  // host's stamp with the other order's data, exist).
  const bool host_le = host_is_little_endian();
  const uint8_t stamp = h.b[kMachst];
  const bool le_ok = plausible(h, !host_le), be_ok = plausible(h, host_le);
  bool file_le = stamp != 0x11;  // 0x44: little-endian; unknown stamps: little-endian unless only big-endian fits
  if (!(file_le ? le_ok : be_ok) && (file_le ? be_ok : le_ok)) file_le = !file_le;
  h.swap = file_le != host_le;
  // The size and mode errors below happen only when neither order fits.
  const std::string hint = std::string(" in either byte order") +
                           (std::memcmp(h.b + kMap, "MAP ", 4) == 0
                                ? ""
                                : " (and there is no 'MAP ' at byte 208: is this an MRC/CCP4 file?)");

  // Sizes (columns, rows, sections).
  int64_t dims[3];
  static const char* const kN[3] = {"NX", "NY", "NZ"};
  for (int a = 0; a < 3; ++a) {
    dims[a] = h.i32(kNx + size_t(4 * a));
    if (dims[a] < 1) bad_field(path, kN[a], kNx + size_t(4 * a), std::to_string(dims[a]), "is not positive" + hint);
  }
  check_dims(path, "NX, NY, NZ", dims);

  // Voxel type.
  Volume vol;
  const int32_t mode = h.i32(kMode);
  bool half = false;
  switch (mode) {
    case 0: {
      // MRC2014: signed bytes. IMOD marks its files and says whether their
      // bytes are signed (flag bit 0); unmarked IMOD bytes are unsigned.
      const bool imod_unsigned = h.i32(kImodStamp) == kImodMagic && (h.i32(kImodFlags) & 1) == 0;
      vol.type = imod_unsigned ? VoxelType::U8 : VoxelType::I8;
      break;
    }
    case 1: vol.type = VoxelType::I16; break;
    case 2: vol.type = VoxelType::F32; break;
    case 6: vol.type = VoxelType::U16; break;
    case 12: vol.type = VoxelType::F32, half = true; break;  // binary16, widened exactly
    case 3:
    case 4:
      bad_field(path, "MODE", kMode, std::to_string(mode),
                "is complex data (a Fourier transform): it has no isosurface (supported modes: 0, 1, 2, 6, 12)");
    case 101:
      bad_field(path, "MODE", kMode, "101", "is 4-bit packed data, which is not supported (supported modes: 0, 1, 2, 6, 12)");
    default:
      bad_field(path, "MODE", kMode, std::to_string(mode), "is not an MRC2014 mode" + hint + " (supported: 0, 1, 2, 6, 12)");
  }
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};

  // Axis order: the crystal axis (0 = X, 1 = Y, 2 = Z) of columns, rows, sections.
  int axis[3];
  {
    static const char* const kNames[3] = {"MAPC", "MAPR", "MAPS"};
    int32_t v[3];
    for (int t = 0; t < 3; ++t) v[t] = h.i32(kMapc + size_t(4 * t));
    if (v[0] == 0 && v[1] == 0 && v[2] == 0) v[0] = 1, v[1] = 2, v[2] = 3;  // unset: columns X, rows Y, sections Z
    int seen = 0;
    for (int t = 0; t < 3; ++t) {
      if (v[t] < 1 || v[t] > 3 || (seen & (1 << v[t]))) {
        bad_field(path, kNames[t], kMapc + size_t(4 * t), std::to_string(v[t]),
                  "does not make MAPC, MAPR, MAPS = " + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " +
                      std::to_string(v[2]) + " a permutation of 1, 2, 3 (the axes X, Y, Z)");
      }
      seen |= 1 << v[t];
      axis[t] = v[t] - 1;
    }
  }

  // Sampling of the unit cell along X, Y, Z; zero or negative: the map's own
  // size along that axis (the file then covers one cell).
  double M[3];
  for (int t = 0; t < 3; ++t) {
    const int a = axis[t];
    const int32_t m = h.i32(kSampling + size_t(4 * a));
    M[a] = m > 0 ? double(m) : double(dims[t]);
  }

  // Cell: lengths and angles. Lengths of zero (not set) give a unit grid
  // spacing and no units.
  double len[3], ang[3];
  static const char* const kCellaNames[3] = {"CELLA.X", "CELLA.Y", "CELLA.Z"};
  static const char* const kCellbNames[3] = {"CELLB.alpha", "CELLB.beta", "CELLB.gamma"};
  bool cell_known = true;
  for (int a = 0; a < 3; ++a) {
    len[a] = h.f32(kCella + size_t(4 * a));
    if (!std::isfinite(len[a]) || len[a] < 0) {
      bad_field(path, kCellaNames[a], kCella + size_t(4 * a), format_number(len[a]), "is not a finite length >= 0 (angstroms)");
    }
    if (len[a] == 0) cell_known = false;
    ang[a] = h.f32(kCellb + size_t(4 * a));
    if (!std::isfinite(ang[a])) bad_field(path, kCellbNames[a], kCellb + size_t(4 * a), format_number(ang[a]), "is not finite");
  }
  if (ang[0] == 0 && ang[1] == 0 && ang[2] == 0) ang[0] = ang[1] = ang[2] = 90;  // unset: orthogonal
  double O[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // fractional -> Cartesian
  if (cell_known) {
    for (int a = 0; a < 3; ++a) {
      if (!(ang[a] > 0 && ang[a] < 180)) {
        bad_field(path, kCellbNames[a], kCellb + size_t(4 * a), format_number(ang[a]), "is not an angle in (0, 180) degrees");
      }
    }
    const double ca = cos_deg(ang[0]), cb = cos_deg(ang[1]), cg = cos_deg(ang[2]), sg = sin_deg(ang[2]);
    const double vol2 = 1 - ca * ca - cb * cb - cg * cg + 2 * ca * cb * cg;
    if (!(vol2 > 1e-12)) {
      fail(ErrorCode::VolumeHeader, path,
           "header fields CELLB (byte " + std::to_string(kCellb) + ") = " + format_number(ang[0]) + ", " + format_number(ang[1]) + ", " +
               format_number(ang[2]) + " degrees do not form a unit cell of positive volume",
           int64_t(kCellb));
    }
    // The crystallographic convention: a along x, b in the xy plane.
    O[0][0] = len[0], O[0][1] = len[1] * cg, O[0][2] = len[2] * cb;
    O[1][0] = 0, O[1][1] = len[1] * sg, O[1][2] = len[2] * (ca - cb * cg) / sg;
    O[2][0] = 0, O[2][1] = 0, O[2][2] = len[2] * std::sqrt(vol2) / sg;
    vol.units = "angstrom";
  } else {
    for (int a = 0; a < 3; ++a) O[a][a] = M[a];  // one grid interval per unit
  }

  // Index (i, j, k) = (column, row, section): one step along file axis t is
  // 1 / M of the cell along crystal axis axis[t].
  for (int t = 0; t < 3; ++t)
    for (int r = 0; r < 3; ++r) vol.affine.m[r][t] = O[r][axis[t]] / M[axis[t]];
  // The first voxel: ORIGIN when any of it is non-zero (MRC2014, EM maps),
  // else the start column, row and section in grid intervals (CCP4).
  double origin[3];
  static const char* const kOriginNames[3] = {"ORIGIN.X", "ORIGIN.Y", "ORIGIN.Z"};
  for (int a = 0; a < 3; ++a) {
    origin[a] = h.f32(kOrigin + size_t(4 * a));
    if (!std::isfinite(origin[a])) bad_field(path, kOriginNames[a], kOrigin + size_t(4 * a), format_number(origin[a]), "is not finite");
  }
  if (origin[0] != 0 || origin[1] != 0 || origin[2] != 0) {
    for (int r = 0; r < 3; ++r) vol.affine.m[r][3] = origin[r];
  } else {
    double frac[3] = {0, 0, 0};
    for (int t = 0; t < 3; ++t) frac[axis[t]] = double(h.i32(kStart + size_t(4 * t))) / M[axis[t]];
    for (int r = 0; r < 3; ++r) vol.affine.m[r][3] = O[r][0] * frac[0] + O[r][1] * frac[1] + O[r][2] * frac[2];
  }

  // Labels: the description.
  {
    const int32_t nlabl = h.i32(kNlabl);
    std::string d;
    for (int l = 0; l < 10 && l < nlabl; ++l) {
      const std::string s = h.text(kLabel + 80 * size_t(l), 80);
      if (!s.empty()) d += (d.empty() ? "" : "; ") + s;
    }
    vol.description = d;
  }
  vol.source = path;
  vol.format = "mrc";

  // Voxels, after the extended header.
  const int32_t nsymbt = h.i32(kNsymbt);
  if (nsymbt < 0) bad_field(path, "NSYMBT", kNsymbt, std::to_string(nsymbt), "is negative (bytes of extended header)");
  const uint64_t offset = kHeaderSize + uint64_t(nsymbt);
  const size_t in_size = half ? 2 : voxel_size(vol.type);
  const uint64_t nbytes = uint64_t(vol.voxel_count()) * in_size;
  std::vector<uint8_t> halves;
  // After the size checks: the voxels, and for binary16 the 2-byte values first.
  const auto allocate = [&]() -> uint8_t* {
    allocate_data(vol, path);
    if (!half) return vol.data.data();
    try {
      halves.resize(size_t(nbytes));
    } catch (const std::bad_alloc&) {
      fail(ErrorCode::VolumeData, path, "cannot allocate " + std::to_string(nbytes) + " bytes for the binary16 voxels");
    }
    return halves.data();
  };
  const std::string layout = std::to_string(nbytes) + " bytes of voxel data (" + std::to_string(dims[0]) + " x " +
                             std::to_string(dims[1]) + " x " + std::to_string(dims[2]) + ", mode " +
                             std::to_string(mode) + ") after the 1024-byte header and NSYMBT = " +
                             std::to_string(nsymbt) + " bytes of extended header";
  f.read_data(offset, nbytes, allocate, layout);
  const Endian order = file_le ? Endian::Little : Endian::Big;
  if (half) {
    if (h.swap) swap_bytes(halves.data(), vol.voxel_count(), 2);
    float* out = reinterpret_cast<float*>(vol.data.data());
    for (size_t n = 0; n < vol.voxel_count(); ++n) {
      uint16_t v;
      std::memcpy(&v, halves.data() + 2 * n, 2);
      const float x = half_to_float(v);
      std::memcpy(out + n, &x, 4);
    }
  } else {
    data_to_host(vol, order);
  }
  return vol;
}

}  // namespace volume_detail
}  // namespace isc

// NIfTI-1 reader: single file "n+1" (.nii, .nii.gz) and "ni1" header/image
// pairs (.hdr + .img). Either byte order, detected from sizeof_hdr.
#include <cmath>
#include <cstdio>
#include <utility>
#include <cstring>
#include <memory>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

constexpr size_t kHeaderSize = 348;

using Header = BinaryHeader<kHeaderSize>;

// Field offsets in the 348-byte header.
enum : size_t {
  kSizeofHdr = 0, kDim = 40, kDatatype = 70, kBitpix = 72, kPixdim = 76, kVoxOffset = 108,
  kSclSlope = 112, kSclInter = 116, kXyztUnits = 123, kDescrip = 148, kQformCode = 252,
  kSformCode = 254, kQuaternB = 256, kSrowX = 280, kMagic = 344,
};

bool type_of_datatype(int dt, VoxelType* t) {
  switch (dt) {
    case 2: *t = VoxelType::U8; return true;
    case 4: *t = VoxelType::I16; return true;
    case 8: *t = VoxelType::I32; return true;
    case 16: *t = VoxelType::F32; return true;
    case 64: *t = VoxelType::F64; return true;
    case 256: *t = VoxelType::I8; return true;
    case 512: *t = VoxelType::U16; return true;
    case 768: *t = VoxelType::U32; return true;
    default: return false;
  }
}


[[noreturn]] void bad_field(const std::string& file, const std::string& field, const std::string& value,
                            const std::string& rule) {
  fail(ErrorCode::VolumeHeader, file, "header field '" + field + "' = " + value + " " + rule);
}

Affine affine_from_header(const Header& h, const std::string& file) {
  const int qform_code = h.i16(kQformCode);
  const int sform_code = h.i16(kSformCode);
  Affine a;
  if (sform_code > 0) {
    static const char* names[3] = {"srow_x", "srow_y", "srow_z"};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double v = h.f32(kSrowX + size_t(16 * r + 4 * c));
        if (!std::isfinite(v)) {
          bad_field(file, std::string(names[r]) + "[" + std::to_string(c) + "]", format_number(v),
                    "is not finite (sform_code = " + std::to_string(sform_code) + ")");
        }
        a.m[r][c] = v;
      }
    }
    if (a.determinant() == 0) {
      fail(ErrorCode::VolumeHeader, file,
           "header fields 'srow_x', 'srow_y', 'srow_z' form a singular matrix (sform_code = " +
               std::to_string(sform_code) + " requires an invertible sform)");
    }
    return a;
  }
  // pixdim[1..3]: zero or non-finite means 1 (as nifti1_io does).
  double d[3];
  for (int i = 0; i < 3; ++i) {
    d[i] = h.f32(kPixdim + size_t(4 * (i + 1)));
    if (d[i] == 0 || !std::isfinite(d[i])) d[i] = 1;
  }
  if (qform_code > 0) {
    static const char* names[6] = {"quatern_b", "quatern_c", "quatern_d", "qoffset_x", "qoffset_y", "qoffset_z"};
    double q[6];
    for (int i = 0; i < 6; ++i) {
      q[i] = h.f32(kQuaternB + size_t(4 * i));
      if (!std::isfinite(q[i])) {
        bad_field(file, names[i], format_number(q[i]), "is not finite (qform_code = " + std::to_string(qform_code) + ")");
      }
    }
    double b = q[0], c = q[1], dd = q[2], qa = 1.0 - (b * b + c * c + dd * dd);
    if (qa < 1e-7) {  // 180-degree rotation: normalise (b, c, d)
      const double n = std::sqrt(b * b + c * c + dd * dd);
      b /= n;
      c /= n;
      dd /= n;
      qa = 0;
    } else {
      qa = std::sqrt(qa);
    }
    const double R[3][3] = {
        {qa * qa + b * b - c * c - dd * dd, 2 * b * c - 2 * qa * dd, 2 * b * dd + 2 * qa * c},
        {2 * b * c + 2 * qa * dd, qa * qa + c * c - b * b - dd * dd, 2 * c * dd - 2 * qa * b},
        {2 * b * dd - 2 * qa * c, 2 * c * dd + 2 * qa * b, qa * qa + dd * dd - c * c - b * b}};
    const double qfac = h.f32(kPixdim) < 0 ? -1.0 : 1.0;
    const double s[3] = {d[0] > 0 ? d[0] : 1.0, d[1] > 0 ? d[1] : 1.0, (d[2] > 0 ? d[2] : 1.0) * qfac};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) a.m[r][k] = R[r][k] * s[k];
      a.m[r][3] = q[3 + r];
    }
    return a;
  }
  return Affine::scale(d[0], d[1], d[2]);
}

}  // namespace

Volume read_nifti(const std::string& path) {
  Header h;
  HeaderedFile f(path, h.b, kHeaderSize, "348-byte NIfTI-1 header");
  const bool gz = f.gzip();

  // Byte order from sizeof_hdr.
  const int32_t sizeof_hdr = h.i32(kSizeofHdr);
  if (sizeof_hdr != 348) {
    h.swap = true;
    const int32_t swapped = h.i32(kSizeofHdr);
    if (swapped != 348) {
      h.swap = false;
      if (sizeof_hdr == 540 || swapped == 540) {
        bad_field(path, "sizeof_hdr", "540", "is NIfTI-2, which is not supported (only NIfTI-1, sizeof_hdr = 348)");
      }
      fail(ErrorCode::VolumeFormat, path,
           "header field 'sizeof_hdr' = " + std::to_string(sizeof_hdr) +
               " is not 348 in either byte order: not a NIfTI-1 file");
    }
  }
  const Endian order = (h.swap != !host_is_little_endian()) ? Endian::Big : Endian::Little;

  // Magic: "n+1\0" single file, "ni1\0" header + image pair.
  const std::string magic(reinterpret_cast<const char*>(h.b + kMagic), 3);
  bool pair = false;
  if (magic == "ni1") {
    pair = true;
  } else if (magic != "n+1") {
    fail(ErrorCode::VolumeFormat, path,
         "header field 'magic' = " + quote(magic) +
             " is neither 'n+1' nor 'ni1' (Analyze 7.5 headers are not supported)",
         int64_t(kMagic));
  }
  std::string data_path = path;
  if (pair) {
    if (gz || !ends_with(path, ".hdr")) {
      bad_field(path, "magic", "'ni1'",
                "declares a .hdr/.img pair, but the file is not an uncompressed .hdr header");
    }
    data_path = path.substr(0, path.size() - 4) + (path[path.size() - 3] == 'H' ? ".IMG" : ".img");
  }

  // Dimensions.
  const int ndim = h.i16(kDim);
  if (ndim < 1 || ndim > 7) bad_field(path, "dim[0]", std::to_string(ndim), "is outside 1..7");
  int64_t dims[3] = {1, 1, 1};
  for (int i = 1; i <= ndim; ++i) {
    const int d = h.i16(kDim + size_t(2 * i));
    const std::string field = "dim[" + std::to_string(i) + "]";
    if (d < 1) bad_field(path, field, std::to_string(d), "is not positive");
    if (i <= 3) {
      dims[i - 1] = d;
    } else if (d != 1) {
      bad_field(path, field, std::to_string(d),
                "is not 1: only 3-D volumes are supported (dim[0] = " + std::to_string(ndim) + ")");
    }
  }
  check_dims(path, "dim", dims);

  // Voxel type.
  const int datatype = h.i16(kDatatype);
  Volume vol;
  if (!type_of_datatype(datatype, &vol.type)) {
    bad_field(path, "datatype", std::to_string(datatype),
              "is not a supported NIfTI-1 datatype (supported: 2,4,8,16,64,256,512,768)");
  }
  const int bitpix = h.i16(kBitpix);
  if (bitpix != voxel_type_bits(vol.type)) {
    bad_field(path, "bitpix", std::to_string(bitpix),
              "does not match datatype " + std::to_string(datatype) + " (" + voxel_type_name(vol.type) +
                  ", " + std::to_string(voxel_type_bits(vol.type)) + " bits)");
  }
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};

  // Data offset.
  const double vox_offset = h.f32(kVoxOffset);
  const double min_offset = pair ? 0.0 : double(kHeaderSize);
  if (!std::isfinite(vox_offset) || vox_offset != std::floor(vox_offset) || vox_offset < min_offset ||
      vox_offset > 4294967296.0) {
    bad_field(path, "vox_offset", format_number(vox_offset),
              std::string("is not an integer in ") + (pair ? "0" : "348") + "..2^32");
  }
  const uint64_t offset = uint64_t(vox_offset);
  const uint64_t nbytes = uint64_t(vol.voxel_count()) * voxel_size(vol.type);

  // Scaling: slope 0 (or not finite) means none.
  const double slope = h.f32(kSclSlope), inter = h.f32(kSclInter);
  if (slope != 0 && std::isfinite(slope)) {
    vol.scale_slope = slope;
    vol.scale_inter = std::isfinite(inter) ? inter : 0.0;
  }

  vol.affine = affine_from_header(h, path);
  switch (h.b[kXyztUnits] & 0x07) {
    case 1: vol.units = "m"; break;
    case 2: vol.units = "mm"; break;
    case 3: vol.units = "um"; break;
    default: break;
  }
  vol.description = h.text(kDescrip, 80);  // free text, not a modality
  vol.source = path;
  vol.format = "nifti";

  // Voxels: after the header, or at the start of the .img of a pair.
  const auto buffer = [&]() {
    allocate_data(vol, path);
    return vol.data.data();
  };
  const std::string layout =
      std::to_string(nbytes) + " bytes of voxel data at vox_offset " + std::to_string(offset);
  if (pair) {
    InputFile img(data_path, data_file_label(path, data_path));
    read_plain_data(img, offset, nbytes, buffer, layout);
  } else {
    f.read_data(offset, nbytes, buffer, layout);
  }
  data_to_host(vol, order);
  return vol;
}

}  // namespace volume_detail
}  // namespace isc

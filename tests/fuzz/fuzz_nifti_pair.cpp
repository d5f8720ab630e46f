// Fuzz target: NIfTI-1 header/image pairs (magic "ni1", a .hdr and its .img;
// libisc/src/volume/nifti.cpp) through the public isc::read_volume on the
// .hdr. The reader finds the image by replacing the header's extension
// (.hdr -> .img, .HDR -> .IMG).
//
// Input layout:
//   0     bit 0: upper-case names input.HDR / input.IMG;
//         bit 1: also read the .img path (not a supported way to open a
//         pair: the reader sniffs the image bytes and must reject or read them
//         as whatever they are);
//         bits 2-4: the kind of .img (fuzz_util.h companion_kind: a regular
//         file, none, a FIFO, a folder)
//   1-2   header length L (u16 little-endian, clamped to what is left)
//   3..   L bytes of .hdr, then the .img (the rest)
// Both files are written to a scratch folder that is emptied first.
//
// Properties: every read either throws isc::Error or gives a consistent
// volume (volume_check.h); a pair that reads gives the same volume as the
// single file ("n+1", vox_offset 352) made of its first 348 header bytes and
// its image data from vox_offset.
#include <cstdint>
#include <cstring>
#include <utility>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "isc/volume.h"
#include "volume_check.h"

namespace {
const char kTarget[] = "fuzz_nifti_pair";

bool same_volume(const isc::Volume& a, const isc::Volume& b) {
  return a.dims == b.dims && a.type == b.type && a.data == b.data &&
         std::memcmp(&a.affine.m, &b.affine.m, sizeof a.affine.m) == 0 && a.scale_slope == b.scale_slope && a.scale_inter == b.scale_inter && a.units == b.units &&
         a.description == b.description;
}

// The single-file equivalent of an accepted pair: magic "n+1", vox_offset 352
// in the header's byte order, the image from the pair's vox_offset on.
void check_single_file(const uint8_t* hdr, const uint8_t* img, size_t img_size, const isc::Volume& pair) {
  std::vector<uint8_t> one(hdr, hdr + 348);
  uint32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, hdr, 4);
  const bool swap = sizeof_hdr != 348;  // the reader accepted it, so it is 348 in one byte order
  float f;
  std::memcpy(&f, hdr + 108, 4);
  if (swap) {
    uint8_t t[4];
    std::memcpy(t, hdr + 108, 4);
    const uint8_t r[4] = {t[3], t[2], t[1], t[0]};
    std::memcpy(&f, r, 4);
  }
  const uint64_t offset = uint64_t(f);  // an integer in 0..2^32: the reader checked it
  const float single = 352.0f;
  uint8_t b[4];
  std::memcpy(b, &single, 4);
  if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
  std::memcpy(&one[108], b, 4);
  std::memcpy(&one[344], "n+1\0", 4);
  one.resize(352, 0);  // extension flags: none
  if (offset < img_size) one.insert(one.end(), img + offset, img + img_size);
  const std::string path = isc_fuzz::write_scratch("single.nii", one.data(), one.size());
  isc::Volume v;
  try {
    v = isc::read_volume(path);
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("a pair reads, its single-file form does not: ") + e.what());
  }
  if (!same_volume(v, pair)) isc_fuzz::fail(kTarget, "a pair and its single-file form read to different volumes");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  isc_fuzz::TwoFiles in;
  if (!isc_fuzz::split_two_files(data, size, &in)) return 0;
  const bool upper = in.flags & 1, via_img = in.flags & 2;
  const isc_fuzz::Companion kind = in.kind;
  const uint8_t* hdr = in.head;
  const size_t hdr_len = in.head_size;
  const uint8_t* img = in.rest;
  const size_t img_len = in.rest_size;

  isc_fuzz::clear_scratch();
  const std::string hdr_path = isc_fuzz::write_scratch(upper ? "input.HDR" : "input.hdr", hdr, hdr_len);
  const std::string img_name = upper ? "input.IMG" : "input.img";
  isc_fuzz::write_companion(kind, img_name, img, img_len);

  bool read_ok = false;
  isc::Volume v;
  try {
    v = isc::read_volume(hdr_path);
    read_ok = true;
  } catch (const isc::Error&) {
  }
  if (read_ok) {
    isc_fuzz::check_volume(kTarget, v);
    const bool gz = hdr_len >= 2 && hdr[0] == 0x1f && hdr[1] == 0x8b;  // read as a .nii.gz
    if (!gz && hdr_len < 348) isc_fuzz::fail(kTarget, "a header shorter than 348 bytes reads");
    if (!gz && std::memcmp(hdr + 344, "ni1", 3) == 0) {
      if (kind != isc_fuzz::Companion::Regular) isc_fuzz::fail(kTarget, "a pair reads without a regular .img file");
      check_single_file(hdr, img, img_len, v);
    }
  }
  if (via_img && kind == isc_fuzz::Companion::Regular) {
    try {
      isc_fuzz::check_volume(kTarget, isc::read_volume(isc_fuzz::write_scratch(img_name, img, img_len)));
    } catch (const isc::Error&) {
    }
  }
  return 0;
}

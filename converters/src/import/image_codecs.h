// JPEG 2000 (ISO/IEC 15444-1) and JPEG-LS (ISO/IEC 14495-1) frames of DICOM
// files (transfer syntaxes 1.2.840.10008.1.2.4.90/.91 and .80/.81), decoded
// by Debian's OpenJPEG and CharLS: the two codecs of compressed CT and MR
// archives besides lossless JPEG (jpeg_lossless.h) and RLE.
#ifndef ISC_CONVERT_IMPORT_IMAGE_CODECS_H
#define ISC_CONVERT_IMPORT_IMAGE_CODECS_H

#include <cstddef>
#include <cstdint>
#include <string>

namespace isc::convert {

// What the stream said about its samples.
struct FrameCodecInfo {
  int precision = 0;     // bits per sample
  bool is_signed = false;
  int near = 0;          // JPEG-LS NEAR (0: lossless)
  bool reversible = true;  // JPEG 2000: the 5-3 wavelet (lossless); false for the 9-7 (lossy)
  int point_transform = 0;  // lossless JPEG Pt: the low Pt bits are dropped
};

// Each decodes the stream data[0 .. size) of one frame into rows x columns
// samples of `bytes` bytes each (1 or 2; little endian, two's complement for
// signed samples) at `out`. The stream must hold exactly one component of
// rows x columns samples of at most 8 * bytes bits; this is checked from its
// header before anything is decoded. Throws isc::Error (VolumeData) whose
// message starts with `where`, names the codec and gives the library's reason;
// `base` is the file offset of data[0].
FrameCodecInfo decode_jpeg2000(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                               uint8_t* out, const std::string& where, size_t base);
FrameCodecInfo decode_jpegls(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                             uint8_t* out, const std::string& where, size_t base);

}  // namespace isc::convert

#endif

// Lossless JPEG (ITU-T T.81 Annex H, process 14: Huffman coding, one
// component, non-hierarchical), the JPEG of most compressed CT and MR files
// (DICOM transfer syntaxes 1.2.840.10008.1.2.4.57 and .70). Written from
// T.81; no JPEG library in Debian 12 decodes it (libjpeg-turbo 2.1 has no
// lossless mode).
#ifndef ISC_CONVERT_IMPORT_JPEG_LOSSLESS_H
#define ISC_CONVERT_IMPORT_JPEG_LOSSLESS_H

#include <cstddef>
#include <cstdint>
#include <string>

namespace isc::convert {

// Decodes the JPEG stream data[0 .. size) of one frame into rows x columns
// samples of `bytes` bytes each (1 or 2; little endian) at `out`. The frame
// header must agree with rows, columns and bytes. Throws isc::Error
// (VolumeData) whose message starts with `where` and gives the byte offset
// base + n of the fault and the rule of T.81 it breaks.
struct JpegLosslessInfo {
  int precision = 0;        // P, bits per sample
  int predictor = 0;        // selection value Ss, 1..7
  int point_transform = 0;  // Pt
};
JpegLosslessInfo decode_jpeg_lossless(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                                      uint8_t* out, const std::string& where, size_t base);

}  // namespace isc::convert

#endif

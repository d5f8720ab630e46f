// DICOM input: one series (CT, MR, PET, ...) of single-frame image files, or
// one enhanced multi-frame file, as a volume. The files are parsed by libisc's own bounded reader (uncompressed
// transfer syntaxes: implicit VR little endian, explicit VR little and big
// endian); compressed files are refused with a message that says how to
// decompress them. Safe for untrusted input: every rule broken throws
// isc::Error naming the file and the attribute or byte offset.
#ifndef ISC_CONVERT_DICOM_H
#define ISC_CONVERT_DICOM_H

#include <string>
#include <vector>

#include "isc/volume.h"

namespace isc::convert {

// True when `path` is a directory, a file whose bytes 128..131 are "DICM"
// (the DICOM file preamble), or a file named *.dcm / *.dicom / *.ima.
bool is_dicom_input(const std::string& path);

// One series of image files found under a path.
struct DicomSeries {
  std::string uid;                 // SeriesInstanceUID (0020,000E)
  std::string description;         // SeriesDescription (0008,103E), may be empty
  std::string modality;            // Modality (0008,0060), may be empty
  std::vector<std::string> files;  // its image files (with pixel data), in path order
};

// The image series under `path`, by SeriesInstanceUID. A directory is searched
// recursively; for a single file, its own directory is searched and only the
// file's series is returned. Files that are not DICOM are passed over.
std::vector<DicomSeries> find_dicom_series(const std::string& path);

struct DicomReadOptions {
  // The series to read; empty: the only one there is (several are an error
  // that lists them).
  std::string series_uid;
};

// One series as a volume:
// - a multi-frame file (alone in its series) gives each frame's geometry and
//   rescale in its functional groups (PS3.3 C.7.6.16), per frame or shared;
// - slices ordered by ImagePositionPatient along the normal of
//   ImageOrientationPatient (file names and InstanceNumber do not matter);
//   they must share rows, columns, orientation, pixel spacing and pixel
//   format, and be evenly spaced (within 1 % of the spacing);
// - x = column, y = row, z = slice; the affine maps them to RAS millimetres,
//   i.e. DICOM's patient coordinates (LPS) with x and y negated, as NIfTI and
//   dcm2niix have it; a gantry tilt gives a sheared affine, not a resampling;
// - values in stored units (the pixel data), RescaleSlope/RescaleIntercept in
//   scale_slope/scale_inter; when they differ between slices (some PET
//   series), the values are converted to f32 physical units instead.
Volume read_dicom_series(const std::string& path, const DicomReadOptions& options = {});

}  // namespace isc::convert

#endif

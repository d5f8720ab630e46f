// libisc error type: one code per rule. See spec/isc-format.md §12 for the
// list of format rules and the code each one maps to.
#ifndef ISC_ERROR_H
#define ISC_ERROR_H

#include <cstdint>
#include <stdexcept>
#include <string>

namespace isc {

enum class ErrorCode : int {
  // Environment and arguments
  Io = 1,               // cannot open, read, write or rename a file
  OutputExists,         // output exists and overwrite was not requested
  InvalidArgument,      // an API or CLI argument is out of its range
  // Volume readers (libisc/src/volume)
  VolumeFormat,         // unknown or undetectable volume format
  VolumeHeader,         // malformed or unsupported header field
  VolumeData,           // voxel data truncated, undecodable or inconsistent
  // Container rules (spec §3, §4)
  BadMagic,             // §3
  UnsupportedVersion,   // §3
  HeaderReserved,       // §3 reserved header field not zero
  Truncated,            // §4 input ends inside a structure
  ChunkLength,          // §4 chunk length over 2^31-1 (running past the input is Truncated)
  ChunkCrc,             // §4 CRC-32 mismatch
  ChunkOrder,           // §4.2 GRID first, one GRID, ENDF last, one meta
  UnknownCriticalChunk, // §4.1
  TrailingBytes,        // §4.2 bytes after ENDF
  ChunkSize,            // §4.2 (ENDF), §5, §6 payload size differs from the structure
  // Grid (§5)
  GridDims,             // §5 dims out of range or over the limits of §9
  GridVoxelType,        // §5 unknown voxel type code
  GridAffine,           // §5 affine not finite or singular
  GridRange,            // §5 value range not finite or min > max
  GridReserved,         // §5 reserved bits or fields not zero
  // Surface (§6)
  SurfaceIsovalue,      // §6 isovalue not finite
  SurfaceTbits,         // §6 m outside 1..16
  UnsupportedCodec,     // §6.1 codec id not implemented or reserved
  SurfaceReserved,      // §6 reserved bits or fields not zero
  SurfaceCounts,        // §6 counts over the limits of §9 or inconsistent
  StreamSize,           // §6.3 stream sizes inconsistent with counts
  StreamCorrupt,        // §6.1 compressed stream does not decode to exactly its raw size
  OctreeTruncated,      // §10.1 octree bits run out
  OctreePadding,        // §10.1 octree stream longer than needed or padding bits set
  OctreeCount,          // §10.1 octree yields a number of points other than point_count
  SymbolRange,          // §10.2 symbol outside 1..7
  SymbolOutsideGrid,    // §10.2 symbol names an edge that leaves the grid
  TValueRange,          // §10.3 t-value >= 2^m
  EdgeSetInconsistent,  // §10.4 no sign field produces the edge set
  TriangleCount,        // §11 polygonization yields another number of triangles
  // Metadata (§7)
  MetaFormat,           // §7 malformed key/value text or invalid UTF-8
};

const char* error_code_name(ErrorCode code);

class Error : public std::runtime_error {
 public:
  // `offset` is the byte offset in the file, or -1 when not applicable.
  Error(ErrorCode code, const std::string& message, int64_t offset = -1)
      : std::runtime_error(message), code_(code), offset_(offset) {}
  ErrorCode code() const { return code_; }
  int64_t offset() const { return offset_; }

 private:
  ErrorCode code_;
  int64_t offset_;
};

}  // namespace isc

#endif  // ISC_ERROR_H

#include "isc/error.h"

namespace isc {

const char* error_code_name(ErrorCode code) {
  switch (code) {
#define ISC_NAME(x) case ErrorCode::x: return #x;
    ISC_NAME(Io) ISC_NAME(OutputExists) ISC_NAME(InvalidArgument) ISC_NAME(VolumeFormat) ISC_NAME(VolumeHeader)
    ISC_NAME(VolumeData) ISC_NAME(BadMagic) ISC_NAME(UnsupportedVersion) ISC_NAME(HeaderReserved) ISC_NAME(Truncated)
    ISC_NAME(ChunkLength) ISC_NAME(ChunkCrc) ISC_NAME(ChunkOrder) ISC_NAME(UnknownCriticalChunk) ISC_NAME(TrailingBytes)
    ISC_NAME(ChunkSize) ISC_NAME(GridDims) ISC_NAME(GridVoxelType) ISC_NAME(GridAffine) ISC_NAME(GridRange)
    ISC_NAME(GridReserved) ISC_NAME(SurfaceIsovalue) ISC_NAME(SurfaceTbits) ISC_NAME(UnsupportedCodec)
    ISC_NAME(SurfaceReserved) ISC_NAME(SurfaceCounts) ISC_NAME(StreamSize) ISC_NAME(StreamCorrupt)
    ISC_NAME(OctreeTruncated) ISC_NAME(OctreePadding) ISC_NAME(OctreeCount) ISC_NAME(SymbolRange)
    ISC_NAME(SymbolOutsideGrid) ISC_NAME(TValueRange) ISC_NAME(EdgeSetInconsistent) ISC_NAME(TriangleCount)
    ISC_NAME(MetaFormat)
#undef ISC_NAME
  }
  return "Unknown";
}

}  // namespace isc

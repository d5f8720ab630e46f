// libisc — compressed isosurfaces of regular-grid volumes.
//
// Public API. Data flows one way:
//   volume -> code list -> streams -> container (encode)
//   container -> streams -> code list -> signs -> mesh (decode)
//
// Every function reports failure by throwing isc::Error (never by return
// codes, never by aborting). Error::code() names the spec rule that failed;
// Error::what() is a message naming the file, the field or byte offset and
// the rule. All readers in this header are safe for untrusted input: sizes
// are checked against spec/isc-format.md §9 (limits) and against the input
// length before anything is allocated.
#ifndef ISC_ISC_H
#define ISC_ISC_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "isc/error.h"
#include "isc/volume.h"

namespace isc {

// Format version implemented by this library. tests/test_spec_version.cpp
// fails when spec/isc-format.md says otherwise.
inline constexpr int kFormatVersionMajor = 1;
inline constexpr int kFormatVersionMinor = 0;
// Library version (semantic versioning, independent of the format version).
inline constexpr const char* kLibraryVersion = "0.1.0";

// §6: stream codecs. 1 = deflate (§6.1), 2 = context, the context-modelling
// adaptive binary range coder with t-value prediction (§6.4).
enum class Codec : uint8_t { Deflate = 1, Context = 2 };
// Codec of new files (isc encode --codec, EncodeOptions::codec).
inline constexpr Codec kDefaultCodec = Codec::Context;
const char* codec_name(Codec c);

// §5: the grid shared by all surfaces of a file.
struct Grid {
  std::array<uint32_t, 3> dims{0, 0, 0};  // coded grid points per axis (x, y, z)
  VoxelType voxel_type = VoxelType::U8;   // type of the source volume
  bool padded = false;  // §5: the source volume is this grid less one layer per side (--close)
  Affine affine;        // grid index (i, j, k) -> world coordinates
  double value_min = 0, value_max = 0;  // value range of the source volume (stored units)
};

// §6: one isosurface, still compressed.
struct Surface {
  double isovalue = 0;      // in stored units of the source volume
  int tbits = 8;            // m, 1..16
  Codec codec = Codec::Deflate;
  bool origin_inside = false;  // §6.2 orientation bit: v(0,0,0) >= isovalue
  bool voxel_values = false;   // §6.4.8: codec 2 stream 2 holds the end points' voxel values
  uint32_t point_count = 0;    // code-list points
  uint32_t edge_count = 0;     // crossed edges = decoded vertices (§11)
  uint32_t triangle_count = 0; // decoded triangles
  // §6.3 streams in order: octree bits, edge symbols, t-values.
  std::array<uint32_t, 3> raw_size{0, 0, 0};  // uncompressed bytes
  std::array<std::vector<uint8_t>, 3> stream; // compressed bytes
  // File offset of each stream's first byte when read from a file (-1 in
  // memory); decoders report errors inside a stream at these offsets.
  std::array<int64_t, 3> stream_offset{-1, -1, -1};
  size_t chunk_bytes() const;                 // bytes of the whole SURF chunk in a file
};

struct AncillaryChunk {
  std::array<char, 4> type{};
  std::vector<uint8_t> payload;
};

// An .isc file in memory.
struct File {
  Grid grid;
  std::vector<Surface> surfaces;
  // §7 meta chunk: ordered key/value pairs (keys [a-z0-9_]+, values UTF-8).
  std::vector<std::pair<std::string, std::string>> metadata;
  // Unknown ancillary chunks met while reading; kept and written back.
  std::vector<AncillaryChunk> ancillary;
  // Name used in error messages (the path it was read from); not stored.
  std::string name;
};

// ---- Container I/O (§3, §4) -------------------------------------------------
// `name` is used in error messages only.
File read_buffer(const uint8_t* data, size_t size, const std::string& name = "<memory>");
File read_file(const std::string& path);
std::vector<uint8_t> write_buffer(const File& file);

struct WriteOptions {
  bool overwrite = false;  // replace an existing file (CLI: --force)
};
// Atomic: writes PATH.tmp-XXXXXX in the same folder, then renames.
void write_file(const std::string& path, const File& file, const WriteOptions& options = {});

// ---- Encoder (§8) -----------------------------------------------------------
inline constexpr int kDefaultTbits = 8;

struct EncodeOptions {
  std::vector<double> isovalues;  // stored units; at least one
  int tbits = kDefaultTbits;      // m = 1..16
  Codec codec = kDefaultCodec;    // §6: deflate (1) or context (2)
  bool close = false;             // pad with one layer below every isovalue
  int deflate_level = 9;          // zlib level 1..9 (codec 1 only)
  // Codec 2 with voxels of at most 16 bits: also code stream 2 as the voxel
  // values at the ends of the crossed edges (§6.4.8) and keep it when shorter.
  bool voxel_values = true;
  std::vector<std::pair<std::string, std::string>> metadata;
};
File encode(const Volume& volume, const EncodeOptions& options);

// ---- Decoder (§10, §11) -----------------------------------------------------
struct Mesh {
  std::vector<float> positions;     // x0 y0 z0 x1 ... world coordinates
  std::vector<uint32_t> triangles;  // a0 b0 c0 a1 ... counter-clockwise seen from outside
  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
};

// Decodes surface `index` of `file` into the canonical mesh of §11.
Mesh decode(const File& file, size_t index);

// decode(file, i) for each i of `indices`, in that order, on up to one thread
// per core (the surfaces of a file are independent, §6). Throws what decode()
// throws for the first failing surface in `indices`, as decoding them one
// after the other would.
std::vector<Mesh> decode_surfaces(const File& file, const std::vector<size_t>& indices);

// True when m >= the bit depth of the integer voxel type (§8.2: the seed's
// lossless setting). Always false for float types.
bool tbits_reach_voxel_depth(VoxelType type, int tbits);

}  // namespace isc

#endif  // ISC_ISC_H

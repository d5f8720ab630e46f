// The conformance suite of the .isc format: valid vectors with the meshes a
// decoder must produce, invalid vectors named after the rule they break, and
// manifest.json describing both. See conformance/README.md.
#ifndef ISC_CONFORMANCE_GENERATE_H
#define ISC_CONFORMANCE_GENERATE_H

#include <cstdint>
#include <string>
#include <vector>

#include "isc/isc.h"

namespace isc::conformance {

struct OutputFile {
  std::string path;  // relative to the output folder: "valid/x.isc", "invalid/y.isc", "manifest.json"
  std::vector<uint8_t> bytes;
};

// Every file of the suite, manifest.json last. Deterministic: the same bytes
// on every run (given the same zlib). Before returning, checks that every
// valid vector reads and decodes and that every invalid vector fails at the
// stated stage with the stated error; throws std::runtime_error otherwise.
std::vector<OutputFile> generate();

// The bytes hashed for manifest "sha256": u32 vertex count, u32 triangle
// count, positions as f32 (x, y, z per vertex), triangle indices as u32; all
// little-endian.
std::vector<uint8_t> canonical_mesh_bytes(const Mesh& mesh);

}  // namespace isc::conformance

#endif

// Fuzz target: the PLY reader (converters/src/import/ply_reader.cpp:
// ASCII and binary of either byte order, extra properties and elements) through
// import_mesh on a scratch file input.ply. Any input must either throw
// isc::Error or give a consistent mesh (import_check.h).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "import_check.h"
#include "isc/convert/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = isc_fuzz::write_scratch("input.ply", data, size);
  isc::convert::ImportedMesh m;
  try {
    m = isc::convert::import_mesh(path);
  } catch (const isc::Error&) {
    return 0;
  }
  isc_fuzz::check_imported("fuzz_ply", m);
  return 0;
}

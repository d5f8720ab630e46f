// Fuzz target: the STL reader (converters/src/import/stl_reader.cpp), binary
// and ASCII, from memory through read_stl_bytes, the function the file reader
// calls after loading the bytes. Any input must either throw isc::Error or
// give a consistent triangle soup (import_check.h) whose vertices are the
// distinct corner positions.
#include <cstdint>
#include <cstring>
#include <set>
#include <tuple>

#include "fuzz_util.h"
#include "import/import_internal.h"
#include "import_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  isc::convert::ImportedMesh m;
  try {
    m = isc::convert::detail::read_stl_bytes(data, size, "input.stl");
  } catch (const isc::Error&) {
    return 0;
  }
  isc_fuzz::check_imported("fuzz_stl", m);
  // Welding: no two vertices at the same position (+0 and -0 being one).
  std::set<std::tuple<float, float, float>> seen;
  const auto& p = m.mesh.positions;
  for (size_t v = 0; v + 2 < p.size(); v += 3) {
    if (!seen.insert({p[v] + 0.0f, p[v + 1] + 0.0f, p[v + 2] + 0.0f}).second) {
      isc_fuzz::fail("fuzz_stl", "two vertices at one position: corners were not welded");
    }
  }
  return 0;
}

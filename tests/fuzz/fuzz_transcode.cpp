// Fuzz target: the mesh -> .isc transcoder (converters/src/transcode), in two
// modes chosen by bit 0 of byte 0.
//
// Mode 0, exact round trip. The input is a small u8 volume:
//   bytes 1..3  dims - 2 (mod 11: 2..12 points per axis)
//   byte 4      m - 1 (mod 15: m = 1..15; see below)
//   bytes 5..7  the isovalue: the value of voxel (u16 index) plus (i8 offset) / 32
//   the rest    voxel bytes (zero-filled when short)
// libisc encodes the surface and decodes its mesh, and the transcoder re-codes
// that mesh on the volume's grid (given as hints). Properties: the transcoder
// accepts it; the file it makes decodes to the same positions and triangles,
// bit for bit; no cell's topology differs from the input's. Not m = 16: its
// crossing at q = 0 lies 2^-17 from the grid point, and at coordinates of 8
// to 16 that is the transcoder's point tolerance (8 float32 ulps of the
// largest coordinate, grid_infer.cpp), so the vertex is read as one on the
// grid point (the fuzzer's first finding; README, converters).
//
// Mode 1, any mesh. The rest of the input is OBJ text. When it imports and
// its inferred grid is small (at most 2^20 points, so that a run stays small),
// the transcoder either declines with a reason that names the mesh, throws
// isc::Error, or returns a file that writes, reads back and decodes to the
// triangle count its header states.
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "fuzz_util.h"
#include "import/import_internal.h"
#include "isc/convert/mesh_to_isc.h"
#include "isc/isc.h"
#include "transcode/transcode.h"

namespace {

const char kTarget[] = "fuzz_transcode";
using isc::convert::ImportedMesh;
using isc::convert::ToIscOptions;
using isc::convert::ToIscReport;

void round_trip(const uint8_t* data, size_t size) {
  size_t pos = 0;
  const auto byte = [&] { return pos < size ? data[pos++] : uint8_t(0); };
  isc::Volume vol;
  for (int a = 0; a < 3; ++a) vol.dims[a] = uint32_t(byte() % 11) + 2;
  vol.type = isc::VoxelType::U8;
  const int m = byte() % 15 + 1;
  const uint16_t index = uint16_t(byte() | (byte() << 8));
  const int8_t offset = int8_t(byte());
  vol.data.assign(vol.voxel_count(), 0);
  for (uint8_t& x : vol.data) x = byte();
  vol.source = "fuzz-volume";
  isc::EncodeOptions eo;
  eo.tbits = m;
  eo.isovalues = {vol.value(index % vol.voxel_count()) + offset / 32.0};
  ImportedMesh in;
  try {
    in.mesh = isc::decode(isc::encode(vol, eo), 0);
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("libisc does not encode and decode the volume: ") + e.what());
  }
  if (in.mesh.triangles.empty()) return;  // nothing to transcode
  in.source = "decoded";
  ToIscOptions opt;
  opt.tbits = m;
  opt.grid = isc::convert::detail::grid_hint_of(vol);
  ToIscReport rep;
  std::optional<isc::File> f;
  try {
    f = isc::convert::detail::transcode(in, opt, &rep);
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("transcode throws on an exact marching-cubes mesh: ") + e.what());
  }
  if (!f) isc_fuzz::fail(kTarget, "transcode declines an exact marching-cubes mesh: " + rep.why);
  if (rep.topology_differences != 0)
    isc_fuzz::fail(kTarget, std::to_string(rep.topology_differences) + " cells differ in topology");
  isc::Mesh again;
  try {
    again = isc::decode(*f, 0);
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("the transcoded file does not decode: ") + e.what());
  }
  if (again.positions != in.mesh.positions) isc_fuzz::fail(kTarget, "the transcoded file decodes to other positions");
  if (again.triangles != in.mesh.triangles) isc_fuzz::fail(kTarget, "the transcoded file decodes to other triangles");
}

void any_mesh(const uint8_t* data, size_t size) {
  ImportedMesh in;
  try {
    in = isc::convert::detail::read_obj_text(std::string(reinterpret_cast<const char*>(data), size), "input.obj");
  } catch (const isc::Error&) {
    return;
  }
  // The grid the transcoder would infer: skip huge ones (memory is per grid point).
  isc::convert::detail::Big<double> xyz(in.mesh.positions.size());
  for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = double(in.mesh.positions[i]);
  const isc::convert::detail::GridFit fit =
      isc::convert::detail::fit_grid(xyz, in.mesh.triangles, isc::convert::GridHint{}, true);
  if (!fit.ok || uint64_t(fit.dims[0]) * fit.dims[1] * fit.dims[2] > (uint64_t(1) << 20)) return;
  ToIscReport rep;
  std::optional<isc::File> f;
  try {
    f = isc::convert::detail::transcode(in, ToIscOptions{}, &rep);
  } catch (const isc::Error&) {
    return;
  }
  if (!f) {
    if (rep.why.find("input.obj") == std::string::npos) isc_fuzz::fail(kTarget, "a refusal does not name the mesh: " + rep.why);
    return;
  }
  try {
    const std::vector<uint8_t> bytes = isc::write_buffer(*f);
    const isc::File back = isc::read_buffer(bytes.data(), bytes.size(), "transcoded.isc");
    const isc::Mesh mesh = isc::decode(back, 0);
    if (mesh.triangle_count() != back.surfaces[0].triangle_count) isc_fuzz::fail(kTarget, "triangle count");
  } catch (const isc::Error& e) {
    isc_fuzz::fail(kTarget, std::string("a transcoded file is not valid: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if (data[0] & 1)
    any_mesh(data + 1, size - 1);
  else
    round_trip(data + 1, size - 1);
  return 0;
}

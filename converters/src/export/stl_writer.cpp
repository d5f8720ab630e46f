// Binary STL writer (see mesh_export.h for the exact layout): the format of
// 3D printing and surgical planning software, which takes its triangles one
// by one with an outward facet normal each.
#include <cmath>
#include <cstring>
#include <string>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

using isc::detail::put_f32_le;  // util/text_out.h
using isc::detail::put_u32_le;

// The unit normal of triangle (a, b, c) by the right-hand rule, in binary64
// from the float32 corners; (0, 0, 0) for a triangle of zero area.
void facet_normal(const float* a, const float* b, const float* c, float out[3]) {
  const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int k = 0; k < 3; ++k) out[k] = len > 0 && std::isfinite(len) ? float(n[k] / len) : 0.0f;
}

}  // namespace

void write_stl(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary) {
  uint64_t total = 0;
  for (const PreparedMesh& m : p.meshes) total += m.triangle_count();
  if (total > 0xFFFFFFFFull) {
    throw Error(ErrorCode::InvalidArgument,
                out_path + ": " + std::to_string(total) + " triangles, more than binary STL's 2^32 - 1");
  }
  // 80-byte header: not starting with "solid", which readers take for ASCII STL.
  std::string header = std::string("binary STL, libisc ") + isc::kLibraryVersion + ":";
  for (const PreparedMesh& m : p.meshes) header += " " + sanitize_utf8(m.name);
  if (header.size() > 80) header.resize(80);
  header.resize(80, ' ');
  isc::detail::AtomicWriter writer(out_path, options.overwrite);
  TextBuffer out(writer);
  out.put(header);
  {
    char* q = out.record();
    q = put_u32_le(q, uint32_t(total));
    out.commit(q);
  }
  for (const PreparedMesh& m : p.meshes) {
    const float* pos = m.positions();
    const uint32_t* tri = m.triangles();
    const size_t nt = m.triangle_count();
    for (size_t t = 0; t < nt; ++t) {
      const float* a = pos + 3 * size_t(tri[3 * t]);
      const float* b = pos + 3 * size_t(tri[3 * t + 1]);
      const float* c = pos + 3 * size_t(tri[3 * t + 2]);
      float n[3];
      facet_normal(a, b, c, n);
      char* q = out.record();
      for (const float* v : {static_cast<const float*>(n), a, b, c}) {
        q = put_f32_le(q, v[0]);
        q = put_f32_le(q, v[1]);
        q = put_f32_le(q, v[2]);
      }
      *q++ = 0;  // attribute byte count
      *q++ = 0;
      out.commit(q);
    }
    summary->objects.push_back({sanitize_utf8(m.name), m.source, m.vertex_count(), nt});
  }
  out.flush();
  writer.commit();
  summary->files.push_back(out_path);
}

}  // namespace isc::convert::detail

// Wavefront OBJ writer (see mesh_export.h for the exact layout).
#include <string>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

// OBJ names end at white space.
std::string obj_name(const std::string& name) {
  std::string s = sanitize_utf8(name);
  for (char& c : s) {
    if (c == ' ' || c == '\t') c = '_';
  }
  return s.empty() ? std::string("_") : s;
}

inline char* put_face_vertex(char* p, uint64_t v, bool normals) {
  p = put_uint(p, v);
  if (normals) {
    *p++ = '/';
    *p++ = '/';
    p = put_uint(p, v);
  }
  return p;
}

}  // namespace

void write_obj(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary) {
  isc::detail::AtomicWriter writer(out_path, options.overwrite);
  TextBuffer out(writer);
  out.put(std::string("# libisc ") + isc::kLibraryVersion + "\n");
  uint64_t base = 1;  // OBJ indices are 1-based and run on across objects
  for (const PreparedMesh& m : p.meshes) {
    const std::string name = obj_name(m.name);
    const size_t nv = m.vertex_count(), nt = m.triangle_count();
    out.put("o " + name + "\n");
    const float* pos = m.positions();
    for (size_t v = 0; v < nv; ++v) {
      char* p = out.record();
      p = put_text(p, "v ", 2);
      p = put_vec3(p, pos + 3 * v);
      *p++ = '\n';
      out.commit(p);
    }
    const bool normals = !m.normals.empty();
    for (size_t v = 0; normals && v < nv; ++v) {
      char* p = out.record();
      p = put_text(p, "vn ", 3);
      p = put_vec3(p, m.normals.data() + 3 * v);
      *p++ = '\n';
      out.commit(p);
    }
    const uint32_t* tri = m.triangles();
    for (size_t t = 0; t < nt; ++t) {
      char* p = out.record();
      p = put_text(p, "f ", 2);
      p = put_face_vertex(p, base + tri[3 * t], normals);
      *p++ = ' ';
      p = put_face_vertex(p, base + tri[3 * t + 1], normals);
      *p++ = ' ';
      p = put_face_vertex(p, base + tri[3 * t + 2], normals);
      *p++ = '\n';
      out.commit(p);
    }
    base += nv;
    summary->objects.push_back({name, m.source, nv, nt});
  }
  out.flush();
  writer.commit();
  summary->files.push_back(out_path);
}

}  // namespace isc::convert::detail

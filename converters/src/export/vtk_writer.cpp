// VTK legacy POLYDATA writer (see mesh_export.h for the exact layout): the
// model format of 3D Slicer and what VTK, ParaView, PyVista, MeVisLab and
// three.js's VTKLoader read. BINARY: big-endian float32 points and int32
// cells, so the positions are exactly the decoded float32 ones.
#include <cmath>
#include <string>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

using isc::detail::put_f32_be;  // util/text_out.h
using isc::detail::put_f64_be;
using isc::detail::put_u32_be;

}  // namespace

void write_vtk(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary) {
  uint64_t points = 0, triangles = 0;
  for (const PreparedMesh& m : p.meshes) {
    points += m.vertex_count();
    triangles += m.triangle_count();
  }
  // POLYGONS counts 4 int32 per triangle: the size field is an int.
  if (points > 0x7FFFFFFFull || 4 * triangles > 0x7FFFFFFFull) {
    throw Error(ErrorCode::InvalidArgument, out_path + ": " + std::to_string(points) + " points and " +
                                                std::to_string(triangles) +
                                                " triangles, more than a legacy VTK file's int32 counts allow");
  }
  // The title line: at most 255 characters (VTK reads 256 with its end).
  std::string title = std::string("libisc ") + isc::kLibraryVersion + ":";
  for (const PreparedMesh& m : p.meshes) title += " " + sanitize_utf8(m.name);
  for (char& c : title)
    if (c == '\n' || c == '\r') c = ' ';
  if (title.size() > 255) title.resize(255);

  isc::detail::AtomicWriter writer(out_path, options.overwrite);
  TextBuffer out(writer);
  out.put("# vtk DataFile Version 3.0\n" + title + "\nBINARY\nDATASET POLYDATA\nPOINTS " + std::to_string(points) +
          " float\n");
  for (const PreparedMesh& m : p.meshes) {
    const float* pos = m.positions();
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      char* q = out.record();
      q = put_f32_be(q, pos[3 * v]);
      q = put_f32_be(q, pos[3 * v + 1]);
      out.commit(put_f32_be(q, pos[3 * v + 2]));
    }
  }
  out.put("\nPOLYGONS " + std::to_string(triangles) + " " + std::to_string(4 * triangles) + "\n");
  uint32_t base = 0;
  for (const PreparedMesh& m : p.meshes) {
    const uint32_t* tri = m.triangles();
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      char* q = out.record();
      q = put_u32_be(q, 3);
      q = put_u32_be(q, base + tri[3 * t]);
      q = put_u32_be(q, base + tri[3 * t + 1]);
      out.commit(put_u32_be(q, base + tri[3 * t + 2]));
    }
    base += uint32_t(m.vertex_count());
  }
  out.put("\n");
  if (options.normals) {
    out.put("POINT_DATA " + std::to_string(points) + "\nNORMALS Normals float\n");
    for (const PreparedMesh& m : p.meshes) {
      for (size_t v = 0; v < m.vertex_count(); ++v) {
        char* q = out.record();
        q = put_f32_be(q, m.normals[3 * v]);
        q = put_f32_be(q, m.normals[3 * v + 1]);
        out.commit(put_f32_be(q, m.normals[3 * v + 2]));
      }
    }
    out.put("\n");
  }
  // Which object each triangle belongs to (ParaView's Threshold, Slicer's
  // scalars), and its isovalue when known.
  bool known = !p.meshes.empty();
  for (const PreparedMesh& m : p.meshes) known = known && !std::isnan(m.isovalue);
  out.put("CELL_DATA " + std::to_string(triangles) + "\nSCALARS surface int 1\nLOOKUP_TABLE default\n");
  for (size_t k = 0; k < p.meshes.size(); ++k) {
    for (size_t t = 0; t < p.meshes[k].triangle_count(); ++t) {
      char* q = out.record();
      out.commit(put_u32_be(q, uint32_t(k)));
    }
  }
  out.put("\n");
  if (known) {
    out.put("FIELD FieldData 1\nisovalue 1 " + std::to_string(triangles) + " double\n");
    for (const PreparedMesh& m : p.meshes) {
      for (size_t t = 0; t < m.triangle_count(); ++t) {
        char* q = out.record();
        out.commit(put_f64_be(q, m.isovalue));
      }
    }
    out.put("\n");
  }
  for (const PreparedMesh& m : p.meshes) {
    summary->objects.push_back({sanitize_utf8(m.name), m.source, m.vertex_count(), m.triangle_count()});
  }
  out.flush();
  writer.commit();
  summary->files.push_back(out_path);
}

}  // namespace isc::convert::detail

// VRML97 writer (ISO/IEC 14772-1:1997): one DEF'd Shape with an
// IndexedFaceSet per object. See mesh_export.h for the exact layout.
#include <cstring>
#include <string>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

// ISO/IEC 14772-1 §5.1.2 (IdFirstChar, IdRestChars): these ASCII characters
// may not appear in a name; digits, '+' and '-' may, but not first.
bool vrml_forbidden(unsigned char c, bool first) {
  if (c <= 0x20 || c == 0x7f) return true;
  if (std::strchr("\"#',.[\\]{}", c) != nullptr) return true;
  return first && ((c >= '0' && c <= '9') || c == '+' || c == '-');
}

std::string vrml_name(const std::string& name) {
  std::string s = sanitize_utf8(name);
  if (s.empty()) return "_";
  if (s[0] >= '0' && s[0] <= '9') s.insert(0, 1, '_');  // keep the digits: "_50", not "_0"
  for (size_t i = 0; i < s.size(); ++i) {
    if (vrml_forbidden(static_cast<unsigned char>(s[i]), i == 0)) s[i] = '_';
  }
  static const char* const kKeywords[] = {"DEF",  "EXTERNPROTO", "FALSE",    "IS",       "NULL",        "PROTO",
                                          "ROUTE", "TO",          "TRUE",     "USE",      "eventIn",     "eventOut",
                                          "exposedField", "field"};
  for (const char* k : kKeywords) {
    if (s == k) return s + "_";
  }
  return s;
}

void put_vec3_list(TextBuffer& out, const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    char* p = out.record();
    p = put_text(p, "        ", 8);
    p = put_vec3(p, v + 3 * i);
    p = put_text(p, ",\n", 2);
    out.commit(p);
  }
}

}  // namespace

void write_vrml(const Prepared& p, const std::string& out_path, const ExportOptions& options,
                ExportSummary* summary) {
  isc::detail::AtomicWriter writer(out_path, options.overwrite);
  TextBuffer out(writer);
  // The header line must come first, exactly (§4.2.1).
  out.put(std::string("#VRML V2.0 utf8\n# libisc ") + isc::kLibraryVersion + "\n");
  const std::vector<Appearance> look = appearances(p, options);
  for (size_t k = 0; k < p.meshes.size(); ++k) {
    const PreparedMesh& m = p.meshes[k];
    const std::string name = vrml_name(m.name);
    const size_t nv = m.vertex_count(), nt = m.triangle_count();
    // The Material of mesh_export.h's appearance: sRGB, and transparency only when see-through.
    const Appearance& a = look[k];
    char transparency[48] = "";
    if (a.opacity < 1) std::snprintf(transparency, sizeof transparency, " transparency %.9g", 1.0 - a.opacity);
    char appearance[160];
    std::snprintf(appearance, sizeof appearance,
                  " Shape {\n  appearance Appearance { material Material { diffuseColor %.3f %.3f %.3f%s } }\n",
                  a.srgb[0], a.srgb[1], a.srgb[2], transparency);
    out.put("DEF " + name);
    out.put(appearance);
    out.put(
        "  geometry IndexedFaceSet {\n"
        "    ccw TRUE\n"
        "    solid FALSE\n"
        "    coord Coordinate {\n"
        "      point [\n");
    put_vec3_list(out, m.positions(), nv);
    out.put(
        "      ]\n"
        "    }\n"
        "    coordIndex [\n");
    const uint32_t* tri = m.triangles();
    for (size_t t = 0; t < nt; ++t) {
      char* p = out.record();
      p = put_text(p, "      ", 6);
      p = put_uint(p, tri[3 * t]);
      p = put_text(p, ", ", 2);
      p = put_uint(p, tri[3 * t + 1]);
      p = put_text(p, ", ", 2);
      p = put_uint(p, tri[3 * t + 2]);
      p = put_text(p, ", -1,\n", 6);
      out.commit(p);
    }
    out.put("    ]\n");
    if (!m.normals.empty()) {
      out.put(
          "    normal Normal {\n"
          "      vector [\n");
      put_vec3_list(out, m.normals.data(), nv);
      out.put(
          "      ]\n"
          "    }\n"
          "    normalPerVertex TRUE\n");
    }
    out.put(
        "  }\n"
        "}\n");
    summary->objects.push_back({name, m.source, nv, nt});
  }
  out.flush();
  writer.commit();
  summary->files.push_back(out_path);
}

}  // namespace isc::convert::detail

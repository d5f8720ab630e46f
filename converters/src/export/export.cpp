// Mesh export: format selection, object names, checks, scaling and normals,
// shared by the glTF, OBJ and VRML writers (gltf_writer.cpp, obj_writer.cpp,
// vrml_writer.cpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>
#include <string>

#include "util/path.h"
#include "export/export_internal.h"
#include "isc/convert/mesh_export.h"
#include "util/atomic_file.h"

namespace isc::convert {
namespace {

using isc::detail::lower_extension;  // util/path.h

[[noreturn]] void invalid(const std::string& message) { throw Error(ErrorCode::InvalidArgument, message); }

ExportFormat format_or_throw(const std::string& path) {
  ExportFormat f;
  if (export_format_from_path(path, &f)) return f;
  const std::string ext = lower_extension(path);
  if (ext.empty()) {
    invalid(path + ": no file extension to choose the mesh format by; supported: " + supported_export_extensions());
  }
  invalid(path + ": unsupported mesh format '" + path.substr(path.size() - ext.size()) +
          "'; supported: " + supported_export_extensions());
}

// Fails before any decoding when an output is there and may not be replaced.
void check_outputs_absent(const std::string& out_path, const ExportOptions& options) {
  if (options.overwrite) return;
  for (const std::string& path : export_output_paths(out_path, options)) isc::detail::check_output_absent(path);
}

void check_scale(double scale) {
  if (!std::isfinite(scale) || !(scale > 0)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", scale);
    invalid(std::string("scale ") + buf + ": must be a finite number greater than 0");
  }
}

void check_appearance(const ExportOptions& options) {
  if (!(options.opacity > 0 && options.opacity <= 1)) {  // NaN fails too
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", options.opacity);
    invalid(std::string("opacity ") + buf + ": must be greater than 0 and at most 1");
  }
}

struct Vec3 {
  double x, y, z;
};

inline Vec3 face_cross(const float* pos, const uint32_t* t) {
  const float* a = pos + 3 * size_t(t[0]);
  const float* b = pos + 3 * size_t(t[1]);
  const float* c = pos + 3 * size_t(t[2]);
  const double ux = double(b[0]) - a[0], uy = double(b[1]) - a[1], uz = double(b[2]) - a[2];
  const double vx = double(c[0]) - a[0], vy = double(c[1]) - a[1], vz = double(c[2]) - a[2];
  return {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
}

inline double length_of(const Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// Area-weighted: |cross| is twice the triangle's area, so summing the raw
// cross products weights each face by its area. Sums are in binary64 so that
// the many small faces around a vertex do not lose the result to rounding.
void compute_normals(const float* pos, size_t nv, const uint32_t* tri, size_t nt, std::vector<float>* out) {
  std::vector<double> sum(3 * nv, 0.0);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* f = tri + 3 * t;
    const Vec3 n = face_cross(pos, f);
    for (int k = 0; k < 3; ++k) {
      double* s = &sum[3 * size_t(f[k])];
      s[0] += n.x;
      s[1] += n.y;
      s[2] += n.z;
    }
  }
  out->assign(3 * nv, 0.0f);
  std::vector<uint8_t> pending;  // 1: zero sum, waiting for the fallback
  size_t pending_count = 0;
  for (size_t v = 0; v < nv; ++v) {
    const double* s = &sum[3 * v];
    const double len = length_of({s[0], s[1], s[2]});
    if (len > 0 && std::isfinite(len)) {
      (*out)[3 * v] = static_cast<float>(s[0] / len);
      (*out)[3 * v + 1] = static_cast<float>(s[1] / len);
      (*out)[3 * v + 2] = static_cast<float>(s[2] / len);
    } else {
      if (pending.empty()) pending.assign(nv, 0);
      pending[v] = 1;
      ++pending_count;
    }
  }
  if (pending_count == 0) return;
  // Fallback for faces that cancel out (or have no area): the first incident
  // triangle, in triangle order, with a non-zero normal.
  for (size_t t = 0; t < nt && pending_count > 0; ++t) {
    const uint32_t* f = tri + 3 * t;
    if (!pending[f[0]] && !pending[f[1]] && !pending[f[2]]) continue;
    const Vec3 n = face_cross(pos, f);
    const double len = length_of(n);
    if (!(len > 0 && std::isfinite(len))) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = f[k];
      if (!pending[v]) continue;
      (*out)[3 * size_t(v)] = static_cast<float>(n.x / len);
      (*out)[3 * size_t(v) + 1] = static_cast<float>(n.y / len);
      (*out)[3 * size_t(v) + 2] = static_cast<float>(n.z / len);
      pending[v] = 0;
      --pending_count;
    }
  }
  for (size_t v = 0; v < nv && pending_count > 0; ++v) {
    if (!pending[v]) continue;
    (*out)[3 * v + 2] = 1.0f;  // no incident face with area: +z
    --pending_count;
  }
}

ExportSummary write_prepared(const detail::Prepared& p, ExportFormat format, const std::string& out_path,
                             const ExportOptions& options) {
  ExportSummary summary;
  summary.format = format;
  summary.skipped_empty = p.skipped_empty;
  switch (format) {
    case ExportFormat::Glb: detail::write_gltf(p, out_path, true, options, &summary); break;
    case ExportFormat::Gltf: detail::write_gltf(p, out_path, false, options, &summary); break;
    case ExportFormat::Obj: detail::write_obj(p, out_path, options, &summary); break;
    case ExportFormat::Vrml: detail::write_vrml(p, out_path, options, &summary); break;
    case ExportFormat::Stl: detail::write_stl(p, out_path, options, &summary); break;
    case ExportFormat::Vtk: detail::write_vtk(p, out_path, options, &summary); break;
  }
  return summary;
}

}  // namespace

bool export_format_from_path(const std::string& path, ExportFormat* format) {
  const std::string ext = lower_extension(path);
  ExportFormat f;
  if (ext == ".glb") {
    f = ExportFormat::Glb;
  } else if (ext == ".gltf") {
    f = ExportFormat::Gltf;
  } else if (ext == ".obj") {
    f = ExportFormat::Obj;
  } else if (ext == ".wrl") {
    f = ExportFormat::Vrml;
  } else if (ext == ".stl") {
    f = ExportFormat::Stl;
  } else if (ext == ".vtk") {
    f = ExportFormat::Vtk;
  } else {
    return false;
  }
  if (format != nullptr) *format = f;
  return true;
}

const char* export_format_name(ExportFormat format) {
  switch (format) {
    case ExportFormat::Glb: return "glb";
    case ExportFormat::Gltf: return "gltf";
    case ExportFormat::Obj: return "obj";
    case ExportFormat::Vrml: return "wrl";
    case ExportFormat::Stl: return "stl";
    case ExportFormat::Vtk: return "vtk";
  }
  return "?";
}

const char* supported_export_extensions() { return ".glb, .gltf, .obj, .wrl, .stl, .vtk"; }

std::vector<std::string> export_output_paths(const std::string& out_path, const ExportOptions& options) {
  std::vector<std::string> paths{out_path};
  ExportFormat f;
  if (export_format_from_path(out_path, &f) && f == ExportFormat::Gltf && !options.embed_buffer) {
    paths.push_back(detail::gltf_bin_path(out_path));
  }
  return paths;
}

std::string surface_object_name(double isovalue) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "iso_%g", isovalue);
  return buf;
}

std::vector<float> vertex_normals(const std::vector<float>& positions, const std::vector<uint32_t>& triangles) {
  std::vector<float> out;
  compute_normals(positions.data(), positions.size() / 3, triangles.data(), triangles.size() / 3, &out);
  return out;
}

namespace detail {

std::string sanitize_utf8(const std::string& name) {
  std::string out;
  out.reserve(name.size());
  const size_t n = name.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (c < 0x80) {
      out.push_back(c < 0x20 || c == 0x7f ? '_' : static_cast<char>(c));
      ++i;
      continue;
    }
    // Length and the smallest code point of a sequence with this lead byte.
    size_t len = 0;
    uint32_t cp = 0, min = 0;
    if (c >= 0xc2 && c <= 0xdf) {
      len = 2, cp = c & 0x1f, min = 0x80;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3, cp = c & 0x0f, min = 0x800;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4, cp = c & 0x07, min = 0x10000;
    }
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) {
      const unsigned char cc = static_cast<unsigned char>(name[i + k]);
      ok = (cc & 0xc0) == 0x80;
      cp = (cp << 6) | (cc & 0x3f);
    }
    ok = ok && cp >= min && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff) && !(cp >= 0x80 && cp < 0xa0);
    if (ok) {
      out.append(name, i, len);
      i += len;
    } else {
      out.push_back('_');
      ++i;
    }
  }
  return out;
}

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

std::vector<Appearance> appearances(const Prepared& p, const ExportOptions& options) {
  // Ivory for the innermost, then Okabe and Ito's colour-blind-safe palette
  // (sRGB, "Color Universal Design", 2008) from the inside out.
  static constexpr double kIvory[3] = {0.929, 0.890, 0.812};
  static constexpr double kPalette[7][3] = {
      {0.337, 0.706, 0.914},  // sky blue
      {0.902, 0.624, 0.000},  // orange
      {0.000, 0.620, 0.451},  // bluish green
      {0.941, 0.894, 0.259},  // yellow
      {0.000, 0.447, 0.698},  // blue
      {0.835, 0.369, 0.000},  // vermillion
      {0.800, 0.475, 0.655},  // reddish purple
  };
  const size_t n = p.meshes.size();
  std::vector<Appearance> out(n);
  bool known = true;
  for (const PreparedMesh& m : p.meshes) known = known && !std::isnan(m.isovalue);
  // rank[k]: 0 for the innermost objects, then 1, 2, ... by decreasing isovalue
  // (equal isovalues share a rank); without isovalues, the list order.
  std::vector<size_t> rank(n);
  if (known) {
    std::vector<double> levels;
    for (const PreparedMesh& m : p.meshes) levels.push_back(m.isovalue);
    std::sort(levels.begin(), levels.end(), std::greater<double>());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
    for (size_t k = 0; k < n; ++k)
      rank[k] = size_t(std::find(levels.begin(), levels.end(), p.meshes[k].isovalue) - levels.begin());
  } else {
    for (size_t k = 0; k < n; ++k) rank[k] = k;
  }
  for (size_t k = 0; k < n; ++k) {
    const double* c = rank[k] == 0 ? kIvory : kPalette[(rank[k] - 1) % 7];
    out[k] = {{c[0], c[1], c[2]}, known && rank[k] > 0 ? options.opacity : 1.0};
  }
  return out;
}

Prepared prepare(const std::vector<NamedMesh>& meshes, const std::vector<size_t>& sources,
                 const ExportOptions& options) {
  check_scale(options.scale);
  Prepared p;
  for (size_t k = 0; k < meshes.size(); ++k) {
    const NamedMesh& nm = meshes[k];
    const std::string label = "mesh '" + sanitize_utf8(nm.name) + "'";
    if (nm.mesh == nullptr) invalid(label + ": null mesh");
    const Mesh& m = *nm.mesh;
    if (m.positions.size() % 3 != 0) invalid(label + ": position array size is not a multiple of 3");
    if (m.triangles.size() % 3 != 0) invalid(label + ": triangle array size is not a multiple of 3");
    const size_t nv = m.vertex_count();
    if (nv > 0xffffffffu) invalid(label + ": more than 2^32 - 1 vertices");
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      if (m.triangles[i] >= nv) {
        invalid(label + ": triangle " + std::to_string(i / 3) + " names vertex " + std::to_string(m.triangles[i]) +
                " of " + std::to_string(nv));
      }
    }
    if (m.triangle_count() == 0) {
      ++p.skipped_empty;
      continue;
    }
    PreparedMesh pm;
    pm.name = nm.name;
    pm.source = sources[k];
    if (!options.isovalues.empty()) pm.isovalue = options.isovalues[k];
    pm.mesh = &m;
    if (options.scale != 1.0) {
      pm.scaled.resize(m.positions.size());
      for (size_t i = 0; i < m.positions.size(); ++i) {
        pm.scaled[i] = static_cast<float>(static_cast<double>(m.positions[i]) * options.scale);
      }
    }
    const float* pos = pm.positions();
    for (size_t i = 0; i < m.positions.size(); ++i) {
      if (!std::isfinite(pos[i])) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%g", options.scale);
        invalid(label + ": vertex " + std::to_string(i / 3) + " is not finite" +
                (options.scale != 1.0 ? std::string(" after scaling by ") + buf : std::string()) +
                " (beyond the float32 range)");
      }
    }
    if (options.normals) compute_normals(pos, nv, m.triangles.data(), m.triangle_count(), &pm.normals);
    p.meshes.push_back(std::move(pm));
  }
  return p;
}

}  // namespace detail

ExportSummary export_meshes(const std::vector<NamedMesh>& meshes, const std::string& out_path,
                            const ExportOptions& options) {
  const ExportFormat format = format_or_throw(out_path);
  check_scale(options.scale);
  check_appearance(options);
  if (!options.isovalues.empty() && options.isovalues.size() != meshes.size())
    invalid(std::to_string(options.isovalues.size()) + " isovalues for " + std::to_string(meshes.size()) + " meshes");
  check_outputs_absent(out_path, options);
  std::vector<NamedMesh> named = meshes;
  std::vector<size_t> sources(meshes.size());
  size_t unnamed = 0;
  for (const NamedMesh& m : meshes) unnamed += m.name.empty() ? 1 : 0;
  for (size_t k = 0; k < named.size(); ++k) {
    sources[k] = k;
    if (named[k].name.empty()) named[k].name = unnamed == 1 ? std::string("mesh") : "mesh_" + std::to_string(k);
  }
  return write_prepared(detail::prepare(named, sources, options), format, out_path, options);
}

ExportSummary export_file(const File& file, const std::string& out_path, const ExportOptions& given) {
  const ExportFormat format = format_or_throw(out_path);
  check_scale(given.scale);
  check_appearance(given);
  ExportOptions options = given;
  options.isovalues.clear();
  const size_t count = file.surfaces.size();
  std::vector<size_t> indices;
  if (options.surface) {
    if (*options.surface >= count) {
      const std::string has = count == 0   ? std::string("no surfaces")
                              : count == 1 ? std::string("1 surface (index 0)")
                                           : std::to_string(count) + " surfaces (indices 0.." +
                                                 std::to_string(count - 1) + ")";
      invalid("surface " + std::to_string(*options.surface) + ": " + (file.name.empty() ? "the file" : file.name) +
              " has " + has);
    }
    indices.push_back(*options.surface);
  } else {
    for (size_t i = 0; i < count; ++i) indices.push_back(i);
  }
  check_outputs_absent(out_path, options);

  std::vector<Mesh> decoded = decode_surfaces(file, indices);
  std::vector<NamedMesh> named(indices.size());
  std::set<std::string> used;
  for (size_t k = 0; k < indices.size(); ++k) {
    const size_t i = indices[k];
    std::string name = surface_object_name(file.surfaces[i].isovalue);
    if (!used.insert(name).second) {
      name += "_" + std::to_string(i);  // two surfaces at the same (%g-rounded) isovalue
      used.insert(name);
    }
    named[k].name = name;
    named[k].mesh = &decoded[k];
    options.isovalues.push_back(file.surfaces[i].isovalue);
  }
  return write_prepared(detail::prepare(named, indices, options), format, out_path, options);
}

}  // namespace isc::convert

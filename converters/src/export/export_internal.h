// Internal to the mesh exporters (converters/src/export): the checked, scaled
// meshes the format writers share, and a fast text buffer for OBJ and VRML.
#ifndef ISC_CONVERT_EXPORT_INTERNAL_H
#define ISC_CONVERT_EXPORT_INTERNAL_H

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "util/text_out.h"
#include "isc/convert/mesh_export.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {

// One non-empty object, ready to write: indices checked, positions scaled.
struct PreparedMesh {
  std::string name;    // unsanitized; each writer sanitizes for its format
  size_t source = 0;   // surface index or list position, for ExportSummary
  const Mesh* mesh = nullptr;
  std::vector<float> scaled;   // positions times scale; empty when scale == 1
  std::vector<float> normals;  // unit vertex normals; empty without ExportOptions::normals
  double isovalue = std::numeric_limits<double>::quiet_NaN();  // NaN: not known

  size_t vertex_count() const { return mesh->vertex_count(); }
  size_t triangle_count() const { return mesh->triangle_count(); }
  const float* positions() const { return scaled.empty() ? mesh->positions.data() : scaled.data(); }
  const uint32_t* triangles() const { return mesh->triangles.data(); }
};

struct Prepared {
  std::vector<PreparedMesh> meshes;
  size_t skipped_empty = 0;
};

// Checks and scales; drops meshes without triangles. `sources[k]` is the
// index reported for meshes[k].
Prepared prepare(const std::vector<NamedMesh>& meshes, const std::vector<size_t>& sources,
                 const ExportOptions& options);

// The material of each prepared mesh (mesh_export.h, "appearance"): its
// colour in sRGB and its opacity.
struct Appearance {
  double srgb[3];
  double opacity;
};
std::vector<Appearance> appearances(const Prepared& p, const ExportOptions& options);
// The sRGB transfer function decoded (IEC 61966-2-1): linear RGB for glTF.
double srgb_to_linear(double c);

// Writers. Each writes `out_path` atomically and fills summary->files.
void write_gltf(const Prepared& p, const std::string& out_path, bool binary, const ExportOptions& options,
                ExportSummary* summary);
void write_obj(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary);
void write_vrml(const Prepared& p, const std::string& out_path, const ExportOptions& options,
                ExportSummary* summary);
void write_stl(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary);
void write_vtk(const Prepared& p, const std::string& out_path, const ExportOptions& options, ExportSummary* summary);

// NAME.bin beside NAME.gltf: the last extension replaced (or ".bin" added).
std::string gltf_bin_path(const std::string& gltf_path);

// Name sanitizing: invalid UTF-8 bytes and control characters become '_'.
std::string sanitize_utf8(const std::string& name);

// Text output in front of an AtomicWriter. Records (one line each) are
// formatted straight into a block of memory through a raw cursor
// (std::to_chars: no stdio, no locale, no per-character bounds checks), and
// the writer gets the block whenever kFlushBytes are reached, so millions of
// lines cost a handful of write calls and bounded memory.
//
//   char* p = out.record();        // room for kMaxRecord bytes
//   p = put_float(p, x); *p++ = '\n';
//   out.commit(p);
class TextBuffer {
 public:
  static constexpr size_t kFlushBytes = size_t(4) << 20;
  static constexpr size_t kMaxRecord = 256;  // longest record formatted at once

  explicit TextBuffer(isc::detail::AtomicWriter& sink)
      : sink_(sink), buf_(new char[kFlushBytes + kMaxRecord]), end_(buf_.get()) {}

  char* record() {
    if (static_cast<size_t>(end_ - buf_.get()) >= kFlushBytes) flush();
    return end_;
  }
  void commit(char* p) { end_ = p; }

  // Text of any length (headers, names).
  void put(const char* s, size_t n) {
    while (n > 0) {
      char* p = record();
      const size_t k = std::min(n, kMaxRecord);
      std::memcpy(p, s, k);
      commit(p + k);
      s += k;
      n -= k;
    }
  }
  void put(const char* s) { put(s, std::strlen(s)); }
  void put(const std::string& s) { put(s.data(), s.size()); }

  void flush() {
    if (end_ != buf_.get()) sink_.write(buf_.get(), static_cast<size_t>(end_ - buf_.get()));
    end_ = buf_.get();
  }

 private:
  isc::detail::AtomicWriter& sink_;
  std::unique_ptr<char[]> buf_;
  char* end_;
};

using isc::detail::put_float;  // util/text_out.h
using isc::detail::put_uint;

// "x y z" with single spaces; at most 47 bytes.
inline char* put_vec3(char* p, const float* v) {
  p = put_float(p, v[0]);
  *p++ = ' ';
  p = put_float(p, v[1]);
  *p++ = ' ';
  return put_float(p, v[2]);
}

inline char* put_text(char* p, const char* s, size_t n) {
  std::memcpy(p, s, n);
  return p + n;
}

}  // namespace isc::convert::detail

#endif  // ISC_CONVERT_EXPORT_INTERNAL_H

// Mesh writers: OBJ, PLY (binary little-endian), OFF.
//
// Speed matters (decoded surfaces have millions of triangles), so numbers are
// formatted with std::to_chars into a 1 MiB buffer that goes to the
// AtomicWriter in large blocks; no iostreams, no per-number system calls.
#include "util/path.h"
#include "util/text_out.h"
#include "isc/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "util/atomic_file.h"

namespace isc {
namespace {

constexpr size_t kBufferBytes = size_t(1) << 20;
constexpr size_t kMaxRecordBytes = 256;  // longest line or record written at once

class BufferedOutput {
 public:
  explicit BufferedOutput(detail::AtomicWriter& out) : out_(out), buf_(new char[kBufferBytes]) {}

  // Room for at least kMaxRecordBytes bytes at the returned pointer.
  char* cursor() {
    if (kBufferBytes - used_ < kMaxRecordBytes) flush();
    return buf_.get() + used_;
  }
  void advance_to(char* end) { used_ = static_cast<size_t>(end - buf_.get()); }

  void put(const void* data, size_t size) {
    if (size == 0) return;  // an empty mesh passes data == nullptr; memcpy must not see it
    if (size >= kBufferBytes / 2) {
      flush();
      out_.write(data, size);
      return;
    }
    if (kBufferBytes - used_ < size) flush();
    std::memcpy(buf_.get() + used_, data, size);
    used_ += size;
  }
  void put(const std::string& s) { put(s.data(), s.size()); }

  void flush() {
    if (used_ > 0) out_.write(buf_.get(), used_);
    used_ = 0;
  }

 private:
  detail::AtomicWriter& out_;
  std::unique_ptr<char[]> buf_;
  size_t used_ = 0;
};

using isc::detail::put_f32_le;  // util/text_out.h
using isc::detail::put_float;
using isc::detail::put_u32_le;
using isc::detail::put_uint;

constexpr bool host_is_little_endian() {
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
  return __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
#else
  return false;  // the portable byte-by-byte path
#endif
}

using isc::detail::lower_extension;  // util/path.h

std::string sanitize_name(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f) c = '_';
  }
  return out;
}

struct Prepared {
  std::vector<std::string> names;
  uint64_t vertices = 0, triangles = 0;
};

Prepared prepare(const std::string& path, const std::vector<NamedMesh>& meshes, const MeshWriteOptions& options) {
  Prepared p;
  const std::string fallback = options.object_name.empty() ? "mesh" : options.object_name;
  size_t unnamed = 0;
  for (const NamedMesh& m : meshes) unnamed += m.name.empty() ? 1 : 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh* mesh = meshes[i].mesh;
    const std::string where = path + ": mesh " + std::to_string(i);
    if (mesh == nullptr) throw Error(ErrorCode::InvalidArgument, where + " is null");
    if (mesh->positions.size() % 3 != 0) {
      throw Error(ErrorCode::InvalidArgument, where + ": position count is not a multiple of 3");
    }
    if (mesh->triangles.size() % 3 != 0) {
      throw Error(ErrorCode::InvalidArgument, where + ": triangle index count is not a multiple of 3");
    }
    const uint64_t nv = mesh->vertex_count();
    uint32_t max_index = 0;
    for (uint32_t v : mesh->triangles) max_index = std::max(max_index, v);
    if (!mesh->triangles.empty() && max_index >= nv) {
      throw Error(ErrorCode::InvalidArgument, where + ": vertex index " + std::to_string(max_index) +
                                                  " out of range (" + std::to_string(nv) + " vertices)");
    }
    p.vertices += nv;
    p.triangles += mesh->triangle_count();
    std::string name = meshes[i].name;
    if (name.empty()) name = unnamed > 1 ? fallback + "_" + std::to_string(i) : fallback;
    p.names.push_back(sanitize_name(name));
  }
  constexpr uint64_t kMax = std::numeric_limits<uint32_t>::max();
  if (p.vertices > kMax || p.triangles > kMax) {
    throw Error(ErrorCode::InvalidArgument, path + ": more than 2^32 - 1 vertices or triangles in total");
  }
  return p;
}

std::string generator() { return std::string("libisc ") + kLibraryVersion; }

void write_ascii_vertices(BufferedOutput& out, const Mesh& mesh, const char* prefix, size_t prefix_len) {
  const float* pos = mesh.positions.data();
  const size_t n = mesh.vertex_count();
  for (size_t v = 0; v < n; ++v) {
    char* p = out.cursor();
    std::memcpy(p, prefix, prefix_len);
    p += prefix_len;
    p = put_float(p, pos[3 * v]);
    *p++ = ' ';
    p = put_float(p, pos[3 * v + 1]);
    *p++ = ' ';
    p = put_float(p, pos[3 * v + 2]);
    *p++ = '\n';
    out.advance_to(p);
  }
}

void write_ascii_faces(BufferedOutput& out, const Mesh& mesh, uint64_t offset, const char* prefix,
                       size_t prefix_len) {
  const uint32_t* tri = mesh.triangles.data();
  const size_t n = mesh.triangle_count();
  for (size_t t = 0; t < n; ++t) {
    char* p = out.cursor();
    std::memcpy(p, prefix, prefix_len);
    p += prefix_len;
    p = put_uint(p, tri[3 * t] + offset);
    *p++ = ' ';
    p = put_uint(p, tri[3 * t + 1] + offset);
    *p++ = ' ';
    p = put_uint(p, tri[3 * t + 2] + offset);
    *p++ = '\n';
    out.advance_to(p);
  }
}

void write_obj(BufferedOutput& out, const std::vector<NamedMesh>& meshes, const Prepared& prep) {
  out.put("# generator " + generator() + "\n# " + std::to_string(meshes.size()) + " objects, " +
          std::to_string(prep.vertices) + " vertices, " + std::to_string(prep.triangles) + " triangles\n");
  uint64_t offset = 1;  // OBJ indices are 1-based and global to the file
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& mesh = *meshes[i].mesh;
    out.put("o " + prep.names[i] + "\n");
    write_ascii_vertices(out, mesh, "v ", 2);
    write_ascii_faces(out, mesh, offset, "f ", 2);
    offset += mesh.vertex_count();
  }
}

void write_off(BufferedOutput& out, const std::vector<NamedMesh>& meshes, const Prepared& prep) {
  out.put("OFF\n" + std::to_string(prep.vertices) + " " + std::to_string(prep.triangles) + " 0\n");
  for (const NamedMesh& m : meshes) write_ascii_vertices(out, *m.mesh, "", 0);
  uint64_t offset = 0;
  for (const NamedMesh& m : meshes) {
    write_ascii_faces(out, *m.mesh, offset, "3 ", 2);
    offset += m.mesh->vertex_count();
  }
}

void write_ply(BufferedOutput& out, const std::vector<NamedMesh>& meshes, const Prepared& prep) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment generator " + generator() + "\n";
  uint64_t first_vertex = 0, first_face = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& mesh = *meshes[i].mesh;
    header += "comment object " + prep.names[i] + " first_vertex " + std::to_string(first_vertex) + " vertices " +
              std::to_string(mesh.vertex_count()) + " first_face " + std::to_string(first_face) + " faces " +
              std::to_string(mesh.triangle_count()) + "\n";
    first_vertex += mesh.vertex_count();
    first_face += mesh.triangle_count();
  }
  header += "element vertex " + std::to_string(prep.vertices) +
            "\nproperty float x\nproperty float y\nproperty float z\n"
            "element face " + std::to_string(prep.triangles) +
            "\nproperty list uchar uint vertex_indices\nend_header\n";
  out.put(header);

  for (const NamedMesh& m : meshes) {
    const std::vector<float>& pos = m.mesh->positions;
    if (host_is_little_endian()) {
      out.put(pos.data(), pos.size() * sizeof(float));
    } else {
      for (size_t k = 0; k < pos.size(); k += 3) {
        char* p = out.cursor();
        p = put_f32_le(p, pos[k]);
        p = put_f32_le(p, pos[k + 1]);
        p = put_f32_le(p, pos[k + 2]);
        out.advance_to(p);
      }
    }
  }
  uint64_t offset = 0;
  for (const NamedMesh& m : meshes) {
    const std::vector<uint32_t>& tri = m.mesh->triangles;
    const uint32_t off = static_cast<uint32_t>(offset);
    for (size_t k = 0; k < tri.size(); k += 3) {
      char* p = out.cursor();
      *p++ = 3;
      p = put_u32_le(p, tri[k] + off);
      p = put_u32_le(p, tri[k + 1] + off);
      p = put_u32_le(p, tri[k + 2] + off);
      out.advance_to(p);
    }
    offset += m.mesh->vertex_count();
  }
}

}  // namespace

bool mesh_format_from_path(const std::string& path, MeshFormat* format) {
  const std::string ext = lower_extension(path);
  MeshFormat f;
  if (ext == ".obj") {
    f = MeshFormat::Obj;
  } else if (ext == ".ply") {
    f = MeshFormat::Ply;
  } else if (ext == ".off") {
    f = MeshFormat::Off;
  } else {
    return false;
  }
  if (format != nullptr) *format = f;
  return true;
}

const char* mesh_format_name(MeshFormat format) {
  switch (format) {
    case MeshFormat::Obj: return "obj";
    case MeshFormat::Ply: return "ply";
    case MeshFormat::Off: return "off";
  }
  return "?";
}

const char* supported_mesh_extensions() { return ".obj, .ply, .off"; }

void write_mesh(const std::string& path, const std::vector<NamedMesh>& meshes, const MeshWriteOptions& options) {
  MeshFormat format;
  if (!mesh_format_from_path(path, &format)) {
    const std::string ext = lower_extension(path);
    throw Error(ErrorCode::InvalidArgument, path + ": unsupported mesh format '" +
                                                (ext.empty() ? std::string("(no extension)") : ext) +
                                                "'; supported: " + supported_mesh_extensions());
  }
  const Prepared prep = prepare(path, meshes, options);
  detail::AtomicWriter writer(path, options.overwrite);
  BufferedOutput out(writer);
  switch (format) {
    case MeshFormat::Obj: write_obj(out, meshes, prep); break;
    case MeshFormat::Ply: write_ply(out, meshes, prep); break;
    case MeshFormat::Off: write_off(out, meshes, prep); break;
  }
  out.flush();
  writer.commit();
}

}  // namespace isc

// glTF 2.0 writer (.glb, .gltf + .bin, .gltf with a data URI) through
// tinygltf. See mesh_export.h for the content; this file adds the atomic
// output around tinygltf, which only writes to paths.
//
// tinygltf writes every file itself (std::ofstream), so the files go into a
// private temporary folder PATH.tmp-XXXXXX/ beside the output and are renamed
// into place afterwards (rename(2) within one file system is atomic). Since
// tinygltf 2.7 does not report most write errors (its GLB and JSON stream
// writes are unchecked), each file is checked after writing: a .glb against
// the total length in its own header, a .bin against the buffer size, and the
// .gltf for its last line "}" (only the root object closes at column 0 in
// indented JSON, so any truncation loses that line).
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

// glTF 2.0 constants (§5.1.3 accessor component types, §5.11 buffer view targets).
constexpr int kComponentUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;  // 5123
constexpr int kComponentUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;      // 5125
constexpr int kComponentFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;                   // 5126
constexpr int kTargetArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;                 // 34962
constexpr int kTargetElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;  // 34963
// 65535 is the primitive restart value of UNSIGNED_SHORT indices and may not
// occur, so 16-bit indices serve meshes of at most 65535 vertices (0..65534).
constexpr size_t kMaxShortIndexedVertices = 65535;
// GLB stores its total length in 32 bits, and readers commonly use 32-bit
// sizes for a data URI's decoded bytes; keep room for the JSON.
constexpr uint64_t kMaxGlbBufferBytes = (uint64_t(1) << 32) - (uint64_t(64) << 20);
constexpr uint64_t kMaxEmbeddedBufferBytes = kMaxGlbBufferBytes / 4 * 3;

// ---- tinygltf, wrapped once ----------------------------------------------------
struct GltfFileOptions {
  bool binary = false;         // GLB container (buffer 0 in the BIN chunk)
  bool embed_buffers = false;  // buffers as base64 data URIs in the JSON
  bool pretty = true;          // indented JSON (.gltf; ignored for GLB)
};

// The one call of tinygltf's writer, its positional booleans named. Returns
// false when tinygltf reports a failure (it reports few; see the top).
bool write_with_tinygltf(const tinygltf::Model& model, const std::string& path, const GltfFileOptions& o) {
  tinygltf::TinyGLTF gltf;
  return gltf.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/o.embed_buffers,
                                   /*prettyPrint=*/o.pretty, /*writeBinary=*/o.binary);
}

// ---- file system helpers -----------------------------------------------------------
std::string error_text(int err) {
  return err != 0 ? std::string(std::strerror(err)) : std::string("unknown error");
}

[[noreturn]] void throw_io(const std::string& path, const std::string& what, int err) {
  throw Error(ErrorCode::Io, path + ": " + what + ": " + error_text(err));
}

[[noreturn]] void throw_exists(const std::string& path) {
  throw Error(ErrorCode::OutputExists, path + ": output exists; use --force to overwrite");
}

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// RFC 3986 path segment: unreserved characters stay, all else is %XX.
std::string uri_escape(const std::string& s) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' ||
        c == '_' || c == '~') {
      out.push_back(ch);
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

// A folder PATH.tmp-XXXXXX beside the output; removed with its contents
// (only what was created in it) unless everything was moved out.
class TempFolder {
 public:
  explicit TempFolder(const std::string& out_path) {
    std::vector<char> name(out_path.begin(), out_path.end());
    static const char kSuffix[] = ".tmp-XXXXXX";
    name.insert(name.end(), kSuffix, kSuffix + sizeof kSuffix);  // with the NUL
    if (::mkdtemp(name.data()) == nullptr) {
      const size_t slash = out_path.find_last_of('/');
      const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : out_path.substr(0, slash);
      throw_io(out_path, "cannot create a temporary folder in '" + dir + "'", errno);
    }
    path_ = name.data();
  }
  ~TempFolder() {
    if (DIR* d = ::opendir(path_.c_str())) {
      std::vector<std::string> names;
      while (const dirent* e = ::readdir(d)) {
        if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
      }
      ::closedir(d);
      for (const std::string& n : names) ::unlink((path_ + "/" + n).c_str());
    }
    ::rmdir(path_.c_str());
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Moves a finished temporary file to its final path. Without `overwrite` the
// move must not replace anything: link(2) refuses atomically, and where the
// file system has no hard links, a check and rename(2) stand in (not atomic).
void place(const std::string& from, const std::string& to, bool overwrite) {
  if (overwrite) {
    if (std::rename(from.c_str(), to.c_str()) != 0) throw_io(to, "cannot rename '" + from + "' to the output", errno);
    return;
  }
  if (::link(from.c_str(), to.c_str()) == 0) {
    ::unlink(from.c_str());
    return;
  }
  const int err = errno;
  if (err == EEXIST) throw_exists(to);
  if (err != EPERM && err != ENOTSUP && err != EOPNOTSUPP && err != EMLINK && err != ENOSYS && err != EXDEV) {
    throw_io(to, "cannot create the output", err);
  }
  struct stat st;
  if (::lstat(to.c_str(), &st) == 0) throw_exists(to);
  if (std::rename(from.c_str(), to.c_str()) != 0) throw_io(to, "cannot rename '" + from + "' to the output", errno);
}

// Reads up to `n` bytes at `offset` (negative: from the end); returns the
// file size, or -1 with errno set.
int64_t read_at(const std::string& path, int64_t offset, size_t n, std::string* out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    errno = err;
    return -1;
  }
  const int64_t size = st.st_size;
  int64_t at = offset >= 0 ? offset : size + offset;
  if (at < 0) at = 0;
  out->assign(n, '\0');
  const ssize_t got = ::pread(fd, &(*out)[0], n, at);
  const int err = errno;
  ::close(fd);
  if (got < 0) {
    errno = err;
    return -1;
  }
  out->resize(static_cast<size_t>(got));
  return size;
}

void verify_glb(const std::string& tmp, const std::string& out_path, int write_errno) {
  std::string head;
  const int64_t size = read_at(tmp, 0, 12, &head);
  if (size < 0) throw_io(out_path, "write failed", write_errno ? write_errno : errno);
  uint32_t length = 0;
  if (head.size() == 12) {
    for (int k = 0; k < 4; ++k) length |= uint32_t(static_cast<unsigned char>(head[8 + k])) << (8 * k);
  }
  if (head.size() != 12 || head.compare(0, 4, "glTF") != 0 || int64_t(length) != size) {
    throw_io(out_path, "write failed (incomplete GLB)", write_errno ? write_errno : EIO);
  }
}

void verify_gltf_json(const std::string& tmp, const std::string& out_path, int write_errno) {
  std::string tail;
  const int64_t size = read_at(tmp, -3, 3, &tail);
  if (size < 0) throw_io(out_path, "write failed", write_errno ? write_errno : errno);
  if (tail != "\n}\n") throw_io(out_path, "write failed (incomplete JSON)", write_errno ? write_errno : EIO);
}

void verify_size(const std::string& tmp, const std::string& final_path, uint64_t expected, int write_errno) {
  struct stat st;
  if (::stat(tmp.c_str(), &st) != 0) throw_io(final_path, "write failed", write_errno ? write_errno : errno);
  if (uint64_t(st.st_size) != expected) throw_io(final_path, "write failed (incomplete)", write_errno ? write_errno : EIO);
}

}  // namespace

std::string gltf_bin_path(const std::string& gltf_path) {
  const std::string base = base_name(gltf_path);
  const size_t dot = base.find_last_of('.');
  const size_t keep = gltf_path.size() - (dot == std::string::npos ? 0 : base.size() - dot);
  return gltf_path.substr(0, keep) + ".bin";
}

namespace {

// ---- the model --------------------------------------------------------------------
constexpr bool host_is_little_endian() {
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
  return __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
#else
  return false;
#endif
}

class BufferBuilder {
 public:
  explicit BufferBuilder(std::vector<unsigned char>& data) : data_(data) {}

  // Appends `count` 32-bit words (float or uint32) little-endian, at a
  // multiple of 4 (every view starts 4-aligned; 16-bit views are padded).
  template <class T>
  size_t append32(const T* values, size_t count) {
    static_assert(sizeof(T) == 4, "32-bit values");
    const size_t at = align4();
    data_.resize(at + 4 * count);
    if (host_is_little_endian()) {
      std::memcpy(data_.data() + at, values, 4 * count);
    } else {
      for (size_t i = 0; i < count; ++i) {
        uint32_t w;
        std::memcpy(&w, &values[i], 4);
        for (int k = 0; k < 4; ++k) data_[at + 4 * i + k] = static_cast<unsigned char>(w >> (8 * k));
      }
    }
    return at;
  }
  size_t append_u16(const uint32_t* values, size_t count) {
    const size_t at = align4();
    data_.resize(at + 2 * count);
    unsigned char* p = data_.data() + at;
    for (size_t i = 0; i < count; ++i) {
      p[2 * i] = static_cast<unsigned char>(values[i] & 0xff);
      p[2 * i + 1] = static_cast<unsigned char>(values[i] >> 8);
    }
    return at;
  }
  size_t align4() {
    while (data_.size() % 4 != 0) data_.push_back(0);
    return data_.size();
  }

 private:
  std::vector<unsigned char>& data_;
};

int add_view(tinygltf::Model& model, size_t offset, size_t length, int target) {
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = length;
  v.target = target;  // byteStride stays 0 (unset): tightly packed
  model.bufferViews.push_back(v);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.normalized = false;
  a.componentType = component;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

uint64_t planned_bytes(const Prepared& p) {
  uint64_t total = 0;
  for (const PreparedMesh& m : p.meshes) {
    const uint64_t nv = m.vertex_count(), ni = 3 * uint64_t(m.triangle_count());
    total += 12 * nv * (m.normals.empty() ? 1 : 2);
    total += (nv <= kMaxShortIndexedVertices ? 2 : 4) * ni + 3;  // + alignment
  }
  return total;
}

tinygltf::Model build_model(const Prepared& p, const ExportOptions& options, ExportSummary* summary) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("libisc ") + isc::kLibraryVersion;
  model.scenes.emplace_back();
  model.scenes[0].name = "isosurfaces";  // also keeps a scene without nodes a JSON object, not null
  model.defaultScene = 0;
  if (p.meshes.empty()) return model;  // no buffer: glTF forbids zero-length buffers

  if (options.z_up) {
    // World +z up, +y forward: glTF (x, y, z) = (-x, z, y), a rotation
    // (determinant +1); glTF matrices are column-major.
    tinygltf::Node root;
    root.name = "z_up";
    root.matrix = {-1, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1};
    model.nodes.push_back(root);
    model.scenes[0].nodes.push_back(0);
  }
  const std::vector<Appearance> look = appearances(p, options);
  model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;
  data.reserve(planned_bytes(p));
  BufferBuilder buf(data);
  for (size_t k = 0; k < p.meshes.size(); ++k) {
    const PreparedMesh& m = p.meshes[k];
    const size_t nv = m.vertex_count(), ni = 3 * m.triangle_count();
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;

    const float* pos = m.positions();
    const size_t pos_at = buf.append32(pos, 3 * nv);
    const int pos_acc = add_accessor(model, add_view(model, pos_at, 12 * nv, kTargetArrayBuffer), kComponentFloat,
                                     TINYGLTF_TYPE_VEC3, nv);
    // glTF §5.1.7: POSITION needs min and max, and validators compare them
    // with the float values in the buffer, so take them from those.
    float lo[3] = {pos[0], pos[1], pos[2]}, hi[3] = {pos[0], pos[1], pos[2]};
    for (size_t v = 1; v < nv; ++v) {
      for (int k = 0; k < 3; ++k) {
        const float x = pos[3 * v + k];
        if (x < lo[k]) lo[k] = x;
        if (x > hi[k]) hi[k] = x;
      }
    }
    model.accessors[pos_acc].minValues = {lo[0], lo[1], lo[2]};
    model.accessors[pos_acc].maxValues = {hi[0], hi[1], hi[2]};
    prim.attributes["POSITION"] = pos_acc;

    if (!m.normals.empty()) {
      const size_t at = buf.append32(m.normals.data(), 3 * nv);
      prim.attributes["NORMAL"] = add_accessor(model, add_view(model, at, 12 * nv, kTargetArrayBuffer),
                                               kComponentFloat, TINYGLTF_TYPE_VEC3, nv);
    }

    const bool short_indices = nv <= kMaxShortIndexedVertices;
    const size_t idx_at = short_indices ? buf.append_u16(m.triangles(), ni) : buf.append32(m.triangles(), ni);
    const int idx_view = add_view(model, idx_at, (short_indices ? 2 : 4) * ni, kTargetElementArrayBuffer);
    prim.indices = add_accessor(model, idx_view, short_indices ? kComponentUnsignedShort : kComponentUnsignedInt,
                                TINYGLTF_TYPE_SCALAR, ni);

    const std::string name = sanitize_utf8(m.name);
    tinygltf::Material mat;
    mat.name = name;
    const Appearance& a = look[k];
    mat.pbrMetallicRoughness.baseColorFactor = {srgb_to_linear(a.srgb[0]), srgb_to_linear(a.srgb[1]),
                                                srgb_to_linear(a.srgb[2]), a.opacity};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.5;
    mat.doubleSided = true;  // an isosurface cut open by the grid's boundary shows its inner side
    if (a.opacity < 1) mat.alphaMode = "BLEND";
    model.materials.push_back(mat);
    prim.material = static_cast<int>(model.materials.size() - 1);

    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = name;
    node.mesh = static_cast<int>(model.meshes.size() - 1);
    if (!std::isnan(m.isovalue)) {  // three.js: the node's userData.isovalue
      tinygltf::Value::Object extras;
      extras["isovalue"] = tinygltf::Value(m.isovalue);
      node.extras = tinygltf::Value(extras);
    }
    model.nodes.push_back(node);
    const int node_index = static_cast<int>(model.nodes.size() - 1);
    if (options.z_up) {
      model.nodes[0].children.push_back(node_index);
    } else {
      model.scenes[0].nodes.push_back(node_index);
    }
    summary->objects.push_back({name, m.source, nv, m.triangle_count()});
  }
  buf.align4();  // byteLength a multiple of 4: no GLB padding between buffer and chunk end
  return model;
}

}  // namespace

void write_gltf(const Prepared& p, const std::string& out_path, bool binary, const ExportOptions& options,
                ExportSummary* summary) {
  const bool separate_bin = !binary && !options.embed_buffer;
  const std::string bin_path = separate_bin ? gltf_bin_path(out_path) : std::string();
  if (!options.overwrite) {
    isc::detail::check_output_absent(out_path);
    if (separate_bin) isc::detail::check_output_absent(bin_path);
  }
  const uint64_t bytes = planned_bytes(p);
  if (binary && bytes > kMaxGlbBufferBytes) {
    throw Error(ErrorCode::InvalidArgument,
                out_path + ": the meshes need " + std::to_string(bytes) +
                    " buffer bytes, over the 4 GiB a .glb can hold; write a .gltf with a .bin instead");
  }
  if (!binary && options.embed_buffer && bytes > kMaxEmbeddedBufferBytes) {
    throw Error(ErrorCode::InvalidArgument, out_path + ": the meshes need " + std::to_string(bytes) +
                                                " buffer bytes, too many for a data URI; write a separate .bin");
  }

  ExportSummary objects;
  tinygltf::Model model = build_model(p, options, &objects);
  const std::string bin_uri = separate_bin ? uri_escape(base_name(bin_path)) : std::string();
  if (separate_bin && !model.buffers.empty()) model.buffers[0].uri = bin_uri;
  const uint64_t buffer_bytes = model.buffers.empty() ? 0 : model.buffers[0].data.size();

  TempFolder tmp(out_path);
  const std::string tmp_main = tmp.file(base_name(out_path));
  GltfFileOptions o;
  o.binary = binary;
  o.embed_buffers = options.embed_buffer;
  o.pretty = true;
  errno = 0;
  const bool ok = write_with_tinygltf(model, tmp_main, o);
  const int write_errno = errno;
  if (!ok) throw_io(out_path, "tinygltf could not write '" + tmp_main + "'", write_errno);
  model = tinygltf::Model();  // release the buffer before the checks and renames

  if (binary) {
    verify_glb(tmp_main, out_path, write_errno);
  } else {
    verify_gltf_json(tmp_main, out_path, write_errno);
  }
  const bool has_bin = separate_bin && buffer_bytes > 0;
  const std::string tmp_bin = has_bin ? tmp.file(bin_uri) : std::string();
  if (has_bin) verify_size(tmp_bin, bin_path, buffer_bytes, write_errno);

  // The .bin first, so that a .gltf never appears without its buffer.
  if (has_bin) place(tmp_bin, bin_path, options.overwrite);
  try {
    place(tmp_main, out_path, options.overwrite);
  } catch (...) {
    if (has_bin) ::unlink(bin_path.c_str());
    throw;
  }
  summary->objects = std::move(objects.objects);
  summary->files.push_back(out_path);
  if (has_bin) summary->files.push_back(bin_path);
}

}  // namespace isc::convert::detail

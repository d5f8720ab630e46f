// glTF 2.0 / GLB reader on tinygltf (Debian's libtinygltf: the implementation
// is in the shared library, so TINYGLTF_IMPLEMENTATION is not defined here).
//
// - The default scene, else scene 0, else every root node; node transforms
//   (matrix, or translation * rotation * scale) composed down the hierarchy
//   in double precision. A node reached twice on one path (a cycle) is an error.
// - Every primitive of mode TRIANGLES, TRIANGLE_STRIP (alternate winding, as
//   the glTF spec defines it) or TRIANGLE_FAN; POINTS and LINES* are skipped
//   with a notice. A mirroring node transform flips the winding (glTF 3.7.2.1).
// - POSITION: FLOAT, or with KHR_mesh_quantization (U)BYTE/(U)SHORT, normalized
//   or not. Indices: UNSIGNED_BYTE/SHORT/INT, or none. byteStride is honoured;
//   sparse accessors are applied; every range and index is checked.
// - Geometry compression is not decoded. A file that requires
//   KHR_draco_mesh_compression or EXT_meshopt_compression, or a primitive /
//   buffer view that needs them without an uncompressed fallback, is rejected
//   with kMeshFormatError (ErrorCode::VolumeFormat) naming the extension.
//   The same holds for any other required extension we do not know.
// - Images are never decoded.
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "import/import_internal.h"
#include "util/huge_pages.h"
#include "util/read_file.h"

namespace isc::convert::detail {
namespace {

const char* const kDraco = "KHR_draco_mesh_compression";
const char* const kMeshopt = "EXT_meshopt_compression";

std::string decompress_hint(const std::string& ext) {
  return "the file requires " + ext + " (compressed geometry), which this reader does not decode; " +
         "decompress it first, e.g. with glTF-Transform or gltfpack, writing the file without " + ext;
}

// Extensions that change nothing about positions and triangles.
bool harmless_extension(const std::string& e) {
  static const char* const prefixes[] = {"KHR_materials_", "KHR_texture_", "EXT_texture_", "MSFT_texture_",
                                         "KHR_xmp", "KHR_lights_", "EXT_lights_", "KHR_techniques_"};
  for (const char* p : prefixes)
    if (e.rfind(p, 0) == 0) return true;
  return e == "KHR_mesh_quantization";  // supported: integer positions
}

std::string mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    default: return "mode " + std::to_string(mode);
  }
}

// Images are not needed: accept them without decoding.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

class GltfReader {
 public:
  explicit GltfReader(const std::string& path) : path_(path) {}

  ImportedMesh read() {
    const std::vector<uint8_t> bytes = isc::detail::read_whole_file(path_);
    file_bytes_ = bytes.size();
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    prescan(bytes, binary);

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    std::string err, warn;
    const size_t slash = path_.find_last_of('/');
    const std::string base_dir = slash == std::string::npos ? "." : path_.substr(0, slash);
    if (bytes.size() > UINT32_MAX) fail("file larger than 4 GiB");
    bool ok;
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model_, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir);
    } else {
      ok = loader.LoadASCIIFromString(&model_, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                      unsigned(bytes.size()), base_dir);
    }
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      std::string hint;
      if (uses_draco_) hint += "; the file uses " + std::string(kDraco);
      if (uses_meshopt_) hint += "; the file uses " + std::string(kMeshopt);
      fail("not a valid glTF 2.0 file: " + (err.empty() ? std::string("tinygltf failed") : err) + hint);
    }

    ImportedMesh out;
    out.source = path_;
    out.format = "gltf";
    MeshSink sink(&out.mesh, path_);
    sink_ = &sink;
    on_path_.assign(model_.nodes.size(), 0);
    for (int root : roots()) visit(root, Xform(), 0);
    if (degenerate_) {
      notices_.add_text("dropped " + std::to_string(degenerate_) + " degenerate strip/fan triangles (first in " +
                        degenerate_where_ + ")");
    }
    if (out.mesh.triangles.empty()) notices_.add_text("the file has no triangle geometry in its scene");
    out.notices = notices_.lines();
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw Error(kMeshDataError, path_ + ": " + what); }

  // Before tinygltf sees the file: reject compressed geometry with a clear
  // message (tinygltf itself may fail on a meshopt fallback buffer without data).
  void prescan(const std::vector<uint8_t>& bytes, bool binary) {
    const uint8_t* json_begin = bytes.data();
    size_t json_size = bytes.size();
    if (binary) {
      // GLB: 12-byte header, then the JSON chunk (length, type, data).
      if (bytes.size() < 20) fail("GLB file is truncated (shorter than its 20-byte header)");
      uint32_t len;
      std::memcpy(&len, bytes.data() + 12, 4);
      if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0) fail("GLB: the first chunk is not JSON");
      if (len > bytes.size() - 20) fail("GLB file is truncated inside its JSON chunk");
      json_begin = bytes.data() + 20;
      json_size = len;
    }
    const nlohmann::json j = nlohmann::json::parse(json_begin, json_begin + json_size, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return;  // tinygltf reports the syntax error
    auto names = [&](const char* key) {
      std::vector<std::string> v;
      auto it = j.find(key);
      if (it != j.end() && it->is_array())
        for (const auto& e : *it)
          if (e.is_string()) v.push_back(e.get<std::string>());
      return v;
    };
    for (const std::string& e : names("extensionsUsed")) {
      if (e == kDraco) uses_draco_ = true;
      if (e == kMeshopt) uses_meshopt_ = true;
    }
    std::vector<std::string> unknown;
    for (const std::string& e : names("extensionsRequired")) {
      if (e == kDraco || e == kMeshopt) throw Error(kMeshFormatError, path_ + ": " + decompress_hint(e));
      if (!harmless_extension(e)) unknown.push_back(e);
    }
    if (!unknown.empty()) {
      std::string list;
      for (const std::string& e : unknown) list += (list.empty() ? "" : ", ") + e;
      throw Error(kMeshFormatError, path_ + ": the file requires glTF extension" + (unknown.size() > 1 ? "s " : " ") +
                                        list + ", which this reader does not support");
    }
  }

  std::vector<int> roots() {
    const int nscenes = int(model_.scenes.size());
    if (model_.defaultScene >= nscenes) fail("scene " + std::to_string(model_.defaultScene) + " does not exist");
    if (model_.defaultScene >= 0) return model_.scenes[size_t(model_.defaultScene)].nodes;
    if (nscenes > 0) {
      if (nscenes > 1) notices_.add_text("no default scene: used scene 0 of " + std::to_string(nscenes));
      return model_.scenes[0].nodes;
    }
    // No scenes: every node that is nobody's child.
    std::vector<char> child(model_.nodes.size(), 0);
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = 1;
    std::vector<int> r;
    for (size_t i = 0; i < child.size(); ++i)
      if (!child[i]) r.push_back(int(i));
    notices_.add_text("the file has no scene: used its " + std::to_string(r.size()) + " root nodes");
    return r;
  }

  Xform local_transform(const tinygltf::Node& n, const std::string& where) {
    if (!n.matrix.empty()) {
      if (n.matrix.size() != 16) fail(where + ": matrix needs 16 numbers");
      Xform x;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) x.m[r][c] = n.matrix[size_t(c * 4 + r)];  // column-major
      for (const auto& row : x.m)
        for (double v : row)
          if (!std::isfinite(v)) fail(where + ": matrix is not finite");
      return x;
    }
    Xform x;
    if (!n.translation.empty()) {
      if (n.translation.size() != 3) fail(where + ": translation needs 3 numbers");
      x = x * Xform::translate(n.translation[0], n.translation[1], n.translation[2]);
    }
    if (!n.rotation.empty()) {
      if (n.rotation.size() != 4) fail(where + ": rotation needs 4 numbers");
      x = x * Xform::quaternion(n.rotation[0], n.rotation[1], n.rotation[2], n.rotation[3]);
    }
    if (!n.scale.empty()) {
      if (n.scale.size() != 3) fail(where + ": scale needs 3 numbers");
      x = x * Xform::scale(n.scale[0], n.scale[1], n.scale[2]);
    }
    return x;
  }

  void visit(int index, const Xform& parent, int depth) {
    const std::string where = "node " + std::to_string(index);
    if (index < 0 || size_t(index) >= model_.nodes.size()) fail(where + " does not exist");
    if (depth > kMaxNestingDepth) fail(where + ": nodes nested deeper than " + std::to_string(kMaxNestingDepth));
    if (on_path_[size_t(index)]) fail(where + " is its own ancestor (the node hierarchy has a cycle)");
    on_path_[size_t(index)] = 1;
    const tinygltf::Node& n = model_.nodes[size_t(index)];
    const Xform x = parent * local_transform(n, where);
    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= model_.meshes.size()) fail(where + ": mesh " + std::to_string(n.mesh) + " does not exist");
      if (n.skin >= 0) notices_.add("skin", where, "ignored", "skins");
      if (n.extensions.count("EXT_mesh_gpu_instancing")) {
        notices_.add("EXT_mesh_gpu_instancing on a node", where, "ignored", "EXT_mesh_gpu_instancing on nodes");
      }
      mesh(n.mesh, x);
    }
    for (int c : n.children) visit(c, x, depth + 1);
    on_path_[size_t(index)] = 0;
  }

  void mesh(int mi, const Xform& x) {
    const tinygltf::Mesh& m = model_.meshes[size_t(mi)];
    for (size_t pi = 0; pi < m.primitives.size(); ++pi) {
      const std::string where = "mesh " + std::to_string(mi) + (m.name.empty() ? "" : " '" + m.name + "'") +
                                " primitive " + std::to_string(pi);
      primitive(m.primitives[pi], x, where);
    }
  }

  // An accessor read into doubles, `ncomp` per element.
  struct Values {
    isc::detail::HugeVector<double> v;  // in 2 MiB pages (util/huge_pages.h): tens of megabytes
    size_t count = 0;
  };

  static int component_size(int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
      default: return 0;
    }
  }

  static double component(const uint8_t* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const int8_t c = int8_t(*p);
        return normalized ? std::max(c / 127.0, -1.0) : c;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t c;
        std::memcpy(&c, p, 2);
        return normalized ? std::max(c / 32767.0, -1.0) : c;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t c;
        std::memcpy(&c, p, 2);
        return normalized ? c / 65535.0 : c;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t c;
        std::memcpy(&c, p, 4);
        return c;
      }
      case TINYGLTF_COMPONENT_TYPE_INT: {
        int32_t c;
        std::memcpy(&c, p, 4);
        return c;
      }
      default: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      }
    }
  }

  // Bytes of buffer view `bvi` after checking it against its buffer; also
  // rejects meshopt-compressed views without usable fallback data.
  const uint8_t* view_bytes(int bvi, size_t* length, const std::string& where) {
    if (bvi < 0 || size_t(bvi) >= model_.bufferViews.size()) {
      fail(where + ": bufferView " + std::to_string(bvi) + " does not exist");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[size_t(bvi)];
    const std::string bw = where + ": bufferView " + std::to_string(bvi);
    if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) fail(bw + ": its buffer does not exist");
    const tinygltf::Buffer& b = model_.buffers[size_t(bv.buffer)];
    if (bv.extensions.count(kMeshopt)) {
      const auto be = b.extensions.find(kMeshopt);
      const bool fallback_only = be != b.extensions.end() && be->second.Has("fallback") &&
                                 be->second.Get("fallback").IsBool() && be->second.Get("fallback").Get<bool>();
      if (fallback_only || b.data.empty()) throw Error(kMeshFormatError, path_ + ": " + bw + ": " + decompress_hint(kMeshopt));
      notices_.add("uncompressed fallback of an " + std::string(kMeshopt) + " buffer view", bw, "used",
                   "uncompressed fallbacks of " + std::string(kMeshopt) + " buffer views");
    }
    if (bv.byteOffset > b.data.size() || bv.byteLength > b.data.size() - bv.byteOffset) {
      fail(bw + " (offset " + std::to_string(bv.byteOffset) + ", length " + std::to_string(bv.byteLength) +
           ") runs past the end of buffer " + std::to_string(bv.buffer) + " (" + std::to_string(b.data.size()) +
           " bytes)");
    }
    *length = bv.byteLength;
    return b.data.data() + bv.byteOffset;
  }

  Values read_accessor(int ai, int ncomp_wanted, bool indices, uint64_t max_count, const std::string& where0) {
    const std::string where = where0 + ": accessor " + std::to_string(ai);
    if (ai < 0 || size_t(ai) >= model_.accessors.size()) fail(where + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(ai)];
    const int cs = component_size(a.componentType);
    if (cs == 0) fail(where + ": unknown componentType " + std::to_string(a.componentType));
    const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (ncomp != ncomp_wanted) {
      fail(where + ": type must be " + (ncomp_wanted == 1 ? "SCALAR" : "VEC3"));
    }
    if (indices) {
      if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        fail(where + ": indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
      }
    } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_INT || a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      fail(where + ": POSITION must be FLOAT (or, with KHR_mesh_quantization, a byte or short type)");
    }
    if (a.count == 0) fail(where + ": count is 0");
    if (a.count > max_count) fail(where + ": count " + std::to_string(a.count) + " is over the importer's limit");
    const size_t elem = size_t(cs) * size_t(ncomp);
    // Check the byte range before allocating: the file bounds the count.
    const uint8_t* p = nullptr;
    size_t stride = elem;
    if (a.bufferView >= 0) {
      size_t len;
      const uint8_t* data = view_bytes(a.bufferView, &len, where);
      const tinygltf::BufferView& bv = model_.bufferViews[size_t(a.bufferView)];
      if (bv.byteStride != 0) {
        if (bv.byteStride < elem || bv.byteStride > 252) {
          fail(where + ": byteStride " + std::to_string(bv.byteStride) + " of bufferView " + std::to_string(a.bufferView) +
               " is outside " + std::to_string(elem) + "..252");
        }
        stride = bv.byteStride;
      }
      // offset + stride * (count - 1) + elem <= len, without overflow (count <= 2^30, stride <= 252).
      if (a.byteOffset > len || uint64_t(stride) * (a.count - 1) + elem > len - a.byteOffset) {
        fail(where + " (offset " + std::to_string(a.byteOffset) + ", " + std::to_string(a.count) + " elements of " +
             std::to_string(elem) + " bytes, stride " + std::to_string(stride) + ") runs past the end of bufferView " +
             std::to_string(a.bufferView) + " (" + std::to_string(len) + " bytes)");
      }
      p = data + a.byteOffset;
    } else {
      if (a.count > std::max<uint64_t>(uint64_t(1) << 20, 16 * uint64_t(file_bytes_))) {
        fail(where + ": count " + std::to_string(a.count) + " without bufferView is over the importer's limit");
      }
      if (!a.sparse.isSparse) {
        notices_.add("accessor without bufferView (all zeros)", where, "read", "accessors without bufferView (all zeros)");
      }
    }
    Values out;
    out.count = a.count;
    out.v.assign(a.count * size_t(ncomp), 0.0);  // no bufferView: zeros (glTF 3.6.2.1)
    if (p) {
      for (size_t i = 0; i < a.count; ++i, p += stride)
        for (int c = 0; c < ncomp; ++c) out.v[i * size_t(ncomp) + size_t(c)] = component(p + c * cs, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) apply_sparse(a, ncomp, cs, &out, where);
    return out;
  }

  void apply_sparse(const tinygltf::Accessor& a, int ncomp, int cs, Values* out, const std::string& where) {
    const auto& s = a.sparse;
    if (s.count <= 0 || size_t(s.count) > a.count) {
      fail(where + ": sparse.count " + std::to_string(s.count) + " is outside 1.." + std::to_string(a.count));
    }
    const int ict = s.indices.componentType;
    const int ics = component_size(ict);
    if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      fail(where + ": sparse.indices.componentType must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    }
    const size_t n = size_t(s.count);
    size_t ilen, vlen;
    const uint8_t* ip = view_bytes(s.indices.bufferView, &ilen, where + " sparse.indices");
    const uint8_t* vp = view_bytes(s.values.bufferView, &vlen, where + " sparse.values");
    if (s.indices.byteOffset < 0 || size_t(s.indices.byteOffset) > ilen || n * size_t(ics) > ilen - size_t(s.indices.byteOffset)) {
      fail(where + ": sparse.indices run past the end of their bufferView");
    }
    const size_t elem = size_t(cs) * size_t(ncomp);
    if (s.values.byteOffset < 0 || size_t(s.values.byteOffset) > vlen || n * elem > vlen - size_t(s.values.byteOffset)) {
      fail(where + ": sparse.values run past the end of their bufferView");
    }
    ip += s.indices.byteOffset;
    vp += s.values.byteOffset;
    double prev = -1;
    for (size_t i = 0; i < n; ++i) {
      const double k = component(ip + i * size_t(ics), ict, false);
      if (k >= double(a.count)) {
        fail(where + ": sparse index " + std::to_string(uint64_t(k)) + " is not below count " + std::to_string(a.count));
      }
      if (k <= prev) fail(where + ": sparse indices are not strictly increasing");
      prev = k;
      for (int c = 0; c < ncomp; ++c) {
        out->v[size_t(k) * size_t(ncomp) + size_t(c)] = component(vp + i * elem + size_t(c * cs), a.componentType, a.normalized);
      }
    }
  }

  void primitive(const tinygltf::Primitive& p, const Xform& x, const std::string& where) {
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) fail(where + ": unknown mode " + std::to_string(mode));
    if (mode < TINYGLTF_MODE_TRIANGLES) {
      notices_.add("primitive of mode " + mode_name(mode), where, "skipped", "primitives of mode " + mode_name(mode));
      return;
    }
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) {
      notices_.add("primitive without POSITION", where, "skipped", "primitives without POSITION");
      return;
    }
    if (p.extensions.count(kDraco)) {
      // Without the extension required, the accessors must hold an uncompressed fallback.
      const int ai = pos->second;
      const bool has_data = ai >= 0 && size_t(ai) < model_.accessors.size() &&
                            (model_.accessors[size_t(ai)].bufferView >= 0 || model_.accessors[size_t(ai)].sparse.isSparse);
      if (!has_data) throw Error(kMeshFormatError, path_ + ": " + where + ": " + decompress_hint(kDraco));
      notices_.add("uncompressed fallback of a " + std::string(kDraco) + " primitive", where, "used",
                   "uncompressed fallbacks of " + std::string(kDraco) + " primitives");
    }
    if (!p.targets.empty()) notices_.add("morph targets of a primitive", where, "ignored", "morph targets of primitives");

    const Values v = read_accessor(pos->second, 3, false, kMaxImportVertices, where + " POSITION");
    const uint64_t nv = v.count;
    isc::detail::HugeVector<uint32_t> idx;
    if (p.indices >= 0) {
      const Values iv = read_accessor(p.indices, 1, true, 3 * kMaxImportTriangles, where + " indices");
      idx.resize(iv.count);
      for (size_t i = 0; i < iv.count; ++i) {
        if (iv.v[i] >= double(nv)) {
          fail(where + ": index " + std::to_string(uint64_t(iv.v[i])) + " (entry " + std::to_string(i) +
               " of accessor " + std::to_string(p.indices) + ") is not below the vertex count " + std::to_string(nv));
        }
        idx[i] = uint32_t(iv.v[i]);
      }
    } else {
      idx.resize(size_t(nv));
      for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
    }
    const size_t n = idx.size();
    const uint64_t tris = mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : (n >= 3 ? n - 2 : 0);
    if (mode == TINYGLTF_MODE_TRIANGLES && n % 3 != 0) {
      notices_.add("primitive whose index count is not a multiple of 3 (trailing indices ignored)", where, "read",
                   "primitives whose index count is not a multiple of 3 (trailing indices ignored)");
    }
    // Budget against instancing one accessor many times. Every instance
    // copies the accessor's vertices, so they count as well as the triangles
    // (a mesh of many vertices and one triangle, instanced by many nodes, must
    // not expand a small file into gigabytes of positions; tests/fuzz/test_limits.cpp).
    emitted_ += tris + nv;
    if (emitted_ > std::max<uint64_t>(uint64_t(1) << 22, 16 * uint64_t(file_bytes_))) {
      fail(where + ": node instancing expands the file to more vertices and triangles than the importer allows");
    }

    sink_->begin_part(x, false, nv, where);
    sink_->reserve_triangles(tris);
    for (size_t i = 0; i < v.count; ++i) sink_->vertex(v.v[3 * i], v.v[3 * i + 1], v.v[3 * i + 2], where);
    size_t degenerate = 0;
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (a == b || b == c || a == c) {
        ++degenerate;  // strips use them to join runs
        return;
      }
      sink_->triangle(a, b, c);
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (size_t i = 0; i + 2 < n; i += 3) sink_->triangle(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // glTF 3.7.2.1: p_i = {v_i, v_(i+(1+i%2)), v_(i+(2-i%2))}
      for (size_t i = 0; i + 2 < n; ++i) tri(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]);
    } else {
      // glTF 3.7.2.1: p_i = {v_(i+1), v_(i+2), v_0}
      for (size_t i = 0; i + 2 < n; ++i) tri(idx[i + 1], idx[i + 2], idx[0]);
    }
    if (degenerate && degenerate_ == 0) degenerate_where_ = where;
    degenerate_ += degenerate;
  }

  const std::string& path_;
  tinygltf::Model model_;
  MeshSink* sink_ = nullptr;
  Notices notices_;
  std::vector<char> on_path_;
  bool uses_draco_ = false, uses_meshopt_ = false;
  size_t file_bytes_ = 0;
  uint64_t degenerate_ = 0;
  std::string degenerate_where_;
  uint64_t emitted_ = 0;
};

}  // namespace

ImportedMesh read_gltf(const std::string& path) {
  return GltfReader(path).read();
}

}  // namespace isc::convert::detail

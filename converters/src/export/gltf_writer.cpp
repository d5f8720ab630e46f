// glTF 2.0 writer (.glb, .gltf + .bin, .gltf with a data URI). See
// mesh_export.h for the content.
//
// The JSON is built with nlohmann-json; the buffer is never assembled in
// memory: its bytes go from the meshes straight to the output file (the GLB
// BIN chunk, the .bin, or base64 inside the data URI) through
// isc::detail::AtomicWriter, which writes PATH.tmp-XXXXXX and renames it into
// place, and reports every failed write (a full disk, say) as ErrorCode::Io
// naming the path. tinygltf's writer, which this replaces, copies the buffer
// twice (into its model, then into its own GLB buffer) and checks none of its
// writes: for the 548 k-vertex ch2 skin the export took 143-172 ms with it.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "export/export_internal.h"
#include "util/atomic_file.h"

namespace isc::convert::detail {
namespace {

using nlohmann::json;

// glTF 2.0 constants (§5.1.3 accessor component types, §5.11 buffer view
// targets, §5.24.2 primitive mode).
constexpr int kComponentUnsignedShort = 5123;
constexpr int kComponentUnsignedInt = 5125;
constexpr int kComponentFloat = 5126;
constexpr int kTargetArrayBuffer = 34962;
constexpr int kTargetElementArrayBuffer = 34963;
constexpr int kModeTriangles = 4;
// 65535 is the primitive restart value of UNSIGNED_SHORT indices and may not
// occur, so 16-bit indices serve meshes of at most 65535 vertices (0..65534).
constexpr size_t kMaxShortIndexedVertices = 65535;
// GLB stores its total length in 32 bits, and readers commonly use 32-bit
// sizes for a data URI's decoded bytes; keep room for the JSON.
constexpr uint64_t kMaxGlbBufferBytes = (uint64_t(1) << 32) - (uint64_t(64) << 20);
constexpr uint64_t kMaxEmbeddedBufferBytes = kMaxGlbBufferBytes / 4 * 3;
constexpr char kDataUriPrefix[] = "data:application/octet-stream;base64,";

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

constexpr uint64_t align4(uint64_t n) { return (n + 3) & ~uint64_t(3); }

// ---- the buffer ---------------------------------------------------------------------
// Per mesh, its views in buffer 0, in this order, each starting 4-aligned:
// positions (VEC3 float), normals (VEC3 float, when computed), indices
// (uint16 up to kMaxShortIndexedVertices vertices, else uint32).
struct MeshLayout {
  uint64_t positions = 0, normals = 0, indices = 0;
  bool short_indices = false;
};
struct Layout {
  std::vector<MeshLayout> meshes;
  uint64_t bytes = 0;  // a multiple of 4: no GLB padding after the buffer
};

Layout plan(const Prepared& p) {
  Layout l;
  uint64_t at = 0;
  for (const PreparedMesh& m : p.meshes) {
    MeshLayout ml;
    const uint64_t nv = m.vertex_count(), ni = 3 * uint64_t(m.triangle_count());
    ml.short_indices = nv <= kMaxShortIndexedVertices;
    ml.positions = at;
    at += 12 * nv;
    if (!m.normals.empty()) {
      ml.normals = at;
      at += 12 * nv;
    }
    ml.indices = at;
    at = align4(at + (ml.short_indices ? 2 : 4) * ni);
    l.meshes.push_back(ml);
  }
  l.bytes = at;
  return l;
}

// Where the buffer's bytes go: the output file, or base64 into it.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void put(const unsigned char* data, size_t size) = 0;
};

class FileSink : public ByteSink {
 public:
  explicit FileSink(isc::detail::AtomicWriter& w) : w_(w) {}
  void put(const unsigned char* data, size_t size) override { w_.write(data, size); }

 private:
  isc::detail::AtomicWriter& w_;
};

// RFC 4648 base64 with padding, written in blocks.
class Base64Sink : public ByteSink {
 public:
  explicit Base64Sink(isc::detail::AtomicWriter& w) : w_(w) {}
  void put(const unsigned char* data, size_t size) override {
    for (size_t i = 0; i < size; ++i) {
      pending_[npending_++] = data[i];
      if (npending_ == 3) emit_group(3);
    }
  }
  void finish() {
    if (npending_ > 0) emit_group(npending_);
    flush();
  }

 private:
  void emit_group(int n) {
    static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const uint32_t v = uint32_t(pending_[0]) << 16 | uint32_t(n > 1 ? pending_[1] : 0) << 8 | (n > 2 ? pending_[2] : 0);
    char* o = out_ + nout_;
    o[0] = kAlphabet[v >> 18];
    o[1] = kAlphabet[(v >> 12) & 63];
    o[2] = n > 1 ? kAlphabet[(v >> 6) & 63] : '=';
    o[3] = n > 2 ? kAlphabet[v & 63] : '=';
    nout_ += 4;
    npending_ = 0;
    if (nout_ == sizeof out_) flush();
  }
  void flush() {
    w_.write(out_, nout_);
    nout_ = 0;
  }
  isc::detail::AtomicWriter& w_;
  unsigned char pending_[3] = {0, 0, 0};
  int npending_ = 0;
  char out_[64 * 1024];
  size_t nout_ = 0;
};

constexpr bool host_is_little_endian() {
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
  return __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
#else
  return false;
#endif
}

// 32-bit words (float or uint32) little-endian: as they are on a
// little-endian host, else through a block buffer.
template <class T>
void put32(ByteSink& sink, const T* values, size_t count) {
  static_assert(sizeof(T) == 4, "32-bit values");
  if (host_is_little_endian()) {
    sink.put(reinterpret_cast<const unsigned char*>(values), 4 * count);
    return;
  }
  unsigned char block[16 * 1024];
  for (size_t done = 0; done < count;) {
    const size_t n = std::min(count - done, sizeof block / 4);
    for (size_t i = 0; i < n; ++i) {
      uint32_t w;
      std::memcpy(&w, &values[done + i], 4);
      for (int k = 0; k < 4; ++k) block[4 * i + k] = static_cast<unsigned char>(w >> (8 * k));
    }
    sink.put(block, 4 * n);
    done += n;
  }
}

void put_u16(ByteSink& sink, const uint32_t* values, size_t count) {
  unsigned char block[16 * 1024];
  for (size_t done = 0; done < count;) {
    const size_t n = std::min(count - done, sizeof block / 2);
    for (size_t i = 0; i < n; ++i) {
      block[2 * i] = static_cast<unsigned char>(values[done + i] & 0xff);
      block[2 * i + 1] = static_cast<unsigned char>(values[done + i] >> 8);
    }
    sink.put(block, 2 * n);
    done += n;
  }
}

// The whole buffer, in the order of plan().
void put_buffer(ByteSink& sink, const Prepared& p, const Layout& l) {
  static const unsigned char kZeros[4] = {0, 0, 0, 0};
  uint64_t at = 0;
  for (size_t k = 0; k < p.meshes.size(); ++k) {
    const PreparedMesh& m = p.meshes[k];
    const size_t nv = m.vertex_count(), ni = 3 * m.triangle_count();
    put32(sink, m.positions(), 3 * nv);
    if (!m.normals.empty()) put32(sink, m.normals.data(), 3 * nv);
    if (l.meshes[k].short_indices) {
      put_u16(sink, m.triangles(), ni);
    } else {
      put32(sink, m.triangles(), ni);
    }
    at = l.meshes[k].indices + (l.meshes[k].short_indices ? 2 : 4) * uint64_t(ni);
    sink.put(kZeros, size_t(align4(at) - at));
  }
}

// ---- the JSON -----------------------------------------------------------------------
json buffer_view(uint64_t offset, uint64_t length, int target) {
  json v = {{"buffer", 0}, {"byteLength", length}, {"target", target}};  // byteStride unset: tightly packed
  if (offset != 0) v["byteOffset"] = offset;
  return v;
}

json accessor(size_t view, int component, const char* type, uint64_t count) {
  return {{"bufferView", view}, {"componentType", component}, {"count", count}, {"type", type}};
}

// The glTF document; `buffer_uri` is null for GLB (buffer 0 is the BIN chunk).
json document(const Prepared& p, const Layout& l, const ExportOptions& options, const std::string* buffer_uri,
              ExportSummary* summary) {
  json doc;
  doc["asset"] = {{"generator", std::string("libisc ") + isc::kLibraryVersion}, {"version", "2.0"}};
  doc["scene"] = 0;
  // The scene's name also keeps a scene without nodes a JSON object.
  json scene = {{"name", "isosurfaces"}};
  json nodes = json::array(), meshes = json::array(), materials = json::array(), accessors = json::array(),
       views = json::array();
  json root_children = json::array();
  if (options.z_up) {
    // World +z up, +y forward: glTF (x, y, z) = (-x, z, y), a rotation
    // (determinant +1); glTF matrices are column-major.
    nodes.push_back({{"name", "z_up"},
                     {"matrix", {-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0}}});
  }
  json scene_nodes = json::array();
  if (options.z_up) scene_nodes.push_back(0);
  const std::vector<Appearance> look = appearances(p, options);
  for (size_t k = 0; k < p.meshes.size(); ++k) {
    const PreparedMesh& m = p.meshes[k];
    const MeshLayout& ml = l.meshes[k];
    const size_t nv = m.vertex_count(), ni = 3 * m.triangle_count();
    json attributes;

    // glTF §5.1.7: POSITION needs min and max, and validators compare them
    // with the float values in the buffer, so take them from those.
    const float* pos = m.positions();
    float lo[3] = {pos[0], pos[1], pos[2]}, hi[3] = {pos[0], pos[1], pos[2]};
    for (size_t v = 1; v < nv; ++v) {
      for (int c = 0; c < 3; ++c) {
        const float x = pos[3 * v + c];
        if (x < lo[c]) lo[c] = x;
        if (x > hi[c]) hi[c] = x;
      }
    }
    views.push_back(buffer_view(ml.positions, 12 * uint64_t(nv), kTargetArrayBuffer));
    json a = accessor(views.size() - 1, kComponentFloat, "VEC3", nv);
    a["min"] = {double(lo[0]), double(lo[1]), double(lo[2])};
    a["max"] = {double(hi[0]), double(hi[1]), double(hi[2])};
    accessors.push_back(a);
    attributes["POSITION"] = accessors.size() - 1;
    if (!m.normals.empty()) {
      views.push_back(buffer_view(ml.normals, 12 * uint64_t(nv), kTargetArrayBuffer));
      accessors.push_back(accessor(views.size() - 1, kComponentFloat, "VEC3", nv));
      attributes["NORMAL"] = accessors.size() - 1;
    }
    views.push_back(
        buffer_view(ml.indices, (ml.short_indices ? 2 : 4) * uint64_t(ni), kTargetElementArrayBuffer));
    accessors.push_back(accessor(views.size() - 1, ml.short_indices ? kComponentUnsignedShort : kComponentUnsignedInt,
                                 "SCALAR", ni));
    const size_t indices = accessors.size() - 1;

    const std::string name = sanitize_utf8(m.name);
    const Appearance& look_k = look[k];
    json material = {{"name", name},
                     {"pbrMetallicRoughness",
                      {{"baseColorFactor",
                        {srgb_to_linear(look_k.srgb[0]), srgb_to_linear(look_k.srgb[1]),
                         srgb_to_linear(look_k.srgb[2]), look_k.opacity}},
                       {"metallicFactor", 0.0},
                       {"roughnessFactor", 0.5}}},
                     {"doubleSided", true}};  // an isosurface cut open by the grid's boundary shows its inner side
    if (look_k.opacity < 1) material["alphaMode"] = "BLEND";
    materials.push_back(material);
    meshes.push_back({{"name", name},
                      {"primitives",
                       {{{"attributes", attributes},
                         {"indices", indices},
                         {"material", materials.size() - 1},
                         {"mode", kModeTriangles}}}}});
    json node = {{"name", name}, {"mesh", meshes.size() - 1}};
    if (!std::isnan(m.isovalue)) node["extras"] = {{"isovalue", m.isovalue}};  // three.js: the node's userData.isovalue
    nodes.push_back(node);
    (options.z_up ? root_children : scene_nodes).push_back(nodes.size() - 1);
    summary->objects.push_back({name, m.source, nv, m.triangle_count()});
  }
  if (options.z_up && !root_children.empty()) nodes[0]["children"] = root_children;
  if (!scene_nodes.empty()) scene["nodes"] = scene_nodes;
  doc["scenes"] = json::array({scene});
  if (!nodes.empty()) doc["nodes"] = nodes;
  if (!p.meshes.empty()) {  // no buffer without meshes: glTF forbids zero-length buffers
    doc["meshes"] = meshes;
    doc["materials"] = materials;
    doc["accessors"] = accessors;
    doc["bufferViews"] = views;
    json buffer = {{"byteLength", l.bytes}};
    if (buffer_uri) buffer["uri"] = *buffer_uri;
    doc["buffers"] = json::array({buffer});
  }
  return doc;
}

std::string dump(const json& doc, int indent) {
  // Names are valid UTF-8 already (sanitize_utf8); replace guards the rest.
  return doc.dump(indent, ' ', false, json::error_handler_t::replace);
}

void put_u32le(unsigned char* p, uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<unsigned char>(v >> (8 * k));
}

// GLB (glTF §4.4): header, JSON chunk padded with spaces, BIN chunk.
void write_glb(const Prepared& p, const Layout& l, const std::string& out_path, const ExportOptions& options,
               ExportSummary* objects) {
  isc::detail::AtomicWriter w(out_path, options.overwrite);
  std::string text = dump(document(p, l, options, nullptr, objects), -1);
  text.append(size_t(align4(text.size()) - text.size()), ' ');
  const bool has_bin = !p.meshes.empty();
  const uint64_t total = 12 + 8 + text.size() + (has_bin ? 8 + l.bytes : 0);
  unsigned char head[20];
  std::memcpy(head, "glTF", 4);
  put_u32le(head + 4, 2);
  put_u32le(head + 8, uint32_t(total));
  put_u32le(head + 12, uint32_t(text.size()));
  std::memcpy(head + 16, "JSON", 4);
  w.write(head, 20);
  w.write(text.data(), text.size());
  if (has_bin) {
    unsigned char bin[8];
    put_u32le(bin, uint32_t(l.bytes));
    std::memcpy(bin + 4, "BIN\0", 4);
    w.write(bin, 8);
    FileSink sink(w);
    put_buffer(sink, p, l);
  }
  w.commit();
}

// .gltf with the buffer in NAME.bin, or embedded as a data URI. Pretty JSON,
// ending in a newline.
void write_gltf_json(const Prepared& p, const Layout& l, const std::string& out_path, const ExportOptions& options,
                     ExportSummary* objects, std::vector<std::string>* files) {
  const bool separate_bin = !options.embed_buffer && !p.meshes.empty();
  const std::string bin_path = gltf_bin_path(out_path);
  // The .gltf's writer first, so that an unwritable folder is reported for the
  // path the caller asked for.
  isc::detail::AtomicWriter w(out_path, options.overwrite);
  if (!options.embed_buffer || p.meshes.empty()) {
    const std::string uri = uri_escape(base_name(bin_path));
    const std::string text = dump(document(p, l, options, separate_bin ? &uri : nullptr, objects), 2) + "\n";
    std::optional<isc::detail::AtomicWriter> bw;
    if (separate_bin) {
      bw.emplace(bin_path, options.overwrite);
      FileSink sink(*bw);
      put_buffer(sink, p, l);
    }
    w.write(text.data(), text.size());
    if (bw) bw->commit();  // the .bin first, so that a .gltf never appears without its buffer
    try {
      w.commit();
    } catch (...) {
      if (bw) ::unlink(bin_path.c_str());
      throw;
    }
    files->push_back(out_path);
    if (bw) files->push_back(bin_path);
    return;
  }
  // Embedded: the document with a placeholder uri, written around the
  // base64 of the buffer. The placeholder holds a character that escaping
  // turns into "\u0001", which no other string of the document can contain
  // as written (names are escaped the same way).
  const std::string placeholder = std::string("\x01") + "buffer";
  const std::string text = dump(document(p, l, options, &placeholder, objects), 2) + "\n";
  const std::string marker = "\"\\u0001buffer\"";
  const size_t at = text.find(marker);
  if (at == std::string::npos || text.find(marker, at + 1) != std::string::npos)
    throw std::logic_error(out_path + ": the glTF document's buffer uri placeholder is not found once");
  w.write(text.data(), at + 1);  // up to the opening quote
  w.write(kDataUriPrefix, sizeof kDataUriPrefix - 1);
  Base64Sink sink(w);
  put_buffer(sink, p, l);
  sink.finish();
  w.write(text.data() + at + marker.size() - 1, text.size() - (at + marker.size() - 1));  // the closing quote on
  w.commit();
  files->push_back(out_path);
}

}  // namespace

std::string gltf_bin_path(const std::string& gltf_path) {
  const std::string base = base_name(gltf_path);
  const size_t dot = base.find_last_of('.');
  const size_t keep = gltf_path.size() - (dot == std::string::npos ? 0 : base.size() - dot);
  return gltf_path.substr(0, keep) + ".bin";
}

void write_gltf(const Prepared& p, const std::string& out_path, bool binary, const ExportOptions& options,
                ExportSummary* summary) {
  const bool separate_bin = !binary && !options.embed_buffer;
  if (!options.overwrite) {
    isc::detail::check_output_absent(out_path);
    if (separate_bin) isc::detail::check_output_absent(gltf_bin_path(out_path));
  }
  const Layout l = plan(p);
  if (binary && l.bytes > kMaxGlbBufferBytes) {
    throw Error(ErrorCode::InvalidArgument,
                out_path + ": the meshes need " + std::to_string(l.bytes) +
                    " buffer bytes, over the 4 GiB a .glb can hold; write a .gltf with a .bin instead");
  }
  if (!binary && options.embed_buffer && l.bytes > kMaxEmbeddedBufferBytes) {
    throw Error(ErrorCode::InvalidArgument, out_path + ": the meshes need " + std::to_string(l.bytes) +
                                                " buffer bytes, too many for a data URI; write a separate .bin");
  }
  ExportSummary objects;
  std::vector<std::string> files;
  if (binary) {
    write_glb(p, l, out_path, options, &objects);
    files.push_back(out_path);
  } else {
    write_gltf_json(p, l, out_path, options, &objects, &files);
  }
  summary->objects = std::move(objects.objects);
  for (std::string& f : files) summary->files.push_back(std::move(f));
}

}  // namespace isc::convert::detail

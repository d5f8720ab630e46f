// isc info: what an .isc file holds, from its headers only (no mesh decoding).
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "isc/isc.h"

namespace isc::cli {
namespace {

using Json = nlohmann::ordered_json;

const char* const kStreamNames[3] = {"octree", "symbols", "tvalues"};

// §3: version_major and version_minor as stored (a 1.0 reader accepts any minor).
std::string stored_format_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[12] = {};
  if (in.read(reinterpret_cast<char*>(h), sizeof h)) {
    return std::to_string(h[8] | (h[9] << 8)) + "." + std::to_string(h[10] | (h[11] << 8));
  }
  return std::to_string(kFormatVersionMajor) + "." + std::to_string(kFormatVersionMinor);
}

std::array<double, 3> spacing_of(const Affine& a) {
  std::array<double, 3> s{};
  for (int c = 0; c < 3; ++c) {
    s[c] = std::sqrt(a.m[0][c] * a.m[0][c] + a.m[1][c] * a.m[1][c] + a.m[2][c] * a.m[2][c]);
  }
  return s;
}

std::string lossless_text(const Grid& g, const Surface& s) {
  const int m = s.tbits;
  const std::string accuracy = format("signs and crossed edges exact, vertices within 2^-%d of an edge", m + 1);
  if (!voxel_type_is_integer(g.voxel_type)) {
    return format("m=%d (%s voxels): %s", m, voxel_type_name(g.voxel_type), accuracy.c_str());
  }
  const int depth = voxel_type_bits(g.voxel_type);
  if (tbits_reach_voxel_depth(g.voxel_type, m)) {
    return format("m=%d reaches the %d-bit voxel depth: the seed's lossless setting (spec §8.2): %s", m, depth,
                  accuracy.c_str());
  }
  return format("m=%d is below the %d-bit voxel depth: %s", m, depth, accuracy.c_str());
}

Json bpv_json(uint64_t bytes, uint64_t vertices) {
  if (vertices == 0) return nullptr;
  return 8.0 * static_cast<double>(bytes) / static_cast<double>(vertices);
}

}  // namespace

int run_info(const InfoArgs& a) {
  const File file = input_step(a.input, [&] { return read_file(a.input); });
  const int64_t size = file_size(a.input);
  const uint64_t file_bytes = size < 0 ? 0 : static_cast<uint64_t>(size);
  const std::string version = stored_format_version(a.input);
  const Grid& g = file.grid;
  const double det = g.affine.determinant();
  const auto spacing = spacing_of(g.affine);
  uint64_t total_vertices = 0;
  for (const Surface& s : file.surfaces) total_vertices += s.edge_count;

  if (a.json) {
    Json j;
    j["file"] = a.input;
    j["file_bytes"] = file_bytes;
    j["format_version"] = version;
    Json grid;
    grid["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
    grid["voxel_type"] = voxel_type_name(g.voxel_type);
    grid["padded"] = g.padded;
    Json affine = Json::array();
    for (const auto& row : g.affine.m) affine.push_back({row[0], row[1], row[2], row[3]});
    grid["affine"] = affine;
    grid["determinant_sign"] = det > 0 ? 1 : det < 0 ? -1 : 0;
    grid["spacing"] = {spacing[0], spacing[1], spacing[2]};
    grid["value_range"] = {g.value_min, g.value_max};
    j["grid"] = grid;
    Json meta = Json::object();
    for (const auto& kv : file.metadata) meta[kv.first] = kv.second;
    j["metadata"] = meta;
    Json surfaces = Json::array();
    for (size_t i = 0; i < file.surfaces.size(); ++i) {
      const Surface& s = file.surfaces[i];
      const uint64_t bytes = s.chunk_bytes();
      Json sj;
      sj["index"] = i;
      sj["isovalue"] = s.isovalue;
      sj["tbits"] = s.tbits;
      sj["codec"] = codec_name(s.codec);
      sj["voxel_values"] = s.voxel_values;  // §6.4.8: stream 2 holds the end points' voxel values
      sj["lossless_setting"] = tbits_reach_voxel_depth(g.voxel_type, s.tbits);
      sj["origin_inside"] = s.origin_inside;
      sj["points"] = s.point_count;
      sj["edges"] = s.edge_count;
      sj["vertices"] = s.edge_count;  // §11: one decoded vertex per crossed edge
      sj["triangles"] = s.triangle_count;
      sj["bytes"] = bytes;
      sj["bits_per_vertex"] = bpv_json(bytes, s.edge_count);
      Json streams = Json::object();
      for (int k = 0; k < 3; ++k) {
        Json st;
        st["raw_bytes"] = s.raw_size[k];
        st["bytes"] = s.stream[k].size();
        st["bits_per_vertex"] = bpv_json(s.stream[k].size(), s.edge_count);
        streams[kStreamNames[k]] = st;
      }
      sj["streams"] = streams;
      surfaces.push_back(sj);
    }
    j["surfaces"] = surfaces;
    j["total_bits_per_vertex"] = bpv_json(file_bytes, total_vertices);
    std::printf("%s\n", j.dump(2, ' ', false, Json::error_handler_t::replace).c_str());
    return kExitOk;
  }

  std::printf("file         %s\n", sanitize_text(a.input).c_str());
  std::printf("size         %llu bytes, format %s\n", static_cast<unsigned long long>(file_bytes), version.c_str());
  std::printf("grid         %u x %u x %u points, voxel type %s%s\n", g.dims[0], g.dims[1], g.dims[2],
              voxel_type_name(g.voxel_type),
              g.padded ? ", padded (source volume less one layer per side, --close)" : "");
  std::printf("value range  %s .. %s (stored units)\n", shortest(g.value_min).c_str(), shortest(g.value_max).c_str());
  for (int r = 0; r < 3; ++r) {
    const auto& row = g.affine.m[r];
    std::printf("%s [ %s %s %s | %s ]\n", r == 0 ? "affine      " : "            ", shortest(row[0]).c_str(),
                shortest(row[1]).c_str(), shortest(row[2]).c_str(), shortest(row[3]).c_str());
  }
  std::printf("             det %s, spacing %s x %s x %s\n",
              det > 0 ? "> 0 (right-handed)" : det < 0 ? "< 0 (left-handed: triangles written a, c, b)" : "= 0",
              shortest(spacing[0]).c_str(), shortest(spacing[1]).c_str(), shortest(spacing[2]).c_str());
  if (file.metadata.empty()) {
    std::printf("metadata     (none)\n");
  } else {
    for (size_t i = 0; i < file.metadata.size(); ++i) {
      std::printf("%s %s = %s\n", i == 0 ? "metadata    " : "            ",
                  sanitize_text(file.metadata[i].first).c_str(), sanitize_text(file.metadata[i].second).c_str());
    }
  }
  std::printf("surfaces     %zu\n", file.surfaces.size());
  for (size_t i = 0; i < file.surfaces.size(); ++i) {
    const Surface& s = file.surfaces[i];
    const uint64_t bytes = s.chunk_bytes();
    std::printf("\nsurface %zu\n", i);
    std::printf("  isovalue   %s, m=%d, codec %s%s\n", shortest(s.isovalue).c_str(), s.tbits, codec_name(s.codec),
                s.voxel_values ? ", t-values as voxel values (§6.4.8)" : "");
    std::printf("  accuracy   %s\n", lossless_text(g, s).c_str());
    std::printf("  counts     %u points, %u crossed edges (= edge vertices), %u triangles\n", s.point_count,
                s.edge_count, s.triangle_count);
    std::printf("  size       %llu bytes, %s bits per vertex\n", static_cast<unsigned long long>(bytes),
                bits_per_vertex_text(bytes, s.edge_count).c_str());
    std::printf("  %-10s %12s %12s %12s\n", "stream", "raw bytes", "bytes", "bits/vertex");
    for (int k = 0; k < 3; ++k) {
      std::printf("  %-10s %12u %12zu %12s\n", kStreamNames[k], s.raw_size[k], s.stream[k].size(),
                  bits_per_vertex_text(s.stream[k].size(), s.edge_count, 3).c_str());
    }
  }
  std::printf("\ntotal        %llu bytes, %llu vertices, %s bits per vertex\n",
              static_cast<unsigned long long>(file_bytes), static_cast<unsigned long long>(total_vertices),
              bits_per_vertex_text(file_bytes, total_vertices).c_str());
  return kExitOk;
}

}  // namespace isc::cli

// MetaImage reader: .mhd (header, data in ElementDataFile) and .mha
// (ElementDataFile = LOCAL, data after the header). Binary data only, raw or
// zlib-compressed (CompressedData = True).
#include <cmath>
#include <cctype>
#include <map>
#include <memory>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

struct Field {
  std::string key;  // as spelled in the file
  std::string value;
  int line = 0;
};

class MetaHeader {
 public:
  explicit MetaHeader(const std::string& path) : path_(path) {}
  std::map<std::string, Field> fields;  // by lower-case key

  const Field* get(const std::string& key) const {
    const auto it = fields.find(to_lower(key));
    return it == fields.end() ? nullptr : &it->second;
  }
  const Field* get_any(std::initializer_list<const char*> keys) const {
    for (const char* k : keys) {
      if (const Field* f = get(k)) return f;
    }
    return nullptr;
  }
  const Field& require(const std::string& key) const {
    const Field* f = get(key);
    if (!f) fail(ErrorCode::VolumeHeader, path_, "missing required header field '" + key + "'");
    return *f;
  }
  [[noreturn]] void bad(const Field& f, const std::string& rule) const {
    fail(ErrorCode::VolumeHeader, path_,
         "header field '" + f.key + "' = " + quote(f.value) + " (line " + std::to_string(f.line) + ") " + rule);
  }
  bool boolean(const Field& f) const {
    const std::string v = to_lower(f.value);
    if (v == "true" || v == "1" || v == "yes") return true;
    if (v == "false" || v == "0" || v == "no") return false;
    bad(f, "is neither True nor False");
  }
  std::vector<double> numbers(const Field& f, size_t count) const {
    const std::vector<std::string> tok = split_ws(f.value);
    if (tok.size() != count) bad(f, "has " + std::to_string(tok.size()) + " values, expected " + std::to_string(count));
    std::vector<double> out;
    for (const std::string& t : tok) {
      double d;
      if (!parse_double(t, &d) || !std::isfinite(d)) bad(f, "has a value " + quote(t) + " that is not a finite number");
      out.push_back(d);
    }
    return out;
  }

 private:
  std::string path_;
};

bool element_type(const std::string& v, VoxelType* t) {
  static const std::pair<const char*, VoxelType> table[] = {
      {"MET_UCHAR", VoxelType::U8},  {"MET_CHAR", VoxelType::I8},  {"MET_USHORT", VoxelType::U16},
      {"MET_SHORT", VoxelType::I16}, {"MET_UINT", VoxelType::U32}, {"MET_INT", VoxelType::I32},
      {"MET_FLOAT", VoxelType::F32}, {"MET_DOUBLE", VoxelType::F64}};
  for (const auto& e : table) {
    if (iequals(v, e.first)) {
      *t = e.second;
      return true;
    }
  }
  return false;
}

}  // namespace

Volume read_metaimage(const std::string& path) {
  InputFile f(path);
  const std::vector<uint8_t> head = f.read_prefix(0, kMaxTextHeader);
  const std::string text(head.begin(), head.end());

  // "Key = Value" lines up to and including ElementDataFile.
  MetaHeader h(path);
  size_t pos = 0;
  int line_no = 0;
  bool have_data_file = false;
  uint64_t local_offset = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) {
      if (text.size() < f.size()) break;  // header longer than the limit
      eol = text.size();
    }
    ++line_no;
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const size_t eq = line.find('=');
    const std::string key = eq == std::string::npos ? std::string() : trim(line.substr(0, eq));
    bool key_ok = !key.empty();
    for (char c : key) key_ok = key_ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!key_ok) {
      if (h.fields.empty()) {
        fail(ErrorCode::VolumeFormat, path,
             "line 1 " + quote(line) + " is not 'Key = Value': not a MetaImage header");
      }
      fail(ErrorCode::VolumeHeader, path, "header line " + std::to_string(line_no) + " " + quote(line) +
                                              " is not 'Key = Value'");
    }
    const std::string lk = to_lower(key);
    if (h.fields.count(lk)) {
      fail(ErrorCode::VolumeHeader, path, "header field '" + key + "' appears twice");
    }
    h.fields[lk] = Field{key, trim(line.substr(eq + 1)), line_no};
    if (lk == "elementdatafile") {
      have_data_file = true;
      local_offset = std::min<uint64_t>(pos, text.size());
      break;
    }
  }
  if (!h.get("NDims") && !h.get("ObjectType")) {
    fail(ErrorCode::VolumeFormat, path, "no 'ObjectType' or 'NDims' field: not a MetaImage header");
  }
  if (!have_data_file) {
    fail(ErrorCode::VolumeHeader, path,
         "missing required header field 'ElementDataFile' (it must end the header, within the first " +
             std::to_string(kMaxTextHeader) + " bytes)");
  }
  if (const Field* o = h.get("ObjectType")) {
    if (!iequals(o->value, "Image")) h.bad(*o, "is not 'Image'");
  }

  // Dimensions.
  const Field& nd = h.require("NDims");
  int64_t ndims = 0;
  if (!parse_int(nd.value, &ndims) || ndims < 1 || ndims > 4) h.bad(nd, "is not an integer in 1..4");
  const Field& ds = h.require("DimSize");
  const std::vector<std::string> dtok = split_ws(ds.value);
  if (int64_t(dtok.size()) != ndims) {
    h.bad(ds, "has " + std::to_string(dtok.size()) + " values, but NDims = " + std::to_string(ndims));
  }
  int64_t dims[3] = {1, 1, 1};
  for (int64_t i = 0; i < ndims; ++i) {
    int64_t v;
    if (!parse_int(dtok[size_t(i)], &v)) h.bad(ds, "has a non-integer value " + quote(dtok[size_t(i)]));
    if (i < 3) dims[i] = v;
    else if (v != 1) h.bad(ds, "describes a 4-D image (only 3-D volumes are supported)");
  }
  check_dims(path, "DimSize", dims);

  Volume vol;
  const Field& et = h.require("ElementType");
  if (!element_type(et.value, &vol.type)) {
    h.bad(et, "is not a supported element type (supported: MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, "
              "MET_UINT, MET_INT, MET_FLOAT, MET_DOUBLE)");
  }
  if (const Field* c = h.get("ElementNumberOfChannels")) {
    int64_t n;
    if (!parse_int(c->value, &n) || n != 1) h.bad(*c, "is not 1 (only scalar volumes are supported)");
  }
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};

  // Geometry: world = Offset + sum_i TransformMatrix[i*N..i*N+N) * spacing[i] * index[i].
  const size_t n = size_t(ndims);
  std::vector<double> spacing(n, 1.0), origin(n, 0.0), tm(n * n, 0.0);
  for (size_t i = 0; i < n; ++i) tm[i * n + i] = 1;
  if (const Field* s = h.get_any({"ElementSpacing", "ElementSize"})) {
    spacing = h.numbers(*s, n);
    for (double v : spacing) {
      if (v == 0) h.bad(*s, "has a zero spacing");
    }
  }
  if (const Field* o = h.get_any({"Offset", "Origin", "Position"})) origin = h.numbers(*o, n);
  const Field* tmf = h.get_any({"TransformMatrix", "Rotation", "Orientation"});
  if (tmf) tm = h.numbers(*tmf, n * n);
  const size_t sn = std::min<size_t>(n, 3);
  for (size_t i = 0; i < sn; ++i) {     // index axis
    for (size_t r = 0; r < sn; ++r) {   // world axis
      vol.affine.m[r][i] = tm[i * n + r] * spacing[i];
    }
  }
  for (size_t r = 0; r < sn; ++r) vol.affine.m[r][3] = origin[r];
  if (vol.affine.determinant() == 0) {
    if (tmf) h.bad(*tmf, "gives a singular matrix");
    fail(ErrorCode::VolumeHeader, path, "header fields 'ElementSpacing' and 'TransformMatrix' give a singular matrix");
  }
  if (const Field* u = h.get("DistanceUnits")) {
    const std::string l = to_lower(u->value);
    if (l == "mm" || l == "um" || l == "cm" || l == "m") vol.units = l;
  }
  if (const Field* m = h.get("Modality")) {
    std::string v = trim(m->value);
    if (v.compare(0, 8, "MET_MOD_") == 0) v = v.substr(8);
    if (!iequals(v, "UNKNOWN")) vol.modality = v;
  }
  vol.source = path;
  vol.format = "metaimage";

  // Encoding.
  if (const Field* b = h.get("BinaryData")) {
    if (!h.boolean(*b)) h.bad(*b, "declares ASCII voxel data, which is not supported (binary data only)");
  }
  Endian endian = Endian::Little;
  if (const Field* b = h.get_any({"BinaryDataByteOrderMSB", "ByteOrderMSB", "ElementByteOrderMSB"})) {
    endian = h.boolean(*b) ? Endian::Big : Endian::Little;
  }
  bool compressed = false;
  if (const Field* c = h.get("CompressedData")) compressed = h.boolean(*c);
  int64_t compressed_size = -1;
  if (const Field* c = h.get("CompressedDataSize")) {
    if (!parse_int(c->value, &compressed_size) || compressed_size < 0) h.bad(*c, "is not a non-negative integer");
  }
  int64_t header_size = 0;
  const Field* hs = h.get("HeaderSize");
  if (hs && (!parse_int(hs->value, &header_size) || header_size < -1)) h.bad(*hs, "is not an integer >= -1");
  if (hs && header_size == -1 && compressed && compressed_size < 0) {
    h.bad(*hs, "= -1 needs 'CompressedDataSize' when CompressedData = True");
  }

  // Data file.
  const Field& edf = *h.get("ElementDataFile");
  std::unique_ptr<InputFile> detached;
  InputFile* df = &f;
  uint64_t start = local_offset;
  if (iequals(edf.value, "LOCAL")) {
    // Data follow the header line.
  } else {
    const std::vector<std::string> tok = split_ws(edf.value);
    if (tok.empty()) h.bad(edf, "is empty");
    if (iequals(tok[0], "LIST") || (tok.size() >= 4 && edf.value.find('%') != std::string::npos)) {
      h.bad(edf, "names several data files, which is not supported (one data file only)");
    }
    const std::string dp = resolve_relative(path, edf.value);
    detached = std::make_unique<InputFile>(dp, data_file_label(path, dp));
    df = detached.get();
    start = 0;
  }
  const uint64_t nbytes = uint64_t(vol.voxel_count()) * voxel_size(vol.type);
  const uint64_t stored = compressed ? (compressed_size >= 0 ? uint64_t(compressed_size) : 0) : nbytes;
  if (header_size > 0) start = uint64_t(header_size);
  if (header_size == -1) {
    if (df->size() < stored) {
      fail(ErrorCode::VolumeData, df->label(),
           "data is truncated: the file is " + std::to_string(df->size()) + " bytes, " + std::to_string(stored) +
               " expected (HeaderSize = -1)");
    }
    start = df->size() - stored;
  }

  if (!compressed) {
    if (df->size() < start || df->size() - start < nbytes) {
      fail(ErrorCode::VolumeData, df->label(),
           "data is truncated: the file is " + std::to_string(df->size()) + " bytes, but " + std::to_string(nbytes) +
               " bytes of voxels (DimSize x ElementType) are expected at byte offset " + std::to_string(start) +
               " (" + std::to_string(start + nbytes) + " bytes expected)",
           int64_t(start));
    }
    allocate_data(vol, path);
    df->read_at(start, vol.data.data(), size_t(nbytes));
  } else {
    const uint64_t avail = df->size() > start ? df->size() - start : 0;
    uint64_t clen = avail;
    if (compressed_size >= 0) {
      if (uint64_t(compressed_size) > avail) {
        fail(ErrorCode::VolumeData, df->label(),
             "data is truncated: 'CompressedDataSize' = " + std::to_string(compressed_size) + " but only " +
                 std::to_string(avail) + " bytes follow byte offset " + std::to_string(start),
             int64_t(start));
      }
      clen = uint64_t(compressed_size);
    }
    if (nbytes > max_inflated_size(clen)) {
      fail(ErrorCode::VolumeData, df->label(),
           "data is truncated: " + std::to_string(clen) + " bytes of zlib data cannot hold the " +
               std::to_string(nbytes) + " bytes of voxels expected (DimSize x ElementType)",
           int64_t(start));
    }
    allocate_data(vol, path);
    FileInflater inf(*df, start, clen);
    const uint64_t got = inf.read(vol.data.data(), nbytes);
    if (got < nbytes) {
      fail(ErrorCode::VolumeData, df->label(),
           "compressed data is truncated: it inflates to " + std::to_string(got) + " bytes, " +
               std::to_string(nbytes) + " expected (DimSize x ElementType)",
           int64_t(start));
    }
  }
  data_to_host(vol, endian);
  return vol;
}

}  // namespace volume_detail
}  // namespace isc

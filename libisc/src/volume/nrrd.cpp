// NRRD reader: attached (.nrrd) and detached (.nhdr + "data file:") headers,
// encodings raw and gzip. The affine keeps the NRRD's own world space (RAS,
// LPS, scanner-xyz...) as given: no LPS -> RAS conversion.
#include <cmath>
#include <map>
#include <memory>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

struct Field {
  std::string value;
  int line = 0;
};

class NrrdHeader {
 public:
  NrrdHeader(const std::string& path) : path_(path) {}
  const std::string& path() const { return path_; }
  std::map<std::string, Field> fields;

  const Field* get(const std::string& name) const {
    const auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  }
  const Field& require(const std::string& name) const {
    const Field* f = get(name);
    if (!f) fail(ErrorCode::VolumeHeader, path_, "missing required header field '" + name + "'");
    return *f;
  }
  [[noreturn]] void bad(const std::string& name, const std::string& rule) const {
    const Field* f = get(name);
    fail(ErrorCode::VolumeHeader, path_,
         "header field '" + name + "'" + (f ? " = " + quote(f->value) + " (line " + std::to_string(f->line) + ")" : "") +
             " " + rule);
  }

 private:
  std::string path_;
};

// Parses "(a,b,c) none (d,e,f)" into vectors; "none" gives an empty vector.
bool parse_vectors(const std::string& s, std::vector<std::vector<double>>* out, std::vector<bool>* none) {
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= s.size()) break;
    if (s.compare(i, 4, "none") == 0) {
      out->emplace_back();
      none->push_back(true);
      i += 4;
      continue;
    }
    if (s[i] != '(') return false;
    const size_t close = s.find(')', i);
    if (close == std::string::npos) return false;
    std::vector<double> v;
    std::string inner = s.substr(i + 1, close - i - 1);
    size_t start = 0;
    for (;;) {
      const size_t comma = inner.find(',', start);
      const std::string tok = trim(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      double d;
      if (!parse_double(tok, &d)) return false;
      v.push_back(d);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    out->push_back(v);
    none->push_back(false);
    i = close + 1;
  }
  return true;
}

// Parses "\"mm\" \"mm\" \"mm\"" into strings.
std::vector<std::string> parse_quoted(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while ((i = s.find('"', i)) != std::string::npos) {
    const size_t j = s.find('"', i + 1);
    if (j == std::string::npos) break;
    out.push_back(s.substr(i + 1, j - i - 1));
    i = j + 1;
  }
  return out;
}

std::string normalise_units(const std::string& u) {
  const std::string l = to_lower(trim(u));
  if (l == "millimeter" || l == "millimeters" || l == "millimetre" || l == "millimetres") return "mm";
  if (l == "micron" || l == "microns" || l == "micrometer" || l == "micrometers" || l == "µm") return "um";
  if (l == "meter" || l == "meters" || l == "metre" || l == "metres") return "m";
  return trim(u);
}

bool nrrd_type(const std::string& value, VoxelType* t, bool* is64) {
  const std::string v = to_lower(trim(value));
  static const char* const i64[] = {"long long", "longlong", "long long int", "signed long long",
                                    "signed long long int", "int64", "int64_t", "ulonglong",
                                    "unsigned long long", "unsigned long long int", "uint64", "uint64_t"};
  for (const char* n : i64) {
    if (v == n) {
      *is64 = true;
      return false;
    }
  }
  struct Alias {
    const char* name;
    VoxelType type;
  };
  static const Alias extra[] = {{"short int", VoxelType::I16},
                                {"signed short", VoxelType::I16},
                                {"signed short int", VoxelType::I16},
                                {"unsigned short int", VoxelType::U16},
                                {"signed int", VoxelType::I32}};
  for (const Alias& a : extra) {
    if (v == a.name) {
      *t = a.type;
      return true;
    }
  }
  return parse_voxel_type(v, t);
}

}  // namespace

Volume read_nrrd(const std::string& path) {
  InputFile f(path);
  const std::vector<uint8_t> head = f.read_prefix(0, kMaxTextHeader);
  const std::string text(head.begin(), head.end());
  if (text.size() < 8 || text.compare(0, 7, "NRRD000") != 0 || text[7] < '1' || text[7] > '5') {
    fail(ErrorCode::VolumeFormat, path,
         "magic " + quote(text.substr(0, std::min<size_t>(text.find('\n'), 16))) +
             " is not 'NRRD0001'..'NRRD0005': not a NRRD file",
         0);
  }

  // Header lines up to the first empty line (attached data follows) or EOF.
  NrrdHeader h(path);
  size_t pos = text.find('\n');
  bool blank_line = false, data_file_list = false;
  uint64_t data_offset = 0;
  int line_no = 1;
  if (pos == std::string::npos) pos = text.size();
  else ++pos;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) {
      if (text.size() < f.size()) {
        fail(ErrorCode::VolumeHeader, path,
             "header is longer than " + std::to_string(kMaxTextHeader) +
                 " bytes or lacks the blank line that ends it");
      }
      eol = text.size();
    }
    ++line_no;
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      blank_line = true;
      data_offset = pos;
      break;
    }
    if (line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos || colon == 0) {
      fail(ErrorCode::VolumeHeader, path,
           "header line " + std::to_string(line_no) + " " + quote(line) +
               " is not 'field: value', 'key:=value' or a '#' comment");
    }
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key/value pair: ignored
    const std::string name = to_lower(trim(line.substr(0, colon)));
    if (h.get(name)) {
      fail(ErrorCode::VolumeHeader, path,
           "header field '" + name + "' appears twice (lines " + std::to_string(h.get(name)->line) + " and " +
               std::to_string(line_no) + ")");
    }
    h.fields[name] = Field{trim(line.substr(colon + 1)), line_no};
    // "data file: LIST": the remaining lines name the data files.
    if ((name == "data file" || name == "datafile") && split_ws(h.fields[name].value).size() > 0 &&
        split_ws(h.fields[name].value)[0] == "LIST") {
      data_file_list = true;
      break;
    }
  }
  if (pos > text.size()) pos = text.size();
  if (!blank_line && !data_file_list && text.size() < f.size()) {
    fail(ErrorCode::VolumeHeader, path,
         "header is longer than " + std::to_string(kMaxTextHeader) + " bytes or lacks the blank line that ends it");
  }

  // dimension and sizes.
  int64_t dimension = 0;
  if (!parse_int(h.require("dimension").value, &dimension) || dimension < 1 || dimension > 4) {
    h.bad("dimension", "is not an integer in 1..4 (3-D scalar volumes are supported)");
  }
  const std::vector<std::string> size_tok = split_ws(h.require("sizes").value);
  if (int64_t(size_tok.size()) != dimension) {
    h.bad("sizes", "has " + std::to_string(size_tok.size()) + " entries, but dimension = " + std::to_string(dimension));
  }
  std::vector<int64_t> sizes;
  for (const std::string& t : size_tok) {
    int64_t v;
    if (!parse_int(t, &v)) h.bad("sizes", "has a non-integer entry " + quote(t));
    sizes.push_back(v);
  }
  // The three spatial axes among the NRRD axes (-1: padded axis of size 1).
  int axis_of[3] = {-1, -1, -1};
  int dropped = -1;
  if (dimension == 4) {
    if (sizes[0] == 1) dropped = 0;
    else if (sizes[3] == 1) dropped = 3;
    else h.bad("sizes", "describes a 4-D array with no axis of size 1 (only 3-D scalar volumes are supported)");
  }
  {
    int a = 0;
    for (int i = 0; i < dimension; ++i) {
      if (i != dropped) axis_of[a++] = i;
    }
  }
  int64_t dims[3];
  for (int a = 0; a < 3; ++a) dims[a] = axis_of[a] < 0 ? 1 : sizes[size_t(axis_of[a])];
  check_dims(path, "sizes", dims);

  // type, endian, encoding.
  Volume vol;
  {
    bool is64 = false;
    if (!nrrd_type(h.require("type").value, &vol.type, &is64)) {
      h.bad("type", is64 ? "is a 64-bit integer type, which is not supported"
                         : "is not a supported NRRD type (supported: int8, uint8, int16, uint16, int32, "
                           "uint32, float, double)");
    }
  }
  Endian endian = Endian::Little;
  if (const Field* e = h.get("endian")) {
    const std::string v = to_lower(e->value);
    if (v == "little") endian = Endian::Little;
    else if (v == "big") endian = Endian::Big;
    else h.bad("endian", "is neither 'little' nor 'big'");
  } else if (voxel_size(vol.type) > 1) {
    fail(ErrorCode::VolumeHeader, path,
         std::string("missing header field 'endian', required for type ") + voxel_type_name(vol.type));
  }
  const std::string encoding = to_lower(h.require("encoding").value);
  bool gzip = false;
  if (encoding == "gzip" || encoding == "gz") gzip = true;
  else if (encoding != "raw") h.bad("encoding", "is not a supported encoding (supported: raw, gzip, gz)");

  int64_t line_skip = 0, byte_skip = 0;
  if (const Field* s = h.get("line skip")) {
    if (!parse_int(s->value, &line_skip) || line_skip < 0 || line_skip > (int64_t(1) << 40)) {
      h.bad("line skip", "is not a non-negative integer");
    }
  }
  if (const Field* s = h.get("byte skip")) {
    if (!parse_int(s->value, &byte_skip) || byte_skip < -1 || byte_skip > (int64_t(1) << 40)) {
      h.bad("byte skip", "is not an integer >= -1");
    }
    if (byte_skip == -1 && gzip) h.bad("byte skip", "= -1 is only allowed with encoding raw");
  }

  // Geometry.
  int space_dim = 0;
  if (const Field* s = h.get("space")) {
    const std::string v = to_lower(s->value);
    static const char* const three[] = {"right-anterior-superior", "ras", "left-anterior-superior", "las",
                                        "left-posterior-superior", "lps", "scanner-xyz", "3d-right-handed",
                                        "3d-left-handed"};
    for (const char* n : three) {
      if (v == n) space_dim = 3;
    }
    if (space_dim == 0) h.bad("space", "is not a supported 3-D space (RAS, LAS, LPS, scanner-xyz, 3D-right-handed, 3D-left-handed)");
  }
  if (const Field* s = h.get("space dimension")) {
    int64_t v;
    if (!parse_int(s->value, &v) || v != 3) h.bad("space dimension", "is not 3");
    if (h.get("space")) h.bad("space dimension", "must not be given together with 'space'");
    space_dim = 3;
  }
  Affine& A = vol.affine;
  if (const Field* sd = h.get("space directions")) {
    if (space_dim == 0) h.bad("space directions", "needs a 'space' or 'space dimension' field");
    std::vector<std::vector<double>> vecs;
    std::vector<bool> none;
    if (!parse_vectors(sd->value, &vecs, &none)) h.bad("space directions", "is not a list of '(x,y,z)' vectors or 'none'");
    if (int64_t(vecs.size()) != dimension) {
      h.bad("space directions", "has " + std::to_string(vecs.size()) + " entries, but dimension = " + std::to_string(dimension));
    }
    if (dropped >= 0 && !none[size_t(dropped)]) {
      h.bad("space directions", "gives a vector for the non-spatial axis " + std::to_string(dropped) + " (expected 'none')");
    }
    for (int a = 0; a < 3; ++a) {
      if (axis_of[a] < 0) {
        for (int r = 0; r < 3; ++r) A.m[r][a] = r == a ? 1.0 : 0.0;
        continue;
      }
      const std::vector<double>& v = vecs[size_t(axis_of[a])];
      if (none[size_t(axis_of[a])]) h.bad("space directions", "is 'none' for spatial axis " + std::to_string(axis_of[a]));
      if (v.size() != 3) h.bad("space directions", "has a vector with " + std::to_string(v.size()) + " components (space dimension 3)");
      for (int r = 0; r < 3; ++r) {
        if (!std::isfinite(v[size_t(r)])) h.bad("space directions", "has a component that is not finite");
        A.m[r][a] = v[size_t(r)];
      }
    }
    if (A.determinant() == 0) h.bad("space directions", "gives a singular matrix");
  } else if (const Field* sp = h.get("spacings")) {
    const std::vector<std::string> tok = split_ws(sp->value);
    if (int64_t(tok.size()) != dimension) {
      h.bad("spacings", "has " + std::to_string(tok.size()) + " entries, but dimension = " + std::to_string(dimension));
    }
    for (int a = 0; a < 3; ++a) {
      double s = 1;
      if (axis_of[a] >= 0) {
        if (!parse_double(tok[size_t(axis_of[a])], &s)) h.bad("spacings", "has a non-numeric entry " + quote(tok[size_t(axis_of[a])]));
        if (std::isnan(s)) s = 1;
        if (!std::isfinite(s) || s == 0) h.bad("spacings", "has a zero or infinite entry");
      }
      A.m[a][a] = s;
    }
  }
  if (const Field* so = h.get("space origin")) {
    std::vector<std::vector<double>> vecs;
    std::vector<bool> none;
    if (!parse_vectors(so->value, &vecs, &none) || vecs.size() != 1 || vecs[0].size() != 3) {
      h.bad("space origin", "is not one '(x,y,z)' vector");
    }
    for (int r = 0; r < 3; ++r) {
      if (!std::isfinite(vecs[0][size_t(r)])) h.bad("space origin", "has a component that is not finite");
      A.m[r][3] = vecs[0][size_t(r)];
    }
  }
  if (const Field* su = h.get("space units")) {
    const std::vector<std::string> u = parse_quoted(su->value);
    if (!u.empty()) {
      bool same = true;
      for (const std::string& x : u) same = same && x == u[0];
      if (same) vol.units = normalise_units(u[0]);
    }
  }
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
  vol.source = path;
  vol.format = "nrrd";
  const uint64_t nbytes = uint64_t(vol.voxel_count()) * voxel_size(vol.type);

  // Where the data are.
  std::unique_ptr<InputFile> detached;
  InputFile* df = &f;
  uint64_t base = data_offset;
  const Field* dfile = h.get("data file");
  if (!dfile) dfile = h.get("datafile");
  if (dfile) {
    const std::string v = dfile->value;
    const std::vector<std::string> tok = split_ws(v);
    const std::string field = h.get("data file") ? "data file" : "datafile";
    if (tok.empty()) h.bad(field, "is empty");
    if (tok[0] == "LIST" || (tok.size() >= 4 && v.find('%') != std::string::npos)) {
      h.bad(field, "names several data files, which is not supported (one data file only)");
    }
    const std::string dp = resolve_relative(path, v);
    detached = std::make_unique<InputFile>(dp, data_file_label(path, dp));
    df = detached.get();
    base = 0;
  } else if (!blank_line) {
    fail(ErrorCode::VolumeHeader, path,
         "missing header field 'data file', and no blank line ends the header before attached data");
  }

  // line skip: skip whole lines of the data file.
  for (int64_t l = 0; l < line_skip; ++l) {
    bool found = false;
    while (!found) {
      if (base >= df->size()) {
        fail(ErrorCode::VolumeData, df->label(),
             "'line skip' = " + std::to_string(line_skip) + " runs past the end of the data (" +
                 std::to_string(df->size()) + " bytes)");
      }
      const std::vector<uint8_t> chunk = df->read_prefix(base, 4096);
      for (size_t i = 0; i < chunk.size(); ++i) {
        if (chunk[i] == '\n') {
          base += i + 1;
          found = true;
          break;
        }
      }
      if (!found) base += chunk.size();
    }
  }

  if (!gzip) {
    uint64_t start;
    if (byte_skip == -1) {
      if (df->size() < base || df->size() - base < nbytes) {
        fail(ErrorCode::VolumeData, df->label(),
             "data is truncated: " + std::to_string(df->size() - std::min(base, df->size())) + " bytes after the header, " +
                 std::to_string(nbytes) + " expected for sizes and type");
      }
      start = df->size() - nbytes;
    } else {
      start = base + uint64_t(byte_skip);
      if (df->size() < start || df->size() - start < nbytes) {
        fail(ErrorCode::VolumeData, df->label(),
             "data is truncated: the file is " + std::to_string(df->size()) + " bytes, but " + std::to_string(nbytes) +
                 " bytes of raw data are expected at byte offset " + std::to_string(start) + " (" +
                 std::to_string(start + nbytes) + " bytes expected)",
             int64_t(start));
      }
    }
    allocate_data(vol, path);
    df->read_at(start, vol.data.data(), size_t(nbytes));
  } else {
    const uint64_t avail = df->size() > base ? df->size() - base : 0;
    if (uint64_t(byte_skip) + nbytes > max_inflated_size(avail)) {
      fail(ErrorCode::VolumeData, df->label(),
           "data is truncated: " + std::to_string(avail) + " bytes of gzip data cannot hold the " +
               std::to_string(nbytes) + " bytes expected for sizes and type",
           int64_t(base));
    }
    allocate_data(vol, path);
    FileInflater inf(*df, base, avail);
    const uint64_t skipped = inf.skip(uint64_t(byte_skip));
    const uint64_t got = skipped == uint64_t(byte_skip) ? inf.read(vol.data.data(), nbytes) : 0;
    if (got < nbytes) {
      fail(ErrorCode::VolumeData, df->label(),
           "gzip data is truncated: it inflates to " + std::to_string(inf.produced()) + " bytes, " +
               std::to_string(uint64_t(byte_skip) + nbytes) + " expected ('byte skip' + sizes x type)",
           int64_t(base));
    }
  }
  data_to_host(vol, endian);
  return vol;
}

}  // namespace volume_detail
}  // namespace isc

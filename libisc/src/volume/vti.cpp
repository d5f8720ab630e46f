// VTK XML ImageData (.vti) reader with a minimal XML scanner of its own.
// Supports one Piece covering WholeExtent, the PointData array named by
// Scalars= (else the first), one component, formats ascii, binary (base64)
// and appended (raw or base64), UInt32/UInt64 block headers, optional
// vtkZLibDataCompressor. Int64/UInt64 arrays are read as int32/uint32 when
// every value fits (as the VTK legacy reader does).
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

using Attrs = std::map<std::string, std::string>;

struct Element {
  std::string name;
  Attrs attrs;
  size_t content = 0;  // offset just after the start tag
  bool found = false;
};

struct VtiDoc {
  Element vtkfile, image, piece, pointdata, appended;
  std::vector<Element> arrays;  // PointData DataArrays, in order
  size_t appended_data = std::string::npos;  // offset just after the '_' of AppendedData
  int pieces = 0;
};

std::string decode_entities(const std::string& s) {
  if (s.find('&') == std::string::npos) return s;
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '&') {
      static const std::pair<const char*, char> ents[] = {
          {"&quot;", '"'}, {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&apos;", '\''}};
      bool done = false;
      for (const auto& e : ents) {
        const size_t n = std::strlen(e.first);
        if (s.compare(i, n, e.first) == 0) {
          out += e.second;
          i += n - 1;
          done = true;
          break;
        }
      }
      if (done) continue;
    }
    out += s[i];
  }
  return out;
}

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
}

// Scans the XML up to the AppendedData section, recording what the reader needs.
VtiDoc scan(const std::string& path, const std::string& x) {
  VtiDoc doc;
  std::vector<std::string> stack;
  size_t pos = 0;
  auto malformed = [&](size_t at, const std::string& what) {
    fail(ErrorCode::VolumeHeader, path, "malformed XML at byte offset " + std::to_string(at) + ": " + what,
         int64_t(at));
  };
  while ((pos = x.find('<', pos)) != std::string::npos) {
    const size_t tag = pos;
    if (x.compare(pos, 4, "<!--") == 0) {
      const size_t e = x.find("-->", pos + 4);
      if (e == std::string::npos) malformed(tag, "unterminated comment");
      pos = e + 3;
      continue;
    }
    if (x.compare(pos, 2, "<?") == 0) {
      const size_t e = x.find("?>", pos + 2);
      if (e == std::string::npos) malformed(tag, "unterminated processing instruction");
      pos = e + 2;
      continue;
    }
    if (x.compare(pos, 9, "<![CDATA[") == 0) {
      const size_t e = x.find("]]>", pos + 9);
      if (e == std::string::npos) malformed(tag, "unterminated CDATA section");
      pos = e + 3;
      continue;
    }
    if (x.compare(pos, 2, "<!") == 0) {
      const size_t e = x.find('>', pos + 2);
      if (e == std::string::npos) malformed(tag, "unterminated declaration");
      pos = e + 1;
      continue;
    }
    if (x.compare(pos, 2, "</") == 0) {
      size_t i = pos + 2, j = i;
      while (j < x.size() && is_name_char(x[j])) ++j;
      const std::string name = x.substr(i, j - i);
      const size_t e = x.find('>', j);
      if (e == std::string::npos) malformed(tag, "unterminated end tag");
      if (stack.empty() || stack.back() != name) {
        malformed(tag, "end tag </" + name + "> does not match " +
                           (stack.empty() ? std::string("any open element") : "<" + stack.back() + ">"));
      }
      stack.pop_back();
      pos = e + 1;
      continue;
    }
    // Start tag.
    size_t i = pos + 1, j = i;
    while (j < x.size() && is_name_char(x[j])) ++j;
    if (j == i) malformed(tag, "'<' not followed by an element name");
    Element el;
    el.name = x.substr(i, j - i);
    i = j;
    bool self_closing = false;
    for (;;) {
      while (i < x.size() && std::isspace(static_cast<unsigned char>(x[i]))) ++i;
      if (i >= x.size()) malformed(tag, "unterminated start tag <" + el.name + ">");
      if (x[i] == '>') {
        ++i;
        break;
      }
      if (x[i] == '/' && i + 1 < x.size() && x[i + 1] == '>') {
        self_closing = true;
        i += 2;
        break;
      }
      size_t k = i;
      while (k < x.size() && is_name_char(x[k])) ++k;
      if (k == i) malformed(i, "bad attribute in <" + el.name + ">");
      const std::string an = x.substr(i, k - i);
      while (k < x.size() && std::isspace(static_cast<unsigned char>(x[k]))) ++k;
      if (k >= x.size() || x[k] != '=') malformed(k, "attribute '" + an + "' of <" + el.name + "> has no value");
      ++k;
      while (k < x.size() && std::isspace(static_cast<unsigned char>(x[k]))) ++k;
      if (k >= x.size() || (x[k] != '"' && x[k] != '\'')) malformed(k, "attribute '" + an + "' value is not quoted");
      const char q = x[k];
      const size_t e = x.find(q, k + 1);
      if (e == std::string::npos) malformed(k, "unterminated value of attribute '" + an + "'");
      el.attrs[an] = decode_entities(x.substr(k + 1, e - k - 1));
      i = e + 1;
    }
    el.content = i;
    el.found = true;
    const std::string parent = stack.empty() ? std::string() : stack.back();
    const size_t depth = stack.size();
    if (depth == 0 && el.name == "VTKFile") {
      doc.vtkfile = el;
    } else if (depth == 1 && parent == "VTKFile" && el.name == "ImageData") {
      doc.image = el;
    } else if (depth == 2 && parent == "ImageData" && el.name == "Piece") {
      if (++doc.pieces == 1) doc.piece = el;
    } else if (depth == 3 && parent == "Piece" && el.name == "PointData" && doc.pieces == 1) {
      doc.pointdata = el;
    } else if (depth == 4 && parent == "PointData" && el.name == "DataArray" && doc.pieces == 1) {
      doc.arrays.push_back(el);
    } else if (depth == 1 && parent == "VTKFile" && el.name == "AppendedData") {
      doc.appended = el;
      if (!self_closing) {
        size_t u = i;
        while (u < x.size() && std::isspace(static_cast<unsigned char>(x[u]))) ++u;
        if (u >= x.size() || x[u] != '_') {
          fail(ErrorCode::VolumeData, path,
               "AppendedData at byte offset " + std::to_string(tag) + " does not start with '_'", int64_t(u));
        }
        doc.appended_data = u + 1;
      }
      break;  // raw bytes may follow: stop scanning
    }
    if (!self_closing) stack.push_back(el.name);
    pos = i;
  }
  return doc;
}

bool vtk_type(const std::string& s, VoxelType* t) {
  static const std::pair<const char*, VoxelType> table[] = {
      {"Int8", VoxelType::I8},   {"UInt8", VoxelType::U8},   {"Int16", VoxelType::I16},
      {"UInt16", VoxelType::U16}, {"Int32", VoxelType::I32}, {"UInt32", VoxelType::U32},
      {"Float32", VoxelType::F32}, {"Float64", VoxelType::F64}};
  for (const auto& e : table) {
    if (s == e.first) {
      *t = e.second;
      return true;
    }
  }
  return false;
}

class VtiReader {
 public:
  VtiReader(const std::string& path, const std::string& text, const std::string& array)
      : path_(path), x_(text), array_(array) {}
  Volume read();

 private:
  [[noreturn]] void bad_attr(const std::string& elem, const std::string& attr, const std::string& value,
                             const std::string& rule) const {
    fail(ErrorCode::VolumeHeader, path_,
         "<" + elem + "> attribute '" + attr + "' = " + quote(value) + " " + rule);
  }
  std::vector<double> numbers(const Element& el, const std::string& attr, size_t count,
                              const std::vector<double>& dflt) const {
    const auto it = el.attrs.find(attr);
    if (it == el.attrs.end()) return dflt;
    const std::vector<std::string> tok = split_ws(it->second);
    if (tok.size() != count) {
      bad_attr(el.name, attr, it->second, "does not have " + std::to_string(count) + " values");
    }
    std::vector<double> out;
    for (const std::string& t : tok) {
      double d;
      if (!parse_double(t, &d) || !std::isfinite(d)) bad_attr(el.name, attr, it->second, "has a non-finite or non-numeric value");
      out.push_back(d);
    }
    return out;
  }
  uint64_t word(const uint8_t* p) const {
    uint8_t t[8];
    std::memcpy(t, p, wsize_);
    if (swap_) swap_bytes(t, 1, wsize_);
    if (wsize_ == 4) {
      uint32_t v;
      std::memcpy(&v, t, 4);
      return v;
    }
    uint64_t v;
    std::memcpy(&v, t, 8);
    return v;
  }
  void decode_binary(const uint8_t* p, size_t len, const std::string& what, Volume& vol);
  void decode_ascii(size_t begin, Volume& vol);
  void narrow_64(Volume& vol, VoxelType to, const std::string& what);

  std::string path_;
  const std::string& x_;
  std::string array_;  // VolumeReadOptions::array: the point array by name, or empty
  size_t wsize_ = 4;
  bool swap_ = false;
  bool zlib_ = false;
};

// Header + data as VTK writes them: uncompressed [nbytes] data, or compressed
// [nblocks, blocksize, lastblocksize, csize_1..n] zlib blocks.
void VtiReader::decode_binary(const uint8_t* p, size_t len, const std::string& what, Volume& vol) {
  const uint64_t nbytes = uint64_t(vol.voxel_count()) * voxel_size(vol.type);
  const size_t w = wsize_;
  auto truncated = [&](const std::string& detail) {
    fail(ErrorCode::VolumeData, path_, what + " is truncated: " + detail);
  };
  if (!zlib_) {
    if (len < w) truncated(std::to_string(len) + " bytes, shorter than the " + std::to_string(w) + "-byte header");
    const uint64_t declared = word(p);
    if (declared != nbytes) {
      fail(ErrorCode::VolumeData, path_,
           what + " header declares " + std::to_string(declared) + " bytes, but WholeExtent and type give " +
               std::to_string(nbytes));
    }
    if (len - w < nbytes) {
      truncated(std::to_string(len - w) + " bytes of data after the header, " + std::to_string(nbytes) + " expected");
    }
    allocate_data(vol, path_);
    std::memcpy(vol.data.data(), p + w, size_t(nbytes));
    return;
  }
  if (len < 3 * w) truncated(std::to_string(len) + " bytes, shorter than the compression header");
  const uint64_t nblocks = word(p), bsize = word(p + w), last = word(p + 2 * w);
  if (nblocks > (len - 3 * w) / w) {
    truncated("the compression header declares " + std::to_string(nblocks) + " blocks, more than the data can hold");
  }
  if (nblocks > 0 && (bsize == 0 || last > bsize || bsize > (uint64_t(1) << 40))) {
    fail(ErrorCode::VolumeData, path_,
         what + " compression header is inconsistent: block size " + std::to_string(bsize) + ", last block size " +
             std::to_string(last));
  }
  if (nblocks > 0 && nblocks - 1 > nbytes / bsize) {
    fail(ErrorCode::VolumeData, path_,
         what + " compression header declares " + std::to_string(nblocks) + " blocks of " + std::to_string(bsize) +
             " bytes, more than the " + std::to_string(nbytes) + " bytes WholeExtent and type give");
  }
  const uint64_t total = nblocks == 0 ? 0 : (nblocks - 1) * bsize + (last == 0 ? bsize : last);
  if (total != nbytes) {
    fail(ErrorCode::VolumeData, path_,
         what + " compression header declares " + std::to_string(total) + " bytes, but WholeExtent and type give " +
             std::to_string(nbytes));
  }
  const size_t hdr = size_t(3 + nblocks) * w;
  uint64_t csum = 0;
  for (uint64_t b = 0; b < nblocks; ++b) {
    const uint64_t c = word(p + (3 + b) * w);
    if (c > len - hdr - csum) {
      truncated(std::to_string(len - hdr) + " bytes of compressed blocks, but block " + std::to_string(b) +
                " ends past them");
    }
    csum += c;
  }
  if (nbytes > max_inflated_size(csum)) {
    fail(ErrorCode::VolumeData, path_,
         what + ": " + std::to_string(csum) + " bytes of zlib blocks cannot hold the " + std::to_string(nbytes) +
             " bytes declared");
  }
  allocate_data(vol, path_);
  uint64_t in = hdr, out = 0;
  for (uint64_t b = 0; b < nblocks; ++b) {
    const uint64_t c = word(p + (3 + b) * w);
    const uint64_t u = (b + 1 == nblocks && last != 0) ? last : bsize;
    inflate_buffer(path_, what + " block " + std::to_string(b), p + in, size_t(c), vol.data.data() + out, size_t(u));
    in += c;
    out += u;
  }
}

template <typename T>
bool store_int(std::string_view tok, uint8_t* dst) {
  int64_t v;
  if (!parse_int(tok, &v)) {
    // Some writers emit integral values as "12.0".
    double d;
    if (!parse_double(tok, &d) || d != std::floor(d) || !(std::fabs(d) < 9.2e18)) return false;
    v = int64_t(d);
  }
  if (v < int64_t(std::numeric_limits<T>::min()) || v > int64_t(std::numeric_limits<T>::max())) return false;
  const T t = T(v);
  std::memcpy(dst, &t, sizeof t);
  return true;
}

void VtiReader::decode_ascii(size_t begin, Volume& vol) {
  size_t end = x_.find('<', begin);
  if (end == std::string::npos) end = x_.size();
  const size_t n = vol.voxel_count(), sz = voxel_size(vol.type);
  // Count tokens first, so the allocation is checked against the text.
  size_t count = 0;
  for (size_t i = begin; i < end;) {
    while (i < end && std::isspace(static_cast<unsigned char>(x_[i]))) ++i;
    if (i >= end) break;
    ++count;
    while (i < end && !std::isspace(static_cast<unsigned char>(x_[i]))) ++i;
  }
  if (count != n) {
    fail(ErrorCode::VolumeData, path_,
         "ascii DataArray at byte offset " + std::to_string(begin) + " has " + std::to_string(count) +
             " values, but WholeExtent gives " + std::to_string(n),
         int64_t(begin));
  }
  allocate_data(vol, path_);
  size_t k = 0;
  for (size_t i = begin; i < end && k < n;) {
    while (i < end && std::isspace(static_cast<unsigned char>(x_[i]))) ++i;
    size_t j = i;
    while (j < end && !std::isspace(static_cast<unsigned char>(x_[j]))) ++j;
    const std::string_view tok(x_.data() + i, j - i);
    uint8_t* dst = vol.data.data() + k * sz;
    bool ok = false;
    switch (vol.type) {
      case VoxelType::U8: ok = store_int<uint8_t>(tok, dst); break;
      case VoxelType::I8: ok = store_int<int8_t>(tok, dst); break;
      case VoxelType::U16: ok = store_int<uint16_t>(tok, dst); break;
      case VoxelType::I16: ok = store_int<int16_t>(tok, dst); break;
      case VoxelType::U32: ok = store_int<uint32_t>(tok, dst); break;
      case VoxelType::I32: ok = store_int<int32_t>(tok, dst); break;
      case VoxelType::F32: {
        double d;
        ok = parse_double(tok, &d);
        const float f = float(d);
        std::memcpy(dst, &f, 4);
        break;
      }
      case VoxelType::F64: {
        double d;
        ok = parse_double(tok, &d);
        std::memcpy(dst, &d, 8);
        break;
      }
    }
    if (!ok) {
      fail(ErrorCode::VolumeData, path_,
           "ascii DataArray value " + quote(tok) + " at byte offset " + std::to_string(i) + " is not a valid " +
               voxel_type_name(vol.type) + " value",
           int64_t(i));
    }
    ++k;
    i = j;
  }
}

Volume VtiReader::read() {
  const VtiDoc doc = scan(path_, x_);
  if (!doc.vtkfile.found) {
    fail(ErrorCode::VolumeFormat, path_, "no <VTKFile> root element: not a VTK XML file");
  }
  const Attrs& fa = doc.vtkfile.attrs;
  auto attr = [](const Element& e, const std::string& name) -> std::string {
    const auto it = e.attrs.find(name);
    return it == e.attrs.end() ? std::string() : it->second;
  };
  if (attr(doc.vtkfile, "type") != "ImageData") {
    bad_attr("VTKFile", "type", attr(doc.vtkfile, "type"), "is not 'ImageData' (only VTK XML ImageData is supported)");
  }
  const std::string bo = fa.count("byte_order") ? fa.at("byte_order") : "LittleEndian";
  Endian order = Endian::Little;
  if (bo == "LittleEndian") order = Endian::Little;
  else if (bo == "BigEndian") order = Endian::Big;
  else bad_attr("VTKFile", "byte_order", bo, "is neither 'LittleEndian' nor 'BigEndian'");
  swap_ = (order == Endian::Little) != host_is_little_endian();
  const std::string ht = fa.count("header_type") ? fa.at("header_type") : "UInt32";
  if (ht == "UInt32") wsize_ = 4;
  else if (ht == "UInt64") wsize_ = 8;
  else bad_attr("VTKFile", "header_type", ht, "is neither 'UInt32' nor 'UInt64'");
  if (fa.count("compressor") && !fa.at("compressor").empty()) {
    if (fa.at("compressor") != "vtkZLibDataCompressor") {
      bad_attr("VTKFile", "compressor", fa.at("compressor"), "is not supported (supported: vtkZLibDataCompressor)");
    }
    zlib_ = true;
  }

  if (!doc.image.found) fail(ErrorCode::VolumeHeader, path_, "missing element <ImageData> in <VTKFile>");
  const auto we_it = doc.image.attrs.find("WholeExtent");
  if (we_it == doc.image.attrs.end()) {
    fail(ErrorCode::VolumeHeader, path_, "missing <ImageData> attribute 'WholeExtent'");
  }
  const std::vector<std::string> we_tok = split_ws(we_it->second);
  int64_t ext[6];
  bool ext_ok = we_tok.size() == 6;
  for (size_t i = 0; ext_ok && i < 6; ++i) ext_ok = parse_int(we_tok[i], &ext[i]) && std::llabs(ext[i]) < (int64_t(1) << 40);
  if (!ext_ok) bad_attr("ImageData", "WholeExtent", we_it->second, "is not 6 integers");
  int64_t dims[3];
  for (int a = 0; a < 3; ++a) dims[a] = ext[2 * a + 1] - ext[2 * a] + 1;
  check_dims(path_, "WholeExtent", dims);
  if (doc.pieces != 1) {
    fail(ErrorCode::VolumeHeader, path_,
         "<ImageData> has " + std::to_string(doc.pieces) + " <Piece> elements (exactly one is supported)");
  }
  if (doc.piece.attrs.count("Extent")) {
    const std::vector<std::string> pe = split_ws(doc.piece.attrs.at("Extent"));
    bool same = pe.size() == 6;
    for (size_t i = 0; same && i < 6; ++i) {
      int64_t v;
      same = parse_int(pe[i], &v) && v == ext[i];
    }
    if (!same) {
      bad_attr("Piece", "Extent", doc.piece.attrs.at("Extent"),
               "differs from WholeExtent " + quote(we_it->second) + " (one piece covering the whole extent is supported)");
    }
  }
  const std::vector<double> origin = numbers(doc.image, "Origin", 3, {0, 0, 0});
  const std::vector<double> spacing = numbers(doc.image, "Spacing", 3, {1, 1, 1});
  const std::vector<double> dir = numbers(doc.image, "Direction", 9, {1, 0, 0, 0, 1, 0, 0, 0, 1});

  Volume vol;
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
  for (int r = 0; r < 3; ++r) {
    double t = origin[size_t(r)];
    for (int c = 0; c < 3; ++c) {
      vol.affine.m[r][c] = dir[size_t(3 * r + c)] * spacing[size_t(c)];
      t += vol.affine.m[r][c] * double(ext[2 * c]);
    }
    vol.affine.m[r][3] = t;
  }
  if (vol.affine.determinant() == 0) {
    fail(ErrorCode::VolumeHeader, path_, "<ImageData> attributes 'Spacing' and 'Direction' give a singular matrix");
  }

  // The scalar array.
  if (!doc.pointdata.found || doc.arrays.empty()) {
    fail(ErrorCode::VolumeHeader, path_, "no <DataArray> in <PointData> (point scalars are required)");
  }
  const Element* arr = &doc.arrays[0];
  const std::string scalars = attr(doc.pointdata, "Scalars");
  if (!array_.empty()) {
    arr = nullptr;
    std::string names;
    for (const Element& e : doc.arrays) {
      if (attr(e, "Name") == array_) arr = &e;
      names += (names.empty() ? "" : ", ") + quote(attr(e, "Name"));
    }
    if (!arr) {
      fail(ErrorCode::InvalidArgument, path_,
           "the <PointData> has no <DataArray> named " + quote(array_) + " (it has " + names + ")");
    }
  } else if (!scalars.empty()) {
    arr = nullptr;
    for (const Element& e : doc.arrays) {
      if (attr(e, "Name") == scalars) {
        arr = &e;
        break;
      }
    }
    if (!arr) bad_attr("PointData", "Scalars", scalars, "names no <DataArray> of the <PointData>");
  }
  const std::string aname = attr(*arr, "Name");
  const std::string what = "<DataArray Name=" + quote(aname) + ">";
  const std::string type = attr(*arr, "type");
  // 64-bit integers (NumPy's default, e.g. label maps saved by PyVista) are
  // read as 32-bit when every value fits; ASCII values are range-checked as
  // they are parsed, binary ones by narrow_64() after.
  const bool wide = type == "Int64" || type == "UInt64";
  if (wide) {
    vol.type = type == "Int64" ? VoxelType::I32 : VoxelType::U32;
  } else if (!vtk_type(type, &vol.type)) {
    bad_attr("DataArray", "type", type,
             "is not supported (supported: Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, and "
             "Int64, UInt64 whose values fit in 32 bits)");
  }
  if (arr->attrs.count("NumberOfComponents")) {
    int64_t nc;
    if (!parse_int(arr->attrs.at("NumberOfComponents"), &nc) || nc != 1) {
      bad_attr("DataArray", "NumberOfComponents", arr->attrs.at("NumberOfComponents"),
               "is not 1 (only scalar arrays are supported)");
    }
  }
  vol.source = path_;
  vol.format = "vti";

  const std::string format = arr->attrs.count("format") ? arr->attrs.at("format") : "ascii";
  if (format == "ascii") {
    decode_ascii(arr->content, vol);
    return vol;  // already host order
  }
  const VoxelType narrow_to = vol.type;
  if (wide) vol.type = VoxelType::F64;  // 8-byte elements through the binary decoders
  if (format == "binary") {
    size_t end = x_.find('<', arr->content);
    if (end == std::string::npos) end = x_.size();
    std::vector<uint8_t> bytes;
    size_t bad = 0;
    if (!base64_decode(std::string_view(x_).substr(arr->content, end - arr->content), &bytes, &bad)) {
      fail(ErrorCode::VolumeData, path_,
           what + " base64 data is invalid at byte offset " + std::to_string(arr->content + bad) + " (character " +
               quote(std::string(1, arr->content + bad < x_.size() ? x_[arr->content + bad] : '?')) + ")",
           int64_t(arr->content + bad));
    }
    decode_binary(bytes.data(), bytes.size(), what, vol);
  } else if (format == "appended") {
    if (!doc.appended.found || doc.appended_data == std::string::npos) {
      fail(ErrorCode::VolumeHeader, path_, what + " has format 'appended' but the file has no <AppendedData> section");
    }
    int64_t off = -1;
    if (!arr->attrs.count("offset") || !parse_int(arr->attrs.at("offset"), &off) || off < 0) {
      bad_attr("DataArray", "offset", attr(*arr, "offset"), "is missing or not a non-negative integer");
    }
    const size_t start = doc.appended_data;
    if (uint64_t(off) >= x_.size() - start) {
      fail(ErrorCode::VolumeData, path_,
           what + " 'offset' = " + std::to_string(off) + " is past the end of the appended data (" +
               std::to_string(x_.size() - start) + " bytes)");
    }
    const std::string enc = attr(doc.appended, "encoding");
    const size_t begin = start + size_t(off);
    if (enc == "raw") {
      decode_binary(reinterpret_cast<const uint8_t*>(x_.data()) + begin, x_.size() - begin, what, vol);
    } else if (enc == "base64") {
      size_t end = x_.find('<', begin);
      if (end == std::string::npos) end = x_.size();
      std::vector<uint8_t> bytes;
      size_t bad = 0;
      if (!base64_decode(std::string_view(x_).substr(begin, end - begin), &bytes, &bad)) {
        fail(ErrorCode::VolumeData, path_,
             what + " appended base64 data is invalid at byte offset " + std::to_string(begin + bad),
             int64_t(begin + bad));
      }
      decode_binary(bytes.data(), bytes.size(), what, vol);
    } else {
      bad_attr("AppendedData", "encoding", enc, "is neither 'raw' nor 'base64'");
    }
  } else {
    bad_attr("DataArray", "format", format, "is not 'ascii', 'binary' or 'appended'");
  }
  data_to_host(vol, order);
  if (wide) narrow_64(vol, narrow_to, what);
  return vol;
}

// 8-byte integers in host order (in vol.data, vol.type F64 for their size) to `to` (I32 or U32).
void VtiReader::narrow_64(Volume& vol, VoxelType to, const std::string& what) {
  const size_t n = vol.voxel_count();
  uint8_t* d = vol.data.data();
  for (size_t i = 0; i < n; ++i) {
    uint64_t u;
    std::memcpy(&u, d + 8 * i, 8);
    const bool fits = to == VoxelType::I32 ? int64_t(u) >= INT32_MIN && int64_t(u) <= INT32_MAX : u <= UINT32_MAX;
    if (!fits) {
      fail(ErrorCode::VolumeData, path_,
           what + " value " + std::to_string(i + 1) + " = " +
               (to == VoxelType::I32 ? std::to_string(int64_t(u)) : std::to_string(u)) + " does not fit in " +
               (to == VoxelType::I32 ? "int32" : "uint32") +
               " (64-bit integer arrays are read as 32-bit when every value fits)");
    }
    if (to == VoxelType::I32) {
      const int32_t v = int32_t(int64_t(u));
      std::memcpy(d + 4 * i, &v, 4);
    } else {
      const uint32_t v = uint32_t(u);
      std::memcpy(d + 4 * i, &v, 4);
    }
  }
  vol.type = to;
  vol.data.resize(n * 4);
  vol.data.shrink_to_fit();
}

}  // namespace

Volume read_vti(const std::string& path, const std::string& array) {
  InputFile f(path);
  std::string text;
  try {
    text.resize(size_t(f.size()));
  } catch (const std::exception&) {
    fail(ErrorCode::Io, path, "cannot allocate " + std::to_string(f.size()) + " bytes to read the file");
  }
  f.read_at(0, text.data(), text.size());
  VtiReader r(path, text, array);
  return r.read();
}

}  // namespace volume_detail
}  // namespace isc

// VTK legacy reader (.vtk, also gzip-compressed .vtk.gz): the "# vtk DataFile
// Version x.y" files of vtkStructuredPointsWriter / vtkDataSetWriter,
// ParaView's "Legacy VTK" export, PyVista, MeVisLab, Amira, simulation codes.
//
// Layout: the version line; a title line; "ASCII" or "BINARY"; "DATASET
// STRUCTURED_POINTS" with DIMENSIONS, ORIGIN and SPACING (or the older
// ASPECT_RATIO) in any order, or "DATASET RECTILINEAR_GRID" with DIMENSIONS and
// X_, Y_, Z_COORDINATES; then CELL_DATA and POINT_DATA sections of attributes
// (SCALARS, COLOR_SCALARS, LOOKUP_TABLE, VECTORS, NORMALS,
// TEXTURE_COORDINATES, TENSORS, TENSORS6, GLOBAL_IDS, PEDIGREE_IDS,
// EDGE_FLAGS, FIELD arrays), each array optionally followed by a METADATA
// block ending at a blank line. Keywords are case-insensitive. BINARY data are
// big-endian and start right after the line that introduces them; "bit"
// arrays pack 8 values per byte, most significant bit first; strings carry a
// length prefix whose top two bits give its size.
//
// The volume is the POINT_DATA's SCALARS array when it has one component,
// else the first one-component numeric array of the POINT_DATA's FIELD data.
// x runs fastest, as in VTK. A rectilinear grid is accepted when its
// coordinates are equally spaced (to the precision of their type). 64-bit
// integer arrays are read as 32-bit when every value fits; bit arrays as
// unsigned 8-bit 0/1.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "volume/vtk_legacy_io.h"

namespace isc {
namespace volume_detail {

namespace {

using vtk::FieldArray;
using vtk::Kind;
using vtk::Lexer;
using vtk::parse_as;
using vtk::Source;
using vtk::kMaxValues;

VoxelType voxel_type_of(Kind k) {
  switch (k) {
    case Kind::Bit:
    case Kind::U8: return VoxelType::U8;
    case Kind::I8: return VoxelType::I8;
    case Kind::I16: return VoxelType::I16;
    case Kind::U16: return VoxelType::U16;
    case Kind::I32:
    case Kind::I64: return VoxelType::I32;
    case Kind::U32:
    case Kind::U64: return VoxelType::U32;
    case Kind::F32: return VoxelType::F32;
    case Kind::F64:
    case Kind::String: break;
  }
  return VoxelType::F64;
}

class Reader {
 public:
  Reader(const std::string& path, const std::string& array)
      : x_(path, ErrorCode::VolumeHeader, ErrorCode::VolumeData), s_(x_.source()), path_(path), array_(array) {}
  Volume read();

 private:
  // The lexer's helpers, by their short names.
  [[noreturn]] void header_error(const std::string& what) const { x_.header_error(what); }
  [[noreturn]] void data_error(const std::string& what) const { x_.data_error(what); }
  std::string word(const std::string& what) { return x_.word(what); }
  std::string keyword(const std::string& what) { return x_.keyword(what); }
  int64_t integer(const std::string& what, int64_t lo, int64_t hi) { return x_.integer(what, lo, hi); }
  double real(const std::string& what) { return x_.real(what); }
  Kind type(const std::string& what, size_t* size) { return x_.type(what, size); }
  void end_line() { x_.end_line(); }
  void skip_array(const std::string& what, Kind k, size_t size, uint64_t n) { x_.skip_array(what, k, size, n); }
  uint64_t count(uint64_t a, uint64_t b, const std::string& what) { return x_.count(a, b, what); }

  void read_array(const std::string& what, Kind k, size_t size, Volume& vol);
  std::vector<double> coordinates(const std::string& what, int64_t n);
  void attributes(bool point_data, uint64_t n, Volume* vol, bool* found);
  bool field(const std::string& section, bool point_data, uint64_t n, Volume* vol);

  Lexer x_;
  Source& s_;
  std::string path_;
  bool binary_ = false;
  std::string array_name_, skipped_scalars_;
  std::string array_;        // VolumeReadOptions::array: the point array by name, or empty
  std::string point_arrays_;  // names of the POINT_DATA arrays passed, for the error without a match

  // Whether the POINT_DATA array `name` of `comps` components is the volume;
  // with --array, a wrong component count of the named array is an error.
  bool wanted(bool point_data, const std::string& name, int64_t comps, Kind k, const std::string& what) {
    if (!point_data) return false;
    if (array_.empty()) return comps == 1 && k != Kind::String;
    point_arrays_ += (point_arrays_.empty() ? "" : ", ") + quote(name);
    if (name != array_) return false;
    if (comps != 1 || k == Kind::String) {
      fail(ErrorCode::InvalidArgument, path_,
           what + " is not a one-component numeric array (" + std::to_string(comps) + " component" +
               (comps == 1 ? "" : "s") + (k == Kind::String ? ", strings" : "") + ")");
    }
    return true;
  }
};

template <typename T>
void store(uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

void Reader::read_array(const std::string& what, Kind k, size_t size, Volume& vol) {
  const uint64_t n = vol.voxel_count();
  vol.type = voxel_type_of(k);
  // Every value takes at least one byte (binary; an eighth for bits) or two
  // (text), so a header that lies about the count allocates nothing.
  const uint64_t need = binary_ ? (k == Kind::Bit ? (n + 7) / 8 : n * size) : 2 * n - 1;
  if (need > s_.remaining_bound()) {
    data_error(what + " declares " + std::to_string(n) + " values, more than the " +
               (s_.gzip() ? "gzip data can hold" : "rest of the file can hold"));
  }
  allocate_data(vol, path_);
  uint8_t* out = vol.data.data();
  const size_t vs = voxel_size(vol.type);
  if (binary_) {
    end_line();
    const auto short_read = [&](uint64_t got, uint64_t want) {
      if (got < want) {
        data_error("the file ends after " + std::to_string(got) + " of the " + std::to_string(want) + " bytes of " +
                   what);
      }
    };
    if (k == Kind::Bit) {
      std::vector<uint8_t> packed(size_t((n + 7) / 8));
      short_read(s_.read(packed.data(), packed.size()), packed.size());
      for (uint64_t i = 0; i < n; ++i) out[i] = uint8_t((packed[size_t(i / 8)] >> (7 - i % 8)) & 1);
      return;
    }
    if (k == Kind::I64 || k == Kind::U64) {
      uint8_t b[8];
      for (uint64_t i = 0; i < n; ++i) {
        short_read(s_.read(b, 8), 8);
        uint64_t u = 0;
        for (int j = 0; j < 8; ++j) u = (u << 8) | b[j];
        const bool fits = k == Kind::I64 ? (int64_t(u) >= INT32_MIN && int64_t(u) <= INT32_MAX) : u <= UINT32_MAX;
        if (!fits) {
          data_error(what + " value " + std::to_string(i + 1) + " = " +
                     (k == Kind::I64 ? std::to_string(int64_t(u)) : std::to_string(u)) + " does not fit in " +
                     (k == Kind::I64 ? "int32" : "uint32") +
                     " (64-bit integer arrays are read as 32-bit when every value fits)");
        }
        if (k == Kind::I64) store(out + i * 4, int32_t(int64_t(u)));
        else store(out + i * 4, uint32_t(u));
      }
      return;
    }
    short_read(s_.read(out, n * size), n * size);
    data_to_host(vol, Endian::Big);
    return;
  }
  std::string w;
  for (uint64_t i = 0; i < n; ++i) {
    if (!s_.token(&w)) {
      data_error("the file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " values of " + what);
    }
    bool ok = true;
    uint8_t* p = out + i * vs;
    switch (vol.type) {
      case VoxelType::F32: {
        float f;
        ok = parse_as(w, &f);
        if (ok) store(p, f);
        break;
      }
      case VoxelType::F64: {
        double d;
        ok = parse_as(w, &d);
        if (ok) store(p, d);
        break;
      }
      default: {
        int64_t v = 0;
        if (k == Kind::U64) {
          uint64_t u = 0;
          ok = parse_as(w, &u);
          v = u > UINT32_MAX ? INT64_MAX : int64_t(u);
        } else {
          ok = parse_int(w, &v);
        }
        int64_t lo = 0, hi = 0;
        switch (k) {
          case Kind::Bit: hi = 1; break;
          case Kind::I8: lo = INT8_MIN, hi = INT8_MAX; break;
          case Kind::U8: hi = UINT8_MAX; break;
          case Kind::I16: lo = INT16_MIN, hi = INT16_MAX; break;
          case Kind::U16: hi = UINT16_MAX; break;
          default:
            if (vol.type == VoxelType::I32) lo = INT32_MIN, hi = INT32_MAX;
            else hi = UINT32_MAX;
            break;
        }
        if (ok && (v < lo || v > hi)) {
          data_error(what + " value " + std::to_string(i + 1) + " = " + quote(w) + " is outside " +
                     std::to_string(lo) + ".." + std::to_string(hi) +
                     ((k == Kind::I64 || k == Kind::U64) ? " (64-bit integer arrays are read as 32-bit when every "
                                                           "value fits)"
                                                         : std::string(" for its type")));
        }
        if (!ok) break;
        switch (vol.type) {
          case VoxelType::U8: p[0] = uint8_t(v); break;
          case VoxelType::I8: store(p, int8_t(v)); break;
          case VoxelType::I16: store(p, int16_t(v)); break;
          case VoxelType::U16: store(p, uint16_t(v)); break;
          case VoxelType::I32: store(p, int32_t(v)); break;
          default: store(p, uint32_t(v)); break;
        }
        break;
      }
    }
    if (!ok) {
      data_error(what + " value " + std::to_string(i + 1) + " = " + quote(w) + " is not " +
                 (vol.type == VoxelType::F32 || vol.type == VoxelType::F64 ? "a number" : "an integer"));
    }
  }
}

std::vector<double> Reader::coordinates(const std::string& what, int64_t n) {
  const int64_t m = integer(what + " count", 0, kMaxDim);
  if (m != n) header_error(what + " has " + std::to_string(m) + " values but DIMENSIONS gives " + std::to_string(n));
  size_t size;
  const Kind k = type(what, &size);
  if (k == Kind::String || k == Kind::Bit) header_error(what + " has a non-numeric type");
  std::vector<double> c(static_cast<size_t>(n));
  Volume tmp;  // read through the array reader: n x 1 x 1
  tmp.dims = {uint32_t(n), 1, 1};
  read_array(what, k, size, tmp);
  for (int64_t i = 0; i < n; ++i) c[size_t(i)] = tmp.value(size_t(i));
  // Equally spaced, to the precision of the type: the volume's grid is affine.
  const double eps = k == Kind::F32 ? 0x1p-23 : k == Kind::F64 ? 0x1p-52 : 0.0;
  const double h = n > 1 ? (c[size_t(n - 1)] - c[0]) / double(n - 1) : 1.0;
  double big = 0;
  for (double v : c) {
    if (!std::isfinite(v)) data_error(what + " holds a non-finite coordinate");
    big = std::max(big, std::fabs(v));
  }
  const double tol = 1e-6 * std::fabs(h) + 4 * eps * big;
  for (int64_t i = 1; i + 1 < n; ++i) {
    const double expect = c[0] + double(i) * h;
    if (std::fabs(c[size_t(i)] - expect) > tol) {
      fail(ErrorCode::VolumeHeader, path_,
           what + " are not equally spaced: coordinate " + std::to_string(i) + " is " + format_number(c[size_t(i)]) +
               ", the even spacing from " + format_number(c[0]) + " to " + format_number(c[size_t(n - 1)]) +
               " puts it at " + format_number(expect) + " (a volume needs a regular grid)");
    }
  }
  if (n > 1 && h == 0) fail(ErrorCode::VolumeHeader, path_, what + " are all equal: a zero grid spacing");
  return {c[0], h};
}

// FIELD data: in a POINT_DATA section the first one-component numeric array of
// n tuples is read into *vol (returns true); everything else is skipped.
bool Reader::field(const std::string& section, bool point_data, uint64_t n, Volume* vol) {
  return x_.field(section, [&](const FieldArray& f) {
    const std::string what = section + " FIELD array " + quote(f.name);
    if (!wanted(point_data, f.name, f.components, f.kind, what)) return false;
    if (uint64_t(f.tuples) != n) {
      header_error(what + " has " + std::to_string(f.tuples) + " tuples, not the " + std::to_string(n) + " points");
    }
    array_name_ = f.name;
    read_array(what, f.kind, f.size, *vol);
    return true;
  });
}

void Reader::attributes(bool point_data, uint64_t n, Volume* vol, bool* found) {
  // Attributes of one CELL_DATA or POINT_DATA section, up to the next section or the end.
  std::string section = point_data ? "POINT_DATA" : "CELL_DATA";
  for (;;) {
    std::string w;
    if (!s_.token(&w)) return;
    const std::string key = to_lower(w);
    if (key == "point_data" || key == "cell_data") {
      // The next section.
      point_data = key == "point_data";
      section = point_data ? "POINT_DATA" : "CELL_DATA";
      n = uint64_t(integer(w + " count", 0, int64_t(kMaxValues)));
      if (point_data && n != vol->voxel_count()) {
        header_error("POINT_DATA " + std::to_string(n) + " differs from the " + std::to_string(vol->voxel_count()) +
                     " points of DIMENSIONS");
      }
      continue;
    }
    if (key == "metadata") {
      x_.skip_metadata();
      continue;
    }
    size_t size = 0;
    Kind k;
    if (key == "scalars") {
      const std::string name = word("SCALARS name");
      k = type("SCALARS " + quote(name), &size);
      std::string t = keyword("LOOKUP_TABLE");
      int64_t comps = 1;
      if (t != "lookup_table") {
        if (!parse_int(t, &comps) || comps < 1 || comps > 4) {
          header_error("SCALARS " + quote(name) + ": " + quote(t) + " is neither LOOKUP_TABLE nor a component count 1..4");
        }
        t = keyword("LOOKUP_TABLE");
      }
      if (t != "lookup_table") header_error("SCALARS " + quote(name) + " is not followed by LOOKUP_TABLE");
      word("the LOOKUP_TABLE name");
      const std::string what = section + " SCALARS " + quote(name);
      if (!*found && wanted(point_data, name, comps, k, what)) {
        array_name_ = name;
        read_array(what, k, size, *vol);
        *found = true;
        return;
      }
      if (point_data && comps != 1 && skipped_scalars_.empty()) {
        skipped_scalars_ = quote(name) + " has " + std::to_string(comps) + " components";
      }
      skip_array(what, k, size, count(n, uint64_t(comps), what));
    } else if (key == "color_scalars") {
      const std::string name = word("COLOR_SCALARS name");
      const int64_t c = integer("COLOR_SCALARS " + quote(name) + " component count", 1, 4);
      skip_array(section + " COLOR_SCALARS " + quote(name), binary_ ? Kind::U8 : Kind::F32, 1,
                 count(n, uint64_t(c), "COLOR_SCALARS"));
    } else if (key == "lookup_table") {
      const std::string name = word("LOOKUP_TABLE name");
      const int64_t c = integer("LOOKUP_TABLE " + quote(name) + " size", 0, int64_t(kMaxValues));
      skip_array("LOOKUP_TABLE " + quote(name), binary_ ? Kind::U8 : Kind::F32, 1, count(uint64_t(c), 4, "LOOKUP_TABLE"));
    } else if (key == "vectors" || key == "normals" || key == "tensors" || key == "tensors6" ||
               key == "global_ids" || key == "pedigree_ids" || key == "edge_flags") {
      const std::string name = word(w + " name");
      const std::string what = section + " " + w + " " + quote(name);
      k = type(what, &size);
      const uint64_t per = key == "vectors" || key == "normals" ? 3 : key == "tensors" ? 9 : key == "tensors6" ? 6 : 1;
      // Only --array picks one of these (ids and flags have one component).
      if (!array_.empty() && !*found && wanted(point_data, name, int64_t(per), k, what)) {
        array_name_ = name;
        read_array(what, k, size, *vol);
        *found = true;
        return;
      }
      skip_array(what, k, size, count(n, per, what));
    } else if (key == "texture_coordinates") {
      const std::string name = word("TEXTURE_COORDINATES name");
      const std::string what = section + " TEXTURE_COORDINATES " + quote(name);
      const int64_t dim = integer(what + " dimension", 1, 3);
      k = type(what, &size);
      skip_array(what, k, size, count(n, uint64_t(dim), what));
    } else if (key == "field") {
      if (field(section, point_data, n, vol)) {
        *found = true;
        return;
      }
    } else {
      header_error(quote(w) + " is not a " + section + " attribute keyword (SCALARS, COLOR_SCALARS, LOOKUP_TABLE, "
                   "VECTORS, NORMALS, TEXTURE_COORDINATES, TENSORS, FIELD, ...)");
    }
  }
}

Volume Reader::read() {
  const std::string title = x_.read_preamble();
  binary_ = x_.binary();

  // File-level FIELD data may come before DATASET.
  std::string key = keyword("DATASET");
  bool found = false;
  Volume vol;
  while (key == "field") {
    field("FIELD", false, 0, &vol);
    key = keyword("DATASET");
  }
  if (key != "dataset") header_error(quote(key) + " where DATASET was expected");
  const std::string ds = to_lower(word("the DATASET type"));
  const bool rectilinear = ds == "rectilinear_grid";
  if (ds != "structured_points" && !rectilinear) {
    std::string name;
    for (char c : ds) name += (c >= 'a' && c <= 'z') ? char(c - 'a' + 'A') : c;
    if (ds == "polydata" || ds == "unstructured_grid") {
      header_error("DATASET " + quote(name) + " is a mesh, not a volume: convert it with `isc convert " + path_ +
                   " OUT.isc`");
    }
    header_error("DATASET " + quote(name) +
                 " is not a regular grid: a volume is DATASET STRUCTURED_POINTS, or a RECTILINEAR_GRID with equally "
                 "spaced coordinates");
  }

  int64_t dims[3] = {0, 0, 0};
  double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
  bool have_dims = false;
  for (;;) {
    std::string w;
    if (!s_.token(&w)) header_error("the file ends before POINT_DATA (point scalars are required)");
    key = to_lower(w);
    if (key == "dimensions") {
      for (int a = 0; a < 3; ++a) dims[a] = integer("DIMENSIONS " + std::string(1, char('x' + a)), 1, kMaxDim);
      check_dims(path_, "DIMENSIONS", dims);
      have_dims = true;
    } else if (!rectilinear && key == "origin") {
      for (int a = 0; a < 3; ++a) origin[a] = real("ORIGIN " + std::string(1, char('x' + a)));
    } else if (!rectilinear && (key == "spacing" || key == "aspect_ratio")) {
      for (int a = 0; a < 3; ++a) spacing[a] = real(w + " " + std::string(1, char('x' + a)));
    } else if (rectilinear && (key == "x_coordinates" || key == "y_coordinates" || key == "z_coordinates")) {
      if (!have_dims) header_error(w + " comes before DIMENSIONS");
      const int a = key[0] - 'x';
      const std::vector<double> c = coordinates(w, dims[a]);
      origin[a] = c[0];
      spacing[a] = c[1];
    } else if (key == "field") {
      field("FIELD", false, 0, &vol);
    } else if (key == "point_data" || key == "cell_data") {
      if (!have_dims) header_error(w + " comes before DIMENSIONS");
      const bool pd = key == "point_data";
      const uint64_t m = uint64_t(integer(w + " count", 0, int64_t(kMaxValues)));
      vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
      if (pd && m != vol.voxel_count()) {
        header_error("POINT_DATA " + std::to_string(m) + " differs from the " + std::to_string(vol.voxel_count()) +
                     " points of DIMENSIONS");
      }
      attributes(pd, m, &vol, &found);
      break;
    } else {
      header_error(quote(w) + " is not a DATASET " + to_lower(ds) + " keyword (" +
                   (rectilinear ? "DIMENSIONS, X_COORDINATES, Y_COORDINATES, Z_COORDINATES"
                                : "DIMENSIONS, ORIGIN, SPACING") +
                   ", FIELD, CELL_DATA, POINT_DATA)");
    }
  }
  if (!found && !array_.empty()) {
    fail(ErrorCode::InvalidArgument, path_,
         "the POINT_DATA has no SCALARS or FIELD array named " + quote(array_) +
             (point_arrays_.empty() ? std::string(" (it has none)") : " (it has " + point_arrays_ + ")"));
  }
  if (!found) {
    fail(ErrorCode::VolumeHeader, path_,
         "no one-component numeric point array: the POINT_DATA has no SCALARS with one component and no "
         "one-component FIELD array" +
             (skipped_scalars_.empty() ? std::string() : " (SCALARS " + skipped_scalars_ + ")"));
  }
  for (int a = 0; a < 3; ++a) {
    vol.affine.m[a][a] = spacing[a];
    vol.affine.m[a][3] = origin[a];
  }
  if (vol.affine.determinant() == 0) {
    fail(ErrorCode::VolumeHeader, path_,
         "the grid spacing " + format_number(spacing[0]) + " " + format_number(spacing[1]) + " " +
             format_number(spacing[2]) + " has a zero");
  }
  std::string d = title;
  d += (d.empty() ? "" : "; ") + std::string("array ") + quote(array_name_);
  vol.description = d;
  vol.source = path_;
  vol.format = "vtk";
  return vol;
}

}  // namespace

Volume read_vtk_legacy(const std::string& path, const std::string& array) {
  Reader r(path, array);
  return r.read();
}

}  // namespace volume_detail
}  // namespace isc

// VTK legacy mesh reader (.vtk): POLYDATA, the model format of 3D Slicer and
// what vtkPolyDataWriter, ParaView and PyVista write, and UNSTRUCTURED_GRID,
// what meshio writes for a triangle mesh. ASCII or BINARY, gzip-compressed
// too; the lexer is libisc's (volume/vtk_legacy_io.h).
//
// - POINTS n type: any numeric type; all must be finite.
// - Cells, in either layout: before version 5, "POLYGONS n size" and n
//   records "k i1 ... ik" (size integers in all; int32 in BINARY); from
//   version 5 on, "POLYGONS m c" then "OFFSETS type" (m values, the first 0)
//   and "CONNECTIVITY type" (c values). UNSTRUCTURED_GRID has CELLS in the same
//   layouts and CELL_TYPES n (int32).
// - Faces: POLYGONS (a polygon of k > 3 points as a fan around its first),
//   TRIANGLE_STRIPS (alternate triangles flipped, so the strip keeps one
//   winding; triangles repeating a point are dropped), and the cell types
//   triangle (5), triangle strip (6), polygon (7), pixel (8, corners 0 1 3 2)
//   and quad (9). VERTS, LINES and the other cell types are skipped with a
//   notice; POINT_DATA, CELL_DATA and FIELD data are not needed.
// - Indices must name a point; each error names the file, the line or byte
//   offset, the section and the cell.
// A STRUCTURED_POINTS or RECTILINEAR_GRID file is a volume: the error says to
// encode it with `isc encode`.
#include <cmath>
#include <string>
#include <vector>

#include "import/import_internal.h"
#include "volume/vtk_legacy_io.h"

namespace isc::convert::detail {
namespace {

namespace vtk = isc::volume_detail::vtk;

// One cell section: its cells as (offset, count) into a flat index list.
struct Cells {
  std::vector<double> index;     // point numbers, read as doubles (checked below)
  std::vector<uint64_t> offset;  // cell c is index[offset[c] .. offset[c + 1])
  std::string what;              // "POLYGONS", for messages
};

class VtkMeshReader {
 public:
  explicit VtkMeshReader(const std::string& path) : x_(path, kMeshDataError, kMeshDataError), path_(path) {}

  ImportedMesh read() {
    x_.read_preamble();
    std::string key = x_.keyword("DATASET");
    while (key == "field") {
      skip_field("FIELD");
      key = x_.keyword("DATASET");
    }
    if (key != "dataset") x_.header_error(quote(key) + " where DATASET was expected");
    const std::string ds = x_.keyword("the DATASET type");
    if (ds == "structured_points" || ds == "rectilinear_grid") {
      throw Error(kMeshFormatError, path_ + ": DATASET " + to_upper(ds) +
                                        " is a volume, not a mesh: encode it with `isc encode " + path_ + " ...`");
    }
    if (ds != "polydata" && ds != "unstructured_grid") {
      throw Error(kMeshFormatError, path_ + ": DATASET " + to_upper(ds) +
                                        " is not supported: a mesh is DATASET POLYDATA or UNSTRUCTURED_GRID");
    }
    const bool grid = ds == "unstructured_grid";
    ImportedMesh out;
    out.source = path_;
    out.format = "vtk";
    MeshSink sink(&out.mesh, path_);
    Notices notices;
    Cells cells;
    bool have_points = false, have_cells = false;
    std::vector<double> types;
    std::string w;
    while (x_.next_word(&w)) {
      const std::string k = to_lower(w);
      if (k == "point_data" || k == "cell_data") break;  // attributes: not needed
      if (k == "metadata") {
        x_.skip_metadata();
      } else if (k == "field") {
        skip_field("FIELD");
      } else if (k == "points") {
        if (have_points) x_.header_error("a second POINTS section");
        points(sink);
        have_points = true;
      } else if (!grid && (k == "polygons" || k == "triangle_strips" || k == "verts" || k == "lines")) {
        if (!have_points) x_.header_error(w + " comes before POINTS");
        Cells c = read_cells(to_upper(k));
        if (k == "polygons" || k == "triangle_strips") {
          faces(c, k == "triangle_strips", sink);
        } else if (c.offset.size() > 1) {  // at least one cell
          notices.add(std::string(k == "verts" ? "VERTS cell" : "LINES cell"), "line " + std::to_string(line_),
                      "skipped");
        }
      } else if (grid && k == "cells") {
        if (!have_points) x_.header_error("CELLS comes before POINTS");
        cells = read_cells("CELLS");
        have_cells = true;
      } else if (grid && k == "cell_types") {
        const int64_t n = x_.integer("CELL_TYPES count", 0, int64_t(vtk::kMaxValues));
        if (!have_cells) x_.header_error("CELL_TYPES comes before CELLS");
        const uint64_t ncells = cells.offset.empty() ? 0 : cells.offset.size() - 1;
        if (uint64_t(n) != ncells) {
          x_.header_error("CELL_TYPES " + std::to_string(n) + " differs from the " + std::to_string(ncells) +
                          " cells of CELLS");
        }
        x_.read_doubles("CELL_TYPES", vtk::Kind::I32, 4, uint64_t(n), &types);
        grid_faces(cells, types, sink, &notices);
      } else {
        x_.header_error(quote(w) + " is not a DATASET " + to_upper(ds) + " keyword (POINTS, " +
                        (grid ? "CELLS, CELL_TYPES" : "POLYGONS, TRIANGLE_STRIPS, VERTS, LINES") +
                        ", FIELD, POINT_DATA, CELL_DATA)");
      }
    }
    if (!have_points) x_.header_error("the file has no POINTS");
    if (grid && have_cells && types.empty() && cells.offset.size() > 1) {
      x_.header_error("CELLS without CELL_TYPES");
    }
    if (out.mesh.triangles.empty()) notices.add_text("the file has no triangles");
    out.notices = notices.lines();
    return out;
  }

 private:
  static std::string to_upper(std::string s) {
    for (char& c : s)
      if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
    return s;
  }

  void skip_field(const std::string& section) {
    x_.field(section, [](const vtk::FieldArray&) { return false; });
  }

  void points(MeshSink& sink) {
    const int64_t n = x_.integer("POINTS count", 0, int64_t(kMaxImportVertices));
    size_t size;
    const vtk::Kind k = x_.type("POINTS", &size);
    std::vector<double> p;
    x_.read_doubles("POINTS", k, size, 3 * uint64_t(n), &p);
    points_ = uint64_t(n);
    sink.begin_part(Xform(), false, uint64_t(n), "POINTS");
    for (uint64_t v = 0; v < uint64_t(n); ++v) sink.vertex(p[3 * v], p[3 * v + 1], p[3 * v + 2], v + 1);
  }

  // "NAME n size" and its cells, in the file's layout.
  Cells read_cells(const std::string& what) {
    Cells c;
    c.what = what;
    line_ = x_.source().line();
    const int64_t a = x_.integer(what + " cell count", 0, int64_t(vtk::kMaxValues));
    const int64_t b = x_.integer(what + " size", 0, int64_t(vtk::kMaxValues));
    if (x_.version_major() >= 5) {
      // OFFSETS (a values) and CONNECTIVITY (b values).
      std::vector<double> off;
      for (const char* part : {"OFFSETS", "CONNECTIVITY"}) {
        const std::string kw = x_.keyword(std::string(part));
        if (kw != to_lower(std::string(part))) {
          x_.header_error(what + ": " + quote(kw) + " where " + part + " was expected (a version 5 file)");
        }
        size_t size;
        const vtk::Kind k = x_.type(what + " " + part, &size);
        if (!vtk::is_integer(k)) x_.header_error(what + " " + part + " must be of an integer type");
        x_.read_doubles(what + " " + part, k, size, uint64_t(part[0] == 'O' ? a : b), part[0] == 'O' ? &off : &c.index);
      }
      if (a == 0) return c;
      if (off[0] != 0 || off.back() != double(b)) {
        x_.data_error(what + " OFFSETS run from " + format_number(off[0]) + " to " + format_number(off.back()) +
                      ", not from 0 to the " + std::to_string(b) + " CONNECTIVITY values");
      }
      c.offset.resize(off.size());
      for (size_t i = 0; i < off.size(); ++i) {
        if (i > 0 && off[i] < off[i - 1]) {
          x_.data_error(what + " OFFSETS decrease at cell " + std::to_string(i - 1));
        }
        c.offset[i] = uint64_t(off[i]);
      }
      return c;
    }
    // Legacy: a records "k i1 ... ik", b integers in all.
    std::vector<double> rec;
    x_.read_doubles(what, vtk::Kind::I32, 4, uint64_t(b), &rec);
    c.offset.reserve(size_t(a) + 1);
    c.index.reserve(size_t(b));
    uint64_t at = 0;
    for (int64_t cell = 0; cell < a; ++cell) {
      if (at >= rec.size()) {
        x_.data_error(what + " cell " + std::to_string(cell) + " starts past the " + std::to_string(b) +
                      " integers the section declares");
      }
      const double k = rec[size_t(at)];
      if (k < 0 || k > double(rec.size() - at - 1)) {
        x_.data_error(what + " cell " + std::to_string(cell) + " declares " + format_number(k) +
                      " points, more than the section's remaining " + std::to_string(rec.size() - at - 1) + " integers");
      }
      c.offset.push_back(c.index.size());
      c.index.insert(c.index.end(), rec.begin() + long(at + 1), rec.begin() + long(at + 1 + uint64_t(k)));
      at += 1 + uint64_t(k);
    }
    c.offset.push_back(c.index.size());
    if (at != rec.size()) {
      x_.data_error(what + ": its " + std::to_string(a) + " cells use " + std::to_string(at) + " of the " +
                    std::to_string(b) + " integers the section declares");
    }
    return c;
  }

  // Point numbers of cell c, checked.
  void cell_points(const Cells& c, size_t cell, std::vector<uint32_t>* idx) {
    idx->clear();
    for (uint64_t i = c.offset[cell]; i < c.offset[cell + 1]; ++i) {
      const double v = c.index[size_t(i)];
      if (!(v >= 0 && v < double(points_))) {
        x_.data_error(c.what + " cell " + std::to_string(cell) + " names point " + format_number(v) +
                      ", outside the " + std::to_string(points_) + " POINTS");
      }
      idx->push_back(uint32_t(v));
    }
  }

  void strip(const std::vector<uint32_t>& s, MeshSink& sink) {
    for (size_t j = 0; j + 2 < s.size(); ++j) {
      uint32_t a = s[j], b = s[j + 1], c = s[j + 2];
      if (j % 2) std::swap(b, c);
      if (a != b && b != c && a != c) sink.triangle(a, b, c);
    }
  }

  void faces(const Cells& c, bool strips, MeshSink& sink) {
    std::vector<uint32_t> idx;
    for (size_t cell = 0; cell + 1 < c.offset.size(); ++cell) {
      cell_points(c, cell, &idx);
      if (idx.size() < 3) {
        x_.data_error(c.what + " cell " + std::to_string(cell) + " has " + std::to_string(idx.size()) +
                      " points (at least 3)");
      }
      if (strips) strip(idx, sink);
      else sink.polygon(idx.data(), idx.size());
    }
  }

  void grid_faces(const Cells& c, const std::vector<double>& types, MeshSink& sink, Notices* notices) {
    std::vector<uint32_t> idx;
    for (size_t cell = 0; cell < types.size(); ++cell) {
      const double t = types[cell];
      cell_points(c, cell, &idx);
      const size_t need = t == 5 ? 3 : (t == 8 || t == 9) ? 4 : 0;
      if (need != 0 && idx.size() != need) {
        x_.data_error("CELLS cell " + std::to_string(cell) + " of type " + format_number(t) + " has " +
                      std::to_string(idx.size()) + " points, not " + std::to_string(need));
      }
      if ((t == 6 || t == 7) && idx.size() < 3) {
        x_.data_error("CELLS cell " + std::to_string(cell) + " of type " + format_number(t) + " has " +
                      std::to_string(idx.size()) + " points (at least 3)");
      }
      if (t == 5 || t == 7 || t == 9) {
        sink.polygon(idx.data(), idx.size());
      } else if (t == 6) {
        strip(idx, sink);
      } else if (t == 8) {
        const uint32_t q[4] = {idx[0], idx[1], idx[3], idx[2]};  // a pixel's corners go row by row
        sink.polygon(q, 4);
      } else {
        notices->add("cell of VTK type " + format_number(t), "cell " + std::to_string(cell), "skipped",
                     "cells of VTK type " + format_number(t));
      }
    }
  }

  static std::string format_number(double v) { return isc::volume_detail::format_number(v); }
  static std::string quote(const std::string& s) { return isc::volume_detail::quote(s); }
  static std::string to_lower(std::string s) { return isc::volume_detail::to_lower(std::move(s)); }

  vtk::Lexer x_;
  std::string path_;
  uint64_t points_ = 0;
  uint32_t line_ = 0;
};

}  // namespace

ImportedMesh read_vtk(const std::string& path) {
  VtkMeshReader r(path);
  return r.read();
}

}  // namespace isc::convert::detail

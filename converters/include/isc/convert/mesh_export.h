// libisc converters — writing decoded isosurfaces as glTF 2.0, OBJ, VRML97, STL or
// VTK legacy polydata.
//
// export_file() decodes the surfaces of an .isc file (isc::decode; several
// surfaces on up to one thread per core, the error being that of the first
// failing surface in file order) and writes them to one mesh file;
// export_meshes() writes meshes that are already
// decoded (what `isc decode -o x.glb` holds). The format follows the output
// path's extension, case-insensitively:
//   .glb   glTF 2.0 binary: one buffer in the GLB BIN chunk.
//   .gltf  glTF 2.0 JSON with its buffer in NAME.bin beside it (NAME is the
//          .gltf file's name without the extension; the buffer uri is that
//          file name, relative), or, with ExportOptions::embed_buffer, in a
//          base64 data URI inside the .gltf (one self-contained file).
//   .obj   Wavefront OBJ, ASCII.
//   .wrl   VRML97 (ISO/IEC 14772-1), UTF-8.
//   .stl   binary STL (3D printing): an 80-byte header "binary STL, libisc
//          <version>: <names>" (padded with spaces, cut at 80; never starting
//          with "solid"), the triangle count (uint32 LE), then per triangle
//          its unit facet normal by the right-hand rule (computed in binary64
//          from the float32 corners; 0 0 0 for a triangle of zero area), its
//          three corners (float32 LE each) and a zero attribute word. STL has
//          no objects, shared vertices or units: the surfaces follow each other,
//          and slicers read millimetres (NIfTI and DICOM world coordinates
//          are; use --scale otherwise). --normals does not apply (facet
//          normals are always written). At most 2^32 - 1 triangles in all.
//   .vtk   VTK legacy POLYDATA, BINARY (3D Slicer's model format; VTK,
//          ParaView, PyVista): "# vtk DataFile Version 3.0", the title
//          "libisc <version>: <names>" (cut at 255 characters), "BINARY",
//          "DATASET POLYDATA", "POINTS N float" with the points as big-endian
//          float32, "POLYGONS T 4T" with "3 a b c" per triangle as big-endian
//          int32 (the surfaces follow each other, their points too, indices
//          running on); with normals "POINT_DATA N" and "NORMALS Normals
//          float"; then "CELL_DATA T" with "SCALARS surface int 1" (the
//          object's 0-based position in the file, per triangle) and, when the
//          isovalues are known, a FIELD array "isovalue" (double per
//          triangle). Each binary array ends with a newline. At most
//          2^31 - 1 points and 4T <= 2^31 - 1.
//
// Content, in every format:
//   - one object per surface, named "iso_<isovalue>" with the isovalue in %g
//     (export_file; a name already taken gets "_<surface index>" appended);
//     export_meshes takes the names it is given.
//   - positions are the decoded world coordinates (spec §11.4) times
//     ExportOptions::scale, rounded to float32 (e.g. 0.001 turns mm into m).
//     Triangles are counter-clockwise seen from outside (§11.5), which is the
//     front face of glTF and of VRML's `ccw TRUE`.
//   - with ExportOptions::normals, area-weighted vertex normals (the sum of the
//     incident triangles' cross products, normalized to unit length). A vertex
//     whose sum has zero length takes the unit normal of its first incident
//     triangle with non-zero area, or (0, 0, 1) when there is none.
//   - a surface without triangles is left out entirely: glTF forbids empty
//     accessors, and the other formats follow for consistency. Nothing is
//     printed; ExportSummary::skipped_empty counts them. A file all of whose
//     surfaces are empty still gets written (a valid file with no object).
//
//   - appearance (glTF and VRML; OBJ has none): each object gets its own
//     material, named as the object. The surfaces of one volume are nested:
//     inside is v >= c, so the solid of a higher isovalue lies within that of
//     a lower one. The innermost objects (those at the highest isovalue) are
//     opaque and ivory; every other object is see-through, with opacity
//     ExportOptions::opacity (default 0.4), and takes the next colour of the
//     Okabe-Ito palette (sky blue, orange, bluish green, yellow, blue,
//     vermillion, reddish purple, then again), from the inside out. Without
//     isovalues (export_meshes without ExportOptions::isovalues) every object
//     is opaque, coloured in list order. glTF: metallic 0, roughness 0.5,
//     doubleSided (an isosurface cut by the grid's boundary is open, and its
//     inner side shows through the cut), baseColorFactor in linear RGB (the
//     palette's sRGB values decoded), alphaMode BLEND where the opacity is
//     below 1. VRML: Material diffuseColor (sRGB) and transparency 1 - opacity.
//
// glTF specifics: one mesh and one node per surface (with the isovalue, when
// known, in the node's extras: {"isovalue": c}), all nodes in the one
// scene (named "isosurfaces", the default scene), or with ExportOptions::z_up
// children of one root node "z_up" whose matrix turns world +z into glTF's up
// axis +Y and world +y into glTF's forward axis +Z (glTF x = -world x; a
// rotation, so the accessors keep the world coordinates); POSITION (float32 VEC3)
// carries exact min/max (computed from the float values written); NORMAL
// (float32 VEC3) with ExportOptions::normals;
// indices are UNSIGNED_SHORT when the surface has at most 65535 vertices,
// UNSIGNED_INT otherwise (so the primitive-restart values 65535 and
// 2^32 - 1 never occur); bufferViews carry target ARRAY_BUFFER or
// ELEMENT_ARRAY_BUFFER, no byteStride, and start at multiples of 4;
// asset.generator "libisc <version>".
// OBJ: "# libisc <version>", then per surface "o NAME", "v x y z" (%.9g, which
// round-trips every float32), with normals "vn x y z" and faces
// "f a//a b//b c//c", without normals "f a b c"; indices 1-based and running
// on across objects. VRML97: "#VRML V2.0 utf8", then per surface a
// `DEF NAME Shape` with an IndexedFaceSet (ccw TRUE, solid FALSE, Coordinate,
// coordIndex "a, b, c, -1", and with normals a per-vertex Normal node);
// coordinates %.9g. Names are sanitized per format: invalid UTF-8 and control
// characters become '_' everywhere, white space too in OBJ, and every
// character VRML forbids in a DEF name in VRML.
//
// Output is atomic: the path never holds a partial file. OBJ, VRML and .glb
// are written to PATH.tmp-XXXXXX and renamed; .gltf (with its .bin) is written
// into a temporary folder PATH.tmp-XXXXXX/ beside it and both files are then
// renamed, the .bin first; on any failure the temporary files are removed
// (and so is a NAME.bin already renamed into place when the .gltf then fails).
//
// Errors (isc::Error):
//   InvalidArgument  an extension other than the five above (the message
//                    names it and lists the supported ones); scale not finite
//                    or not > 0; opacity not in (0, 1]; isovalues given
//                    for another number of meshes; ExportOptions::surface out of range; a mesh
//                    whose arrays are not multiples of 3 or whose triangles
//                    name a vertex out of range; a position that is not
//                    finite after scaling; a .glb whose buffer would pass
//                    4 GiB (or an embedded .gltf's, 3 GiB); more than 2^32 - 1
//                    triangles for .stl; more than the int32 counts of .vtk.
//   OutputExists     the output (or, for .gltf without embed_buffer, NAME.bin)
//                    exists and ExportOptions::overwrite is false. Checked
//                    before anything is decoded, and again when committing.
//   Io               the output cannot be written (message names the path and
//                    the system error).
//   anything isc::decode throws, for export_file.
#ifndef ISC_CONVERT_MESH_EXPORT_H
#define ISC_CONVERT_MESH_EXPORT_H

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isc/isc.h"
#include "isc/mesh_io.h"  // isc::NamedMesh: {name, const Mesh*}

namespace isc::convert {

enum class ExportFormat { Glb, Gltf, Obj, Vrml, Stl, Vtk };

// Picks the format from the path's extension (any case); false when it is not
// one of .glb, .gltf, .obj, .wrl, .stl, .vtk. `format` may be null.
bool export_format_from_path(const std::string& path, ExportFormat* format);
// "glb", "gltf", "obj", "wrl", "stl", "vtk"
const char* export_format_name(ExportFormat format);
// ".glb, .gltf, .obj, .wrl, .stl, .vtk" — for messages.
const char* supported_export_extensions();

struct ExportOptions {
  bool normals = false;             // write per-vertex normals (CLI: --normals)
  double scale = 1.0;               // multiply world coordinates (CLI: --scale); finite, > 0
  bool overwrite = false;           // replace existing outputs (CLI: --force)
  std::optional<size_t> surface;    // export_file: only this surface (CLI: --surface N)
  bool embed_buffer = false;        // .gltf: data URI instead of NAME.bin (CLI: --embed)
  double opacity = 0.4;             // glTF, VRML: opacity of the objects around the innermost (CLI: --opacity); (0, 1]
  bool z_up = false;                // glTF: a root node turns world +z into glTF's +Y, up (CLI: --z-up)
  std::vector<double> isovalues;    // export_meshes: the isovalue of each mesh, for the nesting (or empty)
};

// The files an export to `out_path` writes: out_path, and for a .gltf without
// options.embed_buffer also NAME.bin (no .bin is written when no surface has
// triangles). For "output exists" checks before expensive work.
std::vector<std::string> export_output_paths(const std::string& out_path, const ExportOptions& options);

struct ExportedObject {
  std::string name;    // as written (after sanitizing)
  size_t source = 0;   // surface index (export_file) or position in the list (export_meshes)
  size_t vertices = 0;
  size_t triangles = 0;
};

struct ExportSummary {
  ExportFormat format = ExportFormat::Glb;
  std::vector<std::string> files;       // paths written: the output, then NAME.bin if any
  std::vector<ExportedObject> objects;  // in file order
  size_t skipped_empty = 0;             // surfaces left out for having no triangle
};

// Decodes the surfaces of `file` (all, or options.surface) and writes them to
// `out_path`. See the top of this header for the format and the errors.
ExportSummary export_file(const isc::File& file, const std::string& out_path, const ExportOptions& options);

// Writes already decoded meshes; options.surface is ignored. An empty name
// becomes "mesh" (or "mesh_<position>" when several are unnamed). The meshes
// are only read and must outlive the call.
ExportSummary export_meshes(const std::vector<isc::NamedMesh>& meshes, const std::string& out_path,
                            const ExportOptions& options);

// "iso_<isovalue %g>", the object name export_file gives a surface.
std::string surface_object_name(double isovalue);

// The vertex normals that ExportOptions::normals writes, for `positions`
// (x y z per vertex) and `triangles` (a b c per triangle, indices checked by
// the caller): x y z per vertex, each of unit length (see the top).
std::vector<float> vertex_normals(const std::vector<float>& positions, const std::vector<uint32_t>& triangles);

}  // namespace isc::convert

#endif  // ISC_CONVERT_MESH_EXPORT_H

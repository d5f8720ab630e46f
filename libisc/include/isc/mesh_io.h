// libisc — writing decoded meshes as OBJ, PLY or OFF.
//
// write_mesh() writes one or more meshes to one file, atomically (the path
// never holds a partial file; see WriteOptions in isc.h). The format follows
// the extension, case-insensitively:
//   .obj  Wavefront OBJ, ASCII: a "# generator" comment, then per mesh one
//         "o NAME", its "v x y z" lines and its "f a b c" lines (1-based
//         indices running on across meshes). Coordinates use %.9g, which
//         round-trips every float32 exactly.
//   .ply  PLY binary_little_endian 1.0: element vertex (float x, y, z),
//         element face (list uchar uint vertex_indices); several meshes are
//         concatenated with offset indices, and their names and ranges are
//         listed in "comment object" header lines.
//   .off  OFF, ASCII, %.9g; several meshes are concatenated with offset
//         indices (OFF has no object names).
// Names have white space and control characters replaced by '_'.
// Errors (isc::Error): ErrorCode::InvalidArgument for an unsupported
// extension (the message lists the supported ones), a null mesh, a position
// or triangle array whose size is not a multiple of 3, a vertex index out of
// its mesh's range, or more than 2^32 - 1 vertices or faces in total;
// ErrorCode::OutputExists when the path exists and options.overwrite is
// false; ErrorCode::Io when the file cannot be written (message names the
// path and the system error).
#ifndef ISC_MESH_IO_H
#define ISC_MESH_IO_H

#include <string>
#include <vector>

#include "isc/isc.h"

namespace isc {

enum class MeshFormat { Obj, Ply, Off };

// Picks the format from the path's extension; false when it is not one of
// .obj, .ply, .off (any case).
bool mesh_format_from_path(const std::string& path, MeshFormat* format);
// "obj", "ply", "off"
const char* mesh_format_name(MeshFormat format);
// ".obj, .ply, .off" — for messages.
const char* supported_mesh_extensions();

struct NamedMesh {
  std::string name;            // object name; empty -> MeshWriteOptions::object_name
  const Mesh* mesh = nullptr;  // not owned; must outlive the call
};

struct MeshWriteOptions {
  bool overwrite = false;   // replace an existing file (CLI: --force)
  std::string object_name;  // name for meshes with an empty name (default "mesh"); when
                            // several are unnamed, each gets "_<position in the list>"
};

void write_mesh(const std::string& path, const std::vector<NamedMesh>& meshes,
                const MeshWriteOptions& options = {});

}  // namespace isc

#endif  // ISC_MESH_IO_H

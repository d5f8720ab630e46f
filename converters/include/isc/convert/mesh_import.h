// Mesh input for the converters: glTF 2.0 / GLB (tinygltf), OBJ, VRML97, STL (binary and ASCII).
// Readers are safe for untrusted input and throw isc::Error naming the file,
// the element (node, accessor, line) and the rule.
#ifndef ISC_CONVERT_MESH_IMPORT_H
#define ISC_CONVERT_MESH_IMPORT_H

#include <string>
#include <vector>

#include "isc/isc.h"

namespace isc::convert {

// A triangle soup as read: all meshes/objects/shapes of the file merged into
// one, transforms applied, polygons triangulated, positions in file units.
struct ImportedMesh {
  Mesh mesh;                        // positions + triangles (indices into positions)
  std::string source;               // file name
  std::string format;               // "gltf", "obj", "vrml", "stl", "vtk", "ply"
  std::vector<std::string> notices; // e.g. "skipped Viewpoint node at line 12"
};

ImportedMesh import_mesh(const std::string& path);  // by extension: .glb .gltf .obj .wrl .vrml .stl .vtk .ply

}  // namespace isc::convert

#endif

// Topology checks of a decoded (or any) triangle mesh with CGAL, and the
// orientation post-processing of issue 4: the mesh's orientation is thrown
// away, re-derived by CGAL (Polygon_mesh_processing::orient_polygon_soup, then
// orient_to_bound_a_volume for the closed components) and compared with the
// given orientation face by face. The interface is CGAL-free; all CGAL code is
// in topology_check.cpp.
//
// What is checked (`isc validate --topology`, README.md):
//  - index range; degenerate faces: a repeated index, or zero area in the
//    float positions (CGAL::collinear, exact predicate); duplicate faces (the
//    same three vertices, in any order);
//  - closed except on the volume boundary: an edge of exactly one face (a
//    border edge) is allowed only when both its vertices lie on grid edges in
//    the boundary of the grid (`on_grid_boundary`, e.g. from
//    grid_boundary_vertices()); without flags every border edge fails;
//  - 2-manifold: no edge of more than two faces (CGAL's soup orienter reports
//    them), no vertex whose faces form more than one fan (ditto);
//  - consistent orientation: every interior edge is used once in each
//    direction;
//  - where closed: the closed components bound a volume
//    (Polygon_mesh_processing::does_bound_a_volume), in the given orientation;
//  - connected components with vertices, edges, faces, border loops, Euler
//    characteristic V - E + F and genus (2 - chi - loops) / 2;
//  - vertices referenced by no face (isolated vertices).
#ifndef ISC_CONVERT_VALIDATE_TOPOLOGY_CHECK_H
#define ISC_CONVERT_VALIDATE_TOPOLOGY_CHECK_H

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isc/isc.h"

namespace isc::convert {

struct ComponentTopology {
  size_t vertices = 0, edges = 0, faces = 0;
  size_t border_loops = 0;     // cycles of border edges
  bool closed = false;         // no border edge
  long long euler = 0;         // V - E + F
  std::optional<long long> genus;  // (2 - euler - border_loops) / 2, when the component is an oriented 2-manifold
};

struct OrientationCheck {
  bool evaluated = false;      // false when the mesh has no usable faces
  size_t faces = 0;            // faces compared (degenerate faces by index excluded)
  // When every component is closed (`absolute`): each face against CGAL's
  // orientation after orient_to_bound_a_volume (outward, nesting respected).
  // Otherwise orient_to_bound_a_volume does not apply (a surface that ends on
  // the volume boundary has no outside of its own, and closed components
  // inside it nest in a region CGAL cannot see): orient_polygon_soup fixes a
  // consistent orientation per component but not its sign, which is taken
  // from the majority of the component's faces, so faces agree up to one
  // sign per component.
  bool absolute = false;
  size_t outward_faces = 0, outward_agree = 0, outward_disagree = 0;
  size_t up_to_sign_faces = 0, up_to_sign_agree = 0, up_to_sign_disagree = 0;
  size_t components = 0, closed_components = 0;
  bool soup_oriented_without_duplication = true;  // orient_polygon_soup returned true
  size_t agree() const { return outward_agree + up_to_sign_agree; }
  size_t disagree() const { return outward_disagree + up_to_sign_disagree; }
};

struct TopologyReport {
  size_t vertices = 0, faces = 0;
  size_t nonfinite_vertices = 0;    // positions with NaN or inf (geometric checks skip them)
  size_t index_out_of_range = 0;    // faces with an index >= vertices (nothing else is checked then)
  size_t repeated_index_faces = 0;  // degenerate: two equal indices
  size_t zero_area_faces = 0;       // degenerate: three collinear positions (no repeated index); geometry,
                                    // not topology: a warning in isc validate (float rounding, t = 0 or 1)
  size_t duplicate_faces = 0;       // faces whose vertex set equals an earlier face's
  size_t isolated_vertices = 0;     // vertices in no face
  size_t edges = 0;                 // distinct undirected edges
  size_t border_edges = 0;          // edges of exactly one face
  size_t border_edges_on_grid_boundary = 0;  // ... both of whose vertices are flagged
  size_t nonmanifold_edges = 0;     // edges of three or more faces
  size_t nonmanifold_vertices = 0;  // vertices with two or more fans of faces
  size_t inconsistent_edges = 0;    // edges of two faces that use it in the same direction
  bool polygon_mesh = false;        // a combinatorial 2-manifold that CGAL builds as a Surface_mesh
  std::optional<bool> bounds_volume;  // closed components bound a volume; unset when not evaluated
  std::string bounds_volume_note;     // why not evaluated
  std::vector<ComponentTopology> components;  // by decreasing face count
  std::optional<OrientationCheck> orientation;  // with TopologyOptions::orientation

  size_t border_edges_off_boundary() const { return border_edges - border_edges_on_grid_boundary; }
  bool closed() const { return border_edges == 0; }
  bool closed_except_on_boundary() const { return border_edges_off_boundary() == 0; }
  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
  bool consistently_oriented() const { return inconsistent_edges == 0; }
};

struct TopologyOptions {
  // One flag per vertex: the vertex lies on a grid edge in the boundary of the
  // grid. Empty: no vertex does.
  std::vector<uint8_t> on_grid_boundary;
  bool orientation = true;  // run the orientation post-processing
  // Run the orientation post-processing on a second thread beside the other
  // checks (about 60 % and 40 % of the time on real surfaces; the same
  // report). For a caller with a core to spare: isc validate sets it when it
  // checks fewer surfaces at once than there are cores.
  bool parallel = false;
};

// Checks `mesh` (any triangle mesh; never throws on bad topology, only
// isc::Error(InvalidArgument) when on_grid_boundary has the wrong size).
TopologyReport check_topology(const Mesh& mesh, const TopologyOptions& options = {});

// The orientation post-processing alone (part of check_topology).
OrientationCheck check_orientation(const Mesh& mesh);

// For surface `index` of `file`: one flag per edge vertex (the first E
// vertices of the decoded mesh, spec §11), set when its crossed edge lies in
// the boundary of the grid (an edge along axis a from point p with p_b = 0 or
// p_b = dims_b - 1 for an axis b != a). Reads the code list (§10.1-§10.3);
// throws what decode() throws.
std::vector<uint8_t> grid_boundary_vertices(const File& file, size_t index);

// --reorient: re-derives the orientation of an imported mesh with CGAL
// (orient_polygon_soup; the closed components then with
// orient_to_bound_a_volume, outward with nesting among them; an open
// component keeps the orientation of the majority of its triangles). Vertices are never moved or merged; triangles are
// only reversed (points that CGAL duplicates map back to the originals).
// Returns the number of reversed triangles and appends notices (e.g. open
// components whose sign CGAL cannot decide, non-manifold vertices).
struct ReorientResult {
  size_t reversed = 0;
  size_t closed_components = 0, open_components = 0;
  std::vector<std::string> notices;
};
ReorientResult reorient_mesh(Mesh* mesh);

}  // namespace isc::convert

#endif  // ISC_CONVERT_VALIDATE_TOPOLOGY_CHECK_H

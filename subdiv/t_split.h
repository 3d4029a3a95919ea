// T-vertex detection and the face splits that leave at most one T-vertex per geometric edge
// (paper §5: "we have to make sure that there is no edge in the mesh that has more than one
// T-vertex. We achieve this by applying some more face splits").
//
// A T-vertex t of face F is a corner of F with inner angle within `angle_tolerance_deg` of π whose
// two edges in F, (a,t) and (t,b), are interior manifold edges with two different faces G1, G2 on
// the other side: the geometric ("long") edge (a,b) of F is two edges of the other side, and F has
// at least 5 corners (a nearly straight quad corner next to a valence-3 vertex, common in smooth
// cages such as spot_control_mesh, stays a quad corner). Vertices tagged `t tvertex`
// (MeshTags::t_vertices) are accepted with a relaxed angle (45°) in faces of 4 or more corners.
#pragma once

#include "core/raw_mesh.h"

#include <vector>

namespace qc {

struct TVertex {
  int vertex = -1;
  int face = -1;    // the face whose geometric edge holds the vertex
  int corner = -1;  // its corner index in that face
  bool tagged = false;
};

/// |π - corner angle| (degrees) below which a corner of a vertex tagged `t tvertex` is a T (at
/// least TSplitOptions::angle_tolerance_deg).
inline constexpr double kTaggedToleranceDeg = 45.0;

struct TSplitOptions {
  double angle_tolerance_deg = 10.0;  // |π - corner angle| below which an untagged corner is a T
  bool detect = true;                 // false: only tagged vertices
};

struct TSplitStats {
  int t_vertices = 0;      // after splitting
  int tagged = 0;          // of which tagged in the input
  int rejected_tags = 0;   // tagged vertices that are not T-vertices of any face
  int split_faces = 0;     // number of splits performed
};

/// T-vertices of a polygon mesh (at most one face per vertex). Deterministic order (by vertex).
std::vector<TVertex> find_t_vertices(const RawMesh& mesh, const TSplitOptions& options = {});

/// Largest number of T-vertices on one geometric edge (span between two geometric corners).
int max_t_vertices_per_edge(const RawMesh& mesh, const std::vector<TVertex>& tvs);

/// Splits faces whose geometric edge holds several T-vertices: the first T-vertex t1 of such a
/// span (a, t1, t2, ..., b) is connected to the previous geometric corner d, cutting off the
/// polygon (d, ..., a, t1); t1 becomes an ordinary corner and the rest keeps one T fewer. Repeats
/// until every span holds at most one. The result lists its T-vertices in tags.t_vertices; holes
/// follow their faces (a split face keeps its index, the new part is appended).
RawMesh split_t_edges(const RawMesh& mesh, const TSplitOptions& options = {}, TSplitStats* stats = nullptr);

}  // namespace qc

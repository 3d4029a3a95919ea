// Uniform Catmull-Clark refinement of polygon cages with OpenSubdiv's tags and T-vertices.
//
// Input: a RawMesh cage (polygons; creases, corners, holes, boundary rule, crease method, smooth
// triangles and `t tvertex` from its tags) and SubdivOptions. Output: the levels 0..K as
// index-based SubdivLevels (non-manifold allowed), or the last level as a SurfaceMesh, at the limit
// with unit normals when options.limit. Positions keep the cage's units. Throws InputError for an
// invalid cage, UsageError for levels outside 0..10.
//
// T-free cages follow OpenSubdiv 3.5's Sdc::Scheme<SCHEME_CATMARK> with Vtr's tagging; refined
// positions agree with Far::PrimvarRefiner to round-off (docs/subdivision.md).
//
// T-vertices (paper §5): a face F whose geometric edge (a,b) holds the T-vertex t (F lists t as a
// corner, the faces on the other side have edges (a,t) and (t,b)) is refined as the face it
// geometrically is: its face point averages its geometric corners only, F gets one child per
// geometric corner, and t's child is the edge point of the long edge (a,b),
// (a + b + fF + (fG1 + fG2)/2)/4 with G1, G2 the faces across (a,t), (t,b) (crease rule when the
// long edge is sharp). Where the paper is vague: the edge points of the short edges (a,t), (t,b)
// become the next level's T-vertices at the midpoints of their long edges (the paper's §3.4.2
// relaxation position), so every level stays watertight with at most one T-vertex per edge; cages
// with more than one T-vertex per edge are split first (subdiv/t_split.h).
#pragma once

#include "core/raw_mesh.h"
#include "subdiv/surface_mesh.h"

#include <array>
#include <optional>
#include <vector>

namespace qc {

struct LevelTables;  // subdiv/level_tables.h

/// OpenSubdiv's Sdc::Crease::Rule, same bit values.
enum class VertexRule : unsigned char { Unknown = 0, Smooth = 1, Dart = 2, Crease = 4, Corner = 8 };

/// Resolved scheme options (OpenSubdiv's Sdc::Options for the Catmark scheme).
struct SchemeOptions {
  BoundaryInterpolation boundary = BoundaryInterpolation::EdgeOnly;
  CreaseMethod crease_method = CreaseMethod::Uniform;
  bool smooth_triangles = false;  // Sdc TRI_SUB_SMOOTH
};

struct SubdivOptions {
  int levels = 2;                                     // uniform refinement levels, 0..10
  std::optional<BoundaryInterpolation> boundary;      // unset: the cage's tag (default edge-only)
  std::optional<CreaseMethod> crease_method;          // unset: the cage's tag (default uniform)
  std::optional<bool> smooth_triangles;               // unset: the cage's tag (default off)
  bool limit = false;                 // subdivide(): move points to the limit surface, add normals
  bool t_vertices = true;             // detect/accept T-vertices (false: plain OpenSubdiv semantics)
  double t_angle_tolerance_deg = 10;  // a corner within this of 180° can be a T-vertex
  int threads = 0;                    // refinement and limit loops; 0 = all cores (output does not depend on it)
};

struct SubdivStats {
  int cage_vertices = 0, cage_faces = 0;
  int t_vertices = 0;            // T-vertices in the (split) cage
  int t_split_faces = 0;         // faces split so that no edge carries more than one T-vertex
  int nonmanifold_edges = 0;     // in the cage
  int nonmanifold_vertices = 0;
  std::vector<int> level_vertices, level_faces;  // per level 0..levels
  int final_t_vertices = 0;
};

/// One refinement level: topology (index based, non-manifold allowed), tags and positions.
/// Child levels order vertices "vertex children first" like Far (vertex i < parent vertex count
/// is the child of parent vertex i), then face children, then edge children.
struct SubdivLevel {
  std::vector<Vec3d> points;
  std::vector<std::vector<int>> faces;        // corners (T corners included), CCW
  std::vector<std::vector<char>> face_t;      // per corner: 1 if that corner is a T-vertex of the face
  std::vector<char> face_hole;
  std::vector<std::array<int, 2>> edges;      // vertex pairs
  std::vector<std::vector<int>> face_edges;   // face_edges[f][i]: edge (corner i, corner i+1)
  std::vector<std::vector<int>> edge_faces;
  // Per vertex; for manifold vertices ordered counter-clockwise as in Vtr: face i lies between
  // edge i (its leading edge, towards the face's next corner) and edge i+1; a boundary vertex
  // starts at its leading boundary edge.
  std::vector<std::vector<int>> vert_faces, vert_face_corner, vert_edges;
  std::vector<float> edge_sharpness, vert_sharpness;   // float like Vtr (10 = infinite)
  std::vector<VertexRule> rule;
  std::vector<char> edge_nonmanifold, vert_nonmanifold, vert_boundary, vert_ordered;
  std::vector<char> t_vertex;      // vertex is a T-vertex (of exactly one face)
  std::vector<int> t_face;         // that face, -1 otherwise
  // Provenance (empty at level 0): kind 0 = child of a vertex, 1 = of a face, 2 = of an edge.
  std::vector<char> origin_kind;
  std::vector<int> origin_index;
  std::vector<int> face_parent;          // parent face of each face
  std::vector<int> face_parent_corner;   // corner index in the parent face whose child is corner 0

  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
  /// Edge index of the vertex pair, -1 if none.
  int find_edge(int a, int b) const;
  /// Geometric corners of face f (T corners skipped), in order.
  std::vector<int> geometric_corners(int f) const;
};

struct SubdivResult {
  SchemeOptions scheme;
  RawMesh cage;                     // the cage after T-vertex splitting (tags.t_vertices filled)
  std::vector<SubdivLevel> levels;  // levels[0] is that cage
};

/// Resolves options against the cage's tags.
SchemeOptions resolve_scheme(const MeshTags& tags, const SubdivOptions& options);

/// Builds level 0 (topology, sharpening, rules) from a cage. T-vertices: `t_vertex_candidates`
/// lists (vertex, face) pairs to treat as T-vertices (normally from find_t_vertices after
/// split_t_edges). Throws InputError on invalid indices or faces with fewer than 3 corners.
SubdivLevel build_cage_level(const RawMesh& cage, const SchemeOptions& scheme,
                             const std::vector<std::array<int, 2>>& t_vertex_faces = {});

/// Refines one level.
SubdivLevel refine_level(const SubdivLevel& parent, const SchemeOptions& scheme);
/// The same on flat tables (subdiv/level_tables.h), the form subdivide() works in; `threads`
/// compute the points and order the fans in parallel (0 = all cores; the result does not depend
/// on it).
LevelTables refine_level(const LevelTables& parent, const SchemeOptions& scheme, int threads = 1);

/// The faces of `level` flagged in `keep_face` with the level's vertex indices, sharpness, rules
/// and T-vertices (topology rebuilt on the subset). Refining it gives the same points as refining
/// `level` wherever the refinement stencil lies inside the subset (used to evaluate T-vertices).
SubdivLevel extract_faces(const SubdivLevel& level, const std::vector<char>& keep_face);
/// On flat tables; with `used_vertices` only the vertices of the kept faces, renumbered in
/// increasing order (used_vertices[i] = the level's index of vertex i), which refines to the
/// same points (the order of every incidence is unchanged).
LevelTables extract_faces(const LevelTables& level, const std::vector<char>& keep_face,
                          std::vector<int>* used_vertices = nullptr);

/// Full uniform refinement (T-vertex detection and splitting included when options.t_vertices).
SubdivResult refine(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats = nullptr);

/// Refined mesh of the last level (at limit positions with normals when options.limit).
SurfaceMesh subdivide(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats = nullptr);

/// The last level of `result` as a SurfaceMesh (hole faces dropped, creases as tags).
SurfaceMesh to_surface_mesh(const SubdivResult& result);

}  // namespace qc

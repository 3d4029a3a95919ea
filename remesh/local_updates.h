// Legality-checked local updates of the working mesh M' (paper §3.3, a variant of Botsch &
// Kobbelt 2004 [7]): edge collapse, edge split, edge flip and vertex relocation (tangential
// relaxation / sliding with back-projection onto M). Shared by isotropic_remesh (§3.2) and the
// alignment stage (§3.3, §4).
//
// Every operation takes the working mesh (see remesh/projection.h for the M' property contract),
// an options struct, and returns whether it was applied; an illegal update leaves M' untouched.
// Rules enforced for all of them:
//   - no fold-over: no triangle normal rotates by more than max_normal_angle_deg, no triangle
//     becomes degenerate;
//   - no non-manifold result (OpenMesh link condition for collapses, existing-edge test for flips);
//   - features: corners (kind 2) never move or disappear, curve vertices (kind 1) move only along
//     their feature curve (collapse only along a feature edge), feature edges are never flipped and
//     keep their flag when split or merged; boundaries are features with the same rules, and a
//     boundary loop never drops below 3 edges.
// Operations mark elements deleted (OpenMesh status); call mesh.garbage_collection() when done
// (it invalidates handles).
#pragma once

#include "remesh/projection.h"

#include <limits>

namespace qc {

/// The augmented metric of Eq. 1: dist = sqrt(|Vi-Vj|^2 + omega^2 |Ni-Nj|^2), N = unit normals.
/// omega is absolute (length units); isotropic_remesh converts its relative omega (fraction of
/// the bounding-box diagonal) with omega_abs = omega * diag. omega = 0: Euclidean length.
struct EdgeMetric {
  double omega = 0.0;
  double length(const Vec3d& pa, const Vec3d& na, const Vec3d& pb, const Vec3d& nb) const {
    const double d2 = (pa - pb).sqrnorm();
    if (omega == 0.0) return std::sqrt(d2);
    return std::sqrt(d2 + omega * omega * (na - nb).sqrnorm());
  }
  /// Length of the edge (a,b) of M' using M'.point and M'.normal (the normal of M at the vertex's
  /// SurfaceLocation, set by projection).
  double length(const TriMesh& m, VertexHandle a, VertexHandle b) const {
    return length(m.point(a), m.normal(a), m.point(b), m.normal(b));
  }
  double length(const TriMesh& m, EdgeHandle e) const {
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    return length(m, m.from_vertex_handle(h), m.to_vertex_handle(h));
  }
};

struct CollapseOptions {
  EdgeMetric metric;  // used by max_edge_length
  /// Reject when an edge at the surviving vertex would become longer than this (metric length;
  /// Botsch & Kobbelt use 4/3 of the target length). inf = no limit.
  double max_edge_length = std::numeric_limits<double>::infinity();
  /// Fold-over test: largest allowed rotation of a surviving triangle's normal (degrees).
  double max_normal_angle_deg = 60.0;
  /// Fidelity test (needs `surface`): the centroid of every changed triangle and the midpoint of
  /// every new edge must lie within this absolute distance of M (length units), so that collapses
  /// cannot cut off thin tips or flatten creases. inf = no test.
  double max_surface_distance_length = std::numeric_limits<double>::infinity();
  const ReferenceSurface* surface = nullptr;
};

/// True when collapsing halfedge h (from(h) moves onto to(h), to(h) stays) is legal.
bool is_collapse_legal(const TriMesh& m, const WorkingMeshProps& props, HalfedgeHandle h,
                       const CollapseOptions& options = {});
/// Collapses from(h) into to(h) when legal. Feature flags of merged edges are OR-ed.
bool collapse(TriMesh& m, const WorkingMeshProps& props, HalfedgeHandle h, const CollapseOptions& options = {});
/// Tries both directions of e (the one that moves the vertex of lower feature kind first, then
/// the other) and collapses the first legal one. Returns the surviving vertex or an invalid handle.
VertexHandle collapse_edge(TriMesh& m, const WorkingMeshProps& props, EdgeHandle e,
                           const CollapseOptions& options = {});

struct SplitOptions {
  /// Fold-over test for the two new triangles of each side against the split triangle (degrees).
  double max_normal_angle_deg = 60.0;
  ProjectionOptions projection;
};

/// Splits e at its midpoint; the new vertex is projected onto M (onto the input feature curve when
/// e is a feature edge: it becomes a curve vertex and both halves stay feature edges). Returns the
/// new vertex, or an invalid handle when the projected point would fold a triangle over.
VertexHandle split(TriMesh& m, const WorkingMeshProps& props, EdgeHandle e, const ReferenceSurface& ref,
                   const SplitOptions& options = {});

enum class FlipCriterion {
  kAlways,    // flip whenever legal
  kValence,   // reduce sum |valence - target| (target 6 interior, 4 boundary; Botsch & Kobbelt)
  kMaxAngle,  // §3.3: a triangle's max inner angle exceeds max_angle_deg and the flip lowers it
  kDelaunay,  // the two angles opposite the edge sum to more than pi (raises the min angle)
};

struct FlipOptions {
  FlipCriterion criterion = FlipCriterion::kValence;
  double max_angle_deg = 179.0;        // Phi_max of §3.3 ("pi - epsilon"), kMaxAngle only
  double max_normal_angle_deg = 60.0;  // fold-over: new triangles vs the old mean normal
  double max_dihedral_deg = 60.0;      // reject if the new pair is creased more than this and more than the old pair
  /// Fidelity test as in CollapseOptions: the new edge's midpoint and the new triangles' centroids
  /// within this absolute distance of M (length units; needs `surface`). inf = no test.
  double max_surface_distance_length = std::numeric_limits<double>::infinity();
  const ReferenceSurface* surface = nullptr;
};

/// True when flipping e is legal (ignores the criterion).
bool is_flip_legal(const TriMesh& m, const WorkingMeshProps& props, EdgeHandle e, const FlipOptions& options = {});
/// True when the criterion asks for a flip of e (ignores legality).
bool flip_wanted(const TriMesh& m, EdgeHandle e, const FlipOptions& options = {});
/// Flips e when legal and wanted.
bool flip(TriMesh& m, const WorkingMeshProps& props, EdgeHandle e, const FlipOptions& options = {});

struct RelaxOptions {
  EdgeMetric metric;                   // weights of the centroid (see relaxation_target)
  double damping = 1.0;                // lambda in p += lambda (I - n n^T)(c - p), in (0, 1]
  double max_normal_angle_deg = 60.0;  // fold-over test for the moved vertex's triangles
  /// Fidelity test: the centroids of the moved vertex's triangles and its edges' midpoints stay
  /// within this absolute distance of M (length units); stops the slow shrinking of thin tips by repeated
  /// smoothing. inf = no test.
  double max_surface_distance_length = std::numeric_limits<double>::infinity();
  /// With a drift account (move_vertex's `unchecked`): moves whose accumulated length since the
  /// vertex's last fidelity test stays below this skip the test (length units; 0 = test every
  /// move). The late relaxation passes move vertices by small fractions of the limit, and the test
  /// costs a dozen BVH queries per move (docs/isotropic.md).
  double fidelity_slack = 0.0;
  ProjectionOptions projection;
};

/// Tangential relaxation target of v (Botsch & Kobbelt 2004): the centroid c of the 1-ring with
/// weights w_j = dist_Eq1(v,j) / |p_v - p_j| (1 for omega = 0; equalises Eq. 1 lengths), moved in
/// the tangent plane: p + lambda (I - n n^T)(c - p). Curve vertices: weighted mean of their two
/// feature neighbours (moves along the curve). Corners and vertices with != 2 feature edges: p.
Vec3d relaxation_target(const TriMesh& m, const WorkingMeshProps& props, VertexHandle v,
                        const RelaxOptions& options = {});
/// Moves v towards `target`, projects it onto M (curve vertices onto the feature curve) and
/// commits position, SurfaceLocation and normal unless a triangle would fold over. Corners never
/// move. Returns true when moved. unchecked (optional): v's moved length since its last fidelity
/// test, read and updated (see RelaxOptions::fidelity_slack).
bool move_vertex(TriMesh& m, const WorkingMeshProps& props, VertexHandle v, const Vec3d& target,
                 const ReferenceSurface& ref, const RelaxOptions& options = {}, double* unchecked = nullptr);
/// relaxation_target + move_vertex.
bool relax_vertex(TriMesh& m, const WorkingMeshProps& props, VertexHandle v, const ReferenceSurface& ref,
                  const RelaxOptions& options = {});

/// Inner angles (radians) of triangle f of m.
std::array<double, 3> triangle_angles(const TriMesh& m, FaceHandle f);

}  // namespace qc

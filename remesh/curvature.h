// Per-vertex principal curvatures and directions of the input mesh M (paper §3.1, refs [10], [35]).
//
// Method: the normal-cycle curvature tensor of Cohen-Steiner & Morvan (2003), the estimator the
// paper cites ([10]): for a neighbourhood B around vertex v,
//     T(v) = 1/|B| * sum_{edges e} beta(e) * |e ∩ B| * ê ê^T
// where beta(e) is the signed dihedral angle at edge e (positive for convex edges) and ê the unit
// edge direction. The eigenvector of the smallest |eigenvalue| (in the tangent plane) is the
// normal; of the two tangent eigenvectors, the one with the larger eigenvalue is the direction of
// MINIMUM curvature (the tensor measures bending across the edge), and the eigenvalues are the
// principal curvatures with their directions swapped.
// Why normal cycle (and not Rusinkiewicz 2004 per-face tensors): it is the estimator of the paper,
// it is convergent for Delaunay-like samplings, needs no per-face least squares (fast: one pass
// over the edges of each neighbourhood), and its neighbourhood radius is an explicit parameter, which
// gives the multi-scale robustness to scan noise of Yang et al. 2006 by just enlarging the radius.
// The neighbourhood B is the Euclidean ball of radius `radius` clipped to the connected surface
// region around v (grown over edges); |e ∩ B| is approximated by the length of e times the
// fraction of its endpoints inside B (exact clipping is not worth it at radius >= 2 edges).
// |B| is the area of the faces inside B (one third per corner inside B).
//
// Shapes: all outputs are per vertex index of M (n = n_vertices). Signs: curvature is positive
// where the surface bends away from its outward normal (a sphere of radius R with outward normals
// has k = +1/R); k_min <= k_max.
#pragma once

#include "core/mesh_types.h"

#include <vector>

namespace qc {

struct CurvatureOptions {
  /// Neighbourhood radius in units of the mean edge length of M (Yang et al. 2006 multi-scale idea:
  /// larger is smoother and more robust to noise, smaller resolves finer detail). 0 disables the
  /// relative rule and uses `radius` below.
  double radius_edge_factor = 3.0;
  /// Weight edges and areas by the smooth kernel (1 − d²/radius²)² of their distance to the
  /// vertex instead of the hard ball (1 inside, 1/2 for edges crossing the sphere).
  bool smooth_kernel = true;
  /// Normals: kernel-weighted average of the face normals in the neighbourhood (robust to scan
  /// noise) instead of the 1-ring area-weighted normal. Faces whose normal deviates from the 1-ring
  /// normal by more than max_normal_angle_deg (across a crease) are left out.
  bool smooth_normals = true;
  double max_normal_angle_deg = 60.0;
  /// Per edge index: 1 = leave this edge out of the tensor (e.g. creases that the cross field
  /// constrains anyway). Empty = use all edges.
  std::vector<char> ignore_edges;
  /// Worker threads for the per-vertex estimates (0 = hardware concurrency; results do not
  /// depend on it).
  int threads = 0;
  /// Absolute radius in model units, used only when radius_edge_factor == 0.
  double radius = 0.0;
};

struct PrincipalFrames {
  std::vector<Vec3d> dir_min;   // unit, tangent: minimum curvature direction
  std::vector<Vec3d> dir_max;   // unit, tangent: normal × dir_min
  std::vector<Vec3d> normal;    // unit outward vertex normal (smoothed, see CurvatureOptions)
  std::vector<double> k_min, k_max;
  double radius = 0.0;          // neighbourhood radius used (model units)
  double mean_edge_length = 0.0;
};

struct CurvatureStats {
  double seconds = 0.0;
  double radius = 0.0;
  double mean_neighbourhood_vertices = 0.0;
};

/// Estimates principal curvatures and directions at every vertex of M. Isolated or degenerate
/// vertices get an arbitrary orthonormal tangent frame and zero curvatures.
PrincipalFrames estimate_curvature(const TriMesh& M, const CurvatureOptions& options = {},
                                   CurvatureStats* stats = nullptr);

}  // namespace qc

// Per-vertex principal curvatures and directions of the input mesh M (paper §3.1, refs [10], [35]).
//
// estimate_curvature(M, options) -> PrincipalFrames, all per vertex index of M.
// Method: the normal-cycle tensor of Cohen-Steiner & Morvan 2003 (the paper's [10]) over a
// neighbourhood B of v,  T(v) = 1/|B| Σ_e β(e) |e ∩ B| ê êᵀ  (β signed dihedral angle, convex
// positive; ê unit edge direction, transported to v's tangent plane). Its tangent eigenvector of
// the larger eigenvalue is the MINIMUM curvature direction (the eigenvalues are the principal
// curvatures with their directions swapped).
// Choices (the paper names only the estimator; docs/field.md has the reasons and the accuracy):
// B is the connected part of the ball of radius `radius` around v (at least the 1-ring), weighted
// by the smooth kernel (1 − d²/ρ²)²; the normal is the kernel-weighted mean of B's face normals
// within max_normal_angle_deg of the 1-ring normal. Where a ball holds more than 300 vertices
// (the mesh much finer there than the radius, e.g. a CAD tessellation's fillets), one of those
// vertices per disk of radius / 3 is estimated and the others copy its tensor into their own
// (1-ring normal) tangent plane. Units: curvatures in 1/length, positive where
// the surface bends away from its outward normal (sphere of radius R: k = +1/R); k_min <= k_max.
#pragma once

#include "core/mesh_types.h"

#include <vector>

namespace qc {

struct CurvatureOptions {
  /// Neighbourhood radius in units of the mean edge length of M (Yang et al. 2006 multi-scale idea:
  /// larger is smoother and more robust to noise, smaller resolves finer detail). 0 disables the
  /// relative rule and uses `radius` below.
  double radius_edge_factor = 3.0;
  /// Normals: faces whose normal deviates from the 1-ring normal by more than this (degrees,
  /// across a crease) are left out of the smoothed normal.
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
  double mean_neighbourhood_vertices = 0.0;  // over all vertices (the copying ones count 0)
  int copied_vertices = 0;  // vertices with heavy balls that copy a nearby sample's estimate
};

/// Estimates principal curvatures and directions at every vertex of M. Isolated or degenerate
/// vertices get an arbitrary orthonormal tangent frame and zero curvatures.
PrincipalFrames estimate_curvature(const TriMesh& M, const CurvatureOptions& options = {},
                                   CurvatureStats* stats = nullptr);

}  // namespace qc

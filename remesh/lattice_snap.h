// Lattice snapping of the working mesh M' (a global alternative to the local alignment of paper
// §3.3 at coarse resolutions; the multiresolution direction of §6 taken with a position field).
//
// position_field(M', field, options) -> per vertex of M' the point o_i of a square lattice of
// spacing h (options.spacing_length, model units) in its tangent plane, oriented by the §3.1
// cross field, smoothed so that neighbouring lattices agree (the extrinsic 4-PoSy energy of
// Jakob et al. 2015, "Instant field-aligned meshes", §4-5: Gauss-Seidel on a hierarchy of
// vertex pairings, coarse to fine, each o_i rounded to the lattice point nearest the vertex).
// Feature curves constrain a lattice line onto the curve, corners a lattice point onto the corner.
//
// snap_to_lattice(M', field, ref, options): computes the position field on M' (much finer than h,
// e.g. edges of h/1.5) and collapses every edge whose two ends round to the same lattice point
// (legality-checked local updates, remesh/local_updates.h), then moves each vertex onto its
// lattice point (projected onto M). The result is a triangle mesh whose vertices are the lattice
// points and whose edges are lattice steps and cell diagonals: triangle pairs of the §3.4
// extraction that are squares of the field, with irregular vertices where the field or the
// lattice is singular instead of wherever local updates left them.
#pragma once

#include "remesh/cross_field.h"
#include "remesh/projection.h"

#include <limits>
#include <vector>

namespace qc {

struct LatticeOptions {
  /// Lattice spacing h (model units, > 0): the target edge length of the cage.
  double spacing_length = 0.0;
  /// Gauss-Seidel sweeps per hierarchy level, and on the two finest levels (the coarse levels
  /// settle the lattice's translations; the fine ones only refine it locally).
  int iterations_per_level = 20;
  int fine_iterations = 10;
  /// The hierarchy stops when a level has fewer vertices than this.
  int coarsest_vertices = 64;
  /// Collapse passes over the edges whose ends share a lattice point.
  int collapse_passes = 6;
  /// Fold-over limit of the collapses and moves (degrees of normal rotation).
  double max_normal_angle_deg = 60.0;
  /// Fidelity limit of the collapses and moves (CollapseOptions::max_surface_distance_length,
  /// model units; inf = none).
  double max_surface_distance_length = std::numeric_limits<double>::infinity();
  /// Every two vertices merged onto one lattice point have normals closer than this (cosine of
  /// the angle, ~100°): the two sides of a part thinner than h share lattice points too, and a
  /// cell on a crease or a tight fold legitimately spans normals 90° apart.
  double min_normal_cos = -0.2;
  /// Threads of the sweeps (0 = all cores); the result is the same for any count.
  int threads = 0;
};

struct LatticeStats {
  int levels = 0;                 // hierarchy levels of the position field
  int vertices_before = 0, vertices_after = 0;
  int collapses = 0;              // edges collapsed onto a shared lattice point
  int shared_left = 0;            // edges whose ends still share a lattice point (illegal collapses)
  int moved = 0;                  // vertices moved onto their lattice point
  double spacing_length = 0.0;    // h used
  double seconds_field = 0.0, seconds_collapse = 0.0;
};

/// The position field on the vertices of M' (a working mesh whose locations refer to field.mesh()),
/// one lattice point per vertex (index = vertex index). Throws UsageError for spacing_length <= 0.
std::vector<Vec3d> position_field(const TriMesh& Mp, const CrossField& field, const LatticeOptions& options,
                                  int* levels = nullptr);

/// Snaps M' onto the lattice of its position field (see the top of this file); M' is
/// garbage-collected. Deterministic.
LatticeStats snap_to_lattice(TriMesh& Mp, const CrossField& field, const ReferenceSurface& ref,
                             const LatticeOptions& options);

}  // namespace qc

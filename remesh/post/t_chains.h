// T-chains before the all-quad split (`remesh --pure-quad`; docs/pure_quad.md "T-chains"). The
// split (pure_quad.h) turns a face with n corners into n quads around a centre of valence n, so a
// T-vertex costs two irregular vertices there: its face's valence-5 centre and itself, of valence
// 3 with a flat corner. A T-vertex and an odd face (a triangle) are parity defects of a quad
// layout and cancel in pairs: the T-vertex's edge sequence (§3.4.2) is continued across the
// convex quads in front of it until it
//   - meets a T-vertex facing it (both get their fourth edge),
//   - reaches the boundary, or
//   - ends on a side of a triangle, which becomes a four-corner face;
// each quad crossed is split in two along the sequence. A chain that ends otherwise (a feature, a
// face of five or more corners, a parallel sequence close by, a loop) or would split more quads
// than the per-chain limit (TChainOptions) is undone. Chains are tried shortest first (each
// measured on the cage as it is, then undone), within a budget of added faces, each kept only
// when, made on the cage the earlier ones left, it still ends at one of the three within the
// limits and folds no face against M. Feature T-vertices are left alone.
// Input: a manifold PolyMesh cage on M; changed in place and garbage-collected (handles change).
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/cage_geometry.h"

namespace qc {

struct TChainOptions {
  CornerOptions corners;
  /// Most quads one chain may split, as a multiple of √F (F = the cage's faces): a chain across
  /// the whole model runs about √F faces. At least min_faces.
  double max_faces_per_sqrt_faces = 0.33;
  int min_faces = 4;
  /// Faces all chains may add together, as a fraction of the cage's faces.
  double max_added_fraction = 0.12;
  /// As TExtendOptions::close_fraction (t_vertices.h): a chain whose exit lies this close to a
  /// vertex of the side it crosses stops there (and is undone unless that vertex is a T-vertex
  /// facing it).
  double close_fraction = 0.25;
};

struct TChainStats {
  int t_vertices_before = 0, t_vertices_after = 0;
  int chains = 0;           // chains kept
  int met = 0;              // ... of which between two T-vertices
  int to_boundary = 0;      // ... to the boundary
  int to_triangle = 0;      // ... into a triangle
  int faces_added = 0;
  int max_faces = 0;        // the per-chain limit used
  double seconds = 0;
};

TChainStats resolve_t_chains(PolyMesh& cage, const SurfaceIndex& M, const TChainOptions& options = {});

}  // namespace qc

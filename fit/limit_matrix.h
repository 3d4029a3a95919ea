// The limit positions of the refined vertices of a cage as a sparse linear map of the cage
// vertices: limit(level K) = A * cage points, for our T-vertex-aware Catmull-Clark scheme
// (subdiv/catmull_clark.h: creases, corners, boundaries, T-vertices) and its limit masks
// (subdiv/limit.h). Both are linear in the positions once the topology and the tags are fixed.
//
// Method: A = Lim * R_K * ... * R_1, sparse products of one matrix per refinement step and one
// for the limit evaluation. Each step R_l is recovered by Curtis-Powell-Reid column compression:
// a child vertex depends only on the parent vertices of the faces around its origin (a face
// child on the face's corners), so parent vertices are coloured such that no such candidate set
// holds two vertices of one colour, and each probe refines the indicator vectors of three colours
// (one per coordinate) with refine_level; every nonzero output is credited to the unique candidate
// of its colour. Cost: about colours / 3 refinements per step, each linear in the output size.
// Lim holds the limit masks of subdiv/limit.cpp (Halstead's smooth mask, crease 2/3, 1/6, 1/6,
// corners fixed); the rows of level-K T-vertices, whose limit subdiv/limit.h takes one step later,
// stay empty (row_defined = 0). Checks: a nonzero output without a candidate of its colour, each
// step against the points refine() computed, and Lim against subdiv/limit.cpp's masks (defined
// rows; evaluated with the T flags cleared, those rows are not compared). On a failure the whole
// chain is compressed at once with candidates two or three face rings around each output's cage
// face (all rows defined) before the function gives up with std::runtime_error.
//
// The T-vertices (and the face splits of subdiv/t_split.h) are the ones refine() finds on this
// cage's positions; the matrix is valid for any positions with that topology.
#pragma once

#include "subdiv/catmull_clark.h"

#include <Eigen/Sparse>

#include <vector>

namespace qc {

struct LimitMatrixOptions {
  int levels = 2;                     // the rows are the vertices of refinement level K (0..6)
  double t_angle_tolerance_deg = 10;  // T-vertex detection (SubdivOptions::t_angle_tolerance_deg)
};

struct LimitMatrix {
  using Sparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  SubdivResult refined;   // levels 0..K of the cage (tags, T-vertices, split faces)
  Sparse A;               // rows: level-K vertices; columns: cage vertices; rows sum to 1
  std::vector<char> row_defined;  // per row: 0 for the empty rows of level-K T-vertices
  Sparse first_step;      // R_1, the level-1 points (not at the limit) of the cage; empty when K = 0
                          // or when the whole chain was compressed at once
  int colours = 0;        // colours of the compression
  int probes = 0;         // refinements run (colours / 3 rounded up, per attempt)
  int rings = 0;          // face rings of the candidate sets that passed the checks
  double max_check_error_rel = 0;  // |A * cage - limit(cage)|_max / max |cage point|
  const SubdivLevel& last_level() const { return refined.levels.back(); }
};

/// Builds A for `cage`. Throws InputError for an invalid cage (as refine()), UsageError for
/// levels outside 0..6, std::runtime_error if the compression cannot be verified.
LimitMatrix build_limit_matrix(const RawMesh& cage, const LimitMatrixOptions& options = {});

/// Rows of A applied to positions: the level-K limit points of `points` (size = cage vertices).
std::vector<Vec3d> apply_limit_matrix(const LimitMatrix::Sparse& A, const std::vector<Vec3d>& points);

}  // namespace qc

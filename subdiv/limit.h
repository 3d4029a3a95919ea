// Limit positions and normals of the vertices of a refined level: our own implementation of the
// Catmark limit masks of Sdc::Scheme<SCHEME_CATMARK> (position: Halstead's smooth mask
// 1/(n(n+5)) faces, 4/(n(n+5)) edges; crease 2/3, 1/6, 1/6; corner identity. Tangents: the
// cos(2πi/n) smooth pair with lambda from the subdominant eigenvalue, Biermann et al.'s crease
// cross-tangent, corner edge differences), applied like Far::PrimvarRefiner::Limit: face weights
// go to the vertex opposite in each incident (quad) face, and normal = normalize(T1 x T2).
//
// T-vertices of the level (paper §5) are evaluated at the limit of their child after one more
// refinement step, where they are ordinary vertices.
#pragma once

#include "subdiv/catmull_clark.h"

#include <vector>

namespace qc {

struct LimitResult {
  std::vector<Vec3d> positions;  // per vertex of the level
  std::vector<Vec3d> normals;    // unit; face-normal fallback where tangents are undefined
  std::vector<Vec3d> tangent1, tangent2;  // unnormalised, as OpenSubdiv returns them (zero if none)
  std::vector<char> tangent_defined;      // 1 where normals come from the limit tangents
};

/// Limit positions/normals at all vertices of `level`.
LimitResult evaluate_limit(const SubdivLevel& level, const SchemeOptions& scheme);

/// The same positions and normals on flat tables (subdiv/level_tables.h), without tangents: the
/// form subdivide() evaluates in. Resizes both vectors to the level's vertex count. `threads`
/// evaluate vertices in parallel (0 = all cores; the result does not depend on it).
void evaluate_limit(const LevelTables& level, const SchemeOptions& scheme, std::vector<Vec3d>& positions,
                    std::vector<Vec3d>& normals, int threads = 1);

/// All one-sided limit normals of vertex v for every choice of the leading edge: at an interior
/// crease or corner vertex the limit normal is discontinuous and OpenSubdiv reports the one of the
/// sector its first incident edge opens; elsewhere this is the single normal. Empty when the
/// tangents are undefined (non-manifold / isolated vertex).
std::vector<Vec3d> limit_normal_candidates(const SubdivLevel& level, int v);

/// Smoothness measure used by the T-vertex tests: the largest angle, in degrees, between the
/// (Newell) normals of two faces sharing an edge whose both endpoints lie within `radius` of
/// `center`. On a refined mesh this "normal jump" shrinks with the level where the limit surface is
/// smooth (G1) and stays large at a kink.
double max_normal_jump_deg(const std::vector<Vec3d>& points, const std::vector<std::vector<int>>& faces,
                           const Vec3d& center, double radius);

}  // namespace qc

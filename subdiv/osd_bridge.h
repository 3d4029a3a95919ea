// OpenSubdiv bridge: our cage and tags -> Far::TopologyDescriptor with explicitly chosen
// Sdc::Options (boundary interpolation, crease method, triangle subdivision, FVAR_LINEAR_ALL),
// uniform refinement with Far::PrimvarRefinerReal<double>, limit positions/tangents with
// PrimvarRefiner::Limit (fullTopologyInLastLevel), and the cross-check of our refinement
// (subdiv/catmull_clark.h, subdiv/limit.h) against it. This is the only file that includes
// OpenSubdiv headers. OpenSubdiv errors (Far error callback) become qc::InputError.
#pragma once

#include "subdiv/catmull_clark.h"

#include <string>
#include <vector>

namespace qc {

/// OpenSubdiv's refinement of a cage, level by level, plus limit data on the last level.
struct OsdRefinement {
  std::vector<std::vector<Vec3d>> points;      // per level 0..levels
  std::vector<std::vector<int>> faces;          // last level's faces
  std::vector<Vec3d> limit_positions, limit_tangent1, limit_tangent2;  // last level
  bool tangents_available = true;  // false where OpenSubdiv's Limit() would overflow (see .cpp)
};

/// Whether osd_refine also evaluates the limit (positions and tangents) on the last level.
enum class OsdLimit { Skip, Evaluate };

/// Refines `cage` `levels` times (0..10) with OpenSubdiv: its tags, with `scheme` overriding
/// boundary / crease method / triangles. Validates indices first (OpenSubdiv does not). Throws
/// InputError for a cage OpenSubdiv rejects, UsageError for levels out of range.
OsdRefinement osd_refine(const RawMesh& cage, const SchemeOptions& scheme, int levels, OsdLimit limit);

struct OsdComparison {
  int levels = 0;
  double bbox_diagonal = 0;
  double max_refined_deviation = 0;     // max |ours - OSD| over refined vertices of all levels / diag
  double max_limit_deviation = 0;       // same for limit positions of the last level / diag
  double max_normal_angle_deg = 0;      // largest angle between limit normals
  int compared_points = 0, compared_limit = 0, compared_normals = 0;
  int skipped_normals = 0;  // valence-2, non-manifold, back-to-back sheets, T-influenced, no tangents,
                            // round-off (docs/subdivision.md)
  int excluded_points = 0;              // T-influenced vertices (their rule differs by design)
  int unmapped = 0;                     // vertices without an OpenSubdiv counterpart (must be 0)
  int worst_level = -1, worst_vertex = -1;
  bool osd_tangents_available = true;   // false: OSD cannot give tangents here, normals not compared
  bool passes(double tolerance = 1e-6, double normal_tolerance_deg = 1e-4) const {
    return unmapped == 0 && max_refined_deviation <= tolerance && max_limit_deviation <= tolerance &&
           max_normal_angle_deg <= normal_tolerance_deg;
  }
};

/// Refines `cage` with our code (options.levels, options.t_vertices...) and with OpenSubdiv (same
/// split cage, tags, scheme) and compares every refined vertex, the limit positions and the limit
/// normals. Vertices are matched through the refinement hierarchy (child of vertex / face / edge),
/// not by index. With T-vertices only the T-free region is compared: vertices whose refinement
/// stencil reaches a T-vertex or a face holding one are counted in excluded_points.
OsdComparison compare_with_opensubdiv(const RawMesh& cage, const SubdivOptions& options);

}  // namespace qc

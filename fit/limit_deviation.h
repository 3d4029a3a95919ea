// Deviation of a cage's limit surface from a reference triangle mesh M: the level-K limit mesh of
// our T-vertex-aware Catmull-Clark scheme (subdiv/catmull_clark.h, limit positions of the level-K
// vertices, its polygons fanned into triangles) measured exactly as `quadcage stats --ref`
// measures a mesh (core/metrics.h compare_to_reference: area-proportional stratified samples on
// both surfaces plus the vertices, exact closest points through core/surface_index.h). Distances
// are in % of M's bounding-box diagonal; Hausdorff and RMS are two-sided (the larger side), and
// the location of the maximum is reported with the side it lies on.
#pragma once

#include "core/metrics.h"
#include "core/raw_mesh.h"
#include "core/surface_index.h"
#include "subdiv/surface_mesh.h"

#include <cstdint>
#include <vector>

namespace qc {

struct LimitDeviationOptions {
  int levels = 2;                     // refinement level whose vertices are moved to the limit (0..6)
  double t_angle_tolerance_deg = 10;  // T-vertex detection (SubdivOptions::t_angle_tolerance_deg)
  long samples = 200000;              // area-proportional samples per surface (QualityOptions::samples)
  std::uint64_t seed = 1;             // sampling seed (QualityOptions::seed)
  int threads = 0;                    // distance query threads, 0 = all (results do not depend on it)
};

/// Which surface the farthest point lies on.
enum class DeviationSide { Limit, Reference };

struct LimitDeviation {
  double hausdorff_pct = QualityReport::kNaN;  // max of the two one-sided maxima
  double rms_pct = QualityReport::kNaN;        // max of the two one-sided RMS
  double hausdorff_to_ref_pct = QualityReport::kNaN, hausdorff_from_ref_pct = QualityReport::kNaN;
  double rms_to_ref_pct = QualityReport::kNaN, rms_from_ref_pct = QualityReport::kNaN;
  Vec3d max_at{QualityReport::kNaN, QualityReport::kNaN, QualityReport::kNaN};  // where the Hausdorff maximum lies
  DeviationSide max_side = DeviationSide::Limit;
  double flipped_pct = QualityReport::kNaN;    // limit faces oriented against M (metrics.h), % of faces
  long limit_vertices = 0, limit_faces = 0;
  int levels = 0;
};

/// The level-K limit surface of `cage` (points at the limit, unit limit normals).
SurfaceMesh limit_surface(const RawMesh& cage, int levels, double t_angle_tolerance_deg = 10);

/// Two-sided deviation of the limit surface of `cage` from the reference. Throws as subdivide().
LimitDeviation limit_deviation(const RawMesh& cage, const SurfaceIndex& reference,
                               const LimitDeviationOptions& options = {});
/// The same for an already evaluated limit surface.
LimitDeviation surface_deviation(const SurfaceMesh& limit, const SurfaceIndex& reference,
                                 const LimitDeviationOptions& options = {});

/// Unsigned distance of every point to M, in % of M's bounding-box diagonal (for colouring).
std::vector<double> point_distances_pct(const std::vector<Vec3d>& points, const SurfaceIndex& reference);

}  // namespace qc

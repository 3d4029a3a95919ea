#include "fit/limit_deviation.h"

#include "subdiv/catmull_clark.h"

#include <cmath>

namespace qc {

SurfaceMesh limit_surface(const RawMesh& cage, int levels, double t_angle_tolerance_deg) {
  SubdivOptions o;
  o.levels = levels;
  o.limit = true;
  o.t_angle_tolerance_deg = t_angle_tolerance_deg;
  return subdivide(cage, o);
}

LimitDeviation surface_deviation(const SurfaceMesh& limit, const SurfaceIndex& reference,
                                 const LimitDeviationOptions& options) {
  RawMesh m;
  m.points = limit.points;
  m.faces = limit.faces;
  QualityOptions q;
  q.samples = options.samples;
  q.seed = options.seed;
  q.threads = options.threads;
  QualityReport r;
  compare_to_reference(m, reference, &r, q);
  LimitDeviation d;
  d.hausdorff_pct = r.hausdorff_pct;
  d.rms_pct = r.rms_pct;
  d.hausdorff_to_ref_pct = r.hausdorff_to_ref_pct;
  d.hausdorff_from_ref_pct = r.hausdorff_from_ref_pct;
  d.rms_to_ref_pct = r.rms_to_ref_pct;
  d.rms_from_ref_pct = r.rms_from_ref_pct;
  const bool from_ref = r.hausdorff_from_ref_pct > r.hausdorff_to_ref_pct;
  d.max_side = from_ref ? DeviationSide::Reference : DeviationSide::Limit;
  d.max_at = from_ref ? r.hausdorff_from_ref_at : r.hausdorff_to_ref_at;
  d.flipped_pct = r.flipped_pct;
  d.limit_vertices = static_cast<long>(limit.points.size());
  d.limit_faces = static_cast<long>(limit.faces.size());
  d.levels = options.levels;
  return d;
}

LimitDeviation limit_deviation(const RawMesh& cage, const SurfaceIndex& reference,
                               const LimitDeviationOptions& options) {
  return surface_deviation(limit_surface(cage, options.levels, options.t_angle_tolerance_deg), reference, options);
}

std::vector<double> point_distances_pct(const std::vector<Vec3d>& points, const SurfaceIndex& reference) {
  const double diag = (reference.bbox_max() - reference.bbox_min()).norm();
  const double scale = diag > 0 ? 100.0 / diag : std::nan("");
  std::vector<double> out(points.size());
  FaceHandle hint;
  for (size_t i = 0; i < points.size(); ++i) {
    const ClosestPoint c = reference.closest_from(points[i], hint);
    hint = c.location.face;
    out[i] = c.distance * scale;
  }
  return out;
}

}  // namespace qc

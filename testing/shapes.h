// Analytic test shapes with irregular, well-shaped triangulations and exact differential geometry.
//
// Sampling: seeded std::mt19937_64 with our own uniform/normal transforms (portable across
// standard libraries), dart throwing with a minimum 3D distance (Poisson-disk-like, so triangles are
// well shaped), Delaunay triangulation (never grid-aligned):
//  - torus, cylinder, surface of revolution: Bowyer-Watson Delaunay in a conformal parameter
//    domain (angle around the axis × conformal profile coordinate, e.g. dw = r dv / (R + r cos v)
//    on the torus; arc length on the cylinder), so parameter-domain Delaunay triangles are
//    isotropic in 3D, made periodic by copying points within a margin across the seams and
//    keeping the triangles whose centroid lies in the fundamental domain; boundary loops (open
//    surfaces) carry jittered points on the boundary lines and interior points keep a clearance, so
//    every boundary segment is a Delaunay (Gabriel) edge;
//  - ellipsoid: 3D convex hull of points on the unit sphere (= Delaunay on the sphere) mapped to the
//    ellipsoid (an affine map keeps the hull);
//  - box: per face a rectangle Delaunay triangulation sharing the jittered edge points.
// `samples` is the target vertex count (the dart thrower may stop a few percent short).
// Per vertex analytic normal (outward), principal curvatures k_min <= k_max (positive where the
// surface bends away from the normal: sphere of radius R -> +1/R) and unit directions, with
// dir_max = normal × dir_min. With normal_noise > 0 each vertex is moved along its normal by a
// Gaussian of that standard deviation (fraction of the bounding-box diagonal); the analytic values
// stay those of the clean surface.
#pragma once

#include "core/mesh_types.h"

#include <cstdint>
#include <random>
#include <vector>

namespace qc {

struct AnalyticShape {
  TriMesh mesh;
  std::vector<Vec3d> dir_min, dir_max, normal;  // per vertex index
  std::vector<double> k_min, k_max;
};

struct ShapeOptions {
  int samples = 2000;           // target number of vertices
  std::uint64_t seed = 1;
  double normal_noise = 0.0;    // std. deviation of the normal displacement, fraction of bbox diagonal
};

/// Torus around the z axis: big radius R, tube radius r (R > r > 0). Closed, genus 1 (χ = 0).
/// dir_min is along the big circle (k = cos v / (R + r cos v)), dir_max along the tube circle
/// (k = 1/r); no umbilics.
AnalyticShape make_torus(double R, double r, const ShapeOptions& options = {});
/// Ellipsoid x²/a² + y²/b² + z²/c² = 1, closed (χ = 2). Has 4 umbilics when a, b, c differ.
AnalyticShape make_ellipsoid(double a, double b, double c, const ShapeOptions& options = {});
/// Open cylinder around the z axis, z in [0, height], two boundary loops. dir_min = axis (k = 0),
/// dir_max = circle (k = 1/radius).
AnalyticShape make_cylinder(double radius, double height, const ShapeOptions& options = {});
/// Open surface of revolution around z: radius r(z) = 1 + 0.3 sin(z), z in [0, 2π], two boundary
/// loops. dir_min = meridian (k = −r''/(1+r'²)^1.5), dir_max = parallel (k = 1/(r·sqrt(1+r'²))).
AnalyticShape make_revolution_surface(const ShapeOptions& options = {});

/// Closed box [−hx, hx] × [−hy, hy] × [−hz, hz] (half extents). radius = 0: sharp edges (12 feature
/// curves at 90°, 8 corners); 0 < radius < min half extent: the box's points are mapped onto the
/// rounded box (Minkowski sum of the inner box of half extents h − radius and a ball of that
/// radius), so edges become quarter cylinders and corners eighth spheres.
TriMesh make_rounded_box(double hx, double hy, double hz, double radius, const ShapeOptions& options = {});

/// Portable random numbers (identical on every platform for a seed): uniform in [0,1) from the top
/// 53 bits of mt19937_64, standard normal by Box-Muller.
class ShapeRng {
 public:
  explicit ShapeRng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal();

 private:
  std::mt19937_64 gen_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace qc

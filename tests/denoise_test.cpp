// Tests for the Taubin denoising of noisy inputs (remesh/denoise.h) on generated shapes.
#include "remesh/denoise.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace qc;

namespace {

/// Mean distance of M's vertices to the torus (R, r) around the z axis.
double mean_torus_distance(const TriMesh& M, double R, double r) {
  double sum = 0;
  for (auto v : M.vertices()) {
    const Vec3d p = M.point(v);
    sum += std::abs(std::hypot(std::hypot(p[0], p[1]) - R, p[2]) - r);
  }
  return sum / static_cast<double>(M.n_vertices());
}

}  // namespace

TEST(Denoise, StepsFollowTheInputsEdgeAgainstTheTarget) {
  EXPECT_EQ(taubin_steps(1.0, 1.0), 3);
  EXPECT_EQ(taubin_steps(0.2, 1.0), 3);   // a dense input: the full count
  EXPECT_EQ(taubin_steps(1.0, 0.8), 1);   // floor(3 * 0.64): coarser than the output
  EXPECT_EQ(taubin_steps(2.0, 1.0), 0);   // much coarser: its "noise" is the output's scale
  DenoiseOptions off;
  off.max_steps = 0;
  EXPECT_EQ(taubin_steps(0.2, 1.0, off), 0);
  EXPECT_EQ(taubin_steps(0.0, 1.0), 0);
}

TEST(Denoise, TaubinStepsRemoveNoiseWithoutShrinking) {
  ShapeOptions so;
  so.samples = 8000;
  const TriMesh clean = make_torus(1.0, 0.35, so).mesh;
  so.normal_noise = 0.002;
  const TriMesh noisy = make_torus(1.0, 0.35, so).mesh;
  const double before = mean_torus_distance(noisy, 1.0, 0.35);
  const TriMesh out = denoised(noisy, 3);
  ASSERT_EQ(out.n_vertices(), noisy.n_vertices());
  ASSERT_EQ(out.n_faces(), noisy.n_faces());
  const double after = mean_torus_distance(out, 1.0, 0.35);
  EXPECT_LT(after, 0.6 * before);  // about half
  // The clean torus stays where it is: Taubin's μ step undoes the λ step's shrinking.
  EXPECT_LT(mean_torus_distance(denoised(clean, 3), 1.0, 0.35), 0.1 * before);
  EXPECT_EQ(mean_torus_distance(denoised(noisy, 0), 1.0, 0.35), before);
}

TEST(Denoise, BoundaryVerticesStay) {
  ShapeOptions so;
  so.samples = 2000;
  so.normal_noise = 0.002;
  const TriMesh noisy = make_cylinder(1.0, 2.0, so).mesh;
  const TriMesh out = denoised(noisy, 3);
  int boundary = 0, moved = 0;
  for (auto v : noisy.vertices()) {
    if (noisy.is_boundary(v)) {
      ++boundary;
      EXPECT_EQ(out.point(v), noisy.point(v));
    } else if (!(out.point(v) == noisy.point(v))) {
      ++moved;
    }
  }
  EXPECT_GT(boundary, 0);
  EXPECT_GT(moved, 0);
}

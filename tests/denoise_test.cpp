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

namespace {

/// A closed cylinder (radius 1, height 4, 64 sides) as CAD exports tessellate it: each cap a
/// dense disc of five rings, the side one row of triangles 4 long.
TriMesh cad_cylinder() {
  TriMesh m;
  constexpr int kSides = 64, kRings = 5;
  std::vector<VertexHandle> ring[2][kRings];
  VertexHandle centre[2];
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap == 0 ? 0.0 : 4.0;
    centre[cap] = m.add_vertex(Vec3d(0, 0, z));
    for (int r = 0; r < kRings; ++r)
      for (int i = 0; i < kSides; ++i) {
        const double a = 2 * M_PI * i / kSides, rad = 1.0 - 0.2 * r;
        ring[cap][r].push_back(m.add_vertex(Vec3d(rad * std::cos(a), rad * std::sin(a), z)));
      }
  }
  auto face = [&](VertexHandle a, VertexHandle b, VertexHandle c, bool flip) {
    if (flip) m.add_face(a, c, b);
    else m.add_face(a, b, c);
  };
  for (int cap = 0; cap < 2; ++cap) {
    const bool flip = cap == 0;  // the bottom cap faces -z
    for (int i = 0; i < kSides; ++i) {
      const int j = (i + 1) % kSides;
      for (int r = 0; r + 1 < kRings; ++r) {
        face(ring[cap][r][i], ring[cap][r][j], ring[cap][r + 1][j], flip);
        face(ring[cap][r][i], ring[cap][r + 1][j], ring[cap][r + 1][i], flip);
      }
      face(centre[cap], ring[cap][kRings - 1][i], ring[cap][kRings - 1][j], flip);
    }
  }
  for (int i = 0; i < kSides; ++i) {
    const int j = (i + 1) % kSides;
    m.add_face(ring[0][0][i], ring[0][0][j], ring[1][0][j]);
    m.add_face(ring[0][0][i], ring[1][0][j], ring[1][0][i]);
  }
  return m;
}

/// Largest move of a vertex along the cylinder's axis.
double largest_axial_move(const TriMesh& before, const TriMesh& after) {
  double worst = 0;
  for (auto v : before.vertices()) worst = std::max(worst, std::abs(after.point(v)[2] - before.point(v)[2]));
  return worst;
}

}  // namespace

TEST(Denoise, LongTessellationEdgesDoNotPullVerticesAlongThePart) {
  const TriMesh m = cad_cylinder();
  ASSERT_EQ(m.n_faces(), 2u * (64 * 2 * 4 + 64) + 2 * 64);
  // Every neighbour counted: the side's 4-long edges drag the caps' rims along the axis.
  DenoiseOptions all;
  all.neighbour_radius_rel_median_edge = 0;
  EXPECT_GT(largest_axial_move(m, denoised(m, 3, all)), 0.3);
  // Neighbours within four median edges (0.2 here) only: the rims stay in their caps' planes.
  EXPECT_LT(largest_axial_move(m, denoised(m, 3)), 1e-12);
}

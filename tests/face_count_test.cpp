// Tests for remesh/post/face_count: face-count control on planar grids, alone and through the
// post-processing phases.
#include "remesh/post/face_count.h"
#include "remesh/post/postprocess.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using qc::test::CageBuilder;
using qc::test::count_faces_with;
using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

PolyMesh grid(int n, double h) {
  CageBuilder b;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) b.face({{i * h, j * h}, {(i + 1) * h, j * h}, {(i + 1) * h, (j + 1) * h}, {i * h, (j + 1) * h}});
  return b.mesh;
}

TEST(AdjustFaceCount, InsertsSequencesUpToTheTarget) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 120, {});
  EXPECT_EQ(st.faces_before, 100);
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 120, 1);
  EXPECT_EQ(st.sequences_inserted, 2);  // two full columns of 10 splits each
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);
}

TEST(AdjustFaceCount, RemovesChainsDownToTheTarget) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 80, {});
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 80, 1);
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);  // boundary-to-boundary chains: all quads
  // Area is preserved.
  double area = 0;
  for (auto f : cage.faces()) {
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 100.0, 1e-9);
}

TEST(AdjustFaceCount, SkipBeyondLeavesAFarCountAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  qc::AdjustOptions o;
  o.skip_beyond = 0.1;
  // 100 faces for 80: 25% off, beyond 10% -> untouched.
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats far = qc::adjust_face_count(cage, index, 80, o);
  EXPECT_TRUE(far.skipped);
  EXPECT_FALSE(far.within_tolerance);
  EXPECT_EQ(far.faces_after, 100);
  EXPECT_EQ(cage.n_faces(), 100u);
  // 100 faces for 92: 8.7% off, within 10% -> adjusted as without the option.
  PolyMesh near_cage = grid(10, 1.0);
  const qc::AdjustStats near = qc::adjust_face_count(near_cage, index, 92, o);
  EXPECT_FALSE(near.skipped);
  EXPECT_TRUE(near.within_tolerance);
  EXPECT_NEAR(near.faces_after, 92, 5);
  EXPECT_LT(near.faces_after, 100);
  o.skip_beyond = -1;
  EXPECT_THROW(qc::adjust_face_count(cage, index, 80, o), qc::UsageError);
}

TEST(AdjustFaceCount, IsotropicRatio) {
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 8000, 6000), 7500);
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 1000, 100000), 80000);  // clamped to 8x
  EXPECT_THROW(qc::isotropic_vertices_for_target(0, 10, 10), qc::UsageError);
}

TEST(Postprocess, TargetFacesWithinFivePercent) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (int target : {90, 115, 130}) {
    PolyMesh cage = grid(10, 1.0);
    qc::PostprocessOptions o;
    o.target_faces = target;
    qc::postprocess_structure(cage, index, o);
    const qc::SmoothingStats st = qc::postprocess_smoothing(cage, index, o);
    EXPECT_LE(std::abs(st.faces_after - target), 0.05 * target) << target;
    EXPECT_GE(st.quads_after, st.faces_after * 0.9) << target;
  }
}

}  // namespace

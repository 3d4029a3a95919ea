// Feature detection: the triangle-scale dihedral test and the test at the output's scale.
#include "remesh/features.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using qc::FeatureOptions;

double mean_edge_length(const qc::TriMesh& m) {
  double s = 0;
  for (auto e : m.edges()) s += m.calc_edge_length(e);
  return s / double(m.n_edges());
}

// Edges of the box [-hx,hx]x[-hy,hy]x[-hz,hz] lie where two coordinates are at their extent.
bool on_box_crease(const qc::TriMesh& m, qc::EdgeHandle e, const qc::Vec3d& h, double tol) {
  const auto he = m.halfedge_handle(e, 0);
  const qc::Vec3d p = 0.5 * (m.point(m.from_vertex_handle(he)) + m.point(m.to_vertex_handle(he)));
  int at = 0;
  for (int k = 0; k < 3; ++k) at += std::abs(std::abs(p[k]) - h[k]) < tol ? 1 : 0;
  return at >= 2;
}

TEST(Features, SmoothTorusHasNone) {
  const auto s = qc::make_torus(1.0, 0.4, {6000, 1, 0.0});
  const auto f = qc::detect_features(s.mesh);
  EXPECT_EQ(f.num_feature_edges, 0);
  EXPECT_EQ(f.num_corners, 0);
}

// Normal noise of 0.2% of the diagonal (about 0.2 mean edge lengths) turns hundreds of dihedrals
// past 35°; at the scale of a target edge of 3 input edges none of them persists.
TEST(Features, NoisyTorusHasNoneAtScale) {
  const auto s = qc::make_torus(1.0, 0.4, {6000, 7, 0.002});
  const auto bare = qc::detect_features(s.mesh);
  EXPECT_GT(bare.num_feature_edges, 100);
  FeatureOptions o;
  o.scale_length = 3.0 * mean_edge_length(s.mesh);
  const auto f = qc::detect_features(s.mesh, o);
  EXPECT_LE(f.num_feature_edges, 2);
  EXPECT_LE(f.num_corners, 2);
  EXPECT_EQ(f.num_rejected_at_scale, bare.num_feature_edges - f.num_feature_edges);
}

// A box keeps its 12 creases and 8 corners at scale, clean and with noise (the noise moves the
// crease vertices too, so "on a crease" is judged with a tolerance of 4 σ). Noise adds about 40
// dihedrals past 35° off the creases and 70 corners; at scale a few remain, which the reference
// surface's short-chain filter removes.
TEST(Features, BoxKeepsItsCreasesAtScale) {
  const qc::Vec3d h(1.0, 0.7, 0.5);
  int clean_creases = 0;
  for (double noise : {0.0, 0.002}) {
    SCOPED_TRACE(noise);
    const auto m = qc::make_rounded_box(h[0], h[1], h[2], 0.0, {3000, 3, noise});
    const double edge = mean_edge_length(m);
    const auto bare = qc::detect_features(m);
    FeatureOptions o;
    o.scale_length = 3.0 * edge;
    const auto f = qc::detect_features(m, o);
    int kept = 0, off_crease = 0, bare_off = 0;
    for (auto e : m.edges()) {
      const bool crease = on_box_crease(m, e, h, 0.05 * edge + 4 * noise * 2 * h.norm());
      if (f.is_feature(e)) (crease ? kept : off_crease) += 1;
      if (bare.is_feature(e) && !crease) ++bare_off;
    }
    if (noise == 0.0) {
      clean_creases = kept;
      EXPECT_GT(kept, 300);
      EXPECT_EQ(f.num_feature_edges, bare.num_feature_edges);
      EXPECT_EQ(off_crease, 0);
      EXPECT_EQ(f.num_corners, 8);
    } else {
      EXPECT_GE(kept, clean_creases * 98 / 100);  // the creases survive the test at scale
      EXPECT_GT(bare_off, 20);
      EXPECT_LE(off_crease, bare_off / 5);        // the noise away from them does not
      EXPECT_LE(f.num_corners, 20);
      EXPECT_GT(bare.num_corners, 50);
    }
  }
}

// The test at scale is a filter of the triangle-scale test: it never adds an edge.
TEST(Features, ScaleTestOnlyRemovesEdges) {
  const auto s = qc::make_torus(1.0, 0.2, {1500, 3, 0.003});
  const auto bare = qc::detect_features(s.mesh);
  FeatureOptions o;
  o.scale_length = 0.3;
  const auto f = qc::detect_features(s.mesh, o);
  for (auto e : s.mesh.edges()) {
    if (f.is_feature(e)) {
      EXPECT_TRUE(bare.is_feature(e));
    }
  }
  EXPECT_LE(f.num_feature_edges, bare.num_feature_edges);
}

}  // namespace

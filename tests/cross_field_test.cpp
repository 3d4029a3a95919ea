// Tests of the smoothed 4-symmetric cross field and its §3.1 evaluator (remesh/cross_field.h) on
// generated irregular shapes with analytic principal directions (testing/shapes.h).
#include "remesh/cross_field.h"
#include "core/errors.h"
#include "testing/shapes.h"

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace {

using qc::AnalyticShape;
using qc::CrossField;
using qc::Frame;
using qc::Vec3d;

/// Angle (degrees, in [0, 45]) between the crosses spanned by a and b around normal n (mod 90°).
double cross_angle_deg(const Vec3d& a, const Vec3d& b, const Vec3d& n) {
  Vec3d e1 = b - OpenMesh::dot(b, n) * n;
  e1.normalize();
  Vec3d e2 = OpenMesh::cross(n, e1);
  double ang = std::atan2(OpenMesh::dot(a, e2), OpenMesh::dot(a, e1));
  double q = std::remainder(ang, M_PI / 2);  // (−45°, 45°]
  return std::abs(q) * 180 / M_PI;
}

struct FieldError {
  double mean = 0, max = 0;
};
FieldError field_error(const CrossField& cf, const AnalyticShape& s, const std::vector<char>* mask = nullptr) {
  FieldError e;
  int n = 0;
  for (auto v : s.mesh.vertices()) {
    if (mask && !(*mask)[v.idx()]) continue;
    double a = cross_angle_deg(cf.vertex_frame(v).x, s.dir_min[v.idx()], s.normal[v.idx()]);
    e.mean += a;
    e.max = std::max(e.max, a);
    ++n;
  }
  e.mean /= std::max(1, n);
  return e;
}

int euler(const qc::TriMesh& m) {
  return int(m.n_vertices()) - int(m.n_edges()) + int(m.n_faces());
}

TEST(CrossField, TorusMatchesPrincipalDirectionsWithoutSingularities) {
  auto s = qc::make_torus(3.0, 1.0, {4000, 1, 0.0});
  auto features = qc::detect_features(s.mesh);
  EXPECT_EQ(features.num_feature_edges, 0);
  qc::CrossFieldStats st;
  CrossField cf = qc::compute_cross_field(s.mesh, features, {}, &st);
  FieldError e = field_error(cf, s);
  std::printf("torus: mean %.3f max %.3f deg, singularities %d, curvature %.3fs smoothing %.3fs\n", e.mean,
              e.max, st.singularities, st.seconds_curvature, st.seconds_smoothing);
  EXPECT_LT(e.mean, 1.5);
  EXPECT_EQ(st.singularities, 0);
  EXPECT_EQ(cf.singularities().size(), 0u);
  EXPECT_EQ(st.index_sum, 0);
  // Frames are orthonormal, x tangent.
  for (auto v : s.mesh.vertices()) {
    const Frame& F = cf.vertex_frame(v);
    EXPECT_NEAR(F.x.norm(), 1, 1e-9);
    EXPECT_NEAR(F.n.norm(), 1, 1e-9);
    EXPECT_NEAR(OpenMesh::dot(F.x, F.n), 0, 1e-9);
    EXPECT_NEAR((F.y - OpenMesh::cross(F.n, F.x)).norm(), 0, 1e-9);
  }
  // x is the representative closest to the minimum-curvature direction: within 45°.
  int near_min = 0;
  for (auto v : s.mesh.vertices())
    near_min += std::abs(OpenMesh::dot(cf.vertex_frame(v).x, s.dir_min[v.idx()])) > std::cos(M_PI / 4) ? 1 : 0;
  EXPECT_EQ(near_min, int(s.mesh.n_vertices()));
}

TEST(CrossField, NoisyTorusStaysWithinFourDegrees) {
  auto s = qc::make_torus(3.0, 1.0, {4000, 1, 0.002});
  qc::CrossFieldStats st;
  CrossField cf = qc::compute_cross_field(s.mesh, qc::detect_features(s.mesh), {}, &st);
  FieldError e = field_error(cf, s);
  std::printf("noisy torus: mean %.3f max %.3f deg, singularities %d\n", e.mean, e.max, st.singularities);
  EXPECT_LT(e.mean, 4.0);
  EXPECT_EQ(st.index_sum, 0);
}

TEST(CrossField, CylinderWithBoundaryConstraints) {
  auto s = qc::make_cylinder(1.0, 3.0, {2500, 2, 0.0});
  auto features = qc::detect_features(s.mesh);
  EXPECT_GT(features.num_boundary_edges, 0);
  qc::CrossFieldStats st;
  CrossField cf = qc::compute_cross_field(s.mesh, features, {}, &st);
  FieldError e = field_error(cf, s);
  std::printf("cylinder: mean %.3f max %.3f deg, singularities %d, constrained %d\n", e.mean, e.max,
              st.singularities, st.constrained_vertices);
  EXPECT_LT(e.mean, 1.5);
  EXPECT_EQ(st.singularities, 0);
  EXPECT_EQ(st.constrained_vertices, features.num_boundary_edges);  // loops: one vertex per edge
  // Boundary vertices are exactly aligned with the boundary circle (hard constraint).
  for (auto v : s.mesh.vertices()) {
    if (!s.mesh.is_boundary(v)) continue;
    Vec3d p = s.mesh.point(v);
    Vec3d tangent(-p[1], p[0], 0);
    EXPECT_LT(cross_angle_deg(cf.vertex_frame(v).x, tangent.normalized(), s.normal[v.idx()]), 3.0);
  }
}

TEST(CrossField, EllipsoidIndexSumIsFourChiAndFieldFollowsPrincipalDirections) {
  auto s = qc::make_ellipsoid(2.0, 1.4, 1.0, {3000, 4, 0.0});
  ASSERT_EQ(euler(s.mesh), 2);
  qc::CrossFieldStats st;
  CrossField cf = qc::compute_cross_field(s.mesh, qc::detect_features(s.mesh), {}, &st);
  EXPECT_EQ(st.index_sum, 8);
  EXPECT_EQ(cf.index_sum(), 8);
  EXPECT_GE(st.singularities, 2);
  // Away from the umbilics (anisotropy above 30% of its median) the field follows the principal
  // directions.
  std::vector<double> an(s.mesh.n_vertices());
  for (size_t i = 0; i < an.size(); ++i) an[i] = s.k_max[i] - s.k_min[i];
  std::vector<double> sorted = an;
  std::sort(sorted.begin(), sorted.end());
  const double med = sorted[sorted.size() / 2];
  std::vector<char> mask(an.size());
  for (size_t i = 0; i < an.size(); ++i) mask[i] = an[i] > 0.3 * med;
  FieldError e = field_error(cf, s, &mask);
  std::printf("ellipsoid: mean %.3f deg (anisotropic part), singularities %d, index sum %d\n", e.mean,
              st.singularities, st.index_sum);
  EXPECT_LT(e.mean, 2.0);
  for (const auto& sg : cf.singularities()) EXPECT_NE(sg.index, 0);
}

TEST(CrossField, WeakAnisotropyExponentKeepsTheFieldOnThePrincipalDirectionsNearUmbilics) {
  // §3.1: the smoothing must not pull the field off principal directions that the estimator
  // still resolves. The pipeline's test ellipsoid (tests/pipeline_test.cpp) has 4 umbilics at
  // (±a·sqrt((a²−b²)/(a²−c²)), 0, ±c·sqrt((b²−c²)/(a²−c²))); near them the anisotropy weight
  // vanishes linearly (exponent 1, the default) or as a^0.3 (CrossFieldOptions::weak_anisotropy_exponent,
  // as remesh() uses it without post-processing).
  const double a = 1.6, b = 1.0, c = 0.7;
  qc::ShapeOptions so;
  so.samples = 3000;
  so.seed = 6;
  auto s = qc::make_ellipsoid(a, b, c, so);
  const double ux = a * std::sqrt((a * a - b * b) / (a * a - c * c)), uz = c * std::sqrt((b * b - c * c) / (a * a - c * c));
  std::vector<char> near(s.mesh.n_vertices()), far(s.mesh.n_vertices());
  for (auto v : s.mesh.vertices()) {
    const Vec3d p = s.mesh.point(v);
    double d = 1e9;
    for (int sx : {-1, 1})
      for (int sz : {-1, 1}) d = std::min(d, (p - Vec3d(sx * ux, 0, sz * uz)).norm());
    near[v.idx()] = d < 0.5;
    far[v.idx()] = d > 1.0;
  }
  const auto features = qc::detect_features(s.mesh);
  qc::CrossFieldOptions weak;
  weak.weak_anisotropy_exponent = 0.3;
  qc::CrossFieldStats st_new, st_old;
  const CrossField cf_new = qc::compute_cross_field(s.mesh, features, weak, &st_new);
  const CrossField cf_old = qc::compute_cross_field(s.mesh, features, {}, &st_old);
  const FieldError near_new = field_error(cf_new, s, &near), near_old = field_error(cf_old, s, &near);
  const FieldError far_new = field_error(cf_new, s, &far), far_old = field_error(cf_old, s, &far);
  std::printf("ellipsoid within 0.5 of an umbilic: %.2f deg (exponent 1: %.2f), beyond 1.0: %.3f (%.3f), "
              "singularities %d (%d)\n", near_new.mean, near_old.mean, far_new.mean, far_old.mean,
              st_new.singularities, st_old.singularities);
  EXPECT_LT(near_new.mean, 3.2);                  // 2.88° on this mesh
  EXPECT_GT(near_old.mean, near_new.mean + 0.5);  // 3.74° with exponent 1
  EXPECT_LT(far_new.mean, 0.15);                  // 0.080° (0.088° with exponent 1)
  EXPECT_EQ(st_new.index_sum, 8);
  EXPECT_LE(st_new.singularities, 8);             // 8 (exponent 1: 10)
}

TEST(CrossField, SharpBoxFollowsFeatureEdgesAndIndexSumIsEight) {
  auto m = qc::make_rounded_box(1.0, 0.7, 0.5, 0.0, {3000, 3, 0.0});
  auto features = qc::detect_features(m);
  EXPECT_EQ(features.num_corners, 8);
  qc::CrossFieldStats st;
  CrossField cf = qc::compute_cross_field(m, features, {}, &st);
  EXPECT_EQ(st.index_sum, 8);
  EXPECT_GT(st.constrained_vertices, 0);
  // On flat faces the cross is axis-aligned (follows the box edges) everywhere.
  double worst = 0;
  for (auto v : m.vertices()) {
    if (features.vertex[v.idx()] != qc::kNotFeature) continue;
    const Frame& F = cf.vertex_frame(v);
    // angle of x to the nearest coordinate axis in the face plane
    double best = 90;
    for (int a = 0; a < 3; ++a) {
      Vec3d ax(a == 0, a == 1, a == 2);
      if (std::abs(OpenMesh::dot(ax, F.n)) > 0.5) continue;
      best = std::min(best, cross_angle_deg(F.x, ax, F.n));
    }
    worst = std::max(worst, best);
  }
  std::printf("box: worst axis deviation %.4f deg, singularities %d\n", worst, st.singularities);
  EXPECT_LT(worst, 1.0);
}

TEST(CrossField, FrameAtIsInvariantUnderCornerPermutationsAndContinuous) {
  auto s = qc::make_torus(3.0, 1.0, {1500, 8, 0.0});
  std::vector<Frame> frames(s.mesh.n_vertices()), permuted(frames.size());
  qc::ShapeRng rng(3);
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i] = {s.dir_min[i], s.dir_max[i], s.normal[i]};
    int k = static_cast<int>(rng.uniform() * 4);  // replace x by one of x, y, −x, −y
    Vec3d x = k == 0 ? s.dir_min[i] : k == 1 ? s.dir_max[i] : k == 2 ? -s.dir_min[i] : -s.dir_max[i];
    permuted[i] = {x, OpenMesh::cross(s.normal[i], x), s.normal[i]};
  }
  CrossField a = CrossField::from_vertex_frames(s.mesh, frames);
  CrossField b = CrossField::from_vertex_frames(s.mesh, permuted);
  EXPECT_EQ(a.singularities().size(), 0u);
  EXPECT_EQ(b.singularities().size(), 0u);
  double max_perm = 0, max_vertex = 0, max_edge = 0, max_ortho = 0;
  for (auto f : s.mesh.faces()) {
    for (int t = 0; t < 4; ++t) {
      double b0 = rng.uniform(), b1 = rng.uniform() * (1 - b0);
      qc::SurfaceLocation loc{f, Vec3d(b0, b1, 1 - b0 - b1)};
      Frame fa = a.frame_at(loc), fb = b.frame_at(loc);
      max_perm = std::max(max_perm, cross_angle_deg(fa.x, fb.x, fa.n));
      max_ortho = std::max({max_ortho, std::abs(OpenMesh::dot(fa.x, fa.n)), std::abs(fa.x.norm() - 1),
                            (fa.y - OpenMesh::cross(fa.n, fa.x)).norm()});
    }
    // At a corner the evaluator returns the corner's cross.
    int c = 0;
    for (auto v : s.mesh.fv_range(f)) {
      Vec3d bary(c == 0, c == 1, c == 2);
      Frame fv = b.frame_at({f, bary});
      max_vertex = std::max(max_vertex, cross_angle_deg(fv.x, b.vertex_frame(v).x, b.vertex_frame(v).n));
      ++c;
    }
  }
  // Across each interior edge: the frames at the edge midpoint seen from both faces agree.
  for (auto e : s.mesh.edges()) {
    auto h0 = s.mesh.halfedge_handle(e, 0), h1 = s.mesh.halfedge_handle(e, 1);
    auto eval_mid = [&](qc::HalfedgeHandle h) {
      auto f = s.mesh.face_handle(h);
      auto va = s.mesh.from_vertex_handle(h), vb = s.mesh.to_vertex_handle(h);
      Vec3d bary(0, 0, 0);
      int c = 0;
      for (auto v : s.mesh.fv_range(f)) {
        if (v == va || v == vb) bary[c] = 0.5;
        ++c;
      }
      return b.frame_at({f, bary});
    };
    Frame p = eval_mid(h0), q = eval_mid(h1);
    max_edge = std::max(max_edge, cross_angle_deg(p.x, q.x, p.n));
  }
  std::printf("frame_at: perm %.2e vertex %.2e edge %.2e ortho %.2e\n", max_perm, max_vertex, max_edge, max_ortho);
  EXPECT_LT(max_perm, 1e-9);
  EXPECT_LT(max_vertex, 1e-9);
  EXPECT_LT(max_edge, 1e-9);
  EXPECT_LT(max_ortho, 1e-12);
  // Permutation codes differ where the corner frames were permuted.
  int differing = 0;
  for (auto f : s.mesh.faces()) differing += a.face_permutation(f) != b.face_permutation(f) ? 1 : 0;
  EXPECT_GT(differing, int(s.mesh.n_faces()) / 2);
}

TEST(CrossField, FromVertexFramesCountsASingularity) {
  // A radial-like field on the ellipsoid built from a fixed direction projected to the tangent
  // planes: sphere topology forces index sum 8 whatever the field.
  auto s = qc::make_ellipsoid(1.0, 1.0, 1.0, {1500, 2, 0.0});
  std::vector<Frame> frames(s.mesh.n_vertices());
  for (size_t i = 0; i < frames.size(); ++i) {
    Vec3d n = s.normal[i];
    Vec3d x = Vec3d(0, 0, 1) - n[2] * n;
    if (x.norm() < 1e-6) x = Vec3d(1, 0, 0) - n[0] * n;
    frames[i] = {x.normalized(), Vec3d(0, 0, 0), n};
  }
  CrossField cf = CrossField::from_vertex_frames(s.mesh, frames);
  EXPECT_EQ(cf.index_sum(), 8);
  // The field of meridians has two +4 singularities (poles), split into at most a few faces.
  int at_poles = 0;
  for (const auto& sg : cf.singularities()) at_poles += std::abs(sg.position[2]) > 0.9 ? sg.index : 0;
  EXPECT_EQ(at_poles, 8);
}

TEST(CrossField, GuideVectorsReplacePrincipalDirections) {
  auto s = qc::make_torus(3.0, 1.0, {2000, 6, 0.0});
  const auto features = qc::detect_features(s.mesh);
  std::vector<int> keys;
  for (int k = 0; k < 40; ++k) keys.push_back(k * int(s.mesh.n_vertices()) / 40);
  auto run = [&](double rot_deg, qc::CrossFieldStats* st) {
    qc::CrossFieldOptions opt;
    const double rot = rot_deg * M_PI / 180;
    for (int k : keys) {
      Vec3d d = std::cos(rot) * s.dir_min[k] + std::sin(rot) * s.dir_max[k];
      opt.guides.push_back({s.mesh.point(qc::VertexHandle(k)) + 1e-4 * s.normal[k], d});
    }
    return qc::compute_cross_field(s.mesh, features, opt, st);
  };
  qc::CrossFieldStats st0, st30;
  CrossField f0 = run(0, &st0), f30 = run(30, &st30);
  EXPECT_EQ(st30.guide_vertices, 40);
  // Keys are honoured.
  const double rot = 30 * M_PI / 180;
  for (int k : keys) {
    Vec3d d = std::cos(rot) * s.dir_min[k] + std::sin(rot) * s.dir_max[k];
    EXPECT_LT(cross_angle_deg(f30.vertex_frame(qc::VertexHandle(k)).x, d, s.normal[k]), 1.0);
  }
  // The data term is linear in the keys: rotating every key by 30° rotates the whole field by 30°
  // (the principal directions play no role any more).
  double max_dev = 0, mean0 = 0;
  for (auto v : s.mesh.vertices()) {
    const Frame& F = f0.vertex_frame(v);
    Vec3d expect = std::cos(rot) * F.x + std::sin(rot) * F.y;
    max_dev = std::max(max_dev, cross_angle_deg(f30.vertex_frame(v).x, expect, F.n));
    mean0 += cross_angle_deg(F.x, s.dir_min[v.idx()], s.normal[v.idx()]);
  }
  mean0 /= s.mesh.n_vertices();
  std::printf("guides: max deviation from rotated field %.2e deg, keys at 0 deg: mean error %.3f deg\n", max_dev, mean0);
  EXPECT_LT(max_dev, 0.05);  // not exact: keys are projected onto the (smoothed) vertex tangent planes
  // 40 keys along the principal directions reproduce them well (smooth interpolation between keys).
  EXPECT_LT(mean0, 10.0);
  EXPECT_EQ(st0.index_sum, 0);
}

TEST(CrossField, IterativeAndDirectSolversAgree) {
  auto s = qc::make_torus(3.0, 1.0, {3000, 12, 0.001});
  const auto features = qc::detect_features(s.mesh);
  qc::CrossFieldOptions d, it;
  d.solver = qc::CrossFieldSolver::kDirect;
  it.solver = qc::CrossFieldSolver::kIterative;
  qc::CrossFieldStats sd, si;
  CrossField a = qc::compute_cross_field(s.mesh, features, d, &sd);
  CrossField b = qc::compute_cross_field(s.mesh, features, it, &si);
  EXPECT_EQ(sd.solver_iterations, 0);
  EXPECT_GT(si.solver_iterations, 0);
  EXPECT_EQ(sd.unknowns, int(s.mesh.n_vertices()));
  double mx = 0;
  for (auto v : s.mesh.vertices())
    mx = std::max(mx, cross_angle_deg(a.vertex_frame(v).x, b.vertex_frame(v).x, a.vertex_frame(v).n));
  EXPECT_LT(mx, 0.05);
  EXPECT_EQ(sd.singularities, si.singularities);
}

TEST(CrossField, AggregatedStartKeepsAWidelySmoothedFieldIterativeAndExact) {
  // A field smoothed over ~40 edges on a near-umbilic ellipsoid (a coarse target on a fine
  // input): from the data term, CG's budget ends far from the solution (the direct solve takes
  // over); from the aggregated solve it ends within a small fraction of a degree of it.
  auto s = qc::make_ellipsoid(1.2, 1.0, 0.9, {12000, 3, 0.0});
  const auto features = qc::detect_features(s.mesh);
  qc::CrossFieldOptions d, it, from_u0;
  d.min_smoothing_length = it.min_smoothing_length = 1.6;
  d.solver = qc::CrossFieldSolver::kDirect;
  it.solver = qc::CrossFieldSolver::kIterative;
  from_u0 = it;
  from_u0.aggregation_levels = 0;
  qc::CrossFieldStats sd, si, su;
  CrossField a = qc::compute_cross_field(s.mesh, features, d, &sd);
  CrossField b = qc::compute_cross_field(s.mesh, features, it, &si);
  qc::compute_cross_field(s.mesh, features, from_u0, &su);
  double mean = 0, mx = 0;
  for (auto v : s.mesh.vertices()) {
    const double e = cross_angle_deg(a.vertex_frame(v).x, b.vertex_frame(v).x, a.vertex_frame(v).n);
    mean += e / s.mesh.n_vertices();
    mx = std::max(mx, e);
  }
  std::printf("aggregated start: %d CG iterations, residual %.2e, mean %.3f deg, max %.3f deg from the exact "
              "field; from u0: %d iterations (0 = direct), residual %.2e\n",
              si.solver_iterations, si.solver_residual, mean, mx, su.solver_iterations, su.solver_residual);
  EXPECT_GT(si.solver_iterations, 0);
  EXPECT_LE(si.solver_iterations, it.iterative_max_iterations);
  EXPECT_LE(si.solver_residual, it.iterative_accept_residual);
  EXPECT_LT(mean, 0.1);
  EXPECT_LT(mx, 5.0);
  EXPECT_EQ(su.solver_iterations, 0);  // from u0 the budget did not reach the accepted residual
  // The solve runs on threads: one and three give the same field.
  qc::CrossFieldOptions one = it, three = it;
  one.threads = 1, three.threads = 3;
  CrossField f1 = qc::compute_cross_field(s.mesh, features, one), f3 = qc::compute_cross_field(s.mesh, features, three);
  int differ = 0;
  for (auto v : s.mesh.vertices()) differ += f1.vertex_frame(v).x != f3.vertex_frame(v).x ? 1 : 0;
  EXPECT_EQ(differ, 0);
}

TEST(CrossField, DeterministicAndEmptyInputs) {
  auto s = qc::make_ellipsoid(1.5, 1.0, 0.8, {1200, 2, 0.0});
  const auto features = qc::detect_features(s.mesh);
  CrossField a = qc::compute_cross_field(s.mesh, features);
  CrossField b = qc::compute_cross_field(s.mesh, features);
  for (auto v : s.mesh.vertices()) ASSERT_EQ(a.vertex_frame(v).x, b.vertex_frame(v).x);
  ASSERT_EQ(a.singularities().size(), b.singularities().size());
  EXPECT_EQ(a.k_min().size(), s.mesh.n_vertices());
  // Without the principal curvatures: the same field.
  qc::CrossFieldOptions no_k;
  no_k.keep_principal_curvatures = false;
  CrossField c = qc::compute_cross_field(s.mesh, features, no_k);
  EXPECT_TRUE(c.k_min().empty());
  EXPECT_TRUE(c.k_max().empty());
  for (auto v : s.mesh.vertices()) ASSERT_EQ(a.vertex_frame(v).x, c.vertex_frame(v).x);
  ASSERT_EQ(a.singularities().size(), c.singularities().size());
  // Wrong frame count is a usage error; an empty mesh gives an empty field.
  EXPECT_THROW(CrossField::from_vertex_frames(s.mesh, std::vector<Frame>(3)), qc::UsageError);
  qc::TriMesh empty;
  CrossField e = qc::compute_cross_field(empty, qc::detect_features(empty));
  EXPECT_TRUE(e.singularities().empty());
  EXPECT_TRUE(e.vertex_frames().empty());
}

TEST(CrossField, GuideFileParsing) {
  qc::test::TempDir dir;
  qc::test::write_text(dir / "g.txt", "# keys\n0 0 0 1 0 0\n\n1 2 3  0 2 0 # comment\n");
  auto g = qc::read_guide_file((dir / "g.txt").string());
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[1].point, Vec3d(1, 2, 3));
  EXPECT_EQ(g[1].direction, Vec3d(0, 1, 0));
  qc::test::write_text(dir / "bad.txt", "0 0 0 1 0 0\n0 0 0 1 0\n");
  try {
    qc::read_guide_file((dir / "bad.txt").string());
    FAIL() << "expected InputError";
  } catch (const qc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:2:"), std::string::npos) << e.what();
  }
  qc::test::write_text(dir / "zero.txt", "0 0 0 0 0 0\n");
  EXPECT_THROW(qc::read_guide_file((dir / "zero.txt").string()), qc::InputError);
  qc::test::write_text(dir / "nan.txt", "0 0 nan 1 0 0\n");
  EXPECT_THROW(qc::read_guide_file((dir / "nan.txt").string()), qc::InputError);
  EXPECT_THROW(qc::read_guide_file((dir / "missing.txt").string()), qc::InputError);
}

}  // namespace

// ---- CLI: quadcage field ----
namespace {

using qc::test::run_cli;

/// Writes an OFF file of a generated torus plus one unused vertex and one exact duplicate of vertex
/// 0 (welded by the repair): the CSV must still have one row per input vertex.
size_t write_torus_off(const std::filesystem::path& path, const AnalyticShape& s) {
  std::string t = "OFF\n" + std::to_string(s.mesh.n_vertices() + 2) + " " + std::to_string(s.mesh.n_faces()) + " 0\n";
  char buf[128];
  for (auto v : s.mesh.vertices()) {
    auto p = s.mesh.point(v);
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    t += buf;
  }
  t += "100 100 100\n";  // unused
  auto p0 = s.mesh.point(qc::VertexHandle(0));
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p0[0], p0[1], p0[2]);
  t += buf;  // duplicate of vertex 0, used by the first face instead of 0
  bool first = true;
  const int dup = int(s.mesh.n_vertices()) + 1;
  for (auto f : s.mesh.faces()) {
    t += "3";
    for (auto v : s.mesh.fv_range(f)) {
      t += ' ';
      t += std::to_string(first && v.idx() == 0 ? dup : v.idx());
    }
    t += '\n';
    first = false;
  }
  qc::test::write_text(path, t);
  return s.mesh.n_vertices() + 2;
}

std::vector<std::vector<double>> read_csv(const std::filesystem::path& p, std::string* header) {
  std::istringstream in(qc::test::read_text(p));
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

TEST(FieldCli, CsvHasOneRowPerInputVertexInInputOrder) {
  qc::test::TempDir dir;
  auto s = qc::make_torus(3.0, 1.0, {1500, 2, 0.0});
  const size_t n = write_torus_off(dir / "t.off", s);
  auto r = run_cli({"field", (dir / "t.off").string(), "-o", (dir / "f.csv").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("singularities 0"), std::string::npos) << r.out;
  std::string header;
  auto rows = read_csv(dir / "f.csv", &header);
  EXPECT_EQ(header, "x,y,z,dx,dy,dz,kmin,kmax");
  ASSERT_EQ(rows.size(), n);
  double err = 0;
  for (size_t i = 0; i < s.mesh.n_vertices(); ++i) {
    ASSERT_EQ(rows[i].size(), 8u);
    Vec3d p(rows[i][0], rows[i][1], rows[i][2]), d(rows[i][3], rows[i][4], rows[i][5]);
    EXPECT_NEAR((p - s.mesh.point(qc::VertexHandle(int(i)))).norm(), 0.0, 1e-8);
    EXPECT_NEAR(d.norm(), 1.0, 1e-6);
    err += cross_angle_deg(d, s.dir_min[i], s.normal[i]);
    EXPECT_NEAR(rows[i][7], 1.0, 0.1);  // k_max = 1/r
  }
  EXPECT_LT(err / s.mesh.n_vertices(), 1.5);
  // Unused vertex: zero direction; welded duplicate of vertex 0: the same row values as vertex 0.
  EXPECT_EQ(Vec3d(rows[n - 2][3], rows[n - 2][4], rows[n - 2][5]), Vec3d(0, 0, 0));
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(rows[n - 1][k], rows[0][k], 1e-8);
}

TEST(FieldCli, ObjOutputAndGuides) {
  qc::test::TempDir dir;
  auto s = qc::make_torus(3.0, 1.0, {800, 3, 0.0});
  write_torus_off(dir / "t.off", s);
  qc::test::write_text(dir / "g.txt", "4 0 0 0 0 1\n-4 0 0 0 0 1\n0 4 0 0 0 1\n");
  auto r = run_cli({"field", (dir / "t.off").string(), "-o", (dir / "f.obj").string(), "--guide",
                    (dir / "g.txt").string(), "--feature-angle", "50"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string obj = qc::test::read_text(dir / "f.obj");
  size_t lines = 0, verts = 0;
  std::istringstream in(obj);
  std::string line;
  while (std::getline(in, line)) {
    lines += line.rfind("l ", 0) == 0;
    verts += line.rfind("v ", 0) == 0;
  }
  EXPECT_EQ(verts, 4 * s.mesh.n_vertices());
  EXPECT_EQ(lines, 2 * s.mesh.n_vertices());
  EXPECT_NE(r.err.find("3 guide vertices"), std::string::npos) << r.err;
}

TEST(FieldCli, BadUsageAndInput) {
  qc::test::TempDir dir;
  auto s = qc::make_torus(3.0, 1.0, {300, 3, 0.0});
  write_torus_off(dir / "t.off", s);
  const std::string in = (dir / "t.off").string();
  EXPECT_EQ(run_cli({"field", in}).exit_code, 2);                                    // no -o
  EXPECT_EQ(run_cli({"field", in, "-o", (dir / "f.txt").string()}).exit_code, 2);    // bad extension
  EXPECT_EQ(run_cli({"field", in, "-o", (dir / "f.csv").string(), "--feature-angle", "x"}).exit_code, 2);
  EXPECT_EQ(run_cli({"field", in, "-o", (dir / "nodir" / "f.csv").string()}).exit_code, 2);
  auto r = run_cli({"field", (dir / "missing.off").string(), "-o", (dir / "f.csv").string()});
  EXPECT_EQ(r.exit_code, 3);
  qc::test::write_text(dir / "g.txt", "1 2 3\n");
  r = run_cli({"field", in, "-o", (dir / "f.csv").string(), "--guide", (dir / "g.txt").string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("g.txt:1:"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.csv"));  // nothing written on errors
}

}  // namespace

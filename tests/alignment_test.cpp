// Tests of the incremental alignment (paper §4): each force on a hand-built 1-ring with a known
// answer, the local parameterization, candidate selection, curl compensation, the schedule, and
// whole-mesh runs on generated irregular shapes (aggregation helps, features kept, determinism).
#include "remesh/alignment.h"

#include "remesh/cross_field.h"
#include "core/errors.h"
#include "remesh/projection.h"
#include "remesh/quad_extraction.h"
#include "testing/shapes.h"
#include "core/constants.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace qc {
namespace {

using align_detail::Frame3;
using qc::kPi;
const Frame3 kWorld{Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1)};

Vec3d polar3(double r, double deg, double z = 0) {
  return Vec3d(r * std::cos(deg * kPi / 180), r * std::sin(deg * kPi / 180), z);
}
double angle_deg(const Vec2d& p) { return std::atan2(p[1], p[0]) * 180 / kPi; }

// ---------------------------------------------------------------- §4.1 exponential map
TEST(ExponentialMap, PlanarRingIsReproducedExactly) {
  std::vector<Vec3d> ring;
  const double angles[] = {10, 75, 130, 200, 250, 320};
  const double radii[] = {1.0, 0.8, 1.2, 0.9, 1.1, 1.0};
  for (int i = 0; i < 6; ++i) ring.push_back(polar3(radii[i], angles[i]));
  auto p = align_detail::exponential_map(Vec3d(0, 0, 0), ring, align_detail::RingKind::kClosed, kWorld);
  ASSERT_EQ(p.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(p[i][0], ring[i][0], 1e-12);
    EXPECT_NEAR(p[i][1], ring[i][1], 1e-12);
  }
}

TEST(ExponentialMap, ConeKeepsLengthsAndScalesAnglesTo2Pi) {
  // A cone: neighbours lifted to z = 0.8, so the 3D angles sum to less than 2π.
  std::vector<Vec3d> ring;
  for (int i = 0; i < 5; ++i) ring.push_back(polar3(1.0, 72.0 * i, 0.8));
  auto p = align_detail::exponential_map(Vec3d(0, 0, 0), ring, align_detail::RingKind::kClosed, kWorld);
  ASSERT_EQ(p.size(), 5u);
  double sum = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(std::hypot(p[i][0], p[i][1]), ring[i].norm(), 1e-12);  // lengths kept
    double d = angle_deg(p[(i + 1) % 5]) - angle_deg(p[i]);
    if (d < 0) d += 360;
    EXPECT_NEAR(d, 72.0, 1e-9);  // equal 3D angles stay equal after scaling
    sum += d;
  }
  EXPECT_NEAR(sum, 360.0, 1e-9);
  // Rotation: the frame x axis (world x) is the param x axis, so the neighbour at 0° stays at 0°.
  EXPECT_NEAR(angle_deg(p[0]), 0.0, 1e-9);
}

TEST(ExponentialMap, BoundaryVertexSpansPi) {
  // Half ring at 0°, 45°, 90° (3D span 90°): boundary scaling to π puts them at 0°, 90°, 180°
  // up to the rotation; the rotation is the least-squares fit to the tangent-plane angles.
  std::vector<Vec3d> ring = {polar3(1, 0), polar3(1, 45), polar3(1, 90)};
  auto p = align_detail::exponential_map(Vec3d(0, 0, 0), ring, align_detail::RingKind::kBoundary, kWorld);
  ASSERT_EQ(p.size(), 3u);
  double d01 = angle_deg(p[1]) - angle_deg(p[0]);
  double d12 = angle_deg(p[2]) - angle_deg(p[1]);
  EXPECT_NEAR(d01, 90.0, 1e-9);
  EXPECT_NEAR(d12, 90.0, 1e-9);
  EXPECT_NEAR(angle_deg(p[1]), 45.0, 1e-9);  // symmetric fit: middle edge keeps its angle
}

TEST(ExponentialMap, RotatedFrameRotatesParameterization) {
  std::vector<Vec3d> ring;
  for (int i = 0; i < 6; ++i) ring.push_back(polar3(1.0, 60.0 * i + 5));
  const double t = 30 * kPi / 180;
  Frame3 f{Vec3d(std::cos(t), std::sin(t), 0), Vec3d(-std::sin(t), std::cos(t), 0), Vec3d(0, 0, 1)};
  auto p = align_detail::exponential_map(Vec3d(0, 0, 0), ring, align_detail::RingKind::kClosed, f);
  EXPECT_NEAR(angle_deg(p[0]), 5.0 - 30.0, 1e-9);
  EXPECT_NEAR(angle_deg(p[2]), 125.0 - 30.0, 1e-9);
}

// ---------------------------------------------------------------- §4.1 candidates
TEST(Candidates, LeastAngleEdgePerAxis) {
  std::vector<Vec2d> p;
  for (double a : {5.0, 40.0, 80.0, 170.0, 265.0, 320.0}) p.push_back(Vec2d(std::cos(a * kPi / 180), std::sin(a * kPi / 180)));
  auto c = align_detail::select_candidates(p, kPi / 3);
  EXPECT_EQ(c[0], 0);  // +X: 5°
  EXPECT_EQ(c[1], 2);  // +Y: 80°
  EXPECT_EQ(c[2], 3);  // -X: 170°
  EXPECT_EQ(c[3], 4);  // -Y: 265°
}

TEST(Candidates, RejectsMoreThanSixtyDegreesOff) {
  // Edges at 0°, 90°, 180° only: -Y's nearest edges are 90° away -> no candidate.
  std::vector<Vec2d> p = {Vec2d(1, 0), Vec2d(0, 1), Vec2d(-1, 0)};
  auto c = align_detail::select_candidates(p, kPi / 3);
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], 1);
  EXPECT_EQ(c[2], 2);
  EXPECT_EQ(c[3], -1);
  // With +Y taken by an edge at 90°, an edge 61° off +X is rejected, one 59° off accepted.
  auto at = [](double deg) { return Vec2d(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180)); };
  std::vector<Vec2d> q = {at(90), at(61)};
  EXPECT_EQ(align_detail::select_candidates(q, kPi / 3)[0], -1);
  std::vector<Vec2d> r = {at(90), at(59)};
  auto cr = align_detail::select_candidates(r, kPi / 3);
  EXPECT_EQ(cr[1], 0);
  EXPECT_EQ(cr[0], 1);
}

TEST(Candidates, EdgeServesOneAxisGreedyByAngle) {
  // One edge at 40°: nearer to +Y (50° off)? No: 40° off +X, 50° off +Y -> +X only.
  std::vector<Vec2d> p = {Vec2d(std::cos(40 * kPi / 180), std::sin(40 * kPi / 180))};
  auto c = align_detail::select_candidates(p, kPi / 3);
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], -1);
}

// The greedy assignment of alignment.h ("candidate conflicts") written out directly: all
// (edge, axis) pairs within the limit, sorted by (angle, 4·edge + axis), each taken when its
// edge and its axis are still free. select_candidates (a fast path and branch-free minimum
// scans instead of a sort) must agree on random rings, with limits below and above π/2 (where an
// edge has two or more pairs), small and large rings (its bit-set and vector paths), edges
// exactly on and halfway between axes, and repeated angles.
TEST(Candidates, AgreeWithTheSortedGreedyAssignment) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  auto reference = [](const std::vector<Vec2d>& p, double lim) {
    std::vector<std::pair<double, int>> pairs;
    for (size_t i = 0; i < p.size(); ++i) {
      // The angles as alignment.cpp rounds them (wrapped to [-π, π), then off each axis).
      double x = std::atan2(p[i][1], p[i][0]) + kPi;
      if (x >= 2 * kPi) x -= 2 * kPi;
      const double p0 = x - kPi;
      for (int a = 0; a < 4; ++a) {
        double d = p0 - a * (kPi / 2);
        if (d < -kPi) d += 2 * kPi;
        d = std::abs(d);
        if (d <= lim) pairs.push_back({d, 4 * static_cast<int>(i) + a});
      }
    }
    std::sort(pairs.begin(), pairs.end());
    std::array<int, 4> c{-1, -1, -1, -1};
    std::vector<char> used(p.size(), 0);
    for (const auto& [d, key] : pairs)
      if (c[key & 3] < 0 && !used[key >> 2]) {
        c[key & 3] = key >> 2;
        used[key >> 2] = 1;
      }
    return c;
  };
  int checked = 0, differ = 0;
  for (int r = 0; r < 3000; ++r) {
    const int k = r % 50 == 0 ? 40 + r % 60 : 2 + r % 9;
    std::vector<Vec2d> p;
    for (int i = 0; i < k; ++i) {
      double a = u(rng);
      if (r % 7 == 0 && i % 2 == 0) a = (static_cast<int>(rng() % 8) - 4) * (kPi / 4);  // on / between axes
      if (r % 11 == 0 && i > 0) a = std::atan2(p[0][1], p[0][0]);                        // repeated angle
      p.push_back(Vec2d(std::cos(a), std::sin(a)));
    }
    for (double lim : {kPi / 3, kPi / 4, 0.6 * kPi}) {
      const auto got = align_detail::select_candidates(p, lim), want = reference(p, lim);
      ++checked;
      if (got != want) ++differ;
    }
  }
  EXPECT_EQ(differ, 0) << "of " << checked;
}

// ---------------------------------------------------------------- §4.2 curl compensation
TEST(CurlCompensation, EdgeFramePermutedAndRotated) {
  // Edge frame = vertex frame rotated by 90° + 10° about n: the permutation undoes the 90°, and
  // the compensated edge is the edge expressed in a frame rotated by 10°.
  const double t = 100 * kPi / 180;
  Frame3 fe{Vec3d(std::cos(t), std::sin(t), 0), Vec3d(-std::sin(t), std::cos(t), 0), Vec3d(0, 0, 1)};
  Frame3 c = align_detail::consistent_frame(fe, kWorld);
  EXPECT_NEAR(c.x[0], std::cos(10 * kPi / 180), 1e-12);
  EXPECT_NEAR(c.x[1], std::sin(10 * kPi / 180), 1e-12);
  const Vec3d E(1.0, 0.0, 0.0);
  Vec2d xy = align_detail::curl_compensate(E, fe, kWorld);
  EXPECT_NEAR(xy[0], std::cos(10 * kPi / 180), 1e-12);
  EXPECT_NEAR(xy[1], -std::sin(10 * kPi / 180), 1e-12);
  // Identical frames: no change.
  Vec2d same = align_detail::curl_compensate(Vec3d(0.3, 0.4, 0), kWorld, kWorld);
  EXPECT_NEAR(same[0], 0.3, 1e-15);
  EXPECT_NEAR(same[1], 0.4, 1e-15);
}

TEST(CurlCompensation, EdgeCurlHalvesTheRotationBetweenTheEnds) {
  // b = a rotated by 90° + 20° about n: consistency undoes the 90° (k = 3: b's axes (-y, x)),
  // the midpoint frame is halfway (10°), and from b's side it is b's frame rotated back by 90°.
  const double t = 110 * kPi / 180;
  const Frame3 fb{Vec3d(std::cos(t), std::sin(t), 0), Vec3d(-std::sin(t), std::cos(t), 0), Vec3d(0, 0, 1)};
  const Vec3d E(0.3, 0.2, 0.0);
  const double c = std::cos(10 * kPi / 180), s = std::sin(10 * kPi / 180);
  const align_detail::EdgeCurl r = align_detail::edge_curl(kWorld, fb, E);
  EXPECT_NEAR(r.ex, 0.3 * c + 0.2 * s, 1e-12);
  EXPECT_NEAR(r.ey, -0.3 * s + 0.2 * c, 1e-12);
  EXPECT_EQ(r.rot[0], 0);
  EXPECT_EQ(r.rot[1], 1);
  // The same frame seen from b (ends swapped, E negated): rotation 3 towards a, 0 towards b, and
  // the coordinates of -E in the frame rotated by 90° from a's view.
  const align_detail::EdgeCurl q = align_detail::edge_curl(fb, kWorld, -E);
  EXPECT_EQ(q.rot[1], 3);
  const Vec2d from_b = align_detail::curl_compensate(-E, align_detail::consistent_frame(Frame3{
      Vec3d(c, s, 0), Vec3d(-s, c, 0), Vec3d(0, 0, 1)}, fb), fb);
  EXPECT_NEAR(q.ex, from_b[0], 1e-12);
  EXPECT_NEAR(q.ey, from_b[1], 1e-12);
  // Tilted frames (b's y and n turned by 30° about x): the X axes agree, Y is the normalized mean.
  const double w = 30 * kPi / 180;
  const Frame3 ft{Vec3d(1, 0, 0), Vec3d(0, std::cos(w), std::sin(w)), Vec3d(0, -std::sin(w), std::cos(w))};
  const align_detail::EdgeCurl u = align_detail::edge_curl(kWorld, ft, Vec3d(0.1, 0.4, 0.2));
  EXPECT_NEAR(u.ex, 0.1, 1e-12);
  EXPECT_NEAR(u.ey, 0.4 * std::cos(w / 2) + 0.2 * std::sin(w / 2), 1e-12);
  // Equal frames: the plain dot products; opposite X axes (a singularity): a's frame.
  const align_detail::EdgeCurl e = align_detail::edge_curl(kWorld, kWorld, E);
  EXPECT_NEAR(e.ex, 0.3, 1e-15);
  EXPECT_NEAR(e.ey, 0.2, 1e-15);
  const Frame3 mirrored{Vec3d(-1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, -1)};
  const align_detail::EdgeCurl z = align_detail::edge_curl(kWorld, mirrored, E);
  EXPECT_EQ(z.ex, 0.3);
  EXPECT_EQ(z.ey, 0.2);
}

// ---------------------------------------------------------------- §4.3 forces
struct Ring4 {
  std::array<Vec2d, 4> c{Vec2d(1.0, 0.1), Vec2d(0.2, 1.0), Vec2d(-1.0, -0.1), Vec2d(-0.4, -3.0)};
  std::array<bool, 4> present{true, true, true, true};
};

TEST(Forces, CollinearityIsLineThroughOppositeCandidates) {
  Ring4 r;
  auto t = align_detail::compute_targets(r.c, r.present);
  // x': the line through (x2,y2)=(0.2,1) and (x4,y4)=(-0.4,-3) crosses y = 0 at x = 0.05.
  EXPECT_NEAR(t.collinear[0], 0.05, 1e-15);
  // y': the line through (1,0.1) and (-1,-0.1) passes through the origin.
  EXPECT_NEAR(t.collinear[1], 0.0, 1e-15);
}

TEST(Forces, SnappingTakesCloserCoordinate) {
  Ring4 r;
  auto t = align_detail::compute_targets(r.c, r.present);
  EXPECT_DOUBLE_EQ(t.snap[0], 0.2);   // |0.2| <= |-0.4|
  EXPECT_DOUBLE_EQ(t.snap[1], 0.1);   // tie |0.1| = |-0.1|: x2 rule "<=" -> y1
  r.c[0] = Vec2d(1.0, 0.3);
  t = align_detail::compute_targets(r.c, r.present);
  EXPECT_DOUBLE_EQ(t.snap[1], -0.1);
}

TEST(Forces, RelaxationIsMidpointOfSameAxisCandidates) {
  Ring4 r;
  r.c[0] = Vec2d(1.5, 0.1);
  auto t = align_detail::compute_targets(r.c, r.present);
  EXPECT_DOUBLE_EQ(t.relax[0], 0.25);   // (x1 + x3) / 2
  EXPECT_DOUBLE_EQ(t.relax[1], -1.0);   // (y2 + y4) / 2
}

TEST(Forces, BlendWithDampingAndSchedule) {
  Ring4 r;
  auto t = align_detail::compute_targets(r.c, r.present);
  Vec2d d = align_detail::blend_update(t, 0.5, 0.3, 0.0);
  EXPECT_NEAR(d[0], 0.5 * (0.3 * 0.05 + 0.7 * 0.2), 1e-15);
  EXPECT_NEAR(d[1], 0.5 * (0.3 * 0.0 + 0.7 * 0.1), 1e-15);
  d = align_detail::blend_update(t, 0.5, 0.0, 0.2);
  EXPECT_NEAR(d[0], 0.5 * (0.8 * 0.2 + 0.2 * 0.0), 1e-15);
  EXPECT_NEAR(d[1], 0.5 * (0.8 * 0.1 + 0.2 * -1.0), 1e-15);
}

TEST(Forces, FewerThanFourCandidates) {
  Ring4 r;
  r.present[3] = false;  // no -Y candidate
  auto t = align_detail::compute_targets(r.c, r.present);
  bool ux, uy;
  Vec2d d = align_detail::blend_update(t, 0.5, 0.3, 0.2, &ux, &uy);
  // x: one Y candidate -> snapping only, to x2.
  EXPECT_TRUE(ux);
  EXPECT_NEAR(d[0], 0.5 * 0.2, 1e-15);
  // y: two X candidates -> collinearity and snapping, no relaxation (weights α, 1-α).
  EXPECT_TRUE(uy);
  EXPECT_NEAR(d[1], 0.5 * (0.3 * 0.0 + 0.7 * 0.1), 1e-15);
  // No Y candidate at all: x is not updated.
  r.present[1] = false;
  t = align_detail::compute_targets(r.c, r.present);
  d = align_detail::blend_update(t, 0.5, 0.3, 0.2, &ux, &uy);
  EXPECT_FALSE(ux);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_TRUE(uy);
}

TEST(Schedule, AlphaDecreasesInConstantStepsThenBetaRises) {
  AlignmentOptions o;
  o.iterations = 20;
  auto [a0, b0] = align_detail::schedule(o, 0);
  EXPECT_DOUBLE_EQ(a0, 0.3);
  EXPECT_DOUBLE_EQ(b0, 0.0);
  double prev = a0;
  const double step = 0.3 / 10;
  for (int i = 1; i < 10; ++i) {
    auto [a, b] = align_detail::schedule(o, i);
    EXPECT_NEAR(prev - a, step, 1e-12);
    EXPECT_EQ(b, 0.0);
    prev = a;
  }
  double pb = 0;
  for (int i = 10; i < 20; ++i) {
    auto [a, b] = align_detail::schedule(o, i);
    EXPECT_EQ(a, 0.0);
    EXPECT_GE(b, pb);
    EXPECT_LE(b, 0.2 + 1e-15);
    pb = b;
  }
  EXPECT_DOUBLE_EQ(pb, 0.2);
}

// ---------------------------------------------------------------- whole-mesh runs
CrossField analytic_field(const AnalyticShape& s) {
  std::vector<Frame> frames(s.mesh.n_vertices());
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = Frame{s.dir_min[i], s.dir_max[i], s.normal[i]};
  return CrossField::from_vertex_frames(s.mesh, frames);
}

double aligned_share(const TriMesh& m, const CrossField& f, const SurfaceIndex& idx) {
  auto dev = edge_deviations(m, f, idx);
  int n = 0, a = 0;
  for (double d : dev) {
    if (d < 0) continue;
    if (d <= kDiagonalDeviationDeg * kPi / 180) {  // not a diagonal
      ++n;
      if (d < 5 * kPi / 180) ++a;
    }
  }
  return n ? double(a) / n : 0;
}

/// The irregular torus (R 2, r 0.7) of 1500 random samples most alignment tests use.
AnalyticShape torus_1500(std::uint64_t seed) {
  ShapeOptions so;
  so.samples = 1500;
  so.seed = seed;
  return make_torus(2.0, 0.7, so);
}

TEST(Alignment, TorusBecomesAlignedAndQuadDominant) {
  const AnalyticShape s = torus_1500(7);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  TriMesh mp = make_working_mesh(ref);
  const double before = aligned_share(mp, field, ref.surface());
  AlignmentOptions o;
  AlignmentStats st = align_to_field(mp, field, ref, o);
  ASSERT_FALSE(st.iterations.empty());
  const double after = aligned_share(mp, field, ref.surface());
  auto q = extract_quads(mp, edge_deviations(mp, field, ref.surface()));
  std::printf("torus: aligned share %.3f -> %.3f, mean deviation %.2f deg, quads %.3f\n", before, after,
              st.iterations.back().mean_error_deg, q.stats.quad_share);
  EXPECT_LT(before, 0.5);
  EXPECT_GT(after, 0.70) << "before " << before;
  EXPECT_LT(st.iterations.back().mean_error_deg, 4.0);
  EXPECT_GT(q.stats.quad_share, 0.72) << q.stats.faces << " faces, " << q.stats.triangles << " triangles";
}

// What AlignmentOptions::aggregation is for (§4.4): the rigid chain moves with virtual edges
// raise the share of well-aligned edges over the per-vertex forces (no chains): 0.751 vs 0.702
// after 12 iterations on this torus. And why it is off by default: the chain moves keep the
// connectivity churning (212 splits and collapses per iteration against 43 with the default chain
// relaxation, whose aligned share is 0.765) and the mean motion does not decay (0.092 vs 0.011
// edge lengths in the last iteration); docs/alignment.md, "Full aggregation".
TEST(Alignment, AggregationRaisesAlignedShareButChurnsTheConnectivity) {
  const AnalyticShape s = torus_1500(3);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  AlignmentOptions o;
  o.iterations = 12;  // a fixed, small number of iterations
  TriMesh with = make_working_mesh(ref), dflt = make_working_mesh(ref), without = make_working_mesh(ref);
  auto churn = [](const AlignmentStats& st) {  // splits and collapses per iteration, mean
    int n = 0;
    for (const auto& it : st.iterations) n += it.splits + it.collapses;
    return double(n) / st.iterations.size();
  };
  o.aggregation = true;
  const AlignmentStats a = align_to_field(with, field, ref, o);
  o.aggregation = false;
  const AlignmentStats d = align_to_field(dflt, field, ref, o);
  o.chain_relaxation = false;  // no chains at all
  align_to_field(without, field, ref, o);
  const double sw = aligned_share(with, field, ref.surface()), sd = aligned_share(dflt, field, ref.surface()),
               so_ = aligned_share(without, field, ref.surface());
  std::printf("aggregation: aligned share %.3f, chain relaxation %.3f, no chains %.3f; churn %.1f vs %.1f, "
              "motion %.4f vs %.4f\n", sw, sd, so_, churn(a), churn(d), a.iterations.back().mean_motion,
              d.iterations.back().mean_motion);
  EXPECT_GT(sw, 0.73);
  EXPECT_GT(sw, so_ + 0.03);
  EXPECT_GT(churn(a), 3 * churn(d));
  EXPECT_GT(a.iterations.back().mean_motion, 4 * d.iterations.back().mean_motion);
}

TEST(Alignment, ChainRelaxationKeepsChainsAlignedInTheRelaxationPhase) {
  // §4.4, last paragraph: the relaxation across a chain is the chain's average, so that aligned
  // chains move in parallel. Per-vertex relaxation tilts them again once β is faded in.
  const AnalyticShape s = torus_1500(3);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  AlignmentOptions o;
  TriMesh with = make_working_mesh(ref), without = make_working_mesh(ref);
  const AlignmentStats a = align_to_field(with, field, ref, o);
  o.chain_relaxation = false;
  const AlignmentStats b = align_to_field(without, field, ref, o);
  const double ew = a.iterations.back().mean_error_deg, eo = b.iterations.back().mean_error_deg;
  const double sw = a.iterations.back().aligned_share, so_ = b.iterations.back().aligned_share;
  std::printf("chain relaxation: mean deviation %.2f vs %.2f deg, aligned share %.3f vs %.3f\n", ew, eo, sw, so_);
  EXPECT_LT(ew, eo - 0.6);     // 3.10 vs 4.46 on this torus
  EXPECT_GT(sw, so_ + 0.04);   // 0.822 vs 0.727
}

TEST(Alignment, DeterministicForAnyThreadCount) {
  ShapeOptions so;
  so.samples = 800;
  so.seed = 11;
  AnalyticShape s = make_ellipsoid(1.5, 1.0, 0.7, so);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  AlignmentOptions o;
  o.iterations = 10;
  TriMesh a = make_working_mesh(ref), b = make_working_mesh(ref);
  o.threads = 1;
  align_to_field(a, field, ref, o);
  o.threads = 3;
  align_to_field(b, field, ref, o);
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  for (auto v : a.vertices()) ASSERT_EQ(a.point(v), b.point(VertexHandle(v.idx())));
}

TEST(Alignment, BoundaryStaysOnBoundaryAndMeshStaysValid) {
  ShapeOptions so;
  so.samples = 1200;
  so.seed = 5;
  AnalyticShape s = make_revolution_surface(so);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  TriMesh mp = make_working_mesh(ref);
  const int boundary_before = [&] {
    int n = 0;
    for (auto e : mp.edges()) n += mp.is_boundary(e);
    return n;
  }();
  AlignmentOptions o;
  o.iterations = 20;
  align_to_field(mp, field, ref, o);
  int boundary_after = 0;
  double zmin = 1e9, zmax = -1e9;
  for (auto v : mp.vertices())
    if (mp.is_boundary(v)) {
      zmin = std::min(zmin, mp.point(v)[2]);
      zmax = std::max(zmax, mp.point(v)[2]);
    }
  for (auto e : mp.edges()) boundary_after += mp.is_boundary(e);
  EXPECT_NEAR(zmin, 0.0, 1e-9);
  EXPECT_NEAR(zmax, 2 * kPi, 1e-9);
  // Boundary edges may be collapsed along the boundary (local_updates keeps each loop) but the
  // loops stay: at least half of the boundary edges remain.
  EXPECT_GE(2 * boundary_after, boundary_before);
  // Every vertex of a boundary loop still lies on z = 0 or z = 2π.
  for (auto v : mp.vertices())
    if (mp.is_boundary(v)) {
      const double z = mp.point(v)[2];
      EXPECT_TRUE(std::abs(z) < 1e-9 || std::abs(z - 2 * kPi) < 1e-9) << z;
    }
  // No flipped faces with respect to the analytic (outward) surface normal.
  const SurfaceIndex& idx = ref.surface();
  for (auto f : mp.faces()) {
    auto h = mp.halfedge_handle(f);
    Vec3d a = mp.point(mp.from_vertex_handle(h)), b = mp.point(mp.to_vertex_handle(h)),
          c = mp.point(mp.to_vertex_handle(mp.next_halfedge_handle(h)));
    Vec3d n = OpenMesh::cross(b - a, c - a);
    Vec3d ns = idx.normal_at(idx.closest((a + b + c) / 3).location);
    EXPECT_GT(OpenMesh::dot(n, ns), 0);
  }
}

TEST(Alignment, BowTieVertexRunsWithBothFansInItsRing) {
  // A bow-tie: two planar hexagonal fans touching at one boundary vertex v (OpenMesh's "complex
  // vertex"). The pipeline's repair splits such vertices, but align_to_field accepts any triangle
  // mesh. OpenMesh links the fans through their boundary halfedges, so circulating v visits both
  // (valence 6); the alignment counts each ring by that same circulation and parameterizes it.
  // The run must end with every vertex finite and in the plane, v where it was (on the boundary,
  // between the two fans) and both fans present, on 1 and 2 threads alike.
  TriMesh ref_mesh;
  std::vector<VertexHandle> center, rim[2];
  const VertexHandle v = ref_mesh.add_vertex(Vec3d(0, 0, 0));
  for (int d = 0; d < 2; ++d) {
    const double cx = d == 0 ? -1.0 : 1.0;
    center.push_back(ref_mesh.add_vertex(Vec3d(cx, 0.05 * d, 0)));
    for (int j = 0; j < 6; ++j) {
      // Rim vertex j at about 60°·j from the side facing v (j = 0 is v itself), slightly jittered.
      const double a = (d == 0 ? 0.0 : kPi) + kPi / 3 * j + (j ? 0.07 * ((j * 5 + d) % 3 - 1) : 0.0);
      rim[d].push_back(j == 0 ? v : ref_mesh.add_vertex(Vec3d(cx + std::cos(a), 0.05 * d + std::sin(a), 0)));
    }
    for (int j = 0; j < 6; ++j) ref_mesh.add_face(center[d], rim[d][j], rim[d][(j + 1) % 6]);
  }
  ASSERT_EQ(ref_mesh.n_faces(), 12u);
  ASSERT_EQ(ref_mesh.valence(v), 6u);  // both fans: three edges each
  const VertexHandle lone = ref_mesh.add_vertex(Vec3d(0, 3, 0));  // no ring at all
  std::vector<Frame> frames(ref_mesh.n_vertices(), Frame{Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1)});
  const CrossField field = CrossField::from_vertex_frames(ref_mesh, frames);
  ReferenceSurface ref(ref_mesh);
  const TriMesh mp = make_working_mesh(ref);
  AlignmentOptions o;
  o.iterations = 8;
  for (int threads : {1, 2}) {
    TriMesh run = mp;
    o.threads = threads;
    const AlignmentStats st = align_to_field(run, field, ref, o);
    ASSERT_EQ(st.iterations.size(), 8u);
    EXPECT_TRUE(std::isfinite(st.iterations.back().mean_error_deg));
    for (auto w : run.vertices()) {
      const Vec3d p = run.point(w);
      ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
      EXPECT_NEAR(p[2], 0.0, 1e-12);
    }
    EXPECT_EQ(run.point(VertexHandle(0)), Vec3d(0, 0, 0));
    ASSERT_LT(lone.idx(), static_cast<int>(run.n_vertices()));
    EXPECT_EQ(run.point(lone), Vec3d(0, 3, 0));
    int left = 0, right = 0;  // faces on each side of the bow-tie
    for (auto f : run.faces()) {
      Vec3d c(0, 0, 0);
      for (auto w : run.fv_range(f)) c += run.point(w);
      (c[0] < 0 ? left : right) += 1;
    }
    EXPECT_GT(left, 0);
    EXPECT_GT(right, 0);
  }
}

TEST(Alignment, RejectsBadOptions) {
  ShapeOptions so;
  so.samples = 200;
  AnalyticShape s = make_ellipsoid(1, 1, 1, so);
  CrossField field = analytic_field(s);
  ReferenceSurface ref(s.mesh);
  TriMesh mp = make_working_mesh(ref);
  AlignmentOptions o;
  o.lambda = 0;
  EXPECT_THROW(align_to_field(mp, field, ref, o), UsageError);
  o.lambda = 0.5;
  o.split_ratio = 0.5;
  EXPECT_THROW(align_to_field(mp, field, ref, o), UsageError);
}

}  // namespace
}  // namespace qc

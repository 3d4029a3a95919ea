#include "remesh/isotropic_remesh.h"

#include "core/geometry.h"
#include "core/parallel.h"
#include "core/stopwatch.h"

#include "core/errors.h"

#include <Eigen/Core>
#include <Eigen/QR>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace qc {

namespace {

using Clock = std::chrono::steady_clock;

/// Calibration of the area estimate L = sqrt(2A / (sqrt(3) N)): the main iterations leave
/// V / N ≈ 1.09 at it (docs/isotropic.md), so L is scaled by sqrt(1.09).
constexpr double kLengthCalibration = 1.045;
/// Correction rounds scale L by (V/N)^gain. V ~ 1/L^2 suggests 1/2, but within a round of 3
/// iterations the hysteresis of the band realises only part of the change (docs/isotropic.md),
/// so the gain is doubled.
constexpr double kCorrectionGain = 1.0;
/// Relaxation moves skip the fidelity test while a vertex's moves since its last test sum to less
/// than this fraction of the limit (RelaxOptions::fidelity_slack): M' then stays within ~1.25× the
/// limit of M instead of 1×, well inside the 0.2% Hausdorff target (the limit is half of it).
constexpr double kFidelitySlack = 0.25;
/// With omega > 0, no split of an edge whose Euclidean length is below this fraction of L: the
/// density may grow 1/kMinSplitLength-fold (linear) in curved regions, not without bound.
constexpr double kMinSplitLength = 0.4;

/// The fidelity limit is at least this many standard deviations of the input's noise
/// (surface_noise): a smooth M' lies up to ~3 sigma off a surface with Gaussian normal noise, so a
/// lower limit rejects every update there.
constexpr double kNoiseSigmas = 3.0;
/// On noisy inputs, feature curves whose mean turn between consecutive edges exceeds this
/// (degrees) are noise (ReferenceOptions::max_curve_turn_deg): the cross field's own rule.
constexpr double kNoisyCurveTurnDeg = 25.0;
/// On noisy inputs, connected feature networks shorter than this many target edges in all are
/// noise (ReferenceOptions::min_network_length): a smooth scan's noise leaves isolated creases a
/// few edges long at the output's scale, a real crease runs on or joins a network. 4: the largest
/// of 4 / 6 / 8 that keeps the coarse inputs read as noisy (tweety's facets) as they were.
constexpr double kNoisyMinNetworkRelEdge = 4.0;
/// On noisy inputs, a cage face is flipped against M when its normal is farther than
/// acos(0.4) ≈ 66° from M's vertex normals smoothed over one target edge
/// (ReferenceOptions::orientation_min_cosine): with 0 the smoothed normals still let faces stand
/// across the surface (flipped against the clean one: 6 of 7 noisy inputs kept some; 0.2 and 0.4
/// measured, docs/smoothing.md).
constexpr double kNoisyOrientationMinCosine = 0.4;
/// Noisy inputs: creases closer together than this many target edges count as one (the noise
/// frays a crease into parallel pieces; ReferenceOptions::min_crease_spacing_length).
constexpr double kNoisyCreaseSpacingRelEdge = 0.5;
/// Input vertices sampled by surface_noise (evenly by index): enough for a stable quartile.
constexpr int kNoiseSamples = 2000;

int live_vertices(const TriMesh& m) {
  int n = 0;
  for (auto v : m.vertices())
    if (!m.status(v).deleted()) ++n;
  return n;
}

struct Quality {
  double min_angle = 0, mean_min_angle = 0, below30 = 0;
};

Quality quality(const TriMesh& m) {
  Quality q;
  double mn = M_PI, sum = 0;
  int n = 0, bad = 0;
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    // The smallest angle is opposite the shortest edge: one atan2 per triangle.
    auto h = m.halfedge_handle(f);
    const Vec3d& p0 = m.point(m.from_vertex_handle(h));
    const Vec3d& p1 = m.point(m.to_vertex_handle(h));
    const Vec3d& p2 = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    const double l0 = (p1 - p2).sqrnorm(), l1 = (p2 - p0).sqrnorm(), l2 = (p0 - p1).sqrnorm();
    const Vec3d &apex = (l0 <= l1 && l0 <= l2) ? p0 : (l1 <= l2 ? p1 : p2);
    const Vec3d &u = (&apex == &p0) ? p1 : p0, &w = (&apex == &p2) ? p1 : p2;
    const Vec3d du = u - apex, dw = w - apex;
    const double fm = std::atan2(OpenMesh::cross(du, dw).norm(), OpenMesh::dot(du, dw));
    mn = std::min(mn, fm);
    sum += fm;
    ++n;
    if (fm < M_PI / 6) ++bad;
  }
  if (n == 0) return q;
  q.min_angle = mn * 180 / M_PI;
  q.mean_min_angle = sum / n * 180 / M_PI;
  q.below30 = static_cast<double>(bad) / n;
  return q;
}

/// The remeshing state shared by the passes.
class Remesher {
 public:
  Remesher(const ReferenceSurface& ref, const IsotropicOptions& o, double noise) : ref_(ref), o_(o), noise_(noise) {
    mesh_ = make_working_mesh(ref);
    P_ = WorkingMeshProps::get(mesh_);
    metric_.omega = o.omega_rel_diag * ref.diagonal();
    threads_ = resolve_threads(o.threads);
    mesh_.add_property(drift_);
    for (auto v : mesh_.vertices()) mesh_.property(drift_, v) = 0.0;
    set_length(0.0);
  }

  TriMesh& mesh() { return mesh_; }
  const EdgeMetric& metric() const { return metric_; }

  /// Fidelity limit for target length L: max(max_surface_distance_rel_diag * diag,
  /// max_surface_distance_rel_edge * L, kNoiseSigmas * surface noise).
  void set_length(double L) {
    max_dist_ = o_.max_surface_distance_rel_diag > 0
                    ? std::max({o_.max_surface_distance_rel_diag * ref_.diagonal(),
                                o_.max_surface_distance_rel_edge * L, kNoiseSigmas * noise_})
                    : std::numeric_limits<double>::infinity();
  }

  /// One Botsch-Kobbelt iteration at target length L (split, collapse, flip, relax + project).
  IsotropicPassStats iterate(double L, bool change_count) {
    const auto t0 = Clock::now();
    set_length(L);
    IsotropicPassStats s;
    s.target_length = L;
    if (change_count) {
      s.splits = split_long(L);
      check_interrupt();
      s.collapses = collapse_short(4.0 / 5.0 * L, 4.0 / 3.0 * L);
      check_interrupt();
    }
    // Final iterations (count fixed) flip to Delaunay: raises the smallest angles, which matters
    // most for omega > 0 where Eq. 1 is anisotropic in 3D (stretched along max curvature).
    s.flips = change_count ? equalize_valences() : delaunay_flips();
    check_interrupt();
    s.relaxed = relax();
    check_interrupt();
    finish_stats(s, t0);
    return s;
  }

  /// Collapses the shortest / splits the longest edges until the count is within `tol` of N.
  IsotropicPassStats fix_count(int N, double tol, double L) {
    const auto t0 = Clock::now();
    set_length(L);
    IsotropicPassStats s;
    s.target_length = L;
    for (int sweep = 0; sweep < 6; ++sweep) {
      const int V = live_vertices(mesh_);
      const int lo = static_cast<int>(std::ceil(N * (1 - tol))), hi = static_cast<int>(std::floor(N * (1 + tol)));
      if (V >= lo && V <= hi) break;
      std::vector<std::pair<double, int>> edges;
      for (auto e : mesh_.edges())
        if (!mesh_.status(e).deleted()) edges.push_back({metric_.length(mesh_, e), e.idx()});
      if (V > hi) {
        std::sort(edges.begin(), edges.end());
        int need = V - N;
        for (const auto& [len, idx] : edges) {
          if (need <= 0) break;
          const EdgeHandle e(idx);
          if (mesh_.status(e).deleted()) continue;
          CollapseOptions co;
          co.metric = metric_;
          co.max_edge_length = 1.6 * L;
          co.max_normal_angle_deg = o_.max_normal_angle_deg;
          co.max_surface_distance_length = max_dist_;
          co.surface = &ref_;
          if (collapse_edge(mesh_, P_, e, co).is_valid()) {
            ++s.collapses;
            --need;
          }
        }
        mesh_.garbage_collection();
      } else {
        std::sort(edges.begin(), edges.end(), [](const auto& a, const auto& b) {
          return a.first > b.first || (a.first == b.first && a.second < b.second);
        });
        int need = N - V;
        SplitOptions so;
        so.max_normal_angle_deg = o_.max_normal_angle_deg;
        for (const auto& [len, idx] : edges) {
          if (need <= 0) break;
          if (split(mesh_, P_, EdgeHandle(idx), ref_, so).is_valid()) {
            ++s.splits;
            --need;
          }
        }
      }
      check_interrupt();
    }
    finish_stats(s, t0);
    return s;
  }

 private:
  void finish_stats(IsotropicPassStats& s, Clock::time_point t0) {
    s.vertices = static_cast<int>(mesh_.n_vertices());
    s.faces = static_cast<int>(mesh_.n_faces());
    const Quality q = quality(mesh_);
    s.min_angle_deg = q.min_angle;
    s.mean_min_angle_deg = q.mean_min_angle;
    s.seconds = seconds_since(t0);
  }

  /// Splits edges longer than 4/3 L (Eq. 1 metric).
  int split_long(double L) {
    const double Lmax = 4.0 / 3.0 * L;
    int count = 0;
    SplitOptions so;
    so.max_normal_angle_deg = o_.max_normal_angle_deg;
    for (int sweep = 0; sweep < 8; ++sweep) {
      int here = 0;
      const size_t n = mesh_.n_edges();  // edges created in this sweep wait for the next one
      for (size_t i = 0; i < n; ++i) {
        const EdgeHandle e(static_cast<int>(i));
        if (mesh_.status(e).deleted()) continue;
        if (metric_.length(mesh_, e) <= Lmax) continue;
        // Eq. 1 with omega > 0 on noisy normals: halving an edge does not halve the normal term,
        // so such edges would be split without end (bunny, omega 0.1: thousands of vertices per
        // pass). Edges already shorter than kMinSplitLength * L (Euclidean) are left alone.
        if (metric_.omega > 0 && mesh_.calc_edge_length(e) < kMinSplitLength * L) continue;
        if (split(mesh_, P_, e, ref_, so).is_valid()) ++here;
      }
      count += here;
      if (here == 0) break;
    }
    return count;
  }

  int collapse_short(double Lmin, double Lmax) {
    int count = 0;
    CollapseOptions co;
    co.metric = metric_;
    co.max_edge_length = Lmax;
    co.max_normal_angle_deg = o_.max_normal_angle_deg;
    co.max_surface_distance_length = max_dist_;
    co.surface = &ref_;
    for (int sweep = 0; sweep < 4; ++sweep) {
      int here = 0;
      for (auto e : mesh_.edges()) {
        if (mesh_.status(e).deleted()) continue;
        if (metric_.length(mesh_, e) >= Lmin) continue;
        if (collapse_edge(mesh_, P_, e, co).is_valid()) ++here;
      }
      count += here;
      if (here == 0) break;
    }
    mesh_.garbage_collection();
    return count;
  }

  int equalize_valences() {
    // flip(kValence) with cached valences (OpenMesh's valence() walks the 1-ring).
    int count = 0;
    FlipOptions fo;
    fo.criterion = FlipCriterion::kValence;
    fo.max_normal_angle_deg = o_.max_normal_angle_deg;
    fo.max_surface_distance_length = max_dist_;
    fo.surface = &ref_;
    val_.resize(mesh_.n_vertices());
    tgt_.resize(mesh_.n_vertices());
    for (auto v : mesh_.vertices()) {
      val_[v.idx()] = static_cast<int>(mesh_.valence(v));
      tgt_[v.idx()] = mesh_.is_boundary(v) ? 4 : 6;
    }
    for (auto e : mesh_.edges()) {
      if (mesh_.status(e).deleted() || mesh_.is_boundary(e) || P_.is_feature(mesh_, e)) continue;
      const HalfedgeHandle h0 = mesh_.halfedge_handle(e, 0), h1 = mesh_.halfedge_handle(e, 1);
      const int a = mesh_.from_vertex_handle(h0).idx(), b = mesh_.to_vertex_handle(h0).idx();
      const int c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h0)).idx();
      const int d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h1)).idx();
      const int before = std::abs(val_[a] - tgt_[a]) + std::abs(val_[b] - tgt_[b]) + std::abs(val_[c] - tgt_[c]) +
                         std::abs(val_[d] - tgt_[d]);
      const int after = std::abs(val_[a] - 1 - tgt_[a]) + std::abs(val_[b] - 1 - tgt_[b]) +
                        std::abs(val_[c] + 1 - tgt_[c]) + std::abs(val_[d] + 1 - tgt_[d]);
      if (after >= before || !is_flip_legal(mesh_, P_, e, fo)) continue;
      mesh_.flip(e);
      --val_[a];
      --val_[b];
      ++val_[c];
      ++val_[d];
      ++count;
    }
    return count;
  }

  int delaunay_flips() {
    int count = 0;
    FlipOptions fo;
    fo.criterion = FlipCriterion::kDelaunay;
    fo.max_normal_angle_deg = o_.max_normal_angle_deg;
    fo.max_surface_distance_length = max_dist_;
    fo.surface = &ref_;
    for (auto e : mesh_.edges())
      if (flip(mesh_, P_, e, fo)) ++count;
    return count;
  }

  int relax() {
    RelaxOptions ro;
    ro.metric = metric_;
    ro.damping = o_.relax_damping;
    ro.max_normal_angle_deg = o_.max_normal_angle_deg;
    ro.max_surface_distance_length = max_dist_;
    ro.fidelity_slack = kFidelitySlack * max_dist_;
    // Jacobi: all targets from the current positions, then move (each move is checked). Moves
    // go colour by colour (greedy colouring in index order, no two neighbours alike): a move
    // reads only its 1-ring, so the moves of one colour are independent and run in parallel,
    // and the result is the same for any thread count.
    const int nv = static_cast<int>(mesh_.n_vertices());
    targets_.resize(nv);
    parallel_for(threads_, nv, [&](int i) {
      targets_[i] = relaxation_target(mesh_, P_, VertexHandle(i), ro);
    });
    color_vertices();
    // Within a colour the moves are independent, so their order is free: sorted by the BVH leaf
    // order of the vertices' faces of M, consecutive moves query nearby (cached) parts of the BVH.
    // The result is the same as in index order.
    const SurfaceIndex& S = ref_.surface();
    for (std::vector<int>& group : colors_) {
      keyed_.clear();
      for (int i : group) keyed_.push_back({S.spatial_key(P_.loc(mesh_, VertexHandle(i)).face), i});
      std::sort(keyed_.begin(), keyed_.end());
      for (size_t k = 0; k < group.size(); ++k) group[k] = keyed_[k].second;
    }
    std::vector<char> moved(nv, 0);
    for (const std::vector<int>& group : colors_) {
      parallel_for(threads_, static_cast<int>(group.size()), [&](int k) {
        const VertexHandle v(group[k]);
        if (P_.kind(mesh_, v) == kFeatureCorner) {
          project_vertex(mesh_, P_, v, ref_);
          return;
        }
        moved[v.idx()] = move_vertex(mesh_, P_, v, targets_[v.idx()], ref_, ro, &mesh_.property(drift_, v));
      });
    }
    int count = 0;
    for (char c : moved) count += c;
    return count;
  }

  /// Greedy colouring of the live vertices in index order into colors_ (lists of vertex indices).
  void color_vertices() {
    std::vector<int> order;
    order.reserve(mesh_.n_vertices());
    for (auto v : mesh_.vertices()) order.push_back(v.idx());
    colors_ = greedy_colour_classes(static_cast<int>(mesh_.n_vertices()), order, [this](int i, auto&& visit) {
      for (auto u : mesh_.vv_range(VertexHandle(i))) visit(u.idx());
    });
  }

  const ReferenceSurface& ref_;
  const IsotropicOptions& o_;
  TriMesh mesh_;
  WorkingMeshProps P_;
  EdgeMetric metric_;
  std::vector<Vec3d> targets_;
  std::vector<int> val_, tgt_;
  // Drift accounts of RelaxOptions::fidelity_slack: a vertex property, so that garbage collection
  // after collapses moves each account with its vertex (split vertices start at 0).
  OpenMesh::VPropHandleT<double> drift_;
  std::vector<std::vector<int>> colors_;
  std::vector<std::pair<int, int>> keyed_;  // (spatial key, vertex) of one colour, reused
  int threads_ = 1;
  double noise_ = 0;
  double max_dist_ = 0;
};

void validate(const IsotropicOptions& o) {
  auto bad = [](const std::string& what) { throw UsageError("isotropic remeshing: " + what); };
  if (o.target_vertices < 0) bad("target_vertices must be >= 0");
  if (o.target_vertices != 0 && o.target_vertices < 4) bad("target_vertices must be at least 4");
  if (!(o.omega_rel_diag >= 0) || !std::isfinite(o.omega_rel_diag)) bad("omega must be a finite number >= 0");
  if (o.iterations < 0 || o.iterations > 1000) bad("iterations must be in [0, 1000]");
  if (o.correction_rounds < 0 || o.correction_iterations < 0 || o.final_iterations < 0)
    bad("round/iteration counts must be >= 0");
  if (!(o.tolerance > 0 && o.tolerance < 1)) bad("tolerance must be in (0, 1)");
  if (!(o.relax_damping > 0 && o.relax_damping <= 1)) bad("relax_damping must be in (0, 1]");
  if (!(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180)) bad("feature angle must be in [0, 180] degrees");
  if (!(o.max_normal_angle_deg > 0 && o.max_normal_angle_deg <= 180)) bad("max_normal_angle_deg must be in (0, 180]");
  if (!(o.max_surface_distance_rel_diag >= 0) || !std::isfinite(o.max_surface_distance_rel_diag)) bad("max_surface_distance_rel_diag must be >= 0");
  if (!(o.max_surface_distance_rel_edge >= 0) || !std::isfinite(o.max_surface_distance_rel_edge))
    bad("max_surface_distance_rel_edge must be >= 0");
}

}  // namespace

void to_json(nlohmann::json& j, const IsotropicPassStats& s) {
  j = nlohmann::json{{"round", s.round},
                     {"iteration", s.iteration},
                     {"target_length", s.target_length},
                     {"vertices", s.vertices},
                     {"faces", s.faces},
                     {"splits", s.splits},
                     {"collapses", s.collapses},
                     {"flips", s.flips},
                     {"relaxed", s.relaxed},
                     {"min_angle_deg", s.min_angle_deg},
                     {"mean_min_angle_deg", s.mean_min_angle_deg},
                     {"seconds", s.seconds}};
}

void to_json(nlohmann::json& j, const IsotropicStats& s) {
  j = nlohmann::json{{"input_vertices", s.input_vertices},
                     {"input_faces", s.input_faces},
                     {"target_vertices", s.target_vertices},
                     {"vertices", s.vertices},
                     {"faces", s.faces},
                     {"diagonal", s.diagonal},
                     {"omega_abs", s.omega_abs},
                     {"metric_area", s.metric_area},
                     {"initial_length", s.initial_length},
                     {"final_length", s.final_length},
                     {"feature_edges", s.feature_edges},
                     {"corners", s.corners},
                     {"min_angle_deg", s.min_angle_deg},
                     {"mean_min_angle_deg", s.mean_min_angle_deg},
                     {"fraction_below_30deg", s.fraction_below_30deg},
                     {"surface_noise", s.surface_noise},
                     {"seconds", s.seconds},
                     {"passes", s.passes}};
}

double metric_area(const ReferenceSurface& ref, double omega_abs) {
  const TriMesh& m = ref.mesh();
  const SurfaceIndex& S = ref.surface();
  double area = 0;
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    std::array<Eigen::Matrix<double, 6, 1>, 3> q;
    int k = 0;
    for (auto v : m.fv_range(f)) {
      const Vec3d p = m.point(v), n = S.vertex_normal(v) * omega_abs;
      q[k++] << p[0], p[1], p[2], n[0], n[1], n[2];
    }
    const auto e1 = q[1] - q[0], e2 = q[2] - q[0];
    const double g = e1.squaredNorm() * e2.squaredNorm() - std::pow(e1.dot(e2), 2);
    area += 0.5 * std::sqrt(std::max(0.0, g));  // Gram determinant: area of a triangle in R^6
  }
  return area;
}

NoiseEstimate estimate_surface_noise(const ReferenceSurface& ref) {
  const TriMesh& m = ref.mesh();
  const SurfaceIndex& S = ref.surface();
  const int nv = static_cast<int>(m.n_vertices());
  const int stride = std::max(1, nv / kNoiseSamples);
  std::vector<double> sigmas, per_edge;
  std::vector<int> mark(nv, -1);
  std::vector<VertexHandle> ring;
  for (int i = 0; i < nv; i += stride) {
    const VertexHandle v(i);
    if (m.status(v).deleted() || m.is_boundary(v)) continue;
    // The 2-ring of v (v excluded).
    ring.clear();
    mark[i] = i;
    for (auto a : m.vv_range(v))
      if (mark[a.idx()] != i) mark[a.idx()] = i, ring.push_back(a);
    const size_t first = ring.size();
    for (size_t k = 0; k < first; ++k)
      for (auto b : m.vv_range(ring[k]))
        if (mark[b.idx()] != i) mark[b.idx()] = i, ring.push_back(b);
    constexpr int kTerms = 6;  // z = a x^2 + b xy + c y^2 + d x + e y + f
    if (static_cast<int>(ring.size()) < 2 * kTerms) continue;
    Vec3d n = S.vertex_normal(v);
    if (!(n.norm() > 0)) continue;
    n /= n.norm();
    Vec3d t = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
    t -= n * OpenMesh::dot(n, t);
    t /= t.norm();
    const Vec3d u = OpenMesh::cross(n, t);
    Eigen::MatrixXd A(ring.size() + 1, kTerms);
    Eigen::VectorXd z(ring.size() + 1);
    const Vec3d& p0 = m.point(v);
    for (size_t k = 0; k <= ring.size(); ++k) {
      const Vec3d d = (k < ring.size() ? m.point(ring[k]) : p0) - p0;
      const double x = OpenMesh::dot(d, t), y = OpenMesh::dot(d, u);
      A.row(static_cast<int>(k)) << x * x, x * y, y * y, x, y, 1.0;
      z[static_cast<int>(k)] = OpenMesh::dot(d, n);
    }
    const Eigen::VectorXd c = A.colPivHouseholderQr().solve(z);
    const double sigma2 = (A * c - z).squaredNorm() / static_cast<double>(A.rows() - kTerms);
    // A clean polygonal surface deviates from any smooth fit by its facets' chord error
    // e^2 kappa / 8 (e: v's mean edge length, kappa: the fit's largest normal curvature, from
    // II = 2 [[a, b/2], [b/2, c]]): that much of the residual is the input's resolution, not noise.
    const double mean = c[0] + c[2], diff = c[0] - c[2];
    const double kappa = std::abs(mean) + std::sqrt(diff * diff + c[1] * c[1]);
    double e = 0;
    int ne = 0;
    for (auto w : m.vv_range(v)) e += (m.point(w) - p0).norm(), ++ne;
    e /= std::max(1, ne);
    const double facet = e * e * kappa / 8.0;
    sigmas.push_back(std::sqrt(std::max(0.0, sigma2 - facet * facet)));
    // Noise of half an edge makes the fit's curvature anything (hundreds of radians per edge) and
    // its chord error swallows the residual; a surface the mesh resolves turns by less than a
    // radian per edge.
    if (e > 0) {
      const double resolved = e * std::min(kappa * e, 1.0) / 8.0;
      per_edge.push_back(std::sqrt(std::max(0.0, sigma2 - resolved * resolved)) / e);
    }
  }
  // Lower quartiles: noise is everywhere, while what a quadric misses on a clean surface (creases,
  // corners, fillets narrower than the 2-ring) is confined to parts of it.
  auto lower_quartile = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const size_t q = v.size() / 4;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(q), v.end());
    return v[q];
  };
  NoiseEstimate est;
  est.sigma = lower_quartile(sigmas);
  est.sigma_per_edge = lower_quartile(per_edge);
  return est;
}

double surface_noise(const ReferenceSurface& ref) { return estimate_surface_noise(ref).sigma; }

double estimate_edge_length(const TriMesh& input, const IsotropicOptions& options) {
  // Euclidean estimate (the metric one needs the surface index): A = (sqrt(3)/2) N L^2.
  double area = 0;
  for (auto f : input.faces())
    if (!input.status(f).deleted()) area += input.calc_face_area(f);
  const int N = options.target_vertices > 0 ? options.target_vertices : static_cast<int>(input.n_vertices());
  return std::sqrt(2.0 * area / (std::sqrt(3.0) * std::max(1, N)));
}

ReferenceOptions reference_at_scale(ReferenceOptions ro, const IsotropicOptions& options, double L) {
  if (ro.min_curve_length <= 0 && options.min_feature_curve_rel_edge > 0)
    ro.min_curve_length = options.min_feature_curve_rel_edge * L;
  if (ro.corner_scale_length <= 0) ro.corner_scale_length = options.corner_scale_rel_edge * L;
  if (ro.min_crease_spacing_length <= 0 && options.min_crease_spacing_rel_edge >= 0)
    ro.min_crease_spacing_length = options.min_crease_spacing_rel_edge * L;
  if (ro.min_corner_spacing_length <= 0 && options.min_corner_spacing_rel_edge >= 0)
    ro.min_corner_spacing_length = options.min_corner_spacing_rel_edge * L;
  ro.crease_spacing_if_part = ro.crease_spacing_if_part || options.min_crease_spacing_rel_edge < 0;
  ro.corner_spacing_if_part = ro.corner_spacing_if_part || options.min_corner_spacing_rel_edge < 0;
  if (ro.part_edge_length <= 0) ro.part_edge_length = L;
  return ro;
}

ReferenceOptions reference_options(const TriMesh& input, const IsotropicOptions& options) {
  ReferenceOptions ro;
  ro.features.angle_deg = options.feature_angle_deg;
  ro.features.boundaries_are_features = options.boundaries_are_features;
  ro.curve_corner_angle_deg = options.curve_corner_angle_deg;
  return reference_at_scale(ro, options, estimate_edge_length(input, options));
}

namespace {
/// The reference options of a noisy input for target edge length L (build_reference's rules).
/// `edge_noise`: the noise exceeds kNoisePerEdge of M's edges. Detail at the vertex scale that
/// only the fidelity rule reads as noise (a cow's or an armadillo's skin) keeps M's triangle
/// normals for the flipped-face test, and frays no crease: the orientation normals and the crease
/// spacing are for noise at the edges' scale only.
ReferenceOptions noisy_reference_options(ReferenceOptions ro, const IsotropicOptions& options, double L,
                                         bool edge_noise) {
  ro.features.scale_length = L;
  ro.max_curve_turn_deg = kNoisyCurveTurnDeg;
  ro.curve_turn_spacing_length = L;
  ro.min_network_length = kNoisyMinNetworkRelEdge * L;
  if (!edge_noise) {
    ro.orientation_smoothing_length = ro.orientation_min_cosine = 0.0;
    return ro;
  }
  if (options.min_crease_spacing_rel_edge < 0) ro.min_crease_spacing_length = kNoisyCreaseSpacingRelEdge * L;
  ro.orientation_smoothing_length = L;
  ro.orientation_min_cosine = kNoisyOrientationMinCosine;
  return ro;
}

/// A clean input's reference: `ref` (the dihedral test between two triangles) on a machined part,
/// where the output is not coarser than M's edges, or where M has no interior feature edge; else
/// its features detected again with the test at kOrganicFeatureScale × (L − e), on its BVH, and
/// the networks shorter than kOrganicShortNetworkRelEdge × L dropped, shortest first, while their
/// ends exceed kOrganicNetworkEndsPerCageVertex of the output's vertices (about area / L² times
/// options.output_vertices_per_cage_vertex).
std::unique_ptr<ReferenceSurface> organic_reference(const TriMesh& input, ReferenceOptions ro,
                                                    const IsotropicOptions& options, double L,
                                                    std::unique_ptr<ReferenceSurface> ref) {
  const Features& F = ref->features();
  if (ref->reads_as_part() || F.num_feature_edges <= F.num_boundary_edges) return ref;
  const double r = kOrganicFeatureScale * (L - mean_edge_length(input));
  if (!(r > 0)) return ref;
  ro.features.scale_length = r;
  ro.short_network_length = kOrganicShortNetworkRelEdge * L;
  const double output_vertices = options.output_vertices_per_cage_vertex * ref->area() / (L * L);
  ro.max_network_ends = std::max(1, static_cast<int>(kOrganicNetworkEndsPerCageVertex * output_vertices));
  return std::make_unique<ReferenceSurface>(std::move(ref), ro);
}
}  // namespace

std::unique_ptr<ReferenceSurface> build_reference(const TriMesh& input, ReferenceOptions ro,
                                                  const IsotropicOptions& options, double L, bool* noisy,
                                                  const NoisyInputMesh& noisy_mesh) {
  if (noisy) *noisy = false;
  if (ro.features.scale_length <= 0 && options.feature_scale_rel_edge >= 0)
    ro.features.scale_length = options.feature_scale_rel_edge * L;
  if (ro.features.scale_length > 0 || options.feature_scale_rel_edge >= 0)
    return std::make_unique<ReferenceSurface>(input, ro);
  auto ref = std::make_unique<ReferenceSurface>(input, ro);
  const NoiseEstimate noise = estimate_surface_noise(*ref);
  // The noise sets the fidelity limit, or it tilts M's triangles so much that their dihedrals
  // are noise whatever the limit.
  const bool sets_limit = options.max_surface_distance_rel_diag > 0 &&
                          kNoiseSigmas * noise.sigma > std::max(options.max_surface_distance_rel_diag * ref->diagonal(),
                                                                options.max_surface_distance_rel_edge * L);
  if (!sets_limit && !(noise.sigma_per_edge > kNoisePerEdge))
    return organic_reference(input, std::move(ro), options, L, std::move(ref));
  if (noisy) *noisy = true;
  const ReferenceOptions nro =
      noisy_reference_options(std::move(ro), options, L, noise.sigma_per_edge > kNoisePerEdge);
  const TriMesh* mesh = noisy_mesh ? noisy_mesh(noise) : nullptr;
  return std::make_unique<ReferenceSurface>(mesh ? *mesh : input, nro);
}

IsotropicResult isotropic_remesh(const TriMesh& input, const IsotropicOptions& options, Progress* progress) {
  validate(options);
  if (input.n_faces() == 0) throw InputError("isotropic remeshing: the input mesh has no faces");
  const auto ref = build_reference(input, reference_options(input, options), options,
                                   estimate_edge_length(input, options));
  return isotropic_remesh(*ref, options, progress);
}

IsotropicResult isotropic_remesh(const ReferenceSurface& ref, const IsotropicOptions& o, Progress* progress) {
  validate(o);
  const TriMesh& M = ref.mesh();
  if (M.n_faces() == 0) throw InputError("isotropic remeshing: the input mesh has no faces");
  const auto t0 = Clock::now();
  IsotropicResult result;
  IsotropicStats& st = result.stats;
  st.input_vertices = static_cast<int>(M.n_vertices());
  st.input_faces = static_cast<int>(M.n_faces());
  st.diagonal = ref.diagonal();
  st.omega_abs = o.omega_rel_diag * ref.diagonal();
  st.metric_area = metric_area(ref, st.omega_abs);

  // Target count and initial length: A = (sqrt(3)/2) N L^2 for equilateral triangles (F = 2N).
  int N = o.target_vertices;
  double L = 0;
  if (N > 0) {
    // The split/collapse band [4/5 L, 4/3 L] leaves edges shorter than L on average: calibrated
    // (kLengthCalibration), the main iterations land within ~2% of N instead of ~9% above it,
    // which saves most correction rounds.
    L = kLengthCalibration * std::sqrt(2.0 * st.metric_area / (std::sqrt(3.0) * N));
  } else {
    N = st.input_vertices;
    L = std::sqrt(2.0 * st.metric_area / (std::sqrt(3.0) * N));
  }
  st.target_vertices = N;
  st.initial_length = L;
  if (!(L > 0) || !std::isfinite(L)) throw InputError("isotropic remeshing: the input mesh has zero area");

  const bool count_control = N > 0 && o.target_vertices > 0;
  const int total = o.iterations + (count_control ? o.correction_rounds * o.correction_iterations + 1 : 0) +
                    o.final_iterations;
  progress_stage(progress, "isotropic remeshing", total);

  st.surface_noise = surface_noise(ref);
  Remesher R(ref, o, st.surface_noise);
  auto record = [&](IsotropicPassStats s, int round, int it) {
    s.round = round;
    s.iteration = it;
    st.passes.push_back(s);
    progress_advance(progress, 1);
    if (progress) {
      char text[64];
      if (N > 0) std::snprintf(text, sizeof text, "V %d/%d", s.vertices, N);
      else std::snprintf(text, sizeof text, "V %d", s.vertices);
      progress->detail(text);
    }
  };

  for (int it = 0; it < o.iterations; ++it) record(R.iterate(L, true), 0, it);

  if (count_control) {
    // §3.2 resolution control: correct L by (V/N)^gain until within tolerance. The first round
    // uses kCorrectionGain; later rounds a secant estimate of the response, gain = 1 / -(d log V /
    // d log L), clamped: with omega > 0 the response is steep and a fixed gain oscillates (bunny,
    // omega 0.1: 1300 <-> 3400 vertices for 2000).
    double prev_L = 0, prev_V = 0;
    for (int round = 1; round <= o.correction_rounds; ++round) {
      const int V = static_cast<int>(R.mesh().n_vertices());
      if (std::abs(V - N) <= 0.5 * o.tolerance * N) break;
      double gain = kCorrectionGain;
      if (prev_L > 0 && prev_L != L && prev_V > 0 && prev_V != V) {
        const double slope = std::log(V / prev_V) / std::log(L / prev_L);  // negative when sane
        if (slope < 0) gain = std::clamp(-1.0 / slope, 0.1, kCorrectionGain);
      }
      prev_L = L;
      prev_V = V;
      L *= std::pow(static_cast<double>(V) / N, gain);
      for (int it = 0; it < o.correction_iterations; ++it) record(R.iterate(L, true), round, it);
    }
    // Count fix: the last local changes bring |V - N| within 1% (well inside the tolerance).
    record(R.fix_count(N, std::min(0.01, o.tolerance / 3), L), -1, 0);
  }
  for (int it = 0; it < o.final_iterations; ++it) record(R.iterate(L, false), -1, it + 1);

  TriMesh& out = R.mesh();
  out.garbage_collection();
  const WorkingMeshProps P = WorkingMeshProps::get(out);
  st.vertices = static_cast<int>(out.n_vertices());
  st.faces = static_cast<int>(out.n_faces());
  for (auto e : out.edges()) st.feature_edges += P.is_feature(out, e);
  for (auto v : out.vertices()) st.corners += P.kind(out, v) == kFeatureCorner;
  const Quality q = quality(out);
  st.min_angle_deg = q.min_angle;
  st.mean_min_angle_deg = q.mean_min_angle;
  st.fraction_below_30deg = q.below30;
  st.final_length = L;
  st.seconds = seconds_since(t0);
  result.mesh = std::move(out);
  return result;
}

}  // namespace qc

#include "remesh/cross_field.h"

#include "core/errors.h"
#include "core/parallel.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>

namespace qc {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

double now_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

/// Wraps an angle to (−π, π].
double wrap_pi(double a) {
  a = std::fmod(a + M_PI, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - M_PI;
}
double wrap_2pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a;
}

Vec3d any_perpendicular(const Vec3d& n) {
  Vec3d a = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  Vec3d t = OpenMesh::cross(n, a);
  double l = t.norm();
  return l > 0 ? t / l : Vec3d(1, 0, 0);
}

/// Rotation of a frame's x by k quarter turns about n: 0 x, 1 y, 2 −x, 3 −y.
inline Vec3d rotated_x(const Frame& F, int k) {
  switch (k & 3) {
    case 0: return F.x;
    case 1: return F.y;
    case 2: return -F.x;
    default: return -F.y;
  }
}

/// The first outgoing halfedge h_0 of v's polar coordinates (Connection): at a boundary vertex the
/// one after the boundary gap, so that the ccw sweep ends at the boundary halfedge; invalid for an
/// isolated or deleted vertex.
HalfedgeHandle first_halfedge(const TriMesh& M, VertexHandle v) {
  HalfedgeHandle h0 = M.halfedge_handle(v);
  if (!h0.is_valid() || M.status(v).deleted()) return HalfedgeHandle();
  if (M.is_boundary(v)) {
    HalfedgeHandle hb = h0;
    for (auto h : M.voh_range(v))
      if (M.is_boundary(h)) {
        hb = h;
        break;
      }
    h0 = M.opposite_halfedge_handle(M.prev_halfedge_handle(hb));
  }
  return h0;
}

/// θ of direction angle ps (tangent-plane angle in [0, 2π)) at a vertex whose sectors start at
/// the tangent-plane angles psi and scaled angles theta (each followed implicitly by 2π): the
/// piecewise linear map of Connection.
double sector_angle(const std::vector<double>& theta, const std::vector<double>& psi, double ps) {
  const int e = static_cast<int>(psi.size());
  for (int k = 0; k < e; ++k) {
    double p0 = psi[k], p1 = k + 1 < e ? psi[k + 1] : kTwoPi;
    if (ps >= p0 && (ps < p1 || k + 1 == e)) {
      double t0 = theta[k], t1 = k + 1 < e ? theta[k + 1] : kTwoPi;
      double t = p1 > p0 ? (ps - p0) / (p1 - p0) : 0.0;
      return t0 + t * (t1 - t0);
    }
  }
  return ps;
}

/// Discrete Levi-Civita connection of Knöppel et al. 2013 on the vertex tangent planes.
/// Each vertex v gets polar coordinates: outgoing halfedges h_0..h_{d-1} in ccw order get the
/// "scaled" angles θ_k (cumulative corner angles × 2π/Θ_v, or × π/Θ_v at boundary vertices, whose
/// gap sector then spans [π, 2π)), and tangent-plane angles ψ_k (projection onto the plane of the
/// vertex normal, basis e1 = projection of h_0). A tangent direction is mapped from ψ to θ
/// piecewise linearly per sector.
/// Built in two steps, so that the per-halfedge part is not alive during the smoothing's solve:
/// the constructor sets the tangent bases (all the smoothing reads; n refers to the caller's
/// normals, which must outlive the connection); intrinsic() walks every ring again for the θ of
/// each halfedge, the face curvatures and the θ of each vertex's field direction (the sectors
/// themselves are not kept).
struct Connection {
  const std::vector<Vec3d>& n;
  std::vector<Vec3d> e1, e2;
  std::vector<double> he_theta;  // per halfedge: θ of the halfedge at its from-vertex (intrinsic())
  std::vector<double> face_K;    // per face: Σ scaled corner angles − π, Gauss-Bonnet exact (intrinsic())

  Connection(const TriMesh& M, const std::vector<Vec3d>& normals) : n(normals) {
    const int nv = static_cast<int>(M.n_vertices());
    e1.assign(nv, Vec3d(1, 0, 0));
    e2.assign(nv, Vec3d(0, 1, 0));
    for (int vi = 0; vi < nv; ++vi) {
      const VertexHandle v(vi);
      const Vec3d nv3 = n[vi];
      const HalfedgeHandle h0 = first_halfedge(M, v);
      if (h0.is_valid()) {
        Vec3d d0 = M.point(M.to_vertex_handle(h0)) - M.point(v);
        d0 -= OpenMesh::dot(d0, nv3) * nv3;
        double l = d0.norm();
        e1[vi] = l > 1e-300 ? d0 / l : any_perpendicular(nv3);
      } else {
        e1[vi] = any_perpendicular(nv3);
      }
      e2[vi] = OpenMesh::cross(nv3, e1[vi]);
    }
  }

  /// Sets he_theta and face_K, and phi[v] = the scaled angle θ of frames[v].x at v.
  void intrinsic(const TriMesh& M, const std::vector<Frame>& frames, std::vector<double>& phi) {
    const int nv = static_cast<int>(M.n_vertices());
    he_theta.assign(M.n_halfedges(), 0.0);
    std::vector<double> scale(nv, 1.0);
    std::vector<HalfedgeHandle> ring;
    std::vector<double> alpha, theta, psi;
    for (int vi = 0; vi < nv; ++vi) {
      VertexHandle v(vi);
      ring.clear();
      alpha.clear();
      theta.clear();
      psi.clear();
      const HalfedgeHandle h0 = first_halfedge(M, v);
      if (h0.is_valid()) {
        const bool boundary = M.is_boundary(v);
        HalfedgeHandle h = h0;
        const Vec3d p = M.point(v);
        for (int guard = 0; guard < 1 << 20; ++guard) {
          ring.push_back(h);
          if (M.is_boundary(h)) break;  // reached the boundary halfedge (boundary vertex)
          HalfedgeHandle nh = M.opposite_halfedge_handle(M.prev_halfedge_handle(h));
          Vec3d a = M.point(M.to_vertex_handle(h)) - p, b = M.point(M.to_vertex_handle(nh)) - p;
          alpha.push_back(std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b)));
          h = nh;
          if (h == h0) break;
        }
        double total = 0;
        for (double a : alpha) total += a;
        const double target = boundary ? M_PI : kTwoPi;
        scale[vi] = total > 1e-300 ? target / total : 1.0;
        // θ per outgoing halfedge.
        double acc = 0;
        for (size_t k = 0; k < ring.size(); ++k) {
          theta.push_back(acc);
          he_theta[ring[k].idx()] = acc;
          if (k < alpha.size()) acc += alpha[k] * scale[vi];
        }
        // ψ in the tangent basis.
        bool monotone = true;
        double prev = -1;
        for (size_t k = 0; k < ring.size(); ++k) {
          Vec3d d = M.point(M.to_vertex_handle(ring[k])) - p;
          double ang = k == 0 ? 0.0 : wrap_2pi(std::atan2(OpenMesh::dot(d, e2[vi]), OpenMesh::dot(d, e1[vi])));
          if (!(ang > prev + 1e-9)) monotone = false;
          prev = ang;
          psi.push_back(ang);
        }
        if (prev > kTwoPi - 1e-9) monotone = false;
        if (!monotone) psi = theta;  // folded projection: the intrinsic angles as tangent-plane angles
      } else {
        theta.push_back(0.0);
        psi.push_back(0.0);
      }
      const Vec3d& d = frames[vi].x;
      phi[vi] = sector_angle(theta, psi, wrap_2pi(std::atan2(OpenMesh::dot(d, e2[vi]), OpenMesh::dot(d, e1[vi]))));
    }
    face_K.assign(M.n_faces(), 0.0);
    for (auto f : M.faces()) {
      double s = 0;
      for (auto h : M.fh_range(f)) {
        // corner at to-vertex of h: between next(h) and opposite(h)
        VertexHandle v = M.to_vertex_handle(h);
        Vec3d a = M.point(M.to_vertex_handle(M.next_halfedge_handle(h))) - M.point(v);
        Vec3d b = M.point(M.from_vertex_handle(h)) - M.point(v);
        s += std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b)) * scale[v.idx()];
      }
      face_K[f.idx()] = s - M_PI;
    }
  }

  /// Transport angle across halfedge h (i -> j): a direction at angle φ at i is φ + ρ at j.
  double rho(const TriMesh& M, HalfedgeHandle h) const {
    return he_theta[M.opposite_halfedge_handle(h).idx()] + M_PI - he_theta[h.idx()];
  }
};

/// Frame with x projected to n and y = n × x.
Frame orthonormalised(Frame F) {
  double ln = F.n.norm();
  F.n = ln > 1e-300 ? F.n / ln : Vec3d(0, 0, 1);
  F.x -= OpenMesh::dot(F.x, F.n) * F.n;
  double lx = F.x.norm();
  F.x = lx > 1e-300 ? F.x / lx : any_perpendicular(F.n);
  F.y = OpenMesh::cross(F.n, F.x);
  return F;
}

/// Per-face index (quarter turns) of a field given by scaled angles φ per vertex.
void find_singularities(const TriMesh& M, const Connection& C, const std::vector<double>& phi,
                        std::vector<Singularity>& out) {
  out.clear();
  for (auto f : M.faces()) {
    double s = 0;
    Vec3d c(0, 0, 0);
    for (auto h : M.fh_range(f)) {
      int i = M.from_vertex_handle(h).idx(), j = M.to_vertex_handle(h).idx();
      s += wrap_pi(4.0 * phi[j] - 4.0 * phi[i] - 4.0 * C.rho(M, h));
      c += M.point(M.to_vertex_handle(h));
    }
    int index = static_cast<int>(std::lround((s + 4.0 * C.face_K[f.idx()]) / kTwoPi));
    if (index != 0) out.push_back({f, index, c / 3.0});
  }
}

/// Builds the evaluator tables (§3.1 64-permutation consistency) and singularities (C's intrinsic
/// part is built here).
void finish_field(const TriMesh& M, Connection& C, CrossField& cf, std::vector<Frame>& frames,
                  std::vector<std::array<int, 3>>& fverts, std::vector<std::uint8_t>& codes,
                  std::vector<Singularity>& sings) {
  const size_t nf = M.n_faces();
  fverts.assign(nf, {0, 0, 0});
  codes.assign(nf, 0);
  for (auto f : M.faces()) {
    std::array<int, 3> vi{};
    int c = 0;
    for (auto v : M.fv_range(f)) {
      if (c < 3) vi[c] = v.idx();
      ++c;
    }
    fverts[f.idx()] = vi;
    const Frame& Fi = frames[vi[0]];
    const Frame& Fj = frames[vi[1]];
    const Frame& Fk = frames[vi[2]];
    // consistency(D_i, D_j, D_k) = D_i·D_j + D_j·D_k + D_k·D_i over all 4^3 choices (§3.1).
    double best = -1e300;
    std::uint8_t best_code = 0;
    for (int a = 0; a < 4; ++a) {
      Vec3d Di = rotated_x(Fi, a);
      for (int b = 0; b < 4; ++b) {
        Vec3d Dj = rotated_x(Fj, b);
        double dij = OpenMesh::dot(Di, Dj);
        for (int k = 0; k < 4; ++k) {
          Vec3d Dk = rotated_x(Fk, k);
          double cons = dij + OpenMesh::dot(Dj, Dk) + OpenMesh::dot(Dk, Di);
          if (cons > best + 1e-12) {
            best = cons;
            best_code = static_cast<std::uint8_t>(a | (b << 2) | (k << 4));
          }
        }
      }
    }
    codes[f.idx()] = best_code;
  }
  std::vector<double> phi(frames.size());
  C.intrinsic(M, frames, phi);
  find_singularities(M, C, phi, sings);
  (void)cf;
}

/// Feature edges used as hard constraints, and corners cut out of the smoothness term.
struct AcceptedFeatures {
  std::vector<char> edge;    // per edge: feature edge of an accepted chain
  std::vector<char> corner;  // per vertex: corner with >= 2 accepted feature edges
};

AcceptedFeatures accept_features(const TriMesh& M, const Features& features, const CrossFieldOptions& options) {
  const int nv = static_cast<int>(M.n_vertices());
  AcceptedFeatures out{std::vector<char>(M.n_edges(), 0), std::vector<char>(nv, 0)};
  std::vector<char>& is_corner = out.corner;
    // Feature chains: maximal runs of feature edges joined at curve vertices (kind 1). Short
    // chains of non-boundary edges are dihedral-angle noise (scans): not constrained.
    const int ne = static_cast<int>(M.n_edges());
    std::vector<int> chain(ne, -1), chain_len, chain_boundary;
    std::vector<int> stack;
    for (int e0 = 0; e0 < ne; ++e0) {
      if (!features.edge[e0] || chain[e0] >= 0) continue;
      const int id = static_cast<int>(chain_len.size());
      chain_len.push_back(0);
      chain_boundary.push_back(0);
      stack.assign(1, e0);
      chain[e0] = id;
      while (!stack.empty()) {
        int e = stack.back();
        stack.pop_back();
        ++chain_len[id];
        if (features.boundary[e]) chain_boundary[id] = 1;
        auto h = M.halfedge_handle(EdgeHandle(e), 0);
        for (VertexHandle w : {M.from_vertex_handle(h), M.to_vertex_handle(h)}) {
          if (features.vertex[w.idx()] != kOnFeatureCurve) continue;
          for (auto e2 : M.ve_range(w))
            if (features.edge[e2.idx()] && chain[e2.idx()] < 0) {
              chain[e2.idx()] = id;
              stack.push_back(e2.idx());
            }
        }
      }
    }
    // Turning angle at each curve vertex, averaged per chain: real creases are smooth curves,
    // noise chains zigzag through the triangulation.
    std::vector<double> turn_sum(chain_len.size(), 0.0);
    std::vector<int> turn_cnt(chain_len.size(), 0);
    for (int vi = 0; vi < nv; ++vi) {
      if (features.vertex[vi] != kOnFeatureCurve) continue;
      Vec3d d[2];
      int k = 0, id = -1;
      for (auto h : M.voh_range(VertexHandle(vi))) {
        if (!features.is_feature(M.edge_handle(h)) || k >= 2) continue;
        id = chain[M.edge_handle(h).idx()];
        d[k++] = (M.point(M.to_vertex_handle(h)) - M.point(VertexHandle(vi))).normalized();
      }
      if (k != 2 || id < 0) continue;
      turn_sum[id] += std::acos(std::clamp(-OpenMesh::dot(d[0], d[1]), -1.0, 1.0)) * 180.0 / M_PI;
      ++turn_cnt[id];
    }
    auto accepted = [&](int id) {
      return id >= 0 && (chain_boundary[id] || (chain_len[id] >= options.min_feature_chain_edges &&
                                                turn_sum[id] <= options.max_feature_chain_turn_deg * std::max(1, turn_cnt[id])));
    };
    // Corners of accepted chains carry no direction (cone points of the field): they are cut out
    // of the smoothness term so that they do not twist the field on the adjacent faces.
    for (int vi = 0; vi < nv; ++vi) {
      if (features.vertex[vi] != kFeatureCorner) continue;
      int n_acc = 0;
      for (auto e : M.ve_range(VertexHandle(vi)))
        if (features.edge[e.idx()] && accepted(chain[e.idx()])) ++n_acc;
      if (n_acc >= 2) is_corner[vi] = 1;
    }
  for (int e = 0; e < ne; ++e)
    if (features.edge[e] && accepted(chain[e])) out.edge[e] = 1;
  return out;
}

}  // namespace

CrossField CrossField::from_vertex_frames(const TriMesh& M, std::vector<Frame> frames) {
  if (frames.size() != M.n_vertices())
    throw UsageError("CrossField::from_vertex_frames: " + std::to_string(frames.size()) +
                     " frames for " + std::to_string(M.n_vertices()) + " vertices");
  CrossField cf;
  cf.mesh_ = &M;
  std::vector<Vec3d> normals(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i] = orthonormalised(frames[i]);
    normals[i] = frames[i].n;
  }
  Connection C(M, normals);
  finish_field(M, C, cf, frames, cf.face_vertices_, cf.face_codes_, cf.singularities_);
  cf.frames_ = std::move(frames);
  return cf;
}

Frame CrossField::frame_at(const SurfaceLocation& loc) const {
  const int f = loc.face.idx();
  const std::array<int, 3>& vi = face_vertices_[f];
  const std::uint8_t code = face_codes_[f];
  const Frame& F0 = frames_[vi[0]];
  const Frame& F1 = frames_[vi[1]];
  const Frame& F2 = frames_[vi[2]];
  const double b0 = loc.bary[0], b1 = loc.bary[1], b2 = loc.bary[2];
  Vec3d D0 = rotated_x(F0, code & 3), D1 = rotated_x(F1, (code >> 2) & 3), D2 = rotated_x(F2, (code >> 4) & 3);
  Frame out;
  out.n = b0 * F0.n + b1 * F1.n + b2 * F2.n;
  double ln = out.n.norm();
  // Largest weight corner, for the degenerate fallbacks.
  const int m = (b0 >= b1 && b0 >= b2) ? 0 : (b1 >= b2 ? 1 : 2);
  const Frame& Fm = m == 0 ? F0 : (m == 1 ? F1 : F2);
  const Vec3d& Dm = m == 0 ? D0 : (m == 1 ? D1 : D2);
  out.n = ln > 1e-12 ? out.n / ln : Fm.n;
  // §3.1 blends the permuted X and sets Y = Z × X. We blend X and the permuted Y = n_c × D_c
  // (rotated back by −90° about the interpolated normal) together: x ∝ ΣbD − n × Σb(n_c × D_c).
  // This equals 2ΣbD when the corner normals agree, and makes the result independent of which of
  // the four global rotations of the triplet the 64-search picked, so frames evaluated on a shared
  // edge from its two faces coincide exactly.
  const Vec3d X = b0 * D0 + b1 * D1 + b2 * D2;
  const Vec3d Y = b0 * OpenMesh::cross(F0.n, D0) + b1 * OpenMesh::cross(F1.n, D1) + b2 * OpenMesh::cross(F2.n, D2);
  out.x = X - OpenMesh::cross(out.n, Y);
  out.x -= OpenMesh::dot(out.x, out.n) * out.n;
  double lx = out.x.norm();
  if (lx < 1e-9) {
    out.x = Dm - OpenMesh::dot(Dm, out.n) * out.n;
    lx = out.x.norm();
    if (lx < 1e-12) {
      out.x = any_perpendicular(out.n);
      lx = 1.0;
    }
  }
  out.x /= lx;
  out.y = OpenMesh::cross(out.n, out.x);
  return out;
}

int CrossField::index_sum() const {
  int s = 0;
  for (const auto& x : singularities_) s += x.index;
  return s;
}

std::array<std::uint8_t, 3> CrossField::face_permutation(FaceHandle f) const {
  std::uint8_t c = face_codes_[f.idx()];
  return {static_cast<std::uint8_t>(c & 3), static_cast<std::uint8_t>((c >> 2) & 3),
          static_cast<std::uint8_t>((c >> 4) & 3)};
}

namespace {

using cd = std::complex<double>;

// The field is represented in each vertex tangent plane's basis (e1, e2) (angle ψ) and moved
// between vertices by the minimal rotation of their normals (extrinsic discrete Levi-Civita
// transport). Unlike the intrinsic corner-angle connection (used for the exact index count), it
// does not see the Gaussian-curvature noise of scanned meshes, so smoothing does not twist the
// field away from the (extrinsic) principal directions.
double psi_of(const Connection& C, int v, const Vec3d& d) {
  return std::atan2(OpenMesh::dot(d, C.e2[v]), OpenMesh::dot(d, C.e1[v]));
}
Vec3d dir_of(const Connection& C, int v, double psi) { return std::cos(psi) * C.e1[v] + std::sin(psi) * C.e2[v]; }
// A direction at angle ψ at i arrives at angle ψ + transport(i, j) at j.
double transport(const Connection& C, int i, int j) {
  const Vec3d& a = C.n[i];
  const Vec3d& b = C.n[j];
  const Vec3d& e = C.e1[i];
  Vec3d axis = OpenMesh::cross(a, b);
  double c = OpenMesh::dot(a, b);
  Vec3d r = c > -0.999 ? e * c + OpenMesh::cross(axis, e) + axis * (OpenMesh::dot(axis, e) / (1.0 + c)) : e;
  return psi_of(C, j, r);
}

// Data term u0 and weights W of the §3.1 smoothing (Knöppel et al. 2013 with alignment weights),
// per vertex; phi0 = ψ of the principal minimum direction.
struct DataTerm {
  std::vector<double> area, phi0, W;
  std::vector<cd> u0;
  double h2 = 0;
  int guide_vertices = 0;
};

DataTerm vertex_areas(const TriMesh& M, const PrincipalFrames& pf) {
  const int nv = static_cast<int>(M.n_vertices());
  DataTerm D;
  D.area.assign(nv, 0.0);
  for (auto f : M.faces()) {
    auto h = M.halfedge_handle(f);
    const Vec3d& a = M.point(M.from_vertex_handle(h));
    const Vec3d& b = M.point(M.to_vertex_handle(h));
    const Vec3d& c = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
    double A = 0.5 * OpenMesh::cross(b - a, c - a).norm();
    for (auto v : M.fv_range(f)) D.area[v.idx()] += A / 3.0;
  }
  D.h2 = std::max(1e-300, pf.mean_edge_length * pf.mean_edge_length);
  D.phi0.resize(nv);
  D.W.assign(nv, 0.0);
  D.u0.assign(nv, cd(0, 0));
  return D;
}

// Principal directions as the data term, weighted by the normalised anisotropy.
void anisotropy_data_term(int nv, const PrincipalFrames& pf, const CrossFieldOptions& options, DataTerm& D) {
  std::vector<double> an(nv);
  for (int v = 0; v < nv; ++v) an[v] = std::abs(pf.k_max[v] - pf.k_min[v]);
  std::vector<double> tmp = an;
  double med = 0;
  if (!tmp.empty()) {
    std::nth_element(tmp.begin(), tmp.begin() + tmp.size() / 2, tmp.end());
    med = tmp[tmp.size() / 2];
  }
  if (!(med > 0)) {
    double s = 0;
    for (double a : an) s += a;
    med = nv ? s / nv : 0;
  }
  if (!(med > 0)) med = 1;
  // λ, lowered where the smoothing length sqrt(4/λ) mean edges would be shorter than
  // min_smoothing_length.
  double lambda = options.alignment_weight;
  if (options.min_smoothing_length > 0)
    lambda = std::min(lambda, 4.0 * D.h2 / (options.min_smoothing_length * options.min_smoothing_length));
  for (int v = 0; v < nv; ++v) {
    // Normalised anisotropy a; below the median it enters as a^p (weak_anisotropy_exponent):
    // near umbilics a -> 0 linearly, and with a weight ∝ a the smoothness term pulls the field
    // far from the (still well estimated) principal directions there (CrossFieldOptions).
    const double a = an[v] / med;
    const double p = options.weak_anisotropy_exponent;
    const double aw = a < 1.0 && p != 1.0 ? std::pow(a, p) : a;
    double w = std::clamp(aw, options.min_anisotropy_weight, options.max_anisotropy_weight);
    D.W[v] = lambda * w * D.area[v] / D.h2;
    D.u0[v] = std::polar(1.0, 4.0 * D.phi0[v]);
  }
}

// Key vectors replace the principal directions (paper Fig. 9): closest vertex (brute force),
// direction projected to its tangent plane; elsewhere only a tiny magnitude regulariser.
void guide_data_term(const TriMesh& M, const Connection& C, const PrincipalFrames& pf,
                     const CrossFieldOptions& options, DataTerm& D) {
  const int nv = static_cast<int>(M.n_vertices());
  for (int v = 0; v < nv; ++v) D.W[v] = options.min_anisotropy_weight * D.area[v] / D.h2;
  std::vector<char> has_guide(nv, 0);
  for (const auto& g : options.guides) {
    int best = -1;
    double bd = 1e300;
    for (int v = 0; v < nv; ++v) {
      if (M.is_isolated(VertexHandle(v))) continue;
      double d = (M.point(VertexHandle(v)) - g.point).sqrnorm();
      if (d < bd) bd = d, best = v;
    }
    if (best < 0) continue;
    Vec3d d = g.direction - OpenMesh::dot(g.direction, pf.normal[best]) * pf.normal[best];
    if (d.norm() < 1e-9) continue;  // key vector along the normal: no tangent information
    double wg = options.guide_weight * std::max(D.area[best], 1e-300) / D.h2;
    // Several keys on one vertex: weighted sum of their 4-fold representatives.
    D.u0[best] = (D.W[best] * D.u0[best] + wg * std::polar(1.0, 4.0 * psi_of(C, best, d))) / (D.W[best] + wg);
    D.W[best] += wg;
    has_guide[best] = 1;
  }
  for (char c : has_guide) D.guide_vertices += c;
}

// Hard constraints: vertices on accepted feature/boundary curves follow the curve tangent.
struct CurveConstraints {
  std::vector<cd> fixed;
  std::vector<char> is_fixed;
  int constrained = 0;
};

CurveConstraints curve_constraints(const TriMesh& M, const Features& features, const AcceptedFeatures& acc,
                                   const Connection& C, const PrincipalFrames& pf, bool use_features) {
  const int nv = static_cast<int>(M.n_vertices());
  CurveConstraints K;
  K.fixed.assign(nv, cd(0, 0));
  K.is_fixed.assign(nv, 0);
  if (!use_features) return K;
  for (int vi = 0; vi < nv; ++vi) {
    if (features.vertex[vi] != kOnFeatureCurve) continue;
    {
      bool ok = false;
      for (auto e : M.ve_range(VertexHandle(vi))) ok = ok || acc.edge[e.idx()];
      if (!ok) continue;
    }
    VertexHandle v(vi);
    Vec3d dirs[2];
    int k = 0;
    for (auto h : M.voh_range(v)) {
      if (!features.is_feature(M.edge_handle(h)) || k >= 2) continue;
      Vec3d d = M.point(M.to_vertex_handle(h)) - M.point(v);
      double l = d.norm();
      if (l > 0) dirs[k++] = d / l;
    }
    if (k != 2) continue;
    Vec3d t = dirs[0] - dirs[1];
    t -= OpenMesh::dot(t, pf.normal[vi]) * pf.normal[vi];
    if (t.norm() < 1e-9) continue;
    K.fixed[vi] = std::polar(1.0, 4.0 * psi_of(C, vi, t));
    K.is_fixed[vi] = 1;
    ++K.constrained;
  }
  return K;
}

// Cotangent of the angle opposite to h (at to(next(h))); 0 at a boundary halfedge.
double cot_at(const TriMesh& M, HalfedgeHandle h) {
  if (M.is_boundary(h)) return 0.0;
  const Vec3d& a = M.point(M.from_vertex_handle(h));
  const Vec3d& b = M.point(M.to_vertex_handle(h));
  const Vec3d& c = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
  Vec3d u = a - c, w = b - c;
  double cr = OpenMesh::cross(u, w).norm();
  return cr > 1e-300 ? OpenMesh::dot(u, w) / cr : 0.0;
}

// One aggregation level of the Hermitian connection Laplacian A (n x n): unknowns paired greedily
// in index order, each with its unpaired neighbour of the strongest coupling. Returns the
// prolongation P (n x m, one unit entry per row): a pair's second member takes the first's value
// turned by the connection between them (A_ji = -w r where u_j ~ r u_i), so that P maps smooth
// coarse fields to smooth fine ones.
Eigen::SparseMatrix<cd> pair_prolongation(const Eigen::SparseMatrix<cd>& A) {
  const int n = static_cast<int>(A.rows());
  std::vector<int> coarse(n, -1);
  std::vector<cd> phase(n, cd(1, 0));
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (coarse[i] >= 0) continue;
    int best = -1;
    cd coupling(0, 0);
    for (Eigen::SparseMatrix<cd>::InnerIterator it(A, i); it; ++it) {  // column i: the entries A_ji
      const int j = static_cast<int>(it.row());
      if (j == i || coarse[j] >= 0 || std::abs(it.value()) <= std::abs(coupling)) continue;
      best = j, coupling = it.value();
    }
    coarse[i] = m;
    if (best >= 0) coarse[best] = m, phase[best] = -coupling / std::abs(coupling);
    ++m;
  }
  std::vector<Eigen::Triplet<cd>> trip;
  trip.reserve(n);
  for (int i = 0; i < n; ++i) trip.emplace_back(i, coarse[i], phase[i]);
  Eigen::SparseMatrix<cd> P(n, m);
  P.setFromTriplets(trip.begin(), trip.end());
  return P;
}

// Finishes a square sparse matrix whose columns hold their entries unsorted and with duplicates
// (as filled in the order of a triplet list): as Eigen's setFromTriplets builds it from that list,
// rows in order within each column (stable), duplicates summed left to right, compacted.
void compress_columns(Eigen::SparseMatrix<cd>& A) {
  const int n = static_cast<int>(A.cols());
  int* outer = A.outerIndexPtr();
  int* rows = A.innerIndexPtr();
  cd* values = A.valuePtr();
  int write = 0;
  for (int j = 0; j < n; ++j) {
    const int begin = outer[j], end = outer[j + 1];
    for (int k = begin + 1; k < end; ++k)
      for (int i = k; i > begin && rows[i - 1] > rows[i]; --i) {
        std::swap(rows[i - 1], rows[i]);
        std::swap(values[i - 1], values[i]);
      }
    outer[j] = write;
    for (int k = begin; k < end; ++k) {
      if (k > begin && rows[k] == rows[write - 1]) {
        values[write - 1] += values[k];
        continue;
      }
      rows[write] = rows[k];
      values[write] = values[k];
      ++write;
    }
  }
  outer[n] = write;
  A.resizeNonZeros(write);
}

// The Galerkin product Pl^H A Pl of one aggregation level, without the fine-by-coarse product
// Pl^H A that the sparse expression holds (about as large as A): each coarse column J from the
// columns j of A of J's members, each such column first reduced to the aggregates (T(I, j) =
// Σ conj(p_k) A(k, j) over the members k of I, in row order) and then added with weight p_j. The
// sums run in the order of Eigen's column-by-column sparse product, so the values are the same.
Eigen::SparseMatrix<cd> galerkin_product(const Eigen::SparseMatrix<cd>& A, const Eigen::SparseMatrix<cd>& Pl) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(Pl.cols());
  std::vector<int> agg(n, -1);
  std::vector<cd> phase(n);
  for (int J = 0; J < m; ++J)
    for (Eigen::SparseMatrix<cd>::InnerIterator it(Pl, J); it; ++it) {
      agg[it.row()] = J;
      phase[it.row()] = it.value();
    }
  std::vector<cd> t(m), acc(m);
  std::vector<char> t_seen(m, 0), acc_seen(m, 0);
  std::vector<int> t_rows, acc_rows;
  // The result column by column (compressed: outer offsets, row indices, values).
  std::vector<int> outer(m + 1, 0), inner;
  std::vector<cd> values;
  for (int J = 0; J < m; ++J) {
    acc_rows.clear();
    for (Eigen::SparseMatrix<cd>::InnerIterator pj(Pl, J); pj; ++pj) {
      const int j = static_cast<int>(pj.row());
      const cd y = pj.value();
      t_rows.clear();
      for (Eigen::SparseMatrix<cd>::InnerIterator it(A, j); it; ++it) {
        const int k = static_cast<int>(it.row()), I = agg[k];
        const cd x = std::conj(phase[k]);
        if (!t_seen[I]) t_seen[I] = 1, t[I] = x * it.value(), t_rows.push_back(I);
        else t[I] += x * it.value();
      }
      std::sort(t_rows.begin(), t_rows.end());  // T's column j as the sparse product stores it
      for (int I : t_rows) {
        t_seen[I] = 0;
        if (!acc_seen[I]) acc_seen[I] = 1, acc[I] = t[I] * y, acc_rows.push_back(I);
        else acc[I] += t[I] * y;
      }
    }
    std::sort(acc_rows.begin(), acc_rows.end());
    for (int I : acc_rows) {
      acc_seen[I] = 0;
      inner.push_back(I);
      values.push_back(acc[I]);
    }
    outer[J + 1] = static_cast<int>(inner.size());
  }
  Eigen::SparseMatrix<cd> Ac(m, m);
  Ac.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), Ac.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), Ac.innerIndexPtr());
  std::copy(values.begin(), values.end(), Ac.valuePtr());
  return Ac;
}

// The start of the conjugate gradients: the exact solution among the fields that are constant
// (up to the connection) on aggregates of 2^levels unknowns (Galerkin: the energy's minimum over
// u = P U solves P^H A P U = P^H b), prolonged. It carries the field's large-scale part, which
// Jacobi-preconditioned CG spreads across the mesh about one edge per iteration (a field smoothed
// over many edges, at a coarse target or on a fine input, takes thousands of iterations from u0);
// CG then only has to smooth the aggregates' seams. Empty when there is nothing to aggregate.
Eigen::VectorXcd aggregated_start(const Eigen::SparseMatrix<cd>& A, const Eigen::VectorXcd& rhs, int levels) {
  constexpr int kCoarsestUnknowns = 2000;
  Eigen::SparseMatrix<cd> P, Ac;
  for (int level = 0; level < levels && (level == 0 ? A.rows() : Ac.rows()) > kCoarsestUnknowns; ++level) {
    const Eigen::SparseMatrix<cd>& fine = level == 0 ? A : Ac;
    const Eigen::SparseMatrix<cd> Pl = pair_prolongation(fine);
    Eigen::SparseMatrix<cd> next = galerkin_product(fine, Pl);  // fine may be Ac itself
    Ac = std::move(next);
    P = level == 0 ? Pl : Eigen::SparseMatrix<cd>(P * Pl);
  }
  if (P.cols() == 0) return Eigen::VectorXcd();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<cd>, Eigen::Lower> coarse;
  coarse.compute(Ac);
  if (coarse.info() != Eigen::Success) return Eigen::VectorXcd();
  const Eigen::VectorXcd bc = P.adjoint() * rhs;
  return P * coarse.solve(bc);
}

// Jacobi-preconditioned conjugate gradients on the Hermitian positive definite A from x (in
// place), stopping at |b - Ax| <= tolerance |b| or after max_iterations. The products run on
// `threads` (A's columns are its conjugated rows), the sums in fixed chunks (parallel_sum): the
// result is the same for any thread count.
struct CgResult {
  int iterations = 0;
  double residual = 0.0;  // |b - Ax| / |b|
  bool converged = false;
};
CgResult jacobi_cg(const Eigen::SparseMatrix<cd>& A, const Eigen::VectorXcd& b, Eigen::VectorXcd& x,
                   double tolerance, int max_iterations, int threads) {
  const int n = static_cast<int>(A.rows());
  Eigen::VectorXd inv_diag(n);
  {
    const Eigen::VectorXcd diagonal = A.diagonal();
    for (int i = 0; i < n; ++i) inv_diag[i] = diagonal[i].real() > 0 ? 1.0 / diagonal[i].real() : 1.0;
  }
  auto multiply = [&](const Eigen::VectorXcd& v, Eigen::VectorXcd& out) {
    parallel_for(threads, n, [&](int i) {
      cd s(0, 0);
      for (Eigen::SparseMatrix<cd>::InnerIterator it(A, i); it; ++it) s += std::conj(it.value()) * v[it.row()];
      out[i] = s;
    });
  };
  auto norm2 = [&](const Eigen::VectorXcd& v) {
    return parallel_sum<double>(threads, n, [&](int i) { return std::norm(v[i]); });
  };
  CgResult res;
  const double bnorm2 = norm2(b);
  if (!(bnorm2 > 0)) {
    x.setZero();
    res.converged = true;
    return res;
  }
  Eigen::VectorXcd r(n), z(n), p(n), Ap(n);
  multiply(x, Ap);
  parallel_for(threads, n, [&](int i) { r[i] = b[i] - Ap[i], z[i] = inv_diag[i] * r[i], p[i] = z[i]; });
  double rz = parallel_sum<double>(threads, n, [&](int i) { return (std::conj(r[i]) * z[i]).real(); });
  double rnorm2 = norm2(r);
  const double threshold = tolerance * tolerance * bnorm2;
  while (rnorm2 > threshold && res.iterations < max_iterations) {
    multiply(p, Ap);
    const double pAp = parallel_sum<double>(threads, n, [&](int i) { return (std::conj(p[i]) * Ap[i]).real(); });
    if (!(pAp > 0)) break;
    const double alpha = rz / pAp;
    parallel_for(threads, n, [&](int i) { x[i] += alpha * p[i], r[i] -= alpha * Ap[i], z[i] = inv_diag[i] * r[i]; });
    rnorm2 = norm2(r);
    const double rz_next = parallel_sum<double>(threads, n, [&](int i) { return (std::conj(r[i]) * z[i]).real(); });
    const double beta = rz_next / rz;
    rz = rz_next;
    parallel_for(threads, n, [&](int i) { p[i] = z[i] + beta * p[i]; });
    ++res.iterations;
  }
  res.residual = std::sqrt(rnorm2 / bnorm2);
  res.converged = rnorm2 <= threshold;
  return res;
}

// The system (L + λW) u = λW u0 over the free vertices (unknown[v] >= 0, nu of them): the matrix
// filled column by column straight into its arrays, each column's entries in the order of a
// triplet list of the edges' couplings followed by the diagonal (compress_columns then sorts and
// merges them as setFromTriplets would), without the triplet list itself (as large as the matrix).
struct FieldSystem {
  Eigen::SparseMatrix<cd> A;
  Eigen::VectorXcd rhs;
};
FieldSystem assemble_system(const TriMesh& M, const Connection& C, const DataTerm& D, const CurveConstraints& K,
                            const std::vector<char>& is_corner, const std::vector<int>& unknown, int nu) {
  const int nv = static_cast<int>(M.n_vertices());
  FieldSystem S;
  S.rhs = Eigen::VectorXcd::Zero(nu);
  Eigen::VectorXcd& rhs = S.rhs;
  std::vector<double> diag(nu, 0.0);
  for (int v = 0; v < nv; ++v)
    if (unknown[v] >= 0) {
      diag[unknown[v]] += D.W[v];
      rhs[unknown[v]] += D.W[v] * D.u0[v];
    }
  // Entries per column: one per coupling of two free vertices at either end, and the diagonal.
  Eigen::SparseMatrix<cd>& A = S.A;
  A.resize(nu, nu);
  int* outer = A.outerIndexPtr();
  std::fill(outer, outer + nu + 1, 1);
  outer[0] = 0;
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    const int i = M.from_vertex_handle(h).idx(), j = M.to_vertex_handle(h).idx();
    if (is_corner[i] || is_corner[j] || unknown[i] < 0 || unknown[j] < 0) continue;
    ++outer[unknown[i] + 1];
    ++outer[unknown[j] + 1];
  }
  for (int k = 0; k < nu; ++k) outer[k + 1] += outer[k];
  A.resizeNonZeros(outer[nu]);
  outer = A.outerIndexPtr();
  int* rows = A.innerIndexPtr();
  cd* values = A.valuePtr();
  std::vector<int> fill(outer, outer + nu);
  auto put = [&](int row, int col, cd value) {
    const int k = fill[col]++;
    rows[k] = row;
    values[k] = value;
  };
  // Cotangent weights per edge, clamped positive (obtuse/Delaunay-violating edges would make the
  // connection Laplacian indefinite).
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    double w = 0.5 * (cot_at(M, h) + cot_at(M, M.opposite_halfedge_handle(h)));
    w = std::max(w, 1e-3);
    const int i = M.from_vertex_handle(h).idx(), j = M.to_vertex_handle(h).idx();
    if (is_corner[i] || is_corner[j]) continue;
    const cd r = std::polar(1.0, 4.0 * transport(C, M.from_vertex_handle(h).idx(), M.to_vertex_handle(h).idx()));  // i -> j
    const int ui = unknown[i], uj = unknown[j];
    // E += w |u_j − r u_i|²: row i: w u_i − w conj(r) u_j; row j: w u_j − w r u_i.
    if (ui >= 0) diag[ui] += w;
    if (uj >= 0) diag[uj] += w;
    if (ui >= 0 && uj >= 0) {
      put(ui, uj, -w * std::conj(r));
      put(uj, ui, -w * r);
    } else if (ui >= 0 && K.is_fixed[j]) {
      rhs[ui] += w * std::conj(r) * K.fixed[j];
    } else if (uj >= 0 && K.is_fixed[i]) {
      rhs[uj] += w * r * K.fixed[i];
    }
  }
  for (int k = 0; k < nu; ++k) put(k, k, cd(diag[k], 0));
  compress_columns(A);
  return S;
}

// Solves (L + λW) u = λW u0 over the free vertices (unknown[v] >= 0, nu of them); u gets the
// solution there and the fixed values at constrained vertices. Returns the CG iterations (0 =
// direct solve); *residual = CG's relative residual (0 after the direct solve).
int solve_field(const TriMesh& M, const Connection& C, const CrossFieldOptions& options, const DataTerm& D,
                const CurveConstraints& K, const std::vector<char>& is_corner, const std::vector<int>& unknown,
                int nu, std::vector<cd>& u, double* residual) {
  const int nv = static_cast<int>(M.n_vertices());
  int iterations = 0;
  *residual = 0.0;
  if (nu > 0) {
    FieldSystem S = assemble_system(M, C, D, K, is_corner, unknown, nu);
    const Eigen::SparseMatrix<cd>& A = S.A;
    const Eigen::VectorXcd& rhs = S.rhs;
    bool direct = options.solver == CrossFieldSolver::kDirect ||
                  (options.solver == CrossFieldSolver::kAuto &&
                   (nu <= options.direct_solver_max_unknowns || !options.guides.empty()));
    Eigen::VectorXcd x;
    if (!direct) {
      // Conjugate gradients (the matrix is Hermitian positive definite), Jacobi preconditioner,
      // started from the aggregated solve (or the data term u0, exact where the alignment weight
      // dominates). Not converged within the budget: kept when the residual is below
      // iterative_accept_residual, else the exact solve.
      x = aggregated_start(A, rhs, options.aggregation_levels);
      if (x.size() != nu) {
        x.resize(nu);
        for (int v = 0; v < nv; ++v)
          if (unknown[v] >= 0) x[unknown[v]] = D.u0[v];
      }
      const CgResult cg = jacobi_cg(A, rhs, x, options.iterative_tolerance, options.iterative_max_iterations,
                                    resolve_threads(options.threads));
      iterations = cg.iterations;
      *residual = cg.residual;
      if (!cg.converged && !(cg.residual <= options.iterative_accept_residual)) direct = true;
    }
    if (direct) {
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<cd>, Eigen::Lower> solver;
      solver.compute(A);
      if (solver.info() != Eigen::Success) throw std::runtime_error("cross field: factorisation failed");
      x = solver.solve(rhs);
      iterations = 0;
      *residual = 0.0;
    }
    for (int v = 0; v < nv; ++v)
      if (unknown[v] >= 0) u[v] = x[unknown[v]];
  }
  for (int v = 0; v < nv; ++v)
    if (K.is_fixed[v]) u[v] = K.fixed[v];
  return iterations;
}

// Normalise: φ = arg(u)/4, representative closest to the principal minimum direction.
// *change = Σ over vertices of the angle (mod 90°) between input and smoothed direction.
std::vector<Frame> normalised_frames(const Connection& C, const PrincipalFrames& pf, const std::vector<cd>& u,
                                     const std::vector<double>& phi0, double* change) {
  const int nv = static_cast<int>(u.size());
  std::vector<Frame> frames(nv);
  for (int v = 0; v < nv; ++v) {
    double phi = std::abs(u[v]) > 0 ? std::arg(u[v]) / 4.0 : phi0[v];
    *change += std::abs(wrap_pi(4.0 * (phi - phi0[v]))) / 4.0;
    Vec3d d = dir_of(C, v, phi);
    const Vec3d& n = pf.normal[v];
    Frame F;
    F.n = n;
    double best = -2;
    for (int k = 0; k < 4; ++k) {
      Frame G{d, OpenMesh::cross(n, d), n};
      Vec3d c = rotated_x(G, k);
      double dd = OpenMesh::dot(c, pf.dir_min[v]);
      if (dd > best) best = dd, F.x = c;
    }
    F.y = OpenMesh::cross(n, F.x);
    frames[v] = F;
  }
  return frames;
}

}  // namespace

CrossField compute_cross_field(const TriMesh& M, const Features& features, const CrossFieldOptions& options,
                               CrossFieldStats* stats) {
  const double t0 = now_seconds();
  const int nv = static_cast<int>(M.n_vertices());
  const bool use_features = features.vertex.size() == static_cast<size_t>(nv) &&
                            features.edge.size() == M.n_edges() && features.boundary.size() == M.n_edges();
  AcceptedFeatures acc = use_features ? accept_features(M, features, options)
                                      : AcceptedFeatures{std::vector<char>(M.n_edges(), 0), std::vector<char>(nv, 0)};
  // Constrained creases are left out of the curvature tensor: their direction enters as a hard
  // constraint, and their (huge) dihedral angle would dominate the principal directions of every
  // vertex within the curvature radius (garbage near corners where creases meet).
  CurvatureOptions copt = options.curvature;
  if (use_features) copt.ignore_edges = acc.edge;
  PrincipalFrames pf = estimate_curvature(M, copt);
  std::vector<char>().swap(copt.ignore_edges);
  const double curvature_radius = pf.radius;
  const double t1 = now_seconds();
  std::vector<Vec3d>().swap(pf.dir_max);  // not read by the field
  Connection C(M, pf.normal);

  DataTerm D = vertex_areas(M, pf);
  for (int v = 0; v < nv; ++v) D.phi0[v] = psi_of(C, v, pf.dir_min[v]);
  if (options.guides.empty()) anisotropy_data_term(nv, pf, options, D);
  else guide_data_term(M, C, pf, options, D);
  std::vector<double>().swap(D.area);

  CurveConstraints K = curve_constraints(M, features, acc, C, pf, use_features);
  std::vector<int> unknown(nv, -1);
  int nu = 0;
  for (int v = 0; v < nv; ++v)
    if (!K.is_fixed[v] && !M.is_isolated(VertexHandle(v))) unknown[v] = nu++;
  std::vector<cd> u(nv, cd(0, 0));
  double residual = 0.0;
  const int iterations = solve_field(M, C, options, D, K, acc.corner, unknown, nu, u, &residual);

  double change = 0;
  std::vector<Frame> frames = normalised_frames(C, pf, u, D.phi0, &change);
  // The solve's data is done with before the evaluator tables and the connection's intrinsic part.
  const int constrained = K.constrained, guide_vertices = D.guide_vertices;
  std::vector<cd>().swap(u);
  std::vector<int>().swap(unknown);
  D = DataTerm();
  K = CurveConstraints();
  acc = AcceptedFeatures();
  std::vector<Vec3d>().swap(pf.dir_min);
  std::vector<Vec3d>().swap(pf.normal);  // C.n: read by the smoothing only
  CrossField cf;
  cf.mesh_ = &M;
  finish_field(M, C, cf, frames, cf.face_vertices_, cf.face_codes_, cf.singularities_);
  cf.frames_ = std::move(frames);
  if (options.keep_principal_curvatures) {
    cf.k_min_ = std::move(pf.k_min);
    cf.k_max_ = std::move(pf.k_max);
  }
  const double t2 = now_seconds();
  if (stats) {
    stats->singularities = static_cast<int>(cf.singularities_.size());
    stats->index_sum = cf.index_sum();
    stats->constrained_vertices = constrained;
    stats->guide_vertices = guide_vertices;
    stats->seconds_curvature = t1 - t0;
    stats->curvature_radius = curvature_radius;
    stats->seconds_smoothing = t2 - t1;
    stats->mean_change_deg = nv ? change / nv * 180.0 / M_PI : 0.0;
    stats->solver_iterations = iterations;
    stats->solver_residual = residual;
    stats->unknowns = nu;
  }
  return cf;
}

std::vector<GuideVector> read_guide_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open guide file");
  std::vector<GuideVector> out;
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    std::string tok;
    std::vector<double> vals;
    while (ss >> tok) {
      try {
        size_t pos = 0;
        double v = std::stod(tok, &pos);
        if (pos != tok.size()) throw std::invalid_argument("trailing");
        vals.push_back(v);
      } catch (const std::exception&) {
        throw InputError(path, lineno, "expected a number, got '" + tok + "'");
      }
    }
    if (vals.empty()) continue;
    if (vals.size() != 6) throw InputError(path, lineno, "expected 6 numbers 'x y z dx dy dz', got " + std::to_string(vals.size()));
    for (double v : vals)
      if (!std::isfinite(v)) throw InputError(path, lineno, "non-finite value");
    GuideVector g;
    g.point = Vec3d(vals[0], vals[1], vals[2]);
    g.direction = Vec3d(vals[3], vals[4], vals[5]);
    double l = g.direction.norm();
    if (!(l > 0)) throw InputError(path, lineno, "zero direction");
    g.direction /= l;
    out.push_back(g);
  }
  return out;
}

}  // namespace qc

#include "remesh/features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

namespace qc {

namespace {
Vec3d face_normal(const TriMesh& m, FaceHandle f) {
  auto h = m.halfedge_handle(f);
  const Vec3d& a = m.point(m.from_vertex_handle(h));
  const Vec3d& b = m.point(m.to_vertex_handle(h));
  const Vec3d& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
  Vec3d n = OpenMesh::cross(b - a, c - a);
  double l = n.norm();
  return l > 0 ? n / l : Vec3d(0, 0, 0);
}

double distance_to_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// The component of v perpendicular to the unit direction dir (what one sees looking along an edge).
Vec3d across_edge(const Vec3d& v, const Vec3d& dir) { return v - OpenMesh::dot(v, dir) * dir; }

// The dihedral test at a given scale. Per face: area vector (cross product, |.| = 2 area) and
// centroid, computed once. For one edge: the faces within `radius` of the edge segment reachable
// from its two faces over face adjacency (through faces within the radius only), each assigned to
// the side of the plane spanned by the edge and the bisector of the two face normals on which its
// centroid lies. A face only counts for its side when it faces the same way as that side's edge
// face (positive dot product): a thin plate's back face, reached around its rim, would otherwise
// cancel its front. And it counts only when it belongs to that side's surface by its position or
// by its orientation: seen along the edge, its centroid lies within the feature angle of the plane
// of that side's edge face, or its normal is within the feature angle of that face's normal. A
// third surface beyond a crease narrower than the radius (a chamfer tapering to a corner, where the
// two flanks meet smoothly past the corner) lies on the chamfer's side of the split but is off the
// chamfer's plane and turned away from it by more than the angle; counted, it would pull that
// side's mean normal onto the other flank. Noise rarely moves a face both off the plane and past
// the angle, so nearly all faces count (with the plane alone, a seed face tilted far by noise
// would admit only the faces near its own tilted plane, and the noise edge would survive).
class ScaleTest {
 public:
  // Cost bound per candidate edge: the flood (breadth first, so a growing disc) stops after this
  // many faces, a radius of about 5 input edges. Coarse targets on fine noisy inputs (h of 10 and
  // more input edges) would otherwise visit thousands of faces for each of tens of thousands of
  // candidates; noise at the triangle scale is averaged out well before.
  static constexpr size_t kMaxNeighbourhoodFaces = 400;

  ScaleTest(const TriMesh& m, double radius) : m_(m), radius_(radius) {
    area_.resize(m.n_faces());
    centroid_.resize(m.n_faces());
    stamp_.assign(m.n_faces(), -1);
    adjacent_.assign(m.n_faces(), {-1, -1, -1});
    for (auto f : m.faces()) {
      if (m.status(f).deleted()) continue;
      auto h = m.halfedge_handle(f);
      const Vec3d& a = m.point(m.from_vertex_handle(h));
      const Vec3d& b = m.point(m.to_vertex_handle(h));
      const Vec3d& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
      area_[f.idx()] = OpenMesh::cross(b - a, c - a);
      centroid_[f.idx()] = (a + b + c) / 3.0;
      int k = 0;
      for (auto g : m.ff_range(f))
        if (k < 3) adjacent_[f.idx()][k++] = g.idx();
    }
  }

  // True when the mean normals of the two sides differ by more than acos(cos_thresh).
  bool turns(EdgeHandle e, const Vec3d& n0, const Vec3d& n1, double cos_thresh) {
    const auto h0 = m_.halfedge_handle(e, 0);
    const FaceHandle f0 = m_.face_handle(h0), f1 = m_.face_handle(m_.halfedge_handle(e, 1));
    const Vec3d a = m_.point(m_.from_vertex_handle(h0)), b = m_.point(m_.to_vertex_handle(h0));
    Vec3d bis = n0 + n1;
    const Vec3d side = OpenMesh::cross(b - a, bis);
    const double s0 = OpenMesh::dot(centroid_[f0.idx()] - a, side);
    // A fold (normals nearly opposite) or a degenerate edge: no plane to split by; keep the edge.
    if (bis.sqrnorm() < 1e-12 || side.sqrnorm() == 0 || s0 == 0) return true;
    Vec3d sum[2] = {Vec3d(0, 0, 0), Vec3d(0, 0, 0)};
    const Vec3d seed[2] = {n0, n1};
    const Vec3d dir = (b - a).normalized();
    const Vec3d toward[2] = {across_edge(centroid_[f0.idx()] - a, dir).normalized(),
                             across_edge(centroid_[f1.idx()] - a, dir).normalized()};
    queue_.clear();
    for (FaceHandle f : {f0, f1}) {
      stamp_[f.idx()] = e.idx();
      queue_.push_back(f);
    }
    for (size_t q = 0; q < queue_.size(); ++q) {
      const FaceHandle f = queue_[q];
      const Vec3d& c = centroid_[f.idx()];
      const int k = (OpenMesh::dot(c - a, side) > 0) == (s0 > 0) ? 0 : 1;
      const Vec3d& av = area_[f.idx()];
      const double facing = OpenMesh::dot(av, seed[k]);
      const Vec3d v = across_edge(c - a, dir);
      const double lv = v.norm();
      const bool near_plane = lv > 0 && OpenMesh::dot(v, toward[k]) >= cos_thresh * lv;
      const bool same_orientation = facing >= cos_thresh * av.norm();
      if (facing > 0 && (near_plane || same_orientation)) sum[k] += av;
      for (const int g : adjacent_[f.idx()]) {
        if (g < 0 || stamp_[g] == e.idx()) continue;
        stamp_[g] = e.idx();
        if (queue_.size() < kMaxNeighbourhoodFaces && distance_to_segment(centroid_[g], a, b) <= radius_)
          queue_.push_back(FaceHandle(g));
      }
    }
    const double l0 = sum[0].norm(), l1 = sum[1].norm();
    if (l0 == 0 || l1 == 0) return true;
    return OpenMesh::dot(sum[0], sum[1]) / (l0 * l1) < cos_thresh;
  }

 private:
  const TriMesh& m_;
  double radius_;
  std::vector<Vec3d> area_, centroid_;
  std::vector<int> stamp_;  // per face: last edge whose neighbourhood visited it
  std::vector<std::array<int, 3>> adjacent_;  // per face: the faces across its edges (-1: none)
  std::vector<FaceHandle> queue_;
};
}  // namespace

Features detect_features(const TriMesh& mesh, const FeatureOptions& options) {
  Features F;
  F.edge.assign(mesh.n_edges(), 0);
  F.boundary.assign(mesh.n_edges(), 0);
  F.vertex.assign(mesh.n_vertices(), kNotFeature);
  F.scale_length = options.scale_length > 0 ? options.scale_length : 0.0;
  const double cos_thresh = std::cos(options.angle_deg * M_PI / 180.0);
  std::unique_ptr<ScaleTest> at_scale;
  if (options.scale_length > 0) at_scale = std::make_unique<ScaleTest>(mesh, options.scale_length);
  for (auto e : mesh.edges()) {
    if (mesh.status(e).deleted()) continue;
    if (mesh.is_boundary(e)) {
      F.boundary[e.idx()] = 1;
      ++F.num_boundary_edges;
      if (options.boundaries_are_features) F.edge[e.idx()] = 1;
      continue;
    }
    auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    Vec3d n0 = face_normal(mesh, mesh.face_handle(h0));
    Vec3d n1 = face_normal(mesh, mesh.face_handle(h1));
    // Degenerate faces (zero normal) give no evidence of a feature.
    if (n0.sqrnorm() == 0 || n1.sqrnorm() == 0) continue;
    if (OpenMesh::dot(n0, n1) >= cos_thresh) continue;
    // The triangle-scale test is the cheap prefilter of the test at scale.
    if (at_scale && !at_scale->turns(e, n0, n1, cos_thresh)) {
      ++F.num_rejected_at_scale;
      continue;
    }
    F.edge[e.idx()] = 1;
  }
  for (auto e : mesh.edges())
    if (F.edge[e.idx()]) ++F.num_feature_edges;
  for (auto v : mesh.vertices()) {
    int count = 0;
    for (auto e : mesh.ve_range(v)) count += F.edge[e.idx()] ? 1 : 0;
    if (count == 0) continue;
    F.vertex[v.idx()] = (count == 2) ? kOnFeatureCurve : kFeatureCorner;
    if (count != 2) ++F.num_corners;
  }
  return F;
}

}  // namespace qc

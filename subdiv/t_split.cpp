// T-vertex detection and splitting (see t_split.h, paper §5).
#include "subdiv/t_split.h"

#include "subdiv/cage.h"
#include "core/constants.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace qc {
namespace {


/// |π - inner angle| at corner k of face f, in degrees (180 for degenerate corners).
double straightness_deg(const RawMesh& m, int f, int k) {
  const auto& fv = m.faces[f];
  const int n = static_cast<int>(fv.size());
  const Vec3d& p = m.points[fv[k]];
  Vec3d u = m.points[fv[(k + n - 1) % n]] - p, w = m.points[fv[(k + 1) % n]] - p;
  double lu = u.norm(), lw = w.norm();
  if (lu <= 0 || lw <= 0) return 180.0;
  double c = std::clamp(OpenMesh::dot(u, w) / (lu * lw), -1.0, 1.0);
  return (kPi - std::acos(c)) * 180.0 / kPi;
}

using EdgeFaces = std::unordered_map<std::uint64_t, std::vector<int>>;

/// The T-vertex candidates of a mesh, kept current while split_t_edges splits faces: edge ->
/// faces and vertex -> faces (ascending) incidences, and per vertex its best (straightest) face.
/// A split of face f changes the candidates of f's vertices only (every test of a vertex v looks
/// at faces containing v and edges at v), so only those are re-evaluated; the result equals a
/// fresh find_t_vertices on the split mesh.
class TCandidates {
 public:
  TCandidates(const RawMesh& mesh, const TSplitOptions& options) : m(mesh), o(options) {
    const int nv = static_cast<int>(m.points.size());
    tagged.assign(nv, 0);
    for (int v : m.tags.t_vertices)
      if (v >= 0 && v < nv) tagged[v] = 1;
    vert_faces.resize(nv);
    for (int f = 0; f < static_cast<int>(m.faces.size()); ++f) add_face(f);
    best.assign(nv, TVertex{});
    best_dev.assign(nv, 1e9);
    for (int v = 0; v < nv; ++v) evaluate(v);
  }

  /// Face f was replaced by m.faces[f] and m.faces.back() (old corners `before`).
  void split(int f, const std::vector<int>& before) {
    remove_face(f, before);
    add_face(f);
    add_face(static_cast<int>(m.faces.size()) - 1);
    for (int v : before)
      if (v >= 0 && v < static_cast<int>(best.size())) evaluate(v);
  }

  bool is_t(int f, int k) const {
    const int v = m.faces[f][k];
    if (v < 0 || v >= static_cast<int>(best.size())) return false;
    const TVertex& t = best[v];
    return t.face == f && t.corner == k;
  }

  std::vector<TVertex> list() const {
    std::vector<TVertex> out;
    for (const auto& t : best)
      if (t.vertex >= 0) out.push_back(t);
    return out;
  }

 private:
  void add_face(int f) {  // a face with an index out of range is not a candidate anywhere
    const auto& fv = m.faces[f];
    const int nv = static_cast<int>(m.points.size());
    if (std::any_of(fv.begin(), fv.end(), [&](int v) { return v < 0 || v >= nv; })) return;
    for (size_t i = 0; i < fv.size(); ++i) {
      edge_faces[sdc::edge_key(fv[i], fv[(i + 1) % fv.size()])].push_back(f);
      auto& vf = vert_faces[fv[i]];
      if (!std::binary_search(vf.begin(), vf.end(), f)) vf.insert(std::upper_bound(vf.begin(), vf.end(), f), f);
    }
  }

  void remove_face(int f, const std::vector<int>& fv) {
    const int nv = static_cast<int>(m.points.size());
    if (std::any_of(fv.begin(), fv.end(), [&](int v) { return v < 0 || v >= nv; })) return;
    for (size_t i = 0; i < fv.size(); ++i) {
      auto& ef = edge_faces[sdc::edge_key(fv[i], fv[(i + 1) % fv.size()])];
      ef.erase(std::find(ef.begin(), ef.end(), f));
      auto& vf = vert_faces[fv[i]];
      auto it = std::lower_bound(vf.begin(), vf.end(), f);
      if (it != vf.end() && *it == f) vf.erase(it);
    }
  }

  const std::vector<int>& faces_of(int a, int b) const {
    static const std::vector<int> kNone;
    auto it = edge_faces.find(sdc::edge_key(a, b));
    return it == edge_faces.end() ? kNone : it->second;
  }

  /// Corner k of face f as a T-vertex candidate: its deviation from straight, or -1.
  double candidate(int f, int k) const {
    const auto& fv = m.faces[f];
    const int n = static_cast<int>(fv.size());
    const int v = fv[k];
    if (n < 4) return -1;  // a T face keeps at least 3 geometric corners
    if (!o.detect && !tagged[v]) return -1;
    // Untagged: only in faces with >= 5 corners (a quad whose corner is nearly straight, next to
    // an extraordinary valence-3 vertex, is a quad, not a triangle with a T-vertex).
    if (!tagged[v] && n < 5) return -1;
    if (std::count(fv.begin(), fv.end(), v) != 1) return -1;
    double dev = straightness_deg(m, f, k);
    double tol = tagged[v] ? std::max(kTaggedToleranceDeg, o.angle_tolerance_deg) : o.angle_tolerance_deg;
    if (dev > tol) return -1;
    const auto& f1 = faces_of(fv[(k + n - 1) % n], v);
    const auto& f2 = faces_of(v, fv[(k + 1) % n]);
    if (f1.size() != 2 || f2.size() != 2) return -1;
    int g1 = f1[0] == f ? f1[1] : f1[0], g2 = f2[0] == f ? f2[1] : f2[0];
    if (g1 == f || g2 == f || g1 == g2) return -1;
    // The other side must not see v as straight as well (that is a subdivided straight edge).
    auto straight_in = [&](int g) {
      const auto& gv = m.faces[g];
      int j = static_cast<int>(std::find(gv.begin(), gv.end(), v) - gv.begin());
      return j < static_cast<int>(gv.size()) && straightness_deg(m, g, j) <= tol;
    };
    if (straight_in(g1) || straight_in(g2)) return -1;
    return dev;
  }

  /// The straightest candidate face of v, the first in face order among equals.
  void evaluate(int v) {
    best[v] = TVertex{};
    best_dev[v] = 1e9;
    for (int f : vert_faces[v]) {
      const auto& fv = m.faces[f];
      for (int k = 0; k < static_cast<int>(fv.size()); ++k) {
        if (fv[k] != v) continue;
        const double dev = candidate(f, k);
        if (dev >= 0 && dev < best_dev[v]) {
          best_dev[v] = dev;
          best[v] = TVertex{v, f, k, tagged[v] != 0};
        }
      }
    }
  }

  const RawMesh& m;
  const TSplitOptions& o;
  std::vector<char> tagged;
  EdgeFaces edge_faces;
  std::vector<std::vector<int>> vert_faces;
  std::vector<TVertex> best;
  std::vector<double> best_dev;
};

}  // namespace

std::vector<TVertex> find_t_vertices(const RawMesh& m, const TSplitOptions& o) {
  return TCandidates(m, o).list();
}

int max_t_vertices_per_edge(const RawMesh& m, const std::vector<TVertex>& tvs) {
  std::vector<std::vector<char>> mark(m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f) mark[f].assign(m.faces[f].size(), 0);
  for (const auto& t : tvs) mark[t.face][t.corner] = 1;
  int best = 0;
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const int n = static_cast<int>(mark[f].size());
    int start = -1;
    for (int k = 0; k < n; ++k)
      if (!mark[f][k]) {
        start = k;
        break;
      }
    if (start < 0) continue;
    int run = 0;
    for (int i = 1; i <= n; ++i) {
      int k = (start + i) % n;
      if (mark[f][k]) {
        best = std::max(best, ++run);
      } else {
        run = 0;
      }
    }
  }
  return best;
}

RawMesh split_t_edges(const RawMesh& mesh, const TSplitOptions& o, TSplitStats* stats) {
  RawMesh m = mesh;
  std::vector<char> hole(m.faces.size(), 0);
  for (int h : m.tags.holes)
    if (h >= 0 && h < static_cast<int>(hole.size())) hole[h] = 1;
  int splits = 0;
  const int max_rounds = static_cast<int>(m.faces.size()) + 16;
  TCandidates cand(m, o);
  for (int round = 0; round < max_rounds; ++round) {
    bool changed = false;
    const int nf = static_cast<int>(m.faces.size());
    for (int f = 0; f < nf; ++f) {
      const auto fv = m.faces[f];
      const int n = static_cast<int>(fv.size());
      // Find a T corner k whose next corner is also a T (two on one span).
      auto mark = [&](int i) { return cand.is_t(f, i); };
      int k = -1;
      for (int i = 0; i < n; ++i)
        if (mark(i) && mark((i + 1) % n) && !mark((i + n - 1) % n)) {
          k = i;
          break;
        }
      if (k < 0) continue;
      // a = previous geometric corner of the span, d = the geometric corner before a.
      int ia = (k + n - 1) % n;
      int id = (ia + n - 1) % n;
      while (mark(id) && id != k) id = (id + n - 1) % n;
      if (id == k) continue;
      std::vector<int> f1, f2;  // f1 = (d ... a, t1), f2 = (t1, t2, ..., d)
      for (int i = id;; i = (i + 1) % n) {
        f1.push_back(fv[i]);
        if (i == k) break;
      }
      for (int i = k;; i = (i + 1) % n) {
        f2.push_back(fv[i]);
        if (i == id) break;
      }
      if (f1.size() < 3 || f2.size() < 3) continue;
      m.faces[f] = f1;
      m.faces.push_back(f2);
      if (!m.face_lines.empty()) m.face_lines.push_back(f < static_cast<int>(m.face_lines.size()) ? m.face_lines[f] : 0);
      hole.push_back(hole[f]);
      cand.split(f, fv);
      ++splits;
      changed = true;
      break;  // the T-vertices after each split
    }
    if (!changed) break;
  }
  const std::vector<TVertex> tvs = cand.list();
  m.tags.holes.clear();
  for (int f = 0; f < static_cast<int>(hole.size()); ++f)
    if (hole[f]) m.tags.holes.push_back(f);
  m.tags.t_vertices.clear();
  for (const auto& t : tvs) m.tags.t_vertices.push_back(t.vertex);
  if (stats) {
    stats->t_vertices = static_cast<int>(tvs.size());
    stats->tagged = static_cast<int>(std::count_if(tvs.begin(), tvs.end(), [](const TVertex& t) { return t.tagged; }));
    int ntag = 0;
    for (int v : mesh.tags.t_vertices)
      if (v >= 0 && v < static_cast<int>(mesh.points.size())) ++ntag;
    stats->rejected_tags = std::max(0, ntag - stats->tagged);
    stats->split_faces = splits;
  }
  return m;
}

}  // namespace qc

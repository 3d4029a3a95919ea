#include "testing/shapes.h"

#include "core/constants.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace qc {

double ShapeRng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = 0;
  do u1 = uniform();
  while (u1 <= 1e-300);
  double u2 = uniform();
  double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return rad * std::cos(2.0 * kPi * u2);
}

namespace {

struct P2 {
  double x, y;
};

double orient2d(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// > 0 when d is inside the circumcircle of the ccw triangle (a, b, c).
double incircle(const P2& a, const P2& b, const P2& c, const P2& d) {
  double adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y, cdx = c.x - d.x, cdy = c.y - d.y;
  double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

/// Bowyer-Watson Delaunay triangulation with neighbour links and walking point location.
/// Returns ccw triangles over the input points (super-triangle ones removed).
std::vector<std::array<int, 3>> delaunay2d(const std::vector<P2>& input) {
  struct Tri {
    int v[3];
    int nb[3];  // neighbour opposite v[k]
    bool alive;
  };
  const int n = static_cast<int>(input.size());
  std::vector<P2> pts = input;
  double lox = 1e300, loy = 1e300, hix = -1e300, hiy = -1e300;
  for (const auto& p : pts) {
    lox = std::min(lox, p.x), loy = std::min(loy, p.y), hix = std::max(hix, p.x), hiy = std::max(hiy, p.y);
  }
  double cx = 0.5 * (lox + hix), cy = 0.5 * (loy + hiy), ext = std::max(hix - lox, hiy - loy) + 1e-9;
  pts.push_back({cx - 30 * ext, cy - 30 * ext});
  pts.push_back({cx + 30 * ext, cy - 30 * ext});
  pts.push_back({cx, cy + 30 * ext});
  std::vector<Tri> T;
  T.reserve(2 * n + 16);
  T.push_back({{n, n + 1, n + 2}, {-1, -1, -1}, true});
  // Insertion order: snake order over a coarse grid (keeps the walks short), deterministic.
  const int g = std::max(1, static_cast<int>(std::sqrt(n / 4.0)));
  std::vector<int> order(n);
  std::vector<long> key(n);
  for (int i = 0; i < n; ++i) {
    order[i] = i;
    int gx = std::min(g - 1, static_cast<int>((pts[i].x - lox) / (hix - lox + 1e-300) * g));
    int gy = std::min(g - 1, static_cast<int>((pts[i].y - loy) / (hiy - loy + 1e-300) * g));
    if (gy & 1) gx = g - 1 - gx;
    key[i] = static_cast<long>(gy) * g + gx;
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  int last = 0;
  std::vector<int> bad, stack;
  std::vector<char> is_bad;
  struct BEdge {
    int a, b, outside, tri;
  };
  std::vector<BEdge> boundary;
  for (int pi : order) {
    const P2& p = pts[pi];
    // Walk to the triangle containing p.
    int t = last;
    for (int steps = 0;; ++steps) {
      const Tri& tr = T[t];
      int next = -1;
      for (int k = 0; k < 3; ++k) {
        if (orient2d(pts[tr.v[(k + 1) % 3]], pts[tr.v[(k + 2) % 3]], p) < 0) {
          next = tr.nb[k];
          break;
        }
      }
      if (next < 0) break;
      t = next;
      if (steps > 4 * static_cast<int>(T.size()) + 100) throw std::logic_error("delaunay2d: walk did not terminate");
    }
    // Cavity: triangles whose circumcircle contains p (connected, grown from t).
    if (is_bad.size() < T.size()) is_bad.resize(T.size() + 1024, 0);
    bad.clear();
    stack.assign(1, t);
    is_bad[t] = 1;
    while (!stack.empty()) {
      int c = stack.back();
      stack.pop_back();
      bad.push_back(c);
      for (int k = 0; k < 3; ++k) {
        int nb = T[c].nb[k];
        if (nb < 0 || is_bad[nb]) continue;
        const Tri& q = T[nb];
        if (incircle(pts[q.v[0]], pts[q.v[1]], pts[q.v[2]], p) > 0) {
          is_bad[nb] = 1;
          stack.push_back(nb);
        }
      }
    }
    boundary.clear();
    for (int c : bad)
      for (int k = 0; k < 3; ++k) {
        int nb = T[c].nb[k];
        if (nb >= 0 && is_bad[nb]) continue;
        boundary.push_back({T[c].v[(k + 1) % 3], T[c].v[(k + 2) % 3], nb, -1});
      }
    for (int c : bad) {
      T[c].alive = false;
    }
    // New triangles (a, b, p); reuse dead slots of the cavity first.
    size_t reuse = 0;
    for (auto& e : boundary) {
      int idx;
      if (reuse < bad.size()) {
        idx = bad[reuse++];
      } else {
        idx = static_cast<int>(T.size());
        T.push_back({});
        if (is_bad.size() < T.size()) is_bad.resize(T.size() + 1024, 0);
      }
      T[idx] = {{e.a, e.b, pi}, {-1, e.outside, -1}, true};
      // fix: nb opposite v[0]=a is edge (b,p); opposite v[1]=b is edge (p,a); opposite v[2]=p is (a,b)
      T[idx].nb[0] = -1;
      T[idx].nb[1] = -1;
      T[idx].nb[2] = e.outside;
      e.tri = idx;
      if (e.outside >= 0) {
        Tri& o = T[e.outside];
        for (int k = 0; k < 3; ++k)
          if (o.v[(k + 1) % 3] == e.b && o.v[(k + 2) % 3] == e.a) o.nb[k] = idx;
      }
    }
    for (auto& e : boundary) {
      for (auto& f : boundary) {
        if (f.a == e.b) T[e.tri].nb[0] = f.tri;  // edge (b,p) shared with (b, c, p)
        if (f.b == e.a) T[e.tri].nb[1] = f.tri;  // edge (p,a) shared with (c, a, p)
      }
    }
    for (int c : bad) is_bad[c] = 0;
    for (auto& e : boundary) is_bad[e.tri] = 0;
    last = boundary.empty() ? last : boundary.front().tri;
    if (reuse < bad.size()) {
      // Cavity had more triangles than new ones (cannot happen: #new = #old + 2), keep them dead.
    }
  }
  std::vector<std::array<int, 3>> out;
  for (const auto& t : T)
    if (t.alive && t.v[0] < n && t.v[1] < n && t.v[2] < n) out.push_back({t.v[0], t.v[1], t.v[2]});
  return out;
}

/// Uniform spatial hash for the minimum-distance test of dart throwing.
class DartGrid {
 public:
  explicit DartGrid(double d) : d_(d) {}
  bool far_enough(const Vec3d& p) const {
    auto c = cell(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const Vec3d& q : it->second)
            if ((q - p).sqrnorm() < d_ * d_) return false;
        }
    return true;
  }
  void add(const Vec3d& p) {
    auto c = cell(p);
    cells_[key(c[0], c[1], c[2])].push_back(p);
  }

 private:
  std::array<long, 3> cell(const Vec3d& p) const {
    return {static_cast<long>(std::floor(p[0] / d_)), static_cast<long>(std::floor(p[1] / d_)),
            static_cast<long>(std::floor(p[2] / d_))};
  }
  static std::uint64_t key(long x, long y, long z) {
    return (static_cast<std::uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<std::uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(z & 0x1FFFFF);
  }
  double d_;
  std::unordered_map<std::uint64_t, std::vector<Vec3d>> cells_;  // lookups only, never iterated
};

/// Dart-throwing spacing for n points on area A (about 70% of the random-packing limit).
double dart_spacing(double area, int n) { return 0.7 * std::sqrt(area / std::max(1, n)); }

TriMesh build_mesh(const std::vector<Vec3d>& pts, const std::vector<std::array<int, 3>>& tris) {
  TriMesh m;
  std::vector<VertexHandle> vh;
  vh.reserve(pts.size());
  for (const auto& p : pts) vh.push_back(m.add_vertex(p));
  for (const auto& t : tris) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) throw std::logic_error("shapes: degenerate triangle");
    auto f = m.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    if (!f.is_valid()) throw std::logic_error("shapes: non-manifold triangulation");
  }
  for (auto v : m.vertices())
    if (m.is_isolated(v)) throw std::logic_error("shapes: isolated vertex");
  m.update_normals();
  return m;
}

/// A parametric surface over the scaled domain [0, W) × [0, H] (periodic in s; in t too if
/// periodic_t, else with boundary lines t = 0 and t = H).
struct ParamSurface {
  double W = 1, H = 1;
  bool periodic_t = false;
  std::function<Vec3d(double, double)> X;
  std::function<double(double, double)> area_density;  // relative area element, max <= 1
  double area = 1;
  double min_scale = 1;  // minimum of |dX| / |d(s,t)| (conformal factor), for the margin
  // analytic geometry at (s, t)
  std::function<void(double, double, Vec3d& n, Vec3d& dmin, double& kmin, double& kmax)> analytic;
};

AnalyticShape sample_param_surface(const ParamSurface& S, const ShapeOptions& opt) {
  ShapeRng rng(opt.seed);
  const int target = std::max(16, opt.samples);
  const double d = dart_spacing(S.area, target);
  DartGrid grid(d);
  std::vector<P2> uv;
  std::vector<Vec3d> pts;
  double clearance = 0;
  if (!S.periodic_t) {
    // Boundary lines: jittered, evenly spread points; spacing in the parameter domain is what the
    // Gabriel clearance below refers to.
    for (int side = 0; side < 2; ++side) {
      double t = side == 0 ? 0.0 : S.H;
      // 3D length of the boundary loop ~ W * sqrt(density) is unknown in general: measure it.
      double len = 0;
      const int m = 512;
      for (int i = 0; i < m; ++i) len += (S.X((i + 1) * S.W / m, t) - S.X(i * S.W / m, t)).norm();
      int nb = std::max(8, static_cast<int>(std::lround(len / (1.05 * d))));
      double step = S.W / nb;
      clearance = std::max(clearance, 0.75 * step * 1.2);
      double phase = rng.uniform(0, step);
      for (int i = 0; i < nb; ++i) {
        double s = std::fmod(phase + (i + rng.uniform(-0.15, 0.15)) * step + S.W, S.W);
        Vec3d p = S.X(s, t);
        uv.push_back({s, t});
        pts.push_back(p);
        grid.add(p);
      }
    }
  }
  const long max_attempts = 200L * target;
  long fails = 0;
  for (long attempt = 0; attempt < max_attempts && static_cast<int>(pts.size()) < target; ++attempt) {
    double s = rng.uniform(0, S.W), t = rng.uniform(0, S.H);
    if (S.area_density && rng.uniform() > S.area_density(s, t)) continue;
    if (!S.periodic_t && (t < clearance || t > S.H - clearance)) continue;
    Vec3d p = S.X(s, t);
    if (!grid.far_enough(p)) {
      if (++fails > 40L * target) break;
      continue;
    }
    uv.push_back({s, t});
    pts.push_back(p);
    grid.add(p);
  }
  const int n = static_cast<int>(uv.size());
  // Periodic copies within a margin.
  const double margin = 6.0 * d / S.min_scale;
  std::vector<P2> ext;
  std::vector<int> orig;
  for (int i = 0; i < n; ++i) {
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        if (!S.periodic_t && dv != 0) continue;
        P2 q{uv[i].x + du * S.W, uv[i].y + dv * S.H};
        if (q.x < -margin || q.x > S.W + margin) continue;
        if (S.periodic_t && (q.y < -margin || q.y > S.H + margin)) continue;
        ext.push_back(q);
        orig.push_back(i);
      }
  }
  auto tris = delaunay2d(ext);
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : tris) {
    double cx = (ext[t[0]].x + ext[t[1]].x + ext[t[2]].x) / 3.0;
    double cy = (ext[t[0]].y + ext[t[1]].y + ext[t[2]].y) / 3.0;
    if (cx < 0 || cx >= S.W) continue;
    if (S.periodic_t && (cy < 0 || cy >= S.H)) continue;
    kept.push_back({orig[t[0]], orig[t[1]], orig[t[2]]});
  }
  AnalyticShape out;
  out.normal.resize(n);
  out.dir_min.resize(n);
  out.dir_max.resize(n);
  out.k_min.resize(n);
  out.k_max.resize(n);
  for (int i = 0; i < n; ++i) {
    S.analytic(uv[i].x, uv[i].y, out.normal[i], out.dir_min[i], out.k_min[i], out.k_max[i]);
    out.dir_max[i] = OpenMesh::cross(out.normal[i], out.dir_min[i]);
  }
  if (opt.normal_noise > 0) {
    Vec3d lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
    for (const auto& p : pts) lo.minimize(p), hi.maximize(p);
    double sigma = opt.normal_noise * (hi - lo).norm();
    for (int i = 0; i < n; ++i) pts[i] += sigma * rng.normal() * out.normal[i];
  }
  out.mesh = build_mesh(pts, kept);
  return out;
}

/// 3D convex hull of points in convex position (incremental, O(n·F)); ccw outward triangles.
std::vector<std::array<int, 3>> convex_hull(const std::vector<Vec3d>& p) {
  const int n = static_cast<int>(p.size());
  if (n < 4) throw std::logic_error("convex_hull: fewer than 4 points");
  auto orient = [&](int a, int b, int c, const Vec3d& q) {
    return OpenMesh::dot(OpenMesh::cross(p[b] - p[a], p[c] - p[a]), q - p[a]);
  };
  int i3 = -1;
  for (int i = 3; i < n; ++i)
    if (std::abs(orient(0, 1, 2, p[i])) > 1e-9) {
      i3 = i;
      break;
    }
  if (i3 < 0) throw std::logic_error("convex_hull: coplanar points");
  std::vector<std::array<int, 3>> F;
  std::vector<char> alive;
  std::map<std::pair<int, int>, int> edge_face;
  auto add = [&](int a, int b, int c) {
    int id = static_cast<int>(F.size());
    F.push_back({a, b, c});
    alive.push_back(1);
    edge_face[{a, b}] = id;
    edge_face[{b, c}] = id;
    edge_face[{c, a}] = id;
  };
  if (orient(0, 1, 2, p[i3]) > 0) {  // i3 above (0,1,2): faces must point away from it
    add(0, 2, 1), add(0, 1, i3), add(1, 2, i3), add(2, 0, i3);
  } else {
    add(0, 1, 2), add(1, 0, i3), add(2, 1, i3), add(0, 2, i3);
  }
  std::vector<int> visible;
  std::vector<char> vis;
  for (int i = 3; i < n; ++i) {
    if (i == i3) continue;
    visible.clear();
    vis.assign(F.size(), 0);
    for (int f = 0; f < static_cast<int>(F.size()); ++f)
      if (alive[f] && orient(F[f][0], F[f][1], F[f][2], p[i]) > 1e-14) {
        visible.push_back(f);
        vis[f] = 1;
      }
    if (visible.empty()) continue;  // inside (numerically): dropped by the caller's check
    std::vector<std::pair<int, int>> horizon;
    for (int f : visible)
      for (int k = 0; k < 3; ++k) {
        int a = F[f][k], b = F[f][(k + 1) % 3];
        auto it = edge_face.find({b, a});
        if (it == edge_face.end() || !vis[it->second]) horizon.push_back({a, b});
      }
    for (int f : visible) {
      alive[f] = 0;
      for (int k = 0; k < 3; ++k) edge_face.erase({F[f][k], F[f][(k + 1) % 3]});
    }
    for (auto [a, b] : horizon) add(a, b, i);
  }
  std::vector<std::array<int, 3>> out;
  for (size_t f = 0; f < F.size(); ++f)
    if (alive[f]) out.push_back(F[f]);
  return out;
}

}  // namespace

AnalyticShape make_torus(double R, double r, const ShapeOptions& options) {
  if (!(R > r && r > 0)) throw std::invalid_argument("make_torus: need R > r > 0");
  // Conformal coordinates (u, w): dw = r dv / (R + r cos v), metric (R + r cos v)² (du² + dw²),
  // so the parameter-domain Delaunay triangulation is (locally) the 3D one: isotropic triangles.
  const double q = std::sqrt(R * R - r * r);
  const double kk = std::sqrt((R + r) / (R - r));
  auto v_of_w = [=](double w) {
    double ph = w * q / (2 * r);  // in [0, π)
    return 2.0 * std::atan2(kk * std::sin(ph), std::cos(ph));
  };
  ParamSurface S;
  S.W = 2 * kPi;
  S.H = 2 * kPi * r / q;
  S.periodic_t = true;
  S.min_scale = R - r;
  S.X = [=](double u, double w) {
    double v = v_of_w(w), rho = R + r * std::cos(v);
    return Vec3d(rho * std::cos(u), rho * std::sin(u), r * std::sin(v));
  };
  S.area_density = [=](double, double w) {
    double l = (R + r * std::cos(v_of_w(w))) / (R + r);
    return l * l;
  };
  S.area = 4 * kPi * kPi * R * r;
  S.analytic = [=](double u, double w, Vec3d& n, Vec3d& dmin, double& kmin, double& kmax) {
    double v = v_of_w(w);
    n = Vec3d(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
    dmin = Vec3d(-std::sin(u), std::cos(u), 0);
    kmin = std::cos(v) / (R + r * std::cos(v));
    kmax = 1.0 / r;
  };
  return sample_param_surface(S, options);
}

AnalyticShape make_cylinder(double radius, double height, const ShapeOptions& options) {
  if (!(radius > 0 && height > 0)) throw std::invalid_argument("make_cylinder: need radius, height > 0");
  ParamSurface S;
  S.W = 2 * kPi * radius;
  S.H = height;
  S.X = [=](double s, double t) {
    double u = s / radius;
    return Vec3d(radius * std::cos(u), radius * std::sin(u), t);
  };
  S.area = 2 * kPi * radius * height;
  S.analytic = [=](double s, double, Vec3d& n, Vec3d& dmin, double& kmin, double& kmax) {
    double u = s / radius;
    n = Vec3d(std::cos(u), std::sin(u), 0);
    dmin = Vec3d(0, 0, 1);
    kmin = 0;
    kmax = 1.0 / radius;
  };
  return sample_param_surface(S, options);
}

AnalyticShape make_revolution_surface(const ShapeOptions& options) {
  auto rad = [](double z) { return 1.0 + 0.3 * std::sin(z); };
  auto drad = [](double z) { return 0.3 * std::cos(z); };
  auto ddrad = [](double z) { return -0.3 * std::sin(z); };
  // Conformal coordinates (θ, w), dw = sqrt(1 + r'²) / r dz, tabulated; z(w) by interpolation.
  const int m = 4096;
  const double zmax = 2 * kPi;
  auto wtab = std::make_shared<std::vector<double>>(m + 1, 0.0);
  double area = 0;
  for (int i = 0; i < m; ++i) {
    double z = (i + 0.5) * zmax / m, g = std::sqrt(1 + drad(z) * drad(z));
    (*wtab)[i + 1] = (*wtab)[i] + g / rad(z) * zmax / m;
    area += 2 * kPi * rad(z) * g * zmax / m;
  }
  auto z_of_w = [=](double w) {
    const auto& T = *wtab;
    auto it = std::upper_bound(T.begin(), T.end(), w);
    int i = std::clamp(static_cast<int>(it - T.begin()) - 1, 0, m - 1);
    double f = (w - T[i]) / (T[i + 1] - T[i]);
    return (i + std::clamp(f, 0.0, 1.0)) * zmax / m;
  };
  const double H = (*wtab)[m];
  ParamSurface S;
  S.W = 2 * kPi;
  S.H = H;
  S.min_scale = 0.7;
  S.X = [=](double th, double w) {
    double z = w >= H ? zmax : z_of_w(w);
    return Vec3d(rad(z) * std::cos(th), rad(z) * std::sin(th), z);
  };
  S.area_density = [=](double, double w) {
    double l = rad(z_of_w(w)) / 1.3;
    return l * l;
  };
  S.area = area;
  S.analytic = [=](double th, double w, Vec3d& n, Vec3d& dmin, double& kmin, double& kmax) {
    double z = w >= H ? zmax : z_of_w(w);
    double r = rad(z), r1 = drad(z), r2 = ddrad(z), q = std::sqrt(1 + r1 * r1);
    n = Vec3d(std::cos(th), std::sin(th), -r1) / q;
    dmin = Vec3d(r1 * std::cos(th), r1 * std::sin(th), 1) / q;  // meridian
    double k_mer = -r2 / (q * q * q), k_par = 1.0 / (r * q);
    kmin = k_mer;
    kmax = k_par;
    if (k_mer > k_par) {  // not reached for this profile, kept for safety
      std::swap(kmin, kmax);
      dmin = Vec3d(-std::sin(th), std::cos(th), 0);
    }
  };
  return sample_param_surface(S, options);
}

AnalyticShape make_ellipsoid(double a, double b, double c, const ShapeOptions& options) {
  if (!(a > 0 && b > 0 && c > 0)) throw std::invalid_argument("make_ellipsoid: need a, b, c > 0");
  ShapeRng rng(options.seed);
  const int target = std::max(16, options.samples);
  // Knud Thomsen's approximation of the ellipsoid area (error < 1.1%).
  const double pe = 1.6075;
  double area = 4 * kPi * std::pow((std::pow(a * b, pe) + std::pow(a * c, pe) + std::pow(b * c, pe)) / 3.0, 1.0 / pe);
  const double d = dart_spacing(area, target);
  DartGrid grid(d);
  std::vector<Vec3d> sphere, pts;
  long fails = 0;
  for (long attempt = 0; attempt < 200L * target && static_cast<int>(pts.size()) < target; ++attempt) {
    double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * kPi), s = std::sqrt(std::max(0.0, 1 - z * z));
    Vec3d u(s * std::cos(phi), s * std::sin(phi), z);
    Vec3d p(a * u[0], b * u[1], c * u[2]);
    if (!grid.far_enough(p)) {
      if (++fails > 40L * target) break;
      continue;
    }
    grid.add(p);
    sphere.push_back(u);
    pts.push_back(p);
  }
  auto tris = convex_hull(sphere);
  // Drop points the hull skipped (numerically inside), remapping indices.
  std::vector<int> used(sphere.size(), -1);
  for (auto& t : tris)
    for (int k = 0; k < 3; ++k) used[t[k]] = 1;
  std::vector<int> remap(sphere.size(), -1);
  std::vector<Vec3d> kept;
  for (size_t i = 0; i < sphere.size(); ++i)
    if (used[i] > 0) {
      remap[i] = static_cast<int>(kept.size());
      kept.push_back(pts[i]);
    }
  for (auto& t : tris)
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
  const int n = static_cast<int>(kept.size());
  AnalyticShape out;
  out.normal.resize(n);
  out.dir_min.resize(n);
  out.dir_max.resize(n);
  out.k_min.resize(n);
  out.k_max.resize(n);
  for (int i = 0; i < n; ++i) {
    const Vec3d& p = kept[i];
    // Shape operator of the implicit surface F = x²/a² + y²/b² + z²/c²: S = P Hess P / |∇F|.
    Eigen::Vector3d g(2 * p[0] / (a * a), 2 * p[1] / (b * b), 2 * p[2] / (c * c));
    double gl = g.norm();
    Eigen::Vector3d nn = g / gl;
    Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - nn * nn.transpose();
    Eigen::Matrix3d Hs = Eigen::Vector3d(2 / (a * a), 2 / (b * b), 2 / (c * c)).asDiagonal();
    Eigen::Matrix3d Sop = P * Hs * P / gl;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Sop);
    // Of the three eigenvectors, drop the one closest to the normal.
    int drop = 0;
    double best = -1;
    for (int k = 0; k < 3; ++k) {
      double dd = std::abs(es.eigenvectors().col(k).dot(nn));
      if (dd > best) best = dd, drop = k;
    }
    int i0 = drop == 0 ? 1 : 0, i1 = drop == 2 ? 1 : 2;
    double k0 = es.eigenvalues()[i0], k1 = es.eigenvalues()[i1];
    Eigen::Vector3d v0 = es.eigenvectors().col(i0), v1 = es.eigenvectors().col(i1);
    if (k0 > k1) std::swap(k0, k1), std::swap(v0, v1);
    out.normal[i] = Vec3d(nn[0], nn[1], nn[2]);
    Vec3d dm(v0[0], v0[1], v0[2]);
    dm -= OpenMesh::dot(dm, out.normal[i]) * out.normal[i];
    out.dir_min[i] = dm.normalized();
    out.dir_max[i] = OpenMesh::cross(out.normal[i], out.dir_min[i]);
    out.k_min[i] = k0;
    out.k_max[i] = k1;
  }
  if (options.normal_noise > 0) {
    double sigma = options.normal_noise * 2 * Vec3d(a, b, c).norm();
    for (int i = 0; i < n; ++i) kept[i] += sigma * rng.normal() * out.normal[i];
  }
  out.mesh = build_mesh(kept, tris);
  return out;
}

TriMesh make_rounded_box(double hx, double hy, double hz, double radius, const ShapeOptions& options) {
  const double hmin = std::min({hx, hy, hz});
  if (!(hmin > 0) || radius < 0 || radius >= hmin)
    throw std::invalid_argument("make_rounded_box: need half extents > 0 and 0 <= radius < min half extent");
  ShapeRng rng(options.seed);
  const Vec3d h(hx, hy, hz);
  const double area = 8 * (hx * hy + hy * hz + hx * hz);
  const int target = std::max(64, options.samples);
  const double d = dart_spacing(area, target);
  std::vector<Vec3d> pts;
  // Corners: index by sign bits.
  int corner[8];
  for (int k = 0; k < 8; ++k) {
    corner[k] = static_cast<int>(pts.size());
    pts.push_back(Vec3d(k & 1 ? hx : -hx, k & 2 ? hy : -hy, k & 4 ? hz : -hz));
  }
  // 12 edges: along axis ax, from corner with bit ax = 0 to bit ax = 1. Interior points jittered.
  std::map<std::pair<int, int>, std::vector<int>> edge_pts;  // (corner lo, corner hi) -> ordered ids
  for (int ax = 0; ax < 3; ++ax)
    for (int k = 0; k < 8; ++k) {
      if (k & (1 << ax)) continue;
      int c0 = k, c1 = k | (1 << ax);
      double L = 2 * h[ax];
      int m = std::max(2, static_cast<int>(std::lround(L / (1.05 * d))));
      std::vector<int> ids{corner[c0]};
      for (int i = 1; i < m; ++i) {
        double t = (i + rng.uniform(-0.15, 0.15)) / m;
        Vec3d p = pts[corner[c0]];
        p[ax] = -h[ax] + t * L;
        ids.push_back(static_cast<int>(pts.size()));
        pts.push_back(p);
      }
      ids.push_back(corner[c1]);
      edge_pts[{c0, c1}] = ids;
    }
  std::vector<std::array<int, 3>> tris;
  // 6 faces: normal axis ax, sign sg. Local axes (a1, a2) with a1 × a2 = outward normal.
  for (int ax = 0; ax < 3; ++ax)
    for (int sg = 0; sg < 2; ++sg) {
      int a1 = (ax + 1) % 3, a2 = (ax + 2) % 3;
      if (sg == 0) std::swap(a1, a2);  // flip orientation on the negative side
      const int fixed_bit = sg ? (1 << ax) : 0;
      std::vector<P2> uv;
      std::vector<int> ids;
      auto local = [&](const Vec3d& p) { return P2{p[a1] + h[a1], p[a2] + h[a2]}; };
      // Boundary: the 4 edges of this face (those along a1 or a2 with bit ax == sg).
      std::vector<char> seen(pts.size(), 0);
      double max_step = 0;
      for (const auto& [key, list] : edge_pts) {
        int c0 = key.first, c1 = key.second;
        if ((c0 & (1 << ax)) != fixed_bit || (c1 & (1 << ax)) != fixed_bit) continue;
        for (size_t i = 0; i < list.size(); ++i) {
          if (i + 1 < list.size()) max_step = std::max(max_step, (pts[list[i + 1]] - pts[list[i]]).norm());
          if (seen[list[i]]) continue;
          seen[list[i]] = 1;
          uv.push_back(local(pts[list[i]]));
          ids.push_back(list[i]);
        }
      }
      const double clear = 0.75 * max_step * 1.2;
      DartGrid grid(d);
      for (int id : ids) grid.add(pts[id]);
      const double fa = 4 * h[a1] * h[a2];
      const int nt = static_cast<int>(target * fa / area);
      long fails = 0;
      int added = 0;
      for (long att = 0; att < 200L * nt && added < nt; ++att) {
        double s = rng.uniform(clear, 2 * h[a1] - clear), t = rng.uniform(clear, 2 * h[a2] - clear);
        Vec3d p(0, 0, 0);
        p[ax] = sg ? h[ax] : -h[ax];
        p[a1] = s - h[a1];
        p[a2] = t - h[a2];
        if (!grid.far_enough(p)) {
          if (++fails > 40L * nt) break;
          continue;
        }
        grid.add(p);
        uv.push_back({s, t});
        ids.push_back(static_cast<int>(pts.size()));
        pts.push_back(p);
        ++added;
      }
      for (const auto& t : delaunay2d(uv)) {
        // Rectangle sides are collinear point rows: skip the (zero-area) hull slivers if any.
        double ar = orient2d(uv[t[0]], uv[t[1]], uv[t[2]]);
        if (ar <= 1e-12 * d * d) continue;
        tris.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
      }
    }
  if (radius > 0) {
    const Vec3d inner = h - Vec3d(radius, radius, radius);
    for (auto& p : pts) {
      Vec3d c(std::clamp(p[0], -inner[0], inner[0]), std::clamp(p[1], -inner[1], inner[1]),
              std::clamp(p[2], -inner[2], inner[2]));
      Vec3d dv = p - c;
      double l = dv.norm();
      if (l > 0) p = c + radius * dv / l;
    }
  }
  if (options.normal_noise > 0) {
    TriMesh tmp = build_mesh(pts, tris);
    double sigma = options.normal_noise * 2 * h.norm();
    for (auto v : tmp.vertices()) pts[v.idx()] += sigma * rng.normal() * tmp.normal(v);
  }
  return build_mesh(pts, tris);
}

}  // namespace qc

// Taubin λ|μ denoising of a noisy input (denoise.h).
#include "remesh/denoise.h"

#include "core/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace qc {

namespace {
constexpr double kLambda = 0.5;
constexpr double kMu = -0.53;
}  // namespace

int taubin_steps(double mean_edge, double target_length, const DenoiseOptions& options) {
  if (!(mean_edge > 0) || !(target_length > 0) || options.max_steps <= 0) return 0;
  const double r = target_length / mean_edge;
  return static_cast<int>(std::min<double>(options.max_steps, std::floor(options.max_steps * r * r)));
}

TriMesh denoised(const TriMesh& M, int steps, const DenoiseOptions& options) {
  TriMesh out = M;
  if (steps <= 0) return out;
  const double radius = options.neighbour_radius_rel_median_edge > 0
                            ? options.neighbour_radius_rel_median_edge * median_edge_length(M)
                            : std::numeric_limits<double>::infinity();
  const double r2 = radius * radius;
  std::vector<Vec3d> p(out.n_vertices()), q(out.n_vertices());
  for (auto v : out.vertices()) p[v.idx()] = out.point(v);
  for (int it = 0; it < 2 * steps; ++it) {
    const double f = it % 2 == 0 ? kLambda : kMu;
    for (auto v : out.vertices()) {
      Vec3d c(0, 0, 0);
      int n = 0;
      for (auto w : out.vv_range(v))
        if ((M.point(w) - M.point(v)).sqrnorm() <= r2) c += p[w.idx()], ++n;
      const Vec3d& x = p[v.idx()];
      q[v.idx()] = n > 0 && !out.is_boundary(v) ? Vec3d(x + f * (c / static_cast<double>(n) - x)) : x;
    }
    p.swap(q);
  }
  for (auto v : out.vertices()) out.set_point(v, p[v.idx()]);
  return out;
}

}  // namespace qc

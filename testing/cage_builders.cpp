// Generated T-vertex test cages (see cage_builders.h).
#include "testing/cage_builders.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace qc {

double t_grid_height(const TGridSpec& s, double x, double y) {
  return s.amplitude * std::sin(0.8 * x) * std::cos(0.6 * y);
}

RawMesh make_t_grid(const TGridSpec& s) {
  if (s.nx < 1 || s.ny < 1) throw UsageError("make_t_grid: nx, ny must be >= 1");
  RawMesh m;
  m.source = "t_grid";
  auto vid = [&](int i, int j) { return j * (s.nx + 1) + i; };
  for (int j = 0; j <= s.ny; ++j)
    for (int i = 0; i <= s.nx; ++i) m.points.push_back(Vec3d(i, j, t_grid_height(s, i, j)));
  // Extra vertices on vertical side (line x = i, segment [j, j+1]): map t -> vertex.
  std::map<std::pair<int, int>, std::map<double, int>> side;
  std::map<std::pair<int, int>, int> strips;
  for (const auto& sp : s.splits) {
    int ci = sp[0], cj = sp[1], k = sp[2];
    if (ci < 0 || ci >= s.nx || cj < 0 || cj >= s.ny || k < 2) throw UsageError("make_t_grid: bad split");
    strips[{ci, cj}] = k;
    for (int line : {ci, ci + 1})
      for (int q = 1; q < k; ++q) {
        double t = static_cast<double>(q) / k;
        auto& mp = side[{line, cj}];
        bool found = false;
        for (const auto& kv : mp) found = found || std::abs(kv.first - t) < 1e-12;
        if (found) continue;
        Vec3d a = m.points[vid(line, cj)], b = m.points[vid(line, cj + 1)];
        mp[t] = static_cast<int>(m.points.size());
        m.points.push_back((1.0 - t) * a + t * b);
      }
  }
  auto side_between = [&](int line, int cj, double t0, double t1, bool ascending) {
    std::vector<int> out;
    auto it = side.find({line, cj});
    if (it == side.end()) return out;
    for (const auto& kv : it->second)
      if (kv.first > t0 + 1e-12 && kv.first < t1 - 1e-12) out.push_back(kv.second);
    if (!ascending) std::reverse(out.begin(), out.end());
    return out;
  };
  auto side_vertex = [&](int line, int cj, double t) {
    if (t <= 1e-12) return vid(line, cj);
    if (t >= 1 - 1e-12) return vid(line, cj + 1);
    for (const auto& kv : side[{line, cj}])
      if (std::abs(kv.first - t) < 1e-12) return kv.second;
    return -1;
  };
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      auto st = strips.find({i, j});
      int k = st == strips.end() ? 1 : st->second;
      for (int q = 0; q < k; ++q) {
        double t0 = static_cast<double>(q) / k, t1 = static_cast<double>(q + 1) / k;
        std::vector<int> f;
        f.push_back(side_vertex(i, j, t0));
        f.push_back(side_vertex(i + 1, j, t0));
        for (int v : side_between(i + 1, j, t0, t1, true)) f.push_back(v);
        f.push_back(side_vertex(i + 1, j, t1));
        f.push_back(side_vertex(i, j, t1));
        for (int v : side_between(i, j, t0, t1, false)) f.push_back(v);
        m.faces.push_back(f);
        m.face_lines.push_back(0);
      }
    }
  return m;
}

}  // namespace qc

#include "export/export_limit_surface.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace qc::gltf {
namespace {

bool cage_is_closed(const RawMesh& cage) {
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : cage.faces)
    for (size_t i = 0; i < f.size(); ++i) {
      const int a = f[i], b = f[(i + 1) % f.size()];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i < 2) return false;
    i = j;
  }
  return !edges.empty() && cage.tags.holes.empty();
}

}  // namespace

ExportStats export_limit_surface(const RawMesh& cage, const std::filesystem::path& out,
                                 const ExportOptions& options) {
  if (options.levels < 0 || options.levels > 10) throw UsageError("levels must lie in [0, 10]");
  check_output_path(out);
  ExportStats st;
  st.cage_closed = cage_is_closed(cage);

  SubdivOptions sub = options.subdiv;
  sub.levels = options.levels;
  sub.limit = true;
  progress_stage(options.progress, "subdivide", 1);
  const SurfaceMesh surface = subdivide(cage, sub, &st.subdiv);
  progress_advance(options.progress);
  check_interrupt();

  progress_stage(options.progress, "tessellate", 1);
  TessellateResult tess = tessellate(surface, options.tessellate);
  st.tessellate = tess.stats;
  st.edges = check_edges(tess.mesh.triangles);
  progress_advance(options.progress);
  check_interrupt();

  progress_stage(options.progress, "write glTF", 1);
  st.gltf = write_gltf(out, tess.mesh, options.gltf, options.include_cage ? &cage : nullptr);
  progress_advance(options.progress);
  return st;
}

}  // namespace qc::gltf

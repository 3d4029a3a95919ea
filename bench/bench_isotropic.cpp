// Benchmark of isotropic remeshing (paper §3.2, remesh/isotropic_remesh.h) on the shared meshes:
// bunny.off (70k faces) to 10k vertices (target: < 1.5 s) and igea.ply (269k faces, PLY
// tristrips) to 20k vertices, omega = 0 and omega = 0.1, one thread (and bunny on all cores).
// Loading/repair is outside the timed loop;
// the ReferenceSurface (BVH, features) is built inside it (part of the stage's cost).
// Counters: output vertices, fraction of triangles with min angle < 30 degrees, passes.
// Skips when the shared meshes are absent (QC_TEST_DATA overrides the configured default).
#include "remesh/isotropic_remesh.h"
#include "core/load.h"
#include "core/repair.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

namespace {

const qc::TriMesh* shared_mesh(const std::string& name) {
  static std::map<std::string, std::unique_ptr<qc::TriMesh>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  const char* env = std::getenv("QC_TEST_DATA");
  const std::filesystem::path root = env && *env ? env : QC_TEST_DATA_DEFAULT;
  const auto path = root / "meshes" / name;
  std::unique_ptr<qc::TriMesh> m;
  if (std::filesystem::exists(path)) m = std::make_unique<qc::TriMesh>(qc::load_trimesh(path.string()));
  return (cache[name] = std::move(m)).get();
}

void run(benchmark::State& state, const std::string& name, int target, double omega, int threads = 1) {
  const qc::TriMesh* m = shared_mesh(name);
  if (!m) {
    state.SkipWithError((name + " not found (set QC_TEST_DATA)").c_str());
    return;
  }
  qc::IsotropicOptions o;
  o.target_vertices = target;
  o.omega_rel_diag = omega;
  o.threads = threads;
  qc::IsotropicStats last;
  for (auto _ : state) {
    qc::IsotropicResult r = qc::isotropic_remesh(*m, o);
    benchmark::DoNotOptimize(r.mesh.n_vertices());
    last = r.stats;
  }
  state.counters["vertices"] = last.vertices;
  state.counters["below30_pct"] = 100.0 * last.fraction_below_30deg;
  state.counters["passes"] = static_cast<double>(last.passes.size());
}

void BM_Bunny10k(benchmark::State& s) { run(s, "bunny.off", 10000, 0.0); }
void BM_Bunny10kAllCores(benchmark::State& s) { run(s, "bunny.off", 10000, 0.0, 0); }
void BM_Bunny10kOmega(benchmark::State& s) { run(s, "bunny.off", 10000, 0.1); }
void BM_Igea20k(benchmark::State& s) { run(s, "igea.ply", 20000, 0.0); }

BENCHMARK(BM_Bunny10k)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Bunny10kAllCores)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_Bunny10kOmega)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_Igea20k)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();

// Benchmark of the §3.1 field stage on ../shared/meshes bunny.off (35k vertices, target < 1 s for
// curvature + smoothing) and igea.ply (134k vertices): principal curvatures alone (1 thread and all
// threads), the full compute_cross_field (curvature + 4-RoSy smoothing + per-face permutations),
// and 1M CrossField::frame_at evaluations. Skips when the shared meshes are absent.
#include "remesh/cross_field.h"
#include "core/load.h"
#include "core/repair.h"
#include "testing/shapes.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

namespace {

const qc::TriMesh* shared_mesh(const std::string& name) {
  static std::map<std::string, std::unique_ptr<qc::TriMesh>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  const char* env = std::getenv("QC_TEST_DATA");
  std::filesystem::path root = env && *env ? env : QC_TEST_DATA_DEFAULT;
  auto path = root / "meshes" / name;
  std::unique_ptr<qc::TriMesh> m;
  if (std::filesystem::exists(path)) m = std::make_unique<qc::TriMesh>(qc::load_trimesh(path.string()));
  return (cache[name] = std::move(m)).get();
}

const char* kMeshes[] = {"bunny.off", "igea.ply"};

void BM_Curvature(benchmark::State& state) {
  const qc::TriMesh* m = shared_mesh(kMeshes[state.range(0)]);
  if (!m) {
    state.SkipWithError("shared mesh not found (set QC_TEST_DATA)");
    return;
  }
  qc::CurvatureOptions o;
  o.threads = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(qc::estimate_curvature(*m, o));
  state.SetLabel(std::string(kMeshes[state.range(0)]) + " threads=" + std::to_string(state.range(1)));
  state.counters["vertices"] = static_cast<double>(m->n_vertices());
}
BENCHMARK(BM_Curvature)->Args({0, 1})->Args({0, 0})->Args({1, 1})->Args({1, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CrossField(benchmark::State& state) {
  const qc::TriMesh* m = shared_mesh(kMeshes[state.range(0)]);
  if (!m) {
    state.SkipWithError("shared mesh not found (set QC_TEST_DATA)");
    return;
  }
  const qc::Features f = qc::detect_features(*m);
  qc::CrossFieldStats st;
  for (auto _ : state) benchmark::DoNotOptimize(qc::compute_cross_field(*m, f, {}, &st));
  state.SetLabel(kMeshes[state.range(0)]);
  state.counters["vertices"] = static_cast<double>(m->n_vertices());
  state.counters["singularities"] = st.singularities;
  state.counters["curvature_s"] = st.seconds_curvature;
  state.counters["smoothing_s"] = st.seconds_smoothing;
}
BENCHMARK(BM_CrossField)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrameAt(benchmark::State& state) {
  const qc::TriMesh* m = shared_mesh("bunny.off");
  if (!m) {
    state.SkipWithError("shared mesh not found (set QC_TEST_DATA)");
    return;
  }
  static const qc::CrossField cf = qc::compute_cross_field(*m, qc::detect_features(*m));
  std::vector<qc::SurfaceLocation> locs;
  qc::ShapeRng rng(5);
  const int nf = static_cast<int>(m->n_faces());
  for (int i = 0; i < 1 << 20; ++i) {
    double a = rng.uniform(), b = rng.uniform() * (1 - a);
    locs.push_back({qc::FaceHandle(static_cast<int>(rng.uniform() * nf)), qc::Vec3d(a, b, 1 - a - b)});
  }
  for (auto _ : state) {
    double acc = 0;
    for (const auto& l : locs) acc += cf.frame_at(l).x[0];
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(locs.size()));
}
BENCHMARK(BM_FrameAt)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Benchmark of qc::SurfaceIndex on bunny.off (../shared/meshes): BVH build, and batches of 1M
// closest-point queries (points uniform in the bounding box enlarged by 10%, and points near the
// surface: vertices displaced by N(0, 1% of the diagonal), random and in file order). Skips when the shared mesh is absent.
#include "core/surface_index.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>

namespace {

const qc::TriMesh* bunny() {
  static std::unique_ptr<qc::TriMesh> mesh = [] {
    const char* env = std::getenv("QC_TEST_DATA");
    std::filesystem::path root = env && *env ? env : QC_TEST_DATA_DEFAULT;
    auto path = root / "meshes" / "bunny.off";
    auto m = std::make_unique<qc::TriMesh>();
    if (!std::filesystem::exists(path) || !OpenMesh::IO::read_mesh(*m, path.string())) return std::unique_ptr<qc::TriMesh>();
    return m;
  }();
  return mesh.get();
}

// kind 0: uniform in the enlarged bbox; 1: random vertices + N(0, 1% diag) noise; 2: the same
// displacements but visiting the vertices in file order (coherent, like back-projection sweeps).
std::vector<qc::Vec3d> query_points(const qc::SurfaceIndex& idx, int kind, int n) {
  std::mt19937 rng(42);
  const qc::Vec3d lo = idx.bbox_min(), hi = idx.bbox_max();
  const double diag = (hi - lo).norm();
  std::vector<qc::Vec3d> pts;
  pts.reserve(n);
  if (kind > 0) {
    std::normal_distribution<double> g(0.0, 0.01 * diag);
    const auto& m = idx.mesh();
    const int nv = static_cast<int>(m.n_vertices());
    std::uniform_int_distribution<int> pick(0, nv - 1);
    for (int i = 0; i < n; ++i) {
      const int v = kind == 1 ? pick(rng) : static_cast<int>(static_cast<long>(i) * nv / n);
      pts.push_back(m.point(qc::VertexHandle(v)) + qc::Vec3d(g(rng), g(rng), g(rng)));
    }
  } else {
    std::uniform_real_distribution<double> u(-0.05, 1.05);
    for (int i = 0; i < n; ++i) {
      qc::Vec3d t(u(rng), u(rng), u(rng));
      pts.push_back(qc::Vec3d(lo[0] + t[0] * (hi[0] - lo[0]), lo[1] + t[1] * (hi[1] - lo[1]),
                              lo[2] + t[2] * (hi[2] - lo[2])));
    }
  }
  return pts;
}

void BM_Build(benchmark::State& state) {
  const qc::TriMesh* m = bunny();
  if (!m) {
    state.SkipWithError("bunny.off not found (set QC_TEST_DATA)");
    return;
  }
  for (auto _ : state) {
    qc::SurfaceIndex idx(*m);
    benchmark::DoNotOptimize(idx.num_nodes());
  }
  qc::SurfaceIndex idx(*m);
  state.counters["triangles"] = idx.num_triangles();
  state.counters["nodes"] = idx.num_nodes();
  state.counters["depth"] = idx.depth();
}

void run_queries(benchmark::State& state, int kind) {
  const qc::TriMesh* m = bunny();
  if (!m) {
    state.SkipWithError("bunny.off not found (set QC_TEST_DATA)");
    return;
  }
  qc::SurfaceIndex idx(*m);
  const int n = 1000000;
  const auto pts = query_points(idx, kind, n);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : pts) sum += idx.closest(p).distance;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * n);
}

void BM_Query1M_Box(benchmark::State& state) { run_queries(state, 0); }
void BM_Query1M_NearSurface(benchmark::State& state) { run_queries(state, 1); }
void BM_Query1M_NearSurfaceCoherent(benchmark::State& state) { run_queries(state, 2); }

}  // namespace

BENCHMARK(BM_Build)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Query1M_Box)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Query1M_NearSurface)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Query1M_NearSurfaceCoherent)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();

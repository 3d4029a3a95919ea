// Benchmarks of subdiv/: uniform refinement (ours vs OpenSubdiv) and limit evaluation on a
// generated T-vertex grid, and OpenSubdiv Far's refinement + limit of a cage file
// ($QC_BENCH_CAGE, levels $QC_BENCH_LEVELS, default 3: the reference bench/speed.py times
// `quadcage subdivide --limit` against) and ours on that cage without the output file
// (BM_SubdivideLimitCageFile); no assertions (timings only).
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/limit.h"
#include "subdiv/osd_bridge.h"

#include "core/io.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

using namespace qc;

namespace {

RawMesh bench_cage(bool with_t) {
  TGridSpec s;
  s.nx = 40;
  s.ny = 40;
  if (with_t)
    for (int i = 2; i < 38; i += 6) s.splits.push_back({i, i, 2});
  return make_t_grid(s);
}

void BM_RefineOurs(benchmark::State& st) {
  RawMesh m = bench_cage(false);
  SubdivOptions o;
  o.levels = static_cast<int>(st.range(0));
  o.t_vertices = false;
  for (auto _ : st) benchmark::DoNotOptimize(refine(m, o).levels.back().points.data());
}
BENCHMARK(BM_RefineOurs)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_RefineOpenSubdiv(benchmark::State& st) {
  RawMesh m = bench_cage(false);
  for (auto _ : st) benchmark::DoNotOptimize(osd_refine(m, SchemeOptions{}, static_cast<int>(st.range(0)), OsdLimit::Skip).points.back().data());
}
BENCHMARK(BM_RefineOpenSubdiv)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_RefineWithTVertices(benchmark::State& st) {
  RawMesh m = bench_cage(true);
  SubdivOptions o;
  o.levels = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(refine(m, o).levels.back().points.data());
}
BENCHMARK(BM_RefineWithTVertices)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_Limit(benchmark::State& st) {
  RawMesh m = bench_cage(true);
  SubdivOptions o;
  o.levels = 3;
  SubdivResult r = refine(m, o);
  for (auto _ : st) benchmark::DoNotOptimize(evaluate_limit(r.levels.back(), r.scheme).normals.data());
}
BENCHMARK(BM_Limit)->Unit(benchmark::kMillisecond);

void BM_OpenSubdivFarCageFile(benchmark::State& st) {
  const char* path = std::getenv("QC_BENCH_CAGE");
  if (!path) {
    st.SkipWithError("set QC_BENCH_CAGE to a cage file");
    return;
  }
  const char* lv = std::getenv("QC_BENCH_LEVELS");
  const int levels = lv ? std::atoi(lv) : 3;
  const RawMesh m = read_raw_mesh(path);
  size_t points = 0;
  for (auto _ : st) {
    OsdRefinement r = osd_refine(m, SchemeOptions{}, levels, OsdLimit::Evaluate);
    points = r.limit_positions.size();
    benchmark::DoNotOptimize(r.limit_positions.data());
  }
  st.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_OpenSubdivFarCageFile)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(1);

// Ours on the same cage and scope (refinement + limit, no output file): subdivide(limit = true).
void BM_SubdivideLimitCageFile(benchmark::State& st) {
  const char* path = std::getenv("QC_BENCH_CAGE");
  if (!path) {
    st.SkipWithError("set QC_BENCH_CAGE to a cage file");
    return;
  }
  const char* lv = std::getenv("QC_BENCH_LEVELS");
  SubdivOptions o;
  o.levels = lv ? std::atoi(lv) : 3;
  o.limit = true;
  const RawMesh m = read_raw_mesh(path);
  size_t points = 0;
  for (auto _ : st) {
    SurfaceMesh s = subdivide(m, o);
    points = s.points.size();
    benchmark::DoNotOptimize(s.points.data());
  }
  st.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_SubdivideLimitCageFile)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(1);

}  // namespace
BENCHMARK_MAIN();

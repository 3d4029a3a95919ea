// Benchmarks of subdiv/: uniform refinement (ours vs OpenSubdiv) and limit evaluation on a
// generated T-vertex grid; no assertions (timings only).
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/limit.h"
#include "subdiv/osd_bridge.h"

#include <benchmark/benchmark.h>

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

}  // namespace
BENCHMARK_MAIN();

// Per-stage times of the remeshing pipeline: rockerarm.off at ~6,000 faces and
// fertility.off at ~9,500 faces (the paper's output sizes, Table 1), plus the alignment stage
// alone on a generated 10k-vertex torus (the paper: 15-20 s for 10k vertices on 2008 hardware).
// Stage times are reported as counters (seconds, wall clock of one run).
//   ./build/bin/bench_remesh [--benchmark_filter=...]   (QC_TEST_DATA overrides the data root)
#include "remesh/pipeline.h"
#include "core/load.h"
#include "core/repair.h"
#include "testing/shapes.h"
#include "remesh/spatial_order.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

namespace {

std::filesystem::path data_root() {
  if (const char* e = std::getenv("QC_TEST_DATA")) return e;
  return QC_TEST_DATA_DEFAULT;
}

void run_pipeline(benchmark::State& state, const char* file, int target_faces, int threads) {
  const auto path = data_root() / "meshes" / file;
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared mesh not found");
    return;
  }
  qc::TriMesh M = qc::load_trimesh(path.string());
  qc::RemeshOptions o;
  o.target_faces = target_faces;
  o.threads = threads;
  qc::RemeshResult r;
  for (auto _ : state) r = qc::remesh(M, o);
  for (const auto& t : r.timings) state.counters["s_" + t.stage] = t.seconds;
  // CPU seconds of the last run's alignment (the pipeline may run the stages twice, see pipeline.cpp).
  state.counters["cpu_align_last"] = r.alignment.cpu_seconds;
  state.counters["align_iters"] = static_cast<double>(r.alignment.iterations.size());
  state.counters["faces"] = static_cast<double>(r.cage.n_faces());
  int quads = 0;
  for (auto f : r.cage.faces()) quads += r.cage.valence(f) == 4;
  state.counters["quad_pct"] = 100.0 * quads / std::max<size_t>(1, r.cage.n_faces());
  state.counters["iso_vertices"] = r.isotropic.vertices;
}

void BM_Rockerarm6000(benchmark::State& s) { run_pipeline(s, "rockerarm.off", 6000, 1); }
void BM_Fertility9500(benchmark::State& s) { run_pipeline(s, "fertility.off", 9500, 1); }
void BM_Fertility9500Threads2(benchmark::State& s) { run_pipeline(s, "fertility.off", 9500, 2); }

void BM_AlignTorus10k(benchmark::State& state) {
  qc::ShapeOptions so;
  so.samples = 10000;
  qc::AnalyticShape s = qc::make_torus(2.0, 0.7, so);
  std::vector<qc::Frame> frames(s.mesh.n_vertices());
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = qc::Frame{s.dir_min[i], s.dir_max[i], s.normal[i]};
  qc::CrossField field = qc::CrossField::from_vertex_frames(s.mesh, frames);
  qc::ReferenceSurface ref(s.mesh);
  qc::AlignmentOptions o;
  o.threads = static_cast<int>(state.range(0));
  qc::AlignmentStats st;
  for (auto _ : state) {
    state.PauseTiming();
    qc::TriMesh mp = qc::spatially_ordered(qc::make_working_mesh(ref));  // as remesh() does
    state.ResumeTiming();
    st = qc::align_to_field(mp, field, ref, o);
    benchmark::DoNotOptimize(st.vertices_after);
  }
  state.counters["cpu_align"] = st.cpu_seconds;
  state.counters["vertices"] = st.vertices_after;
  state.counters["align_iters"] = static_cast<double>(st.iterations.size());
  if (!st.iterations.empty()) {
    state.counters["aligned_share"] = st.iterations.back().aligned_share;
    state.counters["error_deg"] = st.iterations.back().mean_error_deg;
  }
  // Wall seconds per phase (alignment.h: AlignmentPhaseSeconds).
  const qc::AlignmentPhaseSeconds& ph = st.phase_seconds;
  state.counters["s_frames"] = ph.frames;
  state.counters["s_param"] = ph.parameterize;
  state.counters["s_chains"] = ph.chains;
  state.counters["s_moves"] = ph.moves;
  state.counters["s_fold"] = ph.fold_check;
  state.counters["s_updates"] = ph.updates;
}

BENCHMARK(BM_Rockerarm6000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Fertility9500)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Fertility9500Threads2)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_AlignTorus10k)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

#include "fit/fit_json.h"

namespace qc {

nlohmann::json to_json(const LimitDeviation& d) {
  return {{"levels", d.levels}, {"hausdorff_pct", d.hausdorff_pct}, {"rms_pct", d.rms_pct},
          {"hausdorff_to_ref_pct", d.hausdorff_to_ref_pct}, {"hausdorff_from_ref_pct", d.hausdorff_from_ref_pct},
          {"rms_to_ref_pct", d.rms_to_ref_pct}, {"rms_from_ref_pct", d.rms_from_ref_pct},
          {"max_at", {d.max_at[0], d.max_at[1], d.max_at[2]}},
          {"max_on", d.max_side == DeviationSide::Limit ? "limit" : "reference"}, {"flipped_pct", d.flipped_pct},
          {"limit_vertices", d.limit_vertices}, {"limit_faces", d.limit_faces}};
}

nlohmann::json to_json(const LimitFitStats& s) {
  return {{"cage_vertices", s.cage_vertices}, {"free_vertices", s.free_vertices},
          {"sliding_vertices", s.sliding_vertices}, {"fixed_vertices", s.fixed_vertices},
          {"t_vertices", s.t_vertices}, {"samples", s.samples}, {"iterations", s.iterations},
          {"backoffs", s.backoffs}, {"reverted_vertices", s.reverted_vertices},
          {"t_reverted_vertices", s.t_reverted_vertices}, {"fine_checked", s.fine_checked}, {"fine_repairs_undone", s.fine_repairs_undone}, {"rejected_steps", s.rejected_steps},
          {"solver_iterations", s.solver_iterations},
          {"sample_rms_before_pct", s.sample_rms_before_pct}, {"sample_rms_after_pct", s.sample_rms_after_pct},
          {"sample_max_before_pct", s.sample_max_before_pct}, {"sample_max_after_pct", s.sample_max_after_pct},
          {"flipped_before", s.flipped_before}, {"flipped_after", s.flipped_after}, {"colours", s.colours},
          {"probes", s.probes}, {"seconds_matrix", s.seconds_matrix}, {"seconds", s.seconds_total},
          {"seconds_correspond", s.seconds_correspond}, {"seconds_solve", s.seconds_solve},
          {"seconds_guard", s.seconds_guard}, {"seconds_setup", s.seconds_setup},
          {"seconds_repair", s.seconds_repair}};
}

}  // namespace qc

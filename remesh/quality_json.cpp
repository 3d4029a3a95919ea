#include "remesh/quality_json.h"

#include <cmath>

namespace qc {

namespace {
nlohmann::json num(double x) {
  if (!std::isfinite(x)) return nullptr;
  if (x == std::floor(x) && std::abs(x) < 1e15) return static_cast<long>(x);
  return x;
}
}  // namespace

nlohmann::json to_json(const QualityReport& r) {
  nlohmann::json j;
  j["vertices"] = r.vertices;
  j["faces"] = r.faces;
  j["quads"] = r.quads;
  j["quad_pct"] = num(r.quad_pct);
  j["triangles"] = r.triangles;
  j["ngons"] = r.ngons;
  j["t_quads"] = r.t_quads;
  j["quad_pct_with_t"] = num(r.quad_pct_with_t);
  j["angle_dev_deg"] = num(r.angle_dev_deg);
  j["planarity_deg"] = num(r.planarity_deg);
  j["t_vertices"] = r.t_vertices;
  j["irregular_vertices"] = r.irregular_vertices;
  j["irregular_pct"] = num(r.irregular_pct);
  j["boundary_loops"] = r.boundary_loops;
  j["components"] = r.components;
  j["genus"] = num(r.genus);
  nlohmann::json g = nlohmann::json::array();
  for (double x : r.genus_per_component) g.push_back(num(x));
  j["genus_per_component"] = g;
  j["nonmanifold_edges"] = r.nonmanifold_edges;
  j["degenerate_faces"] = r.degenerate_faces;
  j["edge_length_cv"] = num(r.edge_length_cv);
  j["scaled_jacobian_min"] = num(r.scaled_jacobian_min);
  j["scaled_jacobian_mean"] = num(r.scaled_jacobian_mean);
  if (r.has_reference) {
    j["hausdorff_pct"] = num(r.hausdorff_pct);
    j["rms_pct"] = num(r.rms_pct);
    j["flipped_pct"] = num(r.flipped_pct);
    j["hausdorff_to_ref_pct"] = num(r.hausdorff_to_ref_pct);
    j["hausdorff_from_ref_pct"] = num(r.hausdorff_from_ref_pct);
    j["hausdorff_to_ref_at"] = {num(r.hausdorff_to_ref_at[0]), num(r.hausdorff_to_ref_at[1]), num(r.hausdorff_to_ref_at[2])};
    j["hausdorff_from_ref_at"] = {num(r.hausdorff_from_ref_at[0]), num(r.hausdorff_from_ref_at[1]),
                                  num(r.hausdorff_from_ref_at[2])};
    nlohmann::json at = nlohmann::json::array();
    for (const Vec3d& c : r.flipped_faces_at) at.push_back({num(c[0]), num(c[1]), num(c[2])});
    j["flipped_faces_at"] = at;
    j["rms_to_ref_pct"] = num(r.rms_to_ref_pct);
    j["rms_from_ref_pct"] = num(r.rms_from_ref_pct);
    j["samples_mesh"] = r.samples_mesh;
    j["samples_reference"] = r.samples_reference;
    j["reference_bbox_diagonal"] = num(r.reference_bbox_diagonal);
  }
  j["edges"] = r.edges;
  j["boundary_edges"] = r.boundary_edges;
  j["interior_vertices"] = r.interior_vertices;
  j["unreferenced_vertices"] = r.unreferenced_vertices;
  j["duplicate_faces"] = r.duplicate_faces;
  j["valid_quads"] = r.valid_quads;
  j["bbox_diagonal"] = num(r.bbox_diagonal);
  return j;
}

}  // namespace qc

// Quality report of a polygon mesh, the numbers of `quadcage stats` (the columns of the paper's
// Table 1, §5): counts, topology, quad quality and, against a reference surface, two-sided
// Hausdorff / RMS distance and flipped faces. Exact definitions of every field: docs/metrics.md.
// Topology counts follow ../shared/meshes/mesh_stats.py (the script behind MANIFEST.md) exactly.
//
// Input: a qc::RawMesh (indexed polygons as the file lists them, faces of any size); nothing is
// repaired: topology comes from an edge map, so non-manifold edges and vertices are counted rather
// than rejected. The reference is any triangle mesh wrapped in a SurfaceIndex. Units: angles in
// degrees, distances in % of the reference's bounding-box diagonal, shares in %.
// Where the paper is vague: a T-vertex is a valence-3 interior vertex with a corner wider than
// kStraightCornerDeg measured in its tangent plane, and an n-gon counts as a quad (a T-quad) when
// all its corners but four are such T-vertex corners (docs/metrics.md).
#pragma once

#include "core/constants.h"
#include "core/raw_mesh.h"
#include "core/surface_index.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace qc {

struct QualityOptions {
  double t_vertex_angle_deg = kStraightCornerDeg;  // a valence-3 interior vertex is a T-vertex when
                                                  // one of its corner angles exceeds this (degrees)
  long samples = 200000;      // area-proportional samples per surface for the distance metrics
                              // (the vertices are added to these); >= 0
  std::uint64_t seed = 1;     // seed of the stratified sampling (results are a function of it)
  int threads = 0;            // worker threads for the distance queries; 0 = hardware concurrency.
                              // Results do not depend on the thread count.
  bool vertex_classes = false; // also fill QualityReport::vertex_class (for pictures, tests)
};

/// Per-vertex class of QualityReport::vertex_class, by the definitions of docs/metrics.md.
enum VertexClass : signed char { kVertexOther = 0, kVertexT = 1, kVertexIrregular = 2 };

/// Every field of `quadcage stats`; the JSON keys are the field names. Angle and Jacobian fields
/// are NaN (JSON null) when the mesh has no valid quad; reference fields are NaN without --ref.
struct QualityReport {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // counts (faces by their declared number of indices)
  long vertices = 0, faces = 0, quads = 0, triangles = 0, ngons = 0;
  double quad_pct = 0;
  // quad quality (degrees, averaged over valid quads: 4 distinct vertices, no zero-length edge)
  double angle_dev_deg = kNaN, planarity_deg = kNaN;
  // T-quads: n-gons (n >= 5) whose corners other than T-vertex corners are exactly four, i.e.
  // quads with T-vertices on their sides (the paper counts these as quads; docs/metrics.md).
  long t_quads = 0;
  double quad_pct_with_t = 0;  // 100 (quads + t_quads) / faces
  // vertex classification (interior = every incident edge has exactly two faces)
  long t_vertices = 0, irregular_vertices = 0;
  double irregular_pct = 0;
  std::vector<signed char> vertex_class;    // per vertex, VertexClass (only with options.vertex_classes)
  // topology
  long boundary_loops = 0, components = 0;
  double genus = 0;                         // sum over components of (2 - chi - b) / 2
  std::vector<double> genus_per_component;  // sorted decreasing (as mesh_stats.py)
  long nonmanifold_edges = 0, degenerate_faces = 0;
  // edge / quad shape
  double edge_length_cv = kNaN, scaled_jacobian_min = kNaN, scaled_jacobian_mean = kNaN;
  // against a reference (% of the reference's bounding-box diagonal; flipped: % of faces)
  bool has_reference = false;
  double hausdorff_pct = kNaN, rms_pct = kNaN, flipped_pct = kNaN;
  // extras (also in JSON): one-sided distances, sample counts and supporting counts
  double hausdorff_to_ref_pct = kNaN, hausdorff_from_ref_pct = kNaN;
  Vec3d hausdorff_to_ref_at{kNaN, kNaN, kNaN};    // the point of the mesh farthest from the reference
  Vec3d hausdorff_from_ref_at{kNaN, kNaN, kNaN};  // the point of the reference farthest from the mesh
  /// Centroids (mean of the vertices) of the first kMaxFlippedListed flipped faces, file order.
  std::vector<Vec3d> flipped_faces_at;
  static constexpr int kMaxFlippedListed = 10;
  double rms_to_ref_pct = kNaN, rms_from_ref_pct = kNaN;
  long samples_mesh = 0, samples_reference = 0;
  long edges = 0, boundary_edges = 0, interior_vertices = 0, unreferenced_vertices = 0;
  long duplicate_faces = 0, valid_quads = 0;
  double bbox_diagonal = 0, reference_bbox_diagonal = kNaN;
};

/// Counts, topology and quad quality of `mesh` (no reference). Never throws on odd topology;
/// indices must be in range (the readers guarantee it; out-of-range indices raise InputError).
QualityReport compute_quality(const RawMesh& mesh, const QualityOptions& options = {});

/// Fills the reference fields of `report` (hausdorff_pct, rms_pct, flipped_pct and the extras):
/// dense deterministic samples on both surfaces, exact point-to-triangle distances via SurfaceIndex.
/// `reference` should be consistently oriented (build_trimesh does it) for flipped_pct to mean much.
void compare_to_reference(const RawMesh& mesh, const SurfaceIndex& reference, QualityReport* report,
                          const QualityOptions& options = {});

/// compute_quality followed by compare_to_reference.
QualityReport compute_quality(const RawMesh& mesh, const SurfaceIndex& reference, const QualityOptions& options = {});

/// Human-readable aligned two-column table (one metric per line, trailing newline).
std::string format_table(const QualityReport& report);

/// Area-proportional stratified samples on triangles (used for the distance metrics, exposed for
/// tests): triangle t gets round(N*C_t/A) - round(N*C_{t-1}/A) samples (C = cumulative area, so the
/// total is exactly N), placed stratified in the area-preserving map (sqrt(u), v) with offsets
/// from a generator seeded by (seed, t). Degenerate triangles get none.
std::vector<Vec3d> sample_triangles(const std::vector<std::array<Vec3d, 3>>& triangles, long n,
                                    std::uint64_t seed);

}  // namespace qc

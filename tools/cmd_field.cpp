// `quadcage field IN -o FIELD.csv|FIELD.obj [--guide FILE] [--feature-angle DEG] [--quiet]`:
// principal directions and the smoothed 4-symmetric cross field of the input mesh (paper §3.1).
#include "core/atomic_file.h"
#include "remesh/cross_field.h"
#include "remesh/features.h"
#include "core/io.h"
#include "core/repair.h"
#include "tools/cli.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <tuple>

namespace qc::cli {
namespace {

std::string lower_ext(const std::string& path) {
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void fmt(std::ostream& os, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  os << buf;
}

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o FIELD.csv (or FIELD.obj)");
  const std::string out = *args.value("output");
  const std::string ext = lower_ext(out);
  if (ext != "csv" && ext != "obj") throw UsageError("-o: output must end in .csv or .obj, got '" + out + "'");
  const bool quiet = args.flag("quiet");
  FeatureOptions fo;
  fo.angle_deg = args.get_double("feature-angle", fo.angle_deg, 0.0, 180.0);
  CrossFieldOptions co;
  co.curvature.radius_edge_factor = args.get_double("radius", co.curvature.radius_edge_factor, 0.1, 100.0);
  co.alignment_weight = args.get_double("alignment", co.alignment_weight, 0.0, 1e6);
  if (auto g = args.value("guide")) {
    co.guides = read_guide_file(*g);
    if (co.guides.empty()) throw InputError(*g, 0, "no key vectors");
  }
  check_output_path(out);

  const std::string in = args.positional()[0];
  RawMesh raw = read_raw_mesh(in);
  RepairReport rep;
  TriMesh M = build_trimesh(raw, &rep);
  if (!quiet)
    for (const auto& l : rep.lines()) std::cerr << "field: repair: " << l << "\n";
  Features F = detect_features(M, fo);
  CrossFieldStats st;
  CrossField cf = compute_cross_field(M, F, co, &st);

  if (ext == "csv") {
    // One row per input vertex, in input order (prop::kInputIndex). Vertices merged into an exact
    // twin by the repair report the twin's field; vertices used by no face get a zero direction.
    OpenMesh::VPropHandleT<int> input_index;
    const bool has_index = M.get_property_handle(input_index, prop::kInputIndex);
    std::vector<int> row_vertex(raw.points.size(), -1);
    std::map<std::tuple<double, double, double>, int> by_point;
    for (auto v : M.vertices()) {
      int i = has_index ? M.property(input_index, v) : v.idx();
      if (i >= 0 && static_cast<size_t>(i) < row_vertex.size() && row_vertex[i] < 0) row_vertex[i] = v.idx();
      const Vec3d& p = M.point(v);
      by_point.emplace(std::make_tuple(p[0], p[1], p[2]), v.idx());
    }
    for (size_t i = 0; i < row_vertex.size(); ++i)
      if (row_vertex[i] < 0) {
        const Vec3d& p = raw.points[i];
        auto it = by_point.find(std::make_tuple(p[0], p[1], p[2]));
        if (it != by_point.end()) row_vertex[i] = it->second;
      }
    write_file_atomic(out, [&](std::ostream& os) {
      os << "x,y,z,dx,dy,dz,kmin,kmax\n";
      for (size_t i = 0; i < raw.points.size(); ++i) {
        const Vec3d& p = raw.points[i];
        Vec3d d(0, 0, 0);
        double kmin = 0, kmax = 0;
        if (int v = row_vertex[i]; v >= 0) {
          d = cf.vertex_frame(VertexHandle(v)).x;
          kmin = cf.k_min()[v];
          kmax = cf.k_max()[v];
        }
        const double vals[8] = {p[0], p[1], p[2], d[0], d[1], d[2], kmin, kmax};
        for (int k = 0; k < 8; ++k) {
          if (k) os << ',';
          fmt(os, vals[k]);
        }
        os << '\n';
      }
    }, FileMode::Text);
  } else {
    // A cross of two line segments per vertex (length 0.8 × mean edge length), for viewing.
    double mean_edge = 0;
    for (auto e : M.edges()) mean_edge += M.calc_edge_length(e);
    mean_edge /= std::max<size_t>(1, M.n_edges());
    const double half = 0.4 * mean_edge;
    write_file_atomic(out, [&](std::ostream& os) {
      os << "# quadcage field: cross per vertex (x = smoothed min-curvature direction, y = n × x)\n";
      os << "# singularities " << st.singularities << " index_sum " << st.index_sum << "\n";
      for (auto v : M.vertices()) {
        const Frame& Fr = cf.vertex_frame(v);
        const Vec3d& p = M.point(v);
        for (const Vec3d& q : {p - half * Fr.x, p + half * Fr.x, p - half * Fr.y, p + half * Fr.y}) {
          os << "v ";
          fmt(os, q[0]);
          os << ' ';
          fmt(os, q[1]);
          os << ' ';
          fmt(os, q[2]);
          os << '\n';
        }
      }
      for (size_t i = 0; i < M.n_vertices(); ++i) {
        os << "l " << 4 * i + 1 << ' ' << 4 * i + 2 << '\n';
        os << "l " << 4 * i + 3 << ' ' << 4 * i + 4 << '\n';
      }
    }, FileMode::Text);
  }
  std::cout << "singularities " << st.singularities << " (index sum " << st.index_sum << " quarter turns)\n";
  if (!quiet) {
    std::fprintf(stderr, "field: %zu vertices, %d constrained by features, %d guide vertices; curvature %.3fs, smoothing %.3fs; wrote %s\n",
                 M.n_vertices(), st.constrained_vertices, st.guide_vertices, st.seconds_curvature, st.seconds_smoothing,
                 out.c_str());
  }
  return 0;
}

CommandRegistrar reg({"field", "principal directions and smooth 4-symmetric cross field (paper §3.1)",
                      "field IN -o FIELD.csv|FIELD.obj [--guide FILE] [--feature-angle DEG] [--radius F] [--alignment W] [--quiet]",
                      "Estimates principal curvatures (normal-cycle tensor) and smooths the minimum-curvature\n"
                      "directions as a 4-symmetric field (one sparse solve, feature and boundary curves as hard\n"
                      "constraints). FIELD.csv: header x,y,z,dx,dy,dz,kmin,kmax, one row per input vertex in input\n"
                      "order, (dx,dy,dz) the unit smoothed minimum-curvature direction (one of its four symmetric\n"
                      "representatives; zero for vertices used by no face). FIELD.obj: the crosses as line segments.\n"
                      "Prints the singularity count. --guide FILE: key vectors 'x y z dx dy dz' per line replace the\n"
                      "principal directions (paper Fig. 9).",
                      {{"output", "FILE", "output .csv or .obj", ""},
                       {"guide", "FILE", "key vectors 'x y z dx dy dz', one per line", ""},
                       {"feature-angle", "DEG", "dihedral angle in degrees above which an edge is a feature", "35"},
                       {"radius", "F", "curvature neighbourhood radius, in mean edge lengths", "3"},
                       {"alignment", "W", "alignment weight (larger keeps principal directions, smaller smooths more)", "0.1"},
                       {"quiet", "", "no messages on stderr", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli

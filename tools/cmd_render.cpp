// `quadcage render MESH -o OUT.png [--ref IN] [--view V] [--size WxH]`: a picture of a mesh,
// quads / triangles / n-gons in distinct colours with their edges, T-vertices (red) and irregular
// vertices (green) marked; with --ref the reference is drawn on the left for comparison.
#include "core/atomic_file.h"
#include "core/io.h"
#include "core/load.h"
#include "fit/limit_deviation.h"
#include "tools/cli.h"
#include "tools/render.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace qc::cli {
namespace {

void parse_size(const std::string& s, int* w, int* h) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--size: expected WxH, e.g. 1200x900, got '" + s + "'");
  *w = a;
  *h = b;
}

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o OUT.png");
  std::string out = *args.value("output");
  if (out.size() < 4 || out.substr(out.size() - 4) != ".png") throw UsageError("-o: output must end in .png");
  RenderOptions o;
  o.view = args.get("view", "iso");
  parse_size(args.get("size", "1200x900"), &o.width, &o.height);
  o.edges = !args.flag("no-edges");
  o.mark_vertices = !args.flag("no-markers");
  check_output_path(out);
  RawMesh mesh = read_raw_mesh(args.positional()[0]);
  if (args.flag("deviation")) {
    // The limit surface coloured by its distance to the reference, with a legend.
    if (!args.value("ref")) throw UsageError("--deviation needs --ref M");
    const TriMesh M = load_trimesh(*args.value("ref"));
    const SurfaceIndex index(M);
    const SurfaceMesh limit = limit_surface(mesh, static_cast<int>(args.get_int("levels", 3, 0, 6)));
    o.vertex_values = point_distances_pct(limit.points, index);
    o.value_max = args.has("max")
                      ? args.get_double("max", 1, 1e-12, 1e9)
                      : std::max(1e-12, *std::max_element(o.vertex_values.begin(), o.vertex_values.end()));
    o.value_label = "%";
    o.edges = args.flag("edges");
    o.mark_vertices = false;
    RawMesh lm;
    lm.points = limit.points;
    lm.faces = limit.faces;
    lm.source = mesh.source;
    write_png(out, render_mesh(lm, o));
    if (!args.flag("quiet")) std::cerr << "render: limit deviation up to " << o.value_max << "% of the diagonal; wrote " << out << "\n";
    return 0;
  }
  std::vector<Image> panels;
  if (auto ref = args.value("ref")) {
    RenderOptions ro = o;
    ro.width = o.width / 2;
    o.width -= ro.width;
    ro.mark_vertices = false;
    panels.push_back(render_mesh(read_raw_mesh(*ref), ro));
  }
  panels.push_back(render_mesh(mesh, o));
  write_png(out, panels.size() == 1 ? panels[0] : hconcat(panels));
  if (!args.flag("quiet")) std::cerr << "render: wrote " << out << "\n";
  return 0;
}

CommandRegistrar reg({"render", "draw a mesh to PNG (quads, triangles, n-gons, T-vertices, irregular vertices)",
                      "render MESH -o OUT.png [--ref IN [--deviation [--levels K] [--max P]]] [--view front|back|left|right|top|bottom|iso] [--size WxH]",
                      "Software rasterizer, no GPU. Colours: quads blue, triangles yellow, n-gons magenta, edges dark;\n"
                      "T-vertices red and irregular vertices green dots. With --ref the reference mesh is drawn on the left.\n"
                      "--deviation: MESH is a cage; its level-K Catmull-Clark limit surface is coloured by the distance of\n"
                      "its vertices to --ref (blue 0, white half, red --max or the largest distance; % of the reference's\n"
                      "diagonal) with a legend.",
                      {{"output", "OUT.png", "output PNG file", ""},
                       {"ref", "IN", "reference mesh drawn beside the mesh", ""},
                       {"view", "V", "view direction", "iso"},
                       {"size", "WxH", "image size in pixels", "1200x900"},
                       {"no-edges", "", "do not draw edges", ""},
                       {"no-markers", "", "do not mark T-vertices and irregular vertices", ""},
                       {"deviation", "", "colour MESH's limit surface by its distance to --ref", ""},
                       {"levels", "K", "with --deviation: refinement levels of the limit surface, 0..6", "3"},
                       {"max", "P", "with --deviation: top of the colour scale, % of the diagonal", "largest distance"},
                       {"edges", "", "with --deviation: draw the limit mesh's edges", ""},
                       {"quiet", "", "no messages", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli

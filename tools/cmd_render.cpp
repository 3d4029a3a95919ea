// `quadcage render MESH -o OUT.png [--ref IN] [--view V] [--size WxH]`: a picture of a mesh,
// quads / triangles / n-gons in distinct colours with their edges, T-vertices (red) and irregular
// vertices (green) marked; with --ref the reference is drawn on the left for comparison.
#include "core/atomic_file.h"
#include "core/io.h"
#include "tools/cli.h"
#include "tools/render.h"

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
                      "render MESH -o OUT.png [--ref IN] [--view front|back|left|right|top|bottom|iso] [--size WxH]",
                      "Software rasterizer, no GPU. Colours: quads blue, triangles yellow, n-gons magenta, edges dark;\n"
                      "T-vertices red and irregular vertices green dots. With --ref the reference mesh is drawn on the left.",
                      {{"output", "OUT.png", "output PNG file", ""},
                       {"ref", "IN", "reference mesh drawn beside the mesh", ""},
                       {"view", "V", "view direction", "iso"},
                       {"size", "WxH", "image size in pixels", "1200x900"},
                       {"no-edges", "", "do not draw edges", ""},
                       {"no-markers", "", "do not mark T-vertices and irregular vertices", ""},
                       {"quiet", "", "no messages", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli

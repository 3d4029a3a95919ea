#include "tools/render.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/metrics.h"

#include <stb/stb_image_write.h>
#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace qc::cli {
namespace {

constexpr int kSupersample = 2;  // render at 2x and box-filter down (anti-aliasing)


Vec3d view_direction(const std::string& view) {
  if (view == "front") return {0, 0, 1};
  if (view == "back") return {0, 0, -1};
  if (view == "left") return {-1, 0, 0};
  if (view == "right") return {1, 0, 0};
  if (view == "top") return {0, 1, 0};
  if (view == "bottom") return {0, -1, 0};
  if (view == "iso") return Vec3d(1, 0.8, 1.2).normalized();
  throw UsageError("--view: unknown view '" + view + "' (front|back|left|right|top|bottom|iso)");
}

struct Camera {
  Vec3d centre, right, up, dir;
  double scale = 1, ox = 0, oy = 0;
  // Screen coordinates (pixels, y down) and depth (larger = nearer).
  Vec3d project(const Vec3d& p) const {
    Vec3d q = p - centre;
    return {ox + scale * OpenMesh::dot(q, right), oy - scale * OpenMesh::dot(q, up), OpenMesh::dot(q, dir)};
  }
};

Camera make_camera(const RawMesh& mesh, const std::string& view, int w, int h) {
  Camera c;
  c.dir = view_direction(view);
  Vec3d upw = std::abs(c.dir[1]) > 0.99 ? Vec3d(0, 0, -1) : Vec3d(0, 1, 0);
  c.right = OpenMesh::cross(upw, c.dir).normalized();
  c.up = OpenMesh::cross(c.dir, c.right);
  Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& p : mesh.points) {
    lo.minimize(p);
    hi.maximize(p);
  }
  c.centre = (lo + hi) * 0.5;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& p : mesh.points) {
    Vec3d q = p - c.centre;
    double x = OpenMesh::dot(q, c.right), y = OpenMesh::dot(q, c.up);
    xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  }
  double ex = std::max(xmax - xmin, 1e-300), ey = std::max(ymax - ymin, 1e-300);
  c.scale = 0.9 * std::min(w / ex, h / ey);
  c.ox = w * 0.5 - c.scale * 0.5 * (xmin + xmax);
  c.oy = h * 0.5 + c.scale * 0.5 * (ymin + ymax);
  return c;
}

struct Canvas {
  int w, h;
  std::vector<float> rgb, depth;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(size_t(w_) * h_ * 3), depth(size_t(w_) * h_, -std::numeric_limits<float>::infinity()) {
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = kBackground[i % 3];
  }
  void put(int x, int y, const std::array<std::uint8_t, 3>& c, double shade = 1.0) {
    size_t i = (size_t(y) * w + x) * 3;
    for (int k = 0; k < 3; ++k) rgb[i + k] = float(c[k] * shade);
  }
  bool visible(int x, int y, double z, double eps) const { return z >= depth[size_t(y) * w + x] - eps; }
};

void fill_triangle(Canvas& cv, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                   const std::array<std::uint8_t, 3>& col, double shade) {
  double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  if (std::abs(area) < 1e-12) return;
  int x0 = std::max(0, int(std::floor(std::min({a[0], b[0], c[0]}))));
  int x1 = std::min(cv.w - 1, int(std::ceil(std::max({a[0], b[0], c[0]}))));
  int y0 = std::max(0, int(std::floor(std::min({a[1], b[1], c[1]}))));
  int y1 = std::min(cv.h - 1, int(std::ceil(std::max({a[1], b[1], c[1]}))));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      double px = x + 0.5, py = y + 0.5;
      double w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
      double w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
      double w2 = 1.0 - w0 - w1;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      double z = w0 * a[2] + w1 * b[2] + w2 * c[2];
      float& d = cv.depth[size_t(y) * cv.w + x];
      if (z > d) {
        d = float(z);
        cv.put(x, y, col, shade);
      }
    }
}

void draw_line(Canvas& cv, const Vec3d& a, const Vec3d& b, const std::array<std::uint8_t, 3>& col,
               double eps, int radius) {
  double len = std::max(std::abs(b[0] - a[0]), std::abs(b[1] - a[1]));
  int steps = std::max(1, int(std::ceil(len)));
  for (int s = 0; s <= steps; ++s) {
    double t = double(s) / steps;
    Vec3d p = a + (b - a) * t;
    int cx = int(std::floor(p[0])), cy = int(std::floor(p[1]));
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= cv.w || y >= cv.h) continue;
        if (cv.visible(x, y, p[2], eps)) cv.put(x, y, col);
      }
  }
}

void draw_disc(Canvas& cv, const Vec3d& p, int r, const std::array<std::uint8_t, 3>& col, double eps) {
  int cx = int(std::floor(p[0])), cy = int(std::floor(p[1]));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      int x = cx + dx, y = cy + dy;
      if (dx * dx + dy * dy > r * r || x < 0 || y < 0 || x >= cv.w || y >= cv.h) continue;
      if (cv.visible(x, y, p[2], eps)) cv.put(x, y, col);
    }
}

/// Text with stb_easy_font at (x, y) (top left), each font pixel `scale` canvas pixels.
void draw_text(Canvas& cv, int x, int y, const std::string& text, int scale) {
  static char buf[60000];
  std::string t = text;
  const int quads = stb_easy_font_print(0, 0, t.data(), nullptr, buf, sizeof buf);
  const float* v = reinterpret_cast<const float*>(buf);
  for (int q = 0; q < quads; ++q, v += 16) {  // 4 vertices of x, y, z, colour (4 floats each)
    const int x0 = x + int(v[0] * scale), y0 = y + int(v[1] * scale), x1 = x + int(v[8] * scale), y1 = y + int(v[9] * scale);
    for (int yy = std::max(0, y0); yy < std::min(cv.h, y1); ++yy)
      for (int xx = std::max(0, x0); xx < std::min(cv.w, x1); ++xx) cv.put(xx, yy, kEdgeColour);
  }
}

/// The deviation legend: a vertical ramp on the right, 0 at the bottom, value_max at the top.
void draw_legend(Canvas& cv, const RenderOptions& o, int ss) {
  const int bw = 18 * ss, x0 = cv.w - 70 * ss, y0 = cv.h / 5, y1 = cv.h - cv.h / 5;
  for (int y = y0; y < y1; ++y) {
    const auto c = deviation_colour(double(y1 - 1 - y) / std::max(1, y1 - y0 - 1));
    const std::array<std::uint8_t, 3> col{std::uint8_t(std::lround(255 * c[0])), std::uint8_t(std::lround(255 * c[1])),
                                          std::uint8_t(std::lround(255 * c[2]))};
    for (int x = x0; x < x0 + bw; ++x) cv.put(x, y, col);
  }
  char top[64];
  std::snprintf(top, sizeof top, "%.3g %s", o.value_max, o.value_label.c_str());
  draw_text(cv, x0 - 25 * ss, y0 - 14 * ss, top, 2 * ss);
  draw_text(cv, x0, y1 + 4 * ss, "0", 2 * ss);
}

}  // namespace

std::array<float, 3> deviation_colour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0);
  const std::array<float, 3> lo{0.23f, 0.30f, 0.75f}, mid{0.92f, 0.92f, 0.92f}, hi{0.71f, 0.02f, 0.15f};
  std::array<float, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[k] = t < 0.5 ? float(lo[k] + (mid[k] - lo[k]) * 2 * t) : float(mid[k] + (hi[k] - mid[k]) * (2 * t - 1));
  return c;
}

Image render_mesh(const RawMesh& mesh, const RenderOptions& o, const std::vector<Vec3d>& strokes) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw UsageError("--size: width and height must be within [16, 8192]");
  const int ss = kSupersample;
  const int W = o.width * ss, H = o.height * ss;
  Canvas cv(W, H);
  if (mesh.points.empty()) throw InputError(mesh.source, 0, "nothing to render (no vertices)");
  if (!o.vertex_values.empty() && (o.vertex_values.size() != mesh.points.size() || !(o.value_max > 0)))
    throw std::invalid_argument("render_mesh: one value per vertex and value_max > 0 needed");
  Camera cam = make_camera(mesh, o.view, W, H);
  std::vector<Vec3d> sp(mesh.points.size());
  for (size_t i = 0; i < sp.size(); ++i) sp[i] = cam.project(mesh.points[i]);
  double zmin = 1e300, zmax = -1e300;
  for (const auto& p : sp) zmin = std::min(zmin, p[2]), zmax = std::max(zmax, p[2]);
  const double eps = 0.004 * std::max(zmax - zmin, 1e-12) * 1.0 + 1e-9;

  for (const auto& f : mesh.faces) {
    if (f.size() < 3) continue;
    const Vec3d n = newell_normal(mesh.points, f);
    double ln = n.norm();
    double shade = ln > 0 ? 0.45 + 0.55 * std::abs(OpenMesh::dot(n / ln, cam.dir)) : 0.45;
    std::array<std::uint8_t, 3> col = f.size() == 4 ? kQuadColour : f.size() == 3 ? kTriangleColour : kNgonColour;
    if (!o.vertex_values.empty()) {
      double m = 0;
      for (int v : f) m += o.vertex_values[v];
      const auto c = deviation_colour(m / f.size() / o.value_max);
      for (int k = 0; k < 3; ++k) col[k] = std::uint8_t(std::lround(255 * c[k]));
    }
    for (size_t i = 1; i + 1 < f.size(); ++i) fill_triangle(cv, sp[f[0]], sp[f[i]], sp[f[i + 1]], col, shade);
  }
  if (o.edges) {
    const int r = ss / 2;  // about one output pixel wide
    for (const auto& f : mesh.faces)
      for (size_t i = 0; i < f.size(); ++i) draw_line(cv, sp[f[i]], sp[f[(i + 1) % f.size()]], kEdgeColour, eps, r);
  }
  for (size_t i = 0; i + 1 < strokes.size(); i += 2)
    draw_line(cv, cam.project(strokes[i]), cam.project(strokes[i + 1]), {40, 60, 200}, eps, 0);
  if (o.mark_vertices) {
    QualityOptions qo;
    qo.vertex_classes = true;
    const std::vector<signed char> cls = compute_quality(mesh, qo).vertex_class;  // as `quadcage stats`
    const int r = ss * std::max(2, 4 * o.width / 1200);
    for (size_t v = 0; v < cls.size(); ++v)
      if (cls[v] != kVertexOther) draw_disc(cv, sp[v], r, cls[v] == kVertexT ? kTVertexColour : kIrregularColour, eps);
  }
  if (!o.vertex_values.empty()) draw_legend(cv, o, ss);
  Image img;
  img.width = o.width;
  img.height = o.height;
  img.rgb.resize(size_t(o.width) * o.height * 3);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x)
      for (int k = 0; k < 3; ++k) {
        double s = 0;
        for (int dy = 0; dy < ss; ++dy)
          for (int dx = 0; dx < ss; ++dx) s += cv.rgb[(size_t(y * ss + dy) * W + (x * ss + dx)) * 3 + k];
        img.rgb[(size_t(y) * o.width + x) * 3 + k] = std::uint8_t(std::lround(s / (ss * ss)));
      }
  return img;
}

Image hconcat(const std::vector<Image>& images) {
  Image out;
  if (images.empty()) return out;
  out.height = images[0].height;
  for (const auto& im : images) out.width += im.width;
  out.rgb.assign(size_t(out.width) * out.height * 3, 255);
  int x0 = 0;
  for (const auto& im : images) {
    for (int y = 0; y < std::min(im.height, out.height); ++y)
      std::copy_n(&im.rgb[size_t(y) * im.width * 3], size_t(im.width) * 3, &out.rgb[(size_t(y) * out.width + x0) * 3]);
    x0 += im.width;
  }
  return out;
}

void write_png(const std::string& path, const Image& image) {
  AtomicOutput out(path);
  if (!stbi_write_png(out.temp_path().c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw std::runtime_error("cannot write PNG " + path);
  out.commit();
}

}  // namespace qc::cli

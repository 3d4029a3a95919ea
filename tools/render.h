// Software rasterizer for `quadcage render`: z-buffered, flat-shaded polygons with their edges,
// quads / triangles / n-gons in distinct colours, T-vertices and irregular vertices marked,
// optional direction strokes. No GPU, no windowing: pixels into an RGB buffer, PNG via stb.
#pragma once

#include "core/raw_mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace qc::cli {

struct RenderOptions {
  int width = 1200, height = 900;     // output size in pixels
  std::string view = "iso";           // front|back|left|right|top|bottom|iso
  bool edges = true;                  // draw polygon edges
  bool mark_vertices = true;          // T-vertices red, irregular vertices green
  /// Deviation colouring: per vertex a value (e.g. distance in % of the diagonal); faces take the
  /// colour of their corners' mean on deviation_colour(value / value_max), and a legend bar with
  /// 0 and value_max is drawn on the right. Empty: the face-size colours.
  std::vector<double> vertex_values;
  double value_max = 0;               // top of the scale (> 0 when vertex_values is given)
  std::string value_label = "%";      // unit written after value_max in the legend
};

/// The deviation ramp: t in [0, 1] (clamped) from blue through white to red, linear RGB in [0, 1].
std::array<float, 3> deviation_colour(double t);

/// Colours (RGB) used, exposed for tests and the legend.
inline constexpr std::array<std::uint8_t, 3> kQuadColour{150, 190, 235};
inline constexpr std::array<std::uint8_t, 3> kTriangleColour{245, 200, 90};
inline constexpr std::array<std::uint8_t, 3> kNgonColour{220, 120, 210};
inline constexpr std::array<std::uint8_t, 3> kEdgeColour{25, 30, 40};
inline constexpr std::array<std::uint8_t, 3> kTVertexColour{230, 30, 30};
inline constexpr std::array<std::uint8_t, 3> kIrregularColour{30, 170, 60};
inline constexpr std::array<std::uint8_t, 3> kBackground{255, 255, 255};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width*height*3
};

/// Draws one mesh into an image of the given size; strokes are optional 3D segments (pairs of points).
Image render_mesh(const RawMesh& mesh, const RenderOptions& options, const std::vector<Vec3d>& strokes = {});
/// Places images side by side (same height).
Image hconcat(const std::vector<Image>& images);
/// Writes a PNG atomically.
void write_png(const std::string& path, const Image& image);

}  // namespace qc::cli

// Small helpers shared by subdiv/: OpenSubdiv sharpness constants and rules (Sdc::Crease),
// implemented here in our own code with the same float arithmetic so that rule transitions
// happen at exactly the same levels as in OpenSubdiv.
#pragma once

#include "subdiv/catmull_clark.h"

#include <cstdint>

namespace qc::sdc {

inline constexpr float kSharpSmooth = 0.0f;
inline constexpr float kSharpInfinite = 10.0f;  // Sdc::Crease::SHARPNESS_INFINITE

inline bool is_smooth(float s) { return s <= kSharpSmooth; }
inline bool is_sharp(float s) { return s > kSharpSmooth; }
inline bool is_infinite(float s) { return s >= kSharpInfinite; }
inline bool is_semi_sharp(float s) { return kSharpSmooth < s && s < kSharpInfinite; }

/// Sdc::Crease::decrementSharpness (uniform sharpness subdivision).
inline float decrement(float s) {
  if (is_smooth(s)) return kSharpSmooth;
  if (is_infinite(s)) return kSharpInfinite;
  if (s > 1.0f) return s - 1.0f;
  return kSharpSmooth;
}

/// Sdc::Crease::DetermineVertexVertexRule(vertexSharpness, sharpEdgeCount).
inline VertexRule vertex_rule(float vertex_sharpness, int sharp_edge_count) {
  if (is_sharp(vertex_sharpness)) return VertexRule::Corner;
  if (sharp_edge_count > 2) return VertexRule::Corner;
  return static_cast<VertexRule>(1 << sharp_edge_count);
}

/// Child sharpness of an edge at one end vertex (Sdc::Crease::SubdivideEdgeSharpnessAtVertex):
/// uniform decrement, or Chaikin's 3/4 own + 1/4 mean of the other semi-sharp edges there.
float subdivide_edge_sharpness_at_vertex(float edge_sharpness, int incident_count,
                                         const float* incident_sharpness, CreaseMethod method);

/// Sdc::Crease::ComputeFractionalWeightAtVertex.
float fractional_weight(float parent_vertex_sharpness, float child_vertex_sharpness, int edge_count,
                        const float* parent_edge_sharpness, const float* child_edge_sharpness,
                        CreaseMethod method);

/// Indices of the first and last sharp edge (Sdc::Crease::GetSharpEdgePairOfCrease).
void crease_ends(const float* sharpness, int count, int ends[2]);

inline std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace qc::sdc

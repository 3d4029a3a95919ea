// Numeric constants and the angle thresholds that name one concept each, shared by every stage.
//
// Angles of thresholds are in degrees; kDeg converts them to radians.
#pragma once

namespace qc {

inline constexpr double kPi = 3.14159265358979323846;
/// Radians per degree.
inline constexpr double kDeg = kPi / 180.0;

/// A polygon corner at least this wide (degrees, measured in 3D) is straight: the corner at a
/// T-vertex. `quadcage stats` counts such a valence-3 vertex as a T-vertex, and a face's geometric
/// corners are those below it (docs/metrics.md).
inline constexpr double kStraightCornerDeg = 160.0;

/// An edge whose direction deviates from the nearest cross-field direction by more than this
/// (degrees) is a diagonal of the field (§3.4: the edges that diagonal removal takes out).
inline constexpr double kDiagonalDeviationDeg = 25.0;

}  // namespace qc

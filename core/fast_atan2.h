// atan2 without libm (header-only): the alignment evaluates about ten per vertex and iteration
// (exponential-map wedge angles, frame rotation, edge deviations, displacement directions), where
// glibc's correctly rounded atan2 is a visible share of the profile.
#pragma once

#include "core/constants.h"

#include <cmath>

namespace qc {

/// atan2(y, x) in [-π, π], within a few ulp of std::atan2 (tests/fast_atan2_test.cpp): the
/// rational approximation of atan on [0, 0.66] from Cephes (S. Moshier, atan.c, peak relative
/// error 2.6e-18), applied to t = min(|x|, |y|) / max(|x|, |y|) (reduced by (t - 1) / (t + 1)
/// above 0.66) and folded into the quadrant. Zeros, infinities and NaN go to std::atan2. The
/// result depends only on IEEE arithmetic, not on the libm version.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  if (!(den > 0) || !(den <= 1.7976931348623157e308)) return std::atan2(y, x);
  constexpr double kPi2 = 1.57079632679489661923, kPi4 = 0.78539816339744830962;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // π/2 - kPi2
  double t = num / den, base = 0, extra = 0;
  if (t > 0.66) {
    t = (t - 1) / (t + 1);
    base = kPi4;
    extra = 0.5 * kMoreBits;
  }
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  double a = base + (t + t * z * (p / q) + extra);  // atan(num / den) in [0, π/4]
  if (swap) a = (kPi2 - a) + kMoreBits;
  if (std::signbit(x)) a = (kPi - a) + 2 * kMoreBits;
  return std::signbit(y) ? -a : a;
}

}  // namespace qc

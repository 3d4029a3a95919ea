#include "core/fast_atan2.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

// Within a few ulp of std::atan2 over all quadrants and magnitudes.
TEST(FastAtan2, AgreesWithStdAtan2) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> ex(-30, 30);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double y = std::ldexp(u(rng), ex(rng)), x = std::ldexp(u(rng), ex(rng));
    const double ref = std::atan2(y, x), got = qc::fast_atan2(y, x);
    const double ulp = std::nextafter(std::abs(ref), 10.0) - std::abs(ref);
    worst = std::max(worst, std::abs(got - ref) / ulp);
  }
  EXPECT_LE(worst, 4.0);
}

TEST(FastAtan2, SpecialValues) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(qc::fast_atan2(0.0, 1.0), 0.0);
  EXPECT_EQ(qc::fast_atan2(0.0, -1.0), std::atan2(0.0, -1.0));
  EXPECT_EQ(qc::fast_atan2(-0.0, -1.0), std::atan2(-0.0, -1.0));
  EXPECT_EQ(qc::fast_atan2(0.0, 0.0), 0.0);
  EXPECT_EQ(qc::fast_atan2(1.0, inf), 0.0);
  EXPECT_EQ(qc::fast_atan2(inf, 1.0), std::atan2(inf, 1.0));
  EXPECT_TRUE(std::isnan(qc::fast_atan2(std::nan(""), 1.0)));
  EXPECT_NEAR(qc::fast_atan2(1.0, 1.0), std::atan(1.0), 1e-16);
  EXPECT_NEAR(qc::fast_atan2(1.0, -1.0), 3 * std::atan(1.0), 4e-16);
  EXPECT_NEAR(qc::fast_atan2(-1.0, 0.0), -2 * std::atan(1.0), 4e-16);
}

}  // namespace

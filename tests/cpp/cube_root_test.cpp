// The Mindlin-Deresiewicz law's own cube root agrees with libm's to a few ulp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quicksand/contact/tangential/mindlin_deresiewicz.hpp"

TEST(CubeRoot, MatchesLibmOverTheUnitInterval) {
  std::mt19937_64 rng(3);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = std::ldexp(static_cast<double>(rng() >> 11) * 0x1p-53, -static_cast<int>(rng() % 80));
    if (x <= 0.0) continue;
    const double exact = std::cbrt(x);
    worst = std::max(worst, std::abs(qs::cube_root_unit(x) - exact) / exact);
  }
  EXPECT_LT(worst, 2e-15);
  EXPECT_EQ(qs::cube_root_unit(1.0), 1.0);
  EXPECT_NEAR(qs::cube_root_unit(0.125), 0.5, 1e-16);
  EXPECT_NEAR(qs::cube_root_unit(1e-300), std::cbrt(1e-300), 1e-115);
}

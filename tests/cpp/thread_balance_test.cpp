// The thread balance against its rule: shares move halfway, each window, to
// the shares that would have equalised the threads' times (proportional to
// their measured pairs per second), so two threads of speeds 2 : 1 settle at
// 2/3 : 1/3. Timings here are made up from chosen per-pair costs, not
// measured.
#include <gtest/gtest.h>

#include <cmath>

#include "quicksand/thread_balance.hpp"

namespace qs::test {
namespace {

// One window of force evaluations with `pairs` pairs split by the current
// shares, thread t taking cost[t] seconds per pair; returns update()'s answer.
bool window(ThreadBalance& b, const std::vector<double>& cost, double pairs = 1e4) {
  bool changed = false;
  for (std::size_t e = 0; e < ThreadBalance::kWindow; ++e) {
    const std::vector<double> shares = b.shares(cost.size());
    for (std::size_t t = 0; t < cost.size(); ++t) {
      const auto n = static_cast<std::size_t>(shares[t] * pairs);
      b.record(t, n, static_cast<double>(n) * cost[t]);
    }
    const bool now = b.update();
    EXPECT_TRUE(!now || e + 1 == ThreadBalance::kWindow) << "changed inside a window";
    changed |= now;
  }
  return changed;
}

TEST(ThreadBalance, SharesSettleWhereTheThreadsTakeEqualTimes) {
  ThreadBalance b;
  EXPECT_DOUBLE_EQ(b.shares(2)[0], 0.5);
  EXPECT_TRUE(window(b, {1e-9, 2e-9}));
  // Halfway from 1/2 to 2/3 (up to the pair counts' rounding).
  EXPECT_NEAR(b.shares(2)[0], 0.5 * (0.5 + 2.0 / 3.0), 1e-3);
  // Settled within the dead band: a halfway step smaller than
  // kReplanChange is not taken, so within twice that of the target.
  const double band = 2.0 * ThreadBalance::kReplanChange;
  for (int w = 0; w < 12; ++w) window(b, {1e-9, 2e-9});
  EXPECT_NEAR(b.shares(2)[0], 2.0 / 3.0, band);
  EXPECT_NEAR(b.shares(2)[0] + b.shares(2)[1], 1.0, 1e-12);
  // Settled: the next window changes too little to re-plan.
  EXPECT_FALSE(window(b, {1e-9, 2e-9}));
  // The slow thread recovers: back to equal shares.
  for (int w = 0; w < 14; ++w) window(b, {1e-9, 1e-9});
  EXPECT_NEAR(b.shares(2)[0], 0.5, band);
}

TEST(ThreadBalance, ThreeThreadsAndAFloor) {
  ThreadBalance b;
  const double band = 2.0 * ThreadBalance::kReplanChange;
  for (int w = 0; w < 16; ++w) window(b, {1e-9, 1e-9, 2e-9});
  EXPECT_NEAR(b.shares(3)[0], 0.4, band);  // speeds 1 : 1 : 1/2
  EXPECT_NEAR(b.shares(3)[2], 0.2, band);
  // A thread a thousand times slower keeps a tenth of an equal share.
  ThreadBalance c;
  for (int w = 0; w < 16; ++w) window(c, {1e-9, 1e-6}, 1e6);
  EXPECT_NEAR(c.shares(2)[1], 0.05, 1e-12);
}

TEST(ThreadBalance, FixedSharesStayAndOneThreadNeverMoves) {
  ThreadBalance b;
  b.fix({1.0, 3.0});
  EXPECT_DOUBLE_EQ(b.shares(2)[0], 0.25);
  EXPECT_FALSE(window(b, {1e-9, 5e-9}));
  EXPECT_DOUBLE_EQ(b.shares(2)[1], 0.75);
  ThreadBalance one;
  EXPECT_FALSE(window(one, {1e-9}));
  EXPECT_DOUBLE_EQ(one.shares(1)[0], 1.0);
}

}  // namespace
}  // namespace qs::test

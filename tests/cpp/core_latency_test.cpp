// The two-thread team's core-to-core latency that `dem bench` prints.
#include "quicksand/core_latency.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>

namespace {

TEST(CoreLatency, IsAPhysicalTimeOnTwoThreadsAndNoneOnOne) {
  omp_set_num_threads(2);
  const auto started = std::chrono::steady_clock::now();
  const double ns = qs::core_to_core_ns();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  omp_set_num_threads(1);
  // A cache line cannot cross between cores in under a nanosecond; a pass
  // slower than 50 ms would mean the flag was never seen (or the threads
  // shared a CPU without yielding to each other).
  ASSERT_TRUE(std::isfinite(ns));
  EXPECT_GT(ns, 1.0);
  EXPECT_LT(ns, 5e7);
  // Five rounds of at most ~2 ms each (plus the team's start).
  EXPECT_LT(seconds, 1.0);
  EXPECT_TRUE(std::isnan(qs::core_to_core_ns()));
  EXPECT_TRUE(std::isnan(qs::core_to_core_ns(0)));
}

}  // namespace

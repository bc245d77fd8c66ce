// The step's phase timers (quicksand/step_phases.hpp) must account for the
// steps' wall time without counting any of it twice, give each thread's
// part inside its region, and record nothing until they are sized.
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>

#include "quicksand/control/strain_rate.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

TEST(StepPhases, AccountForTheStepsWallTimeOnce) {
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    System s = moving_glass_packing(4);  // 256 spheres
    Stepper stepper;
    stepper.initialize(s);
    StrainRateControl control(Vec3(1.0, -0.5, -0.5) * (0.02 / (400 * s.dt)), s.cell.h(), 0);
    for (int k = 0; k < 20; ++k) stepper.advance(s, control, false);
    EXPECT_FALSE(stepper.phases.timing());
    EXPECT_EQ(stepper.phases.force_region, 0.0) << "recorded before being sized";
    stepper.phases.reset(static_cast<std::size_t>(threads));
    const auto started = std::chrono::steady_clock::now();
    for (int k = 0; k < 400; ++k) stepper.advance(s, control, k % 5 == 4);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const StepPhases& p = stepper.phases;
    const double regions = p.kick_drift_region + p.between + p.force_region;
    const std::string with = std::to_string(threads) + " threads: ";
    EXPECT_LE(regions, wall) << with << "some time counted twice";
    // All but the control's update and the loop itself.
    EXPECT_GE(regions, 0.8 * wall) << with << "a phase left out";
    EXPECT_GT(p.between, 0.0) << with;
    ASSERT_EQ(p.thread.size(), static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      const StepPhases::Thread& mine = p.thread[static_cast<std::size_t>(t)];
      EXPECT_GT(mine.kick_drift, 0.0) << with << "thread " << t;
      EXPECT_GT(mine.pairs, 0.0) << with << "thread " << t;
      EXPECT_GE(mine.barrier, 0.0) << with << "thread " << t;
      EXPECT_GE(mine.finish, 0.0) << with << "thread " << t;
      EXPECT_LE(mine.kick_drift, p.kick_drift_region) << with << "thread " << t;
      EXPECT_LE(mine.pairs + mine.barrier + mine.finish, p.force_region) << with << "thread " << t;
    }
  }
  omp_set_num_threads(1);
}

}  // namespace
}  // namespace qs::test

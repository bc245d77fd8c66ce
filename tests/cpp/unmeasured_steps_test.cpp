// Steps advanced without measurements (Stepper::advance, not measurable:
// no per-pair results stored, the closing half kick left to the next step)
// must leave the dynamics exactly as it is, on any number of threads (the
// sums of the particles two threads share still read the results of their
// pairs), give the complete state again when asked, and make a measurement
// of an incomplete state fail instead of reading it.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "quicksand/control/strain_rate.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/stress.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

System sheared_packing(Stepper& stepper) {
  System s = moving_glass_packing(3);  // 108 spheres
  stepper.initialize(s);
  return s;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}

TEST(UnmeasuredSteps, ChangeNothingAndAreNotMeasured) {
  for (int threads : {1, 3}) {
    omp_set_num_threads(1);
    Stepper every_stepper;
    System every = sheared_packing(every_stepper);
    omp_set_num_threads(threads);
    Stepper some_stepper;
    System some = sheared_packing(some_stepper);
    const int steps = 300;
    const Vec3 rates = Vec3(1.0, -0.5, -0.5) * (0.05 / (steps * every.dt));
    StrainRateControl control_every(rates, every.cell.h(), 0), control_some(rates, some.cell.h(), 0);
    int kept = 0, skipped = 0;
    for (int k = 0; k < steps; ++k) {
      omp_set_num_threads(1);
      every_stepper.advance(every, control_every);
      omp_set_num_threads(threads);
      const bool keep = k % 7 == 6;
      some_stepper.advance(some, control_some, keep);
      const std::string at = std::to_string(threads) + " threads, step " + std::to_string(k) + ": ";
      ASSERT_TRUE(same_bits(every.particles.s, some.particles.s)) << at << "positions differ";
      ASSERT_TRUE(same_bits(every.particles.force, some.particles.force)) << at << "forces differ";
      ASSERT_TRUE(same_bits(every.particles.torque, some.particles.torque)) << at << "torques differ";
      ASSERT_EQ(some.complete(), keep) << at;
      // The velocities: the step's end, or half a kick before it.
      std::vector<Vec3> u_end = some.particles.u, omega_end = some.particles.omega;
      if (!keep)
        for (std::size_t i = 0; i < u_end.size(); ++i) {
          const double half_dt = 0.5 * some.dt;
          u_end[i] += (half_dt * some.particles.inv_mass[i]) * some.particles.force[i];
          omega_end[i] += (half_dt * some.particles.inv_inertia[i]) * some.particles.torque[i];
        }
      ASSERT_TRUE(same_bits(every.particles.u, u_end)) << at << "velocities differ";
      ASSERT_TRUE(same_bits(every.particles.omega, omega_end)) << at << "spins differ";
      if (keep) {
        ++kept;
        ASSERT_TRUE(same_bits(every.pair_results().force, some.pair_results().force)) << at << "pair forces differ";
        ASSERT_TRUE(same_bits(every.pair_results().overlap, some.pair_results().overlap)) << at << "overlaps differ";
        ASSERT_TRUE(same_bits(every.pair_results().moment, some.pair_results().moment)) << at << "moments differ";
        const Mat3 a = contact_stress(every), b = contact_stress(some);
        ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(Mat3)), 0) << at;
      } else {
        ++skipped;
        EXPECT_THROW(contact_stress(some), Error) << at;
        EXPECT_THROW(coordination(some), Error) << at;
        EXPECT_THROW(some.elastic_energy(), Error) << at;
        EXPECT_THROW(some.kinetic_energy(), Error) << at;
      }
    }
    omp_set_num_threads(1);
    EXPECT_GT(every.neighbors.builds, 1u) << "the list must be rebuilt between kept steps";
    EXPECT_GT(kept, 40);
    EXPECT_GT(skipped, 200);
    double total = 0.0;
    for (const Vec3& f : every.pair_results().force) total += f.norm();
    EXPECT_GT(total, 0.0);
  }
}

}  // namespace
}  // namespace qs::test

// The same run with 1, 2, 3 and 4 OpenMP threads, and with the work split
// unequally between the threads, must give bit-identical states (with 4 threads on 108 spheres some particles' pairs span three
// threads' ranges, so a shared sum passes through two partial sums):
// a small dense, frictional, damped packing under fast undrained triaxial
// compression (rebuilds, sliding, branch changes all happen).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <string>

#include "quicksand/control/strain_rate.hpp"
#include "quicksand/measure/stress.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// shares: fixed shares of the pair work (quicksand/thread_balance.hpp), or
// none for the adaptive balance.
System run_utc(int threads, ContactModel law, std::vector<double> shares = {}) {
  omp_set_num_threads(threads);
  System s = moving_glass_packing(3, law);  // 108 spheres
  Stepper stepper;
  if (!shares.empty()) stepper.balance.fix(std::move(shares));
  stepper.initialize(s);
  const int steps = 400;
  const Vec3 rates = Vec3(1.0, -0.5, -0.5) * (0.05 / (steps * s.dt));  // eps_1 = 0.05
  StrainRateControl control(rates, s.cell.h(), 0);
  for (int k = 0; k < steps; ++k) stepper.advance(s, control);
  omp_set_num_threads(1);
  return s;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].data(), b[i].data(), sizeof(double) * 3) != 0) return false;
  return true;
}

TEST(Determinism, AnyThreadCountGivesBitIdenticalStates) {
  for (ContactModel law : {with_law("mindlin_deresiewicz"), with_law("mindlin_noslip")}) {
    const System a = run_utc(1, law);
    EXPECT_GT(a.neighbors.builds, 2u);
    // Any team size, and any split of the work between the threads.
    const std::vector<std::vector<double>> splits{{}, {}, {}, {0.2, 0.8}, {0.7, 0.3}, {0.5, 0.1, 0.4}};
    for (std::size_t k = 0; k < splits.size(); ++k) {
      const int threads = k < 3 ? static_cast<int>(k) + 2 : static_cast<int>(splits[k].size());
      const System b = run_utc(threads, law, splits[k]);
      const std::string what = std::string(law.tangential_name()) + ", " + std::to_string(threads) + " threads" +
                               (splits[k].empty() ? "" : " (unequal shares)") + ": ";
      EXPECT_TRUE(same_bits(a.particles.s, b.particles.s)) << what << "positions differ";
      EXPECT_TRUE(same_bits(a.particles.u, b.particles.u)) << what << "velocities differ";
      EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega)) << what << "spins differ";
      EXPECT_TRUE(same_bits(a.particles.force, b.particles.force)) << what << "forces differ";
      EXPECT_TRUE(same_bits(a.particles.torque, b.particles.torque)) << what << "torques differ";
      EXPECT_TRUE(same_bits(a.pair_results().force, b.pair_results().force)) << what << "pair forces differ";
      ASSERT_EQ(a.neighbors.size(), b.neighbors.size());
      std::vector<Vec3> ta, tb;
      for (std::size_t c = 0; c < a.neighbors.size(); ++c) {
        ta.push_back(a.neighbors.state[c].tangential_force);
        tb.push_back(b.neighbors.state[c].tangential_force);
      }
      EXPECT_TRUE(same_bits(ta, tb)) << what << "contact history differs";
      const Mat3 sa = contact_stress(a), sb = contact_stress(b);
      EXPECT_EQ(std::memcmp(sa.data(), sb.data(), sizeof(double) * 9), 0) << what;
      EXPECT_EQ(std::memcmp(a.cell.h().data(), b.cell.h().data(), sizeof(double) * 9), 0) << what;
    }
  }
}

}  // namespace
}  // namespace qs::test

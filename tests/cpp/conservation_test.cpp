// Conservation laws of the integrator in a fixed cell: total fluctuating
// momentum (Newton's third law pair by pair), and total energy (kinetic +
// Hertz elastic) without friction and damping (velocity Verlet is
// symplectic; the Hertz force is continuous at contact onset).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "quicksand/control/control.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "quicksand/measure/coordination.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

double momentum_scale(const System& s) {
  double m = 0.0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) m += s.particles.mass[i] * s.particles.u[i].norm();
  return m;
}

// Worst-case round-off of one step's momentum: every velocity update and
// every per-particle force sum may be off by one ulp.
double roundoff_budget(const System& s) {
  double f = 0.0;
  for (std::size_t c = 0; c < s.neighbors.size(); ++c) f += 2.0 * s.pair_results().force[c].norm();
  return 4.0 * std::numeric_limits<double>::epsilon() * (momentum_scale(s) + s.dt * f);
}

TEST(Conservation, FrictionlessElasticPackingConservesEnergyAndMomentum) {
  const Material mat = glass(0.0, 0.0, 5e12);
  PackingSpec ps;
  ps.nc = 2;  // 32 spheres
  ps.v_rms = 4.0e-6;  // kinetic energy comparable to the elastic energy
  // Velocity Verlet's energy error is a bounded O(dt^2) fluctuation (about
  // 1e-3 at a Rayleigh fraction of 0.1 here, 4x less at half the step);
  // 0.02 brings it well under 1e-4.
  System s = dense_packing(mat, with_law("mindlin_deresiewicz"), ps, 0.02);
  Stepper stepper;
  stepper.initialize(s);
  FixedCell fixed;
  const double E0 = s.kinetic_energy() + s.elastic_energy();
  const double K0 = s.kinetic_energy();
  ASSERT_GT(s.elastic_energy(), 0.1 * K0);
  ASSERT_GT(K0, 0.1 * s.elastic_energy());
  double worst_e = 0.0, worst_p = 0.0, budget = 0.0;
  std::size_t min_c = 1000, max_c = 0;
  for (int k = 1; k <= 100000; ++k) {
    stepper.advance(s, fixed);
    budget += roundoff_budget(s);
    ASSERT_LE(s.fluctuation_momentum().norm(), budget) << "momentum drift beyond round-off at step " << k;
    if (k % 10 == 0) {
      const double E = s.kinetic_energy() + s.elastic_energy();
      worst_e = std::max(worst_e, std::abs(E / E0 - 1.0));
      worst_p = std::max(worst_p, s.fluctuation_momentum().norm() / momentum_scale(s));
      const std::size_t c = coordination(s).contacts;
      min_c = std::min(min_c, c);
      max_c = std::max(max_c, c);
    }
  }
  std::printf("  32 spheres, 1e5 steps: contacts %zu..%zu, max |E/E0 - 1| = %.2e, max |P|/sum m|u| = %.2e\n",
              min_c, max_c, worst_e, worst_p);
  EXPECT_LT(min_c, max_c) << "contacts never opened or closed: a weak test";
  EXPECT_LT(worst_e, 1e-4);
  EXPECT_LT(worst_p, 1e-11);  // the accumulated round-off of 1e5 steps
}

TEST(Conservation, FrictionalDampedPackingConservesMomentumAndDissipates) {
  const Material mat = glass(0.5, 0.05, 5e12);
  PackingSpec ps;
  ps.nc = 2;
  ps.v_rms = 1.0e-6;
  ps.w_rms = 1.0e-6 / ps.r;
  for (ContactModel law : {with_law("mindlin_noslip"), with_law("mindlin_deresiewicz")}) {
    System s = dense_packing(mat, law, ps, 0.1);
    Stepper stepper;
    stepper.initialize(s);
    FixedCell fixed;
    const double E0 = s.kinetic_energy() + s.elastic_energy();
    double worst_p = 0.0, budget = 0.0;
    for (int k = 1; k <= 20000; ++k) {
      stepper.advance(s, fixed);
      budget += roundoff_budget(s);
      ASSERT_LE(s.fluctuation_momentum().norm(), budget) << "momentum drift beyond round-off at step " << k;
      if (k % 10 == 0) worst_p = std::max(worst_p, s.fluctuation_momentum().norm() / momentum_scale(s));
    }
    const double E1 = s.kinetic_energy() + s.elastic_energy();
    std::printf("  %s: max |P|/sum m|u| = %.2e, E/E0 = %.3f\n", law.tangential_name(), worst_p, E1 / E0);
    EXPECT_LT(worst_p, 1e-11);
    EXPECT_LT(E1, E0) << "friction and damping must dissipate";
  }
}

}  // namespace
}  // namespace qs::test

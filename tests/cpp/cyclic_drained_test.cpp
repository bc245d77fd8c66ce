// The cyclic and drained loadings: on a dense, high-friction packing (an
// elastic sample: q proportional to the axial strain at these amplitudes)
// the cyclic test reverses at +-q_cyc, never passing it by more than one
// step's increment, with the reversals and cycle numbers of a linear
// oscillation between +-e_c; its volume stays constant to round-off over
// many cycles. The drained test holds the lateral stresses at their target
// while the axial stress rises, and ends at its axial strain.
#include <gtest/gtest.h>

#include <cmath>

#include "quicksand/control/cyclic_undrained.hpp"
#include "quicksand/control/drained.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/measure/stress.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

System elastic_sample() {
  PackingSpec ps;
  ps.nc = 3;  // 108 spheres
  ps.squeeze = 0.004;
  System s = dense_packing(glass(5.0, 0.2, 5e12), with_law("mindlin_noslip"), ps, 0.2);
  Stepper stepper;
  stepper.initialize(s);
  return s;
}

double signed_q(const System& s) {
  const Mat3 sigma = contact_stress(s);
  const double q = deviatoric_stress(principal_values(sigma));
  return sigma(0, 0) >= 0.5 * (sigma(1, 1) + sigma(2, 2)) ? q : -q;
}

TEST(CyclicUndrained, ReversesAtTheStressLimitWithTheCyclesOfALinearOscillation) {
  System s = elastic_sample();
  Stepper stepper;
  const Mat3 h0 = s.cell.h();
  const double v0 = s.cell.volume();
  CyclicUndrained::Settings cs;
  cs.csr = 0.05;
  cs.rate = 1e-3;
  cs.max_cycles = 1000;
  cs.double_amplitude = 0.0;  // (no liquefaction: an elastic sample)
  cs.p_ratio = 0.0;
  CyclicUndrained control(cs, LoadingStart{s, h0, 0});
  const double p0 = mean_stress(principal_values(contact_stress(s)));
  ASSERT_NEAR(control.q_cyc(), 2.0 * 0.05 * p0, 1e-9 * p0);
  double q_prev = signed_q(s), max_step_change = 0.0, worst_excess = 0.0;
  std::vector<std::uint64_t> reversal_steps;
  int reversals = 0;
  for (int k = 0; k < 6000; ++k) {
    stepper.advance(s, control);
    const double q = signed_q(s);
    max_step_change = std::max(max_step_change, std::abs(q - q_prev));
    worst_excess = std::max(worst_excess, std::abs(q) - control.q_cyc());
    q_prev = q;
    if (control.reversals() != reversals) {
      reversals = control.reversals();
      reversal_steps.push_back(s.step);
    }
    EXPECT_EQ(control.series_values()[0], static_cast<double>(control.reversals() / 2));
  }
  // Never past the limit by more than one step's increment of q.
  EXPECT_LE(worst_excess, max_step_change);
  // Elastic: the first reversal after the strain to q_cyc, then one every
  // twice that (the same strain back and forth), within a step or two.
  ASSERT_GE(reversal_steps.size(), 5u);
  const double first = static_cast<double>(reversal_steps[0]);
  for (std::size_t r = 1; r < reversal_steps.size(); ++r)
    EXPECT_NEAR(static_cast<double>(reversal_steps[r] - reversal_steps[r - 1]), 2.0 * first, 0.05 * first + 2.0)
        << "half cycle " << r;
  // Constant volume to round-off over the cycles.
  EXPECT_NEAR(s.cell.volume() / v0, 1.0, 1e-12);
}

TEST(CyclicUndrained, EndsAtTheDoubleAmplitudeStrainOrTheCycleLimit) {
  System s = elastic_sample();
  CyclicUndrained::Settings cs;
  cs.csr = 0.05;
  cs.rate = 1e-3;
  cs.max_cycles = 2;
  cs.double_amplitude = 0.0;
  CyclicUndrained by_cycles(cs, LoadingStart{s, s.cell.h(), 0});
  System a = s;
  Stepper a_stepper;
  int steps = 0;
  while (!by_cycles.finished() && steps < 100000) {
    a_stepper.advance(a, by_cycles);
    ++steps;
  }
  EXPECT_EQ(by_cycles.reversals(), 4);
  EXPECT_FALSE(by_cycles.liquefied());
  // A double amplitude the elastic oscillation reaches (its amplitude is
  // about 2 e_c, e_c = q_cyc / stiffness) ends the run as liquefied.
  cs.max_cycles = 1000;
  cs.double_amplitude = 1e-9;
  CyclicUndrained by_strain(cs, LoadingStart{s, s.cell.h(), 0});
  System b = s;
  Stepper b_stepper;
  for (int k = 0; k < 100 && !by_strain.finished(); ++k) b_stepper.advance(b, by_strain);
  EXPECT_TRUE(by_strain.liquefied());
  // With end "all", the strain criterion alone does not end it while p'
  // (an elastic sample's: it stays near p'_0) has not met its own.
  cs.p_ratio = 0.05;
  cs.end_when_all = true;
  cs.max_cycles = 3;
  CyclicUndrained by_both(cs, LoadingStart{s, s.cell.h(), 0});
  System c = s;
  Stepper c_stepper;
  for (int k = 0; k < 100000 && !by_both.finished(); ++k) c_stepper.advance(c, by_both);
  EXPECT_FALSE(by_both.liquefied());
  EXPECT_EQ(by_both.reversals(), 6);
  // ... and p' ratio 1.0 (met at once) with it ends it.
  cs.p_ratio = 1.0;
  CyclicUndrained by_both_met(cs, LoadingStart{s, s.cell.h(), 0});
  System d = s;
  Stepper d_stepper;
  for (int k = 0; k < 100 && !by_both_met.finished(); ++k) d_stepper.advance(d, by_both_met);
  EXPECT_TRUE(by_both_met.liquefied());
}

TEST(DrainedTriaxial, HoldsTheLateralStressAndEndsAtItsAxialStrain) {
  System s = elastic_sample();
  Stepper stepper;
  const Mat3 h0 = s.cell.h();
  const double p0 = mean_stress(principal_values(contact_stress(s)));
  DrainedTriaxial::Settings ds;
  ds.lateral_stress = p0;
  ds.axial_rate = 1e-5;
  ds.servo = DrainedTriaxial::servo_defaults(ds.axial_rate);
  ds.end_axial_strain = 3000.0 * ds.axial_rate * s.dt;  // (about 3000 steps)
  DrainedTriaxial control(ds, LoadingStart{s, h0, 0});
  double worst = 0.0, s11_max = 0.0;
  int steps = 0;
  while (!control.finished() && steps < 200000) {
    stepper.advance(s, control);
    ++steps;
    if (steps < 200) continue;  // (the servo's start)
    const Mat3 sigma = contact_stress(s);
    worst = std::max({worst, std::abs(sigma(1, 1) / p0 - 1.0), std::abs(sigma(2, 2) / p0 - 1.0)});
    s11_max = std::max(s11_max, sigma(0, 0));
  }
  ASSERT_TRUE(control.finished());
  EXPECT_NEAR(log_strain(s.cell.h(), h0)[0], *ds.end_axial_strain, 2.0 * ds.axial_rate * s.dt);
  EXPECT_GT(steps, 2900);
  EXPECT_LT(steps, 3100);
  EXPECT_LT(worst, 0.02) << "lateral stresses within 2 % of the target";
  EXPECT_GT(s11_max, 1.15 * p0) << "the axial stress rises";
}

}  // namespace
}  // namespace qs::test

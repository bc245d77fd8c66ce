// The compaction-friction search on synthetic porosity curves n(mu_c) (each
// "trial" is a function call instead of a compaction): it converges on a
// smooth curve, survives the scatter of real compactions, and reports
// unreachable targets (beyond a friction bound, or where n saturates).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "quicksand/calibration.hpp"

namespace {

qs::PrepareSettings settings(double tolerance = 0.0005) {
  qs::PrepareSettings s;
  s.porosity_tolerance = tolerance;
  return s;
}

// A converged compaction's trial: its porosity is the curve's.
std::function<qs::TrialPorosity(double)> converged(const std::function<double(double)>& n) {
  return [n](double mu) {
    const double p = n(mu);
    return qs::TrialPorosity{p, p};
  };
}

std::string error_of(double target, const std::function<double(double)>& n) {
  try {
    qs::calibrate_compaction_friction(target, 0.0, settings(), 0.5, converged(n));
  } catch (const qs::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Calibration, SmoothCurveConvergesInFewTrials) {
  // Differs from the built-in prior (slope and offset), as a new material would.
  std::vector<double> mus;
  auto n = [&](double mu) {
    mus.push_back(mu);
    return 0.395 + 0.06 * std::sqrt(mu);
  };
  const std::size_t k = qs::calibrate_compaction_friction(0.417, 0.0, settings(), 0.5, converged(n));
  EXPECT_LE(mus.size(), 4u);
  EXPECT_NEAR(n(mus[k]), 0.417, 0.0005);
}

TEST(Calibration, ScatteredTrialsThatBracketTheTargetAreNotSaturation) {
  // The trials of a real 3600-sphere run (target 0.414): mu_c 0.25 -> 0.41549,
  // 0.2313 -> 0.41588 (looser from less friction: scatter), then a trial below
  // the target. The search used to call this "saturated" and give up.
  const std::vector<double> recorded{0.41549, 0.41588, 0.41144};
  std::vector<double> mus;
  auto n = [&](double mu) {
    mus.push_back(mu);
    if (mus.size() <= recorded.size()) return recorded[mus.size() - 1];
    return 0.41144 + (mu - 0.2079) * (0.41549 - 0.41144) / (0.25 - 0.2079);
  };
  std::size_t k = 0;
  ASSERT_NO_THROW(k = qs::calibrate_compaction_friction(0.414, 0.0, settings(0.001), 0.5, converged(n)));
  ASSERT_GT(mus.size(), recorded.size());
  EXPECT_NEAR(0.41144 + (mus[k] - 0.2079) * (0.41549 - 0.41144) / (0.25 - 0.2079), 0.414, 0.001);
}

TEST(Calibration, PureScatterEndsWithAClearErrorNotALoop) {
  // The porosity ignores mu_c and alternates about the target: brackets invert,
  // no trial is ever within tolerance.
  int calls = 0;
  auto n = [&](double) { return (++calls % 2) ? 0.417 : 0.411; };
  const std::string e = error_of(0.414, n);
  EXPECT_NE(e.find("did not reach"), std::string::npos) << e;
  EXPECT_LE(calls, settings().max_trials);
}

TEST(Calibration, TargetBeyondAFrictionBoundIsUnreachable) {
  auto n = [](double mu) { return 0.39 + 0.075 * mu; };
  const std::string e = error_of(0.36, n);  // denser than mu_c = 0.05 gives
  EXPECT_NE(e.find("not reachable"), std::string::npos) << e;
  EXPECT_NE(e.find("friction_min"), std::string::npos) << e;
}

TEST(Calibration, SaturatingPorosityIsUnreachableWithTheRangeReached) {
  auto n = [](double mu) { return std::min(0.39 + 0.1 * mu, 0.4231); };
  const std::string e = error_of(0.4236, n);
  EXPECT_NE(e.find("not reachable"), std::string::npos) << e;
  EXPECT_NE(e.find("0.4231"), std::string::npos) << e;
}

// Arrested compactions of a synthetic packing: converged porosity n(mu_c)
// with a per-trial scatter, loaded `window` above it; the compaction stops
// on the target when the target lies in between.
TEST(Calibration, ArrestedTrialsMeetTheTargetInOneTrialDespiteTheScatter) {
  const double window = 0.012, margin = 0.003, target = 0.414;
  const std::vector<double> scatter{0.0, 0.002, -0.002, 0.0025, -0.0025, 0.0015, -0.001};
  for (double dn : scatter) {
    std::vector<double> mus;
    const auto n_converged = [&](double mu) { return 0.392 + 0.07 * mu + dn; };
    const auto trial = [&](double mu) {
      mus.push_back(mu);
      const double n_conv = n_converged(mu), n_load = n_conv + window;
      const bool arrested = n_load > target && n_conv < target;
      const double sample = n_conv >= target ? n_conv : (n_load <= target ? n_load : target);
      return qs::trial_porosity(sample, arrested || n_load <= target, target, margin);
    };
    auto s = settings(0.001);
    s.prior = {{0.0, 0.392}, {0.5, 0.427}};  // the curve without its scatter
    const std::size_t k = qs::calibrate_compaction_friction(target, margin, s, 0.5, trial);
    EXPECT_EQ(mus.size(), 1u) << "scatter " << dn;
    EXPECT_NEAR(n_converged(mus[k]) - dn, target - margin, 1e-9) << "aimed below the target";
  }
}

TEST(Calibration, AnArrestedTrialLoadedTooDenseRaisesTheFriction) {
  // The first guess lands far too dense (the curve is 0.02 below the prior):
  // loaded below the target, it stops at once; the next mu_c is higher, and
  // the search ends with a sample on the target.
  const double window = 0.012, margin = 0.003, target = 0.414;
  std::vector<double> mus;
  const auto n_converged = [&](double mu) { return 0.372 + 0.07 * mu; };
  const auto trial = [&](double mu) {
    mus.push_back(mu);
    const double n_conv = n_converged(mu), n_load = n_conv + window;
    const double sample = n_conv >= target ? n_conv : (n_load <= target ? n_load : target);
    return qs::trial_porosity(sample, n_conv < target, target, margin);
  };
  auto s = settings(0.001);
  s.prior = {{0.0, 0.392}, {0.5, 0.427}};
  s.friction_max = 1.0;
  const std::size_t k = qs::calibrate_compaction_friction(target, margin, s, 1.0, trial);
  ASSERT_GE(mus.size(), 2u);
  EXPECT_GT(mus[1], mus[0]);
  const double n_conv = n_converged(mus[k]);
  EXPECT_TRUE(n_conv < target && n_conv + window > target);
}

}  // namespace

// Sample preparation: the size distribution, the random gas, reproducibility,
// the isotropic stress target, porosity targeting and an unreachable target.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/prepare.hpp"

namespace {

qs::PrepareConfig small_config(std::int64_t scale) {
  qs::PrepareConfig c;
  c.diameters = {0.27e-3, 0.29e-3, 0.31e-3};
  c.counts = {scale, 2 * scale, scale};
  c.mean_stress = 1e5;
  c.seed = 9;
  return c;
}

}  // namespace

TEST(Prepare, SizeDistributionIsExact) {
  const std::vector<double> d{0.25e-3, 0.26e-3, 0.27e-3, 0.28e-3, 0.29e-3, 0.30e-3, 0.31e-3, 0.32e-3, 0.33e-3};
  const std::vector<std::int64_t> n{2, 20, 220, 870, 1376, 870, 220, 20, 2};
  const auto radii = qs::radii_from_distribution(d, n, 1);
  ASSERT_EQ(radii.size(), 3600u);
  std::map<double, int> count;
  for (double r : radii) ++count[r];
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_EQ(count[0.5 * d[k]], n[k]) << d[k];
  // Seeded order: sizes are mixed, not sorted.
  EXPECT_FALSE(std::is_sorted(radii.begin(), radii.end()));
}

TEST(Prepare, GasHasNoOverlapsAndTheSameSeedGivesTheSameGas) {
  const auto c = small_config(100);
  const auto radii = qs::radii_from_distribution(c.diameters, c.counts, c.seed);
  const qs::System a = qs::make_gas(radii, 0.65, c.engine, 4);
  const qs::System b = qs::make_gas(radii, 0.65, c.engine, 4);
  const qs::System other = qs::make_gas(radii, 0.65, c.engine, 5);
  EXPECT_NEAR(qs::porosity(a), 0.65, 1e-12);
  const auto& p = a.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      qs::Vec3 ds = p.s[j] - p.s[i];
      for (int k = 0; k < 3; ++k) ds[k] -= std::nearbyint(ds[k]);
      EXPECT_GE((a.cell.h() * ds).norm(), p.radius[i] + p.radius[j]) << i << " " << j;
    }
  EXPECT_EQ(a.particles.s, b.particles.s);
  EXPECT_NE(a.particles.s, other.particles.s);
}

TEST(Prepare, SmallSampleReachesIsotropicStressAndConverges) {
  auto c = small_config(50);
  c.prepare.compaction_friction = 0.3;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  ASSERT_EQ(r.trials.size(), 1u);
  const qs::Vec3 s = qs::principal_values(qs::contact_stress(r.system));
  EXPECT_NEAR(qs::mean_stress(s), 1e5, 1e3);      // within 1 %
  EXPECT_LT((s[0] - s[2]) / qs::mean_stress(s), 0.02);  // principal stresses within 2 %
  EXPECT_TRUE(r.trials[0].converged);
  EXPECT_LT(qs::unbalanced_force(r.system), c.prepare.servo.unbalanced_tolerance);
  EXPECT_NEAR(r.trials[0].unbalanced_force, qs::unbalanced_force(r.system), 1e-15);
  // At rest: the kinetic energy is a small fraction of the stored elastic energy.
  EXPECT_LT(r.trials[0].kinetic_energy_ratio, qs::kMaxKineticEnergyRatio);
  EXPECT_NEAR(r.trials[0].kinetic_energy_ratio, r.system.kinetic_energy() / r.system.elastic_energy(), 1e-15);
  EXPECT_EQ(r.system.material.friction, 0.5);
  EXPECT_EQ(r.system.material.damping_ratio, 0.05);
}

// The servo's steps store their per-pair results only when it reads them
// or may converge after them (Control::needs_measurable_step): with
// a hold that is no multiple of the measuring interval the last step of a
// stage is not one before a measurement, and the next stage (and the
// sample's final measurements) must still find its results.
TEST(Prepare, ConvergesWithItsResultsStoredWhateverTheHold) {
  auto c = small_config(50);
  c.prepare.compaction_friction = 0.3;
  c.prepare.servo.update_every = 4;
  c.prepare.servo.hold_steps = 37;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_TRUE(r.trials[0].converged);
  EXPECT_TRUE(r.system.measurable());
  EXPECT_NEAR(qs::mean_stress(qs::principal_values(qs::contact_stress(r.system))), 1e5, 1e3);
}

TEST(Prepare, PorosityTargetIsReachedWithinTolerance) {
  auto c = small_config(50);
  c.target_porosity = 0.415;
  c.prepare.porosity_tolerance = 0.002;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  EXPECT_NEAR(qs::porosity(r.system), 0.415, 0.002);
  EXPECT_NEAR(r.trials[r.chosen].porosity, qs::porosity(r.system), 1e-12);
}

TEST(Prepare, UnreachableTargetFailsWithTheRange) {
  auto c = small_config(50);
  c.target_porosity = 0.30;  // far denser than a frictionless random packing
  try {
    qs::prepare_sample(c, true);
    FAIL() << "an unreachable porosity must fail";
  } catch (const qs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not reachable"), std::string::npos) << e.what();
  }
}

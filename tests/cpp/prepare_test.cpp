// Sample preparation: the size distribution, the random gas, reproducibility,
// the isotropic stress target, porosity targeting and an unreachable target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  qs::Stepper stepper;
  const qs::System a = qs::make_gas(radii, 0.65, c.engine, 4, stepper);
  const qs::System b = qs::make_gas(radii, 0.65, c.engine, 4, stepper);
  const qs::System other = qs::make_gas(radii, 0.65, c.engine, 5, stepper);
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
// or may converge after them (Control::reads_state_next): with
// a hold that is no multiple of the measuring interval the last step of a
// stage is not one before a measurement, and the next stage (and the
// sample's final measurements) must still find its results.
TEST(Prepare, ConvergesWithItsResultsStoredWhateverTheHold) {
  auto c = small_config(50);
  c.prepare.compaction_friction = 0.3;
  c.prepare.servo.update_every = 4;
  c.prepare.servo.gain *= 4.0 / 10.0;  // (the same correction per step as the default's)
  c.prepare.servo.hold_steps = 37;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_TRUE(r.trials[0].converged);
  EXPECT_TRUE(r.system.complete());
  EXPECT_NEAR(qs::mean_stress(qs::principal_values(qs::contact_stress(r.system))), 1e5, 1e3);
}

TEST(Prepare, ConvergedPorosityTargetIsReachedWithinTolerance) {
  auto c = small_config(50);
  c.prepare.protocol = qs::CompactionEnd::converged;
  c.target_porosity = 0.415;
  c.prepare.porosity_tolerance = 0.002;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  EXPECT_NEAR(qs::porosity(r.system), 0.415, 0.002);
  EXPECT_NEAR(r.trials[r.chosen].porosity, qs::porosity(r.system), 1e-12);
}

// The quasi-static criteria of a prepared sample, written out here from
// their definitions: mean stress within 1 % of the target, principal
// stresses within 2 % of each other, unbalanced force below the servo's
// tolerance, kinetic energy below 1e-3 of the elastic energy, and while the
// packing carries a tenth of the target or more, the inertial number no
// larger than the compaction servo's rate cap allows there (each of the
// six strain-rate components at most max_rate, so |sym L| <= 3 max_rate):
// I <= 3 max_rate d_mean sqrt(rho / (0.1 p)).
void expect_quasi_static(const qs::PrepareConfig& c, const qs::PrepareResult& r) {
  const qs::PrepareTrial& t = r.trials[r.chosen];
  const qs::Vec3 s = qs::principal_values(qs::contact_stress(r.system));
  EXPECT_NEAR(qs::mean_stress(s), c.mean_stress, 0.01 * c.mean_stress);
  EXPECT_LT((s[0] - s[2]) / qs::mean_stress(s), 0.02);
  EXPECT_LT(qs::unbalanced_force(r.system), c.prepare.servo.unbalanced_tolerance);
  EXPECT_LT(r.system.kinetic_energy() / r.system.elastic_energy(), 1e-3);
  const qs::Particles& p = r.system.particles;
  double d_mean = 0.0;
  for (double radius : p.radius) d_mean += 2.0 * radius / static_cast<double>(p.size());
  const double rho = c.engine.material.density * c.engine.material.density_scaling;
  const double bound = 3.0 * c.prepare.servo.max_rate * d_mean * std::sqrt(rho / (0.1 * c.mean_stress));
  EXPECT_GT(t.max_inertial_number, 0.0);
  EXPECT_LE(t.max_inertial_number, bound * (1 + 1e-9));
  EXPECT_TRUE(t.converged);
}

TEST(Prepare, AnArrestedCompactionStopsAtTheTargetPorosity) {
  // mu_c fixed so that the target lies between where the packing is loaded
  // and where it would converge: the compaction stops on the target, far
  // inside the tolerance, and the sample is quasi-static.
  auto c = small_config(50);
  c.prepare.compaction_friction = 0.3;
  c.prepare.protocol = qs::CompactionEnd::converged;
  const qs::PrepareResult free_run = qs::prepare_sample(c, true);
  const qs::PrepareTrial& f = free_run.trials[0];
  ASSERT_GT(f.load_porosity, f.porosity + 0.002) << "the packing must creep after it is loaded";
  EXPECT_FALSE(f.arrested);
  expect_quasi_static(c, free_run);

  c.prepare.protocol = qs::CompactionEnd::arrested;
  c.target_porosity = 0.5 * (f.load_porosity + f.porosity);
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_TRUE(r.trials[0].arrested);
  EXPECT_NEAR(qs::porosity(r.system), *c.target_porosity, 1e-4);
  EXPECT_LT(r.trials[0].steps, f.steps);
  expect_quasi_static(c, r);
}

TEST(Prepare, CalibratedArrestedSampleIsWithinTheTolerance) {
  auto c = small_config(50);
  c.target_porosity = 0.412;
  c.prepare.porosity_tolerance = 0.001;
  const qs::PrepareResult r = qs::prepare_sample(c, true);
  EXPECT_NEAR(qs::porosity(r.system), 0.412, 0.001);
  expect_quasi_static(c, r);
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

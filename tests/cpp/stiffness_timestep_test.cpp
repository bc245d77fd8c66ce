// The stiffness-based time step (timestep.method "stiffness"): its limit
// against a hand computation, energy conservation of an elastic packing and
// a Hertz pair's contact duration at the step it gives, the same bits for
// one and two threads, and the elapsed time of a strain path across changes
// of dt.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

#include "quicksand/control/control.hpp"
#include "quicksand/control/cyclic_undrained.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "quicksand/control/strain_rate.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/timestep.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

TimestepSettings stiffness_method(double safety, std::int64_t every) {
  TimestepSettings t;
  t.method = TimestepMethod::stiffness;
  t.stiffness.safety = safety;
  t.stiffness.every_steps = every;
  return t;
}

// Three spheres: 1 touches 0 along x, 2 touches 0 along the diagonal of
// x and y. By hand: k_n = 2 E* a, k_t = 8 G* a, a = sqrt(R* delta); per
// axis, sum of k_n n_a^2 + k_t (1 - n_a^2); rotation, sum of k_t arm^2 (1 - n_a^2).
TEST(StiffnessTimestep, LimitMatchesHandComputation) {
  const double beta = 0.05;
  const Material mat = glass(0.5, beta, 5e12);
  const double r0 = 1.0e-4, r1 = 0.8e-4, r2 = 1.2e-4;
  const double d1 = 2e-7, d2 = 3e-7;  // overlaps
  const Vec3 c(1e-3, 1e-3, 1e-3);
  const Vec3 n2 = Vec3(1, 1, 0).normalized();
  System s = make_system(mat, with_law("mindlin_noslip"), {r0, r1, r2},
                         {c, c + Vec3(r0 + r1 - d1, 0, 0), c - (r0 + r2 - d2) * n2}, 2e-3 * Mat3::Identity(),
                         1e-9, 0.1 * r0);
  Stepper stepper;
  stepper.initialize(s);
  const StiffnessLimit got = stiffness_limit(s);

  const auto kn = [&](double ra, double rb, double d) { return 2.0 * e_star(mat) * std::sqrt(ra * rb / (ra + rb) * d); };
  const auto kt = [&](double ra, double rb, double d) { return 8.0 * g_star(mat) * std::sqrt(ra * rb / (ra + rb) * d); };
  const double kn1 = kn(r0, r1, d1), kt1 = kt(r0, r1, d1), kn2 = kn(r0, r2, d2), kt2 = kt(r0, r2, d2);
  const double m0 = sphere_mass(mat, r0), m1 = sphere_mass(mat, r1), m2 = sphere_mass(mat, r2);
  const auto inertia = [](double m, double r) { return 0.4 * m * r * r; };
  const double arm01 = r0 - 0.5 * d1, arm1 = r1 - 0.5 * d1, arm02 = r0 - 0.5 * d2, arm2 = r2 - 0.5 * d2;
  // Particle 0: contact 1 along x (n = x), contact 2 along the xy diagonal (n_x^2 = n_y^2 = 1/2).
  const double k0[3] = {kn1 + 0.5 * (kn2 + kt2), kt1 + 0.5 * (kn2 + kt2), kt1 + kt2};
  const double r0k[3] = {kt2 * arm02 * arm02 * 0.5, kt1 * arm01 * arm01 + kt2 * arm02 * arm02 * 0.5,
                         kt1 * arm01 * arm01 + kt2 * arm02 * arm02};
  const double k1[3] = {kn1, kt1, kt1};
  const double r1k[3] = {0.0, kt1 * arm1 * arm1, kt1 * arm1 * arm1};
  const double k2[3] = {0.5 * (kn2 + kt2), 0.5 * (kn2 + kt2), kt2};
  const double r2k[3] = {0.5 * kt2 * arm2 * arm2, 0.5 * kt2 * arm2 * arm2, kt2 * arm2 * arm2};
  double worst = 1e300;
  std::size_t who = 99;
  bool turn = false;
  const auto consider = [&](double inertia_or_mass, const double* k, std::size_t i, bool rot) {
    for (int a = 0; a < 3; ++a)
      if (k[a] > 0.0 && std::sqrt(inertia_or_mass / k[a]) < worst) {
        worst = std::sqrt(inertia_or_mass / k[a]);
        who = i;
        turn = rot;
      }
  };
  consider(m0, k0, 0, false);
  consider(inertia(m0, r0), r0k, 0, true);
  consider(m1, k1, 1, false);
  consider(inertia(m1, r1), r1k, 1, true);
  consider(m2, k2, 2, false);
  consider(inertia(m2, r2), r2k, 2, true);
  const double expected = (std::sqrt(1.0 + beta * beta) - beta) * worst;
  std::printf("  limit %.6e s (hand %.6e s), particle %zu, %s\n", got.dt_limit, expected, got.particle,
              got.rotational ? "rotation" : "translation");
  EXPECT_NEAR(got.dt_limit / expected, 1.0, 1e-12);
  EXPECT_EQ(got.particle, who);
  EXPECT_EQ(got.rotational, turn);

  // The method's step: safety times the limit, under the ceiling; the floor stops.
  StiffnessTimestepSettings st;
  st.safety = 0.5;
  st.max_rayleigh_fraction = 100.0;
  EXPECT_DOUBLE_EQ(stiffness_time_step(s, st), 0.5 * got.dt_limit);
  st.max_rayleigh_fraction = 1e-3;
  st.min_rayleigh_fraction = 1e-4;
  EXPECT_DOUBLE_EQ(stiffness_time_step(s, st), 1e-3 * rayleigh(mat, r1));
  st.max_rayleigh_fraction = 100.0;
  st.min_rayleigh_fraction = 50.0;
  EXPECT_THROW(stiffness_time_step(s, st), Error);
}

// An elastic, frictionless packing at the step the method gives: velocity
// Verlet keeps the energy within its bounded fluctuation.
TEST(StiffnessTimestep, ElasticPackingConservesEnergy) {
  const Material mat = glass(0.0, 0.0, 5e12);
  PackingSpec ps;
  ps.nc = 2;
  ps.v_rms = 1.0e-6;
  System s = dense_packing(mat, with_law("mindlin_deresiewicz"), ps, 0.2);
  Stepper stepper;
  s.timestep = stiffness_method(TimestepSettings{}.stiffness.safety, 100);
  stepper.initialize(s);
  s.adapt_time_step();
  const double dt0 = s.dt;
  FixedCell fixed;
  const double E0 = s.kinetic_energy() + s.elastic_energy();
  ASSERT_GT(s.kinetic_energy(), 0.02 * s.elastic_energy()) << "hardly moving: a weak test";
  double worst = 0.0, dt_min = 1e300, dt_max = 0.0;
  for (int k = 1; k <= 50000; ++k) {
    stepper.advance(s, fixed, k % 10 == 0);
    if (k % 10 == 0) {
      worst = std::max(worst, std::abs((s.kinetic_energy() + s.elastic_energy()) / E0 - 1.0));
      dt_min = std::min(dt_min, s.dt);
      dt_max = std::max(dt_max, s.dt);
    }
  }
  const double t_r = rayleigh(mat, s.particles.min_radius());
  std::printf("  dt %.3f..%.3f T_R (first %.3f T_R), max |E/E0 - 1| = %.2e\n", dt_min / t_r, dt_max / t_r,
              dt0 / t_r, worst);
  EXPECT_LT(worst, 5e-3);  // (0.8 of the limit instead of 0.5 gives ~9e-3 here)
  EXPECT_LT(dt_min, dt_max) << "the step never changed: a weak test";
}

}  // namespace
}  // namespace qs::test

namespace qs::test {
namespace {

// Hertz (Johnson 1985, sec. 11.1): the duration of a head-on impact of two
// equal elastic spheres, t_c = 2 (delta_max / v) (2/5) B(2/5, 1/2).
double hertz_duration(const Material& mat, double radius, double v) {
  const double m_eff = 0.5 * sphere_mass(mat, radius), r_eff = 0.5 * radius;
  const double delta_max = std::pow(15.0 * m_eff * v * v / (16.0 * e_star(mat) * std::sqrt(r_eff)), 0.4);
  return 2.0 * 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9) * delta_max / v;
}

// The duration of a head-on impact at speed v, the step recomputed from the
// contact every step (interpolated zero crossings of the overlap).
double impact_duration(const Material& mat, double radius, double v, double safety, int* steps_in_contact,
                       double ceiling = 0.05) {
  const double t_r = rayleigh(mat, radius);
  System s = two_spheres(mat, with_law("mindlin_deresiewicz"), radius, radius, 0.0, 12.0 * radius, t_r);
  Stepper stepper;
  s.timestep = stiffness_method(safety, 1);
  // (Apart, the step is the ceiling: low, so the approach does not carry
  // the pair deep into the contact in its last step.)
  s.timestep.stiffness.max_rayleigh_fraction = ceiling;
  s.timestep.stiffness.min_rayleigh_fraction = 1e-4;
  s.particles.u[0] = Vec3(0.5 * v, 0, 0);
  s.particles.u[1] = Vec3(-0.5 * v, 0, 0);
  stepper.initialize(s);
  FixedCell fixed;
  const auto overlap_now = [&]() { return 2.0 * radius - (s.cell.h() * (s.particles.s[1] - s.particles.s[0])).norm(); };
  double prev = overlap_now(), t_on = 0.0;
  bool touched = false;
  *steps_in_contact = 0;
  for (int step = 0; step < 10'000'000; ++step) {
    const double dt = s.dt;  // (the coming step's: a step ends by choosing the next one's)
    stepper.advance(s, fixed);
    const double ov = overlap_now();
    if (ov > 0.0) ++*steps_in_contact;
    if (!touched && ov > 0.0) {
      t_on = s.time - dt + dt * (-prev) / (ov - prev);
      touched = true;
    }
    if (touched && prev > 0.0 && ov <= 0.0) return (s.time - dt + dt * prev / (prev - ov)) - t_on;
    prev = ov;
  }
  return -1.0;
}

// A lone collision at the speeds of the runs' rattlers (u ~ strain rate x
// diameter ~ 3e-8 m/s) at the default
// safety and ceiling, the step following the contact every step: within
// 0.5 % of Hertz's duration. (Faster impacts need a lower ceiling: the
// last step of the approach, at the ceiling, carries the pair into the
// contact; the stiffness step is a stability step for packings.)
TEST(StiffnessTimestep, HertzPairContactDurationAtTheMethodsStep) {
  const Material mat = glass(0.0, 0.0, 5e12);
  const double radius = 0.15e-3;
  const StiffnessTimestepSettings defaults;
  for (double v : {3e-8, 1e-7}) {
    int steps = 0;
    const double error = impact_duration(mat, radius, v, defaults.safety, &steps, defaults.max_rayleigh_fraction) /
                             hertz_duration(mat, radius, v) - 1.0;
    std::printf("  v %.0e m/s: %d steps in contact, t_c/theory - 1 = %.2e\n", v, steps, error);
    EXPECT_NEAR(error, 0.0, 0.005);
  }
}

// The same bits for one and two threads, the step changing as the packing
// is sheared; the strain path's cell follows the elapsed time exactly
// across the changes.
TEST(StiffnessTimestep, SameBitsForAnyThreadCountAndTheStrainFollowsTheElapsedTime) {
  const Vec3 rates(1e-4, -5e-5, -5e-5);
  std::vector<System> runs;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    System s = moving_glass_packing(3);
    Stepper stepper;
    s.timestep = stiffness_method(0.5, 10);
    stepper.initialize(s);
    s.adapt_time_step();
    const Mat3 h0 = s.cell.h();
    StrainRateControl control(rates, h0, 0, s.dt);
    double t = 0.0, dt_min = 1e300, dt_max = 0.0;
    for (int k = 0; k < 3000; ++k) {
      t += s.dt;
      stepper.advance(s, control, false);
      dt_min = std::min(dt_min, s.dt);
      dt_max = std::max(dt_max, s.dt);
    }
    EXPECT_LT(dt_min, dt_max) << "the step never changed: a weak test";
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(s.cell.h()(a, a), std::exp(-rates[a] * t) * h0(a, a), 1e-12 * h0(a, a));
    EXPECT_NEAR(s.time / t, 1.0, 1e-12);
    stepper.compute_forces(s, 0.0);
    runs.push_back(std::move(s));
  }
  omp_set_num_threads(1);
  EXPECT_EQ(runs[0].dt, runs[1].dt);
  for (std::size_t i = 0; i < runs[0].particles.size(); ++i) {
    ASSERT_EQ(runs[0].particles.s[i], runs[1].particles.s[i]) << "particle " << i;
    ASSERT_EQ(runs[0].particles.u[i], runs[1].particles.u[i]) << "particle " << i;
  }
}

}  // namespace
}  // namespace qs::test

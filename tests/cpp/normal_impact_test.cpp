// Head-on collisions of two equal spheres against Hertz theory (elastic) and
// against an independent RK4 integration of the damped Hertz oscillator
// (Tsuji-type dashpot c = 2 beta sqrt(m* k_n), k_n = 2 E* a).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "quicksand/control/control.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

struct ImpactResult {
  double max_overlap = 0.0;
  double duration = 0.0;       // interpolated zero crossings of the overlap
  double restitution = 0.0;    // -(v_n after)/(v_n before)
  double max_normal_push = -1e300;  // max of f_first . n (> 0 would be attractive)
  bool clipped = false;        // the total normal force hit zero while overlapping
  bool separated = false;
};

// Spheres approach along x with relative speed v; run until they separate.
ImpactResult head_on(const Material& mat, double radius, double v, double rayleigh_fraction) {
  const double dt = rayleigh_fraction * rayleigh(mat, radius);
  const double gap = 20.0 * v * dt;
  System s = two_spheres(mat, with_law("mindlin_deresiewicz"), radius, radius, gap, 12.0 * radius, dt);
  Stepper stepper;
  s.particles.u[0] = Vec3(0.5 * v, 0, 0);
  s.particles.u[1] = Vec3(-0.5 * v, 0, 0);
  stepper.initialize(s);
  FixedCell fixed;
  ImpactResult r;
  auto overlap_now = [&]() {
    const Vec3 d = s.cell.h() * (s.particles.s[1] - s.particles.s[0]);
    return 2.0 * radius - d.norm();
  };
  double prev = overlap_now();
  double t_on = -1.0;
  bool touched = false;
  for (int step = 0; step < 10'000'000; ++step) {
    stepper.advance(s, fixed);
    const double ov = overlap_now();
    const double t = s.time;
    if (prev <= 0.0 && ov > 0.0) t_on = t - s.dt + s.dt * (-prev) / (ov - prev);
    if (ov > 0.0) {
      touched = true;
      r.max_overlap = std::max(r.max_overlap, ov);
      const long c = find_pair(s, 0, 1);
      EXPECT_GE(c, 0);
      const Vec3 n = s.contact_normal(c);
      const double push = s.pair_results().force[c].dot(n);
      r.max_normal_push = std::max(r.max_normal_push, push);
      if (push == 0.0) r.clipped = true;
    }
    if (touched && prev > 0.0 && ov <= 0.0) {
      r.duration = (t - s.dt + s.dt * prev / (prev - ov)) - t_on;
      r.separated = true;
      // A few more steps in free flight (nothing must change).
      for (int k = 0; k < 5; ++k) stepper.advance(s, fixed);
      break;
    }
    prev = ov;
  }
  const double vn_after = (s.particles.u[1] - s.particles.u[0]).x();
  r.restitution = vn_after / v;
  return r;
}

struct HertzCase {
  const char* name;
  double radius, v, density_scaling;
};
void PrintTo(const HertzCase& c, std::ostream* os) { *os << c.name; }

class HertzImpact : public ::testing::TestWithParam<HertzCase> {};

TEST_P(HertzImpact, DurationOverlapRestitutionMatchHertzTheory) {
  const HertzCase hc = GetParam();
  const Material mat = glass(0.0, 0.0, hc.density_scaling);
  const ImpactResult r = head_on(mat, hc.radius, hc.v, 0.02);
  ASSERT_TRUE(r.separated);

  // Hertz (Johnson 1985, sec. 11.1): m* = m/2, R* = R/2, E* = E/(2(1-nu^2)).
  const double m_eff = 0.5 * sphere_mass(mat, hc.radius);
  const double r_eff = 0.5 * hc.radius;
  const double es = e_star(mat);
  const double delta_max = std::pow(15.0 * m_eff * hc.v * hc.v / (16.0 * es * std::sqrt(r_eff)), 0.4);
  // t_c = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^(5/2)) = 2 (delta_max/v) (2/5) B(2/5, 1/2)
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double t_c = 2.0 * integral * delta_max / hc.v;
  // The brief's rounded form agrees: t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
  const double t_c_rounded = 2.868 * std::pow(m_eff * m_eff / (r_eff * es * es * hc.v), 0.2);
  ASSERT_NEAR(t_c_rounded / t_c, 1.0, 1e-3);

  std::printf("  %s: delta_max/theory - 1 = %.2e, t_c/theory - 1 = %.2e, e - 1 = %.2e\n", hc.name,
              r.max_overlap / delta_max - 1.0, r.duration / t_c - 1.0, r.restitution - 1.0);
  EXPECT_NEAR(r.max_overlap / delta_max, 1.0, 0.01);
  EXPECT_NEAR(r.duration / t_c, 1.0, 0.01);
  EXPECT_NEAR(r.restitution, 1.0, 1e-3);
  EXPECT_LE(r.max_normal_push, 0.0) << "normal force was attractive";
  EXPECT_FALSE(r.clipped) << "undamped contact must never need the zero clip";
}

INSTANTIATE_TEST_SUITE_P(Glass, HertzImpact,
                         ::testing::Values(HertzCase{"mm_sphere_unscaled", 1.0e-3, 1.0, 1.0},
                                           HertzCase{"paper_sphere_scaled", 0.15e-3, 1.0e-6, 5.0e12},
                                           HertzCase{"fast", 1.0e-3, 5.0, 1.0}),
                         [](const auto& info) { return std::string(info.param.name); });

// ---- independent reference for the damped impact -------------------------
// m* x'' = -max(0, K x^1.5 + c0 x^(1/4) x'),  K = (4/3) E* sqrt(R*),
// c0 x^(1/4) = 2 beta sqrt(m* 2 E* sqrt(R* x)).  With x = X xi, t = T tau,
// X = v0 T, T^(5/2) = m* / (K v0^(1/2)):
//   xi'' = -max(0, xi^1.5 + gamma xi^(1/4) xi'),  xi(0) = 0, xi'(0) = 1,
// gamma = c0 / sqrt(m* K) (= sqrt(6) beta), independent of v0.
struct OdeResult {
  double restitution, xi_max;
};

OdeResult rk4_restitution(double gamma, double h) {
  auto accel = [gamma](double xi, double v) {
    const double x = std::max(xi, 0.0);
    const double f = std::pow(x, 1.5) + gamma * std::pow(x, 0.25) * v;
    return -std::max(0.0, f);
  };
  double xi = 0.0, v = 1.0, xi_max = 0.0;
  for (long k = 0; k < 100'000'000; ++k) {
    const double k1x = v, k1v = accel(xi, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(xi + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(xi + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(xi + h * k3x, v + h * k3v);
    xi += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    xi_max = std::max(xi_max, xi);
    // Separation: moving apart with the total force back at zero (it then
    // stays zero: x^1.5 falls faster than x^(1/4)), or the overlap gone.
    if (v < 0.0 && (xi <= 0.0 || accel(xi, v) == 0.0)) break;
  }
  return {-v, xi_max};
}

TEST(DampedImpactReference, Rk4IsConvergedAndElasticLimitIsExact) {
  // Elastic: e = 1 and xi_max = (5/4)^(2/5) from energy conservation.
  const OdeResult el = rk4_restitution(0.0, 1e-4);
  EXPECT_NEAR(el.restitution, 1.0, 1e-8);
  EXPECT_NEAR(el.xi_max, std::pow(1.25, 0.4), 1e-8);
  for (double beta : {0.05, 0.3}) {
    const double g = std::sqrt(6.0) * beta;
    const double e1 = rk4_restitution(g, 2e-4).restitution;
    const double e2 = rk4_restitution(g, 1e-4).restitution;
    EXPECT_NEAR(e1, e2, 1e-6) << "RK4 reference not converged at beta " << beta;
    EXPECT_LT(e2, 1.0);
  }
}

class DampedImpact : public ::testing::TestWithParam<double> {};

TEST_P(DampedImpact, RestitutionMatchesOdeAndIsVelocityIndependent) {
  const double beta = GetParam();
  const double radius = 1.0e-3;
  const Material mat = glass(0.0, beta, 1.0);
  // gamma from the dimensional definitions of the engine's dashpot.
  const double m_eff = 0.5 * sphere_mass(mat, radius);
  const double r_eff = 0.5 * radius;
  const double es = e_star(mat);
  const double K = 4.0 / 3.0 * es * std::sqrt(r_eff);
  const double c0 = 2.0 * beta * std::sqrt(m_eff * 2.0 * es * std::sqrt(r_eff));  // times x^(1/4)
  const double gamma = c0 / std::sqrt(m_eff * K);
  ASSERT_NEAR(gamma, std::sqrt(6.0) * beta, 1e-12);
  const double e_ref = rk4_restitution(gamma, 1e-4).restitution;

  double e_prev = -1.0;
  for (double v : {0.2, 2.0}) {
    const ImpactResult r = head_on(mat, radius, v, 0.02);
    ASSERT_TRUE(r.separated);
    std::printf("  beta %.2f v %.1f: e = %.6f, RK4 reference %.6f, rel. diff %.2e\n", beta, v, r.restitution,
                e_ref, r.restitution / e_ref - 1.0);
    EXPECT_NEAR(r.restitution / e_ref, 1.0, 0.005) << "beta " << beta << " v " << v << " ref " << e_ref;
    EXPECT_LE(r.max_normal_push, 0.0) << "normal force was attractive";
    EXPECT_TRUE(r.clipped) << "a damped contact ends with the clipped (zero) force phase";
    if (e_prev > 0.0) {
      EXPECT_NEAR(r.restitution, e_prev, 1e-3) << "restitution depends on impact velocity";
    }
    e_prev = r.restitution;
  }
}

INSTANTIATE_TEST_SUITE_P(Tsuji, DampedImpact, ::testing::Values(0.05, 0.3),
                         [](const auto& info) { return info.param == 0.05 ? std::string("beta005") : std::string("beta030"); });

}  // namespace
}  // namespace qs::test

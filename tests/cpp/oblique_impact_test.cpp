// Oblique impact of two identical spheres (Chung & Ooi 2011, tests 6/7 in
// spirit; Maw, Barber & Fawcett 1976), no damping, friction mu. Small normal
// speed (1 cm/s on 1 mm spheres) so the line of centres turns by < 1e-3 rad
// during the contact and the fixed-normal theory applies.
//
// Normalised incidence psi1 = (k_t/k_n) v_t / (mu v_n), k_t/k_n = 2(1-nu)/(2-nu),
// and recoil psi2 the same of the contact-point velocity after (Maw et al.):
// - gross sliding throughout (psi1 > 4 chi, chi = (1-nu)/(2-nu) * 7/2):
//   rigid-body impulse theory with P_n = m* (1 + e) v_n, P_t = mu P_n:
//     change of the relative centre tangential velocity   = mu (1 + e) v_n
//     spin change of each sphere                          = R P_t / (2/5 m R^2)
//     change of the relative contact-point velocity       = 7/2 times the first;
// - partial slip (1.5 < psi1 < 4 chi): the contact point rebounds backwards
//   (psi2 < 0, Maw et al.), within |P_t| < mu P_n;
// - psi1 -> 0: the no-slip limit. For solid spheres with nu = 0.3 the
//   tangential oscillation is ~1.7x faster than the normal one, so psi2/psi1
//   tends to a POSITIVE value (~0.95; an RK4 integration of the no-slip
//   Hertz-Mindlin equations gives it independently). Reversal at the very
//   smallest angles would need k_t/k_n near 2/7.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "quicksand/control/control.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

constexpr double kR = 1.0e-3;

struct Oblique {
  double e_n;          // normal restitution
  double dv_centre;    // change of (u1 - u0).y
  double dw0, dw1;     // spin changes (z)
  double vcp_before, vcp_after;  // relative contact-point tangential velocity
  double ke_before, ke_after;
  double max_ratio;    // max |T| / (mu N_elastic) over the contact (should be <= 1)
};

// Sphere 0 at left, sphere 1 at right; normal n = +x. Relative velocity of 1
// w.r.t. 0: (-v_n, -v_t, 0).
Oblique collide(ContactModel law, double mu, double v_n, double v_t) {
  const Material mat = glass(mu, 0.0, 1.0);
  const double dt = 0.02 * rayleigh(mat, kR);
  System s = two_spheres(mat, law, kR, kR, 20.0 * v_n * dt, 12.0 * kR, dt);
  Stepper stepper;
  s.particles.u[0] = Vec3(0.5 * v_n, 0.5 * v_t, 0);
  s.particles.u[1] = Vec3(-0.5 * v_n, -0.5 * v_t, 0);
  stepper.initialize(s);
  auto vcp = [&]() {  // (v_cp1 - v_cp0).y with contact points at +-R x
    const Particles& p = s.particles;
    const Vec3 c0 = p.u[0] + p.omega[0].cross(Vec3(kR, 0, 0));
    const Vec3 c1 = p.u[1] + p.omega[1].cross(Vec3(-kR, 0, 0));
    return (c1 - c0).y();
  };
  Oblique o{};
  o.vcp_before = vcp();
  o.ke_before = s.kinetic_energy();
  const Vec3 u0 = s.particles.u[0], u1 = s.particles.u[1];
  FixedCell fixed;
  bool touched = false;
  for (int k = 0; k < 1'000'000; ++k) {
    stepper.advance(s, fixed);
    const long c = find_pair(s, 0, 1);
    const bool now = c >= 0 && s.pair_results().overlap[c] > 0.0;
    if (now) {
      touched = true;
      const double N = hertz_force(mat, 0.5 * kR, s.pair_results().overlap[c]);
      o.max_ratio = std::max(o.max_ratio, s.neighbors.state[c].tangential_force.norm() / (mu * N));
    }
    if (touched && !now) break;
  }
  EXPECT_TRUE(touched);
  const Particles& p = s.particles;
  // Normal restitution along the line of centres at separation (it turned
  // by ~1e-4 rad during the contact).
  const Vec3 n_end = (s.cell.h() * (p.s[1] - p.s[0])).normalized();
  o.e_n = -(p.u[1] - p.u[0]).dot(n_end) / (u1 - u0).x();
  o.dv_centre = (p.u[1] - p.u[0]).y() - (u1 - u0).y();
  o.dw0 = p.omega[0].z();
  o.dw1 = p.omega[1].z();
  o.vcp_after = vcp();
  o.ke_after = s.kinetic_energy();
  EXPECT_NEAR(p.u[0].z(), 0.0, 1e-12 * v_n);
  return o;
}

struct ObliqueCase {
  const char* name;
  ContactModel law;
  double mu, ratio;  // v_t / v_n
};
void PrintTo(const ObliqueCase& c, std::ostream* os) { *os << c.name; }

class GrossSliding : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(GrossSliding, ReboundFollowsImpulseTheory) {
  const ObliqueCase oc = GetParam();
  const double v_n = 0.01, v_t = oc.ratio * v_n;
  // Sliding throughout needs v_t > 7/2 mu (1 + e) v_n.
  ASSERT_GT(v_t, 3.5 * oc.mu * 2.0 * v_n * 1.2);
  const Oblique o = collide(oc.law, oc.mu, v_n, v_t);
  const Material mat = glass(oc.mu);
  const double m = sphere_mass(mat, kR), I = 0.4 * m * kR * kR;
  const double e = o.e_n;
  const double P_n = 0.5 * m * (1.0 + e) * v_n;
  const double P_t = oc.mu * P_n;
  const double dv_theory = oc.mu * (1.0 + e) * v_n;  // = 2 P_t / m
  // Torque on each sphere = arm (R) x force: both spin changes are -R P_t / I.
  const double dw_theory = -kR * P_t / I;
  std::printf("  %s: e_n %.6f, dv/theory %.5f, dw0/theory %.5f, dw1/theory %.5f, dvcp/(7/2 dv) %.5f\n", oc.name,
              e, o.dv_centre / dv_theory, o.dw0 / dw_theory, o.dw1 / dw_theory,
              (o.vcp_after - o.vcp_before) / (3.5 * dv_theory));
  EXPECT_NEAR(e, 1.0, 1e-3);
  EXPECT_NEAR(o.dv_centre / dv_theory, 1.0, 0.02);
  EXPECT_NEAR(o.dw0 / dw_theory, 1.0, 0.02);
  EXPECT_NEAR(o.dw1 / dw_theory, 1.0, 0.02);
  EXPECT_NEAR((o.vcp_after - o.vcp_before) / (3.5 * dv_theory), 1.0, 0.02);
  EXPECT_LT(o.vcp_after, 0.0) << "still sliding forward at separation";
  EXPECT_LE(o.max_ratio, 1.0 + 1e-12);
  EXPECT_LE(o.ke_after, o.ke_before * (1.0 + 1e-9));
}

INSTANTIATE_TEST_SUITE_P(
    Impacts, GrossSliding,
    ::testing::Values(ObliqueCase{"md_mu03_tan5", with_law("mindlin_deresiewicz"), 0.3, 5.0},
                      ObliqueCase{"noslip_mu03_tan5", with_law("mindlin_noslip"), 0.3, 5.0},
                      ObliqueCase{"md_mu01_tan3", with_law("mindlin_deresiewicz"), 0.1, 3.0},
                      ObliqueCase{"noslip_mu01_tan3", with_law("mindlin_noslip"), 0.1, 3.0}),
    [](const auto& info) { return std::string(info.param.name); });

class PartialSlip : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(PartialSlip, ContactPointReboundsBackwardsWithinTheBounds) {
  const ObliqueCase oc = GetParam();
  const double v_n = 0.01, v_t = oc.ratio * v_n;
  const double psi_factor = 2.0 * (1.0 - 0.3) / (2.0 - 0.3) / oc.mu;
  const double psi1 = psi_factor * v_t / v_n;
  const double chi = (1.0 - 0.3) / (2.0 - 0.3) * 3.5;
  ASSERT_GT(psi1, 1.5);
  ASSERT_LT(psi1, 0.9 * 4.0 * chi);
  const Oblique o = collide(oc.law, oc.mu, v_n, v_t);
  const double bound = oc.mu * (1.0 + o.e_n) * v_n;
  std::printf("  %s: psi1 %.3f psi2 %.3f, |dv|/(mu (1+e) v_n) = %.4f, KE loss %.2e\n", oc.name, psi1,
              -psi_factor * o.vcp_after / v_n, std::abs(o.dv_centre) / bound, 1.0 - o.ke_after / o.ke_before);
  EXPECT_NEAR(o.e_n, 1.0, 1e-3);
  // Maw et al.: the contact point rebounds backwards.
  EXPECT_LT(o.vcp_before, 0.0);
  EXPECT_GT(o.vcp_after, 0.0) << "contact-point tangential velocity did not reverse";
  EXPECT_LT(o.vcp_after, -o.vcp_before) << "rebound faster than the incoming tangential velocity";
  // Impulse bound |P_t| <= mu P_n (strict: not sliding all the time), no energy gain.
  EXPECT_LT(std::abs(o.dv_centre), bound);
  EXPECT_LE(o.max_ratio, 1.0 + 1e-12);
  EXPECT_LE(o.ke_after, o.ke_before * (1.0 + 1e-9));
}

INSTANTIATE_TEST_SUITE_P(
    Impacts, PartialSlip,
    ::testing::Values(ObliqueCase{"md_mu03_tan1", with_law("mindlin_deresiewicz"), 0.3, 1.0},
                      ObliqueCase{"noslip_mu03_tan1", with_law("mindlin_noslip"), 0.3, 1.0},
                      ObliqueCase{"md_mu05_tan2", with_law("mindlin_deresiewicz"), 0.5, 2.0},
                      ObliqueCase{"noslip_mu05_tan2", with_law("mindlin_noslip"), 0.5, 2.0}),
    [](const auto& info) { return std::string(info.param.name); });

// No slip at all (mu huge): compare psi2/psi1 with an RK4 integration of
//   m* x'' = -K x^1.5,   T' = 8 G* sqrt(R* x) w,   w' = -(7/2) T / m*
// (w the relative contact-point tangential velocity, T the force on sphere 0
// along it), which is the incremental no-slip Mindlin spring of two spheres.
double noslip_limit_ratio(double v_n) {
  const Material mat = glass(1.0e6);
  const double m_eff = 0.5 * sphere_mass(mat, kR), r_eff = 0.5 * kR;
  const double K = 4.0 / 3.0 * e_star(mat) * std::sqrt(r_eff);
  const double w0 = -0.1 * v_n;
  // RK4 in time, step a small fraction of the Hertz duration.
  const double delta_max = std::pow(15.0 * m_eff * v_n * v_n / (16.0 * e_star(mat) * std::sqrt(r_eff)), 0.4);
  const double h = 1e-5 * delta_max / v_n;
  struct S {
    double x, v, T, w;
  };
  auto f = [&](const S& s) {
    const double x = std::max(s.x, 0.0);
    return S{s.v, -K * std::pow(x, 1.5) / m_eff, 8.0 * g_star(mat) * std::sqrt(r_eff * x) * s.w,
             -3.5 * s.T / m_eff};
  };
  S y{0.0, v_n, 0.0, w0};
  for (long k = 0; k < 10'000'000; ++k) {
    const S k1 = f(y);
    const S k2 = f({y.x + 0.5 * h * k1.x, y.v + 0.5 * h * k1.v, y.T + 0.5 * h * k1.T, y.w + 0.5 * h * k1.w});
    const S k3 = f({y.x + 0.5 * h * k2.x, y.v + 0.5 * h * k2.v, y.T + 0.5 * h * k2.T, y.w + 0.5 * h * k2.w});
    const S k4 = f({y.x + h * k3.x, y.v + h * k3.v, y.T + h * k3.T, y.w + h * k3.w});
    y.x += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
    y.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    y.T += h / 6 * (k1.T + 2 * k2.T + 2 * k3.T + k4.T);
    y.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
    if (y.x <= 0.0 && y.v < 0.0) break;
  }
  return y.w / w0;
}

TEST(SmallAngle, NoSlipRatioMatchesRk4) {
  const double v_n = 0.01;
  const double ratio_ref = noslip_limit_ratio(v_n);
  const Oblique o = collide(with_law("mindlin_noslip"), 1.0e6, v_n, 0.1 * v_n);
  const double ratio = o.vcp_after / o.vcp_before;
  std::printf("  no-slip psi2/psi1: engine %.5f, RK4 %.5f\n", ratio, ratio_ref);
  EXPECT_GT(ratio_ref, 0.9);  // nu = 0.3 solid spheres: no reversal in the no-slip limit
  EXPECT_NEAR(ratio, ratio_ref, 0.01 * std::abs(ratio_ref));
  std::printf("  KE after / before - 1 = %.2e\n", o.ke_after / o.ke_before - 1.0);
}

// As |T|/(mu N) -> 0 the slip annulus of Mindlin-Deresiewicz vanishes, so
// both laws with a finite mu must approach the no-slip ratio at small psi1
// (at psi1 = 0.014 the Coulomb cap near N = 0 costs a few per cent).
class SmallAngleLimit : public ::testing::TestWithParam<ContactModel> {};

TEST_P(SmallAngleLimit, FiniteFrictionTendsToNoSlipRatio) {
  const double v_n = 0.01, mu = 0.3, tan_in = 0.005;
  const double ratio_ref = noslip_limit_ratio(v_n);
  const Oblique o = collide(GetParam(), mu, v_n, tan_in * v_n);
  const double ratio = o.vcp_after / o.vcp_before;
  std::printf("  %s, psi1 %.4f: psi2/psi1 = %.4f, no-slip limit %.4f, KE loss %.2e\n", GetParam().tangential_name(),
              2.0 * 0.7 / 1.7 / mu * tan_in, ratio, ratio_ref, 1.0 - o.ke_after / o.ke_before);
  EXPECT_NEAR(ratio, ratio_ref, 0.05 * ratio_ref)
      << "tiny tangential load (|T| << mu N) is not elastic: the law dissipates/softens without slip";
  EXPECT_LE(o.ke_after, o.ke_before * (1.0 + 1e-9));
}

INSTANTIATE_TEST_SUITE_P(Laws, SmallAngleLimit,
                         ::testing::Values(with_law("mindlin_noslip"), with_law("mindlin_deresiewicz")),
                         [](const auto& info) { return std::string(info.param.tangential_name()); });

}  // namespace
}  // namespace qs::test

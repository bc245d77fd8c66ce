// One evaluation of the contact pipeline with prescribed kinematics, written
// out by hand: Hertz normal force, normal and tangential dashpots
// c = 2 beta sqrt(m* k) (k_n = 2 E* a, k_t = 8 G* a), the tangential spring
// increment k_t v_t dt of a fresh contact, the Coulomb cap (no tangential
// dashpot while sliding), torques arm x force on both spheres, and
// action = reaction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_helpers.hpp"

namespace qs::test {
namespace {

struct Expected {
  Vec3 force_on_0, torque_0, torque_1;
};

Expected by_hand(const System& s, double beta, double mu, bool sliding) {
  const Particles& p = s.particles;
  const Material& m = s.material;
  const Vec3 d = s.cell.h() * (p.s[1] - p.s[0]);
  const double dist = d.norm();
  const Vec3 n = d / dist;
  const double r0 = p.radius[0], r1 = p.radius[1];
  const double ov = r0 + r1 - dist;
  const double r_eff = r0 * r1 / (r0 + r1);
  const double m0 = sphere_mass(m, r0), m1 = sphere_mass(m, r1);
  const double m_eff = m0 * m1 / (m0 + m1);
  const double a = std::sqrt(r_eff * ov);
  const double arm0 = r0 - 0.5 * ov, arm1 = r1 - 0.5 * ov;
  // Contact points: x0 + arm0 n and x1 - arm1 n.
  const Vec3 v = (p.u[1] + p.omega[1].cross(-arm1 * n)) - (p.u[0] + p.omega[0].cross(arm0 * n));
  const double vn = v.dot(n);
  const Vec3 vt = v - vn * n;
  const double N_el = hertz_force(m, r_eff, ov);
  const double kn = 2.0 * e_star(m) * a, kt = 8.0 * g_star(m) * a;
  const double N = std::max(0.0, N_el - 2.0 * beta * std::sqrt(m_eff * kn) * vn);
  Vec3 T;
  if (sliding)
    T = mu * N_el * vt.normalized();
  else
    T = kt * vt * s.dt + 2.0 * beta * std::sqrt(m_eff * kt) * vt;
  Expected e;
  e.force_on_0 = T - N * n;  // T drags sphere 0 along the relative motion of 1
  e.torque_0 = (arm0 * n).cross(T);
  e.torque_1 = (-arm1 * n).cross(-T);
  return e;
}

struct Case {
  ContactModel law;
  double vt_scale;  // tangential speed relative to the normal one
  bool sliding;
};

class ContactPipeline : public ::testing::TestWithParam<Case> {};

TEST_P(ContactPipeline, ForcesAndTorquesMatchTheFormulas) {
  const Case cs = GetParam();
  const double beta = 0.05, mu = 0.5;
  const Material mat = glass(mu, beta, 5e12);
  const double r = 0.15e-3;
  const double dt = 0.2 * rayleigh(mat, r);
  System s = two_spheres(mat, cs.law, r, 1.2 * r, -2e-3 * r, 14.0 * r, dt);
  Stepper stepper;
  // Tilt the pair so no axis is special.
  const Vec3 c = s.cell.to_cartesian(0.5 * (s.particles.s[0] + s.particles.s[1]));
  const Vec3 n = Vec3(0.6, -0.48, 0.64).normalized();
  const double dist = 2.2 * r - 2e-3 * r;
  s.particles.s[0] = s.cell.to_fractional(c - 0.5 * dist * n);
  s.particles.s[1] = s.cell.to_fractional(c + 0.5 * dist * n);
  const double v = 1e-6;  // m/s
  s.particles.u[0] = Vec3(0.2, 0.1, -0.3) * v;
  s.particles.u[1] = Vec3(0.1, 0.3, 0.2) * v * cs.vt_scale - 0.5 * v * n;
  s.particles.omega[0] = Vec3(0.3, -0.2, 0.5) * v / r;
  s.particles.omega[1] = Vec3(-0.1, 0.4, 0.2) * v / r;
  s.neighbors.build(s.particles, s.cell);
  stepper.compute_forces(s, dt);  // a fresh contact: one history increment
  const long pc = find_pair(s, 0, 1);
  ASSERT_GE(pc, 0);
  EXPECT_EQ(static_cast<bool>(s.neighbors.state[pc].sliding), cs.sliding);
  const Expected e = by_hand(s, beta, mu, cs.sliding);
  const double scale = e.force_on_0.norm();
  EXPECT_LT((s.pair_results().force[pc] - e.force_on_0).norm(), 1e-12 * scale) << s.pair_results().force[pc].transpose() << " vs "
                                                                      << e.force_on_0.transpose();
  EXPECT_LT((s.particles.force[0] - e.force_on_0).norm(), 1e-12 * scale);
  EXPECT_LT((s.particles.force[1] + e.force_on_0).norm(), 1e-12 * scale);
  const double tscale = e.torque_0.norm() + 1e-300;
  EXPECT_LT((s.particles.torque[0] - e.torque_0).norm(), 1e-12 * tscale);
  EXPECT_LT((s.particles.torque[1] - e.torque_1).norm(), 1e-12 * tscale);
  // The tangential part must be non-trivial for the test to mean something.
  const Vec3 nn = s.contact_normal(pc);
  EXPECT_GT((e.force_on_0 - e.force_on_0.dot(nn) * nn).norm(), 1e-3 * scale);
}

// The pipeline computes several contacts per SIMD instruction with the
// arithmetic written out; rounding must still be that of the plain Eigen
// expression of the contact law, bit for bit, also with a full velocity
// gradient (the preparation servo's L has off-diagonal terms; a diagonal L
// hides the order in which L d is summed; L d dominates v here so that its
// last bit shows: with the old order 90 of the 900 components differed).
TEST(ContactPipelineBits, SameBitsAsTheEigenExpressionWithAFullVelocityGradient) {
  const double beta = 0.05, mu = 0.5, r = 0.15e-3;
  const Material mat = glass(mu, beta, 5e12);
  const double dt = 0.2 * rayleigh(mat, r);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    System s = two_spheres(mat, with_law("mindlin_noslip"), r, 1.2 * r, -2e-3 * r, 14.0 * r, dt);
    Stepper stepper;
    const Vec3 c = s.cell.to_cartesian(0.5 * (s.particles.s[0] + s.particles.s[1]));
    const Vec3 dir = Vec3(uni(rng), uni(rng), uni(rng)).normalized();
    const double dist = 2.2 * r - (1.0 + uni(rng)) * 1e-3 * r;
    s.particles.s[0] = s.cell.to_fractional(c - 0.5 * dist * dir);
    s.particles.s[1] = s.cell.to_fractional(c + 0.5 * dist * dir);
    Mat3 L;
    for (int k = 0; k < 9; ++k) L(k / 3, k % 3) = 1e-2 * uni(rng);  // L d dominates v
    s.cell.set_velocity_gradient(L);
    for (int q = 0; q < 2; ++q) {
      s.particles.u[q] = 1e-8 * Vec3(uni(rng), uni(rng), uni(rng));
      s.particles.omega[q] = 1e-8 / r * Vec3(uni(rng), uni(rng), uni(rng));
    }
    s.neighbors.build(s.particles, s.cell);
    stepper.compute_forces(s, dt);
    const long pc = find_pair(s, 0, 1);
    ASSERT_GE(pc, 0);
    // The contact law as one Eigen expression per quantity (the engine's
    // pair-at-a-time formulation), for a fresh contact under the no-slip law.
    const Particles& p = s.particles;
    const Vec3 d = s.cell.h() * (p.s[1] + s.neighbors.shift[pc].vector().cast<double>() - p.s[0]);
    const double ri = p.radius[0], rj = p.radius[1], rsum = ri + rj;
    const double dd = std::sqrt(d.squaredNorm());
    const Vec3 n = d / dd;
    const double overlap = rsum - dd;
    const double r_eff = ri * rj / rsum;
    const double m_eff = p.mass[0] * p.mass[1] / (p.mass[0] + p.mass[1]);
    const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
    const Vec3 v = p.u[1] - p.u[0] + L * d - p.omega[1].cross(arm_j * n) - p.omega[0].cross(arm_i * n);
    const double vn = v.dot(n);
    const Vec3 vt = v - vn * n;
    const double a = std::sqrt(r_eff * overlap);
    const double n_el = (4.0 / 3.0) * mat.effective_modulus() * a * overlap;
    const double kt = 8.0 * mat.effective_shear_modulus() * a;
    const double kn = 2.0 * mat.effective_modulus() * a;
    const double n_total = std::max(0.0, n_el - 2.0 * beta * std::sqrt(m_eff * kn) * vn);
    Vec3 t = kt * (vt * dt);
    const double t_norm = t.norm(), limit = mu * n_el;
    const bool sliding = t_norm >= limit;
    if (sliding) t *= limit / t_norm;
    Vec3 f = t;
    if (!sliding) f += 2.0 * beta * std::sqrt(m_eff * kt) * vt;
    const Vec3 expected = f - n_total * n;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s.pair_results().force[pc][k], expected[k]) << "trial " << trial << ", component " << k;
    ++compared;
  }
  EXPECT_EQ(compared, 300);
}

// The no-slip law neither reads nor changes the Mindlin-Deresiewicz branch
// memory (axis, T*, T**, mode), so the pipeline leaves it as it was (a
// sample prepared under one law and sheared under the other keeps it);
// under Mindlin-Deresiewicz the axis turns with the contact plane.
TEST(ContactPipelineHistory, NoSlipLeavesTheBranchMemoryAsItWas) {
  const double beta = 0.05, mu = 0.5, r = 0.15e-3;
  const Material mat = glass(mu, beta, 5e12);
  const double dt = 0.2 * rayleigh(mat, r);
  for (ContactModel law : {with_law("mindlin_noslip"), with_law("mindlin_deresiewicz")}) {
    System s = two_spheres(mat, law, r, 1.2 * r, -2e-3 * r, 14.0 * r, dt);
    Stepper stepper;
    s.particles.u[1] = Vec3(0.0, 1e-6, 0.0);
    s.particles.omega[0] = Vec3(3e-3, 0.0, 0.0) / r;  // turns the contact plane's directions
    s.neighbors.build(s.particles, s.cell);
    stepper.compute_forces(s, dt);
    const long pc = find_pair(s, 0, 1);
    ASSERT_GE(pc, 0);
    ContactState& st = s.neighbors.state[pc];
    const Vec3 n = s.contact_normal(pc);
    const Vec3 axis = (Vec3(0.3, -0.7, 0.2) - Vec3(0.3, -0.7, 0.2).dot(n) * n).normalized();
    st.axis = axis;
    st.t_star = 1e-9;
    st.t_2star = -2e-9;
    st.mode = 2;
    for (int k = 0; k < 20; ++k) stepper.compute_forces(s, dt);
    if (law == with_law("mindlin_noslip")) {
      EXPECT_EQ(st.axis, axis);
      EXPECT_EQ(st.t_star, 1e-9);
      EXPECT_EQ(st.t_2star, -2e-9);
      EXPECT_EQ(st.mode, 2);
    } else {
      EXPECT_GT((st.axis - axis).norm(), 1e-6) << "the axis should have turned";
    }
    EXPECT_GT(st.tangential_force.norm(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, ContactPipeline,
                         ::testing::Values(Case{with_law("mindlin_noslip"), 1.0, false},
                                           Case{with_law("mindlin_deresiewicz"), 1.0, false},
                                           Case{with_law("mindlin_noslip"), 1e4, true},
                                           Case{with_law("mindlin_deresiewicz"), 1e4, true}),
                         [](const auto& info) {
                           return std::string(info.param.law.tangential_name()) + (info.param.sliding ? "_sliding" : "_stick");
                         });

}  // namespace
}  // namespace qs::test

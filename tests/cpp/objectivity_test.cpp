// Frame indifference of the contact forces: a loaded two-sphere contact that
// is rotated rigidly (prescribed kinematics: exact rotated positions, the
// rigid-body velocity field u = W x (x - c), spin W) must carry its forces
// along: F(Theta) = R(Theta) F(0), the magnitude unchanged.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "test_helpers.hpp"

namespace qs::test {
namespace {

struct RotationCase {
  const char* name;
  ContactModel law;
  Vec3 axis;  // in the frame (n, t, n x t) of the loaded contact
};
void PrintTo(const RotationCase& c, std::ostream* os) { *os << c.name; }

class RigidRotation : public ::testing::TestWithParam<RotationCase> {};

TEST_P(RigidRotation, ContactForceRotatesWithThePair) {
  const RotationCase rc = GetParam();
  const double r = 1.0e-4;
  const Material mat = glass(0.5, 0.0, 1.0);
  const double dt = 0.1 * rayleigh(mat, r);
  const double overlap = 1e-3 * r;
  System s = two_spheres(mat, rc.law, r, r, -overlap, 12.0 * r, dt);
  Stepper stepper;
  stepper.initialize(s);
  const long c = find_pair(s, 0, 1);
  ASSERT_GE(c, 0);

  // Load tangentially: sphere 1 slides along y (then z a little) at a
  // prescribed speed until |T| is about half of mu N.
  const double N0 = hertz_force(mat, 0.5 * r, overlap);
  const double kt = 8.0 * g_star(mat) * std::sqrt(0.5 * r * overlap);
  const double target = 0.4 * mat.friction * N0 / kt;  // tangential travel
  const int load_steps = 400;
  const Vec3 v_load = target / (load_steps * dt) * Vec3(0, 1.0, 0.3).normalized();
  for (int k = 0; k < load_steps; ++k) {
    s.particles.u[1] = v_load;
    s.particles.s[1] += dt * s.cell.h_inverse() * v_load;
    stepper.compute_forces(s, dt);
  }
  s.particles.u[1].setZero();
  stepper.compute_forces(s, 0.0);
  const Vec3 F0 = s.pair_results().force[c];
  const Vec3 T0 = s.neighbors.state[c].tangential_force;
  const Vec3 n0 = s.contact_normal(c);
  ASSERT_GT(T0.norm(), 0.3 * mat.friction * N0);
  ASSERT_LT(T0.norm(), 0.6 * mat.friction * N0);
  ASSERT_FALSE(s.neighbors.state[c].sliding);

  // Rotation axis in the contact frame.
  const Vec3 t0 = T0.normalized();
  const Vec3 b0 = n0.cross(t0);
  const Vec3 axis = (rc.axis[0] * n0 + rc.axis[1] * t0 + rc.axis[2] * b0).normalized();
  const Vec3 x0[2] = {s.cell.to_cartesian(s.particles.s[0]), s.cell.to_cartesian(s.particles.s[1])};
  const Vec3 centre = 0.5 * (x0[0] + x0[1]);
  const double Theta = 0.5 * M_PI;
  const int steps = 20000;
  const double w = Theta / (steps * dt);
  const Vec3 W = w * axis;
  for (int k = 1; k <= steps; ++k) {
    const Eigen::AngleAxisd R(k * w * dt, axis);
    for (int i = 0; i < 2; ++i) {
      const Vec3 x = centre + R * (x0[i] - centre);
      s.particles.s[i] = s.cell.to_fractional(x);
      s.particles.u[i] = W.cross(x - centre);
      s.particles.omega[i] = W;
    }
    stepper.compute_forces(s, dt);
  }
  const Eigen::AngleAxisd R(Theta, axis);
  const Vec3 T1 = s.neighbors.state[c].tangential_force;
  const Vec3 F1 = s.pair_results().force[c];
  const double mag_err = std::abs(T1.norm() / T0.norm() - 1.0);
  const double dir_err = (T1 - R * T0).norm() / T0.norm();
  const double f_err = (F1 - R * F0).norm() / F0.norm();
  std::printf("  %s: |T| rel. change %.2e, |T - R T0|/|T0| %.2e, |F - R F0|/|F0| %.2e\n", rc.name, mag_err,
              dir_err, f_err);
  EXPECT_LT(mag_err, 1e-6) << "tangential force magnitude changed under a rigid rotation";
  // Direction: the per-step projection is exact to first order; 20000 steps
  // of a quarter turn leave O(Theta * dtheta) ~ 1e-4, allow 1e-3.
  EXPECT_LT(dir_err, 1e-3) << "tangential force did not rotate with the pair";
  EXPECT_LT(f_err, 1e-3);
  EXPECT_NEAR((s.contact_normal(c) - R * n0).norm(), 0.0, 1e-9);
  EXPECT_FALSE(s.neighbors.state[c].sliding);
}

INSTANTIATE_TEST_SUITE_P(
    Axes, RigidRotation,
    ::testing::Values(RotationCase{"noslip_about_binormal", with_law("mindlin_noslip"), Vec3(0, 0, 1)},
                      RotationCase{"noslip_about_T", with_law("mindlin_noslip"), Vec3(0, 1, 0)},
                      RotationCase{"noslip_about_normal", with_law("mindlin_noslip"), Vec3(1, 0, 0)},
                      RotationCase{"noslip_general", with_law("mindlin_noslip"), Vec3(0.5, -0.7, 0.4)},
                      RotationCase{"md_about_binormal", with_law("mindlin_deresiewicz"), Vec3(0, 0, 1)},
                      RotationCase{"md_about_T", with_law("mindlin_deresiewicz"), Vec3(0, 1, 0)},
                      RotationCase{"md_about_normal", with_law("mindlin_deresiewicz"), Vec3(1, 0, 0)},
                      RotationCase{"md_general", with_law("mindlin_deresiewicz"), Vec3(0.5, -0.7, 0.4)}),
    [](const auto& info) { return std::string(info.param.name); });

// After the rotation, further tangential loading along the rotated direction
// must continue the same branch (the MD branch axis rotated too): moving on
// in the rotated loading direction keeps loading, not unloading.
TEST(RigidRotation, DeresiewiczBranchAxisRotatesWithThePair) {
  const double r = 1.0e-4;
  const Material mat = glass(0.5, 0.0, 1.0);
  const double dt = 0.1 * rayleigh(mat, r);
  const double overlap = 1e-3 * r;
  System s = two_spheres(mat, with_law("mindlin_deresiewicz"), r, r, -overlap, 12.0 * r, dt);
  Stepper stepper;
  stepper.initialize(s);
  const long c = find_pair(s, 0, 1);
  const double N0 = hertz_force(mat, 0.5 * r, overlap);
  const double kt = 8.0 * g_star(mat) * std::sqrt(0.5 * r * overlap);
  const Vec3 v_load = 0.3 * mat.friction * N0 / kt / (400 * dt) * Vec3(0, 1, 0);
  for (int k = 0; k < 400; ++k) {
    s.particles.u[1] = v_load;
    s.particles.s[1] += dt * s.cell.h_inverse() * v_load;
    stepper.compute_forces(s, dt);
  }
  // Quarter turn about the normal.
  const Vec3 axis = s.contact_normal(c);
  const Vec3 x0[2] = {s.cell.to_cartesian(s.particles.s[0]), s.cell.to_cartesian(s.particles.s[1])};
  const Vec3 centre = 0.5 * (x0[0] + x0[1]);
  const int steps = 20000;
  const double w = 0.5 * M_PI / (steps * dt);
  for (int k = 1; k <= steps; ++k) {
    const Eigen::AngleAxisd R(k * w * dt, axis);
    for (int i = 0; i < 2; ++i) {
      const Vec3 x = centre + R * (x0[i] - centre);
      s.particles.s[i] = s.cell.to_fractional(x);
      s.particles.u[i] = (w * axis).cross(x - centre);
      s.particles.omega[i] = w * axis;
    }
    stepper.compute_forces(s, dt);
  }
  for (int i = 0; i < 2; ++i) s.particles.omega[i].setZero(), s.particles.u[i].setZero();
  const Vec3 v_more = Eigen::AngleAxisd(0.5 * M_PI, axis) * v_load;
  const double T_before = s.neighbors.state[c].tangential_force.norm();
  for (int k = 0; k < 100; ++k) {
    s.particles.u[1] = v_more;
    s.particles.s[1] += dt * s.cell.h_inverse() * v_more;
    stepper.compute_forces(s, dt);
  }
  EXPECT_EQ(s.neighbors.state[c].mode, 0) << "continued loading was taken for a reversal";
  EXPECT_GT(s.neighbors.state[c].tangential_force.norm(), T_before);
}

}  // namespace
}  // namespace qs::test

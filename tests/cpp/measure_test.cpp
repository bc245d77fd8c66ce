// Measurements on a hand-built contact set: the stress of Gong (2015) eq. 1,
// principal values, p and q, the strain measures, and the contact statistics
// Z, Z_mech, f and RF (eq. 2), all computed by hand in the test.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/measure/stress.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// Particles 0, 1, 2 touch each other (a triangle), 3 touches only 2, and
// 4, 5 touch nothing: C = 4, N0 = 2, N1 = 1. Radii differ so the branch
// length R1 + R2 matters.
struct HandSet {
  Material mat = glass(0.5, 0.05, 5e12);
  double r = 0.15e-3;
  std::vector<double> radii{r, 1.1 * r, 0.9 * r, 1.0 * r, 0.95 * r, 1.05 * r};
  System s;
  Stepper stepper;
  std::vector<std::pair<int, int>> pairs{{0, 1}, {0, 2}, {1, 2}, {2, 3}};
  std::vector<double> overlaps{2e-3 * r, 1e-3 * r, 3e-3 * r, 1.5e-3 * r};

  HandSet() {
    const double side = 30 * r;
    const Vec3 c(0.4 * side, 0.45 * side, 0.5 * side);
    auto dist = [&](int i, int j, double ov) { return radii[i] + radii[j] - ov; };
    const double d01 = dist(0, 1, overlaps[0]), d02 = dist(0, 2, overlaps[1]), d12 = dist(1, 2, overlaps[2]);
    // Triangle in a tilted plane: 0 at c, 1 along e1, 2 from the law of cosines.
    const Eigen::AngleAxisd tilt(0.4, Vec3(1, 2, 3).normalized());
    const Vec3 e1 = tilt * Vec3(1, 0, 0), e2 = tilt * Vec3(0, 1, 0);
    const double cx = (d02 * d02 + d01 * d01 - d12 * d12) / (2 * d01);
    const double cy = std::sqrt(d02 * d02 - cx * cx);
    std::vector<Vec3> x(6);
    x[0] = c;
    x[1] = c + d01 * e1;
    x[2] = c + cx * e1 + cy * e2;
    const Vec3 away = (x[2] - 0.5 * (x[0] + x[1])).normalized();
    x[3] = x[2] + dist(2, 3, overlaps[3]) * (0.8 * away + 0.6 * (tilt * Vec3(0, 0, 1))).normalized();
    x[4] = c + Vec3(0.3, 0.0, 0.0) * side;
    x[5] = c + Vec3(0.0, 0.35, 0.2) * side;
    s = make_system(mat, with_law("mindlin_noslip"), radii, x, side * Mat3::Identity(),
                    0.1 * rayleigh(mat, 0.9 * r), 0.2 * r);
    stepper.initialize(s);
  }
};

TEST(Measure, HandBuiltSetHasTheIntendedContactsOnly) {
  HandSet hs;
  const System& s = hs.s;
  int touching = 0;
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = i + 1; j < 6; ++j) {
      const double gap = branch(s, i, j).norm() - hs.radii[i] - hs.radii[j];
      bool intended = false;
      for (std::size_t c = 0; c < hs.pairs.size(); ++c)
        if (hs.pairs[c] == std::make_pair(int(i), int(j))) {
          intended = true;
          EXPECT_NEAR(-gap, hs.overlaps[c], 1e-9 * hs.r);
        }
      if (!intended) {
        EXPECT_GT(gap, 0.0) << i << "-" << j;
      }
      touching += gap < 0.0;
    }
  EXPECT_EQ(touching, 4);
}

TEST(Measure, StressEqualsEquationOneIncludingTangentialParts) {
  HandSet hs;
  System& s = hs.s;
  const double mu = hs.mat.friction;
  // Tangential forces set by hand (force on `first`), one of them beyond
  // Coulomb so the law caps it at mu N and flags it sliding.
  const double t_ratio[4] = {0.3, 1.5, 0.0, 0.7};
  std::vector<Vec3> T_first(4);
  std::vector<double> N(4);
  Mat3 expected = Mat3::Zero();
  for (std::size_t k = 0; k < 4; ++k) {
    const auto [i, j] = hs.pairs[k];
    const long c = find_pair(s, i, j);
    ASSERT_GE(c, 0);
    const Vec3 d = branch(s, i, j);
    const Vec3 n = d.normalized();  // from first to second
    const double ov = hs.radii[i] + hs.radii[j] - d.norm();
    const double r_eff = hs.radii[i] * hs.radii[j] / (hs.radii[i] + hs.radii[j]);
    N[k] = hertz_force(hs.mat, r_eff, ov);
    Vec3 t = n.cross(Vec3(0.3 * k + 0.1, 1.0, -0.5)).normalized();
    const double T = std::min(t_ratio[k], 1.0) * mu * N[k];
    s.neighbors.state[c].tangential_force = t_ratio[k] * mu * N[k] * t;
    T_first[k] = T * t;
    // Eq. 1: sigma_ij = (1/V) sum (R1+R2)(N n_i n_j + T n_i t_j), where
    // N n + T t is the force on particle 2 (= minus the force on particle 1).
    const Vec3 f_on_second = N[k] * n - T_first[k];
    expected += (hs.radii[i] + hs.radii[j]) * n * f_on_second.transpose();
  }
  expected /= s.cell.volume();
  hs.stepper.compute_forces(s, 0.0);
  const Mat3 sigma = contact_stress(s);
  EXPECT_LT((sigma - expected).norm(), 1e-12 * expected.norm()) << sigma << "\nexpected\n" << expected;
  EXPECT_GT(expected.trace(), 0.0);  // compression positive
  EXPECT_GT((expected - expected.transpose()).norm(), 1e-3 * expected.norm()) << "tangential part absent";
  // The capped contact.
  const long c_slide = find_pair(s, 0, 2);
  EXPECT_TRUE(s.neighbors.state[c_slide].sliding);
  EXPECT_NEAR(s.neighbors.state[c_slide].tangential_force.norm(), mu * N[1], 1e-12 * mu * N[1]);

  // Contact statistics: C = 4, sliding 1, N_p = 6, N0 = 2, N1 = 1.
  const Coordination co = coordination(s);
  EXPECT_EQ(co.contacts, 4u);
  EXPECT_EQ(co.sliding, 1u);
  EXPECT_DOUBLE_EQ(co.Z, 2.0 * 4 / 6);
  EXPECT_DOUBLE_EQ(co.Z_mech, (2.0 * 4 - 1) / (6 - 2 - 1));
  EXPECT_DOUBLE_EQ(co.f_sliding, 0.25);
  EXPECT_DOUBLE_EQ(co.RF, (8.0 / 6.0) * (3 - 2 * 0.25) / 12);
  EXPECT_DOUBLE_EQ(co.RF_mech, (7.0 / 3.0) * (3 - 2 * 0.25) / 12);
  EXPECT_DOUBLE_EQ(redundancy_factor(6.0, 0.0), 1.5);

  // Porosity: overlaps ignored.
  double vs = 0.0;
  for (double r : hs.radii) vs += 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(porosity(s), 1.0 - vs / s.cell.volume(), 1e-15);
}

TEST(Measure, NonTouchingListEntriesDoNotCount) {
  HandSet hs;
  System& s = hs.s;
  // Separate 2-3 (still in the list through the skin): C drops to 3 and 3
  // becomes a rattler.
  const Vec3 d23 = branch(s, 2, 3).normalized();
  s.particles.s[3] += s.cell.h_inverse() * (2e-3 * hs.r * d23);
  hs.stepper.compute_forces(s, 0.0);
  ASSERT_GE(find_pair(s, 2, 3), 0);
  const Coordination co = coordination(s);
  EXPECT_EQ(co.contacts, 3u);
  EXPECT_DOUBLE_EQ(co.Z, 1.0);
  EXPECT_DOUBLE_EQ(co.Z_mech, 6.0 / 3.0);  // particles 0, 1, 2 with 2 contacts each
}

TEST(Measure, PrincipalValuesMeanAndDeviatoricStress) {
  const Eigen::AngleAxisd R(0.7, Vec3(0.3, -0.5, 0.8).normalized());
  const Mat3 D = Vec3(1.0e5, 3.0e5, 2.0e5).asDiagonal();
  Mat3 skew;
  skew << 0, 1, 2, -1, 0, 3, -2, -3, 0;
  const Mat3 sigma = R.toRotationMatrix() * D * R.toRotationMatrix().transpose() + 1e4 * skew;
  const Vec3 p = principal_values(sigma);  // of the symmetric part, descending
  EXPECT_NEAR(p[0], 3.0e5, 1e-9);
  EXPECT_NEAR(p[1], 2.0e5, 1e-9);
  EXPECT_NEAR(p[2], 1.0e5, 1e-9);
  EXPECT_NEAR(mean_stress(p), 2.0e5, 1e-9);
  // q = sqrt(((s1-s2)^2 + (s1-s3)^2 + (s2-s3)^2)/2) = sqrt((1 + 4 + 1)/2) 1e5
  EXPECT_NEAR(deviatoric_stress(p), std::sqrt(3.0) * 1e5, 1e-9);
  // Triaxial compression: q = s1 - s3.
  EXPECT_NEAR(deviatoric_stress(Vec3(5, 2, 2)), 3.0, 1e-15);
}

TEST(Measure, LogarithmicStrainsCompressionPositive) {
  const Mat3 h0 = Vec3(1.0, 2.0, 3.0).asDiagonal();
  const Mat3 h = Vec3(0.9, 2.0 * std::exp(0.05), 3.0 * std::exp(0.05)).asDiagonal();
  const Vec3 e = log_strain(h, h0);
  EXPECT_NEAR(e[0], -std::log(0.9), 1e-15);
  EXPECT_NEAR(e[1], -0.05, 1e-15);
  EXPECT_NEAR(e[2], -0.05, 1e-15);
  // UTC-like (e, -e/2, -e/2): eps_dev = sqrt((1.5^2 + 1.5^2)/3) e = sqrt(1.5) e.
  EXPECT_NEAR(deviatoric_strain(Vec3(0.1, -0.05, -0.05)), std::sqrt(1.5) * 0.1, 1e-15);
  // UPS-like (e, 0, -e): sqrt((1 + 4 + 1)/3) e = sqrt(2) e.
  EXPECT_NEAR(deviatoric_strain(Vec3(0.1, 0.0, -0.1)), std::sqrt(2.0) * 0.1, 1e-15);
  EXPECT_NEAR(volumetric_strain(Vec3(0.1, -0.05, -0.05)), 0.0, 1e-16);
}

}  // namespace
}  // namespace qs::test

// The periodic cell: affine motion under a velocity gradient, constant
// volume of the undrained paths, contacts across the periodic boundary, and
// validation of h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "quicksand/control/strain_rate.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// Far-apart, non-touching spheres in a box (no contacts at all).
System sparse_spheres(const Mat3& h) {
  const Material mat = glass(0.5, 0.05, 5e12);
  const double r = 0.15e-3;
  std::vector<Vec3> x = {Vec3(0.1, 0.2, 0.3), Vec3(0.6, 0.7, 0.15), Vec3(0.35, 0.85, 0.65), Vec3(0.8, 0.4, 0.9)};
  for (auto& v : x) v = h * v;
  return make_system(mat, with_law("mindlin_deresiewicz"), {r, r, 1.1 * r, 0.9 * r}, x, h,
                     0.2 * rayleigh(mat, 0.9 * r), 0.1 * 2 * r);
}

TEST(Cell, PureVelocityGradientLeavesFractionalCoordinatesBitFixed) {
  const double side = 20 * 0.3e-3;
  const Mat3 h0 = side * Mat3::Identity();
  for (int variant = 0; variant < 2; ++variant) {
    System s = sparse_spheres(h0);
    Stepper stepper;
    stepper.initialize(s);
    const std::vector<Vec3> s0 = s.particles.s;
    // Rates scaled so the 20000 steps reach strains of ~0.05.
    const double scale = 0.05 / (20000 * s.dt);
    std::unique_ptr<Control> control;
    if (variant == 0) {
      control = std::make_unique<StrainRateControl>(Vec3(1.0, -0.5, -0.5) * scale, h0, 0);  // UTC
    } else {
      Mat3 L;  // general gradient: stretch, shear and spin
      L << 0.3, 0.2, -0.1, 0.05, -0.1, 0.15, 0.1, -0.2, -0.2;
      control = std::make_unique<ConstantGradient>(L * scale);
    }
    for (int k = 0; k < 20000; ++k) stepper.advance(s, *control);
    EXPECT_GT((s.cell.h() - h0).norm(), 1e-3 * h0.norm()) << "the cell did not deform";
    for (std::size_t i = 0; i < s0.size(); ++i) {
      EXPECT_EQ(std::memcmp(s.particles.s[i].data(), s0[i].data(), sizeof(double) * 3), 0)
          << "particle " << i << " moved in fractional coordinates (variant " << variant << ")";
      EXPECT_EQ(s.particles.u[i].norm(), 0.0);
    }
    EXPECT_EQ(s.neighbors.size() == 0 || s.pair_results().overlap[0] == 0.0, true);
  }
}

TEST(Cell, UndrainedPathsKeepVolumeToRoundOff) {
  const double side = 20 * 0.3e-3;
  Mat3 h0 = side * Mat3::Identity();
  for (const Vec3& rates : {Vec3(1e-4, -5e-5, -5e-5), Vec3(1e-4, 0.0, -1e-4)}) {
    System s = sparse_spheres(h0);
    Stepper stepper;
    stepper.initialize(s);
    // Speed up time so the 1e5 steps reach a strain of ~0.3 (the paper's end).
    const Vec3 fast = rates * (0.3 / (1e-4 * 1e5 * s.dt));
    StrainRateControl control(fast, h0, 0);
    const double v0 = s.cell.volume();
    double worst = 0.0;
    for (int k = 0; k < 100000; ++k) {
      stepper.advance(s, control);
      worst = std::max(worst, std::abs(s.cell.volume() / v0 - 1.0));
    }
    const Vec3 L = s.cell.h().diagonal().cwiseQuotient(h0.diagonal());
    std::printf("  rates (%g, %g, %g): eps_1 = %.4f, max |V/V0 - 1| = %.2e\n", rates[0], rates[1], rates[2],
                -std::log(L[0]), worst);
    EXPECT_NEAR(-std::log(L[0]), 0.3, 1e-9);  // compression positive along axis 1
    EXPECT_LT(worst, 1e-12);
  }
}

TEST(Cell, RejectsSingularOrInvalidH) {
  Mat3 singular;
  singular << 1, 2, 3, 2, 4, 6, 0, 0, 1;
  EXPECT_THROW(Cell{singular}, Error);
  EXPECT_THROW(Cell{Mat3::Zero()}, Error);
  Mat3 left = Mat3::Identity();
  left(2, 2) = -1.0;
  EXPECT_THROW(Cell{left}, Error);
  Mat3 nan = Mat3::Identity();
  nan(0, 1) = std::nan("");
  EXPECT_THROW(Cell{nan}, Error);
  Cell c(Mat3::Identity());
  EXPECT_THROW(c.set_h(singular), Error);
  EXPECT_EQ(c.h(), Mat3::Identity());  // unchanged after a rejected update
  EXPECT_NO_THROW(Cell{2.0 * Mat3::Identity()});
}

TEST(Cell, MatrixExponentialOfAShearAndOfARotation) {
  // exp of a nilpotent shear is I + A exactly; exp of a skew matrix is a rotation.
  Mat3 A = Mat3::Zero();
  A(0, 1) = 0.37;
  EXPECT_LT((Cell::matrix_exponential(A) - (Mat3::Identity() + A)).norm(), 1e-15);
  Mat3 W = Mat3::Zero();
  W(0, 1) = -0.8;
  W(1, 0) = 0.8;
  Mat3 R = Mat3::Identity();
  R(0, 0) = R(1, 1) = std::cos(0.8);
  R(0, 1) = -std::sin(0.8);
  R(1, 0) = std::sin(0.8);
  EXPECT_LT((Cell::matrix_exponential(W) - R).norm(), 1e-14);
  const Mat3 D = Vec3(0.1, -0.3, 0.2).asDiagonal();
  EXPECT_NEAR(Cell::matrix_exponential(D).determinant(), 1.0, 1e-15);
}

// Two identical oblique collisions, one in the middle of the cell and one
// straddling the periodic boundary along x (s = 0.9, 0.1), both under the
// same deforming velocity gradient: the pair forces must agree. The
// straddling pair's relative field velocity is L d only if the image shift
// is accounted for (L h (s_j - s_i) alone would be ~0.8 L_xx side).
TEST(Cell, ContactAcrossPeriodicBoundaryEqualsContactInside) {
  const Material mat = glass(0.5, 0.05, 5e12);
  const double r = 0.15e-3;
  const double side = 20 * r;
  for (int law = 0; law < 2; ++law) {
    const Mat3 h0 = side * Mat3::Identity();
    const double dt = 0.02 * rayleigh(mat, r);
    const double v = 1e-7;  // m/s, relative approach: a contact of ~400 steps
    const double gap = 20 * v * dt;
    const double half = 0.5 * (2 * r + gap) / side;  // fractional half distance
    // Pair A (0,1) in the middle of the cell at y = 0.25; pair B (2,3) across x = 0|1 at y = 0.75.
    std::vector<Vec3> sfrac = {Vec3(0.5 - half, 0.25, 0.5), Vec3(0.5 + half, 0.25, 0.5),
                               Vec3(1.0 - half, 0.75, 0.5), Vec3(half, 0.75, 0.5)};
    std::vector<Vec3> x;
    for (auto& v : sfrac) x.push_back(h0 * v);
    System s = make_system(mat, law ? with_law("mindlin_noslip") : with_law("mindlin_deresiewicz"),
                           {r, r, r, r}, x, h0, dt, 0.2 * r);
    Stepper stepper;
    for (int p : {0, 2}) {
      s.particles.u[p] = Vec3(0.5 * v, 0.3 * v, -0.1 * v);
      s.particles.u[p + 1] = Vec3(-0.5 * v, -0.3 * v, 0.1 * v);
      s.particles.omega[p] = Vec3(0.1, -0.2, 0.3) * v / r;
    }
    stepper.initialize(s);
    Mat3 L;
    L << -0.5, 0.3, 0.0, 0.2, 0.25, -0.1, 0.0, 0.1, 0.25;
    L *= 1e-2 / (4000 * dt);  // a strain of ~1e-2 over the run; |L d| ~ v
    ConstantGradient control(L);
    double worst = 0.0, fmax = 0.0;
    int touching = 0;
    for (int k = 0; k < 4000; ++k) {
      stepper.advance(s, control);
      const long a = find_pair(s, 0, 1), b = find_pair(s, 2, 3);
      ASSERT_GE(a, 0);
      ASSERT_GE(b, 0);
      const Vec3 fa = s.pair_results().force[a], fb = s.pair_results().force[b];
      fmax = std::max(fmax, fa.norm());
      worst = std::max(worst, (fa - fb).norm());
      touching += s.pair_results().overlap[a] > 0.0;
      EXPECT_EQ(s.pair_results().overlap[a] > 0.0, s.pair_results().overlap[b] > 0.0) << "step " << k;
    }
    std::printf("  law %d: %d touching steps, max |F_A - F_B| / max |F| = %.2e\n", law, touching, worst / fmax);
    EXPECT_GT(touching, 200);
    EXPECT_GT(fmax, 0.0);
    EXPECT_LT(worst, 1e-9 * fmax);
    // And the whole motion agrees: same relative displacement of both pairs.
    const Vec3 dA = branch(s, 0, 1), dB = branch(s, 2, 3);
    EXPECT_LT((dA - dB).norm(), 1e-9 * dA.norm());
  }
}

}  // namespace
}  // namespace qs::test

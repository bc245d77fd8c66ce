// The tangential laws run as SIMD loops over a block of contacts, every
// branch a select. Each contact must still get exactly the bits of the law
// written one contact at a time with Eigen (the engine's formulation before
// the block form, kept here as the reference): random 3D histories of 64
// contacts through every branch (loading, unloading, reloading, rejoining
// the virgin curve, sliding, the no-slip cone, unloaded contacts, contacts
// that have not moved yet), compared field by field after every step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "quicksand/contact/tangential/mindlin_deresiewicz.hpp"
#include "quicksand/contact/tangential/mindlin_noslip.hpp"

namespace qs::test {
namespace {

// What the histories went through (each must occur, or the test proves little).
struct Coverage {
  long unloading = 0, reloading = 0, rejoined = 0, sliding = 0, in_cone = 0, unloaded = 0, unmoved = 0, partial = 0;
};

double reference_cube_root(double x) {
  if (x < 1e-30) return std::cbrt(x);
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = bits / 3 + 0x2A9F7893782DA1CEULL;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 4; ++k) y -= (y * y * y - x) / (3.0 * y * y);
  return y;
}

void reference_mindlin_deresiewicz(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                                   double friction, Coverage& seen) {
  enum : std::int8_t { kLoading = 0, kUnloading = 1, kReloading = 2 };
  const double dN = normal_force - c.normal_force_prev;
  c.normal_force_prev = normal_force;
  const double mu_n = friction * normal_force;
  const double mu_dn = friction * dN;
  c.t_star = std::clamp(c.t_star, -mu_n, mu_n);
  c.t_2star = std::clamp(c.t_2star, -mu_n, mu_n);
  if (c.axis.isZero()) {
    const double d = dtan.norm();
    if (d == 0.0) {
      ++seen.unmoved;
      return;
    }
    c.axis = dtan / d;
  }
  const Vec3& e = c.axis;
  const double t_axis = c.tangential_force.dot(e);
  const Vec3 t_perp = c.tangential_force - t_axis * e;
  const double d_axis = dtan.dot(e);
  const Vec3 d_perp = dtan - d_axis * e;
  if (c.mode == kLoading && d_axis < 0.0) {
    c.mode = kUnloading;
    c.t_star = t_axis;
  } else if (c.mode == kUnloading && d_axis > 0.0) {
    c.mode = kReloading;
    c.t_2star = t_axis;
  } else if (c.mode == kReloading && d_axis < 0.0) {
    c.mode = kUnloading;
    c.t_star = t_axis;
  }
  seen.unloading += c.mode == kUnloading;
  seen.reloading += c.mode == kReloading;
  double theta = 1.0;
  if (!(std::abs(shear_stiffness * d_axis) < std::abs(mu_dn))) {
    double theta3 = 0.0;
    if (mu_n > 0.0) {
      switch (c.mode) {
        case kLoading: theta3 = 1.0 - (t_axis + mu_dn) / mu_n; break;
        case kUnloading: theta3 = 1.0 - (c.t_star - t_axis + 2.0 * mu_dn) / (2.0 * mu_n); break;
        default: theta3 = 1.0 - (t_axis - c.t_2star + 2.0 * mu_dn) / (2.0 * mu_n); break;
      }
    } else {
      ++seen.unloaded;
    }
    seen.partial += theta3 > 0.0 && theta3 < 1.0;
    theta = theta3 >= 1.0 ? 1.0 : (theta3 <= 0.0 ? 0.0 : reference_cube_root(theta3));
  } else {
    ++seen.in_cone;
  }
  const double sign = (c.mode == kUnloading) ? -1.0 : 1.0;
  const double k = shear_stiffness * theta;
  const double t_axis_new = t_axis + k * d_axis + sign * mu_dn * (1.0 - theta);
  c.tangential_force = t_axis_new * e + t_perp + k * d_perp;
  const std::int8_t mode_before = c.mode;
  if (c.mode == kReloading && t_axis_new >= c.t_star) c.mode = kLoading;
  if (c.mode == kUnloading && t_axis_new <= -c.t_star) {
    c.mode = kLoading;
    c.axis = -c.axis;
  }
  seen.rejoined += c.mode != mode_before;
  const double t = c.tangential_force.norm();
  c.sliding = t >= mu_n;
  seen.sliding += c.sliding;
  if (c.sliding) {
    c.tangential_force *= (t > 0.0 ? mu_n / t : 0.0);
    c.mode = kLoading;
  }
  // (Before the block form this tested t > 0: at N = 0 a capped force made the axis 0/0.)
  const double t_final = c.tangential_force.norm();
  if (c.mode == kLoading && t_final > 0.0) c.axis = c.tangential_force / t_final;
}

void reference_mindlin_noslip(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                              double friction, Coverage& seen) {
  c.tangential_force += shear_stiffness * dtan;
  const double limit = friction * normal_force;
  const double t = c.tangential_force.norm();
  c.sliding = t >= limit;
  seen.sliding += c.sliding;
  if (c.sliding) c.tangential_force *= (t > 0.0 ? limit / t : 0.0);
  c.normal_force_prev = normal_force;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field of the two states, bit for bit; names the first that differs.
::testing::AssertionResult same_state(const ContactState& a, const ContactState& b) {
  const double fa[] = {a.tangential_force[0], a.tangential_force[1], a.tangential_force[2], a.axis[0], a.axis[1],
                       a.axis[2], a.t_star, a.t_2star, a.normal_force_prev};
  const double fb[] = {b.tangential_force[0], b.tangential_force[1], b.tangential_force[2], b.axis[0], b.axis[1],
                       b.axis[2], b.t_star, b.t_2star, b.normal_force_prev};
  const char* names[] = {"T_x", "T_y", "T_z", "axis_x", "axis_y", "axis_z", "t_star", "t_2star", "N_prev"};
  for (int k = 0; k < 9; ++k)
    if (!same_bits(fa[k], fb[k]))
      return ::testing::AssertionFailure() << names[k] << ": " << fa[k] << " vs " << fb[k];
  if (a.mode != b.mode) return ::testing::AssertionFailure() << "mode " << int(a.mode) << " vs " << int(b.mode);
  if (a.sliding != b.sliding) return ::testing::AssertionFailure() << "sliding differs";
  return ::testing::AssertionSuccess();
}

// Drives `lanes` contacts through random histories, the block law on all of
// them at once against the reference one by one.
template <class Law, class Reference>
Coverage compare_histories(std::size_t lanes, Reference reference, unsigned seed) {
  const double kt = 2.6e5, n0 = 0.34, mu = 0.5;  // the paper's contacts: 8 G* a, N at 1 um overlap
  const double d_s = 3.0 * mu * n0 / (2.0 * kt);  // slip distance of the virgin curve
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ContactState> block_state(lanes), reference_state(lanes);
  std::vector<double> normal(lanes, n0);
  std::vector<Vec3> direction(lanes, Vec3::UnitX());
  Coverage seen;
  HistoryBlock b;
  for (int step = 0; step < 3000; ++step) {
    for (std::size_t q = 0; q < lanes; ++q) {
      if (uni(rng) < 0.004) {  // a new contact
        block_state[q].reset();
        reference_state[q].reset();
        normal[q] = n0 * (0.2 + uni(rng));
      }
      const double r = uni(rng);
      if (r < 0.01) normal[q] = 0.0;                                           // unloaded
      else if (r < 0.03) normal[q] = n0 * (0.05 + uni(rng));                   // a jump
      else normal[q] = std::max(1e-3 * n0, normal[q] * std::exp(0.03 * gauss(rng)) + 1e-3 * n0 * (normal[q] == 0.0));
      if (uni(rng) < 0.04) direction[q] = -direction[q];                       // reversal
      if (uni(rng) < 0.01) direction[q] = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      const Vec3 wobble = 0.3 * Vec3(gauss(rng), gauss(rng), gauss(rng));
      Vec3 dtan = (0.03 * d_s * uni(rng)) * (direction[q] + wobble);
      if (uni(rng) < 0.05) dtan = 1e-4 * d_s * direction[q];                   // small: inside the cone
      if (uni(rng) < 0.03) dtan.setZero();                                     // no motion
      b.load(q, block_state[q]);
      b.set_input(q, dtan, normal[q], kt);
      reference(reference_state[q], dtan, normal[q], kt, mu, seen);
    }
    Law::update(b, lanes, mu);
    for (std::size_t q = 0; q < lanes; ++q) {
      b.store(q, block_state[q]);
      const auto same = same_state(block_state[q], reference_state[q]);
      if (!same) {
        ADD_FAILURE() << "step " << step << ", contact " << q << ": " << same.message();
        return seen;
      }
    }
  }
  return seen;
}

TEST(TangentialBlock, MindlinDeresiewiczHasTheBitsOfTheOneContactLaw) {
  for (std::size_t lanes : {kPairBlock, std::size_t{37}, std::size_t{1}}) {
    const Coverage seen = compare_histories<MindlinDeresiewicz>(lanes, reference_mindlin_deresiewicz, 5 + lanes);
    if (lanes != kPairBlock) continue;
    EXPECT_GT(seen.unloading, 1000);
    EXPECT_GT(seen.reloading, 1000);
    EXPECT_GT(seen.rejoined, 100);
    EXPECT_GT(seen.sliding, 1000);
    EXPECT_GT(seen.in_cone, 100);
    EXPECT_GT(seen.unloaded, 100);
    EXPECT_GT(seen.unmoved, 10);
    EXPECT_GT(seen.partial, 10000);
  }
}

TEST(TangentialBlock, NoSlipHasTheBitsOfTheOneContactLaw) {
  for (std::size_t lanes : {kPairBlock, std::size_t{37}, std::size_t{1}}) {
    const Coverage seen = compare_histories<MindlinNoSlip>(lanes, reference_mindlin_noslip, 9 + lanes);
    if (lanes == kPairBlock) {
      EXPECT_GT(seen.sliding, 1000);
    }
  }
}

// The bit guess's 64-bit division by 3, done in 32-bit halves, is the
// integer division: the same root as with `bits / 3` everywhere in range.
TEST(TangentialBlock, CubeRootInHalvesEqualsTheIntegerDivision) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(-60.0, 0.0);
  for (int k = 0; k < 1000000; ++k) {
    const double x = std::min(std::exp2(exponent(rng)), 0.9999999999999999);
    ASSERT_TRUE(same_bits(cube_root_newton(x), reference_cube_root(x))) << "x = " << x;
  }
}

}  // namespace
}  // namespace qs::test

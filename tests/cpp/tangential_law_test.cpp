// The tangential laws driven directly with prescribed tangential
// displacement increments, against the closed-form Mindlin-Deresiewicz
// curves under constant normal force (Mindlin & Deresiewicz 1953; Johnson,
// Contact Mechanics 1985, sec. 7.2-7.3; Thornton & Yin 1991):
//   loading   T = mu N [1 - (1 - d/d_s)^(3/2)],              d_s = 3 mu N / (16 G* a)
//   unloading T = T*  - 2 mu N [1 - (1 - (d* - d)/(2 d_s))^(3/2)]
//   reloading T = T** + 2 mu N [1 - (1 - (d - d**)/(2 d_s))^(3/2)]
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "quicksand/contact/tangential/mindlin_deresiewicz.hpp"
#include "quicksand/contact/tangential/mindlin_noslip.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// A realistic contact of the paper's spheres: R* = 75 um, overlap 1 um.
struct ContactSetup {
  Material mat = glass(0.5);
  double r_eff = 75e-6;
  double overlap = 1e-6;
  double a = std::sqrt(r_eff * overlap);
  double N = 4.0 / 3.0 * e_star(mat) * a * overlap;
  double kt = 8.0 * g_star(mat) * a;
  double mu = mat.friction;
  double d_s = 3.0 * mu * N / (16.0 * g_star(mat) * a);
};

const Vec3 ex(1, 0, 0);

double virgin(const ContactSetup& k, double d) {  // loading from zero
  const double x = std::min(std::abs(d) / k.d_s, 1.0);
  return std::copysign(k.mu * k.N * (1.0 - std::pow(1.0 - x, 1.5)), d);
}
// Change since a turning point after a displacement `delta` back (>= 0).
double branch_change(const ContactSetup& k, double delta) {
  const double x = std::min(delta / (2.0 * k.d_s), 1.0);
  return 2.0 * k.mu * k.N * (1.0 - std::pow(1.0 - x, 1.5));
}

// Moves along x from the current displacement d to `target` in steps of h,
// checking each point against `expected(d)` (relative to `scale(d)`).
template <class Expected, class Scale>
double drive_to(ContactState& c, const ContactSetup& k, double& d, double target, double h,
                Expected expected, Scale scale, const char* what) {
  const double step = target > d ? h : -h;
  double worst = 0.0;
  const long n = std::lround(std::abs(target - d) / h);
  for (long i = 0; i < n; ++i) {
    MindlinDeresiewicz::update(c, step * ex, k.N, k.kt, k.mu);
    d += step;
    const double T = c.tangential_force.dot(ex);
    EXPECT_LE(c.tangential_force.norm(), k.mu * k.N * (1.0 + 1e-12));
    EXPECT_NEAR(c.tangential_force.y(), 0.0, 1e-15 * k.mu * k.N);
    const double err = std::abs(T - expected(d)) / scale(d);
    worst = std::max(worst, err);
  }
  std::printf("  %-34s worst relative error %.2e\n", what, worst);
  return worst;
}

ContactState fresh(const ContactSetup& k) {
  ContactState c;
  // First call at constant N: registers N (dN = 0 afterwards), no motion.
  MindlinDeresiewicz::update(c, Vec3::Zero(), k.N, k.kt, k.mu);
  EXPECT_EQ(c.tangential_force.norm(), 0.0);
  return c;
}

TEST(MindlinDeresiewicz, VirginLoadingCurveAndSlidingAtDs) {
  const ContactSetup k;
  ContactState c = fresh(k);
  const double h = k.d_s / 20000.0;
  double d = 0.0;
  // Relative error of T itself along the whole curve.
  const double worst = drive_to(
      c, k, d, 0.999 * k.d_s, h, [&](double x) { return virgin(k, x); },
      [&](double x) { return std::abs(virgin(k, x)); }, "loading 0 -> 0.999 d_s");
  EXPECT_LT(worst, 0.01);
  EXPECT_FALSE(c.sliding);
  EXPECT_GT(c.tangential_force.x(), 0.99 * k.mu * k.N);
  // Initial stiffness is the elastic 8 G* a (theta = 1 at T = 0).
  {
    ContactState c0 = fresh(k);
    MindlinDeresiewicz::update(c0, 1e-6 * k.d_s * ex, k.N, k.kt, k.mu);
    EXPECT_NEAR(c0.tangential_force.x() / (1e-6 * k.d_s), 8.0 * g_star(k.mat) * k.a, 1e-9 * k.kt);
  }
  // Gross sliding at mu N from d_s on (within 1% of d_s).
  double d_slide = -1.0;
  for (int i = 0; i < 10000; ++i) {
    MindlinDeresiewicz::update(c, h * ex, k.N, k.kt, k.mu);
    d += h;
    if (c.sliding && d_slide < 0) d_slide = d;
  }
  EXPECT_NEAR(d_slide / k.d_s, 1.0, 0.01);
  EXPECT_TRUE(c.sliding);
  EXPECT_NEAR(c.tangential_force.x(), k.mu * k.N, 1e-12 * k.mu * k.N);
}

TEST(MindlinDeresiewicz, UnloadReloadLoopFollowsMasingAndCloses) {
  const ContactSetup k;
  ContactState c = fresh(k);
  const double h = k.d_s / 20000.0;
  double d = 0.0;
  const double d_star = 0.6 * k.d_s;
  drive_to(
      c, k, d, d_star, h, [&](double x) { return virgin(k, x); }, [&](double x) { return std::abs(virgin(k, x)); },
      "loading to 0.6 d_s");
  const double T_star = c.tangential_force.x();
  EXPECT_NEAR(T_star / virgin(k, d_star), 1.0, 0.01);

  // Unloading from T* down to -d*: the change since the reversal, relative.
  auto unload = [&](double x) { return T_star - branch_change(k, d_star - x); };
  auto unload_scale = [&](double x) { return std::max(branch_change(k, d_star - x), 1e-9 * k.mu * k.N); };
  EXPECT_LT(drive_to(c, k, d, -d_star, h, unload, unload_scale, "unloading T* -> -T*"), 0.01);
  EXPECT_EQ(c.mode == MindlinDeresiewicz::kLoading || c.mode == MindlinDeresiewicz::kUnloading, true);
  const double T_2star = c.tangential_force.x();
  const double d_2star = d;
  // Masing: unloading by 2 d* from T* ends at -T*.
  EXPECT_NEAR(T_2star / -T_star, 1.0, 0.01);

  // Reloading from T** back up to d*.
  auto reload = [&](double x) { return T_2star + branch_change(k, x - d_2star); };
  auto reload_scale = [&](double x) { return std::max(branch_change(k, x - d_2star), 1e-9 * k.mu * k.N); };
  EXPECT_LT(drive_to(c, k, d, d_star, h, reload, reload_scale, "reloading -T* -> T*"), 0.01);
  // The loop closes at (d*, T*).
  EXPECT_NEAR(c.tangential_force.x() / T_star, 1.0, 1e-3) << "hysteresis loop does not close";
  EXPECT_LE(c.tangential_force.norm(), k.mu * k.N);

  // Past d* the virgin curve continues (memory of the loop erased).
  EXPECT_LT(drive_to(
                c, k, d, 0.95 * k.d_s, h, [&](double x) { return virgin(k, x); },
                [&](double x) { return std::abs(virgin(k, x)); }, "loading on past d* to 0.95 d_s"),
            0.01);
}

TEST(MindlinDeresiewicz, ReversalMidUnloadingGivesInnerLoopBackToTstar) {
  const ContactSetup k;
  ContactState c = fresh(k);
  const double h = k.d_s / 20000.0;
  double d = 0.0;
  const double d_star = 0.5 * k.d_s;
  drive_to(
      c, k, d, d_star, h, [&](double x) { return virgin(k, x); }, [&](double x) { return std::abs(virgin(k, x)); },
      "loading to 0.5 d_s");
  const double T_star = c.tangential_force.x();
  // Partial unloading by 0.4 d_s (the force stays positive: no sign change).
  const double d_rev = d_star - 0.4 * k.d_s;
  auto unload = [&](double x) { return T_star - branch_change(k, d_star - x); };
  auto unload_scale = [&](double x) { return std::max(branch_change(k, d_star - x), 1e-9 * k.mu * k.N); };
  EXPECT_LT(drive_to(c, k, d, d_rev, h, unload, unload_scale, "partial unloading"), 0.01);
  const double T_2star = c.tangential_force.x();
  EXPECT_EQ(c.mode, MindlinDeresiewicz::kUnloading);
  // Reversal mid-unloading: reloading branch with 2 mu N, 2 d_s from T**.
  auto reload = [&](double x) { return T_2star + branch_change(k, x - d_rev); };
  auto reload_scale = [&](double x) { return std::max(branch_change(k, x - d_rev), 1e-9 * k.mu * k.N); };
  EXPECT_LT(drive_to(c, k, d, d_star, h, reload, reload_scale, "reloading inner loop"), 0.01);
  EXPECT_NEAR(c.tangential_force.x() / T_star, 1.0, 1e-3);
}

TEST(MindlinDeresiewicz, UnloadingFromFullSlidingToReverseSliding) {
  const ContactSetup k;
  ContactState c = fresh(k);
  const double h = k.d_s / 20000.0;
  double d = 0.0;
  for (int i = 0; i < 30000; ++i) {
    MindlinDeresiewicz::update(c, h * ex, k.N, k.kt, k.mu);
    d += h;
  }
  ASSERT_TRUE(c.sliding);
  const double d_star = d, T_star = c.tangential_force.x();
  EXPECT_NEAR(T_star, k.mu * k.N, 1e-12 * k.mu * k.N);
  auto unload = [&](double x) { return T_star - branch_change(k, d_star - x); };
  auto unload_scale = [&](double x) { return std::max(branch_change(k, d_star - x), 1e-9 * k.mu * k.N); };
  EXPECT_LT(drive_to(c, k, d, d_star - 1.999 * k.d_s, h, unload, unload_scale, "unloading from sliding"), 0.01);
  EXPECT_FALSE(c.sliding);
  // Reverse gross sliding at -mu N after 2 d_s of reversed motion.
  for (int i = 0; i < 2000; ++i) MindlinDeresiewicz::update(c, -h * ex, k.N, k.kt, k.mu);
  EXPECT_TRUE(c.sliding);
  EXPECT_NEAR(c.tangential_force.x(), -k.mu * k.N, 1e-12 * k.mu * k.N);
}

TEST(MindlinDeresiewicz, GrowingNormalForceWithTinySlipIsElastic) {
  // |8 G* a d(delta_t)| < mu dN: theta = 1, dT = 8 G* a d(delta_t) exactly.
  ContactSetup k;
  ContactState c;
  double N = k.N;
  MindlinDeresiewicz::update(c, Vec3::Zero(), N, k.kt, k.mu);
  const Vec3 dir = Vec3(1.0, 2.0, 0.0).normalized();
  for (int i = 0; i < 1000; ++i) {
    const double dN = 1e-4 * k.N;
    N += dN;
    // Hertz contact radius for this N: a = (3 N R* / (4 E*))^(1/3).
    const double a = std::cbrt(3.0 * N * k.r_eff / (4.0 * e_star(k.mat)));
    const double kt = 8.0 * g_star(k.mat) * a;
    const double dd = 0.5 * k.mu * dN / kt;  // |kt dd| = mu dN / 2
    const Vec3 before = c.tangential_force;
    MindlinDeresiewicz::update(c, dd * dir, N, kt, k.mu);
    const Vec3 dT = c.tangential_force - before;
    ASSERT_NEAR((dT - kt * dd * dir).norm(), 0.0, 1e-9 * kt * dd) << "step " << i;
    ASSERT_FALSE(c.sliding);
  }
}

// Mindlin & Deresiewicz (1953): with |T| << mu N and the tangential
// displacement held fixed, raising N produces no slip (the new annulus
// carries no traction: T unchanged), and lowering N can only release
// traction with the shrinking contact: no-slip with a uniform displacement
// gives T = 8 G* a delta_t, so |T| may fall at most to T0 a/a_max and must
// never grow. Checked on the loading branch and after a tiny reversal
// (unloading branch).
TEST(MindlinDeresiewicz, NormalLoadCycleWithoutTangentialMotionIsBounded) {
  const ContactSetup k;
  for (int reversed = 0; reversed < 2; ++reversed) {
    ContactState c = fresh(k);
    const double h = 1e-4 * k.d_s;
    MindlinDeresiewicz::update(c, 10.0 * h * ex, k.N, k.kt, k.mu);  // T ~ 1e-3 mu N
    if (reversed) MindlinDeresiewicz::update(c, -h * ex, k.N, k.kt, k.mu);
    const double T0 = c.tangential_force.x();
    double up_change = 0.0, low = T0, high = T0;
    for (int i = 1; i <= 1000; ++i) {  // N up by 50 %
      const double N = k.N * (1.0 + 0.5 * i / 1000.0);
      const double a = std::cbrt(3.0 * N * k.r_eff / (4.0 * e_star(k.mat)));
      MindlinDeresiewicz::update(c, Vec3::Zero(), N, 8.0 * g_star(k.mat) * a, k.mu);
      up_change = std::max(up_change, std::abs(c.tangential_force.x() - T0));
    }
    const double a_max = std::cbrt(3.0 * 1.5 * k.N * k.r_eff / (4.0 * e_star(k.mat)));
    for (int i = 999; i >= 0; --i) {  // and back down
      const double N = k.N * (1.0 + 0.5 * i / 1000.0);
      const double a = std::cbrt(3.0 * N * k.r_eff / (4.0 * e_star(k.mat)));
      MindlinDeresiewicz::update(c, Vec3::Zero(), N, 8.0 * g_star(k.mat) * a, k.mu);
      low = std::min(low, c.tangential_force.x());
      high = std::max(high, c.tangential_force.x());
    }
    const double a_min = k.a;
    std::printf("  %s: T0 = %.3e mu N; N up: max |T - T0| = %.2e T0; N down: T in [%.4f, %.4f] T0 (allowed [%.4f, 1])\n",
                reversed ? "after a reversal" : "loading branch", T0 / (k.mu * k.N), up_change / T0, low / T0,
                high / T0, a_min / a_max);
    EXPECT_LT(up_change, 1e-9 * T0) << "raising N alone moved T";
    EXPECT_LE(high, T0 * (1.0 + 1e-9)) << "lowering N alone made |T| grow";
    EXPECT_GE(low, T0 * (a_min / a_max) * (1.0 - 1e-9)) << "lowering N released more than the contact-area loss";
  }
}

TEST(TangentialLaws, CoulombBoundHoldsForRandomHistories) {
  const ContactSetup k;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int law = 0; law < 2; ++law) {
    ContactState c;
    double N = k.N;
    for (int i = 0; i < 100000; ++i) {
      N = std::max(1e-3 * k.N, N * (1.0 + 0.01 * g(rng)));
      const double a = std::cbrt(3.0 * N * k.r_eff / (4.0 * e_star(k.mat)));
      const double kt = 8.0 * g_star(k.mat) * a;
      const Vec3 dtan = 0.02 * k.d_s * Vec3(g(rng), g(rng), 0.0);
      if (law == 0)
        MindlinDeresiewicz::update(c, dtan, N, kt, k.mu);
      else
        MindlinNoSlip::update(c, dtan, N, kt, k.mu);
      ASSERT_LE(c.tangential_force.norm(), k.mu * N * (1.0 + 1e-12)) << "law " << law << " step " << i;
      ASSERT_TRUE(c.tangential_force.allFinite());
      ASSERT_EQ(c.tangential_force.z(), 0.0);
    }
  }
}

// A loaded, sheared contact whose normal force drops to exactly zero (an
// overlap that rounds to 0): the force is capped to zero and the contact goes
// on with finite state (the axis was 0/0 = NaN before, and the run's
// non-finite guard stopped it at the next step).
TEST(MindlinDeresiewicz, ForceCappedToZeroAtZeroNormalForceStaysFinite) {
  const ContactSetup k;
  ContactState c;
  const double h = k.d_s / 100.0;
  for (int i = 0; i < 30; ++i) MindlinDeresiewicz::update(c, h * ex, k.N, k.kt, k.mu);
  ASSERT_GT(c.tangential_force.norm(), 0.1 * k.mu * k.N);
  MindlinDeresiewicz::update(c, h * ex, 0.0, k.kt, k.mu);
  EXPECT_EQ(c.tangential_force.norm(), 0.0);
  EXPECT_TRUE(c.axis.allFinite());
  for (int i = 0; i < 10; ++i) MindlinDeresiewicz::update(c, h * ex, k.N, k.kt, k.mu);
  EXPECT_TRUE(c.tangential_force.allFinite());
  EXPECT_GT(c.tangential_force.dot(ex), 0.0);
}

TEST(MindlinNoSlip, LinearStiffnessUntilCoulombThenSliding) {
  const ContactSetup k;
  ContactState c;
  const Vec3 dir = Vec3(0.3, -0.7, 0.0).normalized();
  const double kt = 8.0 * g_star(k.mat) * k.a;  // the law's stiffness, from theory
  const double d_lim = k.mu * k.N / kt;
  const double h = d_lim / 1000.0;
  for (int i = 1; i <= 1500; ++i) {
    MindlinNoSlip::update(c, h * dir, k.N, kt, k.mu);
    const double d = i * h;
    if (kt * d < k.mu * k.N * (1.0 - 1e-9)) {
      ASSERT_NEAR((c.tangential_force - kt * d * dir).norm(), 0.0, 1e-12 * kt * d) << "step " << i;
      ASSERT_FALSE(c.sliding) << "step " << i;
    } else if (kt * d > k.mu * k.N * (1.0 + 1e-9)) {
      ASSERT_TRUE(c.sliding) << "step " << i;
      ASSERT_NEAR(c.tangential_force.norm(), k.mu * k.N, 1e-12 * k.mu * k.N);
      ASSERT_NEAR(c.tangential_force.normalized().dot(dir), 1.0, 1e-14);
    }
  }
  // Reversal after sliding: elastic again from the Coulomb force.
  const Vec3 T0 = c.tangential_force;
  MindlinNoSlip::update(c, -h * dir, k.N, kt, k.mu);
  EXPECT_FALSE(c.sliding);
  EXPECT_NEAR((c.tangential_force - (T0 - kt * h * dir)).norm(), 0.0, 1e-12 * T0.norm());
}

}  // namespace
}  // namespace qs::test

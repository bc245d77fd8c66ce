// A Stepper holds no state of the systems it steps: one Stepper given two
// systems in turn (the same particle count, lists built as often, so only
// the lists' pairs tell their thread plans apart) gives each the bits its
// own Stepper gives it, with the deferred half kicks of unmeasured steps.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <string>

#include "quicksand/control/strain_rate.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

System packing() {
  PackingSpec ps;
  ps.nc = 3;  // 108 spheres
  ps.v_rms = 3e-5;
  ps.w_rms = 3e-5 / ps.r;
  return dense_packing(glass(0.5, 0.05, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
}

// The same packing with particle i numbered (i + 1) % n: other pairs.
System renumbered(const System& a) {
  System b = a;
  const std::size_t n = a.particles.size();
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) radii[(i + 1) % n] = a.particles.radius[i];
  b.particles.resize_with_radii(radii, b.material);
  for (std::size_t i = 0; i < n; ++i) {
    b.particles.s[(i + 1) % n] = a.particles.s[i];
    b.particles.u[(i + 1) % n] = a.particles.u[i];
    b.particles.omega[(i + 1) % n] = a.particles.omega[i];
  }
  return b;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}

void expect_same_state(const System& a, const System& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.particles.s, b.particles.s)) << what << "positions differ";
  EXPECT_TRUE(same_bits(a.particles.u, b.particles.u)) << what << "velocities differ";
  EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega)) << what << "spins differ";
  EXPECT_TRUE(same_bits(a.particles.force, b.particles.force)) << what << "forces differ";
  EXPECT_TRUE(same_bits(a.pair_results().force, b.pair_results().force)) << what << "pair forces differ";
  EXPECT_EQ(a.pending_half_kick, b.pending_half_kick) << what;
}

// Threads for one test, back to one however it ends (the others run serial).
struct ThreadsForThisTest {
  explicit ThreadsForThisTest(int n) { omp_set_num_threads(n); }
  ~ThreadsForThisTest() { omp_set_num_threads(1); }
};

TEST(Stepper, OneStepperGivesTwoSystemsTheBitsOfTheirOwn) {
  const ThreadsForThisTest threads(3);
  System a = packing(), b = renumbered(a);
  System shared_a = a, shared_b = b;
  Stepper own_a, own_b, shared;
  own_a.initialize(a);
  own_b.initialize(b);
  shared.initialize(shared_a);
  shared.initialize(shared_b);
  ASSERT_FALSE(same_bits(shared_a.neighbors.first, shared_b.neighbors.first) &&
               same_bits(shared_a.neighbors.second, shared_b.neighbors.second))
      << "the two systems must have different pairs";
  const int steps = 300;
  const Vec3 rates = Vec3(1.0, -0.5, -0.5) * (0.05 / (steps * a.dt));
  StrainRateControl ca(rates, a.cell.h(), 0), cb(rates, b.cell.h(), 0), sca(rates, a.cell.h(), 0),
      scb(rates, b.cell.h(), 0);
  for (int k = 0; k < steps; ++k) {
    const bool measured = k % 5 == 4;
    own_a.advance(a, ca, measured);
    own_b.advance(b, cb, measured);
    shared.advance(shared_a, sca, measured);
    shared.advance(shared_b, scb, measured);
    if (measured) {
      expect_same_state(a, shared_a, "A, step " + std::to_string(k) + ": ");
      expect_same_state(b, shared_b, "B, step " + std::to_string(k) + ": ");
    }
  }
  EXPECT_GT(a.neighbors.builds, 1u);
}

}  // namespace
}  // namespace qs::test

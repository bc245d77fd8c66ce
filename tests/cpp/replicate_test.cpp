// The scaling benchmark's tiled samples (quicksand/replicate.hpp): a periodic
// state tiled k x k x k is the same physical state, so before it moves it has
// the base's stress and k^3 times its contacts, sliding contacts, kinetic and
// elastic energies and tangential forces.
#include "quicksand/replicate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "quicksand/control/strain_rate.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/stress.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// The sum of |T| over the pairs' stored tangential springs.
double stored_tangential(const System& s) {
  double sum = 0.0;
  for (std::size_t c = 0; c < s.neighbors.size(); ++c)
    if (s.neighbors.touching[c]) sum += s.neighbors.state[c].tangential_force.norm();
  return sum;
}

class Replicate : public ::testing::TestWithParam<int> {};

TEST_P(Replicate, IsTheSameStateTiled) {
  const int k = GetParam();
  // A sheared packing: moving, with tangential histories and sliding
  // contacts. Undamped: a contact at the Coulomb limit has |T| = mu N to
  // round-off, so whether it counts as sliding (and gets no tangential
  // damping) can differ between a copy and the base; without damping its
  // force is the same either way.
  PackingSpec ps;
  ps.nc = 2;
  ps.v_rms = 3e-5;
  ps.w_rms = 3e-5 / ps.r;
  System base = dense_packing(glass(0.5, 0.0, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
  Stepper base_stepper;
  base_stepper.initialize(base);
  StrainRateControl utc(Vec3(1e-2, -5e-3, -5e-3), base.cell.h(), base.step);
  for (int i = 0; i < 400; ++i) base_stepper.advance(base, utc, true);
  // A state need not have its particles inside the cell (they leave it
  // between list builds): particle 0 moved by whole cell vectors, its
  // pairs' image shifts with it, is the same state.
  base_stepper.compute_forces(base, 0.0);
  const Mat3 before = contact_stress(base);
  const Vec3i w(1, 0, -1);
  base.particles.s[0] += w.cast<double>();
  NeighborList& nl = base.neighbors;
  for (std::size_t c = 0; c < nl.size(); ++c) {
    if (nl.first[c] == 0) nl.shift[c] = ImageShift(nl.shift[c].vector() + w);
    if (nl.second[c] == 0) nl.shift[c] = ImageShift(nl.shift[c].vector() - w);
  }
  nl.refresh(base.particles, base.cell);  // (the candidates keep copies of the shifts)
  // Both evaluated the same way: forces at the current state, no increment.
  base_stepper.compute_forces(base, 0.0);
  ASSERT_TRUE(contact_stress(base).isApprox(before, 1e-9)) << "moving particle 0 changed the state";
  Stepper tiled_stepper;
  const System tiled = replicate(base, k, tiled_stepper);
  const double copies = static_cast<double>(k * k * k);

  ASSERT_EQ(tiled.particles.size(), base.particles.size() * k * k * k);
  EXPECT_EQ(tiled.cell.h(), Mat3(base.cell.h() * k));
  const Coordination cb = coordination(base), ct = coordination(tiled);
  ASSERT_GT(cb.contacts, 0u);
  ASSERT_GT(cb.sliding, 0u) << "the base should have sliding contacts";
  EXPECT_EQ(ct.contacts, cb.contacts * k * k * k);
  // (Not the sliding count, for the same reason.)
  EXPECT_EQ(tiled.cell.velocity_gradient(), base.cell.velocity_gradient());
  EXPECT_NEAR(tiled.kinetic_energy(), copies * base.kinetic_energy(), 1e-12 * copies * base.kinetic_energy());
  EXPECT_NEAR(tiled.elastic_energy(), copies * base.elastic_energy(), 1e-9 * copies * base.elastic_energy());
  const double t_base = stored_tangential(base);
  ASSERT_GT(t_base, 0.0);
  EXPECT_NEAR(stored_tangential(tiled), copies * t_base, 1e-9 * copies * t_base);
  // The stress (with the tangential forces) is intensive.
  const Mat3 sb = contact_stress(base), st = contact_stress(tiled);
  const double scale = sb.cwiseAbs().maxCoeff();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(st(a, b), sb(a, b), 1e-9 * scale) << a << b;
}

INSTANTIATE_TEST_SUITE_P(K, Replicate, ::testing::Values(1, 2, 3));

TEST(ReplicateInput, RejectsANonPositiveFactor) {
  System base = moving_glass_packing(2);
  Stepper base_stepper;
  base_stepper.initialize(base);
  EXPECT_THROW(replicate(base, 0, base_stepper), Error);
}

}  // namespace
}  // namespace qs::test

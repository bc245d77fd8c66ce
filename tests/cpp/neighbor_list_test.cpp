// The Verlet list under deformation: every touching pair (brute force over
// all pairs and all 27 images) is in the list with the right image shift,
// and contact history survives rebuilds, including a wrap across the
// periodic boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include "quicksand/control/control.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// All touching (i < j, k) by brute force; checks each against the list.
int check_all_touching_pairs(const System& s, int step) {
  const Particles& p = s.particles;
  int touching = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 ds = p.s[j] - p.s[i];
      for (int kx = -2; kx <= 2; ++kx)
        for (int ky = -2; ky <= 2; ++ky)
          for (int kz = -2; kz <= 2; ++kz) {
            const Vec3i k(kx, ky, kz);
            const Vec3 d = s.cell.h() * (ds + k.cast<double>());
            const double rsum = p.radius[i] + p.radius[j];
            if (d.squaredNorm() >= rsum * rsum) continue;
            ++touching;
            bool found = false;
            for (std::size_t c = 0; c < s.neighbors.size(); ++c) {
              if (s.neighbors.first[c] != i || s.neighbors.second[c] != j) continue;
              const Vec3 dl = s.cell.h() * (ds + s.neighbors.shift[c].vector().cast<double>());
              if ((dl - d).norm() <= 1e-12 * rsum) {
                found = true;
                EXPECT_NEAR(s.pair_results().overlap[c], rsum - d.norm(), 1e-12 * rsum);
              }
            }
            EXPECT_TRUE(found) << "touching pair " << i << "-" << j << " image (" << kx << "," << ky << "," << kz
                               << ") missing from the list at step " << step;
          }
    }
  // No list entry claims a contact that is not there.
  int claimed = 0;
  for (std::size_t c = 0; c < s.neighbors.size(); ++c) claimed += s.pair_results().overlap[c] > 0.0;
  EXPECT_EQ(claimed, touching) << "step " << step;
  return touching;
}

// 108 spheres, lively: contacts open and close, particles rattle.
System lively_packing() {
  PackingSpec ps;
  ps.nc = 3;
  ps.v_rms = 1e-4;
  ps.w_rms = 1e-4 / ps.r;
  return dense_packing(glass(0.5, 0.05, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
}

// Shear, stretch and some spin, the traceless part dominating: a shear
// strain of ~0.5 over `steps` steps.
Mat3 lively_gradient(double dt, int steps) {
  Mat3 L;
  L << 0.1, 0.6, 0.0, 0.1, -0.05, 0.2, -0.1, 0.0, -0.05;
  return L * (0.8 / (steps * dt));
}

TEST(NeighborList, ContainsEveryTouchingPairUnderShearAndStretch) {
  System s = lively_packing();
  Stepper stepper;
  stepper.initialize(s);
  const int steps = 3000;
  ConstantGradient control(lively_gradient(s.dt, steps));
  const std::uint64_t builds0 = s.neighbors.builds;
  int max_touching = 0;
  for (int k = 1; k <= steps; ++k) {
    stepper.advance(s, control);
    if (k % 50 == 0) max_touching = std::max(max_touching, check_all_touching_pairs(s, k));
  }
  std::printf("  %llu rebuilds, up to %d touching pairs, cell shear h01/h00 = %.3f\n",
              static_cast<unsigned long long>(s.neighbors.builds - builds0), max_touching,
              s.cell.h()(0, 1) / s.cell.h()(0, 0));
  EXPECT_GT(s.neighbors.builds - builds0, 5u) << "too few rebuilds to exercise the list";
  EXPECT_GT(max_touching, 100);
}

// The list is exactly the pairs within reach (r_i + r_j + skin), each once
// with its nearest image, in (i, j, shift) order: by brute force over all
// pairs and 125 images, in sheared and stretched cells with one bin along
// an axis (every bin is every other's neighbour), three (each neighbour bin
// reached across the boundary) and seven (interior bins too).
TEST(NeighborList, BuildHoldsExactlyThePairsWithinReach) {
  for (const int nc : {2, 3, 6}) {
    PackingSpec ps;
    ps.nc = nc;
    ps.v_rms = 1e-4;
    System s = dense_packing(glass(0.5, 0.05, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
    Stepper stepper;
    stepper.initialize(s);
    Mat3 L;
    L << 0.0, 0.4, 0.0, 0.0, 0.05, 0.1, 0.0, 0.0, -0.05;
    L *= 0.25 / (400 * s.dt);
    ConstantGradient control(L);
    for (int k = 0; k < 400; ++k) stepper.advance(s, control);
    s.neighbors.build(s.particles, s.cell);
    const Particles& p = s.particles;
    const NeighborList& nl = s.neighbors;
    std::vector<std::tuple<std::uint32_t, std::uint32_t, int, int, int>> expected, listed;
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j)
        for (int kx = -2; kx <= 2; ++kx)
          for (int ky = -2; ky <= 2; ++ky)
            for (int kz = -2; kz <= 2; ++kz) {
              const Vec3 d = s.cell.h() * (p.s[j] - p.s[i] + Vec3(kx, ky, kz));
              const double reach = p.radius[i] + p.radius[j] + nl.skin;
              if (d.squaredNorm() < reach * reach) expected.emplace_back(i, j, kx, ky, kz);
            }
    for (std::size_t c = 0; c < nl.size(); ++c)
      listed.emplace_back(nl.first[c], nl.second[c], nl.shift[c][0], nl.shift[c][1], nl.shift[c][2]);
    std::sort(expected.begin(), expected.end());
    EXPECT_TRUE(std::is_sorted(listed.begin(), listed.end())) << nc << "^3 cells: list not in (i, j, shift) order";
    EXPECT_EQ(listed, expected) << nc << "^3 cells: " << listed.size() << " pairs listed, " << expected.size()
                                << " within reach";
    EXPECT_GT(expected.size(), 5 * p.size());
  }
}

// A rebuild carries every contact state over to the same pair, whatever its
// new index (pairs come and go before it, so states move both ways in the
// array), and gives new pairs a fresh one: the states before each rebuild
// of a lively sheared packing, matched by particles and branch vector (a
// wrap changes the shift, not the branch vector), against those after it.
TEST(NeighborList, RebuildKeepsEachPairsStateWhereverItMoves) {
  System s = lively_packing();
  Stepper stepper;
  stepper.initialize(s);
  ConstantGradient control(lively_gradient(s.dt, 3000));
  NeighborList& nl = s.neighbors;
  const auto branch = [&](std::size_t c) {
    return Vec3(s.cell.h() * (s.particles.s[nl.second[c]] + nl.shift[c].vector().cast<double>() - s.particles.s[nl.first[c]]));
  };
  std::size_t moved_down = 0, moved_up = 0, fresh = 0, kept_touching = 0;
  for (int step = 1; step <= 3000; ++step) {
    stepper.advance(s, control);
    if (step % 10 != 0) continue;
    const NeighborList before = nl;
    std::vector<Vec3> branch_before(before.size());
    for (std::size_t c = 0; c < before.size(); ++c) branch_before[c] = branch(c);
    nl.build(s.particles, s.cell);
    for (std::size_t c = 0; c < nl.size(); ++c) {
      long was = -1;
      for (std::size_t o = 0; o < before.size(); ++o)
        if (before.first[o] == nl.first[c] && before.second[o] == nl.second[c] &&
            (branch_before[o] - branch(c)).norm() < 1e-9 * s.particles.radius[nl.first[c]])
          was = static_cast<long>(o);
      const ContactState& st = nl.state[c];
      const ContactState expected = was >= 0 ? before.state[was] : ContactState{};
      ASSERT_EQ(st.tangential_force, expected.tangential_force) << "pair " << c << " at step " << step;
      ASSERT_EQ(st.axis, expected.axis);
      ASSERT_EQ(st.t_star, expected.t_star);
      ASSERT_EQ(st.t_2star, expected.t_2star);
      ASSERT_EQ(st.normal_force_prev, expected.normal_force_prev);
      ASSERT_EQ(st.mode, expected.mode);
      ASSERT_EQ(st.sliding, expected.sliding);
      ASSERT_EQ(nl.touching[c], was >= 0 ? before.touching[was] : 0);
      if (was < 0) ++fresh;
      else if (static_cast<std::size_t>(was) > c) ++moved_down;
      else if (static_cast<std::size_t>(was) < c) ++moved_up;
      if (was >= 0 && nl.touching[c]) ++kept_touching;
    }
  }
  std::printf("  states moved down %zu, up %zu; fresh %zu; touching pairs carried %zu\n", moved_down, moved_up,
              fresh, kept_touching);
  EXPECT_GT(moved_down, 1000u);
  EXPECT_GT(moved_up, 1000u);
  EXPECT_GT(fresh, 20u);
  EXPECT_GT(kept_touching, 10000u);
}

// The step computes only the candidates: after every step of a lively
// sheared packing, every pair of the list that touches is one, and the
// candidates are the list's pairs in order with their indices alongside.
TEST(NeighborList, CandidatesHoldEveryTouchingPairAtEveryStep) {
  System s = lively_packing();
  Stepper stepper;
  stepper.initialize(s);
  ConstantGradient control(lively_gradient(s.dt, 3000));
  const NeighborList& nl = s.neighbors;
  std::size_t fewest = nl.size(), touching_checked = 0;
  for (int k = 1; k <= 3000; ++k) {
    stepper.advance(s, control);
    std::vector<char> is_candidate(nl.size(), 0);
    ASSERT_EQ(nl.candidate_first.size(), nl.candidates.size());
    for (std::size_t x = 0; x < nl.candidates.size(); ++x) {
      const std::uint32_t c = nl.candidates[x];
      ASSERT_LT(c, nl.size());
      if (x > 0) {
        ASSERT_LT(nl.candidates[x - 1], c) << "step " << k;
      }
      ASSERT_EQ(nl.candidate_first[x], nl.first[c]);
      ASSERT_EQ(nl.candidate_second[x], nl.second[c]);
      ASSERT_EQ(nl.candidate_shift[x], nl.shift[c]);
      is_candidate[c] = 1;
    }
    for (std::size_t c = 0; c < nl.size(); ++c) {
      const std::uint32_t i = nl.first[c], j = nl.second[c];
      const Vec3 d = s.cell.h() * (s.particles.s[j] + nl.shift[c].vector().cast<double>() - s.particles.s[i]);
      const double rsum = s.particles.radius[i] + s.particles.radius[j];
      if (d.squaredNorm() >= rsum * rsum) continue;
      ++touching_checked;
      ASSERT_TRUE(is_candidate[c]) << "touching pair " << i << "-" << j << " not a candidate at step " << k;
    }
    fewest = std::min(fewest, nl.candidates.size());
  }
  std::printf("  %llu builds, %llu refreshes, candidates down to %zu of %zu pairs\n",
              static_cast<unsigned long long>(nl.builds), static_cast<unsigned long long>(nl.refreshes), fewest,
              nl.size());
  EXPECT_GT(nl.refreshes, nl.builds + 5) << "too few refreshes between rebuilds to exercise them";
  EXPECT_LT(fewest, nl.size()) << "the candidates should leave pairs out";
  EXPECT_GT(touching_checked, 100000u);
}

// Which pairs are candidates changes no result: refreshing every step gives
// the same trajectory, bit for bit, as refreshing when due.
TEST(NeighborList, RefreshingEveryStepGivesTheSameBits) {
  System lazy = lively_packing();
  Stepper lazy_stepper;
  System eager = lazy;
  Stepper eager_stepper;
  lazy_stepper.initialize(lazy);
  eager_stepper.initialize(eager);
  Mat3 L = Mat3::Zero();
  L(0, 1) = 0.05 / (1000 * lazy.dt);
  ConstantGradient c1(L), c2(L);
  for (int k = 0; k < 1000; ++k) {
    lazy_stepper.advance(lazy, c1);
    eager.neighbors.refresh(eager.particles, eager.cell);
    eager_stepper.advance(eager, c2);
  }
  EXPECT_GT(eager.neighbors.refreshes, lazy.neighbors.refreshes + 900);
  for (std::size_t i = 0; i < lazy.particles.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(lazy.particles.s[i][a], eager.particles.s[i][a]) << "particle " << i;
      ASSERT_EQ(lazy.particles.u[i][a], eager.particles.u[i][a]) << "particle " << i;
      ASSERT_EQ(lazy.particles.omega[i][a], eager.particles.omega[i][a]) << "particle " << i;
    }
}

// Rebuilding every step must give the same trajectory as the lazy policy:
// the contact history is carried over (a lost history would reset T).
TEST(NeighborList, HistoryCarriedOverRebuildsGivesTheSameTrajectory) {
  const Material mat = glass(0.5, 0.05, 5e12);
  PackingSpec ps;
  ps.nc = 2;
  ps.v_rms = 1e-5;
  ps.w_rms = 1e-5 / ps.r;
  for (ContactModel law : {with_law("mindlin_deresiewicz"), with_law("mindlin_noslip")}) {
    System lazy = dense_packing(mat, law, ps, 0.2);
    Stepper lazy_stepper;
    System eager = dense_packing(mat, law, ps, 0.2);
    Stepper eager_stepper;
    lazy_stepper.initialize(lazy);
    eager_stepper.initialize(eager);
    Mat3 L = Mat3::Zero();
    L(0, 1) = 0.05 / (2000 * lazy.dt);
    ConstantGradient c1(L), c2(L);
    for (int k = 0; k < 2000; ++k) {
      lazy_stepper.advance(lazy, c1);
      eager_stepper.advance(eager, c2);
      eager.neighbors.build(eager.particles, eager.cell);
    }
    EXPECT_GT(eager.neighbors.builds, lazy.neighbors.builds + 1000);
    double dx = 0.0, dT = 0.0, Tmax = 0.0;
    for (std::size_t i = 0; i < lazy.particles.size(); ++i) {
      // The eager list wraps a particle as soon as it leaves the cell.
      Vec3 ds = lazy.particles.s[i] - eager.particles.s[i];
      for (int a = 0; a < 3; ++a) ds[a] -= std::round(ds[a]);
      dx = std::max(dx, (lazy.cell.h() * ds).norm());
    }
    // Compare the tangential forces of all touching pairs.
    eager_stepper.compute_forces(eager, 0.0);
    for (std::size_t c = 0; c < lazy.neighbors.size(); ++c) {
      if (lazy.pair_results().overlap[c] <= 0.0) continue;
      const long e = find_pair(eager, lazy.neighbors.first[c], lazy.neighbors.second[c]);
      ASSERT_GE(e, 0);
      const Vec3 Tl = lazy.neighbors.state[c].tangential_force, Te = eager.neighbors.state[e].tangential_force;
      dT = std::max(dT, (Tl - Te).norm());
      Tmax = std::max(Tmax, Tl.norm());
    }
    std::printf("  %s: max position difference %.2e r, max |dT|/max|T| %.2e\n", law.tangential_name(), dx / ps.r,
                dT / Tmax);
    EXPECT_GT(Tmax, 0.0);
    // At most round-off from different wrapping.
    EXPECT_LT(dx, 1e-6 * ps.r);
    EXPECT_LT(dT, 1e-6 * Tmax);
  }
}

// A contact that opens: its results go to zero and its history is reset,
// and they stay so while the pair is apart, also across a rebuild that
// renumbers the pairs (the step writes the results of touching pairs only).
TEST(NeighborList, OpenedContactHasZeroResultsAndAFreshHistory) {
  const Material mat = glass(0.5, 0.0, 5e12);
  const double r = 0.15e-3, side = 12 * r, ov = 1e-3 * r;
  System s = make_system(mat, with_law("mindlin_deresiewicz"), {r, r, r},
                         {Vec3(0.5 * side - r + 0.5 * ov, 0.5 * side, 0.5 * side),
                          Vec3(0.5 * side + r - 0.5 * ov, 0.5 * side, 0.5 * side),
                          Vec3(0.2 * side, 0.2 * side, 0.2 * side)},
                         side * Mat3::Identity(), 0.1 * rayleigh(mat, r), 0.2 * r);
  Stepper stepper;
  stepper.initialize(s);
  const Vec3 v = Vec3(0, 1, 0) * (0.2 * ov / (100 * s.dt));
  for (int k = 0; k < 100; ++k) {  // load tangentially
    s.particles.u[1] = v;
    s.particles.s[1] += s.dt * s.cell.h_inverse() * v;
    stepper.compute_forces(s, s.dt);
  }
  long c = find_pair(s, 0, 1);
  ASSERT_GE(c, 0);
  ASSERT_GT(s.pair_results().force[c].norm(), 0.0);
  ASSERT_GT(s.neighbors.state[c].tangential_force.norm(), 0.0);
  ASSERT_EQ(s.neighbors.touching[c], 1);
  // Open the contact by 0.05 r (still within the skin: same list).
  s.particles.u[1].setZero();
  s.particles.s[1] += s.cell.h_inverse() * Vec3(ov + 0.05 * r, 0, 0);
  const std::uint64_t layout = s.neighbors.layout;
  for (int k = 0; k < 3; ++k) {
    stepper.compute_forces(s, s.dt);
    ASSERT_EQ(s.neighbors.layout, layout);
    EXPECT_EQ(s.neighbors.touching[c], 0);
    EXPECT_EQ(s.pair_results().force[c], Vec3::Zero());
    EXPECT_EQ(s.pair_results().moment[c], Vec3::Zero());
    EXPECT_EQ(s.pair_results().overlap[c], 0.0);
    EXPECT_EQ(s.neighbors.state[c].tangential_force, Vec3::Zero());
  }
  // A rebuild renumbers the pairs; every pair is still apart, all results zero.
  s.neighbors.build(s.particles, s.cell);
  ASSERT_NE(s.neighbors.layout, layout);
  stepper.compute_forces(s, s.dt);
  for (std::size_t p = 0; p < s.neighbors.size(); ++p) {
    EXPECT_EQ(s.pair_results().force[p], Vec3::Zero()) << "pair " << p;
    EXPECT_EQ(s.neighbors.touching[p], 0) << "pair " << p;
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.particles.force[i], Vec3::Zero()) << "particle " << i;
}

TEST(NeighborList, WrapAcrossTheBoundaryKeepsTheContactState) {
  const Material mat = glass(0.5, 0.0, 5e12);
  const double r = 0.15e-3, side = 12 * r;
  const double ov = 1e-3 * r;
  System s = make_system(mat, with_law("mindlin_deresiewicz"), {r, r},
                         {Vec3(side - r + 0.5 * ov - 0.02 * r, 0.5 * side, 0.5 * side),
                          Vec3(r - 0.5 * ov - 0.02 * r, 0.5 * side, 0.5 * side)},
                         side * Mat3::Identity(), 0.1 * rayleigh(mat, r), 0.2 * r);
  Stepper stepper;
  stepper.initialize(s);
  long c = find_pair(s, 0, 1);
  ASSERT_GE(c, 0);
  ASSERT_GT(s.pair_results().overlap[c], 0.0);
  const Vec3i k0 = s.neighbors.shift[c].vector();
  // Load tangentially by moving sphere 1 along y.
  const Vec3 v = Vec3(0, 1, 0) * (0.2 * ov / (200 * s.dt));
  for (int k = 0; k < 200; ++k) {
    s.particles.u[1] = v;
    s.particles.s[1] += s.dt * s.cell.h_inverse() * v;
    stepper.compute_forces(s, s.dt);
  }
  s.particles.u[1].setZero();
  const ContactState before = s.neighbors.state[c];
  const Vec3 F_before = s.pair_results().force[c];
  ASSERT_GT(before.tangential_force.norm(), 0.0);
  // Shift the pair rigidly by +1.1 r along x: sphere 0 crosses s = 1.
  for (int i = 0; i < 2; ++i) s.particles.s[i] += s.cell.h_inverse() * Vec3(1.1 * r, 0, 0);
  ASSERT_GT(s.particles.s[0].x(), 1.0);
  s.neighbors.build(s.particles, s.cell);
  EXPECT_LT(s.particles.s[0].x(), 1.0) << "build did not wrap";
  c = find_pair(s, 0, 1);
  ASSERT_GE(c, 0);
  EXPECT_NE(s.neighbors.shift[c].vector(), k0) << "the image shift must change with the wrap";
  const ContactState& after = s.neighbors.state[c];
  EXPECT_EQ(after.tangential_force, before.tangential_force);
  EXPECT_EQ(after.axis, before.axis);
  EXPECT_EQ(after.mode, before.mode);
  EXPECT_EQ(s.neighbors.touching[c], 1);
  stepper.compute_forces(s, 0.0);
  EXPECT_LT((s.pair_results().force[c] - F_before).norm(), 1e-9 * F_before.norm());
}

}  // namespace
}  // namespace qs::test

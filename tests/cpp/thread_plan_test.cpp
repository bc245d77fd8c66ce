// The thread plan against its definition, recomputed here by brute force
// from the pairs: ranges, which particles are shared, where each shared sum
// starts and resumes, and the pairs it resumes with. And the one
// path no thread count reaches: a team smaller than planned.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "quicksand/thread_plan.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

System packing() {
  PackingSpec ps;
  ps.nc = 3;  // 108 spheres
  System s = dense_packing(glass(0.5, 0.05, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
  Stepper stepper;
  stepper.initialize(s);
  return s;
}

std::size_t owner_of(const ThreadPlan& plan, std::size_t x) {
  for (std::size_t t = 0; t < plan.threads(); ++t)
    if (x >= plan.particles(t).begin && x < plan.particles(t).end) return t;
  ADD_FAILURE() << "particle " << x << " in no range";
  return 0;
}

TEST(ThreadPlan, MatchesItsDefinitionForEveryTeamSize) {
  const System s = packing();
  const NeighborList& nl = s.neighbors;
  const std::size_t n = s.particles.size(), m = nl.size();
  bool three_threads_in_one_sum = false;
  // Equal shares for 1, 2, 3, 4 and 7 threads, then unequal ones (the
  // thread balance's).
  const std::vector<std::vector<double>> unequal{{0.25, 0.75}, {0.6, 0.1, 0.3}};
  for (std::size_t config = 0; config < 5 + unequal.size(); ++config) {
    const std::vector<double> shares = config < 5 ? std::vector<double>{} : unequal[config - 5];
    const std::size_t threads = config < 5 ? std::vector<std::size_t>{1, 2, 3, 4, 7}[config] : shares.size();
    ThreadPlan plan;
    plan.build(nl, n, threads, shares);
    ASSERT_EQ(plan.threads(), threads);
    EXPECT_TRUE(plan.fits(nl, n, threads));
    EXPECT_FALSE(plan.fits(nl, n, threads + 1));
    // Contiguous ranges covering everything; a thread's pairs are exactly
    // the pairs of its particles.
    EXPECT_EQ(plan.particles(0).begin, 0u);
    EXPECT_EQ(plan.pairs(0).begin, 0u);
    EXPECT_EQ(plan.particles(threads - 1).end, n);
    EXPECT_EQ(plan.pairs(threads - 1).end, m);
    for (std::size_t t = 0; t + 1 < threads; ++t) {
      EXPECT_EQ(plan.particles(t).end, plan.particles(t + 1).begin);
      EXPECT_EQ(plan.pairs(t).end, plan.pairs(t + 1).begin);
    }
    for (std::size_t t = 0; t < threads; ++t)
      for (std::size_t c = plan.pairs(t).begin; c < plan.pairs(t).end; ++c)
        EXPECT_EQ(owner_of(plan, nl.first[c]), t) << "pair " << c;
    // Balanced: each thread has its share of the pairs, give or take one
    // particle's pairs at each end of its range.
    std::size_t most_pairs = 0;  // of one particle as `first`
    for (std::size_t c = 0, run = 0; c < m; ++c) {
      run = c > 0 && nl.first[c] == nl.first[c - 1] ? run + 1 : 1;
      most_pairs = std::max(most_pairs, run);
    }
    for (std::size_t t = 0; t < threads; ++t) {
      const double share = shares.empty() ? 1.0 / static_cast<double>(threads) : shares[t];
      const double own = static_cast<double>(plan.pairs(t).end - plan.pairs(t).begin);
      EXPECT_NEAR(own, share * static_cast<double>(m), 2.0 * static_cast<double>(most_pairs) + 1.0)
          << threads << " threads, thread " << t;
    }

    // Shared: a particle that is `second` in a pair of another thread.
    std::vector<std::set<std::size_t>> touched_by(n);
    for (std::size_t t = 0; t < threads; ++t)
      for (std::size_t c = plan.pairs(t).begin; c < plan.pairs(t).end; ++c) {
        touched_by[nl.first[c]].insert(t);
        touched_by[nl.second[c]].insert(t);
      }
    std::size_t shared = 0;
    for (std::size_t x = 0; x < n; ++x) {
      const std::size_t own = owner_of(plan, x);
      const bool expect_shared = touched_by[x].size() > 1 || (touched_by[x].size() == 1 && *touched_by[x].begin() != own);
      ASSERT_EQ(plan.slot[x] != ThreadPlan::kNotShared, expect_shared) << "particle " << x << ", " << threads << " threads";
      if (!expect_shared) continue;
      const std::uint32_t k = plan.slot[x];
      EXPECT_EQ(k, shared++) << "slots follow particle order";
      EXPECT_EQ(plan.shared_particle[k], x);
      EXPECT_EQ(plan.shared_first_thread[k], *touched_by[x].begin());
      EXPECT_EQ(plan.shared_resume[k], plan.pairs(*touched_by[x].begin()).end);
      // The rest of its sum: its pairs from the resume on, ascending.
      std::vector<std::uint32_t> rest;
      for (std::size_t c = plan.shared_resume[k]; c < m; ++c)
        if (nl.first[c] == x || nl.second[c] == x)
          rest.push_back(static_cast<std::uint32_t>(2 * c + (nl.second[c] == x ? 1 : 0)));
      EXPECT_FALSE(rest.empty());
      const std::vector<std::uint32_t> indexed(plan.shared_entries.begin() + plan.shared_entry_start[k],
                                               plan.shared_entries.begin() + plan.shared_entry_start[k + 1]);
      EXPECT_EQ(indexed, rest) << "particle " << x << ", " << threads << " threads";
      EXPECT_GE(k, plan.shared_start[own]);
      EXPECT_LT(k, plan.shared_start[own + 1]);
      three_threads_in_one_sum |= touched_by[x].size() >= 3;
    }
    EXPECT_EQ(plan.shared_particle.size(), shared);
    EXPECT_EQ(plan.shared_start[threads], shared);
    EXPECT_EQ(plan.shared_entry_start.size(), shared + 1);
    if (threads == 1) {
      EXPECT_EQ(shared, 0u);
    } else {
      EXPECT_GT(shared, 0u);
    }

  }
  // The determinism test's claim: some shared sum passes through two partial sums.
  EXPECT_TRUE(three_threads_in_one_sum);
}

TEST(ThreadPlan, ATeamSmallerThanPlannedGathersEveryParticle) {
  System a = packing(), b = packing();
  Stepper a_stepper, b_stepper;
  a_stepper.compute_forces(a, 0.0);
  // Inside an active parallel region (nesting off) the engine's own region
  // gets a team of one, while the plan is made for the four threads asked for.
  for (std::size_t i = 0; i < b.particles.size(); ++i)  // (what initialize() left must not count)
    b.particles.force[i] = b.particles.torque[i] = Vec3::Constant(std::nan(""));
  omp_set_max_active_levels(1);
  bool nested_team_of_one = false;
#pragma omp parallel num_threads(2)
  if (omp_get_thread_num() == 0) {
    omp_set_num_threads(4);
    nested_team_of_one = omp_get_active_level() == 1 && omp_get_max_threads() == 4;
    b_stepper.compute_forces(b, 0.0);
  }
  omp_set_num_threads(1);
  ASSERT_TRUE(nested_team_of_one);
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(std::memcmp(a.particles.force[i].data(), b.particles.force[i].data(), sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(a.particles.torque[i].data(), b.particles.torque[i].data(), sizeof(Vec3)), 0) << i;
  }
  double total = 0.0;
  for (const Vec3& f : a.particles.force) total += f.norm();
  EXPECT_GT(total, 0.0);
}

}  // namespace
}  // namespace qs::test

#include "quicksand/thread_plan.hpp"

#include <algorithm>

namespace qs {

void ThreadPlan::build(const NeighborList& nl, std::size_t n_particles, std::size_t threads,
                       const std::vector<double>& shares) {
  const std::size_t m = nl.size();
  threads_ = std::max<std::size_t>(1, threads);
  shares_ = shares;
  // Particle ranges that give each thread its share of the pairs (the pair
  // kernel is ~85 % of a step); a range starts with a particle, its pairs
  // start with that particle's first pair.
  particle_start_.assign(threads_ + 1, n_particles);
  pair_start_.assign(threads_ + 1, m);
  particle_start_[0] = 0;
  pair_start_[0] = 0;
  double before = 0.0;  // the shares of the threads before t
  for (std::size_t t = 1; t < threads_; ++t) {
    before += shares.size() == threads_ ? shares[t - 1] : 1.0 / static_cast<double>(threads_);
    const auto pair = static_cast<std::size_t>(before * static_cast<double>(m));
    std::size_t start = m == 0 ? t * n_particles / threads_ : nl.first[std::min(m - 1, pair)];
    start = std::max(start, particle_start_[t - 1]);
    particle_start_[t] = start;
    pair_start_[t] = static_cast<std::size_t>(std::lower_bound(nl.first.begin(), nl.first.end(), start) -
                                              nl.first.begin());
  }

  // A thread's pairs touch its own particles and, as `second`, later ones.
  std::vector<std::uint32_t> first_thread(n_particles, kNotShared);
  for (std::size_t t = 0; t < threads_; ++t) {
    const std::size_t own_end = particle_start_[t + 1];
    for (std::size_t c = pair_start_[t]; c < pair_start_[t + 1]; ++c) {
      const std::uint32_t j = nl.second[c];
      if (j < own_end || first_thread[j] != kNotShared) continue;
      first_thread[j] = static_cast<std::uint32_t>(t);
    }
  }

  slot.assign(n_particles, kNotShared);
  shared_particle.clear();
  shared_first_thread.clear();
  shared_resume.clear();
  shared_start.assign(threads_ + 1, 0);
  std::size_t owner = 0;
  for (std::size_t x = 0; x < n_particles; ++x) {
    while (x >= particle_start_[owner + 1]) shared_start[++owner] = shared_particle.size();
    if (first_thread[x] == kNotShared) continue;
    slot[x] = static_cast<std::uint32_t>(shared_particle.size());
    shared_particle.push_back(static_cast<std::uint32_t>(x));
    shared_first_thread.push_back(first_thread[x]);
    shared_resume.push_back(pair_start_[first_thread[x] + 1]);
  }
  while (owner < threads_) shared_start[++owner] = shared_particle.size();
  index_shared_pairs(nl);
  layout_ = nl.layout;
}

// Counted, then filled, in ascending pair order; no pair before the second
// thread's range resumes a sum.
void ThreadPlan::index_shared_pairs(const NeighborList& nl) {
  const std::size_t m = nl.size(), shared = shared_particle.size();
  shared_entry_start.assign(shared + 1, 0);
  const std::size_t from = shared == 0 ? m : pair_start_[1];
  const auto resumed = [&](std::uint32_t x, std::size_t c) {
    return slot[x] != kNotShared && c >= shared_resume[slot[x]];
  };
  for (std::size_t c = from; c < m; ++c) {
    if (resumed(nl.first[c], c)) ++shared_entry_start[slot[nl.first[c]] + 1];
    if (resumed(nl.second[c], c)) ++shared_entry_start[slot[nl.second[c]] + 1];
  }
  for (std::size_t k = 0; k < shared; ++k) shared_entry_start[k + 1] += shared_entry_start[k];
  shared_entries.resize(shared_entry_start[shared]);
  std::vector<std::size_t> fill(shared_entry_start.begin(), shared_entry_start.end() - 1);
  for (std::size_t c = from; c < m; ++c) {
    const auto entry = static_cast<std::uint32_t>(2 * c);
    if (resumed(nl.first[c], c)) shared_entries[fill[slot[nl.first[c]]]++] = entry;
    if (resumed(nl.second[c], c)) shared_entries[fill[slot[nl.second[c]]]++] = entry + 1;
  }
}

}  // namespace qs

// How the threads share a step: each thread owns a contiguous range of
// particles and the pairs whose first particle is in it (the pairs are
// sorted by first particle, so these are contiguous too). A thread kicks and
// drifts its particles, computes its pairs and adds their forces onto the
// particles only it touches.
//
// A particle whose pairs two threads compute (one that is `second` in a pair
// of another thread's particle: the interface) is shared. Its force must
// still be the sum over its pairs in ascending pair order, so the lowest
// thread accumulates its part into a partial sum, and the particle's owner
// continues that sum with the pairs of the later threads. A left-to-right
// sum continued from its partial value is the same sum, bit for bit.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "quicksand/neighbor_list.hpp"

namespace qs {

struct ThreadRange {
  std::size_t begin, end;
};

class ThreadPlan {
 public:
  static constexpr std::uint32_t kNotShared = ~std::uint32_t{0};

  // For the list's current pairs and the given team size; shares: each
  // thread's fraction of the pairs (empty: equal; quicksand/thread_balance.hpp).
  void build(const NeighborList& nl, std::size_t n_particles, std::size_t threads,
             const std::vector<double>& shares = {});
  bool fits(const NeighborList& nl, std::size_t n_particles, std::size_t threads) const {
    return layout_ == nl.layout && threads_ == threads && slot.size() == n_particles;
  }
  std::size_t threads() const { return threads_; }
  ThreadRange particles(std::size_t t) const { return {particle_start_[t], particle_start_[t + 1]}; }
  ThreadRange pairs(std::size_t t) const { return {pair_start_[t], pair_start_[t + 1]}; }
  const std::vector<double>& shares() const { return shares_; }  // as asked for

  // Per particle: its index into the partial sums if shared, else kNotShared.
  std::vector<std::uint32_t> slot;
  // Per shared particle (by slot): the particle, the thread whose pairs
  // start its sum, and the first pair after that thread's range.
  std::vector<std::uint32_t> shared_particle, shared_first_thread;
  std::vector<std::size_t> shared_resume;
  // Per shared particle (by slot): its pairs from shared_resume on, the
  // rest of its sum, ascending, as entries 2 * pair + (1 if it is
  // `second`): shared_entries[shared_entry_start[slot] ..
  // shared_entry_start[slot + 1]). (Only the shared particles need an index
  // of their pairs: one for every particle was 35 B/sphere.)
  std::vector<std::uint32_t> shared_entries;
  std::vector<std::size_t> shared_entry_start;
  // The slots of the shared particles in thread t's particle range:
  // [shared_start[t], shared_start[t + 1]) (slots follow particle order).
  std::vector<std::size_t> shared_start;

 private:
  void index_shared_pairs(const NeighborList& nl);
  std::vector<std::size_t> particle_start_, pair_start_;
  std::vector<double> shares_;
  std::uint64_t layout_ = ~std::uint64_t{0};
  std::size_t threads_ = 0;
};

}  // namespace qs

// Where a step's wall time goes, per thread: the numbers that say why two
// threads are not twice as fast as one (`dem bench` prints them). The step
// has two parallel regions: the kick-drift pass over each thread's
// particles, and the force region (the thread's pairs, the barrier that ends
// them, then the sums of its shared particles and its closing half kick);
// between them the list's checks, refreshes and rebuilds run on one thread.
// Each thread adds only to its own entry, and entries are a cache line
// apart, so that the timers themselves do not bounce lines between cores.
#pragma once
#include <cstddef>
#include <vector>

namespace qs {

struct StepPhases {
  struct alignas(64) Thread {
    double kick_drift = 0.0;  // the kick-drift pass over its particles
    double pairs = 0.0;       // its pairs (what ThreadBalance times)
    double barrier = 0.0;     // waiting at the barrier after the pairs
    double finish = 0.0;      // its shared particles' sums and closing half kick
  };
  // Wall time of the whole team (as thread 0 sees it).
  double kick_drift_region = 0.0;  // the first region, with its fork and join
  double between = 0.0;            // list checks, refreshes, rebuilds: one thread
  double force_region = 0.0;       // the second region, with its fork and join
  std::vector<Thread> thread;      // per thread of the last team

  // When set (by `dem bench --workload`, before the job), every stepper
  // made afterwards times its steps from the start, for a team this large.
  static inline std::size_t time_new_steppers = 0;

  // Zero, sized for a team of `threads`.
  void reset(std::size_t threads) {
    *this = StepPhases{};
    thread.resize(threads);
  }
  bool timing() const { return !thread.empty(); }
  // Thread t's entry, or nullptr when the timers were sized for a smaller
  // team (or not at all: then nothing is recorded).
  Thread* of(std::size_t t) { return t < thread.size() ? &thread[t] : nullptr; }
};

}  // namespace qs

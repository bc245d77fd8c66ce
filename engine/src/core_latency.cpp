#include "quicksand/core_latency.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

namespace qs {
namespace {

constexpr int kPassesPerRound = 4000;   // at most; a round also stops at kRoundSeconds
constexpr double kRoundSeconds = 2e-3;  // (two threads on one CPU pass once per time slice)
constexpr int kSpinsBeforeYield = 4096;
constexpr int kStop = -1;

// Spin until `flag` holds `want` or kStop; yields after a while so that a
// partner on the same CPU can run. Returns what it saw.
int wait_for(const std::atomic<int>& flag, int want) {
  for (int spins = 0;; ++spins) {
    const int seen = flag.load(std::memory_order_acquire);
    if (seen == want || seen == kStop) return seen;
    if (spins >= kSpinsBeforeYield) std::this_thread::yield();
  }
}

// One round: thread 0 writes odd values, thread 1 answers with the next even
// one, until kPassesPerRound round trips or kRoundSeconds; the mean one-way
// time in ns (NaN if the team had one thread).
double one_round() {
  alignas(64) std::atomic<int> flag{0};
  double ns = std::numeric_limits<double>::quiet_NaN();
#pragma omp parallel num_threads(2)
  {
    const bool pair = omp_get_num_threads() >= 2;
    const int tid = omp_get_thread_num();
    if (pair && tid == 0) {
      const double started = omp_get_wtime();
      int trips = 0;
      while (trips < kPassesPerRound && omp_get_wtime() - started < kRoundSeconds) {
        flag.store(2 * trips + 1, std::memory_order_release);
        wait_for(flag, 2 * trips + 2);
        ++trips;
      }
      ns = (omp_get_wtime() - started) * 1e9 / (2.0 * std::max(trips, 1));
      flag.store(kStop, std::memory_order_release);
    } else if (pair && tid == 1) {
      for (int trip = 0; wait_for(flag, 2 * trip + 1) != kStop; ++trip)
        flag.store(2 * trip + 2, std::memory_order_release);
    }
  }
  return ns;
}

}  // namespace

double core_to_core_ns(int rounds) {
  if (omp_get_max_threads() < 2 || rounds < 1) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> each;
  for (int r = 0; r < rounds; ++r) {
    each.push_back(one_round());
    if (std::isnan(each.back())) return each.back();  // (the runtime gave one thread)
  }
  std::sort(each.begin(), each.end());
  return each[each.size() / 2];
}

}  // namespace qs

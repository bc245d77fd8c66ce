// How much of the pair work each thread gets (ThreadPlan's shares), adapted
// to the threads' measured speeds: on a shared or virtual machine one core
// can run 25 % slower than the other for seconds at a time (a busy sibling
// hyperthread, another tenant), and with equal shares the whole team waits
// for it at every step. Which thread computes which pairs never changes a
// result (quicksand/thread_plan.hpp), so the shares can follow the timings.
#pragma once
#include <cstddef>
#include <vector>

namespace qs {

class ThreadBalance {
 public:
  // Force evaluations between two updates of the shares (~25 ms of work for
  // 3 600 spheres on two threads: long enough to average the timer noise,
  // short against the seconds a slow spell lasts).
  static constexpr std::size_t kWindow = 128;
  // A change smaller than this (in every thread's share) is not worth a new
  // plan.
  static constexpr double kReplanChange = 0.01;

  // The shares for a team of `threads` (equal until measured). Sizes the
  // timers, so call it before the team records.
  const std::vector<double>& shares(std::size_t threads);
  // Thread t computed `pairs` pairs in `seconds` (the pair phase of a step,
  // which a barrier ends). Each thread its own entry: no two threads write
  // the same one.
  void record(std::size_t t, std::size_t pairs, double seconds) {
    if (t >= pairs_.size()) return;
    pairs_[t] += pairs;
    seconds_[t] += seconds;
  }
  // After each force evaluation of a team that recorded: every kWindow
  // evaluations, move the shares halfway to those that would have given
  // every thread the same time (shares proportional to the measured pairs
  // per second of work). True when the shares changed.
  bool update();
  // Fixed shares for a team of shares.size() threads (normalised), no
  // adaptation; a team of another size starts again from equal shares.
  void fix(std::vector<double> shares);

 private:
  void restart_timers(std::size_t threads);
  std::vector<double> shares_, seconds_, speed_, next_;
  std::vector<std::size_t> pairs_;
  std::size_t evaluations_ = 0;
  bool fixed_ = false;
};

}  // namespace qs

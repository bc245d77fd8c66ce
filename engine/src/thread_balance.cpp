#include "quicksand/thread_balance.hpp"

#include <algorithm>
#include <cmath>

namespace qs {

const std::vector<double>& ThreadBalance::shares(std::size_t threads) {
  if (shares_.size() != threads) {
    shares_.assign(threads, 1.0 / static_cast<double>(threads));
    fixed_ = false;
  }
  if (pairs_.size() != threads) restart_timers(threads);
  return shares_;
}

void ThreadBalance::restart_timers(std::size_t threads) {
  pairs_.assign(threads, 0);
  seconds_.assign(threads, 0.0);
  speed_.assign(threads, 0.0);  // (the update's scratch: no allocation there)
  next_.assign(threads, 0.0);
  evaluations_ = 0;
}

bool ThreadBalance::update() {
  if (fixed_ || shares_.size() < 2 || ++evaluations_ < kWindow) return false;
  const std::size_t threads = shares_.size();
  std::vector<double>& speed = speed_;
  double total = 0.0;
  bool measured = true;
  for (std::size_t t = 0; t < threads; ++t) {
    measured &= pairs_[t] > 0 && seconds_[t] > 0.0;
    speed[t] = measured ? static_cast<double>(pairs_[t]) / seconds_[t] : 0.0;
    total += speed[t];
  }
  std::fill(pairs_.begin(), pairs_.end(), 0);
  std::fill(seconds_.begin(), seconds_.end(), 0.0);
  evaluations_ = 0;
  if (!measured) return false;
  // Halfway, so that one noisy window cannot swing the plan; then no thread
  // below a tenth of an equal share (the others give up what that takes).
  const double floor = 0.1 / static_cast<double>(threads);
  std::vector<double>& next = next_;
  double raised = 0.0, rest = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    next[t] = 0.5 * (shares_[t] + speed[t] / total);
    if (next[t] < floor)
      raised += floor;
    else
      rest += next[t];
  }
  for (double& s : next) s = s < floor ? floor : s * (1.0 - raised) / rest;
  double change = 0.0;
  for (std::size_t t = 0; t < threads; ++t) change = std::max(change, std::abs(next[t] - shares_[t]));
  if (change < kReplanChange) return false;
  shares_.swap(next);
  return true;
}

void ThreadBalance::fix(std::vector<double> shares) {
  double sum = 0.0;
  for (double s : shares) sum += s;
  for (double& s : shares) s /= sum;
  shares_ = std::move(shares);
  fixed_ = true;
  restart_timers(shares_.size());
}

}  // namespace qs

// When a run records a row of its series: every N steps, or every so much
// deviatoric strain (finer over the start of the run, where RF moves fast).
#pragma once
#include <cstdint>
#include <optional>

#include "quicksand/config/run_config.hpp"

namespace qs {

class OutputSchedule {
 public:
  explicit OutputSchedule(const OutputSettings& o) : o_(o), next_(spacing(0.0)) {}
  bool due(std::uint64_t steps, double eps_dev) {
    if (const std::optional<bool> by_steps = due_at_step(steps)) return *by_steps;
    if (eps_dev < next_) return false;
    while (next_ <= eps_dev) next_ += spacing(next_);
    return true;
  }
  double next() const { return next_; }
  void set_next(double n) { next_ = n; }
  // A step-count schedule's verdict on a step to come (a strain schedule
  // has none before the strain is known: next()).
  std::optional<bool> due_at_step(std::uint64_t steps) const {
    if (!o_.every_steps) return std::nullopt;
    return steps % static_cast<std::uint64_t>(*o_.every_steps) == 0;
  }

 private:
  double spacing(double at) const {
    return at < o_.fine_until_eps_dev - 1e-15 ? o_.fine_every_strain : o_.every_strain.value_or(1.0);
  }
  OutputSettings o_;
  double next_;
};

}  // namespace qs

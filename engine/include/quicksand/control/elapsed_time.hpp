// A loading's elapsed time under a time step that may change between steps
// (timestep.method "stiffness"): the time before the current step size took
// over plus the steps since, times it. While dt stays what it was at the
// loading's start this is (steps since the start) x dt, the same bits as a
// fixed step gives.
#pragma once
#include <cstdint>

#include <string>

#include "quicksand/io/checkpoint_group.hpp"

namespace qs {

class ElapsedTime {
 public:
  // dt 0: the step size of the first step.
  explicit ElapsedTime(std::uint64_t start_step, double dt = 0.0) : since_(start_step), dt_(dt) {}

  // The time from the start to the end of step `step_after`, the system now
  // at step `step_now` with step size dt (the size of every step from now).
  double at(std::uint64_t step_after, std::uint64_t step_now, double dt) const {
    if (dt == dt_ || dt_ == 0.0) return before_ + static_cast<double>(step_after - since_) * dt;
    return until(step_now) + static_cast<double>(step_after - step_now) * dt;
  }
  // Called at each step's start: a new step size starts a new segment.
  void follow(std::uint64_t step_now, double dt) {
    if (dt == dt_) return;
    if (dt_ == 0.0) {
      dt_ = dt;
      return;
    }
    before_ = until(step_now);
    since_ = step_now;
    dt_ = dt;
  }

  void save(CheckpointGroup& group, const std::string& prefix) const {
    group.write(prefix + "_before", before_);
    group.write(prefix + "_since", static_cast<std::int64_t>(since_));
    group.write(prefix + "_dt", dt_);
  }
  // (A checkpoint of an engine before variable steps holds none: the start's.)
  void restore(const CheckpointGroup& group, const std::string& prefix) {
    if (!group.has_value(prefix + "_dt")) return;
    before_ = group.read_double(prefix + "_before");
    since_ = static_cast<std::uint64_t>(group.read_int(prefix + "_since"));
    dt_ = group.read_double(prefix + "_dt");
  }

 private:
  double until(std::uint64_t step_now) const { return before_ + static_cast<double>(step_now - since_) * dt_; }
  double before_ = 0.0;     // time from the start to step since_
  std::uint64_t since_;     // the step the current size took over
  double dt_;
};

}  // namespace qs

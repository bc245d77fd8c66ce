// A control is the loading of a run: each step it sets the cell's velocity
// gradient L and moves the cell. One control per run; runs chain through
// their samples.
#pragma once
#include <string>

#include "quicksand/types.hpp"

namespace qs {

class System;

class Control {
 public:
  virtual ~Control() = default;
  // Called once at the start of each step, before the particles drift with
  // the step's old cell: set L for this step and deform the cell by it. It
  // may read the cell and the last force evaluation (contact stress), not
  // the particles' positions or velocities (the step moves them next).
  virtual void apply(System& system) = 0;
  // For controls with a target (the stress servo): is it reached and held?
  virtual bool converged() const { return false; }
  // Asked before the step's apply(): whether the control reads the state
  // the coming step leaves (its next apply reads the contact stress), or
  // may report converged() after it, when its caller reads it. Unless a
  // control says otherwise.
  virtual bool reads_state_next() const { return true; }
  virtual std::string describe() const = 0;
};

// "none": the cell is fixed (contact-level tests, relaxation).
class FixedCell final : public Control {
 public:
  void apply(System& system) override;
  bool reads_state_next() const override { return false; }
  std::string describe() const override { return "none"; }
};

}  // namespace qs

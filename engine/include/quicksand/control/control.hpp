// A control is the loading of a run: each step it sets the cell's velocity
// gradient L and moves the cell. One control per run; runs chain through
// their samples. A new loading is one class with this interface, its
// `name`, `description`, `Settings` and `static Settings read(JsonReader&)`
// (its keys of the run config's `control` object), a constructor from its
// settings and the run's first state, and one entry in control/registry.hpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "quicksand/measure/series_column.hpp"
#include "quicksand/types.hpp"

namespace qs {

class CheckpointGroup;
class System;

class Control {
 public:
  virtual ~Control() = default;
  // Called once at the start of each step, before the particles drift with
  // the step's old cell: set L for this step and deform the cell by it. It
  // may read the cell and the last force evaluation (contact stress), not
  // the particles' positions or velocities (the step moves them next).
  virtual void apply(System& system) = 0;
  // Asked before the step's apply(): whether the control reads the state
  // the coming step leaves (its next apply reads the contact stress), or
  // may report converged() or finished() after it. Unless it says otherwise.
  virtual bool reads_state_next() const { return true; }

  // Called after each step whose state is complete (the control asked to
  // read it, or the run measured it): a control that decides on the state a
  // step left (a reversal at a stress limit) does so here.
  virtual void after_step(const System&) {}
  // Whether the state the last step left is a point of the loading the
  // series must hold (a reversal), whatever its output spacing.
  virtual bool marks_state() const { return false; }

  // For controls with a target (the stress servo): is it reached and held?
  // (A run stops on it with stop.converged.)
  virtual bool converged() const { return false; }
  // The loading's own end (a cyclic test that liquefied or ran its cycles,
  // a drained test at its end strain): the run stops there.
  virtual bool finished() const { return false; }
  // Whether the loading keeps the cell's volume (the run checks it, to
  // round-off).
  virtual bool keeps_volume() const { return false; }
  // The cell the coming step will give, when the control knows it in
  // advance (a prescribed strain path): the run then knows which steps
  // reach an output's strain without measuring every step.
  virtual std::optional<Mat3> next_cell(const System&) const { return std::nullopt; }

  // What the control adds to every row of the run's series (e.g. the cycle
  // number): columns (names and units) fixed for the run, values at each output.
  virtual std::vector<SeriesColumn> series_columns() const { return {}; }
  virtual std::vector<double> series_values() const { return {}; }
  // Its state in a checkpoint, and back: a resumed run continues exactly.
  virtual void save(CheckpointGroup&) const {}
  virtual void restore(const CheckpointGroup&) {}

  virtual std::string describe() const = 0;
};

}  // namespace qs

// The loop of `dem run`: from the run's state at its start (a sample's or a
// checkpoint's) step by step to its stop, recording the series' rows on the
// output schedule, the snapshots at their strains, a checkpoint every
// checkpoint.every_seconds, and one on a stop signal.
#pragma once
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "quicksand/control/control.hpp"
#include "quicksand/files/checkpoint.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/files/series.hpp"
#include "quicksand/files/snapshot.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/measurement.hpp"
#include "quicksand/output_schedule.hpp"
#include "quicksand/progress.hpp"
#include "quicksand/run.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

// What a run steps and records into.
struct RunState {
  System system;
  Series series;
  std::vector<Snapshot> snapshots;
  RunProgress progress;
  std::unique_ptr<Control> control;
  std::vector<std::unique_ptr<Measurement>> measurements;  // the config's, beyond the standard columns
};

// Where the loop writes its checkpoints and how it reports.
struct RunLoopSettings {
  const RunConfig& config;
  int threads;
  std::string checkpoint;  // the checkpoint's path
  bool quiet;
  std::string label;       // of the progress line
};

class RunLoop {
 public:
  // Records the start (a fresh run's first row; a resumed one continues its
  // schedule), takes the snapshots due, and checks there is room for the
  // first checkpoint (the output is larger still).
  RunLoop(RunState& state, Stepper& stepper, const RunLoopSettings& settings, bool resuming, RunTimes& times);

  // Steps to the stop, the last state recorded: 0. On a stop signal, writes
  // a checkpoint and says so: 128 + the signal.
  int run();

  // The run file of the state now, with the run's wall time so far.
  RunFile run_file() const;

 private:
  bool reached_stop() const;
  int stop_on_signal();
  // Whether the strain after the coming step may reach `threshold`.
  bool may_reach(double threshold) const;
  // Whether anything measures after the coming step (a checkpoint too).
  bool measured_after(bool checkpoint_after) const;
  double current_eps_dev() const;
  void take_due_snapshots();
  std::vector<double> extra_values() const;
  Observables append_row();  // the state now, checked, onto the series
  void record_row();         // a scheduled row, with the progress line
  void save_checkpoint();
  void save_periodic_checkpoint();
  double wall_seconds() const;

  RunState& s_;
  System& sys_;
  Stepper& stepper_;  // the run's: it steps sys_
  const RunLoopSettings settings_;
  const StopSettings& stop_;
  RunTimes& times_;
  OutputSchedule schedule_;
  const double v0_;  // the reference cell's volume
  double eps_dev_ = 0.0;
  Progress progress_;
  double last_checkpoint_ = 0.0;
};

}  // namespace qs

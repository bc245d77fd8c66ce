#include "quicksand/run_loop.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "quicksand/io/atomic_file.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/stop_signals.hpp"

namespace qs {

namespace {

void check_sane(const Observables& o, const System& s, const GuardSettings& guards) {
  if (!std::isfinite(o.p) || !std::isfinite(o.q) || !std::isfinite(o.kinetic_energy) || !o.stress.allFinite())
    throw Error("run: non-finite stress or energy at step " + std::to_string(o.step) +
                " (time step too large or particles overlapping badly)");
  const NeighborList& nl = s.neighbors;
  const std::vector<double>& overlap = s.pair_results().overlap;
  const double limit = guards.max_overlap_fraction;
  for (std::size_t c = 0; c < nl.size(); ++c) {
    const double r = std::min(s.particles.radius[nl.first[c]], s.particles.radius[nl.second[c]]);
    if (overlap[c] > limit * r)
      throw Error("run: particles " + std::to_string(nl.first[c]) + " and " + std::to_string(nl.second[c]) +
                  " overlap by " + std::to_string(overlap[c] / r) + " of the radius at step " +
                  std::to_string(o.step) + ", p' " + std::to_string(o.p / 1e3) + " kPa (limit " +
                  std::to_string(limit) + ", guards.max_overlap_fraction)");
  }
}

}  // namespace

RunLoop::RunLoop(RunState& state, Stepper& stepper, const RunLoopSettings& settings, bool resuming,
                 RunTimes& times)
    : s_(state),
      sys_(state.system),
      stepper_(stepper),
      settings_(settings),
      stop_(settings.config.stop),
      times_(times),
      schedule_(settings.config.output),
      v0_(Cell(state.progress.h_reference).volume()),
      progress_(settings.quiet, settings.label) {
  if (resuming) {
    schedule_.set_next(s_.progress.next_output);
  } else {
    append_row();
  }
  eps_dev_ = current_eps_dev();
  take_due_snapshots();
  last_checkpoint_ = progress_.elapsed_seconds();
  s_.progress.next_output = schedule_.next();
  require_room(settings_.checkpoint,
               run_file_bytes(RunFile{sys_, s_.series, s_.snapshots, settings_.config, settings_.threads,
                                      s_.progress.wall_seconds},
                              &s_.progress, s_.control.get())
                   .size(),
               "its first checkpoint");
}

int RunLoop::run() {
  bool recorded_last = true;
  set_stepping(true);
  while (!reached_stop()) {
    // (A signal after a step that left its state incomplete: the next one is complete.)
    if (stop_requested() && sys_.complete()) return stop_on_signal();
    const bool checkpoint_after = settings_.config.checkpoint.every_seconds > 0 &&
                                  progress_.elapsed_seconds() - last_checkpoint_ >=
                                      settings_.config.checkpoint.every_seconds;
    const auto step_started = std::chrono::steady_clock::now();
    stepper_.advance(sys_, *s_.control, measured_after(checkpoint_after));
    times_.stepping += seconds_since(step_started);
    ++times_.steps;
    eps_dev_ = current_eps_dev();
    take_due_snapshots();
    recorded_last = schedule_.due(sys_.step, eps_dev_) || s_.control->marks_state();
    if (recorded_last) record_row();
    if (checkpoint_after) save_periodic_checkpoint();
  }
  if (!recorded_last) append_row();  // (the state it stopped at)
  progress_.finish();
  return 0;
}

RunFile RunLoop::run_file() const {
  return RunFile{sys_, s_.series, s_.snapshots, settings_.config, settings_.threads, wall_seconds()};
}

bool RunLoop::reached_stop() const {
  const Control& control = *s_.control;
  return (stop_.eps_dev && eps_dev_ >= *stop_.eps_dev) ||
         (stop_.steps && sys_.step >= static_cast<std::uint64_t>(*stop_.steps)) ||
         (stop_.time && sys_.time >= *stop_.time) || (stop_.converged && control.converged()) || control.finished();
}

int RunLoop::stop_on_signal() {
  save_checkpoint();
  progress_.finish();
  std::fprintf(stderr, "dem run: stopped by %s at step %llu; checkpoint %s written (continue with --resume)\n",
               stop_signal_name(), static_cast<unsigned long long>(sys_.step), settings_.checkpoint.c_str());
  return 128 + stop_signal();
}

// A loading that knows the coming cell (a prescribed strain path) says it
// exactly; for any other every step may.
bool RunLoop::may_reach(double threshold) const {
  if (stop_.converged) return true;
  const std::optional<Mat3> next = s_.control->next_cell(sys_);
  return !next || deviatoric_strain(log_strain(*next, s_.progress.h_reference)) >= threshold;
}

bool RunLoop::measured_after(bool checkpoint_after) const {
  if (checkpoint_after || stop_requested()) return true;
  const std::uint64_t next_step = sys_.step + 1;
  if (stop_.steps && next_step >= static_cast<std::uint64_t>(*stop_.steps)) return true;
  if (stop_.time && sys_.time + sys_.dt >= *stop_.time) return true;
  const std::optional<bool> output = schedule_.due_at_step(next_step);
  if (output ? *output : may_reach(schedule_.next())) return true;
  const std::vector<double>& snapshot_at = settings_.config.snapshots.at_eps_dev;
  if (s_.snapshots.size() < snapshot_at.size() && may_reach(snapshot_at[s_.snapshots.size()])) return true;
  return stop_.eps_dev && may_reach(*stop_.eps_dev);
}

double RunLoop::current_eps_dev() const {
  return deviatoric_strain(log_strain(sys_.cell.h(), s_.progress.h_reference));
}

void RunLoop::take_due_snapshots() {
  const std::vector<double>& snapshot_at = settings_.config.snapshots.at_eps_dev;
  while (s_.snapshots.size() < snapshot_at.size() && eps_dev_ >= snapshot_at[s_.snapshots.size()]) {
    const auto t0 = std::chrono::steady_clock::now();
    s_.snapshots.push_back(take_snapshot(sys_, eps_dev_, coordination(sys_).RF));
    times_.snapshots_seconds += seconds_since(t0);
    ++times_.snapshots;
  }
}

// The loading's columns, then the measurements'.
std::vector<double> RunLoop::extra_values() const {
  std::vector<double> v = s_.control->series_values();
  for (const auto& m : s_.measurements)
    for (double x : m->values(sys_)) v.push_back(x);
  return v;
}

void RunLoop::record_row() {
  const auto row_started = std::chrono::steady_clock::now();
  ++times_.rows;
  const Observables o = append_row();
  if (s_.control->keeps_volume() && std::abs(sys_.cell.volume() / v0_ - 1.0) > 1e-10)
    throw Error("run: cell volume drifted by " + std::to_string(sys_.cell.volume() / v0_ - 1.0) +
                " under a constant-volume control at step " + std::to_string(sys_.step));
  double fraction = -1.0;
  if (stop_.eps_dev && *stop_.eps_dev > 0)
    fraction = eps_dev_ / *stop_.eps_dev;
  else if (stop_.steps && *stop_.steps > 0)
    fraction = static_cast<double>(sys_.step) / static_cast<double>(*stop_.steps);
  progress_.update(sys_.step, eps_dev_, o.p, o.q, o.coord.RF, fraction);
  times_.rows_seconds += seconds_since(row_started);
}

Observables RunLoop::append_row() {
  const Observables o = observe(sys_, s_.progress.h_reference);
  check_sane(o, sys_, settings_.config.guards);
  s_.series.append(o, extra_values());
  return o;
}

void RunLoop::save_checkpoint() {
  const auto t0 = std::chrono::steady_clock::now();
  s_.progress.next_output = schedule_.next();
  write_checkpoint(settings_.checkpoint, run_file(), s_.progress, *s_.control);
  times_.checkpoints_seconds += seconds_since(t0);
  ++times_.checkpoints;
}

// A periodic checkpoint that cannot be written (a full disk) keeps the
// previous one and the run goes on: its state is still in memory, and
// space freed meanwhile lets the next checkpoint or the output through.
void RunLoop::save_periodic_checkpoint() {
  try {
    save_checkpoint();
  } catch (const Error& e) {
    progress_.finish();
    std::fprintf(stderr, "dem run: warning: checkpoint not written at step %llu (%s); %s; the run goes on\n",
                 static_cast<unsigned long long>(sys_.step), e.what(),
                 std::filesystem::exists(settings_.checkpoint) ? "the previous checkpoint is kept"
                                                               : "no checkpoint yet");
  }
  last_checkpoint_ = progress_.elapsed_seconds();
}

double RunLoop::wall_seconds() const { return s_.progress.wall_seconds + progress_.elapsed_seconds(); }

}  // namespace qs

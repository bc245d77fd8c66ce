#include "quicksand/run.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "quicksand/control/registry.hpp"
#include "quicksand/io/atomic_file.hpp"
#include "quicksand/files/checkpoint.hpp"
#include "quicksand/io/output_lock.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/job_log.hpp"
#include "quicksand/measure/registry.hpp"
#include "quicksand/run_end_check.hpp"
#include "quicksand/run_loop.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/stop_signals.hpp"

namespace qs {

namespace {

// Before any work, for the output and its checkpoint: neither is an input,
// each is a regular file or absent; then the lock (the directory writable,
// one writer) and the removal of this output's dead temporaries.
std::unique_ptr<OutputLock> guard_outputs(const RunOptions& opt, const std::string& checkpoint) {
  if (!opt.sample_path.empty()) require_regular_input(opt.sample_path, "sample");
  check_output_directory(opt.output_path);
  for (const std::string& out : {opt.output_path, checkpoint, lock_path(opt.output_path)}) {
    require_not_an_input(out, opt.config_path, "the config");
    if (!opt.sample_path.empty()) require_not_an_input(out, opt.sample_path, "the sample");
  }
  for (const std::string& out : {opt.output_path, checkpoint}) require_replaceable_output(out);
  auto lock = std::make_unique<OutputLock>(opt.output_path);
  for (const std::string& out : {opt.output_path, checkpoint})
    lock->remove_stale_temporaries(out, {opt.config_path, opt.sample_path});
  return lock;
}

// The state the run starts from: its checkpoint's when resumed, else the
// sample's at step 0 with its loading from there.
RunState start_state(std::optional<ResumedRun>& resumed, std::optional<System>& sample,
                     const std::optional<SampleIdentity>& sample_id, const RunConfig& cfg) {
  RunState state;
  if (resumed) {
    state.system = std::move(resumed->system);
    state.series = std::move(resumed->series);
    state.snapshots = std::move(resumed->snapshots);
    state.progress = resumed->progress;
    state.control = std::move(resumed->control);
    resumed.reset();
  } else {
    if (!sample) throw Error("run: --sample is required");
    state.system = std::move(*sample);
    state.system.step = 0;
    state.system.time = 0.0;
    state.progress.h_reference = state.system.cell.h();
    state.progress.sample_digest = sample_id->digest;
    state.control = cfg.control.make(LoadingStart{state.system, state.progress.h_reference, 0});
  }
  sample.reset();
  return state;
}

// The series' columns beyond the standard ones: the loading's, then the
// measurements the config asks for.
void add_measurements(RunState& state, const RunConfig& cfg) {
  std::vector<SeriesColumn> extra_columns = state.control->series_columns();
  for (const std::string& name : cfg.measure) {
    state.measurements.push_back(make_measurement(name));
    for (const SeriesColumn& column : state.measurements.back()->columns()) extra_columns.push_back(column);
  }
  state.series.set_extra_columns(extra_columns);  // (a resumed series keeps its rows)
}

// The output, and then no checkpoint: the run is complete.
void write_output(const std::string& output, const std::string& checkpoint, const RunFile& file) {
  try {
    write_run_file(output, file);
  } catch (const Error& e) {
    if (!std::filesystem::exists(checkpoint)) throw;
    throw Error(std::string(e.what()) + "; the checkpoint " + checkpoint +
                " is kept: free space and continue with --resume");
  }
  std::remove(checkpoint.c_str());
}

}  // namespace

int run_command(const RunOptions& opt) {
  const auto started = std::chrono::steady_clock::now();
  RunTimes times;
  set_stepping(false);
  const std::string checkpoint = checkpoint_path(opt.output_path);
  require_regular_input(opt.config_path, "config");
  const RunConfig cfg = read_run_config(opt.config_path);
  const int threads = opt.threads.value_or(cfg.engine.threads);
  omp_set_num_threads(threads);
  const std::unique_ptr<OutputLock> lock = guard_outputs(opt, checkpoint);
  remember_lock_for_signals(lock->path());

  // One Stepper for the run: it evaluates the loaded state's forces and
  // steps it (its balance and timers carry through).
  Stepper stepper;
  // The sample, when given: a fresh start's state, and what a checkpoint's
  // run must have started from.
  std::optional<System> sample;
  std::optional<SampleIdentity> sample_id;
  if (!opt.sample_path.empty()) {
    sample = load_sample(opt.sample_path, cfg.engine, stepper);
    sample_id = SampleIdentity{opt.sample_path, state_digest(*sample)};
  }
  std::optional<ResumedRun> resumed;
  if (!opt.restart && (opt.resume || opt.resume_if_matching))
    resumed = resume_from_checkpoint(checkpoint, cfg, sample_id, stepper,
                                     opt.resume ? RefusedCheckpoint::fail : RefusedCheckpoint::start_from_sample);
  const bool resuming = resumed.has_value();
  RunState state = start_state(resumed, sample, sample_id, cfg);
  System& sys = state.system;
  require_reachable_end(cfg, sys, *state.control, state.progress.h_reference);
  add_measurements(state, cfg);
  const JobLog log("dem run", opt.quiet, started);
  log.start(describe_run(opt, cfg, sys, *state.control, threads, resuming));

  const RunLoopSettings settings{cfg, threads, checkpoint, opt.quiet,
                                 std::filesystem::path(opt.output_path).stem().string()};
  RunLoop loop(state, stepper, settings, resuming, times);
  if (opt.times) stepper.phases.reset(static_cast<std::size_t>(threads));
  if (const int stopped_by_signal = loop.run()) return stopped_by_signal;
  const auto write_started = std::chrono::steady_clock::now();
  write_output(opt.output_path, checkpoint, loop.run_file());
  log.done(describe_run_end(opt, sys, state.series, state.snapshots.size()));
  if (opt.times) {
    times.final_write = seconds_since(write_started);
    times.total = seconds_since(started);
    times.particles = sys.particles.size();
    times.phases = stepper.phases;
    *opt.times = times;
  }
  return 0;
}

}  // namespace qs

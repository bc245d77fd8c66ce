#include "quicksand/run.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

#include <unistd.h>

#include "quicksand/control/registry.hpp"
#include "quicksand/measure/registry.hpp"
#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/checkpoint.hpp"
#include "quicksand/io/output_lock.hpp"
#include "quicksand/io/sample.hpp"
#include "quicksand/io/series.hpp"
#include "quicksand/io/snapshot.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/job_log.hpp"
#include "quicksand/progress.hpp"
#include "quicksand/run_end_check.hpp"
#include "quicksand/version.hpp"

namespace qs {

namespace {

std::atomic<int> g_signal{0};
// Set once the run steps: before it there is nothing to checkpoint, and a
// signal ends the command at once (a slow or stuck read cannot hold it).
std::atomic<bool> g_stepping{false};
char g_lock_path[4096] = {};

extern "C" void on_stop_signal(int sig) {
  if (g_stepping.load()) {
    g_signal = sig;
    return;
  }
  static const char msg[] = "dem run: stopped by a signal before the first step (nothing to checkpoint yet)\n";
  (void)!::write(STDERR_FILENO, msg, sizeof(msg) - 1);
  if (g_lock_path[0]) ::unlink(g_lock_path);  // (held by us: no one else removes it)
  ::_exit(128 + sig);
}

void remember_lock_for_signals(const std::string& path) {
  if (path.size() < sizeof(g_lock_path)) std::memcpy(g_lock_path, path.c_str(), path.size() + 1);
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

// When to record a row of the series: every N steps, or every so much
// deviatoric strain (finer over the start of the run, where RF moves fast).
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

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // (no SA_RESTART: a slow read returns instead of resuming)
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

bool stop_requested() { return g_signal.load() != 0; }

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

}  // namespace

int run_command(const RunOptions& opt) {
  const auto started = std::chrono::steady_clock::now();
  RunTimes times;
  const auto since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  g_stepping = false;
  const std::string checkpoint = checkpoint_path(opt.output_path);
  require_regular_input(opt.config_path, "config");
  const RunConfig cfg = read_run_config(opt.config_path);
  const int threads = opt.threads.value_or(cfg.engine.threads);
  omp_set_num_threads(threads);
  const std::unique_ptr<OutputLock> lock = guard_outputs(opt, checkpoint);
  remember_lock_for_signals(lock->path());

  // The sample, when given: a fresh start's state, and what a checkpoint's
  // run must have started from.
  std::optional<System> sample;
  std::optional<SampleIdentity> sample_id;
  if (!opt.sample_path.empty()) {
    sample = load_sample(opt.sample_path, cfg.engine);
    sample_id = SampleIdentity{opt.sample_path, state_digest(*sample)};
  }
  std::optional<ResumedRun> resumed;
  if (!opt.restart && (opt.resume || opt.resume_if_matching))
    resumed = resume_from_checkpoint(checkpoint, cfg, sample_id,
                                     opt.resume ? RefusedCheckpoint::fail : RefusedCheckpoint::start_from_sample);
  const bool resuming = resumed.has_value();
  System sys;
  Series series;
  std::vector<Snapshot> snapshots;
  RunProgress rp;
  std::unique_ptr<Control> control;
  if (resuming) {
    sys = std::move(resumed->system);
    series = std::move(resumed->series);
    snapshots = std::move(resumed->snapshots);
    rp = resumed->progress;
    control = std::move(resumed->control);
    resumed.reset();
  } else {
    if (!sample) throw Error("run: --sample is required");
    sys = std::move(*sample);
    sys.step = 0;
    sys.time = 0.0;
    rp.h_reference = sys.cell.h();
    rp.sample_digest = sample_id->digest;
    control = cfg.control.make(LoadingStart{sys, rp.h_reference, 0});
  }
  sample.reset();
  require_reachable_end(cfg, sys, *control, rp.h_reference);
  // The series' columns beyond the standard ones: the loading's, then the
  // measurements the config asks for.
  std::vector<std::unique_ptr<Measurement>> measurements;
  std::vector<SeriesColumn> extra_columns = control->series_columns();
  for (const std::string& name : cfg.measure) {
    measurements.push_back(make_measurement(name));
    for (const SeriesColumn& column : measurements.back()->columns()) extra_columns.push_back(column);
  }
  series.set_extra_columns(extra_columns);  // (a resumed series keeps its rows)
  const JobLog log("dem run", opt.quiet, started);
  log.start(describe_run(opt, cfg, sys, *control, threads, resuming));
  const auto extra_values = [&]() {
    std::vector<double> v = control->series_values();
    for (const auto& m : measurements)
      for (double x : m->values(sys)) v.push_back(x);
    return v;
  };

  OutputSchedule schedule(cfg.output);
  if (resuming)
    schedule.set_next(rp.next_output);
  else {
    const Observables first = observe(sys, rp.h_reference);
    check_sane(first, sys, cfg.guards);
    series.append(first, extra_values());
  }
  const std::vector<double>& snapshot_at = cfg.snapshots.at_eps_dev;
  auto take_due_snapshots = [&](double eps_dev) {
    while (snapshots.size() < snapshot_at.size() && eps_dev >= snapshot_at[snapshots.size()]) {
      const auto t0 = std::chrono::steady_clock::now();
      snapshots.push_back(take_snapshot(sys, eps_dev, coordination(sys).RF));
      times.snapshots_seconds += since(t0);
      ++times.snapshots;
    }
  };
  auto current_eps_dev = [&]() { return deviatoric_strain(log_strain(sys.cell.h(), rp.h_reference)); };
  double eps_dev = current_eps_dev();
  take_due_snapshots(eps_dev);

  const double v0 = Cell(rp.h_reference).volume();
  Progress progress(opt.quiet, std::filesystem::path(opt.output_path).stem().string());
  double last_checkpoint = progress.elapsed_seconds();
  const auto run_file = [&](double wall) { return RunFile{sys, series, snapshots, cfg, threads, wall}; };
  // Before the first step: room for the first checkpoint (the output is
  // larger still), measured on the checkpoint this state would make.
  {
    rp.next_output = schedule.next();
    require_room(checkpoint, run_file_bytes(run_file(rp.wall_seconds), &rp, control.get()).size(),
                 "its first checkpoint");
  }
  auto save_checkpoint = [&]() {
    const auto t0 = std::chrono::steady_clock::now();
    rp.next_output = schedule.next();
    write_checkpoint(checkpoint, run_file(rp.wall_seconds + progress.elapsed_seconds()), rp, *control);
    times.checkpoints_seconds += since(t0);
    ++times.checkpoints;
  };
  if (opt.times) sys.stepper().phases.reset(static_cast<std::size_t>(threads));

  const StopSettings& stop = cfg.stop;
  // Whether the strain after the coming step reaches a threshold. A loading
  // that knows the coming cell (a prescribed strain path) says it exactly;
  // for any other every step may.
  const auto may_reach = [&](double threshold) {
    if (stop.converged) return true;
    const std::optional<Mat3> next = control->next_cell(sys);
    return !next || deviatoric_strain(log_strain(*next, rp.h_reference)) >= threshold;
  };
  // Whether anything measures after the coming step (a checkpoint too).
  const auto measured_after = [&](bool checkpoint_after) {
    if (checkpoint_after || stop_requested()) return true;
    const std::uint64_t next_step = sys.step + 1;
    if (stop.steps && next_step >= static_cast<std::uint64_t>(*stop.steps)) return true;
    if (stop.time && sys.time + sys.dt >= *stop.time) return true;
    const std::optional<bool> output = schedule.due_at_step(next_step);
    if (output ? *output : may_reach(schedule.next())) return true;
    if (snapshots.size() < snapshot_at.size() && may_reach(snapshot_at[snapshots.size()])) return true;
    return stop.eps_dev && may_reach(*stop.eps_dev);
  };
  bool recorded_last = true;
  g_stepping = true;
  while (true) {
    const bool done = (stop.eps_dev && eps_dev >= *stop.eps_dev) ||
                      (stop.steps && sys.step >= static_cast<std::uint64_t>(*stop.steps)) ||
                      (stop.time && sys.time >= *stop.time) || (stop.converged && control->converged()) ||
                      control->finished();
    if (done) break;
    // (A signal after a step that left its state incomplete: the next one is complete.)
    if (stop_requested() && sys.complete()) {
      save_checkpoint();
      progress.finish();
      std::fprintf(stderr, "dem run: stopped by %s at step %llu; checkpoint %s written (continue with --resume)\n",
                   signal_name(g_signal.load()), static_cast<unsigned long long>(sys.step), checkpoint.c_str());
      return 128 + g_signal.load();
    }
    const bool checkpoint_after = cfg.checkpoint.every_seconds > 0 &&
                                  progress.elapsed_seconds() - last_checkpoint >= cfg.checkpoint.every_seconds;
    const auto step_started = std::chrono::steady_clock::now();
    sys.advance(*control, measured_after(checkpoint_after));
    times.stepping += since(step_started);
    ++times.steps;
    eps_dev = current_eps_dev();
    take_due_snapshots(eps_dev);
    recorded_last = schedule.due(sys.step, eps_dev) || control->marks_state();
    if (recorded_last) {
      const auto row_started = std::chrono::steady_clock::now();
      ++times.rows;
      const Observables o = observe(sys, rp.h_reference);
      check_sane(o, sys, cfg.guards);
      series.append(o, extra_values());
      if (control->keeps_volume() && std::abs(sys.cell.volume() / v0 - 1.0) > 1e-10)
        throw Error("run: cell volume drifted by " + std::to_string(sys.cell.volume() / v0 - 1.0) +
                    " under a constant-volume control at step " + std::to_string(sys.step));
      double fraction = -1.0;
      if (stop.eps_dev && *stop.eps_dev > 0) fraction = eps_dev / *stop.eps_dev;
      else if (stop.steps && *stop.steps > 0) fraction = static_cast<double>(sys.step) / static_cast<double>(*stop.steps);
      progress.update(sys.step, eps_dev, o.p, o.q, o.coord.RF, fraction);
      times.rows_seconds += since(row_started);
    }
    if (checkpoint_after) {
      // A periodic checkpoint that cannot be written (a full disk) keeps the
      // previous one and the run goes on: its state is still in memory, and
      // space freed meanwhile lets the next checkpoint or the output through.
      try {
        save_checkpoint();
      } catch (const Error& e) {
        progress.finish();
        std::fprintf(stderr, "dem run: warning: checkpoint not written at step %llu (%s); %s; the run goes on\n",
                     static_cast<unsigned long long>(sys.step), e.what(),
                     std::filesystem::exists(checkpoint) ? "the previous checkpoint is kept" : "no checkpoint yet");
      }
      last_checkpoint = progress.elapsed_seconds();
    }
  }
  if (!recorded_last) {
    const Observables o = observe(sys, rp.h_reference);
    check_sane(o, sys, cfg.guards);
    series.append(o, extra_values());
  }
  progress.finish();
  const auto write_started = std::chrono::steady_clock::now();
  try {
    write_run_file(opt.output_path, run_file(rp.wall_seconds + progress.elapsed_seconds()));
  } catch (const Error& e) {
    if (!std::filesystem::exists(checkpoint)) throw;
    throw Error(std::string(e.what()) + "; the checkpoint " + checkpoint +
                " is kept: free space and continue with --resume");
  }
  std::remove(checkpoint.c_str());
  log.done(describe_run_end(opt, sys, series, snapshots.size()));
  if (opt.times) {
    times.final_write = since(write_started);
    times.total = since(started);
    times.particles = sys.particles.size();
    times.phases = sys.stepper().phases;
    *opt.times = times;
  }
  return 0;
}

}  // namespace qs

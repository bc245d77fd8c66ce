#include "quicksand/run.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "quicksand/control/registry.hpp"
#include "quicksand/measure/registry.hpp"
#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/sample.hpp"
#include "quicksand/io/series.hpp"
#include "quicksand/io/snapshot.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/progress.hpp"
#include "quicksand/version.hpp"

namespace qs {

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_stop_signal(int sig) { g_signal = sig; }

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

// What a run needs besides the system and its control to continue exactly.
struct RunProgress {
  Mat3 h_reference = Mat3::Identity();  // strains are measured from here
  double next_output = 0.0;
  double wall_seconds = 0.0;
  std::uint64_t sample_digest = 0;  // of the state the run started from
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

void write_run_like(const std::string& path, const System& s, const Series& series,
                    const std::vector<Snapshot>& snapshots, const RunConfig& cfg, int threads, double wall,
                    const RunProgress* progress, const Control& control) {
  h5::MemoryFile file;
  {
    h5::write_attr(file, "config", cfg.text);
    h5::write_attr(file, "engine_version", std::string(engine_version()));
    h5::write_attr(file, "threads", static_cast<std::int64_t>(threads));
    h5::write_attr(file, "wall_seconds", wall);
    {
      h5::Handle g = h5::create_group(file, "series");
      series.write(g);
    }
    {
      h5::Handle g = h5::create_group(file, "final");
      write_state(g, s, cfg.text);
    }
    if (!snapshots.empty()) {
      h5::Handle g = h5::create_group(file, "snapshots");
      for (std::size_t k = 0; k < snapshots.size(); ++k) {
        write_snapshot(g, snapshot_name(k), snapshots[k]);
      }
    }
    if (progress) {
      h5::Handle g = h5::create_group(file, "resume");
      h5::write_mat3(g, "h_reference", progress->h_reference);
      h5::write_attr(g, "next_output", progress->next_output);
      h5::write_attr(g, "sample_digest", static_cast<std::int64_t>(progress->sample_digest));
      h5::Handle c = h5::create_group(g, "control");
      control.save(c);
    }
  }
  write_file_atomically(path, file.bytes());
}

// Why a checkpoint is not this run's (another config, or another starting
// sample when one is given), or nothing when it is.
std::optional<std::string> other_runs_checkpoint(const std::string& checkpoint, const RunConfig& cfg,
                                                 const std::string& sample_path) {
  h5::Handle file = h5::open_file(checkpoint);
  if (h5::read_attr_string(file, "config") != cfg.text) return checkpoint + " was written with a different config";
  h5::Handle rg = h5::open_group(file, "resume");
  if (!h5::has_attr(rg, "sample_digest") || !h5::exists(rg, "control"))
    return checkpoint + " was written by an older engine";
  if (!sample_path.empty() && static_cast<std::uint64_t>(h5::read_attr_int(rg, "sample_digest")) !=
                                  state_digest(load_sample(sample_path, cfg.engine)))
    return checkpoint + " was written from another sample than " + sample_path;
  return std::nullopt;
}

}  // namespace

void install_stop_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

bool stop_requested() { return g_signal.load() != 0; }

int run_command(const RunOptions& opt) {
  const auto started = std::chrono::steady_clock::now();
  RunTimes times;
  const auto since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const RunConfig cfg = read_run_config(opt.config_path);
  const int threads = opt.threads.value_or(cfg.engine.threads);
  omp_set_num_threads(threads);
  const std::string checkpoint = opt.output_path + ".checkpoint";
  // Before any work: an output never overwrites an input.
  check_output_directory(opt.output_path);
  for (const std::string& out : {opt.output_path, checkpoint}) {
    require_not_an_input(out, opt.config_path, "the config");
    if (!opt.sample_path.empty()) require_not_an_input(out, opt.sample_path, "the sample");
    remove_stale_temporaries(out);
  }

  System sys;
  Series series;
  std::vector<Snapshot> snapshots;
  RunProgress rp;
  bool resuming = false;
  if ((opt.resume || opt.resume_if_matching) && std::filesystem::exists(checkpoint)) {
    const std::optional<std::string> other = other_runs_checkpoint(checkpoint, cfg, opt.sample_path);
    if (!other)
      resuming = true;
    else if (opt.resume)
      throw Error("resume: " + *other + " (delete it to start the run over)");
    else
      std::fprintf(stderr, "dem run: %s; starting from the sample\n", other->c_str());
  }
  std::unique_ptr<Control> control;
  if (resuming) {
    sys = load_sample(checkpoint, cfg.engine);
    h5::Handle file = h5::open_file(checkpoint);
    h5::Handle sg = h5::open_group(file, "series");
    series.read(sg);
    if (h5::exists(file, "snapshots")) {
      h5::Handle snaps = h5::open_group(file, "snapshots");
      for (std::size_t k = 0;; ++k) {
        const std::string name = snapshot_name(k);
        if (!h5::exists(snaps, name)) break;
        h5::Handle g = h5::open_group(snaps, name);
        snapshots.push_back(read_snapshot(g));
      }
    }
    h5::Handle rg = h5::open_group(file, "resume");
    rp.h_reference = h5::read_mat3(rg, "h_reference");
    rp.next_output = h5::read_attr_double(rg, "next_output");
    rp.sample_digest = static_cast<std::uint64_t>(h5::read_attr_int(rg, "sample_digest"));
    rp.wall_seconds = h5::read_attr_double(file, "wall_seconds");
    // The loading from the run's first cell, then its own state.
    control = cfg.control.make(LoadingStart{sys, rp.h_reference, 0});
    h5::Handle cg = h5::open_group(rg, "control");
    control->restore(cg);
  } else {
    if (opt.sample_path.empty()) throw Error("run: --sample is required");
    sys = load_sample(opt.sample_path, cfg.engine);
    sys.step = 0;
    sys.time = 0.0;
    rp.h_reference = sys.cell.h();
    rp.sample_digest = state_digest(sys);
    control = cfg.control.make(LoadingStart{sys, rp.h_reference, 0});
  }
  // The series' columns beyond the standard ones: the loading's, then the
  // measurements the config asks for.
  std::vector<std::unique_ptr<Measurement>> measurements;
  std::vector<std::string> extra_names = control->series_names();
  for (const std::string& name : cfg.measure) {
    measurements.push_back(make_measurement(name));
    for (const std::string& column : measurements.back()->columns()) extra_names.push_back(column);
  }
  if (!resuming) series.set_extra_columns(extra_names);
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
  auto save_checkpoint = [&]() {
    const auto t0 = std::chrono::steady_clock::now();
    rp.next_output = schedule.next();
    write_run_like(checkpoint, sys, series, snapshots, cfg, threads, rp.wall_seconds + progress.elapsed_seconds(),
                   &rp, *control);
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
      std::fprintf(stderr, "dem run: stopped by signal at step %llu; checkpoint %s (continue with --resume)\n",
                   static_cast<unsigned long long>(sys.step), checkpoint.c_str());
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
    write_run_like(opt.output_path, sys, series, snapshots, cfg, threads, rp.wall_seconds + progress.elapsed_seconds(),
                   nullptr, *control);
  } catch (const Error& e) {
    if (!std::filesystem::exists(checkpoint)) throw;
    throw Error(std::string(e.what()) + "; the checkpoint " + checkpoint +
                " is kept: free space and continue with --resume");
  }
  std::remove(checkpoint.c_str());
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

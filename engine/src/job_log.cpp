#include "quicksand/job_log.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "quicksand/control/control.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/files/series.hpp"
#include "quicksand/prepare.hpp"
#include "quicksand/run.hpp"
#include "quicksand/system.hpp"

namespace qs {

void JobLog::start(const std::string& what) const {
  if (quiet_) return;
  std::fprintf(stderr, "%s: %s\n", command_.c_str(), what.c_str());
  std::fflush(stderr);
}

void JobLog::done(const std::string& outcome) const {
  if (quiet_) return;
  std::fprintf(stderr, "%s: done in %.1f s wall: %s\n", command_.c_str(), elapsed_seconds(), outcome.c_str());
  std::fflush(stderr);
}

namespace {

std::string threads_text(int threads) { return std::to_string(threads) + (threads == 1 ? " thread" : " threads"); }

std::string stop_text(const StopSettings& stop) {
  std::ostringstream o;
  const char* sep = "";
  if (stop.eps_dev) o << sep << "to eps_dev " << *stop.eps_dev, sep = " or ";
  if (stop.steps) o << sep << "for " << *stop.steps << " steps", sep = " or ";
  if (stop.time) o << sep << "to time " << *stop.time << " s", sep = " or ";
  if (stop.converged) o << sep << "until converged", sep = " or ";
  if (*sep == '\0') o << "until the loading ends";
  return o.str();
}

}  // namespace

std::string describe_run(const RunOptions& options, const RunConfig& config, const System& system,
                         const Control& control, int threads, bool resumed) {
  std::ostringstream o;
  o << options.config_path << ": " << control.describe() << ' ' << stop_text(config.stop);
  if (!config.measure.empty()) {
    o << ", measuring";
    for (const std::string& m : config.measure) o << ' ' << m;
  }
  o << "; ";
  if (resumed)
    o << "resumed at step " << system.step << " from its checkpoint";
  else
    o << "from " << options.sample_path;
  o << " (" << system.particles.size() << " particles) -> " << options.output_path << ", " << threads_text(threads);
  return o.str();
}

std::string describe_run_end(const RunOptions& options, const System& system, const Series& series,
                             std::size_t snapshots) {
  std::ostringstream o;
  o << "step " << system.step << ", " << series.size() << " rows, " << snapshots << " snapshots";
  if (series.size() > 0) o << ", eps_dev " << series.eps_dev.back();
  o << " -> " << options.output_path;
  return o.str();
}

std::string describe_prepare(const std::string& config_path, const std::string& output_path,
                             const PrepareConfig& config, int threads) {
  std::int64_t particles = 0;
  for (std::int64_t n : config.counts) particles += n;
  std::ostringstream o;
  o << config_path << ": " << particles << " particles (" << config.counts.size()
    << " sizes, seed " << config.seed << ") compressed isotropically to p' " << config.mean_stress / 1e3 << " kPa";
  if (config.target_porosity) o << ", target porosity " << *config.target_porosity;
  o << " (" << to_string(config.prepare.protocol) << " compaction, ";
  if (config.prepare.compaction_friction)
    o << "compaction friction " << *config.prepare.compaction_friction;
  else if (config.target_porosity)
    o << "compaction friction calibrated, at most " << config.prepare.max_trials << " trials";
  else
    o << "compaction friction " << config.engine.material.friction;
  o << ") -> " << output_path << ", " << threads_text(threads);
  return o.str();
}

std::string describe_prepare_end(const std::string& output_path, const PrepareResult& result) {
  std::int64_t steps = 0;
  for (const PrepareTrial& t : result.trials) steps += t.steps;
  const PrepareTrial& chosen = result.trials[result.chosen];
  std::ostringstream o;
  o << result.trials.size() << (result.trials.size() == 1 ? " trial, " : " trials, ") << steps
    << " steps; porosity " << chosen.porosity << ", p' " << chosen.mean_stress / 1e3 << " kPa (trial mu_c "
    << chosen.compaction_friction << ") -> " << output_path;
  return o.str();
}

}  // namespace qs

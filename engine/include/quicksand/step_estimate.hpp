// How many steps a job will take, told before it runs: what the workflow
// plans and schedules with and every job prints as it starts
// (`dem estimate`). The one place the engine's step counts are predicted:
// the loadings say how fast their strain grows and how long they take to end
// by themselves (control/registry.hpp), this turns that, the stop criteria
// and the time step into steps.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "quicksand/config/run_config.hpp"

namespace qs {

// The time step a job averages: the fixed one, or for the stiffness method
// a fraction of the Rayleigh time of its smallest sphere in proportion to
// its safety factor, within the method's bounds (a packing that stiffens as
// it is sheared steps shorter than that: the estimate is advice).
double expected_time_step(const EngineSettings& engine, double min_radius);

struct StepEstimate {
  double dt = 0.0;                     // the expected time step (s)
  std::optional<std::uint64_t> steps;  // none: its end cannot be told before it runs
};

// A run from a sample whose smallest sphere has min_radius: the first of its
// stop criteria and its loading's own end.
StepEstimate estimate_run(const RunConfig& config, double min_radius);
// A preparation, all its trials: the gas compression to gas_porosity at
// gas_rate, the servo's compaction from there to the target at its
// max_rate, and the creep under the load, each stage at most max_steps;
// the converged protocol needs about two trials (max_trials at most), the
// arrested one and a fixed friction one.
StepEstimate estimate_prepare(const PrepareConfig& config);

// `dem estimate`: CONFIG (a run's, with its sample or --min-radius; or a
// preparation's) or, with batch, a JSON document of many on a stream.
struct EstimateOptions {
  std::string kind;         // "run" or "prepare"; empty with batch
  std::string config_path;  // or "-" for the batch document on stdin
  std::string sample_path;  // a run's sample (its smallest sphere)
  std::optional<double> min_radius;
  bool batch = false;
};
int estimate_command(const EstimateOptions& options);

}  // namespace qs

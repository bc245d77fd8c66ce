// `dem run`: one loading of a sample (control, stop criteria, output
// schedule), with checkpoints and an exact resume.
#pragma once
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "quicksand/control/control.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/step_phases.hpp"

namespace qs {

// Where a run's wall time went (for `dem bench --workload`).
struct RunTimes {
  std::uint64_t steps = 0, rows = 0, snapshots = 0, checkpoints = 0;
  std::size_t particles = 0;
  double stepping = 0.0, rows_seconds = 0.0, snapshots_seconds = 0.0, checkpoints_seconds = 0.0,
         final_write = 0.0, total = 0.0;
  StepPhases phases;  // of the steps
};

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct RunOptions {
  std::string config_path, sample_path, output_path;
  std::optional<int> threads;
  bool resume = false;              // from the checkpoint; one of another run is an error
  bool resume_if_matching = false;  // from the checkpoint if it is this run's, else from the sample
  bool quiet = false;
  RunTimes* times = nullptr;        // filled in when given
  bool restart = false;             // from the sample, whatever checkpoint there is (it is replaced)
};

int run_command(const RunOptions& options);

}  // namespace qs

// `dem run`: one loading of a sample (control, stop criteria, output
// schedule), with checkpoints and an exact resume.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "quicksand/control/control.hpp"
#include "quicksand/io/config.hpp"

namespace qs {

struct RunOptions {
  std::string config_path, sample_path, output_path;
  std::optional<int> threads;
  bool resume = false;              // from the checkpoint; one of another run is an error
  bool resume_if_matching = false;  // from the checkpoint if it is this run's, else from the sample
  bool quiet = false;
};

int run_command(const RunOptions& options);

// Set by SIGINT/SIGTERM: the run writes a checkpoint and stops.
void install_stop_signals();
bool stop_requested();

}  // namespace qs

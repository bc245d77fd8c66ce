// `dem prepare`: from nothing to an isotropic, equilibrated sample at a target
// porosity, the way Thornton-style studies do it: a random gas is compressed
// isotropically by the stress servo with a compaction friction mu_c (larger
// mu_c, looser packing), then friction is set to the shearing value and the
// sample re-equilibrated at the same stress. mu_c is found automatically.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "quicksand/gas.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

// A prepared sample at rest: kinetic energy below this fraction of the
// elastic energy stored in the contacts (the loosest sample: 2.5e-4).
constexpr double kMaxKineticEnergyRatio = 1e-3;

struct PrepareTrial {
  double compaction_friction = 0.0;
  double porosity = 0.0;
  double compaction_porosity = 0.0;  // before friction is set to the shearing value
  double load_porosity = 0.0;        // when the packing first carried the load (0: never)
  double mean_stress = 0.0;
  double stress_anisotropy = 0.0;  // (s1 - s3) / p
  double unbalanced_force = 0.0;      // of the final state (measure/observables.hpp)
  double kinetic_energy_ratio = 0.0;  // kinetic / elastic energy of the final state
  // Largest inertial number of the compaction while the packing carried at
  // least a tenth of the target stress (where its structure forms).
  double max_inertial_number = 0.0;
  std::int64_t steps = 0;
  // The final state met the servo's criteria (stress errors, unbalanced force,
  // held) and kinetic_energy_ratio < kMaxKineticEnergyRatio. The compaction
  // stage may end at its step cap: the re-equilibration then finishes it.
  bool converged = false;
  bool compaction_capped = false;
  bool arrested = false;  // the compaction stopped at the target porosity
  double seconds = 0.0;
};

struct ServoOutcome {
  std::int64_t steps = 0;
  bool converged = false;
  bool stopped = false;  // by the watch
};
// Looks at the servo's system every 10 steps with its mean contact stress;
// true ends the servo there.
using LoadWatch = std::function<bool(const System&, double mean_stress)>;
// Run the isotropic stress servo on s, stepped by `stepper`, until
// converged, max_steps, or the watch says stop.
ServoOutcome equilibrate(System& s, Stepper& stepper, double mean_stress, const ServoSettings& servo,
                         std::int64_t max_steps, bool quiet, const std::string& label,
                         const LoadWatch& watch = nullptr);

struct PrepareResult {
  System system;
  std::vector<PrepareTrial> trials;
  std::size_t chosen = 0;  // index into trials
  // Where the chosen trial's steps' wall time went (recorded when
  // StepPhases::time_new_steppers is set: each trial has its own Stepper).
  StepPhases phases;
};

PrepareResult prepare_sample(const PrepareConfig& config, bool quiet);
int prepare_command(const std::string& config_path, const std::string& output_path,
                    std::optional<int> threads, bool quiet);

}  // namespace qs

// The typed configs of `dem run` and `dem prepare` (keys: docs/config.md).
// Defaults are the paper's parameters (Gong 2015). They sit above the plugins
// (contact laws, loadings, measurements), which they name, and are read with
// io/'s generic JSON reader (io/json_reader.hpp).
#pragma once
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "quicksand/contact/contact_model.hpp"
#include "quicksand/control/registry.hpp"
#include "quicksand/control/stress_servo.hpp"
#include "quicksand/material.hpp"
#include "quicksand/system.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

class JsonReader;

struct NeighborSettings {
  double skin_fraction = 0.1;  // skin as a fraction of the mean particle diameter
  double skin(const Particles& p) const { return skin_fraction * 2.0 * mean_radius(p); }
};

struct StopSettings {
  std::optional<double> eps_dev;
  std::optional<std::int64_t> steps;
  std::optional<double> time;
  bool converged = false;  // stress control: stop when the servo has converged
  bool any() const { return eps_dev || steps || time || converged; }
};

struct OutputSettings {
  std::optional<std::int64_t> every_steps;
  std::optional<double> every_strain;  // in eps_dev
  double fine_until_eps_dev = 0.0;     // finer spacing at the start of a run
  double fine_every_strain = 0.0;
};

struct SnapshotSettings {
  std::vector<double> at_eps_dev;  // ascending; a snapshot when eps_dev first reaches each
};

struct CheckpointSettings {
  double every_seconds = 300.0;  // wall time between checkpoints (0: only on signals)
};

// Physical sanity limits of a run (a run that crosses one stops with a message).
struct GuardSettings {
  // Largest overlap, as a fraction of the smaller radius. At 100 kPa overlaps
  // are ~5e-4 of the radius; the densest paper sample (n = 0.405) dilates
  // against the constant volume to p' ~ 16 MPa by eps_dev = 0.30, where the
  // largest pass 0.05 (a first limit of 0.05 stopped that run). Hertz's
  // small-strain theory is still fair there; beyond ~0.1 it is not.
  double max_overlap_fraction = 0.1;
};

// Shared by both commands.
struct EngineSettings {
  Material material;
  ContactModel contact;
  TimestepSettings timestep;
  NeighborSettings neighbor;
  int threads = 1;
  void read(JsonReader& r);
};

struct RunConfig {
  EngineSettings engine;
  LoadingSpec control;
  StopSettings stop;
  OutputSettings output;
  CheckpointSettings checkpoint;
  GuardSettings guards;
  SnapshotSettings snapshots;
  std::vector<std::string> measure;  // measurements added to the series (measure/registry.hpp)
  nlohmann::json meta = nlohmann::json::object();
  std::string text;  // the config as given, stored in outputs
};

// How a trial's compaction stage ends.
enum class CompactionEnd {
  // The mu_c packing in equilibrium at the target stress (Thornton's
  // protocol; the porosity is what it is, and mu_c is searched until it is
  // within the tolerance: ~2 trials a sample).
  converged,
  // The packing, once it carries the target stress and creeps denser under
  // it, stopped at the target porosity by restoring the shearing friction
  // (the porosity is hit to ~1e-5 in one trial when the target lies in the
  // creep's range; mu_c is aimed there).
  arrested,
};
const char* to_string(CompactionEnd end);

struct PrepareSettings {
  CompactionEnd protocol = CompactionEnd::arrested;
  // Compaction friction bracket searched for the target porosity.
  double friction_min = 0.05;
  // Default: the shearing friction. A larger mu_c leaves contacts above the new
  // Coulomb limit that slide at re-equilibration and densify the sample, so
  // porosity stops growing with mu_c there.
  std::optional<double> friction_max;
  // Porosity of a converged compaction against its friction, as measured
  // for the paper's material and protocol (3600 spheres): only the starting
  // point of the search, giving the first mu_c and the slope before two
  // trials measure it. Empty: the built-in curve (prior_curve()).
  std::vector<std::pair<double, double>> prior;
  std::optional<double> compaction_friction;  // fixed mu_c: no search
  double porosity_tolerance = 0.0005;
  int max_trials = 12;
  double initial_porosity = 0.65;  // of the random gas
  // Contact damping while compacting: a strongly damped gas jams gently, so the
  // compaction friction, not collisional heating, sets the porosity.
  double damping_ratio = 0.5;
  // Servo for compaction and re-equilibration: slow enough (inertial number
  // <= 0.005 once the packing carries half the target) that friction, not
  // collisions, sets the structure.
  ServoSettings servo = compaction_servo();
  // The sparse gas is first compressed at this faster isotropic rate down to
  // gas_porosity (above any jamming porosity of frictional spheres: no
  // structure forms in it), or until its contact stress reaches
  // gas_stress_fraction of the target.
  double gas_rate = 5.0e-4;
  double gas_porosity = 0.55;
  double gas_stress_fraction = 0.5;
  // The packing is loaded (and an arrested compaction may stop) once it
  // carries this fraction of the target stress.
  double arrest_stress_fraction = 0.95;
  // The arrested protocol aims mu_c this far below the target on the
  // converged curve: late in the creep (most of it done), and inside its
  // range (~0.01 wide) whatever a trial's scatter (~0.002).
  double arrest_margin = 0.003;
  std::int64_t max_steps = 400000;  // per servo stage
  static ServoSettings compaction_servo() {
    ServoSettings s;
    s.max_rate = 2.0e-5;
    s.gain = 0.3;
    return s;
  }
  // `prior`, or the built-in curve when it is empty.
  const std::vector<std::pair<double, double>>& prior_curve() const;
};

struct PrepareConfig {
  EngineSettings engine;
  std::vector<double> diameters;
  std::vector<std::int64_t> counts;
  std::optional<double> target_porosity;
  double mean_stress = 1.0e5;
  std::uint64_t seed = 1;
  PrepareSettings prepare;
  std::string text;
};

// Every problem in a config is a one-line qs::Error naming the key (or, for
// malformed JSON, the file). The _text forms parse JSON text directly (tests,
// fuzzing); `name` stands for the file in messages.
RunConfig read_run_config(const std::string& path);
PrepareConfig read_prepare_config(const std::string& path);
RunConfig read_run_config_text(const std::string& text, const std::string& name = "<text>");
PrepareConfig read_prepare_config_text(const std::string& text, const std::string& name = "<text>");
RunConfig read_run_config_json(const nlohmann::json& j);
PrepareConfig read_prepare_config_json(const nlohmann::json& j);

}  // namespace qs

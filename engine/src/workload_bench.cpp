#include "quicksand/workload_bench.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/checksum.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/io/hdf5.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/prepare.hpp"
#include "quicksand/run.hpp"
#include "quicksand/step_phases.hpp"
#include "quicksand/system.hpp"

namespace qs {

namespace {

// A fresh directory under the system's temporary one, removed with the object.
class Scratch {
 public:
  Scratch() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("quicksand_bench_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name, const std::string& text = "") const {
    const std::string p = (path_ / name).string();
    if (!text.empty()) std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

double ns_per_particle_step(double seconds, std::uint64_t steps, std::size_t particles) {
  return steps && particles ? seconds * 1e9 / (static_cast<double>(steps) * static_cast<double>(particles)) : 0.0;
}

void print_steps_breakdown(const char* job, const StepPhases& p, std::uint64_t steps) {
  const double us = steps ? 1e6 / static_cast<double>(steps) : 0.0;
  std::printf("%s phases_us_per_step  kick_drift_region %.2f  between_regions %.2f  force_region %.2f\n", job,
              p.kick_drift_region * us, p.between * us, p.force_region * us);
}

// The default workflow's shear run (UTC, the paper's rates and output
// schedule, snapshots, fabric), to eps_dev 0.02, checkpointing every second.
const char* kShearConfig = R"({
  "control": { "type": "strain_rate", "rates": [1.0e-4, -5.0e-5, -5.0e-5] },
  "stop": { "eps_dev": 0.02 },
  "output": { "every_strain": 1.0e-3, "fine": { "until_eps_dev": 0.01, "every_strain": 1.0e-5 } },
  "snapshots": { "at_eps_dev": [0.0, 0.0005, 0.001, 0.002, 0.005, 0.01, 0.02] },
  "checkpoint": { "every_seconds": 1.0 },
  "measure": ["fabric"]
})";

// One arrested trial of the sample's own sizes to a loose porosity (one a
// compaction friction of 0.3 passes through while it creeps).
std::string prepare_config(const System& sample) {
  std::map<double, std::int64_t> counts;
  for (std::size_t i = 0; i < sample.particles.size(); ++i) ++counts[2.0 * sample.particles.radius[i]];
  nlohmann::json d = nlohmann::json::array(), n = nlohmann::json::array();
  for (const auto& [diameter, count] : counts) {
    d.push_back(diameter);
    n.push_back(count);
  }
  return nlohmann::json{{"particles", {{"diameters", d}, {"counts", n}}}, {"target_porosity", 0.422},
                        {"mean_stress", 1.0e5}, {"seed", 11}, {"prepare", {{"compaction_friction", 0.3}}}}
      .dump();
}

}  // namespace

void workload_bench(const BenchOptions& o, const System& sample) {
  const int threads = o.threads.value_or(1);
  const Scratch scratch;
  const std::string sample_path = scratch.file("sample.h5");
  {
    h5::MemoryFile file;
    write_state(file, sample, "{}");
    write_file_atomically(sample_path, sealed_bytes(file));
  }
  StepPhases::time_new_steppers = static_cast<std::size_t>(threads);

  RunTimes t;
  RunOptions run{scratch.file("shear.json", kShearConfig), sample_path, scratch.file("shear.h5"), threads,
                 false, false, true, &t};
  run_command(run);
  const double other = t.rows_seconds + t.snapshots_seconds + t.checkpoints_seconds + t.final_write;
  std::printf("workload shear  ns_per_particle_step %.2f (whole job), %.2f (its steps alone)  steps %llu  "
              "wall %.2f s: stepping %.2f, %llu rows %.2f, %llu snapshots %.2f, %llu checkpoints %.2f, final "
              "write %.2f, setup %.2f\n",
              ns_per_particle_step(t.total, t.steps, t.particles), ns_per_particle_step(t.stepping, t.steps, t.particles),
              static_cast<unsigned long long>(t.steps), t.total, t.stepping, static_cast<unsigned long long>(t.rows),
              t.rows_seconds, static_cast<unsigned long long>(t.snapshots), t.snapshots_seconds,
              static_cast<unsigned long long>(t.checkpoints), t.checkpoints_seconds, t.final_write,
              t.total - t.stepping - other);
  print_steps_breakdown("workload shear", t.phases, t.steps);

  const PrepareConfig pc = read_prepare_config_text(prepare_config(sample), "prepare.json");
  omp_set_num_threads(threads);
  const auto started = std::chrono::steady_clock::now();
  const PrepareResult r = prepare_sample(pc, true);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  StepPhases::time_new_steppers = 0;
  std::uint64_t steps = 0;
  for (const PrepareTrial& trial : r.trials) steps += static_cast<std::uint64_t>(trial.steps);
  std::printf("workload prepare  ns_per_particle_step %.2f  steps %llu  trials %zu  wall %.2f s  porosity %.5f "
              "(target %.3f)\n",
              ns_per_particle_step(seconds, steps, r.system.particles.size()), static_cast<unsigned long long>(steps),
              r.trials.size(), seconds, r.trials[r.chosen].porosity, *pc.target_porosity);
  print_steps_breakdown("workload prepare (the chosen trial's steps)", r.phases,
                        static_cast<std::uint64_t>(r.trials[r.chosen].steps));
}

}  // namespace qs

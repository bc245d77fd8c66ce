// The `dem` command line: prepare, run, estimate, info, models, bench.
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "quicksand/bench.hpp"
#include "quicksand/info.hpp"
#include "quicksand/models.hpp"
#include "quicksand/prepare.hpp"
#include "quicksand/run.hpp"
#include "quicksand/step_estimate.hpp"
#include "quicksand/stop_signals.hpp"
#include "quicksand/types.hpp"
#include "quicksand/version.hpp"

namespace {

const char* kUsage =
    "quicksand DEM engine\n"
    "usage:\n"
    "  dem prepare CONFIG.json -o SAMPLE.h5 [--threads N] [--quiet]\n"
    "  dem run CONFIG.json --sample IN.h5 -o OUT.h5 [--threads N] [--resume | --resume-if-matching | --restart]\n"
    "          [--quiet]\n"
    "  dem estimate run CONFIG.json (--sample IN.h5 | --min-radius R) | estimate prepare CONFIG.json\n"
    "  dem estimate --batch < JOBS.json\n"
    "  dem info FILE.h5\n"
    "  dem models [--json]\n"
    "  dem bench [--sample S.h5] [--steps N] [--threads N] [--replicate K] [--tangential LAW] [--workload]\n"
    "  dem --version      (release, commit, build type, SIMD level)\n"
    "prepare and run log what runs, their progress and wall time on stderr; --quiet: errors and warnings only.\n"
    "Run 'dem COMMAND --help' for details. Config keys: docs/config.md.\n";

const char* kPrepareHelp =
    "dem prepare CONFIG.json -o SAMPLE.h5 [--threads N] [--quiet]\n"
    "  Builds an isotropic sample at the config's mean_stress and target_porosity:\n"
    "  random gas, compaction with an automatically calibrated friction, then\n"
    "  re-equilibration with the shearing friction. The calibration trials are\n"
    "  stored in /calibration of the sample file.\n";

const char* kRunHelp =
    "dem run CONFIG.json --sample IN.h5 -o OUT.h5 [--threads N] [--resume | --resume-if-matching | --restart]\n"
    "        [--quiet]\n"
    "  Runs one loading (control, stop criterion, output schedule) from a sample\n"
    "  (a sample file, or a run file whose /final group is used). Writes a\n"
    "  checkpoint OUT.h5.checkpoint periodically and on SIGINT/SIGTERM/SIGHUP;\n"
    "  --resume continues from it bit-identically (a checkpoint of another\n"
    "  config or sample, or one failing its checksum, is an error);\n"
    "  --resume-if-matching continues from it when it is this run's and sound,\n"
    "  and otherwise says why and starts from the sample (what the workflow\n"
    "  uses); --restart starts from the sample whatever checkpoint there is.\n"
    "  A periodic checkpoint that cannot be written (a full disk) keeps the\n"
    "  previous one and the run goes on. Refused before any work: an output\n"
    "  that is one of the inputs (same path, symlink or hard link), that exists\n"
    "  and is not a regular file (a symlink, FIFO, device, directory), whose\n"
    "  directory is not writable or lacks room for the first checkpoint, or\n"
    "  that another run is writing (lock file OUT.h5.lock); inputs that are\n"
    "  not regular files; a stop the loading can never reach.\n";

const char* kEstimateHelp =
    "dem estimate run CONFIG.json (--sample IN.h5 | --min-radius R)\n"
    "dem estimate prepare CONFIG.json\n"
    "dem estimate --batch < JOBS.json\n"
    "  Prints how many steps a job will take, before it runs, as JSON:\n"
    "  {\"dt\": seconds, \"steps\": N} (steps null where its end cannot be told,\n"
    "  e.g. a servo run to convergence). A run's from its sample's smallest\n"
    "  sphere (or R, metres): the first of its stop criteria and its loading's\n"
    "  own end; a preparation's, all its trials. The stiffness time step counts\n"
    "  at its average. --batch reads {\"min_radius\": R, \"runs\": {NAME: CONFIG},\n"
    "  \"prepares\": {NAME: CONFIG}} on stdin and prints the same shape, each\n"
    "  NAME an estimate or {\"error\": MESSAGE} (what the workflow plans with).\n";

const char* kInfoHelp = "dem info FILE.h5\n  Prints what a sample, run or checkpoint file holds.\n";

const char* kModelsHelp =
    "dem models [--json]\n"
    "  Lists what a config can name: the contact laws by kind (contact.normal,\n"
    "  contact.damping, contact.tangential) and the loadings (control.type),\n"
    "  each with its source; --json for programs.\n";

const char* kBenchHelp =
    "dem bench [--sample S.h5] [--steps N] [--threads N] [--replicate K] [--tangential LAW] [--workload]\n"
    "  Measures ns per particle-step of constant-volume UTC (Hertz +\n"
    "  Mindlin-Deresiewicz, friction 0.5). Without --sample it first builds a\n"
    "  dense 3600-sphere sample of the paper's size distribution at 100 kPa.\n"
    "  --replicate K tiles the sample K x K x K for scaling runs (each tile a\n"
    "  copy of the whole state: velocities and contact histories too).\n"
    "  --tangential mindlin_noslip times the no-slip law instead (closer to the\n"
    "  peers' incremental laws, see bench/README.md). The peak memory per\n"
    "  sphere includes one neighbour-list rebuild (untimed), as a run has.\n"
    "  It also prints where the timed steps' wall time went, in us per step:\n"
    "  the kick-drift region, the list's upkeep between the regions, the\n"
    "  force region, and each thread's kick-drift, pairs, barrier wait, and\n"
    "  shared particles' sums with the closing kick. On two or more threads,\n"
    "  core_to_core_ns is how far apart threads 0 and 1 ran (the one-way time\n"
    "  of a cache line between them, measured after the timed steps).\n"
    "  --workload then times the real jobs as the workflow runs them: a shear\n"
    "  run of the sample to eps_dev 0.02 with the default outputs, snapshots,\n"
    "  fabric and checkpoints (dem run's code; its wall time split into\n"
    "  stepping, rows, snapshots, checkpoints, final write), and one\n"
    "  preparation trial of the sample's sizes (dem prepare's code),\n"
    "  each in ns per particle-step beside the synthetic figure.\n";

struct Args {
  std::vector<std::string> positional;
  std::string output, sample, tangential;
  std::optional<int> threads;
  std::optional<double> min_radius;
  std::int64_t steps = 2000;
  int replicate = 1;
  std::set<std::string> options;  // every option given, for commands that take few
  bool batch = false, resume = false, resume_if_matching = false, restart = false, quiet = false, help = false, json = false, workload = false;
};

int parse_int(const std::string& flag, const std::string& v, long long lo, long long hi) {
  char* end = nullptr;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < lo || x > hi)
    throw qs::Error(flag + " needs an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v + "'");
  return static_cast<int>(x);
}

double parse_length(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x > 0.0) || x > 1e3)
    throw qs::Error(flag + " needs a length in metres in (0, 1000], got '" + v + "'");
  return x;
}

Args parse(int argc, char** argv, int first) {
  Args a;
  for (int k = first; k < argc; ++k) {
    const std::string s = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw qs::Error(s + " needs a value");
      return argv[++k];
    };
    if (!s.empty() && s[0] == '-') a.options.insert(s);
    if (s == "-h" || s == "--help") a.help = true;
    else if (s == "-o" || s == "--output") a.output = value();
    else if (s == "--sample") a.sample = value();
    else if (s == "--threads") a.threads = parse_int(s, value(), 1, 1024);
    else if (s == "--steps") a.steps = parse_int(s, value(), 1, 1000000000);
    else if (s == "--replicate") a.replicate = parse_int(s, value(), 1, 64);
    else if (s == "--tangential") a.tangential = value();
    else if (s == "--min-radius") a.min_radius = parse_length(s, value());
    else if (s == "--batch") a.batch = true;
    else if (s == "--resume") a.resume = true;
    else if (s == "--resume-if-matching") a.resume_if_matching = true;
    else if (s == "--restart") a.restart = true;
    else if (s == "--quiet" || s == "-q") a.quiet = true;
    else if (s == "--json") a.json = true;
    else if (s == "--workload") a.workload = true;
    else if (!s.empty() && s[0] == '-') throw qs::Error("unknown option " + s);
    else a.positional.push_back(s);
  }
  return a;
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("%s\n", qs::engine_build().c_str());
    return 0;
  }
  const Args a = parse(argc, argv, 2);
  auto need = [&](bool ok, const char* help) {
    if (!ok) throw qs::Error(std::string("wrong arguments; usage: ") + help);
  };
  if (cmd == "prepare") {
    if (a.help) return std::fputs(kPrepareHelp, stdout), 0;
    need(a.positional.size() == 1 && !a.output.empty(), kPrepareHelp);
    return qs::prepare_command(a.positional[0], a.output, a.threads, a.quiet);
  }
  if (cmd == "run") {
    if (a.help) return std::fputs(kRunHelp, stdout), 0;
    if (a.restart && a.sample.empty()) throw qs::Error("--restart starts over from the sample: give --sample");
    need(a.positional.size() == 1 && !a.output.empty() && (!a.sample.empty() || a.resume), kRunHelp);
    if (a.resume + a.resume_if_matching + a.restart > 1)
      throw qs::Error("--resume, --resume-if-matching and --restart are exclusive");
    qs::install_stop_signals();
    qs::RunOptions o{a.positional[0], a.sample, a.output, a.threads, a.resume, a.resume_if_matching, a.quiet};
    o.restart = a.restart;
    return qs::run_command(o);
  }
  if (cmd == "estimate") {
    if (a.help) return std::fputs(kEstimateHelp, stdout), 0;
    need(a.batch ? a.positional.empty() : a.positional.size() == 2, kEstimateHelp);
    for (const std::string& option : a.options)
      if (option != "--sample" && option != "--min-radius" && option != "--batch")
        throw qs::Error("dem estimate takes no " + option + " (only --sample, --min-radius, --batch)");
    if (a.batch && (!a.sample.empty() || a.min_radius))
      throw qs::Error("dem estimate --batch takes its min_radius from its document, not --sample or --min-radius");
    qs::EstimateOptions o;
    o.batch = a.batch;
    if (!a.batch) o.kind = a.positional[0], o.config_path = a.positional[1];
    o.sample_path = a.sample;
    o.min_radius = a.min_radius;
    return qs::estimate_command(o);
  }
  if (cmd == "info") {
    if (a.help) return std::fputs(kInfoHelp, stdout), 0;
    need(a.positional.size() == 1, kInfoHelp);
    return qs::info_command(a.positional[0]);
  }
  if (cmd == "models") {
    if (a.help) return std::fputs(kModelsHelp, stdout), 0;
    need(a.positional.empty(), kModelsHelp);
    return qs::models_command(a.json);
  }
  if (cmd == "bench") {
    if (a.help) return std::fputs(kBenchHelp, stdout), 0;
    qs::BenchOptions o;
    o.sample_path = a.sample;
    o.steps = a.steps;
    o.threads = a.threads;
    o.replicate = a.replicate;
    o.tangential = a.tangential;
    o.workload = a.workload;
    return qs::bench_command(o);
  }
  throw qs::Error("unknown command '" + cmd + "' (prepare, run, estimate, info, models, bench)");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return dispatch(argc, argv);
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "dem: error: %s\n", msg.c_str());
    return 1;
  }
}

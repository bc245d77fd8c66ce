#include "quicksand/step_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/io/json_reader.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

namespace {

// The stiffness method's average step per unit of its safety factor, in
// Rayleigh times of the smallest sphere: its step follows the stiffest
// contact, and a packing at 100 kPa is far softer than T_R assumes.
constexpr double kStiffnessStepPerSafety = 0.85;

// Without a target porosity a preparation compacts about this far.
constexpr double kUntargetedPorosity = 0.42;
// The creep under the load, as a fraction of the compaction's steps: the
// arrested protocol stops it part-way, the converged one waits it out.
constexpr double kCreepPerCompaction = 0.5;
// The converged protocol's trials: the first on the prior curve, a second
// on the slope the first measured.
constexpr int kConvergedTrials = 2;

// Steps past this are no estimate: no run ends there.
constexpr double kMostSteps = 0x1p62;

std::optional<std::uint64_t> whole_steps(double steps) {
  if (!(steps <= kMostSteps)) return std::nullopt;  // (NaN too)
  return static_cast<std::uint64_t>(std::ceil(std::max(steps, 0.0)));
}

// The smallest sphere a preparation makes (sizes of count 0 make none).
double min_radius_of(const PrepareConfig& c) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < c.diameters.size(); ++k)
    if (c.counts[k] > 0) d = std::min(d, c.diameters[k]);
  return 0.5 * d;
}

// The smallest radius of a sample file, or of a run file's final state.
double min_radius_of_sample(const std::string& path) {
  const h5::Handle file = h5::open_file(path);
  const std::string radius = h5::exists(file, "final") ? "final/particles/radius" : "particles/radius";
  const std::vector<double> r = h5::read_doubles(file, radius, {h5::length_of(file, radius)});
  const double smallest = r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
  if (!(smallest > 0.0)) throw Error(path + ": " + radius + " holds no particle of positive radius");
  return smallest;
}

// A run whose only stop is an eps_dev its loading never makes would not end
// (as `dem run` refuses it before its first step, run_end_check.hpp).
void require_reachable(const RunConfig& c, std::optional<double> rate) {
  const StopSettings& stop = c.stop;
  if (!stop.eps_dev || stop.steps || stop.time || stop.converged || c.control.ends_by_itself()) return;
  if (rate && *rate == 0.0)
    throw Error("run: control.type \"" + std::string(c.control.type()) +
                "\" makes no deviatoric strain here, so stop.eps_dev is never reached: the run would not end "
                "(give rates that differ, or stop.steps or stop.time)");
}

nlohmann::json to_json(const StepEstimate& e) {
  nlohmann::json out = {{"dt", e.dt}, {"steps", nullptr}};
  if (e.steps) out["steps"] = *e.steps;
  return out;
}

// Each named config of `docs` estimated with `estimate`; a config the engine
// refuses gets its one-line error in place of an estimate.
template <class Estimate>
nlohmann::json estimate_each(const nlohmann::json& docs, Estimate estimate) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, doc] : docs.items()) {
    try {
      out[name] = to_json(estimate(doc));
    } catch (const Error& e) {
      out[name] = {{"error", e.what()}};
    }
  }
  return out;
}

// The configs under `key` of a batch document: an object of named objects.
nlohmann::json named_configs(JsonReader& batch, const std::string& key) {
  batch.object(key);  // (an object, or absent)
  nlohmann::json docs = batch.raw(key);
  if (docs.is_null()) return nlohmann::json::object();
  for (const auto& [name, doc] : docs.items())
    if (!doc.is_object()) batch.fail(key + "." + name, "must be a config (an object)");
  return docs;
}

int estimate_batch(std::istream& in) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const nlohmann::json doc = parse_json_text(text, "<batch>");
  if (!doc.is_object()) throw Error("batch: must be an object {\"min_radius\", \"runs\", \"prepares\"}");
  JsonReader r(doc, "batch");
  const std::optional<double> min_radius = r.optional_number("min_radius", 0.0, 1e3);
  if (!min_radius || *min_radius <= 0.0) r.fail("min_radius", "must be a positive length (m)");
  const nlohmann::json runs = named_configs(r, "runs"), prepares = named_configs(r, "prepares");
  r.finish();
  nlohmann::json out = nlohmann::json::object();
  out["runs"] = estimate_each(runs, [&](const nlohmann::json& d) {
    return estimate_run(read_run_config_json(d), *min_radius);
  });
  out["prepares"] = estimate_each(prepares, [](const nlohmann::json& d) {
    return estimate_prepare(read_prepare_config_json(d));
  });
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

double expected_time_step(const EngineSettings& engine, double min_radius) {
  const TimestepSettings& t = engine.timestep;
  if (!t.adaptive()) return t.resolve(engine.material, min_radius);
  const double fraction = std::clamp(kStiffnessStepPerSafety * t.stiffness.safety,
                                     t.stiffness.min_rayleigh_fraction, t.stiffness.max_rayleigh_fraction);
  return fraction * rayleigh_time(engine.material, min_radius);
}

StepEstimate estimate_run(const RunConfig& c, double min_radius) {
  StepEstimate e;
  e.dt = expected_time_step(c.engine, min_radius);
  std::optional<double> steps;
  const auto first = [&](double s) { steps = steps ? std::min(*steps, s) : s; };
  if (c.stop.steps) first(static_cast<double>(*c.stop.steps));
  if (c.stop.time) first(*c.stop.time / e.dt);
  const std::optional<double> rate = c.control.eps_dev_rate();
  require_reachable(c, rate);
  if (c.stop.eps_dev && rate && *rate > 0.0) first(*c.stop.eps_dev / (*rate * e.dt));
  if (const auto duration = c.control.expected_duration(); duration && c.control.ends_by_itself())
    first(*duration / e.dt);
  if (steps) e.steps = whole_steps(*steps);
  return e;
}

StepEstimate estimate_prepare(const PrepareConfig& c) {
  StepEstimate e;
  e.dt = expected_time_step(c.engine, min_radius_of(c));
  const PrepareSettings& p = c.prepare;
  const double target = c.target_porosity.value_or(kUntargetedPorosity);
  // Isotropic compression at rate r per axis shrinks the volume by exp(-3 r t).
  const double gas = std::log((1.0 - p.gas_porosity) / (1.0 - p.initial_porosity)) / (3.0 * p.gas_rate * e.dt);
  const double compaction = std::log((1.0 - target) / (1.0 - p.gas_porosity)) / (3.0 * p.servo.max_rate * e.dt);
  const bool one_trial = p.compaction_friction.has_value() || p.protocol == CompactionEnd::arrested;
  const int trials = one_trial ? 1 : std::min(kConvergedTrials, p.max_trials);
  // (Each stage stops at max_steps whatever it has reached.)
  const auto stage = [&](double steps) { return std::min(std::max(steps, 0.0), static_cast<double>(p.max_steps)); };
  const double trial = stage(gas) + stage(compaction) + stage(kCreepPerCompaction * compaction);
  e.steps = whole_steps(trials * trial);
  return e;
}

int estimate_command(const EstimateOptions& o) {
  if (o.batch) return estimate_batch(std::cin);
  StepEstimate e;
  if (o.kind == "prepare") {
    if (!o.sample_path.empty() || o.min_radius)
      throw Error("dem estimate prepare takes no --sample or --min-radius (its sizes are in its config)");
    e = estimate_prepare(read_prepare_config(o.config_path));
  } else if (o.kind == "run") {
    if (o.sample_path.empty() == !o.min_radius.has_value())
      throw Error("dem estimate run needs exactly one of --sample and --min-radius");
    const double min_radius = o.min_radius ? *o.min_radius : min_radius_of_sample(o.sample_path);
    e = estimate_run(read_run_config(o.config_path), min_radius);
  } else {
    throw Error("dem estimate: the job is 'run' or 'prepare' (got '" + o.kind + "')");
  }
  std::printf("%s\n", to_json(e).dump().c_str());
  return 0;
}

}  // namespace qs

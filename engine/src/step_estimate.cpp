#include "quicksand/step_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/io/json_reader.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

namespace {

// The stiffness method's average step per unit of its safety factor, in
// Rayleigh times of the smallest sphere (its step follows the stiffest
// contact, which at 100 kPa is far softer than T_R assumes).
constexpr double kStiffnessStepPerSafety = 0.85;

// Without a target porosity a preparation compacts about this far.
constexpr double kUntargetedPorosity = 0.42;
// The creep under the load, as a fraction of the compaction's steps.
constexpr double kCreepPerCompaction = 0.5;

std::optional<std::uint64_t> whole_steps(double steps) {
  if (!std::isfinite(steps) || steps < 0.0) return std::nullopt;
  return static_cast<std::uint64_t>(std::ceil(steps));
}

double min_radius_of(const PrepareConfig& c) {
  return 0.5 * *std::min_element(c.diameters.begin(), c.diameters.end());
}

// The smallest radius of a sample file, or of a run file's final state.
double min_radius_of_sample(const std::string& path) {
  const h5::Handle file = h5::open_file(path);
  const std::string radius = h5::exists(file, "final") ? "final/particles/radius" : "particles/radius";
  const std::vector<double> r = h5::read_doubles(file, radius, {h5::length_of(file, radius)});
  if (r.empty()) throw Error(path + ": " + radius + " holds no particles");
  return *std::min_element(r.begin(), r.end());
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

int estimate_batch(std::istream& in) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const nlohmann::json doc = parse_json_text(text, "<batch>");
  JsonReader r(doc, "");
  const std::optional<double> min_radius = r.optional_number("min_radius", 0.0, 1e3);
  if (!min_radius || *min_radius <= 0.0) r.fail("min_radius", "must be a positive length (m)");
  nlohmann::json out = nlohmann::json::object();
  out["runs"] = estimate_each(doc.value("runs", nlohmann::json::object()), [&](const nlohmann::json& d) {
    return estimate_run(read_run_config_json(d), *min_radius);
  });
  out["prepares"] = estimate_each(doc.value("prepares", nlohmann::json::object()), [](const nlohmann::json& d) {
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
  const double trial = std::max(gas, 0.0) + (1.0 + kCreepPerCompaction) * std::max(compaction, 0.0);
  e.steps = whole_steps((one_trial ? 1.0 : 2.0) * trial);
  return e;
}

int estimate_command(const EstimateOptions& o) {
  if (o.batch) return estimate_batch(std::cin);
  StepEstimate e;
  if (o.kind == "prepare") {
    e = estimate_prepare(read_prepare_config(o.config_path));
  } else if (o.kind == "run") {
    if (o.sample_path.empty() == !o.min_radius.has_value())
      throw Error("dem estimate run needs exactly one of --sample and --min-radius");
    const double min_radius = o.min_radius ? *o.min_radius : min_radius_of_sample(o.sample_path);
    if (!(min_radius > 0.0)) throw Error("--min-radius must be positive");
    e = estimate_run(read_run_config(o.config_path), min_radius);
  } else {
    throw Error("dem estimate: the job is 'run' or 'prepare' (got '" + o.kind + "')");
  }
  std::printf("%s\n", to_json(e).dump().c_str());
  return 0;
}

}  // namespace qs

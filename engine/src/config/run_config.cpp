#include "quicksand/config/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quicksand/io/json_reader.hpp"
#include "quicksand/measure/registry.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

using nlohmann::json;

namespace {

constexpr double kHuge = std::numeric_limits<double>::max();
constexpr std::int64_t kMaxParticles = 50'000'000;  // beyond this a config is a typo

std::string dump(const json& j) { return j.dump(); }

CompactionEnd parse_compaction_end(const std::string& name, JsonReader& r) {
  for (CompactionEnd e : {CompactionEnd::arrested, CompactionEnd::converged})
    if (name == to_string(e)) return e;
  r.fail("protocol", "must be \"arrested\" or \"converged\" (got \"" + name + "\")");
}

}  // namespace

const char* to_string(CompactionEnd end) { return end == CompactionEnd::arrested ? "arrested" : "converged"; }

const std::vector<std::pair<double, double>>& PrepareSettings::prior_curve() const {
  // Converged compactions with the default protocol for the paper's material
  // and sizes (3600 spheres, 1-3 seeds each at 0.15-0.5; below 0.15 the
  // packing still crept past 0.389 and 0.400 after 1.5e5 steps).
  static const std::vector<std::pair<double, double>> measured{
      {0.05, 0.386}, {0.10, 0.397}, {0.15, 0.405}, {0.20, 0.4118}, {0.30, 0.4195}, {0.40, 0.4245}, {0.50, 0.4265}};
  return prior.empty() ? measured : prior;
}

void EngineSettings::read(JsonReader& r) {
  {
    JsonReader m = r.object("material");
    material.youngs_modulus = m.number("youngs_modulus", material.youngs_modulus, 1e-300, kHuge);
    material.poisson_ratio = m.number("poisson_ratio", material.poisson_ratio, -0.999, 0.499);
    material.density = m.number("density", material.density, 1e-300, kHuge);
    material.density_scaling = m.number("density_scaling", material.density_scaling, 1e-300, kHuge);
    material.friction = m.number("friction", material.friction, 0.0, 1e6);
    material.damping_ratio = m.number("damping_ratio", material.damping_ratio, 0.0, 0.999);
    m.finish();
    material.validate();
  }
  {
    JsonReader c = r.object("contact");
    contact = ContactModel::read(c);
    c.finish();
  }
  {
    JsonReader t = r.object("timestep");
    timestep.read(t);
    t.finish();
  }
  {
    JsonReader n = r.object("neighbor");
    neighbor.skin_fraction = n.number("skin_fraction", neighbor.skin_fraction, 1e-3, 2.0);
    n.finish();
  }
  threads = static_cast<int>(r.integer("threads", threads, 1, 1024));
}

RunConfig read_run_config(const std::string& path) { return read_run_config_json(parse_json_file(path)); }

RunConfig read_run_config_text(const std::string& text, const std::string& name) {
  return read_run_config_json(parse_json_text(text, name));
}

RunConfig read_run_config_json(const json& j) {
  JsonReader r(j, "");
  RunConfig c;
  c.text = dump(j);
  c.engine.read(r);
  {
    JsonReader control = r.object("control");
    c.control = LoadingSpec::read(control);
    control.finish();
  }
  {
    JsonReader s = r.object("stop");
    c.stop.eps_dev = s.optional_number("eps_dev", 0.0, 10.0);
    c.stop.steps = s.optional_integer("steps", 0, std::numeric_limits<std::int64_t>::max() / 2);
    c.stop.time = s.optional_number("time", 0.0, kHuge);
    c.stop.converged = s.boolean("converged", false);
    s.finish();
    if (!c.stop.any() && !c.control.ends_by_itself())
      s.fail("", "needs at least one of eps_dev, steps, time, converged (a " + std::string(c.control.type()) +
                     " loading does not end the run by itself)");
    const std::string type = c.control.type();
    if (c.stop.converged && type != StressControl::name && type != MixedControl::name)
      s.fail("converged", "needs a stress or mixed control");
  }
  {
    JsonReader o = r.object("output");
    c.output.every_steps = o.optional_integer("every_steps", 1, std::numeric_limits<std::int32_t>::max());
    c.output.every_strain = o.optional_number("every_strain", 1e-12, 10.0);
    if (c.output.every_steps && c.output.every_strain) o.fail("every_steps", "and 'every_strain' are exclusive");
    if (c.output.every_strain && c.control.reverses_strain())
      o.fail("every_strain", "cannot space a " + std::string(c.control.type()) +
                                 " run's outputs (its strain goes back and forth): use output.every_steps");
    if (!c.output.every_steps && !c.output.every_strain) c.output.every_steps = 100;
    JsonReader fine = o.object("fine");
    c.output.fine_until_eps_dev = fine.number("until_eps_dev", 0.0, 0.0, 10.0);
    c.output.fine_every_strain = fine.number("every_strain", 0.0, 0.0, 10.0);
    fine.finish();
    if ((c.output.fine_until_eps_dev > 0) != (c.output.fine_every_strain > 0))
      o.fail("fine", "needs both until_eps_dev and every_strain > 0");
    o.finish();
  }
  {
    JsonReader k = r.object("checkpoint");
    c.checkpoint.every_seconds = k.number("every_seconds", c.checkpoint.every_seconds, 0.0, kHuge);
    k.finish();
  }
  {
    JsonReader g = r.object("guards");
    c.guards.max_overlap_fraction = g.number("max_overlap_fraction", c.guards.max_overlap_fraction, 1e-6, 1.0);
    g.finish();
  }
  {
    JsonReader k = r.object("snapshots");
    if (k.has("at_eps_dev")) c.snapshots.at_eps_dev = k.numbers("at_eps_dev", 0, 0.0, 10.0);
    if (!std::is_sorted(c.snapshots.at_eps_dev.begin(), c.snapshots.at_eps_dev.end()))
      k.fail("at_eps_dev", "must be in ascending order");
    k.finish();
  }
  if (r.has("measure")) {
    const json m = r.raw("measure");
    std::string names;
    for (const auto& [name, description] : registered_measurements())
      names += std::string(names.empty() ? "" : ", ") + name;
    if (!m.is_array()) r.fail("measure", "must be an array of measurement names (" + names + ")");
    for (const json& v : m) {
      if (!v.is_string() || !make_measurement(v.get<std::string>()))
        r.fail("measure", "holds " + (v.is_string() ? "\"" + v.get<std::string>() + "\"" : v.dump()) +
                              ", not one of " + names);
      if (std::find(c.measure.begin(), c.measure.end(), v.get<std::string>()) != c.measure.end())
        r.fail("measure", "names \"" + v.get<std::string>() + "\" twice");
      c.measure.push_back(v.get<std::string>());
    }
  }
  c.meta = r.raw("meta");
  if (!c.meta.is_null() && !c.meta.is_object()) r.fail("meta", "must be an object");
  if (c.meta.is_null()) c.meta = json::object();
  r.finish();
  return c;
}

PrepareConfig read_prepare_config(const std::string& path) {
  return read_prepare_config_json(parse_json_file(path));
}

PrepareConfig read_prepare_config_text(const std::string& text, const std::string& name) {
  return read_prepare_config_json(parse_json_text(text, name));
}

PrepareConfig read_prepare_config_json(const json& j) {
  JsonReader r(j, "");
  PrepareConfig c;
  c.text = dump(j);
  c.engine.read(r);
  {
    JsonReader p = r.object("particles");
    c.diameters = p.numbers("diameters", 0, 1e-300, kHuge);
    const auto counts = p.numbers("counts", c.diameters.size(), 0, static_cast<double>(kMaxParticles));
    std::int64_t total = 0;
    for (double x : counts) {
      if (x != std::floor(x)) p.fail("counts", "must hold whole numbers");
      c.counts.push_back(static_cast<std::int64_t>(x));
      total += c.counts.back();
    }
    if (c.diameters.empty()) p.fail("diameters", "must not be empty");
    if (total < 2) p.fail("counts", "must add up to at least 2 particles");
    if (total > kMaxParticles)
      p.fail("counts", "add up to " + std::to_string(total) + " particles, more than the limit of " +
                           std::to_string(kMaxParticles));
    p.finish();
  }
  c.target_porosity = r.optional_number("target_porosity", 0.2, 0.9);
  c.mean_stress = r.number("mean_stress", c.mean_stress, 1e-3, 1e12);
  c.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  {
    JsonReader p = r.object("prepare");
    PrepareSettings& s = c.prepare;
    s.friction_min = p.number("friction_min", s.friction_min, 0.0, 100.0);
    s.friction_max = p.number("friction_max", c.engine.material.friction, 0.0, 100.0);
    if (*s.friction_max <= s.friction_min) p.fail("friction_max", "must exceed friction_min");
    if (p.has("prior")) {
      const nlohmann::json v = p.raw("prior");
      if (!v.is_array() || v.size() < 2) p.fail("prior", "must be an array of at least two [mu_c, porosity] pairs");
      s.prior.clear();
      for (const auto& row : v) {
        if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number())
          p.fail("prior", "rows must be [mu_c, porosity] number pairs");
        const double mu = row[0].get<double>(), n = row[1].get<double>();
        if (!(mu >= 0.0 && mu < 100.0 && n > 0.0 && n < 1.0)) p.fail("prior", "holds a value out of range");
        if (!s.prior.empty() && !(mu > s.prior.back().first && n > s.prior.back().second))
          p.fail("prior", "must increase in both mu_c and porosity");
        s.prior.emplace_back(mu, n);
      }
    }
    s.protocol = parse_compaction_end(p.string("protocol", to_string(s.protocol)), p);
    s.compaction_friction = p.optional_number("compaction_friction", 0.0, 100.0);
    s.porosity_tolerance = p.number("porosity_tolerance", s.porosity_tolerance, 1e-6, 0.1);
    s.max_trials = static_cast<int>(p.integer("max_trials", s.max_trials, 1, 100));
    s.initial_porosity = p.number("initial_porosity", s.initial_porosity, 0.5, 0.99);
    s.damping_ratio = p.number("damping_ratio", s.damping_ratio, 0.0, 0.999);
    s.gas_rate = p.number("gas_rate", s.gas_rate, 1e-12, 1e3);
    s.gas_porosity = p.number("gas_porosity", s.gas_porosity, 0.0, 0.99);
    s.gas_stress_fraction = p.number("gas_stress_fraction", s.gas_stress_fraction, 0.0, 1.0);
    s.arrest_stress_fraction = p.number("arrest_stress_fraction", s.arrest_stress_fraction, 0.5, 1.0);
    s.arrest_margin = p.number("arrest_margin", s.arrest_margin, 0.0, 0.1);
    s.max_steps = p.integer("max_steps", s.max_steps, 1, std::numeric_limits<std::int64_t>::max() / 2);
    s.servo = read_servo_settings(p.object("servo"), s.servo);
    p.finish();
  }
  r.finish();
  return c;
}

}  // namespace qs

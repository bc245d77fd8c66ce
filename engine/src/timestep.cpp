#include "quicksand/timestep.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "quicksand/io/json_reader.hpp"
#include "quicksand/system.hpp"

namespace qs {

const char* to_string(TimestepMethod method) {
  return method == TimestepMethod::rayleigh ? "rayleigh" : "stiffness";
}

void TimestepSettings::read(JsonReader& t) {
  const std::string name = t.string("method", to_string(method));
  if (name == to_string(TimestepMethod::rayleigh))
    method = TimestepMethod::rayleigh;
  else if (name == to_string(TimestepMethod::stiffness))
    method = TimestepMethod::stiffness;
  else
    t.fail("method", "must be \"rayleigh\" or \"stiffness\" (got \"" + name + "\")");
  if (adaptive()) {
    for (const char* key : {"dt", "rayleigh_fraction"})
      if (t.has(key)) t.fail(key, "is for method \"rayleigh\", not \"stiffness\" (its keys: timestep.stiffness)");
    JsonReader k = t.object("stiffness");
    StiffnessTimestepSettings& s = stiffness;
    s.safety = k.number("safety", s.safety, 1e-3, 1.0);
    s.every_steps = k.integer("every_steps", s.every_steps, 1, 1'000'000'000);
    s.min_rayleigh_fraction = k.number("min_rayleigh_fraction", s.min_rayleigh_fraction, 1e-6, 100.0);
    s.max_rayleigh_fraction = k.number("max_rayleigh_fraction", s.max_rayleigh_fraction, 1e-6, 100.0);
    if (!(s.max_rayleigh_fraction > s.min_rayleigh_fraction))
      k.fail("max_rayleigh_fraction", "must exceed min_rayleigh_fraction");
    k.finish();
    return;
  }
  if (t.has("stiffness")) t.fail("stiffness", "needs method \"stiffness\"");
  if (t.has("dt") && t.has("rayleigh_fraction")) t.fail("dt", "and 'rayleigh_fraction' are exclusive");
  rayleigh_fraction = t.number("rayleigh_fraction", rayleigh_fraction, 1e-6, 1.0);
  dt = t.optional_number("dt", 1e-300, std::numeric_limits<double>::max());
}

double TimestepSettings::resolve(const Material& m, double min_radius) const {
  if (adaptive()) return stiffness.max_rayleigh_fraction * rayleigh_time(m, min_radius);
  return dt ? *dt : rayleigh_fraction * rayleigh_time(m, min_radius);
}

StiffnessLimit stiffness_limit(const System& s) {
  const Particles& p = s.particles;
  const NeighborList& nl = s.neighbors;
  const PairResults& r = s.pair_results();
  // Per particle and axis: translational, then rotational stiffness.
  std::vector<Vec3> k_move(p.size(), Vec3::Zero()), k_turn(p.size(), Vec3::Zero());
  s.contact.visit([&](auto normal, auto, auto tangential) {
    using Normal = typename decltype(normal)::type;
    using Tangential = typename decltype(tangential)::type;
    const auto np = Normal::params(s.material, s.contact.settings<Normal>());
    const auto tp = Tangential::params(s.material, s.contact.settings<Tangential>());
    for (std::size_t c = 0; c < nl.size(); ++c) {
      const double overlap = r.overlap[c];
      if (!(overlap > 0.0)) continue;
      const std::uint32_t i = nl.first[c], j = nl.second[c];
      const double ri = p.radius[i], rj = p.radius[j];
      const double a = Normal::contact_radius(np, ri * rj / (ri + rj), overlap);
      const double kn = Normal::stiffness(np, a, overlap);
      const double kt = Tangential::stiffness(tp, a);
      const Vec3 n = s.contact_normal(c);
      const Vec3 n2 = n.cwiseProduct(n);
      const Vec3 move = kn * n2 + kt * (Vec3::Ones() - n2);
      const Vec3 in_plane = kt * (Vec3::Ones() - n2);
      const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
      k_move[i] += move;
      k_move[j] += move;
      k_turn[i] += arm_i * arm_i * in_plane;
      k_turn[j] += arm_j * arm_j * in_plane;
    }
  });
  const double beta = s.material.damping_ratio;
  const double damped = std::sqrt(1.0 + beta * beta) - beta;
  StiffnessLimit out;
  double worst2 = std::numeric_limits<double>::infinity();  // the smallest inertia / stiffness
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double inertia = 1.0 / p.inv_inertia[i];
    for (int a = 0; a < 3; ++a) {
      if (k_move[i][a] > 0.0 && p.mass[i] / k_move[i][a] < worst2) {
        worst2 = p.mass[i] / k_move[i][a];
        out.particle = i;
        out.rotational = false;
      }
      if (k_turn[i][a] > 0.0 && inertia / k_turn[i][a] < worst2) {
        worst2 = inertia / k_turn[i][a];
        out.particle = i;
        out.rotational = true;
      }
    }
  }
  out.dt_limit = damped * std::sqrt(worst2);
  return out;
}

double stiffness_time_step(const System& s, const StiffnessTimestepSettings& settings) {
  const double t_r = rayleigh_time(s.material, s.particles.min_radius());
  const StiffnessLimit limit = stiffness_limit(s);
  const double dt = std::min(settings.safety * limit.dt_limit, settings.max_rayleigh_fraction * t_r);
  if (dt < settings.min_rayleigh_fraction * t_r)
    throw Error("timestep: the stiffness-based step " + std::to_string(dt / t_r) + " T_R at step " +
                std::to_string(s.step) + " (particle " + std::to_string(limit.particle) + ", " +
                (limit.rotational ? "rotation" : "translation") + ") is below timestep.stiffness." +
                "min_rayleigh_fraction " + std::to_string(settings.min_rayleigh_fraction) +
                ": the contacts are stiffer than a stable run reaches");
  return dt;
}

}  // namespace qs

#include "quicksand/prepare.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "quicksand/calibration.hpp"
#include "quicksand/control/strain_rate.hpp"
#include "quicksand/control/stress_servo.hpp"
#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/sample.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/progress.hpp"
#include "quicksand/spatial_order.hpp"

namespace qs {

std::vector<double> radii_from_distribution(const std::vector<double>& diameters,
                                            const std::vector<std::int64_t>& counts, std::uint64_t seed) {
  std::vector<double> r;
  for (std::size_t k = 0; k < diameters.size(); ++k)
    for (std::int64_t c = 0; c < counts[k]; ++c) r.push_back(0.5 * diameters[k]);
  std::mt19937_64 rng(seed ^ 0x5eedf00dULL);
  for (std::size_t i = r.size(); i > 1; --i) {  // Fisher-Yates with our own draw
    const std::size_t j = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(i));
    std::swap(r[i - 1], r[std::min(j, i - 1)]);
  }
  return r;
}

System make_gas(const std::vector<double>& radii, double gas_porosity, const EngineSettings& engine,
                std::uint64_t seed) {
  System s;
  s.material = engine.material;
  s.law = engine.law;
  s.particles.resize_with_radii(radii, s.material);
  const double side = std::cbrt(s.particles.solid_volume() / (1.0 - gas_porosity));
  s.cell = Cell(Mat3::Identity() * side);
  // Random sequential addition, largest first, checked against a cell list.
  std::vector<std::size_t> order(radii.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
  const double rmax = s.particles.max_radius();
  const int nb = std::max(1, static_cast<int>(side / (2.0 * rmax)));
  std::vector<std::vector<std::size_t>> bins(static_cast<std::size_t>(nb) * nb * nb);
  auto bin_coord = [&](double f) { return std::min(nb - 1, static_cast<int>(f * nb)); };
  std::mt19937_64 rng(seed);
  const std::int64_t max_attempts = 2000 * static_cast<std::int64_t>(radii.size()) + 100000;
  std::int64_t attempts = 0;
  for (std::size_t i : order) {
    bool placed = false;
    while (!placed) {
      if (++attempts > max_attempts)
        throw Error("prepare: cannot place the particles without overlap at gas porosity " +
                    std::to_string(gas_porosity) + " (raise prepare.initial_porosity)");
      const Vec3 f(uniform01(rng), uniform01(rng), uniform01(rng));
      const int bx = bin_coord(f[0]), by = bin_coord(f[1]), bz = bin_coord(f[2]);
      bool overlap = false;
      for (int dx = -1; dx <= 1 && !overlap; ++dx)
        for (int dy = -1; dy <= 1 && !overlap; ++dy)
          for (int dz = -1; dz <= 1 && !overlap; ++dz) {
            const auto& bin = bins[((static_cast<std::size_t>((bx + dx + nb) % nb) * nb) + (by + dy + nb) % nb) * nb +
                                   (bz + dz + nb) % nb];
            for (std::size_t j : bin) {
              Vec3 ds = s.particles.s[j] - f;
              for (int a = 0; a < 3; ++a) ds[a] -= std::nearbyint(ds[a]);
              const double reach = radii[i] + radii[j];
              if ((side * ds).squaredNorm() < reach * reach) {
                overlap = true;
                break;
              }
            }
          }
      if (overlap) continue;
      s.particles.s[i] = f;
      bins[(static_cast<std::size_t>(bx) * nb + by) * nb + bz].push_back(i);
      placed = true;
    }
  }
  // Number the particles in space-filling-curve order (no contacts exist yet,
  // so nothing else refers to the indices). Compaction and constant-volume
  // shear move particles little in fractional coordinates, so the order stays
  // spatially coherent through the sample's life.
  const std::vector<std::size_t> order_in_space = morton_order(s.particles.s);
  std::vector<double> sorted_radii(radii.size());
  std::vector<Vec3> sorted_s(radii.size());
  for (std::size_t k = 0; k < order_in_space.size(); ++k) {
    sorted_radii[k] = radii[order_in_space[k]];
    sorted_s[k] = s.particles.s[order_in_space[k]];
  }
  s.particles.resize_with_radii(sorted_radii, s.material);
  s.particles.s = std::move(sorted_s);
  s.dt = engine.timestep.resolve(s.material, s.particles.min_radius());
  s.neighbors.skin = engine.neighbor.skin(s.particles);
  s.initialize();
  return s;
}

ServoOutcome equilibrate(System& s, double mean_stress, const ServoSettings& servo_settings,
                         std::int64_t max_steps, bool quiet, const std::string& label) {
  std::array<std::optional<double>, 3> target{mean_stress, mean_stress, mean_stress}, rates{};
  StressServo servo(target, rates, servo_settings);
  Progress progress(quiet, label, "porosity");
  ServoOutcome out;
  const Mat3 h0 = s.cell.h();
  constexpr std::int64_t kProgressEvery = 200;  // steps between progress lines
  const auto reports = [&](std::int64_t steps) { return !quiet && steps % kProgressEvery == 0; };
  while (out.steps < max_steps && !servo.converged()) {
    // (The servo asks for the steps it measures itself.)
    s.advance(servo, out.steps + 1 == max_steps || reports(out.steps + 1));
    ++out.steps;
    if (reports(out.steps)) {
      const Observables o = observe(s, h0);
      progress.update(static_cast<std::uint64_t>(out.steps), o.porosity, o.p, o.q, o.coord.RF,
                      static_cast<double>(out.steps) / static_cast<double>(max_steps));
    }
  }
  progress.finish();
  out.converged = servo.converged();
  return out;
}

namespace {

// Fast isotropic compression of the sparse gas until its contact stress
// reaches `until_stress`; returns the steps taken.
std::int64_t compress_gas(System& s, double rate, double until_stress, std::int64_t max_steps) {
  StrainRateControl gas(Vec3::Constant(rate), s.cell.h(), s.step);
  constexpr std::int64_t kCheckEvery = 10;  // steps between stress checks (only those steps are measured)
  std::int64_t steps = 0;
  while (steps < max_steps &&
         (steps % kCheckEvery != 0 || mean_stress(principal_values(contact_stress(s))) < until_stress)) {
    s.advance(gas, (steps + 1) % kCheckEvery == 0 || steps + 1 == max_steps);
    ++steps;
  }
  return steps;
}

PrepareTrial run_trial(const PrepareConfig& c, const std::vector<double>& radii, double mu_c, bool quiet,
                       System* keep) {
  const auto start = std::chrono::steady_clock::now();
  System s = make_gas(radii, c.prepare.initial_porosity, c.engine, c.seed);
  PrepareTrial t;
  t.compaction_friction = mu_c;
  char label[64];
  std::snprintf(label, sizeof label, "compaction mu_c=%.4f", mu_c);
  s.material.friction = mu_c;
  s.material.damping_ratio = c.prepare.damping_ratio;
  const std::int64_t gas_steps = compress_gas(s, c.prepare.gas_rate, c.prepare.gas_stress_fraction * c.mean_stress,
                                              c.prepare.max_steps);
  const ServoOutcome a = equilibrate(s, c.mean_stress, c.prepare.servo, c.prepare.max_steps, quiet, label);
  t.compaction_porosity = porosity(s);
  // Re-equilibrate with the shearing friction but still the preparation's
  // damping: the contacts that the lower friction lets slide then settle
  // quasi-statically instead of collapsing the loose structure dynamically.
  // Damping does not enter the static state, so it is set back afterwards.
  s.material.friction = c.engine.material.friction;
  std::snprintf(label, sizeof label, "re-equilibration mu=%.3f", s.material.friction);
  const ServoOutcome b = equilibrate(s, c.mean_stress, c.prepare.servo, c.prepare.max_steps, quiet, label);
  s.material.damping_ratio = c.engine.material.damping_ratio;
  const Vec3 principal = principal_values(contact_stress(s));
  t.porosity = porosity(s);
  t.mean_stress = mean_stress(principal);
  t.stress_anisotropy = (principal[0] - principal[2]) / t.mean_stress;
  t.unbalanced_force = unbalanced_force(s);
  const double elastic = s.elastic_energy();
  t.kinetic_energy_ratio = elastic > 0.0 ? s.kinetic_energy() / elastic : 1.0;
  t.steps = gas_steps + a.steps + b.steps;
  t.compaction_capped = !a.converged;
  t.converged = b.converged && t.kinetic_energy_ratio < kMaxKineticEnergyRatio;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // One line per trial, also with --quiet (which silences only the progress line).
  std::fprintf(stderr,
               "trial mu_c=%.4f: porosity %.5f (%.5f after compaction), p' %.2f kPa, (s1-s3)/p %.4f, "
               "unbalanced %.4f, KE/elastic %.1e, %lld steps (gas %lld, compaction %lld%s, re-equilibration %lld), "
               "%.1f s%s\n",
               mu_c, t.porosity, t.compaction_porosity, t.mean_stress / 1e3, t.stress_anisotropy, t.unbalanced_force,
               t.kinetic_energy_ratio, static_cast<long long>(t.steps), static_cast<long long>(gas_steps),
               static_cast<long long>(a.steps), t.compaction_capped ? " at the cap" : "",
               static_cast<long long>(b.steps), t.seconds, t.converged ? "" : " (not converged)");
  if (keep) *keep = std::move(s);
  return t;
}

}  // namespace

PrepareResult prepare_sample(const PrepareConfig& c, bool quiet) {
  const auto radii = radii_from_distribution(c.diameters, c.counts, c.seed);
  PrepareResult r;
  std::vector<System> systems;
  auto trial = [&](double mu) {
    System s;
    r.trials.push_back(run_trial(c, radii, mu, quiet, &s));
    systems.push_back(std::move(s));
    return r.trials.back().porosity;
  };
  if (c.prepare.compaction_friction || !c.target_porosity) {
    trial(c.prepare.compaction_friction.value_or(c.engine.material.friction));
    r.chosen = 0;
  } else {
    r.chosen = calibrate_compaction_friction(*c.target_porosity, c.prepare,
                                             c.prepare.friction_max.value_or(c.engine.material.friction), trial);
  }
  r.system = std::move(systems[r.chosen]);
  return r;
}

int prepare_command(const std::string& config_path, const std::string& output_path, std::optional<int> threads,
                    bool quiet) {
  const PrepareConfig c = read_prepare_config(config_path);
  omp_set_num_threads(threads.value_or(c.engine.threads));
  check_output_directory(output_path);  // before any work
  require_not_an_input(output_path, config_path, "the config");
  const auto start = std::chrono::steady_clock::now();
  PrepareResult r = prepare_sample(c, quiet);
  const PrepareTrial& chosen = r.trials[r.chosen];
  if (!chosen.converged)
    std::fprintf(stderr, "dem prepare: warning: the chosen trial did not meet the convergence criteria\n");
  r.system.step = 0;
  r.system.time = 0.0;
  h5::MemoryFile file;
  {
    write_state(file, r.system, c.text);
    h5::Handle g = h5::create_group(file, "calibration");
    const std::size_t n = r.trials.size();
    std::vector<double> mu(n), por(n), p(n), an(n), unb(n), ke(n), secs(n);
    std::vector<std::int64_t> steps(n), conv(n);
    for (std::size_t k = 0; k < n; ++k) {
      mu[k] = r.trials[k].compaction_friction;
      por[k] = r.trials[k].porosity;
      p[k] = r.trials[k].mean_stress;
      an[k] = r.trials[k].stress_anisotropy;
      unb[k] = r.trials[k].unbalanced_force;
      ke[k] = r.trials[k].kinetic_energy_ratio;
      secs[k] = r.trials[k].seconds;
      steps[k] = r.trials[k].steps;
      conv[k] = r.trials[k].converged;
    }
    h5::write_doubles(g, "compaction_friction", mu.data(), {n});
    h5::write_doubles(g, "porosity", por.data(), {n});
    h5::write_doubles(g, "mean_stress", p.data(), {n});
    h5::write_doubles(g, "stress_anisotropy", an.data(), {n});
    h5::write_doubles(g, "unbalanced_force", unb.data(), {n});
    h5::write_doubles(g, "kinetic_energy_ratio", ke.data(), {n});
    h5::write_doubles(g, "seconds", secs.data(), {n});
    h5::write_int64s(g, "steps", steps.data(), {n});
    h5::write_int64s(g, "converged", conv.data(), {n});
    h5::write_attr(g, "chosen", static_cast<std::int64_t>(r.chosen));
    h5::write_attr(file, "compaction_friction", chosen.compaction_friction);
    h5::write_attr(file, "stress_anisotropy", chosen.stress_anisotropy);
    h5::write_attr(file, "unbalanced_force", chosen.unbalanced_force);
    h5::write_attr(file, "kinetic_energy_ratio", chosen.kinetic_energy_ratio);
    if (c.target_porosity) h5::write_attr(file, "target_porosity", *c.target_porosity);
    h5::write_attr(file, "prepare_seconds",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  write_file_atomically(output_path, file.bytes());
  return 0;
}

}  // namespace qs

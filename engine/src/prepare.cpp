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
#include "quicksand/io/checksum.hpp"
#include "quicksand/io/output_lock.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/job_log.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/progress.hpp"

namespace qs {

ServoOutcome equilibrate(System& s, Stepper& stepper, double mean_stress, const ServoSettings& servo_settings,
                         std::int64_t max_steps, bool quiet, const std::string& label, const LoadWatch& watch) {
  std::array<std::optional<double>, 3> target{mean_stress, mean_stress, mean_stress}, rates{};
  StressServo servo(target, rates, servo_settings);
  Progress progress(quiet, label, "porosity");
  ServoOutcome out;
  const Mat3 h0 = s.cell.h();
  constexpr std::int64_t kProgressEvery = 200;  // steps between progress lines
  constexpr std::int64_t kWatchEvery = 10;      // steps between the watch's looks (measured steps)
  const auto reports = [&](std::int64_t steps) { return !quiet && steps % kProgressEvery == 0; };
  const auto watched = [&](std::int64_t steps) { return watch && steps % kWatchEvery == 0; };
  while (out.steps < max_steps && !servo.converged()) {
    // (The servo asks for the steps it measures itself.)
    const std::int64_t next = out.steps + 1;
    stepper.advance(s, servo, next == max_steps || reports(next) || watched(next));
    ++out.steps;
    if (watched(out.steps) && watch(s, mean_contact_stress(s))) {
      out.stopped = true;
      break;
    }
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

// Fast isotropic compression of the sparse gas (no structure forms in it)
// down to `until_porosity`, or until its contact stress reaches
// `until_stress`; returns the steps taken.
std::int64_t compress_gas(System& s, Stepper& stepper, double rate, double until_porosity, double until_stress,
                          std::int64_t max_steps) {
  StrainRateControl gas(Vec3::Constant(rate), s.cell.h(), s.step);
  std::int64_t steps = 0;
  // (Every step measured: the stage is short, and it may end at any step.)
  while (steps < max_steps && porosity(s) > until_porosity && mean_contact_stress(s) < until_stress) {
    stepper.advance(s, gas, true);
    ++steps;
  }
  return steps;
}

// The inertial number of the cell's strain rate at mean stress p
// (measure/observables.hpp), for the compaction's record.
double inertial_number(const System& s, double p) {
  const Mat3& L = s.cell.velocity_gradient();
  const double rate = (0.5 * (L + L.transpose())).norm();
  return p > 0.0 ? rate * 2.0 * mean_radius(s.particles) * std::sqrt(s.material.scaled_density() / p) : 0.0;
}

constexpr int kQuenchRounds = 5;

// The fluctuation velocities and spins set to zero: a packing in static
// equilibrium (the servo held) loses its residual vibration and the motion of
// its rattlers, which contact damping alone removes only over ~10^4 steps.
void quench(System& s) {
  for (Vec3& u : s.particles.u) u.setZero();
  for (Vec3& w : s.particles.omega) w.setZero();
}

// One trial: its own gas, stepped by its own Stepper through the gas, the
// compaction and the equilibrations. `keep`, when given, takes the system
// and where its steps' wall time went.
PrepareTrial run_trial(const PrepareConfig& c, const std::vector<double>& radii, double mu_c, bool quiet,
                       System* keep, StepPhases* keep_phases) {
  const auto start = std::chrono::steady_clock::now();
  const PrepareSettings& ps = c.prepare;
  Stepper stepper;
  System s = make_gas(radii, ps.initial_porosity, c.engine, c.seed, stepper);
  PrepareTrial t;
  t.compaction_friction = mu_c;
  char label[64];
  std::snprintf(label, sizeof label, "compaction mu_c=%.4f", mu_c);
  s.material.friction = mu_c;
  s.material.damping_ratio = ps.damping_ratio;
  const std::int64_t gas_steps =
      compress_gas(s, stepper, ps.gas_rate, ps.gas_porosity, ps.gas_stress_fraction * c.mean_stress, ps.max_steps);
  // The compaction: the servo to the target stress with mu_c. Once the
  // packing carries arrest_stress_fraction of it, it is loaded; an arrested
  // compaction ends when a loaded packing, creeping denser under the load,
  // reaches the target porosity (a converged one only when it is in
  // equilibrium). Watched every 10 steps.
  const double loaded_stress = ps.arrest_stress_fraction * c.mean_stress;
  const bool arrest = ps.protocol == CompactionEnd::arrested && c.target_porosity.has_value();
  const LoadWatch watch = [&](const System& now, double p) {
    if (p >= 0.1 * c.mean_stress) t.max_inertial_number = std::max(t.max_inertial_number, inertial_number(now, p));
    if (p < loaded_stress) return false;
    const double n = porosity(now);
    if (t.load_porosity == 0.0) t.load_porosity = n;
    return arrest && n <= *c.target_porosity;
  };
  const ServoOutcome a = equilibrate(s, stepper, c.mean_stress, ps.servo, ps.max_steps, quiet, label, watch);
  t.arrested = a.stopped;
  t.compaction_porosity = porosity(s);
  // Re-equilibrate with the shearing friction but still the preparation's
  // damping: the contacts that the lower friction lets slide then settle
  // quasi-statically instead of collapsing the loose structure dynamically.
  // Damping does not enter the static state, so it is set back afterwards.
  s.material.friction = c.engine.material.friction;
  std::snprintf(label, sizeof label, "re-equilibration mu=%.3f", s.material.friction);
  const ServoOutcome b = equilibrate(s, stepper, c.mean_stress, ps.servo, ps.max_steps, quiet, label);
  // At rest, then held again: the servo's criteria must hold without the
  // vibration too (a loose packing's residual imbalance sets some of it
  // moving again: quenched again then, a few times at most).
  ServoOutcome held;
  for (int quench_round = 0; quench_round < kQuenchRounds; ++quench_round) {
    quench(s);
    const ServoOutcome h = equilibrate(s, stepper, c.mean_stress, ps.servo, ps.max_steps, quiet, "at rest");
    held.steps += h.steps;
    held.converged = h.converged;
    if (h.converged && s.kinetic_energy() < kMaxKineticEnergyRatio * s.elastic_energy()) break;
  }
  s.material.damping_ratio = c.engine.material.damping_ratio;
  const Vec3 principal = principal_values(contact_stress(s));
  t.porosity = porosity(s);
  t.mean_stress = mean_stress(principal);
  t.stress_anisotropy = (principal[0] - principal[2]) / t.mean_stress;
  t.unbalanced_force = unbalanced_force(s);
  const double elastic = s.elastic_energy();
  t.kinetic_energy_ratio = elastic > 0.0 ? s.kinetic_energy() / elastic : 1.0;
  t.steps = gas_steps + a.steps + b.steps + held.steps;
  t.compaction_capped = !a.converged && !a.stopped;
  t.converged = b.converged && held.converged && t.kinetic_energy_ratio < kMaxKineticEnergyRatio;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // One line per trial (none with --quiet: job_log.hpp).
  if (!quiet)
    std::fprintf(stderr,
                 "trial mu_c=%.4f: porosity %.5f (%.5f after compaction%s, %.5f when loaded), p' %.2f kPa, "
                 "(s1-s3)/p %.4f, unbalanced %.4f, KE/elastic %.1e, max inertial number %.1e, %lld steps "
                 "(gas %lld, compaction %lld%s, re-equilibration %lld, at rest %lld), %.1f s%s\n",
                 mu_c, t.porosity, t.compaction_porosity, t.arrested ? ", arrested" : "", t.load_porosity,
                 t.mean_stress / 1e3, t.stress_anisotropy, t.unbalanced_force, t.kinetic_energy_ratio,
                 t.max_inertial_number, static_cast<long long>(t.steps), static_cast<long long>(gas_steps),
                 static_cast<long long>(a.steps), t.compaction_capped ? " at the cap" : "",
                 static_cast<long long>(b.steps), static_cast<long long>(held.steps), t.seconds,
                 t.converged ? "" : " (not converged)");
  if (keep) *keep = std::move(s);
  if (keep_phases) *keep_phases = std::move(stepper.phases);
  return t;
}

}  // namespace

PrepareResult prepare_sample(const PrepareConfig& c, bool quiet) {
  const auto radii = radii_from_distribution(c.diameters, c.counts, c.seed);
  PrepareResult r;
  std::vector<System> systems;
  std::vector<StepPhases> phases;
  const bool arrested = c.prepare.protocol == CompactionEnd::arrested;
  const double aim_offset = arrested ? c.prepare.arrest_margin : 0.0;
  auto trial = [&](double mu) {
    System s;
    StepPhases p;
    r.trials.push_back(run_trial(c, radii, mu, quiet, &s, &p));
    systems.push_back(std::move(s));
    phases.push_back(std::move(p));
    const PrepareTrial& t = r.trials.back();
    return trial_porosity(t.porosity, t.arrested, c.target_porosity.value_or(t.porosity), aim_offset);
  };
  if (c.prepare.compaction_friction || !c.target_porosity) {
    trial(c.prepare.compaction_friction.value_or(c.engine.material.friction));
    r.chosen = 0;
  } else {
    r.chosen = calibrate_compaction_friction(*c.target_porosity, aim_offset, c.prepare,
                                             c.prepare.friction_max.value_or(c.engine.material.friction), trial);
  }
  r.system = std::move(systems[r.chosen]);
  r.phases = std::move(phases[r.chosen]);
  return r;
}

int prepare_command(const std::string& config_path, const std::string& output_path, std::optional<int> threads,
                    bool quiet) {
  require_regular_input(config_path, "config");
  const PrepareConfig c = read_prepare_config(config_path);
  omp_set_num_threads(threads.value_or(c.engine.threads));
  // Before any work: the output is not the config, is a regular file or
  // absent, and has one writer (io/output_lock.hpp).
  check_output_directory(output_path);
  require_not_an_input(output_path, config_path, "the config");
  require_not_an_input(lock_path(output_path), config_path, "the config");
  require_replaceable_output(output_path);
  const OutputLock lock(output_path);
  lock.remove_stale_temporaries(output_path, {config_path});
  {
    // Room for the particles' arrays at least (seven 3-vectors and the
    // radius, 22 doubles a sphere; the sample is larger still), before
    // hours of compaction.
    std::size_t n = 0;
    for (std::int64_t k : c.counts) n += static_cast<std::size_t>(k);
    require_room(output_path, n * 22 * sizeof(double), "the sample's particles");
  }
  const auto start = std::chrono::steady_clock::now();
  const JobLog log("dem prepare", quiet, start);
  log.start(describe_prepare(config_path, output_path, c, threads.value_or(c.engine.threads)));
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
    const auto doubles = [&](const char* name, const char* units, double PrepareTrial::*field) {
      std::vector<double> v(n);
      for (std::size_t k = 0; k < n; ++k) v[k] = r.trials[k].*field;
      h5::write_doubles(g, name, v.data(), {n}, units);
    };
    const auto integers = [&](const char* name, auto PrepareTrial::*field) {
      std::vector<std::int64_t> v(n);
      for (std::size_t k = 0; k < n; ++k) v[k] = static_cast<std::int64_t>(r.trials[k].*field);
      h5::write_int64s(g, name, v.data(), {n}, "1");
    };
    doubles("compaction_friction", "1", &PrepareTrial::compaction_friction);
    doubles("porosity", "1", &PrepareTrial::porosity);
    doubles("compaction_porosity", "1", &PrepareTrial::compaction_porosity);
    doubles("load_porosity", "1", &PrepareTrial::load_porosity);
    doubles("mean_stress", "Pa", &PrepareTrial::mean_stress);
    doubles("stress_anisotropy", "1", &PrepareTrial::stress_anisotropy);
    doubles("unbalanced_force", "1", &PrepareTrial::unbalanced_force);
    doubles("kinetic_energy_ratio", "1", &PrepareTrial::kinetic_energy_ratio);
    doubles("max_inertial_number", "1", &PrepareTrial::max_inertial_number);
    doubles("seconds", "s", &PrepareTrial::seconds);
    integers("steps", &PrepareTrial::steps);  // (counts and flags: dimensionless)
    integers("converged", &PrepareTrial::converged);
    integers("arrested", &PrepareTrial::arrested);
    h5::write_attr(g, "chosen", static_cast<std::int64_t>(r.chosen));
    h5::write_attr(g, "protocol", std::string(to_string(c.prepare.protocol)));
    h5::write_attr(file, "compaction_friction", chosen.compaction_friction);
    h5::write_attr(file, "stress_anisotropy", chosen.stress_anisotropy);
    h5::write_attr(file, "unbalanced_force", chosen.unbalanced_force);
    h5::write_attr(file, "kinetic_energy_ratio", chosen.kinetic_energy_ratio);
    if (c.target_porosity) h5::write_attr(file, "target_porosity", *c.target_porosity);
    h5::write_attr(file, "prepare_seconds",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  write_file_atomically(output_path, sealed_bytes(file));
  log.done(describe_prepare_end(output_path, r));
  return 0;
}

}  // namespace qs

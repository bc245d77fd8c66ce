#include "quicksand/bench.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "quicksand/control/strain_rate.hpp"
#include "quicksand/core_latency.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/prepare.hpp"
#include "quicksand/replicate.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/workload_bench.hpp"

namespace qs {

namespace {

// The paper's size distribution compacted frictionlessly to 100 kPa: a dense
// periodic assembly representative of the shearing workload.
System quick_sample(const EngineSettings& engine) {
  const std::vector<double> d{0.25e-3, 0.26e-3, 0.27e-3, 0.28e-3, 0.29e-3, 0.30e-3, 0.31e-3, 0.32e-3, 0.33e-3};
  const std::vector<std::int64_t> n{2, 20, 220, 870, 1376, 870, 220, 20, 2};
  Stepper stepper;
  System s = make_gas(radii_from_distribution(d, n, 1), 0.7, engine, 1, stepper);
  s.material.friction = 0.3;
  ServoSettings servo;
  servo.hold_steps = 50;
  servo.unbalanced_tolerance = 0.05;
  equilibrate(s, stepper, 1e5, servo, 100000, true, "bench sample");
  s.material.friction = engine.material.friction;
  return s;
}

// Where the timed steps' wall time went (quicksand/step_phases.hpp), in
// microseconds per step: the team's two parallel regions and what runs on
// one thread between them, then each thread's part of the regions.
void print_phases(const StepPhases& phases, std::int64_t steps) {
  const double us = 1e6 / static_cast<double>(steps);
  std::printf("phases_us_per_step  kick_drift_region %.2f  between_regions %.2f  force_region %.2f\n",
              phases.kick_drift_region * us, phases.between * us, phases.force_region * us);
  for (std::size_t t = 0; t < phases.thread.size(); ++t) {
    const StepPhases::Thread& p = phases.thread[t];
    std::printf("thread %zu  kick_drift %.2f  pairs %.2f  barrier_wait %.2f  shared_sums_and_kick %.2f\n", t,
                p.kick_drift * us, p.pairs * us, p.barrier * us, p.finish * us);
  }
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int bench_command(const BenchOptions& o) {
  EngineSettings engine;
  if (!o.tangential.empty())  // checked before any work
    try {
      engine.contact = ContactModel::with_tangential(o.tangential);
    } catch (const Error& e) {
      throw Error(std::string("bench: --tangential: ") + e.what());
    }
  omp_set_num_threads(o.threads.value_or(1));
  Stepper base_stepper;
  System base = o.sample_path.empty() ? quick_sample(engine) : load_sample(o.sample_path, engine, base_stepper);
  Stepper stepper;  // the timed one
  System s = replicate(base, o.replicate, stepper);
  const long rss_before = peak_rss_kib();
  StrainRateControl utc(Vec3(1e-4, -5e-5, -5e-5), s.cell.h(), s.step);
  // As a run steps between its outputs: unmeasured steps (no per-pair
  // results stored), but the last (the contact count below measures).
  for (int i = 0; i < 50; ++i) stepper.advance(s, utc, false);  // warm-up
  stepper.phases.reset(static_cast<std::size_t>(omp_get_max_threads()));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < o.steps; ++i) stepper.advance(s, utc, i + 1 == o.steps);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const StepPhases phases = stepper.phases;  // the timed steps' alone
  stepper.phases = StepPhases{};
  const Coordination c = coordination(s);
  const double n = static_cast<double>(s.particles.size());
  std::printf(
      "particles %zu  threads %d  steps %lld  contacts %zu  pairs %zu  candidates %zu  list builds %llu  "
      "refreshes %llu  tangential %s\n",
      s.particles.size(), omp_get_max_threads(), static_cast<long long>(o.steps), c.contacts, s.neighbors.size(),
      s.neighbors.candidates.size(), static_cast<unsigned long long>(s.neighbors.builds),
      static_cast<unsigned long long>(s.neighbors.refreshes), s.contact.tangential_name());
  // The peak memory of a run includes its list rebuilds (the old and the new
  // pairs side by side), which a short timed stretch may not reach: one
  // more, untimed, and a step after it.
  s.neighbors.build(s.particles, s.cell);
  stepper.advance(s, utc);
  std::printf("ns_per_particle_step %.2f  steps_per_s %.1f  peak_rss_per_particle_bytes %.0f\n",
              secs * 1e9 / (n * static_cast<double>(o.steps)), static_cast<double>(o.steps) / secs,
              std::max(rss_before, peak_rss_kib()) * 1024.0 / n);
  print_phases(phases, o.steps);
  // (After the timed steps, so as not to disturb them.)
  const double ns = core_to_core_ns();
  if (std::isfinite(ns)) std::printf("core_to_core_ns %.0f\n", ns);  // (NaN: a team of one thread)
  if (o.workload) workload_bench(o, base);
  return 0;
}

}  // namespace qs

#include "quicksand/stepper.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "quicksand/control/control.hpp"
#include "quicksand/matrix_entries.hpp"
#include "quicksand/simd_target.hpp"
#include "quicksand/system.hpp"
#include "quicksand/team.hpp"
#include "particle_passes.hpp"

namespace qs {


namespace {
// One pair's part of particle i's force and torque (entry: 2 * pair + 1
// if i is the pair's `second`).
inline void add_pair(const System& s, const PairResults& r, std::uint32_t i, std::uint32_t entry, Vec3& f, Vec3& tq) {
  const std::uint32_t c = entry >> 1;
  if (entry & 1u)  // i is `second`: it feels the reaction
    f -= r.force[c];
  else
    f += r.force[c];
  // n x T gives the torque direction for both particles (both arms point
  // from the centre to the contact point, T changes sign with them).
  tq += (s.particles.radius[i] - 0.5 * r.overlap[c]) * r.moment[c];
}
}  // namespace


void Stepper::initialize(System& s, bool state_restored) {
  if (!(s.dt > 0.0)) throw Error("system: time step must be positive");
  if (state_restored && s.results_.force.size() == s.neighbors.size()) return;
  s.neighbors.build(s.particles, s.cell);
  compute_forces(s, 0.0);
}

void Stepper::kick(System& s, double half_dt) {
  on_each_thread([&](std::size_t threads, std::size_t t) { half_kick(s.particles, own_particles(s, threads, t), half_dt); });
}

void Stepper::advance(System& s, Control& control, bool measured) {
  // The drift moves with the cell of the step's start (ds/dt = h^-1 u: the
  // mean field moves with h); the control then sets the cell of the step's
  // end (it reads the last forces and the cell, never positions), so that
  // one pass over the particles can kick, drift and measure how far they
  // moved since the list was built and since its candidates were chosen.
  Cell& cell = s.cell;
  NeighborList& neighbors = s.neighbors;
  const double dt = s.dt;
  const Mat3 h_inv = cell.h_inverse();
  const bool complete = measured || control.reads_state_next() || s.time_step_due(s.step + 1);
  control.apply(s);
  Particles& p = s.particles;
  const std::size_t n = p.size();
  const bool tracked = neighbors.tracks(p);
  // (Eigen evaluates dt (h^-1 u) as the product of dt h^-1 and u.)
  const MatrixEntries h_entries(cell.h()), dt_h_inv_entries(Mat3(dt * h_inv));
  const Vec3* s_build = tracked ? neighbors.reference_positions().data() : nullptr;
  const Vec3* s_refresh = tracked ? neighbors.refresh_positions().data() : nullptr;
  const auto drift = [&](std::size_t threads, std::size_t t) {
    const double started = omp_get_wtime();
    const ThreadRange mine = own_particles(s, threads, t);
    const DriftMaxima m =
        tracked ? kick_and_drift<true>(p, mine, dt, s.pending_half_kick, dt_h_inv_entries, h_entries, s_build, s_refresh)
                : kick_and_drift<false>(p, mine, dt, s.pending_half_kick, dt_h_inv_entries, h_entries, nullptr, nullptr);
    if (StepPhases::Thread* timed = phases.of(t)) timed->kick_drift += omp_get_wtime() - started;
    return m;
  };
  const double drift_started = omp_get_wtime();
  double max_speed2 = 0.0, since_build2 = 0.0, since_refresh2 = 0.0;
  // One thread: no OpenMP region (quicksand/team.hpp); a team reduces the maxima in one.
  if (single_thread_team()) {
    const DriftMaxima m = drift(1, 0);
    max_speed2 = m.speed2;
    since_build2 = m.since_build2;
    since_refresh2 = m.since_refresh2;
  } else {
#pragma omp parallel reduction(max : max_speed2, since_build2, since_refresh2)
    {
      const DriftMaxima m =
          drift(static_cast<std::size_t>(omp_get_num_threads()), static_cast<std::size_t>(omp_get_thread_num()));
      max_speed2 = m.speed2;
      since_build2 = m.since_build2;
      since_refresh2 = m.since_refresh2;
    }
  }
  const double drifted = omp_get_wtime();
  if (phases.timing()) phases.kick_drift_region += drifted - drift_started;
  // Sanity guard: a particle that jumps a whole skin in one step means dt is
  // far too large for the contact stiffness (the list itself is checked every
  // step, so it stays valid; the dynamics does not).
  if (!(std::sqrt(max_speed2) * dt < neighbors.skin)) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (!(p.u[i].squaredNorm() <= p.u[worst].squaredNorm())) worst = i;
    throw Error("simulation: particle " + std::to_string(worst) + " moved " +
                std::to_string(p.u[worst].norm() * dt) + " m in one step at step " + std::to_string(s.step + 1) +
                ", more than the Verlet skin (" + std::to_string(neighbors.skin) +
                " m): unstable, reduce the time step");
  }
  const NeighborList::Due due =
      tracked ? neighbors.due_after(since_build2, since_refresh2, cell) : NeighborList::Due::rebuild;
  if (due == NeighborList::Due::rebuild)
    neighbors.build(p, cell);
  else if (due == NeighborList::Due::refresh)
    neighbors.refresh(p, cell);
  s.pending_half_kick = 0.0;
  const double forces_started = omp_get_wtime();
  forces_then_kick(s, dt, complete, complete);
  if (phases.timing()) {
    phases.between += forces_started - drifted;
    phases.force_region += omp_get_wtime() - forces_started;
  }
  if (!complete) s.pending_half_kick = 0.5 * dt;
  ++s.step;
  s.time += dt;
  // (At the step's end, so that what looks one step ahead, the run's output
  // schedule through the control's next cell, sees the coming step's dt.)
  if (s.time_step_due(s.step)) s.adapt_time_step();
  if (complete) control.after_step(s);
}


const ThreadPlan& Stepper::thread_plan(const System& s) {
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  const std::vector<double>& shares = balance.shares(threads);
  if (!plan_.fits(s.neighbors, s.particles.size(), threads) || plan_.shares() != shares) {
    plan_.build(s.neighbors, s.particles.size(), threads, shares);
    partial_force_.assign(plan_.shared_particle.size(), Vec3::Zero());
    partial_torque_.assign(plan_.shared_particle.size(), Vec3::Zero());
  }
  return plan_;
}

ThreadRange Stepper::own_particles(const System& s, std::size_t threads, std::size_t t) const {
  return plan_.fits(s.neighbors, s.particles.size(), threads) ? plan_.particles(t)
                                                              : even_range(s.particles.size(), threads, t);
}

void Stepper::compute_forces(System& s, double history_dt) {
  if (s.pending_half_kick != 0.0) kick(s, s.pending_half_kick);
  s.pending_half_kick = 0.0;
  forces_then_kick(s, history_dt, false, true);
}

void Stepper::forces_then_kick(System& s, double history_dt, bool kick_after, bool pair_results) {
  // The per-pair results of pairs that are apart stay zero from step to
  // step; they are set to zero once for every new numbering of the pairs.
  PairResults& r = s.results_;
  if (s.results_layout_ != s.neighbors.layout || r.force.size() != s.neighbors.size()) {
    const std::size_t m = s.neighbors.size();
    // With room to spare: the list's size drifts from build to build, and
    // growing by exactly what is needed would touch fresh pages each time.
    if (r.force.capacity() < m) {
      const std::size_t room = m + s.particles.size() / 4;
      r.force.reserve(room);
      r.overlap.reserve(room);
      r.moment.reserve(room);
    }
    r.force.assign(m, Vec3::Zero());
    r.overlap.assign(m, 0.0);
    r.moment.assign(m, Vec3::Zero());
    s.results_layout_ = s.neighbors.layout;
  }
  thread_plan(s);
  const bool planned = pair_forces(s, history_dt, kick_after, pair_results);
  s.complete_ = pair_results;  // (a step without them also leaves its closing kick)
  if (planned) {
    balance.update();
    return;
  }
  gather_all_forces(s);  // (a team of another size than planned)
  if (kick_after) kick(s, 0.5 * s.dt);
}

// The rest of each shared particle's sum, from its partial sum on: the
// pairs after the range of the thread that started it, in pair order.
void Stepper::finish_shared(System& s, std::size_t slot) {
  const std::uint32_t i = plan_.shared_particle[slot];
  Vec3 f = partial_force_[slot], tq = partial_torque_[slot];
  for (std::size_t e = plan_.shared_entry_start[slot]; e < plan_.shared_entry_start[slot + 1]; ++e)
    add_pair(s, s.results_, i, plan_.shared_entries[e], f, tq);
  s.particles.force[i] = f;
  s.particles.torque[i] = tq;
}

// Every particle's sum over its pairs in ascending pair order: one pass
// over the pairs in order (serial: a team of another size than planned is
// the exception, and this needs no index of each particle's pairs).
void Stepper::gather_all_forces(System& s) {
  Particles& p = s.particles;
  const NeighborList& nl = s.neighbors;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  for (std::size_t c = 0; c < nl.size(); ++c) {
    const auto entry = static_cast<std::uint32_t>(2 * c);
    add_pair(s, s.results_, nl.first[c], entry, p.force[nl.first[c]], p.torque[nl.first[c]]);
    add_pair(s, s.results_, nl.second[c], entry + 1, p.force[nl.second[c]], p.torque[nl.second[c]]);
  }
}

}  // namespace qs

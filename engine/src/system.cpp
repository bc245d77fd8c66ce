#include "quicksand/system.hpp"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "quicksand/contact/damping.hpp"
#include "quicksand/contact/history_block.hpp"
#include "quicksand/contact/hertz.hpp"
#include "quicksand/contact/mindlin_deresiewicz.hpp"
#include "quicksand/contact/mindlin_noslip.hpp"
#include "quicksand/control/control.hpp"
#include "quicksand/matrix_entries.hpp"
#include "quicksand/simd_target.hpp"
#include "quicksand/team.hpp"
#if defined(QUICKSAND_SIMD_INTRINSICS)
#include <immintrin.h>
#endif

namespace qs {

TangentialLaw parse_tangential_law(const std::string& name, const std::string& source) {
  if (name == MindlinNoSlip::name) return TangentialLaw::mindlin_noslip;
  if (name == MindlinDeresiewicz::name) return TangentialLaw::mindlin_deresiewicz;
  throw Error(source + " must be \"mindlin_noslip\" or \"mindlin_deresiewicz\", got \"" + name + "\"");
}

const char* to_string(TangentialLaw law) {
  return law == TangentialLaw::mindlin_noslip ? MindlinNoSlip::name : MindlinDeresiewicz::name;
}

void System::initialize(bool state_restored) {
  if (!(dt > 0.0)) throw Error("system: time step must be positive");
  if (state_restored && pair_force.size() == neighbors.size()) return;
  neighbors.build(particles, cell);
  compute_forces(0.0);
}

QUICKSAND_SIMD_BEGIN
namespace {
// The passes over the particles, as SIMD loops over particles with each
// particle's operations those of the Eigen expressions they replace, in
// their order: u + (dt/2 m^-1) F, omega + (dt/2 I^-1) T, s + dt (h^-1 u)
// (which Eigen evaluates as s + (dt h^-1) u), and |h (s - s_ref)|^2 as
// (x0^2 + x1^2) + x2^2. (Per particle in Eigen they were a tenth of a
// step: 3-vectors leave most of a SIMD unit idle.)
// Each a function of its own: an OpenMP-outlined loop would not carry the
// SIMD target (quicksand/simd_target.hpp).

// One particle's half kick on the raw arrays; its new velocity is also
// returned (kept in registers by the drift).
struct HalfKick {
  double* u;
  double* w;
  const double *f, *t, *inv_mass, *inv_inertia;
  explicit HalfKick(Particles& p)
      : u(p.u.data()->data()), w(p.omega.data()->data()), f(p.force.data()->data()),
        t(p.torque.data()->data()), inv_mass(p.inv_mass.data()), inv_inertia(p.inv_inertia.data()) {}
  void apply(std::size_t i, double half_dt, double& u0, double& u1, double& u2) const {
    const double a = half_dt * inv_mass[i], b = half_dt * inv_inertia[i];
    u0 = u[3 * i] + a * f[3 * i];
    u1 = u[3 * i + 1] + a * f[3 * i + 1];
    u2 = u[3 * i + 2] + a * f[3 * i + 2];
    u[3 * i] = u0;
    u[3 * i + 1] = u1;
    u[3 * i + 2] = u2;
    for (std::size_t c = 0; c < 3; ++c) w[3 * i + c] = w[3 * i + c] + b * t[3 * i + c];
  }
};

// The half kick of particles [r.begin, r.end).
void half_kick(Particles& p, ThreadRange r, double half_dt) {
  const HalfKick kick(p);
#pragma omp simd
  for (std::size_t i = r.begin; i < r.end; ++i) {
    double u0, u1, u2;
    kick.apply(i, half_dt, u0, u1, u2);
  }
}

// The largest squared speed and displacements since the list's build and
// refresh of a kick-and-drift pass.
struct DriftMaxima {
  double speed2 = 0.0, since_build2 = 0.0, since_refresh2 = 0.0;
};

// The half kick and the drift of particles [r.begin, r.end) with the cell
// of the step's start; with references (tracked), the displacements too.
// A closing half kick the last step left (pending_half_dt > 0) comes first.
template <bool tracked, bool pending>
DriftMaxima kick_and_drift(Particles& p, ThreadRange r, double dt, double pending_half_dt, const MatrixEntries& dt_h_inv,
                           const MatrixEntries& h, const Vec3* build_reference, const Vec3* refresh_reference) {
  const HalfKick kick(p);
  double* s = p.s.data()->data();
  const double* sb = tracked ? build_reference->data() : nullptr;
  const double* sr = tracked ? refresh_reference->data() : nullptr;
  const double half_dt = 0.5 * dt;
  double speed2 = 0.0, since_build2 = 0.0, since_refresh2 = 0.0;
#pragma omp simd reduction(max : speed2, since_build2, since_refresh2)
  for (std::size_t i = r.begin; i < r.end; ++i) {
    double u0, u1, u2;
    if constexpr (pending) kick.apply(i, pending_half_dt, u0, u1, u2);
    kick.apply(i, half_dt, u0, u1, u2);
    double v0, v1, v2;
    dt_h_inv.apply(u0, u1, u2, v0, v1, v2);
    const double s0 = s[3 * i] + v0, s1 = s[3 * i + 1] + v1, s2 = s[3 * i + 2] + v2;
    s[3 * i] = s0;
    s[3 * i + 1] = s1;
    s[3 * i + 2] = s2;
    const double speed = (u0 * u0 + u1 * u1) + u2 * u2;
    speed2 = speed2 < speed ? speed : speed2;  // (std::max's order)
    if constexpr (tracked) {
      double d0, d1, d2;
      h.apply(s0 - sb[3 * i], s1 - sb[3 * i + 1], s2 - sb[3 * i + 2], d0, d1, d2);
      const double built = (d0 * d0 + d1 * d1) + d2 * d2;
      h.apply(s0 - sr[3 * i], s1 - sr[3 * i + 1], s2 - sr[3 * i + 2], d0, d1, d2);
      const double refreshed = (d0 * d0 + d1 * d1) + d2 * d2;
      since_build2 = since_build2 < built ? built : since_build2;
      since_refresh2 = since_refresh2 < refreshed ? refreshed : since_refresh2;
    }
  }
  return {speed2, since_build2, since_refresh2};
}

template <bool tracked>
DriftMaxima kick_and_drift(Particles& p, ThreadRange r, double dt, double pending_half_dt, const MatrixEntries& dt_h_inv,
                           const MatrixEntries& h, const Vec3* build_reference, const Vec3* refresh_reference) {
  return pending_half_dt != 0.0
             ? kick_and_drift<tracked, true>(p, r, dt, pending_half_dt, dt_h_inv, h, build_reference, refresh_reference)
             : kick_and_drift<tracked, false>(p, r, dt, 0.0, dt_h_inv, h, build_reference, refresh_reference);
}
}  // namespace
QUICKSAND_SIMD_END

void System::kick(double half_dt) {
  on_each_thread([&](std::size_t threads, std::size_t t) { half_kick(particles, own_particles(threads, t), half_dt); });
}

void System::advance(Control& control, bool measurable) {
  // The drift moves with the cell of the step's start (ds/dt = h^-1 u: the
  // mean field moves with h); the control then sets the cell of the step's
  // end (it reads the last forces and the cell, never positions), so that
  // one pass over the particles can kick, drift and measure how far they
  // moved since the list was built and since its candidates were chosen.
  const Mat3 h_inv = cell.h_inverse();
  measurable = measurable || control.needs_measurable_step();
  control.apply(*this);
  const std::size_t n = particles.size();
  Particles& p = particles;
  const bool tracked = neighbors.tracks(p);
  // (Eigen evaluates dt (h^-1 u) as the product of dt h^-1 and u.)
  const MatrixEntries h_entries(cell.h()), dt_h_inv_entries(Mat3(dt * h_inv));
  const Vec3* s_build = tracked ? neighbors.reference_positions().data() : nullptr;
  const Vec3* s_refresh = tracked ? neighbors.refresh_positions().data() : nullptr;
  const auto drift = [&](std::size_t threads, std::size_t t) {
    const double started = omp_get_wtime();
    const ThreadRange mine = own_particles(threads, t);
    const DriftMaxima m =
        tracked ? kick_and_drift<true>(p, mine, dt, pending_half_kick_, dt_h_inv_entries, h_entries, s_build, s_refresh)
                : kick_and_drift<false>(p, mine, dt, pending_half_kick_, dt_h_inv_entries, h_entries, nullptr, nullptr);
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
                std::to_string(p.u[worst].norm() * dt) + " m in one step at step " + std::to_string(step + 1) +
                ", more than the Verlet skin (" + std::to_string(neighbors.skin) +
                " m): unstable, reduce the time step");
  }
  const NeighborList::Due due =
      tracked ? neighbors.due_after(since_build2, since_refresh2, cell) : NeighborList::Due::rebuild;
  if (due == NeighborList::Due::rebuild)
    neighbors.build(particles, cell);
  else if (due == NeighborList::Due::refresh)
    neighbors.refresh(particles, cell);
  pending_half_kick_ = 0.0;
  const double forces_started = omp_get_wtime();
  forces_then_kick(dt, measurable, measurable);
  if (phases.timing()) {
    phases.between += forces_started - drifted;
    phases.force_region += omp_get_wtime() - forces_started;
  }
  if (!measurable) pending_half_kick_ = 0.5 * dt;
  ++step;
  time += dt;
}

namespace {
// Thread t's share of `total` items when the team is not the planned one.
ThreadRange even_range(std::size_t total, std::size_t threads, std::size_t t) {
  const std::size_t q = total / threads, r = total % threads;
  const std::size_t begin = t < r ? t * (q + 1) : t * q + r;
  return {begin, begin + (t < r ? q + 1 : q)};
}
}  // namespace

const ThreadPlan& System::thread_plan() {
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  const std::vector<double>& shares = balance.shares(threads);
  if (!plan_.fits(neighbors, particles.size(), threads) || plan_.shares() != shares) {
    plan_.build(neighbors, particles.size(), threads, shares);
    partial_force_.assign(plan_.shared_particle.size(), Vec3::Zero());
    partial_torque_.assign(plan_.shared_particle.size(), Vec3::Zero());
  }
  return plan_;
}

ThreadRange System::own_particles(std::size_t threads, std::size_t t) const {
  return plan_.fits(neighbors, particles.size(), threads) ? plan_.particles(t)
                                                          : even_range(particles.size(), threads, t);
}

void System::compute_forces(double history_dt) {
  if (pending_half_kick_ != 0.0) kick(pending_half_kick_);
  pending_half_kick_ = 0.0;
  forces_then_kick(history_dt, false, true);
}

void System::require_measurable(const char* what) const {
  if (!measurable_)
    throw Error(std::string("internal error: ") + what + " was measured after step " + std::to_string(step) +
                ", which was advanced without measurements (its pair results and closing half kick left out)");
}

void System::forces_then_kick(double history_dt, bool kick_after, bool pair_results) {
  // The per-pair results of pairs that are apart stay zero from step to
  // step; they are set to zero once for every new numbering of the pairs.
  if (pair_layout_ != neighbors.layout || pair_force.size() != neighbors.size()) {
    const std::size_t m = neighbors.size();
    // With room to spare: the list's size drifts from build to build, and
    // growing by exactly what is needed would touch fresh pages each time.
    if (pair_force.capacity() < m) {
      const std::size_t room = m + particles.size() / 4;
      pair_force.reserve(room);
      pair_overlap.reserve(room);
      pair_moment.reserve(room);
    }
    pair_force.assign(m, Vec3::Zero());
    pair_overlap.assign(m, 0.0);
    pair_moment.assign(m, Vec3::Zero());
    pair_layout_ = neighbors.layout;
  }
  thread_plan();
  const bool planned = law == TangentialLaw::mindlin_noslip
                           ? compute_pair_forces<MindlinNoSlip>(history_dt, kick_after, pair_results)
                           : compute_pair_forces<MindlinDeresiewicz>(history_dt, kick_after, pair_results);
  measurable_ = pair_results;  // (a step without them also leaves its closing kick)
  if (planned) {
    balance.update();
    return;
  }
  gather_all_forces();  // (a team of another size than planned)
  if (kick_after) kick(0.5 * dt);
}

// The rest of each shared particle's sum, from its partial sum on: the
// pairs after the range of the thread that started it, in pair order.
void System::finish_shared(std::size_t slot) {
  const std::uint32_t i = plan_.shared_particle[slot];
  Vec3 f = partial_force_[slot], tq = partial_torque_[slot];
  for (std::size_t e = plan_.shared_entry_start[slot]; e < plan_.shared_entry_start[slot + 1]; ++e)
    add_pair(i, plan_.shared_entries[e], f, tq);
  particles.force[i] = f;
  particles.torque[i] = tq;
}

// The contact pipeline: geometry, Hertz normal force, normal damping, history
// rotation, tangential law, tangential damping; then the forces onto the
// particles. Each pair's results also go to per-pair arrays (for the
// measurements, and for the sums that cross threads).
//
// Each touching contact is one long chain of dependent square roots and
// divisions, too long for the CPU to overlap two contacts. So the pairs go in
// blocks, and each stage runs over all touching contacts of a block before
// the next: within a stage consecutive contacts are independent and overlap.
// Every contact still sees exactly the same operations in the same order.
namespace {
constexpr std::size_t kPrefetchAbove = 16384;  // particles (~15 MB of particle and pair data)
constexpr std::size_t kEntriesPerLine = 16;    // 4-byte list entries in a 64-byte cache line
// What the stages pass on for the touching pairs of a block, as arrays (one
// entry per touching pair) so that the arithmetic stages run as SIMD loops:
// the same operations per contact, several contacts per instruction.
struct TouchingBlock {
  std::uint32_t c[kPairBlock], i[kPairBlock], j[kPairBlock];  // pair, first, second
  // Stage 1: branch vector and its squared length.
  double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dist2[kPairBlock];
  // Gathered particle data: radii, masses, u_j - u_i, spins.
  double ri[kPairBlock], rj[kPairBlock], mi[kPairBlock], mj[kPairBlock];
  double dux[kPairBlock], duy[kPairBlock], duz[kPairBlock];
  double wix[kPairBlock], wiy[kPairBlock], wiz[kPairBlock], wjx[kPairBlock], wjy[kPairBlock], wjz[kPairBlock];
  // Stage 2: unit normal, tangential relative velocity, Hertz and damping.
  double nx[kPairBlock], ny[kPairBlock], nz[kPairBlock], vtx[kPairBlock], vty[kPairBlock], vtz[kPairBlock];
  double overlap[kPairBlock], m_eff[kPairBlock], n_elastic[kPairBlock], n_total[kPairBlock];
  double kt[kPairBlock];  // 8 G* a
  // Stages 3-4: the histories (and 1 where the pair touched before).
  HistoryBlock h;
  double touched[kPairBlock];
  // Stage 5: the pair's force on i and n x (tangential force).
  double fx[kPairBlock], fy[kPairBlock], fz[kPairBlock], mx[kPairBlock], my[kPairBlock], mz[kPairBlock];
};

// x projected into the plane normal to n, then turned by `twist` about n
// (x - (x.n) n, plus twist n x that), in Eigen's order; also its norm.
inline void project_and_twist(double nx, double ny, double nz, double twist, double x0, double x1, double x2,
                              double& r0, double& r1, double& r2, double& norm) {
  const double x_n = (x0 * nx + x1 * ny) + x2 * nz;
  const double p0 = x0 - x_n * nx, p1 = x1 - x_n * ny, p2 = x2 - x_n * nz;
  r0 = p0 + twist * (ny * p2 - nz * p1);
  r1 = p1 + twist * (nz * p0 - nx * p2);
  r2 = p2 + twist * (nx * p1 - ny * p0);
  norm = std::sqrt((r0 * r0 + r1 * r1) + r2 * r2);
}
}  // namespace

// The pair kernel's unit normal, recomputed with its operations in its
// order (stages 1 and 2), so it is the same bits; zero for a pair apart.
Vec3 System::contact_normal(std::size_t c) const {
  const NeighborList& nl = neighbors;
  if (!nl.touching[c]) return Vec3::Zero();
  const Vec3& si = particles.s[nl.first[c]];
  const Vec3& sj = particles.s[nl.second[c]];
  const Vec3i k = nl.shift[c].vector();
  double d0, d1, d2;
  MatrixEntries(cell.h()).apply((sj[0] + k[0]) - si[0], (sj[1] + k[1]) - si[1], (sj[2] + k[2]) - si[2], d0, d1, d2);
  const double dist = std::sqrt((d0 * d0 + d1 * d1) + d2 * d2);
  return Vec3(d0 / dist, d1 / dist, d2 / dist);
}

QUICKSAND_SIMD_BEGIN
template <class Tangential>
bool System::compute_pair_forces(double history_dt, bool kick_after, bool pair_results) {
  Particles& p = particles;
  const ThreadPlan& plan = plan_;
  NeighborList& nl = neighbors;
  const Mat3& h = cell.h();
  const Mat3& L = cell.velocity_gradient();
  const double e_eff = material.effective_modulus();
  const double g_eff = material.effective_shear_modulus();
  const double mu = material.friction;
  const double beta = material.damping_ratio;
  // h and L as scalars for the SIMD stages (h d and L d in Eigen's order).
  const MatrixEntries h_entries(h), l_entries(L);
  // A large sample is not in cache. While a block computes, the pair
  // kernel fetches what the next blocks read: the second particles of the
  // next block's pairs (a scattered load), with the lines their force and
  // torque will be added to and their thread-plan slots (if any particle
  // is shared); and the list entries two blocks ahead, whose four streams
  // advance too slowly (a line per 16 candidates) for the hardware
  // prefetcher to keep them in cache.
  // (A sample that fits in cache runs 5 % slower with the extra
  // instructions: 3 600 spheres did; 28 800 ran as fast or, while other
  // tenants loaded the memory, 11 % faster; 230 400 and 1 843 200 ran 12 %
  // and 6 % faster than with the second particle's own data alone, and the
  // list entries gained 7-10 % more at 230 400.)
  const bool prefetch = p.size() > kPrefetchAbove;
  const bool any_shared = !plan.shared_particle.empty();
  // A particle's slot in the plan's partial sums (none without shared
  // particles, one thread: the slots are not read then, 1-2 %).
  const auto slot_of = [&](std::uint32_t x) { return any_shared ? plan.slot[x] : ThreadPlan::kNotShared; };
  // One block, as a function of its own: the OpenMP-outlined loop body
  // would not carry this region's SIMD target (quicksand/simd_target.hpp).
  // The pipeline runs over the candidates (NeighborList::candidates): a
  // block is 64 consecutive candidates, [x_begin, x_end) in that list.
  const std::uint32_t* candidate = nl.candidates.data();
  const std::size_t candidates = nl.candidates.size();
  const auto pair_block = [&](std::size_t x_begin, std::size_t x_end, bool planned, std::size_t tid) {
    TouchingBlock t;
    std::uint32_t apart[kPairBlock];
    std::size_t k = 0, k_apart = 0;
    // Stage 1: which pairs touch. A SIMD loop for the branch vectors d = h
    // (s_j + k - s_i), then the
    // pairs sorted into two lists without a branch: touching or not is a
    // coin toss from pair to pair, and a mispredicted branch per pair cost
    // more than the rest of this stage.
    const std::size_t pairs = x_end - x_begin;
    const double* s_all = p.s.data()->data();
    const ImageShift* shift_all = nl.candidate_shift.data() + x_begin;
    const std::uint32_t* first_all = nl.candidate_first.data() + x_begin;
    const std::uint32_t* second_all = nl.candidate_second.data() + x_begin;
    double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dist2[kPairBlock], touching[kPairBlock];
    if (prefetch) {
      for (std::size_t x = x_begin + 2 * kPairBlock; x < x_end + 2 * kPairBlock && x < candidates;
           x += kEntriesPerLine) {
        __builtin_prefetch(&candidate[x]);
        __builtin_prefetch(&nl.candidate_first[x]);
        __builtin_prefetch(&nl.candidate_second[x]);
        __builtin_prefetch(&nl.candidate_shift[x]);
      }
      for (std::size_t x = x_begin + kPairBlock; x < x_end + kPairBlock && x < candidates; ++x) {
        const std::uint32_t ahead = nl.candidate_second[x];
        __builtin_prefetch(&p.s[ahead]);
        __builtin_prefetch(&p.radius[ahead]);
        __builtin_prefetch(&p.u[ahead]);
        __builtin_prefetch(&p.omega[ahead]);
        __builtin_prefetch(&p.mass[ahead]);
        __builtin_prefetch(&p.force[ahead], 1);
        __builtin_prefetch(&p.torque[ahead], 1);
        if (any_shared) __builtin_prefetch(&plan.slot[ahead]);
      }
    }
#pragma omp simd
    for (std::size_t q = 0; q < pairs; ++q) {
      const std::size_t i = first_all[q], j = second_all[q];
      const std::uint32_t image = shift_all[q].code();
      const double x0 = (s_all[3 * j] + ImageShift::component(image, 0)) - s_all[3 * i];
      const double x1 = (s_all[3 * j + 1] + ImageShift::component(image, 1)) - s_all[3 * i + 1];
      const double x2 = (s_all[3 * j + 2] + ImageShift::component(image, 2)) - s_all[3 * i + 2];
      double d0, d1, d2;
      h_entries.apply(x0, x1, x2, d0, d1, d2);
      const double rsum = p.radius[i] + p.radius[j];
      const double r2 = (d0 * d0 + d1 * d1) + d2 * d2;
      dx[q] = d0;
      dy[q] = d1;
      dz[q] = d2;
      dist2[q] = r2;
      touching[q] = r2 < rsum * rsum ? 1.0 : 0.0;
    }
    std::size_t sorted = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    // Eight candidates at a time: each field's touching lanes compressed to
    // the front of a register and stored at the list's end (a store past it
    // stays inside the block's arrays: k <= q, so k + 8 <= q + 8 <= pairs).
    for (; sorted + 8 <= pairs; sorted += 8) {
      const std::size_t q = sorted;
      const __mmask8 touches = _mm512_cmp_pd_mask(_mm512_loadu_pd(touching + q), _mm512_setzero_pd(), _CMP_NEQ_OQ);
      const __mmask8 apart_lanes = static_cast<__mmask8>(~touches);
      const auto compress_pd = [&](double* to, const double* from) {
        _mm512_storeu_pd(to + k, _mm512_maskz_compress_pd(touches, _mm512_loadu_pd(from + q)));
      };
      const auto compress_u32 = [&](std::uint32_t* to, std::size_t at, __mmask8 lanes, const std::uint32_t* from) {
        const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(from + q));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(to + at), _mm256_maskz_compress_epi32(lanes, v));
      };
      compress_pd(t.dx, dx);
      compress_pd(t.dy, dy);
      compress_pd(t.dz, dz);
      compress_pd(t.dist2, dist2);
      compress_u32(t.c, k, touches, candidate + x_begin);
      compress_u32(t.i, k, touches, first_all);
      compress_u32(t.j, k, touches, second_all);
      compress_u32(apart, k_apart, apart_lanes, candidate + x_begin);
      const std::size_t n_touching = static_cast<std::size_t>(__builtin_popcount(touches));
      k += n_touching;
      k_apart += 8 - n_touching;
    }
#endif
    for (std::size_t q = sorted; q < pairs; ++q) {
      const std::uint32_t c = candidate[x_begin + q];
      t.c[k] = c;
      t.i[k] = first_all[q];
      t.j[k] = second_all[q];
      t.dx[k] = dx[q];
      t.dy[k] = dy[q];
      t.dz[k] = dz[q];
      t.dist2[k] = dist2[q];
      apart[k_apart] = c;
      const bool touches = touching[q] != 0.0;
      k += touches;
      k_apart += !touches;
    }
    // (A large sample: the touching pairs' contact records, two lines each,
    // while the next stage computes.)
    if (prefetch)
      for (std::size_t q = 0; q < k; ++q) {
        const char* record = reinterpret_cast<const char*>(&nl.state[t.c[q]]);
        __builtin_prefetch(record);
        __builtin_prefetch(record + sizeof(ContactState) - 1);
      }
    // Pairs apart: no force, and a contact that just opened forgets its
    // history (the results of pairs that were apart already are zero).
    for (std::size_t q = 0; q < k_apart; ++q) {
      const std::uint32_t c = apart[q];
      if (!nl.touching[c]) continue;
      nl.touching[c] = 0;
      nl.state[c].reset();
      pair_force[c].setZero();
      pair_moment[c].setZero();
      pair_overlap[c] = 0.0;
    }
    // The touching pairs' particle data, side by side for the next stage.
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t i = t.i[q], j = t.j[q];
      t.ri[q] = p.radius[i];
      t.rj[q] = p.radius[j];
      t.mi[q] = p.mass[i];
      t.mj[q] = p.mass[j];
      const Vec3 du = p.u[j] - p.u[i];
      t.dux[q] = du[0];
      t.duy[q] = du[1];
      t.duz[q] = du[2];
      t.wix[q] = p.omega[i][0];
      t.wiy[q] = p.omega[i][1];
      t.wiz[q] = p.omega[i][2];
      t.wjx[q] = p.omega[j][0];
      t.wjy[q] = p.omega[j][1];
      t.wjz[q] = p.omega[j][2];
    }
    // Stage 2: normal, relative velocity, Hertz force, normal damping.
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double ri = t.ri[q], rj = t.rj[q];
      const double rsum = ri + rj;
      const double dist = std::sqrt(t.dist2[q]);
      const double dx = t.dx[q], dy = t.dy[q], dz = t.dz[q];
      const double nx = dx / dist, ny = dy / dist, nz = dz / dist;
      const double overlap = rsum - dist;
      const double r_eff = ri * rj / rsum;
      const double m_eff = t.mi[q] * t.mj[q] / (t.mi[q] + t.mj[q]);
      const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
      // Velocity of j's contact point relative to i's, including the image's
      // field velocity L (h k) through L d:
      // v = (u_j - u_i) + L d - omega_j x (arm_j n) - omega_i x (arm_i n).
      // Written in Eigen's order (cross: (a1 b2 - a2 b1, a2 b0 - a0 b2,
      // a0 b1 - a1 b0); dot: (x0 y0 + x1 y1) + x2 y2): the bits depend on it.
      double ldx, ldy, ldz;
      l_entries.apply(dx, dy, dz, ldx, ldy, ldz);
      const double bjx = arm_j * nx, bjy = arm_j * ny, bjz = arm_j * nz;
      const double bix = arm_i * nx, biy = arm_i * ny, biz = arm_i * nz;
      const double wjx = t.wjx[q], wjy = t.wjy[q], wjz = t.wjz[q];
      const double wix = t.wix[q], wiy = t.wiy[q], wiz = t.wiz[q];
      const double vx = t.dux[q] + ldx - (wjy * bjz - wjz * bjy) - (wiy * biz - wiz * biy);
      const double vy = t.duy[q] + ldy - (wjz * bjx - wjx * bjz) - (wiz * bix - wix * biz);
      const double vz = t.duz[q] + ldz - (wjx * bjy - wjy * bjx) - (wix * biy - wiy * bix);
      const double vn = vx * nx + vy * ny + vz * nz;
      t.nx[q] = nx;
      t.ny[q] = ny;
      t.nz[q] = nz;
      t.vtx[q] = vx - vn * nx;
      t.vty[q] = vy - vn * ny;
      t.vtz[q] = vz - vn * nz;
      t.overlap[q] = overlap;
      t.m_eff[q] = m_eff;
      const double a = hertz::contact_radius(r_eff, overlap);
      const double n_elastic = hertz::normal_force(e_eff, a, overlap);
      t.n_elastic[q] = n_elastic;
      t.kt[q] = 8.0 * g_eff * a;
      const double kn = hertz::normal_stiffness(e_eff, a);
      // Damping never makes the normal force attractive.
      const double n_total = n_elastic - damping::coefficient(beta, m_eff, kn) * vn;
      t.n_total[q] = n_total > 0.0 ? n_total : 0.0;
    }
    // The touching pairs' histories, side by side; a contact that has just
    // closed starts from a fresh record.
    static const ContactState kFresh{};
    std::size_t loaded = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    if constexpr (Tangential::has_branch_state)
      for (; loaded + 8 <= k; loaded += 8) {
        const ContactState* record[8];
        for (std::size_t e = 0; e < 8; ++e) {
          const std::uint32_t c = t.c[loaded + e];
          t.touched[loaded + e] = nl.touching[c];
          record[e] = nl.touching[c] ? &nl.state[c] : &kFresh;
        }
        t.h.load_eight(loaded, record);
      }
#endif
    for (std::size_t q = loaded; q < k; ++q) {
      const std::uint32_t c = t.c[q];
      t.touched[q] = nl.touching[c];
      t.h.load<Tangential::has_branch_state>(q, nl.touching[c] ? nl.state[c] : kFresh);
    }
    // Stage 3: rotate the stored spring (and the branch axis, for a law with
    // one) into the current contact plane, and turn it with the pair's mean
    // spin about the normal
    // (the twist part of a rigid rotation, as in YADE's ScGeom: without it a
    // pair spinning rigidly about n would see its tangential force fixed in
    // space; the first-order rotation is then rescaled to the old magnitude).
    // In Eigen's order, as stage 2; then the tangential law's inputs.
    HistoryBlock& hb = t.h;
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double nx = t.nx[q], ny = t.ny[q], nz = t.nz[q];
      const double sx = t.wix[q] + t.wjx[q], sy = t.wiy[q] + t.wjy[q], sz = t.wiz[q] + t.wjz[q];
      const double twist = 0.5 * ((sx * nx + sy * ny) + sz * nz) * history_dt;
      const bool rotate = t.touched[q] != 0.0;
      const double tx = hb.tx[q], ty = hb.ty[q], tz = hb.tz[q];
      const double t_old = std::sqrt((tx * tx + ty * ty) + tz * tz);
      double rx, ry, rz, t_new;
      project_and_twist(nx, ny, nz, twist, tx, ty, tz, rx, ry, rz, t_new);
      const double t_scale = t_old / t_new;
      hb.tx[q] = rotate ? (t_new > 0.0 ? rx * t_scale : rx) : tx;
      hb.ty[q] = rotate ? (t_new > 0.0 ? ry * t_scale : ry) : ty;
      hb.tz[q] = rotate ? (t_new > 0.0 ? rz * t_scale : rz) : tz;
      if constexpr (Tangential::has_branch_state) {
        const double ex = hb.ex[q], ey = hb.ey[q], ez = hb.ez[q];
        double ax, ay, az, e_norm;
        project_and_twist(nx, ny, nz, twist, ex, ey, ez, ax, ay, az, e_norm);
        hb.ex[q] = rotate ? (e_norm > 0.0 ? ax / e_norm : ax) : ex;
        hb.ey[q] = rotate ? (e_norm > 0.0 ? ay / e_norm : ay) : ey;
        hb.ez[q] = rotate ? (e_norm > 0.0 ? az / e_norm : az) : ez;
      }
      hb.dx[q] = t.vtx[q] * history_dt;
      hb.dy[q] = t.vty[q] * history_dt;
      hb.dz[q] = t.vtz[q] * history_dt;
      hb.normal_force[q] = t.n_elastic[q];
      hb.stiffness[q] = t.kt[q];
    }
    // Stage 4: the tangential law.
    Tangential::update(hb, k, mu);
    // Stage 5: tangential damping while sticking; the pair's results.
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double nx = t.nx[q], ny = t.ny[q], nz = t.nz[q];
      const double c_t = damping::coefficient(beta, t.m_eff[q], t.kt[q]);
      const bool stick = hb.sliding[q] == 0.0;
      const double fx = stick ? hb.tx[q] + c_t * t.vtx[q] : hb.tx[q];
      const double fy = stick ? hb.ty[q] + c_t * t.vty[q] : hb.ty[q];
      const double fz = stick ? hb.tz[q] + c_t * t.vtz[q] : hb.tz[q];
      const double n_total = t.n_total[q];
      t.fx[q] = fx - n_total * nx;  // on i
      t.fy[q] = fy - n_total * ny;
      t.fz[q] = fz - n_total * nz;
      t.mx[q] = ny * fz - nz * fy;  // n x f
      t.my[q] = nz * fx - nx * fz;
      t.mz[q] = nx * fy - ny * fx;
    }
    std::size_t stored = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    if constexpr (Tangential::has_branch_state)
      for (; stored + 8 <= k; stored += 8) {
        ContactState* record[8];
        for (std::size_t e = 0; e < 8; ++e) record[e] = &nl.state[t.c[stored + e]];
        hb.store_eight(stored, record);
      }
#endif
    // The pair results: all of them when asked for (or when the team is
    // not the one planned, which sums every particle from them), else only
    // those the shared particles' sums will read.
    const bool store_all = pair_results || !planned;
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t c = t.c[q];
      if (q >= stored) hb.store<Tangential::has_branch_state>(q, nl.state[c]);
      nl.touching[c] = 1;
      if (store_all || slot_of(t.i[q]) != ThreadPlan::kNotShared || slot_of(t.j[q]) != ThreadPlan::kNotShared) {
        pair_force[c] = Vec3(t.fx[q], t.fy[q], t.fz[q]);
        pair_overlap[c] = t.overlap[q];
        pair_moment[c] = Vec3(t.mx[q], t.my[q], t.mz[q]);
      }
    }
    // Stage 6: the forces and torques onto the particles: this thread's
    // own, and the partial sums of the shared ones it starts (a shared
    // particle another thread started is finished from the pair results).
    // The blocks run in pair order, so each particle receives its pairs in
    // ascending order, as a gather over its pairs would (a pair apart adds
    // nothing: its results are zero); f - x is the reaction.
    if (!planned) return;
    const auto sum_of = [&](std::uint32_t x, Vec3*& f, Vec3*& tq) {
      const std::uint32_t slot = slot_of(x);
      if (slot == ThreadPlan::kNotShared) {
        f = &p.force[x];
        tq = &p.torque[x];
      } else if (plan.shared_first_thread[slot] == tid) {
        f = &partial_force_[slot];
        tq = &partial_torque_[slot];
      } else {
        f = tq = nullptr;
      }
    };
    // A particle's pairs as `first` are consecutive: its sum stays in
    // registers over the run (a store and reload per pair would chain).
    Vec3 *run_f = nullptr, *run_tq = nullptr;
    std::uint32_t run = 0;
    double f0 = 0, f1 = 0, f2 = 0, m0 = 0, m1 = 0, m2 = 0;
    const auto end_run = [&] {
      if (run_f == nullptr) return;
      *run_f = Vec3(f0, f1, f2);
      *run_tq = Vec3(m0, m1, m2);
      run_f = nullptr;
    };
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t i = t.i[q], j = t.j[q];
      Vec3 *fj, *mj;
      sum_of(j, fj, mj);
      if (fj != nullptr) {
        const double arm_j = t.rj[q] - 0.5 * t.overlap[q];
        (*fj)[0] -= t.fx[q];
        (*fj)[1] -= t.fy[q];
        (*fj)[2] -= t.fz[q];
        (*mj)[0] += arm_j * t.mx[q];
        (*mj)[1] += arm_j * t.my[q];
        (*mj)[2] += arm_j * t.mz[q];
      }
      if (run_f == nullptr || i != run) {
        end_run();
        sum_of(i, run_f, run_tq);
        if (run_f == nullptr) continue;
        run = i;
        f0 = (*run_f)[0], f1 = (*run_f)[1], f2 = (*run_f)[2];
        m0 = (*run_tq)[0], m1 = (*run_tq)[1], m2 = (*run_tq)[2];
      }
      const double arm_i = t.ri[q] - 0.5 * t.overlap[q];
      f0 += t.fx[q];
      f1 += t.fy[q];
      f2 += t.fz[q];
      m0 += arm_i * t.mx[q];
      m1 += arm_i * t.my[q];
      m2 += arm_i * t.mz[q];
    }
    end_run();
  };
  bool planned_team = true;
  on_each_thread([&](std::size_t threads, std::size_t tid) {
    const bool planned = threads == plan.threads();
    if (tid == 0) planned_team = planned;
    const double started = omp_get_wtime();
    if (planned) {
      const ThreadRange mine = plan.particles(tid);
      for (std::size_t x = mine.begin; x < mine.end; ++x) {
        p.force[x].setZero();
        p.torque[x].setZero();
      }
      for (std::size_t slot = 0; slot < partial_force_.size(); ++slot)
        if (plan.shared_first_thread[slot] == tid) {
          partial_force_[slot].setZero();
          partial_torque_[slot].setZero();
        }
    }
    // This thread's candidates: those among its pairs.
    const auto first_candidate_from = [&](std::size_t c) {
      return static_cast<std::size_t>(std::lower_bound(candidate, candidate + candidates, c) - candidate);
    };
    const ThreadRange mine =
        planned ? ThreadRange{first_candidate_from(plan.pairs(tid).begin), first_candidate_from(plan.pairs(tid).end)}
                : even_range(candidates, threads, tid);
    for (std::size_t x = mine.begin; x < mine.end; x += kPairBlock)
      pair_block(x, std::min(mine.end, x + kPairBlock), planned, tid);
    if (planned) {
      // The balance times the pairs alone: the barrier ends them, and the
      // team waits there for the slower thread whatever the rest of the
      // step takes. (Timing each thread's whole share instead gave the
      // thread whose kick and drift stall on the lines the other one reads
      // fewer pairs, and the other then waited for it: 71.4 vs 70.5 ns per
      // particle-step, vCPUs far apart.)
      const double computed = omp_get_wtime() - started;
      team_barrier(threads);
      const double waited = omp_get_wtime();
      for (std::size_t slot = plan.shared_start[tid]; slot < plan.shared_start[tid + 1]; ++slot)
        finish_shared(slot);
      // This thread's particles have all their forces now (its shared ones
      // it has just finished, the others only its pairs touch): the step's
      // closing kick needs no other thread, and no region of its own.
      if (kick_after) half_kick(p, plan.particles(tid), 0.5 * dt);
      if (threads > 1) balance.record(tid, plan.pairs(tid).end - plan.pairs(tid).begin, computed);
      if (StepPhases::Thread* timed = phases.of(tid)) {
        timed->pairs += computed;
        timed->barrier += waited - started - computed;
        timed->finish += omp_get_wtime() - waited;
      }
    } else if (StepPhases::Thread* timed = phases.of(tid)) {
      timed->pairs += omp_get_wtime() - started;  // (the sums follow on one thread)
    }
  });
  return planned_team;
}

QUICKSAND_SIMD_END

// One pair's part of particle i's force and torque (entry: 2 * pair + 1
// if i is the pair's `second`).
void System::add_pair(std::uint32_t i, std::uint32_t entry, Vec3& f, Vec3& tq) const {
  const std::uint32_t c = entry >> 1;
  if (entry & 1u)  // i is `second`: it feels the reaction
    f -= pair_force[c];
  else
    f += pair_force[c];
  // n x T gives the torque direction for both particles (both arms point
  // from the centre to the contact point, T changes sign with them).
  tq += (particles.radius[i] - 0.5 * pair_overlap[c]) * pair_moment[c];
}

// Every particle's sum over its pairs in ascending pair order: one pass
// over the pairs in order (serial: a team of another size than planned is
// the exception, and this needs no index of each particle's pairs).
void System::gather_all_forces() {
  Particles& p = particles;
  const NeighborList& nl = neighbors;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  for (std::size_t c = 0; c < nl.size(); ++c) {
    const auto entry = static_cast<std::uint32_t>(2 * c);
    add_pair(nl.first[c], entry, p.force[nl.first[c]], p.torque[nl.first[c]]);
    add_pair(nl.second[c], entry + 1, p.force[nl.second[c]], p.torque[nl.second[c]]);
  }
}

double System::kinetic_energy() const {
  require_measurable("the kinetic energy");
  const Particles& p = particles;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.u[i].squaredNorm() + 0.5 * p.omega[i].squaredNorm() / p.inv_inertia[i];
  return e;
}

double System::elastic_energy() const {
  require_measurable("the elastic energy");
  double e = 0.0;
  const double e_eff = material.effective_modulus();
  for (std::size_t c = 0; c < neighbors.size(); ++c) {
    if (pair_overlap[c] <= 0.0) continue;
    const double ri = particles.radius[neighbors.first[c]], rj = particles.radius[neighbors.second[c]];
    e += hertz::elastic_energy(e_eff, ri * rj / (ri + rj), pair_overlap[c]);
  }
  return e;
}

Vec3 System::fluctuation_momentum() const {
  require_measurable("the momentum");
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < particles.size(); ++i) m += particles.mass[i] * particles.u[i];
  return m;
}

void FixedCell::apply(System& system) { system.cell.set_velocity_gradient(Mat3::Zero()); }

}  // namespace qs

// The step's passes over the particles (engine-internal: the stepper's and
// the pair kernel's): the half kick and the kick-and-drift pass, as SIMD
// loops over particles with each particle's operations those of the Eigen
// expressions they replace, in their order: u + (dt/2 m^-1) F,
// omega + (dt/2 I^-1) T, s + dt (h^-1 u) (which Eigen evaluates as
// s + (dt h^-1) u), and |h (s - s_ref)|^2 as (x0^2 + x1^2) + x2^2. (Per
// particle in Eigen they were a tenth of a step: 3-vectors leave most of a
// SIMD unit idle.) Each a function of its own: an OpenMP-outlined loop
// would not carry the SIMD target (quicksand/simd_target.hpp).
#pragma once
#include <cstddef>

#include "quicksand/matrix_entries.hpp"
#include "quicksand/particles.hpp"
#include "quicksand/simd_target.hpp"
#include "quicksand/thread_plan.hpp"

namespace qs {

// Thread t's share of `total` items when the team is not the planned one.
inline ThreadRange even_range(std::size_t total, std::size_t threads, std::size_t t) {
  const std::size_t q = total / threads, r = total % threads;
  const std::size_t begin = t < r ? t * (q + 1) : t * q + r;
  return {begin, begin + (t < r ? q + 1 : q)};
}

QUICKSAND_SIMD_BEGIN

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
inline void half_kick(Particles& p, ThreadRange r, double half_dt) {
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
inline DriftMaxima kick_and_drift(Particles& p, ThreadRange r, double dt, double pending_half_dt, const MatrixEntries& dt_h_inv,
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
inline DriftMaxima kick_and_drift(Particles& p, ThreadRange r, double dt, double pending_half_dt, const MatrixEntries& dt_h_inv,
                           const MatrixEntries& h, const Vec3* build_reference, const Vec3* refresh_reference) {
  return pending_half_dt != 0.0
             ? kick_and_drift<tracked, true>(p, r, dt, pending_half_dt, dt_h_inv, h, build_reference, refresh_reference)
             : kick_and_drift<tracked, false>(p, r, dt, 0.0, dt_h_inv, h, build_reference, refresh_reference);
}
QUICKSAND_SIMD_END

}  // namespace qs

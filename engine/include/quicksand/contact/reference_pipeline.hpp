// The contact pipeline one pair at a time: the definition of what a step
// computes (docs/physics.md). The fast kernel (engine/src/pair_kernel.cpp)
// runs the same stages over blocks of pairs with SIMD loops; it is tested
// to give these bits (tests/cpp/kernel_reference_test.cpp).
//
// Per touching pair i, j (j's periodic image: branch d = h (s_j + k - s_i)):
//  1. geometry: distance |d|, normal n = d / |d|, overlap delta = R_i + R_j - |d|,
//     R* = R_i R_j / (R_i + R_j), m* = m_i m_j / (m_i + m_j), arms R - delta/2;
//  2. the relative velocity of j's contact point to i's,
//     v = (u_j - u_i) + L d - omega_j x (arm_j n) - omega_i x (arm_i n)
//     (L d: the field velocity of j's image), its normal and tangential parts;
//  3. the normal law: contact radius a, elastic force N, stiffness k_n;
//     the tangential law's stiffness k_t(a);
//  4. normal damping: N_total = max(0, N - c(k_n) v_n), never attractive;
//  5. the stored tangential spring (and a law's branch axis) rotated into
//     the current contact plane and turned with the pair's mean spin about n,
//     its magnitude kept; a contact that has just closed starts afresh;
//  6. the tangential law, with the increment v_t dt, N and k_t;
//  7. tangential damping c(k_t) v_t while the contact sticks;
//  8. the force on i, f_t - N_total n, and the torque direction n x f_t
//     (the torque on i is arm_i n x f_t, on j arm_j n x f_t).
// A pair apart has no force and forgets its history.
#pragma once
#include <cmath>

#include "quicksand/contact/contact_model.hpp"
#include "quicksand/contact/history_block.hpp"
#include "quicksand/material.hpp"
#include "quicksand/types.hpp"

namespace qs {

class System;

// One pair's inputs, in the lab frame.
struct PairKinematics {
  Vec3 branch;              // d: from i's centre to the centre of j's image
  double ri, rj, mi, mj;    // radii, masses
  Vec3 du;                  // u_j - u_i, fluctuation velocities
  Vec3 wi, wj;              // spins
  Mat3 velocity_gradient;   // L of the cell
};

struct PairForces {
  bool touching = false;
  double overlap = 0.0;
  Vec3 force_on_i = Vec3::Zero();  // total contact force on i
  Vec3 moment = Vec3::Zero();      // n x (tangential force): torque on x is arm_x times it
};

template <class Normal, class Damping, class Tangential>
struct ReferencePipeline {
  typename Normal::Params normal;
  typename Damping::Params damping;
  typename Tangential::Params tangential;
  double friction;

  ReferencePipeline(const Material& m, const ContactModel& model)
      : normal(Normal::params(m, model.settings<Normal>())),
        damping(Damping::params(m, model.settings<Damping>())),
        tangential(Tangential::params(m, model.settings<Tangential>())), friction(m.friction) {}

  // The pair's forces; its history advanced by history_dt (0: forces only).
  // `touched` says whether it touched at the last evaluation, and is set to
  // whether it touches now.
  PairForces evaluate(const PairKinematics& k, ContactState& state, bool& touched, double history_dt) const {
    PairForces out;
    const double rsum = k.ri + k.rj;
    const Vec3& d = k.branch;
    if (!(d.squaredNorm() < rsum * rsum)) {
      if (touched) state.reset();
      touched = false;
      return out;
    }
    // 1. Geometry.
    const double dist = std::sqrt(d.squaredNorm());
    const Vec3 n = d / dist;
    const double overlap = rsum - dist;
    const double r_eff = k.ri * k.rj / rsum;
    const double m_eff = k.mi * k.mj / (k.mi + k.mj);
    const double arm_i = k.ri - 0.5 * overlap, arm_j = k.rj - 0.5 * overlap;
    // 2. Relative velocity at the contact point.
    const Vec3 v = k.du + k.velocity_gradient * d - k.wj.cross(arm_j * n) - k.wi.cross(arm_i * n);
    const double vn = v.dot(n);
    const Vec3 vt = v - vn * n;
    // 3-4. Normal law and normal damping.
    const double a = Normal::contact_radius(normal, r_eff, overlap);
    const double n_elastic = Normal::force(normal, a, overlap);
    const double kt = Tangential::stiffness(tangential, a);
    const double kn = Normal::stiffness(normal, a, overlap);
    const double n_damped = n_elastic - Damping::coefficient(damping, m_eff, kn) * vn;
    const double n_total = n_damped > 0.0 ? n_damped : 0.0;
    // 5. The history in the current contact plane.
    if (!touched) state = ContactState{};
    if (touched) {
      const double twist = 0.5 * (k.wi + k.wj).dot(n) * history_dt;
      const double t_old = state.tangential_force.norm();
      const Vec3 t_rot = in_plane(state.tangential_force, n, twist);
      const double t_new = t_rot.norm();
      state.tangential_force = t_new > 0.0 ? Vec3(t_rot * (t_old / t_new)) : t_rot;
      if constexpr (keeps_branch_memory<Tangential>) {
        const Vec3 e_rot = in_plane(state.axis, n, twist);
        const double e_norm = e_rot.norm();
        state.axis = e_norm > 0.0 ? Vec3(e_rot / e_norm) : e_rot;
      }
    }
    // 6. The tangential law.
    Tangential::update(state, Vec3(vt * history_dt), n_elastic, kt, friction);
    // 7-8. Tangential damping while sticking; forces.
    const double c_t = Damping::coefficient(damping, m_eff, kt);
    const Vec3 f_t = state.sliding ? state.tangential_force : Vec3(state.tangential_force + c_t * vt);
    out.touching = touched = true;
    out.overlap = overlap;
    out.force_on_i = f_t - n_total * n;
    out.moment = n.cross(f_t);
    return out;
  }

 private:
  // x projected into the plane normal to n, then turned by `twist` about n.
  static Vec3 in_plane(const Vec3& x, const Vec3& n, double twist) {
    const Vec3 p = x - x.dot(n) * n;
    return p + twist * n.cross(p);
  }
};

// Every pair of s's neighbour list through the reference pipeline in pair
// order, the forces and torques summed onto each particle in ascending pair
// order: the per-pair results, the particles' forces and the histories of
// one force evaluation (what Stepper::compute_forces does fast).
void reference_forces(System& s, double history_dt);

}  // namespace qs

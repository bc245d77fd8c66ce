// The time step: a fixed fraction of the Rayleigh time, a fixed dt, or a
// step computed from the packing's current contact stiffness.
//
// Rayleigh: the critical step of the Rayleigh surface wave across the
// smallest sphere (Thornton & Randall 1988; O'Sullivan & Bray 2004),
//   T_R = pi R_min sqrt(rho / G) / (0.1631 nu + 0.8766).
// It is set by the material alone: at 100 kPa the contacts are far softer
// than it assumes, at several MPa less so.
//
// Stiffness: each particle's translational stiffness per axis,
//   K_a = sum over its contacts of k_n n_a^2 + k_t (1 - n_a^2),
// and rotational stiffness per axis, the sum of k_t arm^2 (1 - n_a^2), give
// it the times sqrt(m / K_a) and sqrt(I / K_rot,a), as YADE's
// GlobalStiffnessTimeStepper has them (a particle held between neighbours
// that move against it is stable up to about sqrt(2) times that); viscous
// damping of ratio beta lowers them by sqrt(1 + beta^2) - beta. The step is
// `safety` times the smallest over all particles, recomputed every
// `every_steps` steps from the contacts of that step, and kept within
// [min, max] fractions of T_R: above the ceiling it is the ceiling (a loose
// packing, rattlers), below the floor the run stops (a packing that stiff
// means overlaps no stable run reaches).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "quicksand/material.hpp"

namespace qs {

class System;
class JsonReader;

inline double rayleigh_time(const Material& m, double min_radius) {
  return kPi * min_radius * std::sqrt(m.scaled_density() / m.shear_modulus()) /
         (0.1631 * m.poisson_ratio + 0.8766);
}

enum class TimestepMethod { rayleigh, stiffness };
const char* to_string(TimestepMethod method);

struct StiffnessTimestepSettings {
  // 0.5 keeps an elastic packing's energy within its 0.5 % fluctuation
  // (0.8, YADE's default, ~1 %).
  double safety = 0.5;
  std::int64_t every_steps = 100;     // recomputed this often
  double min_rayleigh_fraction = 0.02;
  // The step of a packing without contacts, and the most any packing gets:
  // a rattler's collision starts at it.
  double max_rayleigh_fraction = 0.5;
};

struct TimestepSettings {
  TimestepMethod method = TimestepMethod::rayleigh;
  double rayleigh_fraction = 0.2;
  std::optional<double> dt;  // seconds; overrides the fraction
  StiffnessTimestepSettings stiffness;

  void read(JsonReader& r);
  bool adaptive() const { return method == TimestepMethod::stiffness; }
  // The step before any contact is known: the fixed one, or for the
  // stiffness method its upper bound (the system then sets its own).
  double resolve(const Material& m, double min_radius) const;
};

// The stiffest degree of freedom of a system's current contacts.
struct StiffnessLimit {
  double dt_limit = 0.0;      // the central-difference limit, damping included (infinite: no contacts)
  std::size_t particle = 0;   // whose
  bool rotational = false;    // a spin, not a translation
};

// From the per-pair results of the last force evaluation (a complete state).
StiffnessLimit stiffness_limit(const System& s);

// The stiffness method's step for s: safety times its limit, within the
// bounds; throws Error when the limit is below the floor.
double stiffness_time_step(const System& s, const StiffnessTimestepSettings& settings);

}  // namespace qs

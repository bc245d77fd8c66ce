// Everything recorded at an output: one row of a run file's /series.
#pragma once
#include <cstdint>

#include "quicksand/measure/coordination.hpp"
#include "quicksand/types.hpp"

namespace qs {

class System;

struct Observables {
  std::uint64_t step = 0;
  double time = 0.0;
  double dt = 0.0;  // the step size there
  Vec3 strain = Vec3::Zero();
  Mat3 stress = Mat3::Zero();
  double p = 0.0, q = 0.0, eps_dev = 0.0, eps_vol = 0.0, porosity = 0.0;
  Coordination coord;
  double kinetic_energy = 0.0;
  // Mean |net force| on a particle over mean |contact force|: 0 in static
  // equilibrium (the usual quasi-static criterion of Thornton-style studies).
  double unbalanced_force = 0.0;
  // I = |strain rate| d_mean sqrt(rho_scaled / p'), |.| the Euclidean norm of
  // the cell's strain-rate tensor.
  double inertial_number = 0.0;
};

double unbalanced_force(const System& system);
double porosity(const System& system);
Observables observe(const System& system, const Mat3& h_reference);

}  // namespace qs

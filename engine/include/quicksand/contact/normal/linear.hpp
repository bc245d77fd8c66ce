// Normal law "linear": a linear spring, N = k_n delta, with the stiffness
// k_n (N/m) a setting (contact.linear.stiffness); with the damping law it is
// the linear spring-dashpot of Cundall & Strack (1979) and LAMMPS's
// pair gran/hooke/history. The contact radius a = sqrt(R* delta) it gives is
// the geometric one, for a Mindlin tangential law combined with it.
// A contact lasts pi sqrt(m*/k_n) undamped: the time step must resolve it
// (timestep.dt; the Rayleigh time of the default timestep knows nothing of k_n).
#pragma once
#include <cmath>

#include "quicksand/contact/law.hpp"
#include "quicksand/material.hpp"

namespace qs {

class JsonReader;

struct LinearNormal {
  static constexpr const char* name = "linear";
  static constexpr const char* description =
      "linear spring (Cundall & Strack 1979): N = k_n delta, k_n = contact.linear.stiffness (N/m)";
  struct Settings {
    double stiffness = 0.0;  // k_n, N/m
  };
  static Settings read(JsonReader& keys);
  struct Params {
    double k = 0.0;
  };
  static Params params(const Material&, const Settings& s) { return {s.stiffness}; }

  static double contact_radius(const Params&, double r_eff, double overlap) { return std::sqrt(r_eff * overlap); }
  static double force(const Params& p, double, double overlap) { return p.k * overlap; }
  static double stiffness(const Params& p, double, double) { return p.k; }
  static double energy(const Params& p, double, double overlap) { return 0.5 * p.k * overlap * overlap; }
};

}  // namespace qs

// Normal law "hertz": Hertz contact of two elastic spheres (Hertz 1882;
// Johnson, Contact Mechanics, 1985, ch. 4): N = (4/3) E* sqrt(R*) delta^(3/2),
// contact radius a = sqrt(R* delta), tangent stiffness dN/d(delta) = 2 E* a,
// 1/E* = sum (1 - nu_i^2)/E_i from the material.
//
// A normal law gives, per contact, the contact radius a (what a Mindlin
// tangential law's stiffness 8 G* a needs), the elastic normal force and
// its tangent stiffness (what the damping law scales), and the elastic
// energy stored.
#pragma once
#include <cmath>

#include "quicksand/contact/law.hpp"
#include "quicksand/material.hpp"

namespace qs {

class JsonReader;

struct Hertz {
  static constexpr const char* name = "hertz";
  static constexpr const char* description =
      "Hertz (1882): N = (4/3) E* sqrt(R*) delta^1.5, a = sqrt(R* delta), k_n = 2 E* a";
  using Settings = NoSettings;
  static Settings read(JsonReader&) { return {}; }
  struct Params {
    double e_eff = 0.0;  // E*
  };
  static Params params(const Material& m, const Settings&) { return {m.effective_modulus()}; }

  // (Written as the expressions of the pipeline's stage 2: the same bits.)
  static double contact_radius(const Params&, double r_eff, double overlap) { return std::sqrt(r_eff * overlap); }
  static double force(const Params& p, double a, double overlap) { return (4.0 / 3.0) * p.e_eff * a * overlap; }
  static double stiffness(const Params& p, double a, double) { return 2.0 * p.e_eff * a; }
  // Integral of N d(delta).
  static double energy(const Params& p, double r_eff, double overlap) {
    return (8.0 / 15.0) * p.e_eff * std::sqrt(r_eff) * std::pow(overlap, 2.5);
  }
};

}  // namespace qs

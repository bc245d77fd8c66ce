// Damping law "critical_fraction": viscous contact damping as a fraction beta
// (material.damping_ratio) of critical damping of the current contact
// stiffness, c = 2 beta sqrt(m* k), normal (k = the normal law's stiffness)
// and tangential (k = the tangential law's). With Hertz's k ~ delta^1/2 the
// restitution coefficient is independent of the impact velocity (Tsuji,
// Tanaka & Ishida 1992); with a linear spring it is exp(-pi beta / sqrt(1 -
// beta^2)) (until the force would turn attractive: the pipeline never lets it).
#pragma once
#include <cmath>

#include "quicksand/contact/law.hpp"
#include "quicksand/material.hpp"

namespace qs {

class JsonReader;

struct CriticalFraction {
  static constexpr const char* name = "critical_fraction";
  static constexpr const char* description =
      "viscous, a fraction beta = material.damping_ratio of critical: c = 2 beta sqrt(m* k)";
  using Settings = NoSettings;
  static Settings read(JsonReader&) { return {}; }
  struct Params {
    double ratio = 0.0;  // beta
  };
  static Params params(const Material& m, const Settings&) { return {m.damping_ratio}; }

  static double coefficient(const Params& p, double m_eff, double stiffness) {
    return 2.0 * p.ratio * std::sqrt(m_eff * stiffness);
  }
};

}  // namespace qs

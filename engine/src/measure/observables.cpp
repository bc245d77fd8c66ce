#include "quicksand/measure/observables.hpp"

#include <cmath>

#include "quicksand/measure/strain.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/system.hpp"

namespace qs {

double unbalanced_force(const System& s) {
  const PairResults& results = s.pair_results();
  const Particles& p = s.particles;
  double net = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) net += p.force[i].norm();
  double contact = 0.0;
  std::size_t contacts = 0;
  for (std::size_t c = 0; c < s.neighbors.size(); ++c) {
    if (results.overlap[c] <= 0.0) continue;
    contact += results.force[c].norm();
    ++contacts;
  }
  if (contacts == 0 || contact == 0.0) return net > 0.0 ? 1.0 : 0.0;
  return (net / static_cast<double>(p.size())) / (contact / static_cast<double>(contacts));
}

double porosity(const System& s) { return 1.0 - s.particles.solid_volume() / s.cell.volume(); }

Observables observe(const System& s, const Mat3& h_reference) {
  Observables o;
  o.step = s.step;
  o.time = s.time;
  o.dt = s.dt;
  o.strain = log_strain(s.cell.h(), h_reference);
  o.eps_dev = deviatoric_strain(o.strain);
  o.eps_vol = volumetric_strain(o.strain);
  o.stress = contact_stress(s);
  const Vec3 principal = principal_values(o.stress);
  o.p = mean_stress(principal);
  o.q = deviatoric_stress(principal);
  o.porosity = porosity(s);
  o.coord = coordination(s);
  o.kinetic_energy = s.kinetic_energy();
  o.unbalanced_force = unbalanced_force(s);
  const Mat3& L = s.cell.velocity_gradient();
  const double rate = (0.5 * (L + L.transpose())).norm();
  const double d_mean = 2.0 * mean_radius(s.particles);
  o.inertial_number = o.p > 0.0 ? rate * d_mean * std::sqrt(s.material.scaled_density() / o.p) : 0.0;
  return o;
}

}  // namespace qs

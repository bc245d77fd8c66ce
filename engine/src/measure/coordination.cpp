#include "quicksand/measure/coordination.hpp"

#include <vector>

#include "quicksand/system.hpp"

namespace qs {

double redundancy_factor(double Z, double f_sliding) { return Z * (3.0 - 2.0 * f_sliding) / 12.0; }

Coordination coordination(const System& s) {
  const std::vector<double>& overlap = s.pair_results().overlap;
  Coordination r;
  const NeighborList& nl = s.neighbors;
  const std::size_t np = s.particles.size();
  std::vector<int> count(np, 0);
  for (std::size_t c = 0; c < nl.size(); ++c) {
    if (overlap[c] <= 0.0) continue;  // N > 0 exactly when overlapping
    ++r.contacts;
    if (nl.state[c].sliding) ++r.sliding;
    ++count[nl.first[c]];
    ++count[nl.second[c]];
  }
  std::size_t n0 = 0, n1 = 0;
  for (int k : count) {
    n0 += (k == 0);
    n1 += (k == 1);
  }
  if (np > 0) r.Z = 2.0 * static_cast<double>(r.contacts) / static_cast<double>(np);
  const double mech_particles = static_cast<double>(np - n0 - n1);
  if (mech_particles > 0)
    r.Z_mech = (2.0 * static_cast<double>(r.contacts) - static_cast<double>(n1)) / mech_particles;
  if (r.contacts > 0) r.f_sliding = static_cast<double>(r.sliding) / static_cast<double>(r.contacts);
  r.RF = redundancy_factor(r.Z, r.f_sliding);
  r.RF_mech = redundancy_factor(r.Z_mech, r.f_sliding);
  return r;
}

}  // namespace qs

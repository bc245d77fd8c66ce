#include "quicksand/system.hpp"

#include <cmath>

#include "quicksand/matrix_entries.hpp"

namespace qs {

void System::require_complete(const char* what) const {
  if (!complete())
    throw Error(std::string("internal error: ") + what + " was measured after step " + std::to_string(step) +
                ", which was advanced without measurements (its pair results and closing half kick left out)");
}

const PairResults& System::pair_results() const {
  require_complete("a pair result");
  return results_;
}

PairResults& System::restored_pair_results() {
  complete_ = true;
  return results_;
}

// The pair kernel's unit normal, recomputed with its operations in its
// order (its first two stages), so it is the same bits; zero for a pair apart.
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

double System::kinetic_energy() const {
  require_complete("the kinetic energy");
  const Particles& p = particles;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.u[i].squaredNorm() + 0.5 * p.omega[i].squaredNorm() / p.inv_inertia[i];
  return e;
}

double System::elastic_energy() const {
  const PairResults& r = pair_results();
  double e = 0.0;
  contact.visit([&](auto normal, auto, auto) {
    using Normal = typename decltype(normal)::type;
    const auto params = Normal::params(material, contact.settings<Normal>());
    for (std::size_t c = 0; c < neighbors.size(); ++c) {
      if (r.overlap[c] <= 0.0) continue;
      const double ri = particles.radius[neighbors.first[c]], rj = particles.radius[neighbors.second[c]];
      e += Normal::energy(params, ri * rj / (ri + rj), r.overlap[c]);
    }
  });
  return e;
}

Vec3 System::fluctuation_momentum() const {
  require_complete("the momentum");
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < particles.size(); ++i) m += particles.mass[i] * particles.u[i];
  return m;
}

}  // namespace qs

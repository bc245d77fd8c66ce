#include "quicksand/measure/stress.hpp"

#include <algorithm>
#include <cmath>

#include "quicksand/system.hpp"

namespace qs {

Mat3 contact_stress(const System& s) {
  // Summed in pair order on one thread: the same bits for any thread count.
  const PairResults& r = s.pair_results();
  Mat3 sum = Mat3::Zero();
  const NeighborList& nl = s.neighbors;
  for (std::size_t c = 0; c < nl.size(); ++c) {
    if (r.overlap[c] <= 0.0) continue;
    const double branch = s.particles.radius[nl.first[c]] + s.particles.radius[nl.second[c]];
    // Force on `second` is minus the stored force on `first`.
    sum.noalias() -= branch * s.contact_normal(c) * r.force[c].transpose();
  }
  return sum / s.cell.volume();
}

double contact_modulus(const System& s) {
  const PairResults& r = s.pair_results();
  const NeighborList& nl = s.neighbors;
  double sum = 0.0;
  s.contact.visit([&](auto normal, auto, auto) {
    using Normal = typename decltype(normal)::type;
    const auto params = Normal::params(s.material, s.contact.settings<Normal>());
    for (std::size_t c = 0; c < nl.size(); ++c) {
      const double overlap = r.overlap[c];
      if (overlap <= 0.0) continue;
      const double ri = s.particles.radius[nl.first[c]], rj = s.particles.radius[nl.second[c]];
      const double a = Normal::contact_radius(params, ri * rj / (ri + rj), overlap);
      const double kn = Normal::stiffness(params, a, overlap);
      sum += kn * (ri + rj) * (ri + rj);
    }
  });
  return sum / (5.0 * s.cell.volume());
}

Vec3 principal_values(const Mat3& stress) {
  const Mat3 sym = 0.5 * (stress + stress.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> solver(sym, Eigen::EigenvaluesOnly);
  Vec3 v = solver.eigenvalues();  // ascending
  return Vec3(v[2], v[1], v[0]);
}

double mean_stress(const Vec3& p) { return p.sum() / 3.0; }

double deviatoric_stress(const Vec3& p) {
  const double a = p[0] - p[1], b = p[0] - p[2], c = p[1] - p[2];
  return std::sqrt(0.5 * (a * a + b * b + c * c));
}

double mean_contact_stress(const System& system) { return mean_stress(principal_values(contact_stress(system))); }

}  // namespace qs

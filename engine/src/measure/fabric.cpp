#include "quicksand/measure/fabric.hpp"

#include <cmath>

#include "quicksand/system.hpp"

namespace qs {

Mat3 fabric_tensor(const System& system) {
  const std::vector<double>& overlap = system.pair_results().overlap;
  Mat3 phi = Mat3::Zero();
  std::size_t contacts = 0;
  for (std::size_t c = 0; c < system.neighbors.size(); ++c) {
    if (overlap[c] <= 0.0) continue;
    const Vec3 n = system.contact_normal(c);
    phi += n * n.transpose();
    ++contacts;
  }
  return contacts ? Mat3(phi / static_cast<double>(contacts)) : phi;
}

double deviatoric_fabric(const Mat3& phi) {
  const Mat3 dev = phi - Mat3::Identity() * (phi.trace() / 3.0);
  return 7.5 * std::sqrt(1.5 * (dev.array() * dev.array()).sum());
}

std::vector<SeriesColumn> FabricMeasurement::columns() const {
  return {{"fabric_11", "1"}, {"fabric_22", "1"}, {"fabric_33", "1"}, {"fabric_anisotropy", "1"}};
}

std::vector<double> FabricMeasurement::values(const System& system) const {
  const Mat3 phi = fabric_tensor(system);
  return {phi(0, 0), phi(1, 1), phi(2, 2), deviatoric_fabric(phi)};
}

}  // namespace qs

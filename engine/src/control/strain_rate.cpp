#include "quicksand/control/strain_rate.hpp"

#include <cmath>
#include <sstream>

#include "quicksand/io/json_reader.hpp"
#include "quicksand/system.hpp"

namespace qs {

StrainRateControl::Settings StrainRateControl::read(JsonReader& keys) {
  const auto v = keys.numbers("rates", 3, -1e3, 1e3);
  return {Vec3(v[0], v[1], v[2])};
}

StrainRateControl::StrainRateControl(const Vec3& rates, const Mat3& h_start, std::uint64_t start_step,
                                     double dt)
    : rates_(rates), h_start_(h_start), elapsed_(start_step, dt) {}

StrainRateControl::StrainRateControl(const Settings& s, const LoadingStart& start)
    : StrainRateControl(s.rates, start.h_start, start.start_step, start.state.dt) {}

// The cell at elapsed time t (no accumulated sums).
Mat3 StrainRateControl::cell_at(double t) const {
  Mat3 stretch = Mat3::Zero();
  for (int a = 0; a < 3; ++a) stretch(a, a) = std::exp(-rates_[a] * t);
  return stretch * h_start_;
}

void StrainRateControl::apply(System& system) {
  system.cell.set_velocity_gradient(Mat3(Vec3(-rates_).asDiagonal()));
  elapsed_.follow(system.step, system.dt);
  system.cell.set_h(cell_at(elapsed_.at(system.step + 1, system.step, system.dt)));
}

std::optional<Mat3> StrainRateControl::next_cell(const System& system) const {
  return cell_at(elapsed_.at(system.step + 1, system.step, system.dt));
}

bool StrainRateControl::keeps_volume() const { return std::abs(rates_.sum()) <= 1e-12 * rates_.norm(); }

std::string StrainRateControl::describe() const {
  std::ostringstream o;
  o << "strain_rate (" << rates_[0] << ", " << rates_[1] << ", " << rates_[2] << ") 1/s";
  return o.str();
}

}  // namespace qs

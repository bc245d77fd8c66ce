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

StrainRateControl::StrainRateControl(const Vec3& rates, const Mat3& h_start, std::uint64_t start_step)
    : rates_(rates), h_start_(h_start), start_step_(start_step) {}

StrainRateControl::StrainRateControl(const Settings& s, const LoadingStart& start)
    : StrainRateControl(s.rates, start.h_start, start.start_step) {}

// The cell after step `step_after` (counted like System::step), from the
// elapsed time (no accumulated sums).
Mat3 StrainRateControl::cell_at(std::uint64_t step_after, double dt) const {
  const double t = static_cast<double>(step_after - start_step_) * dt;
  Mat3 stretch = Mat3::Zero();
  for (int a = 0; a < 3; ++a) stretch(a, a) = std::exp(-rates_[a] * t);
  return stretch * h_start_;
}

void StrainRateControl::apply(System& system) {
  system.cell.set_velocity_gradient(Mat3(Vec3(-rates_).asDiagonal()));
  system.cell.set_h(cell_at(system.step + 1, system.dt));
}

std::optional<Mat3> StrainRateControl::next_cell(const System& system) const {
  return cell_at(system.step + 1, system.dt);
}

bool StrainRateControl::keeps_volume() const { return std::abs(rates_.sum()) <= 1e-12 * rates_.norm(); }

std::string StrainRateControl::describe() const {
  std::ostringstream o;
  o << "strain_rate (" << rates_[0] << ", " << rates_[1] << ", " << rates_[2] << ") 1/s";
  return o.str();
}

}  // namespace qs

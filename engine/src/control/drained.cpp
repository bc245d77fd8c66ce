#include "quicksand/control/drained.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quicksand/io/json_reader.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/system.hpp"

namespace qs {

DrainedTriaxial::Settings DrainedTriaxial::read(JsonReader& keys) {
  Settings s;
  s.lateral_stress = keys.number("lateral_stress", -1.0, 1e-3, 1e12);
  if (s.lateral_stress < 0.0) keys.fail("lateral_stress", "is required (the lateral effective stress, Pa)");
  s.axial_rate = keys.number("axial_rate", s.axial_rate, -1e3, 1e3);
  if (s.axial_rate == 0.0) keys.fail("axial_rate", "must not be zero");
  s.end_axial_strain = keys.optional_number("axial_strain", -10.0, 10.0);
  // (The run ends once the axial strain has passed it: against the rate, at once.)
  if (s.end_axial_strain && !(*s.end_axial_strain * s.axial_rate > 0.0))
    keys.fail("axial_strain", "must be reached by axial_rate: of its sign and not zero");
  s.servo = read_servo_settings(keys.object("servo"), servo_defaults(s.axial_rate));
  return s;
}

// The lateral servo tracks a steadily drifting stress: integral action
// learns the lateral rate the loading needs (a proportional servo alone lags
// by the drift per measurement over its gain, and the packing's modulus
// estimate, an affine upper bound, shrinks that gain further while it
// dilates); a cap well above the axial rate leaves room for dilation.
ServoSettings DrainedTriaxial::servo_defaults(double axial_rate) {
  ServoSettings s;
  s.gain = 0.3;
  s.integral = 0.1;
  s.max_rate = std::max(s.max_rate, 4.0 * std::abs(axial_rate));
  return s;
}

DrainedTriaxial::DrainedTriaxial(const Settings& s, const LoadingStart& start)
    : StressServo({std::nullopt, s.lateral_stress, s.lateral_stress}, {s.axial_rate, std::nullopt, std::nullopt},
                  s.servo),
      s_(s), h_start_(start.h_start) {}

void DrainedTriaxial::apply(System& system) {
  StressServo::apply(system);
  if (s_.end_axial_strain) {
    const double axial = log_strain(system.cell.h(), h_start_)[0];
    finished_ = s_.axial_rate > 0.0 ? axial >= *s_.end_axial_strain : axial <= *s_.end_axial_strain;
    const double next = axial + 2.0 * s_.axial_rate * system.dt;
    near_end_ = s_.axial_rate > 0.0 ? next >= *s_.end_axial_strain : next <= *s_.end_axial_strain;
  }
}

std::string DrainedTriaxial::describe() const {
  std::ostringstream o;
  o << "drained triaxial, axial " << s_.axial_rate << " 1/s, lateral " << s_.lateral_stress / 1e3 << " kPa";
  return o.str();
}

}  // namespace qs

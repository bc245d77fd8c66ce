#include "quicksand/control/stress_servo.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quicksand/io/checkpoint_group.hpp"
#include "quicksand/io/json_reader.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/system.hpp"

namespace qs {

StressServo::StressServo(const std::array<std::optional<double>, 3>& target,
                         const std::array<std::optional<double>, 3>& rates, const ServoSettings& s)
    : target_(target), rates_(rates), settings_(s) {
  double sum = 0.0;
  int count = 0;
  for (int a = 0; a < 3; ++a) {
    if (target_[a].has_value() == rates_[a].has_value())
      throw Error("config: control axis " + std::to_string(a) +
                  " needs exactly one of a target stress or a strain rate");
    if (target_[a]) {
      sum += std::abs(*target_[a]);
      ++count;
    }
  }
  if (count == 0) throw Error("config: control.target has no stress-controlled axis");
  scale_ = sum / count;
  if (!(scale_ > 0.0)) throw Error("config: control.target must not be all zero");
}

void StressServo::apply(System& system) {
  if (calls_++ % static_cast<std::uint64_t>(settings_.update_every) != 0) {
    system.cell.set_velocity_gradient(L_);
    system.cell.deform(system.dt);
    if (good_steps_ > 0) ++good_steps_;
    return;
  }
  const Mat3 sigma_full = contact_stress(system);
  const Mat3 sigma = 0.5 * (sigma_full + sigma_full.transpose());
  const double modulus = contact_modulus(system);
  // Without contacts (a gas) the servo compresses at its maximum rate.
  // The correction is spread over the steps until the next measurement.
  const double per_pa =
      modulus > 0.0 ? settings_.gain / (modulus * system.dt * settings_.update_every) : 1e300;
  const double cap = settings_.max_rate;
  const double integral_per_pa =
      modulus > 0.0 ? settings_.integral / (modulus * system.dt * settings_.update_every) : 0.0;
  auto servo_rate = [&](double error_pa, double& integral_rate) {
    if (settings_.integral == 0.0) return std::clamp(per_pa * error_pa, -cap, cap);
    integral_rate = std::clamp(integral_rate + integral_per_pa * error_pa, -cap, cap);
    return std::clamp(per_pa * error_pa + integral_rate, -cap, cap);
  };
  Mat3 L = Mat3::Zero();
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (rates_[a]) {
      L(a, a) = -*rates_[a];
    } else {
      const double err = *target_[a] - sigma(a, a);
      L(a, a) = -servo_rate(err, integral_rate_(a, a));  // compression positive: too little stress -> shorten
      worst = std::max(worst, std::abs(err) / scale_);
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      // Shear stress relaxes by a shear rate of its own sign (tension positive L).
      const double err = -sigma(a, b);
      L(a, b) = L(b, a) = -servo_rate(err, integral_rate_(a, b));
      worst = std::max(worst, std::abs(err) / scale_);
    }
  L_ = L;
  system.cell.set_velocity_gradient(L);
  system.cell.deform(system.dt);
  last_error_ = worst;
  const bool good = worst < settings_.stress_tolerance &&
                    unbalanced_force(system) < settings_.unbalanced_tolerance;
  good_steps_ = good ? good_steps_ + 1 : 0;
}

// The next apply measures the stress, or this one may complete the good
// steps (a measured step that is good, or one more held step of a run of
// good ones).
bool StressServo::reads_state_next() const {
  const auto every = static_cast<std::uint64_t>(settings_.update_every);
  const bool measures_now = calls_ % every == 0, measures_next = (calls_ + 1) % every == 0;
  const int good_after = measures_now || good_steps_ > 0 ? good_steps_ + 1 : 0;
  return measures_next || good_after >= settings_.hold_steps;
}

std::string StressServo::describe() const {
  std::ostringstream o;
  o << "stress servo (";
  for (int a = 0; a < 3; ++a) {
    if (a) o << ", ";
    if (target_[a])
      o << *target_[a] << " Pa";
    else
      o << *rates_[a] << " 1/s";
  }
  o << ")";
  return o.str();
}

void StressServo::save(CheckpointGroup& group) const {
  group.write("good_steps", static_cast<std::int64_t>(good_steps_));
  group.write("calls", static_cast<std::int64_t>(calls_));
  group.write("last_error", last_error_);
  group.write("L", L_, "1/s");
  group.write("integral_rate", integral_rate_, "1/s");
}

void StressServo::restore(const CheckpointGroup& group) {
  good_steps_ = static_cast<int>(group.read_int("good_steps"));
  calls_ = static_cast<std::uint64_t>(group.read_int("calls"));
  last_error_ = group.read_double("last_error");
  L_ = group.read_mat3("L");
  integral_rate_ = group.has_array("integral_rate") ? group.read_mat3("integral_rate") : Mat3::Zero();
}

ServoSettings read_servo_settings(JsonReader r, ServoSettings s) {
  s.gain = r.number("gain", s.gain, 1e-6, 1.0);
  s.max_rate = r.number("max_rate", s.max_rate, 1e-12, 1e3);
  s.integral = r.number("integral", s.integral, 0.0, 1.0);
  s.stress_tolerance = r.number("stress_tolerance", s.stress_tolerance, 1e-9, 1.0);
  s.unbalanced_tolerance = r.number("unbalanced_tolerance", s.unbalanced_tolerance, 1e-12, 10.0);
  s.hold_steps = static_cast<int>(r.integer("hold_steps", s.hold_steps, 1, 100'000'000));
  s.update_every = static_cast<int>(r.integer("update_every", s.update_every, 1, 100'000));
  r.finish();
  return s;
}

StressControl::Settings StressControl::read(JsonReader& keys) {
  Settings s;
  const auto t = keys.numbers("target", 3, -1e12, 1e12);
  for (int a = 0; a < 3; ++a) s.target[a] = t[a];
  s.servo = read_servo_settings(keys.object("servo"));
  return s;
}

MixedControl::Settings MixedControl::read(JsonReader& keys) {
  Settings s;
  const auto t = keys.optional_numbers("target", 3, -1e12, 1e12);
  const auto e = keys.optional_numbers("rates", 3, -1e3, 1e3);
  for (int a = 0; a < 3; ++a) {
    if (t[a].has_value() == e[a].has_value())
      keys.fail("target", "and 'rates' must give exactly one non-null value per axis (axis " + std::to_string(a) +
                              ")");
    s.target[a] = t[a];
    s.rates[a] = e[a];
  }
  s.servo = read_servo_settings(keys.object("servo"));
  return s;
}

}  // namespace qs

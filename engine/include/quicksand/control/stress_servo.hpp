// "stress" and "mixed": a servo on the cell strain rates. Each normal axis is
// either strain-controlled (a fixed rate) or stress-controlled (driven to a
// target principal stress); the off-diagonal (shear) stresses are servoed to
// zero through cell shear rates, so a loose packing ends isotropic in its
// principal values, not just in its diagonal.
//
// Rate law: L = -alpha (sigma_target - sigma) / (M dt), M = sum_c k_n l^2 / (5 V)
// the packing's current constrained modulus estimate (the periodic-cell form of
// the classic wall servo of Cundall's PFC), each rate limited to max_rate.
#pragma once
#include <array>
#include <cstdint>
#include <optional>

#include "quicksand/control/control.hpp"
#include "quicksand/measure/strain.hpp"

namespace qs {

struct ServoSettings {
  double gain = 0.02;          // alpha: fraction of the stress error corrected per step
  double max_rate = 5.0e-4;    // 1/s, cap on every cell strain rate
  // Integral action: this fraction of the error's rate accumulates per
  // measurement, so a stress pushed steadily away (a lateral stress under
  // axial loading) is held without the lag a proportional servo keeps.
  double integral = 0.0;
  double stress_tolerance = 0.005;     // relative to the mean target
  double unbalanced_tolerance = 0.01;  // see measure/observables.hpp
  int hold_steps = 200;        // converged only after this many good steps in a row
  int update_every = 10;       // steps between stress measurements (L held in between)
};

class JsonReader;

// Reads control.servo (the servo's own keys).
ServoSettings read_servo_settings(JsonReader keys, ServoSettings defaults = {});

class StressServo : public Control {
 public:
  // For each axis either a target stress (Pa) or a fixed strain rate (1/s).
  StressServo(const std::array<std::optional<double>, 3>& target,
              const std::array<std::optional<double>, 3>& rates, const ServoSettings& s);
  void apply(System& system) override;
  bool converged() const override { return good_steps_ >= settings_.hold_steps; }
  bool reads_state_next() const override;
  void save(CheckpointGroup& group) const override;
  void restore(const CheckpointGroup& group) override;
  std::string describe() const override;
  int good_steps() const { return good_steps_; }

 private:
  std::array<std::optional<double>, 3> target_, rates_;
  ServoSettings settings_;
  double scale_ = 0.0;
  int good_steps_ = 0;
  double last_error_ = 1.0;
  Mat3 L_ = Mat3::Zero();
  Mat3 integral_rate_ = Mat3::Zero();  // the integral action's accumulated rates
  std::uint64_t calls_ = 0;
};

// Loading "stress": every axis servoed to a target principal stress.
class StressControl final : public StressServo {
 public:
  static constexpr const char* name = "stress";
  static constexpr const char* description =
      "a servo to the target principal stresses control.target = [s1, s2, s3] (Pa), shear stresses to zero";
  static constexpr const char* rate_keys = "";
  struct Settings {
    std::array<std::optional<double>, 3> target;
    ServoSettings servo;
  };
  static Settings read(JsonReader& keys);
  StressControl(const Settings& s, const System&) : StressServo(s.target, {}, s.servo) {}
};

// Loading "mixed": some axes at a fixed strain rate, the others servoed.
class MixedControl final : public StressServo {
 public:
  static constexpr const char* name = "mixed";
  static constexpr const char* description =
      "per axis a strain rate (control.rates) or a target stress (control.target), the other null";
  static constexpr const char* rate_keys = "rates";
  struct Settings {
    std::array<std::optional<double>, 3> target, rates;
    ServoSettings servo;
    // The servoed axes counted as still (their strain is the packing's).
    std::optional<double> eps_dev_rate() const {
      return deviatoric_strain(Vec3(rates[0].value_or(0.0), rates[1].value_or(0.0), rates[2].value_or(0.0)));
    }
  };
  static Settings read(JsonReader& keys);
  MixedControl(const Settings& s, const System&) : StressServo(s.target, s.rates, s.servo) {}
};

}  // namespace qs

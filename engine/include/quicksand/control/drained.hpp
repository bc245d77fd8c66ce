// Loading "drained": a drained triaxial compression. The axial strain rate
// (axis 1, control.axial_rate, compression positive) is constant; the two
// lateral axes are servoed to the constant effective stress
// control.lateral_stress (a dry or drained sample: effective = total), the
// shear stresses to zero; the run ends at the axial strain
// control.axial_strain. The volume is free: the series' eps_vol is the
// volumetric strain.
#pragma once
#include <cmath>
#include <optional>

#include "quicksand/control/loading_start.hpp"
#include "quicksand/control/stress_servo.hpp"

namespace qs {

class JsonReader;

class DrainedTriaxial final : public StressServo {
 public:
  static constexpr const char* name = "drained";
  static constexpr const char* description =
      "drained triaxial: axial strain rate control.axial_rate, lateral stresses held at control.lateral_stress";
  static constexpr const char* rate_keys = "axial_rate";
  static ServoSettings servo_defaults(double axial_rate);
  struct Settings {
    double lateral_stress = 0.0;  // Pa
    double axial_rate = 1.0e-4;   // 1/s
    std::optional<double> end_axial_strain;
    ServoSettings servo = servo_defaults(axial_rate);
    bool ends_by_itself() const { return end_axial_strain.has_value(); }
    // (eps_dev grows about as fast as the axial strain in a drained test.)
    std::optional<double> eps_dev_rate() const { return std::abs(axial_rate); }
    std::optional<double> expected_duration() const {
      if (!end_axial_strain) return std::nullopt;
      return *end_axial_strain / axial_rate;  // (of one sign: read() checks)
    }
  };
  static Settings read(JsonReader& keys);
  DrainedTriaxial(const Settings& s, const LoadingStart& start);
  void apply(System& system) override;
  bool finished() const override { return finished_; }
  // (The step that may reach the end strain leaves a state to measure.)
  bool reads_state_next() const override { return StressServo::reads_state_next() || near_end_; }
  std::string describe() const override;

 private:
  Settings s_;
  Mat3 h_start_;
  bool finished_ = false, near_end_ = false;
};

}  // namespace qs

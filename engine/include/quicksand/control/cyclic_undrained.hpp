// Loading "cyclic_undrained": a stress-reversal cyclic test at constant
// volume, as a cyclic triaxial apparatus runs it. The axial strain rate
// (axis 1, control.rate) is reversed whenever the signed deviatoric stress
// reaches +q_cyc (compression) or -q_cyc (extension), q_cyc = 2 CSR p'_0 with
// p'_0 the mean stress at the start: triaxial (the lateral axes at half the
// rate, the other way) or plane strain (axis 2 fixed, axis 3 the other way).
// q is the paper's q (from the principal stresses), signed by whether the
// axial stress exceeds the lateral one; it is read every step, so it passes
// q_cyc by at most one step's increment. The run ends at liquefaction (the
// double-amplitude axial strain over the last two half cycles reaches
// control.liquefaction.double_amplitude, or p' falls below
// control.liquefaction.p_ratio of p'_0; a criterion at 0 is off; with
// control.liquefaction.end "all", once both have been met) or after
// control.max_cycles cycles. Every output row records the cycle (reversals
// / 2, from 0) and the reversals so far; the series holds every reversal
// point (the loops' tips) besides its regular rows.
#pragma once
#include <array>
#include <string>

#include "quicksand/control/control.hpp"
#include "quicksand/control/loading_start.hpp"

namespace qs {

class JsonReader;

class CyclicUndrained final : public Control {
 public:
  static constexpr const char* name = "cyclic_undrained";
  static constexpr const char* description =
      "constant volume, the axial strain rate reversed at q = +-q_cyc = +-2 CSR p'_0 (control.csr, control.rate)";
  static constexpr const char* rate_keys = "rate";
  struct Settings {
    double csr = 0.0;
    double rate = 1.0e-5;  // axial strain rate, 1/s
    bool plane_strain = false;
    int max_cycles = 50;
    double double_amplitude = 0.05;  // liquefied at this double-amplitude axial strain (0: off)
    double p_ratio = 0.05;           // ... or when p' < this fraction of p'_0 (0: off)
    bool end_when_all = false;       // end once every criterion on is met, not the first
    bool ends_by_itself() const { return true; }  // (max_cycles)
    bool reverses_strain() const { return true; }
    // (No expected_duration(): a half cycle's strain is the packing's, from
    // 1e-5 to past 1e-2 as it liquefies, so its steps cannot be told.)
  };
  static Settings read(JsonReader& keys);
  CyclicUndrained(const Settings& s, const LoadingStart& start);

  void apply(System& system) override;
  bool reads_state_next() const override { return true; }  // (q, every step)
  void after_step(const System& system) override;
  bool marks_state() const override { return reversed_; }
  bool finished() const override;
  bool keeps_volume() const override { return true; }
  std::vector<SeriesColumn> series_columns() const override { return {{"cycle", "1"}, {"reversals", "1"}}; }
  std::vector<double> series_values() const override;
  void save(CheckpointGroup& group) const override;
  void restore(const CheckpointGroup& group) override;
  std::string describe() const override;

  double q_cyc() const { return q_cyc_; }
  int reversals() const { return reversals_; }
  bool liquefied() const { return liquefied_; }

 private:
  void check_liquefaction(double axial_strain, double p);
  Settings s_;
  std::array<double, 3> pattern_;  // the principal strain rates per unit axial rate
  Mat3 h_start_;
  std::uint64_t start_step_;
  double p0_ = 0.0, q_cyc_ = 0.0;
  int direction_ = 1;            // +1: compressing axially, -1: extending
  std::int64_t net_steps_ = 0;   // steps compressing minus steps extending, at step size dt_
  double dt_;                    // the step size since the last change
  double strain_before_ = 0.0;   // the net axial strain before it
  int reversals_ = 0;
  // Axial strain range of the current and the previous half cycle.
  double half_min_ = 0.0, half_max_ = 0.0, previous_min_ = 0.0, previous_max_ = 0.0;
  bool strain_met_ = false, p_met_ = false;
  bool liquefied_ = false;
  bool reversed_ = false;  // the last step's state was a reversal
};

}  // namespace qs

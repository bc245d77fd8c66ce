// Loading "strain_rate": constant principal strain rates (compression
// positive) along the cell axes, L = diag(-e1, -e2, -e3). The cell is set from
// the elapsed time, h(t) = exp(L t) h0, rather than accumulated step by step,
// so the volume of a constant-volume path (e1 + e2 + e3 = 0) stays constant to
// round-off over any number of steps.
#pragma once
#include <cstdint>

#include "quicksand/control/control.hpp"
#include "quicksand/control/elapsed_time.hpp"
#include "quicksand/control/loading_start.hpp"
#include "quicksand/measure/strain.hpp"

namespace qs {

class JsonReader;

class StrainRateControl final : public Control {
 public:
  static constexpr const char* name = "strain_rate";
  static constexpr const char* description =
      "constant principal strain rates control.rates = [e1, e2, e3] (1/s, compression positive)";
  // The control keys that are strain rates (1/s, comma-separated): a study's
  // rate factor scales them (`dem models --json` lists them).
  static constexpr const char* rate_keys = "rates";
  struct Settings {
    Vec3 rates = Vec3::Zero();
    // (Constant principal rates: eps_dev grows linearly in time.)
    std::optional<double> eps_dev_rate() const { return deviatoric_strain(rates); }
  };
  static Settings read(JsonReader& keys);

  // dt: the step size at the start (0: that of the first step).
  StrainRateControl(const Vec3& rates, const Mat3& h_start, std::uint64_t start_step, double dt = 0.0);
  StrainRateControl(const Settings& s, const LoadingStart& start);
  void apply(System& system) override;
  bool reads_state_next() const override { return false; }
  bool keeps_volume() const override;
  std::optional<Mat3> next_cell(const System& system) const override;
  std::string describe() const override;
  void save(CheckpointGroup& group) const override { elapsed_.save(group, "elapsed"); }
  void restore(const CheckpointGroup& group) override { elapsed_.restore(group, "elapsed"); }
  const Vec3& rates() const { return rates_; }

 private:
  Mat3 cell_at(double t) const;
  Vec3 rates_;
  Mat3 h_start_;
  ElapsedTime elapsed_;
};

}  // namespace qs

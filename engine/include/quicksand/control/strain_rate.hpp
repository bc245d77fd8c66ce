// "strain_rate": constant principal strain rates (compression positive) along
// the cell axes, L = diag(-e1, -e2, -e3). The cell is set from the elapsed
// time, h(t) = exp(L t) h0, rather than accumulated step by step, so the
// volume of a constant-volume path (e1 + e2 + e3 = 0) stays constant to
// round-off over any number of steps.
#pragma once
#include <cstdint>

#include "quicksand/control/control.hpp"

namespace qs {

class StrainRateControl final : public Control {
 public:
  StrainRateControl(const Vec3& rates, const Mat3& h_start, std::uint64_t start_step);
  void apply(System& system) override;
  bool reads_state_next() const override { return false; }
  std::string describe() const override;
  const Vec3& rates() const { return rates_; }

 private:
  Vec3 rates_;
  Mat3 h_start_;
  std::uint64_t start_step_;
};

}  // namespace qs

// Loading "none": the cell is fixed (contact-level tests, relaxation).
#pragma once
#include <optional>

#include "quicksand/control/control.hpp"

namespace qs {

class JsonReader;

class FixedCell final : public Control {
 public:
  static constexpr const char* name = "none";
  static constexpr const char* description = "the cell fixed (L = 0)";
  static constexpr const char* rate_keys = "";
  struct Settings {
    std::optional<double> eps_dev_rate() const { return 0.0; }  // (no strain at all)
  };
  static Settings read(JsonReader&) { return {}; }
  FixedCell() = default;
  FixedCell(const Settings&, const System&) {}
  void apply(System& system) override;
  bool reads_state_next() const override { return false; }
  bool keeps_volume() const override { return true; }
  std::string describe() const override { return "none"; }
};

}  // namespace qs

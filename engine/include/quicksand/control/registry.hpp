// The loadings a run config can name (control.type): a new loading is its
// own class (its interface: control/control.hpp) and one entry in the list
// here. The config's parser, its error messages and `dem models` come from
// the list.
#pragma once
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "quicksand/control/cyclic_undrained.hpp"
#include "quicksand/control/drained.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "quicksand/control/loading_start.hpp"
#include "quicksand/control/strain_rate.hpp"
#include "quicksand/control/stress_servo.hpp"

namespace qs {

class JsonReader;

template <class... Loadings>
struct LoadingList {};

// The first is the default type.
using Loadings = LoadingList<StrainRateControl, StressControl, MixedControl, FixedCell, CyclicUndrained,
                             DrainedTriaxial>;

// A run config's `control`: which loading, with its settings.
class LoadingSpec {
 public:
  LoadingSpec();
  // control.type and that loading's keys; an unknown type names the registered ones.
  static LoadingSpec read(JsonReader& control);
  std::unique_ptr<Control> make(const LoadingStart& start) const;
  const char* type() const;
  // Whether the loading ends the run by itself (its Settings say so with
  // ends_by_itself(); a run of any other needs a stop criterion).
  bool ends_by_itself() const;
  // Whether its strain goes back and forth (reverses_strain() in its
  // Settings): outputs then cannot be spaced in eps_dev.
  bool reverses_strain() const;
  // For the step estimate (step_estimate.hpp), where its Settings say:
  // how fast eps_dev grows (1/s; eps_dev_rate()), and the time it takes to
  // end by itself (s; expected_duration()). Empty: the loading cannot tell
  // (its strain, or its end, is the packing's).
  std::optional<double> eps_dev_rate() const;
  std::optional<double> expected_duration() const;
  // Every registered loading.
  struct Registered {
    const char* name;
    const char* description;
    const char* rate_keys;  // its strain-rate keys, comma-separated
  };
  static std::vector<Registered> registered();

 private:
  template <class... Cs>
  static std::variant<typename Cs::Settings...> settings_variant(LoadingList<Cs...>);
  std::size_t index_ = 0;
  decltype(settings_variant(Loadings{})) settings_;
};

}  // namespace qs

#include "quicksand/measure/registry.hpp"

namespace qs {

namespace {

template <class... Ms>
std::vector<std::pair<const char*, const char*>> list(MeasurementList<Ms...>) {
  return {{Ms::name, Ms::description}...};
}

template <class... Ms>
std::unique_ptr<Measurement> make(MeasurementList<Ms...>, const std::string& name) {
  std::unique_ptr<Measurement> out;
  ((name == Ms::name ? (void)(out = std::make_unique<Ms>()) : (void)0), ...);
  return out;
}

}  // namespace

std::vector<std::pair<const char*, const char*>> registered_measurements() { return list(Measurements{}); }

std::unique_ptr<Measurement> make_measurement(const std::string& name) { return make(Measurements{}, name); }

}  // namespace qs

// The measurements a run config can ask for (`measure: [names]`): a new one
// is its own header (its interface: measure/measurement.hpp) and one entry
// in the list here.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "quicksand/measure/fabric.hpp"

namespace qs {

template <class... Ms>
struct MeasurementList {};

using Measurements = MeasurementList<FabricMeasurement>;

// Every registered measurement: (name, description).
std::vector<std::pair<const char*, const char*>> registered_measurements();
// The measurement of that name, or nullptr.
std::unique_ptr<Measurement> make_measurement(const std::string& name);

}  // namespace qs

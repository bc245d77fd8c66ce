// A measurement is what a run adds to its series on request (the run
// config's `measure: [names]`): one class with a `name`, a `description`,
// its column names and `values(system)`, the columns' values of a state at
// an output (the pair results of the last force evaluation are there). It is
// its own header plus one entry in measure/registry.hpp; the config's
// parser, its errors, `dem models` and the series' columns come from the list.
#pragma once
#include <string>
#include <vector>

#include "quicksand/measure/series_column.hpp"

namespace qs {

class System;

class Measurement {
 public:
  virtual ~Measurement() = default;
  virtual std::vector<SeriesColumn> columns() const = 0;  // names and units
  virtual std::vector<double> values(const System& system) const = 0;
};

}  // namespace qs

// The time series of a run (/series in a run file): one column per recorded
// quantity, all of equal length, appended at every output.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/series_column.hpp"

namespace qs {

struct Series {
  std::vector<std::int64_t> step, contacts, sliding;
  std::vector<double> time, dt, p, q, eps_dev, eps_vol, porosity, Z, Z_mech, f_sliding, RF, RF_mech,
      kinetic_energy, unbalanced_force, inertial_number;
  std::vector<Vec3> strain;
  std::vector<Mat3> stress;
  // What the run's loading and measurements add to every row
  // (Control::series_columns, Measurement::columns), with their values.
  std::vector<SeriesColumn> extra_columns;
  std::vector<std::vector<double>> extra;

  std::size_t size() const { return step.size(); }
  // The run's extra columns. A series read from a checkpoint keeps its rows:
  // it must hold the same columns (their units come from here, not the file).
  void set_extra_columns(std::vector<SeriesColumn> columns);
  void append(const Observables& o, const std::vector<double>& extra_values = {});
  void write(hid_t group) const;
  void read(hid_t group);  // for resuming from a checkpoint (the extra columns too)
};

}  // namespace qs

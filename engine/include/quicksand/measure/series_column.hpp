// A column a loading or a measurement adds to a run's series: its dataset's
// name under /series and its units (the dataset's `units` attribute, as
// io/hdf5.hpp spells them: "Pa", "1" for a count or a ratio, ...).
#pragma once
#include <string>

namespace qs {

struct SeriesColumn {
  std::string name;
  std::string units;
};

}  // namespace qs

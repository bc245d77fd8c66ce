#include "quicksand/control/fixed_cell.hpp"

#include "quicksand/system.hpp"

namespace qs {

void FixedCell::apply(System& system) { system.cell.set_velocity_gradient(Mat3::Zero()); }

}  // namespace qs

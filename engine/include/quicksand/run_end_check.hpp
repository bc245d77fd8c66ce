// Before a run's first step: whether its stop can be reached at all. A run
// whose only stop is a deviatoric strain that its loading never produces
// (strain rates [0, 0, 0] or equal on every axis, a fixed cell), or whose
// loading would shrink the cell below twice the interaction range before
// any stop (the neighbour list cannot be built there), is refused with one
// line saying why, instead of running for ever or failing hours later.
// Loadings whose path depends on the packing (stress servos, drained,
// cyclic) are not predicted here.
#pragma once
#include "quicksand/control/control.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/system.hpp"

namespace qs {

// Throws Error("run: ...") when the run cannot end; `h_reference` is where
// its strains are measured from.
void require_reachable_end(const RunConfig& config, const System& system, const Control& control,
                           const Mat3& h_reference);

}  // namespace qs

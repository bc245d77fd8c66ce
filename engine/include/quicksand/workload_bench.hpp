// `dem bench --workload`: the real job types on this machine, each timed as
// the workflow runs it, beside the synthetic figure: a shear run with the
// default output schedule, snapshots, a fabric measurement and checkpoints
// (dem run's own code, its wall time split into stepping, rows, snapshots,
// checkpoints and the final write, and the steps' per-phase breakdown), and
// one preparation trial (dem prepare's code, the sample's own sizes to a
// loose porosity at 100 kPa, a fixed compaction friction: one trial).
#pragma once
#include "quicksand/bench.hpp"

namespace qs {

class System;

// The jobs, the shear run on the sample.
void workload_bench(const BenchOptions& options, const System& sample);

}  // namespace qs

// Porosity targeting: the search for the compaction friction mu_c that gives
// a sample of the target porosity. Each trial is a whole compaction, so the
// search is frugal: the first mu_c from a measured prior curve n(mu_c), secant
// steps until the aim is bracketed, then regula falsi (Illinois). The
// porosity of one compaction scatters (~0.002 at 3600 spheres), so the
// search tolerates non-monotonic trials and only calls a target unreachable
// at a friction bound, or when two trials in a row outside a bracket get no
// closer (frictional packings cannot be made arbitrarily loose).
//
// The curve the search inverts is the porosity a converged compaction gives.
// An arrested compaction stops on the target when its creep under the load
// passes it, so its mu_c is aimed `aim_offset` below the target on that
// curve, where the target lies inside the creep's range whatever the
// scatter; its sample then meets the target in one trial.
#pragma once
#include <cstddef>
#include <functional>

#include "quicksand/config/run_config.hpp"

namespace qs {

// What a trial tells the search: the porosity of the sample it made, and
// the point it gives on the converged-compaction curve at its mu_c (the
// same porosity for a converged compaction; for one arrested at once,
// already loaded denser than the target, a value below the aim).
struct TrialPorosity {
  double sample = 0.0;
  double curve = 0.0;
};

// What a compaction tells: a converged one its porosity; an arrested one
// that the converged curve lies below the target there (at the aim when it
// stopped on the target, below it when it was loaded denser already).
TrialPorosity trial_porosity(double sample, bool arrested, double target, double aim_offset);

// run_trial(mu_c) compacts a sample. Returns the index of the trial whose
// sample is closest to the target once one is within
// settings.porosity_tolerance; throws Error when the target is out of reach
// or settings.max_trials pass without a sample within twice the tolerance.
std::size_t calibrate_compaction_friction(double target, double aim_offset, const PrepareSettings& settings,
                                          double friction_max,
                                          const std::function<TrialPorosity(double)>& run_trial);

}  // namespace qs

// The machinery that advances a System it is given (quicksand/system.hpp):
// the one place for threads, SIMD blocks, prefetching, timers and the
// deferred half kick. The System holds the state; the Stepper holds only
// what makes stepping fast, and whatever it does, the results are the bits
// of the pair-at-a-time pipeline summed in pair order on one thread. One
// Stepper may step several systems (its cached plan is for one list layout,
// and layouts are unique in the process), but its thread balance and timers
// then mix theirs: a caller keeps one Stepper per System it drives.
//
// - Threads (`thread_plan.hpp`): each thread owns a contiguous range of
//   particles and computes their pairs; a particle at an interface between
//   two threads' ranges gets its sum from the lowest thread as a partial
//   sum that its owner continues in pair order. The shares follow the
//   threads' measured speeds (`thread_balance.hpp`).
// - The pair kernel (`engine/src/pair_kernel.cpp`): the pairs go in blocks
//   of 64, each stage of the contact pipeline a SIMD loop over the block's
//   touching contacts with every branch a select.
// - The deferred kick: a step whose state nobody measures leaves out the
//   per-pair results and gives its closing half kick with the next step's
//   opening one, in the same pass over the particles (the same operations:
//   the same bits). The kick left is the System's (System::pending_half_kick).
// - Timers (`step_phases.hpp`), for `dem bench`: recorded once sized.
#pragma once
#include <cstdint>
#include <vector>

#include "quicksand/step_phases.hpp"
#include "quicksand/thread_balance.hpp"
#include "quicksand/thread_plan.hpp"
#include "quicksand/types.hpp"

namespace qs {

class Control;
class System;

class Stepper {
 public:
  // Each thread's share of the pair work: adapted to the threads' measured
  // speeds unless fixed (it changes no result).
  ThreadBalance balance;
  // Where the steps' wall time goes, per thread: recorded once sized with
  // phases.reset(threads), nothing before.
  StepPhases phases;

  Stepper() {
    if (StepPhases::time_new_steppers) phases.reset(StepPhases::time_new_steppers);
  }

  // Unless s's full state (list and forces) was restored: build its
  // neighbour list and evaluate the forces of its initial state without
  // advancing the contact history, so that its first step starts from them.
  void initialize(System& s, bool state_restored = false);
  // One velocity-Verlet step of s: the drift with the cell of the step's
  // start, then the control sets the cell of its end (it reads the cell and
  // the last forces, never positions), then the forces and the closing half
  // kick. With measured = false the caller promises not to measure the
  // state after it; then, unless the control reads the forces at its next
  // apply or it may be done after this step, the step leaves out the
  // per-pair results (but those that two threads share) and the closing
  // kick, which the next step gives first (s.pending_half_kick).
  void advance(System& s, Control& control, bool measured = true);
  // The forces of s's state (a kick the last step left is given first).
  // history_dt scales the tangential displacement increment: dt in a step,
  // 0 when only re-evaluating the forces of a given state.
  void compute_forces(System& s, double history_dt);

 private:
  // The forces, and with kick_after the step's closing half kick (dt / 2).
  void forces_then_kick(System& s, double history_dt, bool kick_after, bool pair_results);
  // The pair kernel with s's contact model (engine/src/pair_kernel.cpp).
  // False when the team was not the size planned (then nothing was added
  // onto the particles, every particle must be gathered, and kicked after;
  // the pair results are all stored then).
  bool pair_forces(System& s, double history_dt, bool kick_after, bool pair_results);
  template <class Normal, class Damping, class Tangential>
  bool pair_forces_with(System& s, double history_dt, bool kick_after, bool pair_results);
  void finish_shared(System& s, std::size_t slot);
  void gather_all_forces(System& s);
  // A half kick of every particle, in a region of its own: a team of another
  // size than planned, or the kick a step left before forces are recomputed.
  void kick(System& s, double half_dt);
  // The plan for the current pairs and team size, rebuilt when stale.
  const ThreadPlan& thread_plan(const System& s);
  // Thread t's particles: the plan's when it is the team's, else an even split.
  ThreadRange own_particles(const System& s, std::size_t threads, std::size_t t) const;
  ThreadPlan plan_;  // for one neighbors.layout: whichever system's list has it
  std::vector<Vec3> partial_force_, partial_torque_;  // of the shared particles, by slot
};

}  // namespace qs

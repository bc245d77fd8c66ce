// The simulated system and its time step: velocity-Verlet for translation
// and rotation, contact forces by one fixed pipeline (geometry, Hertz normal
// force, damping, tangential law, torques), deterministic for any number of
// threads (forces are computed per pair and summed onto each particle in the
// fixed pair order, whichever threads compute them: quicksand/thread_plan.hpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/cell.hpp"
#include "quicksand/material.hpp"
#include "quicksand/neighbor_list.hpp"
#include "quicksand/particles.hpp"
#include "quicksand/step_phases.hpp"
#include "quicksand/thread_balance.hpp"
#include "quicksand/thread_plan.hpp"

namespace qs {

enum class TangentialLaw { mindlin_noslip, mindlin_deresiewicz };
// source names where the name came from, for the error message.
TangentialLaw parse_tangential_law(const std::string& name,
                                   const std::string& source = "config: contact.tangential");
const char* to_string(TangentialLaw law);

class Control;

class System {
 public:
  Cell cell;
  Particles particles;
  NeighborList neighbors;
  Material material;
  TangentialLaw law = TangentialLaw::mindlin_deresiewicz;
  double dt = 0.0;
  std::uint64_t step = 0;
  double time = 0.0;
  // Each thread's share of the pair work: adapted to the threads' measured
  // speeds unless fixed (it changes no result).
  ThreadBalance balance;
  // Where the steps' wall time goes, per thread (for `dem bench`): recorded
  // once sized with phases.reset(threads), nothing before.
  StepPhases phases;

  // Per-pair results of the last force evaluation that stored them (all
  // do but the steps advanced unmeasurable: see advance()).
  std::vector<Vec3> pair_force;   // total contact force on `first` (N)
  std::vector<double> pair_overlap;
  std::vector<Vec3> pair_moment;  // n x T (arm-free torque direction on first)
  // Whether the state is complete for measurements: the per-pair results
  // current and the velocities those of the step's end.
  bool measurable() const { return measurable_; }
  // For what measures (what: the reader, for the message): an internal
  // error unless measurable().
  void require_measurable(const char* what) const;

  // Unless the full state (list and forces) was restored: build the
  // neighbour list and evaluate the forces of the initial state without
  // advancing the contact history, so the first step starts from them.
  void initialize(bool state_restored = false);
  // One velocity-Verlet step; the control moves the cell. Not measurable
  // (for a loop that measures only after some steps), the step leaves out
  // what only measurements need: it does not store the per-pair results
  // (~5 % of a step with 3 600 spheres, ~8 % with 230 400), and leaves its
  // closing half kick to the next step, which gives it before its own in
  // the same pass over the particles (the same operations: the same bits).
  // It is measurable anyway when the control asks
  // (Control::needs_measurable_step); and it stores the results of the
  // pairs two threads share, which the step reads itself.
  void advance(Control& control, bool measurable = true);
  // history_dt scales the tangential displacement increment: dt in a step,
  // 0 when only re-evaluating the forces of a given state. (A half kick
  // the last step left is given first, with the forces it was due with.)
  void compute_forces(double history_dt);

  // Unit normal from first to second of pair c as the last force
  // evaluation had it (zero for a pair apart): recomputed from the
  // positions, which the step does not move after it.
  Vec3 contact_normal(std::size_t c) const;

  double kinetic_energy() const;       // of the fluctuations, translation + rotation
  double elastic_energy() const;       // Hertz normal energy of all contacts
  Vec3 fluctuation_momentum() const;

 private:
  // The forces, and with kick_after the step's closing half kick (dt / 2).
  void forces_then_kick(double history_dt, bool kick_after, bool pair_results);
  // False when the team was not the size planned (then nothing was added
  // onto the particles, every particle must be gathered, and kicked after;
  // the pair results are all stored then).
  template <class Tangential>
  bool compute_pair_forces(double history_dt, bool kick_after, bool pair_results);
  void finish_shared(std::size_t slot);
  void add_pair(std::uint32_t i, std::uint32_t entry, Vec3& f, Vec3& tq) const;
  void gather_all_forces();
  // A half kick of every particle, in a region of its own: a team of another
  // size than planned, or the kick a step left before forces are recomputed.
  void kick(double half_dt);
  // The plan for the current pairs and team size, rebuilt when stale.
  const ThreadPlan& thread_plan();
  // Thread t's particles: the plan's when it is the team's, else an even split.
  ThreadRange own_particles(std::size_t threads, std::size_t t) const;
  std::uint64_t pair_layout_ = ~std::uint64_t{0};  // neighbors.layout the pair arrays belong to
  ThreadPlan plan_;
  std::vector<Vec3> partial_force_, partial_torque_;  // of the shared particles, by slot
  bool measurable_ = true;  // (a state read from a file has its results)
  double pending_half_kick_ = 0.0;  // the half dt of a closing kick left to the next step, or 0
};

}  // namespace qs

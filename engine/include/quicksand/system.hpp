// The simulated state: the periodic cell, the particles, their neighbour
// list with the contact histories, the material and the contact model, the
// time step, and the results of the last force evaluation per pair. It holds
// no machinery: a Stepper (quicksand/stepper.hpp) advances a System it is
// given, and how fast it does so changes none of the state's bits; what a
// step computes is the contact pipeline of
// quicksand/contact/reference_pipeline.hpp.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/cell.hpp"
#include "quicksand/contact/contact_model.hpp"
#include "quicksand/material.hpp"
#include "quicksand/neighbor_list.hpp"
#include "quicksand/particles.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

// What the last force evaluation found for each pair of the neighbour list
// (zero for a pair apart).
struct PairResults {
  std::vector<Vec3> force;    // total contact force on `first` (N)
  std::vector<double> overlap;
  std::vector<Vec3> moment;   // n x T (the arm-free torque direction on `first`)
};

class System {
 public:
  Cell cell;
  Particles particles;
  NeighborList neighbors;
  Material material;
  ContactModel contact;
  double dt = 0.0;
  std::uint64_t step = 0;
  double time = 0.0;
  // How dt is chosen. An adaptive method's dt is recomputed by the stepper
  // from the contacts of every step that is a multiple of its interval (that
  // step is advanced complete), for the steps after it.
  TimestepSettings timestep;
  bool time_step_due(std::uint64_t at_step) const {
    return timestep.adaptive() && at_step % static_cast<std::uint64_t>(timestep.stiffness.every_steps) == 0;
  }
  // dt for the current contacts (adaptive method; a complete state).
  void adapt_time_step() { dt = stiffness_time_step(*this, timestep.stiffness); }

  // The half dt of a closing kick the last step left to the next one (0:
  // none); the velocities are those of the step's end only when it is 0.
  double pending_half_kick = 0.0;

  // The per-pair results; an internal error when the last step left them
  // out (a step advanced with measured = false).
  const PairResults& pair_results() const;
  // For a reader restoring a saved state: its results, current from then on.
  PairResults& restored_pair_results();
  // Whether the state is complete: the per-pair results current and the
  // velocities those of the step's end (what a sample file must hold).
  bool complete() const { return complete_ && pending_half_kick == 0.0; }

  // Unit normal from first to second of pair c as the last force
  // evaluation had it (zero for a pair apart): recomputed from the
  // positions, which the step does not move after it.
  Vec3 contact_normal(std::size_t c) const;

  double kinetic_energy() const;  // of the fluctuations, translation + rotation
  double elastic_energy() const;  // the normal law's, of all contacts
  Vec3 fluctuation_momentum() const;

 private:
  friend class Stepper;
  void require_complete(const char* what) const;
  PairResults results_;
  // The neighbors.layout results_ are numbered for (their pairs apart are
  // zero from then on).
  std::uint64_t results_layout_ = ~std::uint64_t{0};
  bool complete_ = true;  // (a state read from a file has its results)
};

}  // namespace qs

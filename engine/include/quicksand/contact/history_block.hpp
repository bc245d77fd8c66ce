// The contact histories of a block of touching pairs, one array per quantity,
// with the tangential law's inputs. The laws run on this form: their
// arithmetic is then a SIMD loop over the block (several contacts per
// instruction), and each contact still sees exactly the operations it would
// see alone, in the same order, so the results are the same bits.
#pragma once
#include <cstddef>

#include "quicksand/contact/contact_state.hpp"

namespace qs {

constexpr std::size_t kPairBlock = 64;  // pairs per block of the contact pipeline

struct HistoryBlock {
  // ContactState, field by field (mode and sliding as doubles, so that the
  // laws' selects work on one lane width).
  double tx[kPairBlock], ty[kPairBlock], tz[kPairBlock];  // tangential_force
  double ex[kPairBlock], ey[kPairBlock], ez[kPairBlock];  // axis
  double t_star[kPairBlock], t_2star[kPairBlock], n_prev[kPairBlock];
  double mode[kPairBlock], sliding[kPairBlock];
  // The law's inputs: tangential displacement increment, elastic normal
  // force, shear stiffness 8 G* a.
  double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock];
  double normal_force[kPairBlock], stiffness[kPairBlock];

  // with_branch: also the Mindlin-Deresiewicz branch memory (axis, T*,
  // T**, mode), which a law without it neither reads nor changes.
  template <bool with_branch = true>
  void load(std::size_t q, const ContactState& c) {
    tx[q] = c.tangential_force[0];
    ty[q] = c.tangential_force[1];
    tz[q] = c.tangential_force[2];
    n_prev[q] = c.normal_force_prev;
    sliding[q] = c.sliding;
    if constexpr (with_branch) {
      ex[q] = c.axis[0];
      ey[q] = c.axis[1];
      ez[q] = c.axis[2];
      t_star[q] = c.t_star;
      t_2star[q] = c.t_2star;
      mode[q] = c.mode;
    }
  }
  // Everything but `touching`, which is the pipeline's, not the law's.
  template <bool with_branch = true>
  void store(std::size_t q, ContactState& c) const {
    c.tangential_force = Vec3(tx[q], ty[q], tz[q]);
    c.normal_force_prev = n_prev[q];
    c.sliding = static_cast<std::int8_t>(sliding[q]);
    if constexpr (with_branch) {
      c.axis = Vec3(ex[q], ey[q], ez[q]);
      c.t_star = t_star[q];
      c.t_2star = t_2star[q];
      c.mode = static_cast<std::int8_t>(mode[q]);
    }
  }
  void set_input(std::size_t q, const Vec3& dtan, double normal, double shear_stiffness) {
    dx[q] = dtan[0];
    dy[q] = dtan[1];
    dz[q] = dtan[2];
    normal_force[q] = normal;
    stiffness[q] = shear_stiffness;
  }
};

// One contact through a block law (the laws' single-contact interface).
template <class Law>
void update_one(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness, double friction) {
  HistoryBlock b;
  b.load<Law::has_branch_state>(0, c);
  b.set_input(0, dtan, normal_force, shear_stiffness);
  Law::update(b, 1, friction);
  b.store<Law::has_branch_state>(0, c);
}

}  // namespace qs

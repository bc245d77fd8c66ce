// The contact histories of a block of touching pairs, one array per quantity,
// with the tangential law's inputs. The laws run on this form: their
// arithmetic is then a SIMD loop over the block (several contacts per
// instruction), and each contact still sees exactly the operations it would
// see alone, in the same order, so the results are the same bits.
#pragma once
#include <cstddef>
#include <cstdint>

#include "quicksand/contact/contact_state.hpp"
#include "quicksand/simd_target.hpp"
#include "quicksand/transpose_eight.hpp"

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
#if defined(QUICKSAND_SIMD_INTRINSICS)
  // Eight records at once, with the branch memory (where the build has
  // AVX-512 intrinsics, quicksand/simd_target.hpp): the first 64 bytes of a
  // record are tangential_force, axis, T*, T** (8 doubles), so eight
  // records are an 8 x 8 block that one register transpose turns into the
  // block's eight arrays (and back); the rest field by field.
  void load_eight(std::size_t q, const ContactState* const (&record)[8]);
  void store_eight(std::size_t q, ContactState* const (&record)[8]) const;
#endif
  void set_input(std::size_t q, const Vec3& dtan, double normal, double shear_stiffness) {
    dx[q] = dtan[0];
    dy[q] = dtan[1];
    dz[q] = dtan[2];
    normal_force[q] = normal;
    stiffness[q] = shear_stiffness;
  }
};

#if defined(QUICKSAND_SIMD_INTRINSICS)
static_assert(sizeof(Vec3) == 24 && offsetof(ContactState, axis) == 24 && offsetof(ContactState, t_star) == 48 &&
                  offsetof(ContactState, t_2star) == 56,
              "HistoryBlock::load_eight reads tangential_force, axis, T*, T** as 8 consecutive doubles");

QUICKSAND_SIMD_BEGIN

inline void HistoryBlock::load_eight(std::size_t q, const ContactState* const (&record)[8]) {
  __m512d r[8];
  for (int c = 0; c < 8; ++c) r[c] = _mm512_loadu_pd(record[c]->tangential_force.data());
  transpose_eight(r);
  double* const to[8] = {tx, ty, tz, ex, ey, ez, t_star, t_2star};
  for (int f = 0; f < 8; ++f) _mm512_storeu_pd(to[f] + q, r[f]);
  for (int c = 0; c < 8; ++c) {
    n_prev[q + c] = record[c]->normal_force_prev;
    sliding[q + c] = record[c]->sliding;
    mode[q + c] = record[c]->mode;
  }
}

inline void HistoryBlock::store_eight(std::size_t q, ContactState* const (&record)[8]) const {
  __m512d r[8];
  const double* const from[8] = {tx, ty, tz, ex, ey, ez, t_star, t_2star};
  for (int f = 0; f < 8; ++f) r[f] = _mm512_loadu_pd(from[f] + q);
  transpose_eight(r);
  for (int c = 0; c < 8; ++c) {
    _mm512_storeu_pd(record[c]->tangential_force.data(), r[c]);
    record[c]->normal_force_prev = n_prev[q + c];
    record[c]->sliding = static_cast<std::int8_t>(sliding[q + c]);
    record[c]->mode = static_cast<std::int8_t>(mode[q + c]);
  }
}
QUICKSAND_SIMD_END
#endif

// Whether a tangential law keeps the Mindlin-Deresiewicz branch memory
// (axis, T*, T**, mode): the laws that declare history of their own do; the
// others neither read nor change it.
template <class Law>
inline constexpr bool keeps_branch_memory = Law::history.size() > 0;

// One contact through a block law (the laws' single-contact interface).
template <class Law>
void update_one(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness, double friction) {
  HistoryBlock b;
  b.load<keeps_branch_memory<Law>>(0, c);
  b.set_input(0, dtan, normal_force, shear_stiffness);
  Law::update(b, 1, friction);
  b.store<keeps_branch_memory<Law>>(0, c);
}

}  // namespace qs

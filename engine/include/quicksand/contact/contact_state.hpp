// Per-contact history, one fixed-size record per neighbour pair. The layout
// is explicit so it can be written to and restored from a sample file exactly.
//   tangential_force : elastic tangential force on particle i, in the contact plane
//   axis             : Mindlin-Deresiewicz branch direction (unit, in the plane)
//   t_star, t_2star  : forces at the last load->unload / unload->reload reversal,
//                      signed along axis (Thornton & Yin 1991: T*, T**)
//   normal_force_prev: elastic normal force of the previous step (for dN)
//   mode             : 0 loading, 1 unloading, 2 reloading
//   sliding          : 1 while the elastic force sits on the Coulomb limit
// Whether the pair touched at the last force computation is kept beside the
// records (NeighborList::touching): the step reads it for every pair, the
// record only for the pairs that touch.
#pragma once
#include <cstdint>

#include "quicksand/types.hpp"

namespace qs {

struct ContactState {
  Vec3 tangential_force = Vec3::Zero();
  Vec3 axis = Vec3::Zero();
  double t_star = 0.0;
  double t_2star = 0.0;
  double normal_force_prev = 0.0;
  std::int8_t mode = 0;
  std::int8_t sliding = 0;

  void reset() { *this = ContactState{}; }
};

}  // namespace qs

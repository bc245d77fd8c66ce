// A periodic state tiled k x k x k: the scaling benchmark's larger samples
// (`dem bench --replicate K`). Each tile is a copy of the whole state:
// positions, velocities, spins and every pair's contact history, so the
// tiled system is the same physical state (the same stress, k^3 times the
// contacts and energies), not only the same packing.
#pragma once
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

// `base` tiled k >= 1 times along each cell vector (tile (x, y, z) holds
// particles [((x k + y) k + z) n, +n)), its forces evaluated by `stepper`
// (the one that will step it); k < 1 is an error. The base must be
// measurable (not half a kick behind).
System replicate(const System& base, int k, Stepper& stepper);

}  // namespace qs

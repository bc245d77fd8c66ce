#include "quicksand/replicate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/types.hpp"

namespace qs {

System replicate(const System& base, int k, Stepper& stepper) {
  if (k < 1) throw Error("replicate: k must be >= 1, got " + std::to_string(k));
  if (k == 1) return base;
  base.pair_results();  // (the state complete: not half a kick behind)
  const Particles& bp = base.particles;
  const std::size_t n = bp.size();
  System s;
  s.material = base.material;
  s.contact = base.contact;
  s.dt = base.dt;
  const auto tile_of = [k](int x, int y, int z) { return static_cast<std::size_t>((x * k + y) * k + z); };
  std::vector<double> radii;
  for (std::size_t t = 0; t < static_cast<std::size_t>(k * k * k); ++t)
    radii.insert(radii.end(), bp.radius.begin(), bp.radius.end());
  s.particles.resize_with_radii(radii, s.material);
  // A base particle at s = f + w (f in [0, 1), w whole) sits at (f + t) / k
  // in tile t; its velocity and spin are the base's (u is the fluctuation
  // about the cell's affine field, which tiling keeps).
  std::vector<Vec3i> whole(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) whole[i][a] = static_cast<int>(std::floor(bp.s[i][a]));
  for (int x = 0; x < k; ++x)
    for (int y = 0; y < k; ++y)
      for (int z = 0; z < k; ++z)
        for (std::size_t i = 0; i < n; ++i) {
          const std::size_t to = tile_of(x, y, z) * n + i;
          s.particles.s[to] = (bp.s[i] - whole[i].cast<double>() + Vec3(x, y, z)) / k;
          s.particles.u[to] = bp.u[i];
          s.particles.omega[to] = bp.omega[i];
        }
  s.cell = Cell(base.cell.h() * k);
  s.cell.set_velocity_gradient(base.cell.velocity_gradient());  // (the relative velocities' field part)
  s.step = base.step;
  s.time = base.time;
  s.neighbors.skin = base.neighbors.skin;
  s.neighbors.build(s.particles, s.cell);  // the tiled list, afresh (no histories yet)
  // Each tiled pair's history from its base pair. A tiled pair (i', j',
  // shift') joins tiles t_i and t_j with branch vector
  // h (f_j - f_i + m), m = t_j - t_i + k shift'; in the base that is the
  // pair (i, j) with shift m + w_i - w_j, or, where j < i, the pair (j, i)
  // with the opposite shift, seen from the other particle: its history's
  // vectors (those of the force on the first particle) turn, while T* and
  // T** (components along the axis) stay. A pair the base list does not
  // hold did not touch. (Looked up pair by pair rather than built as a
  // list of its own: that list beside the new one raised the peak memory
  // at 1.8M spheres from 968 to 1038 B/sphere.)
  const NeighborList& bl = base.neighbors;
  NeighborList& nl = s.neighbors;
  const auto tile_vector = [k](std::size_t tile) {
    return Vec3i(static_cast<int>(tile / static_cast<std::size_t>(k * k)),
                 static_cast<int>(tile / static_cast<std::size_t>(k) % static_cast<std::size_t>(k)),
                 static_cast<int>(tile % static_cast<std::size_t>(k)));
  };
  std::size_t touching = 0;
  for (std::size_t c = 0; c < nl.size(); ++c) {
    const std::uint32_t i = nl.first[c] % n, j = nl.second[c] % n;
    const Vec3i m = tile_vector(nl.second[c] / n) - tile_vector(nl.first[c] / n) + k * nl.shift[c].vector();
    const Vec3i base_shift = m + whole[i] - whole[j];
    const bool turned = j < i;
    const long from = turned ? bl.find(j, i, ImageShift(Vec3i(-base_shift))) : bl.find(i, j, ImageShift(base_shift));
    if (from < 0) continue;
    nl.state[c] = bl.state[static_cast<std::size_t>(from)];
    nl.touching[c] = bl.touching[static_cast<std::size_t>(from)];
    if (turned) {
      nl.state[c].tangential_force = -nl.state[c].tangential_force;
      nl.state[c].axis = -nl.state[c].axis;
    }
    touching += nl.touching[c];
  }
  // Every touching base pair is in the tiled list once per tile (the list
  // holds every pair that touches).
  const std::size_t base_touching =
      static_cast<std::size_t>(std::count(bl.touching.begin(), bl.touching.end(), std::uint8_t{1}));
  if (touching != base_touching * static_cast<std::size_t>(k * k * k))
    throw Error("internal error: replicate found " + std::to_string(touching) + " touching pairs' histories, not " +
                std::to_string(k * k * k) + " x " + std::to_string(base_touching));
  stepper.compute_forces(s, 0.0);  // with the histories
  return s;
}

}  // namespace qs

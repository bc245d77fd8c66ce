#include "quicksand/gas.hpp"

#include <algorithm>
#include <cmath>

#include "quicksand/spatial_order.hpp"

namespace qs {

std::vector<double> radii_from_distribution(const std::vector<double>& diameters,
                                            const std::vector<std::int64_t>& counts, std::uint64_t seed) {
  std::vector<double> r;
  for (std::size_t k = 0; k < diameters.size(); ++k)
    for (std::int64_t c = 0; c < counts[k]; ++c) r.push_back(0.5 * diameters[k]);
  std::mt19937_64 rng(seed ^ 0x5eedf00dULL);
  for (std::size_t i = r.size(); i > 1; --i) {  // Fisher-Yates with our own draw
    const std::size_t j = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(i));
    std::swap(r[i - 1], r[std::min(j, i - 1)]);
  }
  return r;
}

System make_gas(const std::vector<double>& radii, double gas_porosity, const EngineSettings& engine,
                std::uint64_t seed, Stepper& stepper) {
  System s;
  s.material = engine.material;
  s.contact = engine.contact;
  s.particles.resize_with_radii(radii, s.material);
  const double side = std::cbrt(s.particles.solid_volume() / (1.0 - gas_porosity));
  s.cell = Cell(Mat3::Identity() * side);
  // Random sequential addition, largest first, checked against a cell list.
  std::vector<std::size_t> order(radii.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
  const double rmax = s.particles.max_radius();
  const int nb = std::max(1, static_cast<int>(side / (2.0 * rmax)));
  std::vector<std::vector<std::size_t>> bins(static_cast<std::size_t>(nb) * nb * nb);
  auto bin_coord = [&](double f) { return std::min(nb - 1, static_cast<int>(f * nb)); };
  std::mt19937_64 rng(seed);
  const std::int64_t max_attempts = 2000 * static_cast<std::int64_t>(radii.size()) + 100000;
  std::int64_t attempts = 0;
  for (std::size_t i : order) {
    bool placed = false;
    while (!placed) {
      if (++attempts > max_attempts)
        throw Error("prepare: cannot place the particles without overlap at gas porosity " +
                    std::to_string(gas_porosity) + " (raise prepare.initial_porosity)");
      const Vec3 f(uniform01(rng), uniform01(rng), uniform01(rng));
      const int bx = bin_coord(f[0]), by = bin_coord(f[1]), bz = bin_coord(f[2]);
      bool overlap = false;
      for (int dx = -1; dx <= 1 && !overlap; ++dx)
        for (int dy = -1; dy <= 1 && !overlap; ++dy)
          for (int dz = -1; dz <= 1 && !overlap; ++dz) {
            const auto& bin = bins[((static_cast<std::size_t>((bx + dx + nb) % nb) * nb) + (by + dy + nb) % nb) * nb +
                                   (bz + dz + nb) % nb];
            for (std::size_t j : bin) {
              Vec3 ds = s.particles.s[j] - f;
              for (int a = 0; a < 3; ++a) ds[a] -= std::nearbyint(ds[a]);
              const double reach = radii[i] + radii[j];
              if ((side * ds).squaredNorm() < reach * reach) {
                overlap = true;
                break;
              }
            }
          }
      if (overlap) continue;
      s.particles.s[i] = f;
      bins[(static_cast<std::size_t>(bx) * nb + by) * nb + bz].push_back(i);
      placed = true;
    }
  }
  // Number the particles in space-filling-curve order (no contacts exist yet,
  // so nothing else refers to the indices). Compaction and constant-volume
  // shear move particles little in fractional coordinates, so the order stays
  // spatially coherent through the sample's life.
  const std::vector<std::size_t> order_in_space = morton_order(s.particles.s);
  std::vector<double> sorted_radii(radii.size());
  std::vector<Vec3> sorted_s(radii.size());
  for (std::size_t k = 0; k < order_in_space.size(); ++k) {
    sorted_radii[k] = radii[order_in_space[k]];
    sorted_s[k] = s.particles.s[order_in_space[k]];
  }
  s.particles.resize_with_radii(sorted_radii, s.material);
  s.particles.s = std::move(sorted_s);
  s.timestep = engine.timestep;
  s.dt = engine.timestep.resolve(s.material, s.particles.min_radius());
  s.neighbors.skin = engine.neighbor.skin(s.particles);
  stepper.initialize(s);
  if (s.timestep.adaptive()) s.adapt_time_step();
  return s;
}

}  // namespace qs

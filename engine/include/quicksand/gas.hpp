// The starting point of every sample: the size distribution's radii in a
// seeded order, placed without overlap in a cubic periodic cell (a gas).
#pragma once
#include <cstdint>
#include <random>
#include <vector>

#include "quicksand/config/run_config.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

// A deterministic uniform [0,1) draw: the same bits on every platform
// (std::uniform_real_distribution is implementation-defined).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Radii of the size distribution in a seeded random order.
std::vector<double> radii_from_distribution(const std::vector<double>& diameters,
                                            const std::vector<std::int64_t>& counts, std::uint64_t seed);
// Non-overlapping random placement in a cubic periodic cell of the given
// porosity, the particles numbered along a space-filling curve, its initial
// forces evaluated by `stepper` (the one that will step it).
System make_gas(const std::vector<double>& radii, double porosity, const EngineSettings& engine,
                std::uint64_t seed, Stepper& stepper);

}  // namespace qs

// Sample files: the complete state of a packing (cell, particles, contact
// history, neighbour list), enough to continue a simulation exactly. The same
// layout is the /final group of every run file, so runs chain. Layout in
// docs/file_formats.md; the minimum a hand-made sample needs is /cell/h,
// /particles/position and /particles/radius.
#pragma once
#include <cstdint>
#include <string>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

struct EngineSettings;

// Writes groups cell/, particles/, contacts/ and the sample attributes.
void write_state(hid_t group, const System& s, const std::string& config_text);
// Fills s (material and law must already be set). Returns true when the saved
// neighbour list and pair forces were restored, so no force evaluation is
// needed before the first step (exact continuation).
bool read_state(hid_t group, System& s);

// Loads a sample file or, for a run file, its /final group, into a ready
// system with the engine settings of a config (its initial forces evaluated
// by `stepper`, the one that will step it). The file's checksum
// (io/checksum.hpp) is verified first unless the caller already did; a file
// without one (older engines, hand-made samples) loads unverified.
System load_sample(const std::string& path, const EngineSettings& engine, Stepper& stepper,
                   bool verify_checksum = true);

// A fingerprint of a packing (cell, radii, positions, velocities, spins):
// which sample a checkpoint's run started from.
std::uint64_t state_digest(const System& s);

}  // namespace qs

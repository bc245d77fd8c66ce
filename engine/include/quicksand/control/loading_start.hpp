// What a loading is constructed from: the run's state now (at a fresh run's
// start, the sample; at a resume, the checkpoint, after which the loading's
// own saved state is restored) and the run's first cell, from which strains
// are measured.
#pragma once
#include <cstdint>

#include "quicksand/types.hpp"

namespace qs {

class System;

struct LoadingStart {
  const System& state;
  Mat3 h_start;
  std::uint64_t start_step = 0;
};

}  // namespace qs

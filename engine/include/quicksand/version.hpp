// The engine's version and the build's description.
#pragma once
#include <string>

namespace qs {

// The release (the repository's VERSION file, through CMake): every output's
// engine_version attribute, which programs compare.
inline const char* engine_version() { return QUICKSAND_VERSION_STRING; }

// What `dem --version` prints and every output's engine_build attribute holds:
// "quicksand 1.0.0 (COMMIT, BUILD_TYPE, SIMD)", COMMIT as `git describe --tags
// --always --dirty` printed at build time ("unknown" outside git), SIMD what
// the SIMD kernels were compiled for (simd_level() in simd_target.hpp).
const std::string& engine_build();

}  // namespace qs

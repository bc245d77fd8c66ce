#include "quicksand/version.hpp"

#include "quicksand/build_info.hpp"  // generated at build time: QUICKSAND_GIT_DESCRIBE
#include "quicksand/simd_target.hpp"

namespace qs {

const std::string& engine_build() {
  static const std::string text = [] {
    const std::string type = QUICKSAND_BUILD_TYPE;
    return std::string("quicksand ") + engine_version() + " (" + QUICKSAND_GIT_DESCRIBE + ", " +
           (type.empty() ? "no build type" : type) + ", " + simd_level() + ")";
  }();
  return text;
}

}  // namespace qs

// The incremental elastic tangential spring capped by Coulomb's limit,
// dT = k_t d(delta_t), |T| <= mu N: the update of the no-slip Mindlin law
// (k_t = 8 G* a) and of Cundall & Strack's linear spring (k_t constant).
// The spring has been rotated into the current contact plane by the
// pipeline before the update.
#pragma once
#include <cmath>

#include "quicksand/contact/history_block.hpp"
#include "quicksand/simd_target.hpp"

namespace qs {

QUICKSAND_SIMD_BEGIN
// The first n contacts of the block (stiffness = k_t; normal_force = the
// elastic N). Vector arithmetic in Eigen's order (norm: sqrt((x0 x0 + x1 x1)
// + x2 x2)), the bits of the single-contact expression.
inline void coulomb_spring_update(HistoryBlock& b, std::size_t n, double friction) {
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const double kt = b.stiffness[q];
    double tx = b.tx[q] + kt * b.dx[q], ty = b.ty[q] + kt * b.dy[q], tz = b.tz[q] + kt * b.dz[q];
    const double limit = friction * b.normal_force[q];
    const double t = std::sqrt((tx * tx + ty * ty) + tz * tz);
    const bool sliding = t >= limit;
    const double scale = t > 0.0 ? limit / t : 0.0;
    b.tx[q] = sliding ? tx * scale : tx;
    b.ty[q] = sliding ? ty * scale : ty;
    b.tz[q] = sliding ? tz * scale : tz;
    b.sliding[q] = sliding ? 1.0 : 0.0;
    b.n_prev[q] = b.normal_force[q];
  }
}
QUICKSAND_SIMD_END

}  // namespace qs

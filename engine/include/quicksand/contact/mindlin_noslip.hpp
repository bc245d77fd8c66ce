// Incremental Mindlin "no-slip" tangential law (Mindlin 1949; as in YADE's
// HertzMindlin and LIGGGHTS' tangential_history): dT = k_t d(delta_t),
// k_t = 8 G* a, capped by Coulomb |T| <= mu N. The spring is rotated into
// the current contact plane by the caller before the update.
#pragma once
#include <cmath>

#include "quicksand/contact/history_block.hpp"
#include "quicksand/simd_target.hpp"

namespace qs {

QUICKSAND_SIMD_BEGIN
struct MindlinNoSlip {
  static constexpr const char* name = "mindlin_noslip";
  static constexpr bool has_branch_state = false;  // the law neither reads nor changes the branch memory (ContactState::axis, T*, T**, mode)
  // The first n contacts of the block (stiffness = 8 G* a; normal_force =
  // elastic Hertz N). Vector arithmetic in Eigen's order (norm: sqrt((x0 x0 +
  // x1 x1) + x2 x2)), the bits of the single-contact expression.
  static void update(HistoryBlock& b, std::size_t n, double friction) {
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
  static void update(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                     double friction) {
    update_one<MindlinNoSlip>(c, dtan, normal_force, shear_stiffness, friction);
  }
};

QUICKSAND_SIMD_END
}  // namespace qs

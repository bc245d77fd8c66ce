// Tangential law "mindlin_deresiewicz": Thornton's incremental
// Mindlin-Deresiewicz law with loading, unloading and reloading branches (as
// in TRUBAL, the code of Gong 2015); the interface of a tangential law is in
// mindlin_noslip.hpp.
//
// Sources: R.D. Mindlin & H. Deresiewicz, J. Appl. Mech. 20 (1953) 327-344;
// C. Thornton & K.K. Yin, Powder Technol. 65 (1991) 153-166, eqs. (9)-(14);
// C. Thornton, S.J. Cummins & P.W. Cleary, Powder Technol. 210 (2011) 189-197
// and 233 (2013) 30-46. Per step with normal-force change dN:
//   dT = 8 G* a theta_k d(delta_t) + (-1)^k mu dN (1 - theta_k)
//   loading   (k=0): theta^3 = 1 - (T + mu dN) / (mu N)
//   unloading (k=1): theta^3 = 1 - (T* - T + 2 mu dN) / (2 mu N)
//   reloading (k=2): theta^3 = 1 - (T - T** + 2 mu dN) / (2 mu N)
// theta = 1 when the tangential increment is smaller than mu |dN|; |T| <= mu N.
//
// The no-slip rule for either sign of dN (Mindlin & Deresiewicz's criterion:
// an increment inside the friction cone of the normal change, |dT| < mu |dN|,
// makes no new slip). Applied to dN > 0 only, as literally printed, the
// (-1)^k mu dN (1 - theta) term stays active whenever N falls: at light load
// 1 - theta ~ (T* - T)/(6 mu N) (unloading; T/(3 mu N) loading), so the term
// is ~ |dN| (T* - T)/(6N), independent of mu. It does not vanish as
// |T|/(mu N) -> 0; it is switched off only by the 2 mu dN inside theta, i.e.
// only once T/(mu N) falls below the per-step |dN|/N, which depends on the
// time step. Near-normal impact, mu = 0.3, psi1 = 0.014 (test SmallAngleLimit):
// theta = 0.999 throughout, yet in the unloading branch during restitution
// mu |dN| is ~50x the elastic increment 8 G* a d(delta_t), the term summed to
// 3.3e-6 N against a peak T of 3.0e-5 N, and psi2/psi1 came out as 0.94,
// 0.83, 0.76, 0.73 at dt = 0.04, 0.02, 0.01, 0.005 T_R (no-slip law: 0.94
// at every dt). With the rule on |dN| a tangential rate inside the cone is
// elastic (the incremental no-slip law, dt-independent, the mu -> infinity
// limit). Cost: a heavily loaded contact whose N falls with little tangential
// motion no longer releases T by mu dN (1 - theta) as the annulus slips; T is
// held until it meets mu N, then follows mu N down through the Coulomb cap
// (from T = 0.9 mu N it slides at N = 0.9 N0 instead of 0.7 N0).
//
// Turning points under normal-force changes: Thornton & Yin's shift of T*, T**
// by +-mu dN misbehaves on lightly loaded contacts (after a reversal it let T
// grow several-fold through a normal load cycle with no tangential motion, a
// test shows it); here the turning points are instead kept within the current
// Coulomb limit, |T*|, |T**| <= mu N.
//
// 3D: the one-dimensional law acts along a branch axis in the contact plane
// (the direction of T while loading, frozen at a reversal). The displacement
// component along the axis drives the branch logic; the component normal to
// it is loaded with the same current stiffness 8 G* a theta.
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "quicksand/contact/history_block.hpp"
#include "quicksand/contact/law.hpp"
#include "quicksand/material.hpp"
#include "quicksand/simd_target.hpp"

namespace qs {

// Cube root of x in [1e-30, 1) by Newton's method from a bit-level first
// guess (exponent / 3, with the bias): libm's cbrt was a tenth of the step
// time. Four iterations take the guess (within ~5%) to the correctly rounded
// neighbourhood (relative error < 1e-15). The 64-bit division by 3 is done in
// 32-bit halves (bits = H 2^32 + L; (2^32 - 1) / 3 = 1431655765): the same
// integer, but SIMD units have no 64-bit division or high multiply.
inline double cube_root_newton(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::uint64_t hi = bits >> 32, lo = bits & 0xFFFFFFFFULL;
  const std::uint64_t q_hi = (hi * 0xAAAAAAABULL) >> 33, r_hi = hi - 3 * q_hi;
  const std::uint64_t q_lo = (lo * 0xAAAAAAABULL) >> 33, r_lo = lo - 3 * q_lo;
  const std::uint64_t third = (q_hi << 32) + r_hi * 1431655765ULL + q_lo + (r_hi + r_lo >= 3 ? 1 : 0);
  bits = third + 0x2A9F7893782DA1CEULL;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 4; ++k) y -= (y * y * y - x) / (3.0 * y * y);
  return y;
}

// Cube root of x in (0, 1].
inline double cube_root_unit(double x) {
  if (x < 1e-30) return std::cbrt(x);  // outside the bit guess's range (denormals)
  return cube_root_newton(x);
}

class JsonReader;

struct MindlinDeresiewicz {
  static constexpr const char* name = "mindlin_deresiewicz";
  static constexpr const char* description =
      "Mindlin-Deresiewicz (1953) after Thornton & Yin (1991): loading, unloading and reloading branches";
  using Settings = NoSettings;
  static Settings read(JsonReader&) { return {}; }
  struct Params {
    double g_eff = 0.0;  // G*
  };
  static Params params(const Material& m, const Settings&) { return {m.effective_shear_modulus()}; }
  // The branch memory: the axis of the branches and the forces at the last
  // reversals (signed along it), and the branch.
  static constexpr std::array<HistoryField, 4> history{{
      {"axis", HistoryField::Kind::vector, offsetof(ContactState, axis), "1"},
      {"t_star", HistoryField::Kind::scalar, offsetof(ContactState, t_star), "N"},
      {"t_2star", HistoryField::Kind::scalar, offsetof(ContactState, t_2star), "N"},
      {"mode", HistoryField::Kind::small_int, offsetof(ContactState, mode), "1"},
  }};
  static constexpr double kLoading = 0, kUnloading = 1, kReloading = 2;  // HistoryBlock::mode

  static double stiffness(const Params& p, double a) { return 8.0 * p.g_eff * a; }

  // The first n contacts of the block, as SIMD loops: every branch of the
  // law is a select, and the vector arithmetic is written out in Eigen's
  // order (dot: (x0 y0 + x1 y1) + x2 y2), so each contact gets the bits of
  // the single-contact formulation.
  static void update(HistoryBlock& b, std::size_t n, double friction);
  static void update(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                     double friction) {
    update_one<MindlinDeresiewicz>(c, dtan, normal_force, shear_stiffness, friction);
  }
};

QUICKSAND_SIMD_BEGIN
namespace md_detail {
inline bool is_zero(double v) { return std::abs(v) <= 1e-12; }  // Eigen's isZero, per component
}  // namespace md_detail

// Three loops: the branch logic up to theta^3, the cube roots, the rest. One
// loop would make each group of lanes one long chain of dependent divisions
// and square roots (more than the CPU can overlap with the next group); the
// cube roots' Newton steps alone, lane after lane, do overlap.
// (Long: one SIMD kernel, its loops sharing the per-lane arrays below.)
inline void MindlinDeresiewicz::update(HistoryBlock& b, std::size_t n, double friction) {
  using md_detail::is_zero;
  // What the first loop passes on: the force and displacement along the axis
  // and in the plane normal to it, the branch (0 loading, 1 unloading, 2
  // reloading, after the reversal test), theta when it is fixed (1: no new
  // slip, 0: full slip; -1: the cube root), and contacts that have not moved.
  double t_axis_[kPairBlock], tpx_[kPairBlock], tpy_[kPairBlock], tpz_[kPairBlock];
  double d_axis_[kPairBlock], dpx_[kPairBlock], dpy_[kPairBlock], dpz_[kPairBlock];
  double mu_dn_[kPairBlock], branch_[kPairBlock], theta_fixed_[kPairBlock], root_[kPairBlock], unmoved_[kPairBlock];
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const double normal_force = b.normal_force[q], kt = b.stiffness[q];
    const double dN = normal_force - b.n_prev[q];
    b.n_prev[q] = normal_force;
    const double mu_n = friction * normal_force;
    const double mu_dn = friction * dN;
    const double t_star_kept = std::clamp(b.t_star[q], -mu_n, mu_n);
    const double t_2star_kept = std::clamp(b.t_2star[q], -mu_n, mu_n);

    // The first tangential motion sets the branch axis; before any, nothing
    // but the two clamps above changes.
    const double dx = b.dx[q], dy = b.dy[q], dz = b.dz[q];
    const double ex0 = b.ex[q], ey0 = b.ey[q], ez0 = b.ez[q];
    const bool no_axis = is_zero(ex0) & is_zero(ey0) & is_zero(ez0);  // & and |, not && and ||: no branches
    const double d = std::sqrt((dx * dx + dy * dy) + dz * dz);
    const bool unmoved = no_axis & (d == 0.0);
    const double ex = no_axis ? dx / d : ex0, ey = no_axis ? dy / d : ey0, ez = no_axis ? dz / d : ez0;

    const double tx = b.tx[q], ty = b.ty[q], tz = b.tz[q];
    const double t_axis = (tx * ex + ty * ey) + tz * ez;
    const double d_axis = (dx * ex + dy * ey) + dz * ez;

    // A reversal of the tangential motion starts a new branch. (The branch is
    // carried as two masks, not a mode value compared again: the compiler
    // then has no boolean selects to make, which its vectoriser cannot take.)
    const double mode_old = b.mode[q];
    const bool was_unloading = mode_old == kUnloading, was_reloading = mode_old == kReloading;
    const bool unload = (d_axis < 0.0) & !was_unloading;
    const bool reload = (d_axis > 0.0) & was_unloading;
    const bool unloading = unload | (was_unloading & !reload);
    const bool reloading = reload | (was_reloading & !unload);
    const double t_star = unload ? t_axis : t_star_kept;
    const double t_2star = reload ? t_axis : t_2star_kept;

    // Tangential change inside the friction cone of the normal change (either
    // sign, see the header): no new slip, the full-contact stiffness.
    // Otherwise theta^3 = 1 - num / den of the branch; in (0, 1) it is
    // 1 - (a double below 1) >= 2^-53, inside cube_root_newton's range (other
    // lanes get a harmless 0.5 and are not used).
    const bool in_cone = std::abs(kt * d_axis) < std::abs(mu_dn);
    const double num = unloading   ? t_star - t_axis + 2.0 * mu_dn
                       : reloading ? t_axis - t_2star + 2.0 * mu_dn
                                   : t_axis + mu_dn;
    const double den = unloading | reloading ? 2.0 * mu_n : mu_n;
    // theta^3 = 0 for an unloaded contact (mu N = 0).
    const bool loaded = mu_n > 0.0;
    const double theta3 = 1.0 - num / den;
    const bool stuck = loaded & (theta3 >= 1.0), slipping = !loaded | (theta3 <= 0.0);

    b.t_star[q] = unmoved ? t_star_kept : t_star;
    b.t_2star[q] = unmoved ? t_2star_kept : t_2star;
    b.ex[q] = unmoved ? ex0 : ex;
    b.ey[q] = unmoved ? ey0 : ey;
    b.ez[q] = unmoved ? ez0 : ez;
    t_axis_[q] = t_axis;
    tpx_[q] = tx - t_axis * ex;
    tpy_[q] = ty - t_axis * ey;
    tpz_[q] = tz - t_axis * ez;
    d_axis_[q] = d_axis;
    dpx_[q] = dx - d_axis * ex;
    dpy_[q] = dy - d_axis * ey;
    dpz_[q] = dz - d_axis * ez;
    mu_dn_[q] = mu_dn;
    branch_[q] = unloading ? kUnloading : (reloading ? kReloading : kLoading);
    theta_fixed_[q] = in_cone | stuck ? 1.0 : (slipping ? 0.0 : -1.0);
    root_[q] = stuck | slipping ? 0.5 : theta3;
    unmoved_[q] = unmoved ? 1.0 : 0.0;
  }
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) root_[q] = cube_root_newton(root_[q]);
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const double mu_n = friction * b.normal_force[q], mu_dn = mu_dn_[q];
    const double ex = b.ex[q], ey = b.ey[q], ez = b.ez[q];
    const double t_axis = t_axis_[q], d_axis = d_axis_[q];
    const bool unloading = branch_[q] == kUnloading, reloading = branch_[q] == kReloading;
    const double theta = theta_fixed_[q] < 0.0 ? root_[q] : theta_fixed_[q];

    const double sign = unloading ? -1.0 : 1.0;
    const double k = b.stiffness[q] * theta;
    const double t_axis_new = t_axis + k * d_axis + sign * mu_dn * (1.0 - theta);
    double fx = t_axis_new * ex + tpx_[q] + k * dpx_[q];
    double fy = t_axis_new * ey + tpy_[q] + k * dpy_[q];
    double fz = t_axis_new * ez + tpz_[q] + k * dpz_[q];

    // Branches rejoin the virgin curve: reloading past T*, or unloading
    // through -T* (then loading continues in the opposite direction).
    const double t_star = b.t_star[q];
    const bool past_t_star = reloading & (t_axis_new >= t_star);
    const bool through = unloading & (t_axis_new <= -t_star);
    double ax = through ? -ex : ex, ay = through ? -ey : ey, az = through ? -ez : ez;

    const double t = std::sqrt((fx * fx + fy * fy) + fz * fz);
    const bool sliding = t >= mu_n;
    const double scale = t > 0.0 ? mu_n / t : 0.0;
    fx = sliding ? fx * scale : fx;
    fy = sliding ? fy * scale : fy;
    fz = sliding ? fz * scale : fz;
    // Full sliding erases the branch memory.
    const bool loading = !(unloading | reloading) | past_t_star | through | sliding;
    const double mode = loading ? kLoading : (unloading ? kUnloading : kReloading);
    // (A force capped to zero, at N = 0, keeps the axis it had: 0/0 would
    // make it NaN for the rest of the contact.)
    const double t_final = std::sqrt((fx * fx + fy * fy) + fz * fz);
    const bool along_force = loading & (t_final > 0.0);
    ax = along_force ? fx / t_final : ax;
    ay = along_force ? fy / t_final : ay;
    az = along_force ? fz / t_final : az;

    const bool unmoved = unmoved_[q] != 0.0;
    b.tx[q] = unmoved ? b.tx[q] : fx;
    b.ty[q] = unmoved ? b.ty[q] : fy;
    b.tz[q] = unmoved ? b.tz[q] : fz;
    b.ex[q] = unmoved ? ex : ax;
    b.ey[q] = unmoved ? ey : ay;
    b.ez[q] = unmoved ? ez : az;
    b.mode[q] = unmoved ? b.mode[q] : mode;
    b.sliding[q] = unmoved ? b.sliding[q] : (sliding ? 1.0 : 0.0);
  }
}

QUICKSAND_SIMD_END
}  // namespace qs

// Shared helpers of the C++ physics tests: hand-built systems (two spheres in
// a big periodic cell, small dense packings), independent closed-form theory,
// and brute-force reference computations. Nothing here calls engine code to
// produce an expected value: expectations come from theory or brute force.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "quicksand/control/control.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {
// Readable test names in ctest for parameters holding a law.
inline void PrintTo(const ContactModel& law, std::ostream* os) { *os << law.describe(); }
}  // namespace qs

namespace qs::test {

// The paper's contact model with the named tangential law.
inline ContactModel with_law(const std::string& tangential) { return ContactModel::with_tangential(tangential); }

// ---------------------------------------------------------------- materials

// Glass-like spheres of the paper (E = 70 GPa, nu = 0.3, rho = 2650), with a
// density scaling, friction and damping of the test's choice.
inline Material glass(double friction = 0.0, double damping = 0.0, double density_scaling = 1.0) {
  Material m;
  m.youngs_modulus = 7.0e10;
  m.poisson_ratio = 0.3;
  m.density = 2650.0;
  m.density_scaling = density_scaling;
  m.friction = friction;
  m.damping_ratio = damping;
  return m;
}

// Effective constants written out from their definitions (not via Material's
// helpers, so a slip there is caught).
inline double e_star(const Material& m) {
  // 1/E* = 2 (1 - nu^2)/E for two spheres of one material.
  return m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
}
inline double g_star(const Material& m) {
  // G = E / (2 (1 + nu)); 1/G* = 2 (2 - nu)/G.
  const double G = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return G / (2.0 * (2.0 - m.poisson_ratio));
}
inline double sphere_mass(const Material& m, double r) {
  return m.density * m.density_scaling * 4.0 / 3.0 * M_PI * r * r * r;
}
inline double rayleigh(const Material& m, double r_min) {
  const double G = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r_min * std::sqrt(m.density * m.density_scaling / G) / (0.1631 * m.poisson_ratio + 0.8766);
}
inline double hertz_force(const Material& m, double r_eff, double overlap) {
  return overlap > 0.0 ? 4.0 / 3.0 * e_star(m) * std::sqrt(r_eff) * std::pow(overlap, 1.5) : 0.0;
}

// ---------------------------------------------------------------- systems

// Free-floating spheres at Cartesian positions in a periodic cell h (no
// contact across the images unless the positions make one).
inline System make_system(const Material& mat, ContactModel law, const std::vector<double>& radii,
                          const std::vector<Vec3>& x, const Mat3& h, double dt, double skin) {
  System s;
  s.material = mat;
  s.contact = law;
  s.particles.resize_with_radii(radii, mat);
  s.cell = Cell(h);
  for (std::size_t i = 0; i < x.size(); ++i) s.particles.s[i] = s.cell.to_fractional(x[i]);
  s.dt = dt;
  s.neighbors.skin = skin;
  return s;
}

// Two spheres along x about the centre of a cubic cell of side `box`, with a
// gap (negative: overlap) between their surfaces.
inline System two_spheres(const Material& mat, ContactModel law, double r1, double r2, double gap,
                          double box, double dt) {
  const Vec3 c(0.5 * box, 0.5 * box, 0.5 * box);
  const double half = 0.5 * (r1 + r2 + gap);
  return make_system(mat, law, {r1, r2}, {c - Vec3(half, 0, 0), c + Vec3(half, 0, 0)},
                     box * Mat3::Identity(), dt, 0.1 * (r1 + r2));
}

// Index of pair (i, j) in the neighbour list, -1 when absent.
inline long find_pair(const System& s, std::uint32_t i, std::uint32_t j) {
  if (i > j) std::swap(i, j);
  for (std::size_t c = 0; c < s.neighbors.size(); ++c)
    if (s.neighbors.first[c] == i && s.neighbors.second[c] == j) return static_cast<long>(c);
  return -1;
}

// Minimum-image branch vector from i to j by brute force over the 27 images
// (valid for any cell shape as long as the cell is large enough).
inline Vec3 branch(const System& s, std::size_t i, std::size_t j, Vec3i* shift = nullptr) {
  Vec3 best = Vec3::Constant(1e300);
  const Vec3 ds = s.particles.s[j] - s.particles.s[i];
  Vec3 base;
  for (int a = 0; a < 3; ++a) base[a] = -std::floor(ds[a] + 0.5);
  for (int kx = -1; kx <= 1; ++kx)
    for (int ky = -1; ky <= 1; ++ky)
      for (int kz = -1; kz <= 1; ++kz) {
        const Vec3 k = base + Vec3(kx, ky, kz);
        const Vec3 d = s.cell.h() * (ds + k);
        if (d.squaredNorm() < best.squaredNorm()) {
          best = d;
          if (shift) *shift = k.cast<int>();
        }
      }
  return best;
}

// A control that imposes a constant, arbitrary velocity gradient L through
// Cell::deform (h <- exp(L dt) h).
class ConstantGradient final : public Control {
 public:
  explicit ConstantGradient(const Mat3& L) : L_(L) {}
  void apply(System& s) override {
    s.cell.set_velocity_gradient(L_);
    s.cell.deform(s.dt);
  }
  std::string describe() const override { return "test gradient"; }

 private:
  Mat3 L_;
};

// A small dense packing: an FCC lattice of nc^3 unit cells (4 nc^3 spheres),
// radii r (1 +- dr) at random, lattice sites perturbed by +- jitter r, the
// nearest-neighbour spacing 2 r (1 - squeeze) so most neighbours overlap.
// Random fluctuation velocities of rms `v_rms` with zero total momentum and
// random spins of rms `w_rms`.
struct PackingSpec {
  int nc = 2;
  double r = 1.0e-4;
  double dr = 0.01;
  double jitter = 0.003;
  double squeeze = 0.002;
  double v_rms = 0.0;
  double w_rms = 0.0;
  std::uint64_t seed = 7;
};

inline System dense_packing(const Material& mat, ContactModel law, const PackingSpec& ps,
                            double rayleigh_fraction) {
  std::mt19937_64 rng(ps.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double spacing = 2.0 * ps.r * (1.0 - ps.squeeze);
  const double a = spacing * std::sqrt(2.0);  // cubic lattice constant
  const double side = a * ps.nc;
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  std::vector<Vec3> x;
  std::vector<double> radii;
  for (int i = 0; i < ps.nc; ++i)
    for (int j = 0; j < ps.nc; ++j)
      for (int k = 0; k < ps.nc; ++k)
        for (const Vec3& b : basis) {
          Vec3 p = a * (Vec3(i, j, k) + b) + Vec3::Constant(0.25 * a);
          for (int c = 0; c < 3; ++c) p[c] += ps.jitter * ps.r * uni(rng);
          x.push_back(p);
          radii.push_back(ps.r * (1.0 + ps.dr * uni(rng)));
        }
  const double r_min = *std::min_element(radii.begin(), radii.end());
  System s = make_system(mat, law, radii, x, side * Mat3::Identity(), rayleigh_fraction * rayleigh(mat, r_min),
                         0.1 * 2.0 * ps.r);
  Vec3 mom = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    s.particles.u[i] = ps.v_rms / std::sqrt(3.0) * Vec3(gauss(rng), gauss(rng), gauss(rng));
    s.particles.omega[i] = ps.w_rms / std::sqrt(3.0) * Vec3(gauss(rng), gauss(rng), gauss(rng));
    mom += s.particles.mass[i] * s.particles.u[i];
    mass += s.particles.mass[i];
  }
  for (auto& u : s.particles.u) u -= mom / mass;
  return s;
}

// The shearing tests' packing: glass spheres (friction 0.5, damping 0.05,
// density scaled 5e12) in nc^3 FCC cells, moving (fluctuation velocities of
// rms 3e-5 m/s, spins of rms 3e-5 / r rad/s), dt a fifth of Rayleigh's; not
// initialized, so that a test can set up the team first.
inline System moving_glass_packing(int nc, ContactModel law = with_law("mindlin_deresiewicz")) {
  PackingSpec ps;
  ps.nc = nc;
  ps.v_rms = 3e-5;
  ps.w_rms = 3e-5 / ps.r;
  return dense_packing(glass(0.5, 0.05, 5e12), law, ps, 0.2);
}

// ---------------------------------------------------------------- files

// A fresh, empty temporary directory, removed with the object.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("quicksand_test_" + tag + "_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace qs::test

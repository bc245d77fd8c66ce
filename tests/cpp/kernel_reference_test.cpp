// The fast kernel against the reference pipeline (the physics' definition,
// contact/reference_pipeline.hpp), for every combination of registered
// laws, on random contact sequences: two copies of a small periodic packing
// (contacts across the cell's faces, so image shifts matter; a sheared,
// compressed cell) are moved the same way step after step (loading and
// unloading, tangential sliding, spins, separations), and after every step
// the fast kernel's forces, torques, per-pair results and histories must
// equal the reference's. Stated tolerance: none, the same bits (the
// kernel's stages are written in the reference's operation order); a build
// that lets the compiler fuse multiply-adds (QUICKSAND_NATIVE) may differ
// in the last bits, 1e-12 of the largest force.
#include <gtest/gtest.h>
#include <omp.h>

#include <random>
#include <string>

#include "quicksand/contact/reference_pipeline.hpp"
#include "quicksand/io/json_reader.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

#if defined(QUICKSAND_NATIVE_BUILD)
constexpr double kRelative = 1e-12;
#else
constexpr double kRelative = 0.0;
#endif

struct Combination {
  std::string normal, tangential;
};

std::vector<Combination> all_combinations() {
  std::vector<Combination> out;
  for (const char* n : ContactModel::normal_names())
    for (const char* t : ContactModel::tangential_names()) out.push_back({n, t});
  return out;
}

// The model of a combination, with the linear laws' stiffnesses near a
// Hertz contact's at the packing's overlaps.
ContactModel model_of(const Combination& c) {
  nlohmann::json j = {{"normal", c.normal}, {"tangential", c.tangential}};
  if (c.normal == "linear") j["linear"] = {{"stiffness", 2.0e4}};
  if (c.tangential == "cundall_strack") j["cundall_strack"] = {{"stiffness", 1.5e4}};
  JsonReader r(j, "contact");
  ContactModel m = ContactModel::read(r);
  r.finish();
  return m;
}

double scale_of(const System& s) {
  double f = 0.0;
  for (const Vec3& x : s.pair_results().force) f = std::max(f, x.norm());
  return f;
}

void expect_same(double a, double b, double scale, const std::string& what) {
  if (kRelative == 0.0)
    ASSERT_EQ(a, b) << what;
  else
    ASSERT_NEAR(a, b, kRelative * scale) << what;
}
void expect_same(const Vec3& a, const Vec3& b, double scale, const std::string& what) {
  for (int k = 0; k < 3; ++k) expect_same(a[k], b[k], scale, what + "[" + std::to_string(k) + "]");
}

void compare(const System& fast, const System& ref, const std::string& at) {
  const double scale = scale_of(ref);
  const PairResults &a = fast.pair_results(), &b = ref.pair_results();
  ASSERT_EQ(fast.neighbors.size(), ref.neighbors.size()) << at;
  for (std::size_t c = 0; c < ref.neighbors.size(); ++c) {
    const std::string pair = at + ", pair " + std::to_string(c);
    ASSERT_EQ(fast.neighbors.touching[c], ref.neighbors.touching[c]) << pair;
    expect_same(a.force[c], b.force[c], scale, pair + " force");
    expect_same(a.moment[c], b.moment[c], scale, pair + " moment");
    expect_same(a.overlap[c], b.overlap[c], 1.0, pair + " overlap");
    const ContactState &x = fast.neighbors.state[c], &y = ref.neighbors.state[c];
    expect_same(x.tangential_force, y.tangential_force, scale, pair + " tangential_force");
    expect_same(x.axis, y.axis, 1.0, pair + " axis");
    expect_same(x.t_star, y.t_star, scale, pair + " t_star");
    expect_same(x.t_2star, y.t_2star, scale, pair + " t_2star");
    expect_same(x.normal_force_prev, y.normal_force_prev, scale, pair + " normal_force_prev");
    ASSERT_EQ(x.mode, y.mode) << pair;
    ASSERT_EQ(x.sliding, y.sliding) << pair;
  }
  for (std::size_t i = 0; i < ref.particles.size(); ++i) {
    expect_same(fast.particles.force[i], ref.particles.force[i], scale, at + ", particle force " + std::to_string(i));
    expect_same(fast.particles.torque[i], ref.particles.torque[i], scale * 1e-4,
                at + ", particle torque " + std::to_string(i));
  }
}

class KernelAgainstReference : public ::testing::TestWithParam<std::tuple<Combination, int>> {};

TEST_P(KernelAgainstReference, RandomContactSequences) {
  const auto [combination, threads] = GetParam();
  omp_set_num_threads(threads);
  PackingSpec ps;
  ps.nc = 2;  // 32 spheres: most pairs cross a face of the cell
  ps.squeeze = 0.004;
  ps.v_rms = 1e-3;
  ps.w_rms = 1e-3 / ps.r;
  System fast = dense_packing(glass(0.4, 0.1, 5e12), model_of(combination), ps, 0.2);
  Stepper fast_stepper;
  fast_stepper.initialize(fast);
  System ref = fast;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double dt = fast.dt;
  int touching_seen = 0, sliding_seen = 0, opened = 0;
  for (int step = 0; step < 300; ++step) {
    // The same motion for both copies: a sheared and compressed cell (L),
    // random fluctuation velocities and spins; every 40 steps the
    // velocities are large (sliding); every 60 one particle jumps away
    // (its contacts open) and back later.
    Mat3 L;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) L(a, b) = 2e-3 * uni(rng);
    const double v = (step % 40 < 5) ? 2e-2 : 2e-3;
    std::vector<Vec3> u(fast.particles.size()), w(fast.particles.size()), ds(fast.particles.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      u[i] = v * Vec3(uni(rng), uni(rng), uni(rng));
      w[i] = (v / ps.r) * Vec3(uni(rng), uni(rng), uni(rng));
      ds[i] = 2e-5 * Vec3(uni(rng), uni(rng), uni(rng));  // fractional
    }
    const std::size_t jumper = static_cast<std::size_t>(step / 60) % fast.particles.size();
    const double jump = (step % 60 == 0) ? 0.05 : (step % 60 == 30 ? -0.05 : 0.0);
    for (System* s : {&fast, &ref}) {
      s->cell.set_velocity_gradient(L);
      s->cell.deform(dt);
      for (std::size_t i = 0; i < u.size(); ++i) {
        s->particles.u[i] = u[i];
        s->particles.omega[i] = w[i];
        s->particles.s[i] += ds[i];
      }
      s->particles.s[jumper][0] += jump;
      s->neighbors.build(s->particles, s->cell);  // (the same list for both, histories carried over)
    }
    fast_stepper.compute_forces(fast, dt);
    reference_forces(ref, dt);
    compare(fast, ref, combination.normal + " + " + combination.tangential + ", step " + std::to_string(step));
    if (HasFatalFailure()) return;
    for (std::size_t c = 0; c < ref.neighbors.size(); ++c) {
      touching_seen += ref.neighbors.touching[c];
      sliding_seen += ref.neighbors.touching[c] && ref.neighbors.state[c].sliding;
    }
    opened += jump > 0;
  }
  // The sequences did what they are for: many contacts, sliding ones, openings.
  EXPECT_GT(touching_seen, 3000);
  EXPECT_GT(sliding_seen, 100);
  EXPECT_GE(opened, 4);
}

INSTANTIATE_TEST_SUITE_P(Laws, KernelAgainstReference,
                         ::testing::Combine(::testing::ValuesIn(all_combinations()), ::testing::Values(1, 2)),
                         [](const auto& info) {
                           const Combination& c = std::get<0>(info.param);
                           return c.normal + "_" + c.tangential + "_" + std::to_string(std::get<1>(info.param)) +
                                  "threads";
                         });

}  // namespace
}  // namespace qs::test

// The linear spring-dashpot (normal "linear" with the critical-fraction
// dashpot) and Cundall & Strack's tangential spring ("cundall_strack")
// against their closed forms: a head-on impact lasts pi sqrt(m*/k)
// undamped and rebounds with the speed it came; damped, the contact
// oscillator x'' + 2 beta w0 x' + w0^2 x = 0 ends when its force k x + c x'
// reaches zero (the pipeline never lets it pull), and the rebound speed is
// x'(t*) there, t* from tan(w t*) = -2 beta sqrt(1 - beta^2) / (1 - 2 beta^2).
// The tangential spring loads by k_t d until mu N and then slides.
#include <gtest/gtest.h>

#include <cmath>

#include "quicksand/control/control.hpp"
#include "quicksand/control/fixed_cell.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/io/json_reader.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

constexpr double kStiffness = 5.0e3;  // N/m

ContactModel linear_model(double kt = 0.8 * kStiffness) {
  const nlohmann::json j = {{"normal", "linear"}, {"tangential", "cundall_strack"},
                            {"linear", {{"stiffness", kStiffness}}}, {"cundall_strack", {{"stiffness", kt}}}};
  JsonReader r(j, "contact");
  ContactModel m = ContactModel::read(r);
  r.finish();
  return m;
}

struct Impact {
  double duration = 0.0, restitution = 0.0;
};

// Two spheres of radius r approach along x at relative speed v.
Impact head_on(double beta, double r, double v, double steps_per_contact) {
  const Material mat = glass(0.0, beta, 1.0);
  const double m_eff = 0.5 * sphere_mass(mat, r);
  const double t_c = M_PI * std::sqrt(m_eff / kStiffness);
  const double dt = t_c / steps_per_contact;
  System s = two_spheres(mat, linear_model(), r, r, 10.0 * v * dt, 12.0 * r, dt);
  Stepper stepper;
  s.particles.u[0] = Vec3(0.5 * v, 0, 0);
  s.particles.u[1] = Vec3(-0.5 * v, 0, 0);
  stepper.initialize(s);
  FixedCell fixed;
  const auto overlap = [&]() { return 2.0 * r - (s.cell.h() * (s.particles.s[1] - s.particles.s[0])).norm(); };
  double prev = overlap(), t_on = -1.0;
  Impact out;
  for (int step = 0; step < 1'000'000; ++step) {
    stepper.advance(s, fixed);
    const double ov = overlap();
    if (prev <= 0.0 && ov > 0.0) t_on = s.time - dt + dt * (-prev) / (ov - prev);
    if (t_on >= 0.0 && prev > 0.0 && ov <= 0.0) {
      out.duration = (s.time - dt + dt * prev / (prev - ov)) - t_on;
      break;
    }
    prev = ov;
  }
  out.restitution = (s.particles.u[1] - s.particles.u[0]).x() / v;
  return out;
}

TEST(LinearSpringDashpot, UndampedImpactLastsPiSqrtOfMassOverStiffness) {
  const double r = 1.0e-3;
  const double m_eff = 0.5 * sphere_mass(glass(), r);
  const Impact slow = head_on(0.0, r, 0.1, 400.0), fast = head_on(0.0, r, 1.0, 400.0);
  const double t_c = M_PI * std::sqrt(m_eff / kStiffness);
  EXPECT_NEAR(slow.duration / t_c, 1.0, 1e-4);
  EXPECT_NEAR(fast.duration / t_c, 1.0, 1e-4) << "a linear contact's duration is independent of the speed";
  EXPECT_NEAR(slow.restitution, 1.0, 1e-6);
  EXPECT_NEAR(fast.restitution, 1.0, 1e-6);
}

// The damped oscillator's rebound speed over its approach speed, until its
// force k x + c x' is zero (closed form; see the header).
double clipped_restitution(double beta) {
  const double w = std::sqrt(1.0 - beta * beta);  // (w0 = 1)
  const double t_star = (M_PI - std::atan2(2.0 * beta * w, 1.0 - 2.0 * beta * beta)) / w;
  return -std::exp(-beta * t_star) * (w * std::cos(w * t_star) - beta * std::sin(w * t_star)) / w;
}

TEST(LinearSpringDashpot, DampedRestitutionIsTheOscillatorsAtZeroForce) {
  for (double beta : {0.05, 0.2, 0.4}) {
    const double e = clipped_restitution(beta);
    // (Without the clip it would be exp(-pi beta / sqrt(1 - beta^2)), smaller.)
    EXPECT_GT(e, std::exp(-M_PI * beta / std::sqrt(1.0 - beta * beta)));
    for (double v : {0.1, 1.0}) {
      const Impact i = head_on(beta, 1.0e-3, v, 2000.0);
      EXPECT_NEAR(i.restitution / e, 1.0, 2e-3) << "beta " << beta << " v " << v;
    }
  }
}

TEST(CundallStrack, LoadsLinearlyToTheCoulombLimitThenSlides) {
  const double kt = 2.0e3, mu = 0.3, normal = 0.5;  // N/m, -, N
  ContactState c;
  const Vec3 step(1e-6, 0, 0);
  for (int k = 1; k <= 200; ++k) {
    CundallStrack::update(c, step, normal, kt, mu);
    const double expected = std::min(kt * 1e-6 * k, mu * normal);
    EXPECT_NEAR(c.tangential_force.x(), expected, 1e-15) << "step " << k;
    EXPECT_EQ(c.sliding != 0, kt * 1e-6 * k >= mu * normal) << "step " << k;
  }
  // Unloading from the limit is elastic again, with the same stiffness.
  CundallStrack::update(c, -step, normal, kt, mu);
  EXPECT_NEAR(c.tangential_force.x(), mu * normal - kt * 1e-6, 1e-15);
  EXPECT_EQ(c.sliding, 0);
}

TEST(LinearLaws, AreChosenFromTheConfigWithTheirSettings) {
  const RunConfig cfg = read_run_config_text(
      R"({"contact": {"normal": "linear", "tangential": "cundall_strack", "linear": {"stiffness": 1e4},
                      "cundall_strack": {"stiffness": 3e3}},
          "control": {"type": "none"}, "stop": {"steps": 1}})");
  EXPECT_EQ(std::string(cfg.engine.contact.normal_name()), "linear");
  EXPECT_EQ(std::string(cfg.engine.contact.tangential_name()), "cundall_strack");
  EXPECT_EQ(cfg.engine.contact.settings<LinearNormal>().stiffness, 1e4);
  EXPECT_EQ(cfg.engine.contact.settings<CundallStrack>().stiffness, 3e3);
  const auto error = [](const std::string& text) {
    try {
      read_run_config_text(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(R"({"contact": {"normal": "linear"}, "control": {"type": "none"}, "stop": {"steps": 1}})").find("contact.linear.stiffness"),
            std::string::npos);
  EXPECT_NE(error(R"({"contact": {"linear": {"stiffness": 1e4}}, "control": {"type": "none"}, "stop": {"steps": 1}})")
                .find("'contact.linear' holds the settings of a law the config does not choose"),
            std::string::npos);
  const std::string unknown = error(R"({"contact": {"normal": "hooke"}, "control": {"type": "none"}, "stop": {"steps": 1}})");
  EXPECT_NE(unknown.find("\"hertz\" or \"linear\""), std::string::npos) << unknown;
}

}  // namespace
}  // namespace qs::test

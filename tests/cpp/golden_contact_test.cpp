// Golden data per contact model: one contact driven through a fixed sequence
// of prescribed motions (normal loading, tangential loading, reversal,
// reloading, spin about the normal, a large tangential slide, normal
// unloading, separation) by the reference pipeline, and every step's forces,
// torque direction and history compared with the committed file
// tests/data/golden/NORMAL+TANGENTIAL.csv (17 digits: the doubles exactly).
// Any change of a law's physics shows here, to the last bit, in every build
// (a build that fuses multiply-adds, QUICKSAND_NATIVE, to 1e-12 of each
// column's largest value); the kernel equals the reference
// (kernel_reference_test.cpp). To write the files anew after an intended
// change of physics: QUICKSAND_WRITE_GOLDEN=1 build/bin/quicksand_tests
// --gtest_filter='Golden*', and say why in the commit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "quicksand/contact/reference_pipeline.hpp"
#include "quicksand/io/json_reader.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

struct Model {
  std::string normal, tangential;
  std::string file() const {
    return std::string(QUICKSAND_SOURCE_DIR) + "/tests/data/golden/" + normal + "+" + tangential + ".csv";
  }
};

ContactModel contact_model(const Model& m) {
  nlohmann::json j = {{"normal", m.normal}, {"tangential", m.tangential}};
  if (m.normal == "linear") j["linear"] = {{"stiffness", 3.0e4}};
  if (m.tangential == "cundall_strack") j["cundall_strack"] = {{"stiffness", 2.0e4}};
  JsonReader r(j, "contact");
  ContactModel out = ContactModel::read(r);
  r.finish();
  return out;
}

constexpr int kSteps = 120;
const char* kColumns =
    "step,touching,overlap,fx,fy,fz,mx,my,mz,tx,ty,tz,ax,ay,az,t_star,t_2star,normal_force_prev,mode,sliding";

// The prescribed motion of step k: the branch vector and the relative
// velocities (a contact of two glass spheres of 0.1 mm and 0.12 mm).
PairKinematics motion(int k, double dt) {
  const double r1 = 1.0e-4, r2 = 1.2e-4, delta_max = 4e-7, slip = 3e-7;
  PairKinematics m;
  m.ri = r1;
  m.rj = r2;
  m.mi = 4.0 / 3.0 * M_PI * r1 * r1 * r1 * 2650.0;
  m.mj = 4.0 / 3.0 * M_PI * r2 * r2 * r2 * 2650.0;
  m.velocity_gradient = Mat3::Zero();
  m.wi = m.wj = Vec3::Zero();
  // Overlap: up over steps 0-20, held, down over 90-105, a gap after.
  const double s = k < 20 ? (k + 1) / 20.0 : (k < 90 ? 1.0 : (105 - k) / 15.0);
  const double overlap = delta_max * s;
  const Vec3 n = Vec3(1.0, 0.2, -0.1).normalized();
  m.branch = (r1 + r2 - overlap) * n;
  // Tangential velocity of j's contact point: load along t1, reverse, reload,
  // a large slide along t2, with a spin about n in between.
  const Vec3 t1 = n.cross(Vec3(0, 0, 1)).normalized(), t2 = n.cross(t1);
  double v1 = 0.0, v2 = 0.0;
  if (k >= 20 && k < 40) v1 = slip / (20 * dt);
  if (k >= 40 && k < 55) v1 = -slip / (15 * dt);
  if (k >= 55 && k < 65) v1 = 0.5 * slip / (10 * dt);
  if (k >= 70 && k < 85) v2 = 4.0 * slip / (15 * dt);
  m.du = v1 * t1 + v2 * t2 - (k < 20 ? delta_max / (20 * dt) : 0.0) * n;
  if (k >= 65 && k < 70) m.wi = m.wj = (0.05 / dt) * n;
  return m;
}

std::vector<std::vector<double>> run_sequence(const Model& model) {
  Material mat = glass(0.4, 0.05);
  const ContactModel cm = contact_model(model);
  std::vector<std::vector<double>> rows;
  const double dt = 1e-8;
  cm.visit([&](auto normal, auto damping, auto tangential) {
    const ReferencePipeline<typename decltype(normal)::type, typename decltype(damping)::type,
                            typename decltype(tangential)::type>
        pipeline(mat, cm);
    ContactState state;
    bool touched = false;
    for (int k = 0; k < kSteps; ++k) {
      const PairForces f = pipeline.evaluate(motion(k, dt), state, touched, dt);
      rows.push_back({double(k), double(f.touching), f.overlap, f.force_on_i[0], f.force_on_i[1], f.force_on_i[2],
                      f.moment[0], f.moment[1], f.moment[2], state.tangential_force[0], state.tangential_force[1],
                      state.tangential_force[2], state.axis[0], state.axis[1], state.axis[2], state.t_star,
                      state.t_2star, state.normal_force_prev, double(state.mode), double(state.sliding)});
    }
  });
  return rows;
}

void write_golden(const Model& model, const std::vector<std::vector<double>>& rows) {
  std::ofstream out(model.file());
  out << kColumns << "\n";
  char buf[64];
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", row[c]);
      out << (c ? "," : "") << buf;
    }
    out << "\n";
  }
}

std::vector<std::vector<double>> read_golden(const Model& model) {
  std::ifstream in(model.file());
  EXPECT_TRUE(in) << "no golden file " << model.file();
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kColumns);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

void PrintTo(const Model& m, std::ostream* os) { *os << m.normal << "+" << m.tangential; }

class Golden : public ::testing::TestWithParam<Model> {};

TEST_P(Golden, ContactSequenceMatchesTheCommittedData) {
  const Model& model = GetParam();
  const auto rows = run_sequence(model);
  if (std::getenv("QUICKSAND_WRITE_GOLDEN")) {
    write_golden(model, rows);
    GTEST_SKIP() << "wrote " << model.file();
  }
  const auto golden = read_golden(model);
  ASSERT_EQ(golden.size(), rows.size());
  // The sequence exercised what it is for: contact, sliding, separation.
  int touching = 0, sliding = 0;
  for (const auto& row : rows) {
    touching += row[1] != 0.0;
    sliding += row[19] != 0.0;
  }
  EXPECT_GT(touching, 80);
  EXPECT_GT(sliding, 5);
  EXPECT_LT(touching, kSteps);
  // Each column against its own scale (forces with forces, lengths with lengths).
#if defined(QUICKSAND_NATIVE_BUILD)
  const double relative = 1e-12;
#else
  const double relative = 0.0;
#endif
  for (std::size_t c = 0; c < golden[0].size(); ++c) {
    double scale = 0.0;
    for (const auto& row : golden) scale = std::max(scale, std::abs(row[c]));
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const std::string where = model.normal + "+" + model.tangential + ", step " + std::to_string(k) +
                                ", column " + std::to_string(c) + " of " + kColumns;
      if (relative == 0.0)
        ASSERT_EQ(rows[k][c], golden[k][c]) << where;
      else
        ASSERT_NEAR(rows[k][c], golden[k][c], relative * scale) << where;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, Golden,
                         ::testing::Values(Model{"hertz", "mindlin_deresiewicz"}, Model{"hertz", "mindlin_noslip"},
                                           Model{"linear", "cundall_strack"}),
                         [](const auto& info) { return info.param.normal + "_" + info.param.tangential; });

}  // namespace
}  // namespace qs::test

// The fabric measurement against its closed forms: one contact along x gives
// phi = e_x e_x and the largest deviatoric fabric, 15/2; the twelve
// nearest-neighbour directions of an FCC lattice are isotropic to second
// order (phi = I/3, a_d = 0); an axisymmetric phi gives the usual
// a_c = (15/2)(phi_11 - phi_33). The config names measurements from the
// registry.
#include <gtest/gtest.h>

#include "quicksand/config/run_config.hpp"
#include "quicksand/measure/coordination.hpp"
#include "quicksand/measure/fabric.hpp"
#include "quicksand/measure/registry.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

TEST(Fabric, OneContactAlongXIsTheLargestAnisotropy) {
  System s = two_spheres(glass(), with_law("mindlin_noslip"), 1e-4, 1e-4, -1e-7, 1e-3, 1e-9);
  Stepper stepper;
  stepper.initialize(s);
  const Mat3 phi = fabric_tensor(s);
  EXPECT_NEAR(phi(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(phi(1, 1) + phi(2, 2), 0.0, 1e-12);
  EXPECT_NEAR(deviatoric_fabric(phi), 7.5, 1e-10);
  const auto v = FabricMeasurement().values(s);
  ASSERT_EQ(v.size(), FabricMeasurement().columns().size());
  EXPECT_NEAR(v[3], 7.5, 1e-10);
}

TEST(Fabric, TheFccNeighboursAreIsotropic) {
  PackingSpec ps;
  ps.nc = 3;
  ps.jitter = 0.0;
  ps.dr = 0.0;
  System s = dense_packing(glass(), with_law("mindlin_noslip"), ps, 0.2);
  Stepper stepper;
  stepper.initialize(s);
  const Mat3 phi = fabric_tensor(s);
  EXPECT_NEAR((phi - Mat3::Identity() / 3.0).norm(), 0.0, 1e-12);
  EXPECT_NEAR(deviatoric_fabric(phi), 0.0, 1e-10);
  EXPECT_GT(coordination(s).Z, 11.99);  // (every one of the 12 neighbours touching)
}

TEST(Fabric, AxisymmetricFabricGivesTheUsualAc) {
  // Normals: 4 along x, and 4 in the y-z plane at 45 degrees.
  // phi = diag(1/2, 1/4, 1/4): a_d = (15/2)(phi_11 - phi_33) = 15/8.
  Mat3 phi = Mat3::Zero();
  phi.diagonal() << 0.5, 0.25, 0.25;
  EXPECT_NEAR(deviatoric_fabric(phi), 7.5 * 0.25, 1e-12);
}

TEST(Fabric, TheConfigNamesMeasurementsFromTheRegistry) {
  const RunConfig c = read_run_config_text(R"({ "control": { "type": "none" }, "stop": { "steps": 1 },
                                                "measure": ["fabric"] })");
  ASSERT_EQ(c.measure.size(), 1u);
  EXPECT_NE(make_measurement("fabric"), nullptr);
  EXPECT_EQ(make_measurement("fabrik"), nullptr);
  for (const char* bad : {R"(["fabrik"])", R"("fabric")", R"(["fabric", "fabric"])", R"([1])"}) {
    try {
      (void)read_run_config_text(std::string(R"({ "control": { "type": "none" }, "stop": { "steps": 1 }, "measure": )") +
                                 bad + " }");
      ADD_FAILURE() << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'measure'"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace qs::test

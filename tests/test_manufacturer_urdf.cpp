// The manufacturer's published URDF (Westwood-Robotics/BRUCE_simulation_models, not shipped: read
// from ../shared/reference/bruce when present, skipped otherwise) runs through
// data/bruce/plant_manufacturer_urdf.yaml, which puts the sole points on its ankle links. Against
// the project's own URDF (written from the same published numbers): the same mass, CoM and contact
// points at the same pose, and the robot stands on it.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace {
nlohmann::json inspect(const std::string& urdf, const std::string& plant, const std::string& out) {
  const bruce::test::Result r =
      bruce::test::run("inspect --stance 0.365 --urdf " + urdf + " --plant " + plant + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.out;
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(ManufacturerUrdf, SameMassComAndSolePointsAsTheProjectsUrdf) {
  const std::string urdf = bruce::test::sharedReference("bruce.urdf");
  if (urdf.empty()) GTEST_SKIP() << "../shared/reference/bruce/bruce.urdf not present";
  const std::string dir = bruce::test::tempDir("mfr_urdf");
  const nlohmann::json theirs =
      inspect(urdf, bruce::test::source("data/bruce/plant_manufacturer_urdf.yaml"), dir + "/theirs.json");
  const nlohmann::json ours = inspect(bruce::test::urdf(), bruce::test::plantYaml(), dir + "/ours.json");
  // Masses are copied to 8 digits in our URDF: 1e-6 kg on 4.45 kg.
  EXPECT_NEAR(theirs["total_mass"].get<double>(), 4.4497, 1e-3);
  EXPECT_NEAR(theirs["total_mass"].get<double>(), ours["total_mass"].get<double>(), 1e-6);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(theirs["com"][i].get<double>(), ours["com"][i].get<double>(), 1e-6) << "com " << i;
  ASSERT_EQ(theirs["contacts"].size(), 4u);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(theirs["contacts"][k]["position"][i].get<double>(),
                  ours["contacts"][k]["position"][i].get<double>(), 1e-6)
          << theirs["contacts"][k]["name"] << " " << i;
}

TEST(ManufacturerUrdf, StandsUnderTheJointPd) {
  const std::string urdf = bruce::test::sharedReference("bruce.urdf");
  if (urdf.empty()) GTEST_SKIP() << "../shared/reference/bruce/bruce.urdf not present";
  const std::string dir = bruce::test::tempDir("mfr_urdf_stand");
  // record -e standing: settles, then 1 s under the joint PD with small excitations; exit 1 if it fell.
  const bruce::test::Result r =
      bruce::test::run("record -e standing --duration 1 --urdf " + urdf + " --plant " +
                       bruce::test::source("data/bruce/plant_manufacturer_urdf.yaml") + " --out " + dir);
  EXPECT_EQ(r.code, 0) << r.out;
}

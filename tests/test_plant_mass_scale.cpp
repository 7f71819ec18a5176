// plant.yaml's link_mass_scale (docs/plant.md): every URDF link's mass and inertia times s, the
// centres of mass unchanged. Checked against closed forms the plant build does not compute: the
// total mass is s times the URDF's, the CoM of the same pose does not move, the link-side mass
// matrix is s times the nominal one (every term of M(q) is linear in the masses and inertias;
// the motor inertias J are not link masses and stay), and a plant without the key keeps its hash.
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "bruce/ilc/plant_hash.hpp"
#include "bruce/model/plant.hpp"
#include "fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

using namespace bruce::model;

namespace {

struct Posed {
  Plant a, b;
  Posed(const PlantParams& pa, const PlantParams& pb)
      : a(bruce::test::urdf(), pa), b(bruce::test::urdf(), pb) {
    const Eigen::VectorXd q = a.stancePose(0.365);
    const Eigen::Vector3d base(0.1, -0.2, 0.4), rpy(0.05, -0.1, 0.3);
    a.setPose(q, base, rpy);
    b.setPose(q, base, rpy);
  }
};

TEST(PlantMassScale, TotalMassScalesAndTheCoMStays) {
  const PlantParams nominal = loadPlantParams(bruce::test::plantYaml());
  for (double s : {0.7, 1.3}) {
    PlantParams scaled = nominal;
    scaled.link_mass_scale = s;
    Posed p(nominal, scaled);
    EXPECT_NEAR(p.b.totalMass(), s * p.a.totalMass(), 1e-12 * p.a.totalMass()) << s;
    EXPECT_LT((p.b.com() - p.a.com()).norm(), 1e-12) << s;
  }
}

TEST(PlantMassScale, PayloadIsNotScaled) {
  PlantParams nominal = loadPlantParams(bruce::test::plantYaml());
  Payload py;
  py.name = "box";
  py.link = "base_link";
  py.mass = 0.4;
  py.position = Eigen::Vector3d(0.01, 0.02, 0.05);
  nominal.payloads.push_back(py);
  PlantParams scaled = nominal;
  scaled.link_mass_scale = 1.2;
  Posed p(nominal, scaled);
  // M_b = 1.2 (M_a - m) + m.
  EXPECT_NEAR(p.b.totalMass(), 1.2 * (p.a.totalMass() - 0.4) + 0.4, 1e-12);
}

TEST(PlantMassScale, LinkMassMatrixScalesLinearly) {
  const PlantParams nominal = loadPlantParams(bruce::test::plantYaml());
  PlantParams scaled = nominal;
  scaled.link_mass_scale = 1.25;
  Posed p(nominal, scaled);
  const Eigen::MatrixXd Ma = p.a.massMatrix(), Mb = p.b.massMatrix();
  ASSERT_EQ(Ma.rows(), Mb.rows());
  // Relative to the largest entry: the rounding of an articulated-body sum, nothing more.
  EXPECT_LT((Mb - 1.25 * Ma).cwiseAbs().maxCoeff(), 1e-12 * Ma.cwiseAbs().maxCoeff());
  EXPECT_GT((Mb - Ma).cwiseAbs().maxCoeff(), 0.1 * Ma.cwiseAbs().maxCoeff());  // it does change
}

TEST(PlantMassScale, FileKeyRoundTripAndHash) {
  const PlantParams nominal = loadPlantParams(bruce::test::plantYaml());
  // The campaign base file (plant.yaml with the key written out as 1) is the nominal plant.
  const PlantParams axis = loadPlantParams(bruce::test::source("data/bruce/plant_mass_axis.yaml"));
  EXPECT_EQ(axis.link_mass_scale, 1.0);
  EXPECT_EQ(bruce::ilc::plantHash(axis), bruce::ilc::plantHash(nominal));
  PlantParams scaled = nominal;
  scaled.link_mass_scale = 0.8;
  EXPECT_NE(bruce::ilc::plantHash(scaled), bruce::ilc::plantHash(nominal));
  const std::string path =
      (std::filesystem::temp_directory_path() / ("mass_scale_" + std::to_string(::getpid()) + ".yaml"))
          .string();
  savePlantParams(scaled, path);
  const PlantParams back = loadPlantParams(path);
  std::remove(path.c_str());
  EXPECT_EQ(back.link_mass_scale, 0.8);
  EXPECT_EQ(bruce::ilc::plantHash(back), bruce::ilc::plantHash(scaled));
  // The nominal plant writes no key (files without it stay as they were).
  savePlantParams(nominal, path);
  const std::string text = bruce::readFile(path);
  std::remove(path.c_str());
  EXPECT_EQ(text.find("link_mass_scale"), std::string::npos);
}

TEST(PlantMassScale, BadValueNamesTheKey) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("mass_scale_bad_" + std::to_string(::getpid()) + ".yaml"))
          .string();
  for (const char* v : {"0", "-1", "20"}) {
    std::string text = bruce::readFile(bruce::test::plantYaml());
    text += std::string("link_mass_scale: ") + v + "\n";
    std::ofstream(path) << text;
    try {
      loadPlantParams(path);
      ADD_FAILURE() << "accepted link_mass_scale " << v;
    } catch (const bruce::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("link_mass_scale"), std::string::npos) << e.what();
    }
  }
  std::remove(path.c_str());
}

}  // namespace

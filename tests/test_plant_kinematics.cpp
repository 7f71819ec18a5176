// The robot description and the kinematics built from it.
#include "bruce/model/plant.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using bruce::model::loadPlantParams;
using bruce::model::Plant;
using bruce::model::PlantParams;

namespace {

Plant makeBruce() { return Plant(bruce::test::urdf(), loadPlantParams(bruce::test::plantYaml())); }

Eigen::Vector3d contactAt(Plant& p, const Eigen::VectorXd& q, int k) {
  p.setPose(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  return p.makeObservation().contact_pos_W[static_cast<std::size_t>(k)];
}

}  // namespace

TEST(Model, MassAndComMatchFacts) {
  Plant p = makeBruce();
  // docs/robot.md: total 4.4497 kg; whole-body CoM at q = 0 about (0.0262, 0.0003, -0.0555) m.
  EXPECT_NEAR(p.totalMass(), 4.4497, 1e-4);
  p.setPose(Eigen::VectorXd::Zero(p.numJoints()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d c = p.com();
  EXPECT_NEAR(c.x(), 0.0262, 1e-4);
  EXPECT_NEAR(c.y(), 0.0003, 1e-4);
  EXPECT_NEAR(c.z(), -0.0555, 1e-4);
}

TEST(Model, ReferenceUrdfGivesSameMassAndCom) {
  const std::string ref = bruce::test::sharedReference("bruce.urdf");
  if (ref.empty()) GTEST_SKIP() << "../shared/reference/bruce/bruce.urdf not present";
  // The reference file has no contact frames: name the ankle links with offsets instead.
  PlantParams pp = loadPlantParams(bruce::test::plantYaml());
  const char* links[4] = {"ankle_pitch_link_r", "ankle_pitch_link_r", "ankle_pitch_link_l",
                          "ankle_pitch_link_l"};
  const double y[4] = {0.050, -0.035, 0.050, -0.035};
  for (int k = 0; k < 4; ++k) {
    pp.contact.points[static_cast<std::size_t>(k)].frame = links[k];
    pp.contact.points[static_cast<std::size_t>(k)].position = Eigen::Vector3d(0.024, y[k], 0.0);
  }
  Plant a = makeBruce();
  Plant b(ref, pp);
  ASSERT_EQ(a.jointNames(), b.jointNames());
  EXPECT_NEAR(a.totalMass(), b.totalMass(), 1e-12);
  const Eigen::VectorXd q = a.stancePose(0.365);
  a.setPose(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  b.setPose(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((a.com() - b.com()).norm(), 1e-12);
  const auto oa = a.makeObservation(), ob = b.makeObservation();
  for (int k = 0; k < 4; ++k)
    EXPECT_LT((oa.contact_pos_W[static_cast<std::size_t>(k)] - ob.contact_pos_W[static_cast<std::size_t>(k)])
                  .norm(),
              1e-12);
}

TEST(Model, JointOrderFollowsTheFile) {
  Plant p = makeBruce();
  const std::vector<std::string> expect = {
      "hip_yaw_r",     "hip_pitch_r",      "hip_roll_r",       "knee_pitch_r",
      "ankle_pitch_r", "hip_yaw_l",        "hip_pitch_l",      "hip_roll_l",
      "knee_pitch_l",  "ankle_pitch_l",    "shoulder_pitch_r", "shoulder_roll_r",
      "elbow_pitch_r", "shoulder_pitch_l", "shoulder_roll_l",  "elbow_pitch_l"};
  EXPECT_EQ(p.jointNames(), expect);
  EXPECT_EQ(p.numActuators(), 10);
  EXPECT_EQ(p.nz(), 20);  // (theta, theta_dot) per elastic leg joint
}

TEST(Model, JointSignsMoveTheFootTheRightWay) {
  Plant p = makeBruce();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(p.numJoints());
  const Eigen::Vector3d toe0 = contactAt(p, q0, 0);  // right toe
  auto moved = [&](const char* joint, double angle, int k) {
    Eigen::VectorXd q = q0;
    q[p.jointIndex(joint)] = angle;
    return Eigen::Vector3d(contactAt(p, q, k) - contactAt(p, q0, k));
  };
  // Hip pitch about -y: positive swings the foot forward (+x) and up.
  Eigen::Vector3d d = moved("hip_pitch_r", 0.3, 0);
  EXPECT_GT(d.x(), 0.05);
  EXPECT_GT(d.z(), 0.0);
  // Knee about -y, flexion negative: the foot goes back (-x) and up.
  d = moved("knee_pitch_r", -0.5, 0);
  EXPECT_LT(d.x(), -0.05);
  EXPECT_GT(d.z(), 0.0);
  // Ankle about -y: positive pitches the toe up (+z) relative to the heel.
  Eigen::VectorXd qa = q0;
  qa[p.jointIndex("ankle_pitch_r")] = 0.2;
  EXPECT_GT(contactAt(p, qa, 0).z() - contactAt(p, qa, 1).z(), 0.01);
  // Hip roll about +x: positive moves the right foot toward +y.
  d = moved("hip_roll_r", 0.2, 0);
  EXPECT_GT(d.y(), 0.05);
  // Hip yaw about +z: positive turns the toe toward +y.
  d = moved("hip_yaw_r", 0.3, 0);
  EXPECT_GT(d.y(), 0.01);
  // Left leg mirrors the pitch chain.
  d = moved("knee_pitch_l", -0.5, 2);
  EXPECT_LT(d.x(), -0.05);
  EXPECT_NEAR(toe0.z(), -0.4686, 1e-3);  // sole 24 mm below the ankle axis at z = -0.4446
}

TEST(Model, ContactJacobianMatchesFiniteDifferences) {
  Plant p = makeBruce();
  Eigen::VectorXd q = p.stancePose(0.365);
  q[p.jointIndex("hip_roll_r")] = 0.1;
  q[p.jointIndex("hip_yaw_l")] = -0.2;
  p.setPose(q, Eigen::Vector3d(0.1, -0.2, 0.4), Eigen::Vector3d(0.05, -0.1, 0.3));
  // Random generalised velocity; v_k must equal J_k u.
  Eigen::VectorXd y = p.state();
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(p.nu(), -0.7, 0.9);
  y.segment(p.nq(), p.nu()) = u;
  p.setState(y);
  const bruce::Observation o = p.makeObservation();
  for (int k = 0; k < 4; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    EXPECT_LT((o.contact_jacobian[kk] * u - o.contact_vel_W[kk]).norm(), 1e-12);
  }
  // And the velocity is the time derivative of the position: integrate qdot = N u for a tiny h.
  std::vector<double> yd(static_cast<std::size_t>(p.stateSize()));
  p.rhs(0.0, y.data(), yd.data());
  const double h = 1e-7;
  Eigen::VectorXd y2 = y;
  for (int i = 0; i < p.nq(); ++i) y2[i] += h * yd[static_cast<std::size_t>(i)];
  p.setState(y2);
  const bruce::Observation o2 = p.makeObservation();
  for (int k = 0; k < 4; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const Eigen::Vector3d fd = (o2.contact_pos_W[kk] - o.contact_pos_W[kk]) / h;
    EXPECT_LT((fd - o.contact_vel_W[kk]).norm(), 1e-5);
  }
}

TEST(Model, StancePutsComAboveSupportCentre) {
  Plant p = makeBruce();
  const Eigen::VectorXd q = p.stancePose(0.365);
  EXPECT_LT(q[p.jointIndex("knee_pitch_r")], -0.3);  // bent knees
  EXPECT_NEAR(
      q[p.jointIndex("hip_pitch_r")] + q[p.jointIndex("knee_pitch_r")] + q[p.jointIndex("ankle_pitch_r")],
      0.0, 1e-12);
  p.setPose(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const bruce::Observation o = p.makeObservation();
  double mid_x = 0, sole_z = 0;
  for (const auto& c : o.contact_pos_W) {
    mid_x += c.x() / 4;
    sole_z += c.z() / 4;
  }
  EXPECT_NEAR(o.com_W.x(), mid_x, 1e-9);
  EXPECT_NEAR(o.com_W.z() - sole_z, 0.365, 1e-9);
}

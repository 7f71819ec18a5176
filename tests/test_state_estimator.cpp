// The state estimator beside the simulator's truth: the PD-held robot standing on flat ground (its
// controller reads the truth, the estimator only the sensor model's packets), and the reset pose.
#include "bruce/control/joint_pd.hpp"
#include "bruce/estimation/state_estimator.hpp"
#include "bruce/model/plant_tree.hpp"
#include "bruce/model/robot_sensing.hpp"
#include "bruce/model/sensor_model.hpp"
#include "fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace bruce;

namespace {
double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}
double tiltBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  // angle between the two estimates of "up" in the body
  const Eigen::Vector3d a = A.transpose().col(2), b = B.transpose().col(2);
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

TEST(StateEstimator, StandingRobotAtRest) {
  test::StandingRobot robot;  // the configured stance, push off
  auto& plant = robot.plant;
  control::JointPd pd;
  model::Simulation& sim = robot.settle(&pd);

  const RobotTree tree = model::describeTree(*plant);
  estimation::EstimatorOptions opt = model::estimatorOptionsFor(*plant);
  estimation::StateEstimator est(tree, opt);
  opt.link_angles = estimation::LinkAngleModel::Rigid;
  estimation::StateEstimator rigid(tree, opt);
  const model::SensorParams sp;
  model::SensorModel sensor(sp, 42);
  Observation eo = est.makeObservation(), ro = rigid.makeObservation();
  estimation::SensorPacket pk;
  bool first = true;
  const double T = 2.0;
  double worst_tilt = 0, worst_angle = 0, worst_com = 0, sum_v2 = 0, worst_fz = 0;
  double q_dev2 = 0, q_rigid2 = 0;
  long n = 0;
  int zmp_invalid = 0, lost_stance = 0;
  double worst_jac = 0, worst_cpos = 0, worst_u = 0;
  bool same_layout = true;
  sim.runUntil(sim.time() + T, [&](const Observation& o, const Eigen::VectorXd&) {
    sensor.measure(o, plant->motorTorques(), pk);
    if (first) {
      est.reset(pk, o.base_pos_W.head<2>());
      rigid.reset(pk, o.base_pos_W.head<2>());
      first = false;
    }
    est.step(pk, eo);
    rigid.step(pk, ro);
    worst_tilt = std::max(worst_tilt, tiltBetween(eo.base_R_W, o.base_R_W));
    worst_angle = std::max(worst_angle, angleBetween(eo.base_R_W, o.base_R_W));
    worst_com = std::max(worst_com, (eo.com_W - o.com_W).norm());
    sum_v2 += (eo.com_vel_W - o.com_vel_W).squaredNorm();
    double fz = 0;
    for (const auto& f : eo.contact_force_W) fz += f.z();
    worst_fz = std::max(worst_fz, std::abs(fz - o.mass * 9.80665));
    for (int a = 0; a < 10; ++a) {
      const int j = eo.actuator_joint[a];
      q_dev2 += std::pow(eo.joint_pos[j] - o.joint_pos[j], 2);
      q_rigid2 += std::pow(ro.joint_pos[j] - o.joint_pos[j], 2);
    }
    zmp_invalid += eo.zmp_valid ? 0 : 1;
    // Every field a controller reads has the oracle's layout and nearly its value.
    for (std::size_t k = 0; k < 4; ++k) {
      worst_jac = std::max(worst_jac, (eo.contact_jacobian[k] - o.contact_jacobian[k]).cwiseAbs().maxCoeff());
      worst_cpos = std::max(worst_cpos, (eo.contact_pos_W[k] - o.contact_pos_W[k]).norm());
    }
    worst_u = std::max(worst_u, (eo.u - o.u).cwiseAbs().maxCoeff());
    same_layout = same_layout && eo.actuator_u == o.actuator_u && eo.actuator_joint == o.actuator_joint &&
                  eo.u.size() == o.u.size() && eo.joint_pos.size() == o.joint_pos.size();
    for (bool s : est.stance()) lost_stance += s ? 0 : 1;
    ++n;
  });
  const double g = 9.80665;
  // Tilt: the IMU filter aligns "up" with the biased accelerometer: 4 sigma of the initial bias
  // over g, plus 1 mrad for the noise and the sway's accelerations.
  EXPECT_LT(worst_tilt, 4 * sp.imu.accel_bias_initial / g + 1e-3);
  // Full orientation: yaw drifts with the gyro bias (4 sigma initial plus its walk) over T.
  EXPECT_LT(worst_angle, 4 * (sp.imu.gyro_bias_initial + sp.imu.gyro_bias_walk * std::sqrt(T)) * T +
                             4 * sp.imu.accel_bias_initial / g + 1e-3);
  // CoM: the bound during a push (2 mm) must hold a fortiori at rest.
  EXPECT_LT(worst_com, 2e-3);
  EXPECT_LT(std::sqrt(sum_v2 / n), 5e-3);  // RMS CoM velocity error at rest [m/s]
  // Quasi-static force estimate: the total normal force carries the weight (the legs' own
  // accelerations and the arms are the only terms left out) within 3 %.
  EXPECT_LT(worst_fz, 0.03 * plant->totalMass() * g);
  EXPECT_EQ(zmp_invalid, 0);
  EXPECT_TRUE(same_layout);
  EXPECT_LT(worst_jac, 0.01);  // [m/rad]: link-angle errors of 1e-4 rad on 0.4 m legs, orientation
  EXPECT_LT(worst_cpos, 2e-3);
  // Joint rates come from the spring observers (motor rate minus the estimated deflection rate):
  // at rest a few 0.01 rad/s of noise, 0.1 rad/s at worst over 2000 ticks x 10 joints.
  EXPECT_LT(worst_u, 0.1);
  EXPECT_EQ(lost_stance, 0);
  // The spring deflection under the robot's weight is several encoder steps: correcting for it
  // must beat the rigid assumption by a wide margin.
  EXPECT_LT(std::sqrt(q_dev2 / n), 0.3 * std::sqrt(q_rigid2 / n));
  RecordProperty("link_angle_rms_deflection", std::to_string(std::sqrt(q_dev2 / (10.0 * n))));
  RecordProperty("link_angle_rms_rigid", std::to_string(std::sqrt(q_rigid2 / (10.0 * n))));
  std::printf("jac %.2e cpos %.2e u %.2e\n", worst_jac, worst_cpos, worst_u);
  std::printf("tilt %.2e angle %.2e com %.2e vrms %.2e fz %.3f q_def %.2e q_rigid %.2e\n", worst_tilt,
              worst_angle, worst_com, std::sqrt(sum_v2 / n), worst_fz, std::sqrt(q_dev2 / (10.0 * n)),
              std::sqrt(q_rigid2 / (10.0 * n)));
}

TEST(StateEstimator, ReproducibleFromItsSeed) {
  test::StandingRobot robot(/*push=*/true);
  auto& plant = robot.plant;
  Observation truth = plant->makeObservation();
  plant->observe(truth);
  const RobotTree tree = model::describeTree(*plant);
  const estimation::EstimatorOptions opt = model::estimatorOptionsFor(*plant);
  auto run = [&](unsigned long seed) {
    model::SensorModel sensor(model::SensorParams{}, seed);
    estimation::StateEstimator est(tree, opt);
    Observation o = est.makeObservation();
    estimation::SensorPacket pk;
    std::vector<double> out;
    for (int i = 0; i < 200; ++i) {
      truth.t = i * 1e-3;
      sensor.measure(truth, plant->motorTorques(), pk);
      if (i == 0) est.reset(pk, Eigen::Vector2d::Zero());
      est.step(pk, o);
      out.push_back(o.com_W.x()), out.push_back(o.com_vel_W.y()), out.push_back(o.contact_force_W[0].z());
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

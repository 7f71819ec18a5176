// Scenario (a few minutes on 2 cores): PD, the QP baseline and CF-CIC under robot sensing - the
// controllers see only the state estimator's Observation built from the sensor model, and their
// commands pass the actuator model - stand 10 s and recover the paper's 0.2 N s push. The metrics
// are the simulator's truth (as a force plate and motion capture would measure them).
#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

using namespace bruce;

namespace {
struct Outcome {
  double stand_drift = 0, stand_tilt = 0;
  double push_peak = 0, push_tilt = 0, end_offset = 0, end_drop = 0;
  double est_vel_rms = 0, est_pos_rms = 0;
};

Outcome robotSensingRun(const std::string& config, const std::string& type, unsigned long seed) {
  scenario::SimConfig cfg = scenario::loadSimConfig(config);
  const model::SensingParams sensing;
  model::PlantParams pp = model::loadPlantParams(cfg.plant);
  if (cfg.rigid) pp.makeRigid();
  scenario::liftDifferentialLimits(pp, sensing.actuators);
  model::Plant plant(cfg.urdf, pp);
  model::Plant dyn_model(cfg.urdf, pp);  // the controller's model (exact here)
  scenario::placeStanding(plant, cfg);
  std::unique_ptr<Controller> inner;
  if (type == "pd") inner = std::make_unique<control::JointPd>();
  if (type == "qp") inner = std::make_unique<control::QpBalance>();
  if (type == "cic") inner = std::make_unique<control::CicController>();
  const estimation::EstimatorOptions eopt = scenario::estimatorOptionsFor(plant, sensing.sensors);
  scenario::RobotSensingController loop(plant, *inner, sensing, eopt, seed, &dyn_model);
  model::Simulation sim(plant, cfg.integrator);
  sim.setController(&loop);
  sim.settle(cfg.settle, cfg.settle_damping);
  Outcome r;
  // Stand 10 s (no push).
  const Eigen::Vector3d c0 = sim.observation().com_W;
  const double t_stand = sim.time();
  sim.runUntil(t_stand + 10.0, [&](const Observation& o, const Eigen::VectorXd&) {
    r.stand_drift = std::max(r.stand_drift, (o.com_W - c0).norm());
    r.stand_tilt = std::max(r.stand_tilt, std::acos(std::min(1.0, o.base_R_W(2, 2))));
  });
  // Then the paper's push, 0.5 s from now, and 4 s to recover.
  model::PushParams push = scenario::SimConfig::defaultPush();
  push.start = sim.time() + 0.5;
  plant.setPush(push);
  sim.restartIntegrator();
  const Eigen::Vector3d c1 = sim.observation().com_W;
  double sv2 = 0, sp2 = 0;
  long n = 0;
  sim.runUntil(push.start + 4.0, [&](const Observation& o, const Eigen::VectorXd&) {
    r.push_peak = std::max(r.push_peak, (o.com_W - c1).head<2>().norm());
    r.push_tilt = std::max(r.push_tilt, std::acos(std::min(1.0, o.base_R_W(2, 2))));
    if (o.t >= push.start && o.t < push.start + 0.5) {
      sv2 += (loop.estimate().com_vel_W - o.com_vel_W).squaredNorm();
      sp2 += (loop.estimate().com_W - o.com_W).squaredNorm();
      ++n;
    }
  });
  const Observation& end = sim.observation();
  r.end_offset = (end.com_W - c1).head<2>().norm();
  r.end_drop = c1.z() - end.com_W.z();
  r.est_vel_rms = std::sqrt(sv2 / static_cast<double>(n));
  r.est_pos_rms = std::sqrt(sp2 / static_cast<double>(n));
  std::printf(
      "%s robot sensing: stand drift %.2f mm tilt %.4f rad | push peak %.2f mm tilt %.4f rad, end offset "
      "%.2f mm "
      "drop %.2f mm | CoM estimate during the push: vel RMS %.2f mm/s pos RMS %.2f mm\n",
      type.c_str(), 1e3 * r.stand_drift, r.stand_tilt, 1e3 * r.push_peak, r.push_tilt, 1e3 * r.end_offset,
      1e3 * r.end_drop, 1e3 * r.est_vel_rms, 1e3 * r.est_pos_rms);
  return r;
}

void expectStandsAndRecovers(const Outcome& r) {
  // Stands: the truth's CoM stays within 5 mm over 10 s and the torso upright.
  EXPECT_LT(r.stand_drift, 5e-3);
  EXPECT_LT(r.stand_tilt, 0.05);
  // Recovers (test_standing's criteria for the oracle loop): the push moves the CoM by mm to cm,
  // never falls, and 4 s later the CoM is back within half its peak excursion, at its height.
  EXPECT_GT(r.push_peak, 1e-3);
  EXPECT_LT(r.push_peak, 3e-2);
  EXPECT_LT(r.push_tilt, 0.2);
  EXPECT_LT(r.end_offset, 0.5 * r.push_peak);
  EXPECT_LT(r.end_drop, 0.01);
}
}  // namespace

TEST(ScenarioRobotSensing, PdStandsAndRecovers) {
  expectStandsAndRecovers(robotSensingRun(test::standConfig(), "pd", 1));
}
// On the rigid plant (stand_push_rigid.yaml) the QP baseline stands and recovers on what it senses.
TEST(ScenarioRobotSensing, QpOnTheRigidPlantStandsAndRecovers) {
  expectStandsAndRecovers(robotSensingRun(test::source("data/configs/stand_push_rigid.yaml"), "qp", 1));
}
// On the elastic plant the QP baseline and CF-CIC stand and recover on what they sense. They fell
// with phase 1's spring observer (deflection acceleration a random walk): its deflection-rate
// estimate lags the ~60 Hz motor mode, and with the one-tick actuator delay the controllers'
// motor-side damping on that rate lost its phase margin (docs/sensing.md, bench_sensing_margin).
TEST(ScenarioRobotSensing, QpStandsAndRecovers) {
  expectStandsAndRecovers(robotSensingRun(test::standConfig(), "qp", 1));
}
TEST(ScenarioRobotSensing, CicStandsAndRecovers) {
  expectStandsAndRecovers(robotSensingRun(test::standConfig(), "cic", 1));
}

// The robot-sensing loop (sensor model -> estimator -> controller -> actuator model) around the
// simulator: the dynamics model set from an estimate reproduces the truth's, the PD-held robot
// stands on what it senses, and a run is reproducible bit for bit from its seed.
#include "bruce/control/joint_pd.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace bruce;

TEST(RobotSensing, ModelStateFromAnObservationReproducesTheTruth) {
  const model::PlantParams pp = model::loadPlantParams(test::plantYaml());
  model::Plant truth(test::urdf(), pp), mdl(test::urdf(), pp);
  Observation a = truth.makeObservation(), b = mdl.makeObservation();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::VectorXd ws;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd y = truth.state();
    for (int i = 0; i < truth.nq() + truth.nu(); ++i) y[i] = U(rng);
    truth.setState(y);
    truth.observe(a);
    truth.observeDynamics(a);
    scenario::setStateFromObservation(mdl, a, ws);
    mdl.observe(b);
    mdl.observeDynamics(b);
    EXPECT_LT((a.base_R_W - b.base_R_W).norm(), 1e-12);
    EXPECT_LT((a.base_pos_W - b.base_pos_W).norm(), 1e-12);
    EXPECT_LT((a.u - b.u).norm(), 1e-12);
    EXPECT_LT((a.mass_matrix - b.mass_matrix).norm(), 1e-9);
    EXPECT_LT((a.bias - b.bias).norm(), 1e-9);
  }
}

namespace {
struct SensedRun {
  Eigen::VectorXd final_state;
  double worst_com_drift = 0, worst_tilt = 0;
};
SensedRun standWithRobotSensing(unsigned long seed, double seconds) {
  scenario::SimConfig cfg = scenario::loadSimConfig(test::standConfig());
  cfg.push.enabled = false;
  const model::SensingParams sensing;
  model::PlantParams pp = model::loadPlantParams(cfg.plant);
  scenario::liftDifferentialLimits(pp, sensing.actuators);
  model::Plant plant(cfg.urdf, pp);
  scenario::placeStanding(plant, cfg);
  control::JointPd pd;
  scenario::RobotSensingController loop(plant, pd, sensing,
                                        scenario::estimatorOptionsFor(plant, sensing.sensors), seed);
  model::Simulation sim(plant, cfg.integrator);
  sim.setController(&loop);
  sim.settle(cfg.settle, cfg.settle_damping);
  const Eigen::Vector3d c0 = sim.observation().com_W;
  SensedRun r;
  sim.runUntil(sim.time() + seconds, [&](const Observation& o, const Eigen::VectorXd&) {
    r.worst_com_drift = std::max(r.worst_com_drift, (o.com_W - c0).norm());
    r.worst_tilt = std::max(r.worst_tilt, std::acos(std::min(1.0, o.base_R_W(2, 2))));
  });
  r.final_state = plant.state();
  return r;
}
}  // namespace

TEST(RobotSensing, PdStandsOnWhatItSensesAndRepeatsFromItsSeed) {
  const SensedRun a = standWithRobotSensing(3, 1.0);
  // Standing: the truth's CoM stays within a few mm (the PD holds the motor angles it measures).
  EXPECT_LT(a.worst_com_drift, 5e-3);
  EXPECT_LT(a.worst_tilt, 0.05);
  const SensedRun b = standWithRobotSensing(3, 1.0);
  EXPECT_EQ(a.final_state, b.final_state);  // bit for bit
  const SensedRun c = standWithRobotSensing(4, 1.0);
  EXPECT_NE(a.final_state, c.final_state);  // the seed matters
}

// Integrators agree with each other, and runs are reproducible bit for bit.
#include "bruce/control/joint_pd.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstring>

using namespace bruce::model;
using namespace bruce::scenario;

namespace {

/// BRUCE hanging from a fixed base (no contacts), legs held by the motor PD, gravity on.
std::unique_ptr<Plant> hangingBruce() {
  PlantParams pp = loadPlantParams(bruce::test::plantYaml());
  pp.floating_base = false;
  pp.contact.enabled = false;
  auto p = std::make_unique<Plant>(bruce::test::urdf(), pp);
  Eigen::VectorXd q = p->stancePose(0.365);
  q[p->jointIndex("hip_roll_r")] = 0.1;  // start off the PD reference
  p->setPose(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  return p;
}

Eigen::MatrixXd hangingTrajectory(IntegratorType type, double rtol) {
  auto p = hangingBruce();
  IntegratorOptions o;
  o.type = type;
  o.cvode.rtol = rtol;
  o.cvode.atol = rtol * 1e-2;
  Simulation sim(*p, o);
  bruce::control::JointPd pd;
  Eigen::VectorXd ref = Eigen::VectorXd::Zero(p->numActuators());
  for (int a = 0; a < p->numActuators(); ++a)
    ref[a] = p->stancePose(0.365)[p->jointIndex(p->actuatorNames()[static_cast<std::size_t>(a)])];
  pd.setReference(ref);
  sim.setController(&pd);
  Eigen::MatrixXd traj(10, p->numJoints());
  int row = 0;
  sim.runUntil(1.0, [&](const bruce::Observation& obs, const Eigen::VectorXd&) {
    if (sim.tick() % 100 == 0) traj.row(row++) = obs.joint_pos.transpose();
  });
  return traj;
}

}  // namespace

TEST(Integrators, CvodeAndRungeKuttaMersonAgreeOnOneSecond) {
  const Eigen::MatrixXd a = hangingTrajectory(IntegratorType::Cvode, 1e-7);
  const Eigen::MatrixXd b = hangingTrajectory(IntegratorType::RungeKuttaMerson, 1e-7);
  // Joint angles are O(1) rad; both integrators hold ~1e-7 relative local error over ~1e3 steps.
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4);
  // The PD visibly moved the robot, so the comparison is not trivial.
  EXPECT_GT((a.row(0) - a.row(9)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Integrators, CvodeAndCpodesAgreeOnTheStandingRobot) {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  Eigen::MatrixXd res[2];
  IntegratorType types[2] = {IntegratorType::Cvode, IntegratorType::CPodes};
  for (int k = 0; k < 2; ++k) {
    auto p = makePlant(cfg);
    placeStanding(*p, cfg);
    IntegratorOptions o;
    o.type = types[k];
    o.cvode.rtol = 1e-7;
    Simulation sim(*p, o);
    bruce::control::JointPd pd;
    sim.setController(&pd);
    sim.runUntil(0.2);
    res[k] = sim.observation().joint_pos;
  }
  EXPECT_LT((res[0] - res[1]).cwiseAbs().maxCoeff(), 1e-4);
}

namespace {
void expectSnapshotRestoreBitForBit(IntegratorType type) {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  cfg.integrator.type = type;
  auto p = makePlant(cfg);
  placeStanding(*p, cfg);
  Simulation sim(*p, cfg.integrator);
  bruce::control::JointPd pd;
  sim.setController(&pd);
  sim.settle(0.3, cfg.settle_damping);
  // Push shortly after the snapshot so the compared window has real motion.
  PushParams push = p->push();
  push.start = sim.time() + 0.05;
  p->setPush(push);
  const Snapshot snap = sim.snapshot();
  double com_excursion = 0;
  auto run = [&](Simulation& s) {
    std::vector<double> out;
    const double x0 = s.observation().com_W.x();
    s.runUntil(snap.t + 0.2, [&](const bruce::Observation& o, const Eigen::VectorXd& tau) {
      out.insert(out.end(), o.joint_pos.data(), o.joint_pos.data() + o.joint_pos.size());
      out.insert(out.end(), tau.data(), tau.data() + tau.size());
      out.push_back(o.com_W.x());
      com_excursion = std::max(com_excursion, std::abs(o.com_W.x() - x0));
    });
    const Eigen::VectorXd y = s.plant().state();
    out.insert(out.end(), y.data(), y.data() + y.size());
    return out;
  };
  const std::vector<double> a = run(sim);  // continued after the snapshot
  sim.restore(snap);
  const std::vector<double> b = run(sim);  // restored
  // A fresh simulation and plant restored from the same snapshot.
  auto p2 = makePlant(cfg);
  p2->setPush(push);
  Simulation sim2(*p2, cfg.integrator);
  bruce::control::JointPd pd2;
  sim2.setController(&pd2);
  sim2.restore(snap);
  const std::vector<double> c = run(sim2);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(double)));
  // The push did move the robot within the window (so equality is not trivial).
  EXPECT_GT(com_excursion, 1e-3);
}
}  // namespace

TEST(Integrators, SnapshotRestoreReproducesBitForBit) {
  expectSnapshotRestoreBitForBit(IntegratorType::Cvode);
}

TEST(Integrators, SnapshotRestoreReproducesBitForBitWithRos34pw2) {
  expectSnapshotRestoreBitForBit(IntegratorType::Ros34pw2);
}

TEST(Integrators, CountersAreExposed) {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  auto p = makePlant(cfg);
  placeStanding(*p, cfg);
  Simulation sim(*p, cfg.integrator);
  sim.runUntil(0.05);
  const SimulationCounters c = sim.counters();
  EXPECT_EQ(c.ticks, 50);
  EXPECT_GE(c.steps, 50);  // at least one step per tick (stop time every tick)
  EXPECT_GT(c.rhs_evals, c.steps / 2);
  EXPECT_GT(c.jacobian_evals, 0);
  EXPECT_EQ(c.rhs_evals_jacobian, 0);  // analytic Jacobian: no difference quotients
  EXPECT_EQ(c.reinits, 0);             // stop times, not re-initialisation, at ticks
}

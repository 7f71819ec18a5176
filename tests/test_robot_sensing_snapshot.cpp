// Snapshots of the robot-sensing loop: the sensor model, the estimator and the actuator model's
// delay line are part of the snapshot, so a restored run continues the sensed run that went on
// after the snapshot, bit for bit, and every trial restored from one snapshot is that same run (the
// ILC trainer's iterations). Checked on each piece alone (a copy restored from a saved state draws
// and estimates what the original does from there on) and on the whole loop around the simulator
// (CF-CIC as the trainer runs it, and the QP, whose dynamics model is evaluated at the estimate).
#include "bruce/common/state_buffer.hpp"
#include "bruce/model/actuator_model.hpp"
#include "bruce/model/plant_tree.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/sensor_model.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>

using namespace bruce;

namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::vector<double> packetValues(const estimation::SensorPacket& p) {
  std::vector<double> v(p.motor_pos.begin(), p.motor_pos.end());
  v.insert(v.end(), p.motor_vel.begin(), p.motor_vel.end());
  v.insert(v.end(), p.motor_torque.begin(), p.motor_torque.end());
  for (int i = 0; i < 3; ++i) v.push_back(p.gyro_B[i]), v.push_back(p.accel_B[i]);
  for (int i = 0; i < 4; ++i) v.push_back(p.imu_quat_W.coeffs()[i]);
  for (bool s : p.foot_switch) v.push_back(s ? 1.0 : 0.0);
  return v;
}

// A truth that moves: the settled robot's observation with its base swaying and its contacts
// loading and unloading (so the accelerometer, the IMU filter and the chatter all have work).
struct MovingTruth {
  test::StandingRobot robot;
  Observation base;
  MovingTruth() {
    robot.settle(nullptr, 0.0);
    base = robot.sim->observation();
  }
  Observation at(int k) const {
    Observation o = base;
    const double t = 1e-3 * k;
    o.t = t;
    o.base_vel_W += Eigen::Vector3d(0.05 * std::sin(9 * t), 0.02 * std::cos(5 * t), 0.0);
    o.base_omega_W += Eigen::Vector3d(0.1 * std::sin(7 * t), 0.0, 0.05);
    for (Eigen::Index i = 0; i < o.motor_pos.size(); ++i) o.motor_pos[i] += 0.01 * std::sin(3 * t + i);
    for (std::size_t c = 0; c < kNumContacts; ++c)
      o.contact_force_W[c].z() = (k / 7 + static_cast<int>(c)) % 3 == 0 ? 0.0 : 10.0;
    return o;
  }
};

}  // namespace

TEST(StateBuffer, ReadsBackWhatWasWrittenAndRefusesToReadPastTheEnd) {
  std::vector<double> s;
  StateWriter w(s);
  const Eigen::Matrix<double, 2, 3> m =
      (Eigen::Matrix<double, 2, 3>() << 1, 2, 3, 4, 5, 6.25e-300).finished();
  w.put(m);
  w.put(true);
  w.put(-7);
  w.put(std::array<double, 2>{0.1, -0.0});
  StateReader r(s);
  Eigen::Matrix<double, 2, 3> m2;
  bool b = false;
  int i = 0;
  std::array<double, 2> a{};
  ASSERT_TRUE(r.get(m2) && r.get(b) && r.get(i) && r.get(a));
  EXPECT_EQ(m2, m);
  EXPECT_TRUE(b);
  EXPECT_EQ(i, -7);
  EXPECT_EQ(a[0], 0.1);
  EXPECT_TRUE(std::signbit(a[1]));
  EXPECT_EQ(r.remaining(), 0u);
  double extra = 5;
  EXPECT_FALSE(r.get(extra));
  EXPECT_EQ(extra, 5);
  EXPECT_FALSE(r.ok());
}

// A sensor model restored into one of another seed continues the saved one's noises: the normal
// distribution's cached second draw and the generator's position are part of the state (an odd
// number of draws before the save leaves a draw cached).
TEST(RobotSensingSnapshot, SensorModelRestoredDrawsTheSameNoisesAsTheOriginal) {
  const MovingTruth truth;
  const model::SensingParams sp;
  const Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(truth.base.motor_pos.size(), -2.0, 3.0);
  scenario::SensorModel a(sp.sensors, 11), b(sp.sensors, 99);
  estimation::SensorPacket pa, pb;
  for (int k = 0; k < 37; ++k) a.measure(truth.at(k), tau, pa);
  std::vector<double> s;
  StateWriter w(s);
  a.saveState(w);
  StateReader r(s);
  ASSERT_TRUE(b.restoreState(r));
  EXPECT_EQ(r.remaining(), 0u);
  for (int k = 37; k < 300; ++k) {
    a.measure(truth.at(k), tau, pa);
    b.measure(truth.at(k), tau, pb);
    ASSERT_TRUE(sameBits(packetValues(pa), packetValues(pb))) << "tick " << k;
  }
  // A truncated state is refused.
  scenario::SensorModel c(sp.sensors, 1);
  StateReader cut(s.data(), s.data() + s.size() / 2);
  EXPECT_FALSE(c.restoreState(cut));
}

// The estimator restored from a saved state (into one started on another packet) estimates what the
// original does from there on; the actuator model's delay line likewise.
TEST(RobotSensingSnapshot, EstimatorAndActuatorModelRestoredContinueTheOriginal) {
  const MovingTruth truth;
  const model::SensingParams sp;
  model::Plant& plant = *truth.robot.plant;
  const estimation::EstimatorOptions eo = scenario::estimatorOptionsFor(plant, sp.sensors);
  const RobotTree tree = model::describeTree(plant);
  estimation::StateEstimator ea(tree, eo), eb(tree, eo);
  model::ActuatorModel aa(sp.actuators, plant.actuatorNames()), ab(sp.actuators, plant.actuatorNames());
  scenario::SensorModel sensor(sp.sensors, 5);
  const int na = plant.numActuators();
  // Zero-initialised: the first tick measures the torque applied before any command (none).
  Eigen::VectorXd cmd = Eigen::VectorXd::Zero(na), ta = Eigen::VectorXd::Zero(na), tb = ta;
  estimation::SensorPacket p;
  Observation oa = ea.makeObservation(), ob = eb.makeObservation();
  const auto command = [&](int k) {
    for (int i = 0; i < na; ++i) cmd[i] = 4.0 * std::sin(0.01 * k * (i + 1));
    return cmd;
  };
  sensor.measure(truth.at(0), Eigen::VectorXd::Zero(na), p);
  ea.reset(p, Eigen::Vector2d::Zero());
  aa.reset(Eigen::VectorXd::Zero(na));
  for (int k = 1; k < 120; ++k) {
    sensor.measure(truth.at(k), ta, p);
    ea.commandAhead(aa.ahead());
    ea.commandApplied(ta);
    ea.step(p, oa);
    aa.apply(command(k), ta);
  }
  std::vector<double> s;
  StateWriter w(s);
  ea.saveState(w);
  aa.saveState(w);
  // eb and ab start elsewhere: the restore must replace all of what they started with.
  eb.reset(p, Eigen::Vector2d(0.3, -0.2));
  ab.reset(Eigen::VectorXd::Constant(na, 1.0));
  StateReader r(s);
  ASSERT_TRUE(eb.restoreState(r));
  ASSERT_TRUE(ab.restoreState(r));
  EXPECT_EQ(r.remaining(), 0u);
  tb = ta;
  for (int k = 120; k < 400; ++k) {
    sensor.measure(truth.at(k), ta, p);
    ea.commandAhead(aa.ahead());
    ea.commandApplied(ta);
    ea.step(p, oa);
    eb.commandAhead(ab.ahead());
    eb.commandApplied(tb);
    eb.step(p, ob);
    aa.apply(command(k), ta);
    ab.apply(command(k), tb);
    ASSERT_TRUE(oa.com_vel_W.allFinite()) << "tick " << k;
    ASSERT_EQ(oa.com_vel_W, ob.com_vel_W) << "tick " << k;
    ASSERT_EQ(oa.base_pos_W, ob.base_pos_W) << "tick " << k;
    ASSERT_EQ(oa.joint_vel, ob.joint_vel) << "tick " << k;
    ASSERT_EQ(ea.filter().covariance(), eb.filter().covariance()) << "tick " << k;
    ASSERT_EQ(ta, tb) << "tick " << k;
  }
}

namespace {

// The robot under the sensed loop: settled under the oracle PD, the loop takes over (as the
// trainer does), then `warmup` [s], the snapshot, a push 30 ms later.
struct SensedStanding : test::SensedStandingRobot {
  model::Snapshot snap;
  explicit SensedStanding(const std::string& controller, double warmup = 0.1) : SensedStandingRobot(3) {
    takeOver(controller, robot.settleUnderPd(0.3), warmup);
    snap = robot.sim->snapshot();
    model::PushParams push = robot.cfg.push;
    push.enabled = true;
    push.count = 1;
    push.start = snap.t + 0.03;
    robot.plant->setPush(push);
  }
  // Per tick: the truth's state, the estimate's CoM and CoM rate (what the ILC trigger reads), the
  // torques applied.
  std::vector<double> run(double seconds) {
    std::vector<double> out;
    const scenario::RobotSensingController* loop = sensed->robot();
    const auto record = [&](const Eigen::VectorXd& tau) {
      const Eigen::VectorXd& y = robot.plant->state();
      out.insert(out.end(), y.data(), y.data() + y.size());
      const Observation& e = loop->estimate();
      for (int i = 0; i < 3; ++i) out.push_back(e.com_W[i]), out.push_back(e.com_vel_W[i]);
      out.insert(out.end(), tau.data(), tau.data() + tau.size());
    };
    record(robot.plant->motorTorques());  // at the snapshot's tick, before the first compute
    robot.sim->runUntil(robot.sim->time() + seconds,
                        [&](const Observation&, const Eigen::VectorXd& tau) { record(tau); });
    return out;
  }
};

}  // namespace

TEST(RobotSensingSnapshot, CicTrialsRestoredFromOneSnapshotContinueTheSensedRun) {
  SensedStanding s("cic");
  ASSERT_NE(s.sensed->robot(), nullptr);
  const std::vector<double> went_on = s.run(0.12);  // the run that continued after the snapshot
  s.robot.sim->restore(s.snap);
  const std::vector<double> first = s.run(0.12);
  s.robot.sim->restore(s.snap);
  const std::vector<double> second = s.run(0.12);
  EXPECT_TRUE(sameBits(went_on, first));
  EXPECT_TRUE(sameBits(first, second));

  // What the snapshot held before (the inner controller's state alone; the sensors re-seeded and
  // the estimator restarted from the truth at the restore) is a different run: this test can fail.
  const std::vector<double> inner = s.inner->saveState();
  model::Snapshot old = s.snap;
  old.controller_state = inner;
  s.robot.sim->restore(old);
  const std::vector<double> restarted = s.run(0.12);
  EXPECT_FALSE(sameBits(went_on, restarted));
}

TEST(RobotSensingSnapshot, QpWithItsDynamicsModelContinuesTheSensedRun) {
  SensedStanding s("qp", 0.05);
  const std::vector<double> went_on = s.run(0.08);
  s.robot.sim->restore(s.snap);
  const std::vector<double> restored = s.run(0.08);
  EXPECT_TRUE(sameBits(went_on, restored));
}

TEST(RobotSensingSnapshot, AStateOfAnotherLoopIsRefusedWithAClearError) {
  SensedStanding s("cic", 0.02);
  model::Snapshot bad = s.snap;
  bad.controller_state.insert(bad.controller_state.end() - 1, 0.0);  // one value too many
  bad.controller_state.back() += 1;                                  // its size field follows
  try {
    s.robot.sim->restore(bad);
    FAIL() << "restore accepted a state of another layout";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot sensing: snapshot state"), std::string::npos) << e.what();
  }
}

#pragma once
// The two robots the tests and the benches start from, set up in one place:
//   StandingRobot  the robot of a run configuration (default data/configs/stand_push.yaml) in its
//                  configured stance on the ground, the configured push on or off, settled by the
//                  scenario layer's settled-snapshot step (scenario/run.hpp): under the caller's
//                  controller (settle(): the simulation continues from there) or as the commands
//                  hand over to theirs (settleUnderPd(): verify's and the ILC trainer's snapshot);
//   SensedStandingRobot  the StandingRobot under a controller behind robot sensing (the sensor
//                  model, the estimator and the actuator model in the loop), taking over from a
//                  settled state as the ILC trainer does;
//   HangingRobot   the robot of a plant file (default data/bruce/plant.yaml) on a fixed base,
//                  contacts off, at rest in a pose (legs straight and the held joints at their
//                  servos' positions unless told otherwise).
#include "bruce/common/controller.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"
#include "test_support.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace bruce::test {

struct StandingRobot {
  scenario::SimConfig cfg;
  std::unique_ptr<model::Plant> plant;
  std::unique_ptr<model::Simulation> sim;  ///< after settle(): the running simulation
  model::Snapshot snapshot;                ///< after settle() or settleUnderPd()

  /// The plant in the configured stance (placeStanding), at rest; `push` false: the configured push
  /// disabled, true: kept as configured.
  explicit StandingRobot(bool push = false, const std::string& config = standConfig())
      : cfg(scenario::loadSimConfig(config)) {
    if (!push) cfg.push.enabled = false;
    plant = scenario::makePlant(cfg);
    scenario::placeStanding(*plant, cfg);
  }

  /// A simulation at `control_dt` on the configured integrator under `controller` (nullptr: zero
  /// torques), settled `duration` [s] with the configured damping on every speed (cfg.settle when
  /// negative; 0: only started), and the snapshot there. The simulation continues from it.
  model::Simulation& settle(Controller* controller, double duration = -1, double control_dt = 1e-3) {
    sim = std::make_unique<model::Simulation>(*plant, cfg.integrator, control_dt);
    sim->setController(controller);
    const double d = duration < 0 ? cfg.settle : duration;
    if (d > 0)
      snapshot = scenario::settledSnapshot(*sim, d, cfg.settle_damping);
    else
      sim->start();
    return *sim;
  }

  /// The commands' hand-over state (scenario::settledSnapshot): `duration` [s] under the configured
  /// joint PD with the configured damping, push cleared, at the configured control period; the plant
  /// is left at the snapshot.
  const model::Snapshot& settleUnderPd(double duration) {
    snapshot = scenario::settledSnapshot(*plant, cfg, duration);
    return snapshot;
  }
};

struct SensedStandingRobot {
  StandingRobot robot{true};
  std::unique_ptr<Controller> inner;                   ///< after takeOver(): the controller by name
  std::unique_ptr<scenario::SensedController> sensed;  ///< after takeOver(): `inner` behind the loop

  /// Robot sensing with the noises' seed `seed`: the plant rebuilt for it (scenario::makePlant), in
  /// the configured stance, the push cleared.
  explicit SensedStandingRobot(unsigned long seed) {
    robot.cfg.sensing.mode = "robot";
    robot.cfg.sensing.seed = seed;
    robot.plant = scenario::makePlant(robot.cfg);
    scenario::placeStanding(*robot.plant, robot.cfg);
    scenario::clearPush(*robot.plant);
  }

  /// The simulation at the configured control period under `controller` behind the sensed loop,
  /// restored to `settled` without its controller state (the loop starts from the truth), then
  /// `warmup` [s] run. The simulation continues from there.
  void takeOver(const std::string& controller, model::Snapshot settled, double warmup) {
    robot.sim = std::make_unique<model::Simulation>(*robot.plant, robot.cfg.integrator, robot.cfg.control_dt);
    inner = scenario::makeController(controller, robot.cfg);
    sensed = std::make_unique<scenario::SensedController>(robot.cfg, *robot.plant, inner.get());
    robot.sim->setController(sensed->get());
    settled.controller_state.clear();
    robot.sim->restore(settled);
    robot.sim->runUntil(robot.sim->time() + warmup);
  }
};

struct HangingRobot {
  model::PlantParams params;
  std::unique_ptr<model::Plant> plant;

  /// `p` with a fixed base at p.fixed_base_position and the contacts off.
  explicit HangingRobot(model::PlantParams p = model::loadPlantParams(plantYaml())) : params(std::move(p)) {
    params.floating_base = false;
    params.contact.enabled = false;
    plant = std::make_unique<model::Plant>(urdf(), params);
    setPose(restPose());
  }
  /// Legs straight down, every held joint at its servo's hold position (URDF joint order).
  Eigen::VectorXd restPose() const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(plant->numJoints());
    for (const auto& j : params.joints)
      if (j.mode == model::JointMode::Held) q[plant->jointIndex(j.name)] = j.hold_position;
    return q;
  }
  /// At rest in `joint_pos`, motors on their links.
  void setPose(const Eigen::VectorXd& joint_pos) {
    plant->setPose(joint_pos, params.fixed_base_position, Eigen::Vector3d::Zero());
  }
};

/// Wraps a controller and records the wall time of each compute() [us] into a buffer reserved up
/// front (nothing is allocated inside compute() while it fits; later calls are not recorded).
class TimedController final : public Controller {
 public:
  explicit TimedController(Controller& c, std::size_t capacity = 1 << 16) : c_(c) { us.reserve(capacity); }
  void reset(const Observation& o) override { c_.reset(o); }
  void compute(const Observation& o, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    const auto t0 = std::chrono::steady_clock::now();
    c_.compute(o, tau);
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  const char* name() const noexcept override { return c_.name(); }
  bool needsDynamics() const noexcept override { return c_.needsDynamics(); }
  std::vector<double> us;

 private:
  Controller& c_;
};

/// df/dy of the plant's right-hand side at y by central differences (step 1e-7 max(1, |y_j|)),
/// column-major n x n: the reference the analytic Jacobian (Plant::approximateJacobian) is tested
/// against.
inline Eigen::MatrixXd differenceJacobian(model::Plant& p, const Eigen::VectorXd& y, double t = 0.0) {
  const int n = p.stateSize();
  Eigen::MatrixXd J(n, n);
  Eigen::VectorXd f1(n), f2(n);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-7 * std::max(1.0, std::abs(y[j]));
    Eigen::VectorXd a = y, b = y;
    a[j] += h;
    b[j] -= h;
    p.rhs(t, a.data(), f1.data());
    p.rhs(t, b.data(), f2.data());
    J.col(j) = (f1 - f2) / (2 * h);
  }
  return J;
}

}  // namespace bruce::test

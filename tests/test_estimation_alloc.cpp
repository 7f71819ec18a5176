// The robot-sensing tick allocates nothing: the state estimator's step, the sensor model and the
// actuator model, once their workspaces exist.
#include "alloc_counter.hpp"
#include "bruce/estimation/state_estimator.hpp"
#include "bruce/model/actuator_model.hpp"
#include "bruce/model/plant_tree.hpp"
#include "bruce/model/robot_sensing.hpp"
#include "bruce/model/sensor_model.hpp"
#include "fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace bruce;

TEST(EstimationAlloc, RobotSensingTickAllocatesNothing) {
  if (!test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under the sanitizer";
  test::StandingRobot robot(/*push=*/true);
  auto& plant = robot.plant;
  Observation truth = plant->makeObservation();
  plant->observe(truth);
  const RobotTree tree = model::describeTree(*plant);
  estimation::StateEstimator est(tree, model::estimatorOptionsFor(*plant));
  model::SensorModel sensor(model::SensorParams{}, 1);
  model::ActuatorModel act(model::ActuatorModelParams{}, plant->actuatorNames());
  Observation o = est.makeObservation();
  estimation::SensorPacket pk;
  Eigen::VectorXd cmd = Eigen::VectorXd::Constant(plant->numActuators(), 0.5), applied(plant->numActuators());
  sensor.measure(truth, applied, pk);
  est.reset(pk, Eigen::Vector2d::Zero());
  act.reset(cmd);
  const long before = test::allocations();
  for (int i = 0; i < 100; ++i) {
    truth.t = i * 1e-3;
    // a touch-down halfway exercises the switches' chatter and the stance changes
    for (auto& f : truth.contact_force_W) f.z() = i < 50 ? 0.0 : 10.0;
    act.apply(cmd, applied);
    sensor.measure(truth, applied, pk);
    est.step(pk, o);
  }
  EXPECT_EQ(test::allocations() - before, 0);
}

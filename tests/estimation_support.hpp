#pragma once
// Building the robot-sensing pieces (tree, estimator options, sensor model) for tests, from a plant.
#include "bruce/estimation/state_estimator.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_tree.hpp"

namespace bruce::test {

/// The estimator's options for this plant: stiffness K per actuator, servo goals of the arms.
inline estimation::EstimatorOptions estimatorOptionsFor(const model::Plant& plant) {
  estimation::EstimatorOptions o;
  const model::PlantParams& pp = plant.params();
  for (int a = 0; a < estimation::kNumLegActuators && a < plant.numActuators(); ++a) {
    const model::JointParams* j = pp.find(plant.actuatorNames()[static_cast<std::size_t>(a)]);
    o.stiffness[static_cast<std::size_t>(a)] = j && j->mode == model::JointMode::Elastic ? j->stiffness : 0.0;
  }
  o.fixed_joint_pos.assign(static_cast<std::size_t>(plant.numJoints()), 0.0);
  for (int i = 0; i < plant.numJoints(); ++i) {
    const model::JointParams* j = pp.find(plant.jointNames()[static_cast<std::size_t>(i)]);
    if (j && j->mode == model::JointMode::Held)
      o.fixed_joint_pos[static_cast<std::size_t>(i)] = j->hold_position;
  }
  return o;
}

}  // namespace bruce::test

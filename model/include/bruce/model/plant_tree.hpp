#pragma once
// The plant's kinematic tree and masses as plain numbers (bruce::RobotTree), for the state
// estimator, which must not depend on Simbody. Read from the Simbody model the plant built, so
// the estimator's kinematics and the simulator's share one description (the URDF + plant.yaml).
#include "bruce/common/robot_tree.hpp"
#include "bruce/model/plant.hpp"

namespace bruce::model {

/// Requires a floating-base plant whose joints are all revolute (BRUCE). Throws std::invalid_argument
/// otherwise.
RobotTree describeTree(Plant& plant);

}  // namespace bruce::model

#pragma once
// Physical checks on a parsed URDF before the Simbody build: every answer is an InputError naming the
// file and the link or joint (Simbody's own checks throw internal exceptions that name neither).
#include <urdf_model/model.h>

#include <string>

namespace bruce::model {

/// Per link with an <inertial>: finite pose, mass in (0, 1e6] kg, inertia entries finite and at most
/// 1e6 kg m^2, the inertia matrix positive definite and its principal moments satisfying the triangle
/// inequality. Per joint: finite origin and axis, and for a revolute joint finite limits with
/// lower <= upper.
void checkUrdfPhysics(const urdf::ModelInterface& model, const std::string& path);

}  // namespace bruce::model

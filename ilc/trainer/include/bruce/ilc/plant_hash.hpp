#pragma once
// A stable fingerprint of the model parameters a compensation was learned on (docs/ilc.md,
// "Model hash"): FNV-1a 64 over a canonical text serialisation of PlantParams.
//
// Canonical text (version tag first, one line per item, '\n' line ends, numbers as C99 hexfloat
// "%a" so that equal doubles give equal text on every platform and no rounding hides a change):
//   bruce-plant-hash-v2
//   gravity <g>
//   floating_base <0|1>
//   fixed_base_position <x> <y> <z>
//   joint <name> <mode> <stiffness> <link_damping> <motor_inertia> <motor_damping> <torque_limit>
//         <hold_position> <hold_kp> <hold_kd> <motor_coulomb> <motor_coulomb_velocity>
//                                                                (one line; joints sorted by name)
//   actuators <name> <name> ...                                  (controller order, as given)
//   contact <enabled 0|1> <stiffness> <exponent> <dissipation> <friction> <slip_velocity> <ground_height>
//   point <name> <frame> <x> <y> <z>                             (the four points, as given)
// PlantParams::source (the file name) is not part of it: the same parameters read from two
// files hash equal. A new parameter field must be added here (and the version tag bumped).
#include "bruce/model/plant_params.hpp"

#include <cstdint>
#include <string>

namespace bruce::ilc {

std::string canonicalPlantText(const model::PlantParams& p);
std::uint64_t fnv1a64(const std::string& s);
/// "fnv1a64:" + 16 lower-case hex digits of fnv1a64(canonicalPlantText(p)).
std::string plantHash(const model::PlantParams& p);

/// The standing plant with every elastic joint taken from `identified` (read from `identified_file`,
/// e.g. bruce identify's plant.yaml from a hanging log): each elastic joint of `standing` must be
/// an elastic joint there (else bruce::InputError naming the file, field "joints", and every
/// missing joint); the whole joint entry is copied (so new per-joint parameters come along) except
/// the torque limit (the standing robot's motor drivers, not identified). Base, contacts, held
/// arms and actuators stay the standing plant's.
model::PlantParams withElasticJoints(const model::PlantParams& standing, const model::PlantParams& identified,
                                     const std::string& identified_file);

}  // namespace bruce::ilc

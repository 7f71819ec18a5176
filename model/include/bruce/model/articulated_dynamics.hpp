#pragma once
// The rigid-body dynamics terms of an Observation (mass matrix, bias forces, J_dot u of the contact
// points) from the plant's articulated-body model on Eigen (model/src/plant_aba.cpp), a fast path
// beside Plant::observeDynamics, which asks Simbody: calcM is O(n^2) there and its realisation to
// the Dynamics stage evaluates every force, none of which these terms need.
//
//   mass matrix: the composite-rigid-body algorithm; bias C(q, u) - g(q): recursive Newton-Euler at
//   u_dot = 0 with gravity as the only applied force (Simbody's residual force with gravity);
//   J_dot u: the contact stations' accelerations from the same recursion.
//   (Featherstone, Rigid Body Dynamics Algorithms, Springer 2008, sec. 5.3 and 6.2.)
//
// Equal to Plant::observeDynamics to rounding, not bit for bit (tests/test_plant_articulated_dynamics.cpp).
#include "bruce/common/observation.hpp"
#include "bruce/model/plant.hpp"

namespace bruce::model {

/// Fills obs.mass_matrix, obs.bias and obs.contact_bias_acc_W at the plant's current state and sets
/// obs.has_dynamics. Falls back to plant.observeDynamics(obs) when !plant.hasArticulatedRhs().
/// Allocates nothing once obs came from plant.makeObservation().
void observeDynamicsArticulated(Plant& plant, Observation& obs);

}  // namespace bruce::model

#pragma once
// The power the plant's non-conservative forces take out at its current state [W], from the same
// force laws that drive the simulation (model/src/plant.cpp): viscous link damping, the held
// joints' servo damping, the settle damping, motor viscous and Coulomb friction, and the contacts'
// damping and friction (the contact force's power minus that of its elastic part k d^e, whose
// power is -dU/dt). Without motor torques and push, d Plant::totalEnergy / dt = -total(): a truth
// for the audit's dissipation W that the audit does not compute (tests/test_psc_audit.cpp).
#include "bruce/model/plant.hpp"

namespace bruce::model {

struct Dissipation {
  double link = 0;     ///< link damping N q_dot^2, every joint [W]
  double servo = 0;    ///< held joints' servo damping kd q_dot^2 [W]
  double settle = 0;   ///< settle damping c u^2 on every generalised speed [W]
  double motor = 0;    ///< motor viscous D theta_dot^2 + Coulomb F_c tanh(theta_dot / v_s) theta_dot [W]
  double contact = 0;  ///< contact damping and friction [W]
  double total() const { return link + servo + settle + motor + contact; }
};

/// At the plant's current state (realizes it to velocity); allocates nothing.
Dissipation dissipatedPower(Plant& plant);

}  // namespace bruce::model

#include "bruce/model/dissipation.hpp"

#include "plant_impl.hpp"

#include <cmath>

namespace bruce::model {

Dissipation dissipatedPower(Plant& plant) {
  Plant::Impl& P = plant.impl();
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);
  const SimTK::Vector& u = s.getU();
  Dissipation d;
  for (const JointInfo& j : P.joints) {
    const double uj = u[j.u];
    d.link += j.par.link_damping * uj * uj;
    if (j.par.mode == JointMode::Held) d.servo += j.par.hold_kd * uj * uj;
    if (j.elastic >= 0) {
      const double w = s.getZ()[P.z_offset + 2 * j.elastic + 1];
      d.motor += j.par.motor_damping * w * w;
      if (j.par.motor_coulomb > 0 || j.par.motor_static_friction > 0)
        d.motor += motorDryFriction(j.par, w) * w;
    }
  }
  if (P.settle_damping > 0)
    for (int i = 0; i < P.nu; ++i) d.settle += P.settle_damping * u[i] * u[i];
  if (P.law.enabled)
    for (const ContactInfo& c : P.contacts) {
      const SimTK::MobilizedBody& b = P.mobod(c.mobod);
      const Eigen::Vector3d p = toE(b.findStationLocationInGround(s, c.station));
      const Eigen::Vector3d v = toE(b.findStationVelocityInGround(s, c.station));
      const double depth = P.law.ground - p.z();
      if (depth <= 0) continue;
      // The elastic part k d^e along +z has power -dU/dt; whatever else the force does is lost.
      d.contact += P.law.k * std::pow(depth, P.law.e) * v.z() - P.law.force(p, v).dot(v);
    }
  return d;
}

}  // namespace bruce::model

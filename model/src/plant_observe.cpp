// Plant: what the controllers and reports read - the observation (and its dynamics terms),
// energy, input power, CoM, link poses, the mass matrix and inverse dynamics.
#include "plant_impl.hpp"

#include "bruce/common/error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace bruce::model {

Observation Plant::makeObservation() {
  Observation o;
  const Eigen::Index nj = numJoints(), na = numActuators();
  o.joint_pos.setZero(nj);
  o.joint_vel.setZero(nj);
  o.motor_pos.setZero(na);
  o.motor_vel.setZero(na);
  o.actuator_joint.resize(na);
  o.actuator_u.resize(na);
  for (Eigen::Index a = 0; a < na; ++a) {
    o.actuator_joint[a] = impl_->actuator_joint[static_cast<std::size_t>(a)];
    o.actuator_u[a] = jointUIndex(o.actuator_joint[a]);
  }
  o.u.setZero(nu());
  for (auto& J : o.contact_jacobian) J.setZero(3, nu());
  for (auto& v : o.contact_pos_W) v.setZero();
  for (auto& v : o.contact_vel_W) v.setZero();
  for (auto& v : o.contact_force_W) v.setZero();
  o.mass = totalMass();
  o.mass_matrix.setZero(nu(), nu());
  o.bias.setZero(nu());
  for (auto& v : o.contact_bias_acc_W) v.setZero();
  observe(o);
  return o;
}

void Plant::observe(Observation& o) {
  Impl& P = *impl_;
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);
  o.t = s.getTime();
  o.has_dynamics = false;  // observeDynamics() refreshes M, bias and J_dot u
  const SimTK::MobilizedBody& base = P.mobod(P.base);
  const SimTK::Transform& X = base.getBodyTransform(s);
  o.base_pos_W = toE(X.p());
  o.base_R_W = toE(X.R());
  o.base_quat_W = Eigen::Quaterniond(o.base_R_W);
  o.base_omega_W = toE(base.getBodyAngularVelocity(s));
  o.base_vel_W = toE(base.getBodyOriginVelocity(s));
  o.com_W = toE(P.matter.calcSystemMassCenterLocationInGround(s));
  o.com_vel_W = toE(P.matter.calcSystemMassCenterVelocityInGround(s));
  fillJointObservation(P, o, s.getQ(), s.getU(), s.getZ());
  P.matter.calcStationJacobian(s, P.jac_bodies, P.jac_stations, P.JS_sim);
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
    const SimTK::MobilizedBody& b = P.mobod(c.mobod);
    auto& pk = o.contact_pos_W[static_cast<std::size_t>(k)];
    auto& vk = o.contact_vel_W[static_cast<std::size_t>(k)];
    pk = toE(b.findStationLocationInGround(s, c.station));
    vk = toE(b.findStationVelocityInGround(s, c.station));
    o.contact_force_W[static_cast<std::size_t>(k)] = P.law.force(pk, vk);
    auto& Jk = o.contact_jacobian[static_cast<std::size_t>(k)];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < P.nu; ++j) Jk(i, j) = P.JS_sim(3 * k + i, j);
  }
  o.normal_force_total = 0;
  for (const auto& f : o.contact_force_W) o.normal_force_total += f.z();
  o.zmp_valid = zmpFromContactForces(o.contact_pos_W, o.contact_force_W, o.zmp_W,
                                     0.02 * P.total_mass * P.params.gravity);
}

void Plant::observeDynamics(Observation& o) {
  Impl& P = *impl_;
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Dynamics);
  P.matter.calcM(s, P.M_sim);
  for (int i = 0; i < P.nu; ++i)
    for (int j = 0; j < P.nu; ++j) o.mass_matrix(i, j) = P.M_sim(i, j);
  // residual = M 0 + C(q, u) - f_gravity = bias.
  if (P.gravity)
    P.matter.calcResidualForceIgnoringConstraints(s, P.zero_mobility, P.gravity->getBodyForces(s),
                                                  P.zero_udot, P.residual);
  else {
    SimTK::Vector_<SimTK::SpatialVec> none(P.matter.getNumBodies(),
                                           SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    P.matter.calcResidualForceIgnoringConstraints(s, P.zero_mobility, none, P.zero_udot, P.residual);
  }
  for (int i = 0; i < P.nu; ++i) o.bias[i] = P.residual[i];
  P.matter.calcBiasForStationJacobian(s, P.jac_bodies, P.jac_stations, P.jdotu);
  for (int k = 0; k < kNumContacts; ++k) o.contact_bias_acc_W[static_cast<std::size_t>(k)] = toE(P.jdotu[k]);
  o.has_dynamics = true;
}

double Plant::totalEnergy() {
  Impl& P = *impl_;
  P.system.realize(P.state, SimTK::Stage::Dynamics);
  double e = P.system.calcEnergy(P.state);
  const SimTK::Vector& z = P.state.getZ();
  for (const JointInfo& j : P.joints)
    if (j.elastic >= 0) {
      const double w = z[P.z_offset + 2 * j.elastic + 1];
      e += 0.5 * j.par.motor_inertia * w * w;
    }
  return e;
}

double Plant::inputPower() {
  Impl& P = *impl_;
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);
  const SimTK::Vector& u = s.getU();
  const SimTK::Vector& z = s.getZ();
  double pw = 0;
  for (std::size_t a = 0; a < P.actuator_joint.size(); ++a) {
    const JointInfo& j = P.joints[static_cast<std::size_t>(P.actuator_joint[a])];
    const double rate = j.elastic >= 0 ? z[P.z_offset + 2 * j.elastic + 1] : u[j.u];
    pw += P.tau[static_cast<Eigen::Index>(a)] * rate;
  }
  const Eigen::Vector3d f = P.push.forceAt(s.getTime());
  if (f.squaredNorm() > 0)
    pw += f.dot(toE(P.mobod(P.push_body).findStationVelocityInGround(s, P.push_station)));
  return pw;
}

Eigen::Vector3d Plant::pushPointVelocity() {
  Impl& P = *impl_;
  if (!P.push.enabled) return Eigen::Vector3d::Zero();
  P.system.realize(P.state, SimTK::Stage::Velocity);
  return toE(P.mobod(P.push_body).findStationVelocityInGround(P.state, P.push_station));
}

Eigen::Vector3d Plant::com() {
  impl_->system.realize(impl_->state, SimTK::Stage::Position);
  return toE(impl_->matter.calcSystemMassCenterLocationInGround(impl_->state));
}

std::vector<LinkPose> Plant::linkPoses() {
  Impl& P = *impl_;
  P.system.realize(P.state, SimTK::Stage::Position);
  std::vector<LinkPose> out;
  for (const auto& [name, fr] : P.frames) {
    const SimTK::Transform X = P.mobod(fr.first).getBodyTransform(P.state) * fr.second;
    out.push_back({name, toE(X.p()), toE(X.R())});
  }
  return out;
}

Eigen::MatrixXd Plant::massMatrix() {
  Impl& P = *impl_;
  P.system.realize(P.state, SimTK::Stage::Position);
  P.matter.calcM(P.state, P.M_sim);
  Eigen::MatrixXd M(P.nu, P.nu);
  for (int i = 0; i < P.nu; ++i)
    for (int j = 0; j < P.nu; ++j) M(i, j) = P.M_sim(i, j);
  return M;
}

void Plant::inverseDynamics(const Eigen::VectorXd& joint_pos, const Eigen::VectorXd& joint_vel,
                            const Eigen::VectorXd& joint_acc, Eigen::VectorXd& joint_tau) {
  Impl& P = *impl_;
  if (P.params.floating_base)
    throw std::invalid_argument("Plant::inverseDynamics: only for a fixed base (floating_base: false)");
  const Eigen::Index nj = numJoints();
  if (joint_pos.size() != nj || joint_vel.size() != nj || joint_acc.size() != nj)
    throw std::invalid_argument("Plant::inverseDynamics: wrong size");
  SimTK::State& s = P.state;
  SimTK::Vector udot(P.nu, 0.0), residual(P.nu, 0.0);
  for (std::size_t i = 0; i < P.joints.size(); ++i) {
    const JointInfo& j = P.joints[i];
    const auto k = static_cast<Eigen::Index>(i);
    s.updQ()[j.q] = joint_pos[k];
    s.updU()[j.u] = joint_vel[k];
    udot[j.u] = joint_acc[k];
  }
  P.system.realize(s, SimTK::Stage::Velocity);
  if (P.gravity) {
    P.matter.calcResidualForceIgnoringConstraints(s, P.zero_mobility, P.gravity->getBodyForces(s), udot,
                                                  residual);
  } else {
    SimTK::Vector_<SimTK::SpatialVec> none(P.matter.getNumBodies(),
                                           SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    P.matter.calcResidualForceIgnoringConstraints(s, P.zero_mobility, none, udot, residual);
  }
  joint_tau.resize(nj);
  for (std::size_t i = 0; i < P.joints.size(); ++i)
    joint_tau[static_cast<Eigen::Index>(i)] = residual[P.joints[i].u];
}

}  // namespace bruce::model

#include "plant_impl.hpp"

#include "bruce/common/error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace bruce::model {

namespace {
inline Eigen::Vector3d toE(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
inline Eigen::Matrix3d toE(const SimTK::Rotation& R) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R.asMat33()(i, j);
  return m;
}
}  // namespace

Plant::Plant(const std::string& urdf_path, const PlantParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->urdf_path = urdf_path;
  impl_->params = params;
  impl_->build();
  setPush(impl_->push);
}

Plant::~Plant() { delete impl_->gravity; }

int Plant::nq() const { return impl_->nq; }
int Plant::nu() const { return impl_->nu; }
int Plant::nz() const { return impl_->nz; }
int Plant::numJoints() const { return static_cast<int>(impl_->joints.size()); }
int Plant::numActuators() const { return static_cast<int>(impl_->actuator_joint.size()); }
const std::vector<std::string>& Plant::jointNames() const { return impl_->joint_names; }
const std::vector<std::string>& Plant::actuatorNames() const { return impl_->actuator_names; }
int Plant::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->joint_names.size(); ++i)
    if (impl_->joint_names[i] == name) return static_cast<int>(i);
  return -1;
}
int Plant::jointQIndex(int j) const { return impl_->joints.at(static_cast<std::size_t>(j)).q; }
int Plant::jointUIndex(int j) const { return impl_->joints.at(static_cast<std::size_t>(j)).u; }
bool Plant::floatingBase() const { return impl_->params.floating_base; }
double Plant::totalMass() const { return impl_->total_mass; }
const PlantParams& Plant::params() const { return impl_->params; }
const std::string& Plant::urdfPath() const { return impl_->urdf_path; }

double Plant::time() const { return impl_->state.getTime(); }
void Plant::setTime(double t) { impl_->state.setTime(t); }

Eigen::VectorXd Plant::state() const {
  const SimTK::Vector& Y = impl_->state.getY();
  Eigen::VectorXd y(stateSize());
  for (int i = 0; i < stateSize(); ++i) y[i] = Y[i];
  return y;
}

void Plant::setState(const Eigen::VectorXd& y) {
  if (y.size() != stateSize()) throw std::invalid_argument("Plant::setState: wrong size");
  impl_->setY(impl_->state.getTime(), y.data());
}

void Plant::setPose(const Eigen::VectorXd& joint_pos, const Eigen::Vector3d& base_pos_W,
                    const Eigen::Vector3d& rpy) {
  Impl& P = *impl_;
  if (joint_pos.size() != numJoints()) throw std::invalid_argument("Plant::setPose: wrong size");
  SimTK::State& s = P.state;
  s.updQ() = 0;
  s.updU() = 0;
  if (P.nz) s.updZ() = 0;
  if (P.params.floating_base) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    SimTK::Mat33 Rm;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rm(i, j) = R(i, j);
    const SimTK::Transform X(SimTK::Rotation(Rm, true),
                             SimTK::Vec3(base_pos_W.x(), base_pos_W.y(), base_pos_W.z()));
    P.matter.getMobilizedBody(P.base).setQToFitTransform(s, X);
  }
  for (std::size_t i = 0; i < P.joints.size(); ++i) {
    const JointInfo& j = P.joints[i];
    s.updQ()[j.q] = joint_pos[static_cast<Eigen::Index>(i)];
    if (j.elastic >= 0) s.updZ()[P.z_offset + 2 * j.elastic] = joint_pos[static_cast<Eigen::Index>(i)];
  }
  P.system.realize(s, SimTK::Stage::Position);
}

double Plant::standingBaseHeight(const Eigen::VectorXd& joint_pos, const Eigen::Vector3d& rpy) {
  Impl& P = *impl_;
  setPose(joint_pos, Eigen::Vector3d::Zero(), rpy);
  double zmin = 1e9;
  for (const ContactInfo& c : P.contacts)
    zmin = std::min(zmin, P.mobod(c.mobod).findStationLocationInGround(P.state, c.station)[2]);
  const double per_point = P.total_mass * P.params.gravity / kNumContacts;
  const double pen = std::pow(per_point / P.params.contact.stiffness, 1.0 / P.params.contact.exponent);
  return P.params.contact.ground_height - zmin - pen;
}

Eigen::VectorXd Plant::stancePose(double com_height) const {
  // Newton on (h, k): CoM x over the midpoint of the four sole points, CoM z - sole z = target.
  Impl& P = *impl_;
  const int hp[2] = {jointIndex("hip_pitch_r"), jointIndex("hip_pitch_l")};
  const int kn[2] = {jointIndex("knee_pitch_r"), jointIndex("knee_pitch_l")};
  const int an[2] = {jointIndex("ankle_pitch_r"), jointIndex("ankle_pitch_l")};
  for (int i = 0; i < 2; ++i)
    if (hp[i] < 0 || kn[i] < 0 || an[i] < 0)
      throw InputError(P.urdf_path, "joints",
                       "stancePose needs hip_pitch_*, knee_pitch_* and ankle_pitch_* joints");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(const_cast<Plant*>(this)->numJoints());
  for (std::size_t i = 0; i < P.joints.size(); ++i)
    if (P.joints[i].par.mode == JointMode::Held)
      q[static_cast<Eigen::Index>(i)] = P.joints[i].par.hold_position;
  SimTK::State s = P.state;
  auto residual = [&](double h, double k) {
    for (int i = 0; i < 2; ++i) {
      q[hp[i]] = h;
      q[kn[i]] = k;
      q[an[i]] = -(h + k);
    }
    s.updQ() = 0;
    for (std::size_t i = 0; i < P.joints.size(); ++i)
      s.updQ()[P.joints[i].q] = q[static_cast<Eigen::Index>(i)];
    P.system.realize(s, SimTK::Stage::Position);
    const SimTK::Vec3 c = P.matter.calcSystemMassCenterLocationInGround(s);
    SimTK::Vec3 mid(0);
    for (const ContactInfo& ci : P.contacts)
      mid += P.mobod(ci.mobod).findStationLocationInGround(s, ci.station) / 4.0;
    return Eigen::Vector2d(c[0] - mid[0], c[2] - mid[2] - com_height);
  };
  double h = 0.5, k = -1.0;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = residual(h, k);
    if (r.norm() < 1e-12) break;
    const double d = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (residual(h + d, k) - r) / d;
    J.col(1) = (residual(h, k + d) - r) / d;
    const Eigen::Vector2d step = J.fullPivLu().solve(-r);
    h += step[0];
    k += step[1];
  }
  const Eigen::Vector2d r = residual(h, k);
  if (!(r.norm() < 1e-9) || k > 0)
    throw InputError(
        P.params.source, "com_height",
        "no bent-knee stance puts the CoM at that height (residual " + std::to_string(r.norm()) + " m)");
  return q;
}

void Plant::setMotorTorques(const Eigen::VectorXd& tau) {
  Impl& P = *impl_;
  for (Eigen::Index a = 0; a < P.tau.size(); ++a) {
    const double lim =
        P.joints[static_cast<std::size_t>(P.actuator_joint[static_cast<std::size_t>(a)])].par.torque_limit;
    double t = tau[a];
    if (lim > 0) t = std::clamp(t, -lim, lim);
    P.tau[a] = t;
  }
  P.state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

const Eigen::VectorXd& Plant::motorTorques() const { return impl_->tau; }

void Plant::setPush(const PushParams& push) {
  Impl& P = *impl_;
  auto it = P.frames.find(push.link);
  if (it == P.frames.end())
    throw InputError("", "push.link", "names link '" + push.link + "', which the URDF does not have");
  P.push = push;
  P.push_body = it->second.first;
  P.push_station = it->second.second * SimTK::Vec3(push.point.x(), push.point.y(), push.point.z());
  P.state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

const PushParams& Plant::push() const { return impl_->push; }

void Plant::setSettleDamping(double c) {
  impl_->settle_damping = c;
  impl_->state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

double Plant::settleDamping() const { return impl_->settle_damping; }

int Plant::rhs(double t, const double* y, double* ydot) {
  Impl& P = *impl_;
  const int n = stateSize();
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(y[i])) return 1;
  P.setY(t, y);
  P.system.realize(P.state, SimTK::Stage::Acceleration);
  const SimTK::Vector& Yd = P.state.getYDot();
  for (int i = 0; i < n; ++i) ydot[i] = Yd[i];
  return 0;
}

std::vector<int> Plant::kinematicStates() const {
  std::vector<int> k;
  for (int i = 0; i < nq(); ++i) k.push_back(i);
  for (int i = 0; i < nz(); i += 2) k.push_back(nq() + nu() + i);
  return k;
}

double Plant::absTolScale(int i) const {
  if (i < nq()) return 1.0;
  if (i < nq() + nu()) return 100.0;
  return ((i - nq() - nu()) % 2 == 0) ? 1.0 : 100.0;
}

void Plant::approximateJacobian(double t, const double* y, double* Jout) {
  Impl& P = *impl_;
  const int nq_ = P.nq, nu_ = P.nu, nz_ = P.nz, n = nq_ + nu_ + nz_;
  Eigen::Map<Eigen::MatrixXd> J(Jout, n, n);
  J.setZero();
  P.setY(t, y);
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);

  // dq/dt = N(q) u.
  for (int j = 0; j < nu_; ++j) {
    P.tmp_in.resize(nu_);
    P.tmp_in = 0;
    P.tmp_in[j] = 1;
    P.tmp_out.resize(nq_);
    P.matter.multiplyByN(s, false, P.tmp_in, P.tmp_out);
    for (int i = 0; i < nq_; ++i) P.Nmat(i, j) = P.tmp_out[i];
  }
  for (int j = 0; j < nq_; ++j) {
    P.tmp_in.resize(nq_);
    P.tmp_in = 0;
    P.tmp_in[j] = 1;
    P.tmp_out.resize(nu_);
    P.matter.multiplyByNInv(s, false, P.tmp_in, P.tmp_out);
    for (int i = 0; i < nu_; ++i) P.Ninv(i, j) = P.tmp_out[i];
  }
  J.block(0, nq_, nq_, nu_) = P.Nmat;

  // Stiff generalised-force derivatives.
  P.Kq.setZero();
  P.Ku.setZero();
  P.Kz.setZero();
  const SimTK::Vector& q = s.getQ();
  (void)q;
  for (const JointInfo& j : P.joints) {
    P.Ku(j.u, j.u) -= j.par.link_damping;
    if (j.par.mode == JointMode::Elastic) {
      P.Kq(j.u, j.q) -= j.par.stiffness;
      P.Kz(j.u, 2 * j.elastic) += j.par.stiffness;
    } else if (j.par.mode == JointMode::Held) {
      P.Kq(j.u, j.q) -= j.par.hold_kp;
      P.Ku(j.u, j.u) -= j.par.hold_kd;
    }
  }
  for (int i = 0; i < nu_; ++i) P.Ku(i, i) -= P.settle_damping;
  if (P.law.enabled) {
    P.matter.calcStationJacobian(s, P.jac_bodies, P.jac_stations, P.JS_sim);
    for (int i = 0; i < 3 * kNumContacts; ++i)
      for (int j = 0; j < nu_; ++j) P.Jc(i, j) = P.JS_sim(i, j);
    for (int k = 0; k < kNumContacts; ++k) {
      const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
      const SimTK::MobilizedBody& b = P.mobod(c.mobod);
      const Eigen::Vector3d p = toE(b.findStationLocationInGround(s, c.station));
      const Eigen::Vector3d v = toE(b.findStationVelocityInGround(s, c.station));
      Eigen::Vector3d dfdpz;
      Eigen::Matrix3d dfdv;
      P.law.derivatives(p, v, dfdpz, dfdv);
      if (dfdpz.z() == 0 && dfdv.isZero()) continue;
      const auto Jk = P.Jc.middleRows(3 * k, 3);
      P.Ku.noalias() += Jk.transpose() * dfdv * Jk;
      // d p / d q = J N^-1; only p_z matters for the normal force.
      P.Kq.noalias() += Jk.transpose() * dfdpz * (Jk.row(2) * P.Ninv);
    }
  }
  // Through M^-1.
  P.matter.calcM(s, P.M_sim);
  for (int i = 0; i < nu_; ++i)
    for (int j = 0; j < nu_; ++j) P.M(i, j) = P.M_sim(i, j);
  P.llt.compute(P.M);
  J.block(nq_, 0, nu_, nq_) = P.llt.solve(P.Kq);
  J.block(nq_, nq_, nu_, nu_) = P.llt.solve(P.Ku);
  if (nz_ > 0) J.block(nq_, nq_ + nu_, nu_, nz_) = P.llt.solve(P.Kz.leftCols(nz_));

  // Motor rows.
  for (const JointInfo& j : P.joints) {
    if (j.elastic < 0) continue;
    const int r = nq_ + nu_ + 2 * j.elastic;
    J(r, r + 1) = 1.0;
    J(r + 1, r) = -j.par.stiffness / j.par.motor_inertia;
    J(r + 1, r + 1) = -j.par.motor_damping / j.par.motor_inertia;
    if (j.par.motor_coulomb > 0) {  // d/dw of F_c tanh(w / v_s)
      const double vs = j.par.motor_coulomb_velocity;
      const double th = std::tanh(s.getZ()[P.z_offset + 2 * j.elastic + 1] / vs);
      J(r + 1, r + 1) -= j.par.motor_coulomb * (1 - th * th) / (vs * j.par.motor_inertia);
    }
    J(r + 1, j.q) = j.par.stiffness / j.par.motor_inertia;
  }
}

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
  const SimTK::Vector& q = s.getQ();
  const SimTK::Vector& u = s.getU();
  const SimTK::Vector& z = s.getZ();
  for (std::size_t i = 0; i < P.joints.size(); ++i) {
    o.joint_pos[static_cast<Eigen::Index>(i)] = q[P.joints[i].q];
    o.joint_vel[static_cast<Eigen::Index>(i)] = u[P.joints[i].u];
  }
  for (std::size_t a = 0; a < P.actuator_joint.size(); ++a) {
    const JointInfo& j = P.joints[static_cast<std::size_t>(P.actuator_joint[a])];
    const auto ai = static_cast<Eigen::Index>(a);
    if (j.elastic >= 0) {
      o.motor_pos[ai] = z[P.z_offset + 2 * j.elastic];
      o.motor_vel[ai] = z[P.z_offset + 2 * j.elastic + 1];
    } else {
      o.motor_pos[ai] = q[j.q];
      o.motor_vel[ai] = u[j.u];
    }
  }
  for (int i = 0; i < P.nu; ++i) o.u[i] = u[i];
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

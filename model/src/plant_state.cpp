// Plant: construction, sizes and names, the state and the pose, the inputs (torques, push,
// settle damping) and the right-hand side.
#include "plant_impl.hpp"

#include "bruce/common/error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace bruce::model {

Plant::Plant(const std::string& urdf_path, const PlantParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->urdf_path = urdf_path;
  impl_->params = params;
  // A model that passed the URDF and plant.yaml checks and still fails in Simbody's own checks
  // (a case the checks do not foresee) is bad input too: one line naming the file.
  try {
    impl_->build();
  } catch (const InputError&) {
    throw;
  } catch (const SimTK::Exception::Base& e) {
    std::string what = e.getMessage();
    for (char& c : what)
      if (c == '\n') c = ' ';
    throw InputError(urdf_path, "", "Simbody refused the model built from it: " + what);
  }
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

}  // namespace bruce::model

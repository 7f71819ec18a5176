#include "urdf_checks.hpp"

#include "bruce/common/error.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace bruce::model {

namespace {

constexpr double kMaxMass = 1e6;     // [kg]; far above any robot, far below overflow
constexpr double kMaxInertia = 1e6;  // [kg m^2]
// [m]: a joint origin or a CoM offset farther than this from its link frame is not a robot, and
// beyond it Simbody's inertia shifts (m d^2 against moments of 1e-4 kg m^2) lose the inertia to
// rounding (found by fuzz_urdf_plant: an offset of 1e8 m broke Inertia::operator-=).
constexpr double kMaxOffset = 100.0;
// Relative slack on the triangle inequality: inertias printed with a few digits (CAD exports) may
// miss it by rounding; a real violation is far larger.
constexpr double kTriangleSlack = 1e-6;

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

bool finitePose(const urdf::Pose& p) {
  const double v[7] = {p.position.x, p.position.y, p.position.z, p.rotation.x,
                       p.rotation.y, p.rotation.z, p.rotation.w};
  return std::all_of(std::begin(v), std::end(v), [](double x) { return std::isfinite(x); });
}

bool nearPose(const urdf::Pose& p) {
  return std::abs(p.position.x) <= kMaxOffset && std::abs(p.position.y) <= kMaxOffset &&
         std::abs(p.position.z) <= kMaxOffset;
}

void checkLink(const urdf::Link& link, const std::string& path) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = "link " + link.name;
  auto fail = [&](const std::string& what) { throw InputError(path, where, what); };
  if (!finitePose(in.origin)) fail("inertial origin must be finite");
  if (!nearPose(in.origin))
    fail("inertial origin must be within " + num(kMaxOffset) + " m of the link frame");
  // urdfdom reads a value it cannot parse as a number ("nan", "abc") as 0: say so.
  if (in.mass == 0)
    fail("mass must be positive, got 0 (or a value the URDF parser could not read as a number)");
  if (!std::isfinite(in.mass) || !(in.mass > 0) || in.mass > kMaxMass)
    fail("mass must be a finite number in (0, " + num(kMaxMass) + "] kg, got " + num(in.mass));
  const double e[6] = {in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz};
  for (double x : e)
    if (!std::isfinite(x) || std::abs(x) > kMaxInertia)
      fail("inertia entries must be finite and at most " + num(kMaxInertia) + " kg m^2 in magnitude, got " +
           num(x));
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Vector3d m =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(m.minCoeff() > 0))
    fail("inertia must be positive definite, its principal moments are " + num(m[0]) + ", " + num(m[1]) +
         ", " + num(m[2]) + " kg m^2");
  // Sorted ascending: the triangle inequality reduces to the largest against the sum of the others.
  if (m[2] > (m[0] + m[1]) * (1 + kTriangleSlack))
    fail("inertia breaks the triangle inequality: principal moments " + num(m[0]) + " + " + num(m[1]) +
         " < " + num(m[2]) + " kg m^2");
}

void checkJoint(const urdf::Joint& j, const std::string& path) {
  const std::string where = "joint " + j.name;
  if (!finitePose(j.parent_to_joint_origin_transform)) throw InputError(path, where, "origin must be finite");
  if (!nearPose(j.parent_to_joint_origin_transform))
    throw InputError(path, where, "origin must be within " + num(kMaxOffset) + " m of the parent link frame");
  if (!std::isfinite(j.axis.x) || !std::isfinite(j.axis.y) || !std::isfinite(j.axis.z))
    throw InputError(path, where, "axis must be finite");
  if (j.type == urdf::Joint::REVOLUTE && j.limits) {
    const urdf::JointLimits& l = *j.limits;
    if (!std::isfinite(l.lower) || !std::isfinite(l.upper))
      throw InputError(path, where,
                       "limits must be finite, got lower " + num(l.lower) + ", upper " + num(l.upper));
    if (l.lower > l.upper)
      throw InputError(path, where,
                       "lower limit " + num(l.lower) + " is above the upper limit " + num(l.upper));
  }
}

}  // namespace

void checkUrdfPhysics(const urdf::ModelInterface& model, const std::string& path) {
  // std::map: file-independent, name-sorted order, so the first error reported is deterministic.
  for (const auto& [name, link] : model.links_)
    if (link) checkLink(*link, path);
  for (const auto& [name, joint] : model.joints_)
    if (joint) checkJoint(*joint, path);
}

}  // namespace bruce::model

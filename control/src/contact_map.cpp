#include "bruce/control/contact_map.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace bruce::control {

void contactMap(const std::array<Eigen::Vector3d, kNumContacts>& p, const Eigen::Vector3d& c,
                ContactMap& Phi) {
  for (int k = 0; k < kNumContacts; ++k) {
    Phi.block<3, 3>(0, 3 * k).setIdentity();
    Phi.block<3, 3>(3, 3 * k) = hat(p[static_cast<std::size_t>(k)] - c);
  }
}

bool ContactPinv::update(const ContactMap& Phi) {
  if (!Phi.allFinite()) {
    pinv_.setZero();
    sigma_.setZero();
    condition_ = std::numeric_limits<double>::infinity();
    return false;
  }
  const Eigen::Matrix<double, 6, 6> A = Phi * Phi.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(A);
  const Vector6d l = es.eigenvalues().cwiseMax(0.0);  // ascending
  const double lmax = l[5];
  if (!(lmax > 0)) {
    pinv_.setZero();
    sigma_.setZero();
    condition_ = std::numeric_limits<double>::infinity();
    return false;
  }
  sigma_ = l.cwiseSqrt();
  condition_ = sigma_[0] > 0 ? sigma_[5] / sigma_[0] : std::numeric_limits<double>::infinity();
  const double mu2 = damping_ * damping_ * lmax;
  const Vector6d inv = (l.array() + mu2).inverse().matrix();
  const Eigen::Matrix<double, 6, 6>& Q = es.eigenvectors();
  const Eigen::Matrix<double, 6, 6> Ainv = Q * inv.asDiagonal() * Q.transpose();
  pinv_.noalias() = Phi.transpose() * Ainv;
  return true;
}

ForceViolations checkContactForces(const Vector12d& f, double mu) {
  ForceViolations v;
  for (int k = 0; k < kNumContacts; ++k) {
    const Eigen::Vector3d fk = f.segment<3>(3 * k);
    if (fk.z() < 0)
      ++v.pulling;
    else if (fk.head<2>().norm() > mu * fk.z())
      ++v.friction;
  }
  return v;
}

}  // namespace bruce::control

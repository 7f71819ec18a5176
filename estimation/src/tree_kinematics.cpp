#include "bruce/estimation/tree_kinematics.hpp"

#include <cmath>

namespace bruce::estimation {

TreeKinematics::TreeKinematics(const RobotTree& tree)
    : tree_(tree),
      n_(static_cast<int>(tree.bodies.size())),
      mass_(tree.totalMass()),
      moves_(static_cast<std::size_t>(n_ * n_), 0),
      R_(static_cast<std::size_t>(n_)),
      p_(static_cast<std::size_t>(n_)),
      axis_(static_cast<std::size_t>(n_)),
      origin_(static_cast<std::size_t>(n_)),
      bcom_(static_cast<std::size_t>(n_)),
      contact_(kNumContacts) {
  for (int b = 0; b < n_; ++b)
    for (int j = b; j >= 0; j = tree_.bodies[static_cast<std::size_t>(j)].parent)
      moves_[static_cast<std::size_t>(j * n_ + b)] = 1;
  update(Eigen::VectorXd::Zero(n_));
}

void TreeKinematics::update(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  Eigen::Vector3d mc = tree_.base_mass * tree_.base_com_B;
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const TreeBody& b = tree_.bodies[si];
    const Eigen::Matrix3d& Rp =
        b.parent < 0 ? Eigen::Matrix3d::Identity().eval() : R_[static_cast<std::size_t>(b.parent)];
    const Eigen::Vector3d pp =
        b.parent < 0 ? Eigen::Vector3d::Zero() : p_[static_cast<std::size_t>(b.parent)];
    const Eigen::Matrix3d R_F = Rp * b.X_PF.R;  // joint frame F in the base frame
    origin_[si] = pp + Rp * b.X_PF.p;
    axis_[si] = R_F.col(2);
    const double c = std::cos(q[i]), s = std::sin(q[i]);
    Eigen::Matrix3d Rz;
    Rz << c, -s, 0, s, c, 0, 0, 0, 1;
    const Eigen::Matrix3d R_M = R_F * Rz;
    R_[si] = R_M * b.X_MB.R;
    p_[si] = origin_[si] + R_M * b.X_MB.p;
    bcom_[si] = p_[si] + R_[si] * b.com_B;
    mc += b.mass * bcom_[si];
  }
  com_ = mc / mass_;
  for (int k = 0; k < kNumContacts; ++k) {
    const TreeContact& tc = tree_.contacts[static_cast<std::size_t>(k)];
    auto& x = contact_[static_cast<std::size_t>(k)];
    if (tc.body < 0)
      x = tc.station_B;
    else
      x = p_[static_cast<std::size_t>(tc.body)] + R_[static_cast<std::size_t>(tc.body)] * tc.station_B;
  }
}

void TreeKinematics::pointJacobian(int b, const Eigen::Vector3d& x,
                                   Eigen::Ref<Eigen::MatrixXd> J) const noexcept {
  J.setZero();
  for (int j = b; j >= 0; j = tree_.bodies[static_cast<std::size_t>(j)].parent) {
    const auto sj = static_cast<std::size_t>(j);
    J.col(j) = axis_[sj].cross(x - origin_[sj]);
  }
}

void TreeKinematics::comJacobian(Eigen::Ref<Eigen::MatrixXd> J) const noexcept {
  J.setZero();
  for (int b = 0; b < n_; ++b) {
    const auto sb = static_cast<std::size_t>(b);
    const double w = tree_.bodies[sb].mass / mass_;
    for (int j = b; j >= 0; j = tree_.bodies[static_cast<std::size_t>(j)].parent) {
      const auto sj = static_cast<std::size_t>(j);
      J.col(j) += w * axis_[sj].cross(bcom_[sb] - origin_[sj]);
    }
  }
}

void TreeKinematics::jointGravity(const Eigen::Vector3d& g_B,
                                  Eigen::Ref<Eigen::VectorXd> tau) const noexcept {
  tau.setZero();
  for (int b = 0; b < n_; ++b) {
    const auto sb = static_cast<std::size_t>(b);
    const Eigen::Vector3d f = tree_.bodies[sb].mass * g_B;
    for (int j = b; j >= 0; j = tree_.bodies[static_cast<std::size_t>(j)].parent) {
      const auto sj = static_cast<std::size_t>(j);
      tau[j] += axis_[sj].cross(bcom_[sb] - origin_[sj]).dot(f);
    }
  }
}

}  // namespace bruce::estimation

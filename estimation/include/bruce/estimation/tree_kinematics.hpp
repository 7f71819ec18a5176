#pragma once
// Forward kinematics of the robot's tree relative to its base: body poses, contact points, the
// mass centre and their Jacobians with respect to the joint rates, all in the BASE frame.
//
// Model (see bruce/common/robot_tree.hpp): body i sits in its parent P at
//   X_PB_i(q_i) = X_PF_i * Rz(q_i) * X_MB_i,
// so with R_i, p_i its pose in the base frame, the joint axis is a_i = R_P R_PF_i e_z through the
// point o_i = p_P + R_P p_PF_i. A point x fixed to body b moves with joint j (an ancestor of b,
// or b itself) at a_j x (x - o_j) per unit rate: that is column j of its Jacobian; other columns
// are zero. The mass centre is c = (m_0 c_0 + sum m_i (p_i + R_i c_i)) / m, its Jacobian the
// mass-weighted sum of the bodies' mass-centre Jacobians.
//
// Allocation happens only in the constructor; update() and the Jacobian calls allocate nothing and
// throw nothing.
//
// Example:
//   TreeKinematics kin(tree);
//   kin.update(q);                      // q: joint angles, tree (plant joint) order
//   Eigen::Vector3d r = kin.contactPos(0);  // right toe in the base frame
//   kin.contactJacobian(0, J);          // J: 3 x numJoints
#include "bruce/common/robot_tree.hpp"

#include <Eigen/Core>
#include <vector>

namespace bruce::estimation {

/// The cross-product matrix: skew(a) b = a x b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

class TreeKinematics {
 public:
  explicit TreeKinematics(const RobotTree& tree);

  int numJoints() const { return n_; }
  double totalMass() const { return mass_; }
  const RobotTree& tree() const { return tree_; }

  /// Poses of every body at joint angles q (size numJoints).
  void update(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  const Eigen::Matrix3d& bodyRotation(int i) const { return R_[static_cast<std::size_t>(i)]; }
  const Eigen::Vector3d& bodyOrigin(int i) const { return p_[static_cast<std::size_t>(i)]; }
  /// Contact point k in the base frame [m].
  const Eigen::Vector3d& contactPos(int k) const { return contact_[static_cast<std::size_t>(k)]; }
  /// Mass centre of the whole robot in the base frame [m].
  const Eigen::Vector3d& com() const { return com_; }

  /// Jacobian (3 x numJoints) of a point x (base frame) fixed to body b (-1 = base: zero).
  void pointJacobian(int b, const Eigen::Vector3d& x, Eigen::Ref<Eigen::MatrixXd> J) const noexcept;
  void contactJacobian(int k, Eigen::Ref<Eigen::MatrixXd> J) const noexcept {
    pointJacobian(tree_.contacts[static_cast<std::size_t>(k)].body, contactPos(k), J);
  }
  /// Jacobian (3 x numJoints) of the mass centre.
  void comJacobian(Eigen::Ref<Eigen::MatrixXd> J) const noexcept;
  /// Generalised gravity force on the joints, g_i = sum over bodies b moved by joint i of
  /// m_b (a_i x (c_b - o_i)) . g_B, with g_B the gravity vector in the base frame [N m].
  void jointGravity(const Eigen::Vector3d& g_B, Eigen::Ref<Eigen::VectorXd> tau) const noexcept;

  /// True when joint j moves body b (j is b or one of its ancestors).
  bool moves(int j, int b) const { return b >= 0 && moves_[static_cast<std::size_t>(j * n_ + b)] != 0; }

 private:
  RobotTree tree_;
  int n_ = 0;
  double mass_ = 0;
  std::vector<char> moves_;  ///< n x n, row j: bodies moved by joint j
  std::vector<Eigen::Matrix3d> R_;
  std::vector<Eigen::Vector3d> p_, axis_, origin_, bcom_;
  std::vector<Eigen::Vector3d> contact_;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
};

}  // namespace bruce::estimation

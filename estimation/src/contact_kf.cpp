#include "bruce/estimation/contact_kf.hpp"

namespace bruce::estimation {

void ContactKF::reset(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                      const std::array<Eigen::Vector3d, 4>& r) noexcept {
  x_.segment<3>(0) = p;
  x_.segment<3>(3) = v;
  for (int k = 0; k < 4; ++k) x_.segment<3>(6 + 3 * k) = p + r[static_cast<std::size_t>(k)];
  P_.setZero();
  const double sp2 = opt_.initial_sigma_pos * opt_.initial_sigma_pos;
  const double sv2 = opt_.initial_sigma_vel * opt_.initial_sigma_vel;
  for (int i = 0; i < 3; ++i) P_(i, i) = sp2, P_(3 + i, 3 + i) = sv2;
  // The contact points start where the kinematics put them: their error is the base's plus the
  // kinematics' own.
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i) {
      const int a = 6 + 3 * k + i;
      P_(a, a) = sp2 + opt_.sigma_kin_pos * opt_.sigma_kin_pos;
      P_(a, i) = P_(i, a) = sp2;
      for (int l = 0; l < k; ++l) P_(a, 6 + 3 * l + i) = P_(6 + 3 * l + i, a) = sp2;
    }
}

void ContactKF::saveState(StateWriter& w) const {
  w.put(x_);
  w.put(P_);
}

bool ContactKF::restoreState(StateReader& r) { return r.get(x_) && r.get(P_); }

void ContactKF::predict(const Eigen::Vector3d& a_W, double dt, const std::array<bool, 4>& stance) noexcept {
  // x+ = F x + B a with F = [I dt I 0; 0 I 0; 0 0 I].
  x_.segment<3>(0) += dt * x_.segment<3>(3) + 0.5 * dt * dt * a_W;
  x_.segment<3>(3) += dt * a_W;
  // P+ = F P F^T + Q, written out for the block structure of F (only the p rows/columns change).
  P_.block<3, N>(0, 0) += dt * P_.block<3, N>(3, 0);
  P_.block<N, 3>(0, 0) += dt * P_.block<N, 3>(0, 3);
  const double qp = opt_.sigma_pos_process * opt_.sigma_pos_process * dt;
  const double qv = opt_.sigma_acc * opt_.sigma_acc * dt;
  for (int i = 0; i < 3; ++i) P_(i, i) += qp, P_(3 + i, 3 + i) += qv;
  for (int k = 0; k < 4; ++k) {
    const double s = stance[static_cast<std::size_t>(k)] ? opt_.stance_drift : opt_.swing_drift;
    for (int i = 0; i < 3; ++i) P_(6 + 3 * k + i, 6 + 3 * k + i) += s * s * dt;
  }
}

void ContactKF::update(const std::array<Eigen::Vector3d, 4>& r, const std::array<Eigen::Vector3d, 4>& w,
                       const std::array<bool, 4>& stance) noexcept {
  H_.setZero();
  z_.setZero();
  R_.setOnes();
  bool any = false;
  for (int k = 0; k < 4; ++k) {
    if (!stance[static_cast<std::size_t>(k)]) continue;  // zero rows, zero residual: no effect
    any = true;
    const int row = 7 * k;
    const int s = 6 + 3 * k;
    const Eigen::Vector3d& rk = r[static_cast<std::size_t>(k)];
    const Eigen::Vector3d& wk = w[static_cast<std::size_t>(k)];
    for (int i = 0; i < 3; ++i) {
      H_(row + i, i) = -1, H_(row + i, s + i) = 1;
      z_[row + i] = rk[i] - (x_[s + i] - x_[i]);
      R_[row + i] = opt_.sigma_kin_pos * opt_.sigma_kin_pos;
      H_(row + 3 + i, 3 + i) = 1;
      z_[row + 3 + i] = -wk[i] - x_[3 + i];
      R_[row + 3 + i] = opt_.sigma_kin_vel * opt_.sigma_kin_vel;
    }
    H_(row + 6, s + 2) = 1;
    z_[row + 6] = opt_.ground_height - x_[s + 2];
    R_[row + 6] = opt_.sigma_height * opt_.sigma_height;
  }
  if (!any) return;
  S_.noalias() = H_ * P_ * H_.transpose();
  S_.diagonal() += R_;
  llt_.compute(S_);
  if (llt_.info() != Eigen::Success) return;  // keep the prediction (never happens with R > 0)
  // K = P H^T S^-1  <=>  S K^T = H P.
  K_.transpose() = llt_.solve(H_ * P_);
  x_.noalias() += K_ * z_;
  const StateMat IKH = StateMat::Identity() - K_ * H_;
  const StateMat P = IKH * P_ * IKH.transpose() + K_ * R_.asDiagonal() * K_.transpose();
  P_ = 0.5 * (P + P.transpose());
}

}  // namespace bruce::estimation

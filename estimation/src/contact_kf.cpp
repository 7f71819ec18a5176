#include "bruce/estimation/contact_kf.hpp"

#include <cmath>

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
  // The rows of the stance points: s_k - p = r_k (3) and s_k.z = ground (1); then one velocity
  // measurement v = mean_k(-w_k) with noise sv^2 / n. Row j measures y_j = x[a_j] - x[b_j]
  // (b_j < 0: x[a_j]).
  const double rp = opt_.sigma_kin_pos * opt_.sigma_kin_pos, rh = opt_.sigma_height * opt_.sigma_height;
  int m = 0, n = 0;
  Eigen::Vector3d wsum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    if (!stance[static_cast<std::size_t>(k)]) continue;  // a point in swing is not measured
    const int s = 6 + 3 * k;
    const Eigen::Vector3d& rk = r[static_cast<std::size_t>(k)];
    for (int i = 0; i < 3; ++i, ++m) {
      a_[static_cast<std::size_t>(m)] = s + i, b_[static_cast<std::size_t>(m)] = i;
      z_[m] = rk[i];
      r_[m] = rp;
    }
    a_[static_cast<std::size_t>(m)] = s + 2, b_[static_cast<std::size_t>(m)] = -1;
    z_[m] = opt_.ground_height;
    r_[m] = rh;
    ++m;
    wsum -= w[static_cast<std::size_t>(k)];
    ++n;
  }
  if (n == 0) return;
  const double rv = opt_.sigma_kin_vel * opt_.sigma_kin_vel / n;
  for (int i = 0; i < 3; ++i, ++m) {
    a_[static_cast<std::size_t>(m)] = 3 + i, b_[static_cast<std::size_t>(m)] = -1;
    z_[m] = wsum[i] / n;
    r_[m] = rv;
  }
  // P exactly symmetric (the prediction's two block passes leave it so only to rounding).
  for (int c = 0; c < N; ++c)
    for (int i = c + 1; i < N; ++i) P_(c, i) = P_(i, c);
  // One scalar row at a time (R is diagonal: the same posterior as the joint update):
  // m = P h (two columns of P), s = h^T m + r, x += m (y - h^T x) / s, P -= m m^T / s. Each
  // entry of m m^T / s is formed as (m_i m_c) / s, so P stays exactly symmetric.
  for (int j = 0; j < m; ++j) {
    const int a = a_[static_cast<std::size_t>(j)], b = b_[static_cast<std::size_t>(j)];
    if (b < 0)
      mv_ = P_.col(a);
    else
      mv_ = P_.col(a) - P_.col(b);
    const double sj = (b < 0 ? mv_[a] : mv_[a] - mv_[b]) + r_[j];
    if (!(sj > 0)) continue;  // never with R > 0 and P positive semi-definite
    const double inv = 1.0 / sj;
    const double innovation = z_[j] - (b < 0 ? x_[a] : x_[a] - x_[b]);
    x_.noalias() += (innovation * inv) * mv_;
    for (int c = 0; c < N; ++c) P_.col(c) -= (mv_ * mv_[c]) * inv;
  }
}

}  // namespace bruce::estimation

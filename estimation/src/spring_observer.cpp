#include "bruce/estimation/spring_observer.hpp"

#include <Eigen/Dense>

namespace bruce::estimation {

SpringObserver::SpringObserver(const SpringObserverOptions& o) : o_(o) {
  Mat4 A = Mat4::Zero();
  A(0, 1) = 1;
  A(1, 1) = -o.motor_damping / o.motor_inertia;
  A(1, 2) = -o.stiffness / o.motor_inertia;
  A(2, 3) = 1;
  Vec4 B = Vec4::Zero();
  B[1] = 1.0 / o.motor_inertia;
  if (o.link_random_walk) {  // d_ddot = omega_dot - q_ddot: the motor's acceleration is the deflection's
    A(3, 1) = A(1, 1);
    A(3, 2) = A(1, 2);
    B[3] = B[1];
  }
  // Phi = sum (A dt)^k / k!, Gamma = dt sum (A dt)^k / (k + 1)! (so B_d = Gamma B).
  Mat4 term = Mat4::Identity(), Phi = Mat4::Identity(), Gamma = Mat4::Identity() * o.dt;
  const Mat4 Adt = A * o.dt;
  for (int k = 1; k <= 12; ++k) {
    term = term * Adt / k;
    Phi += term;
    Gamma += term * o.dt / (k + 1);
  }
  Phi_ = Phi;
  Bd_ = Gamma * B;
  // Process noise: a torque on the motor (through B) and a deflection acceleration (with
  // link_random_walk: minus the link's acceleration), each constant over a tick with an
  // independent draw per tick.
  Vec4 Gt = Gamma * B;
  Vec4 Gd = Gamma.col(3);
  Q_ = Gt * Gt.transpose() * (o.sigma_torque * o.sigma_torque) +
       Gd * Gd.transpose() * (o.sigma_dacc * o.sigma_dacc);
}

void SpringObserver::reset(double theta, double omega, double tau) noexcept {
  x_ << theta, omega, tau / o_.stiffness, 0.0;
  P_.setZero();
  P_(0, 0) = o_.sigma_theta * o_.sigma_theta;
  P_(1, 1) = o_.sigma_omega * o_.sigma_omega;
  P_(2, 2) = 1e-6;
  P_(3, 3) = 1e-2;
}

void SpringObserver::saveState(StateWriter& w) const {
  w.put(x_);
  w.put(P_);
}

bool SpringObserver::restoreState(StateReader& r) { return r.get(x_) && r.get(P_); }

void SpringObserver::step(double tau, double theta, double omega) noexcept {
  x_ = Phi_ * x_ + Bd_ * tau;
  P_ = Phi_ * P_ * Phi_.transpose() + Q_;
  // H = [1 0 0 0; 0 1 0 0]
  Eigen::Matrix2d S = P_.topLeftCorner<2, 2>();
  S(0, 0) += o_.sigma_theta * o_.sigma_theta;
  S(1, 1) += o_.sigma_omega * o_.sigma_omega;
  const Eigen::Matrix<double, 4, 2> PHt = P_.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> K = PHt * S.inverse();
  const Eigen::Vector2d r(theta - x_[0], omega - x_[1]);
  x_ += K * r;
  const Mat4 IKH = Mat4::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = o_.sigma_theta * o_.sigma_theta;
  R(1, 1) = o_.sigma_omega * o_.sigma_omega;
  const Mat4 P = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P + P.transpose());
}

}  // namespace bruce::estimation

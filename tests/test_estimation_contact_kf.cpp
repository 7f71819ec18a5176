// The contact-aided linear Kalman filter on data from an independent generator that follows the
// filter's stated model: no bias at a constant velocity, and a consistent covariance (NEES of the
// base position and velocity over independent seeded runs inside its chi-square band).
#include "bruce/estimation/contact_kf.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <random>

using bruce::estimation::ContactKF;
using bruce::estimation::ContactKfOptions;

namespace {
/// Wilson-Hilferty: the p-quantile of chi-square with k degrees of freedom, from the normal z.
double chi2Quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

struct Truth {
  Eigen::Vector3d p, v;
  std::array<Eigen::Vector3d, 4> s;
};

/// One run: returns the final NEES of [p, v] and the mean velocity error over the second half.
void runOnce(const ContactKfOptions& o, unsigned long seed, int steps, const Eigen::Vector3d& v0,
             bool accelerate, double& nees, Eigen::Vector3d& mean_verr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto g3 = [&] { return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)); };
  const double dt = 1e-3;
  const std::array<Eigen::Vector3d, 4> feet = {
      Eigen::Vector3d(0.05, -0.08, 0), Eigen::Vector3d(-0.035, -0.08, 0), Eigen::Vector3d(0.05, 0.08, 0),
      Eigen::Vector3d(-0.035, 0.08, 0)};
  Truth tr{Eigen::Vector3d(0, 0, 0.42), v0, feet};
  ContactKF kf(o);
  std::array<Eigen::Vector3d, 4> r, w;
  // Start the filter where the truth is, off by a draw from its initial covariance.
  const Eigen::Vector3d dp = o.initial_sigma_pos * g3();
  for (int k = 0; k < 4; ++k)
    r[static_cast<std::size_t>(k)] = tr.s[static_cast<std::size_t>(k)] - tr.p + o.sigma_kin_pos * g3();
  kf.reset(tr.p + dp, tr.v + o.initial_sigma_vel * g3(), r);
  const std::array<bool, 4> stance = {true, true, true, true};
  mean_verr.setZero();
  int counted = 0;
  for (int i = 0; i < steps; ++i) {
    // Truth: a smooth acceleration (or none), feet drifting at the filter's stance drift
    const double t = i * dt;
    const Eigen::Vector3d a =
        accelerate ? Eigen::Vector3d(0.3 * std::sin(3 * t), 0.2 * std::cos(2 * t), 0.1 * std::sin(5 * t))
                   : Eigen::Vector3d::Zero();
    tr.p += dt * tr.v + 0.5 * dt * dt * a;
    tr.v += dt * a;
    // (in the plane only: the filter measures the stance points' height as the ground's)
    for (auto& s : tr.s) s.head<2>() += o.stance_drift * std::sqrt(dt) * g3().head<2>();
    // The accelerometer: white noise of density sigma_acc.
    const Eigen::Vector3d a_meas = a + o.sigma_acc / std::sqrt(dt) * g3();
    kf.predict(a_meas, dt, stance);
    for (std::size_t k = 0; k < 4; ++k) {
      r[k] = tr.s[k] - tr.p + o.sigma_kin_pos * g3();
      w[k] = -tr.v + o.sigma_kin_vel * g3();
    }
    kf.update(r, w, stance);
    if (i >= steps / 2) mean_verr += kf.velocity() - tr.v, ++counted;
  }
  mean_verr /= counted;
  Eigen::Matrix<double, 6, 1> e;
  e << kf.position() - tr.p, kf.velocity() - tr.v;
  const Eigen::Matrix<double, 6, 6> P = kf.covariance().block<6, 6>(0, 0);
  nees = e.dot(P.ldlt().solve(e));
}

ContactKfOptions syntheticOptions() {
  ContactKfOptions o;
  o.sigma_pos_process = 1e-4;  // the generator has no position process noise beyond dt^2 a / 2
  return o;
}
}  // namespace

TEST(ContactKf, NoBiasAtAConstantVelocity) {
  const ContactKfOptions o = syntheticOptions();
  double nees = 0;
  Eigen::Vector3d mean_verr;
  runOnce(o, 7, 4000, Eigen::Vector3d(0.2, -0.1, 0.05), false, nees, mean_verr);
  // The steady-state velocity error has a standard deviation of a few mm/s (four points of
  // sigma_kin_vel = 50 mm/s, smoothed by the IMU); its mean over 2000 correlated samples is well
  // under 1 mm/s unless the filter is biased (a bias would show as the full 0.2 m/s or a fraction).
  EXPECT_LT(mean_verr.norm(), 1e-3);
}

TEST(ContactKf, NeesWithinItsChiSquareBand) {
  const ContactKfOptions o = syntheticOptions();
  const int runs = 60;
  double sum = 0;
  for (int r = 0; r < runs; ++r) {
    double nees = 0;
    Eigen::Vector3d mv;
    runOnce(o, 1000 + static_cast<unsigned long>(r), 1500, Eigen::Vector3d(0.1, 0.0, 0.0), true, nees, mv);
    sum += nees;
  }
  // Sum of independent NEES of a consistent 6-state estimate: chi-square with 6 runs dof; the
  // 99.8 % two-sided band (z = +-3.09).
  const double dof = 6.0 * runs;
  const double lo = chi2Quantile(dof, -3.09), hi = chi2Quantile(dof, 3.09);
  EXPECT_GT(sum, lo) << "the filter's covariance is too large (over-cautious)";
  EXPECT_LT(sum, hi) << "the filter's covariance is too small (over-confident)";
}

TEST(ContactKf, SwingPointsDoNotAnchorTheBase) {
  // With no point in stance the update leaves the prediction unchanged.
  ContactKF kf;
  std::array<Eigen::Vector3d, 4> r{}, w{};
  for (auto& x : r) x = Eigen::Vector3d(0, 0, -0.4);
  kf.reset(Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d::Zero(), r);
  const std::array<bool, 4> none = {false, false, false, false};
  kf.predict(Eigen::Vector3d(1, 0, 0), 0.01, none);
  const auto x = kf.state();
  for (auto& x2 : w) x2 = Eigen::Vector3d(5, 5, 5);
  kf.update(r, w, none);
  EXPECT_EQ((kf.state() - x).norm(), 0.0);
  EXPECT_NEAR(kf.velocity().x(), 0.01, 1e-15);
}

namespace {
/// The textbook dense update of the filter's stated model, written independently of the filter:
/// all 7 rows per stance point (each point's velocity row separately), gain through S^-1, Joseph
/// form for the covariance.
void denseJosephUpdate(const ContactKfOptions& o, ContactKF::StateVec& x, ContactKF::StateMat& P,
                       const std::array<Eigen::Vector3d, 4>& r, const std::array<Eigen::Vector3d, 4>& w,
                       const std::array<bool, 4>& stance) {
  constexpr int N = ContactKF::N;
  int m = 0;
  for (bool s : stance) m += s ? 7 : 0;
  if (m == 0) return;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, N);
  Eigen::VectorXd z(m), R(m);
  int row = 0;
  for (int k = 0; k < 4; ++k) {
    if (!stance[static_cast<std::size_t>(k)]) continue;
    const int s = 6 + 3 * k;
    for (int i = 0; i < 3; ++i) {
      H(row, s + i) = 1, H(row, i) = -1;
      z[row] = r[static_cast<std::size_t>(k)][i] - (x[s + i] - x[i]);
      R[row++] = o.sigma_kin_pos * o.sigma_kin_pos;
      H(row, 3 + i) = 1;
      z[row] = -w[static_cast<std::size_t>(k)][i] - x[3 + i];
      R[row++] = o.sigma_kin_vel * o.sigma_kin_vel;
    }
    H(row, s + 2) = 1;
    z[row] = o.ground_height - x[s + 2];
    R[row++] = o.sigma_height * o.sigma_height;
  }
  const Eigen::MatrixXd S = H * P * H.transpose() + Eigen::MatrixXd(R.asDiagonal());
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  x += K * z;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(N, N) - K * H;
  P = IKH * P * IKH.transpose() + K * R.asDiagonal() * K.transpose();
}
}  // namespace

TEST(ContactKf, StructuredUpdateEqualsTheDenseJosephUpdate) {
  // The filter's structured update (sparse rows, merged velocity rows, P - W^T W) against the dense
  // Joseph-form update of the same model, from the same prior, for every stance pattern, on priors
  // made dense by predicts and updates under random stance patterns.
  const ContactKfOptions o;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::bernoulli_distribution coin(0.6);
  auto g3 = [&] { return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)); };
  ContactKF kf(o);
  std::array<Eigen::Vector3d, 4> r, w;
  for (int k = 0; k < 4; ++k)
    r[static_cast<std::size_t>(k)] = Eigen::Vector3d(0.05, 0.08, -0.4) + 0.01 * g3();
  kf.reset(Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d::Zero(), r);
  double worst_x = 0, worst_P = 0;
  for (int trial = 0; trial < 64; ++trial) {
    // Mix the prior: a few ticks under a random stance pattern (a swing point's variance grows).
    for (int i = 0; i < 5; ++i) {
      std::array<bool, 4> st{};
      for (auto& s : st) s = coin(rng);
      kf.predict(0.5 * g3(), 1e-3, st);
      for (std::size_t k = 0; k < 4; ++k)
        r[k] = kf.state().segment<3>(6 + 3 * k) - kf.position() + 2e-3 * g3();
      for (auto& x : w) x = -kf.velocity() + 0.05 * g3();
      kf.update(r, w, st);
    }
    const std::array<bool, 4> st = {(trial & 1) != 0, (trial & 2) != 0, (trial & 4) != 0, (trial & 8) != 0};
    for (std::size_t k = 0; k < 4; ++k) r[k] = kf.state().segment<3>(6 + 3 * k) - kf.position() + 2e-3 * g3();
    for (auto& x : w) x = -kf.velocity() + 0.05 * g3();
    ContactKF::StateVec x_ref = kf.state();
    ContactKF::StateMat P_ref = kf.covariance();
    denseJosephUpdate(o, x_ref, P_ref, r, w, st);
    const ContactKF::StateVec x0 = kf.state();
    kf.update(r, w, st);
    // Errors relative to the update's own size (the state's change) and to the prior's scale.
    const double dx = std::max((x_ref - x0).norm(), 1e-300);
    worst_x = std::max(worst_x, (kf.state() - x_ref).norm() / dx);
    worst_P = std::max(worst_P, (kf.covariance() - P_ref).norm() / P_ref.norm());
    EXPECT_EQ((kf.covariance() - kf.covariance().transpose()).norm(), 0.0) << "P stays exactly symmetric";
  }
  // Two exact forms of one posterior differ by rounding only, amplified by the prior's spread
  // (swing variances up to 1e-2 m^2 beside stance ones of 1e-6 m^2: a condition of about 1e4).
  // Measured: 4e-12 and 1e-13; a wrong noise (the merged velocity rows' sv^2 without the / n) shows as 0.7
  // and 1e-2.
  EXPECT_LT(worst_x, 1e-9);
  EXPECT_LT(worst_P, 1e-11);
}

#include "bruce/ilc/qfilter.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

namespace bruce::ilc {

double Biquad::magnitude(double w) const {
  const std::complex<double> z1 = std::polar(1.0, -w), z2 = z1 * z1;
  return std::abs((b0 + b1 * z1 + b2 * z2) / (1.0 + a1 * z1 + a2 * z2));
}

QFilter::QFilter(int order, double cutoff_hz, double dt, Padding padding)
    : order_(order), cutoff_(cutoff_hz), dt_(dt), padding_(padding) {
  if (order < 1 || order > 8) throw std::invalid_argument("QFilter: order must be 1..8");
  if (!(dt > 0) || !(cutoff_hz > 0) || !(cutoff_hz < 0.5 / dt))
    throw std::invalid_argument("QFilter: cutoff must be in (0, Nyquist)");
  // Pre-warped analog cutoff: the digital filter is -3 dB exactly at cutoff_hz.
  const double K = std::tan(M_PI * cutoff_hz * dt);  // = wa * dt / 2 (bilinear s = (2/dt)(1-z^-1)/(1+z^-1))
  // Analog Butterworth poles, normalised: s_k = exp(j pi (2k + n - 1) / (2n)), k = 1..n.
  // Pairs give s^2 + 2 cos(theta) s + 1 (theta from the negative real axis); odd order adds s + 1.
  for (int k = 0; k < order / 2; ++k) {
    const double theta = M_PI * (2.0 * k + 1.0) / (2.0 * order);
    const double c = 2.0 * std::sin(theta);  // s^2 + c s + 1, c = 2 zeta
    // H(s) = 1 / (s^2 + c s + 1) with s = (1 - z^-1) / (K (1 + z^-1)):
    const double a0 = 1.0 + c * K + K * K;
    Biquad q;
    q.b0 = K * K / a0;
    q.b1 = 2.0 * K * K / a0;
    q.b2 = K * K / a0;
    q.a1 = 2.0 * (K * K - 1.0) / a0;
    q.a2 = (1.0 - c * K + K * K) / a0;
    sections_.push_back(q);
  }
  if (order % 2 == 1) {
    // H(s) = 1 / (s + 1)
    const double a0 = 1.0 + K;
    Biquad q;
    q.b0 = K / a0;
    q.b1 = K / a0;
    q.a1 = (K - 1.0) / a0;
    sections_.push_back(q);
  }
  // Pad: about ten time constants of the slowest pole (1 / (2 pi fc zeta_min)), at least 3 order.
  const double tau_samples = 1.0 / (2.0 * M_PI * cutoff_hz * dt * std::sin(M_PI / (2.0 * order)));
  pad_ = std::max(3 * order, static_cast<int>(std::ceil(10.0 * tau_samples)));
}

double QFilter::magnitude(double f_hz) const {
  if (identity()) return 1.0;
  const double w = 2.0 * M_PI * f_hz * dt_;
  double m = 1.0;
  for (const auto& s : sections_) m *= s.magnitude(w);
  return m;
}

void QFilter::runForward(std::vector<double>& x, bool steady_start) const {
  for (const auto& s : sections_) {
    // Steady state of the section for a constant input x[0] (unity DC gain), or rest.
    const double x0 = steady_start ? x.front() : 0.0;
    double z2 = (s.b2 - s.a2) * x0;
    double z1 = (s.b1 - s.a1) * x0 + z2;
    for (double& v : x) {
      const double in = v;
      const double y = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * y + z2;
      z2 = s.b2 * in - s.a2 * y;
      v = y;
    }
  }
}

Eigen::VectorXd QFilter::filtfilt(const Eigen::VectorXd& x) const {
  const int N = static_cast<int>(x.size());
  if (identity() || N == 0) return x;
  if (N == 1) return x;
  const bool odd = padding_ == Padding::OddReflection;
  const int p = odd ? std::min(pad_, N - 1) : pad_;
  std::vector<double> w(static_cast<std::size_t>(N + 2 * p), 0.0);
  for (int i = 0; i < N; ++i) w[static_cast<std::size_t>(p + i)] = x[i];
  if (odd) {
    // Odd reflection: x(-i) = 2 x(0) - x(i), x(N-1+i) = 2 x(N-1) - x(N-1-i).
    for (int i = 0; i < p; ++i) w[static_cast<std::size_t>(i)] = 2.0 * x[0] - x[p - i];
    for (int i = 0; i < p; ++i) w[static_cast<std::size_t>(p + N + i)] = 2.0 * x[N - 1] - x[N - 2 - i];
  }
  runForward(w, odd);
  std::reverse(w.begin(), w.end());
  runForward(w, odd);
  std::reverse(w.begin(), w.end());
  Eigen::VectorXd y(N);
  for (int i = 0; i < N; ++i) y[i] = w[static_cast<std::size_t>(p + i)];
  return y;
}

Eigen::MatrixXd QFilter::filtfiltColumns(const Eigen::MatrixXd& X) const {
  Eigen::MatrixXd Y(X.rows(), X.cols());
  for (Eigen::Index c = 0; c < X.cols(); ++c) Y.col(c) = filtfilt(X.col(c));
  return Y;
}

Eigen::MatrixXd QFilter::lifted(int N) const {
  Eigen::MatrixXd Q(N, N);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N);
  for (int i = 0; i < N; ++i) {
    e.setZero();
    e[i] = 1.0;
    Q.col(i) = filtfilt(e);
  }
  return Q;
}

}  // namespace bruce::ilc

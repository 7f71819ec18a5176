#pragma once
// Zero-phase low-pass Q-filter of the learning law (docs/theory.md section 5): a Butterworth low-pass
// of order 2-4 (cascaded biquads, designed here by the bilinear transform with pre-warping) run
// forward then backward over the whole record (|Q(e^jw)| = |H(e^jw)|^2, phase exactly zero).
// Edges, two paddings (each end padded by about ten time constants of the slowest pole):
//   Zero (default, for learning): zeros outside the record, zero initial state. The lifted Q is
//     then C H^T H C^T (H the truncated convolution): symmetric, eigenvalues in [0, 1], so
//     sigma_max(Q) <= 1 and Q never amplifies. Right for the ILC input, which is zero outside
//     its window.
//   OddReflection (scipy's filtfilt default): odd reflection about the end samples, each biquad
//     started in its steady state; constants and ramps pass unchanged, but the edge samples are
//     left unfiltered and Q is not normal (sigma_max(Q) > 1): it can break monotonic convergence.
// Everything is linear in the input, so the lifted Q (N x N) is the filter applied to unit vectors.
//
// Example:
//   bruce::ilc::QFilter q(2, 20.0, 1e-3);        // 2nd order, 20 Hz, 1 kHz
//   Eigen::VectorXd y = q.filtfilt(x);
//   Eigen::MatrixXd Q = q.lifted(1500);           // for rho(Q(I - L P))
#include <Eigen/Core>
#include <vector>

namespace bruce::ilc {

/// One second-order section, transposed direct form II, a0 = 1.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  /// Complex frequency response magnitude at normalised angular frequency w [rad/sample].
  double magnitude(double w) const;
};

enum class Padding { Zero, OddReflection };

class QFilter {
 public:
  /// Identity filter (Q = I).
  QFilter() = default;
  /// Butterworth low-pass: order 1..8 (2-4 recommended), cutoff [Hz] below Nyquist, dt [s].
  /// Throws std::invalid_argument on a bad order or cutoff.
  QFilter(int order, double cutoff_hz, double dt, Padding padding = Padding::Zero);

  bool identity() const { return sections_.empty(); }
  int order() const { return order_; }
  double cutoffHz() const { return cutoff_; }
  double dt() const { return dt_; }
  const std::vector<Biquad>& sections() const { return sections_; }
  /// Samples padded at each end (clipped to N - 1 for short records).
  int padLength() const { return pad_; }
  Padding padding() const { return padding_; }

  /// Single-pass magnitude |H| at f [Hz]; the zero-phase filter's gain is its square.
  double magnitude(double f_hz) const;
  /// Zero-phase filtering of one signal (forward-backward, padded edges).
  Eigen::VectorXd filtfilt(const Eigen::VectorXd& x) const;
  /// Every column of X (samples x channels) filtered.
  Eigen::MatrixXd filtfiltColumns(const Eigen::MatrixXd& X) const;
  /// Lifted matrix (N x N) of filtfilt on records of length N.
  Eigen::MatrixXd lifted(int N) const;

 private:
  int order_ = 0;
  double cutoff_ = 0;
  double dt_ = 0;
  int pad_ = 0;
  Padding padding_ = Padding::Zero;
  std::vector<Biquad> sections_;  // cascaded; a first-order section has b2 = a2 = 0
  void runForward(std::vector<double>& x, bool steady_start) const;
};

}  // namespace bruce::ilc

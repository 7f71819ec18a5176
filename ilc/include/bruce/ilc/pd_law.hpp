#pragma once
// The PD-type learning law (18) and the paper's switched variant (19), docs/theory.md section 5.
//
// Signals are matrices, one row per sample, one column per channel (e: ne columns, the 2-D ZMP
// error; u: nu columns, the 3-D force rows f_GD^c). Lifted vectors stack them time-major:
// v[k * m + c]. Index convention (the lifted one of docs/theory.md): the plant has relative degree
// `lead` (1 for the 1 kHz loop: u(k) first shows in y(k+1)), and the learning uses the error
// shifted by it, e_l(k) = e(k + lead), so that y_l = P u + d with P lower block-Toeplitz of the
// Markov blocks P_1 (= d y(k+lead) / d u(k)), P_2, ... Then
//   PD (18):       u_{j+1}(k) = Q[u_j(k) + P_l e_l(k) + D_l (e_l(k) - e_l(k-1))]
//                  i.e. L = (P_l + D_l) I - D_l S, e_l(-1) = 0
//                  (in the paper's time index: P_l e(k+1) + D_l (e(k+1) - e(k)))
//   switched (19): inside the impact window  u += P_l e_l(k)
//                  outside                   u += D_l (e_l(k) - e_l(k-1))
//                  ((19)'s "e_j(k+1) - e_j" read as e_j(k+1) - e_j(k)).
// Q is the zero-phase filter (qfilter.hpp) applied per channel to the whole update.
// Example:
//   PdLaw law;  law.P = Eigen::MatrixXd::Zero(3, 2);  law.P(0, 0) = 40;  ...
//   Eigen::MatrixXd u1 = law.update(u0, shiftLead(e0, 1), q);
#include "bruce/ilc/qfilter.hpp"

#include <Eigen/Core>
#include <vector>

namespace bruce::ilc {

struct PdLaw {
  Eigen::MatrixXd P;  ///< proportional gain P_l (nu x ne)
  Eigen::MatrixXd D;  ///< derivative gain D_l (nu x ne)
  /// Switched law (19): per sample, true = impact window (P only), false = D only. Empty: law (18).
  std::vector<bool> impact;

  int nu() const { return static_cast<int>(P.rows()); }
  int ne() const { return static_cast<int>(P.cols()); }
  /// Diagonal block of L at sample k (P + D for (18); P or D for (19)).
  Eigen::MatrixXd diagonal(int k) const;
  /// Sub-diagonal block of L at sample k (multiplies e_l(k-1)): -D, or 0 in the impact window.
  Eigen::MatrixXd subdiagonal(int k) const;
  /// L e_l, per sample (causal, allocation only for the result).
  Eigen::MatrixXd apply(const Eigen::MatrixXd& e_l) const;
  /// u_{j+1} = Q (u_j + L e_l).
  Eigen::MatrixXd update(const Eigen::MatrixXd& u, const Eigen::MatrixXd& e_l, const QFilter& q) const;
  /// Lifted L (N nu x N ne).
  Eigen::MatrixXd lifted(int N) const;
};

/// e_l(k) = e(k + lead) for k < rows - lead, zero beyond: the rows of e are the samples from the
/// window start; the result keeps the number of rows.
Eigen::MatrixXd shiftLead(const Eigen::MatrixXd& e, int lead);

/// Time-major lifted vector of a signal matrix, and back.
Eigen::VectorXd liftSignal(const Eigen::MatrixXd& s);
Eigen::MatrixXd unliftSignal(const Eigen::VectorXd& v, int channels);

/// Lower block-Toeplitz lifted plant (N ne x N nu) from Markov blocks markov[0] = P_1, ...
Eigen::MatrixXd blockToeplitz(const std::vector<Eigen::MatrixXd>& markov, int N);
/// Lifted per-channel filter: kron(Q_N, I_m) in time-major order.
Eigen::MatrixXd liftedFilter(const QFilter& q, int N, int channels);

/// Convergence analysis of u_{j+1} = Q (u_j + L e_j), e_j = y_d - P u_j - d.
struct Analysis {
  double rho = 0;        ///< spectral radius of Q (I - L P): asymptotic stability iff < 1
  double sigma_max = 0;  ///< largest singular value: monotonic (2-norm) convergence iff < 1
  double rho_first = 0;  ///< rho(I - L_0 P_1), the causal first-block condition
  bool stable() const { return rho < 1.0; }
  bool monotonic() const { return sigma_max < 1.0; }
  int active_inputs = 0;  ///< inputs with a nonzero row of L (the others never change)
};
/// Lifted analysis over a window of N samples. Inputs whose rows of L are all zero are dropped
/// (their u stays at its initial value), so a 2-D error with 3-D input is analysed on the two
/// inputs that learn. With Q = I and time-invariant blocks, rho = rho_first.
Analysis analyse(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law, const QFilter& q, int N);
/// Iteration matrix Q (I - L P) of the analysis (active inputs only); `active` receives them.
Eigen::MatrixXd iterationMatrix(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law,
                                const QFilter& q, int N, std::vector<int>* active = nullptr);
/// Automatic gain selection: the largest scale s of a unit law (gains s P, s D) whose iteration
/// matrix keeps a margin under both bounds, sigma_max <= 1 - margin (monotonic convergence; it
/// implies rho <= 1 - margin, stability). Only with stability_fallback, when no scale in
/// [s_min, s_max] is monotonic, the largest that keeps the margin under rho alone (flagged: not
/// monotonic; on BRUCE that choice fell, docs/ilc.md). Log-spaced scan from s_max down (grid
/// points), then bisection (refine steps) between the first feasible point and the infeasible one
/// above it. The feasible set need not be an interval; the returned scale is always feasible.
struct GainSelection {
  bool found = false;      ///< some scale in the range meets a bound
  bool monotonic = false;  ///< the bound met is the monotonic one (else: stability only)
  double scale = 0;        ///< chosen s
  double rejected = 0;     ///< the smallest infeasible s above it found (0: s_max itself was feasible)
  Analysis analysis;       ///< at the chosen s
  int evaluations = 0;     ///< lifted analyses run
};
GainSelection selectGainScale(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& unit, const QFilter& q,
                              int N, double margin, double s_min, double s_max, int grid = 16, int refine = 8,
                              bool stability_fallback = false);

/// Converged error e_inf = [I - P (I - Q (I - L P))^-1 Q L] (y_d - d), lifted (zero when Q = I).
Eigen::VectorXd convergedError(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law, const QFilter& q,
                               int N, const Eigen::VectorXd& yd_minus_d);

}  // namespace bruce::ilc

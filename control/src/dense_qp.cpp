// Goldfarb-Idnani dual active-set QP with preallocated workspace. See dense_qp.hpp.
#include "bruce/control/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bruce::control {

const char* toString(DenseQpStatus s) noexcept {
  switch (s) {
    case DenseQpStatus::Solved:
      return "solved";
    case DenseQpStatus::NotConvex:
      return "not convex";
    case DenseQpStatus::Infeasible:
      return "infeasible";
    case DenseQpStatus::DependentEquality:
      return "dependent equality";
    case DenseQpStatus::IterationLimit:
      return "iteration limit";
    case DenseQpStatus::BadSize:
      return "bad size";
  }
  return "?";
}

void DenseQp::reserve(int n, int max_eq, int max_in) {
  n_ = n;
  max_eq_ = max_eq;
  max_in_ = max_in;
  L_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  x_.setZero(n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  u_.setZero(n + 1);
  np_.setZero(n);
  lambda_.setZero(max_eq + max_in);
  slack_.setZero(max_in);
  active_.setZero(n);
  is_active_.setZero(max_in);
}

// d = J^T np; z = sum_{j >= q} J_j d_j; r = R^-1 d(0:q) (back substitution).
void DenseQp::computeStep() noexcept {
  const int n = n_, q = q_;
  for (int j = 0; j < n; ++j) d_[j] = J_.col(j).dot(np_);
  z_.setZero();
  for (int j = q; j < n; ++j) z_ += d_[j] * J_.col(j);
  for (int i = q - 1; i >= 0; --i) {
    double s = d_[i];
    for (int k = i + 1; k < q; ++k) s -= R_(i, k) * r_[k];
    r_[i] = s / R_(i, i);
  }
}

// Rotate columns q..n-1 of J so that J^T np has zeros below row q, then R(:, q) = d(0:q).
bool DenseQp::addConstraint() noexcept {
  const int n = n_;
  for (int j = n - 1; j > q_; --j) {
    const double a = d_[j - 1], b = d_[j];
    if (b == 0.0) continue;
    const double hyp = std::hypot(a, b);
    const double c = a / hyp, s = b / hyp;
    d_[j - 1] = hyp;
    d_[j] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double jk0 = J_(k, j - 1), jk1 = J_(k, j);
      J_(k, j - 1) = c * jk0 + s * jk1;
      J_(k, j) = -s * jk0 + c * jk1;
    }
  }
  // A new diagonal this small means the row is (numerically) dependent on the active ones.
  const double eps = std::numeric_limits<double>::epsilon();
  if (std::abs(d_[q_]) <= eps * 1e2 * np_.norm()) return false;
  for (int i = 0; i <= q_; ++i) R_(i, q_) = d_[i];
  for (int i = q_ + 1; i < n; ++i) R_(i, q_) = 0.0;
  ++q_;
  return true;
}

// Remove active slot l: shift R's columns left and restore the triangle with Givens rotations on
// rows (j, j+1), applied to the same columns of J.
void DenseQp::dropConstraint(int l) noexcept {
  const int n = n_;
  for (int c = l; c < q_ - 1; ++c) {
    R_.col(c) = R_.col(c + 1);
    active_[c] = active_[c + 1];
    u_[c] = u_[c + 1];
  }
  u_[q_ - 1] = u_[q_];  // the candidate's multiplier moves down with the active list
  --q_;
  for (int j = l; j < q_; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double hyp = std::hypot(a, b);
    const double c = a / hyp, s = b / hyp;
    for (int k = j; k < q_; ++k) {
      const double r0 = R_(j, k), r1 = R_(j + 1, k);
      R_(j, k) = c * r0 + s * r1;
      R_(j + 1, k) = -s * r0 + c * r1;
    }
    for (int k = 0; k < n; ++k) {
      const double j0 = J_(k, j), j1 = J_(k, j + 1);
      J_(k, j) = c * j0 + s * j1;
      J_(k, j + 1) = -s * j0 + c * j1;
    }
  }
  for (int i = 0; i < n; ++i) R_(i, q_) = 0.0;
}

DenseQpStatus DenseQp::solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                             const Eigen::Ref<const Eigen::VectorXd>& g,
                             const Eigen::Ref<const Eigen::MatrixXd>& E,
                             const Eigen::Ref<const Eigen::VectorXd>& e,
                             const Eigen::Ref<const Eigen::MatrixXd>& G,
                             const Eigen::Ref<const Eigen::VectorXd>& h) noexcept {
  const int n = n_;
  const int meq = static_cast<int>(E.rows()), min = static_cast<int>(G.rows());
  iterations_ = 0;
  q_ = 0;
  if (H.rows() != n || H.cols() != n || g.size() != n || meq > max_eq_ || min > max_in_ ||
      (meq > 0 && E.cols() != n) || (min > 0 && G.cols() != n) || e.size() != meq || h.size() != min)
    return DenseQpStatus::BadSize;

  // H = L L^T (lower triangle of H is read).
  for (int j = 0; j < n; ++j) {
    double s = H(j, j);
    for (int k = 0; k < j; ++k) s -= L_(j, k) * L_(j, k);
    if (!(s > 0.0)) return DenseQpStatus::NotConvex;
    const double ljj = std::sqrt(s);
    L_(j, j) = ljj;
    for (int i = j + 1; i < n; ++i) {
      double t = H(i, j);
      for (int k = 0; k < j; ++k) t -= L_(i, k) * L_(j, k);
      L_(i, j) = t / ljj;
    }
    for (int i = 0; i < j; ++i) L_(i, j) = 0.0;
  }
  // J = L^{-T}: solve L^T J = I column by column (J upper triangular).
  J_.setZero();
  for (int c = 0; c < n; ++c) {
    for (int i = c; i >= 0; --i) {
      double s = (i == c) ? 1.0 : 0.0;
      for (int k = i + 1; k <= c; ++k) s -= L_(k, i) * J_(k, c);
      J_(i, c) = s / L_(i, i);
    }
  }
  R_.setZero();
  // Unconstrained minimum x = -H^{-1} g = -J J^T g.
  for (int j = 0; j < n; ++j) d_[j] = J_.col(j).dot(g);
  x_.setZero();
  for (int j = 0; j < n; ++j) x_ -= d_[j] * J_.col(j);
  objective_ = 0.5 * g.dot(x_);
  u_.setZero();
  lambda_.setZero();
  is_active_.head(min).setZero();

  // Equalities: full steps, never dropped.
  for (int i = 0; i < meq; ++i) {
    np_ = E.row(i).transpose();
    computeStep();
    const double zn = z_.dot(np_);
    const double viol = np_.dot(x_) - e[i];
    if (std::abs(zn) <= std::numeric_limits<double>::epsilon() * 1e2 * np_.squaredNorm()) {
      if (std::abs(viol) > feasibility_tol * (1.0 + np_.norm())) return DenseQpStatus::DependentEquality;
      continue;  // consistent and dependent: already satisfied
    }
    const double t = -viol / zn;
    x_ += t * z_;
    objective_ += t * zn * (0.5 * t + u_[q_]);
    for (int k = 0; k < q_; ++k) u_[k] -= t * r_[k];
    u_[q_] += t;
    active_[q_] = i;
    if (!addConstraint()) return DenseQpStatus::DependentEquality;
    u_[q_] = 0.0;
    ++iterations_;
  }

  // Inequalities: add the most violated row until none is violated.
  for (;;) {
    int p = -1;
    double worst = 0.0;
    for (int i = 0; i < min; ++i) {
      if (is_active_[i]) continue;
      const double nrm = G.row(i).norm();
      const double s = G.row(i).dot(x_) - h[i];
      slack_[i] = s;
      if (s < -feasibility_tol * (1.0 + nrm) && s / (nrm > 0 ? nrm : 1.0) < worst) {
        worst = s / (nrm > 0 ? nrm : 1.0);
        p = i;
      }
    }
    if (p < 0) break;  // primal feasible and dual feasible: optimal
    np_ = G.row(p).transpose();
    u_[q_] = 0.0;  // multiplier of the candidate
    double sp = slack_[p];
    for (;;) {
      if (iterations_ >= max_iterations) return DenseQpStatus::IterationLimit;
      computeStep();
      // Partial step: the first active inequality whose multiplier reaches zero.
      double t1 = std::numeric_limits<double>::infinity();
      int l = -1;
      for (int k = 0; k < q_; ++k) {
        if (active_[k] < meq) continue;
        if (r_[k] > 0.0) {
          const double t = u_[k] / r_[k];
          if (t < t1) {
            t1 = t;
            l = k;
          }
        }
      }
      // Full step: the candidate row becomes active.
      const double zn = z_.dot(np_);
      const bool has_dir = zn > std::numeric_limits<double>::epsilon() * 1e2 * np_.squaredNorm();
      const double t2 = has_dir ? -sp / zn : std::numeric_limits<double>::infinity();
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return DenseQpStatus::Infeasible;
      ++iterations_;
      if (has_dir) {
        x_ += t * z_;
        objective_ += t * zn * (0.5 * t + u_[q_]);
      }
      for (int k = 0; k < q_; ++k) u_[k] -= t * r_[k];
      u_[q_] += t;
      if (t == t2) {
        active_[q_] = meq + p;
        if (!addConstraint()) return DenseQpStatus::Infeasible;
        is_active_[p] = 1;
        u_[q_] = 0.0;
        break;
      }
      // Drop slot l (an inequality whose multiplier hit zero) and retry the same candidate.
      is_active_[active_[l] - meq] = 0;
      dropConstraint(l);
      sp = np_.dot(x_) - h[p];
    }
  }
  for (int k = 0; k < q_; ++k) lambda_[active_[k]] = u_[k];
  return DenseQpStatus::Solved;
}

}  // namespace bruce::control

#pragma once
// A small dense strictly convex QP solver with preallocated workspace: the dual active-set method
// of Goldfarb and Idnani (Math. Programming 27, 1983), written for the control loop.
//
//   min_x 1/2 x^T H x + g^T x   s.t.   E x = e   (m_eq rows),   G x >= h   (m_in rows)
//
// H must be symmetric positive definite (the QP baseline adds a regularisation to A^T A).
// All storage is sized once by the constructor or reserve() (n variables, at most m_eq and m_in
// rows); solve() then allocates nothing, throws nothing, and runs at most max_iterations active-set
// changes (bounded time). The factorisation H = L L^T is done inside solve(); the active set is
// kept as J = L^{-T} Q and an upper-triangular R with J^T N_active = [R; 0], updated by Givens
// rotations on every add and drop (each O(n^2)).
//
// Example:
//   DenseQp qp(28, 18, 40);
//   DenseQpStatus s = qp.solve(H, g, E, e, G, h);   // Eigen blocks of the right sizes
//   if (s == DenseQpStatus::Solved) use(qp.x());
#include <Eigen/Core>

namespace bruce::control {

enum class DenseQpStatus {
  Solved,             ///< KKT point found (primal feasible to tol, dual feasible)
  NotConvex,          ///< H is not positive definite (Cholesky failed)
  Infeasible,         ///< the constraints admit no point (a violated row cannot be added)
  DependentEquality,  ///< an equality row is linearly dependent on earlier ones and inconsistent
  IterationLimit,     ///< max_iterations active-set changes without reaching optimality
  BadSize             ///< more variables or rows than reserved
};

const char* toString(DenseQpStatus s) noexcept;

class DenseQp {
 public:
  DenseQp() = default;
  DenseQp(int n, int max_eq, int max_in) { reserve(n, max_eq, max_in); }
  /// Allocate the workspace for n variables and up to max_eq / max_in rows (not real-time).
  void reserve(int n, int max_eq, int max_in);

  /// Solve. E is m_eq x n, G is m_in x n (either may have zero rows). No allocation.
  DenseQpStatus solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                      const Eigen::Ref<const Eigen::MatrixXd>& E, const Eigen::Ref<const Eigen::VectorXd>& e,
                      const Eigen::Ref<const Eigen::MatrixXd>& G,
                      const Eigen::Ref<const Eigen::VectorXd>& h) noexcept;

  const Eigen::VectorXd& x() const { return x_; }
  /// Multipliers of the last solve: equalities first (m_eq, any sign), then inequalities (m_in, >= 0;
  /// zero for inactive rows). Stationarity: H x + g = E^T lambda_eq + G^T lambda_in.
  const Eigen::VectorXd& multipliers() const { return lambda_; }
  double objective() const { return objective_; }
  int iterations() const { return iterations_; }
  int activeCount() const { return q_; }

  int max_iterations = 200;       ///< active-set changes (adds + drops) per solve
  double feasibility_tol = 1e-9;  ///< a row counts as satisfied when G x - h >= -tol (scaled by |row|)

 private:
  bool addConstraint() noexcept;  // uses d_; appends to R, rotates J
  void dropConstraint(int l) noexcept;
  void computeStep() noexcept;  // d_ = J^T n_, z_ = J2 d2, r_ = R^-1 d1

  int n_ = 0, max_eq_ = 0, max_in_ = 0;
  int q_ = 0;  // active constraints
  Eigen::MatrixXd L_, J_, R_;
  Eigen::VectorXd x_, d_, z_, r_, u_, np_, lambda_, slack_;
  Eigen::VectorXi active_;  // constraint id per active slot: 0..m_eq-1 equalities, m_eq + i inequality i
  Eigen::VectorXi is_active_;
  double objective_ = 0;
  int iterations_ = 0;
};

}  // namespace bruce::control

#include "bruce/ode/rosenbrock.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace bruce::ode {

namespace {

constexpr int kStages = 4;

/// A Rosenbrock(-W) method in the form of Rang and Angermann (2005): stage i solves
///   (I - h gamma J) k_i = h f(t + alpha_i h, y + sum_j alpha_ij k_j) + h J sum_j gamma_ij k_j
///                         + gamma_i h^2 f_t,
/// y_1 = y + sum_i b_i k_i, embedded y^_1 = y + sum_i b^_i k_i. The default is ROS34PW2.
struct Tableau {
  int stages = kStages;
  double err_exponent = 1.0 / 3.0;  ///< 1 / (1 + the embedded solution's order)
  double gamma = 4.3586652150845900e-01;
  double alpha[kStages][kStages] = {{0, 0, 0, 0},
                                    {8.7173304301691801e-01, 0, 0, 0},
                                    {8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0},
                                    {0, 0, 1.0, 0}};
  double gam[kStages][kStages] = {
      {0, 0, 0, 0},
      {-8.7173304301691801e-01, 0, 0, 0},
      {-9.0338057013044082e-01, 5.4180672388095326e-02, 0, 0},
      {2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, 0}};
  double b[kStages] = {2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00,
                       4.3586652150845900e-01};
  double bhat[kStages] = {3.7810903145819369e-01, -9.6042292212423178e-02, 5.0000000000000000e-01,
                          2.1793326075422950e-01};

  /// ROS2 (Verwer, Spee, Blom and Hundsdorfer, "A second-order Rosenbrock method applied to
  /// photochemical dispersion problems", SIAM J. Sci. Comput. 20, 1999): two stages, gamma =
  /// 1 + 1/sqrt(2) (L-stable), order 2 for any W. Their form (I - gamma h J) k1 = f(y),
  /// (I - gamma h J) k2 = f(y + h k1) - 2 k1, y_1 = y + h (3/2 k1 + 1/2 k2) is the form above with
  /// alpha_21 = 1, gamma_21 = -2 gamma, b = (1/2, 1/2). The embedded solution y^ = y + k_1 (a
  /// linearly implicit Euler step with gamma) is of order 1.
  static Tableau ros2() {
    Tableau T;
    T.stages = 2;
    T.err_exponent = 1.0 / 2.0;
    T.gamma = 1.0 + 1.0 / std::sqrt(2.0);
    for (int i = 0; i < kStages; ++i) {
      T.b[i] = T.bhat[i] = 0;
      for (int j = 0; j < kStages; ++j) T.alpha[i][j] = T.gam[i][j] = 0;
    }
    T.alpha[1][0] = 1.0;
    T.gam[1][0] = -2.0 * T.gamma;
    T.b[0] = T.b[1] = 0.5;
    T.bhat[0] = 1.0;
    return T;
  }
};

/// The same method in the variables u_i = sum_{j<=i} Gamma_ij k_j (Hairer and Wanner, Solving
/// ODEs II, sec. IV.7), which needs no product with J:
///   (I - h gamma J) u_i = h gamma [f(t + c_i h, y + sum_j a_ij u_j) + sum_j (C_ij / h) u_j
///                                   + d_i h f_t],
/// with A = alpha Gamma^-1, C = diag(1/gamma) - Gamma^-1, m = b Gamma^-1, d_i = sum_j Gamma_ij.
struct Coefficients {
  int stages = kStages;
  double gamma = 0;
  double err_exponent = 1.0 / 3.0;
  double a[kStages][kStages] = {}, C[kStages][kStages] = {};
  double c[kStages] = {}, d[kStages] = {}, m[kStages] = {}, e[kStages] = {};  // e = m - m^
  /// The linearly implicit Euler method in the same form: one stage, gamma = 1, m = 1, d = 1.
  static Coefficients euler() {
    Coefficients k;
    k.stages = 1;
    k.gamma = 1.0;
    for (int i = 0; i < kStages; ++i) {
      k.c[i] = k.d[i] = k.m[i] = k.e[i] = 0;
      for (int j = 0; j < kStages; ++j) k.a[i][j] = k.C[i][j] = 0;
    }
    k.d[0] = 1.0;
    k.m[0] = 1.0;
    return k;
  }
  Coefficients() = default;
  explicit Coefficients(const Tableau& T) {
    stages = T.stages;
    err_exponent = T.err_exponent;
    gamma = T.gamma;
    Eigen::Matrix4d G = Eigen::Matrix4d::Zero(), Al = Eigen::Matrix4d::Zero();
    for (int i = 0; i < kStages; ++i)
      for (int j = 0; j < kStages; ++j) {
        G(i, j) = i == j ? T.gamma : T.gam[i][j];
        Al(i, j) = T.alpha[i][j];
      }
    const Eigen::Matrix4d Gi = G.inverse();  // lower triangular
    const Eigen::Matrix4d A = Al * Gi;
    Eigen::Matrix<double, 1, 4> bv, bh;
    for (int i = 0; i < kStages; ++i) {
      bv(i) = T.b[i];
      bh(i) = T.bhat[i];
    }
    const Eigen::Matrix<double, 1, 4> mv = bv * Gi, mh = bh * Gi;
    for (int i = 0; i < kStages; ++i) {
      for (int j = 0; j < i; ++j) {
        a[i][j] = A(i, j);
        C[i][j] = -Gi(i, j);
        c[i] += T.alpha[i][j];
      }
      for (int j = 0; j <= i; ++j) d[i] += G(i, j);
      m[i] = mv(i);
      e[i] = mv(i) - mh(i);
    }
  }
};

}  // namespace

struct RosenbrockSolver::Impl {
  OdeSystem& sys;
  RosenbrockOptions opt;
  Coefficients K;
  int n = 0;
  double t = 0;
  Eigen::VectorXd y, ynew, Y, F, ft, err, atol;
  Eigen::VectorXd u[kStages];
  Eigen::MatrixXd J;
  bool has_jacobian = false;
  int jacobian_age = 0;  // accepted steps since the Jacobian was evaluated
  bool jacobian_fresh = false;
  bool has_ft = false;
  // The partition: P eliminated (J_PP = 0), S factorised.
  std::vector<int> P, S;
  bool use_schur = false;
  Eigen::MatrixXd J_PS, J_SP, J_SS, C_SS, W;
  Eigen::VectorXd bS, bP, xS;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  double h_lu = -1;  // step size of the current factorisation
  double h_next = 0;
  RosenbrockCounters cnt;
  std::string message;

  Impl(OdeSystem& s, const RosenbrockOptions& o)
      : sys(s),
        opt(o),
        K(o.method == RosenbrockMethod::LinearlyImplicitEuler ? Coefficients::euler()
          : o.method == RosenbrockMethod::Ros2                ? Coefficients(Tableau::ros2())
                                                              : Coefficients(Tableau())),
        n(s.size()) {
    if (!sys.hasJacobian()) throw std::invalid_argument("RosenbrockSolver: the system has no Jacobian");
    if (!(opt.fixed_step >= 0)) throw std::invalid_argument("RosenbrockSolver: fixed_step must be >= 0");
    if (opt.method == RosenbrockMethod::LinearlyImplicitEuler && !(opt.fixed_step > 0))
      throw std::invalid_argument("RosenbrockSolver: the linearly implicit Euler method needs a fixed_step");
    y.setZero(n);
    ynew.setZero(n);
    Y.setZero(n);
    F.setZero(n);
    ft.setZero(n);
    err.setZero(n);
    atol.resize(n);
    for (int i = 0; i < n; ++i) atol[i] = opt.atol * sys.absTolScale(i);
    for (auto& v : u) v.setZero(n);
    J.setZero(n, n);
    std::vector<char> inP(static_cast<std::size_t>(n), 0);
    if (opt.schur)
      for (int i : sys.eliminableStates())
        if (i >= 0 && i < n) inP[static_cast<std::size_t>(i)] = 1;
    for (int i = 0; i < n; ++i) (inP[static_cast<std::size_t>(i)] ? P : S).push_back(i);
    if (S.empty()) P.clear();
    h_next = opt.first_step;
  }

  bool evaluateJacobian(const Eigen::VectorXd& fy) {
    if (sys.jacobian(t, y.data(), fy.data(), J.data()) != 0) return false;
    ++cnt.jacobian_evals;
    has_jacobian = true;
    jacobian_age = 0;
    jacobian_fresh = true;
    h_lu = -1;
    use_schur = !P.empty() && J(P, P).isZero(0.0);
    if (use_schur) {
      J_PS = J(P, S);
      J_SP = J(S, P);
      J_SS = J(S, S);
      C_SS.noalias() = J_SP * J_PS;
    }
    return true;
  }

  /// Factorises W = I - h gamma J (or its Schur complement) for step h.
  bool factorize(double h) {
    const double hg = h * K.gamma;
    if (use_schur) {
      W = -hg * J_SS - (hg * hg) * C_SS;
      W.diagonal().array() += 1.0;
      ++cnt.schur_factorizations;
    } else {
      W = -hg * J;
      W.diagonal().array() += 1.0;
    }
    lu.compute(W);
    ++cnt.factorizations;
    h_lu = h;
    const double d = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    return d > 0 && std::isfinite(d);
  }

  /// x = W^-1 x in place.
  void solve(Eigen::VectorXd& x) {
    if (use_schur) {
      const double hg = h_lu * K.gamma;
      bS = x(S);
      bP = x(P);
      bS.noalias() += hg * (J_SP * bP);
      xS = lu.solve(bS);
      bP.noalias() += hg * (J_PS * xS);
      x(S) = xS;
      x(P) = bP;
    } else {
      x = lu.solve(x);
    }
  }

  /// One attempted step of size h from (t, y): writes ynew and the weighted error norm.
  /// Returns > 0 when an RHS failed recoverably (treated as a rejection), < 0 when unrecoverable.
  int attempt(double h, const Eigen::VectorXd& f0, double& norm) {
    // A factorisation for a step within rounding of this one is reused (ticks of equal length
    // give h = t_end - t differing in the last bits); W keeps h_lu, so the stages stay exact
    // for the W-method with A = J h_lu / h.
    if (std::abs(h - h_lu) > 1e-9 * h && !factorize(h)) return 1;
    const double hg = h * K.gamma;
    for (int i = 0; i < K.stages; ++i) {
      if (i == 0) {
        F = f0;
      } else {
        Y = y;
        for (int j = 0; j < i; ++j) Y.noalias() += K.a[i][j] * u[j];
        const int r = sys.rhs(t + K.c[i] * h, Y.data(), F.data());
        ++cnt.rhs_evals;
        if (r != 0) return r;
      }
      for (int j = 0; j < i; ++j) F.noalias() += (K.C[i][j] / h) * u[j];
      if (has_ft) F.noalias() += (K.d[i] * h) * ft;
      u[i] = hg * F;
      solve(u[i]);
    }
    ynew = y;
    err.setZero();
    for (int i = 0; i < K.stages; ++i) {
      ynew.noalias() += K.m[i] * u[i];
      err.noalias() += K.e[i] * u[i];
    }
    if (opt.fixed_step > 0) {  // no error test: only a finite result is required
      norm = 0;
      return ynew.allFinite() ? 0 : 1;
    }
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double w = atol[i] + opt.rtol * std::max(std::abs(y[i]), std::abs(ynew[i]));
      const double r = err[i] / w;
      s += r * r;
    }
    norm = std::sqrt(s / n);
    if (!std::isfinite(norm)) return 1;
    return 0;
  }

  int advance(double tout, double* yout) {
    if (!(tout > t)) {
      for (int i = 0; i < n; ++i) yout[i] = y[i];
      return tout == t ? 0 : -1;
    }
    Eigen::VectorXd f0(n);
    bool f0_valid = false;
    long attempts = 0;
    bool last_rejected = false;
    while (t < tout) {
      if (++attempts > opt.max_num_steps) {
        message = "too many steps before t = " + std::to_string(tout);
        return -2;
      }
      if (!f0_valid) {
        const int r = sys.rhs(t, y.data(), f0.data());
        ++cnt.rhs_evals;
        if (r != 0) {
          message = "the right-hand side failed at the start of a step (t = " + std::to_string(t) + ")";
          return -3;
        }
        has_ft = sys.timeDerivative(t, y.data(), f0.data(), ft.data());
        f0_valid = true;
      }
      if (!has_jacobian || jacobian_age >= opt.jacobian_max_age) {
        if (!evaluateJacobian(f0)) {
          message = "the Jacobian failed at t = " + std::to_string(t);
          return -4;
        }
      }
      // Step size: the controller's proposal, cut to the remaining interval; a remainder of
      // less than two steps is split evenly (no sliver step at the end).
      double h = h_next;
      if (opt.max_step > 0) h = std::min(h, opt.max_step);
      const double rest = tout - t;
      if (opt.fixed_step > 0) {
        // Fixed steps: the rest of the interval in equal steps of at most fixed_step (for a
        // step that divides the interval, exactly fixed_step up to rounding).
        const double k = std::ceil(rest / opt.fixed_step * (1 - 1e-9));
        h = k <= 1 ? rest : rest / k;
      } else if (h >= rest * (1 - 1e-12)) {
        h = rest;
      } else if (2 * h > rest) {
        h = 0.5 * rest;
      }
      if (h < 1e-14 * std::max(1.0, std::abs(t))) {
        message = "step size too small at t = " + std::to_string(t);
        return -5;
      }
      double norm = 0;
      const int r = attempt(h, f0, norm);
      if (r < 0) {
        message = "the right-hand side failed unrecoverably at t = " + std::to_string(t);
        return -3;
      }
      if (r > 0 && opt.fixed_step > 0) {
        message = "a fixed step failed (non-finite state or singular matrix) at t = " + std::to_string(t);
        return -6;
      }
      if (r > 0 || norm > 1.0) {
        ++cnt.rejected;
        // An old Jacobian may be why: refresh it before cutting the step further.
        if (!jacobian_fresh) jacobian_age = opt.jacobian_max_age;
        const double fac = r > 0 ? 0.25 : std::max(opt.fac_min, opt.safety * std::pow(norm, -K.err_exponent));
        h_next = h * std::min(fac, 0.9);
        last_rejected = true;
        continue;
      }
      // Accept.
      const double fac = norm > 0 ? opt.safety * std::pow(norm, -K.err_exponent) : opt.fac_max;
      double grow = std::min(last_rejected ? 1.0 : opt.fac_max, std::max(opt.fac_min, fac));
      const bool clipped = h < h_next;  // cut by the end of the interval: keep the proposal
      h_next = clipped ? std::max(h_next, h * grow) : h * grow;
      t = (h == rest) ? tout : t + h;
      y.swap(ynew);
      ++cnt.steps;
      cnt.last_step = h;
      ++jacobian_age;
      jacobian_fresh = false;
      f0_valid = false;
      last_rejected = false;
    }
    for (int i = 0; i < n; ++i) yout[i] = y[i];
    return 0;
  }
};

RosenbrockSolver::RosenbrockSolver(OdeSystem& system, const RosenbrockOptions& options)
    : impl_(std::make_unique<Impl>(system, options)) {}
RosenbrockSolver::~RosenbrockSolver() = default;

void RosenbrockSolver::reset(double t0, const double* y0, bool keep_step) {
  Impl& I = *impl_;
  I.t = t0;
  for (int i = 0; i < I.n; ++i) I.y[i] = y0[i];
  I.has_jacobian = false;
  I.h_lu = -1;
  if (!keep_step) I.h_next = I.opt.first_step;
}

int RosenbrockSolver::advance(double tout, double* y) { return impl_->advance(tout, y); }
double RosenbrockSolver::time() const { return impl_->t; }
RosenbrockCounters RosenbrockSolver::counters() const { return impl_->cnt; }
const std::string& RosenbrockSolver::errorMessage() const { return impl_->message; }

}  // namespace bruce::ode

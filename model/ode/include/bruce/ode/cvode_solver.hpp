// SUNDIALS CVODE (BDF, Newton, dense direct linear solver) behind a plain C++ interface.
//
// Solves y' = f(t, y) for a stiff system supplied through OdeSystem. The interface carries no
// SUNDIALS types: SUNDIALS 6 is linked statically into this library with hidden visibility,
// because Debian's libSimTKmath exports symbols of an older bundled SUNDIALS that would
// otherwise collide (docs/theory.md section 7). Only the symbols marked BRUCE_ODE_API leave it.
//
// Reference: Hindmarsh et al., "SUNDIALS: Suite of nonlinear and differential/algebraic equation
// solvers", ACM TOMS 31(3), 2005; CVODE user guide v6.4.
//
// Example:
//   MySystem sys;                       // implements OdeSystem
//   bruce::ode::CvodeSolver cv(sys, {}); // rtol 1e-4, atol rtol / 100 by default
//   cv.reset(0.0, y0);
//   cv.setStopTime(1e-3);
//   cv.advance(1e-3, y);                // y now holds y(1 ms)
#pragma once

#include "bruce/ode/ode_system.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bruce::ode {

/// CVODE settings; every field has its default here, and these are the project's defaults (the
/// simulation's IntegratorOptions holds one of these: bruce/model/simulation.hpp).
struct BRUCE_ODE_API CvodeOptions {
  double rtol = 1e-4;  ///< relative tolerance
  /// Absolute tolerance on positions [m, rad] (scaled per state by OdeSystem::absTolScale, so
  /// velocities get 100x); 0 = rtol / 100.
  double atol = 0.0;
  int max_order = 5;                ///< maximum BDF order (1..5)
  double max_step = 0.0;            ///< maximum step [s]; 0 = unlimited
  long max_num_steps = 500000;      ///< maximum internal steps per advance() call
  bool use_system_jacobian = true;  ///< use OdeSystem::jacobian() when available
  int jacobian_every = 0;           ///< max steps between Jacobian evaluations; 0 = CVODE default (51)
  int lsetup_every = 0;             ///< max steps between linear-solver setups; 0 = CVODE default (20)
  bool eigen_lu = true;             ///< Newton systems by Eigen's blocked LU (false: SUNDIALS dense LU)
  bool schur = true;                ///< with eigen_lu: eliminate OdeSystem::eliminableStates() first
  /// Relative change of gamma = h * beta that forces a new Newton matrix; 0 = CVODE's default 0.3.
  /// 0.3 refactorises ~5 times per tick at rtol 1e-6 on the plant; 1.0 costs a few more Newton
  /// convergence failures and saves ~10 % (BENCHMARKS.md).
  double delta_gamma_max_lsetup = 1.0;
  /// Safety factor of the Newton iteration's convergence test (CVodeSetNonlinConvCoef); 0 =
  /// CVODE's default 0.1 (BENCHMARKS.md measures 0.2 and 0.3).
  double nonlin_conv_coef = 0.0;
};

/// Cumulative solver counters (since construction).
struct BRUCE_ODE_API CvodeCounters {
  long steps = 0;
  long rhs_evals = 0;           ///< RHS calls by the integrator
  long rhs_evals_jacobian = 0;  ///< RHS calls for difference-quotient Jacobians
  long jacobian_evals = 0;
  long linear_setups = 0;
  long newton_iterations = 0;
  long newton_failures = 0;  ///< nonlinear convergence failures
  long error_test_failures = 0;
  long reinits = 0;
  long schur_setups = 0;  ///< setups that used the Schur complement
  long restarts = 0;      ///< restartAt() calls that kept the counters
  int last_order = 0;
  double last_step = 0.0;
  /// Adds the event counts of o (steps ... restarts); last_order and last_step are o's.
  CvodeCounters& operator+=(const CvodeCounters& o) {
    steps += o.steps;
    rhs_evals += o.rhs_evals;
    rhs_evals_jacobian += o.rhs_evals_jacobian;
    jacobian_evals += o.jacobian_evals;
    linear_setups += o.linear_setups;
    newton_iterations += o.newton_iterations;
    newton_failures += o.newton_failures;
    error_test_failures += o.error_test_failures;
    reinits += o.reinits;
    schur_setups += o.schur_setups;
    restarts += o.restarts;
    last_order = o.last_order;
    last_step = o.last_step;
    return *this;
  }
};

class BRUCE_ODE_API CvodeSolver {
 public:
  CvodeSolver(OdeSystem& system, const CvodeOptions& options);
  ~CvodeSolver();
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  /// Start (or restart) integration at t0 from y0: forgets all step history.
  void reset(double t0, const double* y0);
  /// reset(), but the first step tries the last step size instead of CVODE's estimate. With
  /// keep_counters the counters go on accumulating (and the restart is not counted as reinit).
  void restartAt(double t0, const double* y0, bool keep_counters = false);
  /// The integrator will not step past tstop (for zero-order-hold inputs that change there).
  void setStopTime(double tstop);
  /// Integrate to tout (<= stop time) and write y(tout) into y. Returns 0 on success, or the
  /// CVODE flag (< 0) on failure; errorMessage() then says why.
  int advance(double tout, double* y);
  double time() const;
  CvodeCounters counters() const;
  const std::string& errorMessage() const;
  /// Diagnostics: the state whose weighted local error estimate was largest in the last step
  /// (the one limiting the step size), or -1.
  int dominantErrorComponent() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bruce::ode

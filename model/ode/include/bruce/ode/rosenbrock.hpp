// ROS34PW2: a one-step, linearly implicit Rosenbrock-W method of order 3 with an embedded
// order-2 solution for step-size control (Rang and Angermann, "New Rosenbrock W-methods of
// order 3 for partial differential algebraic equations of index 1", BIT 45, 2005, table
// "ROS34PW2"). Four stages, one factorisation of W = I - h gamma J per step, no Newton iteration.
// As a W-method its order conditions hold (to order 2 with an arbitrary W, order 3 with the exact
// Jacobian) with an approximate Jacobian, so J may be kept over many steps: here for at most
// jacobian_max_age steps, and refreshed after a rejected step that used an old one.
//
// The stage systems are solved like CVODE's Newton systems in this project: the states of
// OdeSystem::eliminableStates() (whose rows of J do not depend on themselves, J_PP = 0) are
// eliminated by a Schur complement, so only the rest (I - h g J_SS - (h g)^2 J_SP J_PS) is
// factorised; J_SP J_PS is formed once per Jacobian, so a new step size costs one small LU.
//
// ROS2 (Verwer et al. 1999; RosenbrockOptions::method) is the same solver with two stages: order 2
// for any W, L-stable, an embedded order-1 solution; half the right-hand sides of ROS34PW2 per step,
// for loose tolerances.
//
// The same machinery also integrates by the linearly implicit Euler method (one stage,
// (I - h J) k = h f(t, y), y_1 = y + k; order 1, no error estimate) at a fixed step
// (RosenbrockOptions::method, fixed_step): the semi-implicit scheme of MuJoCo-class engines, kept
// as a baseline for the benchmarks (BENCHMARKS.md), not as an accurate integrator.
//
// Example:
//   bruce::ode::RosenbrockSolver rw(sys, {});  // rtol 1e-4, atol 1e-6
//   rw.reset(0.0, y0);
//   rw.advance(1e-3, y);                       // y(1 ms), exactly at t = 1 ms
#pragma once

#include "bruce/ode/ode_system.hpp"

#include <memory>
#include <string>

namespace bruce::ode {

/// Which one-step linearly implicit method RosenbrockSolver integrates with.
enum class RosenbrockMethod {
  Ros34pw2,              ///< order 3, 4 stages, embedded order-2 error estimate, adaptive step
  Ros2,                  ///< order 2, 2 stages (Verwer et al. 1999), embedded order 1, adaptive step
  LinearlyImplicitEuler  ///< order 1, 1 stage, no error estimate: needs fixed_step > 0
};

/// ROS34PW2 settings; every field has its default here.
struct BRUCE_ODE_API RosenbrockOptions {
  RosenbrockMethod method = RosenbrockMethod::Ros34pw2;
  /// > 0: every step this long (an interval advance() cannot cover in whole steps is split into
  /// equal ones no longer than this), no error test; 0: the step-size controller (ROS34PW2 only).
  double fixed_step = 0.0;
  double rtol = 1e-4;           ///< relative tolerance of the embedded error estimate
  double atol = 1e-6;           ///< absolute tolerance (scaled per state by OdeSystem::absTolScale)
  double max_step = 0.0;        ///< [s]; 0 = unlimited
  double first_step = 1e-4;     ///< [s] first trial step after reset()
  long max_num_steps = 500000;  ///< steps (accepted + rejected) per advance() call
  int jacobian_max_age = 20;    ///< accepted steps a Jacobian is reused for (1 = every step)
  bool schur = true;            ///< eliminate OdeSystem::eliminableStates() before the LU
  double safety = 0.9;          ///< step-size controller: h_new = h safety err^(-1/3) (ROS2: ^(-1/2)), ...
  double fac_min = 0.2;         ///< ... clamped to [fac_min, fac_max] h
  double fac_max = 4.0;
};

/// Cumulative counters (since construction).
struct BRUCE_ODE_API RosenbrockCounters {
  long steps = 0;           ///< accepted steps
  long rejected = 0;        ///< steps rejected by the error test (or a failed RHS)
  long rhs_evals = 0;       ///< f calls (ROS34PW2: 4 per attempted step; ROS2: 2; Euler: 1)
  long jacobian_evals = 0;  ///< OdeSystem::jacobian calls
  long factorizations = 0;  ///< LU factorisations of W (or its Schur complement)
  long schur_factorizations = 0;
  double last_step = 0.0;  ///< last accepted step [s]
};

class BRUCE_ODE_API RosenbrockSolver {
 public:
  /// system must implement jacobian() (hasJacobian()); throws std::invalid_argument otherwise, and
  /// for the linearly implicit Euler method without a fixed_step.
  RosenbrockSolver(OdeSystem& system, const RosenbrockOptions& options);
  ~RosenbrockSolver();
  RosenbrockSolver(const RosenbrockSolver&) = delete;
  RosenbrockSolver& operator=(const RosenbrockSolver&) = delete;

  /// Start at t0 from y0: forgets the Jacobian; the next step tries first_step (or, with
  /// keep_step, the step size the controller last proposed).
  void reset(double t0, const double* y0, bool keep_step = false);
  /// Integrate to exactly tout (> time()) and write y(tout) into y. Returns 0 on success, < 0 on
  /// failure (errorMessage() says why: step too small, too many steps, RHS or Jacobian error).
  int advance(double tout, double* y);
  double time() const;
  RosenbrockCounters counters() const;
  const std::string& errorMessage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bruce::ode

// The stiff system y' = f(t, y) that the project's integrators (CVODE, ROS34PW2) solve.
#pragma once

#include <vector>

// The CVODE component is a shared library with hidden visibility: the types it exchanges with
// the rest of the project are exported explicitly.
#if defined(BRUCE_ODE_BUILDING)
#define BRUCE_ODE_API __attribute__((visibility("default")))
#else
#define BRUCE_ODE_API
#endif

namespace bruce::ode {

/// The right-hand side (and optionally the Jacobian) of y' = f(t, y).
class BRUCE_ODE_API OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Number of states.
  virtual int size() const = 0;
  /// ydot = f(t, y). Return 0 on success, > 0 for a recoverable failure (the integrator retries
  /// with a smaller step), < 0 for an unrecoverable one.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  /// Whether jacobian() is implemented; if not, CVODE uses difference quotients (the
  /// Rosenbrock solver requires it).
  virtual bool hasJacobian() const { return false; }
  /// df/dy at (t, y) into J, column-major n x n; fy = f(t, y) is supplied. Return as rhs().
  virtual int jacobian(double /*t*/, const double* /*y*/, const double* /*fy*/, double* /*J*/) { return -1; }
  /// df/dt at (t, y) into ft, if f depends on t explicitly between stop times; return false
  /// (the default) when it does not, and ft is then taken as zero. Used by Rosenbrock methods.
  virtual bool timeDerivative(double /*t*/, const double* /*y*/, const double* /*fy*/, double* /*ft*/) {
    return false;
  }
  /// Per-state scale of the absolute tolerance (atol_i = atol * scale_i). Default 1.
  virtual double absTolScale(int /*i*/) const { return 1.0; }
  /// States P whose derivatives do not depend on P itself in the Jacobian this system supplies
  /// (kinematic rows: q_dot = N u, theta_dot = omega). Then the Newton matrix is the identity on
  /// P x P and the linear solver eliminates P by a Schur complement, factorising only the rest.
  /// It checks the identity block at every setup and falls back to the full LU when it fails.
  virtual std::vector<int> eliminableStates() const { return {}; }
};

}  // namespace bruce::ode

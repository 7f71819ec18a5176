#pragma once
// The 1 kHz zero-order-hold control loop around a Plant.
//
// Tick k at t_k = t_0 + k dt: observe the plant, ask the controller for motor torques, hold them
// constant over [t_k, t_k+1) and integrate. The default integrator is SUNDIALS CVODE (BDF,
// Newton, dense direct solver) over the whole state with CVodeSetStopTime at every tick (no
// re-initialisation: docs/theory.md section 7); Simbody's RungeKuttaMerson and CPodes are
// selectable for comparison. Push edges inside a tick are integrated to exactly.
//
// Example:
//   bruce::model::Simulation sim(plant, {});   // CVODE, rtol 1e-4 (ode::CvodeOptions)
//   sim.setController(&pd);
//   sim.start();
//   sim.runUntil(2.0);
#include "bruce/common/controller.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/ode/cvode_solver.hpp"

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace bruce::model {

/// Ros34pw2: the project's one-step Rosenbrock-W method (bruce/ode/rosenbrock.hpp) on the
/// analytic Jacobian; jacobian_every is then the number of steps a Jacobian is reused.
/// LinearlyImplicitEuler ("lieuler"): the same solver's fixed-step linearly implicit Euler, order 1
/// with no error control, steps of cvode.max_step (0: one step per control tick); a baseline of
/// the benchmarks (the semi-implicit scheme of MuJoCo-class engines), not an accurate integrator.
/// Ros2 ("ros2"): the same solver's two-stage order-2 Rosenbrock-W method (Verwer et al. 1999),
/// half ROS34PW2's right-hand sides per step, for loose tolerances.
enum class IntegratorType { Cvode, RungeKuttaMerson, CPodes, Ros34pw2, LinearlyImplicitEuler, Ros2 };
/// CVODE at a control tick (where the zero-order-hold torques jump): Never keeps the multistep
/// history (stop time only); Always restarts at order 1 with the last step size; Auto restarts
/// only when the last step was under a quarter of the control period and the Jacobian is the
/// analytic one (a restart costs one Jacobian).
enum class TickRestart { Auto, Never, Always };
const char* toString(IntegratorType t);
IntegratorType integratorFromString(const std::string& s);  // throws std::invalid_argument

/// The loop's integrator. Every default lives in ode::CvodeOptions (bruce/ode/cvode_solver.hpp);
/// its fields are CVODE's, and the other integrators read the ones they share:
///   cvode.rtol       every integrator's relative tolerance (Simbody: setAccuracy)
///   cvode.atol       CVODE and ROS34PW2: absolute tolerance on positions [m, rad] (velocities
///                    100x: Plant::absTolScale); 0 = rtol / 100
///   cvode.max_step   every integrator's maximum step [s]; 0 = unlimited (lieuler: its fixed
///                    step, 0 = the control period)
///   cvode.use_system_jacobian  CVODE: Plant::approximateJacobian instead of difference quotients
///   cvode.jacobian_every, cvode.schur  also ROS34PW2's Jacobian age and Schur elimination
struct IntegratorOptions {
  IntegratorType type = IntegratorType::Cvode;
  ode::CvodeOptions cvode;
  TickRestart tick_restart = TickRestart::Auto;
  /// CVODE and ROS34PW2: the right-hand side by Plant::rhsArticulated (the articulated-body
  /// algorithm on Eigen) instead of Simbody's realisation (Plant::rhs). Off by default: the
  /// two agree to rounding, so the outputs would change in their last digits.
  bool articulated_rhs = false;
};

struct SimulationCounters {
  long ticks = 0;
  long steps = 0;               ///< accepted integrator steps
  long rhs_evals = 0;           ///< right-hand-side evaluations (Simbody: realizations)
  long rhs_evals_jacobian = 0;  ///< RHS calls spent on difference-quotient Jacobians
  long jacobian_evals = 0;
  long linear_setups = 0;  ///< Newton-matrix factorisations
  long newton_iterations = 0;
  long newton_failures = 0;
  long error_test_failures = 0;
  long reinits = 0;
  long saturated_ticks = 0;  ///< ticks where a motor torque hit its limit

  /// Calls f(name, value) for every counter (one place for reports and arithmetic).
  template <class F>
  void forEach(F&& f) const {
    f("ticks", ticks);
    f("steps", steps);
    f("rhs_evals", rhs_evals);
    f("rhs_evals_jacobian", rhs_evals_jacobian);
    f("jacobian_evals", jacobian_evals);
    f("linear_setups", linear_setups);
    f("newton_iterations", newton_iterations);
    f("newton_failures", newton_failures);
    f("error_test_failures", error_test_failures);
    f("reinits", reinits);
    f("saturated_ticks", saturated_ticks);
  }
  /// Counters accumulated since `before` (field by field).
  SimulationCounters since(const SimulationCounters& before) const {
    SimulationCounters d = *this;
    long* out = &d.ticks;
    const long* b = &before.ticks;
    for (int i = 0; i < kFields; ++i) out[i] -= b[i];
    return d;
  }
  static constexpr int kFields = 11;
};
static_assert(sizeof(SimulationCounters) == SimulationCounters::kFields * sizeof(long),
              "SimulationCounters: since() walks the fields as an array of long");

/// Everything needed to restart a run exactly: the restored run repeats, bit for bit, the run
/// that continued after snapshot() (taking a snapshot restarts the integrator at that tick).
struct Snapshot {
  double t = 0;
  long tick = 0;
  double t0 = 0;
  Eigen::VectorXd y;
  /// The motor torques applied over the tick before the snapshot (Plant::motorTorques()): a
  /// controller that reads them (the robot-sensing loop's current sensors) sees them again.
  Eigen::VectorXd tau;
  std::vector<double> controller_state;  ///< Controller::saveState() at the snapshot
};

class Simulation {
 public:
  Simulation(Plant& plant, const IntegratorOptions& options, double control_dt = 1e-3);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// nullptr: zero motor torques.
  void setController(Controller* controller);
  /// (Re)start the integrator from the plant's current state and time; resets the controller.
  void start();
  /// Restart the integrator at the current tick (after changing plant parameters), keeping the
  /// tick count and the controller.
  void restartIntegrator();
  /// Settle: run `duration` with Plant::setSettleDamping(c), then switch it off and restart the
  /// integrator. The robot reaches the static equilibrium of the undamped system.
  void settle(double duration, double c);
  /// One control tick.
  void step();
  /// Ticks until time >= t_end. on_tick (optional) sees each tick's observation and torques.
  using TickCallback = std::function<void(const Observation&, const Eigen::VectorXd&)>;
  void runUntil(double t_end, const TickCallback& on_tick = {});

  double time() const;
  double controlDt() const;
  long tick() const;
  const Observation& observation() const;  ///< at the current time
  const Eigen::VectorXd& lastTorques() const;
  SimulationCounters counters() const;
  const IntegratorOptions& options() const;
  Plant& plant();

  Snapshot snapshot();
  void restore(const Snapshot& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Integration failed (CVODE flag or Simbody exception), with the time it happened.
/// The fields are what a failed run's summary.json records (apps/bruce/run_folder.hpp).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  SimulationError(const std::string& what, const char* integrator, double time, int flag)
      : std::runtime_error(what), integrator_(integrator), time_(time), flag_(flag) {}
  /// The integrator's name (toString(IntegratorType)), or "" when not known.
  const std::string& integrator() const { return integrator_; }
  /// Simulated time of the failure [s]; NaN when not known.
  double time() const { return time_; }
  /// The integrator's return flag (CVODE's CV_* codes, negative), 0 when it has none.
  int flag() const { return flag_; }

 private:
  std::string integrator_;
  double time_ = std::numeric_limits<double>::quiet_NaN();
  int flag_ = 0;
};

}  // namespace bruce::model

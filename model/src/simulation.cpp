#include "bruce/model/simulation.hpp"

#include "bruce/ode/cvode_solver.hpp"
#include "bruce/ode/rosenbrock.hpp"
#include "plant_impl.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace bruce::model {

const char* toString(IntegratorType t) {
  switch (t) {
    case IntegratorType::Cvode:
      return "cvode";
    case IntegratorType::RungeKuttaMerson:
      return "rkm";
    case IntegratorType::CPodes:
      return "cpodes";
    case IntegratorType::Ros34pw2:
      return "ros34pw2";
    case IntegratorType::LinearlyImplicitEuler:
      return "lieuler";
    case IntegratorType::Ros2:
      return "ros2";
  }
  return "?";
}

IntegratorType integratorFromString(const std::string& s) {
  if (s == "cvode") return IntegratorType::Cvode;
  if (s == "rkm" || s == "rungekuttamerson") return IntegratorType::RungeKuttaMerson;
  if (s == "cpodes") return IntegratorType::CPodes;
  if (s == "ros34pw2") return IntegratorType::Ros34pw2;
  if (s == "lieuler") return IntegratorType::LinearlyImplicitEuler;
  if (s == "ros2") return IntegratorType::Ros2;
  throw std::invalid_argument("unknown integrator '" + s + "' (cvode, rkm, cpodes, ros34pw2, ros2, lieuler)");
}

namespace {
class PlantOde : public ode::OdeSystem {
 public:
  PlantOde(Plant& p, bool jac, bool aba) : plant(p), analytic(jac), articulated(aba) {}
  int size() const override { return plant.stateSize(); }
  int rhs(double t, const double* y, double* ydot) override {
    return articulated ? plant.rhsArticulated(t, y, ydot) : plant.rhs(t, y, ydot);
  }
  bool hasJacobian() const override { return analytic; }
  int jacobian(double t, const double* y, const double*, double* J) override {
    plant.approximateJacobian(t, y, J);
    return 0;
  }
  double absTolScale(int i) const override { return plant.absTolScale(i); }
  std::vector<int> eliminableStates() const override {
    return analytic ? plant.kinematicStates() : std::vector<int>{};
  }
  Plant& plant;
  bool analytic, articulated;
};
}  // namespace

struct Simulation::Impl {
  Plant& plant;
  IntegratorOptions opt;
  double dt;
  Controller* controller = nullptr;
  double t0 = 0;
  long k = 0;
  Observation obs;
  Eigen::VectorXd tau, y;
  SimulationCounters base_counters;  // saturations, ticks
  ode::CvodeCounters accumulated;    // CVODE counters of earlier re-initialisations
  // CVODE
  std::unique_ptr<PlantOde> ode;
  std::unique_ptr<ode::CvodeSolver> cvode;
  // ROS34PW2
  std::unique_ptr<ode::RosenbrockSolver> rosw;
  // Simbody
  std::unique_ptr<SimTK::Integrator> integ;
  long prev_steps = 0, prev_real = 0, prev_etf = 0, prev_conv = 0, prev_iter = 0;
  bool started = false;
  // The state and time `obs` was taken at (runUntil's per-tick observation): the next step()
  // reuses it instead of observing the same state again (an observation is a function of the
  // state and time only; the parameters it reads are fixed at build).
  std::vector<double> obs_y;
  double obs_t = 0;
  bool obs_marked = false;

  Impl(Plant& p, const IntegratorOptions& o, double d) : plant(p), opt(o), dt(d) {}

  double tickTime(long kk) const { return t0 + static_cast<double>(kk) * dt; }
  bool usesRosenbrockSolver() const {
    return opt.type == IntegratorType::Ros34pw2 || opt.type == IntegratorType::Ros2 ||
           opt.type == IntegratorType::LinearlyImplicitEuler;
  }

  void observe() {
    // With the articulated-body RHS the observation comes from the same Eigen model (equal to
    // Simbody's to rounding): the Simbody realisation and station Jacobians were a third of a tick.
    if (opt.articulated_rhs)
      plant.observeArticulated(obs);
    else
      plant.observe(obs);
    const SimTK::Vector& Y = plant.impl().state.getY();
    obs_y.resize(static_cast<std::size_t>(Y.size()));
    for (int i = 0; i < Y.size(); ++i) obs_y[static_cast<std::size_t>(i)] = Y[i];
    obs_t = plant.time();
    obs_marked = true;
  }
  /// Observe unless `obs` is already of the plant's current state and time (bit for bit).
  void observeIfChanged() {
    if (obs_marked && plant.time() == obs_t) {
      const SimTK::Vector& Y = plant.impl().state.getY();
      bool same = static_cast<std::size_t>(Y.size()) == obs_y.size();
      for (int i = 0; same && i < Y.size(); ++i) same = Y[i] == obs_y[static_cast<std::size_t>(i)];
      if (same) return;
    }
    observe();
  }

  void startIntegrator() {
    y = plant.state();
    const double t = plant.time();
    if (opt.type == IntegratorType::Cvode) {
      if (!cvode) {
        ode = std::make_unique<PlantOde>(plant, opt.cvode.use_system_jacobian, opt.articulated_rhs);
        cvode = std::make_unique<ode::CvodeSolver>(*ode, opt.cvode);
      }
      // CVODE's counters restart with CVodeReInit: keep the totals.
      accumulated += cvode->counters();
      cvode->reset(t, y.data());
    } else if (usesRosenbrockSolver()) {
      if (!rosw) {
        ode = std::make_unique<PlantOde>(plant, /*jac=*/true, opt.articulated_rhs);
        ode::RosenbrockOptions ro;
        const ode::CvodeOptions& co = opt.cvode;  // the shared fields (simulation.hpp)
        ro.rtol = co.rtol;
        ro.atol = co.atol > 0 ? co.atol : co.rtol / 100.0;
        ro.max_step = co.max_step;
        ro.max_num_steps = co.max_num_steps;
        if (co.jacobian_every > 0) ro.jacobian_max_age = co.jacobian_every;
        ro.schur = co.schur;
        if (opt.type == IntegratorType::Ros2) ro.method = ode::RosenbrockMethod::Ros2;
        if (opt.type == IntegratorType::LinearlyImplicitEuler) {
          ro.method = ode::RosenbrockMethod::LinearlyImplicitEuler;
          ro.fixed_step = co.max_step > 0 ? co.max_step : dt;
        }
        rosw = std::make_unique<ode::RosenbrockSolver>(*ode, ro);
      }
      rosw->reset(t, y.data());
    } else {
      auto& P = plant.impl();
      if (integ) {
        // keep statistics across restarts
        prev_steps += integ->getNumStepsTaken();
        prev_real += integ->getNumRealizations();
        prev_etf += integ->getNumErrorTestFailures();
        prev_conv += integ->getNumConvergenceTestFailures();
        prev_iter += integ->getNumIterations();
        ++base_counters.reinits;
      }
      if (opt.type == IntegratorType::RungeKuttaMerson)
        integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(P.system);
      else
        integ =
            std::make_unique<SimTK::CPodesIntegrator>(P.system, SimTK::CPodes::BDF, SimTK::CPodes::Newton);
      integ->setAccuracy(opt.cvode.rtol);
      if (opt.cvode.max_step > 0) integ->setMaximumStepSize(opt.cvode.max_step);
      integ->setReturnEveryInternalStep(false);
      integ->initialize(P.state);
    }
  }

  bool restart_next = false;  // set at a tick: the inputs just changed

  void integrateTo(double t_next) {
    restart_next = true;
    // Split at push edges inside the tick, so the discontinuity is a stop time.
    const PushParams& push = plant.push();
    const double t_now = plant.time();
    const double p0 = push.pulseStart(t_now + 1e-12);
    double edges[2] = {p0, p0 + push.duration};
    for (double e : edges)
      if (push.enabled && e > t_now + 1e-12 && e < t_next - 1e-12) integrateSegment(e);
    integrateSegment(t_next);
  }

  void integrateSegment(double t_end) {
    if (opt.type == IntegratorType::Cvode) {
      // Tick restart policy: when CVODE already takes several steps per control period, its
      // multistep history across the input jump costs more (failed error tests, order cuts)
      // than a fresh order-1 start with the last step size (measured in BENCHMARKS.md).
      if (restart_next && opt.tick_restart != TickRestart::Never) {
        const double h = cvode->counters().last_step;
        // Auto needs the analytic Jacobian: a restart costs one Jacobian, which by difference
        // quotients is a whole RHS per state.
        if (opt.tick_restart == TickRestart::Always ||
            (opt.cvode.use_system_jacobian && h > 0 && h < 0.125 * dt))
          cvode->restartAt(plant.time(), y.data(), /*keep_counters=*/true);
      }
      restart_next = false;
      cvode->setStopTime(t_end);
      const int flag = cvode->advance(t_end, y.data());
      if (flag < 0) {
        std::ostringstream os;
        os << "CVODE failed at t = " << cvode->time() << " s (flag " << flag
           << "): " << cvode->errorMessage();
        throw SimulationError(os.str(), toString(opt.type), cvode->time(), flag);
      }
      plant.setTime(t_end);
      plant.setState(y);
    } else if (usesRosenbrockSolver()) {
      restart_next = false;
      const int flag = rosw->advance(t_end, y.data());
      if (flag < 0) {
        std::ostringstream os;
        os << (opt.type == IntegratorType::Ros34pw2 ? "ROS34PW2"
               : opt.type == IntegratorType::Ros2   ? "ROS2"
                                                    : "linearly implicit Euler")
           << " failed at t = " << rosw->time() << " s: " << rosw->errorMessage();
        throw SimulationError(os.str(), toString(opt.type), rosw->time(), flag);
      }
      plant.setTime(t_end);
      plant.setState(y);
    } else {
      auto& P = plant.impl();
      try {
        // Inputs live outside the State: invalidate the cached derivatives of the advanced
        // state so the next step re-evaluates them with the new torques. Like CVODE with its
        // stop time, the integrator keeps its history (no reinitialize(): for CPodes that is a
        // restart with a fresh difference-quotient Jacobian every tick).
        integ->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
        SimTK::Integrator::SuccessfulStepStatus st;
        do {
          st = integ->stepTo(t_end, t_end);
          if (st == SimTK::Integrator::EndOfSimulation)
            throw SimulationError("Simbody integrator ended early", toString(opt.type), integ->getTime(), 0);
        } while (integ->getTime() < t_end);
        if (integ->getAdvancedTime() != t_end)
          throw SimulationError("Simbody integrator stepped past the control tick", toString(opt.type),
                                integ->getTime(), 0);
      } catch (const SimTK::Exception::Base& e) {
        throw SimulationError(std::string("Simbody integrator failed: ") + e.what(), toString(opt.type),
                              integ->getTime(), 0);
      }
      const SimTK::State& s = integ->getState();
      P.state.setTime(s.getTime());
      P.state.updY() = s.getY();
    }
  }
};

Simulation::Simulation(Plant& plant, const IntegratorOptions& options, double control_dt)
    : impl_(std::make_unique<Impl>(plant, options, control_dt)) {
  if (!(control_dt > 0)) throw std::invalid_argument("control_dt must be positive");
  impl_->obs = plant.makeObservation();
  impl_->tau = Eigen::VectorXd::Zero(plant.numActuators());
}

Simulation::~Simulation() = default;

void Simulation::setController(Controller* c) { impl_->controller = c; }

void Simulation::start() {
  Impl& I = *impl_;
  I.t0 = I.plant.time();
  I.k = 0;
  I.startIntegrator();
  I.observe();
  if (I.controller) I.controller->reset(I.obs);
  I.started = true;
}

void Simulation::step() {
  Impl& I = *impl_;
  if (!I.started) start();
  I.observeIfChanged();
  if (I.controller && I.controller->needsDynamics()) I.plant.observeDynamics(I.obs);
  if (I.controller)
    I.controller->compute(I.obs, I.tau);
  else
    I.tau.setZero();
  I.plant.setMotorTorques(I.tau);
  if ((I.plant.motorTorques() - I.tau).cwiseAbs().maxCoeff() > 0) ++I.base_counters.saturated_ticks;
  I.integrateTo(I.tickTime(I.k + 1));
  ++I.k;
  ++I.base_counters.ticks;
}

void Simulation::runUntil(double t_end, const TickCallback& on_tick) {
  Impl& I = *impl_;
  if (!I.started) start();
  while (I.tickTime(I.k) < t_end - 1e-9 * I.dt) {
    step();
    if (on_tick) {
      I.observe();
      on_tick(I.obs, I.plant.motorTorques());
    }
  }
  I.observeIfChanged();
}

void Simulation::restartIntegrator() { impl_->startIntegrator(); }

void Simulation::settle(double duration, double c) {
  Impl& I = *impl_;
  if (!I.started) start();
  const double old = I.plant.settleDamping();
  I.plant.setSettleDamping(c);
  restartIntegrator();
  runUntil(time() + duration);
  I.plant.setSettleDamping(old);
  restartIntegrator();
}

double Simulation::time() const { return impl_->plant.time(); }
double Simulation::controlDt() const { return impl_->dt; }
long Simulation::tick() const { return impl_->k; }
const Observation& Simulation::observation() const { return impl_->obs; }
const Eigen::VectorXd& Simulation::lastTorques() const { return impl_->plant.motorTorques(); }
const IntegratorOptions& Simulation::options() const { return impl_->opt; }
Plant& Simulation::plant() { return impl_->plant; }

SimulationCounters Simulation::counters() const {
  const Impl& I = *impl_;
  SimulationCounters c = I.base_counters;
  if (I.cvode) {
    const ode::CvodeCounters now = I.cvode->counters();
    ode::CvodeCounters cc = I.accumulated;
    cc += now;
    c.steps = cc.steps;
    c.rhs_evals = cc.rhs_evals;
    c.rhs_evals_jacobian = cc.rhs_evals_jacobian;
    c.jacobian_evals = cc.jacobian_evals;
    c.linear_setups = cc.linear_setups;
    c.newton_iterations = cc.newton_iterations;
    c.newton_failures = cc.newton_failures;
    c.error_test_failures = cc.error_test_failures;
    c.reinits = now.reinits;
  } else if (I.rosw) {
    const ode::RosenbrockCounters r = I.rosw->counters();
    c.steps = r.steps;
    c.rhs_evals = r.rhs_evals;
    c.jacobian_evals = r.jacobian_evals;
    c.linear_setups = r.factorizations;
    c.error_test_failures = r.rejected;
  } else if (I.integ) {
    c.steps = I.prev_steps + I.integ->getNumStepsTaken();
    c.rhs_evals = I.prev_real + I.integ->getNumRealizations();
    c.error_test_failures = I.prev_etf + I.integ->getNumErrorTestFailures();
    c.newton_failures = I.prev_conv + I.integ->getNumConvergenceTestFailures();
    c.newton_iterations = I.prev_iter + I.integ->getNumIterations();
  }
  return c;
}

Snapshot Simulation::snapshot() {
  Impl& I = *impl_;
  Snapshot s;
  s.t = I.plant.time();
  s.tick = I.k;
  s.t0 = I.t0;
  s.y = I.plant.state();
  s.tau = I.plant.motorTorques();
  if (I.controller) s.controller_state = I.controller->saveState();
  // Restart the integrator here so that continuing and restoring follow the same path.
  I.startIntegrator();
  return s;
}

void Simulation::restore(const Snapshot& s) {
  Impl& I = *impl_;
  I.plant.setTime(s.t);
  I.plant.setState(s.y);
  if (s.tau.size() == I.plant.numActuators()) I.plant.setMotorTorques(s.tau);
  I.t0 = s.t0;
  I.k = s.tick;
  I.startIntegrator();
  I.observe();
  if (I.controller) {
    I.controller->reset(I.obs);
    I.controller->restoreState(s.controller_state);
  }
  I.started = true;
}

}  // namespace bruce::model

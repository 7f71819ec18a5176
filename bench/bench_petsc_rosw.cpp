// bench_petsc_rosw: PETSc's TSROSW with the same Rang-Angermann method (TSROSWRA34PW2) beside the
// project's own ROS34PW2 (bruce/ode/rosenbrock.hpp) and CVODE, on the standard trial.
//
// The standard trial of bench_integrators: the configured robot (data/configs/stand_push.yaml)
// settled 8 s under the joint PD with settling damping (CVODE, rtol 1e-8), snapshotted, then 2 s
// containing the default push under the 1 kHz zero-order-hold joint PD. The project's integrators
// run through model::Simulation; PETSc's runs through its own tick loop on the same plant: at
// every tick the plant is observed, the PD's torques are held, and TSSolve integrates to the next
// tick exactly (TS_EXACTFINALTIME_MATCHSTEP) with Plant::rhs and Plant::approximateJacobian (the
// same analytic Jacobian ROS34PW2 uses) in PETSc's implicit form, a dense LU (KSPPREONLY + PCLU), absolute
// tolerances scaled per state like the other integrators'. Every run's CoM at each tick is compared with a
// CVODE rtol 1e-9 reference. PETSc options given after `--` go to PETSc's options database
// (e.g. `-- -snes_lag_jacobian 20 -snes_lag_jacobian_persists` to reuse Jacobians over steps).
//
// A program, not a test: BENCHMARKS.md records the figures of one run.
#include "bench_machine.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/run.hpp"
#include "bruce/version.hpp"

#include <fmt/core.h>
#include <petscts.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using bruce::model::IntegratorOptions;
using bruce::model::IntegratorType;
using bruce::model::Plant;

double kTrial = 2.0;  // [s], the standard trial (--trial shortens it)

struct Setup {
  bruce::scenario::SimConfig cfg;
  std::unique_ptr<Plant> plant;
  bruce::model::Snapshot snap;
};

struct Row {
  std::string name;
  double rtol = 0;
  double wall = std::numeric_limits<double>::infinity();      ///< [s], minimum over repeats
  double max_err = std::numeric_limits<double>::quiet_NaN();  ///< [m] CoM against the reference
  long steps = 0, rejected = 0, rhs = 0, jacobians = 0, factorizations = 0;
  std::string note;
};

double maxErr(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& ref) {
  if (a.size() != ref.size()) return std::numeric_limits<double>::quiet_NaN();
  double e = 0;
  for (std::size_t k = 0; k < a.size(); ++k) e = std::max(e, (a[k] - ref[k]).norm());
  return e;
}

/// The project's integrators through Simulation; CoM after every tick.
Row simulationTrial(Setup& S, const std::string& name, const IntegratorOptions& opt, int repeat,
                    std::vector<Eigen::Vector3d>& com) {
  Row r;
  r.name = name;
  r.rtol = opt.rtol;
  for (int rep = 0; rep < repeat; ++rep) {
    bruce::control::JointPd pd({S.cfg.controller.kp, S.cfg.controller.kd});
    bruce::model::Simulation sim(*S.plant, opt, S.cfg.control_dt);
    sim.setController(&pd);
    sim.restore(S.snap);
    const bruce::model::SimulationCounters c0 = sim.counters();
    com.clear();
    const auto t0 = Clock::now();
    while (sim.time() < S.snap.t + kTrial - 1e-9) {
      sim.step();
      com.push_back(S.plant->com());
    }
    r.wall = std::min(r.wall, std::chrono::duration<double>(Clock::now() - t0).count());
    const bruce::model::SimulationCounters c = sim.counters().since(c0);
    r.steps = c.steps, r.rejected = c.error_test_failures, r.rhs = c.rhs_evals,
    r.jacobians = c.jacobian_evals;
    r.factorizations = c.linear_setups;
  }
  return r;
}

/// What PETSc's callbacks need.
struct PetscCtx {
  Plant* plant = nullptr;
  long rhs = 0, jacobians = 0;
};

// PETSc's implicit form, F(t, y, y') = y' - f(t, y) = 0, with dF/dy + shift dF/dy' = shift I - df/dy.
// (Given as an RHS function + RHS Jacobian, PETSc 3.18's TSROSW never called the Jacobian on
// this problem - gdb: TSComputeIJacobian ran, TSComputeRHSJacobian did not - and integrated with
// J = 0, i.e. explicitly, at ~2300 steps per tick; the implicit form has no such path.)
PetscErrorCode ifunctionFn(TS, PetscReal t, Vec y, Vec ydot, Vec F, void* p) {
  auto* c = static_cast<PetscCtx*>(p);
  const PetscScalar *yy, *yd;
  PetscScalar* ff;
  PetscCall(VecGetArrayRead(y, &yy));
  PetscCall(VecGetArrayRead(ydot, &yd));
  PetscCall(VecGetArray(F, &ff));
  const int n = c->plant->stateSize();
  const int bad = c->plant->rhs(t, yy, ff);
  ++c->rhs;
  for (int i = 0; i < n; ++i) ff[i] = bad ? std::numeric_limits<double>::quiet_NaN() : yd[i] - ff[i];
  PetscCall(VecRestoreArray(F, &ff));
  PetscCall(VecRestoreArrayRead(ydot, &yd));
  PetscCall(VecRestoreArrayRead(y, &yy));
  return 0;
}

PetscErrorCode ijacobianFn(TS, PetscReal t, Vec y, Vec, PetscReal shift, Mat A, Mat, void* p) {
  auto* c = static_cast<PetscCtx*>(p);
  const PetscScalar* yy;
  PetscScalar* J;
  const int n = c->plant->stateSize();
  PetscCall(VecGetArrayRead(y, &yy));
  PetscCall(MatDenseGetArray(A, &J));  // column-major, leading dimension n: the layout the plant writes
  c->plant->approximateJacobian(t, yy, J);
  ++c->jacobians;
  for (int k = 0; k < n * n; ++k) J[k] = -J[k];
  for (int i = 0; i < n; ++i) J[i + i * n] += shift;
  PetscCall(MatDenseRestoreArray(A, &J));
  PetscCall(VecRestoreArrayRead(y, &yy));
  return 0;
}

#define CHK(expr)                                                                                    \
  do {                                                                                               \
    const PetscErrorCode ierr_ = (expr);                                                             \
    if (ierr_)                                                                                       \
      throw std::runtime_error(fmt::format("PETSc error {} in {}", static_cast<int>(ierr_), #expr)); \
  } while (0)

Row petscTrial(Setup& S, double rtol, int repeat, const std::string& note,
               std::vector<Eigen::Vector3d>& com) {
  Row r;
  r.name = "petsc tsrosw ra34pw2";
  r.rtol = rtol;
  r.note = note;
  Plant& plant = *S.plant;
  const int n = plant.stateSize();
  for (int rep = 0; rep < repeat; ++rep) {
    bruce::control::JointPd pd({S.cfg.controller.kp, S.cfg.controller.kd});
    // The plant at the snapshot, the PD with its reference from it.
    bruce::model::Simulation sim(plant, {}, S.cfg.control_dt);
    sim.setController(&pd);
    sim.restore(S.snap);
    bruce::Observation obs = plant.makeObservation();
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(plant.numActuators());

    PetscCtx ctx{&plant, 0, 0};
    TS ts;
    Vec y, atol;
    Mat J;
    SNES snes;
    KSP ksp;
    PC pc;
    CHK(TSCreate(PETSC_COMM_SELF, &ts));
    CHK(TSSetProblemType(ts, TS_NONLINEAR));
    CHK(TSSetType(ts, TSROSW));
    CHK(TSRosWSetType(ts, TSROSWRA34PW2));
    CHK(VecCreateSeq(PETSC_COMM_SELF, n, &y));
    CHK(VecDuplicate(y, &atol));
    CHK(MatCreateSeqDense(PETSC_COMM_SELF, n, n, nullptr, &J));
    CHK(TSSetIFunction(ts, nullptr, ifunctionFn, &ctx));
    CHK(TSSetIJacobian(ts, J, J, ijacobianFn, &ctx));
    // The tolerances of IntegratorOptions: atol = rtol / 100, scaled per state.
    for (int i = 0; i < n; ++i) CHK(VecSetValue(atol, i, rtol / 100 * plant.absTolScale(i), INSERT_VALUES));
    CHK(VecAssemblyBegin(atol));
    CHK(VecAssemblyEnd(atol));
    CHK(TSSetTolerances(ts, 0.0, atol, rtol, nullptr));
    CHK(TSGetSNES(ts, &snes));
    CHK(SNESGetKSP(snes, &ksp));
    CHK(KSPSetType(ksp, KSPPREONLY));
    CHK(KSPGetPC(ksp, &pc));
    CHK(PCSetType(pc, PCLU));
    CHK(TSSetExactFinalTime(ts, TS_EXACTFINALTIME_MATCHSTEP));
    CHK(TSSetMaxSteps(ts, 100000000));
    CHK(TSSetFromOptions(ts));
    {
      PetscScalar* yy;
      CHK(VecGetArray(y, &yy));
      std::copy(S.snap.y.data(), S.snap.y.data() + n, yy);
      CHK(VecRestoreArray(y, &yy));
    }
    CHK(TSSetTime(ts, S.snap.t));
    CHK(TSSetTimeStep(ts, 1e-4));
    com.clear();
    const long ticks = std::lround(kTrial / S.cfg.control_dt);
    const auto t0 = Clock::now();
    bool failed = false;
    for (long k = 0; k < ticks && !failed; ++k) {
      const double t_next = S.snap.t + (k + 1) * S.cfg.control_dt;
      {
        const PetscScalar* yy;
        CHK(VecGetArrayRead(y, &yy));
        plant.setState(Eigen::Map<const Eigen::VectorXd>(yy, n));
        CHK(VecRestoreArrayRead(y, &yy));
      }
      plant.observe(obs);
      pd.compute(obs, tau);
      plant.setMotorTorques(tau);
      CHK(TSSetMaxTime(ts, t_next));
      if (TSSolve(ts, y)) failed = true;
      TSConvergedReason reason;
      CHK(TSGetConvergedReason(ts, &reason));
      if (reason < 0) failed = true;
      const PetscScalar* yy;
      CHK(VecGetArrayRead(y, &yy));
      plant.setState(Eigen::Map<const Eigen::VectorXd>(yy, n));
      CHK(VecRestoreArrayRead(y, &yy));
      com.push_back(plant.com());
    }
    r.wall = std::min(r.wall, std::chrono::duration<double>(Clock::now() - t0).count());
    PetscInt steps, rejected;
    CHK(TSGetStepNumber(ts, &steps));
    CHK(TSGetStepRejections(ts, &rejected));
    r.steps = steps, r.rejected = rejected, r.rhs = ctx.rhs, r.jacobians = ctx.jacobians;
    r.factorizations = -1;  // not counted: PCLU refactorises whenever the shifted operator changes
    if (failed) r.note += (r.note.empty() ? "" : "; ") + std::string("TSSolve failed");
    CHK(MatDestroy(&J));
    CHK(VecDestroy(&atol));
    CHK(VecDestroy(&y));
    CHK(TSDestroy(&ts));
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // Our options before `--`, PETSc's after it.
  std::string config = "data/configs/stand_push.yaml";
  std::vector<double> rtols{1e-4, 1e-5, 1e-6};
  int repeat = 3;
  int split = argc;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--") split = i;
  for (int i = 1; i < split; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < split) {
      config = argv[++i];
    } else if (a == "--trial" && i + 1 < split) {
      kTrial = std::clamp(std::atof(argv[++i]), 0.01, 2.0);
    } else if (a == "--repeat" && i + 1 < split) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--rtols" && i + 1 < split) {
      rtols.clear();
      std::string s = argv[++i];
      for (std::size_t p = 0; p < s.size();) {
        const std::size_t q = s.find(',', p);
        rtols.push_back(std::stod(s.substr(p, q - p)));
        p = q == std::string::npos ? s.size() : q + 1;
      }
    } else {
      std::cerr << "usage: bench_petsc_rosw [--config FILE] [--rtols a,b,..] [--repeat N] [--trial S] [-- "
                   "PETSc options]\n";
      return 2;
    }
  }
  int pargc = argc - split;
  std::vector<char*> pargv{argv[0]};
  for (int i = split + 1; i < argc; ++i) pargv.push_back(argv[i]);
  pargv.push_back(nullptr);
  char** pargv_p = pargv.data();
  if (PetscInitialize(&pargc, &pargv_p, nullptr, nullptr)) return 1;
  std::string petsc_opts;
  for (int i = split + 1; i < argc; ++i) petsc_opts += std::string(i > split + 1 ? " " : "") + argv[i];

  const std::string load_start = bruce::bench::loadAverage();
  Setup S;
  S.cfg = bruce::scenario::loadSimConfig(config);
  S.plant = bruce::scenario::makePlant(S.cfg);
  bruce::scenario::SimConfig settle_cfg = S.cfg;
  settle_cfg.integrator.rtol = 1e-8;
  S.snap = bruce::scenario::settledSnapshot(*S.plant, settle_cfg, 8.0);
  bruce::model::PushParams push = S.cfg.push;
  push.start += S.snap.t;
  S.plant->setPush(push);

  std::vector<Eigen::Vector3d> ref, com;
  IntegratorOptions ro;
  ro.rtol = 1e-9;
  const Row ref_row = simulationTrial(S, "cvode reference", ro, 1, ref);
  std::vector<Row> rows;
  for (double rtol : rtols) {
    IntegratorOptions o;
    o.rtol = rtol;
    o.type = IntegratorType::Cvode;
    rows.push_back(simulationTrial(S, "cvode", o, repeat, com));
    rows.back().max_err = maxErr(com, ref);
    o.type = IntegratorType::Ros34pw2;
    rows.push_back(simulationTrial(S, "ros34pw2 (project)", o, repeat, com));
    rows.back().max_err = maxErr(com, ref);
    rows.push_back(petscTrial(S, rtol, repeat, petsc_opts, com));
    rows.back().max_err = maxErr(com, ref);
  }
  std::cout << fmt::format(
      "# bench_petsc_rosw\n\n- version: {}\n- machine: {} CPUs (nproc), {}; load average {} at start, {} at "
      "end\n"
      "- date: {}\n- config: {}; reference CVODE rtol 1e-9 ({:.1f} s wall)\n- PETSc options: {}\n\n",
      bruce::kVersion, bruce::bench::nproc(), bruce::bench::cpuModel(), load_start,
      bruce::bench::loadAverage(), bruce::bench::utcNow(), config, ref_row.wall,
      petsc_opts.empty() ? "(none)" : petsc_opts);
  std::cout << "| run | rtol | wall [s] | RTF | steps | rejected | RHS | Jacobians | factorisations | max "
               "CoM err [mm] | "
               "note |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    std::cout << fmt::format("| {} | {:g} | {:.3f} | {:.2f} | {} | {} | {} | {} | {} | {:.2e} | {} |\n",
                             r.name, r.rtol, r.wall, kTrial / r.wall, r.steps, r.rejected, r.rhs, r.jacobians,
                             r.factorizations < 0 ? std::string("n/a") : std::to_string(r.factorizations),
                             1e3 * r.max_err, r.note);
  std::cout << "\nwall = minimum of " << repeat << " runs of the tick loop.\n";
  PetscFinalize();
  return 0;
}

// bench_verify (Google Benchmark): the cost of the Lyapunov audit. The same PSC run (settled
// BRUCE, stand_push.yaml, default 0.2 N s push 0.1 s after the hand-over, 1 s simulated) with
// and without LyapunovAudit::afterStep at every tick, for the min_norm law, the tank formulation
// (docs/psc.md section 7) and the tank with the springs in its storage (section 11.2). Target: audited /
// plain <= 2 (issue 17: <= 1.5).
//
// Usage: bench_verify [--benchmark_repetitions=N] [google benchmark flags]
//        (run from the repository root: it reads data/configs/stand_push.yaml)
#include "bruce/control/psc.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "fixtures.hpp"

#include <benchmark/benchmark.h>

#include <memory>

namespace {

using namespace bruce;

/// The settled robot (2 s under the configured joint PD, push cleared) and the PSC's actuator model.
struct Setup {
  test::StandingRobot robot{false, scenario::bundledConfig()};
  scenario::SimConfig& cfg = robot.cfg;
  model::Plant* plant = robot.plant.get();
  model::Snapshot snap = robot.settleUnderPd(2.0);
  control::PscActuators act = scenario::pscActuators(plant->params());
  Setup() { snap.controller_state.clear(); }
};

Setup& setup() {
  static Setup s;
  return s;
}

void run(benchmark::State& state, bool audited,
         control::PscFormulation formulation = control::PscFormulation::MinNorm,
         bool spring_storage = false) {
  Setup& S = setup();
  model::PushParams push = scenario::SimConfig::defaultPush();
  push.start = S.snap.t + 0.1;
  S.plant->setPush(push);
  long steps = 0;
  for (auto _ : state) {
    control::PscOptions opt;
    opt.formulation = formulation;
    opt.tank_spring_storage = spring_storage;
    control::PscController psc(S.act, opt);
    model::Simulation sim(*S.plant, S.cfg.integrator, S.cfg.control_dt);
    sim.setController(&psc);
    sim.restore(S.snap);
    std::unique_ptr<scenario::LyapunovAudit> audit;
    if (audited) {
      audit = std::make_unique<scenario::LyapunovAudit>(*S.plant, scenario::AuditDesign::of(psc));
      audit->begin();
    }
    const double t_end = S.snap.t + 1.0;
    while (sim.time() < t_end - 1e-9) {
      sim.step();
      ++steps;
      if (audit) {
        audit->afterStep(psc.lastStep());
      }
    }
    if (audit) benchmark::DoNotOptimize(audit->summary().max_R);
  }
  state.counters["ticks_per_run"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
}

void BM_PscRun(benchmark::State& state) { run(state, false); }
void BM_PscRunAudited(benchmark::State& state) { run(state, true); }
void BM_PscTankRun(benchmark::State& state) { run(state, false, control::PscFormulation::Tank); }
void BM_PscTankRunAudited(benchmark::State& state) { run(state, true, control::PscFormulation::Tank); }
void BM_PscTankSpringRun(benchmark::State& state) { run(state, false, control::PscFormulation::Tank, true); }
void BM_PscTankSpringRunAudited(benchmark::State& state) {
  run(state, true, control::PscFormulation::Tank, true);
}

}  // namespace

BENCHMARK(BM_PscRun)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PscRunAudited)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PscTankRun)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PscTankRunAudited)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PscTankSpringRun)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PscTankSpringRunAudited)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();

#include "bruce/scenario/psc_run.hpp"

#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"

#include <cmath>

namespace bruce::scenario {

AuditedPscRun runAuditedPsc(model::Plant& plant, const model::Snapshot& snap, const AuditedPscSpec& spec) {
  AuditedPscRun r;
  plant.setPush(spec.push);
  control::PscController psc(spec.actuators, spec.options);
  model::Simulation sim(plant, spec.integrator, spec.control_dt);
  SensedController sensed(spec.sensing, spec.urdf, plant, &psc);
  sim.setController(sensed.get());
  model::Snapshot s = snap;
  s.controller_state.clear();
  s.tick = std::lround((s.t - s.t0) / spec.control_dt);  // the same tick unless the period differs
  sim.restore(s);
  LyapunovAudit audit(plant, AuditDesign::of(psc), spec.audit);
  audit.begin();
  const double dt = spec.control_dt;
  const long inject_tick = spec.inject != 0 && spec.inject_at >= 0
                               ? sim.tick() + std::lround((spec.inject_at - sim.time()) / dt)
                               : -1;
  const double com_z_start = sim.observation().com_W.z();
  auto keep = [&] {
    if (!spec.keep_rows) return;
    r.obs.push_back(sim.observation());
    r.push_force.push_back(spec.push.forceAt(sim.time()));
  };
  try {
    while (sim.time() < spec.t_end - 1e-9 * dt) {
      const long k = sim.tick();
      sim.step();
      audit.afterStep(psc.lastStep(), k == inject_tick ? spec.inject : 0.0);
      keep();
      const std::string why = fallReason(sim.observation(), com_z_start);
      if (!why.empty()) {
        r.fell = true;
        r.failure = why;
        r.failure_time = sim.time();
        break;
      }
    }
  } catch (const model::SimulationError& e) {
    r.integration_failed = true;
    r.failure = e.what();
    r.failure_time = std::isfinite(e.time()) ? e.time() : sim.time();
    r.error = e;
  }
  r.summary = audit.summary();
  r.counters = psc.counters();
  if (spec.keep_rows) r.rows = audit.rows();
  return r;
}

}  // namespace bruce::scenario

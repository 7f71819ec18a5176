#include "bruce/scenario/psc_run.hpp"

#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace bruce::scenario {

namespace {

/// The PSC with a compensation player in front of it: per tick, the player's output goes into the
/// law's CF-CIC, then the law computes. Time-indexed playback fires the player at the push tick.
/// compute() neither allocates nor throws (the player's step() and the law's compute() do not).
class CompensatedPsc final : public Controller {
 public:
  CompensatedPsc(control::PscController& psc, const CompensationPlayback& c, double push_start, double dt)
      : psc_(psc),
        player_(c.u, c.rule, c.triggered ? c.start_offset : 0),
        triggered_(c.triggered),
        push_start_(push_start),
        dt_(dt) {}
  void reset(const Observation& first) override {
    psc_.reset(first);
    player_.reset();
    fired_ = false;
  }
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    if (!triggered_ && !fired_ && obs.t >= push_start_ - 1e-9 * dt_) {
      player_.fire();
      fired_ = true;
    }
    psc_.cic().setCompensation(player_.step(ilc::CompensationPlayer::triggerQuantity(obs)));
    psc_.compute(obs, tau);
  }
  const char* name() const noexcept override { return "psc+compensation"; }
  bool needsDynamics() const noexcept override { return true; }
  const ilc::CompensationPlayer& player() const noexcept { return player_; }

 private:
  control::PscController& psc_;
  ilc::CompensationPlayer player_;
  bool triggered_;
  double push_start_, dt_;
  bool fired_ = false;
};

/// The controller computed every n-th simulator tick, its torques held in between (audit_substeps).
class HeldOverSubsteps final : public Controller {
 public:
  HeldOverSubsteps(Controller& inner, int n) : inner_(inner), n_(n) {}
  void reset(const Observation& first) override {
    inner_.reset(first);
    held_ = Eigen::VectorXd::Zero(first.motor_vel.size());
    i_ = 0;
  }
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    if (i_ % n_ == 0) inner_.compute(obs, held_);
    tau = held_;
    ++i_;
  }
  const char* name() const noexcept override { return inner_.name(); }
  bool needsDynamics() const noexcept override { return inner_.needsDynamics(); }

 private:
  Controller& inner_;
  int n_;
  long i_ = 0;
  Eigen::VectorXd held_;
};

}  // namespace

AuditedPscRun runAuditedPsc(model::Plant& plant, const model::Snapshot& snap, const AuditedPscSpec& spec) {
  AuditedPscRun r;
  plant.setPush(spec.push);
  control::PscController psc(spec.actuators, spec.options);
  const int sub = std::max(1, spec.audit_substeps);
  model::Simulation sim(plant, spec.integrator, spec.control_dt / sub);
  std::unique_ptr<CompensatedPsc> comp;
  if (spec.compensation.u.size() > 0)
    comp = std::make_unique<CompensatedPsc>(psc, spec.compensation, spec.push.start, spec.control_dt);
  SensedController sensed(spec.sensing, spec.urdf, plant,
                          comp ? static_cast<Controller*>(comp.get()) : static_cast<Controller*>(&psc),
                          spec.integrator.articulated_rhs);
  std::unique_ptr<HeldOverSubsteps> held;
  if (sub > 1 && sensed.get()) held = std::make_unique<HeldOverSubsteps>(*sensed.get(), sub);
  sim.setController(held ? static_cast<Controller*>(held.get()) : sensed.get());
  model::Snapshot s = snap;
  s.controller_state.clear();
  s.tick = std::lround((s.t - s.t0) / (spec.control_dt / sub));  // the same tick unless the period differs
  sim.restore(s);
  LyapunovAudit audit(plant, AuditDesign::of(psc), spec.audit);
  audit.begin();
  const double dt = spec.control_dt;
  const long inject_tick = spec.inject != 0 && spec.inject_at >= 0
                               ? sim.tick() / sub + std::lround((spec.inject_at - sim.time()) / dt)
                               : -1;
  const double com_z_start = sim.observation().com_W.z();
  r.push_tick = sim.tick() / sub + static_cast<long>(std::ceil((spec.push.start - sim.time()) / dt - 1e-9));
  auto keep = [&] {
    if (!spec.keep_rows) return;
    r.obs.push_back(sim.observation());
    r.push_force.push_back(spec.push.forceAt(sim.time()));
  };
  try {
    while (sim.time() < spec.t_end - 1e-9 * dt) {
      const long k = sim.tick() / sub;
      sim.step();
      for (int i = 1; i < sub; ++i) {
        audit.sampleContacts();
        sim.step();
      }
      if (comp && r.trigger_tick < 0 && comp->player().triggers() > 0) r.trigger_tick = k;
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
  if (comp) r.player_triggers = comp->player().triggers();
  if (spec.keep_rows) r.rows = audit.rows();
  return r;
}

}  // namespace bruce::scenario

#include "bruce/scenario/run.hpp"

#include "bruce/scenario/controllers.hpp"

#include <algorithm>

namespace bruce::scenario {

double baseTilt(const Eigen::Matrix3d& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)); }

std::string fallReason(const Observation& o, double com_z_start, const FallRule& rule) {
  if (baseTilt(o.base_R_W) > rule.max_tilt) return "tilt beyond pi/4 (fell)";
  const double z = o.com_W.z();
  if (!std::isfinite(z) || z < com_z_start - rule.max_com_drop) return "CoM dropped more than 0.05 m (fell)";
  return "";
}

bool hasFallen(const Observation& o, double com_z_start, const FallRule& rule) {
  return !fallReason(o, com_z_start, rule).empty();
}

namespace {
struct Fell {
  std::string reason;
};
}  // namespace

std::string runUntilFall(model::Simulation& sim, double t_end, const model::Simulation::TickCallback& on_tick,
                         const FallRule& rule) {
  const double z0 = sim.observation().com_W.z();
  try {
    sim.runUntil(t_end, [&](const Observation& o, const Eigen::VectorXd& tau) {
      if (on_tick) on_tick(o, tau);
      std::string why = fallReason(o, z0, rule);
      if (!why.empty()) throw Fell{std::move(why)};
    });
  } catch (const Fell& f) {
    return f.reason;
  }
  return "";
}

void clearPush(model::Plant& plant) {
  model::PushParams none = plant.push();
  none.enabled = false;
  plant.setPush(none);
}

model::Snapshot settledSnapshot(model::Simulation& sim, double duration, double damping) {
  sim.start();
  sim.settle(duration, damping);
  return sim.snapshot();
}

model::Snapshot settledSnapshot(model::Plant& plant, const SimConfig& cfg, double duration) {
  placeStanding(plant, cfg);
  clearPush(plant);
  auto pd = makeController("pd", cfg);
  model::Simulation sim(plant, cfg.integrator, cfg.control_dt);
  sim.setController(pd.get());
  return settledSnapshot(sim, duration, cfg.settle_damping);
}

}  // namespace bruce::scenario

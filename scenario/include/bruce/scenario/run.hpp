#pragma once
// scenario/run.hpp: the steps every run is made of, written once for the commands, the ILC
// trainer, the benches and the tests.
//
//   settle:  the plant in the configured stance (config.hpp placeStanding), no push, `duration` [s]
//            of the joint PD with the damped settling (SimConfig::settle_damping [N m s/rad, N s/m]
//            on every speed, Simulation::settle), then a Snapshot that every trial restores.
//            The durations differ per command (push 8 s, verify 2 s, the trainer 8 s: its
//            TrainerOptions::stand); SimConfig::settle (1 s) is simulate's.
//   fell:    THE fall rule (FallRule): the run has fallen at the first tick whose observation has
//            the base z axis tilted more than max_tilt = pi/4 from the vertical, or the CoM more
//            than max_com_drop = 0.05 m below its height at the start of the run, or a non-finite
//            CoM. A fall ends a trial (runUntilFall); it is not an integration error.
//            control::pushRecovery's `fell` is the CoM part of the same rule applied to a record.
//   push:    clearPush() disables the plant's push (the settling and the warm-up run without it).
#include "bruce/common/controller.hpp"
#include "bruce/common/observation.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace bruce::scenario {

struct FallRule {
  double max_tilt = M_PI / 4;  ///< [rad] of the base z axis from the vertical
  double max_com_drop = 0.05;  ///< [m] below the CoM height at the start of the run
};

/// Angle between the base z axis and the vertical [rad], in [0, pi].
double baseTilt(const Eigen::Matrix3d& base_R_W);
/// The fall rule at one observation; `com_z_start` [m] is the CoM height at the start of the run.
bool hasFallen(const Observation& o, double com_z_start, const FallRule& rule = {});
/// Which part of the rule fired ("tilt beyond pi/4 (fell)", "CoM dropped more than 0.05 m (fell)").
std::string fallReason(const Observation& o, double com_z_start, const FallRule& rule = {});

/// Simulation::runUntil(t_end, on_tick) that stops after the first tick at which the robot has
/// fallen (the tick is recorded: on_tick sees it first). The start height is the CoM at the call.
/// Returns "" or the fall reason. Integration failures still throw model::SimulationError.
std::string runUntilFall(model::Simulation& sim, double t_end, const model::Simulation::TickCallback& on_tick,
                         const FallRule& rule = {});

/// Disable the plant's push (keeps its other parameters).
void clearPush(model::Plant& plant);

/// The settled snapshot on a running simulation: `duration` [s] with `damping` on every speed
/// under the simulation's controller (Simulation::settle), then Simulation::snapshot() (the
/// controller's state is in it). Starts the simulation if it was not started.
model::Snapshot settledSnapshot(model::Simulation& sim, double duration, double damping);
/// The settled snapshot of a plant: the configured stance (placeStanding), no push, `duration`
/// [s] under the configured joint PD (makeController("pd")) with SimConfig::settle_damping, on
/// the configured integrator and control period. The plant is left at the snapshot.
model::Snapshot settledSnapshot(model::Plant& plant, const SimConfig& cfg, double duration);

}  // namespace bruce::scenario

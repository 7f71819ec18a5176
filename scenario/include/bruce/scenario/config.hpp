#pragma once
// scenario/config.hpp: the run configuration (the YAML of `bruce simulate` and the base of every
// command that runs the control loop): which model, the initial stance, the damped settling, the
// integrator, the controller and the push. Units: SI (m, s, rad, N, N m); each field says its own.
// YAML schema in docs/config.md; paths are relative to the config file. Every default is the field
// initialiser (one default per knob). model/ holds the plant and the loop it configures (Plant,
// Simulation, IntegratorOptions, PushParams); this file is above it and above control/.
#include "bruce/common/data_paths.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace bruce::scenario {

/// controller.psc: the power-shaping law's gains (docs/psc.md; defaults = PscOptions').
struct PscConfig {
  std::string plant;   ///< the controller's own plant.yaml ("" = the simulator's)
  double k_dm = 0.02;  ///< K_DM [N m s/rad]
  double k_dj = 0.02;  ///< K_Dj [N m s/rad]
  Eigen::Vector3d k_cm = Eigen::Vector3d(100.0, 150.0, 1000.0);  ///< diag K_CM [N/m]
  Eigen::Vector3d k_cd = Eigen::Vector3d(10.0, 15.0, 100.0);     ///< diag K_CD [N/(m s)]
  double dead_zone = 0.02;                                       ///< [rad/s]
  double max_psc_torque = 5.0;                                   ///< [N m]
  double max_psc_gain = 0.36;                                    ///< [N m s/rad] (PscOptions::max_psc_gain)
  bool nominal_cic = true;
};

struct ControllerConfig {
  std::string type = "pd";  ///< pd | cic | qp | psc | none (cic and qp use their documented defaults)
  double kp = 60.0;         ///< pd: [N m/rad]
  double kd = 0.6;          ///< pd: [N m s/rad]
  /// qp: goldfarb-idnani (preallocated, the default) | bleic | dense-ipm | dense-aul (ALGLIB)
  std::string qp_solver = "goldfarb-idnani";
  PscConfig psc;
};

struct SimConfig {
  std::string source;  ///< the file read ("" for defaults)
  std::string urdf = dataPath("bruce/bruce.urdf");
  std::string plant = dataPath("bruce/plant.yaml");
  bool rigid = false;  ///< make every elastic joint rigid
  // Initial stance
  double com_height = 0.365;                      ///< [m] above the soles (docs/robot.md: manufacturer's)
  std::map<std::string, double> joint_positions;  ///< overrides of the stance [rad]
  Eigen::Vector3d base_rpy = Eigen::Vector3d::Zero();  ///< [rad]
  // Run
  double duration = 4.0;        ///< [s]
  double settle = 1.0;          ///< [s] settling, with settle_damping, before the run
  double settle_damping = 2.0;  ///< [N m s/rad, N s/m] on every speed while settling
  double control_dt = 1e-3;     ///< [s]
  model::IntegratorOptions integrator;
  ControllerConfig controller;
  model::PushParams push = defaultPush();  ///< start is relative to the end of settle
  /// The paper's push: 25 N along +x for 8 ms (0.2 N s) on the torso, 0.5 s after settling.
  static model::PushParams defaultPush() {
    model::PushParams p;
    p.enabled = true;
    p.start = 0.5;
    return p;
  }
  int decimate = 1;        ///< write every n-th tick to the CSV
  unsigned long seed = 0;  ///< recorded in outputs (no randomness yet)
};

/// Parse and validate; throws bruce::InputError naming the file and key.
SimConfig loadSimConfig(const std::string& path);

// The checks of the knobs that both the YAML and the command line set (one rule for both: the
// loader above and apps/bruce/sim_options call these). Each throws InputError(file, key, what).
/// The names integrator.type / --integrator accept (model::integratorFromString's), in help order.
const std::vector<std::string>& integratorNames();
/// o.type = the integrator called `name` (one of integratorNames()).
void setIntegrator(model::IntegratorOptions& o, const std::string& name, const std::string& file,
                   const std::string& key);
/// o.rtol = v, a finite relative tolerance in (0, 0.1].
void setRtol(model::IntegratorOptions& o, double v, const std::string& file, const std::string& key);

/// Build a plant from a config: loads plant.yaml and the URDF, applies `rigid`.
std::unique_ptr<model::Plant> makePlant(const SimConfig& cfg);
/// Put the plant in the configured stance, standing on the ground, at time 0.
void placeStanding(model::Plant& plant, const SimConfig& cfg);

}  // namespace bruce::scenario

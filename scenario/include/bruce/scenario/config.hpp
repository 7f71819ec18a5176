#pragma once
// scenario/config.hpp: the run configuration (the YAML of `bruce simulate` and the base of every
// command that runs the control loop): which model, the initial stance, the damped settling, the
// integrator, the controller and the push. Units: SI (m, s, rad, N, N m); each field says its own.
// YAML schema in docs/config.md; paths are relative to the config file. Every default is the field
// initialiser (one default per knob). model/ holds the plant and the loop it configures (Plant,
// Simulation, IntegratorOptions, PushParams); this file is above it and above control/.
#include "bruce/common/data_paths.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace bruce::scenario {

/// The bundled files every default names, found by bruce::dataPath() (common/data_paths.hpp).
inline std::string bundledUrdf() { return dataPath("bruce/bruce.urdf"); }
inline std::string bundledPlant() { return dataPath("bruce/plant.yaml"); }  ///< the standing robot
inline std::string bundledConfig() { return dataPath("configs/stand_push.yaml"); }

/// controller.psc: the power-shaping law (docs/psc.md).
struct PscConfig {
  std::string plant;            ///< the controller's own plant.yaml ("" = the simulator's)
  control::PscOptions options;  ///< k_dm, k_dj, k_cm, k_cd (diagonals), dead_zone, max_psc_*, nominal_cic
};

/// controller: the YAML is read into the controllers' own options (their defaults are the only ones).
struct ControllerConfig {
  std::string type = "pd";     ///< pd | cic | qp | psc | none (cic uses its documented defaults)
  control::JointPdOptions pd;  ///< pd: kp [N m/rad], kd [N m s/rad]
  /// qp: controller.qp_solver sets algorithm: goldfarb-idnani (preallocated, the default) | bleic |
  /// dense-ipm | dense-aul (ALGLIB); the tasks keep their documented defaults.
  control::QpBalanceOptions qp;
  PscConfig psc;
};

/// sensing: what the controller sees (docs/sensing.md). "oracle": the simulator's truth (the
/// reference); "robot": the sensor model -> state estimator -> controller -> actuator model loop.
struct SensingConfig {
  std::string mode = "oracle";                          ///< oracle | robot (sensingNames())
  std::string params = dataPath("bruce/sensing.yaml");  ///< the sensor and actuator models' figures
  unsigned long seed = 1;                               ///< seed of the sensor noises [-]
  bool robot() const { return mode == "robot"; }
};

struct SimConfig {
  std::string source;  ///< the file read ("" for defaults)
  std::string urdf = bundledUrdf();
  /// The plant file: where plant_params came from (recorded in the outputs).
  std::string plant = bundledPlant();
  /// The simulated plant: read from `plant` by loadSimConfig (setPlant() replaces both). makePlant()
  /// and the PSC's own model (controller.psc.plant "") use it, so a command may run parameters it
  /// made without a file round trip (train: the standing plant with identified joints).
  model::PlantParams plant_params;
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
  SensingConfig sensing;
};

/// Parse and validate, and read the plant file; throws bruce::InputError naming the file and key.
SimConfig loadSimConfig(const std::string& path);
/// cfg.plant = file and cfg.plant_params = its parameters.
void setPlant(SimConfig& cfg, const std::string& file);

// The checks of the knobs that both the YAML and the command line set (one rule for both: the
// loader above and apps/bruce/sim_options call these). Each throws InputError(file, key, what).
/// The names controller.qp_solver accepts and the QP algorithm each selects, in help order.
const std::vector<std::pair<std::string, control::QpAlgorithm>>& qpSolverNames();
/// The names integrator.type / --integrator accept (model::integratorFromString's), in help order.
const std::vector<std::string>& integratorNames();
/// o.type = the integrator called `name` (one of integratorNames()).
void setIntegrator(model::IntegratorOptions& o, const std::string& name, const std::string& file,
                   const std::string& key);
/// o.cvode.rtol = v, a finite relative tolerance in (0, 0.1].
void setRtol(model::IntegratorOptions& o, double v, const std::string& file, const std::string& key);

/// The names sensing.mode / --sensing accept, in help order ("oracle", "robot").
const std::vector<std::string>& sensingNames();
/// s.mode = `name` (one of sensingNames()).
void setSensing(SensingConfig& s, const std::string& name, const std::string& file, const std::string& key);

/// Build a plant from a config: plant_params on the URDF, `rigid` applied, the push set.
std::unique_ptr<model::Plant> makePlant(const SimConfig& cfg);
/// Put the plant in the configured stance, standing on the ground, at time 0.
void placeStanding(model::Plant& plant, const SimConfig& cfg);

}  // namespace bruce::scenario

#pragma once
// The controller interface: one call per control tick, Eigen types in and out.
// Hardware-grade contract: compute() must not allocate, must not throw, and must run in bounded
// time; all workspace is sized in reset().
#include "bruce/common/observation.hpp"

#include <Eigen/Core>
#include <vector>

namespace bruce {

class Controller {
 public:
  virtual ~Controller() = default;
  /// Called once before the first tick (and after a snapshot restore) with the first
  /// observation; sizes every buffer. May allocate.
  virtual void reset(const Observation& first) = 0;
  /// Motor torques [N m] for the next control period, in plant actuator order.
  virtual void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept = 0;
  /// A short name for outputs ("pd", "cic", "qp").
  virtual const char* name() const noexcept = 0;
  /// Whether compute() needs Observation's mass matrix, bias forces and J_dot u.
  virtual bool needsDynamics() const noexcept { return false; }
  /// Internal state (references, integrators, filters) for snapshots; restoreState() after
  /// reset() puts the controller back exactly. Stateless controllers keep the defaults.
  virtual std::vector<double> saveState() const { return {}; }
  virtual void restoreState(const std::vector<double>& /*state*/) {}
};

}  // namespace bruce

#pragma once
// PSC tests: the controller's actuator model from a plant.yaml and the audit's design from a
// controller (both from scenario/, which the app uses too).
#include "bruce/control/psc.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/controllers.hpp"

#include <random>

namespace bruce::test {

using scenario::pscActuators;  // bruce/scenario/controllers.hpp

/// Call after the controller's reset() (p_d, b and the gravity reference come from it).
inline scenario::AuditDesign auditDesign(const control::PscController& c) {
  return scenario::AuditDesign::of(c);
}

/// The state y0 (a standing pose of `plant`) with random speeds, base 0.05 x speed, joints and motors
/// `speed` (uniform in +-1 times it), and spring deflections uniform in +-0.01 rad.
inline Eigen::VectorXd randomSpeeds(const model::Plant& plant, const Eigen::VectorXd& y0, std::mt19937& rng,
                                    double speed) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::VectorXd y = y0;
  const int nq = plant.nq(), nu = plant.nu(), nz = plant.nz();
  for (int i = 0; i < nu; ++i) y[nq + i] = (i < 6 ? 0.05 : 1.0) * speed * U(rng);
  for (int e = 0; e < nz / 2; ++e) {
    y[nq + nu + 2 * e] += 0.01 * U(rng);
    y[nq + nu + 2 * e + 1] = speed * U(rng);
  }
  return y;
}

}  // namespace bruce::test

#include "bruce/control/centroidal.hpp"

#include <cmath>

namespace bruce::control {

double lipmTimeConstant(double z_vc, double g) { return std::sqrt(z_vc / g); }

Eigen::Vector3d supportCentre(const std::array<Eigen::Vector3d, kNumContacts>& contact_pos_W) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : contact_pos_W) s += p;
  return s / static_cast<double>(kNumContacts);
}

Eigen::Vector3d standingDcmReference(const std::array<Eigen::Vector3d, kNumContacts>& contact_pos_W,
                                     double z_vc) {
  Eigen::Vector3d p_d = supportCentre(contact_pos_W);
  p_d.z() += z_vc;
  return p_d;
}

ComError comError(const Eigen::Vector3d& p_d, const Eigen::Vector3d& c, const Eigen::Vector3d& c_dot,
                  double b) {
  ComError e;
  e.p = dcm(c, c_dot, b);
  e.c_d = p_d - b * c_dot;
  e.c_E = e.c_d - c;
  e.c_E_dot = -c_dot;
  return e;
}

}  // namespace bruce::control

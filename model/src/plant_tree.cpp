#include "bruce/model/plant_tree.hpp"

#include "plant_impl.hpp"

#include <stdexcept>

namespace bruce::model {
namespace {
RigidFrame toFrame(const SimTK::Transform& X) {
  RigidFrame f;
  for (int i = 0; i < 3; ++i) {
    f.p[i] = X.p()[i];
    for (int j = 0; j < 3; ++j) f.R(i, j) = X.R()[i][j];
  }
  return f;
}
void massOf(const SimTK::MassProperties& mp, double& m, Eigen::Vector3d& c, Eigen::Matrix3d& I) {
  m = mp.getMass();
  const SimTK::Vec3 com = mp.getMassCenter();
  const SimTK::Inertia Ic = mp.calcCentralInertia();
  // From the moments and products, not Inertia::toMat33(): GCC 12 with the sanitizers reports a
  // false -Warray-bounds inside SimTK's SymMat -> Mat copy.
  const SimTK::Vec3 mom = Ic.getMoments(), prod = Ic.getProducts();  // xx yy zz; xy xz yz
  for (int i = 0; i < 3; ++i) {
    c[i] = com[i];
    I(i, i) = mom[i];
  }
  I(0, 1) = I(1, 0) = prod[0];
  I(0, 2) = I(2, 0) = prod[1];
  I(1, 2) = I(2, 1) = prod[2];
}
}  // namespace

RobotTree describeTree(Plant& plant) {
  Plant::Impl& P = plant.impl();
  if (!P.params.floating_base) throw std::invalid_argument("describeTree: the plant has a fixed base");
  RobotTree t;
  t.gravity = P.params.gravity;
  massOf(P.mobod(P.base).getDefaultMassProperties(), t.base_mass, t.base_com_B, t.base_inertia_com_B);
  std::map<int, int> body_of_mobod;  // mobilized body index -> joint index
  for (std::size_t i = 0; i < P.joints.size(); ++i) body_of_mobod[int(P.joints[i].mobod)] = int(i);
  t.bodies.resize(P.joints.size());
  for (std::size_t i = 0; i < P.joints.size(); ++i) {
    const SimTK::MobilizedBody& b = P.mobod(P.joints[i].mobod);
    TreeBody& tb = t.bodies[i];
    const int parent = int(b.getParentMobilizedBody().getMobilizedBodyIndex());
    if (parent == int(P.base))
      tb.parent = -1;
    else if (body_of_mobod.count(parent))
      tb.parent = body_of_mobod[parent];
    else
      throw std::invalid_argument("describeTree: a joint's parent is neither the base nor a joint's body");
    if (tb.parent >= int(i)) throw std::invalid_argument("describeTree: joints are not in tree order");
    tb.u_index = P.joints[i].u;
    tb.X_PF = toFrame(b.getDefaultInboardFrame());
    tb.X_MB = toFrame(~b.getDefaultOutboardFrame());
    massOf(b.getDefaultMassProperties(), tb.mass, tb.com_B, tb.inertia_com_B);
  }
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
    TreeContact& tc = t.contacts[static_cast<std::size_t>(k)];
    tc.body = int(c.mobod) == int(P.base) ? -1 : body_of_mobod.at(int(c.mobod));
    for (int i = 0; i < 3; ++i) tc.station_B[i] = c.station[i];
  }
  t.actuator_joint = P.actuator_joint;
  return t;
}

}  // namespace bruce::model

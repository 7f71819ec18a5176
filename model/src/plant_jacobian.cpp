// Plant: the kinematic states and tolerance scales the integrators use, and the analytic
// Jacobian of the right-hand side (Plant::approximateJacobian).
#include "plant_impl.hpp"

#include "bruce/common/error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace bruce::model {

std::vector<int> Plant::kinematicStates() const {
  std::vector<int> k;
  for (int i = 0; i < nq(); ++i) k.push_back(i);
  for (int i = 0; i < nz(); i += 2) k.push_back(nq() + nu() + i);
  return k;
}

double Plant::absTolScale(int i) const {
  if (i < nq()) return 1.0;
  if (i < nq() + nu()) return 100.0;
  return ((i - nq() - nu()) % 2 == 0) ? 1.0 : 100.0;
}

void Plant::approximateJacobian(double t, const double* y, double* Jout) {
  Impl& P = *impl_;
  const int nq_ = P.nq, nu_ = P.nu, nz_ = P.nz, n = nq_ + nu_ + nz_;
  Eigen::Map<Eigen::MatrixXd> J(Jout, n, n);
  J.setZero();
  P.setY(t, y);
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);

  // dq/dt = N(q) u. Simbody applies N and N^-1 to vectors only: M = op(I), column by column.
  auto columns = [&P](int n_in, int n_out, Eigen::MatrixXd& M, auto&& op) {
    for (int j = 0; j < n_in; ++j) {
      P.tmp_in.resize(n_in);
      P.tmp_in = 0;
      P.tmp_in[j] = 1;
      P.tmp_out.resize(n_out);
      op(P.tmp_in, P.tmp_out);
      for (int i = 0; i < n_out; ++i) M(i, j) = P.tmp_out[i];
    }
  };
  columns(nu_, nq_, P.Nmat,
          [&](const SimTK::Vector& in, SimTK::Vector& out) { P.matter.multiplyByN(s, false, in, out); });
  columns(nq_, nu_, P.Ninv,
          [&](const SimTK::Vector& in, SimTK::Vector& out) { P.matter.multiplyByNInv(s, false, in, out); });
  J.block(0, nq_, nq_, nu_) = P.Nmat;

  // Stiff generalised-force derivatives.
  P.Kq.setZero();
  P.Ku.setZero();
  P.Kz.setZero();
  const SimTK::Vector& q = s.getQ();
  (void)q;
  for (const JointInfo& j : P.joints) {
    P.Ku(j.u, j.u) -= j.par.link_damping;
    if (j.par.mode == JointMode::Elastic) {
      const double k = springSlope(j.par, s.getZ()[P.z_offset + 2 * j.elastic] - s.getQ()[j.q]);
      P.Kq(j.u, j.q) -= k;
      P.Kz(j.u, 2 * j.elastic) += k;
    } else if (j.par.mode == JointMode::Held) {
      P.Kq(j.u, j.q) -= j.par.hold_kp;
      P.Ku(j.u, j.u) -= j.par.hold_kd;
    }
  }
  for (int i = 0; i < nu_; ++i) P.Ku(i, i) -= P.settle_damping;
  if (P.law.enabled) {
    P.matter.calcStationJacobian(s, P.jac_bodies, P.jac_stations, P.JS_sim);
    for (int i = 0; i < 3 * kNumContacts; ++i)
      for (int j = 0; j < nu_; ++j) P.Jc(i, j) = P.JS_sim(i, j);
    for (int k = 0; k < kNumContacts; ++k) {
      const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
      const SimTK::MobilizedBody& b = P.mobod(c.mobod);
      const Eigen::Vector3d p = toE(b.findStationLocationInGround(s, c.station));
      const Eigen::Vector3d v = toE(b.findStationVelocityInGround(s, c.station));
      Eigen::Vector3d dfdpz;
      Eigen::Matrix3d dfdv;
      P.law.derivatives(p, v, dfdpz, dfdv);
      if (dfdpz.z() == 0 && dfdv.isZero()) continue;
      const auto Jk = P.Jc.middleRows(3 * k, 3);
      P.Ku.noalias() += Jk.transpose() * dfdv * Jk;
      // d p / d q = J N^-1; only p_z matters for the normal force.
      P.Kq.noalias() += Jk.transpose() * dfdpz * (Jk.row(2) * P.Ninv);
    }
  }
  // Through M^-1.
  P.matter.calcM(s, P.M_sim);
  for (int i = 0; i < nu_; ++i)
    for (int j = 0; j < nu_; ++j) P.M(i, j) = P.M_sim(i, j);
  P.llt.compute(P.M);
  J.block(nq_, 0, nu_, nq_) = P.llt.solve(P.Kq);
  J.block(nq_, nq_, nu_, nu_) = P.llt.solve(P.Ku);
  if (nz_ > 0) J.block(nq_, nq_ + nu_, nu_, nz_) = P.llt.solve(P.Kz.leftCols(nz_));

  // Motor rows.
  for (const JointInfo& j : P.joints) {
    if (j.elastic < 0) continue;
    const int r = nq_ + nu_ + 2 * j.elastic;
    J(r, r + 1) = 1.0;
    const double k = springSlope(j.par, s.getZ()[P.z_offset + 2 * j.elastic] - s.getQ()[j.q]);
    J(r + 1, r) = -k / j.par.motor_inertia;
    J(r + 1, r + 1) = -j.par.motor_damping / j.par.motor_inertia;
    const double w = s.getZ()[P.z_offset + 2 * j.elastic + 1];
    if (j.par.motor_static_friction > 0) {  // the Stribeck law (plant_params.hpp)
      J(r + 1, r + 1) -= motorDryFrictionSlope(j.par, w) / j.par.motor_inertia;
    } else if (j.par.motor_coulomb > 0) {  // d/dw of F_c tanh(w / v_s)
      const double vs = j.par.motor_coulomb_velocity;
      const double th = std::tanh(w / vs);
      J(r + 1, r + 1) -= j.par.motor_coulomb * (1 - th * th) / (vs * j.par.motor_inertia);
    }
    J(r + 1, j.q) = k / j.par.motor_inertia;
  }
}

}  // namespace bruce::model

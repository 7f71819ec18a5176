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

namespace {

/// N and N^-1 column by column through Simbody, which applies them to vectors only.
void simbodyN(Plant::Impl& P, const SimTK::State& s, Eigen::MatrixXd& N, Eigen::MatrixXd& Ninv) {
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
  columns(P.nu, P.nq, N,
          [&](const SimTK::Vector& in, SimTK::Vector& out) { P.matter.multiplyByN(s, false, in, out); });
  columns(P.nq, P.nu, Ninv,
          [&](const SimTK::Vector& in, SimTK::Vector& out) { P.matter.multiplyByNInv(s, false, in, out); });
}

}  // namespace

/// N(q) and N^-1(q) in closed form: 1 for every pin; for the free base (angular velocity and
/// origin velocity in ground) the identity on the translation and, on the rotation, the
/// quaternion map qdot = 1/2 E(q)^T w or the body-fixed x-y-z Euler-angle map (the matrices of
/// Simbody's Rotation::calcUnnormalizedNForQuaternion / multiplyByBodyXYZ_N_P and their inverses,
/// entry for entry the same arithmetic, so the Jacobian does not change; Kane and Levinson,
/// Dynamics: Theory and Applications, 1985, sec. 1.13 and 1.16).
void closedFormN(const Plant::Impl& P, const SimTK::State& s, Eigen::MatrixXd& N, Eigen::MatrixXd& Ninv) {
  N.setZero();
  Ninv.setZero();
  for (const JointInfo& j : P.joints) {
    N(j.q, j.u) = 1.0;
    Ninv(j.u, j.q) = 1.0;
  }
  if (P.base_nq == 0) return;
  const SimTK::Vector& q = s.getQ();
  const int a = P.base_q, w = P.base_u;  // first q and u of the base
  const int nrot = P.base_nq - 3;        // 4 (quaternion) or 3 (Euler angles)
  for (int k = 0; k < 3; ++k) {
    N(a + nrot + k, w + 3 + k) = 1.0;
    Ninv(w + 3 + k, a + nrot + k) = 1.0;
  }
  if (nrot == 4) {
    const double e0 = q[a] / 2, e1 = q[a + 1] / 2, e2 = q[a + 2] / 2, e3 = q[a + 3] / 2;
    const double Nq[4][3] = {{-e1, -e2, -e3}, {e0, e3, -e2}, {-e3, e0, e1}, {e2, -e1, e0}};
    const double f0 = 2 * q[a], f1 = 2 * q[a + 1], f2 = 2 * q[a + 2], f3 = 2 * q[a + 3];
    const double Ni[3][4] = {{-f1, f0, -f3, f2}, {-f2, f3, f0, -f1}, {-f3, -f2, f1, f0}};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j) {
        N(a + i, w + j) = Nq[i][j];
        Ninv(w + j, a + i) = Ni[j][i];
      }
  } else {
    // Simbody caches these at the position stage with the same calls.
    const double c0 = std::cos(q[a]), s0 = std::sin(q[a]);
    const double c1 = std::cos(q[a + 1]), s1 = std::sin(q[a + 1]);
    const double oocos1 = 1 / c1;
    // qdot = (w0 + t s1, c0 w1 + s0 w2, -t), t = (s0 w1 - c0 w2) / cos(q1).
    const double t1 = s0 * oocos1, t2 = -c0 * oocos1;
    N(a, w) = 1.0;
    N(a, w + 1) = t1 * s1;
    N(a + 1, w + 1) = c0;
    N(a + 2, w + 1) = -t1;
    N(a, w + 2) = t2 * s1;
    N(a + 1, w + 2) = s0;
    N(a + 2, w + 2) = -t2;
    // w = (qd0 + s1 qd2, c0 qd1 - s0 c1 qd2, s0 qd1 + c0 c1 qd2).
    Ninv(w, a) = 1.0;
    Ninv(w + 1, a + 1) = c0;
    Ninv(w + 2, a + 1) = s0;
    Ninv(w, a + 2) = s1;
    Ninv(w + 1, a + 2) = -s0 * c1;
    Ninv(w + 2, a + 2) = c0 * c1;
  }
}

/// Whether closedFormN reproduces Simbody's N and N^-1 for this model: the layout (every u is a
/// pin's or the base's) and the entries at a state with every coordinate away from zero.
bool closedFormNMatches(Plant::Impl& P) {
  const int njoint = static_cast<int>(P.joints.size());
  const int nbase_u = P.base_nq == 0 ? 0 : 6;
  // Simbody keeps the quaternion's 7 q slots for a free base in Euler-angle mode (6 used): q
  // may hold unused slots, whose rows of N are zero in both; u has none.
  if (P.nq < njoint + P.base_nq || P.nu != njoint + nbase_u) return false;
  if (P.base_nq != 0 && P.base_nq != 6 && P.base_nq != 7) return false;
  SimTK::State s = P.state;
  for (int i = 0; i < P.nq; ++i) s.updQ()[i] = 0.3 + 0.1 * std::sin(1.3 * i);
  P.system.realize(s, SimTK::Stage::Position);
  Eigen::MatrixXd N(P.nq, P.nu), Ni(P.nu, P.nq), Ns(P.nq, P.nu), Nis(P.nu, P.nq);
  closedFormN(P, s, N, Ni);
  simbodyN(P, s, Ns, Nis);
  return N == Ns && Ni == Nis;
}

void Plant::approximateJacobian(double t, const double* y, double* Jout) {
  Impl& P = *impl_;
  const int nq_ = P.nq, nu_ = P.nu, nz_ = P.nz, n = nq_ + nu_ + nz_;
  Eigen::Map<Eigen::MatrixXd> J(Jout, n, n);
  J.setZero();
  P.setY(t, y);
  SimTK::State& s = P.state;
  P.system.realize(s, SimTK::Stage::Velocity);

  // dq/dt = N(q) u: the closed form where the mobilisers are the plant's own (free base and
  // pins, checked at build), Simbody's products with unit vectors otherwise.
  if (P.closed_form_n)
    closedFormN(P, s, P.Nmat, P.Ninv);
  else
    simbodyN(P, s, P.Nmat, P.Ninv);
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

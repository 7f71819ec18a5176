// Whole-body QP balance (the manufacturer's baseline): problem assembly in Eigen (preallocated),
// solve with the preallocated Goldfarb-Idnani solver (default) or ALGLIB minqp. See
// qp_balance.hpp and docs/qp.md.
#include "bruce/control/qp_balance.hpp"

#include "bruce/control/dense_qp.hpp"

#include <libalglib/optimization.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace bruce::control {

namespace {
constexpr int kNb = 6;  // base velocity coordinates
constexpr double kGravity = 9.80665;

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
}  // namespace

struct QpBalance::Impl {
  // Sizes (fixed at reset)
  int nu = 0, nl = 0, nv = 0, nx = 0, nrows = 0;
  static constexpr int kNeq = 6, kNfric = 16, kNcon = kNeq + kNfric;
  Eigen::VectorXi vidx;    // u index of each acceleration variable (base, then legs)
  Eigen::VectorXi is_var;  // per u index: position in x, or -1 (arms)
  // Assembly workspace
  Eigen::MatrixXd A;  // stacked, weighted task rows (nrows x nx)
  Eigen::VectorXd b;  // (nrows)
  Eigen::MatrixXd H;  // A^T A + regularisation (nx x nx)
  Eigen::VectorXd g;  // -A^T b (nx)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C;  // [C | rhs]
  Eigen::VectorXd lo, hi;                                                    // variable bounds
  Eigen::VectorXd x;                                                         // solution (nx)
  Eigen::VectorXd udot;                                                      // full u_dot (arms zero) (nu)
  Eigen::VectorXd tau_link;                                                  // (nl)
  Eigen::VectorXd tau_prev;                                                  // last good motor torques (nl)
  Eigen::Matrix<double, 6, 1> h = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d com_ref = Eigen::Vector3d::Zero();
  // Goldfarb-Idnani: E x = e (base rows, fixed variables), G x >= h (pyramid, finite bounds)
  DenseQp gi;
  Eigen::MatrixXd E, G;
  Eigen::VectorXd e, hv;
  // ALGLIB
  alglib::minqpstate state;
  alglib::minqpreport rep;
  alglib::real_2d_array a_H, a_C;
  alglib::real_1d_array a_g, a_lo, a_hi, a_x, a_scale;
  alglib::integer_1d_array a_ct;
  // Controller state
  double yaw0 = 0;
  double ground_z = 0;
  double last_stance_t = 0;
  bool stopped = false;
  bool have_x = false;
  QpSolveInfo info;
};

QpBalance::QpBalance(const QpBalanceOptions& options) : opt_(options), impl_(std::make_unique<Impl>()) {}
QpBalance::~QpBalance() = default;

const QpSolveInfo& QpBalance::info() const { return impl_->info; }
const Eigen::VectorXd& QpBalance::solution() const { return impl_->x; }
const Eigen::Vector3d& QpBalance::comReference() const { return impl_->com_ref; }
const Eigen::VectorXd& QpBalance::linkTorques() const { return impl_->tau_link; }
const Eigen::Matrix<double, 6, 1>& QpBalance::centroidalMomentum() const { return impl_->h; }

void QpBalance::reset(const Observation& first) {
  Impl& I = *impl_;
  I.nu = static_cast<int>(first.u.size());
  I.nl = static_cast<int>(first.actuator_u.size());
  I.nv = kNb + I.nl;
  I.nx = I.nv + 3 * kNumContacts;
  I.nrows = 3 + 3 + 3 + 3 * kNumContacts;
  I.vidx.resize(I.nv);
  I.is_var = Eigen::VectorXi::Constant(I.nu, -1);
  for (int i = 0; i < kNb; ++i) I.vidx[i] = i;
  for (int a = 0; a < I.nl; ++a) I.vidx[kNb + a] = first.actuator_u[a];
  for (int i = 0; i < I.nv; ++i) I.is_var[I.vidx[i]] = i;
  I.A = Eigen::MatrixXd::Zero(I.nrows, I.nx);
  I.b = Eigen::VectorXd::Zero(I.nrows);
  I.H = Eigen::MatrixXd::Zero(I.nx, I.nx);
  I.g = Eigen::VectorXd::Zero(I.nx);
  I.C.setZero(Impl::kNcon, I.nx + 1);
  I.lo = Eigen::VectorXd::Zero(I.nx);
  I.hi = Eigen::VectorXd::Zero(I.nx);
  I.x = Eigen::VectorXd::Zero(I.nx);
  I.udot = Eigen::VectorXd::Zero(I.nu);
  I.tau_link = Eigen::VectorXd::Zero(I.nl);
  I.tau_prev = Eigen::VectorXd::Zero(I.nl);
  for (int k = 0; k < kNumContacts; ++k) I.x[I.nv + 3 * k + 2] = first.mass * kGravity / kNumContacts;

  I.gi.reserve(I.nx, Impl::kNeq + I.nx, Impl::kNfric + 2 * I.nx);
  I.E.setZero(Impl::kNeq + I.nx, I.nx);
  I.e.setZero(Impl::kNeq + I.nx);
  I.G.setZero(Impl::kNfric + 2 * I.nx, I.nx);
  I.hv.setZero(Impl::kNfric + 2 * I.nx);
  I.a_H.setlength(I.nx, I.nx);
  I.a_C.setlength(Impl::kNcon, I.nx + 1);
  I.a_g.setlength(I.nx);
  I.a_lo.setlength(I.nx);
  I.a_hi.setlength(I.nx);
  I.a_x.setlength(I.nx);
  I.a_scale.setlength(I.nx);
  I.a_ct.setlength(Impl::kNcon);
  for (int r = 0; r < Impl::kNcon; ++r) I.a_ct[r] = r < Impl::kNeq ? 0 : -1;
  for (int i = 0; i < I.nx; ++i) I.a_scale[i] = i < I.nv ? 1.0 : opt_.force_scale;
  alglib::minqpcreate(I.nx, I.state);
  alglib::minqpsetscale(I.state, I.a_scale);
  switch (opt_.algorithm) {
    case QpAlgorithm::DenseIpm:
      alglib::minqpsetalgodenseipm(I.state, opt_.eps);
      break;
    case QpAlgorithm::DenseAul:
      alglib::minqpsetalgodenseaul(I.state, opt_.eps, 1e4, 10);
      break;
    case QpAlgorithm::Bleic:
    case QpAlgorithm::GoldfarbIdnani:  // the ALGLIB state is set up but unused
      alglib::minqpsetalgobleic(I.state, 0.0, 0.0, opt_.eps, 0);
      break;
  }

  const Eigen::Matrix3d& R = first.base_R_W;
  I.yaw0 = std::atan2(R(1, 0), R(0, 0));
  I.ground_z = std::numeric_limits<double>::infinity();
  for (const auto& p : first.contact_pos_W) I.ground_z = std::min(I.ground_z, p.z());
  I.last_stance_t = first.t;
  I.stopped = false;
  I.have_x = false;
  I.info = QpSolveInfo{};
}

std::vector<double> QpBalance::saveState() const {
  const Impl& I = *impl_;
  std::vector<double> s(I.x.data(), I.x.data() + I.x.size());
  s.insert(s.end(), I.tau_prev.data(), I.tau_prev.data() + I.tau_prev.size());
  s.push_back(I.yaw0);
  s.push_back(I.ground_z);
  s.push_back(I.last_stance_t);
  s.push_back(I.stopped ? 1.0 : 0.0);
  s.push_back(I.have_x ? 1.0 : 0.0);
  return s;
}

void QpBalance::restoreState(const std::vector<double>& s) {
  Impl& I = *impl_;
  const std::size_t n = static_cast<std::size_t>(I.nx + I.nl);
  if (s.size() != n + 5) return;
  I.x = Eigen::Map<const Eigen::VectorXd>(s.data(), I.nx);
  I.tau_prev = Eigen::Map<const Eigen::VectorXd>(s.data() + I.nx, I.nl);
  I.yaw0 = s[n];
  I.ground_z = s[n + 1];
  I.last_stance_t = s[n + 2];
  I.stopped = s[n + 3] != 0.0;
  I.have_x = s[n + 4] != 0.0;
}

const Eigen::MatrixXd& QpBalance::hessian() const { return impl_->H; }
const Eigen::VectorXd& QpBalance::gradient() const { return impl_->g; }
const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& QpBalance::constraints() const {
  return impl_->C;
}
const Eigen::VectorXd& QpBalance::lowerBounds() const { return impl_->lo; }
const Eigen::VectorXd& QpBalance::upperBounds() const { return impl_->hi; }

bool QpBalance::assemble(const Observation& o) noexcept {
  Impl& I = *impl_;
  QpSolveInfo& info = I.info;
  const int nv = I.nv, nx = I.nx;
  const double m = o.mass;

  // Stance and safety -------------------------------------------------------------------
  int nstance = 0;
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    info.stance[kk] = o.contact_force_W[kk].z() > opt_.stance_force ||
                      o.contact_pos_W[kk].z() < I.ground_z + opt_.stance_height;
    nstance += info.stance[kk];
  }
  if (nstance > 0) I.last_stance_t = o.t;
  const double tilt = std::acos(std::clamp(o.base_R_W(2, 2), -1.0, 1.0));
  if (tilt > opt_.safety_tilt || o.t - I.last_stance_t > opt_.safety_no_stance || !o.has_dynamics)
    I.stopped = true;
  info.stopped = I.stopped;
  if (I.stopped) {
    info.solved = false;
    return false;
  }

  // Centroidal momentum from the base rows of M: M_b u = [L about the base origin; P] ----
  I.h.noalias() = o.mass_matrix.topRows<6>() * o.u;
  const Eigen::Vector3d r_oc = o.com_W - o.base_pos_W;
  I.h.head<3>() -= r_oc.cross(I.h.tail<3>());
  const Eigen::Vector3d k_G = I.h.head<3>();

  // Reference: CoM above the mean of the sole points -------------------------------------
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  for (const auto& p : o.contact_pos_W) mid += p / kNumContacts;
  I.com_ref = mid + Eigen::Vector3d(0, 0, opt_.com_height);

  // Tasks: rows of sqrt(W) (A x - b) -------------------------------------------------------
  I.A.setZero();
  int r = 0;
  // Angular momentum rate: sum_k (p_k - c) x F_k = -Kd k
  for (int k = 0; k < kNumContacts; ++k)
    I.A.block<3, 3>(r, nv + 3 * k) =
        std::sqrt(opt_.w_angular) * hat(o.contact_pos_W[static_cast<std::size_t>(k)] - o.com_W);
  I.b.segment<3>(r) = std::sqrt(opt_.w_angular) * (-opt_.kd_angular.cwiseProduct(k_G));
  r += 3;
  // Linear momentum rate: sum_k F_k - m g e_z = m (Kp (c_des - c) + Kd (0 - v))
  const Eigen::Vector3d wl = opt_.w_linear.cwiseSqrt();
  for (int k = 0; k < kNumContacts; ++k) I.A.block<3, 3>(r, nv + 3 * k) = wl.asDiagonal();
  const Eigen::Vector3d ldot =
      m * (opt_.kp_com.cwiseProduct(I.com_ref - o.com_W) - opt_.kd_com.cwiseProduct(o.com_vel_W));
  I.b.segment<3>(r) = wl.cwiseProduct(ldot + Eigen::Vector3d(0, 0, m * kGravity));
  r += 3;
  // Base orientation: omega_dot = Kp log(R_des R^T) - Kd omega (world frame)
  const Eigen::Matrix3d R_des = Eigen::AngleAxisd(I.yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::AngleAxisd err(R_des * o.base_R_W.transpose());
  const Eigen::Vector3d e_R = err.angle() * err.axis();
  const double so = std::sqrt(opt_.w_orient);
  I.A.block<3, 3>(r, 0) = so * Eigen::Matrix3d::Identity();
  I.b.segment<3>(r) = so * (opt_.kp_orient.cwiseProduct(e_R) - opt_.kd_orient.cwiseProduct(o.base_omega_W));
  r += 3;
  // Stance point accelerations: J_k u_dot + J_dot_k u = 0
  const double sc = std::sqrt(opt_.w_contact);
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (info.stance[kk]) {
      for (int i = 0; i < nv; ++i) I.A.block<3, 1>(r, i) = sc * o.contact_jacobian[kk].col(I.vidx[i]);
      I.b.segment<3>(r) = -sc * o.contact_bias_acc_W[kk];
    } else {
      I.b.segment<3>(r).setZero();
    }
    r += 3;
  }
  I.H.noalias() = I.A.transpose() * I.A;
  I.g.noalias() = I.A.transpose() * I.b;
  I.g = -I.g;
  I.H.diagonal().head(nv).array() += opt_.reg_acc;
  I.H.diagonal().tail(nx - nv).array() += opt_.reg_force;

  // Constraints: base rows M_b,x u_dot - sum J_k,b^T F_k = -bias_b; pyramid -----------------
  I.C.setZero();
  for (int i = 0; i < kNb; ++i) {
    for (int j = 0; j < nv; ++j) I.C(i, j) = o.mass_matrix(i, I.vidx[j]);
    for (int k = 0; k < kNumContacts; ++k)
      for (int d = 0; d < 3; ++d)
        I.C(i, nv + 3 * k + d) = -o.contact_jacobian[static_cast<std::size_t>(k)](d, i);
    I.C(i, nx) = -o.bias[i];
  }
  // A point out of stance has F fixed to 0 by its bounds; its pyramid rows get the slack rhs 1 N
  // (instead of 0 <= 0, which BLEIC's active-set phase reported as inconsistent constraints).
  for (int k = 0; k < kNumContacts; ++k) {
    const int f = nv + 3 * k, row = Impl::kNeq + 4 * k;
    const double rhs = info.stance[static_cast<std::size_t>(k)] ? 0.0 : 1.0;
    for (int s = 0; s < 2; ++s) {     // x then y
      I.C(row + 2 * s, f + s) = 1.0;  //  F_s - mu F_z <= 0
      I.C(row + 2 * s, f + 2) = -opt_.mu;
      I.C(row + 2 * s, nx) = rhs;
      I.C(row + 2 * s + 1, f + s) = -1.0;  // -F_s - mu F_z <= 0
      I.C(row + 2 * s + 1, f + 2) = -opt_.mu;
      I.C(row + 2 * s + 1, nx) = rhs;
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  I.lo.head(nv).setConstant(-inf);
  I.hi.head(nv).setConstant(inf);
  for (int k = 0; k < kNumContacts; ++k) {
    const int f = nv + 3 * k;
    if (info.stance[static_cast<std::size_t>(k)]) {
      I.lo.segment<2>(f).setConstant(-inf);
      I.hi.segment<2>(f).setConstant(inf);
      I.lo[f + 2] = opt_.fz_min;
      I.hi[f + 2] = opt_.fz_max;
    } else {
      I.lo.segment<3>(f).setZero();
      I.hi.segment<3>(f).setZero();
    }
  }
  // Warm start: the previous solution, clipped into the bounds.
  for (int i = 0; i < nx; ++i) I.x[i] = std::clamp(I.x[i], I.lo[i], I.hi[i]);
  return true;
}

void QpBalance::compute(const Observation& o, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  Impl& I = *impl_;
  QpSolveInfo& info = I.info;
  const int nv = I.nv, nx = I.nx, nl = I.nl;
  if (!assemble(o)) {
    tau.noalias() = -opt_.safety_kd * o.motor_vel;
    return;
  }

  // Solve -----------------------------------------------------------------------------------
  bool ok = I.H.allFinite() && I.g.allFinite() && I.C.allFinite();
  if (ok && opt_.algorithm == QpAlgorithm::GoldfarbIdnani) {
    // E x = e: the base rows, then variables fixed by equal bounds (forces off stance).
    // G x >= h: the pyramid rows of stance points (-C x >= -rhs), then every finite bound.
    int me = 0, mi = 0;
    for (int r = 0; r < Impl::kNeq; ++r, ++me) {
      I.E.row(me) = I.C.row(r).head(nx);
      I.e[me] = I.C(r, nx);
    }
    for (int i = 0; i < nx; ++i)
      if (I.lo[i] == I.hi[i]) {
        I.E.row(me).setZero();
        I.E(me, i) = 1.0;
        I.e[me++] = I.lo[i];
      }
    for (int k = 0; k < kNumContacts; ++k) {
      if (!info.stance[static_cast<std::size_t>(k)]) continue;
      for (int r = Impl::kNeq + 4 * k; r < Impl::kNeq + 4 * k + 4; ++r, ++mi) {
        I.G.row(mi) = -I.C.row(r).head(nx);
        I.hv[mi] = -I.C(r, nx);
      }
    }
    for (int i = 0; i < nx; ++i) {
      if (I.lo[i] == I.hi[i]) continue;
      if (std::isfinite(I.lo[i])) {
        I.G.row(mi).setZero();
        I.G(mi, i) = 1.0;
        I.hv[mi++] = I.lo[i];
      }
      if (std::isfinite(I.hi[i])) {
        I.G.row(mi).setZero();
        I.G(mi, i) = -1.0;
        I.hv[mi++] = -I.hi[i];
      }
    }
    const DenseQpStatus st =
        I.gi.solve(I.H, I.g, I.E.topRows(me), I.e.head(me), I.G.topRows(mi), I.hv.head(mi));
    info.termination = static_cast<int>(st);
    info.iterations = I.gi.iterations();
    ok = st == DenseQpStatus::Solved;
    if (ok) I.x = I.gi.x();
  } else if (ok) {
    try {
      for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < nx; ++j) I.a_H(i, j) = I.H(i, j);
        I.a_g[i] = I.g[i];
        I.a_lo[i] = std::isinf(I.lo[i]) ? (I.lo[i] < 0 ? alglib::fp_neginf : alglib::fp_posinf) : I.lo[i];
        I.a_hi[i] = std::isinf(I.hi[i]) ? (I.hi[i] < 0 ? alglib::fp_neginf : alglib::fp_posinf) : I.hi[i];
        I.a_x[i] = I.x[i];
      }
      for (int i = 0; i < Impl::kNcon; ++i)
        for (int j = 0; j <= nx; ++j) I.a_C(i, j) = I.C(i, j);
      alglib::minqpsetquadraticterm(I.state, I.a_H, true);
      alglib::minqpsetlinearterm(I.state, I.a_g);
      alglib::minqpsetbc(I.state, I.a_lo, I.a_hi);
      alglib::minqpsetlc(I.state, I.a_C, I.a_ct, Impl::kNcon);
      if (opt_.warm_start && I.have_x) alglib::minqpsetstartingpoint(I.state, I.a_x);
      alglib::minqpoptimize(I.state);
      alglib::minqpresultsbuf(I.state, I.a_x, I.rep);
      info.termination = static_cast<int>(I.rep.terminationtype);
      info.iterations = static_cast<int>(I.rep.inneriterationscount);
      ok = I.rep.terminationtype > 0;
      if (ok)
        for (int i = 0; i < nx; ++i) I.x[i] = I.a_x[i];
    } catch (...) {
      ok = false;
    }
  }
  ok = ok && I.x.allFinite();
  info.solved = ok;
  if (!ok) {
    ++info.failures;
    tau = I.tau_prev;
    return;
  }
  I.have_x = true;

  // Checks of the returned solution -----------------------------------------------------------
  Eigen::Matrix<double, Impl::kNeq, 1> res;
  res.noalias() = I.C.topLeftCorner(Impl::kNeq, nx) * I.x;
  res -= I.C.col(nx).head<Impl::kNeq>();
  info.base_residual = res.cwiseAbs().maxCoeff();
  info.friction_violation = 0;
  info.bound_violation = 0;
  for (int k = 0; k < kNumContacts; ++k) {
    const Eigen::Vector3d F = I.x.segment<3>(nv + 3 * k);
    if (info.stance[static_cast<std::size_t>(k)]) {
      info.friction_violation = std::max(
          {info.friction_violation, std::abs(F.x()) - opt_.mu * F.z(), std::abs(F.y()) - opt_.mu * F.z()});
      info.bound_violation = std::max({info.bound_violation, opt_.fz_min - F.z(), F.z() - opt_.fz_max});
    } else {
      info.bound_violation = std::max(info.bound_violation, F.cwiseAbs().maxCoeff());
    }
  }

  // Inverse dynamics for the leg joints; motor-side damping of the spring rate ---------------
  I.udot.setZero();
  for (int i = 0; i < nv; ++i) I.udot[I.vidx[i]] = I.x[i];
  for (int a = 0; a < nl; ++a) {
    const int ui = o.actuator_u[a];
    double t = o.mass_matrix.row(ui).dot(I.udot) + o.bias[ui];
    for (int k = 0; k < kNumContacts; ++k)
      t -= o.contact_jacobian[static_cast<std::size_t>(k)].col(ui).dot(I.x.segment<3>(nv + 3 * k));
    I.tau_link[a] = t;
    tau[a] = t - opt_.motor_damping * (o.motor_vel[a] - o.joint_vel[o.actuator_joint[a]]);
  }
  I.tau_prev = tau;
}

}  // namespace bruce::control

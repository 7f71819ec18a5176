#include "bruce/identification/link_damping.hpp"

#include "bruce/common/error.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/model/plant.hpp"

#include <Eigen/Dense>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <memory>

namespace bruce::identification {

Eigen::VectorXd zeroPhaseLowPass(const Eigen::VectorXd& x, double fc, double h) {
  const Eigen::Index n = x.size();
  if (n == 0) return x;
  const double k = std::tan(M_PI * fc * h), k2 = k * k, r2 = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + r2 * k + k2);
  const double b0 = k2 * norm, b1 = 2 * b0, b2 = b0;
  const double a1 = 2 * (k2 - 1) * norm, a2 = (1 - r2 * k + k2) * norm;
  auto pass = [&](Eigen::VectorXd& v, bool backward) {
    const Eigen::Index first = backward ? n - 1 : 0;
    const double v0 = v[first];
    double x1 = v0, x2 = v0, y1 = v0, y2 = v0;  // steady state of the first sample
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index j = backward ? n - 1 - i : i;
      const double xi = v[j];
      const double yi = b0 * xi + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = xi, y2 = y1, y1 = yi;
      v[j] = yi;
    }
  };
  Eigen::VectorXd y = x;
  pass(y, false);
  pass(y, true);
  return y;
}

void centralDifferences(const Eigen::VectorXd& x, double h, Eigen::VectorXd& d1, Eigen::VectorXd& d2) {
  const Eigen::Index n = x.size();
  d1 = Eigen::VectorXd::Zero(n);
  d2 = Eigen::VectorXd::Zero(n);
  if (n < 5) return;
  for (Eigen::Index k = 2; k + 2 < n; ++k) {
    d1[k] = (-x[k + 2] + 8 * x[k + 1] - 8 * x[k - 1] + x[k - 2]) / (12 * h);
    d2[k] = (-x[k + 2] + 16 * x[k + 1] - 30 * x[k] + 16 * x[k - 1] - x[k - 2]) / (12 * h * h);
  }
  for (const Eigen::Index k : {Eigen::Index(1), n - 2}) {
    d1[k] = (x[k + 1] - x[k - 1]) / (2 * h);
    d2[k] = (x[k + 1] - 2 * x[k] + x[k - 1]) / (h * h);
  }
  d1[0] = d1[1], d2[0] = d2[1], d1[n - 1] = d1[n - 2], d2[n - 1] = d2[n - 2];
}

namespace {

double medianAbs(const Eigen::VectorXd& x) {
  if (x.size() == 0) return 0;
  Eigen::VectorXd v = x.cwiseAbs();
  const Eigen::Index mid = v.size() / 2;
  std::nth_element(v.data(), v.data() + mid, v.data() + v.size());
  return v[mid];
}

/// Huber-IRLS linear least squares y = X beta with the white-noise and the block-sandwich
/// (lag-1 Bartlett between neighbouring blocks) covariances.
struct Fit {
  Eigen::VectorXd beta, res, w;
  Eigen::MatrixXd Cm, Cr;
};

Fit robustFit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::vector<int>& blk, double huber) {
  const Eigen::Index m = X.rows(), np = X.cols();
  const Eigen::VectorXd cs = X.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  const Eigen::MatrixXd Xs = X * cs.asDiagonal();
  Fit f;
  f.w = Eigen::VectorXd::Ones(m);
  for (int it = 0; it < 8; ++it) {
    const Eigen::MatrixXd A = Xs.transpose() * f.w.asDiagonal() * Xs;
    f.beta = cs.asDiagonal() * A.ldlt().solve(Xs.transpose() * f.w.asDiagonal() * y);
    f.res = y - X * f.beta;
    const double sig = 1.4826 * medianAbs(f.res);
    if (!(sig > 0) || huber <= 0) break;
    for (Eigen::Index k = 0; k < m; ++k) {
      const double ar = std::abs(f.res[k]);
      f.w[k] = ar > huber * sig ? huber * sig / ar : 1.0;
    }
  }
  const Eigen::MatrixXd A = Xs.transpose() * f.w.asDiagonal() * Xs;
  const Eigen::MatrixXd Ai = A.ldlt().solve(Eigen::MatrixXd::Identity(np, np));
  double wss = 0, wsum = 0;
  for (Eigen::Index k = 0; k < m; ++k) wss += f.w[k] * f.res[k] * f.res[k], wsum += f.w[k];
  const double s2 = wss / std::max(1.0, wsum - static_cast<double>(np));
  f.Cm = s2 * cs.asDiagonal() * Ai * cs.asDiagonal();
  const int nb = *std::max_element(blk.begin(), blk.end()) + 1;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(np, nb);
  for (Eigen::Index k = 0; k < m; ++k)
    g.col(blk[static_cast<std::size_t>(k)]) += f.w[k] * f.res[k] * Xs.row(k).transpose();
  Eigen::MatrixXd B = g * g.transpose();
  for (int b = 0; b + 1 < nb; ++b)
    B += 0.5 * (g.col(b) * g.col(b + 1).transpose() + g.col(b + 1) * g.col(b).transpose());
  f.Cr = cs.asDiagonal() * Ai * B * Ai * cs.asDiagonal();
  return f;
}

/// The regression rows of one joint in one log.
struct Rows {
  std::vector<double> y, defl, rate;
  std::vector<int> block;  ///< cluster index (global across logs)
  int log = 0;
};

/// Why N cannot come from this log for a joint (no link columns, not hanging): into `out`.
void noteLogKind(const MotorLog& log, bool hanging, const std::vector<std::string>& joints,
                 std::vector<LinkDampingEstimate>& out) {
  bool gaps = false;
  for (const JointSeries& js : log.joints) gaps = gaps || (js.has_link && js.q.array().isNaN().any());
  for (std::size_t ji = 0; ji < joints.size(); ++ji) {
    const JointSeries* js = log.find(joints[ji]);
    if (!js) continue;
    LinkDampingEstimate& e = out[ji];
    if (!js->has_link) {
      if (e.message.empty())
        e.message = "link damping N: no link-side columns (q_, dq_) in " + log.source +
                    ": N needs the link motion q(t) (BRUCE measures at the motors); not identifiable";
    } else if (gaps) {
      if (e.message.empty())
        e.message = "link damping N: a link stream of " + log.source +
                    " has missing samples (a lower rate or dropped samples): N needs q_d and q_dd from a "
                    "complete link stream at the log rate; not attempted on this log";
    } else if (!hanging && e.message.empty()) {
      e.message = "link damping N: " + log.source +
                  " is not a hanging (fixed-base) log (`# experiment: hanging`); the link-side balance of a "
                  "standing robot needs the base motion and contact forces, which the log lacks";
    }
  }
}

/// The regression rows of a hanging log: inverse dynamics on the logged link motion, every term
/// of the balance through the same zero-phase low-pass; blocks numbered from `blocks` on.
void appendHangingRows(model::Plant& plant, const model::PlantParams& pp, const MotorLog& log, std::size_t li,
                       const std::vector<std::string>& joints, const LinkDampingOptions& o,
                       std::vector<std::vector<Rows>>& rows, int& blocks) {
  // A link stream with missing samples (any joint: the inverse dynamics couples them): no rows
  // from this log (noteLogKind says why).
  for (const JointSeries& js : log.joints)
    if (js.has_link && js.q.array().isNaN().any()) return;
  const auto& jn = plant.jointNames();
  const Eigen::VectorXd pose = hangingPose(jn, pp);
  const auto nj = static_cast<Eigen::Index>(jn.size());
  const double h = log.dt;
  const double a = log.filter_alpha;
  const Eigen::Index n = log.time.size();
  // Link angle, rate and acceleration of every logged joint with link columns: 5-point
  // differences of the logged angle. The inverse dynamics runs on these at every sample; the
  // zero-phase low-pass then acts on every term of the balance alike (tau_ID, the deflection,
  // q_d), so filtering commutes with the nonlinear inverse dynamics exactly.
  struct Sig {
    int plant_joint;
    std::size_t out_index;
    Eigen::VectorXd qd, qdd, defl, tau;
    const Eigen::VectorXd* q;
  };
  std::vector<Sig> sig;
  for (const JointSeries& js : log.joints) {
    if (!js.has_link) continue;
    const int pj = plant.jointIndex(js.name);
    if (pj < 0) throw InputError(log.source, "q_" + js.name, "joint '" + js.name + "' is not in the URDF");
    Sig s;
    s.plant_joint = pj;
    s.q = &js.q;
    s.out_index = joints.size();
    for (std::size_t ji = 0; ji < joints.size(); ++ji)
      if (joints[ji] == js.name) s.out_index = ji;
    centralDifferences(js.q, h, s.qd, s.qdd);
    // Raw motor angle (inverse on-board filter; the first sample has no predecessor).
    Eigen::VectorXd th = js.theta;
    if (a < 1.0)
      for (Eigen::Index k = n - 1; k >= 1; --k) th[k] = (js.theta[k] - (1 - a) * js.theta[k - 1]) / a;
    if (n > 1) th[0] = th[1];
    s.defl = zeroPhaseLowPass(th - js.q, o.cutoff_hz, h);
    s.tau = Eigen::VectorXd::Zero(n);
    sig.push_back(std::move(s));
  }
  Eigen::VectorXd q = pose, qd = Eigen::VectorXd::Zero(nj), qdd = Eigen::VectorXd::Zero(nj), tau;
  for (Eigen::Index k = 0; k < n; ++k) {
    for (const Sig& s : sig)
      q[s.plant_joint] = (*s.q)[k], qd[s.plant_joint] = s.qd[k], qdd[s.plant_joint] = s.qdd[k];
    plant.inverseDynamics(q, qd, qdd, tau);
    for (Sig& s : sig) s.tau[k] = tau[s.plant_joint];
  }
  for (Sig& s : sig) {
    s.tau = zeroPhaseLowPass(s.tau, o.cutoff_hz, h);
    s.qd = zeroPhaseLowPass(s.qd, o.cutoff_hz, h);
  }
  const auto trim = static_cast<Eigen::Index>(std::lround(o.trim / h));
  const int dec = std::max(1, o.decimate);
  const auto per_block = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::lround(o.block / h)));
  for (Sig& s : sig)
    if (s.out_index < joints.size()) {
      rows[s.out_index].emplace_back();
      rows[s.out_index].back().log = static_cast<int>(li);
    }
  for (Eigen::Index k = trim + 2; k + trim + 2 < n; k += dec) {
    const int b = blocks + static_cast<int>((k - trim - 2) / per_block);
    for (const Sig& s : sig) {
      if (s.out_index >= joints.size()) continue;
      Rows& r = rows[s.out_index].back();
      r.y.push_back(s.tau[k]);
      r.defl.push_back(s.defl[k]);
      r.rate.push_back(s.qd[k]);
      r.block.push_back(b);
    }
  }
  blocks += static_cast<int>(std::max<Eigen::Index>(0, n - 2 * trim - 4) / per_block) + 1;
}

/// The regression of one joint over its rows of every log: N (with the motor-side K fixed when
/// known, else with K_l), its sigmas and the identifiability verdict into `e`.
void regressJoint(const std::vector<Rows>& rs, const model::PlantParams& nominal, const LinkDampingOptions& o,
                  double k_known, double k_known_sigma, LinkDampingEstimate& e) {
  long m = 0;
  for (const Rows& r : rs) m += static_cast<long>(r.y.size());
  if (m < 100) {
    if (e.message.empty()) e.message = "link damping N: too few samples for the link-side regression";
    return;
  }
  if (!e.message.empty()) return;  // some log of this joint lacks link columns or a fixed base
  e.attempted = true;
  e.samples = m;
  const int nl = static_cast<int>(rs.size());
  const int np = 2 + nl;  // K_l, N, one offset per log
  Eigen::MatrixXd X(m, np);
  Eigen::VectorXd y(m);
  std::vector<int> blk(static_cast<std::size_t>(m));
  X.setZero();
  long row = 0;
  for (int l = 0; l < nl; ++l) {
    const Rows& r = rs[static_cast<std::size_t>(l)];
    for (std::size_t k = 0; k < r.y.size(); ++k, ++row) {
      X(row, 0) = r.defl[k];
      X(row, 1) = -r.rate[k];
      X(row, 2 + l) = 1.0;
      y[row] = r.y[k];
      blk[static_cast<std::size_t>(row)] = r.block[k];
    }
  }
  // Column scaling for the normal equations.
  const Eigen::VectorXd cs = X.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  const Eigen::MatrixXd Xs = X * cs.asDiagonal();
  {
    // No link motion (or a deflection that never changes): nothing determines N.
    const Eigen::MatrixXd A0 = Xs.transpose() * Xs;
    Eigen::LDLT<Eigen::MatrixXd> l0(A0);
    if (X.col(1).norm() < 1e-9 * std::sqrt(static_cast<double>(m)) || X.col(0).norm() == 0 ||
        l0.info() != Eigen::Success || l0.rcond() < 1e-10) {
      e.message =
          "link damping N not identifiable: the link does not move in this log (no information "
          "about N)";
      return;
    }
  }
  const Fit full = robustFit(X, y, blk, o.huber);
  e.link_stiffness = full.beta[0];
  e.link_stiffness_sigma = std::sqrt(std::max(0.0, std::max(full.Cm(0, 0), full.Cr(0, 0))));
  Fit fit = full;
  int in = 1;  // index of N in fit.beta
  double k_sigma_term = 0;
  if (k_known > 0) {
    // tau_ID - K (theta - q) = c - N q_d, with the motor-side K.
    const Eigen::MatrixXd X2 = X.rightCols(np - 1);
    const Eigen::VectorXd y2 = y - k_known * X.col(0);
    fit = robustFit(X2, y2, blk, o.huber);
    in = 0;
    // d beta / d K = -(X2^T W X2)^-1 X2^T W (theta - q): K's uncertainty in sigma_N.
    const Eigen::MatrixXd A2 = X2.transpose() * fit.w.asDiagonal() * X2;
    const Eigen::VectorXd dk = -A2.ldlt().solve(X2.transpose() * fit.w.asDiagonal() * X.col(0));
    k_sigma_term = dk[0] * k_known_sigma;
    e.stiffness_fixed = true;
    e.stiffness_used = k_known;
  }
  const Eigen::VectorXd& res = fit.res;
  e.raw_value = fit.beta[in];
  e.sigma_model = std::sqrt(std::max(0.0, fit.Cm(in, in) + k_sigma_term * k_sigma_term));
  e.sigma_robust = std::sqrt(std::max(0.0, fit.Cr(in, in) + k_sigma_term * k_sigma_term));
  e.sigma = std::max(e.sigma_model, e.sigma_robust);
  double sr = 0, mt = 0, vt = 0, rr = 0;
  for (long k = 0; k < m; ++k) sr += X(k, 1) * X(k, 1), mt += y[k], rr += res[k] * res[k];
  mt /= static_cast<double>(m);
  for (long k = 0; k < m; ++k) vt += (y[k] - mt) * (y[k] - mt);
  e.rms_rate = std::sqrt(sr / static_cast<double>(m));
  e.rms_id_torque = std::sqrt(vt / static_cast<double>(m));
  e.rms_residual = std::sqrt(rr / static_cast<double>(m));
  const model::JointParams* nj = nominal.find(e.joint);
  const double scale = nj && nj->link_damping > 0 ? nj->link_damping : o.nominal_scale;
  if (!std::isfinite(e.raw_value) || !std::isfinite(e.sigma)) {
    e.message = "link damping N: the link-side regression is singular (no link motion?); not identifiable";
  } else if (e.sigma > o.max_relative_sigma * scale) {
    e.message = fmt::format(
        "link damping N not identifiable: estimate {:.3g} with sigma {:.2g} N m s/rad, above {:.0f} % of "
        "the "
        "nominal {:.3g} (rms link rate {:.3g} rad/s against inertial torques of rms {:.3g} N m)",
        e.raw_value, e.sigma, 100 * o.max_relative_sigma, scale, e.rms_rate, e.rms_id_torque);
  } else if (e.raw_value < -3 * e.sigma) {
    e.message = fmt::format(
        "link damping N not identifiable: estimate {:.3g} +- {:.2g} (1 sigma) is negative beyond 3 sigma: "
        "the "
        "link-side balance does not fit this log",
        e.raw_value, e.sigma);
  } else {
    e.identifiable = true;
    e.value = std::max(0.0, e.raw_value);
  }
}

}  // namespace

std::vector<LinkDampingEstimate> identifyLinkDamping(
    const std::vector<MotorLog>& logs, const model::PlantParams& nominal,
    const std::vector<std::string>& joints, const LinkDampingOptions& o,
    const std::vector<std::pair<double, double>>& known_stiffness) {
  std::vector<LinkDampingEstimate> out(joints.size());
  for (std::size_t i = 0; i < joints.size(); ++i) out[i].joint = joints[i];
  auto failAll = [&](const std::string& m) {
    for (auto& e : out)
      if (e.message.empty()) e.message = m;
    return out;
  };
  if (o.urdf.empty()) return failAll("link damping N: no robot model (URDF) given for the inverse dynamics");
  model::PlantParams pp = nominal;
  pp.floating_base = false;  // hanging: the base welded at fixed_base_position, as recorded
  pp.contact.enabled = false;
  std::unique_ptr<model::Plant> plant;
  std::vector<std::vector<Rows>> rows(joints.size());  // per joint, per log
  int blocks = 0;
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const MotorLog& log = logs[li];
    const auto it = log.meta.find("experiment");
    const bool hanging = it != log.meta.end() && it->second == "hanging";
    noteLogKind(log, hanging, joints, out);
    if (!hanging) continue;
    if (!plant) plant = std::make_unique<model::Plant>(o.urdf, pp);
    appendHangingRows(*plant, pp, log, li, joints, o, rows, blocks);
  }
  for (std::size_t ji = 0; ji < joints.size(); ++ji) {
    const bool known = ji < known_stiffness.size();
    regressJoint(rows[ji], nominal, o, known ? known_stiffness[ji].first : 0.0,
                 known ? known_stiffness[ji].second : 0.0, out[ji]);
  }
  return out;
}

}  // namespace bruce::identification

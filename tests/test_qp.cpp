// The manufacturer's whole-body QP baseline on the standing robot: every solution feasible, the
// base rows of the dynamics hold, it stands 10 s and recovers the paper's push.
#include "bruce/control/qp_balance.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <utility>
#include <vector>

using namespace bruce::model;
using namespace bruce::scenario;

namespace {
struct QpStanding {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Simulation> sim;
  bruce::control::QpBalance qp;
  explicit QpStanding(bool push, const bruce::control::QpBalanceOptions& o = {}) : qp(o) {
    cfg.push.enabled = push;
    plant = makePlant(cfg);
    placeStanding(*plant, cfg);
    sim = std::make_unique<Simulation>(*plant, cfg.integrator);
    sim->setController(&qp);
    sim->settle(cfg.settle, cfg.settle_damping);
  }
};
double tilt(const bruce::Observation& o) { return std::acos(std::min(1.0, o.base_R_W(2, 2))); }

/// Per-tick feasibility of the QP solution, over a whole trial.
struct Audit {
  long ticks = 0, failed = 0, stance_lost = 0;
  double friction = 0, bounds = 0, base = 0, base_rel = 0;
  void add(const bruce::control::QpBalance& qp, const bruce::Observation& o) {
    const auto& in = qp.info();
    ++ticks;
    failed += !in.solved;
    for (bool s : in.stance) stance_lost += !s;
    friction = std::max(friction, in.friction_violation);
    bounds = std::max(bounds, in.bound_violation);
    base = std::max(base, in.base_residual);
    base_rel = std::max(base_rel, in.base_residual / (1.0 + o.bias.head<6>().cwiseAbs().maxCoeff()));
  }
};
/// Times the wrapped controller's compute() into a preallocated buffer.
class Timed final : public bruce::Controller {
 public:
  explicit Timed(bruce::control::QpBalance& c) : c_(c) { us.reserve(1 << 16); }
  void reset(const bruce::Observation& o) override { c_.reset(o); }
  void compute(const bruce::Observation& o, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    const auto t0 = std::chrono::steady_clock::now();
    c_.compute(o, tau);
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  const char* name() const noexcept override { return c_.name(); }
  bool needsDynamics() const noexcept override { return true; }
  std::vector<double> us;

 private:
  bruce::control::QpBalance& c_;
};
// The tick callback sees the state after the tick was integrated, with the dynamics fields of the
// tick before: bias only scales the tolerance here; exact checks use a fresh observation.
// Tolerances: ALGLIB's DENSE-IPM stops at eps 1e-6 on scaled primal/dual infeasibility; forces
// are O(10 N) and the base rows O(50 N): 1e-4 N and 1e-4 relative are generous but meaningful.
constexpr double kForceTol = 1e-4;  // [N]
constexpr double kBaseTol = 1e-4;   // relative to 1 + |bias_b|_inf
}  // namespace

TEST(Qp, StandsTenSecondsWithEverySolutionFeasible) {
  QpStanding s(false);
  const Eigen::Vector3d c0 = s.sim->observation().com_W;
  Audit a;
  double drift = 0, min_fz = 1e9, err_ref = 0;
  s.sim->runUntil(s.sim->time() + 10.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    a.add(s.qp, o);
    drift = std::max(drift, (o.com_W - c0).norm());
    err_ref = std::max(err_ref, (o.com_W - s.qp.comReference()).norm());
    for (const auto& f : o.contact_force_W) min_fz = std::min(min_fz, f.z());
  });
  std::printf(
      "10 s stand: %ld ticks, failed %ld, friction viol %.2e N, bound viol %.2e N, base residual %.2e "
      "(rel %.2e), CoM drift %.3f mm, |c - c_ref| max %.3f mm, min measured fz %.2f N\n",
      a.ticks, a.failed, a.friction, a.bounds, a.base, a.base_rel, 1e3 * drift, 1e3 * err_ref, min_fz);
  EXPECT_EQ(a.failed, 0);
  EXPECT_EQ(a.stance_lost, 0);
  EXPECT_FALSE(s.qp.info().stopped);
  EXPECT_LT(a.friction, kForceTol);
  EXPECT_LT(a.bounds, kForceTol);
  EXPECT_LT(a.base_rel, kBaseTol);
  EXPECT_LT(drift, 2e-3);
  EXPECT_GT(min_fz, 0.5);
  EXPECT_EQ(s.sim->counters().saturated_ticks, 0);
}

TEST(Qp, RecoversTheDefaultPush) {
  QpStanding s(true);
  const Eigen::Vector3d c0 = s.sim->observation().com_W;
  const auto& push = s.plant->push();
  EXPECT_NEAR(push.impulse().norm(), 0.2, 1e-12);
  Audit a;
  double peak = 0, worst_tilt = 0, t_peak = 0;
  std::vector<std::pair<double, double>> err;  // (t after the push, |c_xy - c0_xy|)
  s.sim->runUntil(push.start + 4.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    a.add(s.qp, o);
    const double e = (o.com_W - c0).head<2>().norm();
    err.emplace_back(o.t - push.start, e);
    if (e > peak) {
      peak = e;
      t_peak = o.t - push.start;
    }
    worst_tilt = std::max(worst_tilt, tilt(o));
  });
  const bruce::Observation& end = s.sim->observation();
  const double e_end = (end.com_W - c0).head<2>().norm();
  // THEORY.md 6: e_ss = the error at the end; settling = last t with |e - e_ss| > 5 % of |e_peak - e_ss|.
  double t_settle = 0;
  for (const auto& [t, e] : err)
    if (std::abs(e - e_end) > 0.05 * std::abs(peak - e_end)) t_settle = t;
  std::printf("push: settling time (5 %%) %.3f s\n", t_settle);
  std::printf(
      "push: peak CoM error %.2f mm at %.3f s after the push, end error %.3f mm, worst tilt %.4f rad, "
      "failed %ld, stance lost %ld point-ticks, friction viol %.2e N, bound viol %.2e N, base rel %.2e, "
      "saturated ticks %ld\n",
      1e3 * peak, t_peak, 1e3 * e_end, worst_tilt, a.failed, a.stance_lost, a.friction, a.bounds, a.base_rel,
      s.sim->counters().saturated_ticks);
  EXPECT_EQ(a.failed, 0);
  EXPECT_FALSE(s.qp.info().stopped);
  EXPECT_LT(a.friction, kForceTol);
  EXPECT_LT(a.bounds, kForceTol);
  EXPECT_LT(a.base_rel, kBaseTol);
  EXPECT_GT(peak, 1e-3);
  EXPECT_LT(peak, 3e-2);
  EXPECT_LT(worst_tilt, 0.2);
  EXPECT_GT(end.com_W.z(), c0.z() - 0.01);  // did not fall
  EXPECT_LT(e_end, 0.2 * peak);             // and came back
}

TEST(Qp, SolutionSatisfiesTheBaseRowsOfTheDynamics) {
  // Independent of the solver's own report: rebuild M_b u_dot + bias_b - sum J_k,b^T F_k from the
  // observation and the returned x (arm accelerations zero).
  QpStanding s(true);
  const auto& push = s.plant->push();
  s.sim->runUntil(push.start + 0.02);  // just after the push: everything moving
  bruce::Observation o = s.plant->makeObservation();
  s.plant->observeDynamics(o);
  Eigen::VectorXd tau(o.actuator_u.size());
  s.qp.compute(o, tau);
  ASSERT_TRUE(s.qp.info().solved);
  const Eigen::VectorXd& x = s.qp.solution();
  const int nl = static_cast<int>(o.actuator_u.size()), nv = 6 + nl;
  ASSERT_EQ(x.size(), nv + 12);
  Eigen::VectorXd udot = Eigen::VectorXd::Zero(o.u.size());
  for (int i = 0; i < 6; ++i) udot[i] = x[i];
  for (int a = 0; a < nl; ++a) udot[o.actuator_u[a]] = x[6 + a];
  Eigen::VectorXd r = o.mass_matrix.topRows<6>() * udot + o.bias.head<6>();
  for (int k = 0; k < 4; ++k)
    r -= o.contact_jacobian[static_cast<std::size_t>(k)].leftCols<6>().transpose() * x.segment<3>(nv + 3 * k);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), kBaseTol * (1.0 + o.bias.head<6>().cwiseAbs().maxCoeff()))
      << r.transpose();
  // The base rows of M u are [L about the base origin; P]: P is the total momentum m c_dot.
  const Eigen::Vector3d l = o.mass * o.com_vel_W;
  ASSERT_GT(l.norm(), 1e-3);
  EXPECT_LT((s.qp.centroidalMomentum().tail<3>() - l).norm(), 1e-9 * (1.0 + l.norm()));
  // Newton: the forces carry the weight plus the CoM acceleration the QP asks for.
  Eigen::Vector3d fsum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) fsum += x.segment<3>(nv + 3 * k);
  EXPECT_NEAR(fsum.z(), o.mass * 9.80665, 0.2 * o.mass * 9.80665);
  // And the full leg rows reproduce the torques: tau_link = M_j u_dot + bias_j - sum J_k,j^T F_k.
  for (int a = 0; a < nl; ++a) {
    const int ui = o.actuator_u[a];
    double t = o.mass_matrix.row(ui).dot(udot) + o.bias[ui];
    for (int k = 0; k < 4; ++k)
      t -= o.contact_jacobian[static_cast<std::size_t>(k)].col(ui).dot(x.segment<3>(nv + 3 * k));
    EXPECT_NEAR(s.qp.linkTorques()[a], t, 1e-9);
  }
}

TEST(Qp, ControlStepTime) {
  // Median wall time of one compute() over every tick of 2 s of the pushed robot (target
  // <= 500 us; bench/bench_qp compares the algorithms). Shared cores make the figure noisy, so
  // only a loose bound is asserted; the figure is printed.
  QpStanding s(true);
  Timed timed(s.qp);
  s.sim->setController(&timed);
  s.sim->runUntil(s.sim->time() + 2.0);
  std::vector<double> us = timed.us;
  ASSERT_GT(us.size(), 1000u);
  std::sort(us.begin(), us.end());
  std::printf("QP control step (%s): median %.1f us, p90 %.1f us, p99 %.1f us, max %.1f us over %zu ticks\n",
              "Goldfarb-Idnani", us[us.size() / 2], us[us.size() * 9 / 10], us[us.size() * 99 / 100],
              us.back(), us.size());
  EXPECT_LT(us[us.size() / 2], 2000.0);
  EXPECT_FALSE(s.qp.info().stopped);
}

TEST(Qp, AlgorithmsAgreeOnTheSameProblem) {
  // DENSE-IPM (tight) as the reference solution; Goldfarb-Idnani (the default), ALGLIB's active-set
  // BLEIC and DENSE-AUL must give the same torques on the observations of a pushed run (the torques
  // are what reaches the robot), with the manufacturer's limits and with limits that bind (mu 0.03,
  // fz <= 12 N), within 1e-3 of the torque scale (the IPM's own accuracy: the three active-set
  // solutions sit 1e-4 N m from it and on top of each other). Goldfarb-Idnani returns the exact
  // minimiser, so its objective on the assembled problem is never above BLEIC's (feasible to
  // 1e-13) by more than rounding.
  using bruce::control::QpAlgorithm;
  for (const bool tight_limits : {false, true}) {
    QpStanding s(true);
    bruce::control::QpBalanceOptions ref_opt, b_opt, a_opt, gi_opt;
    ref_opt.algorithm = QpAlgorithm::DenseIpm;
    ref_opt.eps = 1e-10;
    b_opt.algorithm = QpAlgorithm::Bleic;
    a_opt.algorithm = QpAlgorithm::DenseAul;
    if (tight_limits)
      for (auto* p : {&ref_opt, &b_opt, &a_opt, &gi_opt}) {
        p->mu = 0.03;
        p->fz_max = 12.0;
      }
    bruce::control::QpBalance ref(ref_opt), bleic(b_opt), aul(a_opt), gi(gi_opt);
    const int na = static_cast<int>(s.sim->observation().actuator_u.size());
    Eigen::VectorXd t_ref(na), t_b(na), t_a(na), t_g(na);
    bool first = true;
    double worst_b = 0, worst_a = 0, worst_g = 0, worst_bres = 0, worst_ares = 0, worst_gres = 0,
           tau_scale = 0;
    int gi_iters = 0;
    double worst_gb = 0;
    s.sim->runUntil(s.plant->push().start + 0.5, [&](const bruce::Observation&, const Eigen::VectorXd&) {
      if (s.sim->tick() % 10) return;
      bruce::Observation o = s.plant->makeObservation();
      s.plant->observeDynamics(o);
      if (first) {
        ref.reset(o);
        bleic.reset(o);
        aul.reset(o);
        gi.reset(o);
        first = false;
      }
      ref.compute(o, t_ref);
      bleic.compute(o, t_b);
      aul.compute(o, t_a);
      gi.compute(o, t_g);
      ASSERT_TRUE(ref.info().solved && bleic.info().solved && aul.info().solved && gi.info().solved);
      worst_g = std::max(worst_g, (t_g - t_ref).cwiseAbs().maxCoeff());
      worst_gres = std::max(worst_gres, gi.info().base_residual);
      gi_iters = std::max(gi_iters, gi.info().iterations);
      {
        const Eigen::MatrixXd& H = gi.hessian();
        const Eigen::VectorXd& g = gi.gradient();
        const auto f = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(H * x) + g.dot(x); };
        const double fg = f(gi.solution()), fb = f(bleic.solution());
        EXPECT_LE(fg, fb + 1e-9 * (1.0 + std::abs(fb)));
        worst_gb = std::max(worst_gb, (t_g - t_b).cwiseAbs().maxCoeff());
      }
      EXPECT_LT(gi.info().friction_violation, 1e-9);
      EXPECT_LT(gi.info().bound_violation, 1e-9);
      tau_scale = std::max(tau_scale, t_ref.cwiseAbs().maxCoeff());
      worst_b = std::max(worst_b, (t_b - t_ref).cwiseAbs().maxCoeff());
      worst_a = std::max(worst_a, (t_a - t_ref).cwiseAbs().maxCoeff());
      worst_bres = std::max(worst_bres, bleic.info().base_residual);
      worst_ares = std::max(worst_ares, aul.info().base_residual);
    });
    std::printf(
        "%s limits, vs DENSE-IPM(1e-10), max |tau| %.3f N m: BLEIC |dtau| %.2e N m, base res %.2e N; "
        "DENSE-AUL |dtau| %.2e N m, base res %.2e N; Goldfarb-Idnani |dtau| %.2e N m, base res %.2e N, "
        "max %d active-set changes; |tau_GI - tau_BLEIC| %.2e N m\n",
        tight_limits ? "binding" : "nominal", tau_scale, worst_b, worst_bres, worst_a, worst_ares, worst_g,
        worst_gres, gi_iters, worst_gb);
    EXPECT_LT(worst_g, 1e-3 * tau_scale);
    EXPECT_LT(worst_gres, 1e-9);
    EXPECT_LT(worst_b, 1e-3 * tau_scale);
    EXPECT_LT(worst_a, 1e-3 * tau_scale);
  }
}

TEST(Qp, MotorDampingQuietsTheSpringMode) {
  // The leg joints are series-elastic with little damping (motor 0.02 N m s/rad): torques sent
  // as motor torques excite the motor-spring mode. Measured here with and without the motor-side
  // damping -d_m (theta_dot - q_dot): RMS spring rate over the second after the push.
  double rms[2] = {0, 0}, peak[2] = {0, 0};
  bool fell[2] = {false, false};
  const double dm[2] = {0.0, bruce::control::QpBalanceOptions{}.motor_damping};
  for (int c = 0; c < 2; ++c) {
    bruce::control::QpBalanceOptions opt;
    opt.motor_damping = dm[c];
    QpStanding s(true, opt);
    const Eigen::Vector3d c0 = s.sim->observation().com_W;
    const double t_push = s.plant->push().start;
    long n = 0;
    s.sim->runUntil(t_push + 1.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
      if (o.t < t_push) return;
      for (Eigen::Index a = 0; a < o.motor_vel.size(); ++a) {
        const double r = o.motor_vel[a] - o.joint_vel[o.actuator_joint[a]];
        rms[c] += r * r;
        ++n;
      }
      peak[c] = std::max(peak[c], (o.com_W - c0).head<2>().norm());
    });
    rms[c] = std::sqrt(rms[c] / static_cast<double>(n));
    fell[c] = s.qp.info().stopped || s.sim->observation().com_W.z() < c0.z() - 0.01;
    std::printf("d_m %.2f N m s/rad: RMS spring rate %.4f rad/s, peak CoM error %.2f mm, fell %d\n", dm[c],
                rms[c], 1e3 * peak[c], fell[c]);
  }
  EXPECT_FALSE(fell[1]);
  EXPECT_LT(rms[1], rms[0]);
}

TEST(Qp, ConstraintsHoldWhenTheyAreActive) {
  // With the manufacturer's mu = 0.5 and 1..100 N the standing robot never touches a limit. Here
  // mu = 0.03 and fz <= 12 N (m g / 4 = 10.9 N) so the pushed robot's QP runs against the
  // pyramid and the upper bound; every solution must still be feasible.
  bruce::control::QpBalanceOptions opt;
  opt.mu = 0.03;
  opt.fz_max = 12.0;
  QpStanding s(true, opt);
  Audit a;
  long fric_active = 0, fz_active = 0;
  const int nv = 6 + static_cast<int>(s.sim->observation().actuator_u.size());
  s.sim->runUntil(s.plant->push().start + 1.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    a.add(s.qp, o);
    if (!s.qp.info().solved && a.failed < 5)
      std::printf("t %.3f termination %d iterations %d stance %d%d%d%d stopped %d tilt %.3f\n", o.t,
                  s.qp.info().termination, s.qp.info().iterations, s.qp.info().stance[0],
                  s.qp.info().stance[1], s.qp.info().stance[2], s.qp.info().stance[3], s.qp.info().stopped,
                  tilt(o));
    const Eigen::VectorXd& x = s.qp.solution();
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d F = x.segment<3>(nv + 3 * k);
      fric_active += opt.mu * F.z() - std::max(std::abs(F.x()), std::abs(F.y())) < 1e-6;
      fz_active += opt.fz_max - F.z() < 1e-6;
    }
  });
  std::printf(
      "active: pyramid %ld point-ticks, fz_max %ld point-ticks of %ld; friction viol %.2e N, bound viol "
      "%.2e N, base rel %.2e, failed %ld\n",
      fric_active, fz_active, 4 * a.ticks, a.friction, a.bounds, a.base_rel, a.failed);
  EXPECT_GT(fric_active, 10);
  EXPECT_GT(fz_active, 10);
  EXPECT_EQ(a.failed, 0);
  EXPECT_LT(a.friction, kForceTol);
  EXPECT_LT(a.bounds, kForceTol);
  EXPECT_LT(a.base_rel, kBaseTol);
}

// CF-CIC on the simulated BRUCE (CVODE, rtol 1e-4): the sign convention under gravity
// compensation alone, standing 10 s, the paper's 0.2 N s push, and the LIPM ZMP identity.
#include "bruce/control/centroidal.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/metrics.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace bruce::model;
using namespace bruce::scenario;
using bruce::control::CicController;
using bruce::control::CicOptions;

namespace {
struct CicStanding {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Simulation> sim;
  CicController cic;
  CicStanding(bool push, const CicOptions& opt = {}, bool settle = true) : cic(opt) {
    cfg.push.enabled = push;
    plant = makePlant(cfg);
    placeStanding(*plant, cfg);
    sim = std::make_unique<Simulation>(*plant, cfg.integrator);
    sim->setController(&cic);
    if (settle)
      sim->settle(cfg.settle, cfg.settle_damping);
    else
      sim->start();
    cic.resetCounters();
  }
};
double tilt(const bruce::Observation& o) { return std::acos(std::min(1.0, o.base_R_W(2, 2))); }
std::vector<Eigen::Vector2d> feet(const bruce::Observation& o) {
  std::vector<Eigen::Vector2d> p;
  for (const auto& c : o.contact_pos_W) p.push_back(c.head<2>());
  return p;
}
}  // namespace

// The opposite sign of (14): tau = +J_c^T f_cd (a negative control).
class FlippedCic final : public bruce::Controller {
 public:
  explicit FlippedCic(const CicOptions& o) : cic_(o) {}
  void reset(const bruce::Observation& first) override { cic_.reset(first); }
  void compute(const bruce::Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    cic_.compute(obs, tau);
    tau = -tau;
  }
  const char* name() const noexcept override { return "flipped"; }

 private:
  CicController cic_;
};

// Fix the sign: under G_comp alone (every feedback gain zero) the robot, placed on unloaded
// springs, holds still over 0.3 s (the springs load up: a few mm); zero torque and the opposite
// sign collapse.
TEST(CicSim, GravityCompensationAloneHoldsStill) {
  CicOptions opt;
  opt.kp.setZero();
  opt.kd.setZero();
  opt.ki.setZero();
  opt.kr.setZero();
  opt.dr.setZero();
  CicOptions bare = opt;  // for the flipped law: -J^T f alone (no damping, no link bias)
  bare.motor_damping = 0;
  bare.compensate_link_bias = false;
  FlippedCic flipped(bare);
  auto excursion = [&](int which) {
    CicStanding s(false, opt, false);
    if (which == 1) s.sim->setController(nullptr);
    if (which == 2) s.sim->setController(&flipped);
    s.sim->start();
    const Eigen::Vector3d c0 = s.sim->observation().com_W;
    double worst = 0;
    try {
      s.sim->runUntil(0.3, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
        worst = std::max(worst, (o.com_W - c0).norm());
      });
    } catch (const SimulationError&) {
      worst = 1.0;  // integration failed: certainly not holding still
    }
    return worst;
  };
  const double good = excursion(0), none = excursion(1), wrong = excursion(2);
  std::printf("CoM excursion in 0.3 s: G_comp %.2f mm, zero torque %.2f mm, flipped sign %.2f mm\n",
              1e3 * good, 1e3 * none, 1e3 * wrong);
  EXPECT_LT(good, 5e-3);
  EXPECT_GT(none, 10 * good);
  EXPECT_GT(wrong, 10 * good);
}

TEST(CicSim, StandsTenSeconds) {
  CicStanding s(false);
  const Eigen::Vector3d c0 = s.sim->observation().com_W;
  double drift = 0, min_fz = 1e9, worst_tilt = 0;
  s.sim->runUntil(s.sim->time() + 10.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    drift = std::max(drift, (o.com_W - c0).norm());
    worst_tilt = std::max(worst_tilt, tilt(o));
    for (const auto& f : o.contact_force_W) min_fz = std::min(min_fz, f.z());
  });
  const auto& k = s.cic.counters();
  std::printf(
      "10 s standing: CoM drift %.3f mm, min fz %.2f N, tilt %.4f rad, cond(Phi) <= %.2f, pulling %ld, "
      "friction %ld, clamped %ld of %ld steps\n",
      1e3 * drift, min_fz, worst_tilt, k.max_condition, k.pulling_steps, k.friction_steps,
      k.integral_clamped_steps, k.steps);
  EXPECT_LT(drift, 2e-3);
  EXPECT_GT(min_fz, 1.0);
  EXPECT_EQ(k.pulling_steps, 0);
}

TEST(CicSim, RecoversTheDefaultPush) {
  CicStanding s(true);
  const bruce::Observation& o0 = s.sim->observation();
  const Eigen::Vector3d c0 = o0.com_W;
  const Eigen::Vector3d centre = bruce::control::supportCentre(o0.contact_pos_W);
  const auto poly = feet(o0);
  const double b2 = o0.com_W.z() / 9.80665;  // LIPM b^2 at the actual CoM height
  const auto& push = s.plant->push();
  std::vector<double> t, ex, zx, cz, zl;
  double worst_tilt = 0, min_margin = 1e9;
  Eigen::Vector3d v_prev = o0.com_vel_W;
  double t_prev = o0.t;
  s.sim->runUntil(push.start + 4.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    t.push_back(o.t);
    ex.push_back(o.com_W.x() - c0.x());
    cz.push_back(o.com_W.z());
    worst_tilt = std::max(worst_tilt, tilt(o));
    // ZMP from the contact forces (15); unloaded feet give no ZMP: count it as on the edge.
    Eigen::Vector2d zmp;
    const bool ok = bruce::zmpFromContactForces(o.contact_pos_W, o.contact_force_W, zmp, 1.0);
    zx.push_back(ok ? zmp.x() - centre.x() : 0.0);
    min_margin = std::min(min_margin, ok ? bruce::control::supportMargin(zmp, poly) : 0.0);
    // LIPM ZMP from the CoM acceleration (backward difference).
    const Eigen::Vector3d cdd = (o.com_vel_W - v_prev) / (o.t - t_prev);
    zl.push_back(o.com_W.x() - b2 * cdd.x() - centre.x());
    v_prev = o.com_vel_W;
    t_prev = o.t;
  });
  const auto r = bruce::control::pushRecovery(t, ex, zx, cz, push.start);
  const auto& k = s.cic.counters();
  std::printf(
      "push 0.2 N s: peak CoM error %.2f mm at +%.3f s, e_ss %.3f mm, settling %.3f s, ZMP RMS %.2f mm, "
      "ZMP 10-peak RMS %.2f mm, min ZMP margin %.2f mm, tilt %.4f rad, fell %d; pulling %ld, friction %ld "
      "of %ld steps\n",
      1e3 * r.peak.value, r.peak.time - push.start, 1e3 * r.e_ss, r.settling_time, 1e3 * r.zmp_rms,
      1e3 * r.zmp_peak_rms, 1e3 * min_margin, worst_tilt, r.fell, k.pulling_steps, k.friction_steps, k.steps);
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.peak.value, 1e-3);
  EXPECT_LT(r.peak.value, 3e-2);
  EXPECT_LT(worst_tilt, 0.2);
  EXPECT_GT(min_margin, 0.0);                          // the ZMP never reached the support edge
  EXPECT_LT(std::abs(ex.back()), 0.2 * r.peak.value);  // came back
  EXPECT_FALSE(std::isnan(r.settling_time));

  // LIPM identity (THEORY 1): ZMP from forces ~ c - b^2 c_ddot in the sway after the push.
  double d2 = 0, z2 = 0;
  long n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < push.start + push.duration + 0.05) continue;
    d2 += std::pow(zx[i] - zl[i], 2);
    z2 += zx[i] * zx[i];
    ++n;
  }
  const double rms_diff = std::sqrt(d2 / n), rms_zmp = std::sqrt(z2 / n);
  std::printf("LIPM ZMP vs force ZMP after the push: RMS difference %.3f mm (ZMP RMS %.3f mm)\n",
              1e3 * rms_diff, 1e3 * rms_zmp);
  EXPECT_LT(rms_diff, 0.5 * rms_zmp);
}

// ILC trials restart from a snapshot: the controller's state (reference, torso reference,
// integral, compensation) must come back exactly, so the restored trial repeats bit for bit.
TEST(CicSim, SnapshotRestoreRepeatsTheTrialBitForBit) {
  CicStanding s(false);
  PushParams push = s.plant->push();
  push.enabled = true;
  push.start = s.sim->time() + 0.05;
  s.plant->setPush(push);
  s.sim->runUntil(s.sim->time() + 0.02);  // a non-zero integral before the snapshot
  s.cic.setCompensation(Eigen::Vector3d(0.3, -0.1, 0.0));
  const Snapshot snap = s.sim->snapshot();
  auto trial = [&]() {
    std::vector<double> out;
    s.sim->runUntil(snap.t + 0.3, [&](const bruce::Observation& o, const Eigen::VectorXd& tau) {
      s.cic.setCompensation(Eigen::Vector3d(0.3 + 2.0 * (o.t - snap.t), -0.1, 0.0));  // an ILC-like input
      out.insert(out.end(), tau.data(), tau.data() + tau.size());
      out.push_back(o.com_W.x());
    });
    return out;
  };
  const std::vector<double> a = trial();
  s.sim->restore(snap);
  EXPECT_EQ(s.cic.compensation().x(), 0.3);
  const std::vector<double> b = trial();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
}

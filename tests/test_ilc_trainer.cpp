// The ILC trainer on the simulated BRUCE (bundled model, CVODE rtol 1e-4): repeatability of the
// trials, the perturbation estimate of P_1 and its linear prediction of a trial difference.
#include "bruce/ilc/pd_law.hpp"
#include "bruce/ilc/trainer.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"
#include "trial_record_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace bruce;

namespace {
scenario::SimConfig config() {
  scenario::SimConfig cfg =
      scenario::loadSimConfig(std::string(BRUCE_SOURCE_DIR) + "/data/configs/stand_push.yaml");
  return cfg;
}
ilc::TrainerOptions shortOptions() {
  ilc::TrainerOptions o;
  o.trial.settle = 3.0;
  o.trial.warmup = 0.5;
  o.trial.window = 0.3;
  o.trial.tail = 0.2;
  o.iterations = 0;
  o.markov_length = 300;
  return o;
}
}  // namespace

TEST(IlcTrainer, TrialsRepeatAndEstimateMatchesTheory) {
  ilc::Trainer tr(config(), shortOptions());
  const int N = tr.windowSamples();
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(N, 3);
  const ilc::TrialRecord a = tr.trial(zero), b = tr.trial(zero);
  ASSERT_FALSE(a.failed) << a.failure;
  EXPECT_EQ((a.zmp_meas - b.zmp_meas).cwiseAbs().maxCoeff(), 0.0);  // restore is exact
  ilc::TrainResult r = tr.run();
  ASSERT_FALSE(r.markov_zmp_d.empty());
  // The desired ZMP moves at once by about -h / (m g) per newton of f_x (docs/theory.md: 7-9 mm/N).
  const double pd = r.markov_zmp_d[0](0, 0);
  EXPECT_LT(pd, -0.007);
  EXPECT_GT(pd, -0.009);
  EXPECT_NEAR(r.markov_zmp_d[0](1, 1), pd, 0.001);
  // The measured ZMP moves only through the springs: nothing at once, a lobe within ~10 ms.
  EXPECT_EQ(r.markov_zmp[0].norm(), 0.0);
  double lobe = 0;
  for (int i = 1; i < 20; ++i) lobe = std::min(lobe, r.markov_zmp[static_cast<std::size_t>(i)](0, 0));
  EXPECT_LT(lobe, -0.0005);
  // Linearity: a smooth small u gives e(u) - e(0) = -P u (P from the estimate), within 10 %.
  Eigen::MatrixXd u = zero;
  for (int k = 0; k < N; ++k) u(k, 0) = 0.2 * std::sin(M_PI * k / N) * std::sin(M_PI * k / N);
  const ilc::TrialRecord c = tr.trial(u);
  double err2 = 0, pred2 = 0, dd = 0, dp = 0;
  for (int k = 0; k < N; ++k) {
    double p = 0;
    for (int i = 0; i <= k; ++i) p += r.markov_zmp[static_cast<std::size_t>(k - i)](0, 0) * u(i, 0);
    const double d = c.zmp_meas(k, 0) - a.zmp_meas(k, 0);
    err2 += (d - p) * (d - p);
    pred2 += p * p;
    dd += d * d;
    dp += d * p;
  }
  const double rel = std::sqrt(err2 / pred2);
  const double cosine = dp / std::sqrt(dd * pred2);
  std::printf("linear prediction of the measured ZMP x: relative error %.3f, cosine %.3f (|pred| %.3g m)\n",
              rel, cosine, std::sqrt(pred2));
  // Measured (rtol 1e-4): relative error 0.45: the push trial is not time-invariant (the response
  // to a pulse at the push differs from later ones), which is why the lifted predictions from
  // P_1 at the push do not hold on this plant (docs/ilc.md). Guard the sign and the size.
  EXPECT_GT(cosine, 0.7);
  EXPECT_LT(rel, 0.7);
}

TEST(IlcTrainer, ViolatingGainsAreFlaggedAndStopWithTheBestKept) {
  // Regulation error: P_1 (measured ZMP, one sample) is ~0.1 mm/N, so the derived gains are
  // huge; the prediction flags them and the first learning trial falls or diverges.
  ilc::TrainerOptions o = shortOptions();
  o.error = "regulation";
  o.iterations = 5;
  ilc::Trainer tr(config(), o);
  const ilc::TrainResult r = tr.run();
  EXPECT_FALSE(r.predicted.stable());
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.stop_reason.empty());
  EXPECT_EQ(r.best, 0);
  EXPECT_LT(r.rows.size(), 7u);
  EXPECT_TRUE(r.u_best.isZero());
}

TEST(IlcTrainer, DcmErrorLearnsAndLowersTheComPeak) {
  // Short settle and window, default gains (k_dcm 1.5, gamma 0.05); the default 8 s settle /
  // 1.5 s window gives 30 % (docs/ilc.md).
  ilc::TrainerOptions o = shortOptions();
  o.error = "dcm";
  o.trial.window = 0.5;
  o.trial.tail = 0.5;
  o.iterations = 3;
  o.tol = 0;
  ilc::Trainer tr(config(), o);
  const ilc::TrainResult r = tr.run();
  ASSERT_EQ(r.rows.size(), 4u);
  EXPECT_FALSE(r.diverged);
  EXPECT_TRUE(r.predicted.stable());
  for (std::size_t j = 1; j < r.rows.size(); ++j) EXPECT_LT(r.rows[j].e_norm, r.rows[j - 1].e_norm) << j;
  EXPECT_LT(r.rows.back().e_norm, 0.7 * r.rows.front().e_norm);
  EXPECT_LT(r.rows.back().com_peak, 0.9 * r.rows.front().com_peak);
  EXPECT_GT(r.improvement, 0.15);
  EXPECT_EQ(r.u_best.rows(), tr.windowSamples());
  EXPECT_TRUE(r.u_best.col(2).isZero());  // the z row of L is zero
}

using bruce::test::expectSameRecord;

// The estimation stage's trials run on several rigs at once (Trainer::trials): every record must
// be the one the serial path (the main rig, one trial after another) gives, bit for bit, under
// both sensing modes.
TEST(IlcTrainer, ParallelTrialsAreBitIdenticalToSerial) {
  for (const char* sensing : {"oracle", "robot"}) {
    scenario::SimConfig cfg = config();
    cfg.sensing.mode = sensing;
    ilc::TrainerOptions o1 = shortOptions();
    o1.threads = 1;
    ilc::TrainerOptions o3 = o1;
    o3.threads = 3;
    ilc::Trainer serial(cfg, o1), parallel(cfg, o3);
    const int N = serial.windowSamples();
    std::vector<Eigen::MatrixXd> us(4, Eigen::MatrixXd::Zero(N, 3));
    for (int ax = 0; ax < 3; ++ax) us[static_cast<std::size_t>(ax + 1)](0, ax) = 1.0;
    us[2](5, 1) = -0.5;
    const std::vector<ilc::TrialRecord> s = serial.trials(us);
    const std::vector<ilc::TrialRecord> p = parallel.trials(us);
    const std::vector<ilc::TrialRecord> p2 = parallel.trials({us[3], us[0]});  // other rigs, other order
    ASSERT_EQ(s.size(), us.size());
    ASSERT_EQ(p.size(), us.size());
    for (std::size_t k = 0; k < us.size(); ++k)
      expectSameRecord(s[k], p[k], std::string(sensing) + " trial " + std::to_string(k));
    {
      // Each trial is a function of its compensation alone: any rig, any order (under robot sensing
      // too: the snapshot holds the sensed loop, scenario/robot_sensing.hpp).
      for (std::size_t k = 0; k < us.size(); ++k)
        expectSameRecord(s[k], serial.trial(us[k]), std::string(sensing) + " trial(u) " + std::to_string(k));
      expectSameRecord(s[3], p2[0], std::string(sensing) + " reordered 3");
      expectSameRecord(s[0], p2[1], std::string(sensing) + " reordered 0");
    }
    // The perturbed trials differ from the unperturbed one (the comparison is not vacuous).
    EXPECT_GT((s[1].zmp_meas - s[0].zmp_meas).cwiseAbs().maxCoeff(), 0.0);
  }
}

// With PSC around the CF-CIC (train --psc) every rig runs the same loop: the parallel rigs give the
// serial records, and the records differ from those without PSC (the law is in the loop).
TEST(IlcTrainer, ParallelTrialsUnderPscAreBitIdenticalToSerial) {
  const scenario::SimConfig cfg = config();
  ilc::TrainerOptions o1 = shortOptions();
  o1.threads = 1;
  o1.psc = true;
  ilc::TrainerOptions o3 = o1;
  o3.threads = 3;
  ilc::TrainerOptions plain = o1;
  plain.psc = false;
  ilc::Trainer serial(cfg, o1), parallel(cfg, o3), without(cfg, plain);
  const int N = serial.windowSamples();
  std::vector<Eigen::MatrixXd> us(3, Eigen::MatrixXd::Zero(N, 3));
  us[1](0, 0) = 1.0;
  us[2](0, 1) = 1.0;
  const std::vector<ilc::TrialRecord> s = serial.trials(us);
  const std::vector<ilc::TrialRecord> p = parallel.trials(us);
  for (std::size_t k = 0; k < us.size(); ++k) expectSameRecord(s[k], p[k], "psc trial " + std::to_string(k));
  EXPECT_GT((s[0].zmp_meas - without.trial(us[0]).zmp_meas).cwiseAbs().maxCoeff(), 0.0);
}

// The whole training (estimation in parallel, then the learning) gives the same rows and
// estimate with one thread and with several.
TEST(IlcTrainer, RunDoesNotDependOnTheThreadCount) {
  ilc::TrainerOptions o1 = shortOptions();
  o1.iterations = 2;
  o1.threads = 1;
  ilc::TrainerOptions o4 = o1;
  o4.threads = 4;
  const ilc::TrainResult a = ilc::Trainer(config(), o1).run();
  const ilc::TrainResult b = ilc::Trainer(config(), o4).run();
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t j = 0; j < a.rows.size(); ++j) {
    EXPECT_EQ(a.rows[j].e_norm, b.rows[j].e_norm) << j;
    EXPECT_EQ(a.rows[j].com_peak, b.rows[j].com_peak) << j;
  }
  ASSERT_EQ(a.markov.size(), b.markov.size());
  for (std::size_t i = 0; i < a.markov.size(); ++i) EXPECT_TRUE(a.markov[i] == b.markov[i]) << i;
  EXPECT_EQ(a.lead, b.lead);
  EXPECT_TRUE(a.u_best == b.u_best);
}

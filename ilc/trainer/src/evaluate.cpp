#include "bruce/ilc/evaluate.hpp"

#include "bruce/control/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

namespace bruce::ilc {

long triggerSample(const TrialRecord& tr, const TriggerRule& rule) {
  CompensationPlayer p(Eigen::MatrixXd::Zero(1, 3), rule, 0);
  for (std::size_t k = 0; k < tr.com_rate.size(); ++k) {
    p.step(tr.com_rate[k]);
    if (p.triggers() > 0) return tr.first_tick + static_cast<long>(k) - tr.push_tick;
  }
  return -1;
}

TrainerOptions replayOptions(const CompensationExport& c) {
  TrainerOptions o;
  o.iterations = 0;
  o.estimate = false;
  o.trial = c.trial;
  o.error = c.error_signal;
  o.k_dcm = c.k_dcm;
  o.lead = c.lead;
  return o;
}

namespace {

/// The triggered trial's player and its trigger noise: one per trial (its source's state).
struct TriggeredSource {
  CompensationPlayer player;
  bool fired = false;
  long fired_at = 0;
  std::mt19937_64 g;
  double sigma = 0;
  bool adapt = false;  // fed the CoM-rate vector (player.hpp, Adaptation)
  TriggeredSource(const CompensationExport& c, const TriggerNoise& noise)
      : player(c.player()), g(noise.seed), sigma(noise.sigma), adapt(c.adaptation.enabled) {}
  Eigen::Vector2d gauss2() {  // two independent N(0, 1) (Box-Muller)
    const double two_pi = 2.0 * std::acos(-1.0);
    const double u1 = (static_cast<double>(g() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(g() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    return Eigen::Vector2d(r * std::cos(two_pi * u2), r * std::sin(two_pi * u2));
  }
  Eigen::Vector3d operator()(long i, const Observation& o) {
    const long before = player.triggers();
    Eigen::Vector3d f;
    if (adapt) {
      Eigen::Vector2d v = o.com_vel_W.head<2>();
      if (sigma > 0) v += sigma * gauss2();
      f = player.step(v);
    } else {
      double q = CompensationPlayer::triggerQuantity(o);
      if (sigma > 0) q = (o.com_vel_W.head<2>() + sigma * gauss2()).norm();
      f = player.step(q);
    }
    if (player.triggers() > before && !fired) {
      fired = true;
      fired_at = i;
    }
    return f;
  }
};

}  // namespace

PushEvaluation evaluatePush(Trainer& trainer, const CompensationExport& c, double push_delay,
                            const TriggerNoise& noise) {
  return evaluatePushes(trainer, c, {PushRequest{push_delay, noise}}).front();
}

std::vector<PushEvaluation> evaluatePushes(Trainer& trainer, const CompensationExport& c,
                                           const std::vector<PushRequest>& pushes) {
  if (c.u.rows() != trainer.windowSamples())
    throw std::invalid_argument("evaluatePush: the series length differs from the trainer's window");
  const Eigen::MatrixXd& u = c.u;
  const long N = u.rows();
  // Three trials per push (baseline, time-indexed, triggered), all independent: one batch.
  std::vector<std::unique_ptr<TriggeredSource>> players;
  std::vector<TrialJob> jobs;
  for (const PushRequest& p : pushes) {
    jobs.push_back({[](long, const Observation&) { return Eigen::Vector3d::Zero(); }, p.push_delay});
    jobs.push_back({[&u, N](long i, const Observation&) -> Eigen::Vector3d {
                      if (i >= 0 && i < N) return u.row(i).transpose();
                      return Eigen::Vector3d::Zero();
                    },
                    p.push_delay});
    players.push_back(std::make_unique<TriggeredSource>(c, p.noise));
    TriggeredSource* ts = players.back().get();
    jobs.push_back({[ts](long i, const Observation& o) { return (*ts)(i, o); }, p.push_delay});
  }
  std::vector<TrialRecord> recs = trainer.trialsWith(jobs);
  std::vector<PushEvaluation> out(pushes.size());
  for (std::size_t k = 0; k < pushes.size(); ++k) {
    PushEvaluation& ev = out[k];
    ev.push_delay = pushes[k].push_delay;
    ev.baseline_trial = std::move(recs[3 * k]);
    ev.time_trial = std::move(recs[3 * k + 1]);
    ev.triggered_trial = std::move(recs[3 * k + 2]);
    const TriggeredSource& ts = *players[k];
    ev.fired = ts.fired;
    for (std::size_t i = 0; i < ev.baseline_trial.com_rate.size(); ++i)
      if (ev.baseline_trial.first_tick + static_cast<long>(i) < ev.baseline_trial.push_tick)
        ev.quiet_max = std::max(ev.quiet_max, ev.baseline_trial.com_rate[i]);
    ev.trigger_sample = ts.fired_at;
    ev.adaptation_known = ts.player.adaptationKnown();
    ev.adaptation_valid = ts.player.adaptationValid();
    ev.adaptation_scale = ts.player.adaptationScale();
    ev.adaptation_angle = ts.player.adaptationAngle();
    ev.triggers = ts.player.triggers();
    ev.baseline = Trainer::metrics(ev.baseline_trial, 0);
    ev.time_indexed = Trainer::metrics(ev.time_trial, 1);
    ev.triggered = Trainer::metrics(ev.triggered_trial, 2);
    ev.improvement_time =
        control::improvement(ev.baseline.com_peak, ev.time_indexed.com_peak, ev.baseline.e_ss);
    ev.improvement_triggered =
        control::improvement(ev.baseline.com_peak, ev.triggered.com_peak, ev.baseline.e_ss);
  }
  return out;
}

std::vector<double> randomPushDelays(int n, std::uint64_t seed, double lo, double hi) {
  if (n < 0 || !(hi >= lo)) throw std::invalid_argument("randomPushDelays: n >= 0, hi >= lo");
  std::mt19937_64 g(seed);
  std::vector<double> d;
  for (int i = 0; i < n; ++i) {
    const double x = static_cast<double>(g() >> 11) * 0x1.0p-53;  // [0, 1)
    d.push_back(lo + x * (hi - lo));
  }
  return d;
}

}  // namespace bruce::ilc

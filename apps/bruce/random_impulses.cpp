#include "random_impulses.hpp"

#include "bruce/ilc/evaluate.hpp"
#include "stages.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace bruce::app {

ImpulseCheckOutcome randomImpulses(const ImpulseCheckRequest& r, const ilc::CompensationExport& c) {
  const std::vector<double> delays = ilc::randomPushDelays(r.pushes, r.seed, r.push_min, r.push_max);
  const std::vector<double> impulses =
      ilc::randomPushDelays(r.pushes, r.seed + 1, r.impulse_min, r.impulse_max);
  const ilc::TrainerOptions opt = ilc::replayOptions(c);
  ImpulseCheckOutcome o;
  o.min_improvement_triggered = INFINITY;
  double sum = 0;
  // One trainer for every push: it settles, hands over to CF-CIC and snapshots once (as evaluate's);
  // the push is not part of the settled state (the trainer clears it before settling and sets it
  // on every trial), so each push's trials are those of a trainer built for that push alone.
  ilc::Trainer tt(r.cfg, opt);
  const Eigen::Vector3d dir = r.cfg.push.force_W.normalized();
  for (std::size_t i = 0; i < delays.size(); ++i) {
    tt.setPushForce(dir * (impulses[i] / r.cfg.push.duration));
    const ilc::PushEvaluation e = ilc::evaluatePush(tt, c, delays[i]);
    ImpulseCheckRow row;
    row.delay = delays[i];
    row.impulse = impulses[i];
    row.peak_baseline = e.baseline.com_peak;
    row.peak_triggered = e.triggered.com_peak;
    row.improvement_triggered = e.improvement_triggered;
    row.improvement_time = e.improvement_time;
    row.settling_baseline = e.baseline.settling;
    row.settling_triggered = e.triggered.settling;
    row.fell_baseline = e.baseline.fell;
    row.fell_time_indexed = e.time_indexed.fell;
    row.fell_triggered = e.triggered.fell;
    row.fired = e.fired;
    row.trigger_sample = e.trigger_sample;
    o.falls_baseline += row.fell_baseline ? 1 : 0;
    o.falls_compensated += row.fell_time_indexed || row.fell_triggered ? 1 : 0;
    sum += row.improvement_triggered;
    o.min_improvement_triggered = std::min(o.min_improvement_triggered, row.improvement_triggered);
    std::cout << fmt::format(
                     "pipeline: impulse push {}/{}: {:.3f} N s at snapshot + {:.4f} s: improvement "
                     "triggered {}{}\n",
                     i + 1, delays.size(), row.impulse, row.delay, percent(row.improvement_triggered),
                     row.fell_triggered || row.fell_time_indexed
                         ? " (compensated trial FELL)"
                         : (row.fell_baseline ? " (baseline fell)" : ""))
              << std::flush;
    o.rows.push_back(row);
  }
  o.mean_improvement_triggered = o.rows.empty() ? std::nan("") : sum / static_cast<double>(o.rows.size());
  return o;
}

nlohmann::json impulseCheckJson(const ImpulseCheckRequest& r, const ImpulseCheckOutcome& o) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ImpulseCheckRow& w : o.rows)
    rows.push_back(
        {{"push_delay_s", w.delay},
         {"impulse_Ns", w.impulse},
         {"com_peak_baseline_m", jsonNumber(w.peak_baseline)},
         {"com_peak_triggered_m", jsonNumber(w.peak_triggered)},
         {"improvement_time_indexed", jsonNumber(w.improvement_time)},
         {"improvement_triggered", jsonNumber(w.improvement_triggered)},
         {"settling_baseline_s", jsonNumber(w.settling_baseline)},
         {"settling_triggered_s", jsonNumber(w.settling_triggered)},
         {"fell_baseline", w.fell_baseline},
         {"fell_time_indexed", w.fell_time_indexed},
         {"fell_triggered", w.fell_triggered},
         {"trigger_sample", w.fired ? nlohmann::json(w.trigger_sample) : nlohmann::json(nullptr)}});
  return {{"count", r.pushes},
          {"seed", r.seed},
          {"rng",
           "push times: randomPushDelays(count, seed, push_min, push_max); impulses: randomPushDelays(count, "
           "seed + 1, impulse_min, impulse_max)"},
          {"impulse_range_Ns", {r.impulse_min, r.impulse_max}},
          {"push_delay_range_s", {r.push_min, r.push_max}},
          {"falls_baseline", o.falls_baseline},
          {"falls_compensated", o.falls_compensated},
          {"mean_improvement_triggered", jsonNumber(o.mean_improvement_triggered)},
          {"min_improvement_triggered", jsonNumber(o.min_improvement_triggered)},
          {"pushes", rows}};
}

}  // namespace bruce::app

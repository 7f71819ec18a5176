#include "bruce/ilc/push_grid.hpp"

#include "bruce/control/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bruce::ilc {

namespace {

constexpr double kPi = 3.14159265358979323846;

double peakAfter(const std::vector<double>& e, std::size_t from) {
  double m = 0;
  for (std::size_t k = from; k < e.size(); ++k) m = std::max(m, std::abs(e[k]));
  return m;
}

double ratio(double a, double b) { return b > 0 ? a / b : std::nan(""); }

}  // namespace

DirectionalScore directionalScore(const TrialRecord& tr, double direction_rad) {
  if (tr.obs.size() != tr.t.size() || tr.t.empty())
    throw std::invalid_argument("directionalScore: the trial has no kept observations (keep_states)");
  const Eigen::Vector2d d(std::cos(direction_rad), std::sin(direction_rad));
  const Eigen::Vector2d n(-d.y(), d.x());
  const long kp_l = tr.push_tick - tr.first_tick;
  const std::size_t kp =
      static_cast<std::size_t>(std::clamp<long>(kp_l, 0, static_cast<long>(tr.t.size()) - 1));
  const Eigen::Vector2d c0 = tr.obs[kp].com_W.head<2>();
  Eigen::Vector2d z0 = c0;
  for (std::size_t k = kp + 1; k-- > 0;)  // the last valid ZMP at or before the push tick
    if (tr.obs[k].zmp_valid) {
      z0 = tr.obs[k].zmp_W;
      break;
    }
  const std::size_t n_t = tr.t.size();
  std::vector<double> ca(n_t, 0.0), cx(n_t, 0.0), za(n_t, 0.0), zx(n_t, 0.0), cz(n_t, 0.0);
  Eigen::Vector2d z = z0;
  for (std::size_t k = 0; k < n_t; ++k) {
    cz[k] = tr.obs[k].com_W.z();
    if (k < kp) continue;
    const Eigen::Vector2d c = tr.obs[k].com_W.head<2>() - c0;
    if (tr.obs[k].zmp_valid) z = tr.obs[k].zmp_W;
    const Eigen::Vector2d zr = z - z0;
    ca[k] = c.dot(d);
    cx[k] = c.dot(n);
    za[k] = zr.dot(d);
    zx[k] = zr.dot(n);
  }
  const control::PushRecovery m = control::pushRecovery(tr.t, ca, za, cz, tr.t_push, 1.0);
  DirectionalScore s;
  s.com_along_peak = m.peak.value;
  s.com_along_ess = m.e_ss;
  s.com_along_settling = m.settling_time;
  s.com_across_peak = peakAfter(cx, kp);
  s.zmp_along_peak = peakAfter(za, kp);
  s.zmp_across_peak = peakAfter(zx, kp);
  s.fell = m.fell || tr.failed;
  return s;
}

std::vector<GridCase> evaluatePushGrid(Trainer& trainer, const CompensationExport& c,
                                       const std::vector<double>& impulses,
                                       const std::vector<double>& directions_deg,
                                       const std::function<void(std::size_t, std::size_t)>& progress) {
  if (c.u.rows() != trainer.windowSamples())
    throw std::invalid_argument("evaluatePushGrid: the series length differs from the trainer's window");
  const Eigen::Vector3d f0 = trainer.pushForce();
  const double dur = trainer.pushDuration();
  std::vector<GridCase> out;
  const std::size_t total = impulses.size() * directions_deg.size();
  for (const double J : impulses)
    for (const double deg : directions_deg) {
      if (progress) progress(out.size(), total);
      GridCase g;
      g.impulse = J;
      g.direction_deg = deg;
      const double rad = deg * kPi / 180.0;
      trainer.setPushForce(Eigen::Vector3d(J / dur * std::cos(rad), J / dur * std::sin(rad), 0.0));
      const TrialRecord base = trainer.trialWith(
          [](long, const Observation&) { return Eigen::Vector3d::Zero(); }, trainer.prePush());
      CompensationPlayer player = c.player();
      const bool adapt = c.adaptation.enabled;
      long fired_at = -1;
      double u_peak = 0;
      const TrialRecord played = trainer.trialWith(
          [&](long i, const Observation& o) -> Eigen::Vector3d {
            const long before = player.triggers();
            const Eigen::Vector3d f = adapt ? player.step(Eigen::Vector2d(o.com_vel_W.head<2>()))
                                            : player.step(CompensationPlayer::triggerQuantity(o));
            if (player.triggers() > before && fired_at < 0 && before == 0) fired_at = i;
            u_peak = std::max(u_peak, f.head<2>().norm());
            return f;
          },
          trainer.prePush());
      g.none = directionalScore(base, rad);
      g.played = directionalScore(played, rad);
      g.improvement_along =
          control::improvement(g.none.com_along_peak, g.played.com_along_peak, g.none.com_along_ess);
      g.com_across_ratio = ratio(g.played.com_across_peak, g.none.com_across_peak);
      g.zmp_along_ratio = ratio(g.played.zmp_along_peak, g.none.zmp_along_peak);
      g.zmp_across_ratio = ratio(g.played.zmp_across_peak, g.none.zmp_across_peak);
      g.fired = player.triggers() > 0;
      g.trigger_sample = fired_at;
      g.adaptation_valid = adapt ? player.adaptationValid() : g.fired;
      g.adaptation_scale = adapt ? player.adaptationScale() : (g.fired ? 1.0 : 0.0);
      g.adaptation_angle_deg = adapt ? player.adaptationAngle() * 180.0 / kPi : 0.0;
      g.u_peak_played = u_peak;
      out.push_back(g);
    }
  trainer.setPushForce(f0);
  if (progress) progress(out.size(), total);
  return out;
}

Eigen::MatrixXd alongReference(const Eigen::MatrixXd& u, double ref_x, double ref_y) {
  const double n = std::sqrt(ref_x * ref_x + ref_y * ref_y);
  if (!(n > 0) || u.cols() != 3)
    throw std::invalid_argument("alongReference: N x 3 series, non-zero direction");
  const double ex = ref_x / n, ey = ref_y / n;
  Eigen::MatrixXd out = u;
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    const double a = u(k, 0) * ex + u(k, 1) * ey;
    out(k, 0) = a * ex;
    out(k, 1) = a * ey;
  }
  return out;
}

Adaptation measureAdaptation(const TrialRecord& trial0, const CompensationExport& c, Adaptation params) {
  if (trial0.com_rate_xy.size() != trial0.com_rate.size())
    throw std::runtime_error("measureAdaptation: the trial has no CoM-rate vectors");
  CompensationPlayer p(Eigen::MatrixXd::Zero(1, 3), c.trigger, 0);
  long T = -1;
  for (std::size_t k = 0; k < trial0.com_rate.size() && T < 0; ++k) {
    p.step(trial0.com_rate[k]);
    if (p.triggers() > 0) T = static_cast<long>(k);
  }
  if (T < 0)
    throw std::runtime_error("measureAdaptation: the trigger never fires in the training push's trial");
  const long after = T + params.estimate_samples;
  const long before = std::max(0L, T - params.baseline_samples);
  if (after >= static_cast<long>(trial0.com_rate_xy.size()))
    throw std::runtime_error("measureAdaptation: the trial ends before the estimate sample");
  const Eigen::Vector2d r = trial0.com_rate_xy[static_cast<std::size_t>(after)] -
                            trial0.com_rate_xy[static_cast<std::size_t>(before)];
  params.enabled = true;
  params.ref_x = r.x();
  params.ref_y = r.y();
  return params;
}

}  // namespace bruce::ilc

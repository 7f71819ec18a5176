#include "bruce/ilc/player.hpp"

#include <cmath>
#include <stdexcept>

namespace bruce::ilc {

CompensationPlayer::CompensationPlayer(const Eigen::MatrixXd& series, const TriggerRule& rule,
                                       int start_offset)
    : rule_(rule), offset_(start_offset) {
  if (series.rows() < 1 || series.cols() != 3)
    throw std::invalid_argument("CompensationPlayer: the series must be N x 3 with N >= 1");
  if (!series.allFinite()) throw std::invalid_argument("CompensationPlayer: the series is not finite");
  if (!(rule.threshold >= 0) || rule.debounce < 1 || rule.holdoff < 0 || rule.rearm_quiet < 1)
    throw std::invalid_argument(
        "CompensationPlayer: threshold >= 0, debounce >= 1, holdoff >= 0, rearm_quiet >= 1");
  u_ = series;
}

CompensationPlayer::CompensationPlayer(const Eigen::MatrixXd& series, const TriggerRule& rule,
                                       int start_offset, const Adaptation& a)
    : CompensationPlayer(series, rule, start_offset) {
  if (a.enabled) {
    if (a.baseline_samples < 1 || a.baseline_samples > Adaptation::kMaxBaseline || a.estimate_samples < 0)
      throw std::invalid_argument(
          "CompensationPlayer: adaptation needs 1 <= baseline_samples <= 60 and "
          "estimate_samples >= 0");
    if (!std::isfinite(a.ref_x) || !std::isfinite(a.ref_y) || a.ref_x * a.ref_x + a.ref_y * a.ref_y <= 0)
      throw std::invalid_argument(
          "CompensationPlayer: the adaptation's reference rate change must be finite "
          "and non-zero");
    if (!std::isfinite(a.scale_min) || !std::isfinite(a.scale_max) || !(a.scale_min <= a.scale_max) ||
        !(a.max_angle >= 0))
      throw std::invalid_argument(
          "CompensationPlayer: adaptation needs finite scale_min <= scale_max and "
          "max_angle >= 0");
  }
  adapt_ = a;
}

const Eigen::Vector3d& CompensationPlayer::step(const Eigen::Vector2d& v) noexcept {
  const long k = tick_;
  hist_x_[k % kHistory] = v.x();
  hist_y_[k % kHistory] = v.y();
  const long before = triggers_;
  step(v.norm());
  if (!adapt_.enabled) return out_;
  if (triggers_ != before) {  // this tick is a trigger tick: the pre-push rate, a new estimate
    const long b = k >= adapt_.baseline_samples ? k - adapt_.baseline_samples : 0;
    base_x_ = hist_x_[b % kHistory];
    base_y_ = hist_y_[b % kHistory];
    gain_known_ = gain_valid_ = false;
    gain_scale_ = gain_angle_ = g_c_ = g_s_ = 0;
  }
  if (triggers_ > 0 && !gain_known_ && k - last_trigger_ == adapt_.estimate_samples) {
    // G = s R(theta) = [r.d, -(r x d); r x d, r.d] / |r|^2: no trigonometry needed for it.
    const double dx = v.x() - base_x_, dy = v.y() - base_y_;
    const double rx = adapt_.ref_x, ry = adapt_.ref_y;
    const double rr = rx * rx + ry * ry;
    const double c = (rx * dx + ry * dy) / rr, sn = (rx * dy - ry * dx) / rr;
    gain_known_ = true;
    if (adapt_.mode == Adaptation::Mode::Rotate) {
      gain_scale_ = std::sqrt(c * c + sn * sn);
      gain_angle_ = std::atan2(sn, c);
      gain_valid_ = gain_scale_ >= adapt_.scale_min && gain_scale_ <= adapt_.scale_max &&
                    std::abs(gain_angle_) <= adapt_.max_angle;
      g_c_ = c;
      g_s_ = sn;
    } else {
      gain_scale_ = c;
      gain_angle_ = 0;
      gain_valid_ = c >= adapt_.scale_min && c <= adapt_.scale_max;
      g_c_ = c;
      g_s_ = 0;
    }
    // The estimate may be NaN (a NaN rate): then nothing is valid and nothing plays.
    if (!gain_valid_) g_c_ = g_s_ = 0;
  }
  if (!(gain_known_ && gain_valid_)) {
    out_.setZero();
    return out_;
  }
  const double ux = out_.x(), uy = out_.y(), uz = out_.z();
  out_.x() = g_c_ * ux - g_s_ * uy;
  out_.y() = g_s_ * ux + g_c_ * uy;
  out_.z() = gain_scale_ * uz;
  return out_;
}

void CompensationPlayer::fire() noexcept { fire_pending_ = true; }

void CompensationPlayer::reset() noexcept {
  state_ = State::Disarmed;
  fire_pending_ = false;
  count_ = 0;
  since_ = 0;
  out_.setZero();
  gain_known_ = gain_valid_ = false;
}

const Eigen::Vector3d& CompensationPlayer::step(double quantity) noexcept {
  const bool above = quantity > rule_.threshold;   // NaN is neither above ...
  const bool quiet = quantity <= rule_.threshold;  // ... nor quiet
  if (state_ == State::Holdoff) {
    if (count_ >= rule_.holdoff) {
      state_ = State::Disarmed;  // and this sample already counts for re-arming
      count_ = 0;
    } else {
      ++count_;
    }
  }
  bool start = false;
  if (fire_pending_) {
    fire_pending_ = false;
    start = true;
  } else if (state_ == State::Disarmed) {
    count_ = quiet ? count_ + 1 : 0;
    if (count_ >= rule_.rearm_quiet) {
      state_ = State::Armed;
      count_ = 0;
    }
  } else if (state_ == State::Armed) {
    count_ = above ? count_ + 1 : 0;
    start = count_ >= rule_.debounce;
  }
  if (start) {
    state_ = State::Playing;
    since_ = 0;
    count_ = 0;
    ++triggers_;
    last_trigger_ = tick_;
  }
  out_.setZero();
  if (state_ == State::Playing) {
    const long i = since_ - offset_;
    if (i >= 0 && i < u_.rows()) out_ = u_.row(i).transpose();
    ++since_;
    if (since_ - offset_ >= u_.rows()) {  // that was the last sample of the window
      state_ = State::Holdoff;
      count_ = 0;
    }
  }
  ++tick_;
  return out_;
}

}  // namespace bruce::ilc

#include "bruce/ilc/player.hpp"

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

void CompensationPlayer::fire() noexcept { fire_pending_ = true; }

void CompensationPlayer::reset() noexcept {
  state_ = State::Disarmed;
  fire_pending_ = false;
  count_ = 0;
  since_ = 0;
  out_.setZero();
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

#pragma once
// CF-IL-CIC for `bruce push --compensation DIR`: CF-CIC with an exported compensation f_GD^c played
// by the trigger-activated player (ilc/player.hpp), as the pipeline's export is meant to run on the
// robot: per tick the player sees the CoM velocity, its output goes into the CIC's desired gross
// force, then the CIC computes. compute() neither allocates nor throws (the player's step() and the
// CIC's compute() do not).
#include "bruce/common/controller.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/player.hpp"

#include <memory>

namespace bruce::app {

class CompensatedCic final : public Controller {
 public:
  /// `cic` must be a control::CicController (scenario::makeController("cic", cfg)).
  CompensatedCic(std::unique_ptr<Controller> cic, const ilc::CompensationExport& c)
      : owned_(std::move(cic)),
        cic_(dynamic_cast<control::CicController&>(*owned_)),
        player_(c.u, c.trigger, c.startOffset()) {}
  void reset(const Observation& first) override {
    cic_.reset(first);
    player_.reset();
  }
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    cic_.setCompensation(player_.step(ilc::CompensationPlayer::triggerQuantity(obs)));
    cic_.compute(obs, tau);
  }
  const char* name() const noexcept override { return "cic+compensation"; }
  bool needsDynamics() const noexcept override { return cic_.needsDynamics(); }
  std::vector<double> saveState() const override { return cic_.saveState(); }
  void restoreState(const std::vector<double>& s) override { cic_.restoreState(s); }
  const control::CicController& cic() const noexcept { return cic_; }
  /// Windows the player started.
  long triggers() const noexcept { return player_.triggers(); }

 private:
  std::unique_ptr<Controller> owned_;
  control::CicController& cic_;
  ilc::CompensationPlayer player_;
};

}  // namespace bruce::app

#include "train_errors.hpp"

#include "bruce/common/error.hpp"
#include "bruce/model/simulation.hpp"

#include <stdexcept>
#include <utility>

namespace bruce::app {

std::string trainOptionMessage(const std::string& what, std::string& option) {
  struct Known {
    const char* fragment;
    const char* option;
    const char* message;
  };
  static const Known known[] = {
      {"P_1 (x, y) is singular", "--lead",
       "the estimated first Markov block P_1 (x, y) at this lead is singular (the ZMP has not yet answered "
       "the perturbation): use --lead -1 (chosen from the response) or a larger lead, or give --law "
       "gradient"},
      {"L is zero", "--gamma",
       "the learning gain L = gamma P_1^-1 is zero for every input: raise --gamma or check --d-fraction"},
      {"QFilter: order", "--q-order", "must be 0 (no Q-filter) or 1..8"},
      {"QFilter: cutoff", "--q-cutoff", "must be positive and below the Nyquist frequency of control_dt"},
      {"perturb_at outside", "--perturb-at", "must be a sample inside the learning window (--window)"},
      {"lead beyond kMaxLead", "--lead", "is beyond the longest lead the trainer records"},
      {"window, pre_push, iterations", "--window",
       "--window, --pre and --iterations must be positive and --tail at least 0.1 s"},
      {"a perturbation trial failed", "--delta",
       "the perturbation trial for the P_1 estimate failed (the robot fell or the integration stopped): "
       "use a smaller --delta"},
      {"selectGainScale", "--gain-margin", "must be in [0, 1) for --auto-gain"},
  };
  for (const Known& k : known)
    if (what.find(k.fragment) != std::string::npos) {
      option = k.option;
      return std::string(k.message) + " (" + what + ")";
    }
  return {};
}

int withTrainOptionNames(const std::function<int()>& run) {
  try {
    return run();
  } catch (const InputError&) {
    throw;
  } catch (const model::SimulationError&) {
    throw;
  } catch (const std::exception& e) {
    std::string option;
    const std::string message = trainOptionMessage(e.what(), option);
    if (message.empty()) throw;
    throw InputError("", option, message);
  }
}

}  // namespace bruce::app

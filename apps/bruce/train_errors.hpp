#pragma once
// train's own checks run inside the trainer (ilc/trainer, ilc/): their exceptions name the
// trainer's fields ("QFilter: order must be 1..8", "iterationMatrix: L is zero"), not the options.
// withTrainOptionNames() runs train and turns each of them into an InputError naming the option
// that leads to it (exit 2, nothing written); integration failures and InputErrors pass unchanged.
#include <functional>
#include <string>

namespace bruce::app {

/// The InputError message for one trainer exception text, or "" when it is none of the known ones.
/// Returns the option in `option`.
std::string trainOptionMessage(const std::string& what, std::string& option);

int withTrainOptionNames(const std::function<int()>& run);

}  // namespace bruce::app

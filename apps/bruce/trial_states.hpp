#pragma once
// The replay files (states_file.hpp) of train's and evaluate's trials, from the observations the
// trainer keeps (TrainerOptions::keep_states). docs/view.md lists them:
//   train:    iteration_<j>_states.csv for iteration 0, the best and the last iteration;
//   evaluate: baseline_states.csv, time_indexed_states.csv, triggered_states.csv (the plant
//             under test, the paper's push); the same three with the prefix model_ (on the
//             training model) and random_<k>_ (the k-th --random-push push, from 1).
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/trainer.hpp"
#include "bruce/scenario/config.hpp"
#include "states_file.hpp"

#include <string>

namespace bruce::app {

/// `cfg` is the configuration the trainer ran (its plant is the one simulated).
void writeTrainStates(const std::string& out, const scenario::SimConfig& cfg, const ilc::TrainResult& r);
/// `prefix` goes before each file name ("" for the plant under test's paper push).
void writeEvaluateStates(const std::string& out, const scenario::SimConfig& cfg, const ilc::PushEvaluation& e,
                         const std::string& prefix = "");

}  // namespace bruce::app

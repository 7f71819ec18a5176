#pragma once
// The CF-IL-CIC trainer: iterative learning of the CIC's force-rows compensation f_GD^c over
// repeated identical push trials on the simulated BRUCE (docs/theory.md sections 5-6).
//
// Flow (the same settle -> snapshot -> restore -> push -> record as `bruce push`):
//   1. settle under the joint PD (settle s, settling damping), switch to CF-CIC, let it run
//      warmup s, snapshot (plant + CIC state);
//   2. trial j: restore the snapshot, push at snapshot + pre_push, play u_j back through
//      CicController::setCompensation() tick by tick (time-indexed, preallocated), record the
//      2-D ZMP error e_j(k) over the learning window [push, push + window) and the CoM for the
//      push-recovery metrics until push + window + tail;
//   3. u_{j+1} = Q [u_j + L e_j,l] (pd_law.hpp), e_l(k) = e(k + lead).
// Error signals:
//   "reference": e = zmp_d,0 - zmp_j, the measured ZMP of trial j against the desired
//     ZMP (of f_cd) that the CIC asked for in the unperturbed trial 0: a fixed reference, the
//     ZMP the rigid-contact design expects; the learning makes the series-elastic robot realise
//     it. u reaches the measured ZMP through the springs: lead = the first sample where the
//     measured-ZMP response reaches half its peak (auto), at most kMaxLead.
//   "tracking": e = zmp_d,j - zmp_j (same tick; u enters zmp_d at once: lead 0). Not a fixed
//     reference: u moves its own target. Measured: diverges (docs/ilc.md).
//   "dcm" (default): e = p_d + (1 + k_dcm) (p_j - p_d) - zmp_j (x, y), p = c + b c_dot the DCM of trial j
//     (k_dcm = 1.5):
//     the ZMP that would bring the DCM back at rate k_dcm / b (LIPM), minus the measured ZMP.
//     State-dependent (like tracking), lead auto as for reference.
//   "regulation": e = zmp_push - zmp (lead 1). Drives the ZMP back under the push point, which
//     opposes recovery; P_1 is tiny (the springs) so the derived gains are huge: flagged, falls.
// P_1 (and the following Markov blocks) are estimated by perturbation trials: u = delta at one
// sample, one trial per force axis, differenced against the unperturbed trial.
// Stops on convergence (relative change of |e|_2 under tol), divergence (|e|_2 beyond
// divergence x |e_0|_2, a fall or an integration failure: the best iteration is kept) or the
// iteration count.
#include "bruce/ilc/pd_law.hpp"
#include "bruce/ilc/qfilter.hpp"
#include "bruce/ilc/trial_spec.hpp"
#include "bruce/scenario/config.hpp"

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace bruce::ilc {

constexpr int kMaxLead = 100;

struct TrainerOptions {
  std::string error = "dcm";  ///< reference | tracking | regulation | dcm
  double k_dcm = 1.5;         ///< error "dcm": DCM convergence gain
  /// error "dcm" under robot sensing: move p_d by the estimate's CoM bias at the push tick (the
  /// truth's CoM minus the estimate's), where the truth's DCM rests (trainer.cpp).
  bool dcm_estimate_bias = true;
  int lead = -1;        ///< relative degree used by the law; -1: auto (see above)
  int iterations = 20;  ///< learning trials after the first (u = 0) one
  TrialSpec trial;      ///< settle, warmup, pre_push, window, tail
  /// Gains: if P and D are empty they are derived from the estimated P_1 (x, y inputs):
  /// L_0 = gamma pinv(P_1,xy), P_l = (1 - d_fraction) L_0, D_l = d_fraction L_0 (z row zero),
  /// so that rho(I - L_0 P_1) = 1 - gamma on the estimate.
  Eigen::MatrixXd P, D;  ///< 3 x 2 each when given
  /// "pd": the PD-type law (18). "gradient": u_xy += (gamma / sigma_max(P)^2) P^T e_l with P the
  /// estimated lifted plant (Markov blocks truncated at markov_length): non-causal in time,
  /// monotonic on the estimate for 0 < gamma < 2 whatever the sign structure of the response.
  std::string law = "pd";
  double gamma = 0.05;
  /// Automatic gain selection (law "pd" with derived gains): gamma = the largest in [1e-3, 1] whose
  /// predicted Q (I - L P) keeps gain_margin under the monotonic bound (sigma_max, hence also rho),
  /// on a horizon of min(markov_length, selection_horizon) samples (selectGainScale in pd_law.hpp;
  /// 13 lifted analyses); replaces `gamma`. Refused when no gamma qualifies.
  bool auto_gain = false;
  double gain_margin = 0.1;
  int selection_horizon = 300;
  double d_fraction = 0.3;
  int q_order = 2;           ///< 0: no Q-filter
  double q_cutoff = 10.0;    ///< [Hz]
  double tol = 1e-3;         ///< convergence: | |e_j| - |e_j-1| | / |e_j-1| < tol
  double divergence = 3.0;   ///< stop if |e_j| > divergence |e_0|
  double delta = 1.0;        ///< [N] perturbation for the Markov estimate
  int markov_length = 300;   ///< Markov blocks estimated (and lifted-analysis horizon)
  int perturb_at = 0;        ///< window sample of the perturbation (0: at the push)
  bool estimate = true;      ///< run the perturbation trials (needed for derived gains)
  bool keep_states = false;  ///< keep every tick's observation in TrialRecord::obs (replay files)
  /// Threads for the independent trials of the estimation stage (the unperturbed trial and the
  /// perturbation trials, Trainer::trials()); 0: the hardware's. The result does not depend on it.
  int threads = 0;
  /// Learn with the power-shaping law around the CF-CIC (bruce train --psc): the trials run PSC
  /// (controller.psc of the configuration, scenario::makePscAround) with the compensation in its
  /// CF-CIC, so the export is what the verified loop plays (bruce verify --compensation).
  bool psc = false;
};

/// One trial's record.
struct TrialRecord {
  std::vector<double> t, com_e, zmp_e_x, com_z;  ///< whole trial (snapshot to end)
  Eigen::MatrixXd e;         ///< e_l(k) = e(k + lead) over the window [m], rows = samples, cols x, y
  Eigen::MatrixXd e_raw;     ///< e(k) over the window + kMaxLead samples [m]
  Eigen::MatrixXd zmp_meas;  ///< measured ZMP over the window [m]
  Eigen::MatrixXd zmp_des;   ///< CIC desired ZMP over the window [m]
  /// |c_dot_xy| of each tick's observation as the controller saw it (the player's trigger
  /// quantity): the truth's, or under robot sensing the estimate's.
  std::vector<double> com_rate;
  /// The same observation's (c_dot_x, c_dot_y) [m/s]: what a direction-adapting player is fed.
  std::vector<Eigen::Vector2d> com_rate_xy;
  double t_push = 0;    ///< push start [s] (simulation time)
  long push_tick = 0;   ///< first tick at or after the push start (window sample 0)
  long first_tick = 0;  ///< tick of t[0]
  bool failed = false;
  std::string failure;
  double wall = 0;
  /// With TrainerOptions::keep_states: the observation of every tick (snapshot to end, as t) and
  /// the push force acting then [N] (apps/bruce/states_file.hpp writes them for `bruce view`).
  std::vector<Observation> obs;
  std::vector<Eigen::Vector3d> push_force;
};

/// Per-tick compensation: called once per control tick, before that tick's compute(), with the
/// tick index relative to the push tick (window sample i) and the observation compute() will
/// see; returns f_GD^c [N] for that tick.
using CompensationSource = std::function<Eigen::Vector3d(long i, const Observation& obs)>;

/// One trial of Trainer::trialsWith(): its compensation source (called by this trial only, so it
/// may keep state, e.g. a player) and the push start after the snapshot [s].
struct TrialJob {
  CompensationSource source;
  double push_delay = 0;
};

struct IterationRow {
  int j = 0;
  double e_norm = 0, e_rms = 0, e_peak = 0;                  ///< of e_l over the window [m]
  double ratio = 0;                                          ///< |e_j| / |e_j-1| (0 for j = 0)
  double com_peak = 0, e_ss = 0, settling = 0, zmp_rms = 0;  ///< push-recovery metrics [m, s]
  double u_peak = 0;                                         ///< max |u_j| [N]
  bool fell = false;
  double wall = 0;
};

struct TrainResult {
  std::vector<IterationRow> rows;
  int best = 0;  ///< iteration with the smallest |e|_2
  bool converged = false, diverged = false;
  std::string stop_reason;
  PdLaw law;
  std::string law_type = "pd";
  double gradient_step = 0;  ///< gamma / sigma_max(P)^2 [N/m / (m/N)] (law "gradient")
  QFilter q;
  int lead = 0;
  double dt = 1e-3;
  double t_push_rel = 0;                      ///< push time relative to the snapshot [s]
  std::vector<Eigen::MatrixXd> markov;        ///< P = -de/du (e = y_d - P u - d), from P_1 (lead)
  std::vector<Eigen::MatrixXd> markov_zmp;    ///< measured ZMP, from the perturbed sample
  std::vector<Eigen::MatrixXd> markov_zmp_d;  ///< desired ZMP, from the perturbed sample
  Analysis predicted;                         ///< rho, sigma_max of Q (I - L P) from the estimate
  double gamma = 0;                           ///< the gamma used (given, or selected)
  GainSelection selection;                    ///< filled when auto_gain
  Eigen::MatrixXd u_best;                     ///< the compensation applied in the best trial [N] (N x 3)
  TrialRecord first, last, best_trial;
  double wall_estimation = 0, wall_learning = 0, wall_analysis = 0;
  double improvement = 0;      ///< (peak_1 - peak_best) / (peak_1 - e_ss_1), best by |e|_2
  int best_com = 0;            ///< iteration with the smallest CoM peak (not fallen)
  double improvement_com = 0;  ///< the same with peak_best of best_com
};

class Trainer {
 public:
  Trainer(const scenario::SimConfig& cfg, const TrainerOptions& opt);
  ~Trainer();
  /// Progress callback (one call per iteration row, and for the estimation stage).
  void setProgress(std::function<void(const std::string&)> cb) { progress_ = std::move(cb); }
  /// Called after every learning trial with (trials done, trials planned: iterations + 1); a run
  /// that stops early (its stop rule) ends below the total.
  void setTrialProgress(std::function<void(int, int)> cb) { trial_progress_ = std::move(cb); }
  TrainResult run();
  /// One trial with the given compensation (N x 3, window samples); public for tests.
  TrialRecord trial(const Eigen::MatrixXd& u);
  /// One trial with the push at snapshot + push_delay [s] (any time, not only a tick: the
  /// integrator stops at the push edges) and the compensation from `source`; the window starts
  /// at the first tick at or after the push. trial(u) is trialWith(time-indexed u, pre_push).
  TrialRecord trialWith(const CompensationSource& source, double push_delay);
  /// Independent trials, one per compensation (each N x 3), on up to TrainerOptions::threads rigs
  /// (each its own plant built from the same config and restored from the same snapshot): the
  /// records in the order of `us`, each bit-identical to trial(us[k]) whatever the thread count.
  std::vector<TrialRecord> trials(const std::vector<Eigen::MatrixXd>& us);
  /// Independent trials with their own sources and push times, on the rigs of trials(): the
  /// records in the order of `jobs`, each bit-identical to trialWith(source, push_delay) whatever
  /// the thread count (`bruce evaluate` runs its baseline, time-indexed and triggered trials so).
  std::vector<TrialRecord> trialsWith(const std::vector<TrialJob>& jobs);
  /// Push-recovery row of a trial (the metrics of bruce train's iterations).
  static IterationRow metrics(const TrialRecord& tr, int j = 0);
  double prePush() const { return opt_.trial.pre_push; }
  /// The push of the following trials: its force [N] (world frame, rectangular amplitude; the
  /// duration and point stay the config's). The constructor sets the config's push.
  void setPushForce(const Eigen::Vector3d& force_W);
  Eigen::Vector3d pushForce() const;
  double pushDuration() const;
  double controlDt() const { return cfg_.control_dt; }
  int windowSamples() const { return N_; }
  int lead() const { return lead_; }

 private:
  struct Impl;
  struct Rig;  ///< the plant, simulation and controllers one trial runs on
  std::unique_ptr<Impl> impl_;
  scenario::SimConfig cfg_;
  TrainerOptions opt_;
  int N_ = 0;
  int lead_ = 0;
  std::function<void(const std::string&)> progress_;
  std::function<void(int, int)> trial_progress_;
  void prepare();
  TrialRecord runTrial(const CompensationSource& source, double push_start, long push_tick);
  /// Push start [s] and push tick of a push at snapshot + push_delay.
  std::pair<double, long> pushAt(double push_delay) const;
  /// run(rig, k) for k in [0, count) on up to TrainerOptions::threads rigs (trials(), trialsWith()).
  void onRigs(std::size_t count, const std::function<void(const Rig&, std::size_t)>& run);
  TrialRecord runTrialOn(const Rig& rig, const CompensationSource& source, double push_start, long push_tick);
  // run()'s stages, in order:
  /// The Markov blocks from the perturbation trials (one per axis, at window sample k0; pert
  /// from trials()) against the unperturbed one (M blocks), and the auto lead.
  void estimate(TrainResult& res, const TrialRecord& base, const std::vector<TrialRecord>& pert, int k0,
                int M);
  /// The law's gains: given, or derived from P_1 (gamma given or selected).
  void chooseGains(TrainResult& res, int M);
  /// The predicted convergence on the estimate; returns the lifted x, y plant (gradient law).
  Eigen::MatrixXd predict(TrainResult& res, int M);
  /// The PD law's prediction, computed beside the learning: waits for it, fills res.predicted.
  void reportPrediction(TrainResult& res, int M);
  /// The learning trials from the unperturbed one: rows, best, stop reason.
  void learn(TrainResult& res, const TrialRecord& base, const Eigen::MatrixXd& Pg);
  void say(const std::string& s) const;
};

}  // namespace bruce::ilc

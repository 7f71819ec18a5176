#include "bruce/ilc/trainer.hpp"

#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/metrics.hpp"
#include "bruce/ilc/lifted.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"

#include <fmt/core.h>
#include <Eigen/LU>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <initializer_list>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

namespace bruce::ilc {

namespace {
double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}
/// The trials' CF-CIC: the paper's gains, the integral held while the compensation plays if the
/// trial spec says so.
control::CicOptions cicOptions(const TrialSpec& t) {
  control::CicOptions o;
  o.hold_integral_while_compensated = t.hold_integral;
  return o;
}
}  // namespace

struct Trainer::Impl {
  std::unique_ptr<model::Plant> plant;
  std::unique_ptr<model::Simulation> sim;
  control::CicController cic;
  std::unique_ptr<control::PscController> psc;         // TrainerOptions::psc: the law around cic
  std::unique_ptr<scenario::SensedController> sensed;  // cic itself, or the robot-sensing loop around it
  model::Snapshot snap;
  model::PushParams push;
  long tick_push = 0;
  double t_end = 0;
  Eigen::MatrixXd ref;  // reference ZMP (error "reference"), N + kMaxLead rows
  /// Further rigs for trials run in parallel (trials()): each its own plant built from the same
  /// config, simulation and controller, restored from `snap` like the main one.
  struct Worker {
    std::unique_ptr<model::Plant> plant;
    std::unique_ptr<model::Simulation> sim;
    control::CicController cic;
    std::unique_ptr<control::PscController> psc;  // as the main rig's: TrainerOptions::psc
    std::unique_ptr<scenario::SensedController> sensed;
  };
  std::vector<std::unique_ptr<Worker>> workers;
  /// The PD law's predicted convergence (the lifted analysis, ~2 s at 300 samples), computed
  /// beside the learning trials, which do not need it; with its wall time [s].
  std::future<std::pair<Analysis, double>> analysis;
};

struct Trainer::Rig {
  model::Plant& plant;
  model::Simulation& sim;
  control::CicController& cic;
  scenario::SensedController& sensed;
};

Trainer::Trainer(const scenario::SimConfig& cfg, const TrainerOptions& opt)
    : impl_(std::make_unique<Impl>()), cfg_(cfg), opt_(opt) {
  if (opt_.error != "tracking" && opt_.error != "regulation" && opt_.error != "reference" &&
      opt_.error != "dcm")
    throw std::invalid_argument("trainer: error must be reference, tracking, regulation or dcm");
  if (opt_.lead > kMaxLead) throw std::invalid_argument("trainer: lead beyond kMaxLead");
  lead_ = opt_.lead >= 0 ? opt_.lead : (opt_.error == "tracking" ? 0 : 1);
  if (!(opt_.trial.window > 0) || !(opt_.trial.pre_push >= 0) || !(opt_.trial.tail >= 0.1) ||
      opt_.iterations < 0)
    throw std::invalid_argument("trainer: window, pre_push, iterations must be positive, tail >= 0.1 s");
  N_ = static_cast<int>(std::lround(opt_.trial.window / cfg_.control_dt));
  prepare();
}

Trainer::~Trainer() = default;

void Trainer::prepare() {
  Impl& I = *impl_;
  I.plant = scenario::makePlant(cfg_);
  scenario::placeStanding(*I.plant, cfg_);
  scenario::clearPush(*I.plant);
  control::JointPd pd(cfg_.controller.pd);
  I.sim = std::make_unique<model::Simulation>(*I.plant, cfg_.integrator, cfg_.control_dt);
  I.sim->setController(&pd);
  model::Snapshot s = scenario::settledSnapshot(*I.sim, opt_.trial.settle, cfg_.settle_damping);
  // Hand over to CF-CIC (reset from the settled state) and let its transient pass.
  s.controller_state.clear();
  I.cic = control::CicController(cicOptions(opt_.trial));
  if (opt_.psc) I.psc = scenario::makePscAround(cfg_, I.cic);
  Controller* loop = I.psc ? static_cast<Controller*>(I.psc.get()) : static_cast<Controller*>(&I.cic);
  I.sensed = std::make_unique<scenario::SensedController>(cfg_, *I.plant, loop);
  I.sim->setController(I.sensed->get());
  I.sim->restore(s);
  I.sim->runUntil(I.sim->time() + opt_.trial.warmup);
  I.snap = I.sim->snapshot();
  I.push = cfg_.push;
  I.push.enabled = true;
  I.push.count = 1;
  const long pre_ticks = std::lround(opt_.trial.pre_push / cfg_.control_dt);
  I.push.start = I.snap.t + static_cast<double>(pre_ticks) * cfg_.control_dt;
  I.tick_push = I.snap.tick + pre_ticks;
  I.t_end = I.push.start + opt_.trial.window + opt_.trial.tail;
  I.plant->setPush(I.push);
}

TrialRecord Trainer::trial(const Eigen::MatrixXd& u) {
  if (u.rows() != N_ || u.cols() != 3) throw std::invalid_argument("trainer: u must be N x 3");
  const int N = N_;
  return runTrial(
      [&u, N](long i, const Observation&) -> Eigen::Vector3d {
        if (i >= 0 && i < N) return u.row(i).transpose();
        return Eigen::Vector3d::Zero();
      },
      impl_->push.start, impl_->tick_push);
}

void Trainer::setPushForce(const Eigen::Vector3d& force_W) {
  if (!force_W.allFinite()) throw std::invalid_argument("trainer: the push force must be finite");
  impl_->push.force_W = force_W;
}

Eigen::Vector3d Trainer::pushForce() const { return impl_->push.force_W; }

double Trainer::pushDuration() const { return impl_->push.duration; }

TrialRecord Trainer::trialWith(const CompensationSource& source, double push_delay) {
  const std::pair<double, long> p = pushAt(push_delay);
  return runTrial(source, p.first, p.second);
}

std::pair<double, long> Trainer::pushAt(double push_delay) const {
  if (!(push_delay >= 0)) throw std::invalid_argument("trainer: push_delay must be >= 0");
  const Impl& I = *impl_;
  // First tick at or after the push start (1e-9 of a tick absorbs the rounding of t_k).
  const long ticks = static_cast<long>(std::ceil(push_delay / cfg_.control_dt - 1e-9));
  return {I.snap.t + push_delay, I.snap.tick + ticks};
}

TrialRecord Trainer::runTrial(const CompensationSource& source, double push_start, long push_tick) {
  Impl& I = *impl_;
  return runTrialOn(Rig{*I.plant, *I.sim, I.cic, *I.sensed}, source, push_start, push_tick);
}

std::vector<TrialRecord> Trainer::trials(const std::vector<Eigen::MatrixXd>& us) {
  const Impl& I = *impl_;
  for (const auto& u : us)
    if (u.rows() != N_ || u.cols() != 3) throw std::invalid_argument("trainer: u must be N x 3");
  std::vector<TrialRecord> out(us.size());
  const int N = N_;
  onRigs(us.size(), [&](const Rig& rig, std::size_t k) {
    const Eigen::MatrixXd& u = us[k];
    out[k] = runTrialOn(
        rig,
        [&u, N](long i, const Observation&) -> Eigen::Vector3d {
          if (i >= 0 && i < N) return u.row(i).transpose();
          return Eigen::Vector3d::Zero();
        },
        I.push.start, I.tick_push);
  });
  return out;
}

std::vector<TrialRecord> Trainer::trialsWith(const std::vector<TrialJob>& jobs) {
  std::vector<std::pair<double, long>> at;
  for (const TrialJob& j : jobs) at.push_back(pushAt(j.push_delay));
  std::vector<TrialRecord> out(jobs.size());
  onRigs(jobs.size(), [&](const Rig& rig, std::size_t k) {
    out[k] = runTrialOn(rig, jobs[k].source, at[k].first, at[k].second);
  });
  return out;
}

void Trainer::onRigs(std::size_t count, const std::function<void(const Rig&, std::size_t)>& run) {
  Impl& I = *impl_;
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  const int n =
      std::max(1, std::min(opt_.threads > 0 ? opt_.threads : std::max(1, hw), static_cast<int>(count)));
  if (n == 1) {
    for (std::size_t k = 0; k < count; ++k) run(Rig{*I.plant, *I.sim, I.cic, *I.sensed}, k);
    return;
  }
  // Trial k on whichever rig takes it: every trial restores the same snapshot into a rig built
  // from the same config, so its record does not depend on the rig or on the order (tested bit for
  // bit against the serial path: IlcTrainer.ParallelTrialsAreBitIdenticalToSerial).
  while (static_cast<int>(I.workers.size()) < n - 1) I.workers.push_back(nullptr);
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::exception_ptr failure;
  auto work = [&](int w) {
    try {
      if (w > 0 && !I.workers[static_cast<std::size_t>(w - 1)]) {
        auto wk = std::make_unique<Impl::Worker>();
        wk->plant = scenario::makePlant(cfg_);
        scenario::clearPush(*wk->plant);
        wk->sim = std::make_unique<model::Simulation>(*wk->plant, cfg_.integrator, cfg_.control_dt);
        wk->cic = control::CicController(cicOptions(opt_.trial));
        if (opt_.psc) wk->psc = scenario::makePscAround(cfg_, wk->cic);
        Controller* loop =
            wk->psc ? static_cast<Controller*>(wk->psc.get()) : static_cast<Controller*>(&wk->cic);
        wk->sensed = std::make_unique<scenario::SensedController>(cfg_, *wk->plant, loop);
        wk->sim->setController(wk->sensed->get());
        wk->plant->setPush(I.push);
        I.workers[static_cast<std::size_t>(w - 1)] = std::move(wk);
      }
      Impl::Worker* wk = w > 0 ? I.workers[static_cast<std::size_t>(w - 1)].get() : nullptr;
      const Rig rig =
          wk ? Rig{*wk->plant, *wk->sim, wk->cic, *wk->sensed} : Rig{*I.plant, *I.sim, I.cic, *I.sensed};
      for (std::size_t k = next++; k < count; k = next++) run(rig, k);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < n; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

TrialRecord Trainer::runTrialOn(const Rig& R, const CompensationSource& source, double push_start,
                                long push_tick) {
  const Impl& I = *impl_;
  TrialRecord tr;
  const int Ne = N_ + kMaxLead;
  const double t_end = push_start + opt_.trial.window + opt_.trial.tail;
  model::PushParams push = I.push;
  push.start = push_start;
  R.plant.setPush(push);
  tr.t_push = push_start;
  tr.push_tick = push_tick;
  tr.first_tick = I.snap.tick;
  tr.e = Eigen::MatrixXd::Zero(N_, 2);
  Eigen::MatrixXd e_raw = Eigen::MatrixXd::Zero(Ne, 2);
  tr.zmp_meas = Eigen::MatrixXd::Zero(Ne, 2);
  tr.zmp_des = Eigen::MatrixXd::Zero(Ne, 2);
  const std::size_t cap = static_cast<std::size_t>(std::lround((t_end - I.snap.t) / cfg_.control_dt)) + 2;
  for (std::vector<double>* v : {&tr.t, &tr.com_e, &tr.zmp_e_x, &tr.com_z, &tr.com_rate}) v->reserve(cap);
  tr.com_rate_xy.reserve(cap);
  R.sim.restore(I.snap);
  R.cic.resetCounters();
  R.cic.setCompensation(Eigen::Vector3d::Zero());
  // The observation the next compute() sees (restore observed the plant).
  Observation prev = R.sim.observation();
  Eigen::Vector3d com_ref = prev.com_W;
  Eigen::Vector2d zmp_ref = prev.zmp_W;
  const bool tracking = opt_.error == "tracking";
  const bool reference = opt_.error == "reference" && I.ref.rows() == Ne;
  const bool dcm = opt_.error == "dcm";
  // The compensation source (the trigger) sees what the controller sees: the truth, or under robot
  // sensing the estimator's latest Observation.
  const scenario::RobotSensingController* robot = R.sensed.robot();
  // Error "dcm" under robot sensing: CF-CIC holds the DCM it estimates at p_d, so the truth's DCM
  // rests at p_d plus the estimate's CoM bias; measured at the push tick (the truth's CoM minus the
  // estimate's), the error's reference is moved by it, or the learning would fight the bias with a
  // force it can hold only while the window plays (docs/ilc.md, "Settling"). Zero under the oracle.
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  auto setComp = [&](long tick, const Observation& o) {
    R.cic.setCompensation(source(tick - push_tick, robot ? robot->estimate() : o));
  };
  setComp(I.snap.tick, prev);
  const auto w0 = std::chrono::steady_clock::now();
  try {
    tr.failure = scenario::runUntilFall(R.sim, t_end, [&](const Observation& o, const Eigen::VectorXd&) {
      // The tick just computed: k = tick() - 1, observed as `prev`, desired ZMP from its f_cd.
      const long k = R.sim.tick() - 1;
      const long i = k - push_tick;
      if (i == 0) {
        com_ref = prev.com_W;
        if (prev.zmp_valid) zmp_ref = prev.zmp_W;
        if (robot && opt_.dcm_estimate_bias) bias = (prev.com_W - robot->estimate().com_W).head<2>();
      }
      Eigen::Vector2d zd = zmp_ref;
      const bool have_d = R.cic.desiredZmp(zd);
      const Eigen::Vector2d zm = prev.zmp_valid ? Eigen::Vector2d(prev.zmp_W) : zmp_ref;
      if (i >= 0 && i < Ne) {
        tr.zmp_meas.row(i) = zm.transpose();
        tr.zmp_des.row(i) = zd.transpose();
        Eigen::Vector2d e = zmp_ref - zm;
        if (tracking) e = have_d ? Eigen::Vector2d(zd - zm) : Eigen::Vector2d::Zero();
        if (reference) e = I.ref.row(i).transpose() - zm;
        if (dcm) {
          const Eigen::Vector2d p = (prev.com_W + R.cic.b() * prev.com_vel_W).head<2>();
          const Eigen::Vector2d pd = R.cic.dcmReference().head<2>() + bias;
          e = pd + (1.0 + opt_.k_dcm) * (p - pd) - zm;
        }
        e_raw.row(i) = e.transpose();
      }
      tr.t.push_back(prev.t);
      if (opt_.keep_states) {
        tr.obs.push_back(prev);
        tr.push_force.push_back(push.forceAt(prev.t));
      }
      tr.com_e.push_back(i >= 0 ? prev.com_W.x() - com_ref.x() : 0.0);
      tr.zmp_e_x.push_back(i >= 0 ? zm.x() - zmp_ref.x() : 0.0);
      tr.com_z.push_back(prev.com_W.z());
      // The trigger quantity as the player sees it: the truth, or the estimate under robot sensing.
      tr.com_rate.push_back((robot ? robot->estimate() : prev).com_vel_W.head<2>().norm());
      tr.com_rate_xy.push_back((robot ? robot->estimate() : prev).com_vel_W.head<2>());
      prev = o;
      setComp(k + 1, o);
    });
    tr.failed = !tr.failure.empty();
  } catch (const model::SimulationError& ex) {
    tr.failed = true;
    tr.failure = ex.what();
  }
  tr.wall = seconds(w0);
  tr.e_raw = e_raw;
  tr.e = shiftLead(e_raw, lead_).topRows(N_);
  return tr;
}

namespace {

IterationRow rowOf(int j, const TrialRecord& tr, const Eigen::MatrixXd& u, double prev_norm) {
  const double t_push = tr.t_push;
  IterationRow r;
  r.j = j;
  r.e_norm = tr.e.norm();
  r.e_rms = r.e_norm / std::sqrt(static_cast<double>(std::max<Eigen::Index>(1, tr.e.rows())));
  r.e_peak = tr.e.rowwise().norm().maxCoeff();
  r.ratio = prev_norm > 0 ? r.e_norm / prev_norm : 0.0;
  r.u_peak = u.cwiseAbs().maxCoeff();
  r.wall = tr.wall;
  if (!tr.t.empty()) {
    const control::PushRecovery m = control::pushRecovery(tr.t, tr.com_e, tr.zmp_e_x, tr.com_z, t_push, 1.0);
    r.com_peak = m.peak.value;
    r.e_ss = m.e_ss;
    r.settling = m.settling_time;
    r.zmp_rms = m.zmp_rms;
    r.fell = m.fell || tr.failed;
  } else {
    r.fell = true;
  }
  return r;
}

}  // namespace

IterationRow Trainer::metrics(const TrialRecord& tr, int j) {
  return rowOf(j, tr, Eigen::MatrixXd::Zero(1, 3), 0.0);
}

void Trainer::say(const std::string& s) const {
  if (progress_) progress_(s);
}

void Trainer::estimate(TrainResult& res, const TrialRecord& base, const std::vector<TrialRecord>& pert,
                       int k0, int M) {
  // Sample k0 of u perturbed, one trial per axis; differenced against trial 0.
  res.markov_zmp.assign(static_cast<std::size_t>(M + kMaxLead), Eigen::MatrixXd::Zero(2, 3));
  res.markov_zmp_d.assign(static_cast<std::size_t>(M + kMaxLead), Eigen::MatrixXd::Zero(2, 3));
  for (int ax = 0; ax < 3; ++ax) {
    const TrialRecord& tp = pert[static_cast<std::size_t>(ax)];
    if (tp.failed) throw std::runtime_error("trainer: a perturbation trial failed: " + tp.failure);
    for (int i = 0; i < M + kMaxLead; ++i) {
      res.markov_zmp[static_cast<std::size_t>(i)].col(ax) =
          (tp.zmp_meas.row(k0 + i) - base.zmp_meas.row(k0 + i)).transpose() / opt_.delta;
      res.markov_zmp_d[static_cast<std::size_t>(i)].col(ax) =
          (tp.zmp_des.row(k0 + i) - base.zmp_des.row(k0 + i)).transpose() / opt_.delta;
    }
    say(fmt::format("estimate: axis {} ({:.1f} s)", "xyz"[ax], tp.wall));
  }
  if (opt_.lead < 0 && (opt_.error == "reference" || opt_.error == "dcm")) {
    // Auto lead: first sample where the measured-ZMP response (x, y block) reaches half its peak.
    double peak = 0;
    for (int i = 0; i < kMaxLead; ++i)
      peak = std::max(peak, res.markov_zmp[static_cast<std::size_t>(i)].leftCols(2).norm());
    lead_ = 1;
    for (int i = 1; i < kMaxLead; ++i)
      if (res.markov_zmp[static_cast<std::size_t>(i)].leftCols(2).norm() >= 0.5 * peak) {
        lead_ = i;
        break;
      }
  }
  // docs/theory.md's convention: e = y_d - y with y = P u + d, so P = dy/du = -de/du.
  res.markov.assign(static_cast<std::size_t>(M), Eigen::MatrixXd::Zero(2, 3));
  for (int ax = 0; ax < 3; ++ax)
    for (int i = 0; i < M; ++i)
      res.markov[static_cast<std::size_t>(i)].col(ax) =
          -(pert[static_cast<std::size_t>(ax)].e_raw.row(k0 + lead_ + i) - base.e_raw.row(k0 + lead_ + i))
               .transpose() /
          opt_.delta;
  say(fmt::format("estimate: lead {} samples, P_1 (x, y) = [{:.4g} {:.4g}; {:.4g} {:.4g}] mm/N", lead_,
                  1e3 * res.markov[0](0, 0), 1e3 * res.markov[0](0, 1), 1e3 * res.markov[0](1, 0),
                  1e3 * res.markov[0](1, 1)));
}

void Trainer::chooseGains(TrainResult& res, int M) {
  res.gamma = opt_.gamma;
  if (opt_.P.size() > 0 || opt_.D.size() > 0) {
    res.law.P = opt_.P.size() > 0 ? opt_.P : Eigen::MatrixXd::Zero(3, 2);
    res.law.D = opt_.D.size() > 0 ? opt_.D : Eigen::MatrixXd::Zero(3, 2);
    if (res.law.P.rows() != 3 || res.law.P.cols() != 2 || res.law.D.rows() != 3 || res.law.D.cols() != 2)
      throw std::invalid_argument("trainer: gains must be 3 x 2");
    return;
  }
  if (!opt_.estimate) throw std::invalid_argument("trainer: derived gains need the estimate");
  const Eigen::Matrix2d P1 = res.markov[0].leftCols(2);
  if (std::abs(P1.determinant()) < 1e-12 * std::pow(P1.norm(), 2) || P1.norm() == 0)
    throw std::runtime_error("trainer: estimated P_1 (x, y) is singular; give the gains");
  double gamma = opt_.gamma;
  if (opt_.auto_gain && opt_.law == "pd") {
    PdLaw unit;
    unit.P = Eigen::MatrixXd::Zero(3, 2);
    unit.D = Eigen::MatrixXd::Zero(3, 2);
    unit.P.topRows(2) = (1.0 - opt_.d_fraction) * P1.inverse();
    unit.D.topRows(2) = opt_.d_fraction * P1.inverse();
    const int Ns = std::min(M, opt_.selection_horizon);
    const auto t0 = std::chrono::steady_clock::now();
    res.selection = selectGainScale(res.markov, unit, res.q, Ns, opt_.gain_margin, 1e-3, 1.0, 8, 5);
    res.wall_analysis += seconds(t0);
    if (!res.selection.found)
      throw std::runtime_error(fmt::format(
          "trainer: automatic gain selection: no gamma in [0.001, 1] keeps a margin of {} under the "
          "monotonic-convergence bound sigma_max < 1 on the estimated plant (horizon {} samples); give "
          "--gamma",
          opt_.gain_margin, Ns));
    gamma = res.selection.scale;
    say(fmt::format(
        "automatic gains (horizon {} samples, margin {}): gamma {:.4g}, {} bound, rho {:.4f}, "
        "sigma_max {:.4f} ({} analyses; gamma {:.4g} rejected)",
        Ns, opt_.gain_margin, gamma, res.selection.monotonic ? "monotonic" : "stability (NOT monotonic)",
        res.selection.analysis.rho, res.selection.analysis.sigma_max, res.selection.evaluations,
        res.selection.rejected));
  }
  res.gamma = gamma;
  const Eigen::Matrix2d L0 = gamma * P1.inverse();
  res.law.P = Eigen::MatrixXd::Zero(3, 2);
  res.law.D = Eigen::MatrixXd::Zero(3, 2);
  res.law.P.topRows(2) = (1.0 - opt_.d_fraction) * L0;
  res.law.D.topRows(2) = opt_.d_fraction * L0;
}

Eigen::MatrixXd Trainer::predict(TrainResult& res, int M) {
  res.law_type = opt_.law;
  Eigen::MatrixXd Pg;  // lifted x, y plant over the window (gradient law)
  if (opt_.law == "gradient") {
    if (!opt_.estimate) throw std::invalid_argument("trainer: the gradient law needs the estimate");
    std::vector<Eigen::MatrixXd> mxy;
    for (const auto& m : res.markov) mxy.push_back(m.leftCols(2));
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd PM = blockToeplitz(mxy, M);
    const double s = maxSingularValue(PM);
    res.gradient_step = opt_.gamma / (s * s);
    const Eigen::MatrixXd IM = Eigen::MatrixXd::Identity(PM.cols(), PM.cols());
    Eigen::MatrixXd T = IM - res.gradient_step * PM.transpose() * PM;
    if (!res.q.identity()) T = liftedFilter(res.q, M, 2) * T;
    res.predicted.rho = spectralRadius(T);
    res.predicted.sigma_max = maxSingularValue(T);
    res.predicted.rho_first = std::abs(1.0 - opt_.gamma);
    res.predicted.active_inputs = 2;
    res.wall_analysis = seconds(t0);
    Pg = blockToeplitz(mxy, N_);
    say(fmt::format("gradient law: step {:.4g}, predicted (horizon {} samples): rho {:.4f}, sigma_max {:.4f}",
                    res.gradient_step, M, res.predicted.rho, res.predicted.sigma_max));
  } else if (opt_.law != "pd") {
    throw std::invalid_argument("trainer: law must be pd or gradient");
  } else if (opt_.estimate) {
    // Reported, not used by the learning: run it on its own thread (copies of its inputs) and
    // collect it after the learning (reportPrediction).
    impl_->analysis = std::async(std::launch::async, [markov = res.markov, law = res.law, q = res.q, M] {
      const auto t0 = std::chrono::steady_clock::now();
      Analysis a = analyse(markov, law, q, M);
      return std::make_pair(a, seconds(t0));
    });
  }
  return Pg;
}

void Trainer::reportPrediction(TrainResult& res, int M) {
  if (!impl_->analysis.valid()) return;
  const std::pair<Analysis, double> a = impl_->analysis.get();
  res.predicted = a.first;
  res.wall_analysis = a.second;
  say(fmt::format("predicted (horizon {} samples): rho {:.4f}, sigma_max {:.4f}, rho(I - L0 P1) {:.4f}", M,
                  res.predicted.rho, res.predicted.sigma_max, res.predicted.rho_first));
  if (!res.predicted.stable()) say("warning: the estimated plant violates rho < 1 for these gains");
}

void Trainer::learn(TrainResult& res, const TrialRecord& base, const Eigen::MatrixXd& Pg) {
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(N_, 3);
  TrialRecord tr = base;
  res.rows.push_back(rowOf(0, tr, u, 0.0));
  res.first = tr;
  res.best_trial = tr;
  res.u_best = u;
  res.stop_reason = "iteration limit";
  const auto report = [&](const IterationRow& r) {
    say(fmt::format("{:>3} {:>10.4f} {:>9.4f} {:>9.4f} {:>7.4f} {:>10.3f} {:>9.3f} {:>9.3f} {:>8.2f}", r.j,
                    1e3 * r.e_norm, 1e3 * r.e_rms, 1e3 * r.e_peak, r.ratio, 1e3 * r.com_peak, r.settling,
                    1e3 * r.e_ss, r.u_peak));
    if (trial_progress_) trial_progress_(r.j + 1, opt_.iterations + 1);
  };
  say(fmt::format("{:>3} {:>10} {:>9} {:>9} {:>7} {:>10} {:>9} {:>9} {:>8}", "j", "|e|2[mm]", "RMS[mm]",
                  "peak[mm]", "ratio", "CoMpk[mm]", "settle[s]", "e_ss[mm]", "|u|[N]"));
  report(res.rows.back());
  const double e0 = res.rows[0].e_norm;
  for (int j = 1; j <= opt_.iterations; ++j) {
    if (opt_.law == "gradient") {
      Eigen::MatrixXd v = u;
      v.leftCols(2) += unliftSignal(res.gradient_step * (Pg.transpose() * liftSignal(tr.e)), 2);
      u = res.q.filtfiltColumns(v);
    } else {
      u = res.law.update(u, tr.e, res.q);
    }
    tr = trial(u);
    IterationRow r = rowOf(j, tr, u, res.rows.back().e_norm);
    res.rows.push_back(r);
    report(r);
    res.last = tr;
    if (r.fell || !std::isfinite(r.e_norm) || r.e_norm > opt_.divergence * e0) {
      res.diverged = true;
      res.stop_reason = r.fell ? fmt::format("diverged at iteration {}: the robot fell ({})", j, tr.failure)
                               : fmt::format("diverged at iteration {}: |e| = {:.3g} mm > {:g} x |e_0|", j,
                                             1e3 * r.e_norm, opt_.divergence);
      break;
    }
    if (r.e_norm < res.rows[static_cast<std::size_t>(res.best)].e_norm) {
      res.best = j;
      res.best_trial = tr;
      res.u_best = u;
    }
    const double prev = res.rows[res.rows.size() - 2].e_norm;
    if (std::abs(r.e_norm - prev) < opt_.tol * prev) {
      res.converged = true;
      res.stop_reason =
          fmt::format("converged at iteration {}: relative change of |e| under {:g}", j, opt_.tol);
      break;
    }
  }
  if (res.rows.size() == 1) res.last = res.first;
}

TrainResult Trainer::run() {
  Impl& I = *impl_;
  TrainResult res;
  res.dt = cfg_.control_dt;
  res.t_push_rel = I.push.start - I.snap.t;
  res.q = opt_.q_order > 0 ? QFilter(opt_.q_order, opt_.q_cutoff, cfg_.control_dt) : QFilter();

  // Unperturbed trial (iteration 0) and the perturbation trials for the Markov blocks
  // (independent: run together, in parallel).
  auto t0 = std::chrono::steady_clock::now();
  const int k0 = opt_.perturb_at;
  if (k0 < 0 || k0 >= N_) throw std::invalid_argument("trainer: perturb_at outside the window");
  const int M = std::min(opt_.markov_length, N_ - k0);
  std::vector<Eigen::MatrixXd> us(1, Eigen::MatrixXd::Zero(N_, 3));
  for (int ax = 0; opt_.estimate && ax < 3; ++ax) {
    us.push_back(Eigen::MatrixXd::Zero(N_, 3));
    us.back()(k0, ax) = opt_.delta;
  }
  // Error "reference": the perturbation trials' error is against trial 0's desired ZMP, so they
  // run after it.
  const bool reference = opt_.error == "reference";
  std::vector<TrialRecord> recs = trials(reference ? std::vector<Eigen::MatrixXd>(1, us[0]) : us);
  TrialRecord base = std::move(recs[0]);
  if (base.failed) throw std::runtime_error("trainer: the unperturbed trial failed: " + base.failure);
  if (reference) {
    // The fixed reference: the desired ZMP of trial 0.
    I.ref = base.zmp_des;
    base.e_raw = I.ref - base.zmp_meas;
    recs = trials(std::vector<Eigen::MatrixXd>(us.begin() + 1, us.end()));
  } else {
    recs.erase(recs.begin());
  }
  if (opt_.estimate) estimate(res, base, recs, k0, M);
  res.lead = lead_;
  base.e = shiftLead(base.e_raw, lead_).topRows(N_);
  res.wall_estimation = seconds(t0);

  chooseGains(res, M);
  const Eigen::MatrixXd Pg = predict(res, M);

  t0 = std::chrono::steady_clock::now();
  learn(res, base, Pg);
  res.wall_learning = seconds(t0);
  reportPrediction(res, M);
  const IterationRow& r1 = res.rows.front();
  const IterationRow& rb = res.rows[static_cast<std::size_t>(res.best)];
  res.improvement = control::improvement(r1.com_peak, rb.com_peak, r1.e_ss);
  for (std::size_t i = 0; i < res.rows.size(); ++i)
    if (!res.rows[i].fell && res.rows[i].com_peak < res.rows[static_cast<std::size_t>(res.best_com)].com_peak)
      res.best_com = static_cast<int>(i);
  res.improvement_com =
      control::improvement(r1.com_peak, res.rows[static_cast<std::size_t>(res.best_com)].com_peak, r1.e_ss);
  return res;
}

}  // namespace bruce::ilc

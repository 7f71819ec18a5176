// bench_estimation: cost and accuracy of robot sensing beside the oracle loop.
//
// The robot is settled standing (CVODE, stand_push.yaml, the PD controller reading the truth) and
// run through the default push; every tick's truth observation and applied torques are recorded.
// Then, on those ticks:
//  - cost: the sensor model (SensorModel::measure) and the state estimator (StateEstimator::step),
//    one call per timing, over several passes: median, p90, p99, max. Targets: estimator <= 20 us
//    median, sensor model <= 5 us per tick.
//  - accuracy (open loop: the estimator runs beside a loop that reads the truth, so its errors do
//    not feed back): CoM position and velocity error, RMS and peak, standing (the second before the
//    push) and during the push (from its start to 0.5 s after); total contact-force error; link-angle
//    and rate errors: the spring observer (default), the quasi-static deflection tau / K, rigid.
//
// Usage: bench_estimation [config.yaml] [passes] [seed]   (default data/configs/stand_push.yaml, 20, 1)
#include "bruce/control/joint_pd.hpp"
#include "bruce/estimation/state_estimator.hpp"
#include "bruce/model/plant_tree.hpp"
#include "bruce/model/sensing_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/sensor_model.hpp"
#include "fixtures.hpp"
#include "timing_report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
struct Err {
  double sum2 = 0, peak = 0;
  long n = 0;
  void add(double e) { sum2 += e * e, peak = std::max(peak, std::abs(e)), ++n; }
  double rms() const { return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0; }
};

// Open-loop accuracy of the estimator beside the recorded oracle loop (`obs`, `taus`), standing
// before `push_start` (from `t0` on) and during the push; `opt` is left with the observer's link
// angles.
void reportAccuracy(const std::vector<bruce::Observation>& obs, const std::vector<Eigen::VectorXd>& taus,
                    const bruce::RobotTree& tree, bruce::estimation::EstimatorOptions& opt,
                    const bruce::model::SensorParams& sp, double push_start, double t0, unsigned long seed) {
  // One pass each: the driver's low-pass undone (the default) and taken as it comes.
  for (const double alpha : {sp.actuator.filter_alpha, 0.0}) {
    opt.onboard_filter_alpha = alpha;
    bruce::scenario::SensorModel sensor(sp, seed);
    bruce::estimation::StateEstimator est(tree, opt);
    opt.link_angles = bruce::estimation::LinkAngleModel::Rigid;
    bruce::estimation::StateEstimator rigid(tree, opt);
    opt.link_angles = bruce::estimation::LinkAngleModel::Deflection;
    bruce::estimation::StateEstimator defl(tree, opt);
    opt.link_angles = bruce::estimation::LinkAngleModel::Observer;
    bruce::Observation eo = est.makeObservation(), ro = rigid.makeObservation(),
                       dobs = defl.makeObservation();
    bruce::estimation::SensorPacket pk;
    Err stand_c, stand_v, push_c, push_v, force, q_obs, q_def, q_rig, push_base_v, push_qd, qd_obs, qd_rig;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const bruce::Observation& o = obs[i];
      sensor.measure(o, taus[i], pk);
      if (i == 0)
        est.reset(pk, o.base_pos_W.head<2>()), rigid.reset(pk, o.base_pos_W.head<2>()),
            defl.reset(pk, o.base_pos_W.head<2>());
      est.step(pk, eo);
      rigid.step(pk, ro);
      defl.step(pk, dobs);
      const double ec = (eo.com_W - o.com_W).norm(), ev = (eo.com_vel_W - o.com_vel_W).norm();
      if (o.t >= push_start - 1.0 && o.t < push_start && o.t >= t0) stand_c.add(ec), stand_v.add(ev);
      if (o.t >= push_start && o.t < push_start + 0.5) {
        push_c.add(ec), push_v.add(ev);
        push_base_v.add((eo.base_vel_W - o.base_vel_W).norm());
        for (int a = 0; a < 10; ++a)
          push_qd.add(eo.joint_vel[eo.actuator_joint[a]] - o.joint_vel[eo.actuator_joint[a]]);
      }
      for (std::size_t k = 0; k < 4; ++k) force.add((eo.contact_force_W[k] - o.contact_force_W[k]).norm());
      for (int a = 0; a < 10; ++a) {
        const int j = eo.actuator_joint[a];
        q_obs.add(eo.joint_pos[j] - o.joint_pos[j]);
        q_def.add(dobs.joint_pos[j] - o.joint_pos[j]);
        q_rig.add(ro.joint_pos[j] - o.joint_pos[j]);
        qd_obs.add(eo.joint_vel[j] - o.joint_vel[j]);
        qd_rig.add(ro.joint_vel[j] - o.joint_vel[j]);
      }
    }
    std::printf("bench_estimation: %zu ticks (seed %lu), open-loop accuracy beside the PD oracle loop, %s\n",
                obs.size(), seed, alpha > 0 ? "on-board filter undone" : "filtered readings as reported");
    std::printf("  CoM position error  standing RMS %.3f mm  peak %.3f mm | push RMS %.3f mm  peak %.3f mm\n",
                1e3 * stand_c.rms(), 1e3 * stand_c.peak, 1e3 * push_c.rms(), 1e3 * push_c.peak);
    std::printf(
        "  CoM velocity error  standing RMS %.3f mm/s peak %.3f mm/s | push RMS %.3f mm/s peak %.3f mm/s\n",
        1e3 * stand_v.rms(), 1e3 * stand_v.peak, 1e3 * push_v.rms(), 1e3 * push_v.peak);
    std::printf(
        "  during the push: base velocity error RMS %.3f mm/s peak %.3f mm/s; link rate error RMS %.2e "
        "rad/s peak %.2e rad/s\n",
        1e3 * push_base_v.rms(), 1e3 * push_base_v.peak, push_qd.rms(), push_qd.peak);
    std::printf("  contact force error per point RMS %.3f N  peak %.3f N\n", force.rms(), force.peak);
    std::printf(
        "  link angle error RMS: spring observer %.2e rad | deflection tau/K %.2e rad | rigid %.2e rad\n",
        q_obs.rms(), q_def.rms(), q_rig.rms());
    std::printf("  link rate error RMS:  spring observer %.2e rad/s | motor rate (rigid, tau/K) %.2e rad/s\n",
                qd_obs.rms(), qd_rig.rms());
  }
}

// The cost per tick of the sensor model and the estimator over `passes` passes; returns a checksum.
double reportCost(const std::vector<bruce::Observation>& obs, const std::vector<Eigen::VectorXd>& taus,
                  const bruce::RobotTree& tree, bruce::estimation::EstimatorOptions& opt,
                  const bruce::model::SensorParams& sp, int passes, unsigned long seed) {
  opt.onboard_filter_alpha = sp.actuator.filter_alpha;
  std::vector<double> t_sensor, t_est;
  double sink = 0;
  for (int p = 0; p < passes; ++p) {
    bruce::scenario::SensorModel sensor(sp, seed + static_cast<unsigned long>(p));
    bruce::estimation::StateEstimator est(tree, opt);
    bruce::Observation eo = est.makeObservation();
    bruce::estimation::SensorPacket pk;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const auto a = Clock::now();
      sensor.measure(obs[i], taus[i], pk);
      const auto b = Clock::now();
      if (i == 0) est.reset(pk, obs[i].base_pos_W.head<2>());
      const auto c = Clock::now();
      est.step(pk, eo);
      const auto d = Clock::now();
      sink += eo.com_W.x();
      t_sensor.push_back(
          static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count()));
      t_est.push_back(
          static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(d - c).count()));
    }
  }
  bruce::bench::reportTimes("SensorModel::measure", t_sensor);
  bruce::bench::reportTimes("StateEstimator::step", t_est);

  return sink;
}

// End to end: the PD loop standing 1.5 s, oracle vs robot sensing (same plant, same
// integrator), wall time of the run after settling, best of three.
double loopSeconds(const bruce::model::Plant& plant, const bruce::scenario::SimConfig& cfg, bool robot,
                   unsigned long seed) {
  double best = 1e30;
  for (int rep = 0; rep < 3; ++rep) {
    const bruce::model::SensingParams sensing;
    bruce::model::PlantParams pp = plant.params();
    if (robot) bruce::scenario::liftDifferentialLimits(pp, sensing.actuators);
    bruce::model::Plant p2(cfg.urdf, pp);
    bruce::scenario::placeStanding(p2, cfg);
    bruce::control::JointPd pd2;
    bruce::scenario::RobotSensingController rs(
        p2, pd2, sensing, bruce::scenario::estimatorOptionsFor(p2, sensing.sensors), seed);
    bruce::model::Simulation s2(p2, cfg.integrator, cfg.control_dt);
    s2.setController(robot ? static_cast<bruce::Controller*>(&rs) : &pd2);
    s2.settle(cfg.settle, cfg.settle_damping);
    const auto a = Clock::now();
    s2.runUntil(s2.time() + 1.5);
    best = std::min(best, std::chrono::duration<double>(Clock::now() - a).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : bruce::scenario::bundledConfig();
  const int passes = argc > 2 ? std::atoi(argv[2]) : 20;
  const unsigned long seed = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 1;
  try {
    bruce::test::StandingRobot standing(/*push=*/true, config);
    const bruce::scenario::SimConfig& cfg = standing.cfg;
    auto& plant = standing.plant;
    bruce::control::JointPd pd;
    bruce::model::Simulation& sim = standing.settle(&pd, -1, cfg.control_dt);
    std::vector<bruce::Observation> obs;
    std::vector<Eigen::VectorXd> taus;
    const double push_start = plant->push().start;
    const double t0 = sim.time();
    sim.runUntil(push_start + 1.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
      obs.push_back(o);
      taus.push_back(plant->motorTorques());
    });
    const bruce::RobotTree tree = bruce::model::describeTree(*plant);
    bruce::estimation::EstimatorOptions opt =
        bruce::scenario::estimatorOptionsFor(*plant, bruce::model::SensorParams{});
    const bruce::model::SensorParams sp;

    reportAccuracy(obs, taus, tree, opt, sp, push_start, t0, seed);
    const double sink = reportCost(obs, taus, tree, opt, sp, passes, seed);
    const double t_oracle = loopSeconds(*plant, cfg, false, seed),
                 t_robot = loopSeconds(*plant, cfg, true, seed);
    std::printf(
        "loop (PD, 1.5 s standing, settle excluded, best of 3): oracle %.3f s, robot sensing %.3f s, ratio "
        "%.3f\n",
        t_oracle, t_robot, t_robot / t_oracle);
    std::printf("(checksum %.6g)\n", sink);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_estimation: %s\n", e.what());
    return 2;
  }
}

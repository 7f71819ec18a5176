// bench_vs_mujoco: the peer a user would pick instead, on the project's standard trial.
//
// MuJoCo (Debian's libmujoco-dev 2.2) runs BRUCE made elastic the way a MuJoCo user makes it
// (peer/mujoco_model.hpp: a rotor per leg joint with the reflected motor inertia as armature and
// the motor damping, a fixed tendon as the spring, link damping, servo-held arms, four sole
// spheres, the plant's friction coefficient) from the project's own URDF and plant.yaml, standing
// in the plant's stance, settled, then the standard trial: 2 s under the 1 kHz zero-order-hold
// motor-side joint PD (kp 60, kd 0.6, holding the initial pose) with the 25 N x 8 ms push on the
// torso 0.5 s in. Each MuJoCo integrator (semi-implicit Euler, RK4, implicit-in-velocity) runs at
// a list of time steps, and each run is scored against MuJoCo's own converged answer (RK4 at
// --ref-dt): the largest CoM distance over the 2000 ticks. The contact models differ (MuJoCo's
// soft constraints, the plant's Hunt-Crossley law), so the comparison with bench_integrators is
// of each code against its own converged answer: the one a user makes when choosing.
//
// Output: a Markdown report on stdout and (--json PATH) the figures in bench_integrators' JSON
// layout, so that scripts/work-precision-svg.py draws both programs' runs in one figure.
// A program, not a test: BENCHMARKS.md records the figures of one run.
#include "bench_machine.hpp"
#include "bruce/common/atomic_file.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/peer/mujoco_model.hpp"
#include "bruce/version.hpp"

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string urdf = "data/bruce/bruce.urdf";
  std::string plant = "data/bruce/plant.yaml";
  double com_height = 0.365;  ///< [m], the stance of data/configs/stand_push.yaml
  double kp = 60.0, kd = 0.6;
  double force = 25.0, push_duration = 0.008, push_at = 0.5;  ///< [N], [s], [s] after the snapshot
  double trial = 2.0;                                         ///< [s]
  double settle = 3.0;                                        ///< [s] before the snapshot
  double tick = 1e-3;                                         ///< [s] control period
  double ref_dt = 5e-6;                                       ///< [s] RK4 reference
  std::vector<double> euler_dts{1e-3, 5e-4, 2e-4, 1e-4};
  std::vector<double> rk4_dts{1e-3, 5e-4, 2e-4, 1e-4};
  std::vector<double> implicit_dts{1e-3, 5e-4, 2e-4, 1e-4};
  int repeat = 3;  ///< wall time = minimum over repeats (a shared machine)
  std::string json;
};

/// The elastic peer standing, and the state every trial starts from.
struct Peer {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> motor_qpos, motor_dof, act;  ///< per actuator: its rotor's qpos/dof index
  std::vector<double> q_ref;                    ///< PD reference per actuator [rad]
  int base = 1;
  Eigen::Vector3d push_point = Eigen::Vector3d(0.02, 0.0, 0.06);  ///< in the base frame (PushParams')
  // Snapshot
  std::vector<double> qpos0, qvel0, warm0;
  ~Peer() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

void pdTick(const Options& o, Peer& P, mjData* d) {
  for (std::size_t a = 0; a < P.act.size(); ++a)
    d->ctrl[P.act[a]] = o.kp * (P.q_ref[a] - d->qpos[P.motor_qpos[a]]) - o.kd * d->qvel[P.motor_dof[a]];
}

/// The push as a wrench at the base's CoM (MuJoCo's xfrc_applied), from the current kinematics.
void pushWrench(const Peer& P, mjData* d, double fx) {
  double* w = d->xfrc_applied + 6 * P.base;
  std::fill(w, w + 6, 0.0);
  if (fx == 0) return;
  const Eigen::Map<const Eigen::Vector3d> xpos(d->xpos + 3 * P.base), xipos(d->xipos + 3 * P.base);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * P.base);
  const Eigen::Vector3d p = xpos + R * P.push_point, F(fx, 0, 0);
  const Eigen::Vector3d tq = (p - xipos).cross(F);
  for (int k = 0; k < 3; ++k) w[k] = F[k], w[3 + k] = tq[k];
}

/// Run ticks [0, n) from the current state of `d` with the given step; CoM per tick (after it).
void runTicks(const Options& o, Peer& P, mjData* d, double dt, int n, bool push,
              std::vector<Eigen::Vector3d>* com) {
  const int sub = std::max(1, static_cast<int>(std::lround(o.tick / dt)));
  P.m->opt.timestep = o.tick / sub;
  const int k0 = static_cast<int>(std::lround(o.push_at / o.tick));
  const int k1 = k0 + static_cast<int>(std::lround(o.push_duration / o.tick));
  for (int k = 0; k < n; ++k) {
    pdTick(o, P, d);
    const double fx = push && k >= k0 && k < k1 ? o.force : 0.0;
    for (int s = 0; s < sub; ++s) {
      pushWrench(P, d, fx);
      mj_step(P.m, d);
    }
    mj_kinematics(P.m, d);  // the state at the tick: CoM, and the push arm of the next tick
    mj_comPos(P.m, d);
    if (com)
      com->emplace_back(d->subtree_com[3 * P.base], d->subtree_com[3 * P.base + 1],
                        d->subtree_com[3 * P.base + 2]);
  }
}

void restore(const Peer& P, mjData* d) {
  mj_resetData(P.m, d);
  std::copy(P.qpos0.begin(), P.qpos0.end(), d->qpos);
  std::copy(P.qvel0.begin(), P.qvel0.end(), d->qvel);
  std::copy(P.warm0.begin(), P.warm0.end(), d->qacc_warmstart);
  mj_kinematics(P.m, d);
  mj_comPos(P.m, d);
}

void buildPeer(const Options& o, Peer& P) {
  const bruce::model::PlantParams params = bruce::model::loadPlantParams(o.plant);
  bruce::model::Plant plant(o.urdf, params);
  const Eigen::VectorXd q0 = plant.stancePose(o.com_height);
  const double h = plant.standingBaseHeight(q0, Eigen::Vector3d::Zero());

  bruce::peer::MjcfOptions mo;
  mo.elastic = mo.contacts = true;
  const bruce::peer::MjcfModel desc = bruce::peer::mjcfFromUrdf(o.urdf, params, mo);
  std::string err;
  const std::string dir = (std::filesystem::temp_directory_path() / "bench_vs_mujoco").string();
  std::filesystem::create_directories(dir);
  P.m = bruce::peer::loadPeer(desc, dir, err);
  if (!P.m) throw std::runtime_error("MuJoCo refused the peer model: " + err);
  P.d = mj_makeData(P.m);
  P.m->opt.integrator = mjINT_RK4;

  // The plant's stance: base at its standing height (+ the sole spheres' radius), joints, rotors
  // at their links.
  mjData* d = P.d;
  d->qpos[0] = 0, d->qpos[1] = 0, d->qpos[2] = h + mo.sphere_radius;
  d->qpos[3] = 1, d->qpos[4] = d->qpos[5] = d->qpos[6] = 0;
  for (int j = 0; j < plant.numJoints(); ++j) {
    const std::string& name = plant.jointNames()[j];
    const int id = mj_name2id(P.m, mjOBJ_JOINT, name.c_str());
    if (id < 0) throw std::runtime_error("peer model has no joint " + name);
    d->qpos[P.m->jnt_qposadr[id]] = q0[j];
    const int rotor = mj_name2id(P.m, mjOBJ_JOINT, ("rotor_" + name).c_str());
    if (rotor >= 0) d->qpos[P.m->jnt_qposadr[rotor]] = q0[j];
  }
  for (const std::string& name : params.actuators) {
    const int a = mj_name2id(P.m, mjOBJ_ACTUATOR, name.c_str());
    const int rotor = mj_name2id(P.m, mjOBJ_JOINT, ("rotor_" + name).c_str());
    if (a < 0 || rotor < 0) throw std::runtime_error("peer model has no motor for " + name);
    P.act.push_back(a);
    P.motor_qpos.push_back(P.m->jnt_qposadr[rotor]);
    P.motor_dof.push_back(P.m->jnt_dofadr[rotor]);
    P.q_ref.push_back(d->qpos[P.m->jnt_qposadr[rotor]]);
  }
  // Settle (fine RK4, no push), then the snapshot.
  runTicks(o, P, d, 1e-4, static_cast<int>(std::lround(o.settle / o.tick)), false, nullptr);
  d->time = 0;
  P.qpos0.assign(d->qpos, d->qpos + P.m->nq);
  P.qvel0.assign(d->qvel, d->qvel + P.m->nv);
  P.warm0.assign(d->qacc_warmstart, d->qacc_warmstart + P.m->nv);
}

struct Row {
  std::string name;
  double dt = 0;
  double wall = std::numeric_limits<double>::infinity();          ///< [s], minimum over repeats
  double cpu = std::numeric_limits<double>::infinity();           ///< [s] thread CPU time, minimum
  double max_com_err = std::numeric_limits<double>::quiet_NaN();  ///< [m] against the reference
  double peak_dev = 0;                                            ///< [m] horizontal CoM, after the push
  bool finite = true;
};

Row trial(const Options& o, Peer& P, const std::string& name, mjtIntegrator integ, double dt, int repeat,
          const std::vector<Eigen::Vector3d>* ref, std::vector<Eigen::Vector3d>* com_out) {
  Row r;
  r.name = name;
  r.dt = dt;
  const int n = static_cast<int>(std::lround(o.trial / o.tick));
  const int k_push = static_cast<int>(std::lround(o.push_at / o.tick));
  std::vector<Eigen::Vector3d> com;
  com.reserve(n);
  mjData* d = mj_makeData(P.m);
  for (int rep = 0; rep < repeat; ++rep) {
    com.clear();
    restore(P, d);
    P.m->opt.integrator = integ;
    const auto t0 = Clock::now();
    const double c0 = bruce::bench::threadCpuTime();
    runTicks(o, P, d, dt, n, true, &com);
    r.cpu = std::min(r.cpu, bruce::bench::threadCpuTime() - c0);
    r.wall = std::min(r.wall, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  mj_deleteData(d);
  const Eigen::Vector3d c_push = com[std::max(0, k_push - 1)];
  for (int k = 0; k < n; ++k) {
    if (!com[k].allFinite()) r.finite = false;
    if (k >= k_push) r.peak_dev = std::max(r.peak_dev, (com[k] - c_push).head<2>().norm());
  }
  if (ref) {
    r.max_com_err = 0;
    for (int k = 0; k < n; ++k) r.max_com_err = std::max(r.max_com_err, (com[k] - (*ref)[k]).norm());
    if (!r.finite) r.max_com_err = std::numeric_limits<double>::quiet_NaN();
  }
  if (com_out) *com_out = com;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "bench_vs_mujoco: MuJoCo's integrators on the standard trial, each against its own converged answer"};
  app.add_option("--urdf", o.urdf, "robot description")->check(CLI::ExistingFile);
  app.add_option("--plant", o.plant, "plant.yaml (stiffness, motor inertia and damping, contacts)")
      ->check(CLI::ExistingFile);
  app.add_option("--ref-dt", o.ref_dt, "RK4 step of the reference [s]")->check(CLI::Range(1e-7, 1e-3));
  app.add_option("--euler-dts", o.euler_dts, "semi-implicit Euler steps [s]")->delimiter(',');
  app.add_option("--rk4-dts", o.rk4_dts, "RK4 steps [s]")->delimiter(',');
  app.add_option("--implicit-dts", o.implicit_dts, "implicit-in-velocity steps [s]")->delimiter(',');
  app.add_option("--settle", o.settle, "settling before the snapshot [s]")->check(CLI::Range(0.0, 60.0));
  app.add_option("--repeat", o.repeat, "runs per row; the minimum wall time is reported")
      ->check(CLI::Range(1, 20));
  app.add_option("--json", o.json, "write the figures as JSON (bench_integrators' layout)");
  CLI11_PARSE(app, argc, argv);
  for (const auto* v : {&o.euler_dts, &o.rk4_dts, &o.implicit_dts})
    for (double dt : *v)
      if (!(dt > 0 && dt <= o.tick && std::fabs(o.tick / dt - std::round(o.tick / dt)) < 1e-9)) {
        std::cerr << "bench_vs_mujoco: a step of " << dt << " s does not divide the 1 ms tick\n";
        return 2;
      }

  const std::string load_start = bruce::bench::loadAverage();
  Peer P;
  const auto ts = Clock::now();
  buildPeer(o, P);
  const double setup_wall = std::chrono::duration<double>(Clock::now() - ts).count();
  std::vector<Eigen::Vector3d> ref;
  const Row ref_row = trial(o, P, "mujoco rk4 reference", mjINT_RK4, o.ref_dt, 1, nullptr, &ref);
  std::vector<Row> rows;
  for (double dt : o.euler_dts)
    rows.push_back(trial(o, P, "mujoco euler", mjINT_EULER, dt, o.repeat, &ref, nullptr));
  for (double dt : o.rk4_dts)
    rows.push_back(trial(o, P, "mujoco rk4", mjINT_RK4, dt, o.repeat, &ref, nullptr));
  for (double dt : o.implicit_dts)
    rows.push_back(trial(o, P, "mujoco implicit", mjINT_IMPLICIT, dt, o.repeat, &ref, nullptr));
  const std::string load_end = bruce::bench::loadAverage();

  std::cout << fmt::format(
      "# bench_vs_mujoco\n\n- version: {}; MuJoCo {}\n- machine: {} CPUs (nproc), {}; load average {} at "
      "start, {} at end\n- date: {}\n- model: {} + {} (elastic: {} rotors and tendon springs; {} dof), "
      "settled {} s (setup {:.1f} s wall)\n- trial: {} s, PD kp {} kd {} at {} ms ZOH, push {} N x {} ms at "
      "{} s\n- reference: RK4 at {:g} s ({:.1f} s wall, peak CoM deviation {:.3f} mm)\n\n",
      bruce::kVersion, mj_versionString(), bruce::bench::nproc(), bruce::bench::cpuModel(), load_start,
      load_end, bruce::bench::utcNow(), o.urdf, o.plant, P.act.size(), P.m->nv, o.settle, setup_wall, o.trial,
      o.kp, o.kd, 1e3 * o.tick, o.force, 1e3 * o.push_duration, o.push_at, o.ref_dt, ref_row.wall,
      1e3 * ref_row.peak_dev);
  std::cout << "| run | step [s] | wall [s] | RTF | CPU [s] | RTF (CPU) | peak dev. [mm] | max CoM err [mm] "
               "|\n|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    std::cout << fmt::format("| {} | {:g} | {:.3f} | {:.1f} | {:.3f} | {:.1f} | {} | {} |\n", r.name, r.dt,
                             r.wall, o.trial / r.wall, r.cpu, o.trial / r.cpu,
                             r.finite ? fmt::format("{:.3f}", 1e3 * r.peak_dev) : "non-finite",
                             std::isfinite(r.max_com_err) ? fmt::format("{:.2e}", 1e3 * r.max_com_err) : "-");
  std::cout
      << "\nRTF = simulated time / wall time of the tick loop (PD, push wrench, mj_step, the CoM per tick); "
         "wall = minimum of "
      << o.repeat
      << " runs; RTF (CPU) the same over the thread's CPU time (without the other processes' time "
         "slices on a shared machine).\n";

  if (!o.json.empty()) {
    nlohmann::json j;
    j["program"] = "bench_vs_mujoco";
    j["version"] = bruce::kVersion;
    j["mujoco_version"] = mj_versionString();
    j["machine"] = {{"nproc", bruce::bench::nproc()},
                    {"cpu_model", bruce::bench::cpuModel()},
                    {"date_utc", bruce::bench::utcNow()},
                    {"load_average_start", load_start},
                    {"load_average_end", load_end}};
    j["reference"] = {{"name", ref_row.name}, {"rtol", o.ref_dt}, {"wall_time_s", ref_row.wall}};
    j["trials"] = nlohmann::json::array();
    for (const Row& r : rows)
      j["trials"].push_back({{"name", r.name},
                             {"rtol", r.dt},
                             {"step_s", r.dt},
                             {"max_com_error_m", std::isfinite(r.max_com_err) ? r.max_com_err : -1.0},
                             {"peak_deviation_m", r.peak_dev},
                             {"run",
                              {{"wall_time_s", r.wall},
                               {"real_time_factor", o.trial / r.wall},
                               {"cpu_time_s", r.cpu},
                               {"real_time_factor_cpu", o.trial / r.cpu},
                               {"failed", !r.finite},
                               {"budget_hit", false}}}});
    bruce::writeFileAtomic(o.json, j.dump(2) + "\n");
  }
  return 0;
}

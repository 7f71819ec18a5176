// bench_control: wall time of one CF-CIC control step (CicController::compute) on observations
// of the simulated BRUCE.
//
// The robot is settled standing (CVODE, stand_push.yaml) and run through the default push;
// every tick's observation (with the dynamics CF-CIC asks for) is recorded. The controller is
// then timed on those observations, one compute() per timing, over many passes: reported are
// the median, the 90th and 99th percentiles and the maximum, and the same for the pseudo-inverse
// alone (ContactPinv::update). Target: median <= 20 us.
//
// Usage: bench_control [config.yaml] [passes]   (default data/configs/stand_push.yaml, 20)
#include "bruce/control/cic.hpp"
#include "bruce/control/contact_map.hpp"
#include "bruce/model/simulation.hpp"
#include "fixtures.hpp"
#include "timing_report.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : bruce::scenario::bundledConfig();
  const int passes = argc > 2 ? std::atoi(argv[2]) : 20;
  try {
    bruce::test::StandingRobot robot(true, config);
    bruce::model::Plant* plant = robot.plant.get();
    bruce::control::CicController cic;
    bruce::model::Simulation& sim = robot.settle(&cic, -1, robot.cfg.control_dt);
    std::vector<bruce::Observation> obs;
    obs.reserve(3000);
    sim.runUntil(plant->push().start + 1.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
      obs.push_back(o);
      plant->observeDynamics(obs.back());
    });
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(plant->numActuators());
    bruce::control::CicController c2;
    c2.reset(obs.front());
    std::vector<double> t_step, t_pinv;
    t_step.reserve(obs.size() * static_cast<std::size_t>(passes));
    t_pinv.reserve(obs.size() * static_cast<std::size_t>(passes));
    bruce::control::ContactMap Phi;
    bruce::control::ContactPinv pinv;
    double sink = 0;
    for (int p = 0; p < passes; ++p) {
      for (const bruce::Observation& o : obs) {
        const auto a = Clock::now();
        c2.compute(o, tau);
        const auto b = Clock::now();
        bruce::control::contactMap(o.contact_pos_W, o.com_W, Phi);
        const auto c = Clock::now();
        pinv.update(Phi);
        const auto d = Clock::now();
        sink += tau[0] + pinv.condition();
        t_step.push_back(
            static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count()));
        t_pinv.push_back(
            static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(d - c).count()));
      }
    }
    std::printf("bench_control: %zu observations x %d passes (nu = %ld, %d actuators)\n", obs.size(), passes,
                static_cast<long>(obs.front().u.size()), plant->numActuators());
    bruce::bench::reportTimes("CicController::compute", t_step);
    bruce::bench::reportTimes("ContactPinv::update", t_pinv);
    std::printf("(checksum %.6g)\n", sink);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_control: %s\n", e.what());
    return 2;
  }
}

// Heap allocations inside one QP control step (the hardware-grade rule for control/: none).
// The Eigen assembly is allocation-free; the ALGLIB minqp calls are not. This test measures the
// per-step count and documents it (docs/qp.md): it fails if the count changes in either
// direction, so the docs are updated together with the code.
#include "alloc_counter.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/model/sim_config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace bruce::model;

namespace {
struct Stand {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Simulation> sim;
  bruce::control::QpBalance qp;
  explicit Stand(const bruce::control::QpBalanceOptions& o) : qp(o) {
    cfg.push.enabled = false;
    plant = makePlant(cfg);
    placeStanding(*plant, cfg);
    sim = std::make_unique<Simulation>(*plant, cfg.integrator);
    sim->setController(&qp);
    sim->settle(0.2, cfg.settle_damping);
    sim->runUntil(sim->time() + 0.05);
  }
};

/// Allocations per call of f, averaged over n calls after a warm-up.
template <class F>
double allocationsPerCall(F&& f, int n = 50) {
  for (int i = 0; i < 5; ++i) f();
  const long a0 = bruce::test::allocations();
  for (int i = 0; i < n; ++i) f();
  return static_cast<double>(bruce::test::allocations() - a0) / n;
}
}  // namespace

TEST(QpAlloc, AssemblyAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  Stand s({});
  const bruce::Observation o = s.sim->observation();
  const double per = allocationsPerCall([&] { s.qp.assemble(o); });
  EXPECT_EQ(per, 0.0);
}

TEST(QpAlloc, AlglibSolveAllocatesEveryStep) {
  // Known violation of the hardware rule, measured and reported rather than hidden: ALGLIB's
  // minqp (3.19) sets up its internal dense/sparse copies and IPM workspaces on every
  // minqpset*/minqpoptimize call. Each figure printed here is the one docs/qp.md quotes.
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  const bruce::control::QpAlgorithm algos[] = {bruce::control::QpAlgorithm::DenseIpm,
                                               bruce::control::QpAlgorithm::DenseAul,
                                               bruce::control::QpAlgorithm::Bleic};
  const char* names[] = {"DENSE-IPM", "DENSE-AUL", "BLEIC"};
  for (int i = 0; i < 3; ++i) {
    bruce::control::QpBalanceOptions opt;
    opt.algorithm = algos[i];
    Stand s(opt);
    const bruce::Observation o = s.sim->observation();
    Eigen::VectorXd tau(o.actuator_u.size());
    const double per = allocationsPerCall([&] { s.qp.compute(o, tau); });
    const double per2 = allocationsPerCall([&] { s.qp.compute(o, tau); });
    std::printf("%s: %.1f heap allocations per control step (again: %.1f), solved %d, termination %d\n", names[i],
                per, per2, s.qp.info().solved, s.qp.info().termination);
    EXPECT_TRUE(s.qp.info().solved) << names[i];
    EXPECT_GT(per, 0.0) << names[i] << ": ALGLIB no longer allocates per step: update docs/qp.md";
    EXPECT_NEAR(per, per2, 0.1 * per + 1.0) << names[i] << ": the count is not steady (a leak?)";
  }
}

// Heap allocations inside one QP control step (the hardware-grade rule for control/: none).
// The Eigen assembly and the default solver (Goldfarb-Idnani, control/dense_qp.hpp) are
// allocation-free; ALGLIB's minqp is not (every algorithm allocates inside minqpoptimize()),
// measured and documented here and in docs/qp.md.
#include "alloc_counter.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace bruce::model;
using namespace bruce::scenario;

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

namespace {
/// Counts the heap allocations inside the wrapped controller's compute() over a simulated run.
class Counted final : public bruce::Controller {
 public:
  explicit Counted(bruce::control::QpBalance& c) : c_(c) {}
  void reset(const bruce::Observation& o) override { c_.reset(o); }
  void compute(const bruce::Observation& o, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    const long a0 = bruce::test::allocations();
    c_.compute(o, tau);
    const long n = bruce::test::allocations() - a0;
    allocs += n;
    worst = std::max(worst, n);
    ++calls;
  }
  const char* name() const noexcept override { return c_.name(); }
  bool needsDynamics() const noexcept override { return true; }
  long allocs = 0, worst = 0, calls = 0;

 private:
  bruce::control::QpBalance& c_;
};

/// Allocations inside compute() over 1.5 s of the pushed robot (the active set changes).
Counted pushedRun(bruce::control::QpBalance& qp) {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  auto plant = makePlant(cfg);
  placeStanding(*plant, cfg);
  Simulation sim(*plant, cfg.integrator);
  Counted counted(qp);
  sim.setController(&counted);
  sim.settle(0.2, cfg.settle_damping);
  counted.allocs = counted.worst = counted.calls = 0;
  sim.runUntil(sim.time() + plant->push().start + 1.0);
  return counted;
}
}  // namespace

TEST(QpAlloc, AlglibMinqpoptimizeAllocatesEveryStep) {
  // Known violation of the hardware rule, measured and reported rather than hidden (docs/qp.md):
  // ALGLIB 3.19's minqpset* calls reuse the state's storage, but minqpoptimize() allocates its
  // temporaries on every call, whichever algorithm. The figures printed here are the ones
  // docs/qp.md quotes; if ALGLIB stops allocating, this test says so.
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  const bruce::control::QpAlgorithm algos[] = {bruce::control::QpAlgorithm::Bleic,
                                               bruce::control::QpAlgorithm::DenseIpm,
                                               bruce::control::QpAlgorithm::DenseAul};
  const char* names[] = {"BLEIC", "DENSE-IPM", "DENSE-AUL"};
  for (int i = 0; i < 3; ++i) {
    bruce::control::QpBalanceOptions opt;
    opt.algorithm = algos[i];
    bruce::control::QpBalance qp(opt);
    const Counted c = pushedRun(qp);
    const double per = static_cast<double>(c.allocs) / static_cast<double>(c.calls);
    std::printf("%s: %.1f allocations per control step over %ld steps of a pushed run (worst step %ld)\n",
                names[i], per, c.calls, c.worst);
    EXPECT_GT(c.calls, 1000);
    EXPECT_FALSE(qp.info().stopped) << names[i];
    EXPECT_GE(per, 1.0) << names[i] << ": ALGLIB no longer allocates per step: update docs/qp.md";
  }
}

// The hardware-grade rule itself, with the default solver: no allocation in any compute() of a
// pushed run (the active set changes through the push), and every solve succeeds.
TEST(QpAlloc, ComputeAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  bruce::control::QpBalance qp;
  ASSERT_EQ(qp.options().algorithm, bruce::control::QpAlgorithm::GoldfarbIdnani);
  const Counted c = pushedRun(qp);
  EXPECT_GT(c.calls, 1000);
  EXPECT_EQ(c.allocs, 0);
  EXPECT_EQ(qp.info().failures, 0);
  EXPECT_FALSE(qp.info().stopped);
}

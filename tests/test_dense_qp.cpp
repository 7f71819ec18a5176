// The preallocated Goldfarb-Idnani QP solver (control/dense_qp.hpp): closed-form answers, the KKT
// conditions on random problems, ALGLIB's minqp on the same problems, failure statuses, and no heap
// allocation inside solve().
#include "alloc_counter.hpp"
#include "bruce/control/dense_qp.hpp"

#include <gtest/gtest.h>
#include <libalglib/optimization.h>

#include <Eigen/Dense>
#include <random>

using bruce::control::DenseQp;
using bruce::control::DenseQpStatus;

namespace {
Eigen::MatrixXd rows(int m, int n) { return Eigen::MatrixXd::Zero(m, n); }

struct Problem {
  Eigen::MatrixXd H, E, G;
  Eigen::VectorXd g, e, h;
};

/// A strictly convex QP with a known feasible point x0 (so it is feasible), some inequality rows
/// active at x0 and some slack.
Problem randomProblem(std::mt19937& rng, int n, int meq, int min) {
  std::normal_distribution<double> N(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = N(rng);
    return m;
  };
  Problem p;
  const Eigen::MatrixXd A = randn(n + 3, n);
  p.H = A.transpose() * A + 1e-2 * Eigen::MatrixXd::Identity(n, n);
  p.g = 10.0 * randn(n, 1);
  const Eigen::VectorXd x0 = randn(n, 1);
  p.E = randn(meq, n);
  p.e = p.E * x0;
  p.G = randn(min, n);
  p.h = p.G * x0;
  for (int i = 0; i < min; i += 2) p.h[i] -= std::abs(N(rng));  // half the rows slack at x0
  return p;
}

/// Largest violation of the KKT conditions, relative to the problem's scale.
double kktError(const Problem& p, const DenseQp& qp) {
  const Eigen::VectorXd& x = qp.x();
  const int meq = static_cast<int>(p.E.rows()), min = static_cast<int>(p.G.rows());
  const Eigen::VectorXd le = qp.multipliers().head(meq), li = qp.multipliers().segment(meq, min);
  const double scale = 1.0 + p.g.cwiseAbs().maxCoeff() + (p.H * x).cwiseAbs().maxCoeff();
  double err = (p.H * x + p.g - p.E.transpose() * le - p.G.transpose() * li).cwiseAbs().maxCoeff() / scale;
  if (meq) err = std::max(err, (p.E * x - p.e).cwiseAbs().maxCoeff() / (1.0 + p.e.cwiseAbs().maxCoeff()));
  if (min) {
    const Eigen::VectorXd s = p.G * x - p.h;
    err = std::max(err, std::max(0.0, -s.minCoeff()) / (1.0 + p.h.cwiseAbs().maxCoeff()));
    err = std::max(err, std::max(0.0, -li.minCoeff()) / scale);
    err = std::max(err, s.cwiseProduct(li).cwiseAbs().maxCoeff() / (scale * (1.0 + s.cwiseAbs().maxCoeff())));
  }
  return err;
}

double objective(const Problem& p, const Eigen::VectorXd& x) { return 0.5 * x.dot(p.H * x) + p.g.dot(x); }

/// ALGLIB's DENSE-IPM at a tight tolerance on the same problem (G x >= h written as rows with type 1).
Eigen::VectorXd alglibSolve(const Problem& p) {
  const int n = static_cast<int>(p.H.rows()), meq = static_cast<int>(p.E.rows()),
            min = static_cast<int>(p.G.rows());
  alglib::real_2d_array H, C;
  alglib::real_1d_array g, x;
  alglib::integer_1d_array ct;
  H.setlength(n, n);
  g.setlength(n);
  C.setlength(meq + min, n + 1);
  ct.setlength(meq + min);
  for (int i = 0; i < n; ++i) {
    g[i] = p.g[i];
    for (int j = 0; j < n; ++j) H(i, j) = p.H(i, j);
  }
  for (int r = 0; r < meq + min; ++r) {
    const bool eq = r < meq;
    for (int j = 0; j < n; ++j) C(r, j) = eq ? p.E(r, j) : p.G(r - meq, j);
    C(r, n) = eq ? p.e[r] : p.h[r - meq];
    ct[r] = eq ? 0 : 1;
  }
  alglib::minqpstate st;
  alglib::minqpreport rep;
  alglib::minqpcreate(n, st);
  alglib::minqpsetquadraticterm(st, H, true);
  alglib::minqpsetlinearterm(st, g);
  alglib::minqpsetlc(st, C, ct, meq + min);
  alglib::minqpsetalgodenseipm(st, 1e-12);
  alglib::minqpoptimize(st);
  alglib::minqpresults(st, x, rep);
  EXPECT_GT(rep.terminationtype, 0);
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out[i] = x[i];
  return out;
}
}  // namespace

TEST(DenseQp, UnconstrainedAndOneActiveRowClosedForm) {
  // min 1/2 |x|^2 - [1, 2] x: x = [1, 2]. With x0 + x1 <= 1 (-x0 - x1 >= -1): projection of [1, 2]
  // onto the half-plane, x = [0, 1]; x - [1, 2] = -lambda [1, 1] gives the multiplier 1.
  DenseQp qp(2, 1, 2);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::Vector2d(-1, -2);
  ASSERT_EQ(qp.solve(H, g, rows(0, 2), Eigen::VectorXd(0), rows(0, 2), Eigen::VectorXd(0)),
            DenseQpStatus::Solved);
  EXPECT_NEAR((qp.x() - Eigen::Vector2d(1, 2)).norm(), 0.0, 1e-14);
  Eigen::MatrixXd G(1, 2);
  G << -1, -1;
  ASSERT_EQ(qp.solve(H, g, rows(0, 2), Eigen::VectorXd(0), G, Eigen::VectorXd::Constant(1, -1.0)),
            DenseQpStatus::Solved);
  EXPECT_NEAR((qp.x() - Eigen::Vector2d(0, 1)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(qp.multipliers()[0], 1.0, 1e-14);
  EXPECT_NEAR(qp.objective(), objective({H, rows(0, 2), G, g, {}, {}}, qp.x()), 1e-14);
  // Equality x0 = x1 as well: x = [0.5, 0.5].
  Eigen::MatrixXd E(1, 2);
  E << 1, -1;
  ASSERT_EQ(qp.solve(H, g, E, Eigen::VectorXd::Zero(1), G, Eigen::VectorXd::Constant(1, -1.0)),
            DenseQpStatus::Solved);
  EXPECT_NEAR((qp.x() - Eigen::Vector2d(0.5, 0.5)).norm(), 0.0, 1e-14);
}

TEST(DenseQp, RandomProblemsSatisfyKktAndMatchAlglib) {
  // 200 random strictly convex problems of the QP baseline's size (28 variables, 6 to 18
  // equalities, up to 40 inequalities): the KKT conditions to 1e-9 relative, and ALGLIB's
  // DENSE-IPM (tolerance 1e-12) reaches the same objective to 1e-7 relative (an interior-point
  // solution is only that accurate) and the same point to 1e-5 relative.
  std::mt19937 rng(20261212);
  DenseQp qp(28, 18, 40);
  double worst_kkt = 0, worst_obj = 0, worst_x = 0;
  int max_iter = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int meq = 6 + trial % 13, min = 8 + (trial * 7) % 33;
    const Problem p = randomProblem(rng, 28, meq, min);
    ASSERT_EQ(qp.solve(p.H, p.g, p.E, p.e, p.G, p.h), DenseQpStatus::Solved) << "trial " << trial;
    worst_kkt = std::max(worst_kkt, kktError(p, qp));
    const Eigen::VectorXd xa = alglibSolve(p);
    const double fa = objective(p, xa), f = objective(p, qp.x());
    EXPECT_NEAR(f, qp.objective(), 1e-9 * (1 + std::abs(f)));
    worst_obj = std::max(worst_obj, (f - fa) / (1 + std::abs(fa)));
    worst_x = std::max(worst_x, (qp.x() - xa).norm() / (1 + xa.norm()));
    max_iter = std::max(max_iter, qp.iterations());
  }
  std::printf(
      "200 random QPs: worst KKT %.2e, (f_GI - f_ALGLIB)/|f| %.2e, |x_GI - x_ALGLIB|/|x| %.2e, "
      "max %d active-set changes\n",
      worst_kkt, worst_obj, worst_x, max_iter);
  EXPECT_LT(worst_kkt, 1e-9);
  EXPECT_LT(worst_obj, 1e-7);  // never worse than the interior-point answer
  EXPECT_LT(worst_x, 1e-5);
}

TEST(DenseQp, ReportsInfeasibleNonConvexDependentAndSize) {
  DenseQp qp(2, 2, 3);
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::Vector2d(0, 0);
  // x0 >= 1 and x0 <= 0.
  Eigen::MatrixXd G(2, 2);
  G << 1, 0, -1, 0;
  EXPECT_EQ(qp.solve(I2, g, rows(0, 2), Eigen::VectorXd(0), G, Eigen::Vector2d(1, 0)),
            DenseQpStatus::Infeasible);
  // Indefinite H.
  Eigen::MatrixXd Hn = I2;
  Hn(1, 1) = -1;
  EXPECT_EQ(qp.solve(Hn, g, rows(0, 2), Eigen::VectorXd(0), rows(0, 2), Eigen::VectorXd(0)),
            DenseQpStatus::NotConvex);
  // The same equality twice: consistent is fine, inconsistent is reported.
  Eigen::MatrixXd E(2, 2);
  E << 1, 1, 2, 2;
  EXPECT_EQ(qp.solve(I2, g, E, Eigen::Vector2d(1, 2), rows(0, 2), Eigen::VectorXd(0)), DenseQpStatus::Solved);
  EXPECT_NEAR(qp.x()[0], 0.5, 1e-14);
  EXPECT_EQ(qp.solve(I2, g, E, Eigen::Vector2d(1, 3), rows(0, 2), Eigen::VectorXd(0)),
            DenseQpStatus::DependentEquality);
  // More rows than reserved.
  EXPECT_EQ(qp.solve(I2, g, rows(3, 2), Eigen::VectorXd::Zero(3), rows(0, 2), Eigen::VectorXd(0)),
            DenseQpStatus::BadSize);
}

TEST(DenseQp, SolveAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  std::mt19937 rng(7);
  const Problem p = randomProblem(rng, 28, 10, 30);
  DenseQp qp(28, 18, 40);
  ASSERT_EQ(qp.solve(p.H, p.g, p.E, p.e, p.G, p.h), DenseQpStatus::Solved);
  const long a0 = bruce::test::allocations();
  for (int i = 0; i < 20; ++i) qp.solve(p.H, p.g, p.E, p.e, p.G, p.h);
  EXPECT_EQ(bruce::test::allocations() - a0, 0);
}

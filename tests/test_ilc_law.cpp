// ILC learning law (ilc/, Eigen only): the lifted system's Toeplitz matrix, Q-filter design, the PD
// law in lifted and causal form, and the convergence predictions against a synthetic FIR plant
// (docs/theory.md section 5).
#include "bruce/ilc/lifted.hpp"
#include "bruce/ilc/pd_law.hpp"
#include "bruce/ilc/qfilter.hpp"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <random>

using namespace bruce::ilc;

namespace {

// A synthetic FIR plant, simulated by convolution (not by its lifted matrix).
Eigen::MatrixXd firResponse(const std::vector<Eigen::MatrixXd>& markov, const Eigen::MatrixXd& u) {
  const Eigen::Index N = u.rows(), ne = markov[0].rows();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, ne);
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(markov.size()) && i <= k; ++i)
      y.row(k) += (markov[static_cast<std::size_t>(i)] * u.row(k - i).transpose()).transpose();
  return y;
}

std::vector<Eigen::MatrixXd> sisoMarkov(std::initializer_list<double> p) {
  std::vector<Eigen::MatrixXd> m;
  for (double v : p) m.push_back(Eigen::MatrixXd::Constant(1, 1, v));
  return m;
}

PdLaw sisoLaw(double P, double D) {
  PdLaw l;
  l.P = Eigen::MatrixXd::Constant(1, 1, P);
  l.D = Eigen::MatrixXd::Constant(1, 1, D);
  return l;
}

}  // namespace

TEST(IlcQFilter, ButterworthMagnitudeAndDcGain) {
  for (int order : {2, 3, 4}) {
    for (double fc : {10.0, 20.0, 30.0}) {
      const QFilter q(order, fc, 1e-3);
      EXPECT_NEAR(q.magnitude(0.0), 1.0, 1e-12);
      EXPECT_NEAR(q.magnitude(fc), std::sqrt(0.5), 1e-9) << order << " " << fc;  // -3 dB at the cutoff
      // Butterworth: maximally flat; analog |H|^2 = 1/(1 + (f/fc)^2n) with pre-warped frequency.
      for (double f : {0.3 * fc, 2.0 * fc, 5.0 * fc}) {
        const double wr = std::tan(M_PI * f * 1e-3) / std::tan(M_PI * fc * 1e-3);
        EXPECT_NEAR(q.magnitude(f), 1.0 / std::sqrt(1.0 + std::pow(wr, 2 * order)), 1e-9);
      }
      EXPECT_LT(q.magnitude(499.0), 1e-4);
    }
  }
  EXPECT_THROW(QFilter(0, 20, 1e-3), std::invalid_argument);
  EXPECT_THROW(QFilter(2, 600, 1e-3), std::invalid_argument);
}

TEST(IlcQFilter, ForwardBackwardIsZeroPhaseWithSquaredGain) {
  const QFilter q(2, 20.0, 1e-3);
  const int N = 4000;
  for (double f : {5.0, 20.0, 40.0}) {
    Eigen::VectorXd x(N);
    for (int i = 0; i < N; ++i) x[i] = std::sin(2 * M_PI * f * i * 1e-3);
    const Eigen::VectorXd y = q.filtfilt(x);
    const double g = q.magnitude(f) * q.magnitude(f);
    // Away from the edges the output is the input scaled by |H|^2, with no shift.
    double worst = 0;
    for (int i = 1000; i < 3000; ++i) worst = std::max(worst, std::abs(y[i] - g * x[i]));
    EXPECT_LT(worst, 1e-6 * std::max(g, 1e-3)) << f;
  }
  // Odd reflection: constants and ramps pass unchanged (steady-state start).
  const QFilter qo(2, 20.0, 1e-3, Padding::OddReflection);
  Eigen::VectorXd c = Eigen::VectorXd::Constant(300, 2.5);
  EXPECT_LT((qo.filtfilt(c) - c).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(300, -1.0, 2.0);
  EXPECT_LT((qo.filtfilt(r) - r).cwiseAbs().maxCoeff(), 1e-5);
  // ... but its lifted Q is not normal and amplifies (sigma_max > 1); zero padding does not:
  // Q = C H^T H C^T, symmetric, eigenvalues in [0, 1].
  EXPECT_GT(maxSingularValue(qo.lifted(200)), 1.0);
  const Eigen::MatrixXd Qz = q.lifted(200);
  EXPECT_LT((Qz - Qz.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Qz);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-12);
  EXPECT_LE(es.eigenvalues().maxCoeff(), 1.0 + 1e-12);
  // Zero padding: a constant in the middle of a long record passes unchanged.
  Eigen::VectorXd c2 = Eigen::VectorXd::Constant(600, 1.0);
  EXPECT_NEAR(q.filtfilt(c2)[300], 1.0, 1e-9);
  // Zero phase: a symmetric pulse stays symmetric about its centre.
  Eigen::VectorXd p = Eigen::VectorXd::Zero(401);
  p[200] = 1.0;
  const Eigen::VectorXd yp = q.filtfilt(p);
  for (int i = 1; i < 150; ++i) EXPECT_NEAR(yp[200 - i], yp[200 + i], 1e-12);
  // Lifted matrix = the filter applied to unit vectors; linear.
  const Eigen::MatrixXd Q = q.lifted(120);
  Eigen::VectorXd v = Eigen::VectorXd::Random(120);
  EXPECT_LT((Q * v - q.filtfilt(v)).norm(), 1e-12);
}

TEST(IlcPdLaw, CausalUpdateEqualsLiftedForm) {
  PdLaw law;
  law.P = (Eigen::MatrixXd(3, 2) << 40, 0, 0, -35, 0, 0).finished();
  law.D = (Eigen::MatrixXd(3, 2) << 10, 1, 0, -8, 0, 0).finished();
  const int N = 50;
  const Eigen::MatrixXd e = Eigen::MatrixXd::Random(N, 2), u = Eigen::MatrixXd::Random(N, 3);
  const QFilter q(3, 25.0, 1e-3);
  const Eigen::MatrixXd u1 = law.update(u, e, q);
  const Eigen::VectorXd lifted = liftedFilter(q, N, 3) * (liftSignal(u) + law.lifted(N) * liftSignal(e));
  EXPECT_LT((liftSignal(u1) - lifted).norm(), 1e-10);
  // Per sample (Q = I): u(k) + P e(k) + D (e(k) - e(k-1)).
  const Eigen::MatrixXd u2 = law.update(u, e, QFilter());
  for (int k = 1; k < N; ++k) {
    const Eigen::VectorXd ref =
        u.row(k).transpose() + law.P * e.row(k).transpose() + law.D * (e.row(k) - e.row(k - 1)).transpose();
    EXPECT_LT((u2.row(k).transpose() - ref).norm(), 1e-12);
  }
  // L = (P + D) I - D S.
  const Eigen::MatrixXd L = law.lifted(4);
  EXPECT_TRUE(L.block(3, 2, 3, 2).isApprox(law.P + law.D));
  EXPECT_TRUE(L.block(3, 0, 3, 2).isApprox(-law.D));
  EXPECT_TRUE(L.block(0, 2, 3, 2).isZero());
  // shiftLead: e_l(k) = e(k + 1).
  const Eigen::MatrixXd el = shiftLead(e, 1);
  EXPECT_EQ(el.row(3), e.row(4));
  EXPECT_TRUE(el.row(N - 1).isZero());
}

TEST(IlcPdLaw, SwitchedLawUsesPInsideDOutside) {
  PdLaw law = sisoLaw(0.8, 0.3);
  law.impact = {true, true, false, false};
  EXPECT_DOUBLE_EQ(law.diagonal(0)(0, 0), 0.8);
  EXPECT_DOUBLE_EQ(law.subdiagonal(1)(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(law.diagonal(2)(0, 0), 0.3);
  EXPECT_DOUBLE_EQ(law.subdiagonal(3)(0, 0), -0.3);
  // AS needs max(|1 - P p1|, |1 - D p1|) < 1.
  const auto m = sisoMarkov({1.0, 0.4});
  EXPECT_NEAR(analyse(m, law, QFilter(), 4).rho, std::max(std::abs(1 - 0.8), std::abs(1 - 0.3)), 1e-9);
}

// The FIR plant y = P u + d, e = y_d - y: the ILC run (by convolution, causal law) against the
// lifted prediction. Q = I: the error iterates by I - P L, the same matrix as I - L P for SISO
// Toeplitz (they commute), so the first ratio from its top right singular vector is sigma_max
// exactly and every ratio is at most sigma_max; the asymptotic rate is rho.
TEST(IlcPdLaw, FirPlantReproducesPredictedRatios) {
  const auto markov = sisoMarkov({0.5, 0.3, 0.1, -0.05});
  const PdLaw law = sisoLaw(0.9, 0.4);  // l0 p1 = 0.65: |1 - 0.65| = 0.35
  const int N = 60;
  const Analysis an = analyse(markov, law, QFilter(), N);
  EXPECT_NEAR(an.rho, 0.35, 1e-6);
  EXPECT_NEAR(an.rho_first, 0.35, 1e-12);
  const Eigen::MatrixXd T = iterationMatrix(markov, law, QFilter(), N);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(T, Eigen::ComputeFullV);
  ASSERT_TRUE(an.monotonic()) << an.sigma_max;
  // Initial error along the top right singular vector: d = 0, y_d chosen so e_0 = v1.
  const Eigen::VectorXd v1 = svd.matrixV().col(0);
  Eigen::MatrixXd yd = unliftSignal(v1, 1), u = Eigen::MatrixXd::Zero(N, 1);
  std::vector<double> norms;
  for (int j = 0; j < 25; ++j) {
    const Eigen::MatrixXd e = yd - firResponse(markov, u);
    norms.push_back(e.norm());
    u = law.update(u, e, QFilter());
  }
  EXPECT_NEAR(norms[1] / norms[0], an.sigma_max, 1e-12);
  for (std::size_t j = 1; j < norms.size(); ++j) EXPECT_LE(norms[j] / norms[j - 1], an.sigma_max + 1e-12);
  // Random start: ratios bounded by sigma_max.
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd yr(N, 1);
  for (int k = 0; k < N; ++k) yr(k, 0) = nd(rng);
  u.setZero();
  double prev = yr.norm();
  for (int j = 0; j < 10; ++j) {
    u = law.update(u, yr - firResponse(markov, u), QFilter());
    const double n = (yr - firResponse(markov, u)).norm();
    EXPECT_LE(n / prev, an.sigma_max + 1e-12);
    prev = n;
  }
}

TEST(IlcPdLaw, QFilterRateMatchesRhoAndConvergedError) {
  const auto markov = sisoMarkov({0.5, 0.3, 0.1, -0.05});
  const PdLaw law = sisoLaw(0.9, 0.4);
  const QFilter q(2, 50.0, 1e-3);
  const int N = 80;
  const Analysis an = analyse(markov, law, q, N);
  ASSERT_TRUE(an.stable());
  // u-space deviation from the fixed point iterates by Q (I - L P) exactly.
  Eigen::MatrixXd yd(N, 1);
  for (int k = 0; k < N; ++k) yd(k, 0) = std::exp(-0.05 * k) * std::sin(0.3 * k);
  const Eigen::VectorXd einf = convergedError(markov, law, q, N, liftSignal(yd));
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(N, 1);
  const Eigen::MatrixXd T = iterationMatrix(markov, law, q, N);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd uinf =
      (I - T).partialPivLu().solve(liftedFilter(q, N, 1) * law.lifted(N) * liftSignal(yd));
  std::vector<double> du;
  for (int j = 0; j < 400; ++j) {
    du.push_back((liftSignal(u) - uinf).norm());
    u = law.update(u, yd - firResponse(markov, u), q);
  }
  const Eigen::VectorXd e = liftSignal(yd - firResponse(markov, u));
  EXPECT_LT((e - einf).norm(), 1e-8 * (1 + einf.norm()));
  EXPECT_GT(einf.norm(), 1e-6);  // a Q-filter leaves a nonzero converged error
  for (std::size_t j = 1; j < du.size(); ++j)
    if (du[j - 1] > 1e-13) {
      EXPECT_LE(du[j] / du[j - 1], an.sigma_max + 1e-9);
    }
  // Exact reproduction: du_j = (Q (I - L P))^j du_0.
  Eigen::VectorXd d = -uinf;
  for (int j = 1; j <= 40; ++j) {
    d = T * d;
    EXPECT_NEAR((d.norm() - du[static_cast<std::size_t>(j)]) / du[0], 0.0, 1e-10) << j;
  }
  // Slow gains: the late per-iteration rate approaches rho (power iteration on Q (I - L P)).
  const PdLaw slow = sisoLaw(0.15, 0.05);
  const Analysis as = analyse(markov, slow, q, N);
  const Eigen::MatrixXd Ts = iterationMatrix(markov, slow, q, N);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(N);
  std::vector<double> nx;
  for (int j = 0; j < 400; ++j) {
    nx.push_back(x.norm());
    x = Ts * x;
  }
  const double rate = std::pow(nx[399] / nx[299], 1.0 / 100.0);
  EXPECT_NEAR(rate, as.rho, 0.01) << as.rho;
}

TEST(IlcPdLaw, ViolatingGainsAreFlaggedAndDiverge) {
  const auto markov = sisoMarkov({0.5, 0.3, 0.1, -0.05});
  const PdLaw law = sisoLaw(3.0, 1.5);  // |1 - 4.5 * 0.5| = 1.25
  const int N = 40;
  const Analysis an = analyse(markov, law, QFilter(), N);
  EXPECT_FALSE(an.stable());
  EXPECT_NEAR(an.rho, 1.25, 1e-6);
  Eigen::MatrixXd yd = Eigen::MatrixXd::Ones(N, 1), u = Eigen::MatrixXd::Zero(N, 1);
  double first = yd.norm(), last = first;
  for (int j = 0; j < 60; ++j) {
    u = law.update(u, yd - firResponse(markov, u), QFilter());
    last = (yd - firResponse(markov, u)).norm();
  }
  EXPECT_GT(last, 1e3 * first);
  // AS but not monotonic: the transient grows before it decays.
  const auto slow = sisoMarkov({0.1, 0.5, 0.5, 0.5});
  const PdLaw l2 = sisoLaw(5.0, 0.0);  // |1 - 0.5| = 0.5 < 1 but large tail
  const Analysis a2 = analyse(slow, l2, QFilter(), N);
  EXPECT_TRUE(a2.stable());
  EXPECT_FALSE(a2.monotonic());
}

TEST(IlcPdLaw, AutomaticGainSelectionFindsTheLargestMonotonicGain) {
  // SISO plant P_1 = 1, P_2 = r, law L = s (P = s, D = 0), Q = I: I - L P is lower-triangular
  // Toeplitz with symbol 1 - s - s r e^{-iw}, so over a long window sigma_max -> |1 - s| + s |r| and
  // rho = |1 - s|. With r = 0.5 and margin 0.1 the largest monotonic s is (2 - 0.1) / 1.5 = 1.2667
  // (a finite window's sigma_max is slightly below the symbol's sup: s a little above that).
  const auto markov = sisoMarkov({1.0, 0.5});
  const PdLaw unit = sisoLaw(1.0, 0.0);
  const int N = 120;
  const GainSelection g = selectGainScale(markov, unit, QFilter(), N, 0.1, 1e-3, 4.0);
  ASSERT_TRUE(g.found);
  EXPECT_TRUE(g.monotonic);
  EXPECT_LE(g.analysis.sigma_max, 0.9 + 1e-12);
  EXPECT_NEAR(g.scale, 1.9 / 1.5, 0.01);
  // "Largest": the rejected scale just above violates the bound, and sits within the bisection's
  // resolution (the grid ratio (4e3)^(1/15) = 1.74 after 8 halvings of its log: 1.002).
  ASSERT_GT(g.rejected, g.scale);
  EXPECT_LT(g.rejected / g.scale, 1.003);
  PdLaw above = unit;
  above.P *= g.rejected;
  EXPECT_GT(analyse(markov, above, QFilter(), N).sigma_max, 0.9);
  // A plant with a large second Markov parameter (r = 1.5) is monotonic for no s (|1 - s| + 1.5 s
  // > 1 for s > 0): refused by default; with the stability fallback, rho = |1 - s| <= 0.9 gives
  // the largest s = 1.9.
  EXPECT_FALSE(selectGainScale(sisoMarkov({1.0, 1.5}), unit, QFilter(), N, 0.1, 1e-3, 4.0).found);
  const GainSelection h =
      selectGainScale(sisoMarkov({1.0, 1.5}), unit, QFilter(), N, 0.1, 1e-3, 4.0, 16, 8, true);
  ASSERT_TRUE(h.found);
  EXPECT_FALSE(h.monotonic);
  EXPECT_NEAR(h.scale, 1.9, 0.01);
  EXPECT_LE(h.analysis.rho, 0.9 + 1e-12);
  EXPECT_GT(h.analysis.sigma_max, 1.0);
  // Nothing feasible: a plant whose first Markov parameter is zero cannot be learned by this law.
  const GainSelection z = selectGainScale(sisoMarkov({0.0, 1.0}), unit, QFilter(), N, 0.1, 1e-3, 4.0);
  EXPECT_FALSE(z.found);
  EXPECT_THROW(selectGainScale(markov, unit, QFilter(), N, 0.1, 0.0, 4.0), std::invalid_argument);
}

TEST(IlcPdLaw, MimoTwoByThreeUsesActiveInputs) {
  // e: 2-D ZMP error, u: 3-D force rows; the z row of L is zero (it does not move the ZMP).
  std::vector<Eigen::MatrixXd> markov;
  markov.push_back((Eigen::MatrixXd(2, 3) << 0.008, 0.0005, 0.001, -0.0003, -0.0075, 0.0).finished());
  markov.push_back((Eigen::MatrixXd(2, 3) << 0.002, 0.0, 0.0, 0.0, -0.002, 0.0).finished());
  PdLaw law;
  law.P = (Eigen::MatrixXd(3, 2) << 60, 0, 0, -60, 0, 0).finished();
  law.D = (Eigen::MatrixXd(3, 2) << 20, 0, 0, -20, 0, 0).finished();
  const Analysis an = analyse(markov, law, QFilter(), 30);
  EXPECT_EQ(an.active_inputs, 2);
  Eigen::Matrix2d P1 = markov[0].leftCols(2);
  Eigen::Matrix2d L0 = (law.P + law.D).topRows(2);
  EXPECT_NEAR(an.rho, spectralRadius(Eigen::Matrix2d::Identity() - L0 * P1), 1e-9);
  EXPECT_TRUE(an.stable());
  // The MIMO FIR run converges at the predicted asymptotic rate.
  const int N = 30;
  Eigen::MatrixXd yd = Eigen::MatrixXd::Random(N, 2), u = Eigen::MatrixXd::Zero(N, 3);
  std::vector<double> n;
  for (int j = 0; j < 40; ++j) {
    const Eigen::MatrixXd e = yd - firResponse(markov, u);
    n.push_back(e.norm());
    u = law.update(u, e, QFilter());
  }
  EXPECT_TRUE(u.col(2).isZero());
  EXPECT_LT(n.back(), 1e-6 * n.front());
}

TEST(Ilc, ToeplitzAndSpectralRadius) {
  Eigen::VectorXd m(3);
  m << 0.5, 0.2, 0.1;
  const Eigen::MatrixXd P = toeplitz(m, 6);
  EXPECT_EQ(P(0, 0), 0.5);
  EXPECT_EQ(P(3, 2), 0.2);
  EXPECT_EQ(P(3, 1), 0.1);
  EXPECT_EQ(P(5, 3), 0.1);
  EXPECT_EQ(P(5, 5), 0.5);  // every row has the full diagonal
  EXPECT_EQ(P(5, 1), 0.0);  // beyond the Markov parameters
  EXPECT_EQ(P(1, 2), 0.0);  // lower triangular
  // I - L P with L = 1: triangular with 1 - p1 = 0.5 on the diagonal, so rho = 0.5. The matrix
  // is a defective Jordan-like block: eigenvalues are perturbed by ~eps^(1/6).
  const Eigen::MatrixXd E = Eigen::MatrixXd::Identity(6, 6) - P;
  EXPECT_NEAR(spectralRadius(E), 0.5, 1e-2);
  EXPECT_GE(maxSingularValue(E), 0.5);
}

TEST(IlcLifted, MaxSingularValueEqualsJacobiOnRandomMatrices) {
  // Against Eigen's one-sided Jacobi SVD (the method it replaced), on seeded random square,
  // wide, tall and lower-triangular Toeplitz (lifted-plant-like) matrices.
  std::mt19937 rng(18);
  std::normal_distribution<double> g(0.0, 1.0);
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd A(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) A(i, j) = g(rng);
    return A;
  };
  std::vector<Eigen::MatrixXd> cases = {rnd(5, 5), rnd(40, 40), rnd(120, 30), rnd(30, 120), rnd(200, 200)};
  Eigen::VectorXd markov(50);
  for (int i = 0; i < 50; ++i) markov[i] = std::exp(-0.1 * i) * std::sin(0.3 * i + 0.2);
  cases.push_back(bruce::ilc::toeplitz(markov, 300));
  for (const Eigen::MatrixXd& A : cases) {
    const double ref = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()(0);
    EXPECT_NEAR(maxSingularValue(A), ref, 1e-12 * ref) << A.rows() << " x " << A.cols();
  }
  EXPECT_EQ(maxSingularValue(Eigen::MatrixXd(0, 0)), 0.0);
}

#include "bruce/ilc/pd_law.hpp"

#include "bruce/ilc/lifted.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bruce::ilc {

namespace {
bool inImpact(const PdLaw& law, int k) {
  return !law.impact.empty() && k < static_cast<int>(law.impact.size()) &&
         law.impact[static_cast<std::size_t>(k)];
}
}  // namespace

Eigen::MatrixXd PdLaw::diagonal(int k) const {
  if (impact.empty()) return P + D;
  return inImpact(*this, k) ? P : D;
}

Eigen::MatrixXd PdLaw::subdiagonal(int k) const {
  if (inImpact(*this, k) && !impact.empty()) return Eigen::MatrixXd::Zero(P.rows(), P.cols());
  return -D;
}

Eigen::MatrixXd PdLaw::apply(const Eigen::MatrixXd& e_l) const {
  if (e_l.cols() != P.cols() || D.rows() != P.rows() || D.cols() != P.cols())
    throw std::invalid_argument("PdLaw: gain and error sizes differ");
  const Eigen::Index N = e_l.rows();
  Eigen::MatrixXd du(N, P.rows());
  for (Eigen::Index k = 0; k < N; ++k) {
    const int kk = static_cast<int>(k);
    Eigen::VectorXd v = diagonal(kk) * e_l.row(k).transpose();
    if (k > 0) v += subdiagonal(kk) * e_l.row(k - 1).transpose();
    du.row(k) = v.transpose();
  }
  return du;
}

Eigen::MatrixXd PdLaw::update(const Eigen::MatrixXd& u, const Eigen::MatrixXd& e_l, const QFilter& q) const {
  if (u.rows() != e_l.rows() || u.cols() != P.rows())
    throw std::invalid_argument("PdLaw: u and e sizes differ");
  return q.filtfiltColumns(u + apply(e_l));
}

Eigen::MatrixXd PdLaw::lifted(int N) const {
  const int m = nu(), n = ne();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N * m, N * n);
  for (int k = 0; k < N; ++k) {
    L.block(k * m, k * n, m, n) = diagonal(k);
    if (k > 0) L.block(k * m, (k - 1) * n, m, n) = subdiagonal(k);
  }
  return L;
}

Eigen::MatrixXd shiftLead(const Eigen::MatrixXd& e, int lead) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(e.rows(), e.cols());
  const Eigen::Index n = e.rows() - lead;
  if (n > 0) s.topRows(n) = e.bottomRows(n);
  return s;
}

Eigen::VectorXd liftSignal(const Eigen::MatrixXd& s) {
  Eigen::VectorXd v(s.size());
  for (Eigen::Index k = 0; k < s.rows(); ++k)
    for (Eigen::Index c = 0; c < s.cols(); ++c) v[k * s.cols() + c] = s(k, c);
  return v;
}

Eigen::MatrixXd unliftSignal(const Eigen::VectorXd& v, int channels) {
  const Eigen::Index N = v.size() / channels;
  Eigen::MatrixXd s(N, channels);
  for (Eigen::Index k = 0; k < N; ++k)
    for (int c = 0; c < channels; ++c) s(k, c) = v[k * channels + c];
  return s;
}

Eigen::MatrixXd blockToeplitz(const std::vector<Eigen::MatrixXd>& markov, int N) {
  if (markov.empty()) throw std::invalid_argument("blockToeplitz: no Markov blocks");
  const Eigen::Index r = markov[0].rows(), c = markov[0].cols();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N * r, N * c);
  for (int i = 0; i < N; ++i)
    for (int j = std::max(0, i - static_cast<int>(markov.size()) + 1); j <= i; ++j)
      P.block(i * r, j * c, r, c) = markov[static_cast<std::size_t>(i - j)];
  return P;
}

Eigen::MatrixXd liftedFilter(const QFilter& q, int N, int channels) {
  const Eigen::MatrixXd Qn = q.identity() ? Eigen::MatrixXd::Identity(N, N) : q.lifted(N);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(N * channels, N * channels);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      for (int c = 0; c < channels; ++c) Q(i * channels + c, j * channels + c) = Qn(i, j);
  return Q;
}

namespace {
std::vector<int> activeInputs(const PdLaw& law) {
  std::vector<int> a;
  for (int i = 0; i < law.nu(); ++i)
    if (law.P.row(i).cwiseAbs().maxCoeff() > 0 || law.D.row(i).cwiseAbs().maxCoeff() > 0) a.push_back(i);
  return a;
}

PdLaw restrictLaw(const PdLaw& law, const std::vector<int>& a) {
  PdLaw r = law;
  r.P.resize(static_cast<Eigen::Index>(a.size()), law.ne());
  r.D.resize(static_cast<Eigen::Index>(a.size()), law.ne());
  for (std::size_t i = 0; i < a.size(); ++i) {
    r.P.row(static_cast<Eigen::Index>(i)) = law.P.row(a[i]);
    r.D.row(static_cast<Eigen::Index>(i)) = law.D.row(a[i]);
  }
  return r;
}

std::vector<Eigen::MatrixXd> restrictMarkov(const std::vector<Eigen::MatrixXd>& markov,
                                            const std::vector<int>& a) {
  std::vector<Eigen::MatrixXd> r;
  for (const auto& M : markov) {
    Eigen::MatrixXd R(M.rows(), static_cast<Eigen::Index>(a.size()));
    for (std::size_t i = 0; i < a.size(); ++i) R.col(static_cast<Eigen::Index>(i)) = M.col(a[i]);
    r.push_back(R);
  }
  return r;
}
}  // namespace

Eigen::MatrixXd iterationMatrix(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law,
                                const QFilter& q, int N, std::vector<int>* active) {
  const std::vector<int> a = activeInputs(law);
  if (active) *active = a;
  if (a.empty()) throw std::invalid_argument("iterationMatrix: L is zero");
  const PdLaw lr = restrictLaw(law, a);
  const Eigen::MatrixXd P = blockToeplitz(restrictMarkov(markov, a), N);
  const Eigen::MatrixXd L = lr.lifted(N);
  const int m = static_cast<int>(a.size());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N * m, N * m);
  if (q.identity()) return I - L * P;
  return liftedFilter(q, N, m) * (I - L * P);
}

Analysis analyse(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law, const QFilter& q, int N) {
  Analysis r;
  std::vector<int> a;
  const Eigen::MatrixXd T = iterationMatrix(markov, law, q, N, &a);
  r.active_inputs = static_cast<int>(a.size());
  r.sigma_max = maxSingularValue(T);
  const PdLaw lr = restrictLaw(law, a);
  const Eigen::MatrixXd P1 = restrictMarkov(markov, a)[0];
  const Eigen::MatrixXd I =
      Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(a.size()), static_cast<Eigen::Index>(a.size()));
  r.rho_first = spectralRadius(I - lr.diagonal(0) * P1);
  if (q.identity()) {
    // I - L P is block lower-triangular: its eigenvalues are those of the diagonal blocks
    // I - L_k0 P_1, exactly. (A general eigensolver on this nearly-Jordan matrix is useless:
    // a perturbation eps moves the eigenvalues of an n-block by eps^(1/n).)
    r.rho = 0;
    for (int k = 0; k < N; ++k) r.rho = std::max(r.rho, spectralRadius(I - lr.diagonal(k) * P1));
  } else {
    r.rho = spectralRadius(T);
  }
  return r;
}

GainSelection selectGainScale(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& unit, const QFilter& q,
                              int N, double margin, double s_min, double s_max, int grid, int refine,
                              bool stability_fallback) {
  if (!(s_min > 0) || !(s_max >= s_min) || grid < 2 || !(margin >= 0) || !(margin < 1))
    throw std::invalid_argument("selectGainScale: need 0 < s_min <= s_max, grid >= 2, 0 <= margin < 1");
  GainSelection sel;
  const auto at = [&](double s) {
    PdLaw l = unit;
    l.P *= s;
    l.D *= s;
    ++sel.evaluations;
    return analyse(markov, l, q, N);
  };
  std::vector<std::pair<double, Analysis>> scan;
  const double ratio = std::pow(s_min / s_max, 1.0 / (grid - 1));
  for (int i = 0; i < grid; ++i) {
    const double s = i == grid - 1 ? s_min : s_max * std::pow(ratio, i);
    scan.emplace_back(s, at(s));
  }
  for (const bool mono : {true, false}) {
    if (!mono && !stability_fallback) break;
    const auto ok = [&](const Analysis& a) { return (mono ? a.sigma_max : a.rho) <= 1.0 - margin; };
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (!ok(scan[i].second)) continue;
      double good = scan[i].first, bad = i == 0 ? 0.0 : scan[i - 1].first;
      Analysis a_good = scan[i].second;
      for (int r = 0; r < refine && bad > 0; ++r) {
        const double mid = std::sqrt(good * bad);
        const Analysis a = at(mid);
        if (ok(a)) {
          good = mid;
          a_good = a;
        } else {
          bad = mid;
        }
      }
      sel.found = true;
      sel.monotonic = mono;
      sel.scale = good;
      sel.rejected = bad;
      sel.analysis = a_good;
      return sel;
    }
  }
  return sel;
}

Eigen::VectorXd convergedError(const std::vector<Eigen::MatrixXd>& markov, const PdLaw& law, const QFilter& q,
                               int N, const Eigen::VectorXd& yd_minus_d) {
  const std::vector<int> a = activeInputs(law);
  const PdLaw lr = restrictLaw(law, a);
  const Eigen::MatrixXd P = blockToeplitz(restrictMarkov(markov, a), N);
  const Eigen::MatrixXd L = lr.lifted(N);
  const Eigen::MatrixXd T = iterationMatrix(markov, law, q, N);
  const Eigen::MatrixXd Q = q.identity() ? Eigen::MatrixXd::Identity(T.rows(), T.cols())
                                         : liftedFilter(q, N, static_cast<int>(a.size()));
  const Eigen::MatrixXd Ie = Eigen::MatrixXd::Identity(P.rows(), P.rows());
  const Eigen::MatrixXd It = Eigen::MatrixXd::Identity(T.rows(), T.cols());
  return (Ie - P * (It - T).partialPivLu().solve(Q * L)) * yd_minus_d;
}

}  // namespace bruce::ilc

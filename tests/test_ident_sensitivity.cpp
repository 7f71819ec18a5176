// The analytic forward sensitivities of the fit's integrator (rk4SampleSens, motor_model.hpp)
// against two methods that share none of its code: Ceres' automatic differentiation of the
// templated rk4Sample (Jets) and central finite differences of rk4Sample<double>. Over many
// samples with a varying torque and link angle, for the smooth, the sharp and the Stribeck law, each
// also with the spring's dead band (backlash) whose width is a further direction.
#include "bruce/identification/motor_model.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

using namespace bruce::identification;

namespace {

struct Case {
  double v_s;
  int substeps;
  bool stribeck;
  bool dead_band = false;
};

// Inputs over `n` samples at 1 kHz: a torque and a link angle with several frequencies.
struct Inputs {
  std::vector<double> tau, q, dq;
};
Inputs inputs(int n) {
  Inputs in;
  for (int k = 0; k <= n; ++k) {
    const double t = 1e-3 * k;
    in.tau.push_back(0.6 * std::sin(2 * M_PI * 7 * t) + 0.3 * std::sin(2 * M_PI * 43 * t + 0.4));
    in.q.push_back(0.2 + 0.01 * std::sin(2 * M_PI * 3 * t));
    in.dq.push_back(0.01 * 2 * M_PI * 3 * std::cos(2 * M_PI * 3 * t));
  }
  return in;
}

// b = 3 mrad: the deflection (about +-2.5 mrad from the torque, offset by delta) crosses both corners
// of the band many times.
constexpr double kZ0[10] = {250.0, 0.02, 0.00182, 0.03, 0.001, 0.2005, 0.1, 0.02, 0.05, 0.003};

// Final state of rk4Sample<T> over the inputs from z = (K, D, J, F_c, delta, theta0, dtheta0, F_s, v_st, b).
template <typename T>
std::array<T, 2> run(const std::array<T, 10>& z, const Case& c, const Inputs& in, int n) {
  MotorParams<T> p{z[0], z[1], z[2], z[3], z[4]};
  p.backlash = z[9], p.dead_band = c.dead_band;
  const StribeckParams<T> st{z[7], z[8]};
  std::array<T, 2> x{z[5], z[6]};
  for (int k = 0; k < n; ++k)
    rk4Sample(p, c.v_s, in.tau[k], in.q[k], in.dq[k], in.q[k + 1], in.dq[k + 1], 1e-3, c.substeps, x,
              c.stribeck ? &st : nullptr);
  return x;
}

template <int N>
MotorSensitivity<N> runSens(const Case& c, const Inputs& in, int n) {
  MotorParams<double> p{kZ0[0], kZ0[1], kZ0[2], kZ0[3], kZ0[4]};
  p.backlash = kZ0[9], p.dead_band = c.dead_band;
  const StribeckParams<double> st{kZ0[7], kZ0[8]};
  MotorSensitivity<N> m;
  m.start(kZ0[5], kZ0[6]);
  for (int k = 0; k < n; ++k)
    rk4SampleSens<N>(p, c.v_s, in.tau[k], in.q[k], in.dq[k], in.q[k + 1], in.dq[k + 1], 1e-3, c.substeps, m,
                     c.stribeck ? &st : nullptr);
  return m;
}

template <int N>
void check(const Case& c) {
  const int n = 250;  // one default shooting segment
  const Inputs in = inputs(n);
  const MotorSensitivity<N> m = runSens<N>(c, in, n);
  // Values: bit for bit those of rk4Sample<double>.
  std::array<double, 10> z0;
  for (int i = 0; i < 10; ++i) z0[static_cast<std::size_t>(i)] = kZ0[i];
  const std::array<double, 2> xd = run(z0, c, in, n);
  EXPECT_EQ(m.x[0], xd[0]);
  EXPECT_EQ(m.x[1], xd[1]);
  // Derivatives: automatic differentiation of the same scheme (rounding differs: 1e-9 relative to
  // the column's largest entry), and central differences (truncation: 1e-4).
  using Jet = ceres::Jet<double, 10>;
  std::array<Jet, 10> zj;
  for (int i = 0; i < 10; ++i) zj[static_cast<std::size_t>(i)] = Jet(kZ0[i], i);
  const std::array<Jet, 2> xj = run(zj, c, in, n);
  for (int d = 0; d < N; ++d) {
    // Direction d of the sensitivities and its entry z of the inputs: b is the last direction.
    const int z = MotorSensitivity<N>::kDeadBand && d == N - 1 ? 9 : d;
    const double scale_th = std::max(std::abs(xj[0].v[z]), 1e-12),
                 scale_w = std::max(std::abs(xj[1].v[z]), 1e-12);
    EXPECT_NEAR(m.sth[static_cast<std::size_t>(d)], xj[0].v[z], 1e-9 * scale_th) << "d theta / dz" << z;
    EXPECT_NEAR(m.sw[static_cast<std::size_t>(d)], xj[1].v[z], 1e-9 * scale_w) << "d theta_dot / dz" << z;
    std::array<double, 10> zp = z0, zm = z0;
    const double hz = 1e-6 * std::max(std::abs(kZ0[z]), 1e-3);
    zp[static_cast<std::size_t>(z)] += hz, zm[static_cast<std::size_t>(z)] -= hz;
    const std::array<double, 2> xp = run(zp, c, in, n), xm = run(zm, c, in, n);
    EXPECT_NEAR(m.sth[static_cast<std::size_t>(d)], (xp[0] - xm[0]) / (2 * hz), 1e-4 * scale_th + 1e-9)
        << "finite difference, d theta / dz" << z;
    EXPECT_NEAR(m.sw[static_cast<std::size_t>(d)], (xp[1] - xm[1]) / (2 * hz), 1e-4 * scale_w + 1e-7)
        << "finite difference, d theta_dot / dz" << z;
  }
}

}  // namespace

TEST(IdentSensitivity, SmoothLawMatchesAutomaticAndFiniteDifferences) { check<7>({0.5, 2, false}); }

TEST(IdentSensitivity, SharpLawMatchesAutomaticAndFiniteDifferences) { check<7>({0.02, 4, false}); }

TEST(IdentSensitivity, StribeckLawMatchesAutomaticAndFiniteDifferences) { check<9>({0.02, 4, true}); }

TEST(IdentSensitivity, SmoothLawWithDeadBandMatchesAutomaticAndFiniteDifferences) {
  check<8>({0.5, 2, false, true});
}

TEST(IdentSensitivity, StribeckLawWithDeadBandMatchesAutomaticAndFiniteDifferences) {
  check<10>({0.02, 4, true, true});
}

// The dead band is exactly the linear spring at b = 0, and a spring without torque inside the band
// (up to the smoothing) away from its corners.
TEST(IdentSensitivity, DeadBandLawLimits) {
  for (const double d : {-4e-3, -1e-3, 0.0, 2e-4, 3e-3}) EXPECT_EQ(deadBand(d, 0.0), d);
  const double b = 3e-3, eps = kDeadBandSmoothing;
  EXPECT_NEAR(deadBand(0.0, b), 0.0, 1e-15);
  EXPECT_NEAR(deadBand(0.5e-3, b), 0.0, eps * eps / 1e-3);          // inside: |phi| ~ eps^2 / distance
  EXPECT_NEAR(deadBand(4e-3, b), 4e-3 - 1.5e-3, eps * eps / 5e-3);  // outside: shifted by b / 2
  EXPECT_NEAR(deadBand(-4e-3, b), -4e-3 + 1.5e-3, eps * eps / 5e-3);
}

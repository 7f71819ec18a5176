// The plant's forces: the push profile, the compliant contact law and the Simbody custom force
// that adds the elastic couplings, the motor-side states, servos, damping, contacts and the push.
#include "plant_impl.hpp"

#include <algorithm>
#include <cmath>

namespace bruce::model {

// ------------------------------------------------------------------------------------------
// Push
double PushParams::pulseStart(double t) const {
  if (count <= 1 || t < start) return start;
  const double k = std::min(std::floor((t - start) / interval), static_cast<double>(count - 1));
  return start + k * interval;
}

Eigen::Vector3d PushParams::forceAt(double t) const {
  if (!enabled) return Eigen::Vector3d::Zero();
  const double t0 = pulseStart(t);
  if (t < t0 || t >= t0 + duration) return Eigen::Vector3d::Zero();
  if (shape == Shape::Rectangular) return force_W;
  return force_W * (M_PI / 2.0) * std::sin(M_PI * (t - t0) / duration);
}

// ------------------------------------------------------------------------------------------
// Contact law
Eigen::Vector3d ContactLaw::force(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const {
  const double d = ground - p.z();
  if (!enabled || d <= 0) return Eigen::Vector3d::Zero();
  const double fn = k * std::pow(d, e) * (1.0 + a * (-v.z()));
  if (fn <= 0) return Eigen::Vector3d::Zero();
  const double s = std::sqrt(v.x() * v.x() + v.y() * v.y() + vs * vs);
  return Eigen::Vector3d(-mu * fn * v.x() / s, -mu * fn * v.y() / s, fn);
}

double ContactLaw::potential(const Eigen::Vector3d& p) const {
  const double d = ground - p.z();
  if (!enabled || d <= 0) return 0.0;
  return k * std::pow(d, e + 1.0) / (e + 1.0);
}

void ContactLaw::derivatives(const Eigen::Vector3d& p, const Eigen::Vector3d& v, Eigen::Vector3d& dfdpz,
                             Eigen::Matrix3d& dfdv) const {
  dfdpz.setZero();
  dfdv.setZero();
  const double d = ground - p.z();
  if (!enabled || d <= 0) return;
  const double ddot = -v.z();
  const double fn = k * std::pow(d, e) * (1.0 + a * ddot);
  if (fn <= 0) return;
  const double dfn_dpz = -e * k * std::pow(d, e - 1.0) * (1.0 + a * ddot);
  const double dfn_dvz = -k * std::pow(d, e) * a;
  const double s2 = v.x() * v.x() + v.y() * v.y() + vs * vs;
  const double s = std::sqrt(s2);
  const Eigen::Vector2d vt(v.x(), v.y());
  const Eigen::Vector2d g = -mu * vt / s;  // f_t = g * fn
  Eigen::Matrix2d dg = -mu * (Eigen::Matrix2d::Identity() / s - vt * vt.transpose() / (s2 * s));
  dfdpz << g.x() * dfn_dpz, g.y() * dfn_dpz, dfn_dpz;
  dfdv.topLeftCorner<2, 2>() = fn * dg;
  dfdv(0, 2) = g.x() * dfn_dvz;
  dfdv(1, 2) = g.y() * dfn_dvz;
  dfdv(2, 2) = dfn_dvz;
}

// ------------------------------------------------------------------------------------------
// Custom force: elastic couplings, motor dynamics (z states), servos, damping, contacts, push.
class BruceForces : public SimTK::Force::Custom::Implementation {
 public:
  explicit BruceForces(Plant::Impl& p) : P(p) {}

  void realizeTopology(SimTK::State& s) const override {
    SimTK::Vector z0(P.nz, 0.0);
    if (P.nz > 0) P.forces.allocateZ(s, z0);
  }

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobilityForces) const override {
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& u = s.getU();
    const SimTK::Vector& z = s.getZ();
    for (const JointInfo& j : P.joints)
      mobilityForces[j.u] +=
          jointForce(P, j, q[j.q], u[j.u], j.elastic >= 0 ? z[P.z_offset + 2 * j.elastic] : 0.0);
    if (P.settle_damping > 0)
      for (int i = 0; i < P.nu; ++i) mobilityForces[i] -= P.settle_damping * u[i];
    if (P.law.enabled) {
      for (const ContactInfo& c : P.contacts) {
        const SimTK::MobilizedBody& b = P.mobod(c.mobod);
        const SimTK::Vec3 p = b.findStationLocationInGround(s, c.station);
        const SimTK::Vec3 v = b.findStationVelocityInGround(s, c.station);
        const Eigen::Vector3d f = P.law.force({p[0], p[1], p[2]}, {v[0], v[1], v[2]});
        if (f.z() > 0) b.applyForceToBodyPoint(s, c.station, SimTK::Vec3(f.x(), f.y(), f.z()), bodyForces);
      }
    }
    if (P.push.enabled) {
      const Eigen::Vector3d f = P.push.forceAt(s.getTime());
      if (f.squaredNorm() > 0)
        P.mobod(P.push_body)
            .applyForceToBodyPoint(s, P.push_station, SimTK::Vec3(f.x(), f.y(), f.z()), bodyForces);
    }
  }

  void realizeAcceleration(const SimTK::State& s) const override {
    if (P.nz == 0) return;
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& z = s.getZ();
    SimTK::Vector& zd = s.updZDot();
    for (const JointInfo& j : P.joints) {
      if (j.elastic < 0) continue;
      const int i = P.z_offset + 2 * j.elastic;
      zd[i] = z[i + 1];
      zd[i + 1] = motorAcceleration(P, j, z[i], z[i + 1], q[j.q]);
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& z = s.getZ();
    double pe = 0;
    for (const JointInfo& j : P.joints) {
      if (j.par.mode == JointMode::Elastic) {
        pe += springEnergy(j.par, z[P.z_offset + 2 * j.elastic] - q[j.q]);
      } else if (j.par.mode == JointMode::Held) {
        const double dq = q[j.q] - j.par.hold_position;
        pe += 0.5 * j.par.hold_kp * dq * dq;
      }
    }
    for (const ContactInfo& c : P.contacts) {
      const SimTK::Vec3 p = P.mobod(c.mobod).findStationLocationInGround(s, c.station);
      pe += P.law.potential({p[0], p[1], p[2]});
    }
    return pe;
  }

  bool dependsOnlyOnPositions() const override { return false; }

 private:
  Plant::Impl& P;
};

SimTK::Force::Custom::Implementation* makeBruceForces(Plant::Impl& P) { return new BruceForces(P); }

}  // namespace bruce::model

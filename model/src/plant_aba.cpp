// Plant: the right-hand side by the articulated-body algorithm on Eigen (Plant::rhsArticulated),
// a fast path beside Simbody's realisation (Plant::rhs). Simbody builds the model: the tree,
// the joint frames and the mass properties are read from the Simbody system once; the forces are
// the plant's own (plant_impl.hpp, the expressions the custom force applies) and gravity.
//
// Featherstone, Rigid Body Dynamics Algorithms (Springer, 2008), sec. 7.3 (articulated-body
// algorithm) and 9.5 (a floating base): spatial vectors in body coordinates about the body
// origin, (angular; linear).
#include "bruce/model/articulated_dynamics.hpp"
#include "plant_impl.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace bruce::model {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Eigen::Matrix3d toE3(const SimTK::Rotation& R) { return toE(R); }

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;  // element-wise: Eigen's comma initialiser is not inlined (a profile's 3 %)
  m(0, 0) = 0;
  m(0, 1) = -v.z();
  m(0, 2) = v.y();
  m(1, 0) = v.z();
  m(1, 1) = 0;
  m(1, 2) = -v.x();
  m(2, 0) = -v.y();
  m(2, 1) = v.x();
  m(2, 2) = 0;
  return m;
}

/// Motion cross product v x m.
Vec6 crossMotion(const Vec6& v, const Vec6& m) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(m.head<3>());
  r.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return r;
}

/// Force cross product v x* f.
Vec6 crossForce(const Vec6& v, const Vec6& f) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  r.tail<3>() = v.head<3>().cross(f.tail<3>());
  return r;
}

/// Plücker transform from parent to body coordinates, X = [E 0; -E r~ E], B's origin at r in the
/// parent, E = R_PB^T; kept as (E, r) and applied block-wise (Featherstone, sec. 2.8), not as a
/// 6 x 6 matrix.
struct Xform {
  Eigen::Matrix3d E;
  Eigen::Vector3d r;
  /// X m (a motion vector from parent to body coordinates).
  Vec6 motion(const Vec6& m) const {
    Vec6 o;
    o.head<3>().noalias() = E * m.head<3>();
    o.tail<3>().noalias() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return o;
  }
  /// X^T f (a force from body to parent coordinates).
  Vec6 forceToParent(const Vec6& f) const {
    Vec6 o;
    const Eigen::Vector3d fl = E.transpose() * f.tail<3>();
    o.head<3>() = E.transpose() * f.head<3>() + r.cross(fl);
    o.tail<3>() = fl;
    return o;
  }
  /// X^T I X of a symmetric spatial inertia I = [A B; B^T C] (body to parent coordinates):
  /// rotated, I' = E^T I E block-wise, then shifted, T^T I' T with T = [1 0; -r~ 1].
  void addInertiaToParent(const Mat6& I, Mat6& out) const {
    const Eigen::Matrix3d ET = E.transpose();
    const Eigen::Matrix3d A = ET * I.topLeftCorner<3, 3>() * E;
    const Eigen::Matrix3d B = ET * I.topRightCorner<3, 3>() * E;
    const Eigen::Matrix3d C = ET * I.bottomRightCorner<3, 3>() * E;
    const Eigen::Matrix3d rx = skew(r);
    const Eigen::Matrix3d Crx = C * rx;
    const Eigen::Matrix3d BrC = B + rx * C;  // top right of the result
    out.topLeftCorner<3, 3>() += A - B * rx + rx * B.transpose() - rx * Crx;
    out.topRightCorner<3, 3>() += BrC;
    out.bottomLeftCorner<3, 3>() += BrC.transpose();
    out.bottomRightCorner<3, 3>() += C;
  }
};

}  // namespace

/// The tree as the articulated-body algorithm reads it (built once from Simbody).
struct ArticulatedModel {
  struct Body {
    int parent = -1;  ///< index into bodies; -1: ground
    bool free = false, weld = false;
    Eigen::Matrix3d R_PF, R_BM;  ///< inboard frame in the parent, outboard frame in the body
    Eigen::Vector3d p_PF, p_BM;
    Mat6 I;             ///< spatial inertia about the body origin, body coordinates
    Eigen::Vector3d c;  ///< mass centre in the body
    double m = 0;
    Vec6 S;  ///< pin: motion subspace in body coordinates
    int q = -1, u = -1;
    int joint = -1;  ///< pin: index into Plant::Impl::joints
  };
  std::vector<Body> bodies;
  // Workspaces.
  std::vector<Eigen::Matrix3d> R;  ///< R_GB
  std::vector<Eigen::Vector3d> p;  ///< B's origin in ground
  std::vector<Xform> X;
  std::vector<Mat6> IA;
  std::vector<Vec6> v, c, a, pA, fx, U;
  std::vector<double> D, uu;
  Eigen::LLT<Mat6> llt;
  std::vector<double> y;  ///< observeArticulated's copy of the Simbody state
  double mass = 0;        ///< sum of the body masses
};

void ArticulatedModelDeleter::operator()(ArticulatedModel* m) const { delete m; }

/// Reads the tree from Simbody; returns null when it holds a mobiliser other than the plant's
/// own (a free or welded root, pins elsewhere), so that rhsArticulated is not offered.
ArticulatedModel* buildArticulatedModel(Plant::Impl& P) {
  auto* A = new ArticulatedModel;
  const int nb = P.matter.getNumBodies();  // including ground
  std::vector<int> pin_of(static_cast<std::size_t>(nb), -1);
  for (std::size_t i = 0; i < P.joints.size(); ++i)
    pin_of[static_cast<std::size_t>(static_cast<int>(P.joints[i].mobod))] = static_cast<int>(i);
  for (int b = 1; b < nb; ++b) {
    const SimTK::MobilizedBody& mb = P.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
    ArticulatedModel::Body B;
    B.parent = static_cast<int>(mb.getParentMobilizedBody().getMobilizedBodyIndex()) - 1;
    const SimTK::Transform& X_PF = mb.getDefaultInboardFrame();
    const SimTK::Transform& X_BM = mb.getDefaultOutboardFrame();
    B.R_PF = toE3(X_PF.R());
    B.p_PF = toE(X_PF.p());
    B.R_BM = toE3(X_BM.R());
    B.p_BM = toE(X_BM.p());
    const SimTK::MassProperties mp = mb.getBodyMassProperties(P.state);
    B.m = mp.getMass();
    B.c = toE(mp.getMassCenter());
    // About the body origin, from the moments and products (as plant_tree.cpp: GCC 12 with the
    // sanitizers reports a false -Warray-bounds inside SimTK's Inertia::toMat33()).
    const SimTK::Vec3 mom = mp.getInertia().getMoments(), prod = mp.getInertia().getProducts();
    Eigen::Matrix3d I3;
    I3 << mom[0], prod[0], prod[1], prod[0], mom[1], prod[2], prod[1], prod[2], mom[2];
    B.I.topLeftCorner<3, 3>() = I3;
    B.I.topRightCorner<3, 3>() = B.m * skew(B.c);
    B.I.bottomLeftCorner<3, 3>() = B.m * skew(B.c).transpose();
    B.I.bottomRightCorner<3, 3>() = B.m * Eigen::Matrix3d::Identity();
    if (mb.getMobilizedBodyIndex() == P.base) {
      const bool identity_frames =
          B.R_PF.isIdentity(0.0) && B.p_PF.isZero(0.0) && B.R_BM.isIdentity(0.0) && B.p_BM.isZero(0.0);
      if (P.params.floating_base) {
        if (!identity_frames || (P.base_nq != 7 && P.base_nq != 6)) {
          delete A;
          return nullptr;
        }
        B.free = true;
      } else {
        if (mb.getNumQ(P.state) != 0) {
          delete A;
          return nullptr;
        }
        B.weld = true;
      }
    } else {
      const int j = pin_of[static_cast<std::size_t>(b)];
      if (j < 0 || mb.getNumQ(P.state) != 1 || mb.getNumU(P.state) != 1) {
        delete A;
        return nullptr;
      }
      B.joint = j;
      B.q = P.joints[static_cast<std::size_t>(j)].q;
      B.u = P.joints[static_cast<std::size_t>(j)].u;
      // Rotation about the common z of F and M, through M's origin.
      const Eigen::Vector3d axis = B.R_BM.col(2);
      B.S.head<3>() = axis;
      B.S.tail<3>() = B.p_BM.cross(axis);
    }
    A->bodies.push_back(B);
  }
  const std::size_t n = A->bodies.size();
  A->R.resize(n);
  A->p.resize(n);
  A->X.resize(n);
  A->IA.resize(n);
  A->v.resize(n);
  A->c.resize(n);
  A->a.resize(n);
  A->pA.resize(n);
  A->fx.resize(n);
  A->U.resize(n);
  A->D.resize(n);
  A->uu.resize(n);
  A->y.resize(static_cast<std::size_t>(P.nq + P.nu + P.nz));
  for (const ArticulatedModel::Body& B : A->bodies) A->mass += B.m;
  return A;
}

/// Pose, spatial velocity (body coordinates) and velocity-product acceleration of body i from
/// q and u, its parent's already done (pass 1 of the articulated-body algorithm; the per-tick
/// observation reads the same kinematics).
static void bodyKinematics(const Plant::Impl& P, ArticulatedModel& A, std::size_t i, const double* q,
                           const double* u) {
  const ArticulatedModel::Body& B = A.bodies[i];
  Eigen::Matrix3d R_PB;
  Eigen::Vector3d p_PB;
  double qdi = 0;
  if (B.free) {
    const int a0 = P.base_q;
    if (P.base_nq == 7) {
      Eigen::Quaterniond quat(q[a0], q[a0 + 1], q[a0 + 2], q[a0 + 3]);
      quat.normalize();
      R_PB = quat.toRotationMatrix();
      p_PB = Eigen::Vector3d(q[a0 + 4], q[a0 + 5], q[a0 + 6]);
    } else {  // body-fixed x-y-z Euler angles
      R_PB = (Eigen::AngleAxisd(q[a0], Eigen::Vector3d::UnitX()) *
              Eigen::AngleAxisd(q[a0 + 1], Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(q[a0 + 2], Eigen::Vector3d::UnitZ()))
                 .toRotationMatrix();
      p_PB = Eigen::Vector3d(q[a0 + 3], q[a0 + 4], q[a0 + 5]);
    }
  } else if (B.weld) {
    R_PB = B.R_PF * B.R_BM.transpose();
    p_PB = B.p_PF - R_PB * B.p_BM;
  } else {
    const double cq = std::cos(q[B.q]), sq = std::sin(q[B.q]);
    Eigen::Matrix3d Rz = Eigen::Matrix3d::Identity();
    Rz(0, 0) = cq;
    Rz(0, 1) = -sq;
    Rz(1, 0) = sq;
    Rz(1, 1) = cq;
    const Eigen::Matrix3d R_PM = B.R_PF * Rz;
    R_PB = R_PM * B.R_BM.transpose();
    p_PB = B.p_PF - R_PB * B.p_BM;
    qdi = u[B.u];
  }
  if (B.parent < 0) {
    A.R[i] = R_PB;
    A.p[i] = p_PB;
  } else {
    const auto pi = static_cast<std::size_t>(B.parent);
    A.R[i] = A.R[pi] * R_PB;
    A.p[i] = A.p[pi] + A.R[pi] * p_PB;
  }
  A.X[i].E = R_PB.transpose();
  A.X[i].r = p_PB;
  if (B.free) {
    const int w0 = P.base_u;
    const Eigen::Matrix3d RT = A.R[i].transpose();
    A.v[i].head<3>() = RT * Eigen::Vector3d(u[w0], u[w0 + 1], u[w0 + 2]);
    A.v[i].tail<3>() = RT * Eigen::Vector3d(u[w0 + 3], u[w0 + 4], u[w0 + 5]);
    A.c[i].setZero();
  } else if (B.weld) {
    A.v[i].setZero();
    A.c[i].setZero();
  } else {
    const Vec6 vJ = B.S * qdi;
    A.v[i] = (B.parent < 0 ? Vec6::Zero() : A.X[i].motion(A.v[static_cast<std::size_t>(B.parent)])) + vJ;
    A.c[i] = crossMotion(A.v[i], vJ);
  }
}

bool Plant::hasArticulatedRhs() const { return impl_->aba != nullptr; }

int Plant::rhsArticulated(double t, const double* y, double* ydot) {
  Impl& P = *impl_;
  if (!P.aba) return rhs(t, y, ydot);
  ArticulatedModel& A = *P.aba;
  const int nq = P.nq, nu = P.nu, n = nq + nu + P.nz;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(y[i])) return 1;
  const double* q = y;
  const double* u = y + nq;
  const double* z = y + nq + nu;  // our z (the plant's z block starts at z_offset 0 of ours)
  double* qd = ydot;
  double* ud = ydot + nq;
  double* zd = ydot + nq + nu;
  const Eigen::Vector3d g(0, 0, -P.params.gravity);
  const double settle = P.settle_damping;
  const std::size_t nb = A.bodies.size();

  // Pass 1, outward: poses, velocities, velocity-product accelerations, external forces.
  for (std::size_t i = 0; i < nb; ++i) {
    const ArticulatedModel::Body& B = A.bodies[i];
    bodyKinematics(P, A, i, q, u);
    // External forces in body coordinates: gravity at the mass centre.
    const Eigen::Matrix3d RT = A.R[i].transpose();
    const Eigen::Vector3d fg = B.m * (RT * g);
    A.fx[i].head<3>() = B.c.cross(fg);
    A.fx[i].tail<3>() = fg;
    A.IA[i] = B.I;
  }
  auto applyAt = [&](int body, const Eigen::Vector3d& station, const Eigen::Vector3d& F_G) {
    const auto bi = static_cast<std::size_t>(body);
    const Eigen::Vector3d f = A.R[bi].transpose() * F_G;
    A.fx[bi].head<3>() += station.cross(f);
    A.fx[bi].tail<3>() += f;
  };
  if (P.law.enabled)
    for (const ContactInfo& ci : P.contacts) {
      const int b = static_cast<int>(ci.mobod) - 1;
      const auto bi = static_cast<std::size_t>(b);
      const Eigen::Vector3d s = toE(ci.station);
      const Eigen::Vector3d pG = A.p[bi] + A.R[bi] * s;
      const Eigen::Vector3d vG = A.R[bi] * (A.v[bi].tail<3>() + A.v[bi].head<3>().cross(s));
      const Eigen::Vector3d f = P.law.force(pG, vG);
      if (f.z() > 0) applyAt(b, s, f);
    }
  if (P.push.enabled) {
    const Eigen::Vector3d f = P.push.forceAt(t);
    if (f.squaredNorm() > 0) applyAt(static_cast<int>(P.push_body) - 1, toE(P.push_station), f);
  }
  for (std::size_t i = 0; i < nb; ++i) A.pA[i] = crossForce(A.v[i], A.bodies[i].I * A.v[i]) - A.fx[i];

  // Pass 2, inward: articulated inertias and bias forces; the joint force tau (the custom
  // force's expression, minus the settle damping) enters u_i = tau_i - S_i^T p^A_i.
  for (std::size_t k = nb; k-- > 0;) {
    const ArticulatedModel::Body& B = A.bodies[k];
    if (B.free || B.weld) continue;
    const JointInfo& j = P.joints[static_cast<std::size_t>(B.joint)];
    double tau = jointForce(P, j, q[j.q], u[j.u], j.elastic >= 0 ? z[P.z_offset + 2 * j.elastic] : 0.0);
    if (settle > 0) tau -= settle * u[j.u];
    A.U[k] = A.IA[k] * B.S;
    A.D[k] = B.S.dot(A.U[k]);
    A.uu[k] = tau - B.S.dot(A.pA[k]);
    if (B.parent < 0) continue;
    const Mat6 Ia = A.IA[k] - A.U[k] * A.U[k].transpose() / A.D[k];
    const Vec6 pa = A.pA[k] + Ia * A.c[k] + A.U[k] * (A.uu[k] / A.D[k]);
    const auto pi = static_cast<std::size_t>(B.parent);
    A.X[k].addInertiaToParent(Ia, A.IA[pi]);
    A.pA[pi] += A.X[k].forceToParent(pa);
  }

  // Pass 3, outward: accelerations.
  for (std::size_t i = 0; i < nb; ++i) {
    const ArticulatedModel::Body& B = A.bodies[i];
    if (B.free) {
      // Root: I^A a = f_tau - p^A, with the base's generalised forces (the settle damping on
      // its angular and origin velocity in ground) as a body-coordinate force.
      const int w0 = P.base_u;
      const Eigen::Matrix3d RT = A.R[i].transpose();
      Vec6 f = -A.pA[i];
      if (settle > 0) {
        f.head<3>() -= settle * (RT * Eigen::Vector3d(u[w0], u[w0 + 1], u[w0 + 2]));
        f.tail<3>() -= settle * (RT * Eigen::Vector3d(u[w0 + 3], u[w0 + 4], u[w0 + 5]));
      }
      A.llt.compute(A.IA[i]);
      A.a[i] = A.llt.solve(f);
      // u = (w, v_origin) in ground: w_dot = R a_w, v_dot = R (a_v + w x v) (the spatial
      // acceleration's linear part is the origin's acceleration minus w x v).
      const Eigen::Vector3d wd = A.R[i] * A.a[i].head<3>();
      const Eigen::Vector3d vd =
          A.R[i] * (A.a[i].tail<3>() + A.v[i].head<3>().cross(Eigen::Vector3d(A.v[i].tail<3>())));
      for (int k = 0; k < 3; ++k) {
        ud[w0 + k] = wd[k];
        ud[w0 + 3 + k] = vd[k];
      }
    } else if (B.weld) {
      A.a[i].setZero();
    } else {
      const Vec6 ap =
          (B.parent < 0 ? Vec6::Zero() : A.X[i].motion(A.a[static_cast<std::size_t>(B.parent)])) + A.c[i];
      const double qdd = (A.uu[i] - A.U[i].dot(ap)) / A.D[i];
      A.a[i] = ap + B.S * qdd;
      ud[B.u] = qdd;
    }
  }

  // q_dot = N(q) u (closed form, as in the Jacobian), the motor states. Every slot first: a free
  // base in Euler-angle mode keeps Simbody's unused seventh q, whose rate is zero (it was left
  // unwritten, so an integrator's uninitialised buffer reached the state).
  for (int i = 0; i < nq; ++i) qd[i] = 0.0;
  for (const JointInfo& j : P.joints) qd[j.q] = u[j.u];
  if (P.base_nq == 7) {
    const int a0 = P.base_q, w0 = P.base_u;
    const double e0 = q[a0] / 2, e1 = q[a0 + 1] / 2, e2 = q[a0 + 2] / 2, e3 = q[a0 + 3] / 2;
    const double w[3] = {u[w0], u[w0 + 1], u[w0 + 2]};
    qd[a0] = -e1 * w[0] - e2 * w[1] - e3 * w[2];
    qd[a0 + 1] = e0 * w[0] + e3 * w[1] - e2 * w[2];
    qd[a0 + 2] = -e3 * w[0] + e0 * w[1] + e1 * w[2];
    qd[a0 + 3] = e2 * w[0] - e1 * w[1] + e0 * w[2];
    for (int k = 0; k < 3; ++k) qd[a0 + 4 + k] = u[w0 + 3 + k];
  } else if (P.base_nq == 6) {
    const int a0 = P.base_q, w0 = P.base_u;
    const double c0 = std::cos(q[a0]), s0 = std::sin(q[a0]), s1 = std::sin(q[a0 + 1]);
    const double oocos1 = 1 / std::cos(q[a0 + 1]);
    const double tt = (s0 * u[w0 + 1] - c0 * u[w0 + 2]) * oocos1;
    qd[a0] = u[w0] + tt * s1;
    qd[a0 + 1] = c0 * u[w0 + 1] + s0 * u[w0 + 2];
    qd[a0 + 2] = -tt;
    for (int k = 0; k < 3; ++k) qd[a0 + 3 + k] = u[w0 + 3 + k];
  }
  for (const JointInfo& j : P.joints) {
    if (j.elastic < 0) continue;
    const int i = P.z_offset + 2 * j.elastic;
    zd[i] = z[i + 1];
    zd[i + 1] = motorAcceleration(P, j, z[i], z[i + 1], q[j.q]);
  }
  return 0;
}

/// The plant's Simbody state y copied into the model's workspace (the per-tick observations read
/// the current state); returns its q.
static const double* copySimbodyState(const Plant::Impl& P, ArticulatedModel& A) {
  const SimTK::Vector& Y = P.state.getY();
  for (int i = 0; i < Y.size(); ++i) A.y[static_cast<std::size_t>(i)] = Y[i];
  return A.y.data();
}

void Plant::observeArticulated(Observation& o) {
  Impl& P = *impl_;
  if (!P.aba) {
    observe(o);
    return;
  }
  ArticulatedModel& A = *P.aba;
  const double* q = copySimbodyState(P, A);
  const double* u = q + P.nq;
  const double* z = u + P.nu;
  const std::size_t nb = A.bodies.size();
  for (std::size_t i = 0; i < nb; ++i) bodyKinematics(P, A, i, q, u);
  o.t = P.state.getTime();
  o.has_dynamics = false;
  // Point velocity in ground of station s (body coordinates) on body i.
  auto stationVelocity = [&](std::size_t i, const Eigen::Vector3d& s) -> Eigen::Vector3d {
    return A.R[i] * (A.v[i].tail<3>() + A.v[i].head<3>().cross(s));
  };
  const auto b0 = static_cast<std::size_t>(static_cast<int>(P.base) - 1);
  o.base_pos_W = A.p[b0];
  o.base_R_W = A.R[b0];
  o.base_quat_W = Eigen::Quaterniond(o.base_R_W);
  o.base_omega_W = A.R[b0] * A.v[b0].head<3>();
  o.base_vel_W = A.R[b0] * A.v[b0].tail<3>();
  Eigen::Vector3d mc = Eigen::Vector3d::Zero(), mv = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < nb; ++i) {
    const ArticulatedModel::Body& B = A.bodies[i];
    mc += B.m * (A.p[i] + A.R[i] * B.c);
    mv += B.m * stationVelocity(i, B.c);
  }
  o.com_W = mc / A.mass;
  o.com_vel_W = mv / A.mass;
  fillJointObservation(P, o, q, u, z);
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
    const auto bi = static_cast<std::size_t>(static_cast<int>(c.mobod) - 1);
    const Eigen::Vector3d s = toE(c.station);
    auto& pk = o.contact_pos_W[static_cast<std::size_t>(k)];
    auto& vk = o.contact_vel_W[static_cast<std::size_t>(k)];
    pk = A.p[bi] + A.R[bi] * s;
    vk = stationVelocity(bi, s);
    o.contact_force_W[static_cast<std::size_t>(k)] = P.law.force(pk, vk);
    // v_k = J_k u: the columns of the joints between the body and the root.
    auto& Jk = o.contact_jacobian[static_cast<std::size_t>(k)];
    Jk.setZero();
    for (int i = static_cast<int>(bi); i >= 0; i = A.bodies[static_cast<std::size_t>(i)].parent) {
      const auto ii = static_cast<std::size_t>(i);
      const ArticulatedModel::Body& B = A.bodies[ii];
      const Eigen::Vector3d r = pk - A.p[ii];  // from the body's origin to the point, ground
      if (B.free) {
        const int w0 = P.base_u;
        // u = (angular velocity, origin velocity) in ground: v = v_o + w x r.
        Jk.block<3, 3>(0, w0) = -skew(r);
        Jk.block<3, 3>(0, w0 + 3).setIdentity();
      } else if (!B.weld) {
        const Eigen::Vector3d w = A.R[ii] * B.S.head<3>();
        Jk.col(B.u) = A.R[ii] * B.S.tail<3>() + w.cross(r);
      }
    }
  }
  o.normal_force_total = 0;
  for (const auto& f : o.contact_force_W) o.normal_force_total += f.z();
  o.zmp_valid = zmpFromContactForces(o.contact_pos_W, o.contact_force_W, o.zmp_W,
                                     0.02 * P.total_mass * P.params.gravity);
}

void observeDynamicsArticulated(Plant& plant, Observation& o) {
  Plant::Impl& P = plant.impl();
  if (!P.aba) {
    plant.observeDynamics(o);
    return;
  }
  ArticulatedModel& A = *P.aba;
  const double* q = copySimbodyState(P, A);
  const double* u = q + P.nq;
  const Eigen::Vector3d g(0, 0, -P.params.gravity);
  const std::size_t nb = A.bodies.size();
  const int w0 = P.base_u;
  // Pass 1, outward (recursive Newton-Euler at u_dot = 0): poses, velocities, the accelerations
  // J_dot u (the free root's: its angular part R^T w_dot = 0, its linear part R^T v_dot - w x v =
  // -w x v, as in rhsArticulated's pass 3), and each body's force I a + v x* I v - f_gravity.
  for (std::size_t i = 0; i < nb; ++i) {
    const ArticulatedModel::Body& B = A.bodies[i];
    bodyKinematics(P, A, i, q, u);
    if (B.free) {
      A.a[i].head<3>().setZero();
      A.a[i].tail<3>() = -A.v[i].head<3>().cross(Eigen::Vector3d(A.v[i].tail<3>()));
    } else if (B.weld) {
      A.a[i].setZero();
    } else {
      A.a[i] =
          (B.parent < 0 ? Vec6::Zero() : A.X[i].motion(A.a[static_cast<std::size_t>(B.parent)])) + A.c[i];
    }
    const Eigen::Vector3d fg = B.m * (A.R[i].transpose() * g);
    Vec6 fgs;
    fgs.head<3>() = B.c.cross(fg);
    fgs.tail<3>() = fg;
    A.pA[i] = B.I * A.a[i] + crossForce(A.v[i], B.I * A.v[i]) - fgs;
    A.IA[i] = B.I;  // becomes the composite inertia in pass 2
  }
  // Pass 2, inward: the bias S^T f of each mobility; forces and composite inertias to the parent.
  // The free root's S maps u = (w, v_origin) in ground to its body-coordinate velocity: diag(R^T, R^T).
  for (std::size_t k = nb; k-- > 0;) {
    const ArticulatedModel::Body& B = A.bodies[k];
    if (B.free) {
      const Eigen::Vector3d fa = A.R[k] * A.pA[k].head<3>(), fl = A.R[k] * A.pA[k].tail<3>();
      for (int c = 0; c < 3; ++c) o.bias[w0 + c] = fa[c], o.bias[w0 + 3 + c] = fl[c];
    } else if (!B.weld) {
      o.bias[B.u] = B.S.dot(A.pA[k]);
    }
    if (B.parent < 0) continue;
    const auto pi = static_cast<std::size_t>(B.parent);
    A.pA[pi] += A.X[k].forceToParent(A.pA[k]);
    A.X[k].addInertiaToParent(A.IA[k], A.IA[pi]);
  }
  // Composite-rigid-body algorithm: column u_i of M from F = Ic_i S_i carried to the root.
  o.mass_matrix.setZero();
  for (std::size_t i = 0; i < nb; ++i) {
    const ArticulatedModel::Body& B = A.bodies[i];
    if (B.free) {
      Mat6 blk;
      const Eigen::Matrix3d& R = A.R[i];
      blk.topLeftCorner<3, 3>() = R * A.IA[i].topLeftCorner<3, 3>() * R.transpose();
      blk.topRightCorner<3, 3>() = R * A.IA[i].topRightCorner<3, 3>() * R.transpose();
      blk.bottomLeftCorner<3, 3>() = blk.topRightCorner<3, 3>().transpose();
      blk.bottomRightCorner<3, 3>() = R * A.IA[i].bottomRightCorner<3, 3>() * R.transpose();
      o.mass_matrix.block<6, 6>(w0, w0) = 0.5 * (blk + blk.transpose());  // exactly symmetric
      continue;
    }
    if (B.weld) continue;
    Vec6 F = A.IA[i] * B.S;
    o.mass_matrix(B.u, B.u) = B.S.dot(F);
    for (std::size_t j = i; A.bodies[j].parent >= 0;) {
      F = A.X[j].forceToParent(F);
      j = static_cast<std::size_t>(A.bodies[j].parent);
      const ArticulatedModel::Body& Bj = A.bodies[j];
      if (Bj.free) {
        const Eigen::Vector3d fa = A.R[j] * F.head<3>(), fl = A.R[j] * F.tail<3>();
        for (int c = 0; c < 3; ++c) {
          o.mass_matrix(B.u, w0 + c) = o.mass_matrix(w0 + c, B.u) = fa[c];
          o.mass_matrix(B.u, w0 + 3 + c) = o.mass_matrix(w0 + 3 + c, B.u) = fl[c];
        }
      } else if (!Bj.weld) {
        o.mass_matrix(B.u, Bj.u) = o.mass_matrix(Bj.u, B.u) = Bj.S.dot(F);
      }
    }
  }
  // J_dot u of each contact station: its acceleration in ground at u_dot = 0,
  // R ((a_lin + a_ang x s) + w x (v_lin + w x s)) in the body's coordinates.
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactInfo& c = P.contacts[static_cast<std::size_t>(k)];
    const auto bi = static_cast<std::size_t>(static_cast<int>(c.mobod) - 1);
    const Eigen::Vector3d s = toE(c.station);
    const Eigen::Vector3d w = A.v[bi].head<3>();
    const Eigen::Vector3d vs = A.v[bi].tail<3>() + w.cross(s);
    o.contact_bias_acc_W[static_cast<std::size_t>(k)] =
        A.R[bi] * (A.a[bi].tail<3>() + A.a[bi].head<3>().cross(s) + w.cross(vs));
  }
  o.has_dynamics = true;
}

}  // namespace bruce::model

// An independent engine on the same robot: MuJoCo (Debian's libmujoco-dev 2.2) builds the rigid
// multibody tree of the project's URDF from a model description written from urdfdom's parse
// (peer/mujoco_model.hpp), not from the plant's Simbody tree, and its mass matrix, bias forces and the sole
// points' Jacobians must equal the plant's at seeded random states.
//
// Coordinates. The plant's floating base is Simbody's Free mobilizer: u = [w_W, v_W], the base
// angular velocity and the velocity of the base origin, both in the world frame; MuJoCo's free joint
// has u' = [v_W, w_B] (linear first, angular in the body frame). With R the base orientation,
// u' = T u, T = [[0, I], [R^T, 0]] on the base block and the identity on the joints, so
//   M = T^T M' T,   bias = T^T bias',   J_k = J'_k T.
// The bias needs no T_dot term: T_dot u = [0, d(R^T)/dt w_W] = [0, -w_B x w_B] = 0. Both engines write
// M u_dot + bias = generalised forces, with bias = Coriolis/centrifugal + gravity.
//
// Tolerance: 1e-9 relative to the largest entry of each quantity. Both sides are exact recursive
// algorithms in double precision over a 22-dof tree: their rounding differs near 1e-14 relative; a
// wrong axis, inertia frame, joint origin, parent or sign is off by 1e-3 or more.
#include "bruce/common/observation.hpp"
#include "bruce/model/plant.hpp"
#include "test_support.hpp"

#include "bruce/peer/mujoco_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace bruce;

namespace {

/// The rigid peer of the URDF, compiled (peer/mujoco_model.hpp writes it from urdfdom's parse).
struct Peer {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::string error;
  Peer(const std::string& urdf_path, const model::PlantParams& params, bool floating) {
    peer::MjcfOptions opt;
    opt.floating = floating;
    m = peer::loadPeer(peer::mjcfFromUrdf(urdf_path, params, opt), test::tempDir("mujoco_peer"), error);
    if (m) d = mj_makeData(m);
  }
  ~Peer() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;
};

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

struct Worst {
  double M = 0, bias = 0, J = 0, pos = 0;  ///< largest relative errors; sole point distance [m]
};

/// The plant (floating or welded base) against the peer at 20 seeded random states.
Worst compareWithPeer(bool floating) {
  model::PlantParams params = model::loadPlantParams(test::plantYaml());
  params.floating_base = floating;
  model::Plant p(test::urdf(), params);
  Peer peer(test::urdf(), params, floating);
  Worst w;
  if (!peer.m) {
    ADD_FAILURE() << peer.error;
    return w;
  }
  const mjModel* m = peer.m;
  mjData* d = peer.d;
  const int nu = p.nu();
  const int nb = floating ? 6 : 0;  // base speeds
  EXPECT_EQ(m->nv, nu);
  EXPECT_EQ(p.floatingBase(), floating);
  if (m->nv != nu) return w;
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, p.totalMass(), 1e-12 * mass);
  EXPECT_EQ(m->njnt - (floating ? 1 : 0), p.numJoints());  // a hinge per revolute joint

  // The plant's joint j <-> MuJoCo's hinge of the same name.
  std::vector<int> mj_q(p.numJoints()), mj_v(p.numJoints());
  for (int j = 0; j < p.numJoints(); ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, p.jointNames()[j].c_str());
    EXPECT_GE(id, 0) << p.jointNames()[j];
    if (id < 0) return w;
    mj_q[j] = m->jnt_qposadr[id];
    mj_v[j] = m->jnt_dofadr[id];
  }
  // The plant's base: Simbody q = [Euler xyz, position], u = [w_W, v_W] (checked below through the
  // base_link pose the plant reports, not assumed).
  EXPECT_EQ(mj_name2id(m, mjOBJ_BODY, "base_link"), 1);

  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Observation obs = p.makeObservation();
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd y = p.state();
    for (int i = 0; i < p.nq(); ++i) y[i] = (i < nb / 2 ? 0.6 : i < nb ? 0.2 : 0.9) * U(rng);
    for (int i = 0; i < nu; ++i) y[p.nq() + i] = 2.0 * U(rng);
    p.setState(y);
    p.observe(obs);
    p.observeDynamics(obs);

    // Base pose from the plant's own report of base_link.
    Eigen::Vector3d base_pos = Eigen::Vector3d::Constant(NAN);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (const auto& lp : p.linkPoses())
      if (lp.name == "base_link") {
        base_pos = lp.position_W;
        R = lp.R_W;
      }
    if (floating) {
      const Eigen::Quaterniond qb(R);
      for (int k = 0; k < 3; ++k) d->qpos[k] = base_pos[k];
      d->qpos[3] = qb.w(), d->qpos[4] = qb.x(), d->qpos[5] = qb.y(), d->qpos[6] = qb.z();
      const Eigen::Vector3d w_W = y.segment<3>(p.nq() + 0), v_W = y.segment<3>(p.nq() + 3);
      const Eigen::Vector3d w_B = R.transpose() * w_W;
      for (int k = 0; k < 3; ++k) d->qvel[k] = v_W[k], d->qvel[3 + k] = w_B[k];
    } else {
      // The welded root: the plant may hang it anywhere, unrotated; MuJoCo has it at the origin.
      EXPECT_LT((R - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    }
    const Eigen::Vector3d offset = floating ? Eigen::Vector3d::Zero() : base_pos;
    for (int j = 0; j < p.numJoints(); ++j) {
      d->qpos[mj_q[j]] = y[p.jointQIndex(j)];
      d->qvel[mj_v[j]] = y[p.nq() + p.jointUIndex(j)];
    }
    mj_forward(m, d);

    // T: u' = T u.
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nu, nu);
    if (floating) {
      T.block<3, 3>(0, 3).setIdentity();
      T.block<3, 3>(3, 0) = R.transpose();
    }
    for (int j = 0; j < p.numJoints(); ++j) T(mj_v[j], p.jointUIndex(j)) = 1.0;
    // The plant's base speeds are [w_W, v_W] at indices 0..5 (asserted: T must be a permutation of
    // the joint speeds for the joint block).
    for (int j = 0; j < p.numJoints(); ++j) EXPECT_GE(p.jointUIndex(j), nb);

    Eigen::MatrixXd Mmj(nu, nu);
    mj_fullM(m, Mmj.data(), d->qM);  // symmetric: row/column order does not matter
    const Eigen::VectorXd bias_mj = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, nu);
    const Eigen::MatrixXd M_from_peer = T.transpose() * Mmj * T;
    const Eigen::VectorXd bias_from_peer = T.transpose() * bias_mj;
    w.M = std::max(w.M, relErr(obs.mass_matrix, M_from_peer));
    w.bias = std::max(w.bias, relErr(obs.bias, bias_from_peer));

    for (int k = 0; k < kNumContacts; ++k) {
      const auto& cp = params.contact.points[k];
      // The contact point in the frame of a body MuJoCo has (the URDF's massless sole frames are
      // welded child bodies there).
      const int body = mj_name2id(m, mjOBJ_BODY, cp.frame.c_str());
      EXPECT_GE(body, 0) << cp.frame;
      if (body < 0) return w;
      const Eigen::Map<const Eigen::Vector3d> xb(d->xpos + 3 * body);
      Eigen::Matrix3d Rb;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) Rb(r, c) = d->xmat[9 * body + 3 * r + c];
      const Eigen::Vector3d point = xb + Rb * cp.position;
      w.pos = std::max(w.pos, (point + offset - obs.contact_pos_W[k]).norm());
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp(3, nu);
      mj_jac(m, d, jacp.data(), nullptr, point.data(), body);
      const Eigen::MatrixXd J_from_peer = Eigen::MatrixXd(jacp) * T;
      w.J = std::max(w.J, relErr(obs.contact_jacobian[k], J_from_peer));
    }
  }
  return w;
}

TEST(MujocoPeer, FloatingRobotAtRandomStates) {
  const Worst w = compareWithPeer(true);
  std::printf(
      "MuJoCo peer, floating base, 20 random states: M %.2e, bias %.2e, sole J %.2e (relative), "
      "sole points %.2e m\n",
      w.M, w.bias, w.J, w.pos);
  EXPECT_LT(w.M, 1e-9);
  EXPECT_LT(w.bias, 1e-9);
  EXPECT_LT(w.J, 1e-9);
  EXPECT_LT(w.pos, 1e-12);
}

TEST(MujocoPeer, HangingRobotAtRandomStates) {
  const Worst w = compareWithPeer(false);
  std::printf(
      "MuJoCo peer, welded base, 20 random states: M %.2e, bias %.2e, sole J %.2e (relative), "
      "sole points %.2e m\n",
      w.M, w.bias, w.J, w.pos);
  EXPECT_LT(w.M, 1e-9);
  EXPECT_LT(w.bias, 1e-9);
  EXPECT_LT(w.J, 1e-9);
  EXPECT_LT(w.pos, 1e-12);
}

}  // namespace

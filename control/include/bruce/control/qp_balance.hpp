#pragma once
// The manufacturer's default balance controller (the paper's "QP-solver" baseline): a whole-body
// QP at every control tick over x = [u_dot_base (6), u_dot_legs (10), F_rt, F_rh, F_lt, F_lh (4 x 3)]
// (28 variables; F_k the world-frame ground force ON the robot at contact k), followed by inverse
// dynamics for the 10 leg torques. docs/qp.md states the problem exactly as coded.
//
//   min_x  sum_i || W_i^(1/2) (A_i x - b_i) ||^2  +  1e-4 |u_dot|^2  +  1e-3 |F|^2
//   tasks: centroidal angular-momentum rate = -Kd_k k                       (weight 1)
//          linear-momentum rate = m (Kp (c_des - c) + Kd (v_des - v))       (weights 50, 50, 100)
//          base angular acceleration = Kp_R log(R_des R^T) - Kd_R omega     (weight 10)
//          stance point accelerations J_k u_dot + J_dot_k u = 0             (weight 1e3)
//   s.t.   M_b u_dot + bias_b = sum_k J_k,b^T F_k      (the 6 floating-base rows)
//          |F_x|, |F_y| <= mu F_z  (pyramid, mu = 0.5)  and  1 <= F_z <= 100 N on stance points,
//          F = 0 on the others.
// The momentum rates come from Newton-Euler about the CoM (exact whenever the base rows hold):
//   l_dot = sum_k F_k - m g e_z,   k_dot = sum_k (p_k - c) x F_k.
// The arm joints (servo-held in the plant) are not QP variables: their accelerations are taken as
// zero; their columns of M drop out, their velocity terms stay in the bias of every row.
// Torques: tau_j = M_j,x u_dot + bias_j - sum_k J_k,j^T F_k for the leg joints, sent to the motors
// with a motor-side damping of the spring rate, - d_m (theta_dot - q_dot) (docs/qp.md).
//
// Solved by default with the Goldfarb-Idnani dual active-set method of control/dense_qp.hpp
// (preallocated at reset(); compute() allocates nothing, tests/test_qp_balance_alloc.cpp). ALGLIB's minqp
// (BLEIC active set warm-started from the previous solution, DENSE-IPM, DENSE-AUL) stays
// selectable as the reference: its minqpoptimize() allocates on every call (31 times per step for
// BLEIC, measured), and tests/test_qp_balance.cpp checks that both give the same torques. ALGLIB stays
// behind a pimpl and its exceptions are caught inside compute(); a failed solve of either holds the
// previous torques.
//
// Example:
//   bruce::control::QpBalance qp;      // the manufacturer's gains
//   sim.setController(&qp);            // needsDynamics() is true
#include "bruce/common/controller.hpp"

#include <Eigen/Core>
#include <array>
#include <memory>

namespace bruce::control {

/// GoldfarbIdnani: control/dense_qp.hpp, preallocated, allocation-free (the default, the
/// control loop's solver). The ALGLIB ones (Debian's libalglib) are the reference it is tested
/// against; they allocate inside every solve.
enum class QpAlgorithm { GoldfarbIdnani, DenseIpm, DenseAul, Bleic };

struct QpBalanceOptions {
  // Tasks (docs/robot.md, the manufacturer's values) -------------------------------------------
  Eigen::Vector3d kd_angular{10, 10, 1};       ///< angular momentum damping [1/s]
  double w_angular = 1.0;                      ///< weight of the angular-momentum-rate task
  Eigen::Vector3d kp_com{50, 50, 100};         ///< CoM stiffness per unit mass [1/s^2]
  Eigen::Vector3d kd_com{10, 10, 10};          ///< CoM damping per unit mass [1/s]
  Eigen::Vector3d w_linear{50, 50, 100};       ///< weights of the linear-momentum-rate task
  Eigen::Vector3d kp_orient{1000, 1000, 200};  ///< base orientation stiffness [1/s^2]
  Eigen::Vector3d kd_orient{50, 50, 20};       ///< base orientation damping [1/s]
  double w_orient = 10.0;                      ///< weight of the orientation task
  double w_contact = 1e3;                      ///< weight of the stance point accelerations
  double reg_acc = 1e-4;                       ///< regularisation on u_dot
  double reg_force = 1e-3;                     ///< regularisation on F
  // Constraints ---------------------------------------------------------------------------
  double mu = 0.5;        ///< friction pyramid coefficient
  double fz_min = 1.0;    ///< [N] on stance points
  double fz_max = 100.0;  ///< [N] on stance points
  // Reference ------------------------------------------------------------------------------
  double com_height = 0.365;  ///< CoM above the mean of the sole points [m]
  // Stance detection: a point is in stance while its measured normal force exceeds stance_force
  // or it is within stance_height of the lowest sole height seen at reset().
  double stance_force = 0.5;    ///< [N]
  double stance_height = 2e-3;  ///< [m]
  // Actuation --------------------------------------------------------------------------------
  double motor_damping = 0.3;  ///< d_m on (theta_dot - q_dot) [N m s/rad]
  // Safety (docs/robot.md): damp and stop when the tilt exceeds this or stance is lost this long.
  double safety_tilt = 0.78539816339744831;  ///< [rad]
  double safety_no_stance = 0.5;             ///< [s]
  double safety_kd = 0.5;                    ///< damping on motor rates when stopped [N m s/rad]
  // Solver ------------------------------------------------------------------------------------
  QpAlgorithm algorithm = QpAlgorithm::GoldfarbIdnani;
  double eps = 1e-6;          ///< ALGLIB stopping tolerance (scaled units)
  double force_scale = 10.0;  ///< variable scale of the forces for ALGLIB [N]
  bool warm_start = true;     ///< ALGLIB: start from the previous solution (Goldfarb-Idnani, a dual
                              ///< method, always starts from the unconstrained minimum)
};

/// What the last compute() did (for tests, logs and benchmarks).
struct QpSolveInfo {
  bool solved = false;            ///< the QP returned a solution (termination type > 0)
  int termination = 0;            ///< ALGLIB termination type, or the DenseQpStatus value
  int iterations = 0;             ///< ALGLIB inner iterations, or active-set changes
  bool stopped = false;           ///< the safety stop is latched (damping only)
  std::array<bool, 4> stance{};   ///< stance flags used
  double base_residual = 0;       ///< |M_b u_dot + bias_b - sum J_k,b^T F_k|_inf [N, N m]
  double friction_violation = 0;  ///< max(0, |F_x| - mu F_z, |F_y| - mu F_z) [N]
  double bound_violation = 0;     ///< max distance of F_z outside [fz_min, fz_max] (stance) or of F from 0
  long failures = 0;              ///< cumulative solves that failed (previous torques held)
};

class QpBalance final : public Controller {
 public:
  explicit QpBalance(const QpBalanceOptions& options = {});
  ~QpBalance() override;
  QpBalance(const QpBalance&) = delete;
  QpBalance& operator=(const QpBalance&) = delete;

  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "qp"; }
  bool needsDynamics() const noexcept override { return true; }
  std::vector<double> saveState() const override;
  void restoreState(const std::vector<double>& state) override;

  /// Build the QP of this tick (tasks, constraints, bounds, warm start) into the workspace
  /// without solving it; compute() = assemble() + solve + inverse dynamics. Pure Eigen, no
  /// allocation. Returns false when the controller is in its safety stop.
  bool assemble(const Observation& obs) noexcept;
  /// The assembled QP: min 1/2 x^T H x + g^T x s.t. C_eq x = d_eq (6 base rows),
  /// C_in x <= 0 (16 pyramid rows), lo <= x <= hi. Rows of constraints() are [C | rhs].
  const Eigen::MatrixXd& hessian() const;
  const Eigen::VectorXd& gradient() const;
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& constraints() const;
  const Eigen::VectorXd& lowerBounds() const;
  const Eigen::VectorXd& upperBounds() const;

  const QpBalanceOptions& options() const { return opt_; }
  const QpSolveInfo& info() const;
  /// The last QP solution x (28: u_dot base 6, u_dot legs 10, F 4 x 3).
  const Eigen::VectorXd& solution() const;
  /// The CoM reference of the last tick [m].
  const Eigen::Vector3d& comReference() const;
  /// The link-side leg torques of the last tick, before motor damping [N m].
  const Eigen::VectorXd& linkTorques() const;
  /// The centroidal momentum [k (about the CoM); l] of the last tick, from M's base rows.
  const Eigen::Matrix<double, 6, 1>& centroidalMomentum() const;

 private:
  struct Impl;
  QpBalanceOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bruce::control

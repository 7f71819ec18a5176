#pragma once
// The BRUCE plant: a Simbody multibody model built from a URDF (urdfdom), with series-elastic leg
// joints whose motor angle and rate are explicit states, held (servo) arm joints, compliant
// toe/heel point contacts on a z-up ground, gravity and a torso push.
//
// State y = [q (nq), u (nu), z (nz)]: Simbody's generalised coordinates and speeds, then, per
// elastic joint in actuator order, (theta, theta_dot). A floating base uses Euler angles
// (body-fixed x-y-z), which never leave their manifold under CVODE; a standing robot is far from
// their singularity (pitch = +-90 deg).
//
// The public interface carries no Simbody types (they stay inside model/).
#include "bruce/common/observation.hpp"
#include "bruce/model/plant_params.hpp"

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace bruce::model {

/// A force on one body at a fixed point: rectangular or half-sine pulse of the same impulse.
struct PushParams {
  bool enabled = false;                                       ///< a Plant has no push until one is set
  std::string link = "base_link";                             ///< body pushed
  Eigen::Vector3d point = Eigen::Vector3d(0.02, 0.0, 0.06);   ///< in that link's frame [m]
  Eigen::Vector3d force_W = Eigen::Vector3d(25.0, 0.0, 0.0);  ///< rectangular amplitude [N]
  double start = 0.0;                                         ///< [s] (simulation time)
  double duration = 0.008;                                    ///< [s]
  enum class Shape { Rectangular, HalfSine } shape = Shape::Rectangular;
  int count = 1;          ///< number of pulses (repeated impacts)
  double interval = 1.0;  ///< [s] start-to-start, when count > 1
  /// Start time of the pulse active or next at t (the last one after the series).
  double pulseStart(double t) const;
  /// Force at time t. The half-sine's peak is pi/2 times force_W, so both shapes carry the
  /// impulse force_W * duration.
  Eigen::Vector3d forceAt(double t) const;
  /// Impulse of one pulse [N s].
  Eigen::Vector3d impulse() const {
    return enabled ? Eigen::Vector3d(force_W * duration) : Eigen::Vector3d::Zero();
  }
};

/// World pose and kinematics of one link (for `bruce inspect`).
struct LinkPose {
  std::string name;
  Eigen::Vector3d position_W;
  Eigen::Matrix3d R_W;
};

class Plant {
 public:
  Plant(const std::string& urdf_path, const PlantParams& params);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // --- Sizes and names -------------------------------------------------------------------
  int nq() const;
  int nu() const;
  int nz() const;
  int stateSize() const { return nq() + nu() + nz(); }
  int numJoints() const;  ///< revolute joints (URDF tree order)
  int numActuators() const;
  const std::vector<std::string>& jointNames() const;
  const std::vector<std::string>& actuatorNames() const;
  int jointIndex(const std::string& name) const;  ///< -1 if absent
  int jointQIndex(int joint) const;               ///< index into q of a joint
  int jointUIndex(int joint) const;               ///< index into u of a joint
  bool floatingBase() const;
  double totalMass() const;
  const PlantParams& params() const;
  const std::string& urdfPath() const;

  // --- State ------------------------------------------------------------------------------
  double time() const;
  void setTime(double t);
  Eigen::VectorXd state() const;  ///< y
  void setState(const Eigen::VectorXd& y);
  /// Put the robot in a pose: joint angles (numJoints, URDF order), base position and
  /// roll-pitch-yaw; velocities zero; motor angles equal to the link angles.
  void setPose(const Eigen::VectorXd& joint_pos, const Eigen::Vector3d& base_pos_W,
               const Eigen::Vector3d& base_rpy);
  /// Base height that puts the lowest contact point at its static penetration (mg/4 per point).
  double standingBaseHeight(const Eigen::VectorXd& joint_pos, const Eigen::Vector3d& base_rpy);
  /// Joint angles of a symmetric stance: legs bent (hip pitch h, knee k, ankle -(h+k)) so that
  /// the CoM is com_height above the soles and above the support centre in x.
  Eigen::VectorXd stancePose(double com_height) const;

  // --- Inputs (held constant until changed: zero-order hold) ------------------------------
  void setMotorTorques(const Eigen::VectorXd& tau);  ///< numActuators [N m], saturated by limits
  const Eigen::VectorXd& motorTorques() const;       ///< after saturation
  void setPush(const PushParams& push);
  /// Extra viscous damping on every generalised speed (N m s/rad or N s/m), zero by default.
  /// Used to settle a robot into its static equilibrium, which it does not change.
  void setSettleDamping(double c);
  double settleDamping() const;
  const PushParams& push() const;

  // --- ODE --------------------------------------------------------------------------------
  /// ydot = f(t, y). Returns 0, or 1 if the state is not finite (a recoverable failure).
  int rhs(double t, const double* y, double* ydot);
  /// The same f(t, y) by the articulated-body algorithm on Eigen (Featherstone), a fast path:
  /// Simbody builds the tree it reads, and tests/test_plant_dynamics.cpp holds it to Simbody's
  /// rhs() (equal to rounding, not bit for bit). Falls back to rhs() when
  /// hasArticulatedRhs() is false (a tree with mobilisers other than a free or welded root and pins).
  int rhsArticulated(double t, const double* y, double* ydot);
  bool hasArticulatedRhs() const;
  /// An approximation of df/dy (column-major, n x n) built from the stiff terms: elastic
  /// couplings, motor dynamics, contact stiffness and friction through the contact Jacobians,
  /// arm servos and link damping, all through M^-1. Good enough for the Newton iteration of an
  /// implicit integrator at a fraction of the cost of difference quotients.
  void approximateJacobian(double t, const double* y, double* J);
  /// States whose rows of approximateJacobian() vanish on their own block: q (q_dot = N u) and
  /// the motor angles (theta_dot = omega). CVODE's linear solver eliminates them.
  std::vector<int> kinematicStates() const;
  /// Absolute-tolerance scale of each state: positions and motor angles 1, speeds and motor rates
  /// 100 (at the 10 ms scale of the sway and the motor loops, a rate error of 100 x atol moves a
  /// position by about atol within one control period).
  double absTolScale(int i) const;

  // --- Measurements ------------------------------------------------------------------------
  /// Everything a controller may see, from the current state. `obs` must come from
  /// makeObservation() (sizes fixed) so that this call allocates nothing.
  void observe(Observation& obs);
  /// The same observation from the articulated-body model's kinematics (Eigen; plant_aba.cpp),
  /// a fast path used by Simulation with the articulated-body RHS: equal to observe() to
  /// rounding (tests/test_plant_articulated_rhs.cpp), not bit for bit. Falls back to
  /// observe() when hasArticulatedRhs() is false. Allocates nothing (obs from makeObservation()).
  void observeArticulated(Observation& obs);
  Observation makeObservation();
  /// Also the mass matrix, bias forces and J_dot u (Observation::has_dynamics); no allocation
  /// once obs came from makeObservation().
  void observeDynamics(Observation& obs);
  /// Kinetic + potential (gravity, springs, contacts, servos) + motor kinetic energy [J].
  double totalEnergy();
  /// Power into the system from motor torques and the push [W].
  double inputPower();
  /// World velocity of the push point (PushParams::point on PushParams::link) [m/s]; zero when
  /// no push was ever set. With forceAt(t) it gives the push port power v^T F.
  Eigen::Vector3d pushPointVelocity();
  Eigen::Vector3d com();
  std::vector<LinkPose> linkPoses();
  /// Mass matrix (nu x nu) at the current state.
  Eigen::MatrixXd massMatrix();
  /// Inverse dynamics of the link side of a fixed-base plant (identification of the link damping):
  /// the joint torques tau = M(q) q_dd + C(q, q_d) q_d + g(q) that produce the accelerations q_dd
  /// at (q, q_d), all in URDF joint order (numJoints). Simbody's
  /// calcResidualForceIgnoringConstraints with gravity as the only applied force: springs,
  /// damping, servos and contacts are not included (they are what the caller balances against).
  /// Sets the plant's q and u (motor states untouched). Throws std::invalid_argument for a
  /// floating base or wrong sizes.
  void inverseDynamics(const Eigen::VectorXd& joint_pos, const Eigen::VectorXd& joint_vel,
                       const Eigen::VectorXd& joint_acc, Eigen::VectorXd& joint_tau);

  // --- Internals for the Simbody integrators (model/ only) --------------------------------
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bruce::model

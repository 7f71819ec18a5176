#pragma once
// PSC: the power-shaping stability law (the paper's (23)-(24), corrected as in docs/theory.md section 4) on
// top of the CF-CIC torque. Docs: docs/psc.md (every choice and what is cancelled).
//
// Storage (the paper's (26), with the choices of docs/psc.md):
//   V = 1/2 u^T M u + 1/2 theta_dot^T J theta_dot + m g (c_z - c_z0) + U_servo
//       + p_vn 1/2 p_E^T K_CM p_E
// u is the full generalised velocity (the floating base's translation is counted once, inside
// M); link gravity is ADDED to V as m g (c_z - c_z0) (not cancelled); U_servo is the potential
// of the held arm servos (a passive element of the plant). Motor torque (23):
//   tau = tau_cic - K_DM theta_dot + tau_psc,   theta_dot^T tau_psc = tau_f
//   tau_f = -[ P_slip + (q_dot - theta_dot)^T K (theta - q) + theta_dot^T tau_cic
//              + p_vn (p_E^T K_CM p_E_dot + p_E^T K_CD p_E) ] - q_dot_a^T K_Dj q_dot_a       (24)
//   P_slip = sum_k v_k^T f_k (every contact's power: zero for fixed feet),
//   p_E_dot = -(c_dot + b (sum_k f_k / m - g e_z)),
// so that with the exact K and no push, at the tick instant,
//   V_dot = -W,  W = q_dot^T N q_dot + theta_dot^T (D + K_DM) theta_dot + q_dot_a^T K_Dj q_dot_a
//                    + p_vn p_E^T K_CD p_E                      (N: link damping + servo damping)
// Allocation: tau_psc = theta_dot tau_f / |theta_dot|^2 (minimum norm). Dead zone: when
// |theta_dot| < dead_zone, tau_psc = 0 and p_vn = 0 (the paper's switch: the DCM storage leaves
// V); the undelivered power is reported. Saturation: |tau_psc| <= max_psc_torque and every motor
// at its limit; the power actually delivered is reported. Nothing is clipped silently: see
// PscStep. compute() allocates nothing (tests/test_psc_law.cpp proves it).
#include "bruce/common/controller.hpp"
#include "bruce/control/cic.hpp"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bruce::control {

/// The controller's OWN model of the series-elastic actuators, in actuator order (filled by
/// the app from a plant.yaml: nominal or identified). Only `stiffness` enters the law; the
/// others are kept for the record (D, N are dissipative and need no cancellation; J appears
/// in V only, whose derivative the law never evaluates) - docs/psc.md.
struct PscActuators {
  Eigen::VectorXd stiffness;      ///< K [N m/rad]
  Eigen::VectorXd motor_damping;  ///< D [N m s/rad]
  Eigen::VectorXd motor_inertia;  ///< J [kg m^2]
  Eigen::VectorXd link_damping;   ///< N [N m s/rad]
  Eigen::VectorXd torque_limit;   ///< [N m], 0 = unlimited
};

/// How tau_psc delivers tau_f (docs/psc.md section 7).
///   MinNorm   the paper's: tau_psc = s theta_dot, s = tau_f / |theta_dot|^2, |tau_psc| <= max_psc_torque,
///             |s| <= max_psc_gain, then the motor limits clip (the default).
///   Headroom  the same power allocated over the motors within a box per motor: |tau_psc,a| <=
///   max_psc_torque,
///             |tau_psc,a| <= max_psc_gain |theta_dot_a| and tau_cic,a - K_DM theta_dot_a + tau_psc,a inside
///             the motor limit; min |tau_psc|^2 subject to theta_dot^T tau_psc = tau_f and the box:
///             tau_psc,a = clamp(lambda theta_dot_a) with the scalar lambda by bisection (a small QP with
///             the limits as constraints; nothing is clipped after it).
///   Tank      an energy tank T (Ferraguti et al. 2013; Kronander and Billard 2016): what the law does not
///             deliver, (delivered - tau_f) dt, is paid from T, which is filled by tank_fill times the
///             dissipation of the controller's model (theta_dot^T (D + K_DM) theta_dot + q_dot^T N q_dot
///             + p_E^T K_CD p_E) and capped at tank_max. The law delivers nothing while T can pay, and
///             brakes (MinNorm, with its limits) only as much as keeps T >= tank_min; the storage is V + T.
///             Sampled data: step k is booked exactly at tick k + 1 from measured differences (PscStep).
///             Dead zone and saturation are flagged only when T cannot pay. p_vn stays 1.
enum class PscFormulation { MinNorm, Headroom, Tank };
/// "min_norm", "headroom", "tank".
const char* pscFormulationName(PscFormulation f) noexcept;

struct PscOptions {
  CicOptions cic;           ///< the nominal torque tau_cic (CF-CIC, paper gains)
  bool nominal_cic = true;  ///< false: tau_cic = 0 (the bare power-shaping law)
  double k_dm = 0.02;       ///< K_DM [N m s/rad], motor damping injected directly
  double k_dj = 0.02;       ///< K_Dj [N m s/rad], link damping demanded through tau_f
  Eigen::Matrix3d k_cm = Eigen::Vector3d(100.0, 150.0, 1000.0).asDiagonal();  ///< K_CM [N/m]
  Eigen::Matrix3d k_cd = Eigen::Vector3d(10.0, 15.0, 100.0).asDiagonal();     ///< K_CD [N/(m s)]
  double dead_zone = 0.02;                                                    ///< eps on |theta_dot| [rad/s]
  double max_psc_torque = 5.0;  ///< cap on |tau_psc| [N m] (counted as saturation)
  /// Gain limit (counted as saturation): tau_psc = s theta_dot is a damping (s < 0) or an
  /// anti-damping (s > 0) along theta_dot; |s| <= max_psc_gain [N m s/rad]. The default 0.36 is
  /// 0.2 J / (1 ms) with BRUCE's J = 0.00182 kg m^2: one 1 kHz period of it changes a motor rate
  /// by at most 20 % of itself (without it, the braking torque |tau_f| / |theta_dot| reverses
  /// the motors within a tick and the loop chatters: docs/psc.md). 0 = off.
  double max_psc_gain = 0.36;
  PscFormulation formulation = PscFormulation::MinNorm;
  double tank_initial = 0.01;  ///< Tank: T at reset() [J]
  double tank_max = 0.05;      ///< Tank: cap on T [J] (what is above it is dropped: extra dissipation)
  double tank_min = 1e-3;      ///< Tank: the law brakes to keep T above this [J] (margin of the look-ahead)
  /// Tank: fraction of the model's dissipation stored in T (< 1: a margin for errors in D and N).
  double tank_fill = 0.5;
  /// Tank: the storage holds the spring energy, V + U_spring + T (docs/psc.md section 11). The booking
  /// of a step is then the held torque's measured work, the DCM storage change and the trapezoid of
  /// the slip and design terms: no model stiffness anywhere in the tank (the spring power is not
  /// cancelled, its energy is stored). false: the paper's V, the springs cancelled with the model's K.
  bool tank_spring_storage = false;
};

/// The formulation names a configuration (controller.psc.formulation) or `verify --formulation` may
/// give: pscFormulationName's three, and "tank_spring": Tank with PscOptions::tank_spring_storage
/// (docs/psc.md section 11).
std::vector<std::string> pscFormulationNames();
/// Sets o.formulation from one of those names, and o.tank_spring_storage for "tank_spring" (the other
/// names leave it as it was: a configuration's tank_spring_storage key keeps its meaning under
/// "tank"). Returns false, o unchanged, for any other name.
bool setPscFormulation(PscOptions& o, const std::string& name);

/// What the last compute() did (for the audit and logs).
struct PscStep {
  double tau_f = 0;             ///< power demanded (24) [W]
  double power_delivered = 0;   ///< theta_dot^T (tau - tau_cic + K_DM theta_dot) actually sent [W]
  double power_saturation = 0;  ///< theta_dot^T (tau_sent - tau_unclipped) [W] (<= 0 typically)
  double p_slip = 0, p_spring = 0, p_nominal = 0, p_dcm = 0, p_cd = 0, p_dj = 0;  ///< terms [W]
  /// The learned compensation's share of p_nominal, theta_dot^T tau_c [W] (CicController::
  /// compensationPower(); zero without one). tau_f cancels it with the rest of p_nominal.
  double p_comp = 0;
  double theta_dot_norm = 0;  ///< |theta_dot| [rad/s]
  bool dead_zone = false;
  bool saturated = false;         ///< |tau_psc| cap or a motor limit was active (Tank: and T could not pay)
  bool limited = false;           ///< a cap or a motor limit was active (the MinNorm meaning of saturated)
  bool p_vn = true;               ///< DCM storage term active
  bool p_vn_switched = false;     ///< p_vn differs from the previous tick
  bool infeasible_force = false;  ///< the CIC's f_cd pulls (fz < 0) or leaves the friction cone
  // Tank (zero otherwise) [J]: the tank at the tick's start; the exact booking of the previous
  // step (what entered V beyond -W over it, known now: PscController::compute), what the tank paid
  // of it and the unpaid rest (flagged as saturation); the fill added for this step, what the cap
  // dropped, and the tank after all of it.
  double tank_before = 0, tank_booked = 0, tank_paid = 0, tank_unpaid = 0, tank_fill = 0, tank_clip = 0,
         tank_after = 0;
};

struct PscCounters {
  long steps = 0, dead_zone = 0, saturated = 0, p_vn_switches = 0, infeasible_force = 0;
  long limited = 0;             ///< steps with a cap or motor limit active (PscStep::limited)
  double energy_demanded = 0;   ///< sum tau_f dt [J]
  double energy_delivered = 0;  ///< sum delivered dt [J]
};

class PscController final : public Controller {
 public:
  PscController(const PscActuators& model, const PscOptions& options = {});
  /// The law around an external CF-CIC (the ILC trainer's, which sets its compensation): `nominal`
  /// must outlive this controller; options.cic is then used only for gravity, the nominal period
  /// and the friction cone of the infeasibility flag.
  PscController(const PscActuators& model, const PscOptions& options, CicController& nominal);
  PscController(const PscController&) = delete;
  PscController& operator=(const PscController&) = delete;
  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "psc"; }
  bool needsDynamics() const noexcept override { return true; }
  std::vector<double> saveState() const override;
  void restoreState(const std::vector<double>& state) override;

  const PscStep& lastStep() const noexcept { return step_; }
  const PscCounters& counters() const noexcept { return counters_; }
  void resetCounters() noexcept { counters_ = {}; }
  const PscOptions& options() const noexcept { return opt_; }
  const PscActuators& model() const noexcept { return model_; }
  const CicController& cic() const noexcept { return *nominal_; }
  CicController& cic() noexcept { return *nominal_; }
  /// Reference height of the gravity storage m g (c_z - c_z0) (the CoM at reset()).
  double gravityReference() const noexcept { return c_z0_; }
  /// The unclipped torque of the last tick [N m].
  const Eigen::VectorXd& unclippedTorque() const noexcept { return tau_cmd_; }
  double tank() const noexcept { return tank_; }  ///< Tank: the energy in the tank [J]

 private:
  PscActuators model_;
  PscOptions opt_;
  CicController cic_;
  CicController* nominal_ = &cic_;  ///< cic_, or the external CF-CIC
  Eigen::VectorXd tau_cic_, tau_cmd_;
  Eigen::VectorXd lo_, hi_, alloc_;  ///< Headroom: the box and the allocation (sized in reset())
  double c_z0_ = 0;
  double tank_ = 0;
  // Tank: the last tick's spring energy, DCM storage [J], trapezoid integrand [W], torque sent (held
  // over the step) and motor angles.
  double u_spring_prev_ = 0, s_dcm_prev_ = 0, g_prev_ = 0;
  Eigen::VectorXd tau_out_, theta_prev_;
  double last_t_ = 0;
  bool first_ = true;
  bool prev_p_vn_ = true;
  PscStep step_;
  PscCounters counters_;
  /// Headroom: alloc_ = the box-constrained allocation of `target` [W]; false if it cannot meet it.
  bool allocateHeadroom(const Observation& obs, double target) noexcept;
};

}  // namespace bruce::control

#pragma once
// scenario/audit.hpp: the numerical Lyapunov-decrease audit of the PSC law (docs/theory.md section 4),
// evaluated from the SIMULATOR's true state and parameters (the controller runs on its own model). Docs:
// docs/psc.md.
//
// Per control step k (t_k -> t_k+1, torques held):
//   V_k  = 1/2 u^T M u + 1/2 theta_dot^T J theta_dot + m g (c_z - c_z0) + U_servo
//          [+ U_spring in passive mode] + p_vn,k 1/2 p_E^T K_CM p_E          (true M, J, K, servos)
//   W_k  = q_dot^T N q_dot + theta_dot^T (D + K_DM) theta_dot + q_dot_a^T K_Dj q_dot_a
//          + p_vn,k p_E^T K_CD p_E                          (true N incl. servo damping, true D)
//   r_k  = (V_k+1 - V_k) + (W_k + W_k+1) dt / 2 - E_ext,k,   both V at the mode p_vn,k
//   E_ext,k = F_push(t_k + dt/2)^T (v_push,k + v_push,k+1) / 2 dt   (the push port energy)
//   R_k  = sum_{j<=k} r_j
// The controller reports the power it could not deliver: e_dz,k (dead zone: -tau_f dt) and
// e_sat,k (saturation: (delivered - demanded) dt). The push also moves the DCM storage, through
// p_E_dot = -(c_dot + b c_ddot) with b F_push / m in c_ddot, which the controller (blind to the
// push) cannot cancel: e_pdcm,k = -p_vn (b / m) p_E^T K_CM F_push dt (p_E averaged over the
// step). rho_k = r_k - e_dz,k - e_sat,k - e_pdcm,k is the unexplained (model-error) residual;
// E_model = sum rho. A p_vn switch at t_k moves V by
// E_jump,k = (p_vn,k - p_vn,k-1) 1/2 p_E^T K_CM p_E. Telescoping:
//   V_N - V_0 = -sum W dt + E_ext + E_push_dcm + E_sat + E_deadzone [+ E_comp] + E_jump + E_model  (by
//   construction of E_model; the trapezoid sum is "sum W dt").
// A step violates when the windowed residual rho_w,k = sum of rho over the last `window` seconds
// exceeds tol_step (a window, not one step: at 1 kHz the trapezoid cannot resolve W of the
// 100-400 Hz link and motor modes, whose per-step quadrature errors alternate in sign and cancel
// within a few periods); the trial when max_k sum_{j<=k} rho_j > tol_trial. A violating step
// whose window holds no flag violates the claim; with a flag in the window, an assumption.
// Results are worded "no violation in N steps at tolerance t", never "proved".
#include "bruce/common/observation.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/model/plant.hpp"

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace bruce::scenario {

/// The law's design quantities (from the controller's configuration, not its model). The gains
/// are the PSC's own options (K_CM [N/m], K_CD [N/(m s)], K_DM, K_Dj [N m s/rad] are read; the
/// other fields are not).
struct AuditDesign {
  bool passive = false;                           ///< no PSC: V also holds the spring energy, no DCM storage
  control::PscOptions gains = noGains();          ///< the law's gains (default: none, the passive audit)
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();  ///< desired DCM [m]
  double b = 0.19;                                ///< LIPM time constant of p = c + b c_dot [s]
  double c_z0 = 0;                                ///< gravity storage reference height [m]
  /// PscOptions with K_CM = K_CD = 0 and K_DM = K_Dj = 0 (no law).
  static control::PscOptions noGains() {
    control::PscOptions o;
    o.k_dm = o.k_dj = 0;
    o.k_cm.setZero();
    o.k_cd.setZero();
    return o;
  }
  /// The design of a PSC controller; call after its reset() (p_d, b and the gravity reference come
  /// from it).
  static AuditDesign of(const control::PscController& c);
};

struct AuditOptions {
  double energy_ref = 4.49e-3;  ///< [J] the push energy |impulse|^2 / (2 m) (0.2 N s on 4.45 kg)
  double tol_trial = 0.01;      ///< max running sum of rho, as a fraction of energy_ref
  double tol_step = 0.01;       ///< windowed rho, as a fraction of energy_ref (docs/theory.md's 1 %)
  double window = 0.02;         ///< [s] window of the step criterion
  double slip_speed = 1e-3;     ///< [m/s] tangential speed of a loaded point that counts as slip
  double slip_min_fz = 1.0;     ///< [N] a point is loaded above this normal force
};

enum AuditFlag : unsigned {
  kFlagDeadZone = 1u,
  kFlagSaturation = 2u,
  kFlagInfeasibleForce = 4u,
  kFlagSlip = 8u,  ///< a contact that does not hold: a loaded point sliding, or a point loading or unloading
  kFlagPvnSwitch = 16u,
  kFlagPush = 32u,
};
inline constexpr int kNumAuditFlags = 6;
/// "dead_zone", "saturation", "infeasible_force", "slip", "p_vn_switch", "push".
const char* auditFlagName(int bit_index);

struct AuditRow {
  double t = 0;  ///< t_k [s]
  double V = 0, W = 0, r = 0, R = 0, rho = 0, R_model = 0;
  double rho_window = 0;      ///< sum of rho over the window ending at this step [J]
  unsigned window_flags = 0;  ///< flags of any step in the window
  double H = 0;               ///< physical energy (Plant::totalEnergy) at t_k [J]
  double P_ext = 0;           ///< push port power over the step [W]
  double e_sat = 0, e_dz = 0, e_jump = 0, e_pdcm = 0;
  /// The learned compensation: its power theta_dot^T tau_c at the tick [W] and the part of its
  /// energy over the step that the law did not cancel [J] (e_comp > 0: it drove V up). The share
  /// is the step's uncancelled fraction of tau_f (1 in the dead zone, 1 - delivered / demanded,
  /// clamped to [0, 1], otherwise), taken out of e_deadzone or e_sat: the sum is unchanged.
  double p_comp = 0, e_comp = 0;
  /// Tank formulation: the tank's energy at t_k and what it paid for the step [J] (the flagged
  /// e_sat / e_dz are then only what it could not pay).
  double tank = 0, e_tank = 0;
  /// The contacts' energy over the step [J]: the trapezoid of P_slip at the two ticks (what the law can
  /// book) and, if the run samples the contacts within the step (sampleContacts()), the finer trapezoid
  /// of the sub-steps (else equal to the first). Their difference is the contact power's quadrature
  /// error, a part of rho that no law acting at the ticks can see.
  double e_slip_tick = 0, e_slip_fine = 0;
  /// The same for the plant's own dissipation in W (link, servo and motor friction: the true-parameter
  /// part of W, without the law's design terms, which the law books with the same trapezoid) [J].
  double e_wphys_tick = 0, e_wphys_fine = 0;
  unsigned flags = 0;
  bool violation = false;
};

struct AuditSummary {
  long steps = 0;
  std::array<long, kNumAuditFlags> flag_steps{};          ///< steps with each flag
  long violations = 0;                                    ///< steps with rho_window > tol_step
  long violations_unflagged = 0;                          ///< of which with no flag (the claim)
  std::array<long, kNumAuditFlags> violations_by_flag{};  ///< of which with each flag
  bool trial_violated = false;                            ///< max R_model > tol_trial
  bool violated = false;
  double tol_step_J = 0, tol_trial_J = 0;
  double max_R = 0, max_R_time = 0;              ///< docs/theory.md's running sum R_k
  double max_R_model = 0, max_R_model_time = 0;  ///< running sum of rho
  double worst_rho = 0, worst_time = 0;          ///< the largest windowed residual, its step's time
  long worst_step = -1;
  double max_step_rho = 0;  ///< the largest single-step rho [J]
  long window_steps = 0;
  unsigned worst_flags = 0;
  double sum_abs_rho = 0;
  // Energy balance V_N - V_0 = -E_diss + E_ext + E_push_dcm + E_sat + E_deadzone + E_jump + E_model
  double V0 = 0, VN = 0, E_diss = 0, E_ext = 0, E_push_dcm = 0, E_sat = 0, E_deadzone = 0, E_jump = 0,
         E_model = 0;
  double H0 = 0, HN = 0;
  // The learned compensation (zero without one): E_comp, its term of the balance (taken out of
  // E_sat and E_deadzone), the positive part of it, the steps where it drove V up, and the
  // energy it pushed through the motors before the law's cancellation (sum p_comp dt).
  double E_comp = 0, E_comp_injected = 0, E_comp_gross = 0;
  long comp_up_steps = 0;
  // Tank formulation: E_tank (paid by the tank, a term of the balance), the tank's lowest and last
  // level, what the dissipation stored in it, and docs/theory.md's R on V + T (W less the stored part).
  double E_tank = 0, tank_min = 0, tank_final = 0, tank_filled = 0, max_R_tank = 0, max_R_tank_time = 0;
  // Outside the law's assumptions: slip (docs/psc.md section 10). The law assumes contacts that hold;
  // a violating step whose window holds a sliding contact (flag slip) is its own class, counted and
  // sized here, never dropped: violations_slip (= violations_by_flag[slip]), its largest windowed
  // residual, the residual and the contacts' energy (tick trapezoid of sum v_k^T f_k) summed over the
  // steps whose window holds the flag, and, if the run sampled the contacts within the steps, the part
  // of that residual that is the contact power's sub-tick variation (fine - tick).
  long violations_slip = 0;
  long slip_window_steps = 0;  ///< steps whose window holds the slip flag (the sums below run over them)
  double worst_rho_slip = 0, worst_rho_slip_time = 0;
  double E_model_slip = 0, E_contact_slip = 0, E_contact_subtick = 0;
  // Inside the assumptions: the violating steps whose window holds no slip flag; violated_inside is the
  // step criterion on them (the trial criterion is not split, trial_violated is the whole run's). For
  // information, the running sum of rho over the steps whose window holds no flag.
  long violations_inside = 0;
  double max_R_model_inside = 0, max_R_model_inside_time = 0;
  bool trial_violated_inside = false, violated_inside = false;
  // With the contacts sampled (sampleContacts()): the step criterion on rho less the sub-tick parts of
  // the contact power and of the plant's dissipation (what a law and an audit at the ticks cannot see).
  bool contacts_sampled = false;
  long violations_subtick_corrected = 0;
  double worst_rho_subtick_corrected = 0;
  std::string verdict;
};

class LyapunovAudit {
 public:
  LyapunovAudit(model::Plant& plant, const AuditDesign& design, const AuditOptions& options = {});
  /// Evaluate at the plant's current state (t_0, before the first step).
  void begin();
  /// After Simulation::step(): the controller's report of the tick that started the step
  /// (PscController::lastStep(); a default PscStep for no PSC); the plant is now at t_k+1. Under the
  /// Tank formulation the row of step k is closed by the report of tick k + 1 (the law books the
  /// step's energy exactly when it knows its end): the last step stays open and is not counted.
  /// `injected` [J] is added to r_k (for negative controls only).
  void afterStep(const control::PscStep& control, double injected = 0.0);
  /// Optional, a measurement: within a control step, at each sub-step the simulator took with the
  /// torques held, sample the truth's contact power (the trapezoid of the samples is the row's
  /// e_slip_fine). Not called: e_slip_fine = e_slip_tick.
  void sampleContacts();
  const std::vector<AuditRow>& rows() const { return rows_; }
  AuditSummary summary() const;
  const AuditDesign& design() const { return design_; }
  const AuditOptions& options() const { return opt_; }

  /// Terms of V and W at the plant's current state (mode-free parts and the p_vn parts).
  struct Terms {
    double t = 0;
    double v_base = 0;  ///< V without the DCM storage [J]
    double s_cm = 0;    ///< 1/2 p_E^T K_CM p_E [J]
    Eigen::Vector3d p_E = Eigen::Vector3d::Zero();
    double w_base = 0;  ///< W without the K_CD term [W]
    double c_cd = 0;    ///< p_E^T K_CD p_E [W]
    double H = 0;
    bool slip = false;
    unsigned loaded = 0;  ///< bit k: contact point k loaded above slip_min_fz
    double w_phys = 0;    ///< the plant's own dissipation in W (true link, servo, motor friction) [W]
    double p_slip = 0;    ///< every contact's power sum v_k^T f_k on the robot [W] (the law's P_slip)
    Eigen::Vector3d push_vel = Eigen::Vector3d::Zero();
    double V(bool p_vn) const { return v_base + (p_vn ? s_cm : 0.0); }
    double W(bool p_vn) const { return w_base + (p_vn ? c_cd : 0.0); }
  };
  Terms evaluate();

 private:
  model::Plant& plant_;
  AuditDesign design_;
  AuditOptions opt_;
  Observation obs_;
  Eigen::VectorXd Mu_;
  struct Held {
    int joint;
    double pos, kp;
  };
  std::vector<Held> held_;
  std::vector<double> joint_damping_;  ///< N per joint (link damping + servo damping)
  Eigen::VectorXd J_, D_, K_;          ///< per actuator (0 for rigid)
  Eigen::VectorXd Fc_, Vc_;            ///< motor Coulomb friction F_c tanh(theta_dot / v_c) (0: none)
  Terms prev_;
  double slip_fine_ = 0, slip_fine_t_ = 0, slip_fine_p_ = 0;  ///< sampleContacts(): the sum, last sample
  double wphys_fine_ = 0, wphys_fine_p_ = 0;
  bool slip_sampled_ = false;
  /// At the plant's current state: sum v_k^T f_k [W] and the true-parameter dissipation [W].
  void samplePowers(const Observation& o, double& p_slip, double& w_phys) const;
  bool prev_mode_ = true;
  bool started_ = false;
  double R_ = 0, R_model_ = 0, R_tank_ = 0;
  long seen_ = 0;  ///< afterStep() calls since begin()
  /// Tank formulation: step k's row waits for the law's exact booking of it at tick k + 1.
  struct Pending {
    bool active = false;
    double dt = 0, e_diss = 0, e_ext = 0, V_next = 0, H_next = 0;
  } pending_;
  AuditRow pending_row_;
  control::PscStep pending_step_;
  void closeTankRow(const control::PscStep& next_tick);
  void finishRow(AuditRow row, double dt, double e_diss, double e_ext, double V_next, double H_next);
  std::vector<double> ring_rho_;
  std::vector<unsigned> ring_flags_;
  std::array<long, kNumAuditFlags> window_flag_count_{};
  double window_sum_ = 0;
  std::vector<double> ring_rho_c_;  ///< rho less the sub-tick parts (contacts sampled)
  double window_sum_c_ = 0, R_model_inside_ = 0;
  long window_steps_ = 0;
  std::vector<AuditRow> rows_;
  AuditSummary sum_;
};

}  // namespace bruce::scenario

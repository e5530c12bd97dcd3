// Active observer (AOB) force controller for one contact row (seed paper section 3;
// equations fixed in docs/design/aob.md).
//
// Plant per row: f_ddot = k_s u, sampled with period h and an input delay 0 <= Td <= h.
// Observer state x = [f, f_dot, u_{k-1}, p] (the delay state u_{k-1} only when Td > 0;
// p is the active state, an input disturbance in the units of u). The Kalman gain is
// time-varying: a Riccati step on the open-loop augmented matrix Phi_r every cycle, with
// R taken from the mean square of the readings' second differences over the last N cycles
// divided by 6 (white noise; blind to the force's own smooth transients, aob.md section 9),
// or (variance_from_readings) the paper's sample variance of the last N readings, floored,
// or fixed.
//
// Internally every matrix is a fixed 4x4 (Eigen::Matrix4d); for Td = 0 the delay slot
// (index 2) is kept identically zero (zero rows/columns in Phi_r, Gam_r, Q, P, L), which
// decouples it exactly. The exposed state/gain vectors have the active dimension
// (4 with a delay state, 3 without).
//
// With q_p = 0 the active state is never excited (P's p row/column stays 0, phat = 0):
// this is the "state feedback + plain Kalman observer" baseline, same class.
//
// Sensor plausibility per cycle (aob.md section 8): a reading that is not finite or beyond
// max_abs_reading is a dropout; the same bit-identical reading stuck_samples times in a row
// is stuck; an innovation beyond the gate is not used for the correction, unless
// gate_accept readings in a row fail it (a real change: the last of them is used). When
// readings return after a dropout or a stuck reading, the command's change per cycle is
// bounded (RECOVERING) until the unbounded command is close. Optional: a bound on the
// normal velocity (v_max) limits u. setAppliedCommand makes the prediction use the input
// that was really applied (anti-windup after the controller's torque limits).
//
// Optional (params.stiffness.enabled): the contact stiffness is estimated on line from the
// readings and v_normal (stiffness_estimator.hpp) and the AOB re-designs itself for it, keeping
// its closed-loop poles (aob.md section 10); while the data do not fit the spring it falls
// back to its nominal model (the constructor's or setModelStiffness's k_s).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "multicontact/force_control/force_controller.hpp"
#include "multicontact/force_control/stiffness_estimator.hpp"

namespace multicontact {

/// Discrete double integrator f_ddot = ks u with input delay Td (0 <= Td <= h).
/// Returns Phi_d (n x n) and Gam_d (n), n = 3 for Td > 0 (state [f, f_dot, u_{k-1}]),
/// n = 2 for Td = 0 (state [f, f_dot]). Closed-form matrix exponential (aob.md sec. 2).
/// Throws std::invalid_argument on h <= 0, ks <= 0, Td outside [0, h], non-finite input.
void aobDiscretize(double h, double ks, double Td, Eigen::MatrixXd& Phi_d, Eigen::VectorXd& Gam_d);

/// Reference gain Lc = [C (I - Phi_d + Gam_d L)^-1 Gam_d]^-1 (C = [1, 0, ...]).
/// Throws std::invalid_argument when the DC gain is singular.
double aobReferenceGain(const Eigen::MatrixXd& Phi_d, const Eigen::VectorXd& Gam_d,
                        const Eigen::VectorXd& L);

struct AobParams {
  double h = 0.002;           ///< servo period [s], > 0
  double ks = 6000.0;         ///< model stiffness [N/m], > 0
  double Td = 0.002;          ///< input delay [s], 0 <= Td <= h (aob.md default: one sample)
  Eigen::VectorXd L;          ///< state feedback, size 3 (Td > 0) or 2 (Td = 0)
  double Lc = std::numeric_limits<double>::quiet_NaN();  ///< reference gain; NaN: computed
  /// Q diagonal [q_f, q_fdot, q_u, q_p]; q_u is ignored when Td = 0. All >= 0.
  /// Default: q_f = 1e-3, q_fdot = q_u = 1e-12 (sources), q_p = 1 (our choice).
  Eigen::Vector4d Q = Eigen::Vector4d(1e-3, 1e-12, 1e-12, 1.0);
  int window = 50;            ///< N, second differences in the variance window, >= 2
  double R_floor = 1e-4;      ///< lower bound on R [N^2], > 0
  double R_init = 1.0;        ///< R used until the window is full (and always if fixed_R) [N^2]
  bool fixed_R = false;       ///< true: R = R_init always (no on-line variance)
  /// true: the paper's estimator, the sample variance of the last N readings (it also sees
  /// the force's own transients, aob.md section 7); false: second differences (section 9).
  bool variance_from_readings = false;

  // --- sensor plausibility (aob.md section 8) ---
  /// Innovation gate on nu^2 / (C P_pred C^T + R_gate), > 0 (inf: off). Default 56.7: a
  /// false-alarm probability of 1e-9 per sample for Gaussian noise whose variance comes
  /// from a 50-sample window (Student t, 49 dof; 7.5 sigma).
  double gate = 56.7;
  /// Lower bound on the R the gate uses [N^2], >= 0: the Kalman S assumes an exact model;
  /// unmodelled dynamics (friction, stiffness mismatch) must not look like sensor faults.
  double gate_floor = 1.0;
  /// This many consecutive readings beyond the gate are a real change (contact made, a
  /// true step, more noise): the last is used, all enter the window. 1..kAobMaxGateAccept.
  int gate_accept = 3;
  /// A bit-identical reading this many times in a row is stuck (0: off, else >= 2).
  int stuck_samples = 10;
  /// |y| beyond this is no reading (dropout) [N], > 0; keeps the variance window finite.
  double max_abs_reading = 1e6;
  /// Bound on the normal velocity in force control [m/s], > 0 (inf: off): u is limited so
  /// that the velocity predicted after the command stays within +-v_max.
  double v_max = std::numeric_limits<double>::infinity();
  /// Time constant [s] with which the velocity bound pulls back, >= h.
  double v_time = 0.01;

  /// On-line stiffness estimation and re-design (aob.md section 10); off by default.
  StiffnessEstimatorParams stiffness;

  // --- command-aware process noise (aob.md section 11); off by default ---
  /// The active-state weight right after a command edge (NaN: off), >= 0: the controller
  /// knows when its command changes, so the observer can be fast for the transient (a large
  /// q_p rejects the friction that the step meets) and quiet for the hold (Q[3], the ripple).
  /// q_p = Q[3] + (q_p_edge - Q[3]) w, w = min(1, |change of f_desired in the cycle| / edge_min)
  /// when that is larger than the decaying w, else w decays as exp(-t / edge_time).
  double q_p_edge = std::numeric_limits<double>::quiet_NaN();
  double edge_time = 0.2;  ///< decay time constant of the raised q_p [s], >= h
  /// The change of f_desired in one cycle that raises q_p in full [N] (NaN: 3 sqrt(R_init), the
  /// designed noise; not the on-line R, which roughness inflates), >= 0; smaller changes in proportion.
  double edge_min = std::numeric_limits<double>::quiet_NaN();

  // --- velocity-aided observer (aob.md section 12); off by default ---
  /// Variance [(m/s)^2] of the contact's normal velocity v_normal (from the joint encoders) as a
  /// second measurement of the observer: v = f_dot / k_s (the spring of eq. 14). NaN: off; > 0.
  /// The force readings alone must infer f_dot and the active state from the force's noisy
  /// curvature, and that estimate's noise is what makes a held force wander (sec. 12); the
  /// encoders see the rate without the force sensor's noise.
  double velocity_variance = std::numeric_limits<double>::quiet_NaN();
  /// The velocity measurement's stiffness k_v (v = f_dot / k_v) from the on-line estimate (aob.md
  /// section 13), separate from the re-design (stiffness.enabled): the design's gains and poles stay
  /// the model's, only the observer's reading of the encoders follows the contact. The estimator runs
  /// (its data guards as in section 10); k_v starts at the nominal k_s and moves toward the estimate
  /// only on a cycle where the regression was updated, trusted and confident (standard deviation <=
  /// velocity_stiffness_confidence x the estimate), low-passed with velocity_stiffness_time of such
  /// cycles, within velocity_stiffness_range x the nominal k_s. Needs velocity_variance.
  bool velocity_stiffness = false;
  double velocity_stiffness_time = 0.2;        ///< low-pass time constant over updated cycles [s], >= h
  double velocity_stiffness_confidence = 0.1;  ///< largest relative standard deviation used, > 0
  /// Bounds of k_v as fractions of the nominal k_s, 0 < [0] <= 1 <= [1].
  Eigen::Vector2d velocity_stiffness_range = Eigen::Vector2d(0.5, 2.0);
};

/// Longest run of gate rejections before a re-initialisation (fixed storage).
constexpr int kAobMaxGateAccept = 16;
/// The innovation gate starts once this many samples entered the variance window after a
/// reset (second differences: the 8th reading; the readings' variance: the 6th):
/// right after it the observer's covariance is the design's Q, not knowledge of the force's
/// rate (a contact that starts loading, e.g. a preloaded spring mount settling, would be
/// rejected as implausible).
constexpr int kAobGateWarmup = 5;

/// Cumulative counts of the plausibility findings since the last reset (diagnostics).
struct AobCounts {
  long dropout = 0;           ///< cycles without a usable reading (not finite / out of range)
  long rejected = 0;          ///< readings rejected by the innovation gate
  long accepted = 0;          ///< readings used after gate_accept rejections in a row
  long stuck = 0;             ///< cycles with a stuck reading
  long recovering = 0;        ///< cycles with a clipped (bounded) correction
  long velocity_limited = 0;  ///< cycles in which v_max limited u
  long redesigned = 0;        ///< re-designs for an estimated stiffness
  long fallbacks = 0;         ///< returns to the nominal model (inconsistent stiffness data)
};

/// 2 % settling time of a critically damped continuous pair: t_s = kAobSettling2Pct / wn
/// (the root of (1 + x) e^-x = 0.02; aob.md section 4). The one definition of the settling
/// time -> gains mapping: multicontact.force_control (Python) uses these.
constexpr double kAobSettling2Pct = 5.8335;
/// A settling time shorter than this many servo periods is rejected.
constexpr int kAobMinSettlingSamples = 10;

/// The closed form of aob.md section 4 (Td = h, double pole z = a = e^{-wn h}, the delay
/// state's pole at 0):
///   L1 = (1 - a)^2 / (ks h^2),  L2 = (1 - a)(5 - a) / (2 ks h),  L3 = 2 (1 - a).
/// Throws std::invalid_argument on non-finite or non-positive inputs.
Eigen::Vector3d aobClosedFormGains(double wn, double ks, double h);

/// AobParams for a 2 % settling time: aobClosedFormGains with wn = kAobSettling2Pct /
/// settling_time. Other pole choices and Td: multicontact.force_control.design_aob
/// (Python), which calls this for the default poles. Throws std::invalid_argument on
/// non-positive inputs or a settling time under kAobMinSettlingSamples servo periods.
AobParams aobDesign(double settling_time, double ks, double h);

/// The design in use (aob.md sec. 2-4 at the model stiffness ks): the padded augmented model
/// (indices 0 f, 1 f_dot, 2 u_{k-1}, zero without a delay state, 3 p) and the gains, Lr = [L, 1]
/// (the delay slot 0 without the delay state). Fixed-size: copied and re-scaled without allocation.
struct AobDiscreteDesign {
  double ks = 0.0;  ///< [N/m]
  double Lc = 0.0;  ///< reference gain
  Eigen::Matrix4d Phi_r = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Gam_r = Eigen::Vector4d::Zero();
  Eigen::Vector4d Lr = Eigen::Vector4d::Zero();
};

/// The AOB's constant description (Pinocchio's Model / Data split, as ControllerModel): the
/// parameters, validated, and what they determine. Changed only by set-up calls
/// (Aob::setNoise, Aob::setModelStiffness).
struct AobModel {
  /// Validates `params` (std::invalid_argument naming the offending one) and builds the design.
  explicit AobModel(const AobParams& params);
  AobParams p;            ///< the parameters: Lc resolved (NaN: computed from L), the estimator's bounds resolved
  bool has_delay = true;  ///< Td > 0: the delay state u_{k-1}
  AobDiscreteDesign design;  ///< at the nominal stiffness p.ks
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();  ///< diag(p.Q), the delay slot zero without the delay state
  double edge_decay = 1.0;  ///< exp(-h / edge_time), the command-aware q_p's decay per cycle
  double k_v_alpha = 0.0;   ///< 1 - exp(-h / velocity_stiffness_time), k_v's low-pass
  StiffnessEstimatorModel est;  ///< the on-line stiffness estimate's (configured from p.stiffness at the nominal p.ks)
};

/// The AOB's per-cycle state (the Data): the observer, the design in use (the model's, or
/// re-designed for an on-line stiffness estimate, aob.md sec. 10), the variance window (sized
/// once from the model), the stiffness estimator and the plausibility state. aobReset and
/// aobUpdate allocate nothing.
struct AobData {
  explicit AobData(const AobModel& model);  ///< at rest (aobReset(model, data, 0))
  AobDiscreteDesign design;  ///< in use
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();  ///< in use: the model's, q_p raised after a command edge
  Eigen::Vector4d x = Eigen::Vector4d::Zero();  ///< observer state
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  ///< a-posteriori covariance
  Eigen::Vector4d K = Eigen::Vector4d::Zero();  ///< last Kalman gain
  double u_prev = 0.0, r_prev = 0.0;  ///< the last command (the applied one after setAppliedCommand), reference
  double R = 1.0;                     ///< R used in the last update [N^2]
  ForceStatus status = ForceStatus::Ok;
  double k_v = 0.0;                   ///< the velocity measurement's stiffness (velocity_stiffness)
  double edge_w = 0.0, fd_prev = 0.0;  ///< command-aware q_p: the raise's weight, the last command
  bool have_fd = false;
  // variance window: second differences of the readings (or the readings) in a ring buffer, and the two
  // readings before
  std::vector<double> buf;
  std::size_t head = 0, count = 0, since_recompute = 0;
  double sumsq = 0.0, y1 = 0.0, y2 = 0.0;
  double mean = 0.0, m2 = 0.0;  // variance_from_readings: running mean and M2 of the readings
  int n_hist = 0;               // readings in y1, y2 (0..2)
  StiffnessEstimatorData est;  ///< the on-line stiffness estimate
  // plausibility (aob.md sec. 8)
  std::uint32_t faults = kSensorPlausible;
  bool limited = false;
  bool missed = false;      // the last cycle(s) had no usable reading
  bool recovering = false;  // corrections clipped to the gate until one fits
  bool have_last_y = false;
  double last_y = 0.0;
  int same_count = 0;       // repeats of last_y (run length - 1)
  int n_pending = 0;        // readings of the current run of gate rejections
  double pending_raw[kAobMaxGateAccept] = {};
  double pending_clamped[kAobMaxGateAccept] = {};
  AobCounts counts;
};

/// The free functions take a data made for that model (AobData(model): its window's size, the delay state).
/// Restart (Aob::reset): xhat = [f_measured, 0, 0, 0], P = Q, u_{k-1} = 0, the window emptied; the
/// design in use is kept, the stiffness estimator restarts from its stiffness.
void aobReset(const AobModel& model, AobData& data, double f_measured);
/// One servo step (Aob::update): steps 1-5 of aob.md sec. 3 with the checks of sec. 8.
ForceStatus aobUpdate(const AobModel& model, AobData& data, double y, double f_desired, double v_normal,
                      double& u);

/// One contact row's AOB as a ForceController: its AobModel and AobData kept in step (as
/// Controller keeps a ControllerModel and its data).
class Aob : public ForceController {
 public:
  /// Validates the parameters (std::invalid_argument naming the offending one), builds
  /// the model, allocates the variance ring buffer, and resets to f = 0.
  explicit Aob(const AobParams& params);

  // --- ForceController -----------------------------------------------------------------
  /// xhat = [f_measured, 0, 0, 0] (at rest, no previous command), P = Q, u_prev = 0,
  /// variance window emptied (R = R_init until it is full again). The model stiffness is
  /// kept; the stiffness estimator restarts from it.
  void reset(double f_measured) override;
  /// Steps 1-5 of aob.md sec. 3 with the plausibility checks of sec. 8. Non-finite or
  /// out-of-range y: predict without correcting, window untouched, MeasurementRejected.
  /// Gated or stuck y: predict without correcting (sensorFaults() says why). Non-finite
  /// f_desired: the previous reference is held, MeasurementRejected. v_normal is used only
  /// by the velocity bound (v_max) and the stiffness estimate (sec. 10; it may re-design the
  /// AOB within this call, allocation-free). u is always finite.
  ForceStatus update(double y, double f_desired, double v_normal, double& u) override;
  double forceEstimate() const override { return data_.x(0); }
  double period() const override { return model_.p.h; }
  /// The next prediction uses u_applied as u_{k-1} (non-finite: ignored).
  void setAppliedCommand(double u_applied) override;
  std::uint32_t sensorFaults() const override { return data_.faults; }
  bool commandLimited() const override { return data_.limited; }

  // --- extra -----------------------------------------------------------------------------
  /// Set the observer's estimate (size dim()) and the previous command u_{k-1}; P -> Q.
  void setState(const Eigen::VectorXd& xhat, double u_prev);

  /// The parameters (Python: a copy; change them with the setters below): the model's, with the nominal
  /// stiffness (the design in use: modelStiffness(), L(), Lc()).
  const AobParams& params() const { return model_.p; }
  const AobModel& model() const { return model_; }
  const AobData& data() const { return data_; }
  /// R_init and fixed_R (validated as in the constructor); R in use follows at once when
  /// fixed or while the window is not full.
  void setNoise(double R_init, bool fixed_R);
  /// New model stiffness: the design is re-scaled to keep the closed-loop poles (L1, L2 and
  /// Lc scale with ks_old / ks, L3 does not: the state [f/ks, f_dot/ks, u] does not depend
  /// on ks). The observer state is kept. Throws std::invalid_argument on a bad ks. The
  /// stiffness estimator (if enabled) re-designs through the same, allocation-free step.
  void setModelStiffness(double ks);
  double modelStiffness() const { return data_.design.ks; }  ///< k_s of the design in use [N/m]
  /// The nominal k_s (constructor / setModelStiffness), the stiffness estimate's fallback.
  double nominalStiffness() const { return model_.p.ks; }
  /// The on-line estimate [N/m] and its standard deviation (NaN when estimation is off).
  double stiffnessEstimate() const;
  double stiffnessStddev() const;
  /// k_v of the velocity measurement v = f_dot / k_v [N/m] (the design's k_s unless velocity_stiffness).
  double velocityStiffness() const { return model_.p.velocity_stiffness ? data_.k_v : data_.design.ks; }
  const StiffnessEstimatorData& stiffnessEstimator() const { return data_.est; }
  const AobCounts& counts() const { return data_.counts; }
  bool recovering() const { return data_.recovering; }  ///< the command's change is being bounded
  int dim() const { return model_.has_delay ? 4 : 3; }  ///< observer state dimension
  bool hasDelayState() const { return model_.has_delay; }

  double forceRate() const { return data_.x(1); }      ///< estimated f_dot [N/s]
  double delayedInput() const { return data_.x(2); }   ///< estimated u_{k-1} (0 if Td = 0)
  double activeState() const { return data_.x(3); }    ///< phat, input disturbance (units of u)
  double R() const { return data_.R; }                 ///< R used in the last update [N^2]
  double lastU() const { return data_.u_prev; }  ///< last command (the applied one after setAppliedCommand)
  double lastReference() const { return data_.r_prev; }
  ForceStatus status() const { return data_.status; }
  double Lc() const { return data_.design.Lc; }
  /// The active-state weight in use (Q[3], raised after a command edge with q_p_edge).
  double activeWeight() const { return data_.Q(3, 3); }
  int windowCount() const { return static_cast<int>(data_.count); }

  Eigen::VectorXd xhat() const;  ///< observer state, size dim()
  Eigen::VectorXd K() const;     ///< last Kalman gain, size dim()
  Eigen::MatrixXd P() const;     ///< a-posteriori covariance, dim() x dim()
  Eigen::VectorXd L() const;     ///< feedback on the plant states (size dim() - 1)
  Eigen::VectorXd Lr() const;    ///< [L, 1]
  Eigen::MatrixXd PhiR() const;  ///< open-loop augmented matrix Phi_r
  Eigen::VectorXd GamR() const;  ///< Gam_r
  Eigen::MatrixXd PhiN() const;  ///< Phi_r - Gam_r L_r

 private:
  Eigen::VectorXd compress(const Eigen::Vector4d& v) const;
  Eigen::MatrixXd compress(const Eigen::Matrix4d& m) const;

  AobModel model_;
  AobData data_;
};

}  // namespace multicontact

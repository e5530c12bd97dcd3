// The multi-contact controller (seed paper Fig. 5): contact force control at the highest
// priority, motion tasks in its dynamically consistent null space, and a lowest-priority
// posture term; on a floating-base robot everything in the support-consistent space of
// rigid supports, realised by the actuated joints alone (docs/design/floating_base.md).
//
// Generalized force (eq. 25 plus the posture term):
//   Gamma = J_c^T F_c + N_c^T J_m^T F_m + N_{c,m}^T (A q_ddot_p + h),
//   q_ddot_p = Kp_p (q_p - q) - Kd_p q_dot,   h = b + g,
// where N_{c,m}^T projects into the null space of both the contacts and the motion tasks,
// so that the posture term moves only the otherwise unassigned degrees of freedom and cannot
// disturb contact forces or tasks; its h holds those degrees of freedom against gravity and
// the velocity terms (F_c and F_m compensate b + g only in their own spaces), so that with
// q_p = q at rest they do not move. With supports every A^-1 becomes P = N_s A^-1 and the
// supports' drift joins the bias (supports.hpp); then tau (one entry per actuated DOF) is
// S^T tau = Gamma + J_s^T lambda with the internal forces chosen in closed form
// (actuation.hpp). Without supports on an all-actuated robot tau = Gamma.
//
// Model/Data split as in Pinocchio (and RobotModel / RobotData):
//  * ControllerModel: the constant description of what is controlled (robot, options,
//    contacts with the geometry they were added with, supports, tasks with their gains,
//    posture gains, the internal-force choice). Changed only by set-up calls.
//  * ControllerData: per-cycle state and workspaces, sized once for the model's maximum
//    rows: per contact its current geometry (sliding contacts) and its force controllers
//    (observers with their own state) with their reset flags (ContactState), task
//    references, the posture reference, the commanded internal force, every intermediate
//    quantity and the torque. ControllerData(model) starts each contact at the geometry it
//    was added with and without force controllers.
// Then the torque limits with priority (torque_limits.hpp: the posture's PD part scaled first,
// then the task commands, then the contact commands; the compensations never) and, latched
// on a request, a failed hold of a lost contact or a lasting sensor fault, the safe stop:
// no force control, no tasks, gravity held and q_ddot = -kd q_dot. Point contacts may have
// a life cycle (contact_lifecycle.hpp: its constants in Contact, its phase in ContactState).
// computeTorques / update (free functions, or the Controller's members) allocate nothing
// and never throw; faults are returned as status bits (status.hpp). Controller keeps a
// model and its data in step; add_* return handles that the setters accept (names too).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "multicontact/actuation.hpp"
#include "multicontact/contact_space.hpp"
#include "multicontact/contacts.hpp"
#include "multicontact/joint_friction.hpp"
#include "multicontact/motion_tasks.hpp"
#include "multicontact/null_space_motion.hpp"
#include "multicontact/status.hpp"
#include "multicontact/supports.hpp"
#include "multicontact/tangential_friction.hpp"
#include "multicontact/torque_limits.hpp"

namespace multicontact {

struct ControllerOptions {
  int max_contact_rows = 0;  ///< workspace size; 0: min(nv, 64)
  int max_task_rows = 0;     ///< workspace size; 0: min(nv, 64)
  int max_support_rows = 0;  ///< workspace size; 0: min(nv, 24)
  RankStrategy contact_rank_strategy = RankStrategy::Damped;
  RankStrategy task_rank_strategy = RankStrategy::Damped;
  double contact_tolerance = 1e-4;  ///< min normalised pivot (sin^2 of the angle between rows)
  double task_tolerance = 1e-4;
  double max_effective_mass = 1e4;     ///< [kg] bound on Lambda along force / point rows
  double max_effective_inertia = 1e3;  ///< [kg m^2] bound along moment, orientation, joint rows
  // --- bounds and the safe stop (issue 10) ---
  /// |q_dot_i| bound where the model gives no velocity limit [rad/s or m/s]; with a model
  /// limit the bound is twice it. Beyond it q_dot_i is clamped to the bound (kInputOutOfRange).
  double max_joint_speed = 100.0;
  /// |f_desired| bound [N or N m]; beyond it the command is clamped (kInputOutOfRange).
  double max_force_command = 1e4;
  /// Safe stop: q_ddot = -safe_stop_damping q_dot with gravity held [1/s].
  double safe_stop_damping = 10.0;
  /// Consecutive cycles with a SensorFault on one contact before the safe stop (0: never).
  int sensor_fault_cycles = 50;
  /// A cycle whose q or q_dot cannot be used (wrong size, not finite, A not positive definite)
  /// holds the last torque for up to this many consecutive cycles (a glitch: the robot has
  /// hardly moved), then gives zero (the motors off; brakes are the robot's business).
  int bad_state_hold_cycles = 10;
};

/// Why the safe stop was entered (bits; ControllerData::safe_stop_reason).
enum SafeStopReason : std::uint32_t {
  kSafeStopRequested = 1u << 0,   ///< Controller::requestSafeStop
  kSafeStopHoldFailed = 1u << 1,  ///< a lost contact kept moving after its hold time
  kSafeStopSensorFault = 1u << 2, ///< a sensor fault lasted sensor_fault_cycles cycles
  kSafeStopApproachFailed = 1u << 3, ///< a guarded approach found no surface within its approach_timeout
};

/// Handles returned by the add_* calls; valid until the item is removed.
struct ContactHandle { int id = -1; };
struct SupportHandle { int id = -1; };
struct TaskHandle { int id = -1; };

/// The constant description of a controller (see above).
struct ControllerModel {
  explicit ControllerModel(std::shared_ptr<const RobotModel> robot, ControllerOptions options = {});
  std::shared_ptr<const RobotModel> robot;
  ControllerOptions options;
  std::vector<Contact> contacts;
  std::vector<Support> supports;
  std::vector<MotionTask> tasks;
  double posture_kp = 0.0, posture_kd = 10.0;
  InternalForceMode internal_forces = InternalForceMode::LeastTangential;
  /// Per actuated DOF (torque order): |tau| limit, +inf: none. Default: the robot file's
  /// effort limits (RobotModel::effortLimit; +inf where it gives none), since the torque
  /// goes to motors; Controller::setTorqueLimits changes them (+inf: off).
  VectorXd torque_limit;
  /// Per velocity index: the |q_dot| bound (ControllerOptions::max_joint_speed).
  VectorXd speed_bound;
  /// Per configuration entry: q beyond [position_lo, position_hi] (the joint limits widened by
  /// 10 % of their range; +-inf for a free-flyer's entries and unbounded joints) is no reading
  /// the robot can give: flagged (kInputOutOfRange), as is a base quaternion off unit norm.
  VectorXd position_lo, position_hi;
  /// Joint friction compensation (joint_friction.hpp; off by default): added to tau as a
  /// compensation term (like h, never scaled by the limits), off in the safe stop.
  bool joint_friction_on = false;
  JointFrictionModel joint_friction;
  /// Tangential friction compensation (tangential_friction.hpp; off by default): J_p^T f_t
  /// per contact in the contact space, a compensation term like joint_friction.
  bool tangential_friction_on = false;
  TangentialFrictionModel tangential_friction;

  int contactRows() const { return activeRows(contacts); }
  int supportRows() const { return activeSupportRows(supports); }
  int taskRows() const { return activeTaskRows(tasks); }
};

/// Everything computed in one cycle, for inspection and logging, and the per-cycle inputs.
struct ControllerData {
  explicit ControllerData(const ControllerModel& model);
  RobotData robot;
  SupportSpace support;
  ContactSpace contact;
  MotionSpace motion;
  ActuationSpace actuation;
  std::vector<ContactState> contacts;     ///< one per model contact: geometry, force controllers
  std::vector<TaskReference> references;  ///< one per model task
  VectorXd q_posture;                     ///< posture reference (nq)
  /// The posture's return after a release (ContactLifecycle::return_time): q_posture follows
  /// q_from + w (q_to - q_from), w = 3 s^2 - 2 s^3, s = cycles period / T, from the cycle the row left.
  struct PostureReturn {
    VectorXd q_from, q_to;  ///< nq: the pose when the released row left, the reference it returns to
    double period = 0.0, T = 0.0;  ///< the released contact's life-cycle period and return_time [s]
    long cycles = -1;       ///< cycles since the row left (-1: no return under way)
  } posture_return;
  VectorXd internal_force_target;         ///< InternalForceMode::Commanded: f_s target (support rows)
  VectorXd Gamma;        ///< the generalized force (nv)
  VectorXd tau;          ///< the torque of the actuated DOF (n_a; = Gamma on an all-actuated robot)
  VectorXd tau_posture;  ///< the posture part of Gamma
  VectorXd w0, y, s, pa, pb;  ///< posture scratch
  VectorXd f_measured, f_desired;  ///< what the force controllers got, per contact-space row
  std::uint32_t status = kOk;
  // --- limits and the safe stop ---
  bool safe_stop = false;              ///< latched until Controller::clearSafeStop
  int bad_state_cycles = 0;            ///< consecutive cycles with an unusable state (tau held)
  std::uint32_t pending_status = kOk;  ///< flags raised between cycles (updateContactGeometry), for the next one
  std::uint32_t safe_stop_reason = 0;  ///< SafeStopReason bits
  TorqueScaling scaling;               ///< the factors the torque limits applied this cycle
  VectorXd qdot_bounded;               ///< q_dot clamped to its bounds (nv scratch)
  VectorXd Gamma_c, Gamma_m, Gamma_p;  ///< nv scratch: the contact-, task-command and posture-PD parts
  VectorXd tau_0, tau_c, tau_m, tau_p, tau_base;  ///< n_a: the parts of tau (torque_limits.hpp)
  // --- joint friction compensation ---
  VectorXd tau_friction;                ///< n_a: the compensation added this cycle
  VectorXd friction_acc;                ///< nv: q_ddot_cmd = A^-1 (Gamma - h - J_c^T f_c_hat)
  VectorXd friction_v, friction_a;      ///< n_a scratch
  VectorXd friction_fd_prev;            ///< last cycle's f_desired (edge_fraction's edges)
  int friction_fd_rows = -1;            ///< its rows (-1: none yet; a changed count is no edge)
  double friction_edge_w = 0.0;         ///< edge_fraction's weight, 1 at an edge, decaying
  // --- tangential friction compensation ---
  std::vector<TangentialFrictionState> tangential;  ///< one per model contact: input, mu_hat, applied f_t
  VectorXd tau_tangential;              ///< n_a: the compensation J_p^T f_t added this cycle
  Eigen::RowVectorXd tangential_row;    ///< nv scratch: f_t^T J_p
};

/// Control law with given f_c^* and f_c_hat, one per row of every active contact (rows out
/// of the contact space are ignored), then the torque limits. Sizes: nq, nv,
/// model.contactRows(). data must have been made for model (ControllerData(model)) and kept
/// in step with it.
std::uint32_t computeTorques(const ControllerModel& model, ControllerData& data,
                             const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                             const Eigen::Ref<const VectorXd>& f_star, const Eigen::Ref<const VectorXd>& f_hat);
/// Full cycle: the life cycles of the managed contacts step (contact_lifecycle.hpp), the
/// force controllers of every contact-space row turn (measured, desired) forces into f_c^*
/// and f_c_hat, then the control law and the torque limits (torque_limits.hpp). f_measured
/// and f_desired have one value per row of every active contact, managed or not, whatever
/// its phase (a managed contact's reading is watched even while it is free); without life
/// cycles that is one per contact-space row, as before. In the safe stop: gravity held,
/// damping only (kSafeStop).
std::uint32_t update(const ControllerModel& model, ControllerData& data,
                     const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                     const Eigen::Ref<const VectorXd>& f_measured, const Eigen::Ref<const VectorXd>& f_desired);

class Controller {
 public:
  explicit Controller(std::shared_ptr<const RobotModel> robot, ControllerOptions options = {});

  const RobotModel& robot() const { return *model_.robot; }
  std::shared_ptr<const RobotModel> robotPtr() const { return model_.robot; }
  const ControllerOptions& options() const { return model_.options; }
  const ControllerModel& model() const { return model_; }
  void setRankStrategy(RankStrategy contact, RankStrategy task);
  void setTolerances(double contact, double task);

  // --- contacts (set-up: may allocate, throws std::invalid_argument) ---------------------
  ContactHandle addContact(const std::string& name, ContactType type, const std::string& link,
                           const Vector3d& point, const Vector3d& normal,
                           const Vector3d& axis1 = Vector3d::UnitX(), const Vector3d& axis2 = Vector3d::UnitY());
  void removeContact(const std::string& name);
  void setContactActive(const std::string& name, bool active);
  /// Move a contact (sliding): new point (link frame), normal and axes (world). Between
  /// cycles; validated, throws on bad geometry.
  void setContactGeometry(int index, const Vector3d& point, const Vector3d& normal,
                          const Vector3d& axis1, const Vector3d& axis2);
  void setContactGeometry(ContactHandle h, const Vector3d& point, const Vector3d& normal,
                          const Vector3d& axis1, const Vector3d& axis2);
  /// The servo loop's form (a geometry estimate every cycle): never throws, allocates nothing. The
  /// normal is normalised and a line / plane contact's moment axes re-orthogonalised against it
  /// (Gram-Schmidt); a point or normal that is not finite, a normal near zero or a bad index keep the
  /// previous geometry and flag the next update (kInputOutOfRange). Returns the flag.
  std::uint32_t updateContactGeometry(int index, const Vector3d& point, const Vector3d& normal) noexcept;
  void setForceController(const std::string& contact, int row, std::shared_ptr<ForceController> fc);
  void setForceController(ContactHandle h, int row, std::shared_ptr<ForceController> fc);
  /// The force controller of a contact's row (null: none); throws on a bad index or row.
  const std::shared_ptr<ForceController>& forceController(int index, int row) const;
  const std::shared_ptr<ForceController>& forceController(ContactHandle h, int row) const;
  /// A contact's current geometry and force controllers (per-cycle state).
  const ContactState& contactState(int index) const;
  const ContactState& contactState(ContactHandle h) const;
  int contactIndex(const std::string& name) const;
  int contactIndex(ContactHandle h) const;
  /// The contacts' constant descriptions (geometry as added); the current geometry and the
  /// force controllers: contactState.
  const std::vector<Contact>& contacts() const { return model_.contacts; }
  int contactRows() const { return model_.contactRows(); }

  // --- rigid supports --------------------------------------------------------------------
  /// A rigid support on `link`: point (link frame), support frame R_link (columns x, y in
  /// the sole, z the normal into the robot, in the link frame), friction mu, smallest normal
  /// force f_min; a plane support needs the sole's half sizes X, Y (the CoP check).
  SupportHandle addSupport(const std::string& name, SupportType type, const std::string& link,
                           const Vector3d& point, const Matrix3d& R_link = Matrix3d::Identity(),
                           double mu = 0.5, double half_x = 0.0, double half_y = 0.0, double f_min = 0.0);
  void removeSupport(const std::string& name);
  void setSupportActive(const std::string& name, bool active);
  int supportIndex(const std::string& name) const;
  int supportIndex(SupportHandle h) const;
  const std::vector<Support>& supports() const { return model_.supports; }
  int supportRows() const { return model_.supportRows(); }
  /// How the internal forces are chosen (actuation.hpp).
  void setInternalForceMode(InternalForceMode mode) { model_.internal_forces = mode; }
  InternalForceMode internalForceMode() const { return model_.internal_forces; }
  /// The commanded support forces (one per active support row, support frames, in J_s
  /// order) whose internal part InternalForceMode::Commanded realises. Between cycles;
  /// sizes checked; set it again after switching supports on or off.
  void setInternalForceTarget(const VectorXd& f_target);
  /// Set-up check at a state: throws std::invalid_argument naming the supports when they
  /// do not restrain the unactuated DOF (the base): the unactuated columns of J_s are not
  /// of full rank (for a free-flyer: the 6 base columns of rank < 6).
  void checkSupports(const Eigen::Ref<const VectorXd>& q);

  // --- motion tasks --------------------------------------------------------------------
  TaskHandle addJointTask(const std::string& name, const std::vector<std::string>& joints,
                          const VectorXd& kp, const VectorXd& kd);
  TaskHandle addPointTask(const std::string& name, const std::string& link, const Vector3d& point,
                          const Matrix3Xd& axes, const VectorXd& kp, const VectorXd& kd);
  TaskHandle addOrientationTask(const std::string& name, const std::string& link, const VectorXd& kp,
                                const VectorXd& kd);
  /// The robot's centre of mass along world axes (one column per row).
  TaskHandle addCenterOfMassTask(const std::string& name, const Matrix3Xd& axes, const VectorXd& kp,
                                 const VectorXd& kd);
  void removeTask(const std::string& name);
  void setTaskActive(const std::string& name, bool active);
  /// Joint/point/CoM tasks: x_d, x_dot_d, x_ddot_d (one value per row). Orientation tasks:
  /// use setOrientationReference. Sizes are checked (throws).
  void setTaskReference(int index, const VectorXd& x_d, const VectorXd& xdot_d, const VectorXd& xddot_d);
  void setTaskReference(TaskHandle h, const VectorXd& x_d, const VectorXd& xdot_d, const VectorXd& xddot_d);
  void setOrientationReference(int index, const Matrix3d& R_d, const Vector3d& w_d, const Vector3d& wdot_d);
  void setOrientationReference(TaskHandle h, const Matrix3d& R_d, const Vector3d& w_d, const Vector3d& wdot_d);
  /// The servo loop's forms (a trajectory's sample every cycle): never throw, allocate nothing. A
  /// bad index, task type or size, or a value that is not finite (R_d not a rotation) keeps the
  /// previous reference and flags the next update (kNonFiniteCommand); returns the flag.
  std::uint32_t updateTaskReference(int index, const Eigen::Ref<const VectorXd>& x_d,
                                    const Eigen::Ref<const VectorXd>& xdot_d,
                                    const Eigen::Ref<const VectorXd>& xddot_d) noexcept;
  std::uint32_t updateOrientationReference(int index, const Matrix3d& R_d, const Vector3d& w_d,
                                           const Vector3d& wdot_d) noexcept;
  void setTaskGains(int index, const VectorXd& kp, const VectorXd& kd);
  void setTaskGains(TaskHandle h, const VectorXd& kp, const VectorXd& kd);
  int taskIndex(const std::string& name) const;
  int taskIndex(TaskHandle h) const;
  const std::vector<MotionTask>& tasks() const { return model_.tasks; }
  const TaskReference& taskReference(int index) const;
  int taskRows() const { return model_.taskRows(); }

  // --- posture (lowest priority) ------------------------------------------------------
  void setPosture(const VectorXd& q_posture, double kp, double kd);
  const VectorXd& posture() const { return data_.q_posture; }
  double postureKp() const { return model_.posture_kp; }
  double postureKd() const { return model_.posture_kd; }

  // --- contact life cycle (contact_lifecycle.hpp; between cycles, throw on bad input) ---
  /// Manage a point contact's life cycle (validated); enabled: the contact starts free, its
  /// row out of the contact space until approach() and a detected touch. Disabled: back
  /// to the paper's set-up (rows in the contact space whenever active).
  void setContactLifecycle(const std::string& contact, const ContactLifecycle& params);
  /// Start a guarded move along the normal at `speed` [m/s] (> 0, <= max_approach_speed),
  /// from free or lost.
  void approach(const std::string& contact, double speed);
  /// Ramp the force down and leave the contact space (loaded, touching); approaching or
  /// lost: free at once; free, releasing: nothing.
  void release(const std::string& contact);
  ContactPhase contactPhase(const std::string& contact) const;
  /// The share of the row's force-control command applied this cycle (contact_lifecycle.hpp:
  /// 1, or a re-contact's ramp a0 + (1 - a0) min(t / recontact_ramp_time, 1)).
  double contactCommandShare(const std::string& contact) const;

  // --- torque limits and the safe stop ---------------------------------------------------
  /// Per actuated DOF |tau| limits (n_a values, > 0, +inf: none). Default: the robot file's.
  void setTorqueLimits(const VectorXd& limits);
  /// Back to the robot file's effort limits (MJCF actuatorfrcrange, URDF effort; +inf where none).
  void useModelTorqueLimits();
  const VectorXd& torqueLimits() const { return model_.torque_limit; }
  /// Joint friction compensation with identified parameters (python/multicontact/friction_id.py):
  /// validated (sizes n_a; throws std::invalid_argument); a fixed-base robot only (with
  /// supports the frictionless acceleration would need the support forces).
  void setJointFriction(const JointFrictionModel& friction);
  void clearJointFriction() { model_.joint_friction_on = false; }
  bool jointFrictionOn() const { return model_.joint_friction_on; }
  const JointFrictionModel& jointFriction() const { return model_.joint_friction; }
  /// Tangential friction compensation (tangential_friction.hpp): validated (throws
  /// std::invalid_argument); a fixed-base robot only (J_p^T f_t on the base is not actuated).
  void setTangentialFriction(const TangentialFrictionModel& friction);
  void clearTangentialFriction() { model_.tangential_friction_on = false; }
  bool tangentialFrictionOn() const { return model_.tangential_friction_on; }
  const TangentialFrictionModel& tangentialFriction() const { return model_.tangential_friction; }
  /// Per cycle, before update: a contact's measured tangential force (world, the force the
  /// robot applies to the environment, as f_c; friction_extraction.hpp). Serves that cycle only;
  /// checked in the cycle (not finite, beyond max_force or not set again: not obeyed, kInputOutOfRange).
  /// Allocation-free; throws only on a bad index, as setContactGeometry.
  void setTangentialForce(int index, const Vector3d& f_t);
  /// A contact's tangential state: the input, the coefficient estimate, the f_t compensated.
  const TangentialFrictionState& tangentialState(int index) const;
  /// Enter the safe stop (latched): gravity held, damping only, within the limits.
  void requestSafeStop();
  /// Leave it: every force controller is reset with its next reading.
  void clearSafeStop();
  bool safeStop() const { return data_.safe_stop; }

  // --- per cycle (allocation-free, never throws) --------------------------------------
  /// Full cycle: the force controllers of every active row turn (measured, desired)
  /// forces into f_c^* and f_c_hat, then computeTorques. Sizes: nq, nv, contactRows().
  std::uint32_t update(const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                       const Eigen::Ref<const VectorXd>& f_measured,
                       const Eigen::Ref<const VectorXd>& f_desired);
  /// Control law with given f_c^* (one per active contact row) and f_c_hat.
  std::uint32_t computeTorques(const Eigen::Ref<const VectorXd>& q,
                               const Eigen::Ref<const VectorXd>& qdot,
                               const Eigen::Ref<const VectorXd>& f_star,
                               const Eigen::Ref<const VectorXd>& f_hat);

  /// The actuated torques (n_a entries, in RobotModel::actuatedDofs() order).
  const VectorXd& torque() const { return data_.tau; }
  /// The generalized force Gamma (nv).
  const VectorXd& generalizedForce() const { return data_.Gamma; }
  const ControllerData& data() const { return data_; }
  ControllerData& data() { return data_; }

 private:
  void checkRowCapacity() const;
  /// Every part with a period of its own (force controllers, life cycles, joint friction) runs
  /// at one servo rate; throws std::invalid_argument naming the two that differ.
  void checkServoPeriods() const;
  int managedContacts() const;
  void checkRows() const;
  TaskHandle addTask(MotionTask t);
  int nextId() { return next_id_++; }

  ControllerModel model_;
  ControllerData data_;
  int next_id_ = 0;
};

}  // namespace multicontact

// Per-cycle status bits of the controller (0 = everything nominal). A per-cycle fault is a
// bit, never an exception; the torque is never NaN.
#pragma once

#include <cstdint>

namespace multicontact {

enum Status : std::uint32_t {
  kOk = 0,
  kNonFiniteState = 1u << 0,      ///< q or q_dot not finite: the last torque held
                                  ///< (ControllerOptions::bad_state_hold_cycles), then zero
  kBadSize = 1u << 1,             ///< an input had the wrong size: force vectors: the safe-stop
                                  ///< law this cycle (gravity held, damping); q or q_dot: as above
  kDynamicsFailed = 1u << 2,      ///< A not positive definite: the last torque held, then zero
  kContactRankDeficient = 1u << 3,///< Lambda_c^-1 ill-conditioned: regularised (see report)
  kTaskRankDeficient = 1u << 4,   ///< Lambda_mc^-1 ill-conditioned: regularised
  kNonFiniteCommand = 1u << 5,    ///< a non-finite f_c^*, f_c_hat or desired force: row zeroed; a
                                  ///< per-cycle task reference not usable: the previous one kept
  kMeasurementRejected = 1u << 6, ///< a force controller rejected a non-finite measurement
  kMissingForceController = 1u << 7, ///< update() on a row without a force controller
  kNonFiniteTorque = 1u << 8,     ///< (defensive) the torque was not finite: b + g instead (or 0)
  kSupportRankDeficient = 1u << 9,///< Lambda_s^-1 ill-conditioned (dependent support rows): damped
  /// The supports do not restrain the unactuated degrees of freedom (the base): the
  /// unactuated columns of J_s are not of full rank (no support, two point feet, ...), so
  /// the unactuated part of the generalized force cannot be produced; tau realises the rest.
  kBaseNotRestrained = 1u << 10,
  kSupportUnilateral = 1u << 11,  ///< a predicted support normal force is below its f_min (pulls)
  kSupportFriction = 1u << 12,    ///< a support's |f_t| / (mu f_n) exceeds 1 (it would slip)
  kSupportCop = 1u << 13,         ///< a plane support's centre of pressure is outside its sole
  kSupportYaw = 1u << 14,         ///< a plane support's yaw moment is outside its wrench cone
  // --- limits, contact life cycle, safe stop (torque_limits.hpp, contact_lifecycle.hpp) ---
  kPostureLimited = 1u << 15,     ///< the posture part was scaled down to keep |tau| within the limits
  kTaskLimited = 1u << 16,        ///< the motion-task part was scaled down (posture already at 0)
  kContactLimited = 1u << 17,     ///< the contact rows' commands f_c^* were scaled down (tasks at 0)
  kTorqueClipped = 1u << 18,      ///< even the compensation alone exceeded a limit: tau clipped
  kNormalVelocityLimit = 1u << 19,///< a force-controlled row moved faster than its bound: damped
  kContactLost = 1u << 20,        ///< a life-cycle contact is lost (out of the contact space, held)
  kSafeStop = 1u << 21,           ///< safe stop (latched): gravity held, damping only
  kInputOutOfRange = 1u << 22,    ///< |q_dot| or a force command beyond its bound: clamped; a measured
                                  ///< tangential force not finite or beyond its bound: not obeyed;
                                  ///< q beyond its joint limits by > 10 % of the range, or a base
                                  ///< quaternion off unit norm: flagged; a per-cycle contact geometry
                                  ///< (updateContactGeometry) not finite: the previous one kept
  kSensorFault = 1u << 23,        ///< a force controller reported a SensorFault on its reading
};

/// The support-feasibility bits (predicted support forces; the dynamics are unchanged).
constexpr std::uint32_t kSupportInfeasible = kSupportUnilateral | kSupportFriction | kSupportCop | kSupportYaw;

/// Every bit with its name, in bit order: the one table for logs, the bindings' Status flags and
/// the support reports' names.
struct StatusName {
  std::uint32_t bit;
  const char* name;
};
inline constexpr StatusName kStatusNames[] = {
    {kNonFiniteState, "NON_FINITE_STATE"},
    {kBadSize, "BAD_SIZE"},
    {kDynamicsFailed, "DYNAMICS_FAILED"},
    {kContactRankDeficient, "CONTACT_RANK_DEFICIENT"},
    {kTaskRankDeficient, "TASK_RANK_DEFICIENT"},
    {kNonFiniteCommand, "NON_FINITE_COMMAND"},
    {kMeasurementRejected, "MEASUREMENT_REJECTED"},
    {kMissingForceController, "MISSING_FORCE_CONTROLLER"},
    {kNonFiniteTorque, "NON_FINITE_TORQUE"},
    {kSupportRankDeficient, "SUPPORT_RANK_DEFICIENT"},
    {kBaseNotRestrained, "BASE_NOT_RESTRAINED"},
    {kSupportUnilateral, "SUPPORT_UNILATERAL"},
    {kSupportFriction, "SUPPORT_FRICTION"},
    {kSupportCop, "SUPPORT_COP"},
    {kSupportYaw, "SUPPORT_YAW"},
    {kPostureLimited, "POSTURE_LIMITED"},
    {kTaskLimited, "TASK_LIMITED"},
    {kContactLimited, "CONTACT_LIMITED"},
    {kTorqueClipped, "TORQUE_CLIPPED"},
    {kNormalVelocityLimit, "NORMAL_VELOCITY_LIMIT"},
    {kContactLost, "CONTACT_LOST"},
    {kSafeStop, "SAFE_STOP"},
    {kInputOutOfRange, "INPUT_OUT_OF_RANGE"},
    {kSensorFault, "SENSOR_FAULT"},
};

}  // namespace multicontact

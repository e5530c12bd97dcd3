// One linear force controller per contact row (seed paper, section 3).
//
// After the contact-space decoupling (eq. 11-13) and the spring model (eq. 14) each
// contact row obeys f_ddot = k_s u (eq. 15), u = f_c,i^* the commanded acceleration
// along that row. A ForceController turns (measured force, desired force, normal
// velocity) into u once per servo cycle, and provides the force estimate f_c_hat used
// in eq. 11. Implementations keep all their state preallocated: update() allocates
// nothing and never throws.
#pragma once

#include <cstdint>

namespace multicontact {

/// Sensor-plausibility findings of a force controller's last update (bit flags, 0 = the
/// reading was plausible). The controller reports them per row (Controller status bits).
enum SensorFault : std::uint32_t {
  kSensorPlausible = 0,
  kSensorDropout = 1u << 0,     ///< no reading (not finite, or beyond the sensor's range): predicted without correcting
  kSensorInnovation = 1u << 1,  ///< the innovation failed the gate: not used for correction
  kSensorStuck = 1u << 2,       ///< the reading has not changed for longer than noise allows
  kSensorRecovering = 1u << 3,  ///< readings returned after a dropout: correction bounded
};

/// Per-cycle outcome of a force controller.
enum class ForceStatus {
  Ok = 0,
  MeasurementRejected = 1,  ///< y was NaN/inf: predicted without correcting, u kept finite
};

class ForceController {
 public:
  virtual ~ForceController() = default;

  /// Restart the controller (force control of the contact switched on).
  /// `f_measured` initialises the force estimate (ignored when not finite).
  virtual void reset(double f_measured) = 0;

  /// One servo step: consume the measured force `y` [N] (or N m for a moment row),
  /// the desired force `f_desired` and the velocity along the row `v_normal`
  /// (m/s or rad/s); write the commanded acceleration u = f_c^* into `u`.
  virtual ForceStatus update(double y, double f_desired, double v_normal, double& u) = 0;

  /// The force estimate f_c_hat for eq. 11 (observer estimate, or last valid measurement).
  virtual double forceEstimate() const = 0;

  /// Anti-windup: the command actually applied this cycle after the controller's torque
  /// limits, u_applied = s u with 0 <= s <= 1 (called after update() only when the command
  /// was limited). The controller's state that remembers the applied input (the AOB's
  /// delayed-input and active states, the PI integral) must follow u_applied, not u.
  virtual void setAppliedCommand(double u_applied) { (void)u_applied; }

  /// SensorFault bits of the last update (0: the reading was plausible).
  virtual std::uint32_t sensorFaults() const { return kSensorPlausible; }

  /// True when the last update limited its own command (e.g. the AOB's normal-velocity bound).
  virtual bool commandLimited() const { return false; }

  /// The servo period [s] its design assumes (0: none); the Controller refuses parts that differ.
  virtual double period() const { return 0.0; }
};

}  // namespace multicontact

// One linear force controller per contact row (seed paper, section 3).
//
// After the contact-space decoupling (eq. 11-13) and the spring model (eq. 14) each
// contact row obeys f_ddot = k_s u (eq. 15), u = f_c,i^* the commanded acceleration
// along that row. A ForceController turns (measured force, desired force, normal
// velocity) into u once per servo cycle, and provides the force estimate f_c_hat used
// in eq. 11. Implementations keep all their state preallocated: update() allocates
// nothing and never throws.
#pragma once

namespace multicontact {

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
};

}  // namespace multicontact

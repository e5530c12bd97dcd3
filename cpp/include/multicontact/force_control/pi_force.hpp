// PI force control with velocity damping along the contact normal (seed paper section 3,
// the baseline it argues against; aob.md section 6):
//     u = kp e + ki int(e) - kv v_n,   e = f_desired - y,
// integral by the rectangle rule: I_k = I_{k-1} + h e_k (then u uses I_k).
// Closed loop with f_ddot = ks u and ks v_n = f_dot: s^3 + kv s^2 + ks kp s + ks ki.
#pragma once

#include "multicontact/force_control/force_controller.hpp"

namespace multicontact {

struct PiForceParams {
  double kp = 0.0;   ///< proportional gain [(m/s^2)/N], >= 0
  double ki = 0.0;   ///< integral gain [(m/s^2)/(N s)], >= 0
  double kv = 0.0;   ///< velocity damping [1/s], >= 0
  double h = 0.002;  ///< servo period [s], > 0
};

class PiForceController : public ForceController {
 public:
  /// Throws std::invalid_argument naming the parameter (negative/non-finite gain, h <= 0).
  explicit PiForceController(const PiForceParams& params);

  /// Integral and error cleared; the force estimate set to f_measured (if finite).
  void reset(double f_measured) override;
  /// Non-finite y or f_desired: the last valid error and the integral are held (no
  /// integration), MeasurementRejected. Non-finite v_normal: the last valid one is used,
  /// MeasurementRejected. u is always finite.
  ForceStatus update(double y, double f_desired, double v_normal, double& u) override;
  /// Last valid measurement.
  double forceEstimate() const override { return f_last_; }

  const PiForceParams& params() const { return p_; }
  double integral() const { return integral_; }
  double error() const { return e_last_; }
  double lastU() const { return u_last_; }
  ForceStatus status() const { return status_; }

 private:
  PiForceParams p_;
  double f_last_ = 0.0, e_last_ = 0.0, integral_ = 0.0, v_last_ = 0.0, u_last_ = 0.0;
  ForceStatus status_ = ForceStatus::Ok;
};

}  // namespace multicontact

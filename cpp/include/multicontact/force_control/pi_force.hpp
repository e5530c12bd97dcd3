// PI force control with velocity damping along the contact normal (seed paper section 3,
// the baseline it argues against; aob.md section 6):
//     u = kp e + ki int(e) - kv v_n,   e = f_desired - y,
// integral by the rectangle rule: I_k = I_{k-1} + h e_k (then u uses I_k).
// Closed loop with f_ddot = ks u and ks v_n = f_dot: s^3 + kv s^2 + ks kp s + ks ki.
// Anti-windup by conditional integration: when the applied command was limited
// (setAppliedCommand), this cycle's integration is undone if it pushed u further into
// the limit. Plausibility: a dropout (not finite / beyond max_abs_reading) holds the error
// and the integral; a stuck reading (bit-identical) is not integrated. There is no innovation gate:
// PI has no model that predicts the reading.
#pragma once

#include "multicontact/force_control/force_controller.hpp"

namespace multicontact {

struct PiForceParams {
  double kp = 0.0;   ///< proportional gain [(m/s^2)/N], >= 0
  double ki = 0.0;   ///< integral gain [(m/s^2)/(N s)], >= 0
  double kv = 0.0;   ///< velocity damping [1/s], >= 0
  double h = 0.002;  ///< servo period [s], > 0
  int stuck_samples = 10;          ///< bit-identical readings in a row that are stuck (0: off, else >= 2)
  double max_abs_reading = 1e6;    ///< |y| beyond this is no reading (dropout) [N], > 0
};

class PiForceController : public ForceController {
 public:
  /// Throws std::invalid_argument naming the parameter (negative/non-finite gain, h <= 0).
  explicit PiForceController(const PiForceParams& params);

  /// Integral and error cleared; the force estimate set to f_measured (if finite).
  void reset(double f_measured) override;
  /// Non-finite or out-of-range y, or non-finite f_desired: the last valid error and the
  /// integral are held (no integration), MeasurementRejected. A stuck y (kSensorStuck):
  /// the error uses it but is not integrated. Non-finite v_normal: the last valid one is used, MeasurementRejected.
  /// u is always finite.
  ForceStatus update(double y, double f_desired, double v_normal, double& u) override;
  /// Last valid measurement.
  double forceEstimate() const override { return f_last_; }
  double period() const override { return p_.h; }
  /// Conditional integration: undo this cycle's integration step if it drove u further
  /// in the direction the limit cut (non-finite: ignored).
  void setAppliedCommand(double u_applied) override;
  std::uint32_t sensorFaults() const override { return faults_; }

  /// The parameters in use (Python: a copy; change gains with setGains).
  const PiForceParams& params() const { return p_; }
  /// New gains, validated as in the constructor; the integral is kept.
  void setGains(double kp, double ki, double kv);
  double integral() const { return integral_; }
  double error() const { return e_last_; }
  double lastU() const { return u_last_; }  ///< last command (the applied one after setAppliedCommand)
  ForceStatus status() const { return status_; }

 private:
  PiForceParams p_;
  double f_last_ = 0.0, e_last_ = 0.0, integral_ = 0.0, v_last_ = 0.0, u_last_ = 0.0;
  double step_ = 0.0;  // this cycle's integration increment (undone by setAppliedCommand)
  double last_y_ = 0.0;
  bool have_last_y_ = false;
  int same_count_ = 0;
  std::uint32_t faults_ = kSensorPlausible;
  ForceStatus status_ = ForceStatus::Ok;
};

}  // namespace multicontact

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

#include <cstdint>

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

/// The PI's per-cycle state (Pinocchio's Model / Data split: the validated PiForceParams are its
/// model, changed only by set-up calls, PiForceController::setGains).
struct PiForceData {
  double f_last = 0.0;    ///< the last valid measurement (the force estimate)
  double e_last = 0.0;    ///< the last valid error
  double integral = 0.0;
  double v_last = 0.0;    ///< the last finite normal velocity
  double u_last = 0.0;    ///< the last command (the applied one after setAppliedCommand)
  double step = 0.0;      ///< this cycle's integration increment (undone by setAppliedCommand)
  double last_y = 0.0;
  bool have_last_y = false;
  int same_count = 0;
  std::uint32_t faults = kSensorPlausible;
  ForceStatus status = ForceStatus::Ok;
};

/// Restart: the integral and error cleared, the force estimate f_measured (if finite).
void piForceReset(PiForceData& data, double f_measured);
/// One servo step (PiForceController::update).
ForceStatus piForceUpdate(const PiForceParams& params, PiForceData& data, double y, double f_desired,
                          double v_normal, double& u);

/// One contact row's PI as a ForceController: its parameters and PiForceData kept in step.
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
  double forceEstimate() const override { return data_.f_last; }
  double period() const override { return p_.h; }
  /// Conditional integration: undo this cycle's integration step if it drove u further
  /// in the direction the limit cut (non-finite: ignored).
  void setAppliedCommand(double u_applied) override;
  std::uint32_t sensorFaults() const override { return data_.faults; }

  /// The parameters in use (Python: a copy; change gains with setGains).
  const PiForceParams& params() const { return p_; }
  /// New gains, validated as in the constructor; the integral is kept.
  void setGains(double kp, double ki, double kv);
  double integral() const { return data_.integral; }
  double error() const { return data_.e_last; }
  double lastU() const { return data_.u_last; }  ///< last command (the applied one after setAppliedCommand)
  ForceStatus status() const { return data_.status; }
  const PiForceData& data() const { return data_; }

 private:
  PiForceParams p_;
  PiForceData data_;
};

}  // namespace multicontact

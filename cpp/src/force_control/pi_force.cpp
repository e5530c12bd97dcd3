// PI force controller with normal velocity damping (see pi_force.hpp).
#include "multicontact/force_control/pi_force.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {
void check(bool ok, const char* name, double v, const char* rule) {
  if (ok) return;
  std::ostringstream os;
  os.precision(17);
  os << "PiForceController: " << name << " must be " << rule << " (got " << v << ")";
  throw std::invalid_argument(os.str());
}
}  // namespace

static void checkGains(double kp, double ki, double kv) {
  check(std::isfinite(kp) && kp >= 0.0, "kp", kp, "finite and >= 0");
  check(std::isfinite(ki) && ki >= 0.0, "ki", ki, "finite and >= 0");
  check(std::isfinite(kv) && kv >= 0.0, "kv", kv, "finite and >= 0");
}

PiForceController::PiForceController(const PiForceParams& params) : p_(params) {
  checkGains(p_.kp, p_.ki, p_.kv);
  check(std::isfinite(p_.h) && p_.h > 0.0, "h", p_.h, "finite and > 0");
  check(p_.stuck_samples == 0 || p_.stuck_samples >= 2, "stuck_samples", p_.stuck_samples, "0 (off) or >= 2");
  check(!std::isnan(p_.max_abs_reading) && p_.max_abs_reading > 0.0, "max_abs_reading", p_.max_abs_reading, "> 0");
  reset(0.0);
}

void PiForceController::setGains(double kp, double ki, double kv) {
  checkGains(kp, ki, kv);
  p_.kp = kp;
  p_.ki = ki;
  p_.kv = kv;
}

void piForceReset(PiForceData& d, double f_measured) {
  d.f_last = std::isfinite(f_measured) ? f_measured : 0.0;
  d.e_last = d.integral = d.v_last = d.u_last = d.step = d.last_y = 0.0;
  d.have_last_y = false;
  d.same_count = 0;
  d.faults = kSensorPlausible;
  d.status = ForceStatus::Ok;
}

ForceStatus piForceUpdate(const PiForceParams& p, PiForceData& d, double y, double f_desired, double v_normal,
                          double& u) {
  ForceStatus st = ForceStatus::Ok;
  d.faults = kSensorPlausible;
  d.step = 0.0;
  bool y_ok = std::isfinite(y) && std::abs(y) <= p.max_abs_reading;
  if (!y_ok) {
    d.faults |= kSensorDropout;
  } else if (p.stuck_samples > 0) {
    d.same_count = (d.have_last_y && y == d.last_y) ? std::min(d.same_count + 1, p.stuck_samples) : 0;
    d.have_last_y = true;
    d.last_y = y;
    if (d.same_count + 1 >= p.stuck_samples) {
      d.faults |= kSensorStuck;
      y_ok = false;
    }
  }
  if (y_ok && std::isfinite(f_desired)) {
    d.f_last = y;
    d.e_last = f_desired - y;
    d.step = p.h * d.e_last;
    d.integral += d.step;
  } else if ((d.faults & kSensorStuck) && std::isfinite(f_desired)) {
    d.e_last = f_desired - y;  // still follows the command (else a resting noise-free plant
                               // would never move), but the frozen reading is not integrated
  } else {
    st = ForceStatus::MeasurementRejected;
  }
  if (std::isfinite(v_normal)) {
    d.v_last = v_normal;
  } else {
    st = ForceStatus::MeasurementRejected;
  }
  double uk = p.kp * d.e_last + p.ki * d.integral - p.kv * d.v_last;
  if (!std::isfinite(uk)) {
    uk = d.u_last;
    st = ForceStatus::MeasurementRejected;
  }
  u = d.u_last = uk;
  d.status = st;
  return st;
}

void PiForceController::reset(double f_measured) { piForceReset(data_, f_measured); }

ForceStatus PiForceController::update(double y, double f_desired, double v_normal, double& u) {
  return piForceUpdate(p_, data_, y, f_desired, v_normal, u);
}

void PiForceController::setAppliedCommand(double u_applied) {
  if (!std::isfinite(u_applied)) return;
  const double cut = data_.u_last - u_applied;  // what the limit took away
  if (data_.step != 0.0 && cut != 0.0 && (data_.step > 0.0) == (cut > 0.0)) {
    data_.integral -= data_.step;
    data_.step = 0.0;
  }
  data_.u_last = u_applied;
}

}  // namespace multicontact

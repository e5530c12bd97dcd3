// PI force controller with normal velocity damping (see pi_force.hpp).
#include "multicontact/force_control/pi_force.hpp"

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

PiForceController::PiForceController(const PiForceParams& params) : p_(params) {
  check(std::isfinite(p_.kp) && p_.kp >= 0.0, "kp", p_.kp, "finite and >= 0");
  check(std::isfinite(p_.ki) && p_.ki >= 0.0, "ki", p_.ki, "finite and >= 0");
  check(std::isfinite(p_.kv) && p_.kv >= 0.0, "kv", p_.kv, "finite and >= 0");
  check(std::isfinite(p_.h) && p_.h > 0.0, "h", p_.h, "finite and > 0");
  reset(0.0);
}

void PiForceController::reset(double f_measured) {
  f_last_ = std::isfinite(f_measured) ? f_measured : 0.0;
  e_last_ = integral_ = v_last_ = u_last_ = 0.0;
  status_ = ForceStatus::Ok;
}

ForceStatus PiForceController::update(double y, double f_desired, double v_normal, double& u) {
  ForceStatus st = ForceStatus::Ok;
  if (std::isfinite(y) && std::isfinite(f_desired)) {
    f_last_ = y;
    e_last_ = f_desired - y;
    integral_ += p_.h * e_last_;
  } else {
    st = ForceStatus::MeasurementRejected;
  }
  if (std::isfinite(v_normal)) {
    v_last_ = v_normal;
  } else {
    st = ForceStatus::MeasurementRejected;
  }
  double uk = p_.kp * e_last_ + p_.ki * integral_ - p_.kv * v_last_;
  if (!std::isfinite(uk)) {
    uk = u_last_;
    st = ForceStatus::MeasurementRejected;
  }
  u = u_last_ = uk;
  status_ = st;
  return st;
}

}  // namespace multicontact

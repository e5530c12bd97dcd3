#include "multicontact/tangential_friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {
void requirePositive(double x, const char* name) {
  if (!std::isfinite(x) || x <= 0.0)
    throw std::invalid_argument(std::string("tangential friction: ") + name + " must be finite and > 0, got " +
                                std::to_string(x));
}
}  // namespace

void validateTangentialFriction(const TangentialFrictionModel& m) {
  if (m.source != TangentialSource::Measured && m.source != TangentialSource::Model)
    throw std::invalid_argument("tangential friction: unknown source");
  if (!std::isfinite(m.fraction) || m.fraction < 0.0 || m.fraction > 1.0)
    throw std::invalid_argument("tangential friction: fraction must be in [0, 1], got " + std::to_string(m.fraction));
  requirePositive(m.max_force, "max_force");
  requirePositive(m.v_s, "v_s");
  requirePositive(m.min_normal_force, "min_normal_force");
  if (!std::isfinite(m.alpha) || m.alpha <= 0.0 || m.alpha > 1.0)
    throw std::invalid_argument("tangential friction: alpha must be in (0, 1], got " + std::to_string(m.alpha));
}

bool tangentialFrictionForce(const TangentialFrictionModel& m, TangentialFrictionState& st, const Eigen::Vector3d& n,
                             const Eigen::Vector3d& v, double f_n, Eigen::Vector3d& out) {
  out.setZero();
  if (!st.given) return true;
  // the measured force across n (the extraction's is already; a raw one may not be)
  const Eigen::Vector3d ft = st.measured - n * n.dot(st.measured);
  const bool ok = st.fresh && ft.allFinite() && ft.norm() <= m.max_force;
  if (m.source == TangentialSource::Measured) {
    if (!ok) return false;
    out = m.fraction * ft;
    return true;
  }
  // Model: the slip across n, the estimate fed with what the sensor saw while sliding
  const Eigen::Vector3d vt = v - n * n.dot(v);
  const double speed = vt.norm();
  st.mu.alpha = m.alpha, st.mu.min_speed = m.v_s, st.mu.min_normal_force = m.min_normal_force;
  if (ok) st.mu.update(ft.norm(), f_n, speed);
  if (std::isfinite(speed) && speed > 0.0 && std::isfinite(f_n) && f_n > 0.0 && std::isfinite(st.mu.mu))
    out = (m.fraction * st.mu.mu * f_n * std::tanh(speed / m.v_s) / speed) * vt;
  return ok;  // the model acts without the reading; a bad one is only not fed to the estimate
}

}  // namespace multicontact

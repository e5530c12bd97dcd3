#include "multicontact/joint_friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {
void requireVector(const Eigen::VectorXd& v, int na, const char* name) {
  if (v.size() != na)
    throw std::invalid_argument(std::string("joint friction: ") + name + " has " + std::to_string(v.size()) +
                                " entries, the robot has " + std::to_string(na) + " actuated joints");
  for (int j = 0; j < na; ++j)
    if (!std::isfinite(v[j]) || v[j] < 0.0)
      throw std::invalid_argument(std::string("joint friction: ") + name + "[" + std::to_string(j) +
                                  "] must be finite and >= 0, got " + std::to_string(v[j]));
}
void requirePositive(double x, const char* name) {
  if (!std::isfinite(x) || x <= 0.0)
    throw std::invalid_argument(std::string("joint friction: ") + name + " must be finite and > 0, got " +
                                std::to_string(x));
}
}  // namespace

void validateJointFriction(const JointFrictionModel& m, int na) {
  requireVector(m.coulomb, na, "coulomb");
  requireVector(m.viscous, na, "viscous");
  requirePositive(m.v_s, "v_s");
  requirePositive(m.a_s, "a_s");
  if (!std::isfinite(m.fraction) || m.fraction < 0.0 || m.fraction > 1.0)
    throw std::invalid_argument("joint friction: fraction must be in [0, 1], got " + std::to_string(m.fraction));
  if (!std::isnan(m.edge_fraction) &&
      !(m.edge_fraction >= m.fraction && m.edge_fraction <= 1.0 && m.fraction > 0.0))
    throw std::invalid_argument("joint friction: edge_fraction must be in [fraction, 1] with fraction > 0 (NaN: off), got " +
                                std::to_string(m.edge_fraction) + " with fraction " + std::to_string(m.fraction));
  requirePositive(m.h, "h");
  requirePositive(m.edge_min, "edge_min");
  if (!std::isfinite(m.edge_time) || m.edge_time < m.h)
    throw std::invalid_argument("joint friction: edge_time must be finite and >= h, got " + std::to_string(m.edge_time));
}

void jointFrictionTorque(const JointFrictionModel& m, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                         const Eigen::Ref<const Eigen::VectorXd>& qddot_cmd, Eigen::Ref<Eigen::VectorXd> tau_f) {
  for (Eigen::Index j = 0; j < tau_f.size(); ++j) {
    const double v = qdot[j], a = qddot_cmd[j];
    if (!std::isfinite(v) || !std::isfinite(a)) {
      tau_f[j] = 0.0;
      continue;
    }
    // one transcendental for w and tanh(v / v_s): with e = expm1(-|v| / v_s), w = 1 + e, 1 - w = -e
    // and tanh(|v| / v_s) = (1 - w^2) / (1 + w^2) = -e (2 + e) / (1 + w^2), free of cancellation
    const double e = std::expm1(-std::abs(v) / m.v_s), w = 1.0 + e;
    const double th = std::copysign(-e * (2.0 + e) / (1.0 + w * w), v);
    const double phi = -e * th + (w > 0.0 ? w * std::tanh(a / m.a_s) : 0.0);
    tau_f[j] = m.fraction * (m.coulomb[j] * phi + m.viscous[j] * v);
  }
}

}  // namespace multicontact

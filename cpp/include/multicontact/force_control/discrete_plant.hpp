// The discrete plant of one contact row, f_ddot = ks u with the input delay Td (aob.md
// sections 1-2), in closed loop with a ForceController: the test bench of the force
// controllers and their fault handling (saturated commands, faulty readings, true force
// jumps), run in C++ so that long noise records (10^6 samples) take milliseconds.
// Not a per-cycle path: it allocates its outputs.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "multicontact/force_control/aob.hpp"
#include "multicontact/force_control/force_controller.hpp"

namespace multicontact {

/// Per-sample inputs; every vector has n entries or is empty (= its neutral value).
struct DiscretePlantInput {
  Eigen::VectorXd f_desired;   ///< desired force [N] (defines n)
  Eigen::VectorXd noise;       ///< added to the true force to give the reading (NaN: dropout)
  Eigen::VectorXd hold;        ///< != 0: the reading repeats the previous one (frozen sensor)
  Eigen::VectorXd applied;     ///< fraction s of u that reaches the plant (0 <= s <= 1)
  Eigen::VectorXd u_limit;     ///< |u| that reaches the plant at most (a saturation: s = u_limit / |u|)
  Eigen::VectorXd force_jump;  ///< added to the true force before the reading (a real change)
  /// True stiffness per sample [N/m] (> 0; empty: ks_true). A change keeps the force and the
  /// normal velocity (the spring's rest position moves), so f_dot scales with it.
  Eigen::VectorXd stiffness;
  Eigen::VectorXd v_noise;     ///< added to the normal velocity passed to the controller [m/s]
  bool report_applied = true;  ///< call setAppliedCommand(s u) when s < 1
  double disturbance = 0.0;    ///< constant input disturbance (units of u)
  double f0 = 0.0;             ///< initial force, plant at rest
};

struct DiscretePlantRun {
  Eigen::VectorXd f, y, u, u_applied, f_hat, v;  ///< true force, reading, command, applied, estimate, normal velocity
  Eigen::Matrix<std::uint32_t, Eigen::Dynamic, 1> faults;  ///< sensorFaults() per sample
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> limited;  ///< commandLimited() per sample
};

/// Runs c on the plant (c.reset(f0) first); v passed to c is f_dot / ks_true (+ v_noise).
/// Throws std::invalid_argument on inconsistent sizes or a bad plant (as aobDiscretize).
inline DiscretePlantRun simulateDiscretePlant(ForceController& c, double ks_true, double h, double Td,
                                              const DiscretePlantInput& in) {
  const Eigen::Index n = in.f_desired.size();
  auto sized = [n](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != 0 && v.size() != n)
      throw std::invalid_argument(std::string("simulateDiscretePlant: ") + name + " must have " +
                                  std::to_string(n) + " entries (as f_desired) or none, got " +
                                  std::to_string(v.size()));
    return v.size() == n;
  };
  const bool has_noise = sized(in.noise, "noise"), has_hold = sized(in.hold, "hold"),
             has_applied = sized(in.applied, "applied"), has_jump = sized(in.force_jump, "force_jump"), has_limit = sized(in.u_limit, "u_limit"),
             has_k = sized(in.stiffness, "stiffness"), has_vn = sized(in.v_noise, "v_noise");
  if (has_k)
    for (Eigen::Index k = 0; k < n; ++k)
      if (!(in.stiffness(k) > 0.0) || !std::isfinite(in.stiffness(k)))
        throw std::invalid_argument("simulateDiscretePlant: stiffness must be finite and > 0 (entry " +
                                    std::to_string(k) + ")");
  Eigen::MatrixXd Phi;
  Eigen::VectorXd Gam;
  aobDiscretize(h, ks_true, Td, Phi, Gam);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(Phi.rows());
  x(0) = in.f0;
  DiscretePlantRun out;
  for (Eigen::VectorXd* v : {&out.f, &out.y, &out.u, &out.u_applied, &out.f_hat, &out.v}) v->resize(n);
  out.faults.resize(n);
  out.limited.resize(n);
  c.reset(in.f0);
  double y_prev = in.f0, ks = ks_true;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (has_k && in.stiffness(k) != ks) {
      x(1) *= in.stiffness(k) / ks;  // v = f_dot / ks continuous
      ks = in.stiffness(k);
      aobDiscretize(h, ks, Td, Phi, Gam);
    }
    if (has_jump) x(0) += in.force_jump(k);
    const double f = x(0), v = x(1) / ks;
    const double y = (has_hold && in.hold(k) != 0.0) ? y_prev : f + (has_noise ? in.noise(k) : 0.0);
    double u = 0.0;
    c.update(y, in.f_desired(k), v + (has_vn ? in.v_noise(k) : 0.0), u);
    double s = has_applied ? in.applied(k) : 1.0;
    if (has_limit && std::abs(s * u) > in.u_limit(k)) s = in.u_limit(k) / std::abs(u);
    const double ua = s * u;
    if (s != 1.0 && in.report_applied) c.setAppliedCommand(ua);
    out.f(k) = f;
    out.y(k) = y;
    out.u(k) = u;
    out.u_applied(k) = ua;
    out.f_hat(k) = c.forceEstimate();
    out.v(k) = v;
    out.faults(k) = c.sensorFaults();
    out.limited(k) = c.commandLimited() ? 1 : 0;
    y_prev = y;
    x = Phi * x + Gam * (ua + in.disturbance);
  }
  return out;
}

}  // namespace multicontact

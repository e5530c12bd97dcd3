// Tangential (surface) friction compensation in the controller (seed paper, section 4.2's
// closing proposal: "estimate and compensate for the tangential friction forces").
//
// A point contact carries, besides the normal force n f_n that the force control commands, a
// friction force f_t across n. Both are given as the force the robot applies to the
// environment (contacts.hpp: f_c > 0 pushing), so the joint dynamics are
//   A q_ddot + b + g + J_c^T f_c + J_p^T f_t = Gamma,
// J_p the translational Jacobian of the contact point. The compensation adds tau_t = J_p^T f_t
// to the torque: then the friction leaves the dynamics altogether, in the contact space
// (eq. 10: J_c A^-1 J_p^T f_t, the coupling friction puts on the normal rows) and in the null
// space (eq. 25's N_c^T part) alike. What f_t is taken to be:
//  * Measured: the per-cycle input, the sensor's tangential force (friction_extraction.hpp),
//    its part across n; noisy.
//  * Model: mu_hat f_n along the contact point's sliding direction,
//      f_t = mu_hat f_n tanh(|v_t| / v_s) v_t / |v_t|,
//    mu_hat the on-line estimate (FrictionCoefficientEstimate) fed with the measured f_t while
//    sliding, f_n the force controller's estimate f_c_hat; smooth, and 0 at rest (stiction's
//    force is undetermined there). v_t is the robot's point across n: a static environment.
// Either times s (fraction). A compensation term: never scaled by the torque limits, off in
// the safe stop. Only contacts whose f_t is given are compensated (a contact on a sensor that
// cannot split its wrench has none); a given f_t that is not finite, beyond max_force, or not set
// again since the last cycle (a silent sensor's stale reading) is not obeyed (kInputOutOfRange;
// Measured: that contact's compensation is 0 this cycle).
#pragma once

#include <Eigen/Core>
#include <limits>

#include "multicontact/friction_extraction.hpp"

namespace multicontact {

enum class TangentialSource { Measured = 0, Model = 1 };

struct TangentialFrictionModel {
  TangentialSource source = TangentialSource::Measured;
  double fraction = 1.0;   ///< s: compensated fraction, in [0, 1]
  double max_force = 1e3;  ///< [N] a measured |f_t| beyond it is absurd: not obeyed, > 0
  double v_s = 0.002;      ///< [m/s] Model: sliding speed scale of the direction's switch, > 0
  double alpha = 0.02;     ///< Model: the estimator's per-sample weight, in (0, 1]
  double min_normal_force = 1.0;  ///< [N] Model: the estimator's normal-force floor, > 0
};

/// Per contact, per cycle: the measured input, the coefficient estimate, what was applied.
struct TangentialFrictionState {
  bool given = false;  ///< an input was set (Controller::setTangentialForce): only then compensated
  bool fresh = false;  ///< set since the last cycle (each cycle consumes it)
  Eigen::Vector3d measured = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  FrictionCoefficientEstimate mu;
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();  ///< f_t compensated this cycle (world)
};

/// Throws std::invalid_argument naming the offending field.
void validateTangentialFriction(const TangentialFrictionModel& model);

/// The force f_t (world, robot on environment) to compensate at one contact: normal n (unit),
/// the contact point's velocity v, the normal force estimate f_n. Updates the Model source's
/// estimate; none without a given input. Returns false when the measured force is absurd (not finite, or |f_t| > max_force)
/// or stale (not set since the last cycle):
/// Measured: out = 0; Model: it is not fed to the estimate. Allocation-free, never throws.
bool tangentialFrictionForce(const TangentialFrictionModel& model, TangentialFrictionState& state,
                             const Eigen::Vector3d& n, const Eigen::Vector3d& v, double f_n, Eigen::Vector3d& out);

}  // namespace multicontact

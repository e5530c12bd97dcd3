// On-line estimate of a contact's stiffness from force readings and the normal velocity
// (after Cortesao, Park & Khatib, T-RO 2006: k_s estimated from force data, the AOB
// re-designed as it changes; aob.md section 10).
//
// The spring model of eq. (14), f = k_s (x_n - x_0), written per cycle as the linear
// regression  y_k = k s_k + b + noise,  s_k = int v_normal dt (trapezoid: v is piecewise
// linear under a zero-order-held acceleration command), b = -k x_0. theta = [k, b] by
// recursive least squares with exponential forgetting, updated only while the contact
// moves (|v| >= v_min: at rest a reading says nothing about k and forgetting would wind
// the covariance up) and is loaded (the observer's force >= f_min: the spring of eq. (14) is
// unilateral; out of contact the tip moves at zero force and the regression would drive k to
// k_min), from the readings the observer accepted only (its innovation gate keeps outliers
// out); the estimate is given within [k_min, k_max]. The regressor s_k depends on the noise
// of earlier readings only (through the command), so closed-loop data give no bias. P is the
// covariance of theta (the readings weighted by the observer's R). The data must keep fitting the spring:
// the mean normalised residual e^2 / S (1 for a valid model) over the forgetting time is
// watched; beyond `consistency` the estimate is not trusted (the AOB falls back to its
// nominal model) until the residual is back under half of it (the regression runs on, with
// its forgetting, so it re-converges once the data fit again).
// Fixed-size state: stiffnessUpdate() allocates nothing and never throws.
#pragma once

#include <Eigen/Core>
#include <limits>

namespace multicontact {

struct StiffnessEstimatorParams {
  bool enabled = false;  ///< the AOB estimates k_s and re-designs itself (aobUpdate)
  /// Bounds of the estimate [N/m], 0 < k_min < k_max; NaN: a fifth / five times the
  /// design's model stiffness (around the range 0.25x-4x the re-design is tested over: a
  /// bound is a limit on how far a wrong estimate can move the gains).
  double k_min = std::numeric_limits<double>::quiet_NaN();
  double k_max = std::numeric_limits<double>::quiet_NaN();
  double time_constant = 0.2;  ///< forgetting time constant while moving [s], >= 10 h
  double v_min = 5e-4;         ///< excitation gate on |v_normal| [m/s], > 0
  /// The AOB re-designs (the re-scaling of Aob::setModelStiffness) when the estimate differs from the model
  /// by more than this fraction of it and by more than `significance` standard deviations
  /// of the estimate; in (0, 1).
  double redesign_fraction = 0.1;
  double significance = 4.0;   ///< see redesign_fraction, > 0
  /// Least force estimate of the observer for a reading to be used [N] (the contact is
  /// loaded); NaN: 3 sqrt(R), three sigma of the reading's noise above zero; -inf: every
  /// reading (a moment row).
  double f_min = std::numeric_limits<double>::quiet_NaN();
  /// Largest mean normalised residual e^2 / S (over time_constant of used readings) for which
  /// the estimate is trusted, > 1 (inf: never distrusted).
  double consistency = 4.0;
};

/// Prior standard deviation of the offset b [N] (re-learnt after a break of the displacement).
constexpr double kPriorOffsetSd = 100.0;

/// The estimator's constant description (Pinocchio's Model / Data split, as AobModel's part): its
/// parameters, validated, the NaN bounds resolved from the design's model stiffness ks0, the period and
/// the forgetting factor per excited cycle.
struct StiffnessEstimatorModel {
  StiffnessEstimatorModel() = default;
  /// Validates p (std::invalid_argument naming the field) and resolves the NaN bounds from ks0.
  StiffnessEstimatorModel(const StiffnessEstimatorParams& p, double h, double ks0);
  StiffnessEstimatorParams p;
  double h = 0.002;
  double lambda = 1.0;  ///< exp(-h / time_constant)
};

/// Its per-cycle state (AobData's part): the regression theta = [k, b] and its covariance, the
/// displacement s since the reset, the consistency test.
struct StiffnessEstimatorData {
  Eigen::Vector2d theta = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  double P0_k = 1.0;  ///< the prior (and largest) P_kk
  double s = 0.0, v_prev = 0.0;
  bool have_v = false;
  long updates = 0;    ///< regression updates since the reset
  double nis = 1.0;    ///< mean normalised residual e^2 / S of the used readings (1 for a valid model)
  /// The data fit the spring model: false from a mean normalised residual above consistency until it is
  /// back below consistency / 2.
  bool trusted = true;
};

/// Prior k = k0 (clamped to the bounds, standard deviation k0), displacement 0, b = f (standard deviation
/// kPriorOffsetSd).
void stiffnessReset(const StiffnessEstimatorModel& model, StiffnessEstimatorData& data, double f, double k0);
/// One cycle: y the reading (used only when y_used: the observer accepted it), v the normal velocity [m/s], R
/// the noise variance in use [N^2], f_hat the observer's force (loaded: f_hat >= f_min). Returns true when theta
/// was updated. A non-finite v breaks the displacement: b is re-learnt (its prior again).
bool stiffnessUpdate(const StiffnessEstimatorModel& model, StiffnessEstimatorData& data, double y, bool y_used,
                     double v, double R, double f_hat);
/// k [N/m], within [k_min, k_max].
double stiffnessEstimate(const StiffnessEstimatorModel& model, const StiffnessEstimatorData& data);
/// Standard deviation of the estimate, sqrt(P_kk) [N/m].
double stiffnessStddev(const StiffnessEstimatorData& data);

}  // namespace multicontact

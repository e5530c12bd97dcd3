// On-line stiffness estimate (see stiffness_estimator.hpp and docs/design/aob.md sec. 10).
#include "multicontact/force_control/stiffness_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("Aob: stiffness estimation: " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

StiffnessEstimatorModel::StiffnessEstimatorModel(const StiffnessEstimatorParams& params, double h_, double ks0) {
  StiffnessEstimatorParams q = params;
  if (std::isnan(q.k_min)) q.k_min = 0.2 * ks0;
  if (std::isnan(q.k_max)) q.k_max = 5.0 * ks0;
  if (!std::isfinite(q.k_min) || q.k_min <= 0.0) bad("k_min must be finite and > 0 (got " + num(q.k_min) + ")");
  if (!std::isfinite(q.k_max) || q.k_max <= q.k_min)
    bad("k_max must be finite and > k_min (got k_min = " + num(q.k_min) + ", k_max = " + num(q.k_max) + ")");
  if (!std::isfinite(q.time_constant) || q.time_constant < 10.0 * h_)
    bad("time_constant must be finite and >= 10 h (got " + num(q.time_constant) + " s, h = " + num(h_) + ")");
  if (!std::isfinite(q.v_min) || q.v_min <= 0.0) bad("v_min must be finite and > 0 (got " + num(q.v_min) + ")");
  if (!std::isfinite(q.redesign_fraction) || q.redesign_fraction <= 0.0 || q.redesign_fraction >= 1.0)
    bad("redesign_fraction must lie in (0, 1) (got " + num(q.redesign_fraction) + ")");
  if (!std::isfinite(q.significance) || q.significance <= 0.0)
    bad("significance must be finite and > 0 (got " + num(q.significance) + ")");
  if (q.f_min == std::numeric_limits<double>::infinity())
    bad("f_min must be < inf (NaN: 3 sqrt(R); -inf: every reading; got " + num(q.f_min) + ")");
  if (std::isnan(q.consistency) || q.consistency <= 1.0)
    bad("consistency must be > 1 (inf: off; got " + num(q.consistency) + ")");
  p = q;
  h = h_;
  lambda = std::exp(-h_ / q.time_constant);
}

void stiffnessReset(const StiffnessEstimatorModel& m, StiffnessEstimatorData& d, double f, double k0) {
  const double k = std::min(std::max(k0, m.p.k_min), m.p.k_max);
  d.theta << k, std::isfinite(f) ? f : 0.0;
  d.P0_k = k * k;
  d.P.setZero();
  d.P(0, 0) = d.P0_k;
  d.P(1, 1) = kPriorOffsetSd * kPriorOffsetSd;
  d.s = d.v_prev = 0.0;
  d.have_v = false;
  d.updates = 0;
  d.nis = 1.0;
  d.trusted = true;
}

double stiffnessEstimate(const StiffnessEstimatorModel& m, const StiffnessEstimatorData& d) {
  return std::min(std::max(d.theta(0), m.p.k_min), m.p.k_max);
}

double stiffnessStddev(const StiffnessEstimatorData& d) { return std::sqrt(std::max(d.P(0, 0), 0.0)); }

bool stiffnessUpdate(const StiffnessEstimatorModel& m, StiffnessEstimatorData& d, double y, bool y_used, double v,
                     double R, double f_hat) {
  if (!std::isfinite(v)) {  // the displacement's origin is lost: re-learn the offset
    d.have_v = false;
    d.P(0, 1) = d.P(1, 0) = 0.0;
    d.P(1, 1) = kPriorOffsetSd * kPriorOffsetSd;
    return false;
  }
  if (d.have_v) d.s += 0.5 * m.h * (d.v_prev + v);
  d.v_prev = v;
  d.have_v = true;
  if (!y_used || !std::isfinite(y) || !(std::abs(v) >= m.p.v_min) || !std::isfinite(R) || R <= 0.0) return false;
  // unloaded: out of contact the spring does not act (f = 0 whatever s)
  const double f_min = std::isnan(m.p.f_min) ? 3.0 * std::sqrt(R) : m.p.f_min;
  if (!(f_hat >= f_min)) return false;
  // weighted RLS step on y = [s, 1] theta
  const Eigen::Vector2d phi(d.s, 1.0);
  const Eigen::Vector2d Pphi = d.P * phi;
  const double S = phi.dot(Pphi) + R;
  const double e = y - phi.dot(d.theta);
  const Eigen::Vector2d K = Pphi / S;
  d.nis = m.lambda * d.nis + (1.0 - m.lambda) * std::min(e * e / S, 1e6);  // bounded: one outlier cannot stick
  if (d.nis > m.p.consistency) d.trusted = false;
  else if (d.nis < 0.5 * m.p.consistency) d.trusted = true;
  d.theta += K * e;
  d.P -= K * Pphi.transpose();
  d.P = (0.5 * (d.P + d.P.transpose()) / m.lambda).eval();
  // bounded covariance (forgetting never widens beyond the prior); the estimate is bounded
  // on output (stiffnessEstimate), theta stays the regression's own, so that its residual keeps
  // measuring the fit of the spring even where the truth lies beyond a bound
  if (d.P(0, 0) > d.P0_k) {
    const double c = std::sqrt(d.P0_k / d.P(0, 0));
    d.P.row(0) *= c;
    d.P.col(0) *= c;
  }
  ++d.updates;
  return true;
}

}  // namespace multicontact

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

void StiffnessEstimator::configure(const StiffnessEstimatorParams& p, double h, double ks0) {
  StiffnessEstimatorParams q = p;
  if (std::isnan(q.k_min)) q.k_min = 0.2 * ks0;
  if (std::isnan(q.k_max)) q.k_max = 5.0 * ks0;
  if (!std::isfinite(q.k_min) || q.k_min <= 0.0) bad("k_min must be finite and > 0 (got " + num(q.k_min) + ")");
  if (!std::isfinite(q.k_max) || q.k_max <= q.k_min)
    bad("k_max must be finite and > k_min (got k_min = " + num(q.k_min) + ", k_max = " + num(q.k_max) + ")");
  if (!std::isfinite(q.time_constant) || q.time_constant < 10.0 * h)
    bad("time_constant must be finite and >= 10 h (got " + num(q.time_constant) + " s, h = " + num(h) + ")");
  if (!std::isfinite(q.v_min) || q.v_min <= 0.0) bad("v_min must be finite and > 0 (got " + num(q.v_min) + ")");
  if (!std::isfinite(q.redesign_fraction) || q.redesign_fraction <= 0.0 || q.redesign_fraction >= 1.0)
    bad("redesign_fraction must lie in (0, 1) (got " + num(q.redesign_fraction) + ")");
  if (!std::isfinite(q.significance) || q.significance <= 0.0)
    bad("significance must be finite and > 0 (got " + num(q.significance) + ")");
  if (q.f_min == std::numeric_limits<double>::infinity())
    bad("f_min must be < inf (NaN: 3 sqrt(R); -inf: every reading; got " + num(q.f_min) + ")");
  if (std::isnan(q.consistency) || q.consistency <= 1.0)
    bad("consistency must be > 1 (inf: off; got " + num(q.consistency) + ")");
  p_ = q;
  h_ = h;
  lambda_ = std::exp(-h / q.time_constant);
  reset(0.0, ks0);
}

void StiffnessEstimator::reset(double f, double k0) {
  const double k = std::min(std::max(k0, p_.k_min), p_.k_max);
  theta_ << k, std::isfinite(f) ? f : 0.0;
  P0_k_ = k * k;
  P_.setZero();
  P_(0, 0) = P0_k_;
  P_(1, 1) = kPriorOffsetSd * kPriorOffsetSd;
  s_ = v_prev_ = 0.0;
  have_v_ = false;
  updates_ = 0;
  nis_ = 1.0;
  trusted_ = true;
}

double StiffnessEstimator::estimate() const { return std::min(std::max(theta_(0), p_.k_min), p_.k_max); }

double StiffnessEstimator::stddev() const { return std::sqrt(std::max(P_(0, 0), 0.0)); }

bool StiffnessEstimator::update(double y, bool y_used, double v, double R, double f_hat) {
  if (!std::isfinite(v)) {  // the displacement's origin is lost: re-learn the offset
    have_v_ = false;
    P_(0, 1) = P_(1, 0) = 0.0;
    P_(1, 1) = kPriorOffsetSd * kPriorOffsetSd;
    return false;
  }
  if (have_v_) s_ += 0.5 * h_ * (v_prev_ + v);
  v_prev_ = v;
  have_v_ = true;
  if (!y_used || !std::isfinite(y) || !(std::abs(v) >= p_.v_min) || !std::isfinite(R) || R <= 0.0) return false;
  // unloaded: out of contact the spring does not act (f = 0 whatever s)
  const double f_min = std::isnan(p_.f_min) ? 3.0 * std::sqrt(R) : p_.f_min;
  if (!(f_hat >= f_min)) return false;
  // weighted RLS step on y = [s, 1] theta
  const Eigen::Vector2d phi(s_, 1.0);
  const Eigen::Vector2d Pphi = P_ * phi;
  const double S = phi.dot(Pphi) + R;
  const double e = y - phi.dot(theta_);
  const Eigen::Vector2d K = Pphi / S;
  nis_ = lambda_ * nis_ + (1.0 - lambda_) * std::min(e * e / S, 1e6);  // bounded: one outlier cannot stick
  if (nis_ > p_.consistency) trusted_ = false;
  else if (nis_ < 0.5 * p_.consistency) trusted_ = true;
  theta_ += K * e;
  P_ -= K * Pphi.transpose();
  P_ = (0.5 * (P_ + P_.transpose()) / lambda_).eval();
  // bounded covariance (forgetting never widens beyond the prior); the estimate is bounded
  // on output (estimate()), theta stays the regression's own, so that its residual keeps
  // measuring the fit of the spring even where the truth lies beyond a bound
  if (P_(0, 0) > P0_k_) {
    const double c = std::sqrt(P0_k_ / P_(0, 0));
    P_.row(0) *= c;
    P_.col(0) *= c;
  }
  ++updates_;
  return true;
}

}  // namespace multicontact

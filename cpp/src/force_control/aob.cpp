// Active observer force controller (see aob.hpp and docs/design/aob.md).
// Eigen and the standard library only; update()/reset() allocate nothing.
#include "multicontact/force_control/aob.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("Aob: " + what); }

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// Jury test on the characteristic polynomial of a 2x2 or 3x3 matrix: all roots inside
// the unit circle (avoids an eigen-solver for this set-up check).
bool schurStable(const Eigen::MatrixXd& A) {
  const double tr = A.trace(), det = A.determinant();
  if (A.rows() == 2) {  // z^2 + a z + b
    const double a = -tr, b = det;
    return std::abs(b) < 1.0 && 1.0 + a + b > 0.0 && 1.0 - a + b > 0.0;
  }
  // z^3 + a z^2 + b z + c
  const double m = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) + A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0) +
                   A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
  const double a = -tr, b = m, c = -det;
  return std::abs(c) < 1.0 && 1.0 + a + b + c > 0.0 && 1.0 - a + b - c > 0.0 &&
         std::abs(b - a * c) < 1.0 - c * c;
}

// The entries of Phi_d / Gam_d that depend on ks (aob.md sec. 2), without checks or
// allocation: Gam0 = ks [t0^2/2, t0], Gam1 = ks [Td^2/2 + t0 Td, Td], t0 = h - Td.
void discreteEntries(double h, double ks, double Td, double& g0_f, double& g0_v, double& g1_f,
                     double& g1_v) {
  const double t0 = h - Td;
  g0_f = ks * t0 * t0 / 2.0, g0_v = ks * t0;
  g1_f = ks * (Td * Td / 2.0 + t0 * Td), g1_v = ks * Td;
}

}  // namespace

void aobDiscretize(double h, double ks, double Td, Eigen::MatrixXd& Phi_d, Eigen::VectorXd& Gam_d) {
  if (!std::isfinite(h) || h <= 0.0) bad("servo period h must be finite and > 0 (got " + num(h) + ")");
  if (!std::isfinite(ks) || ks <= 0.0)
    bad("stiffness ks must be finite and > 0 (got " + num(ks) + ")");
  // Allow round-off at the ends of [0, h].
  const double tol = 1e-12 * h;
  if (!std::isfinite(Td) || Td < -tol || Td > h + tol)
    bad("input delay Td must lie in [0, h] (got Td = " + num(Td) + ", h = " + num(h) + ")");
  Td = std::min(std::max(Td, 0.0), h);
  // e^{As} = [[1, s], [0, 1]];  int_0^t e^{As} ds B = ks [t^2/2, t].
  double g0_f, g0_v, g1_f, g1_v;
  discreteEntries(h, ks, Td, g0_f, g0_v, g1_f, g1_v);
  if (Td > 0.0) {
    Phi_d.setZero(3, 3);
    Phi_d(0, 0) = 1.0;
    Phi_d(0, 1) = h;
    Phi_d(1, 1) = 1.0;
    Phi_d(0, 2) = g1_f;
    Phi_d(1, 2) = g1_v;
    Gam_d.resize(3);
    Gam_d << g0_f, g0_v, 1.0;
  } else {
    Phi_d.setZero(2, 2);
    Phi_d << 1.0, h, 0.0, 1.0;
    Gam_d.resize(2);
    Gam_d << g0_f, g0_v;
  }
}

double aobReferenceGain(const Eigen::MatrixXd& Phi_d, const Eigen::VectorXd& Gam_d,
                        const Eigen::VectorXd& L) {
  const Eigen::Index n = Phi_d.rows();
  if (Phi_d.cols() != n || Gam_d.size() != n || L.size() != n)
    bad("reference gain: inconsistent sizes (Phi_d " + std::to_string(Phi_d.rows()) + "x" +
        std::to_string(Phi_d.cols()) + ", Gam_d " + std::to_string(Gam_d.size()) + ", L " +
        std::to_string(L.size()) + ")");
  const Eigen::MatrixXd M =
      Eigen::MatrixXd::Identity(n, n) - Phi_d + Gam_d * L.transpose();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  if (!lu.isInvertible()) bad("reference gain: I - Phi_d + Gam_d L is singular (check L)");
  const double dc = lu.solve(Gam_d)(0);
  if (!std::isfinite(dc) || std::abs(dc) < 1e-300)
    bad("reference gain: the closed loop has zero DC gain (check L)");
  return 1.0 / dc;
}

Eigen::Vector3d aobClosedFormGains(double wn, double ks, double h) {
  if (!std::isfinite(h) || h <= 0.0) bad("servo period h must be finite and > 0 (got " + num(h) + ")");
  if (!std::isfinite(ks) || ks <= 0.0) bad("stiffness ks must be finite and > 0 (got " + num(ks) + ")");
  if (!std::isfinite(wn) || wn <= 0.0) bad("natural frequency wn must be finite and > 0 (got " + num(wn) + ")");
  const double a = std::exp(-wn * h);
  return Eigen::Vector3d((1 - a) * (1 - a) / (ks * h * h), (1 - a) * (5 - a) / (2 * ks * h), 2 * (1 - a));
}

AobParams aobDesign(double settling_time, double ks, double h) {
  if (!std::isfinite(h) || h <= 0.0) bad("servo period h must be finite and > 0 (got " + num(h) + ")");
  if (!std::isfinite(ks) || ks <= 0.0) bad("stiffness ks must be finite and > 0 (got " + num(ks) + ")");
  if (!std::isfinite(settling_time) || settling_time < kAobMinSettlingSamples * h)
    bad("settling time must be at least " + std::to_string(kAobMinSettlingSamples) +
        " servo periods (got " + num(settling_time) + " s)");
  AobParams p;
  p.h = h;
  p.ks = ks;
  p.Td = h;
  p.L = aobClosedFormGains(kAobSettling2Pct / settling_time, ks, h);
  return p;  // Lc (= L1 here) is computed by the Aob constructor
}

Aob::Aob(const AobParams& params) : p_(params) {
  build();
  ks_nominal_ = p_.ks;
  est_.configure(p_.stiffness, p_.h, p_.ks);
  p_.stiffness = est_.params();  // the resolved bounds
  buf_.assign(static_cast<std::size_t>(p_.window), 0.0);
  reset(0.0);
}

void Aob::build() {
  Eigen::MatrixXd Phi_d;
  Eigen::VectorXd Gam_d;
  aobDiscretize(p_.h, p_.ks, p_.Td, Phi_d, Gam_d);
  has_delay_ = Phi_d.rows() == 3;
  const Eigen::Index n = Phi_d.rows();

  if (p_.L.size() != n)
    bad("L must have size " + std::to_string(n) + (has_delay_ ? " (Td > 0: [L1, L2, L3])" : " (Td = 0: [L1, L2])") +
        ", got size " + std::to_string(p_.L.size()));
  if (!p_.L.allFinite()) bad("L must be finite");
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(p_.Q(i)) || p_.Q(i) < 0.0)
      bad("Q diagonal entries must be finite and >= 0 (Q[" + std::to_string(i) + "] = " + num(p_.Q(i)) + ")");
  if (p_.window < 2) bad("window must be >= 2 samples (got " + std::to_string(p_.window) + ")");
  if (!std::isfinite(p_.R_floor) || p_.R_floor <= 0.0)
    bad("R_floor must be finite and > 0 (got " + num(p_.R_floor) + ")");
  if (!std::isfinite(p_.R_init) || p_.R_init <= 0.0)
    bad("R_init must be finite and > 0 (got " + num(p_.R_init) + ")");
  if (std::isnan(p_.gate) || p_.gate <= 0.0) bad("gate must be > 0 (inf: off; got " + num(p_.gate) + ")");
  if (!std::isfinite(p_.gate_floor) || p_.gate_floor < 0.0)
    bad("gate_floor must be finite and >= 0 (got " + num(p_.gate_floor) + ")");
  if (p_.gate_accept < 1 || p_.gate_accept > kAobMaxGateAccept)
    bad("gate_accept must lie in [1, " + std::to_string(kAobMaxGateAccept) + "] (got " +
        std::to_string(p_.gate_accept) + ")");
  if (p_.stuck_samples < 0 || p_.stuck_samples == 1)
    bad("stuck_samples must be 0 (off) or >= 2 (got " + std::to_string(p_.stuck_samples) + ")");
  if (std::isnan(p_.max_abs_reading) || p_.max_abs_reading <= 0.0)
    bad("max_abs_reading must be > 0 (got " + num(p_.max_abs_reading) + ")");
  if (std::isnan(p_.v_max) || p_.v_max <= 0.0) bad("v_max must be > 0 (inf: off; got " + num(p_.v_max) + ")");
  if (!std::isfinite(p_.v_time) || p_.v_time < p_.h)
    bad("v_time must be finite and >= h (got " + num(p_.v_time) + ", h = " + num(p_.h) + ")");
  if (!std::isnan(p_.q_p_edge) && !(std::isfinite(p_.q_p_edge) && p_.q_p_edge >= 0.0))
    bad("q_p_edge must be finite and >= 0 (NaN: off; got " + num(p_.q_p_edge) + ")");
  if (!std::isfinite(p_.edge_time) || p_.edge_time < p_.h)
    bad("edge_time must be finite and >= h (got " + num(p_.edge_time) + ", h = " + num(p_.h) + ")");
  if (!std::isnan(p_.edge_min) && !(std::isfinite(p_.edge_min) && p_.edge_min >= 0.0))
    bad("edge_min must be finite and >= 0 (NaN: 3 sqrt(R_init); got " + num(p_.edge_min) + ")");
  edge_decay_ = std::exp(-p_.h / p_.edge_time);
  if (!std::isnan(p_.velocity_variance) && !(std::isfinite(p_.velocity_variance) && p_.velocity_variance > 0.0))
    bad("velocity_variance must be finite and > 0 (NaN: off; got " + num(p_.velocity_variance) + ")");
  if (p_.velocity_stiffness) {
    if (std::isnan(p_.velocity_variance)) bad("velocity_stiffness needs velocity_variance (the velocity-aided observer)");
    if (!std::isfinite(p_.velocity_stiffness_time) || p_.velocity_stiffness_time < p_.h)
      bad("velocity_stiffness_time must be finite and >= h (got " + num(p_.velocity_stiffness_time) + ")");
    if (!std::isfinite(p_.velocity_stiffness_confidence) || p_.velocity_stiffness_confidence <= 0.0)
      bad("velocity_stiffness_confidence must be finite and > 0 (got " + num(p_.velocity_stiffness_confidence) + ")");
    const Eigen::Vector2d& b = p_.velocity_stiffness_range;
    if (!b.allFinite() || !(b(0) > 0.0) || !(b(0) <= 1.0) || !(b(1) >= 1.0))
      bad("velocity_stiffness_range must satisfy 0 < [0] <= 1 <= [1] (got [" + num(b(0)) + ", " + num(b(1)) + "])");
  }
  k_v_alpha_ = 1.0 - std::exp(-p_.h / p_.velocity_stiffness_time);

  // Nominal closed loop must be stable.
  const Eigen::MatrixXd Acl = Phi_d - Gam_d * p_.L.transpose();
  if (!schurStable(Acl))
    bad("L does not stabilise the nominal model (Phi_d - Gam_d L has a pole on or outside the unit circle)");

  if (std::isnan(p_.Lc)) {
    p_.Lc = aobReferenceGain(Phi_d, Gam_d, p_.L);
  } else if (!std::isfinite(p_.Lc)) {
    bad("Lc must be finite (or NaN to compute it from L)");
  }
  Lc_ = p_.Lc;

  // Padded 4x4 augmented model: indices 0 f, 1 f_dot, 2 u_{k-1} (zero if Td = 0), 3 p.
  Phi_r_.setZero();
  Gam_r_.setZero();
  Lr_.setZero();
  if (has_delay_) {
    Phi_r_.topLeftCorner<3, 3>() = Phi_d;
    Phi_r_.block<3, 1>(0, 3) = Gam_d;
    Gam_r_.head<3>() = Gam_d;
    Lr_.head<3>() = p_.L;
  } else {
    Phi_r_.topLeftCorner<2, 2>() = Phi_d;
    Phi_r_.block<2, 1>(0, 3) = Gam_d;
    Gam_r_.head<2>() = Gam_d;
    Lr_.head<2>() = p_.L;
  }
  Phi_r_(3, 3) = 1.0;
  Lr_(3) = 1.0;
  Qm_.setZero();
  Qm_.diagonal() = p_.Q;
  if (!has_delay_) Qm_(2, 2) = 0.0;
}

void Aob::setNoise(double R_init, bool fixed_R) {
  if (!std::isfinite(R_init) || R_init <= 0.0) bad("R_init must be finite and > 0 (got " + num(R_init) + ")");
  p_.R_init = R_init;
  p_.fixed_R = fixed_R;
  if (fixed_R || count_ < buf_.size()) R_ = std::max(p_.R_init, p_.R_floor);
}

void Aob::setModelStiffness(double ks) {
  if (!std::isfinite(ks) || ks <= 0.0) bad("stiffness ks must be finite and > 0 (got " + num(ks) + ")");
  applyStiffness(ks);
  ks_nominal_ = ks;
  k_v_ = ks;
}

void Aob::applyStiffness(double ks) {
  // The design keeps its poles (aob.hpp): only ks's entries of the model and L1, L2, Lc
  // change; the nominal closed loop stays stable, so build()'s checks are not repeated.
  const double s = p_.ks / ks;
  p_.ks = ks;
  p_.L(0) *= s;
  p_.L(1) *= s;
  p_.Lc *= s;
  Lc_ = p_.Lc;
  Lr_(0) = p_.L(0);
  Lr_(1) = p_.L(1);
  double g0_f, g0_v, g1_f, g1_v;
  discreteEntries(p_.h, ks, std::min(std::max(p_.Td, 0.0), p_.h), g0_f, g0_v, g1_f, g1_v);
  if (has_delay_) {  // Phi_d(0:2, 2) = Gam1, Gam_d = [Gam0; 1]; Phi_r(:, 3) = Gam_d
    Phi_r_(0, 2) = g1_f;
    Phi_r_(1, 2) = g1_v;
  }
  Gam_r_(0) = g0_f;
  Gam_r_(1) = g0_v;
  Phi_r_(0, 3) = g0_f;
  Phi_r_(1, 3) = g0_v;
}

double Aob::stiffnessEstimate() const {
  return p_.stiffness.enabled || p_.velocity_stiffness ? est_.estimate() : std::numeric_limits<double>::quiet_NaN();
}

double Aob::stiffnessStddev() const {
  return p_.stiffness.enabled || p_.velocity_stiffness ? est_.stddev() : std::numeric_limits<double>::quiet_NaN();
}

void Aob::reset(double f_measured) {
  edge_w_ = 0.0;
  have_fd_ = false;
  Qm_(3, 3) = p_.Q(3);
  x_.setZero();
  if (std::isfinite(f_measured)) x_(0) = f_measured;
  P_ = Qm_;
  K_.setZero();
  u_prev_ = 0.0;
  r_prev_ = 0.0;
  head_ = count_ = since_recompute_ = 0;
  sumsq_ = y1_ = y2_ = mean_ = m2_ = 0.0;
  n_hist_ = 0;
  est_.reset(x_(0), p_.ks);
  k_v_ = ks_nominal_;
  R_ = std::max(p_.R_init, p_.R_floor);
  status_ = ForceStatus::Ok;
  faults_ = kSensorPlausible;
  limited_ = missed_ = recovering_ = have_last_y_ = false;
  last_y_ = 0.0;
  same_count_ = n_pending_ = 0;
  counts_ = AobCounts();
}

void Aob::setState(const Eigen::VectorXd& xhat, double u_prev) {
  if (xhat.size() != dim())
    bad("setState: xhat must have size " + std::to_string(dim()) + ", got " + std::to_string(xhat.size()));
  if (!xhat.allFinite() || !std::isfinite(u_prev)) bad("setState: state must be finite");
  x_.setZero();
  if (has_delay_) {
    x_ = xhat;
  } else {
    x_(0) = xhat(0);
    x_(1) = xhat(1);
    x_(3) = xhat(2);
  }
  u_prev_ = u_prev;
  P_ = Qm_;
}

void Aob::pushReading(double y) {
  // the paper's estimator: sample variance of the last N readings (running mean / M2)
  const std::size_t N = buf_.size();
  if (count_ < N) {
    buf_[head_] = y;
    head_ = (head_ + 1) % N;
    ++count_;
    const double d = y - mean_;
    mean_ += d / static_cast<double>(count_);
    m2_ += d * (y - mean_);
    return;
  }
  const double old = buf_[head_];
  buf_[head_] = y;
  head_ = (head_ + 1) % N;
  if (++since_recompute_ >= N) {  // exact two-pass recomputation once per window length
    since_recompute_ = 0;
    double s = 0.0;
    for (double v : buf_) s += v;
    mean_ = s / static_cast<double>(N);
    double m2 = 0.0;
    for (double v : buf_) m2 += (v - mean_) * (v - mean_);
    m2_ = m2;
  } else {
    const double new_mean = mean_ + (y - old) / static_cast<double>(N);
    m2_ += (y - old) * (y - new_mean + old - mean_);
    mean_ = new_mean;
    if (m2_ < 0.0) m2_ = 0.0;
  }
}

double Aob::windowVariance() const {
  if (p_.variance_from_readings) return m2_ / static_cast<double>(count_ - 1);
  return sumsq_ / (6.0 * static_cast<double>(count_));  // 6 = 1 + 4 + 1, the weights squared
}

void Aob::pushSample(double y) {
  if (p_.variance_from_readings) {
    pushReading(y);
    return;
  }
  // d = y_k - 2 y_{k-1} + y_{k-2}: E d^2 = 6 R for white noise; the force itself adds only
  // f_ddot h^2 (aob.md section 9), so a commanded step does not inflate R.
  if (n_hist_ < 2) {
    y2_ = y1_;
    y1_ = y;
    ++n_hist_;
    return;
  }
  const double d = y - 2.0 * y1_ + y2_;
  y2_ = y1_;
  y1_ = y;
  const std::size_t N = buf_.size();
  if (count_ < N) {
    buf_[head_] = d;
    head_ = (head_ + 1) % N;
    ++count_;
    sumsq_ += d * d;
    return;
  }
  const double old = buf_[head_];
  buf_[head_] = d;
  head_ = (head_ + 1) % N;
  if (++since_recompute_ >= N) {  // exact sum once per window length bounds round-off drift
    since_recompute_ = 0;
    double s = 0.0;
    for (double v : buf_) s += v * v;
    sumsq_ = s;
  } else {
    sumsq_ += d * d - old * old;
    if (sumsq_ < 0.0) sumsq_ = 0.0;
  }
}


void Aob::flushPending(bool genuine) {
  // A run of gate rejections ends: a real change enters the window as read, isolated
  // outliers only clamped to the gate (bounded contribution to the variance).
  for (int i = 0; i < n_pending_; ++i) pushSample(genuine ? pending_raw_[i] : pending_clamped_[i]);
  n_pending_ = 0;
}

ForceStatus Aob::update(double y, double f_desired, double v_normal, double& u) {
  ForceStatus st = ForceStatus::Ok;
  faults_ = kSensorPlausible;
  limited_ = false;
  double r = r_prev_;
  if (std::isfinite(f_desired)) {
    r = Lc_ * f_desired;
  } else {
    st = ForceStatus::MeasurementRejected;
  }

  // 0. plausibility of the reading itself (aob.md sec. 8)
  bool y_ok = std::isfinite(y) && std::abs(y) <= p_.max_abs_reading;
  if (!y_ok) {
    faults_ |= kSensorDropout;
    st = ForceStatus::MeasurementRejected;
    ++counts_.dropout;
  } else if (p_.stuck_samples > 0) {
    if (have_last_y_ && y == last_y_) {
      if (same_count_ < p_.stuck_samples) ++same_count_;
    } else {
      same_count_ = 0;
    }
    have_last_y_ = true;
    last_y_ = y;
    if (same_count_ + 1 >= p_.stuck_samples) {
      faults_ |= kSensorStuck;
      y_ok = false;
      ++counts_.stuck;
    }
  }

  // command-aware process noise (aob.md sec. 11): q_p raised at a command edge, decaying
  // back to Q[3]; it enters through the Riccati step below, so the gain changes smoothly
  if (!std::isnan(p_.q_p_edge)) {
    // w follows the command's change in this cycle, in proportion below edge_min (continuous in the
    // command: no step size where the raise switches on); edge_min's default is the designed noise,
    // 3 sqrt(R_init), not the on-line R: roughness inflates R while sliding, and a commanded step is
    // no smaller a transient for it (with 3 sqrt(R) 4.1's 5 N steps on a sliding tip never counted)
    const double fd = std::isfinite(f_desired) ? f_desired : fd_prev_;
    const double emin = std::isnan(p_.edge_min) ? 3.0 * std::sqrt(p_.R_init) : p_.edge_min;
    const double step = have_fd_ ? std::abs(fd - fd_prev_) : 0.0;
    const double w_in = emin > 0.0 ? std::min(1.0, step / emin) : (step > 0.0 ? 1.0 : 0.0);
    edge_w_ = std::max(edge_w_ * edge_decay_, w_in);
    fd_prev_ = fd;
    have_fd_ = true;
    Qm_(3, 3) = p_.Q(3) + (p_.q_p_edge - p_.Q(3)) * edge_w_;
  }

  // 2. Riccati step on the open-loop Phi_r; the covariance stops growing in a long outage
  // (bounded gains when readings return, no overflow)
  Eigen::Matrix4d P1 = Phi_r_ * P_ * Phi_r_.transpose() + Qm_;
  if (!(P1.diagonal().maxCoeff() <= 1e12)) P1 = P_;
  // 3. prediction: Phi_n xhat + Gam_r r_{k-1} == Phi_r xhat + Gam_r u_{k-1}
  const Eigen::Vector4d xbar = Phi_r_ * x_ + Gam_r_ * u_prev_;
  bool correct = false;
  double nu = 0.0;
  if (!y_ok) {
    flushPending(false);
    missed_ = true;
    n_hist_ = 0;  // no second difference across the gap
  } else {
    nu = y - xbar(0);
    // Gate variance: the last R (not yet including y), at least gate_floor, and while the
    // window fills at least the variance of the samples it has.
    double Rg = std::max(R_, p_.gate_floor);
    if (count_ < buf_.size() && count_ >= 2) Rg = std::max(Rg, windowVariance());
    const double bound = std::sqrt(p_.gate * (P1(0, 0) + Rg));
    if (missed_) {  // readings return after a dropout / stuck reading
      missed_ = false;
      recovering_ = true;
    }
    if (recovering_) {  // the correction is the Kalman one; the command is bounded below
      pushSample(y);
      correct = true;
    } else if (count_ >= static_cast<std::size_t>(kAobGateWarmup) && !(std::abs(nu) <= bound)) {  // innovation gate
      faults_ |= kSensorInnovation;
      ++counts_.rejected;
      pending_raw_[n_pending_] = y;
      pending_clamped_[n_pending_] = nu > 0.0 ? xbar(0) + bound : xbar(0) - bound;
      if (++n_pending_ >= p_.gate_accept) {  // a real change: accept it (the window too)
        flushPending(true);
        ++counts_.accepted;
        correct = true;
      }
    } else {
      flushPending(false);
      pushSample(y);
      correct = true;
    }
  }

  // 1. variance window -> R_k (the window includes this cycle's sample)
  if (correct && !p_.fixed_R && count_ >= buf_.size()) {
    const double var = windowVariance();
    R_ = std::isfinite(var) ? std::max(var, p_.R_floor) : R_;
  }

  if (correct) {
    const double S = P1(0, 0) + R_;
    K_ = P1.col(0) / S;
    x_ = xbar + K_ * nu;
    P_ = P1 - K_ * P1.row(0);
    P_ = 0.5 * (P_ + P_.transpose()).eval();
  } else {  // predict only
    K_.setZero();
    x_ = xbar;
    P_ = P1;
  }

  // velocity-aided observer (aob.md sec. 12): the contact's normal velocity from the encoders is a
  // second, sequential scalar measurement, v = f_dot / k_s (k_s the design's, re-scaled with the
  // stiffness estimate); it carries the force's rate without the force sensor's noise, so f_dot and
  // the active state are no longer inferred from the readings' noisy curvature
  if (!std::isnan(p_.velocity_variance) && std::isfinite(v_normal)) {
    const double c = 1.0 / (p_.velocity_stiffness ? k_v_ : p_.ks);
    const Eigen::Vector4d Pc = P_.col(1) * c;
    const double S = c * Pc(1) + p_.velocity_variance;
    const Eigen::Vector4d Kv = Pc / S;
    x_ += Kv * (v_normal - c * x_(1));
    P_ -= Kv * Pc.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
  }

  // on-line stiffness (aob.md sec. 10): readings the observer used, the normal velocity,
  // this cycle's force estimate (loaded contact); re-design once the estimate is off the
  // model by more than redesign_fraction and by more than `significance` standard
  // deviations; while the data do not fit the spring: the nominal model
  if (p_.stiffness.enabled || p_.velocity_stiffness) {
    // while the variance window fills, R_init is a guess: the regression weighs the readings
    // by at least the variance of the samples the window has (a too small R makes it
    // over-confident: 4.1's sliding noise is 100 N^2, R_init 1 N^2), from the gate's warm-up on
    double R_est = R_;
    bool r_known = true;
    if (!p_.fixed_R && count_ < buf_.size()) {
      r_known = count_ >= static_cast<std::size_t>(kAobGateWarmup);
      if (r_known) R_est = std::max(R_, windowVariance());
    }
    const bool updated = est_.update(y, correct && faults_ == kSensorPlausible && r_known, v_normal, R_est, x_(0));
    const double k = est_.estimate(), dk = std::abs(k - p_.ks);
    // the velocity measurement's k_v (sec. 13): only from a fresh, trusted and confident estimate,
    // low-passed (one step's data do not swing it) and bounded around the nominal model
    if (p_.velocity_stiffness && updated && est_.trusted() &&
        est_.stddev() <= p_.velocity_stiffness_confidence * k) {
      const double lo = p_.velocity_stiffness_range(0) * ks_nominal_, hi = p_.velocity_stiffness_range(1) * ks_nominal_;
      k_v_ += k_v_alpha_ * (std::min(std::max(k, lo), hi) - k_v_);
    }
    if (!p_.stiffness.enabled) {
      // no re-design: the design keeps the nominal model
    } else if (!est_.trusted()) {
      if (p_.ks != ks_nominal_) {
        const double s = p_.ks / ks_nominal_;
        applyStiffness(ks_nominal_);
        r *= s;
        ++counts_.fallbacks;
      }
    } else if (dk > p_.stiffness.redesign_fraction * p_.ks && dk > p_.stiffness.significance * est_.stddev()) {
      const double s = p_.ks / k;
      applyStiffness(k);
      r *= s;  // r = Lc f_desired with the new Lc
      ++counts_.redesigned;
    }
  }

  // 4-5. reference and command
  double uk = r - Lr_.dot(x_);
  if (!std::isfinite(uk)) {  // cannot happen with finite inputs; never emit a non-finite u
    uk = u_prev_;
    x_ = xbar.allFinite() ? xbar : x_;
    st = ForceStatus::MeasurementRejected;
  }
  // readings returned after a dropout / stuck reading: the estimate may have drifted far,
  // so the command moves at most by the change a gate-sized innovation would make
  // (L1 sqrt(gate R)) per cycle until it is within that of the unbounded one
  if (recovering_ && y_ok) {
    const double du = Lr_(0) * std::sqrt(p_.gate * std::max(R_, p_.gate_floor));
    if (std::abs(uk - u_prev_) > du) {
      uk = uk > u_prev_ ? u_prev_ + du : u_prev_ - du;
      faults_ |= kSensorRecovering;
      ++counts_.recovering;
    } else {
      recovering_ = false;
    }
  }
  // optional normal-velocity bound: v after the command still in flight (u_{k-1} for Td)
  // and this one (h) within +-v_max, approached with the time constant v_time
  if (std::isfinite(p_.v_max) && std::isfinite(v_normal)) {
    const double v_pred = v_normal + p_.Td * u_prev_;
    const double hi = (p_.v_max - v_pred) / p_.v_time, lo = (-p_.v_max - v_pred) / p_.v_time;
    if (uk > hi || uk < lo) {  // hi > lo: v_max > 0
      uk = std::min(std::max(uk, lo), hi);
      limited_ = true;
      ++counts_.velocity_limited;
    }
  }
  u = uk;
  u_prev_ = uk;
  r_prev_ = r;
  status_ = st;
  return st;
}

void Aob::setAppliedCommand(double u_applied) {
  if (std::isfinite(u_applied)) u_prev_ = u_applied;
}

Eigen::VectorXd Aob::compress(const Eigen::Vector4d& v) const {
  if (has_delay_) return v;
  Eigen::VectorXd out(3);
  out << v(0), v(1), v(3);
  return out;
}

Eigen::MatrixXd Aob::compress(const Eigen::Matrix4d& m) const {
  if (has_delay_) return m;
  const int idx[3] = {0, 1, 3};
  Eigen::MatrixXd out(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m(idx[i], idx[j]);
  return out;
}

Eigen::VectorXd Aob::xhat() const { return compress(x_); }
Eigen::VectorXd Aob::K() const { return compress(K_); }
Eigen::MatrixXd Aob::P() const { return compress(P_); }
Eigen::VectorXd Aob::L() const { return p_.L; }
Eigen::VectorXd Aob::Lr() const { return compress(Lr_); }
Eigen::MatrixXd Aob::PhiR() const { return compress(Phi_r_); }
Eigen::VectorXd Aob::GamR() const { return compress(Gam_r_); }
Eigen::MatrixXd Aob::PhiN() const {
  const Eigen::Matrix4d Pn = Phi_r_ - Gam_r_ * Lr_.transpose();
  return compress(Pn);
}

}  // namespace multicontact

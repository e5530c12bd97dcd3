// Active observer force controller (see aob.hpp and docs/design/aob.md).
// Eigen and the standard library only; aobReset / aobUpdate allocate nothing.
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

// --- the model ----------------------------------------------------------------------------

AobModel::AobModel(const AobParams& params) : p(params) {
  Eigen::MatrixXd Phi_d;
  Eigen::VectorXd Gam_d;
  aobDiscretize(p.h, p.ks, p.Td, Phi_d, Gam_d);
  has_delay = Phi_d.rows() == 3;
  const Eigen::Index n = Phi_d.rows();

  if (p.L.size() != n)
    bad("L must have size " + std::to_string(n) + (has_delay ? " (Td > 0: [L1, L2, L3])" : " (Td = 0: [L1, L2])") +
        ", got size " + std::to_string(p.L.size()));
  if (!p.L.allFinite()) bad("L must be finite");
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(p.Q(i)) || p.Q(i) < 0.0)
      bad("Q diagonal entries must be finite and >= 0 (Q[" + std::to_string(i) + "] = " + num(p.Q(i)) + ")");
  if (p.window < 2) bad("window must be >= 2 samples (got " + std::to_string(p.window) + ")");
  if (!std::isfinite(p.R_floor) || p.R_floor <= 0.0)
    bad("R_floor must be finite and > 0 (got " + num(p.R_floor) + ")");
  if (!std::isfinite(p.R_init) || p.R_init <= 0.0)
    bad("R_init must be finite and > 0 (got " + num(p.R_init) + ")");
  if (std::isnan(p.gate) || p.gate <= 0.0) bad("gate must be > 0 (inf: off; got " + num(p.gate) + ")");
  if (!std::isfinite(p.gate_floor) || p.gate_floor < 0.0)
    bad("gate_floor must be finite and >= 0 (got " + num(p.gate_floor) + ")");
  if (p.gate_accept < 1 || p.gate_accept > kAobMaxGateAccept)
    bad("gate_accept must lie in [1, " + std::to_string(kAobMaxGateAccept) + "] (got " +
        std::to_string(p.gate_accept) + ")");
  if (p.stuck_samples < 0 || p.stuck_samples == 1)
    bad("stuck_samples must be 0 (off) or >= 2 (got " + std::to_string(p.stuck_samples) + ")");
  if (std::isnan(p.max_abs_reading) || p.max_abs_reading <= 0.0)
    bad("max_abs_reading must be > 0 (got " + num(p.max_abs_reading) + ")");
  if (std::isnan(p.v_max) || p.v_max <= 0.0) bad("v_max must be > 0 (inf: off; got " + num(p.v_max) + ")");
  if (!std::isfinite(p.v_time) || p.v_time < p.h)
    bad("v_time must be finite and >= h (got " + num(p.v_time) + ", h = " + num(p.h) + ")");
  if (!std::isnan(p.q_p_edge) && !(std::isfinite(p.q_p_edge) && p.q_p_edge >= 0.0))
    bad("q_p_edge must be finite and >= 0 (NaN: off; got " + num(p.q_p_edge) + ")");
  if (!std::isfinite(p.edge_time) || p.edge_time < p.h)
    bad("edge_time must be finite and >= h (got " + num(p.edge_time) + ", h = " + num(p.h) + ")");
  if (!std::isnan(p.edge_min) && !(std::isfinite(p.edge_min) && p.edge_min >= 0.0))
    bad("edge_min must be finite and >= 0 (NaN: 3 sqrt(R_init); got " + num(p.edge_min) + ")");
  edge_decay = std::exp(-p.h / p.edge_time);
  if (!std::isnan(p.velocity_variance) && !(std::isfinite(p.velocity_variance) && p.velocity_variance > 0.0))
    bad("velocity_variance must be finite and > 0 (NaN: off; got " + num(p.velocity_variance) + ")");
  if (p.velocity_stiffness) {
    if (std::isnan(p.velocity_variance)) bad("velocity_stiffness needs velocity_variance (the velocity-aided observer)");
    if (!std::isfinite(p.velocity_stiffness_time) || p.velocity_stiffness_time < p.h)
      bad("velocity_stiffness_time must be finite and >= h (got " + num(p.velocity_stiffness_time) + ")");
    if (!std::isfinite(p.velocity_stiffness_confidence) || p.velocity_stiffness_confidence <= 0.0)
      bad("velocity_stiffness_confidence must be finite and > 0 (got " + num(p.velocity_stiffness_confidence) + ")");
    const Eigen::Vector2d& b = p.velocity_stiffness_range;
    if (!b.allFinite() || !(b(0) > 0.0) || !(b(0) <= 1.0) || !(b(1) >= 1.0))
      bad("velocity_stiffness_range must satisfy 0 < [0] <= 1 <= [1] (got [" + num(b(0)) + ", " + num(b(1)) + "])");
  }
  k_v_alpha = 1.0 - std::exp(-p.h / p.velocity_stiffness_time);

  // Nominal closed loop must be stable.
  const Eigen::MatrixXd Acl = Phi_d - Gam_d * p.L.transpose();
  if (!schurStable(Acl))
    bad("L does not stabilise the nominal model (Phi_d - Gam_d L has a pole on or outside the unit circle)");

  if (std::isnan(p.Lc)) {
    p.Lc = aobReferenceGain(Phi_d, Gam_d, p.L);
  } else if (!std::isfinite(p.Lc)) {
    bad("Lc must be finite (or NaN to compute it from L)");
  }
  design.Lc = p.Lc;

  // Padded 4x4 augmented model: indices 0 f, 1 f_dot, 2 u_{k-1} (zero if Td = 0), 3 p.
  design.Phi_r.setZero();
  design.Gam_r.setZero();
  design.Lr.setZero();
  if (has_delay) {
    design.Phi_r.topLeftCorner<3, 3>() = Phi_d;
    design.Phi_r.block<3, 1>(0, 3) = Gam_d;
    design.Gam_r.head<3>() = Gam_d;
    design.Lr.head<3>() = p.L;
  } else {
    design.Phi_r.topLeftCorner<2, 2>() = Phi_d;
    design.Phi_r.block<2, 1>(0, 3) = Gam_d;
    design.Gam_r.head<2>() = Gam_d;
    design.Lr.head<2>() = p.L;
  }
  design.Phi_r(3, 3) = 1.0;
  design.Lr(3) = 1.0;
  Q.setZero();
  Q.diagonal() = p.Q;
  if (!has_delay) Q(2, 2) = 0.0;
  design.ks = p.ks;
  est = StiffnessEstimatorModel(p.stiffness, p.h, p.ks);  // validates its parameters, resolves its NaN bounds
  p.stiffness = est.p;
}

namespace {

// The design re-scaled to the stiffness ks keeping its poles (aob.hpp): only ks's entries of the
// model and L1, L2, Lc change (by ks_old / ks); the nominal closed loop stays stable, so the model's
// checks are not repeated. No allocation.
void rescale(AobDiscreteDesign& g, const AobModel& m, double ks) {
  const double s = g.ks / ks;
  g.ks = ks;
  g.Lr(0) *= s;
  g.Lr(1) *= s;
  g.Lc *= s;
  double g0_f, g0_v, g1_f, g1_v;
  discreteEntries(m.p.h, ks, std::min(std::max(m.p.Td, 0.0), m.p.h), g0_f, g0_v, g1_f, g1_v);
  if (m.has_delay) {  // Phi_d(0:2, 2) = Gam1, Gam_d = [Gam0; 1]; Phi_r(:, 3) = Gam_d
    g.Phi_r(0, 2) = g1_f;
    g.Phi_r(1, 2) = g1_v;
  }
  g.Gam_r(0) = g0_f;
  g.Gam_r(1) = g0_v;
  g.Phi_r(0, 3) = g0_f;
  g.Phi_r(1, 3) = g0_v;
}

void pushReading(AobData& d, double y) {
  // the paper's estimator: sample variance of the last N readings (running mean / M2)
  const std::size_t N = d.buf.size();
  if (d.count < N) {
    d.buf[d.head] = y;
    d.head = (d.head + 1) % N;
    ++d.count;
    const double dev = y - d.mean;
    d.mean += dev / static_cast<double>(d.count);
    d.m2 += dev * (y - d.mean);
    return;
  }
  const double old = d.buf[d.head];
  d.buf[d.head] = y;
  d.head = (d.head + 1) % N;
  if (++d.since_recompute >= N) {  // exact two-pass recomputation once per window length
    d.since_recompute = 0;
    double s = 0.0;
    for (double v : d.buf) s += v;
    d.mean = s / static_cast<double>(N);
    double m2 = 0.0;
    for (double v : d.buf) m2 += (v - d.mean) * (v - d.mean);
    d.m2 = m2;
  } else {
    const double new_mean = d.mean + (y - old) / static_cast<double>(N);
    d.m2 += (y - old) * (y - new_mean + old - d.mean);
    d.mean = new_mean;
    if (d.m2 < 0.0) d.m2 = 0.0;
  }
}

double windowVariance(const AobModel& m, const AobData& d) {
  if (m.p.variance_from_readings) return d.m2 / static_cast<double>(d.count - 1);
  return d.sumsq / (6.0 * static_cast<double>(d.count));  // 6 = 1 + 4 + 1, the weights squared
}

void pushSample(const AobModel& m, AobData& d, double y) {
  if (m.p.variance_from_readings) {
    pushReading(d, y);
    return;
  }
  // e = y_k - 2 y_{k-1} + y_{k-2}: E e^2 = 6 R for white noise; the force itself adds only
  // f_ddot h^2 (aob.md section 9), so a commanded step does not inflate R.
  if (d.n_hist < 2) {
    d.y2 = d.y1;
    d.y1 = y;
    ++d.n_hist;
    return;
  }
  const double e = y - 2.0 * d.y1 + d.y2;
  d.y2 = d.y1;
  d.y1 = y;
  const std::size_t N = d.buf.size();
  if (d.count < N) {
    d.buf[d.head] = e;
    d.head = (d.head + 1) % N;
    ++d.count;
    d.sumsq += e * e;
    return;
  }
  const double old = d.buf[d.head];
  d.buf[d.head] = e;
  d.head = (d.head + 1) % N;
  if (++d.since_recompute >= N) {  // exact sum once per window length bounds round-off drift
    d.since_recompute = 0;
    double s = 0.0;
    for (double v : d.buf) s += v * v;
    d.sumsq = s;
  } else {
    d.sumsq += e * e - old * old;
    if (d.sumsq < 0.0) d.sumsq = 0.0;
  }
}

void flushPending(const AobModel& m, AobData& d, bool genuine) {
  // A run of gate rejections ends: a real change enters the window as read, isolated
  // outliers only clamped to the gate (bounded contribution to the variance).
  for (int i = 0; i < d.n_pending; ++i) pushSample(m, d, genuine ? d.pending_raw[i] : d.pending_clamped[i]);
  d.n_pending = 0;
}

}  // namespace

// --- the data and the cycle -------------------------------------------------------------------

AobData::AobData(const AobModel& model) : design(model.design), Q(model.Q) {
  buf.assign(static_cast<std::size_t>(model.p.window), 0.0);
  aobReset(model, *this, 0.0);
}

void aobReset(const AobModel& m, AobData& d, double f_measured) {
  d.edge_w = 0.0;
  d.have_fd = false;
  d.Q(3, 3) = m.p.Q(3);
  d.x.setZero();
  if (std::isfinite(f_measured)) d.x(0) = f_measured;
  d.P = d.Q;
  d.K.setZero();
  d.u_prev = 0.0;
  d.r_prev = 0.0;
  d.head = d.count = d.since_recompute = 0;
  d.sumsq = d.y1 = d.y2 = d.mean = d.m2 = 0.0;
  d.n_hist = 0;
  stiffnessReset(m.est, d.est, d.x(0), d.design.ks);
  d.k_v = m.p.ks;
  d.R = std::max(m.p.R_init, m.p.R_floor);
  d.status = ForceStatus::Ok;
  d.faults = kSensorPlausible;
  d.limited = d.missed = d.recovering = d.have_last_y = false;
  d.last_y = 0.0;
  d.same_count = d.n_pending = 0;
  d.counts = AobCounts();
}

ForceStatus aobUpdate(const AobModel& m, AobData& d, double y, double f_desired, double v_normal, double& u) {
  ForceStatus st = ForceStatus::Ok;
  d.faults = kSensorPlausible;
  d.limited = false;
  double r = d.r_prev;
  if (std::isfinite(f_desired)) {
    r = d.design.Lc * f_desired;
  } else {
    st = ForceStatus::MeasurementRejected;
  }

  // 0. plausibility of the reading itself (aob.md sec. 8)
  bool y_ok = std::isfinite(y) && std::abs(y) <= m.p.max_abs_reading;
  if (!y_ok) {
    d.faults |= kSensorDropout;
    st = ForceStatus::MeasurementRejected;
    ++d.counts.dropout;
  } else if (m.p.stuck_samples > 0) {
    if (d.have_last_y && y == d.last_y) {
      if (d.same_count < m.p.stuck_samples) ++d.same_count;
    } else {
      d.same_count = 0;
    }
    d.have_last_y = true;
    d.last_y = y;
    if (d.same_count + 1 >= m.p.stuck_samples) {
      d.faults |= kSensorStuck;
      y_ok = false;
      ++d.counts.stuck;
    }
  }

  // command-aware process noise (aob.md sec. 11): q_p raised at a command edge, decaying
  // back to Q[3]; it enters through the Riccati step below, so the gain changes smoothly
  if (!std::isnan(m.p.q_p_edge)) {
    // w follows the command's change in this cycle, in proportion below edge_min (continuous in the
    // command: no step size where the raise switches on); edge_min's default is the designed noise,
    // 3 sqrt(R_init), not the on-line R: roughness inflates R while sliding, and a commanded step is
    // no smaller a transient for it (with 3 sqrt(R) 4.1's 5 N steps on a sliding tip never counted)
    const double fd = std::isfinite(f_desired) ? f_desired : d.fd_prev;
    const double emin = std::isnan(m.p.edge_min) ? 3.0 * std::sqrt(m.p.R_init) : m.p.edge_min;
    const double step = d.have_fd ? std::abs(fd - d.fd_prev) : 0.0;
    const double w_in = emin > 0.0 ? std::min(1.0, step / emin) : (step > 0.0 ? 1.0 : 0.0);
    d.edge_w = std::max(d.edge_w * m.edge_decay, w_in);
    d.fd_prev = fd;
    d.have_fd = true;
    d.Q(3, 3) = m.p.Q(3) + (m.p.q_p_edge - m.p.Q(3)) * d.edge_w;
  }

  // 2. Riccati step on the open-loop Phi_r; the covariance stops growing in a long outage
  // (bounded gains when readings return, no overflow)
  Eigen::Matrix4d P1 = d.design.Phi_r * d.P * d.design.Phi_r.transpose() + d.Q;
  if (!(P1.diagonal().maxCoeff() <= 1e12)) P1 = d.P;
  // 3. prediction: Phi_n xhat + Gam_r r_{k-1} == Phi_r xhat + Gam_r u_{k-1}
  const Eigen::Vector4d xbar = d.design.Phi_r * d.x + d.design.Gam_r * d.u_prev;
  bool correct = false;
  double nu = 0.0;
  if (!y_ok) {
    flushPending(m, d, false);
    d.missed = true;
    d.n_hist = 0;  // no second difference across the gap
  } else {
    nu = y - xbar(0);
    // Gate variance: the last R (not yet including y), at least gate_floor, and while the
    // window fills at least the variance of the samples it has.
    double Rg = std::max(d.R, m.p.gate_floor);
    if (d.count < d.buf.size() && d.count >= 2) Rg = std::max(Rg, windowVariance(m, d));
    const double bound = std::sqrt(m.p.gate * (P1(0, 0) + Rg));
    if (d.missed) {  // readings return after a dropout / stuck reading
      d.missed = false;
      d.recovering = true;
    }
    if (d.recovering) {  // the correction is the Kalman one; the command is bounded below
      pushSample(m, d, y);
      correct = true;
    } else if (d.count >= static_cast<std::size_t>(kAobGateWarmup) && !(std::abs(nu) <= bound)) {  // innovation gate
      d.faults |= kSensorInnovation;
      ++d.counts.rejected;
      d.pending_raw[d.n_pending] = y;
      d.pending_clamped[d.n_pending] = nu > 0.0 ? xbar(0) + bound : xbar(0) - bound;
      if (++d.n_pending >= m.p.gate_accept) {  // a real change: accept it (the window too)
        flushPending(m, d, true);
        ++d.counts.accepted;
        correct = true;
      }
    } else {
      flushPending(m, d, false);
      pushSample(m, d, y);
      correct = true;
    }
  }

  // 1. variance window -> R_k (the window includes this cycle's sample)
  if (correct && !m.p.fixed_R && d.count >= d.buf.size()) {
    const double var = windowVariance(m, d);
    d.R = std::isfinite(var) ? std::max(var, m.p.R_floor) : d.R;
  }

  if (correct) {
    const double S = P1(0, 0) + d.R;
    d.K = P1.col(0) / S;
    d.x = xbar + d.K * nu;
    d.P = P1 - d.K * P1.row(0);
    d.P = 0.5 * (d.P + d.P.transpose()).eval();
  } else {  // predict only
    d.K.setZero();
    d.x = xbar;
    d.P = P1;
  }

  // velocity-aided observer (aob.md sec. 12): the contact's normal velocity from the encoders is a
  // second, sequential scalar measurement, v = f_dot / k_s (k_s the design's, re-scaled with the
  // stiffness estimate); it carries the force's rate without the force sensor's noise, so f_dot and
  // the active state are no longer inferred from the readings' noisy curvature
  if (!std::isnan(m.p.velocity_variance) && std::isfinite(v_normal)) {
    const double c = 1.0 / (m.p.velocity_stiffness ? d.k_v : d.design.ks);
    const Eigen::Vector4d Pc = d.P.col(1) * c;
    const double S = c * Pc(1) + m.p.velocity_variance;
    const Eigen::Vector4d Kv = Pc / S;
    d.x += Kv * (v_normal - c * d.x(1));
    d.P -= Kv * Pc.transpose();
    d.P = 0.5 * (d.P + d.P.transpose()).eval();
  }

  // on-line stiffness (aob.md sec. 10): readings the observer used, the normal velocity,
  // this cycle's force estimate (loaded contact); re-design once the estimate is off the
  // model by more than redesign_fraction and by more than `significance` standard
  // deviations; while the data do not fit the spring: the nominal model
  if (m.p.stiffness.enabled || m.p.velocity_stiffness) {
    // while the variance window fills, R_init is a guess: the regression weighs the readings
    // by at least the variance of the samples the window has (a too small R makes it
    // over-confident: 4.1's sliding noise is 100 N^2, R_init 1 N^2), from the gate's warm-up on
    double R_est = d.R;
    bool r_known = true;
    if (!m.p.fixed_R && d.count < d.buf.size()) {
      r_known = d.count >= static_cast<std::size_t>(kAobGateWarmup);
      if (r_known) R_est = std::max(d.R, windowVariance(m, d));
    }
    const bool updated =
        stiffnessUpdate(m.est, d.est, y, correct && d.faults == kSensorPlausible && r_known, v_normal, R_est, d.x(0));
    const double k = stiffnessEstimate(m.est, d.est), dk = std::abs(k - d.design.ks);
    // the velocity measurement's k_v (sec. 13): only from a fresh, trusted and confident estimate,
    // low-passed (one step's data do not swing it) and bounded around the nominal model
    if (m.p.velocity_stiffness && updated && d.est.trusted &&
        stiffnessStddev(d.est) <= m.p.velocity_stiffness_confidence * k) {
      const double lo = m.p.velocity_stiffness_range(0) * m.p.ks, hi = m.p.velocity_stiffness_range(1) * m.p.ks;
      d.k_v += m.k_v_alpha * (std::min(std::max(k, lo), hi) - d.k_v);
    }
    if (!m.p.stiffness.enabled) {
      // no re-design: the design keeps the nominal model
    } else if (!d.est.trusted) {
      if (d.design.ks != m.p.ks) {
        const double s = d.design.ks / m.p.ks;
        rescale(d.design, m, m.p.ks);
        r *= s;
        ++d.counts.fallbacks;
      }
    } else if (dk > m.p.stiffness.redesign_fraction * d.design.ks &&
               dk > m.p.stiffness.significance * stiffnessStddev(d.est)) {
      const double s = d.design.ks / k;
      rescale(d.design, m, k);
      r *= s;  // r = Lc f_desired with the new Lc
      ++d.counts.redesigned;
    }
  }

  // 4-5. reference and command
  double uk = r - d.design.Lr.dot(d.x);
  if (!std::isfinite(uk)) {  // cannot happen with finite inputs; never emit a non-finite u
    uk = d.u_prev;
    d.x = xbar.allFinite() ? xbar : d.x;
    st = ForceStatus::MeasurementRejected;
  }
  // readings returned after a dropout / stuck reading: the estimate may have drifted far,
  // so the command moves at most by the change a gate-sized innovation would make
  // (L1 sqrt(gate R)) per cycle until it is within that of the unbounded one
  if (d.recovering && y_ok) {
    const double du = d.design.Lr(0) * std::sqrt(m.p.gate * std::max(d.R, m.p.gate_floor));
    if (std::abs(uk - d.u_prev) > du) {
      uk = uk > d.u_prev ? d.u_prev + du : d.u_prev - du;
      d.faults |= kSensorRecovering;
      ++d.counts.recovering;
    } else {
      d.recovering = false;
    }
  }
  // optional normal-velocity bound: v after the command still in flight (u_{k-1} for Td)
  // and this one (h) within +-v_max, approached with the time constant v_time
  if (std::isfinite(m.p.v_max) && std::isfinite(v_normal)) {
    const double v_pred = v_normal + m.p.Td * d.u_prev;
    const double hi = (m.p.v_max - v_pred) / m.p.v_time, lo = (-m.p.v_max - v_pred) / m.p.v_time;
    if (uk > hi || uk < lo) {  // hi > lo: v_max > 0
      uk = std::min(std::max(uk, lo), hi);
      d.limited = true;
      ++d.counts.velocity_limited;
    }
  }
  u = uk;
  d.u_prev = uk;
  d.r_prev = r;
  d.status = st;
  return st;
}

// --- Aob: the model and its data in step ---------------------------------------------------

Aob::Aob(const AobParams& params) : model_(params), data_(model_) {}

void Aob::reset(double f_measured) { aobReset(model_, data_, f_measured); }

ForceStatus Aob::update(double y, double f_desired, double v_normal, double& u) {
  return aobUpdate(model_, data_, y, f_desired, v_normal, u);
}

void Aob::setNoise(double R_init, bool fixed_R) {
  if (!std::isfinite(R_init) || R_init <= 0.0) bad("R_init must be finite and > 0 (got " + num(R_init) + ")");
  model_.p.R_init = R_init;
  model_.p.fixed_R = fixed_R;
  if (fixed_R || data_.count < data_.buf.size()) data_.R = std::max(model_.p.R_init, model_.p.R_floor);
}

void Aob::setModelStiffness(double ks) {
  if (!std::isfinite(ks) || ks <= 0.0) bad("stiffness ks must be finite and > 0 (got " + num(ks) + ")");
  rescale(data_.design, model_, ks);  // the design in use, from its own stiffness
  const double s = model_.p.ks / ks;  // the nominal one and its parameters
  model_.p.L(0) *= s;
  model_.p.L(1) *= s;
  model_.p.Lc *= s;
  rescale(model_.design, model_, ks);
  model_.p.ks = ks;
  data_.k_v = ks;
}

double Aob::stiffnessEstimate() const {
  return model_.p.stiffness.enabled || model_.p.velocity_stiffness ? multicontact::stiffnessEstimate(model_.est, data_.est)
                                                                   : std::numeric_limits<double>::quiet_NaN();
}

double Aob::stiffnessStddev() const {
  return model_.p.stiffness.enabled || model_.p.velocity_stiffness ? multicontact::stiffnessStddev(data_.est)
                                                                   : std::numeric_limits<double>::quiet_NaN();
}

void Aob::setState(const Eigen::VectorXd& xhat, double u_prev) {
  if (xhat.size() != dim())
    bad("setState: xhat must have size " + std::to_string(dim()) + ", got " + std::to_string(xhat.size()));
  if (!xhat.allFinite() || !std::isfinite(u_prev)) bad("setState: state must be finite");
  data_.x.setZero();
  if (model_.has_delay) {
    data_.x = xhat;
  } else {
    data_.x(0) = xhat(0);
    data_.x(1) = xhat(1);
    data_.x(3) = xhat(2);
  }
  data_.u_prev = u_prev;
  data_.P = data_.Q;
}

void Aob::setAppliedCommand(double u_applied) {
  if (std::isfinite(u_applied)) data_.u_prev = u_applied;
}

Eigen::VectorXd Aob::compress(const Eigen::Vector4d& v) const {
  if (model_.has_delay) return v;
  Eigen::VectorXd out(3);
  out << v(0), v(1), v(3);
  return out;
}

Eigen::MatrixXd Aob::compress(const Eigen::Matrix4d& m) const {
  if (model_.has_delay) return m;
  const int idx[3] = {0, 1, 3};
  Eigen::MatrixXd out(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m(idx[i], idx[j]);
  return out;
}

Eigen::VectorXd Aob::xhat() const { return compress(data_.x); }
Eigen::VectorXd Aob::K() const { return compress(data_.K); }
Eigen::MatrixXd Aob::P() const { return compress(data_.P); }
Eigen::VectorXd Aob::L() const { return data_.design.Lr.head(model_.has_delay ? 3 : 2); }
Eigen::VectorXd Aob::Lr() const { return compress(data_.design.Lr); }
Eigen::MatrixXd Aob::PhiR() const { return compress(data_.design.Phi_r); }
Eigen::VectorXd Aob::GamR() const { return compress(data_.design.Gam_r); }
Eigen::MatrixXd Aob::PhiN() const {
  const Eigen::Matrix4d Pn = data_.design.Phi_r - data_.design.Gam_r * data_.design.Lr.transpose();
  return compress(Pn);
}

}  // namespace multicontact

// The control law per cycle (controller.hpp): computeTorques and update on a ControllerModel
// and its ControllerData, allocation-free and never throwing. The set-up (Controller's members,
// the constructors and their checks) is in controller.cpp.
#include "multicontact/controller.hpp"

#include <cmath>
#include <limits>

namespace multicontact {

namespace {

void zeroOutput(ControllerData& d) {
  d.tau.setZero();
  d.Gamma.setZero();
  d.tau_posture.setZero();
}

// A cycle without a usable state: the last torque for up to bad_state_hold_cycles cycles in a
// row (an encoder glitch must not drop the arm under gravity), then zero.
void holdOrZeroOutput(const ControllerModel& model, ControllerData& d) {
  if (d.bad_state_cycles++ >= model.options.bad_state_hold_cycles) zeroOutput(d);
}

// out += sign J^T x for the first `rows` rows of a row-major J: one contiguous axpy per row
// (a few rows: Eigen's general matrix-vector product costs more than the arithmetic).
void addTransposed(const RowMatrixXd& J, int rows, const double* x, double sign, VectorXd& out) {
  const int n = static_cast<int>(out.size());
  double* o = out.data();
  for (int i = 0; i < rows; ++i) {
    const double a = sign * x[i];
    const double* r = J.row(i).data();
    for (int j = 0; j < n; ++j) o[j] += a * r[j];
  }
}

// q beyond its widened joint limits, or a base quaternion off unit norm: flagged, not obeyed
// (there is nothing to clamp a measurement to; the dynamics use it as given).
void checkPosition(const ControllerModel& model, ControllerData& d, const Eigen::Ref<const VectorXd>& q) {
  bool out = false;
  for (Eigen::Index i = 0; i < q.size(); ++i) out = out || q(i) < model.position_lo(i) || q(i) > model.position_hi(i);
  if (model.robot->floatingBase()) out = out || std::abs(q.segment<4>(3).squaredNorm() - 1.0) > 1e-3;
  if (out) d.status |= kInputOutOfRange;
}

// State checks and the dynamics; false (the last torque held, then zero) on a bad state. |q_dot| beyond its bound
// is clamped (kInputOutOfRange): a reading that the robot cannot reach is not obeyed.
bool beginCycle(const ControllerModel& model, ControllerData& d, const Eigen::Ref<const VectorXd>& q,
                const Eigen::Ref<const VectorXd>& qdot) {
  const RobotModel& robot = *model.robot;
  if (q.size() != robot.nq() || qdot.size() != robot.nv()) {
    d.status |= kBadSize;
  } else if (!q.allFinite() || !qdot.allFinite()) {
    d.status |= kNonFiniteState;
  } else {
    bool fast = false;
    for (int i = 0; i < robot.nv(); ++i) fast = fast || !(std::abs(qdot(i)) <= model.speed_bound(i));
    bool ok;
    if (fast) {
      d.status |= kInputOutOfRange;
      for (int i = 0; i < robot.nv(); ++i)
        d.qdot_bounded(i) = std::min(std::max(qdot(i), -model.speed_bound(i)), model.speed_bound(i));
      ok = computeDynamics(robot, d.robot, q, d.qdot_bounded);
    } else {
      ok = computeDynamics(robot, d.robot, q, qdot);
    }
    if (ok) {
      d.bad_state_cycles = 0;
      checkPosition(model, d, q);
      return true;
    }
    d.status |= kDynamicsFailed;
  }
  holdOrZeroOutput(model, d);
  return false;
}

// J_s and the rows of the contact space
void stackRows(const ControllerModel& model, ControllerData& d) {
  const RobotModel& robot = *model.robot;
  supportJacobian(robot, d.robot, model.supports, d.support);
  ContactSpace& cs = d.contact;
  cs.m = contactSpaceRows(model.contacts, d.contacts);
  contactJacobian(robot, d.robot, model.contacts, d.contacts, cs.Jc, cs.Jc_dot_qdot.head(cs.m),
                  cs.velocity.head(cs.m), cs.angular.head(cs.m));
}

void enterSafeStop(ControllerData& d, std::uint32_t reason) {
  d.safe_stop = true;
  d.safe_stop_reason |= reason;
}

// The life cycles of the managed contacts (contact_lifecycle.hpp), before the rows are stacked.
void stepLifecycles(const ControllerModel& model, ControllerData& d, const Eigen::Ref<const VectorXd>& q,
                    const Eigen::Ref<const VectorXd>& f_measured, const Eigen::Ref<const VectorXd>& f_desired) {
  const RobotModel& robot = *model.robot;
  const double fmax = model.options.max_force_command;
  Vector3d p, vel, acc;
  int r = 0;
  for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
    const Contact& c = model.contacts[ci];
    if (!c.active) continue;
    const int row = r;
    r += c.rows();
    if (!c.lifecycle.enabled) continue;
    ContactState& st = d.contacts[ci];
    pointState(robot, d.robot, c.link, st.point, p, vel, acc);
    const double v_n = st.normal.dot(vel);
    double f_cmd = f_desired(row);
    if (std::abs(f_cmd) > fmax) {  // NaN passes: lifecycleStep holds its last f_d
      d.status |= kInputOutOfRange;
      f_cmd = f_cmd > 0 ? fmax : -fmax;
    }
    const std::uint32_t ev = lifecycleStep(c.lifecycle, st.life, f_measured(row), v_n, f_cmd);
    if (ev & (kLifeJoined | kLifeLost)) st.needs_reset = true;  // restart the observers on joining
    if (ev & kLifeLost)
      for (auto& fc : st.force)
        if (fc) fc->reset(f_measured(row));
    if (ev & kLifeHoldFailed) enterSafeStop(d, kSafeStopHoldFailed);
    if (ev & kLifeApproachFailed) enterSafeStop(d, kSafeStopApproachFailed);
    if (st.life.phase == ContactPhase::Lost) d.status |= kContactLost;
    // a released row left (not a loss): the posture's reference returns from the pose now (return_time);
    // a return under way keeps its target (the reference the caller set)
    if ((ev & kLifeLeft) && !(ev & kLifeLost) && c.lifecycle.return_time > 0) {
      ControllerData::PostureReturn& pr = d.posture_return;
      if (pr.cycles < 0) pr.q_to = d.q_posture;
      pr.q_from = q;
      pr.period = c.lifecycle.period;
      pr.T = c.lifecycle.return_time;
      pr.cycles = 0;
    }
  }
}

// The posture's return (ContactLifecycle::return_time), after the life cycles and before the law: this
// cycle's reference on the smooth step 3 s^2 - 2 s^3 (zero velocity at both ends: no step in the PD).
void stepPostureReturn(ControllerData& d) {
  ControllerData::PostureReturn& pr = d.posture_return;
  if (pr.cycles < 0) return;
  const double a = std::min(static_cast<double>(pr.cycles) * pr.period / pr.T, 1.0);
  const double w = a * a * (3.0 - 2.0 * a);
  d.q_posture = pr.q_from + w * (pr.q_to - pr.q_from);
  pr.cycles = a >= 1.0 ? -1 : pr.cycles + 1;
}

// Posture, lowest priority: Gamma_0 = N_{c,m}^T (A w0 + h) with w0 = q_ddot_p (in d.w0;
// with_w0 false: the h part N_{c,m}^T h alone). The h term holds what no contact and no task
// controls against gravity and the velocity terms (without it those DOFs fall, since F_c and
// F_m compensate b + g only in their own spaces).
// With y = L^-T (A w0 + h) = L w0 + h_w^T (A = L^T L), a = J_c A^-1 (A w0 + h) = W_c y and
// b = J_m A^-1 (A w0 + h) = V_m y (with supports W_c, V_m are the projected rows, so that
// A^-1 -> P: a = J_c P (A w0 + h)):
//   s = Lambda_mc (b - Z Lambda_c a),
//   Gamma_0 = A w0 + h - J_m^T s - J_c^T Lambda_c (a - Z^T s).
void postureTerm(const RobotModel& robot, ControllerData& d, bool with_w0, VectorXd& out) {
  const RobotData& rd = d.robot;
  const ContactSpace& cs = d.contact;
  MotionSpace& ms = d.motion;
  const int m = cs.m, k = ms.k;
  auto Lc = cs.Lambda.topLeftCorner(m, m);
  auto Z = ms.Z.topLeftCorner(k, m);
  out = rd.h;
  if (with_w0) {  // A w0, column by column (A symmetric, column-major)
    const int n = static_cast<int>(out.size());
    double* o = out.data();
    for (int j = 0; j < n; ++j) {
      const double wj = d.w0(j);
      const double* a = rd.A.col(j).data();
      for (int i = 0; i < n; ++i) o[i] += wj * a[i];
    }
  }
  if (m == 0 && k == 0) return;
  VectorXd& y = d.y;
  if (with_w0) {
    multiplyTree(rd.L, robot.dofParent(), d.w0, y);  // y = L w0
    y += rd.h_w.transpose();
  } else {
    y = rd.h_w.transpose();
  }
  auto a = d.pa.head(m);
  auto b = d.pb.head(m);
  // a row of W (V) times y over its nonzero columns [lo, hi) (projectRows)
  auto rowDot = [&](const RowMatrixXd& W, const std::vector<int>& lo, const std::vector<int>& hi, int i) {
    const int n = hi[i] - lo[i];
    return n > 0 ? W.row(i).segment(lo[i], n).dot(y.segment(lo[i], n).transpose()) : 0.0;
  };
  for (int i = 0; i < m; ++i) a(i) = rowDot(cs.W, cs.lo, cs.hi, i);
  if (k > 0) {
    auto s = d.s.head(k);
    auto Jw0 = ms.tmp.head(k);  // free again after eq. 23
    for (int i = 0; i < k; ++i) Jw0(i) = rowDot(ms.V, ms.lo, ms.hi, i);
    if (m > 0) {
      b.noalias() = Lc.lazyProduct(a);
      Jw0.noalias() -= Z.lazyProduct(b);
    }
    s.noalias() = ms.Lambda.topLeftCorner(k, k).lazyProduct(Jw0);
    addTransposed(ms.Jm, k, s.data(), -1.0, out);
    if (m > 0) a.noalias() -= Z.transpose().lazyProduct(s);
  }
  if (m > 0) {
    b.noalias() = Lc.lazyProduct(a);
    addTransposed(cs.Jc, m, b.data(), -1.0, out);
  }
}

// The torque limits with priority (torque_limits.hpp): the parts of tau, then limitTorque.
void applyTorqueLimits(const ControllerModel& model, ControllerData& d) {
  const RobotModel& robot = *model.robot;
  ContactSpace& cs = d.contact;
  MotionSpace& ms = d.motion;
  const int m = cs.m, k = ms.k;
  auto Lc = cs.Lambda.topLeftCorner(m, m);
  // Gamma_c = J_c^T Lambda_c f_c^* (the contact commands); Gamma_m = N_c^T J_m^T Lambda_mc
  // f_m^* = J_m^T t - J_c^T Lambda_c Z^T t with t = Lambda_mc f_m^* (the task commands);
  // Gamma_p = N_{c,m}^T A q_ddot_p (the posture's PD). Their compensations (mu + p, f_c_hat,
  // N_{c,m}^T h) stay in tau_0: gravity is held whatever is scaled.
  d.Gamma_c.setZero();
  d.Gamma_m.setZero();
  if (m > 0) {
    auto t = cs.tmp.head(m);
    t.noalias() = Lc.lazyProduct(cs.f_star.head(m));
    addTransposed(cs.Jc, m, t.data(), 1.0, d.Gamma_c);
  }
  if (k > 0) {
    auto tk = d.s.head(k);  // k-vector scratch
    tk.noalias() = ms.Lambda.topLeftCorner(k, k).lazyProduct(ms.f_star.head(k));
    addTransposed(ms.Jm, k, tk.data(), 1.0, d.Gamma_m);
    if (m > 0) {
      auto tm = cs.tmp.head(m);
      tm.noalias() = ms.Z.topLeftCorner(k, m).transpose().lazyProduct(tk);
      auto t2 = d.pb.head(m);
      t2.noalias() = Lc.lazyProduct(tm);
      addTransposed(cs.Jc, m, t2.data(), -1.0, d.Gamma_m);
    }
  }
  postureTerm(robot, d, false, d.Gamma_p);  // N_{c,m}^T h
  d.Gamma_p = d.tau_posture - d.Gamma_p;    // the PD part
  const bool split = actuatedPart(robot, d.support, d.actuation, d.Gamma_c, d.tau_c) &&
                     actuatedPart(robot, d.support, d.actuation, d.Gamma_m, d.tau_m) &&
                     actuatedPart(robot, d.support, d.actuation, d.Gamma_p, d.tau_p);
  if (!split) {  // the base is not held: no split, everything is compensation (clipped)
    d.tau_c.setZero();
    d.tau_m.setZero();
    d.tau_p.setZero();
  }
  d.tau_0 = d.tau - d.tau_c - d.tau_m - d.tau_p;
  d.status |= limitTorque(model.torque_limit, d.tau_0, d.tau_c, d.tau_m, d.tau_p, d.tau_base, d.tau, d.scaling);
  // keep the reported quantities consistent with what is applied
  const TorqueScaling& sc = d.scaling;
  d.Gamma.noalias() -= (1.0 - sc.contact) * d.Gamma_c;
  d.Gamma.noalias() -= (1.0 - sc.task) * d.Gamma_m;
  d.Gamma.noalias() -= (1.0 - sc.posture) * d.Gamma_p;
  d.tau_posture.noalias() -= (1.0 - sc.posture) * d.Gamma_p;
  if (m > 0 && sc.contact < 1.0) {
    auto t = cs.tmp.head(m);
    t.noalias() = Lc.lazyProduct(cs.f_star.head(m));
    cs.F.head(m).noalias() -= (1.0 - sc.contact) * t;
    cs.f_star.head(m) *= sc.contact;
  }
  if (k > 0 && sc.task < 1.0) {
    auto tk = d.s.head(k);
    tk.noalias() = ms.Lambda.topLeftCorner(k, k).lazyProduct(ms.f_star.head(k));
    ms.F.head(k).noalias() -= (1.0 - sc.task) * tk;
    ms.f_star.head(k) *= sc.task;
  }
}

void finishCycle(const ControllerModel& model, ControllerData& d, bool safe) {
  const RobotModel& robot = *model.robot;
  const ControllerOptions& o = model.options;
  RobotData& rd = d.robot;
  SupportSpace& ss = d.support;
  ContactSpace& cs = d.contact;
  MotionSpace& ms = d.motion;
  if (safe) cs.m = 0;
  const int m = cs.m;

  const RankOptions contact_rank{o.contact_rank_strategy, o.contact_tolerance, o.max_effective_mass,
                                 o.max_effective_inertia};
  const RankOptions task_rank{o.task_rank_strategy, o.task_tolerance, o.max_effective_mass,
                              o.max_effective_inertia};
  // supports first: Lambda_s, f_s0 and the bias e of every other row (supports.hpp)
  computeSupportSpace(robot, rd, ss, contact_rank);
  if (ss.report.regularized) d.status |= kSupportRankDeficient;
  computeContactSpace(robot, rd, cs, contact_rank, &ss);
  if (cs.report.regularized) d.status |= kContactRankDeficient;

  const int k_tasks = safe ? 0 : activeTaskRows(model.tasks);
  int k = k_tasks;
  if (!safe) {
    for (const auto& t : model.tasks)
      if (t.active && t.type == TaskType::CenterOfMass) {
        computeCenterOfMass(robot, rd);
        break;
      }
    // a reference never set holds the task's value at its first cycle
    for (size_t ti = 0; ti < model.tasks.size(); ++ti)
      if (model.tasks[ti].active && !d.references[ti].set)
        holdCurrentValue(robot, rd, model.tasks[ti], d.references[ti]);
    motionTaskRows(robot, rd, model.tasks, d.references, ms.Jm, ms.Jm_dot_qdot.head(k_tasks),
                   ms.f_star.head(k_tasks), ms.error.head(k_tasks), ms.angular.head(k_tasks));
    // guarded rows of the managed contacts (approach, lost hold), after the tasks
    Vector3d p, vel, acc;
    for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
      const Contact& c = model.contacts[ci];
      const ContactState& st = d.contacts[ci];
      if (!c.active || !c.lifecycle.enabled || !guardedRow(st.life.phase)) continue;
      pointState(robot, rd, c.link, st.point, p, vel, acc);
      pointRow(robot, rd, c.link, p, st.normal, ms.Jm.row(k));
      ms.Jm_dot_qdot(k) = st.normal.dot(acc);
      ms.f_star(k) = guardedAcceleration(c.lifecycle, st.life, st.normal.dot(vel));
      ms.error(k) = 0.0;
      ms.angular(k) = 0.0;
      ++k;
    }
  }
  ms.k = k;
  computeMotionSpace(robot, rd, cs, ms, task_rank, &ss);
  if (ms.report.regularized) d.status |= kTaskRankDeficient;

  contactControlForce(cs, o.contact_rank_strategy);  // eq. 11
  motionControlForce(cs, ms);                         // eq. 23

  // Gamma = J_c^T (F_c - Lambda_c Z^T F_m) + J_m^T F_m   (eq. 25 without forming N_c^T)
  auto Jc = cs.Jc.topRows(m);
  auto Lc = cs.Lambda.topLeftCorner(m, m);
  auto Z = ms.Z.topLeftCorner(k, m);
  auto gc = cs.tmp.head(m);
  auto tm = ms.dF.head(m);  // m-vector scratch
  gc = cs.F.head(m);
  if (k > 0 && m > 0) {
    tm.noalias() = Z.transpose().lazyProduct(ms.F.head(k));
    gc.noalias() -= Lc.lazyProduct(tm);
  }

  // Posture, lowest priority: Gamma_0 = N_{c,m}^T (A w0 + h) with w0 = q_ddot_p. The h
  // term holds what no contact and no task controls against gravity and the velocity terms
  // (without it those DOFs fall, since F_c and F_m compensate b + g only in their own spaces).
  // With y = L^-T (A w0 + h) = L w0 + h_w^T (A = L^T L), a = J_c A^-1 (A w0 + h) = W_c y and
  // b = J_m A^-1 (A w0 + h) = V_m y (with supports W_c, V_m are the projected rows, so that
  // A^-1 -> P: a = J_c P (A w0 + h)):
  //   s = Lambda_mc (b - Z Lambda_c a),
  //   Gamma_0 = A w0 + h - J_m^T s - J_c^T Lambda_c (a - Z^T s).
  // The safe stop is this term alone with kp = 0: q_ddot = -kd q_dot, gravity held.
  const double kp = safe ? 0.0 : model.posture_kp, kd = safe ? o.safe_stop_damping : model.posture_kd;
  if (kp != 0.0) {  // (the difference is not needed for kp = 0: the safe stop, a damping-only posture)
    configurationDifference(robot, rd.q, d.q_posture, d.w0);
    d.w0 *= kp;
    d.w0.noalias() -= kd * rd.v;
  } else {
    d.w0.noalias() = -kd * rd.v;
  }
  postureTerm(robot, d, true, d.tau_posture);
  d.Gamma = d.tau_posture;
  addTransposed(cs.Jc, m, gc.data(), 1.0, d.Gamma);
  addTransposed(ms.Jm, k, ms.F.data(), 1.0, d.Gamma);

  // the actuated torques, the internal forces and the predicted support forces
  d.status |= computeActuation(robot, rd, model.supports, ss, cs, d.Gamma, model.internal_forces,
                               d.internal_force_target, d.actuation, d.tau);

  if (!d.tau.allFinite()) {  // defensive: never hand NaN to the motors
    d.status |= kNonFiniteTorque;
    const auto& act = robot.actuatedDofs();
    bool h_ok = rd.h.allFinite();
    for (size_t a = 0; a < act.size(); ++a) d.tau(a) = h_ok ? rd.h(act[a]) : 0.0;
  }
  // Joint friction compensation (joint_friction.hpp): its at-rest direction is the
  // acceleration the commanded Gamma gives the frictionless model with the estimated contact
  // forces present, A q_ddot_cmd = Gamma - h - J_c^T f_c_hat, and with supports the forces they
  // take, - J_s^T f_s(Gamma) (actuation.hpp: S^T tau = Gamma + J_s^T lambda and f_s = f_s(Gamma) +
  // lambda, so the internal forces lambda move nothing): the support-consistent acceleration.
  // That holds while the supports restrain the base; a floating base without supports gets
  // S^T tau alone (Gamma's base rows are not applied), and with supports that do not restrain it
  // (point feet) the compensation is off: f_s(S^T tau) is not formed. A compensation term: tau_0
  // of the limits (torque_limits.hpp), so it is never scaled; off in the safe stop.
  d.tau_friction.setZero();
  const bool base_free = !d.actuation.restrained;  // a floating base that nothing holds
  if (model.joint_friction_on && !safe && d.tau.allFinite() && !(base_free && ss.m > 0)) {
    const auto& act = robot.actuatedDofs();
    if (base_free) {  // S^T tau (the law's, before this term)
      d.friction_acc.setZero();
      for (size_t a = 0; a < act.size(); ++a) d.friction_acc(act[a]) = d.tau(a);
      d.friction_acc -= rd.h;
    } else {
      d.friction_acc = d.Gamma - rd.h;
    }
    if (m > 0) d.friction_acc.noalias() -= Jc.transpose() * cs.f_hat.head(m);
    if (ss.m > 0) d.friction_acc.noalias() -= ss.Js.topRows(ss.m).transpose() * d.actuation.f_gamma.head(ss.m);
    // A's tree factor, this cycle's (computeDynamics; the cycle stops safely without it)
    solveTree(rd.L, robot.dofParent(), d.friction_acc);
    for (size_t a = 0; a < act.size(); ++a) d.friction_v(a) = rd.v(act[a]), d.friction_a(a) = d.friction_acc(act[a]);
    jointFrictionTorque(model.joint_friction, d.friction_v, d.friction_a, d.tau_friction);
    const JointFrictionModel& jf = model.joint_friction;
    if (!std::isnan(jf.edge_fraction)) {  // command-aware: s raised after a force command's step
      // as the AOB's command-aware q_p: raised in full by a step of edge_min in any row, in
      // proportion by a smaller one (continuous in the command), else decaying
      double step = 0.0;
      if (d.friction_fd_rows == m)
        for (int i = 0; i < m; ++i) step = std::max(step, std::abs(d.f_desired(i) - d.friction_fd_prev(i)));
      d.friction_fd_prev.head(m) = d.f_desired.head(m);
      d.friction_fd_rows = m;
      d.friction_edge_w = std::max(d.friction_edge_w * std::exp(-jf.h / jf.edge_time), std::min(1.0, step / jf.edge_min));
      d.tau_friction *= (jf.fraction + (jf.edge_fraction - jf.fraction) * d.friction_edge_w) / jf.fraction;
    }
    d.tau += d.tau_friction;
  }
  // Tangential friction compensation (tangential_friction.hpp): tau_t = sum J_p^T f_t over the
  // contacts in the contact space, f_t the force the robot applies (as f_c), so that the
  // friction's J_p^T f_t leaves the joint dynamics (contact and null space alike). A
  // compensation term (tau_0 of the limits), off in the safe stop.
  d.tau_tangential.setZero();
  if (model.tangential_friction_on && !safe && d.tau.allFinite()) {
    const auto& act = robot.actuatedDofs();
    Vector3d p, vel, acc;
    int row = 0;
    for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
      const Contact& c = model.contacts[ci];
      const ContactState& st = d.contacts[ci];
      TangentialFrictionState& ts = d.tangential[ci];
      ts.applied.setZero();
      if (!inContactSpace(c, st)) continue;
      const double f_n = cs.f_hat(row);  // the normal row comes first
      row += c.rows();
      pointState(robot, rd, c.link, st.point, p, vel, acc);
      if (!tangentialFrictionForce(model.tangential_friction, ts, st.normal, vel, f_n, ts.applied))
        d.status |= kInputOutOfRange;
      if (ts.applied.isZero(0.0)) continue;
      pointRow(robot, rd, c.link, p, ts.applied, d.tangential_row);  // f_t^T J_p
      for (size_t a = 0; a < act.size(); ++a) d.tau_tangential(a) += d.tangential_row(act[a]);
    }
    d.tau += d.tau_tangential;
  } else {
    for (auto& ts : d.tangential) ts.applied.setZero();
  }
  for (auto& ts : d.tangential) ts.fresh = false;  // a measured f_t serves one cycle
  d.scaling = TorqueScaling{};
  if (!withinLimits(d.tau, model.torque_limit)) applyTorqueLimits(model, d);
  if (safe) d.status |= kSafeStop;
}

// Anti-windup: tell the force controllers of the contact-space rows the command applied.
void reportAppliedCommands(const ControllerModel& model, ControllerData& d) {
  const double s = d.scaling.contact;
  if (!(s < 1.0)) return;
  int r = 0;
  for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
    const Contact& c = model.contacts[ci];
    ContactState& st = d.contacts[ci];
    if (!inContactSpace(c, st)) continue;
    for (int j = 0; j < c.rows(); ++j, ++r)
      if (st.force[j]) st.force[j]->setAppliedCommand(d.contact.f_star(r));  // already s u
  }
}

// Force inputs of the wrong size (e.g. a contact switched on without resizing the caller's
// vectors): this cycle runs the safe-stop law (gravity held, damping only; not latched), which
// needs only the state, rather than zero torque.
std::uint32_t safeStopCycle(const ControllerModel& model, ControllerData& d, const Eigen::Ref<const VectorXd>& q,
                            const Eigen::Ref<const VectorXd>& qdot) {
  d.status |= kBadSize;
  if (!beginCycle(model, d, q, qdot)) return d.status;
  stackRows(model, d);
  finishCycle(model, d, true);
  return d.status;
}

}  // namespace

std::uint32_t computeTorques(const ControllerModel& model, ControllerData& d,
                             const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                             const Eigen::Ref<const VectorXd>& f_star, const Eigen::Ref<const VectorXd>& f_hat) {
  d.status = d.pending_status;  // flags raised between cycles (updateContactGeometry)
  d.pending_status = kOk;
  const int m_in = activeRows(model.contacts);
  if (f_star.size() != m_in || f_hat.size() != m_in) return safeStopCycle(model, d, q, qdot);
  if (!beginCycle(model, d, q, qdot)) return d.status;
  stackRows(model, d);
  ContactSpace& cs = d.contact;
  int r = 0, rc = 0;
  for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
    const Contact& c = model.contacts[ci];
    if (!c.active) continue;
    const bool in = inContactSpace(c, d.contacts[ci]);
    for (int j = 0; j < c.rows(); ++j, ++r) {
      if (!in) continue;
      const bool ok = std::isfinite(f_star(r)) && std::isfinite(f_hat(r));
      if (!ok) d.status |= kNonFiniteCommand;
      cs.f_star(rc) = ok ? f_star(r) : 0.0;
      cs.f_hat(rc) = ok ? f_hat(r) : 0.0;
      ++rc;
    }
  }
  finishCycle(model, d, d.safe_stop);
  return d.status;
}

std::uint32_t update(const ControllerModel& model, ControllerData& d,
                     const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                     const Eigen::Ref<const VectorXd>& f_measured, const Eigen::Ref<const VectorXd>& f_desired) {
  d.status = d.pending_status;  // flags raised between cycles (updateContactGeometry)
  d.pending_status = kOk;
  const int m_in = activeRows(model.contacts);
  if (f_measured.size() != m_in || f_desired.size() != m_in) return safeStopCycle(model, d, q, qdot);
  if (!beginCycle(model, d, q, qdot)) return d.status;
  if (!d.safe_stop) stepLifecycles(model, d, q, f_measured, f_desired);
  stepPostureReturn(d);  // (in the safe stop too: its posture has no PD part, the reference moves on)
  if (d.safe_stop) {  // latched (also entered just now by a failed hold)
    stackRows(model, d);
    finishCycle(model, d, true);
    return d.status;
  }
  stackRows(model, d);
  ContactSpace& cs = d.contact;
  const double fmax = model.options.max_force_command;
  int r = 0, rc = 0;
  for (size_t ci = 0; ci < model.contacts.size(); ++ci) {
    const Contact& c = model.contacts[ci];
    if (!c.active) continue;
    ContactState& st = d.contacts[ci];
    if (!inContactSpace(c, st)) {
      r += c.rows();
      continue;
    }
    const bool managed = c.lifecycle.enabled;
    const bool reset = st.needs_reset;
    const double authority = managed ? commandAuthority(c.lifecycle, st.life) : 1.0;  // a re-contact ramps in
    bool faulted = false;
    for (int j = 0; j < c.rows(); ++j, ++r, ++rc) {
      const double y = f_measured(r);
      double fd = managed ? st.life.f_d : f_desired(r);
      if (std::abs(fd) > fmax) {  // absurd command: clamped (NaN is handled below)
        d.status |= kInputOutOfRange;
        fd = fd > 0 ? fmax : -fmax;
      }
      d.f_measured(rc) = y;
      d.f_desired(rc) = fd;
      ForceController* fc = st.force[j].get();
      if (!fc) {
        d.status |= kMissingForceController;
        cs.f_star(rc) = 0.0;
        cs.f_hat(rc) = std::isfinite(y) ? y : 0.0;
        continue;
      }
      if (reset) fc->reset(y);
      if (!std::isfinite(fd)) {  // hold the current estimate rather than chase NaN
        d.status |= kNonFiniteCommand;
        fd = fc->forceEstimate();
      }
      double u = 0.0;
      if (fc->update(y, fd, cs.velocity(rc), u) != ForceStatus::Ok) d.status |= kMeasurementRejected;
      if (fc->sensorFaults() != kSensorPlausible) faulted = true;
      const double fh = fc->forceEstimate();
      if (!std::isfinite(u) || !std::isfinite(fh)) {
        d.status |= kNonFiniteCommand;
        u = 0.0;
      }
      if (authority < 1.0) {  // the observer is told the command applied (anti-windup)
        u *= authority;
        fc->setAppliedCommand(u);
      }
      // the normal velocity bound of a managed contact: damp the excess along the normal
      if (managed && j == 0) {
        const double vmax = c.lifecycle.max_normal_speed, v = cs.velocity(rc);
        if (std::abs(v) > vmax) {
          d.status |= kNormalVelocityLimit;
          u -= c.lifecycle.normal_damping * (v - (v > 0 ? vmax : -vmax));
        }
      }
      cs.f_star(rc) = u;
      cs.f_hat(rc) = std::isfinite(fh) ? fh : 0.0;
    }
    st.needs_reset = false;
    if (faulted) {
      d.status |= kSensorFault;
      ++st.sensor_fault_cycles;
      if (model.options.sensor_fault_cycles > 0 && st.sensor_fault_cycles >= model.options.sensor_fault_cycles)
        enterSafeStop(d, kSafeStopSensorFault);
    } else {
      st.sensor_fault_cycles = 0;
    }
  }
  if (d.safe_stop) {  // a sensor fault lasted too long: this cycle already stops
    finishCycle(model, d, true);
    return d.status;
  }
  finishCycle(model, d, false);
  reportAppliedCommands(model, d);
  return d.status;
}

}  // namespace multicontact

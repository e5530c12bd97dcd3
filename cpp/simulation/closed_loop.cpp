#include "closed_loop.hpp"

#include <cmath>
#include <stdexcept>

#include "multicontact/force_control/aob.hpp"
#include "mujoco_errors.hpp"

namespace multicontact::simulation {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ClosedLoop: " + what);
}

inline bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

ClosedLoop::ClosedLoop(Controller& controller, Plant& plant, Sensing& sensing,
                       const std::vector<std::string>& contacts, long n_steps)
    : ctrl_(controller), plant_(plant), sensing_(sensing), n_(n_steps), nq_(controller.robot().nq()),
      nv_(controller.robot().nv()), na_(plant.nq()), m_(static_cast<int>(contacts.size())),
      K_(controller.taskRows()), floating_(controller.robot().floatingBase()) {
  require(n_steps >= 0, "n_steps must be >= 0");
  require(sensing.data() == plant.data(), "the plant and the sensing must share one MuJoCo data");
  require(sensing.contacts() == m_, "the sensing has " + std::to_string(sensing.contacts()) +
                                        " contacts, " + std::to_string(m_) + " names given");
  require(n_steps == 0 || sensing.covers(n_steps - 1), "the sensing's noise covers fewer than n_steps cycles");
  const mjModel* mm = plant.model();
  if (floating_) {
    // the controller's free flyer = MuJoCo's free joint 0 (qpos 0..6, qvel 0..5), then the joints
    require(mm->njnt > 0 && mm->jnt_type[0] == mjJNT_FREE && mm->jnt_qposadr[0] == 0 && mm->jnt_dofadr[0] == 0,
            "a floating-base controller needs the robot on MuJoCo's free joint 0");
    require(plant.dof0() == 6 && na_ == nv_ - 6 && controller.robot().na() == na_ && nq_ == nv_ + 1 &&
                nq_ <= mm->nq && nv_ <= mm->nv,
            "the controller's floating robot (nq " + std::to_string(nq_) + ", nv " + std::to_string(nv_) +
                ", na " + std::to_string(controller.robot().na()) + ") and the plant (" + std::to_string(na_) +
                " torques from DOF " + std::to_string(plant.dof0()) + ") differ in their joints");
  } else {
    require(nq_ == na_ && nv_ == na_ && plant.dof0() == 0,
            "the controller's robot and the plant differ in their joints");
  }
  require(controller.contactRows() == m_, "every contact must be an active point contact (one row each)");
  for (int i = 0; i < m_; ++i) {
    const int c = controller.contactIndex(contacts[i]);  // throws on an unknown name
    require(c == i, "contact '" + contacts[i] + "' is not the controller's contact " + std::to_string(i));
    const Contact& k = controller.contacts()[c];
    require(k.active && k.type == ContactType::Point, "contact '" + contacts[i] + "' is not an active point contact");
    contact_index_.push_back(c);
    aob_.push_back(dynamic_cast<const Aob*>(controller.forceController(c, 0).get()));
  }
  com_body_ = (mm->njnt > 0) ? mm->jnt_bodyid[0] : (mm->nbody > 1 ? 1 : 0);
  while (com_body_ > 0 && mm->body_parentid[com_body_] != 0) com_body_ = mm->body_parentid[com_body_];
  const mjData* d = plant.data();
  bad0_[0] = d->warning[mjWARN_BADQPOS].number;
  bad0_[1] = d->warning[mjWARN_BADQVEL].number;
  bad0_[2] = d->warning[mjWARN_BADQACC].number;
}

const std::vector<std::string>& ClosedLoop::logNames() {
  static const std::vector<std::string> names = {
      "q", "qd", "tau", "f_desired", "f_measured", "f_true", "f_hat", "R", "active_state", "contact_point",
      "normal", "contact_point_link", "surface_pos", "slip_speed", "sensing_variance", "ncontacts", "status",
      "task_actual", "task_error", "support_normal_force", "support_friction", "support_cop", "support_pos",
      "support_z", "support_wrench_true", "com", "q_input", "qd_input", "tau_applied", "t_servo", "fault_active",
      "f_measured_clean", "f_tangential", "f_tangential_true", "contact_phase", "f_desired_applied",
      "torque_scaling", "design_stiffness"};
  return names;
}

int ClosedLoop::logColumns(const std::string& name) const {
  if (name == "q" || name == "q_input") return nq_;
  if (name == "qd" || name == "qd_input") return nv_;
  if (name == "tau" || name == "tau_applied") return na_;
  if (name == "t_servo") return 1;
  if (name == "fault_active") return static_cast<int>(windows_.size());
  if (name == "contact_point" || name == "normal" || name == "contact_point_link" || name == "surface_pos" ||
      name == "f_tangential" || name == "f_tangential_true")
    return 3 * m_;
  if (name == "status") return 1;
  if (name == "task_actual" || name == "task_error") return K_;
  const int ns = static_cast<int>(supports_.size());
  if (name == "support_normal_force" || name == "support_friction") return ns;
  if (name == "support_cop") return 2 * ns;
  if (name == "support_pos" || name == "support_z") return 3 * ns;
  if (name == "support_wrench_true") return 6 * ns;
  if (name == "com" || name == "torque_scaling") return 3;
  for (const char* n : {"f_desired", "f_measured", "f_true", "f_hat", "R", "active_state", "slip_speed",
                        "sensing_variance", "ncontacts", "f_measured_clean", "contact_phase", "f_desired_applied",
                        "design_stiffness"})
    if (name == n) return m_;
  throw std::invalid_argument("ClosedLoop: no log named '" + name + "'");
}

ClosedLoop::Log* ClosedLoop::logByName(const std::string& n) {
  Log* all[] = {&q_, &qd_, &tau_, &f_desired_, &f_measured_, &f_true_, &f_hat_, &R_, &active_state_,
                &contact_point_, &normal_, &contact_point_link_, &surface_pos_, &slip_speed_,
                &sensing_variance_, &ncontacts_, &status_, &task_actual_, &task_error_, &support_normal_force_,
                &support_friction_, &support_cop_, &support_pos_, &support_z_,
                &support_wrench_true_, &com_, &q_input_, &qd_input_, &tau_applied_, &t_servo_, &fault_active_,
                &f_measured_clean_, &f_tangential_, &f_tangential_true_, &contact_phase_, &f_desired_applied_,
                &torque_scaling_, &design_stiffness_};
  const auto& names = logNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return all[i];
  throw std::invalid_argument("ClosedLoop: no log named '" + n + "'");
}

void ClosedLoop::setLog(const std::string& name, double* data, long rows, long cols) {
  const int want = logColumns(name);
  require(data != nullptr || rows * cols == 0, "log '" + name + "' has no data");
  require(rows >= n_ && cols == want, "log '" + name + "' must be (" + std::to_string(n_) + ", " +
                                          std::to_string(want) + ") doubles, got (" + std::to_string(rows) +
                                          ", " + std::to_string(cols) + ")");
  Log* l = logByName(name);
  l->data = data;
  l->cols = cols;
}

void ClosedLoop::addJointTask(const std::string& name, int log_row, int qpos_index, const double* X,
                              const double* XD, const double* XA, const bool* changed) {
  Task t;
  t.kind = TaskKind::Joint;
  t.index = ctrl_.taskIndex(name);
  t.rows = ctrl_.tasks()[t.index].rows();
  require(ctrl_.tasks()[t.index].type == TaskType::Joint, "task '" + name + "' is not a joint task");
  require(t.rows == 1, "joint task '" + name + "': one joint per task in the closed loop");
  require(qpos_index >= 0 && qpos_index < nq_, "joint task '" + name + "': qpos index out of range");
  require(log_row >= 0 && log_row + t.rows <= K_, "task '" + name + "': log columns out of range");
  require(X && XD && XA && changed, "task '" + name + "': missing references");
  t.log_row = log_row, t.qpos = qpos_index;
  t.X = X, t.XD = XD, t.XA = XA, t.changed = changed;
  t.x.setZero(t.rows), t.xd.setZero(t.rows), t.xdd.setZero(t.rows);
  tasks_.push_back(std::move(t));
}

void ClosedLoop::addPointTask(const std::string& name, int log_row, int body, const Vec3& point,
                              const std::vector<Vec3>& axes, const double* X, const double* XD, const double* XA,
                              const bool* changed) {
  Task t;
  t.kind = TaskKind::Point;
  t.index = ctrl_.taskIndex(name);
  t.rows = ctrl_.tasks()[t.index].rows();
  require(ctrl_.tasks()[t.index].type == TaskType::Point, "task '" + name + "' is not a point task");
  require(static_cast<int>(axes.size()) == t.rows, "point task '" + name + "': one axis per row");
  require(body >= 0 && body < plant_.model()->nbody, "point task '" + name + "': body id out of range");
  require(log_row >= 0 && log_row + t.rows <= K_, "task '" + name + "': log columns out of range");
  require(X && XD && XA && changed, "task '" + name + "': missing references");
  t.log_row = log_row, t.body = body, t.point = point, t.axes = axes;
  t.X = X, t.XD = XD, t.XA = XA, t.changed = changed;
  t.x.setZero(t.rows), t.xd.setZero(t.rows), t.xdd.setZero(t.rows);
  tasks_.push_back(std::move(t));
}

void ClosedLoop::addOrientationTask(int log_row, int body, const Mat9& R_d) {
  Task t;
  t.kind = TaskKind::Orientation;
  t.rows = 3;
  require(body >= 0 && body < plant_.model()->nbody, "orientation task: body id out of range");
  require(log_row >= 0 && log_row + 3 <= K_, "orientation task: log columns out of range");
  t.log_row = log_row, t.body = body, t.R_d = R_d;
  tasks_.push_back(std::move(t));
}

void ClosedLoop::addComTask(const std::string& name, int log_row, int body, const std::vector<Vec3>& axes,
                            const double* X, const double* XD, const double* XA, const bool* changed) {
  Task t;
  t.kind = TaskKind::Com;
  t.index = ctrl_.taskIndex(name);
  t.rows = ctrl_.tasks()[t.index].rows();
  require(ctrl_.tasks()[t.index].type == TaskType::CenterOfMass, "task '" + name + "' is not a CoM task");
  require(static_cast<int>(axes.size()) == t.rows, "CoM task '" + name + "': one axis per row");
  require(body >= 0 && body < plant_.model()->nbody, "CoM task '" + name + "': body id out of range");
  require(log_row >= 0 && log_row + t.rows <= K_, "task '" + name + "': log columns out of range");
  require(X && XD && XA && changed, "task '" + name + "': missing references");
  t.log_row = log_row, t.body = body, t.axes = axes;
  t.X = X, t.XD = XD, t.XA = XA, t.changed = changed;
  t.x.setZero(t.rows), t.xd.setZero(t.rows), t.xdd.setZero(t.rows);
  tasks_.push_back(std::move(t));
}

void ClosedLoop::addSupport(const std::string& name, int body, int geom, const Vec3& point, const Mat9& R_link) {
  SupportLog l;
  l.index = ctrl_.supportIndex(name);  // throws on an unknown name
  require(body >= 0 && body < plant_.model()->nbody, "support '" + name + "': body id out of range");
  require(geom >= 0 && geom < plant_.model()->ngeom && plant_.model()->geom_bodyid[geom] == body,
          "support '" + name + "': geom id out of range or not on its body");
  require(support_pos_.data == nullptr, "support '" + name + "': add the supports before setLog");
  l.body = body, l.geom = geom, l.point = point, l.R = R_link;
  supports_.push_back(l);
}

void ClosedLoop::setFaults(std::vector<EncoderFault> encoders, std::vector<int> jitter,
                           const std::vector<std::pair<long, long>>& windows) {
  require(fault_active_.data == nullptr, "set the faults before setLog");
  for (const auto& e : encoders) {
    require(e.kind == EncoderFault::Noise || e.kind == EncoderFault::Quantization, "unknown encoder fault kind");
    require(0 <= e.k0 && e.k0 <= e.k1, "an encoder fault's cycles must be 0 <= k0 <= k1");
    require(e.q_index.size() == e.v_index.size(), "an encoder fault needs as many q as q_dot entries");
    for (size_t j = 0; j < e.q_index.size(); ++j)
      require(e.q_index[j] >= 0 && e.q_index[j] < nq_ && e.v_index[j] >= 0 && e.v_index[j] < nv_,
              "an encoder fault's joint index out of range");
    require(e.kind != EncoderFault::Noise || e.draws.size() == static_cast<size_t>(e.k1 - e.k0) * e.q_index.size() * 2,
            "encoder noise needs (k1 - k0) x joints x 2 draws");
    require(e.resolution >= 0.0 && e.velocity_resolution >= 0.0, "encoder resolutions must be >= 0");
  }
  if (!jitter.empty()) {
    require(static_cast<long>(jitter.size()) == n_, "jitter needs n_steps offsets");
    require(jitter[0] == 0, "the first servo instant cannot move (it is the start state)");
    const int S = plant_.substeps();
    for (long k = 0; k + 1 < n_; ++k)
      require(S + jitter[k + 1] - jitter[k] >= 1, "jitter leaves a servo period without a physics step");
    require(n_ == 0 || S - jitter[n_ - 1] >= 1, "jitter leaves the last period without a physics step");
  }
  for (const auto& w : windows) require(0 <= w.first && w.first <= w.second, "a fault window needs 0 <= k0 <= k1");
  encoders_ = std::move(encoders);
  jitter_ = std::move(jitter);
  windows_ = windows;
}

void ClosedLoop::setLifecycleSchedule(const std::string& name, long k_approach, double speed, long k_release) {
  const int c = ctrl_.contactIndex(name);  // throws on an unknown name
  const ContactLifecycle& p = ctrl_.contacts()[c].lifecycle;
  require(p.enabled, "contact '" + name + "' has no life cycle (set_contact_lifecycle)");
  require(k_approach < 0 || (std::isfinite(speed) && speed > 0.0 && speed <= p.max_approach_speed),
          "contact '" + name + "': approach speed must lie in (0, max_approach_speed = " +
              std::to_string(p.max_approach_speed) + "] m/s");
  for (const Schedule& s : schedules_) require(s.index != c, "contact '" + name + "' already has a schedule");
  Schedule s;
  s.name = name, s.index = c, s.k_approach = k_approach, s.k_release = k_release, s.speed = speed;
  schedules_.push_back(std::move(s));
}

ClosedLoop::Outcome ClosedLoop::run(long k0, long k1) {
  // (no message is built unless it fails: run() allocates nothing)
  if (!(0 <= k0 && k0 <= k1 && k1 <= n_)) require(false, "run(k0, k1) needs 0 <= k0 <= k1 <= n_steps");
  for (const auto& name : logNames())
    if (!(logByName(name)->data != nullptr || n_ == 0 || logColumns(name) == 0))
      require(false, "log '" + name + "' not set");
  MujocoErrorsAsExceptions errors;
  Outcome out;
  for (long k = k0; k < k1; ++k)
    if (!cycle(k, out)) return out;
  out.k = k1;
  return out;
}

bool ClosedLoop::cycle(long k, Outcome& out) {
  const mjData* d = plant_.data();
  double* q = q_.row(k);
  double* qd = qd_.row(k);
  if (floating_)
    freeJointToPinocchio(d->qpos, d->qvel, nv_ - 6, q, qd);
  else
    for (int j = 0; j < nq_; ++j) q[j] = d->qpos[j], qd[j] = d->qvel[j];
  Sensing& s = sensing_;
  s.read(k);
  const double *pl = s.pointLink(), *n = s.normal(), *pw = s.pointWorld();
  for (int i = 0; i < m_; ++i) {
    const Vec3 p{pl[3 * i], pl[3 * i + 1], pl[3 * i + 2]}, nn{n[3 * i], n[3 * i + 1], n[3 * i + 2]};
    if (!finite3(p) || !finite3(nn)) {  // a non-finite pose: the state is no longer finite
      out = {k, Reason::NonFinite};
      return false;
    }
    ctrl_.updateContactGeometry(contact_index_[i], Vector3d(p[0], p[1], p[2]), Vector3d(nn[0], nn[1], nn[2]));
  }
  double *fm = f_measured_.row(k), *ft = f_true_.row(k), *cn = normal_.row(k), *cp = contact_point_.row(k),
         *cpl = contact_point_link_.row(k), *sl = slip_speed_.row(k), *sv = sensing_variance_.row(k),
         *nc = ncontacts_.row(k), *sp = surface_pos_.row(k);
  double* fc = f_measured_clean_.row(k);
  const double* sfc = s.fClean();
  for (int i = 0; i < m_; ++i) fc[i] = sfc[i];
  {
    double *tg = f_tangential_.row(k), *tt = f_tangential_true_.row(k);
    const double *stg = s.fTangential(), *stt = s.fTangentialTrue();
    for (int j = 0; j < 3 * m_; ++j) tg[j] = stg[j], tt[j] = stt[j];
    // the tangential friction compensation's input: the sensing path's f_tangential, for the
    // contacts whose sensor splits its wrench (the others have none and are not compensated)
    if (ctrl_.tangentialFrictionOn())
      for (int i = 0; i < m_; ++i)
        if (s.extracts(i))
          ctrl_.setTangentialForce(contact_index_[i], Vector3d(stg[3 * i], stg[3 * i + 1], stg[3 * i + 2]));
  }
  const double *sfm = s.fMeasured(), *sft = s.fTrue(), *ssl = s.slipSpeed(), *ssv = s.sensingVariance(),
               *ssp = s.surfacePos();
  const std::int64_t* snc = s.nContacts();
  for (int i = 0; i < m_; ++i) {
    fm[i] = sfm[i], ft[i] = sft[i], sl[i] = ssl[i], sv[i] = ssv[i], nc[i] = static_cast<double>(snc[i]);
    for (int j = 0; j < 3; ++j) {
      cn[3 * i + j] = n[3 * i + j];
      cp[3 * i + j] = pw[3 * i + j];
      cpl[3 * i + j] = pl[3 * i + j];
      sp[3 * i + j] = ssp[3 * i + j];
    }
  }
  double* ta = task_actual_.row(k);
  for (Task& t : tasks_) {
    if (t.kind != TaskKind::Orientation && t.changed[k]) {
      const long o = k * t.rows;
      for (int j = 0; j < t.rows; ++j) t.x[j] = t.X[o + j], t.xd[j] = t.XD[o + j], t.xdd[j] = t.XA[o + j];
      ctrl_.setTaskReference(t.index, t.x, t.xd, t.xdd);
    }
    if (t.kind == TaskKind::Joint) {
      ta[t.log_row] = d->qpos[t.qpos];
    } else if (t.kind == TaskKind::Point) {
      const double* pb = d->xpos + 3 * t.body;
      const double* Rb = d->xmat + 9 * t.body;
      const double* x = t.point.data();
      const double w0 = pb[0] + (Rb[0] * x[0] + Rb[1] * x[1] + Rb[2] * x[2]);
      const double w1 = pb[1] + (Rb[3] * x[0] + Rb[4] * x[1] + Rb[5] * x[2]);
      const double w2 = pb[2] + (Rb[6] * x[0] + Rb[7] * x[1] + Rb[8] * x[2]);
      for (int j = 0; j < t.rows; ++j) {
        const Vec3& ax = t.axes[j];
        ta[t.log_row + j] = ax[0] * w0 + ax[1] * w1 + ax[2] * w2;
      }
    } else if (t.kind == TaskKind::Com) {
      const double* c = d->subtree_com + 3 * t.body;
      for (int j = 0; j < t.rows; ++j) {
        const Vec3& ax = t.axes[j];
        ta[t.log_row + j] = ax[0] * c[0] + ax[1] * c[1] + ax[2] * c[2];
      }
    } else {  // rotation error vector (world) as the actual value, reference 0
      const double* R = d->xmat + 9 * t.body;
      const double* Rd = t.R_d.data();
      double E[9];  // R_d^T R
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) E[3 * a + b] = Rd[a] * R[b] + Rd[3 + a] * R[3 + b] + Rd[6 + a] * R[6 + b];
      const double ang[3] = {(E[7] - E[5]) * 0.5, (E[2] - E[6]) * 0.5, (E[3] - E[1]) * 0.5};
      for (int a = 0; a < 3; ++a)
        ta[t.log_row + a] = Rd[3 * a] * ang[0] + Rd[3 * a + 1] * ang[1] + Rd[3 * a + 2] * ang[2];
    }
  }
  // what the controller sees of the joints: the encoders (faults: noise, quantisation)
  double* qi = q_input_.row(k);
  double* qdi = qd_input_.row(k);
  for (int j = 0; j < nq_; ++j) qi[j] = q[j];
  for (int j = 0; j < nv_; ++j) qdi[j] = qd[j];
  for (const EncoderFault& e : encoders_) {
    if (k < e.k0 || k >= e.k1) continue;
    const size_t nj = e.q_index.size();
    for (size_t j = 0; j < nj; ++j) {
      double &x = qi[e.q_index[j]], &v = qdi[e.v_index[j]];
      if (e.kind == EncoderFault::Noise) {
        const double* z = &e.draws[(static_cast<size_t>(k - e.k0) * nj + j) * 2];
        x += e.std * z[0], v += e.velocity_std * z[1];
      } else {
        if (e.resolution > 0.0) x = e.resolution * std::round(x / e.resolution);
        if (e.velocity_resolution > 0.0) v = e.velocity_resolution * std::round(v / e.velocity_resolution);
      }
    }
  }
  t_servo_.row(k)[0] = d->time;
  if (!windows_.empty()) {
    double* fa = fault_active_.row(k);
    for (size_t j = 0; j < windows_.size(); ++j)
      fa[j] = (k >= windows_[j].first && k < windows_[j].second) ? 1.0 : 0.0;
  }
  // life-cycle schedule: approach / release at their cycles, between updates (the re-approach after a
  // held loss and the posture's return after a release are the controller's own: ContactLifecycle)
  for (const Schedule& sc : schedules_) {
    const ContactPhase ph = ctrl_.contactState(sc.index).life.phase;
    if (k == sc.k_release)
      ctrl_.release(sc.name);
    else if (!(sc.k_release >= 0 && k >= sc.k_release) && k == sc.k_approach &&
             (ph == ContactPhase::Free || ph == ContactPhase::Lost))
      ctrl_.approach(sc.name, sc.speed);
  }
  using Map = Eigen::Map<const Eigen::VectorXd>;
  const std::uint32_t st = ctrl_.update(Map(qi, nq_), Map(qdi, nv_), Map(fm, m_), Map(f_desired_.row(k), m_));
  double* tau = tau_.row(k);
  const Eigen::VectorXd& tc = ctrl_.torque();
  double sum = 0.0;
  for (int j = 0; j < na_; ++j) tau[j] = tc[j], sum += tau[j];
  for (int j = 0; j < nq_; ++j) sum += q[j];
  for (int j = 0; j < nv_; ++j) sum += qd[j];
  // a sum is finite iff every term is (or it overflowed, |x| > 1e307: diverged as well)
  if (!std::isfinite(sum)) {
    out = {k, Reason::NonFinite};
    return false;
  }
  const auto& cs = ctrl_.data().contact;
  double* fh = f_hat_.row(k);
  for (int i = 0; i < m_; ++i) fh[i] = cs.f_hat[i];
  if (K_ > 0) {
    const auto& err = ctrl_.data().motion.error;
    double* te = task_error_.row(k);
    for (int j = 0; j < K_; ++j) te[j] = err[j];
  }
  status_.row(k)[0] = static_cast<double>(st);
  {
    double *ph = contact_phase_.row(k), *fda = f_desired_applied_.row(k);
    const double* fd = f_desired_.row(k);
    for (int i = 0; i < m_; ++i) {
      const int c = contact_index_[i];
      const bool managed = ctrl_.contacts()[c].lifecycle.enabled;
      const LifecycleState& life = ctrl_.contactState(c).life;
      ph[i] = managed ? static_cast<double>(static_cast<int>(life.phase)) : -1.0;  // -1: always in contact
      fda[i] = managed ? life.f_d : fd[i];
    }
    const TorqueScaling& ts = ctrl_.data().scaling;
    double* tsl = torque_scaling_.row(k);
    tsl[0] = ts.contact, tsl[1] = ts.task, tsl[2] = ts.posture;
  }
  {
    const double* c = d->subtree_com + 3 * com_body_;
    double* cl = com_.row(k);
    cl[0] = c[0], cl[1] = c[1], cl[2] = c[2];
    const auto& w = ctrl_.data().actuation.wrenches;
    double *sn = support_normal_force_.row(k), *sf = support_friction_.row(k), *sc = support_cop_.row(k),
           *spos = support_pos_.row(k), *sz = support_z_.row(k), *swt = support_wrench_true_.row(k);
    for (size_t i = 0; i < supports_.size(); ++i) {
      const SupportLog& l = supports_[i];
      const SupportWrench& sw = w[l.index];
      sn[i] = sw.normal_force, sf[i] = sw.friction_ratio, sc[2 * i] = sw.cop_x, sc[2 * i + 1] = sw.cop_y;
      const double* pb = d->xpos + 3 * l.body;
      const double* Rb = d->xmat + 9 * l.body;
      double Rs[9];  // support frame in world: R_body R_link (row-major)
      for (int a = 0; a < 3; ++a) {
        spos[3 * i + a] = pb[a] + Rb[3 * a] * l.point[0] + Rb[3 * a + 1] * l.point[1] + Rb[3 * a + 2] * l.point[2];
        for (int b = 0; b < 3; ++b)
          Rs[3 * a + b] = Rb[3 * a] * l.R[b] + Rb[3 * a + 1] * l.R[3 + b] + Rb[3 * a + 2] * l.R[6 + b];
        sz[3 * i + a] = Rs[3 * a + 2];
      }
      // true wrench the robot applies at the support point (world), from MuJoCo's contacts
      double F[3] = {0.0, 0.0, 0.0}, Mw[3] = {0.0, 0.0, 0.0};
      for (int j = 0; j < d->ncon; ++j) {
        const mjContact& con = d->contact[j];
        const int side = con.geom[0] == l.geom ? 1 : (con.geom[1] == l.geom ? -1 : 0);
        if (!side || con.efc_address < 0) continue;
        double f6[6];
        mj_contactForce(plant_.model(), d, j, f6);
        const double* fr = con.frame;  // rows: normal (geom1 -> geom2), t1, t2; force on geom2 from geom1
        double fw[3];
        for (int a = 0; a < 3; ++a) fw[a] = side * (fr[a] * f6[0] + fr[3 + a] * f6[1] + fr[6 + a] * f6[2]);
        const double r[3] = {con.pos[0] - spos[3 * i], con.pos[1] - spos[3 * i + 1], con.pos[2] - spos[3 * i + 2]};
        F[0] += fw[0], F[1] += fw[1], F[2] += fw[2];
        Mw[0] += r[1] * fw[2] - r[2] * fw[1];
        Mw[1] += r[2] * fw[0] - r[0] * fw[2];
        Mw[2] += r[0] * fw[1] - r[1] * fw[0];
      }
      for (int b = 0; b < 3; ++b) {  // R_s^T (f, m)
        swt[6 * i + b] = Rs[b] * F[0] + Rs[3 + b] * F[1] + Rs[6 + b] * F[2];
        swt[6 * i + 3 + b] = Rs[b] * Mw[0] + Rs[3 + b] * Mw[1] + Rs[6 + b] * Mw[2];
      }
    }
  }
  double *lr = R_.row(k), *las = active_state_.row(k), *lks = design_stiffness_.row(k);
  for (int i = 0; i < m_; ++i)  // k_s of the AOB's design in use: a re-design or fallback shows here
    if (aob_[i]) lr[i] = aob_[i]->R(), las[i] = aob_[i]->activeState(), lks[i] = aob_[i]->modelStiffness();
  // jitter: this period runs from instant k to instant k + 1, each moved by whole physics steps
  plant_.step(tau, jitter_.empty() ? -1 : plant_.substeps() + (k + 1 < n_ ? jitter_[k + 1] : 0) - jitter_[k]);
  {
    const double* ap = plant_.appliedTau();
    double* tap = tau_applied_.row(k);
    for (int j = 0; j < na_; ++j) tap[j] = ap[j];
  }
  // MuJoCo found a non-finite / huge position, velocity or acceleration and RESET the state
  // itself: the run is invalid (it would continue from the reset state otherwise)
  const Reason bad[3] = {Reason::BadQpos, Reason::BadQvel, Reason::BadQacc};
  const int warn[3] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC};
  for (int j = 0; j < 3; ++j)
    if (d->warning[warn[j]].number > bad0_[j]) {
      out = {k, bad[j]};
      return false;
    }
  return true;
}

void replayUpdates(Controller& c, const double* q, const double* qd, const double* fm, const double* fd, long n) {
  using Map = Eigen::Map<const Eigen::VectorXd>;
  const int nq = c.robot().nq(), nv = c.robot().nv(), m = c.contactRows();
  for (long k = 0; k < n; ++k) c.update(Map(q + k * nq, nq), Map(qd + k * nv, nv), Map(fm + k * m, m), Map(fd + k * m, m));
}

}  // namespace multicontact::simulation

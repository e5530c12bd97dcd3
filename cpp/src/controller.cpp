// The controller's set-up (controller.hpp): ControllerModel / ControllerData from the options,
// and Controller's members that add, change and check contacts, supports, tasks, life cycles,
// limits and force controllers. The law per cycle is in control_cycle.cpp.
#include "multicontact/controller.hpp"

#include <Eigen/LU>  // determinant
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace multicontact {

namespace {
ControllerOptions sized(ControllerOptions o, const RobotModel& robot) {
  if (o.max_contact_rows <= 0) o.max_contact_rows = std::min(robot.nv(), 64);
  if (o.max_task_rows <= 0) o.max_task_rows = std::min(robot.nv(), 64);
  if (o.max_support_rows <= 0) o.max_support_rows = std::min(robot.nv(), 24);
  if (o.max_contact_rows > 64)
    throw std::invalid_argument("max_contact_rows must be at most 64");
  if (o.max_task_rows > 64)
    throw std::invalid_argument("max_task_rows must be at most 64");
  if (o.max_support_rows > 64)
    throw std::invalid_argument("max_support_rows must be at most 64");
  if (!(o.contact_tolerance > 0 && o.contact_tolerance < 1) ||
      !(o.task_tolerance > 0 && o.task_tolerance < 1))
    throw std::invalid_argument("rank tolerances must lie in (0, 1)");
  if (!(o.max_effective_mass > 0) || !(o.max_effective_inertia > 0) ||
      !std::isfinite(o.max_effective_mass) || !std::isfinite(o.max_effective_inertia))
    throw std::invalid_argument("max_effective_mass and max_effective_inertia must be finite and > 0");
  if (!(o.max_joint_speed > 0) || !(o.max_force_command > 0))
    throw std::invalid_argument("max_joint_speed and max_force_command must be > 0");
  if (!(o.safe_stop_damping >= 0) || !std::isfinite(o.safe_stop_damping))
    throw std::invalid_argument("safe_stop_damping must be finite and >= 0");
  if (o.sensor_fault_cycles < 0)
    throw std::invalid_argument("sensor_fault_cycles must be >= 0 (0: never)");
  if (o.bad_state_hold_cycles < 0)
    throw std::invalid_argument("bad_state_hold_cycles must be >= 0 (0: zero torque at once)");
  return o;
}

const RobotModel& checked(const std::shared_ptr<const RobotModel>& robot) {
  if (!robot) throw std::invalid_argument("Controller: robot is null");
  return *robot;
}

template <class Items>
std::string names(const Items& items) {
  std::string known;
  for (const auto& c : items) known += (known.empty() ? "" : ", ") + c.name;
  return known;
}

template <class Items>
int indexByName(const Items& items, const std::string& name, const char* what) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "'; " + what + "s: [" +
                              names(items) + "]");
}

template <class Items>
int indexById(const Items& items, int id, const char* what) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].id == id) return static_cast<int>(i);
  throw std::invalid_argument(std::string("the ") + what + " handle " + std::to_string(id) +
                              " does not refer to a " + what + " of this controller (removed?)");
}
}  // namespace

namespace {
VectorXd modelTorqueLimits(const RobotModel& robot) {
  VectorXd l(robot.na());
  const auto& act = robot.actuatedDofs();
  for (int a = 0; a < robot.na(); ++a) l(a) = robot.effortLimit()(act[a]);
  return l;
}
// The joint limits widened by 10 % of their range; +-inf where a configuration entry has no
// real limit (the free-flyer's position and quaternion, a continuous joint's cos / sin pair).
void positionBounds(const RobotModel& robot, VectorXd& lo, VectorXd& hi) {
  const double inf = std::numeric_limits<double>::infinity();
  lo = VectorXd::Constant(robot.nq(), -inf);
  hi = VectorXd::Constant(robot.nq(), inf);
  std::vector<bool> bounded(robot.nq(), true);
  if (robot.floatingBase())
    for (int i = 0; i < 7 && i < robot.nq(); ++i) bounded[i] = false;
  for (const auto& j : robot.joints())
    if (j.continuous)
      for (int i = 0; i < 2; ++i) bounded[j.idx_q + i] = false;
  for (int i = 0; i < robot.nq(); ++i) {
    const double l = robot.lowerLimits()(i), u = robot.upperLimits()(i);
    if (!bounded[i] || !std::isfinite(l) || !std::isfinite(u) || !(u > l) || u - l > 1e10) continue;
    lo(i) = l - 0.1 * (u - l);
    hi(i) = u + 0.1 * (u - l);
  }
}
VectorXd speedBounds(const RobotModel& robot, const ControllerOptions& o) {
  VectorXd b(robot.nv());
  for (int i = 0; i < robot.nv(); ++i)
    b(i) = std::isfinite(robot.velocityLimit()(i)) ? 2.0 * robot.velocityLimit()(i) : o.max_joint_speed;
  return b;
}
}  // namespace

ControllerModel::ControllerModel(std::shared_ptr<const RobotModel> r, ControllerOptions o)
    : robot(std::move(r)), options(sized(o, checked(robot))),
      torque_limit(modelTorqueLimits(*robot)),
      speed_bound(speedBounds(*robot, options)) {
  positionBounds(*robot, position_lo, position_hi);
}

ControllerData::ControllerData(const ControllerModel& model)
    : robot(*model.robot),
      support(model.robot->nv(), model.options.max_support_rows),
      contact(model.robot->nv(), model.options.max_contact_rows),
      motion(model.robot->nv(), model.options.max_task_rows, model.options.max_contact_rows),
      actuation(*model.robot, model.options.max_support_rows, static_cast<int>(model.supports.size())),
      q_posture(neutralConfiguration(*model.robot)),
      internal_force_target(VectorXd::Zero(model.options.max_support_rows)),
      Gamma(VectorXd::Zero(model.robot->nv())),
      tau(VectorXd::Zero(model.robot->na())),
      tau_posture(VectorXd::Zero(model.robot->nv())),
      w0(VectorXd::Zero(model.robot->nv())),
      y(VectorXd::Zero(model.robot->nv())),
      s(VectorXd::Zero(model.options.max_task_rows)),
      pa(VectorXd::Zero(model.options.max_contact_rows)),
      pb(VectorXd::Zero(model.options.max_contact_rows)),
      f_measured(VectorXd::Zero(model.options.max_contact_rows)),
      f_desired(VectorXd::Zero(model.options.max_contact_rows)),
      qdot_bounded(VectorXd::Zero(model.robot->nv())),
      Gamma_c(VectorXd::Zero(model.robot->nv())),
      Gamma_m(VectorXd::Zero(model.robot->nv())),
      Gamma_p(VectorXd::Zero(model.robot->nv())),
      tau_0(VectorXd::Zero(model.robot->na())),
      tau_c(VectorXd::Zero(model.robot->na())),
      tau_m(VectorXd::Zero(model.robot->na())),
      tau_p(VectorXd::Zero(model.robot->na())),
      tau_base(VectorXd::Zero(model.robot->na())),
      tau_friction(VectorXd::Zero(model.robot->na())),
      friction_acc(VectorXd::Zero(model.robot->nv())),
      friction_v(VectorXd::Zero(model.robot->na())),
      friction_a(VectorXd::Zero(model.robot->na())),
      friction_fd_prev(VectorXd::Zero(model.options.max_contact_rows)),
      tangential(model.contacts.size()),
      tau_tangential(VectorXd::Zero(model.robot->na())),
      tangential_row(Eigen::RowVectorXd::Zero(model.robot->nv())) {
  contacts.reserve(model.options.max_contact_rows);
  tangential.reserve(model.options.max_contact_rows);
  for (const auto& c : model.contacts) contacts.emplace_back(c);
  for (const auto& t : model.tasks) references.push_back(zeroReference(t));
  posture_return.q_from = posture_return.q_to = VectorXd::Zero(model.robot->nq());
}

// --- Controller: set-up ------------------------------------------------------------------

Controller::Controller(std::shared_ptr<const RobotModel> robot, ControllerOptions options)
    : model_(std::move(robot), options), data_(model_) {
  model_.contacts.reserve(model_.options.max_contact_rows);
  model_.tasks.reserve(model_.options.max_task_rows);
  model_.supports.reserve(model_.options.max_support_rows);
}

void Controller::setRankStrategy(RankStrategy contact, RankStrategy task) {
  model_.options.contact_rank_strategy = contact;
  model_.options.task_rank_strategy = task;
}

void Controller::setTolerances(double contact, double task) {
  ControllerOptions o = model_.options;
  o.contact_tolerance = contact;
  o.task_tolerance = task;
  model_.options = sized(o, *model_.robot);
}

void Controller::checkRowCapacity() const {
  const ControllerOptions& o = model_.options;
  if (model_.contactRows() > o.max_contact_rows)
    throw std::invalid_argument("more contact rows than the workspace holds (max_contact_rows = " +
                                std::to_string(o.max_contact_rows) + ")");
  if (model_.taskRows() + managedContacts() > o.max_task_rows)
    throw std::invalid_argument("more motion-task rows (" + std::to_string(model_.taskRows()) +
                                ", and one per life-cycle contact: " + std::to_string(managedContacts()) +
                                ") than the workspace holds (max_task_rows = " + std::to_string(o.max_task_rows) + ")");
  if (model_.supportRows() > o.max_support_rows)
    throw std::invalid_argument("more support rows than the workspace holds (max_support_rows = " +
                                std::to_string(o.max_support_rows) + ")");
}

int Controller::managedContacts() const {
  int n = 0;
  for (const auto& c : model_.contacts) n += c.lifecycle.enabled ? 1 : 0;
  return n;
}

void Controller::checkRows() const {
  // without supports the contacts' own check (section 2.4), with them the joint budget
  if (model_.supportRows() == 0)
    checkControllability(*model_.robot, model_.contacts);
  else
    checkRowBudget(*model_.robot, model_.contacts, model_.supports);
  checkRowCapacity();
}

// --- contacts ------------------------------------------------------------------------

int Controller::contactIndex(const std::string& name) const { return indexByName(model_.contacts, name, "contact"); }
int Controller::contactIndex(ContactHandle h) const { return indexById(model_.contacts, h.id, "contact"); }

ContactHandle Controller::addContact(const std::string& name, ContactType type, const std::string& link,
                                     const Vector3d& point, const Vector3d& normal, const Vector3d& axis1,
                                     const Vector3d& axis2) {
  if (name.empty()) throw std::invalid_argument("a contact needs a name");
  for (const auto& c : model_.contacts)
    if (c.name == name) throw std::invalid_argument("contact '" + name + "' already exists");
  Contact c;
  c.name = name;
  c.type = type;
  c.link = model_.robot->linkIndex(link);
  c.point = point;
  c.normal = normal;
  c.axis1 = axis1;
  c.axis2 = axis2;
  validateContactGeometry(name, type, c.point, c.normal, c.axis1, c.axis2);
  c.id = next_id_;
  model_.contacts.push_back(std::move(c));
  try {
    checkRows();
  } catch (...) {
    model_.contacts.pop_back();
    throw;
  }
  data_.contacts.emplace_back(model_.contacts.back());
  data_.tangential.emplace_back();
  ++next_id_;
  return ContactHandle{model_.contacts.back().id};
}

void Controller::removeContact(const std::string& name) {
  const int i = contactIndex(name);
  model_.contacts.erase(model_.contacts.begin() + i);
  data_.contacts.erase(data_.contacts.begin() + i);
  data_.tangential.erase(data_.tangential.begin() + i);
}

void Controller::setContactActive(const std::string& name, bool active) {
  const int i = contactIndex(name);
  Contact& c = model_.contacts[i];
  if (c.active == active) return;
  c.active = active;
  if (active) {
    try {
      checkRows();
    } catch (...) {
      c.active = false;
      throw;
    }
    data_.contacts[i].needs_reset = true;  // force control switched on: restart its observers
  }
}

void Controller::setContactGeometry(int index, const Vector3d& point, const Vector3d& normal,
                                    const Vector3d& axis1, const Vector3d& axis2) {
  if (index < 0 || index >= static_cast<int>(model_.contacts.size()))
    throw std::invalid_argument("contact index " + std::to_string(index) + " out of range");
  const Contact& c = model_.contacts[index];
  Vector3d p = point, n = normal, a1 = axis1, a2 = axis2;
  validateContactGeometry(c.name, c.type, p, n, a1, a2);
  ContactState& g = data_.contacts[index];
  g.point = p;
  g.normal = n;
  g.axis1 = a1;
  g.axis2 = a2;
}

void Controller::setContactGeometry(ContactHandle h, const Vector3d& point, const Vector3d& normal,
                                    const Vector3d& axis1, const Vector3d& axis2) {
  setContactGeometry(contactIndex(h), point, normal, axis1, axis2);
}

std::uint32_t Controller::updateContactGeometry(int index, const Vector3d& point, const Vector3d& normal) noexcept {
  const double len = normal.norm();
  if (index < 0 || index >= static_cast<int>(model_.contacts.size()) || !point.allFinite() || !normal.allFinite() ||
      !(len >= 1e-9)) {
    data_.pending_status |= kInputOutOfRange;
    return kInputOutOfRange;
  }
  const Contact& c = model_.contacts[index];
  ContactState& g = data_.contacts[index];
  g.point = point;
  g.normal = normal / len;
  if (c.type != ContactType::Point) {  // the axes follow the normal: Gram-Schmidt, the previous as the guess
    Vector3d a1 = g.axis1 - g.normal * g.normal.dot(g.axis1);
    if (!(a1.norm() > 1e-6)) a1 = g.normal.unitOrthogonal();
    g.axis1 = a1.normalized();
    if (c.type == ContactType::Plane) {
      const Vector3d a2 = g.normal.cross(g.axis1);
      g.axis2 = a2.dot(g.axis2) < 0 ? Vector3d(-a2) : a2;  // the previous handedness
    }
  }
  return kOk;
}

void Controller::setForceController(ContactHandle h, int row, std::shared_ptr<ForceController> fc) {
  const int i = contactIndex(h);
  Contact& c = model_.contacts[i];
  if (row < 0 || row >= c.rows())
    throw std::invalid_argument("contact '" + c.name + "' has " + std::to_string(c.rows()) +
                                " row(s); row " + std::to_string(row) + " does not exist");
  // one observer per row: the same object on two rows would advance twice per cycle
  if (fc)
    for (size_t k = 0; k < data_.contacts.size(); ++k)
      for (int j = 0; j < model_.contacts[k].rows(); ++j)
        if ((static_cast<int>(k) != i || j != row) && data_.contacts[k].force[j] == fc)
          throw std::invalid_argument("contact '" + c.name + "' row " + std::to_string(row) +
                                      ": this force controller is already the controller of contact '" +
                                      model_.contacts[k].name + "' row " + std::to_string(j) +
                                      "; give every row its own");
  ContactState& st = data_.contacts[i];
  std::shared_ptr<ForceController> was = std::move(st.force[row]);
  st.force[row] = std::move(fc);
  try {
    checkServoPeriods();
  } catch (...) {
    st.force[row] = std::move(was);
    throw;
  }
  st.needs_reset = true;
}

// A part designed for another period (a forgotten 0.002 s default on a 1 kHz robot) would run
// its timers, filters and discretised model at the wrong rate: refused at set-up.
void Controller::checkServoPeriods() const {
  double ref = 0.0;
  std::string who;
  auto see = [&](double h, const std::string& what) {
    if (!(h > 0.0)) return;
    if (ref == 0.0) {
      ref = h, who = what;
    } else if (std::abs(h - ref) > 1e-9 * ref) {
      std::ostringstream os;
      os << what << " assumes a servo period of " << h << " s, " << who << " " << ref
         << " s: every part must run at the one servo rate";
      throw std::invalid_argument(os.str());
    }
  };
  for (size_t i = 0; i < model_.contacts.size(); ++i) {
    const Contact& c = model_.contacts[i];
    for (int j = 0; j < c.rows(); ++j)
      if (data_.contacts[i].force[j])
        see(data_.contacts[i].force[j]->period(), "contact '" + c.name + "' row " + std::to_string(j) +
                                                      "'s force controller");
    if (c.lifecycle.enabled) see(c.lifecycle.period, "contact '" + c.name + "''s life cycle");
  }
  if (model_.joint_friction_on) see(model_.joint_friction.h, "the joint friction compensation");
}

// --- contact life cycle ----------------------------------------------------------------

void Controller::setContactLifecycle(const std::string& contact, const ContactLifecycle& params) {
  const int i = contactIndex(contact);
  Contact& c = model_.contacts[i];
  if (params.enabled) {
    if (c.type != ContactType::Point)
      throw std::invalid_argument("contact '" + c.name + "': the life cycle is for point contacts only");
    validateLifecycle(c.name, params);
    if (params.return_time > 0 && model_.robot->floatingBase())
      throw std::invalid_argument("contact '" + c.name + "': life cycle return_time needs a fixed base (the "
                                  "posture's reference is interpolated joint by joint)");
  }
  // a new life cycle starts free: on a managed contact that is not, its row (or its loss hold) would
  // leave at once, without the release's ramp
  const ContactPhase phase = data_.contacts[i].life.phase;
  if (c.lifecycle.enabled && phase != ContactPhase::Free)
    throw std::invalid_argument("contact '" + c.name + "' is " + phaseName(phase) +
                                ": change its life cycle while it is free (release it first)");
  const ContactLifecycle was = c.lifecycle;
  c.lifecycle = params;
  try {
    checkRowCapacity();
    checkServoPeriods();
  } catch (...) {
    c.lifecycle = was;
    throw;
  }
  ContactState& st = data_.contacts[i];
  st.life = LifecycleState{};
  st.needs_reset = true;
}

namespace {
const Contact& managedContact(const std::vector<Contact>& contacts, int i) {
  const Contact& c = contacts[i];
  if (!c.lifecycle.enabled)
    throw std::invalid_argument("contact '" + c.name + "' has no life cycle (setContactLifecycle)");
  return c;
}
}  // namespace

void Controller::approach(const std::string& contact, double speed) {
  const int i = contactIndex(contact);
  const Contact& c = managedContact(model_.contacts, i);
  if (!(std::isfinite(speed) && speed > 0 && speed <= c.lifecycle.max_approach_speed))
    throw std::invalid_argument("contact '" + c.name + "': approach speed must lie in (0, max_approach_speed = " +
                                std::to_string(c.lifecycle.max_approach_speed) + "] m/s");
  LifecycleState& s = data_.contacts[i].life;
  if (s.phase != ContactPhase::Free && s.phase != ContactPhase::Lost && s.phase != ContactPhase::Approaching)
    throw std::invalid_argument("contact '" + c.name + "' is " + phaseName(s.phase) +
                                ": approach() starts from free or lost");
  s.phase = ContactPhase::Approaching;
  s.speed = speed;
  s.t = 0.0;
}

void Controller::release(const std::string& contact) {
  const int i = contactIndex(contact);
  managedContact(model_.contacts, i);
  LifecycleState& s = data_.contacts[i].life;
  switch (s.phase) {
    case ContactPhase::Touching:
    case ContactPhase::Loaded:
      s.phase = ContactPhase::Releasing;
      s.f_from = s.f_d;
      s.t = 0.0;
      break;
    case ContactPhase::Approaching:
    case ContactPhase::Lost:
      s.phase = ContactPhase::Free;
      s.t = 0.0;
      s.after_loss = false;
      break;
    default:
      break;
  }
}

ContactPhase Controller::contactPhase(const std::string& contact) const {
  const int i = contactIndex(contact);
  return data_.contacts[i].life.phase;
}

double Controller::contactCommandShare(const std::string& contact) const {
  return data_.contacts[contactIndex(contact)].life.authority;
}

// --- torque limits and the safe stop ------------------------------------------------

void Controller::setTorqueLimits(const VectorXd& limits) {
  const int na = model_.robot->na();
  if (limits.size() != na)
    throw std::invalid_argument("torque limits have " + std::to_string(limits.size()) +
                                " values, expected one per actuated DOF (n_a = " + std::to_string(na) + ")");
  for (int a = 0; a < na; ++a)
    if (!(limits(a) > 0))  // NaN fails too; +inf: no limit
      throw std::invalid_argument("torque limit " + std::to_string(a) + " must be > 0 (inf: none)");
  model_.torque_limit = limits;
}

void Controller::setJointFriction(const JointFrictionModel& friction) {
  validateJointFriction(friction, model_.robot->na());
  const JointFrictionModel was = model_.joint_friction;
  const bool was_on = model_.joint_friction_on;
  model_.joint_friction = friction;
  model_.joint_friction_on = true;
  try {
    checkServoPeriods();
  } catch (...) {
    model_.joint_friction = was;
    model_.joint_friction_on = was_on;
    throw;
  }
}

void Controller::setTangentialFriction(const TangentialFrictionModel& friction) {
  if (model_.robot->floatingBase())
    throw std::invalid_argument("tangential friction compensation: a floating-base robot is not supported (J_p^T "
                                "f_t on the base is not actuated)");
  validateTangentialFriction(friction);
  model_.tangential_friction = friction;
  model_.tangential_friction_on = true;
  for (auto& ts : data_.tangential) ts.mu = FrictionCoefficientEstimate{};  // a new model: a new estimate
}

void Controller::setTangentialForce(int index, const Vector3d& f_t) {
  if (index < 0 || index >= static_cast<int>(model_.contacts.size()))
    throw std::invalid_argument("contact index " + std::to_string(index) + " out of range");
  data_.tangential[index].measured = f_t;
  data_.tangential[index].given = true;
  data_.tangential[index].fresh = true;
}

const TangentialFrictionState& Controller::tangentialState(int index) const {
  if (index < 0 || index >= static_cast<int>(model_.contacts.size()))
    throw std::invalid_argument("contact index " + std::to_string(index) + " out of range");
  return data_.tangential[index];
}

void Controller::useModelTorqueLimits() { model_.torque_limit = modelTorqueLimits(*model_.robot); }

void Controller::requestSafeStop() {  // latched like the cycle's own reasons (control_cycle.cpp)
  data_.safe_stop = true;
  data_.safe_stop_reason |= kSafeStopRequested;
}

void Controller::clearSafeStop() {
  data_.safe_stop = false;
  data_.safe_stop_reason = 0;
  for (auto& st : data_.contacts) {
    st.needs_reset = true;
    st.sensor_fault_cycles = 0;
  }
}

void Controller::setForceController(const std::string& contact, int row, std::shared_ptr<ForceController> fc) {
  setForceController(ContactHandle{model_.contacts[contactIndex(contact)].id}, row, std::move(fc));
}

const ContactState& Controller::contactState(int index) const {
  if (index < 0 || index >= static_cast<int>(model_.contacts.size()))
    throw std::invalid_argument("contact index " + std::to_string(index) + " out of range");
  return data_.contacts[index];
}

const ContactState& Controller::contactState(ContactHandle h) const { return contactState(contactIndex(h)); }

const std::shared_ptr<ForceController>& Controller::forceController(int index, int row) const {
  const ContactState& st = contactState(index);
  const Contact& c = model_.contacts[index];
  if (row < 0 || row >= c.rows())
    throw std::invalid_argument("contact '" + c.name + "' has " + std::to_string(c.rows()) +
                                " row(s); row " + std::to_string(row) + " does not exist");
  return st.force[row];
}

const std::shared_ptr<ForceController>& Controller::forceController(ContactHandle h, int row) const {
  return forceController(contactIndex(h), row);
}

// --- supports ------------------------------------------------------------------------

int Controller::supportIndex(const std::string& name) const { return indexByName(model_.supports, name, "support"); }
int Controller::supportIndex(SupportHandle h) const { return indexById(model_.supports, h.id, "support"); }

SupportHandle Controller::addSupport(const std::string& name, SupportType type, const std::string& link,
                                     const Vector3d& point, const Matrix3d& R_link, double mu, double half_x,
                                     double half_y, double f_min) {
  if (name.empty()) throw std::invalid_argument("a support needs a name");
  for (const auto& s : model_.supports)
    if (s.name == name) throw std::invalid_argument("support '" + name + "' already exists");
  Support s;
  s.name = name;
  s.type = type;
  try {
    s.link = model_.robot->linkIndex(link);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("support '" + name + "': " + e.what());
  }
  s.point = point;
  s.R_link = R_link;
  s.mu = mu;
  s.half_x = half_x;
  s.half_y = half_y;
  s.f_min = f_min;
  validateSupport(s);
  s.id = next_id_;
  model_.supports.push_back(std::move(s));
  try {
    checkRows();
  } catch (...) {
    model_.supports.pop_back();
    throw;
  }
  ++next_id_;
  data_.actuation.wrenches.resize(model_.supports.size());
  return SupportHandle{model_.supports.back().id};
}

void Controller::removeSupport(const std::string& name) {
  model_.supports.erase(model_.supports.begin() + supportIndex(name));
  data_.actuation.wrenches.resize(model_.supports.size());
}

void Controller::setSupportActive(const std::string& name, bool active) {
  Support& s = model_.supports[supportIndex(name)];
  const bool was = s.active;
  s.active = active;
  try {
    checkRows();
  } catch (...) {
    s.active = was;
    throw;
  }
}

void Controller::setInternalForceTarget(const VectorXd& f) {
  const int m = model_.supportRows();
  if (f.size() != m)
    throw std::invalid_argument("internal force target has " + std::to_string(f.size()) +
                                " values, expected one per active support row (" + std::to_string(m) + ")");
  if (!f.allFinite()) throw std::invalid_argument("internal force target is not finite");
  data_.internal_force_target.head(m) = f;
}

void Controller::checkSupports(const Eigen::Ref<const VectorXd>& q) {
  const RobotModel& robot = *model_.robot;
  if (q.size() != robot.nq() || !q.allFinite())
    throw std::invalid_argument("checkSupports: q must have nq = " + std::to_string(robot.nq()) + " finite values");
  const std::vector<int>& U = robot.unactuatedDofs();
  if (U.empty()) return;
  RobotData rd(robot);
  if (!computeDynamics(robot, rd, q, VectorXd::Zero(robot.nv())))
    throw std::invalid_argument("checkSupports: A(q) is not positive definite");
  SupportSpace ss(robot.nv(), std::max(model_.supportRows(), 1));
  supportJacobian(robot, rd, model_.supports, ss);
  std::string active;
  for (const auto& s : model_.supports)
    if (s.active) active += (active.empty() ? "" : ", ") + s.name;
  const int nu = static_cast<int>(U.size());
  MatrixXd C(ss.m, nu);
  for (int r = 0; r < ss.m; ++r)
    for (int j = 0; j < nu; ++j) C(r, j) = ss.Js(r, U[j]);
  int rank = 0;
  if (ss.m > 0) {
    Eigen::JacobiSVD<MatrixXd> svd(C);
    const auto& sv = svd.singularValues();
    for (int i = 0; i < sv.size(); ++i) rank += sv(i) > 1e-8 * sv(0) ? 1 : 0;
  }
  if (rank < nu) {
    std::ostringstream os;
    os << "the supports [" << active << "] do not restrain the "
       << (robot.floatingBase() && nu == 6 ? "floating base" : "unactuated degrees of freedom")
       << ": the " << nu << " unactuated columns of J_s have rank " << rank << " < " << nu
       << " (e.g. no support, or two point supports, which leave the roll about the line through "
          "them free); add a plane support or a third point support off that line";
    throw std::invalid_argument(os.str());
  }
}

// --- motion tasks --------------------------------------------------------------------

int Controller::taskIndex(const std::string& name) const { return indexByName(model_.tasks, name, "motion task"); }
int Controller::taskIndex(TaskHandle h) const { return indexById(model_.tasks, h.id, "motion task"); }

TaskHandle Controller::addTask(MotionTask t) {
  if (t.name.empty()) throw std::invalid_argument("a motion task needs a name");
  for (const auto& o : model_.tasks)
    if (o.name == t.name) throw std::invalid_argument("motion task '" + t.name + "' already exists");
  validateMotionTask(*model_.robot, t);
  t.id = next_id_;
  model_.tasks.push_back(std::move(t));
  try {
    checkRowCapacity();
  } catch (...) {
    model_.tasks.pop_back();
    throw;
  }
  ++next_id_;
  data_.references.push_back(zeroReference(model_.tasks.back()));
  return TaskHandle{model_.tasks.back().id};
}

TaskHandle Controller::addJointTask(const std::string& name, const std::vector<std::string>& joints,
                                    const VectorXd& kp, const VectorXd& kd) {
  MotionTask t;
  t.name = name;
  t.type = TaskType::Joint;
  for (const auto& j : joints) t.joints.push_back(model_.robot->jointIndex(j));
  t.kp = kp;
  t.kd = kd;
  return addTask(std::move(t));
}

TaskHandle Controller::addPointTask(const std::string& name, const std::string& link, const Vector3d& point,
                                    const Matrix3Xd& axes, const VectorXd& kp, const VectorXd& kd) {
  MotionTask t;
  t.name = name;
  t.type = TaskType::Point;
  t.link = model_.robot->linkIndex(link);
  t.point = point;
  t.axes = axes;
  t.kp = kp;
  t.kd = kd;
  return addTask(std::move(t));
}

TaskHandle Controller::addOrientationTask(const std::string& name, const std::string& link,
                                          const VectorXd& kp, const VectorXd& kd) {
  MotionTask t;
  t.name = name;
  t.type = TaskType::Orientation;
  t.link = model_.robot->linkIndex(link);
  t.kp = kp;
  t.kd = kd;
  return addTask(std::move(t));
}

TaskHandle Controller::addCenterOfMassTask(const std::string& name, const Matrix3Xd& axes,
                                           const VectorXd& kp, const VectorXd& kd) {
  MotionTask t;
  t.name = name;
  t.type = TaskType::CenterOfMass;
  t.axes = axes;
  t.kp = kp;
  t.kd = kd;
  return addTask(std::move(t));
}

void Controller::removeTask(const std::string& name) {
  const int i = taskIndex(name);
  model_.tasks.erase(model_.tasks.begin() + i);
  data_.references.erase(data_.references.begin() + i);
}

void Controller::setTaskActive(const std::string& name, bool active) {
  const int i = taskIndex(name);
  MotionTask& t = model_.tasks[i];
  const bool was = t.active;
  t.active = active;
  try { checkRowCapacity(); } catch (...) { t.active = was; throw; }
  TaskReference& r = data_.references[i];
  if (active && !was && r.held) r.set = false;  // switched on again: hold the value then (next cycle)
}

namespace {
void checkVector(const MotionTask& t, const VectorXd& v, const char* what) {
  if (v.size() != t.rows())
    throw std::invalid_argument("motion task '" + t.name + "': " + what + " has " +
                                std::to_string(v.size()) + " values, expected " +
                                std::to_string(t.rows()));
  if (!v.allFinite())
    throw std::invalid_argument("motion task '" + t.name + "': " + what + " is not finite");
}
bool isRotation(const Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Matrix3d::Identity()).norm() <= 1e-6 && R.determinant() > 0;
}
}  // namespace

const TaskReference& Controller::taskReference(int index) const {
  if (index < 0 || index >= static_cast<int>(model_.tasks.size()))
    throw std::invalid_argument("motion task index " + std::to_string(index) + " out of range");
  return data_.references[index];
}

void Controller::setTaskReference(int index, const VectorXd& x_d, const VectorXd& xdot_d,
                                  const VectorXd& xddot_d) {
  if (index < 0 || index >= static_cast<int>(model_.tasks.size()))
    throw std::invalid_argument("motion task index " + std::to_string(index) + " out of range");
  const MotionTask& t = model_.tasks[index];
  if (t.type == TaskType::Orientation)
    throw std::invalid_argument("motion task '" + t.name +
                                "' is an orientation task: use setOrientationReference");
  checkVector(t, x_d, "x_d");
  checkVector(t, xdot_d, "xdot_d");
  checkVector(t, xddot_d, "xddot_d");
  updateTaskReference(index, x_d, xdot_d, xddot_d);  // checked above: it takes them
}

void Controller::setTaskReference(TaskHandle h, const VectorXd& x_d, const VectorXd& xdot_d,
                                  const VectorXd& xddot_d) {
  setTaskReference(taskIndex(h), x_d, xdot_d, xddot_d);
}

void Controller::setOrientationReference(int index, const Matrix3d& R_d, const Vector3d& w_d,
                                         const Vector3d& wdot_d) {
  if (index < 0 || index >= static_cast<int>(model_.tasks.size()))
    throw std::invalid_argument("motion task index " + std::to_string(index) + " out of range");
  const MotionTask& t = model_.tasks[index];
  if (t.type != TaskType::Orientation)
    throw std::invalid_argument("motion task '" + t.name + "' is not an orientation task");
  if (!isRotation(R_d))
    throw std::invalid_argument("motion task '" + t.name + "': R_d is not a rotation matrix");
  if (!w_d.allFinite() || !wdot_d.allFinite())
    throw std::invalid_argument("motion task '" + t.name + "': angular reference is not finite");
  updateOrientationReference(index, R_d, w_d, wdot_d);  // checked above: it takes them
}

void Controller::setOrientationReference(TaskHandle h, const Matrix3d& R_d, const Vector3d& w_d,
                                         const Vector3d& wdot_d) {
  setOrientationReference(taskIndex(h), R_d, w_d, wdot_d);
}

std::uint32_t Controller::updateTaskReference(int index, const Eigen::Ref<const VectorXd>& x_d,
                                              const Eigen::Ref<const VectorXd>& xdot_d,
                                              const Eigen::Ref<const VectorXd>& xddot_d) noexcept {
  const bool ok = index >= 0 && index < static_cast<int>(model_.tasks.size()) &&
                  model_.tasks[index].type != TaskType::Orientation && x_d.size() == model_.tasks[index].rows() &&
                  xdot_d.size() == x_d.size() && xddot_d.size() == x_d.size() && x_d.allFinite() &&
                  xdot_d.allFinite() && xddot_d.allFinite();
  if (!ok) {
    data_.pending_status |= kNonFiniteCommand;
    return kNonFiniteCommand;
  }
  TaskReference& r = data_.references[index];
  r.x_d = x_d;
  r.xdot_d = xdot_d;
  r.xddot_d = xddot_d;
  r.set = true;
  r.held = false;
  return kOk;
}

std::uint32_t Controller::updateOrientationReference(int index, const Matrix3d& R_d, const Vector3d& w_d,
                                                     const Vector3d& wdot_d) noexcept {
  const bool ok = index >= 0 && index < static_cast<int>(model_.tasks.size()) &&
                  model_.tasks[index].type == TaskType::Orientation && isRotation(R_d) && w_d.allFinite() &&
                  wdot_d.allFinite();
  if (!ok) {
    data_.pending_status |= kNonFiniteCommand;
    return kNonFiniteCommand;
  }
  TaskReference& r = data_.references[index];
  r.R_d = R_d;
  r.xdot_d = w_d;
  r.xddot_d = wdot_d;
  r.set = true;
  r.held = false;
  return kOk;
}

void Controller::setTaskGains(int index, const VectorXd& kp, const VectorXd& kd) {
  if (index < 0 || index >= static_cast<int>(model_.tasks.size()))
    throw std::invalid_argument("motion task index " + std::to_string(index) + " out of range");
  MotionTask t = model_.tasks[index];
  t.kp = kp;
  t.kd = kd;
  validateMotionTask(*model_.robot, t);
  model_.tasks[index] = std::move(t);
}

void Controller::setTaskGains(TaskHandle h, const VectorXd& kp, const VectorXd& kd) {
  setTaskGains(taskIndex(h), kp, kd);
}

void Controller::setPosture(const VectorXd& q_posture, double kp, double kd) {
  if (q_posture.size() != model_.robot->nq())
    throw std::invalid_argument("posture: q has " + std::to_string(q_posture.size()) +
                                " values, expected nq = " + std::to_string(model_.robot->nq()));
  if (!q_posture.allFinite() || !std::isfinite(kp) || !std::isfinite(kd) || kp < 0 || kd < 0)
    throw std::invalid_argument("posture: q must be finite and the gains finite and >= 0");
  data_.q_posture = q_posture;
  data_.posture_return.cycles = -1;  // a return after a release ends: the caller's reference wins
  model_.posture_kp = kp;
  model_.posture_kd = kd;
}

// --- per cycle -------------------------------------------------------------------------

std::uint32_t Controller::update(const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& qdot,
                                 const Eigen::Ref<const VectorXd>& f_measured,
                                 const Eigen::Ref<const VectorXd>& f_desired) {
  return multicontact::update(model_, data_, q, qdot, f_measured, f_desired);
}

std::uint32_t Controller::computeTorques(const Eigen::Ref<const VectorXd>& q,
                                         const Eigen::Ref<const VectorXd>& qdot,
                                         const Eigen::Ref<const VectorXd>& f_star,
                                         const Eigen::Ref<const VectorXd>& f_hat) {
  return multicontact::computeTorques(model_, data_, q, qdot, f_star, f_hat);
}

}  // namespace multicontact

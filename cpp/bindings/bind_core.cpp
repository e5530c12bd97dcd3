// Python bindings of the core: robot model, contacts, tasks, controller. numpy in and out;
// every intermediate quantity of eq. 1-25 is readable for the current state.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <optional>
#include <nanobind/stl/optional.h>

#include <Eigen/Cholesky>

#include "multicontact/controller.hpp"
#include "multicontact/joint_friction.hpp"
#include "multicontact/inspection.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace multicontact;
using RefV = Eigen::Ref<const VectorXd>;

namespace {

std::shared_ptr<RobotModel> loadRobot(const std::string& path, bool floating_base,
                                      std::optional<std::vector<std::string>> actuated,
                                      bool mimic_as_independent) {
  RobotLoadOptions o;
  o.floating_base = floating_base;
  if (actuated) o.actuated_joints = *actuated;
  o.mimic_as_independent = mimic_as_independent;
  auto r = std::const_pointer_cast<RobotModel>(RobotModel::fromFile(path, o));
  for (const auto& w : r->warnings()) {  // Python's warnings: shown once, filterable
    nb::object warn = nb::module_::import_("warnings").attr("warn");
    warn(nb::str(("robot file '" + path + "': " + w).c_str()), nb::module_::import_("builtins").attr("UserWarning"),
         2);
  }
  return r;
}

void checkSize(const RefV& v, Eigen::Index n, const char* what) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(v.size()) +
                                " values, expected " + std::to_string(n) +
                                (std::string(what).rfind("f_", 0) == 0 ? " (one per active contact row)" : ""));
}

void checkState(const RobotModel& r, const RefV& q, const RefV& v) {
  checkSize(q, r.nq(), "q");
  checkSize(v, r.nv(), "v");
  if (!q.allFinite() || !v.allFinite()) throw std::invalid_argument("q or v is not finite");
}

// Sizes are a programming error in Python: raise. Non-finite values are a per-cycle fault:
// the C++ status reports them (and the torque stays finite).
void checkCycle(const Controller& c, const RefV& q, const RefV& qd, const RefV& a, const RefV& b,
                const char* na, const char* nb_) {
  checkSize(q, c.robot().nq(), "q");
  checkSize(qd, c.robot().nv(), "qdot");
  const int m = c.contactRows();
  checkSize(a, m, na);
  checkSize(b, m, nb_);
}

nb::dict reportDict(const RankReport& r) {
  nb::dict d;
  d["rows"] = r.rows;
  d["rank"] = r.rank;
  d["condition"] = r.condition;
  d["min_pivot"] = r.min_pivot;
  d["regularized"] = r.regularized;
  std::vector<int> dropped;
  for (int i = 0; i < r.rows && i < 64; ++i)
    if (r.dropped >> i & 1) dropped.push_back(i);
  d["degenerate_rows"] = dropped;
  return d;
}

RankStrategy parseStrategy(const std::string& s) {
  if (s == "damped") return RankStrategy::Damped;
  if (s == "drop") return RankStrategy::DropRows;
  throw std::invalid_argument("rank strategy '" + s + "' unknown: use 'damped' or 'drop'");
}

Matrix3Xd axesFromRows(const MatrixXd& axes) {
  if (axes.cols() != 3 || axes.rows() < 1)
    throw std::invalid_argument("axes must be a (k, 3) array of world axes, one row per task row");
  return axes.transpose();
}

VectorXd gains(const VectorXd& g, int k, const char* what) {
  if (g.size() == 1) return VectorXd::Constant(k, g(0));
  if (g.size() != k)
    throw std::invalid_argument(std::string(what) + " needs 1 or " + std::to_string(k) + " values");
  return g;
}

InternalForceMode parseInternalMode(const std::string& s) {
  if (s == "least_tangential") return InternalForceMode::LeastTangential;
  if (s == "minimum_torque") return InternalForceMode::MinimumTorque;
  if (s == "commanded") return InternalForceMode::Commanded;
  throw std::invalid_argument("internal force mode '" + s +
                              "' unknown: use 'least_tangential', 'minimum_torque' or 'commanded'");
}

const char* internalModeName(InternalForceMode m) {
  switch (m) {
    case InternalForceMode::LeastTangential: return "least_tangential";
    case InternalForceMode::MinimumTorque: return "minimum_torque";
    case InternalForceMode::Commanded: return "commanded";
  }
  return "";
}

Matrix3d rotationOrIdentity(const std::optional<MatrixXd>& R) {
  if (!R) return Matrix3d::Identity();
  if (R->rows() != 3 || R->cols() != 3) throw std::invalid_argument("rotation must be a 3x3 matrix");
  return *R;
}

template <class H>
nb::object handleRepr(const char* kind, const H& h) {
  return nb::str("{}Handle({})").format(kind, h.id);
}

}  // namespace

namespace {
// Set-up calls that accept a name or a handle.
int idx(const Controller& c, const std::string& n, ContactHandle*) { return c.contactIndex(n); }
int idx(const Controller& c, const ContactHandle& h, ContactHandle*) { return c.contactIndex(h); }
int idx(const Controller& c, const std::string& n, TaskHandle*) { return c.taskIndex(n); }
int idx(const Controller& c, const TaskHandle& h, TaskHandle*) { return c.taskIndex(h); }
int idx(const Controller& c, const std::string& n, SupportHandle*) { return c.supportIndex(n); }
int idx(const Controller& c, const SupportHandle& h, SupportHandle*) { return c.supportIndex(h); }
template <class K> int contactAt(const Controller& c, const K& k) { return idx(c, k, (ContactHandle*)nullptr); }
template <class K> int taskAt(const Controller& c, const K& k) { return idx(c, k, (TaskHandle*)nullptr); }
template <class K> int supportAt(const Controller& c, const K& k) { return idx(c, k, (SupportHandle*)nullptr); }

template <class K>
void setContactGeometryK(Controller& c, const K& key, const Vector3d& point, const Vector3d& normal,
                         std::optional<Vector3d> a1, std::optional<Vector3d> a2) {
  const int i = contactAt(c, key);
  const ContactState& k = c.contactState(i);
  c.setContactGeometry(i, point, normal, a1 ? *a1 : k.axis1, a2 ? *a2 : k.axis2);
}
template <class K>
void setForceControllerK(Controller& c, const K& key, int row, std::shared_ptr<ForceController> fc) {
  c.setForceController(ContactHandle{c.contacts()[contactAt(c, key)].id}, row, std::move(fc));
}
template <class K>
std::shared_ptr<ForceController> forceControllerK(const Controller& c, const K& key, int row) {
  const int i = contactAt(c, key);
  if (row < 0 || row >= c.contacts()[i].rows()) throw std::invalid_argument("row out of range");
  return c.forceController(i, row);
}
template <class K>
nb::dict contactInfoK(const Controller& c, const K& key) {
  const int i = contactAt(c, key);
  const Contact& k = c.contacts()[i];
  const ContactState& g = c.contactState(i);  // the current geometry
  nb::dict d;
  d["name"] = k.name;
  d["link"] = c.robot().links()[k.link].name;
  d["type"] = k.type == ContactType::Point ? "point" : k.type == ContactType::Line ? "line" : "plane";
  d["point"] = g.point;
  d["normal"] = g.normal;
  d["axis1"] = g.axis1;
  d["axis2"] = g.axis2;
  d["active"] = k.active;
  d["rows"] = k.rows();
  return d;
}
template <class K>
void setTaskReferenceK(Controller& c, const K& key, const VectorXd& x, std::optional<VectorXd> xd,
                       std::optional<VectorXd> xdd) {
  const int i = taskAt(c, key);
  const int k = c.tasks()[i].rows();
  c.setTaskReference(i, x, xd ? *xd : VectorXd::Zero(k), xdd ? *xdd : VectorXd::Zero(k));
}
template <class K>
void setOrientationReferenceK(Controller& c, const K& key, const Matrix3d& R, std::optional<Vector3d> w,
                              std::optional<Vector3d> wdot) {
  c.setOrientationReference(taskAt(c, key), R, w ? *w : Vector3d::Zero(), wdot ? *wdot : Vector3d::Zero());
}
template <class K>
void setTaskGainsK(Controller& c, const K& key, const VectorXd& kp, const VectorXd& kd) {
  const int i = taskAt(c, key);
  const int k = c.tasks()[i].rows();
  c.setTaskGains(i, gains(kp, k, "kp"), gains(kd, k, "kd"));
}
template <class K>
nb::dict supportInfoK(const Controller& c, const K& key) {
  const Support& s = c.supports()[supportAt(c, key)];
  nb::dict d;
  d["name"] = s.name;
  d["link"] = c.robot().links()[s.link].name;
  d["type"] = s.type == SupportType::Point ? "point" : "plane";
  d["point"] = s.point;
  d["rotation"] = s.R_link;
  d["mu"] = s.mu;
  d["f_min"] = s.f_min;
  d["half_size"] = nb::make_tuple(s.half_x, s.half_y);
  d["active"] = s.active;
  d["rows"] = s.rows();
  return d;
}

std::vector<std::string> bitNames(std::uint32_t v) {
  std::vector<std::string> n;
  for (const StatusName& s : kStatusNames)
    if (v & s.bit) n.push_back(s.name);
  return n;
}
}  // namespace

void bind_core(nb::module_& m) {
  {  // status.hpp's one table of names
    nb::list flags;
    for (const StatusName& s : kStatusNames) flags.append(nb::make_tuple(s.name, (int)s.bit));
    m.attr("STATUS_FLAGS") = nb::tuple(flags);
  }

  // --- issue 10: contact life cycle (contact_lifecycle.hpp) ------------------------------
  nb::enum_<ContactPhase>(m, "ContactPhase", "Phase of a contact's life cycle (contact_lifecycle.hpp).")
      .value("FREE", ContactPhase::Free)
      .value("APPROACHING", ContactPhase::Approaching)
      .value("TOUCHING", ContactPhase::Touching)
      .value("LOADED", ContactPhase::Loaded)
      .value("RELEASING", ContactPhase::Releasing)
      .value("LOST", ContactPhase::Lost);
  nb::class_<ContactLifecycle>(m, "ContactLifecycle", "Constants of a contact's life cycle (contact_lifecycle.hpp).")
      .def(nb::init<>())
      .def_rw("enabled", &ContactLifecycle::enabled)
      .def_rw("period", &ContactLifecycle::period)
      .def_rw("noise_variance", &ContactLifecycle::noise_variance)
      .def_rw("k_sigma", &ContactLifecycle::k_sigma)
      .def_rw("touch_speed_tol", &ContactLifecycle::touch_speed_tol)
      .def_rw("approach_gain", &ContactLifecycle::approach_gain)
      .def_rw("max_approach_speed", &ContactLifecycle::max_approach_speed)
      .def_rw("ramp_time", &ContactLifecycle::ramp_time)
      .def_rw("release_time", &ContactLifecycle::release_time)
      .def_rw("loss_fraction", &ContactLifecycle::loss_fraction)
      .def_rw("loss_speed", &ContactLifecycle::loss_speed)
      .def_rw("max_normal_speed", &ContactLifecycle::max_normal_speed)
      .def_rw("normal_damping", &ContactLifecycle::normal_damping)
      .def_rw("hold_time", &ContactLifecycle::hold_time)
      .def_rw("hold_speed", &ContactLifecycle::hold_speed)
      .def_rw("fast_loss_fraction", &ContactLifecycle::fast_loss_fraction)
      .def_rw("loss_confirm_speed", &ContactLifecycle::loss_confirm_speed)
      .def_rw("reapproach_speed", &ContactLifecycle::reapproach_speed)
      .def_rw("approach_timeout", &ContactLifecycle::approach_timeout)
      .def_rw("recontact_ramp_time", &ContactLifecycle::recontact_ramp_time)
      .def_rw("return_time", &ContactLifecycle::return_time)
      .def_prop_ro("touch_threshold", [](const ContactLifecycle& p) { return touchThreshold(p); },
                   "k_sigma sqrt(noise_variance) [N]");

  nb::class_<ContactHandle>(m, "ContactHandle", "Returned by add_*_contact; accepted where a contact name is.")
      .def_ro("id", &ContactHandle::id)
      .def("__repr__", [](const ContactHandle& h) { return handleRepr("Contact", h); });
  nb::class_<SupportHandle>(m, "SupportHandle", "Returned by add_*_support; accepted where a support name is.")
      .def_ro("id", &SupportHandle::id)
      .def("__repr__", [](const SupportHandle& h) { return handleRepr("Support", h); });
  nb::class_<TaskHandle>(m, "TaskHandle", "Returned by add_*_task; accepted where a task name is.")
      .def_ro("id", &TaskHandle::id)
      .def("__repr__", [](const TaskHandle& h) { return handleRepr("Task", h); });

  nb::class_<RobotModel>(m, "RobotModel",
                         "A robot loaded with Pinocchio's URDF/MJCF parsers (constant description).")
      .def_static("from_file", &loadRobot, "path"_a, "floating_base"_a = false, "actuated_joints"_a = nb::none(),
                  "mimic_as_independent"_a = false,
                  "Load a .urdf or MJCF (.xml/.mjcf) file. floating_base: a free-flyer root (URDF; an MJCF "
                  "root body with a free joint is floating anyway). actuated_joints: the joints with motors "
                  "(default: all but a free-flyer root); the torque has one entry per actuated DOF. URDF mimic "
                  "joints are refused unless mimic_as_independent (then loaded as independent joints, with a "
                  "warning naming them).")
      .def_prop_ro("nq", &RobotModel::nq)
      .def_prop_ro("nv", &RobotModel::nv)
      .def_prop_ro("na", &RobotModel::na, "number of actuated degrees of freedom (the torque's size)")
      .def_prop_ro("floating_base", &RobotModel::floatingBase)
      .def_prop_ro("actuated_dofs", &RobotModel::actuatedDofs, "velocity indices of the actuated DOF (torque order)")
      .def_prop_ro("unactuated_dofs", &RobotModel::unactuatedDofs)
      .def_prop_ro("warnings", &RobotModel::warnings)
      .def_prop_ro("total_mass", &RobotModel::totalMass)
      .def_prop_ro("continuous_joints", [](const RobotModel& r) {
        std::vector<std::string> n;
        for (const auto& j : r.joints()) if (j.continuous) n.push_back(j.name);
        return n;
      }, "one-DOF joints with two configuration entries (cos, sin)")
      .def_prop_ro("name", &RobotModel::name)
      .def_prop_ro("path", &RobotModel::path)
      .def_prop_ro("link_names", [](const RobotModel& r) {
        std::vector<std::string> n;
        for (const auto& l : r.links()) n.push_back(l.name);
        return n;
      })
      .def_prop_ro("joint_names", [](const RobotModel& r) {
        std::vector<std::string> n;
        for (const auto& j : r.joints()) n.push_back(j.name);
        return n;
      })
      .def("link_support", [](const RobotModel& r, const std::string& link) {
        return r.links()[r.linkIndex(link)].support;
      }, "link"_a, "Velocity indices of the joints that move a link.")
      .def_prop_ro("lower_limits", &RobotModel::lowerLimits)
      .def_prop_ro("upper_limits", &RobotModel::upperLimits)
      .def_prop_ro("armature", &RobotModel::armature)
      .def_prop_ro("effort_limit", &RobotModel::effortLimit,
                   "per velocity index: the file's torque limit (MJCF actuatorfrcrange, URDF effort); inf: none")
      .def_prop_ro("velocity_limit", &RobotModel::velocityLimit, "per velocity index: the file's speed limit; inf: none")
      .def("neutral", [](const RobotModel& r) { return neutralConfiguration(r); })
      .def("dynamics", [](const RobotModel& r, const RefV& q, const RefV& v) {
        checkState(r, q, v);
        RobotData d(r);
        if (!computeDynamics(r, d, q, v)) throw std::invalid_argument("A(q) is not positive definite");
        VectorXd g(r.nv());
        computeGravity(r, d, q, g);
        return nb::make_tuple(d.A, VectorXd(d.h - g), g);
      }, "q"_a, "v"_a, "(A with armature, b = C(q, v) v, g) at a state.")
      .def("point_kinematics", [](const RobotModel& r, const RefV& q, const RefV& v,
                                  const std::string& link, const Vector3d& point) {
        checkState(r, q, v);
        RobotData d(r);
        computeDynamics(r, d, q, v);
        MatrixXd J(3, r.nv());
        Vector3d p, vel, bias;
        pointKinematics(r, d, r.linkIndex(link), point, J, p, vel, bias);
        return nb::make_tuple(J, p, vel, bias);
      }, "q"_a, "v"_a, "link"_a, "point"_a,
           "(Jv 3xnv, world position, velocity, J_dot v) of a point given in the link frame.")
      .def("link_pose", [](const RobotModel& r, const RefV& q, const std::string& link) {
        VectorXd v = VectorXd::Zero(r.nv());
        checkState(r, q, v);
        RobotData d(r);
        computeDynamics(r, d, q, v);
        Matrix3d R;
        Vector3d p;
        linkPose(r, d, r.linkIndex(link), R, p);
        return nb::make_tuple(R, p);
      }, "q"_a, "link"_a, "(R, p) of a link frame in the world.")
      .def("angular_kinematics", [](const RobotModel& r, const RefV& q, const RefV& v,
                                    const std::string& link) {
        checkState(r, q, v);
        RobotData d(r);
        computeDynamics(r, d, q, v);
        MatrixXd J(3, r.nv());
        Vector3d w, bias;
        angularKinematics(r, d, r.linkIndex(link), J, w, bias);
        return nb::make_tuple(J, w, bias);
      }, "q"_a, "v"_a, "link"_a)
      .def("center_of_mass", [](const RobotModel& r, const RefV& q, const RefV& v) {
        checkState(r, q, v);
        RobotData d(r);
        computeDynamics(r, d, q, v);
        computeCenterOfMass(r, d);
        return nb::make_tuple(d.com, d.com_velocity, MatrixXd(d.Jcom), d.com_bias);
      }, "q"_a, "v"_a, "(c, c_dot, J_com 3xnv, J_com_dot v) of the whole robot's centre of mass.");

  static const ControllerOptions kDefaultOptions{};  // the keyword defaults: one place (controller.hpp)
  nb::class_<Controller>(m, "Controller",
                         "Multi-contact force control with null-space motion (Park & Khatib 2008); on a "
                         "floating base with rigid supports (docs/design/floating_base.md).")
      .def("__init__", [](Controller* self, std::shared_ptr<RobotModel> robot, int max_contact_rows,
                          int max_task_rows, const std::string& rank_strategy,
                          const std::string& task_rank_strategy, double contact_tolerance,
                          double task_tolerance, double max_effective_mass, double max_effective_inertia,
                          int max_support_rows, double max_joint_speed, double max_force_command,
                          double safe_stop_damping, int sensor_fault_cycles, int bad_state_hold_cycles) {
             ControllerOptions o;
             o.max_joint_speed = max_joint_speed;
             o.max_force_command = max_force_command;
             o.safe_stop_damping = safe_stop_damping;
             o.sensor_fault_cycles = sensor_fault_cycles;
             o.bad_state_hold_cycles = bad_state_hold_cycles;
             o.max_contact_rows = max_contact_rows;
             o.max_task_rows = max_task_rows;
             o.max_support_rows = max_support_rows;
             o.contact_rank_strategy = parseStrategy(rank_strategy);
             o.task_rank_strategy = parseStrategy(task_rank_strategy);
             o.contact_tolerance = contact_tolerance;
             o.task_tolerance = task_tolerance;
             o.max_effective_mass = max_effective_mass;
             o.max_effective_inertia = max_effective_inertia;
             new (self) Controller(robot, o);
           }, "robot"_a, "max_contact_rows"_a = kDefaultOptions.max_contact_rows,
           "max_task_rows"_a = kDefaultOptions.max_task_rows, "rank_strategy"_a = "damped",
           "task_rank_strategy"_a = "damped", "contact_tolerance"_a = kDefaultOptions.contact_tolerance,
           "task_tolerance"_a = kDefaultOptions.task_tolerance,
           "max_effective_mass"_a = kDefaultOptions.max_effective_mass,
           "max_effective_inertia"_a = kDefaultOptions.max_effective_inertia,
           "max_support_rows"_a = kDefaultOptions.max_support_rows,
           "max_joint_speed"_a = kDefaultOptions.max_joint_speed,
           "max_force_command"_a = kDefaultOptions.max_force_command,
           "safe_stop_damping"_a = kDefaultOptions.safe_stop_damping,
           "sensor_fault_cycles"_a = kDefaultOptions.sensor_fault_cycles,
           "bad_state_hold_cycles"_a = kDefaultOptions.bad_state_hold_cycles,
           "Options as ControllerOptions (controller.hpp), whose defaults these are.")
      .def_prop_ro("robot", [](const Controller& c) {
        return std::const_pointer_cast<RobotModel>(c.robotPtr());
      })
      .def("set_rank_strategy", [](Controller& c, const std::string& contact, const std::string& task) {
        c.setRankStrategy(parseStrategy(contact), parseStrategy(task));
      }, "contact"_a, "task"_a = "damped")
      // contacts
      .def("add_point_contact", [](Controller& c, const std::string& name, const std::string& link,
                                   const Vector3d& point, const Vector3d& normal) {
        return c.addContact(name, ContactType::Point, link, point, normal);
      }, "name"_a, "link"_a, "point"_a, "normal"_a,
           "Point contact: 1 row n^T J_v. point in the link frame, normal (world) from the robot into the environment.")
      .def("add_line_contact", [](Controller& c, const std::string& name, const std::string& link,
                                  const Vector3d& point, const Vector3d& normal, const Vector3d& axis) {
        return c.addContact(name, ContactType::Line, link, point, normal, axis);
      }, "name"_a, "link"_a, "point"_a, "normal"_a, "axis"_a,
           "Line contact: normal row + a moment row about `axis` (world, orthogonal to the normal).")
      .def("add_plane_contact", [](Controller& c, const std::string& name, const std::string& link,
                                   const Vector3d& point, const Vector3d& normal, const Vector3d& axis1,
                                   const Vector3d& axis2) {
        return c.addContact(name, ContactType::Plane, link, point, normal, axis1, axis2);
      }, "name"_a, "link"_a, "point"_a, "normal"_a, "axis1"_a, "axis2"_a,
           "Plane contact: normal row + moment rows about axis1 and axis2.")
      .def("remove_contact", [](Controller& c, const std::string& n) { c.removeContact(n); }, "name"_a)
      .def("remove_contact", [](Controller& c, const ContactHandle& h) {
        c.removeContact(c.contacts()[c.contactIndex(h)].name); }, "handle"_a)
      .def("set_contact_active", [](Controller& c, const std::string& n, bool a) { c.setContactActive(n, a); },
           "name"_a, "active"_a)
      .def("set_contact_active", [](Controller& c, const ContactHandle& h, bool a) {
        c.setContactActive(c.contacts()[c.contactIndex(h)].name, a); }, "handle"_a, "active"_a)
      .def("set_contact_geometry", &setContactGeometryK<std::string>, "name"_a, "point"_a, "normal"_a,
           "axis1"_a = nb::none(), "axis2"_a = nb::none(),
           "Move a (sliding) contact: point in the link frame, normal and axes in the world.")
      .def("set_contact_geometry", &setContactGeometryK<ContactHandle>, "handle"_a, "point"_a, "normal"_a,
           "axis1"_a = nb::none(), "axis2"_a = nb::none())
      .def("update_contact_geometry", [](Controller& c, const std::string& n, const Vector3d& point,
                                         const Vector3d& normal) {
        return c.updateContactGeometry(contactAt(c, n), point, normal);
      }, "name"_a, "point"_a, "normal"_a,
           "The servo loop's geometry update: never raises on the geometry (a bad one keeps the previous and "
           "flags the next update INPUT_OUT_OF_RANGE); the axes follow the normal. Returns that flag.")
      .def("set_force_controller", &setForceControllerK<std::string>, "contact"_a, "row"_a, "controller"_a)
      .def("set_force_controller", &setForceControllerK<ContactHandle>, "contact"_a, "row"_a, "controller"_a)
      .def("force_controller", &forceControllerK<std::string>, "contact"_a, "row"_a)
      .def("force_controller", &forceControllerK<ContactHandle>, "contact"_a, "row"_a)
      .def_prop_ro("contact_names", [](const Controller& c) {
        std::vector<std::string> n;
        for (const auto& k : c.contacts()) n.push_back(k.name);
        return n;
      })
      .def_prop_ro("contact_rows", [](const Controller& c) {
        std::vector<std::pair<std::string, int>> rows;
        for (const auto& k : c.contacts())
          if (k.active)
            for (int j = 0; j < k.rows(); ++j) rows.emplace_back(k.name, j);
        return rows;
      }, "(contact name, row) of every active contact row, in J_c order.")
      .def("contact_info", &contactInfoK<std::string>, "name"_a)
      .def("contact_info", &contactInfoK<ContactHandle>, "handle"_a)
      // supports
      .def("add_plane_support", [](Controller& c, const std::string& name, const std::string& link,
                                   const Vector3d& point, std::optional<MatrixXd> R, double mu,
                                   std::pair<double, double> half_size, double f_min) {
        return c.addSupport(name, SupportType::Plane, link, point, rotationOrIdentity(R), mu, half_size.first,
                            half_size.second, f_min);
      }, "name"_a, "link"_a, "point"_a, "rotation"_a = nb::none(), "mu"_a = Support().mu,
           "half_size"_a = std::pair<double, double>(Support().half_x, Support().half_y), "f_min"_a = Support().f_min,
           "Rigid plane support (a foot sole, 6 rows): point and rotation (columns x, y in the sole, z the "
           "normal into the robot; default identity) in the link frame, friction mu, the sole's half sizes "
           "(X, Y) [m] for the centre-of-pressure check, smallest normal force f_min [N].")
      .def("add_point_support", [](Controller& c, const std::string& name, const std::string& link,
                                   const Vector3d& point, std::optional<MatrixXd> R, double mu, double f_min) {
        return c.addSupport(name, SupportType::Point, link, point, rotationOrIdentity(R), mu, 0.0, 0.0, f_min);
      }, "name"_a, "link"_a, "point"_a, "rotation"_a = nb::none(), "mu"_a = Support().mu, "f_min"_a = Support().f_min,
           "Rigid point support (3 rows, forces only); rotation's z column is the normal into the robot.")
      .def("remove_support", [](Controller& c, const std::string& n) { c.removeSupport(n); }, "name"_a)
      .def("remove_support", [](Controller& c, const SupportHandle& h) {
        c.removeSupport(c.supports()[c.supportIndex(h)].name); }, "handle"_a)
      .def("set_support_active", [](Controller& c, const std::string& n, bool a) { c.setSupportActive(n, a); },
           "name"_a, "active"_a)
      .def("set_support_active", [](Controller& c, const SupportHandle& h, bool a) {
        c.setSupportActive(c.supports()[c.supportIndex(h)].name, a); }, "handle"_a, "active"_a)
      .def("support_info", &supportInfoK<std::string>, "name"_a)
      .def("support_info", &supportInfoK<SupportHandle>, "handle"_a)
      .def_prop_ro("support_names", [](const Controller& c) {
        std::vector<std::string> n;
        for (const auto& k : c.supports()) n.push_back(k.name);
        return n;
      })
      .def_prop_ro("support_rows", [](const Controller& c) {
        static const char* names[6] = {"f_x", "f_y", "f_z", "m_x", "m_y", "m_z"};
        std::vector<std::pair<std::string, std::string>> rows;
        for (const auto& k : c.supports())
          if (k.active)
            for (int j = 0; j < k.rows(); ++j) rows.emplace_back(k.name, names[j]);
        return rows;
      }, "(support name, component) of every active support row, in J_s order (support frames).")
      .def("check_supports", [](Controller& c, const RefV& q) { c.checkSupports(q); }, "q"_a,
           "Raise ValueError naming the supports when they do not restrain the base at q.")
      .def("set_internal_force_mode", [](Controller& c, const std::string& mode) {
        c.setInternalForceMode(parseInternalMode(mode)); }, "mode"_a,
           "'least_tangential' (default), 'minimum_torque' or 'commanded' (set_internal_force_target).")
      .def_prop_ro("internal_force_mode", [](const Controller& c) { return internalModeName(c.internalForceMode()); })
      .def("set_internal_force_target", [](Controller& c, const VectorXd& f) { c.setInternalForceTarget(f); },
           "f_target"_a, "Support forces (one per active support row) whose internal part is realised ('commanded').")
      // tasks
      .def("add_joint_task", [](Controller& c, const std::string& name,
                                const std::vector<std::string>& joints, const VectorXd& kp,
                                const VectorXd& kd) {
        const int k = static_cast<int>(joints.size());
        return c.addJointTask(name, joints, gains(kp, k, "kp"), gains(kd, k, "kd"));
      }, "name"_a, "joints"_a, "kp"_a, "kd"_a)
      .def("add_point_task", [](Controller& c, const std::string& name, const std::string& link,
                                const Vector3d& point, const MatrixXd& axes, const VectorXd& kp,
                                const VectorXd& kd) {
        const int k = static_cast<int>(axes.rows());
        return c.addPointTask(name, link, point, axesFromRows(axes), gains(kp, k, "kp"), gains(kd, k, "kd"));
      }, "name"_a, "link"_a, "point"_a, "axes"_a, "kp"_a, "kd"_a,
           "Position of a point (link frame) along world axes (a (k, 3) array).")
      .def("add_orientation_task", [](Controller& c, const std::string& name, const std::string& link,
                                      const VectorXd& kp, const VectorXd& kd) {
        return c.addOrientationTask(name, link, gains(kp, 3, "kp"), gains(kd, 3, "kd"));
      }, "name"_a, "link"_a, "kp"_a, "kd"_a)
      .def("add_com_task", [](Controller& c, const std::string& name, const MatrixXd& axes, const VectorXd& kp,
                              const VectorXd& kd) {
        const int k = static_cast<int>(axes.rows());
        return c.addCenterOfMassTask(name, axesFromRows(axes), gains(kp, k, "kp"), gains(kd, k, "kd"));
      }, "name"_a, "axes"_a, "kp"_a, "kd"_a, "The robot's centre of mass along world axes (a (k, 3) array).")
      .def("remove_task", [](Controller& c, const std::string& n) { c.removeTask(n); }, "name"_a)
      .def("remove_task", [](Controller& c, const TaskHandle& h) { c.removeTask(c.tasks()[c.taskIndex(h)].name); },
           "handle"_a)
      .def("set_task_active", [](Controller& c, const std::string& n, bool a) { c.setTaskActive(n, a); },
           "name"_a, "active"_a)
      .def("set_task_active", [](Controller& c, const TaskHandle& h, bool a) {
        c.setTaskActive(c.tasks()[c.taskIndex(h)].name, a); }, "handle"_a, "active"_a)
      .def("set_task_reference", &setTaskReferenceK<std::string>, "name"_a, "x"_a, "xdot"_a = nb::none(),
           "xddot"_a = nb::none())
      .def("set_task_reference", &setTaskReferenceK<TaskHandle>, "handle"_a, "x"_a, "xdot"_a = nb::none(),
           "xddot"_a = nb::none())
      .def("set_orientation_reference", &setOrientationReferenceK<std::string>, "name"_a, "R"_a,
           "omega"_a = nb::none(), "omega_dot"_a = nb::none())
      .def("set_orientation_reference", &setOrientationReferenceK<TaskHandle>, "handle"_a, "R"_a,
           "omega"_a = nb::none(), "omega_dot"_a = nb::none())
      .def("update_task_reference", [](Controller& c, const std::string& n, const VectorXd& x,
                                       const VectorXd& xdot, const VectorXd& xddot) {
        return c.updateTaskReference(taskAt(c, n), x, xdot, xddot);
      }, "name"_a, "x"_a, "xdot"_a, "xddot"_a,
           "The servo loop's reference update: never raises on the values (a bad one keeps the previous and "
           "flags the next update NON_FINITE_COMMAND). Returns that flag.")
      .def("update_orientation_reference", [](Controller& c, const std::string& n, const Matrix3d& R,
                                              const Vector3d& w, const Vector3d& wdot) {
        return c.updateOrientationReference(taskAt(c, n), R, w, wdot);
      }, "name"_a, "R"_a, "omega"_a, "omega_dot"_a, "As update_task_reference, for an orientation task.")
      .def("set_task_gains", &setTaskGainsK<std::string>, "name"_a, "kp"_a, "kd"_a)
      .def("set_task_gains", &setTaskGainsK<TaskHandle>, "handle"_a, "kp"_a, "kd"_a)
      .def_prop_ro("task_names", [](const Controller& c) {
        std::vector<std::string> n;
        for (const auto& t : c.tasks()) n.push_back(t.name);
        return n;
      })
      .def_prop_ro("task_rows", [](const Controller& c) {
        std::vector<std::pair<std::string, int>> rows;
        for (const auto& t : c.tasks())
          if (t.active)
            for (int j = 0; j < t.rows(); ++j) rows.emplace_back(t.name, j);
        return rows;
      })
      .def("set_posture", &Controller::setPosture, "q"_a, "kp"_a, "kd"_a,
           "Lowest-priority posture: N_{c,m}^T (A q_ddot_p + h) with q_ddot_p = kp (q_p - q) - kd q_dot, in "
           "the null space of contacts and tasks (defaults: kp = 0, kd = 10 1/s); its h holds the DOF no "
           "contact and no task controls against gravity.")
      .def_prop_ro("posture", [](const Controller& c) { return c.posture(); }, "the posture reference q_p (nq)")
      .def_prop_ro("posture_gains", [](const Controller& c) {
        return nb::make_tuple(c.postureKp(), c.postureKd());
      })
      // per cycle
      .def("update", [](Controller& c, const RefV& q, const RefV& qd, const RefV& fm, const RefV& fd) {
        checkCycle(c, q, qd, fm, fd, "f_measured", "f_desired");
        nb::gil_scoped_release release;  // pure C++ from here: other threads run meanwhile
        return c.update(q, qd, fm, fd);
      }, "q"_a, "qdot"_a, "f_measured"_a, "f_desired"_a,
           "One servo cycle with the force controllers; returns the status bits. Torque: .tau")
      .def("update_into", [](Controller& c, const RefV& q, const RefV& qd, const RefV& fm,
                             const RefV& fd, Eigen::Ref<VectorXd> out) {
        checkCycle(c, q, qd, fm, fd, "f_measured", "f_desired");
        if (out.size() != c.torque().size())
          throw std::invalid_argument("out has " + std::to_string(out.size()) + " values, expected n_a = " +
                                      std::to_string(c.torque().size()));
        nb::gil_scoped_release release;
        const auto s = c.update(q, qd, fm, fd);
        out = c.torque();
        return s;
      }, "q"_a, "qdot"_a, "f_measured"_a, "f_desired"_a, "out"_a.noconvert(),
           "update() writing the torque (n_a values) into a preallocated float64 array.")
      .def("time_update", [](Controller& c, const RefV& q, const RefV& qd, const RefV& fm,
                             const RefV& fd, int iterations) {
        checkCycle(c, q, qd, fm, fd, "f_measured", "f_desired");
        if (iterations < 1) throw std::invalid_argument("iterations must be >= 1");
        nb::gil_scoped_release release;
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < iterations; ++i) c.update(q, qd, fm, fd);
        const auto t1 = std::chrono::steady_clock::now();
        return std::chrono::duration<double>(t1 - t0).count() / iterations;
      }, "q"_a, "qdot"_a, "f_measured"_a, "f_desired"_a, "iterations"_a,
           "Mean seconds per update() over a loop run inside C++ (for measuring the binding's overhead).")
      .def("compute_torques", [](Controller& c, const RefV& q, const RefV& qd, const RefV& fs, const RefV& fh) {
        checkCycle(c, q, qd, fs, fh, "f_star", "f_hat");
        nb::gil_scoped_release release;
        return c.computeTorques(q, qd, fs, fh);
      }, "q"_a, "qdot"_a, "f_star"_a, "f_hat"_a,
           "The control law with given f_c^* and f_c_hat (one per contact row); returns status bits.")
      .def_prop_ro("status", [](const Controller& c) { return c.data().status; })
      .def_prop_ro("tau", [](const Controller& c) { return c.data().tau; },
                   "the actuated torques (n_a values, robot.actuated_dofs order; = Gamma on an all-actuated robot)")
      .def_prop_ro("Gamma", [](const Controller& c) { return c.data().Gamma; },
                   "the generalized force (nv): eq. 25 + posture")
      .def_prop_ro("tau_posture", [](const Controller& c) { return c.data().tau_posture; },
                   "the posture part of Gamma (nv)")
      .def_prop_ro("A", [](const Controller& c) { return c.data().robot.A; })
      .def_prop_ro("h", [](const Controller& c) { return c.data().robot.h; }, "b + g")
      .def_prop_ro("P", [](const Controller& c) { return supportConsistentInverseInertia(c.data()); },
                   "P = N_s A^-1 (A^-1 without supports)")
      .def_prop_ro("Jc", [](const Controller& c) {
        const auto& s = c.data().contact; return MatrixXd(s.Jc.topRows(s.m)); })
      .def_prop_ro("Jc_dot_qdot", [](const Controller& c) {
        const auto& s = c.data().contact; return VectorXd(s.Jc_dot_qdot.head(s.m)); })
      .def_prop_ro("contact_velocity", [](const Controller& c) {
        const auto& s = c.data().contact; return VectorXd(s.velocity.head(s.m)); })
      .def_prop_ro("Lambda_c_inv", [](const Controller& c) {
        const auto& s = c.data().contact; return MatrixXd(s.Lambda_inv.topLeftCorner(s.m, s.m)); })
      .def_prop_ro("Lambda_c", [](const Controller& c) {
        const auto& s = c.data().contact; return MatrixXd(s.Lambda.topLeftCorner(s.m, s.m)); })
      .def_prop_ro("Jbar_c", [](const Controller& c) { return contactJbar(c.data()); },
                   "Jbar_c = P J_c^T Lambda_c (eq. 7, transposed; P = A^-1 without supports)")
      .def_prop_ro("Nc_T", [](const Controller& c) { return contactNullSpaceT(c.data()); },
                   "N_c^T = I - J_c^T Jbar_c^T (eq. 8)")
      .def_prop_ro("mu_c", [](const Controller& c) { return contactBiasForces(c.model(), c.data()).mu; })
      .def_prop_ro("p_c", [](const Controller& c) { return contactBiasForces(c.model(), c.data()).p; })
      .def_prop_ro("f_star", [](const Controller& c) {
        const auto& s = c.data().contact; return VectorXd(s.f_star.head(s.m)); })
      .def_prop_ro("f_hat", [](const Controller& c) {
        const auto& s = c.data().contact; return VectorXd(s.f_hat.head(s.m)); })
      .def_prop_ro("F_c", [](const Controller& c) {
        const auto& s = c.data().contact; return VectorXd(s.F.head(s.m)); })
      .def_prop_ro("Jm", [](const Controller& c) {
        const auto& s = c.data().motion; return MatrixXd(s.Jm.topRows(s.k)); })
      .def_prop_ro("Jm_dot_qdot", [](const Controller& c) {
        const auto& s = c.data().motion; return VectorXd(s.Jm_dot_qdot.head(s.k)); })
      .def_prop_ro("Lambda_mc_inv", [](const Controller& c) {
        const auto& s = c.data().motion; return MatrixXd(s.Lambda_inv.topLeftCorner(s.k, s.k)); })
      .def_prop_ro("Lambda_mc", [](const Controller& c) {
        const auto& s = c.data().motion; return MatrixXd(s.Lambda.topLeftCorner(s.k, s.k)); })
      .def_prop_ro("Jbar_mc", [](const Controller& c) { return motionJbar(c.data()); },
                   "Jbar_mc = P J_m^T Lambda_mc (eq. 20, transposed)")
      .def_prop_ro("mu_mc", [](const Controller& c) { return motionBiasForces(c.model(), c.data()).mu; })
      .def_prop_ro("p_mc", [](const Controller& c) { return motionBiasForces(c.model(), c.data()).p; })
      .def_prop_ro("f_m_star", [](const Controller& c) {
        const auto& s = c.data().motion; return VectorXd(s.f_star.head(s.k)); })
      .def_prop_ro("task_error", [](const Controller& c) {
        const auto& s = c.data().motion; return VectorXd(s.error.head(s.k)); })
      .def_prop_ro("F_m", [](const Controller& c) {
        const auto& s = c.data().motion; return VectorXd(s.F.head(s.k)); })
      .def_prop_ro("contact_report", [](const Controller& c) { return reportDict(c.data().contact.report); })
      .def_prop_ro("task_report", [](const Controller& c) { return reportDict(c.data().motion.report); })
      // supports, per cycle
      .def_prop_ro("Js", [](const Controller& c) {
        const auto& s = c.data().support; return MatrixXd(s.Js.topRows(s.m)); })
      .def_prop_ro("Js_dot_qdot", [](const Controller& c) {
        const auto& s = c.data().support; return VectorXd(s.bias.head(s.m)); })
      .def_prop_ro("support_velocity", [](const Controller& c) {
        const auto& s = c.data().support; return VectorXd(s.velocity.head(s.m)); })
      .def_prop_ro("Lambda_s", [](const Controller& c) {
        const auto& s = c.data().support; return MatrixXd(s.Lambda.topLeftCorner(s.m, s.m)); })
      .def_prop_ro("support_report", [](const Controller& c) { return reportDict(c.data().support.report); })
      .def_prop_ro("support_forces", [](const Controller& c) {
        const auto& a = c.data().actuation; return VectorXd(a.f.head(a.m)); },
                   "predicted f_s (support frames, the wrench the robot applies), with f_c = f_c_hat acting")
      .def_prop_ro("internal_forces", [](const Controller& c) {
        const auto& a = c.data().actuation; return VectorXd(a.lambda.head(a.m)); },
                   "lambda: f_s - f_s(Gamma); S^T tau = Gamma + J_s^T lambda")
      .def_prop_ro("internal_force_basis", [](const Controller& c) { return internalForceBasis(c.data()); },
                   "orthonormal basis of the internal forces (m_s x (m_s - n_u))")
      .def_prop_ro("base_restrained", [](const Controller& c) { return c.data().actuation.restrained; })
      .def_prop_ro("support_wrenches", [](const Controller& c) {
        nb::list out;
        const auto& sup = c.supports();
        const auto& w = c.data().actuation.wrenches;
        for (size_t i = 0; i < sup.size() && i < w.size(); ++i) {
          if (!sup[i].active) continue;
          nb::dict d;
          d["name"] = sup[i].name;
          d["normal_force"] = w[i].normal_force;
          d["tangential_force"] = w[i].tangential_force;
          d["friction_ratio"] = w[i].friction_ratio;
          d["cop"] = nb::make_tuple(w[i].cop_x, w[i].cop_y);
          d["yaw_moment"] = w[i].yaw_moment;
          d["yaw_bounds"] = nb::make_tuple(w[i].yaw_min, w[i].yaw_max);
          d["violations"] = w[i].violations;
          d["violated"] = bitNames(w[i].violations);
          out.append(d);
        }
        return out;
      }, "per active support: normal force, friction ratio |f_t| / (mu f_n), centre of pressure, yaw "
         "moment and its bounds, violated checks.")
      // --- issue 10: contact life cycle, torque limits, safe stop ---------------------------
      .def("_set_contact_lifecycle", [](Controller& c, const std::string& n, const ContactLifecycle& p) {
        c.setContactLifecycle(n, p); }, "contact"_a, "params"_a)
      .def("contact_lifecycle", [](const Controller& c, const std::string& n) {
        return c.contacts()[c.contactIndex(n)].lifecycle; }, "contact"_a)
      .def("approach", [](Controller& c, const std::string& n, double v) { c.approach(n, v); }, "contact"_a,
           "speed"_a, "Guarded move along the contact normal at `speed` [m/s] until a touch is detected.")
      .def("release", [](Controller& c, const std::string& n) { c.release(n); }, "contact"_a,
           "Ramp the force to 0, then the row leaves the contact space (free).")
      .def("contact_phase", [](const Controller& c, const std::string& n) { return c.contactPhase(n); },
           "contact"_a)
      .def("contact_command_share", [](const Controller& c, const std::string& n) { return c.contactCommandShare(n); },
           "contact"_a, "The share of the row's force-control command applied this cycle (1, or a re-contact's ramp).")
      .def("set_torque_limits", [](Controller& c, const VectorXd& l) { c.setTorqueLimits(l); }, "limits"_a,
           "|tau| limits per actuated DOF (n_a values, > 0; inf: none). Default: the robot file's (robot.effort_limit).")
      // --- joint friction compensation (joint_friction.hpp) ---
      .def("set_joint_friction", &Controller::setJointFriction, "friction"_a,
           "compensate the joints' friction with a JointFrictionModel (identified: multicontact.friction_id)")
      .def("clear_joint_friction", &Controller::clearJointFriction)
      .def_prop_ro("joint_friction_on", &Controller::jointFrictionOn)
      .def_prop_ro("joint_friction", &Controller::jointFriction)
      .def_prop_ro("friction_torque", [](const Controller& c) { return c.data().tau_friction; },
                   "the compensation added to tau in the last cycle (n_a)")
      // --- tangential friction compensation (tangential_friction.hpp) ---
      .def("set_tangential_friction", &Controller::setTangentialFriction, "friction"_a,
           "compensate the contacts' tangential friction with J_p^T f_t (a TangentialFrictionModel)")
      .def("clear_tangential_friction", &Controller::clearTangentialFriction)
      .def_prop_ro("tangential_friction_on", &Controller::tangentialFrictionOn)
      .def_prop_ro("tangential_friction", &Controller::tangentialFriction)
      .def("set_tangential_force", [](Controller& c, const std::string& n, const Vector3d& f) {
        c.setTangentialForce(c.contactIndex(n), f); }, "contact"_a, "f_t"_a,
           "per cycle: the contact's measured tangential force (world, the force the robot applies, as f_c)")
      .def("tangential_state", [](const Controller& c, const std::string& n) {
        const TangentialFrictionState& t = c.tangentialState(c.contactIndex(n));
        nb::dict d;
        d["measured"] = Vector3d(t.measured);
        d["mu"] = t.mu.mu;
        d["samples"] = t.mu.samples;
        d["applied"] = Vector3d(t.applied);
        return d;
      }, "contact"_a, "the input, the friction coefficient estimate (mu, samples) and the f_t compensated last cycle")
      .def_prop_ro("tangential_torque", [](const Controller& c) { return c.data().tau_tangential; },
                   "the tangential friction compensation J_p^T f_t added to tau in the last cycle (n_a)")
      .def("use_model_torque_limits", &Controller::useModelTorqueLimits,
           "Limit |tau| by the robot file's effort limits (MJCF actuatorfrcrange, URDF effort; inf where none).")
      .def_prop_ro("torque_limits", [](const Controller& c) { return c.torqueLimits(); })
      .def_prop_ro("torque_scaling", [](const Controller& c) {
        const TorqueScaling& s = c.data().scaling;
        nb::dict d;
        d["contact"] = s.contact;
        d["task"] = s.task;
        d["posture"] = s.posture;
        d["clipped"] = s.clipped;
        return d;
      }, "the factors the torque limits applied in the last cycle")
      .def("request_safe_stop", &Controller::requestSafeStop, "Enter the safe stop (latched): gravity held, damping only.")
      .def("clear_safe_stop", &Controller::clearSafeStop, "Leave the safe stop; force controllers restart.")
      .def_prop_ro("safe_stop", &Controller::safeStop)
      .def_prop_ro("safe_stop_reason", [](const Controller& c) {
        std::vector<std::string> n;
        const auto r = c.data().safe_stop_reason;
        if (r & kSafeStopRequested) n.push_back("requested");
        if (r & kSafeStopHoldFailed) n.push_back("hold_failed");
        if (r & kSafeStopSensorFault) n.push_back("sensor_fault");
        if (r & kSafeStopApproachFailed) n.push_back("approach_failed");
        return n;
      });
}

// Contacts (seed paper eq. 1-2, Fig. 4). A contact on a link contributes rows to the
// contact Jacobian J_c:
//   point contact: n^T J_v(p)                      (1 row, a normal force)
//   line contact : + m1^T J_w                      (2 rows, + a moment about m1)
//   plane contact: + m1^T J_w, m2^T J_w            (3 rows, + moments about m1, m2)
// p is given in the link frame, n and the moment axes m1, m2 in the world frame; both may
// change every cycle (sliding contacts). Sign convention: n points from the robot into
// the environment, so f_c > 0 is the robot pushing (eq. 3: A q_ddot + b + g + J_c^T f_c = Gamma).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "multicontact/contact_lifecycle.hpp"
#include "multicontact/force_control/force_controller.hpp"
#include "multicontact/robot_model.hpp"

namespace multicontact {

enum class ContactType { Point = 1, Line = 2, Plane = 3 };  // value = number of rows

/// The constant description of a contact (ControllerModel::contacts). Its geometry here is
/// the one it was added with; the current geometry, which a sliding contact changes every
/// cycle, and the contact's force controllers are per-cycle state (ContactState, in
/// ControllerData::contacts).
struct Contact {
  std::string name;
  int id = -1;                         ///< handle (unique in its controller)
  ContactType type = ContactType::Point;
  int link = -1;                       ///< index into RobotModel::links()
  Vector3d point = Vector3d::Zero();   ///< contact point in the link frame [m], as added
  Vector3d normal = Vector3d::UnitZ(); ///< unit normal, world frame, robot -> environment, as added
  Vector3d axis1 = Vector3d::UnitX();  ///< moment axis (line, plane), world, orthogonal to n, as added
  Vector3d axis2 = Vector3d::UnitY();  ///< second moment axis (plane), world, as added
  bool active = true;
  /// Make / load / release / lose this contact per cycle (contact_lifecycle.hpp); off: its
  /// rows are in the contact space whenever it is active (the paper's set-up).
  ContactLifecycle lifecycle;

  int rows() const { return static_cast<int>(type); }
};

/// A contact's per-cycle state (one per model contact, same order): its current geometry
/// (point in the link frame, normal and moment axes in the world frame; set every cycle on
/// a sliding contact) and its force controllers (observers with their own state).
struct ContactState {
  ContactState() = default;
  explicit ContactState(const Contact& c)
      : point(c.point), normal(c.normal), axis1(c.axis1), axis2(c.axis2) {}
  Vector3d point = Vector3d::Zero();
  Vector3d normal = Vector3d::UnitZ();
  Vector3d axis1 = Vector3d::UnitX();
  Vector3d axis2 = Vector3d::UnitY();
  /// One force controller per row (section 3); null: the row takes f_c^* as an input.
  std::array<std::shared_ptr<ForceController>, 3> force;
  /// Reset the force controllers with the next measurement (new controller, contact
  /// switched on).
  bool needs_reset = true;
  /// The life cycle's phase, timers and ramp (Contact::lifecycle.enabled only).
  LifecycleState life;
  /// Consecutive cycles in which a force controller of this contact reported a SensorFault.
  int sensor_fault_cycles = 0;
};

/// Whether a contact's rows are in the contact space this cycle: active, and with a life
/// cycle in the touching, loaded or releasing phase.
inline bool inContactSpace(const Contact& c, const ContactState& s) {
  return c.active && (!c.lifecycle.enabled || inContactSpace(s.life.phase));
}

/// Normalise and check a contact's geometry; throws std::invalid_argument naming the
/// contact and the problem (non-finite values, zero normal, moment axis not orthogonal to
/// the normal or to the other axis). Axes are normalised in place.
void validateContactGeometry(const std::string& name, ContactType type, Vector3d& point,
                             Vector3d& normal, Vector3d& axis1, Vector3d& axis2);

/// Section 2.4 at set-up: the active rows must not exceed the robot's DOF, and for every
/// link L, the rows on links moved only by L's supporting joints must not exceed their
/// number (e.g. one row at most on the PUMA's first link). Throws std::invalid_argument.
void checkControllability(const RobotModel& model, const std::vector<Contact>& contacts);

/// True when every joint that moves link a also moves link b: rows on a can then only be produced by
/// b's supporting joints (Hall's condition on the kinematic tree, the set-up checks of section 2.4).
bool movedOnlyByJointsOf(const RobotModel& model, int link_a, int link_b);

/// Total rows of the active contacts.
int activeRows(const std::vector<Contact>& contacts);

/// Rows in the contact space (inContactSpace) this cycle.
int contactSpaceRows(const std::vector<Contact>& contacts, const std::vector<ContactState>& states);

/// Eq. 1-2: stack the rows of the contacts in the contact space (inContactSpace) into Jc (first m rows, row-major), the
/// bias J_c_dot q_dot and the row velocities J_c q_dot. Each row touches only the
/// contact link's support columns. (The normal's own rate is not modelled: n is taken as
/// constant within a cycle.) The geometry is the current one, `states` (one per contact).
/// `angular` gets 1 for moment rows and 0 for force rows.
void contactJacobian(const RobotModel& model, const RobotData& data,
                     const std::vector<Contact>& contacts, const std::vector<ContactState>& states,
                     RowMatrixXd& Jc,
                     Eigen::Ref<VectorXd> bias, Eigen::Ref<VectorXd> velocity,
                     Eigen::Ref<VectorXd> angular);

}  // namespace multicontact

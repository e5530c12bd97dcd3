// Motion tasks (seed paper eq. 17): rows of J_m, controlled in the dynamically consistent
// null space of the contact forces (eq. 16-25). Each task's command is PD tracking with
// feed-forward acceleration, f_m^* = x_ddot_d + Kp (x_d - x) + Kd (x_dot_d - x_dot).
//   Joint       : selected one-DOF joints, x = q_j (continuous joints: the angle
//                 atan2(sin, cos), the error wrapped to (-pi, pi])
//   Point       : a point on a link along chosen world axes a_j, x_j = a_j^T p
//   Orientation : a link's orientation (3 rows), error = log(R_d R^T) in the world frame
//   CenterOfMass: the robot's centre of mass along chosen world axes, x_j = a_j^T c
// The task (what, gains) is a constant description; its reference (x_d, x_dot_d, x_ddot_d,
// R_d) is per-cycle input, kept apart in TaskReference (ControllerData).
#pragma once

#include <string>
#include <vector>

#include "multicontact/robot_model.hpp"

namespace multicontact {

enum class TaskType { Joint = 0, Point = 1, Orientation = 2, CenterOfMass = 3 };

/// The constant description of a motion task.
struct MotionTask {
  std::string name;
  int id = -1;                   ///< handle (unique in its controller)
  TaskType type = TaskType::Joint;
  bool active = true;
  std::vector<int> joints;       ///< Joint: indices into RobotModel::joints()
  int link = -1;                 ///< Point, Orientation: index into RobotModel::links()
  Vector3d point = Vector3d::Zero();  ///< Point: in the link frame
  Matrix3Xd axes;                ///< Point, CenterOfMass: unit world axes, one column per row
  VectorXd kp, kd;               ///< per-row gains [1/s^2], [1/s]

  int rows() const;
};

/// A task's reference, per row (Joint, Point, CenterOfMass: positions; Orientation: angular
/// velocity / acceleration and R_d).
struct TaskReference {
  VectorXd x_d, xdot_d, xddot_d;
  Matrix3d R_d = Matrix3d::Identity();  ///< Orientation: desired world orientation
  /// false until a reference is set: the first cycle then takes the task's current value
  /// (x_d = x or R_d = R, zero velocity and acceleration), so that an unset task holds
  /// where it is instead of tracking the world origin.
  bool set = false;
  /// the reference is that held value, not one the caller set: a task switched on again holds
  /// where it is then, instead of stepping back to where it was at its first cycle
  bool held = false;
};

/// Check a task against its robot (sizes, finite gains, unit axes); throws
/// std::invalid_argument naming the task.
void validateMotionTask(const RobotModel& model, MotionTask& task);

/// A zero reference of the task's size (R_d = identity).
TaskReference zeroReference(const MotionTask& task);

int activeTaskRows(const std::vector<MotionTask>& tasks);

/// Stack the active tasks: J_m (first k rows, row-major), J_m_dot q_dot, f_m^*, the
/// tracking error e (x_d - x; orientation: log(R_d R^T)), and `angular` = 1 for rows
/// whose effective mass is an inertia (orientation and joint rows), 0 for point and CoM rows.
/// refs[i] is tasks[i]'s reference. CenterOfMass tasks read data.com, data.Jcom (call
/// computeCenterOfMass first).
void motionTaskRows(const RobotModel& model, const RobotData& data,
                    const std::vector<MotionTask>& tasks, const std::vector<TaskReference>& refs,
                    RowMatrixXd& Jm, Eigen::Ref<VectorXd> bias, Eigen::Ref<VectorXd> fstar,
                    Eigen::Ref<VectorXd> error, Eigen::Ref<VectorXd> angular);

/// ref = the task's current value at the state of the last computeDynamics (CoM tasks: call
/// computeCenterOfMass first), zero velocity and acceleration; ref.set = true. Allocation-free.
void holdCurrentValue(const RobotModel& model, const RobotData& data, const MotionTask& task,
                      TaskReference& ref);

/// Rotation vector of R (the SO(3) logarithm), well defined up to and including pi.
Vector3d logSO3(const Matrix3d& R);

}  // namespace multicontact

#include "multicontact/motion_tasks.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace multicontact {

int MotionTask::rows() const {
  switch (type) {
    case TaskType::Joint: return static_cast<int>(joints.size());
    case TaskType::Point: return static_cast<int>(axes.cols());
    case TaskType::Orientation: return 3;
    case TaskType::CenterOfMass: return static_cast<int>(axes.cols());
  }
  return 0;
}

int activeTaskRows(const std::vector<MotionTask>& tasks) {
  int k = 0;
  for (const auto& t : tasks)
    if (t.active) k += t.rows();
  return k;
}

void validateMotionTask(const RobotModel& model, MotionTask& t) {
  const std::string who = "motion task '" + t.name + "'";
  const int k = t.rows();
  if (k == 0) throw std::invalid_argument(who + " has no rows");
  if (t.type == TaskType::Joint) {
    for (size_t i = 0; i < t.joints.size(); ++i) {
      if (t.joints[i] < 0 || t.joints[i] >= static_cast<int>(model.joints().size()))
        throw std::invalid_argument(who + ": joint index out of range");
      for (size_t j = 0; j < i; ++j)
        if (t.joints[j] == t.joints[i])
          throw std::invalid_argument(who + ": joint '" + model.joints()[t.joints[i]].name +
                                      "' appears twice");
    }
  }
  if (t.type == TaskType::Point || t.type == TaskType::CenterOfMass) {
    if (t.type == TaskType::CenterOfMass && !(model.totalMass() > 0))
      throw std::invalid_argument(who + ": the robot has no mass, so no centre of mass");
    if (!t.point.allFinite()) throw std::invalid_argument(who + ": point is not finite");
    for (int j = 0; j < k; ++j) {
      const double n = t.axes.col(j).norm();
      if (!std::isfinite(n) || n < 1e-9)
        throw std::invalid_argument(who + ": axis " + std::to_string(j) + " is zero or not finite");
      t.axes.col(j) /= n;
    }
  }
  auto sized = [&](VectorXd& v, const char* what, double fill) {
    if (v.size() == 1 && k > 1) v = VectorXd::Constant(k, v(0));
    if (v.size() == 0) v = VectorXd::Constant(k, fill);
    if (v.size() != k)
      throw std::invalid_argument(who + ": " + what + " has " + std::to_string(v.size()) +
                                  " values, expected " + std::to_string(k));
    if (!v.allFinite()) throw std::invalid_argument(who + ": " + what + " is not finite");
  };
  sized(t.kp, "kp", 0.0);
  sized(t.kd, "kd", 0.0);
  if ((t.kp.array() < 0).any() || (t.kd.array() < 0).any())
    throw std::invalid_argument(who + ": gains must be non-negative");
}

TaskReference zeroReference(const MotionTask& t) {
  TaskReference r;
  const int k = t.rows();
  r.x_d = VectorXd::Zero(k);
  r.xdot_d = VectorXd::Zero(k);
  r.xddot_d = VectorXd::Zero(k);
  return r;
}

namespace {
double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}
}  // namespace

Vector3d logSO3(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

void motionTaskRows(const RobotModel& model, const RobotData& data,
                    const std::vector<MotionTask>& tasks, const std::vector<TaskReference>& refs,
                    RowMatrixXd& Jm, Eigen::Ref<VectorXd> bias, Eigen::Ref<VectorXd> fstar,
                    Eigen::Ref<VectorXd> error, Eigen::Ref<VectorXd> angular) {
  int r = 0;
  Vector3d p, v, a, w, wdot;
  Matrix3d R;
  for (size_t ti = 0; ti < tasks.size(); ++ti) {
    const MotionTask& t = tasks[ti];
    if (!t.active) continue;
    const TaskReference& ref = refs[ti];
    const int k = t.rows();
    angular.segment(r, k).setConstant(t.type == TaskType::Point || t.type == TaskType::CenterOfMass ? 0.0 : 1.0);
    switch (t.type) {
      case TaskType::Joint:
        for (int j = 0; j < k; ++j) {
          const Joint& jt = model.joints()[t.joints[j]];
          Jm.row(r + j).setZero();
          Jm(r + j, jt.idx_v) = 1.0;
          bias(r + j) = 0.0;
          const double e = jt.continuous
                               ? wrapAngle(ref.x_d(j) - std::atan2(data.q(jt.idx_q + 1), data.q(jt.idx_q)))
                               : ref.x_d(j) - data.q(jt.idx_q);
          error(r + j) = e;
          fstar(r + j) = ref.xddot_d(j) + t.kp(j) * e + t.kd(j) * (ref.xdot_d(j) - data.v(jt.idx_v));
        }
        break;
      case TaskType::Point:
        pointState(model, data, t.link, t.point, p, v, a);
        for (int j = 0; j < k; ++j) {
          const Vector3d ax = t.axes.col(j);
          pointRow(model, data, t.link, p, ax, Jm.row(r + j));
          bias(r + j) = ax.dot(a);
          const double e = ref.x_d(j) - ax.dot(p);
          error(r + j) = e;
          fstar(r + j) = ref.xddot_d(j) + t.kp(j) * e + t.kd(j) * (ref.xdot_d(j) - ax.dot(v));
        }
        break;
      case TaskType::CenterOfMass:
        for (int j = 0; j < k; ++j) {
          const Vector3d ax = t.axes.col(j);
          Jm.row(r + j).noalias() = ax.transpose() * data.Jcom;
          bias(r + j) = ax.dot(data.com_bias);
          const double e = ref.x_d(j) - ax.dot(data.com);
          error(r + j) = e;
          fstar(r + j) = ref.xddot_d(j) + t.kp(j) * e + t.kd(j) * (ref.xdot_d(j) - ax.dot(data.com_velocity));
        }
        break;
      case TaskType::Orientation: {
        angularState(model, data, t.link, w, wdot);
        linkPose(model, data, t.link, R, p);
        for (int j = 0; j < 3; ++j) angularRow(model, data, t.link, Vector3d::Unit(j), Jm.row(r + j));
        const Vector3d e = logSO3(ref.R_d * R.transpose());  // world-frame rotation error
        bias.segment<3>(r) = wdot;
        error.segment<3>(r) = e;
        fstar.segment<3>(r) = ref.xddot_d.head<3>() + t.kp.head<3>().cwiseProduct(e) +
                              t.kd.head<3>().cwiseProduct(ref.xdot_d.head<3>() - w);
        break;
      }
    }
    r += k;
  }
}

void holdCurrentValue(const RobotModel& model, const RobotData& data, const MotionTask& t,
                      TaskReference& ref) {
  Vector3d p, v, a;
  Matrix3d R;
  ref.xdot_d.setZero();
  ref.xddot_d.setZero();
  switch (t.type) {
    case TaskType::Joint:
      for (int j = 0; j < t.rows(); ++j) {
        const Joint& jt = model.joints()[t.joints[j]];
        ref.x_d(j) = jt.continuous ? std::atan2(data.q(jt.idx_q + 1), data.q(jt.idx_q)) : data.q(jt.idx_q);
      }
      break;
    case TaskType::Point:
      pointState(model, data, t.link, t.point, p, v, a);
      for (int j = 0; j < t.rows(); ++j) ref.x_d(j) = t.axes.col(j).dot(p);
      break;
    case TaskType::CenterOfMass:
      for (int j = 0; j < t.rows(); ++j) ref.x_d(j) = t.axes.col(j).dot(data.com);
      break;
    case TaskType::Orientation:
      linkPose(model, data, t.link, R, p);
      ref.R_d = R;
      break;
  }
  ref.set = true;
  ref.held = true;
}

}  // namespace multicontact

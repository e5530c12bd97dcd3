// Robot model (seed paper eq. 3): the constant description of the kinematic tree and
// its inertias, and the per-cycle dynamics A(q), its Cholesky factor, b(q, q_dot) + g(q),
// and the kinematics of points on links. Pinocchio does the rigid-body algorithms; this
// header exposes Eigen types only, so that the rest of the core compiles without
// Pinocchio's (slow) headers. Model/Data split as in Pinocchio: RobotModel never changes
// after loading, RobotData is the preallocated workspace of one servo loop.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "multicontact/tree_factorization.hpp"

namespace multicontact {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;

struct PinocchioModel;  // holds pinocchio::Model (robot_model_pinocchio.hpp)
struct PinocchioData;   // holds pinocchio::Data

/// A body of the robot to which contacts and tasks are attached. Its frame is rigidly
/// attached to the parent joint's frame: x_joint = R_joint_link x_link + p_joint_link.
struct Link {
  std::string name;
  int joint = 0;  ///< Pinocchio joint index of the supporting joint (0 = universe)
  Matrix3d R_joint_link = Matrix3d::Identity();
  Vector3d p_joint_link = Vector3d::Zero();
  std::vector<int> support;  ///< velocity indices of the joints that move this link
};

/// A one-degree-of-freedom joint (revolute or prismatic) usable by joint tasks.
struct Joint {
  std::string name;
  int idx_q = 0;
  int idx_v = 0;
};

class RobotModel {
 public:
  /// Load a URDF (.urdf) or MJCF (.xml, .mjcf) file with Pinocchio's parsers.
  /// Throws std::invalid_argument with the path and the parser's message on failure.
  static std::shared_ptr<const RobotModel> fromFile(const std::string& path);

  int nq() const { return nq_; }
  int nv() const { return nv_; }
  const std::string& name() const { return name_; }
  const std::string& path() const { return path_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const VectorXd& lowerLimits() const { return lower_; }
  const VectorXd& upperLimits() const { return upper_; }
  const VectorXd& armature() const { return armature_; }
  /// Parent degree of freedom of each velocity index (-1: moved by no other), the tree
  /// structure of A used by the L^T L factorisation.
  const std::vector<int>& dofParent() const { return dof_parent_; }

  /// Index into links(); throws std::invalid_argument listing the known links.
  int linkIndex(const std::string& name) const;
  /// Index into joints(); throws std::invalid_argument listing the known joints.
  int jointIndex(const std::string& name) const;

  const PinocchioModel& pinocchio() const { return *pin_; }

  explicit RobotModel(std::shared_ptr<PinocchioModel> pin, std::string path);

 private:
  std::shared_ptr<PinocchioModel> pin_;
  std::string name_, path_;
  int nq_ = 0, nv_ = 0;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  VectorXd lower_, upper_, armature_;
  std::vector<int> dof_parent_;
};

/// Per-cycle workspace of the robot's dynamics. Sized once for its model.
struct RobotData {
  explicit RobotData(const RobotModel& model);
  ~RobotData();
  RobotData(RobotData&&) noexcept;
  RobotData& operator=(RobotData&&) noexcept;

  MatrixXd A;               ///< joint-space inertia A(q), rotor armature included, symmetric
  RowMatrixXd L;            ///< tree factor of A: A = L^T L (tree_factorization.hpp)
  VectorXd h;               ///< b(q, q_dot) + g(q) (Pinocchio's nonLinearEffects)
  Eigen::RowVectorXd h_w;   ///< h^T L^-1, so that J A^-1 h = (J L^-1) h_w^T
  VectorXd q, v;            ///< the state of the last computeDynamics call
  std::unique_ptr<PinocchioData> pin;
};

/// One pass per servo cycle: A (crba, world convention, which also gives the joint
/// Jacobians and placements), its tree factor L (A = L^T L), and b + g with the joint
/// velocities and the velocity-product accelerations (nonLinearEffects, i.e. RNEA with
/// q_ddot = 0). Allocation-free. Returns false when A is not positive definite.
bool computeDynamics(const RobotModel& model, RobotData& data,
                     const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& v);

/// g(q) alone (for inspection; the servo loop uses h = b + g).
void computeGravity(const RobotModel& model, RobotData& data,
                    const Eigen::Ref<const VectorXd>& q, Eigen::Ref<VectorXd> g);

// The queries below read the kinematics of the last computeDynamics call.

/// World pose of a link frame.
void linkPose(const RobotModel& model, const RobotData& data, int link, Matrix3d& R,
              Vector3d& p);

/// Translational Jacobian Jv (3 x nv) of the point p_link (link frame), its world
/// position, its velocity Jv q_dot and its bias acceleration J_dot q_dot (classical
/// acceleration of the material point at q_ddot = 0).
void pointKinematics(const RobotModel& model, const RobotData& data, int link,
                     const Vector3d& p_link, Eigen::Ref<MatrixXd> Jv, Vector3d& position,
                     Vector3d& velocity, Vector3d& bias);

/// Angular Jacobian Jw (3 x nv) of a link, its angular velocity and J_dot q_dot (world).
void angularKinematics(const RobotModel& model, const RobotData& data, int link,
                       Eigen::Ref<MatrixXd> Jw, Vector3d& omega, Vector3d& bias);

// Servo-loop forms: one Jacobian row at a time, touching only the link's support columns.
using RowRef = Eigen::Ref<Eigen::RowVectorXd>;

/// World position, velocity and bias acceleration J_dot q_dot of a point (link frame).
void pointState(const RobotModel& model, const RobotData& data, int link, const Vector3d& p_link,
                Vector3d& position, Vector3d& velocity, Vector3d& bias);
/// row = n^T J_v(p) for the world point p of `link`: per column n . v_O + (p x n) . w.
void pointRow(const RobotModel& model, const RobotData& data, int link, const Vector3d& p_world,
              const Vector3d& n, RowRef row);
/// Angular velocity and bias J_dot q_dot (world) of a link.
void angularState(const RobotModel& model, const RobotData& data, int link, Vector3d& omega,
                  Vector3d& bias);
/// row = a^T J_w for a world axis a.
void angularRow(const RobotModel& model, const RobotData& data, int link, const Vector3d& a,
                RowRef row);

/// dq = q1 (-) q0 in the tangent space (Pinocchio's difference; plain subtraction for
/// revolute/prismatic joints).
void configurationDifference(const RobotModel& model, const Eigen::Ref<const VectorXd>& q0,
                             const Eigen::Ref<const VectorXd>& q1, Eigen::Ref<VectorXd> dq);

/// A neutral configuration (zeros, identity quaternions for free-flyers).
VectorXd neutralConfiguration(const RobotModel& model);

}  // namespace multicontact

// Joint friction compensation in the controller (the plant keeps its friction; the
// controller only has identified parameters: python/multicontact/friction_id.py).
//
// Per actuated joint j, a Coulomb level Fc_j and a viscous coefficient B_j:
//   tau_f,j = s [Fc_j phi_j + B_j q_dot_j],
//   phi_j   = (1 - w_j) tanh(q_dot_j / v_s) + w_j tanh(q_ddot_cmd,j / a_s),
//   w_j     = exp(-|q_dot_j| / v_s).
// Moving (|q_dot| >> v_s) it is the usual Coulomb + viscous feed-forward. Near rest a joint
// held by stiction does not move, so the sign of its velocity says nothing; the direction
// the controller wants it to go, q_ddot_cmd = A^-1 (Gamma - h - J_c^T f_c_hat - J_s^T f_s) (the
// acceleration the commanded generalized force would give a frictionless robot with the
// estimated contact forces present and, on a floating base, the supports' predicted forces
// f_s(Gamma): the support-consistent one), does: the friction is supplied in that direction, so
// that the joint starts as a frictionless one would. Both switches are smooth (tanh), so the
// term does not chatter on noise; s < 1 (under-compensation) keeps the remaining friction a
// damping, since an exactly cancelled stiction level with one period of delay limit-cycles.
#pragma once

#include <Eigen/Core>
#include <limits>

namespace multicontact {

struct JointFrictionModel {
  Eigen::VectorXd coulomb;   ///< Fc per actuated joint [N m or N], >= 0
  Eigen::VectorXd viscous;   ///< B per actuated joint [N m s/rad or N s/m], >= 0
  double v_s = 0.002;        ///< velocity scale of the blend and of the Coulomb switch [rad/s], > 0
  double a_s = 0.05;         ///< acceleration scale of the at-rest direction [rad/s^2], > 0
  double fraction = 0.8;     ///< s: compensated fraction, in [0, 1]
  // Command-aware compensation (off by default): s is raised to edge_fraction in the cycle in which a
  // contact's force command steps by edge_min or more (in proportion by a smaller step: continuous in
  // the command) and decays back as exp(-t / edge_time). The
  // step moves the joints, and the friction s < 1 leaves is a disturbance on every OTHER contact
  // (the coupling, aob.md sec. 11); the hold keeps s, whose under-compensation keeps it quiet.
  double edge_fraction = std::numeric_limits<double>::quiet_NaN();  ///< NaN: off; in [fraction, 1]
  double edge_time = 0.2;    ///< decay time constant [s], >= h
  double edge_min = 1.0;     ///< a force command's change in one cycle that raises s in full [N], > 0
  double h = 0.002;          ///< servo period [s], > 0
};

/// Throws std::invalid_argument naming the offending field (sizes != na, negative or
/// non-finite values, v_s or a_s <= 0, fraction outside [0, 1]; edge_fraction outside
/// [fraction, 1] or with fraction = 0, edge_time < h, edge_min or h <= 0).
void validateJointFriction(const JointFrictionModel& model, int na);

/// tau_f for the actuated joints (sizes na). Allocation-free; non-finite inputs give 0 on
/// that joint.
void jointFrictionTorque(const JointFrictionModel& model, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                         const Eigen::Ref<const Eigen::VectorXd>& qddot_cmd, Eigen::Ref<Eigen::VectorXd> tau_f);

}  // namespace multicontact

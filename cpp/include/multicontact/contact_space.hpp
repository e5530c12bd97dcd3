// Contact space (seed paper eq. 5-11): the robot's dynamics projected onto the contact
// rows J_c, and the control force that decouples them into unit-mass systems.
//   Lambda_c^-1 = J_c A^-1 J_c^T                       (6)
//   Jbar_c      = A^-1 J_c^T Lambda_c                  (7, transposed)
//   N_c^T       = I - J_c^T Jbar_c^T                   (8)
//   mu_c + p_c  = Jbar_c^T (b + g) - Lambda_c J_c_dot q_dot     (9 + 10)
//   F_c         = Lambda_c f_c^* + mu_c + p_c + f_c_hat         (11)
// With A = L^T L (tree_factorization.hpp) and W = J_c L^-1 (rows keep J_c's sparsity):
//   Lambda_c^-1 = W W^T,   J_c A^-1 (b + g) = W h_w^T.
// Neither A^-1 nor N_c^T is formed in the servo loop: N_c^T y = y - J_c^T Lambda_c J_c A^-1 y.
#pragma once

#include <algorithm>
#include <vector>

#include "multicontact/linalg.hpp"
#include "multicontact/robot_model.hpp"
#include "multicontact/supports.hpp"

namespace multicontact {

/// Workspace of the contact space, sized for max_rows contact rows; the first m are used.
struct ContactSpace {
  ContactSpace(int nv, int max_rows);
  int m = 0;
  RowMatrixXd Jc;        ///< max_rows x nv; rows 0..m-1 = J_c (eq. 2)
  VectorXd Jc_dot_qdot;  ///< J_c_dot q_dot
  VectorXd velocity;     ///< J_c q_dot (velocity along each row)
  VectorXd angular;      ///< 1 for moment rows, 0 for force rows
  VectorXd max_size;     ///< per row: largest effective mass [kg] or inertia [kg m^2]
  VectorXd size;         ///< diag(Lambda_c^-1): each row's own size (scaling reference)
  RowMatrixXd W;         ///< max_rows x nv: J_c L^-1
  std::vector<int> lo, hi;  ///< per row, the columns [lo, hi) that hold W's nonzeros (projectRows)
  MatrixXd Lambda_inv;   ///< eq. 6
  MatrixXd Lambda;       ///< Lambda_c (rank-robust inverse, linalg.hpp)
  VectorXd mu_p;         ///< mu_c + p_c (eq. 9 + 10)
  VectorXd f_star;       ///< commanded accelerations f_c^*, one per row
  VectorXd f_hat;        ///< force estimates f_c_hat
  VectorXd F;            ///< F_c (eq. 11)
  VectorXd tmp;
  RankReport report;
  RobustInverseWorkspace inv;
};

/// The inverse inertia seen by k rows J (first k rows): W = J L^-1, M = W W^T = J A^-1 J^T
/// and t = W h_w^T = J A^-1 (b + g). Shared by the contact space (eq. 6) and the motion
/// space (eq. 19). With supports (ss->m > 0), in the support-consistent space
/// (supports.hpp): t = W e^T = J P h + J A^-1 J_s^T Lambda_s J_s_dot v, then W <- W' (the
/// rows projected on null(W_s)) and M = W' W'^T = J P J^T. lo, hi (at least k entries): per
/// row, the columns [lo, hi) that hold W's nonzeros. Allocation-free.
void projectRows(const RobotModel& model, const RobotData& rd, int k, const RowMatrixXd& J,
                 RowMatrixXd& W, Eigen::Ref<MatrixXd> M, Eigen::Ref<VectorXd> t, std::vector<int>& lo,
                 std::vector<int>& hi, SupportSpace* ss = nullptr);

/// Row i of A times row j of B over the overlap of their nonzero columns [lo, hi) (projectRows'
/// ranges): exact zeros elsewhere, so this is the full dot product.
inline double overlapDot(const RowMatrixXd& A, int i, int a_lo, int a_hi, const RowMatrixXd& B, int j, int b_lo,
                         int b_hi) {
  const int a = std::max(a_lo, b_lo), n = std::min(a_hi, b_hi) - a;
  return n > 0 ? A.row(i).segment(a, n).dot(B.row(j).segment(a, n)) : 0.0;
}

/// Given the first m rows of cs.Jc and cs.Jc_dot_qdot: W, Lambda_c^-1, Lambda_c,
/// mu_c + p_c (with supports: in the support-consistent space). Allocation-free.
void computeContactSpace(const RobotModel& model, const RobotData& rd, ContactSpace& cs,
                         const RankOptions& rank, SupportSpace* ss = nullptr);

/// F_c of eq. 11 from cs.f_star and cs.f_hat. Rows dropped by RankStrategy::DropRows get
/// F_c = f_c_hat: no longer force-controlled, but their measured force stays compensated.
void contactControlForce(ContactSpace& cs, RankStrategy strategy);

}  // namespace multicontact

// Motion in the dynamically consistent null space of the contact forces (seed paper
// eq. 16-25), with the paper's definitions:
//   Lambda_mc^-1 = J_m A^-1 N_c^T J_m^T                           (19)
//   Jbar_mc^T    = Lambda_mc J_m A^-1                             (20)
//   mu_mc + p_mc = Jbar_mc^T (b + g) - Lambda_mc J_m_dot q_dot    (21 + 22)
//   F_m = Lambda_mc f_m^* + mu_mc + p_mc + Jbar_mc^T J_c^T (f_c_hat - F_c)   (23)
//   Gamma = J_c^T F_c + N_c^T J_m^T F_m                            (25)
// With V = J_m L^-1 and W = J_c L^-1 (A = L^T L) and Z = J_m A^-1 J_c^T = V W^T:
//   A^-1 N_c^T = A^-1 - A^-1 J_c^T Lambda_c J_c A^-1, so Lambda_mc^-1 = V V^T - Z Lambda_c Z^T,
//   Jbar_mc^T J_c^T = Lambda_mc Z, and N_c^T J_m^T F_m = J_m^T F_m - J_c^T Lambda_c Z^T F_m.
#pragma once

#include "multicontact/contact_space.hpp"

namespace multicontact {

struct MotionSpace {
  MotionSpace(int nv, int max_rows, int max_contact_rows);
  int k = 0;
  RowMatrixXd Jm;        ///< max_rows x nv; rows 0..k-1 = J_m (eq. 17)
  VectorXd Jm_dot_qdot;
  VectorXd f_star;       ///< f_m^* (PD + feed-forward)
  VectorXd error;        ///< tracking error per row
  VectorXd angular;      ///< 1 for orientation / joint rows, 0 for point rows
  VectorXd max_size;     ///< per row: largest effective mass [kg] or inertia [kg m^2]
  VectorXd free_size;    ///< diag(J_m A^-1 J_m^T): the rows' size before the projection
  RowMatrixXd V;         ///< max_rows x nv: J_m L^-1
  std::vector<int> lo, hi;  ///< per row, the columns [lo, hi) that hold V's nonzeros (projectRows)
  MatrixXd Z;            ///< max_rows x max_contact_rows: J_m A^-1 J_c^T
  MatrixXd Lambda_inv;   ///< eq. 19
  MatrixXd Lambda;       ///< Lambda_mc
  VectorXd mu_p;         ///< mu_mc + p_mc (eq. 21 + 22)
  VectorXd F;            ///< F_m (eq. 23)
  MatrixXd ZL;           ///< scratch: Z Lambda_c
  VectorXd dF, tmp;      ///< scratch
  RankReport report;
  RobustInverseWorkspace inv;
};

/// Given the first k rows of ms.Jm and ms.Jm_dot_qdot and a computed contact space:
/// V, Z, Lambda_mc^-1, Lambda_mc, mu_mc + p_mc (with supports: in the support-consistent
/// space, V and W the projected rows, so Z = J_m P J_c^T). Allocation-free.
void computeMotionSpace(const RobotModel& model, const RobotData& rd, const ContactSpace& cs,
                        MotionSpace& ms, const RankOptions& rank, SupportSpace* ss = nullptr);

/// F_m of eq. 23 from ms.f_star, cs.F and cs.f_hat.
void motionControlForce(const ContactSpace& cs, MotionSpace& ms);

}  // namespace multicontact

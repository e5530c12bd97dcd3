#include "multicontact/null_space_motion.hpp"

namespace multicontact {

MotionSpace::MotionSpace(int nv, int n, int nc)
    : Jm(MatrixXd::Zero(n, nv)),
      Jm_dot_qdot(VectorXd::Zero(n)),
      f_star(VectorXd::Zero(n)),
      error(VectorXd::Zero(n)),
      Y(MatrixXd::Zero(nv, n)),
      Z(MatrixXd::Zero(n, nc)),
      W(MatrixXd::Zero(n, nc)),
      dF(VectorXd::Zero(nc)),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      mu_p(VectorXd::Zero(n)),
      F(VectorXd::Zero(n)),
      tmp(VectorXd::Zero(n)),
      inv(n) {}

void computeMotionSpace(const RobotData& rd, const ContactSpace& cs, MotionSpace& ms,
                        RankStrategy strategy, double tolerance) {
  const int k = ms.k, m = cs.m;
  if (k == 0) {
    ms.report = RankReport{};
    return;
  }
  auto Jm = ms.Jm.topRows(k);
  auto Y = ms.Y.leftCols(k);
  Y = Jm.transpose();
  rd.L.solveInPlace(Y);                                       // Y = A^-1 J_m^T
  auto Linv = ms.Lambda_inv.topLeftCorner(k, k);
  Linv.noalias() = Jm * Y;
  if (m > 0) {
    auto Z = ms.Z.topLeftCorner(k, m);
    Z.noalias() = Jm * cs.X.leftCols(m);                      // J_m A^-1 J_c^T
    // Lambda_mc^-1 = J_m A^-1 J_m^T - Z Lambda_c Z^T (eq. 19)
    auto W = ms.W.topLeftCorner(k, m);
    W.noalias() = Z * cs.Lambda.topLeftCorner(m, m);
    Linv.noalias() -= W * Z.transpose();
  }
  auto Lambda = ms.Lambda.topLeftCorner(k, k);
  ms.report = robustInverse(Linv, Lambda, ms.inv, strategy, tolerance);
  auto t = ms.tmp.head(k);
  t.noalias() = Y.transpose() * rd.h;                         // J_m A^-1 (b + g)
  t -= ms.Jm_dot_qdot.head(k);
  ms.mu_p.head(k).noalias() = Lambda * t;                     // eq. 21 + 22
}

void motionControlForce(const ContactSpace& cs, MotionSpace& ms) {
  const int k = ms.k, m = cs.m;
  if (k == 0) return;
  auto t = ms.tmp.head(k);
  t = ms.f_star.head(k);
  if (m > 0) {
    auto dF = ms.dF.head(m);
    dF = cs.f_hat.head(m) - cs.F.head(m);
    t.noalias() += ms.Z.topLeftCorner(k, m) * dF;
  }
  auto F = ms.F.head(k);
  F.noalias() = ms.Lambda.topLeftCorner(k, k) * t;            // eq. 23
  F += ms.mu_p.head(k);
}

}  // namespace multicontact

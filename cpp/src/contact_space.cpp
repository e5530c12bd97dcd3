#include "multicontact/contact_space.hpp"

namespace multicontact {

ContactSpace::ContactSpace(int nv, int n)
    : Jc(MatrixXd::Zero(n, nv)),
      Jc_dot_qdot(VectorXd::Zero(n)),
      velocity(VectorXd::Zero(n)),
      X(MatrixXd::Zero(nv, n)),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      Jbar(MatrixXd::Zero(nv, n)),
      mu_p(VectorXd::Zero(n)),
      f_star(VectorXd::Zero(n)),
      f_hat(VectorXd::Zero(n)),
      F(VectorXd::Zero(n)),
      tmp(VectorXd::Zero(n)),
      inv(n) {}

void computeContactSpace(const RobotData& rd, ContactSpace& cs, RankStrategy strategy,
                         double tolerance) {
  const int m = cs.m;
  if (m == 0) {
    cs.report = RankReport{};
    return;
  }
  auto Jc = cs.Jc.topRows(m);
  auto X = cs.X.leftCols(m);
  X = Jc.transpose();
  rd.L.solveInPlace(X);                                   // X = A^-1 J_c^T
  auto Linv = cs.Lambda_inv.topLeftCorner(m, m);
  Linv.noalias() = Jc * X;                                // eq. 6
  auto Lambda = cs.Lambda.topLeftCorner(m, m);
  cs.report = robustInverse(Linv, Lambda, cs.inv, strategy, tolerance);
  cs.Jbar.leftCols(m).noalias() = X * Lambda;             // eq. 7
  auto t = cs.tmp.head(m);
  t.noalias() = X.transpose() * rd.h;                     // J_c A^-1 (b + g)
  t -= cs.Jc_dot_qdot.head(m);
  cs.mu_p.head(m).noalias() = Lambda * t;                 // eq. 9 + 10
}

void contactControlForce(ContactSpace& cs, RankStrategy strategy) {
  const int m = cs.m;
  if (m == 0) return;
  auto F = cs.F.head(m);
  F.noalias() = cs.Lambda.topLeftCorner(m, m) * cs.f_star.head(m);  // eq. 11
  F += cs.mu_p.head(m) + cs.f_hat.head(m);
  if (strategy == RankStrategy::DropRows && cs.report.dropped)
    for (int i = 0; i < m; ++i)
      if (cs.report.dropped >> (i & 63) & 1) F(i) = 0.0;
}

}  // namespace multicontact

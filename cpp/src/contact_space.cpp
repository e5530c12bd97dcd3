#include "multicontact/contact_space.hpp"

namespace multicontact {

ContactSpace::ContactSpace(int nv, int n)
    : Jc(RowMatrixXd::Zero(n, nv)),
      Jc_dot_qdot(VectorXd::Zero(n)),
      velocity(VectorXd::Zero(n)),
      W(RowMatrixXd::Zero(n, nv)),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      mu_p(VectorXd::Zero(n)),
      f_star(VectorXd::Zero(n)),
      f_hat(VectorXd::Zero(n)),
      F(VectorXd::Zero(n)),
      tmp(VectorXd::Zero(n)),
      inv(n) {}

void computeContactSpace(const RobotModel& model, const RobotData& rd, ContactSpace& cs,
                         RankStrategy strategy, double tolerance) {
  const int m = cs.m;
  if (m == 0) {
    cs.report = RankReport{};
    return;
  }
  auto t = cs.tmp.head(m);
  for (int i = 0; i < m; ++i) {
    cs.W.row(i) = cs.Jc.row(i);
    rightSolveTree(rd.L, model.dofParent(), cs.W.row(i));  // W = J_c L^-1
    t(i) = cs.W.row(i).dot(rd.h_w);                         // J_c A^-1 (b + g)
  }
  auto Linv = cs.Lambda_inv.topLeftCorner(m, m);
  for (int i = 0; i < m; ++i)                               // eq. 6: W W^T
    for (int j = 0; j <= i; ++j) Linv(i, j) = Linv(j, i) = cs.W.row(i).dot(cs.W.row(j));
  auto Lambda = cs.Lambda.topLeftCorner(m, m);
  cs.report = robustInverse(Linv, Lambda, cs.inv, strategy, tolerance);
  t -= cs.Jc_dot_qdot.head(m);
  cs.mu_p.head(m).noalias() = Lambda.lazyProduct(t);        // eq. 9 + 10
}

void contactControlForce(ContactSpace& cs, RankStrategy strategy) {
  const int m = cs.m;
  if (m == 0) return;
  auto F = cs.F.head(m);
  F.noalias() = cs.Lambda.topLeftCorner(m, m).lazyProduct(cs.f_star.head(m));  // eq. 11
  F += cs.mu_p.head(m) + cs.f_hat.head(m);
  if (strategy == RankStrategy::DropRows && cs.report.dropped)
    for (int i = 0; i < m; ++i)
      if (cs.report.dropped >> (i & 63) & 1) F(i) = 0.0;
}

}  // namespace multicontact

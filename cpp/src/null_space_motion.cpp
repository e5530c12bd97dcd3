#include "multicontact/null_space_motion.hpp"

namespace multicontact {

MotionSpace::MotionSpace(int nv, int n, int nc)
    : Jm(RowMatrixXd::Zero(n, nv)),
      Jm_dot_qdot(VectorXd::Zero(n)),
      f_star(VectorXd::Zero(n)),
      error(VectorXd::Zero(n)),
      angular(VectorXd::Zero(n)),
      max_size(VectorXd::Zero(n)),
      free_size(VectorXd::Zero(n)),
      V(RowMatrixXd::Zero(n, nv)),
      lo(n, 0),
      hi(n, nv),
      Z(MatrixXd::Zero(n, nc)),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      mu_p(VectorXd::Zero(n)),
      F(VectorXd::Zero(n)),
      ZL(MatrixXd::Zero(n, nc)),
      dF(VectorXd::Zero(nc)),
      tmp(VectorXd::Zero(n)),
      inv(n) {}

void computeMotionSpace(const RobotModel& model, const RobotData& rd, const ContactSpace& cs,
                        MotionSpace& ms, const RankOptions& rank, SupportSpace* ss) {
  const int k = ms.k, m = cs.m;
  if (k == 0) {
    ms.report = RankReport{};
    return;
  }
  auto t = ms.tmp.head(k);
  auto Linv = ms.Lambda_inv.topLeftCorner(k, k);
  projectRows(model, rd, k, ms.Jm, ms.V, Linv, t, ms.lo, ms.hi, ss);  // J_m A^-1 J_m^T, J_m A^-1 (b + g)
  ms.free_size.head(k) = Linv.diagonal();
  if (m > 0) {
    auto Z = ms.Z.topLeftCorner(k, m);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < m; ++j)  // J_m A^-1 J_c^T
        Z(i, j) = overlapDot(ms.V, i, ms.lo[i], ms.hi[i], cs.W, j, cs.lo[j], cs.hi[j]);
    auto ZL = ms.ZL.topLeftCorner(k, m);
    ZL.noalias() = Z.lazyProduct(cs.Lambda.topLeftCorner(m, m));
    Linv.noalias() -= ZL.lazyProduct(Z.transpose());            // eq. 19
  }
  auto Lambda = ms.Lambda.topLeftCorner(k, k);
  auto max_size = ms.max_size.head(k);
  for (int i = 0; i < k; ++i) max_size(i) = ms.angular(i) > 0 ? rank.max_inertia : rank.max_mass;
  // rows scaled by their size before the projection: a row inside the contact space (or a
  // singular one) has a small pivot, and its Lambda_mc stays bounded
  ms.report = robustInverse(Linv, Lambda, ms.inv, rank.strategy, rank.tolerance,
                            ms.free_size.head(k), max_size);
  t -= ms.Jm_dot_qdot.head(k);
  ms.mu_p.head(k).noalias() = Lambda.lazyProduct(t);            // eq. 21 + 22
}

void motionControlForce(const ContactSpace& cs, MotionSpace& ms) {
  const int k = ms.k, m = cs.m;
  if (k == 0) return;
  auto t = ms.tmp.head(k);
  t = ms.f_star.head(k);
  if (m > 0) {
    auto dF = ms.dF.head(m);
    dF = cs.f_hat.head(m) - cs.F.head(m);
    t.noalias() += ms.Z.topLeftCorner(k, m).lazyProduct(dF);
  }
  auto F = ms.F.head(k);
  F.noalias() = ms.Lambda.topLeftCorner(k, k).lazyProduct(t);  // eq. 23
  F += ms.mu_p.head(k);
}

}  // namespace multicontact

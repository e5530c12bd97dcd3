#include "multicontact/contact_space.hpp"

#include <algorithm>

namespace multicontact {

ContactSpace::ContactSpace(int nv, int n)
    : Jc(RowMatrixXd::Zero(n, nv)),
      Jc_dot_qdot(VectorXd::Zero(n)),
      velocity(VectorXd::Zero(n)),
      angular(VectorXd::Zero(n)),
      max_size(VectorXd::Zero(n)),
      size(VectorXd::Zero(n)),
      W(RowMatrixXd::Zero(n, nv)),
      lo(n, 0),
      hi(n, nv),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      mu_p(VectorXd::Zero(n)),
      f_star(VectorXd::Zero(n)),
      f_hat(VectorXd::Zero(n)),
      F(VectorXd::Zero(n)),
      tmp(VectorXd::Zero(n)),
      inv(n) {}

void projectRows(const RobotModel& model, const RobotData& rd, int k, const RowMatrixXd& J,
                 RowMatrixXd& W, Eigen::Ref<MatrixXd> M, Eigen::Ref<VectorXd> t, std::vector<int>& lo,
                 std::vector<int>& hi, SupportSpace* ss) {
  const bool supported = ss && ss->m > 0;
  const Eigen::RowVectorXd& bias = supported ? ss->e : rd.h_w;
  const int nv = static_cast<int>(J.cols());
  // A row equal to an earlier one (a duplicated contact: same link, point and normal) shares
  // that row's solve and products, which would repeat the same arithmetic on the same
  // numbers. Candidates by the sum of the row (one vectorised pass), then compared in full.
  // Up to kShareRows rows (the controller's limit; more: no sharing).
  constexpr int kShareRows = 64;
  int same[kShareRows];
  double sums[kShareRows];
  const bool share = k <= kShareRows;
  for (int i = 0; share && i < k; ++i) {
    same[i] = -1;
    sums[i] = J.row(i).sum();
    for (int j = 0; j < i && same[i] < 0; ++j)
      if (same[j] < 0 && sums[j] == sums[i] && std::equal(J.row(i).data(), J.row(i).data() + nv, J.row(j).data()))
        same[i] = j;
  }
  auto copyOf = [&](int i) { return share ? same[i] : -1; };
  for (int i = 0; i < k; ++i) {
    if (copyOf(i) >= 0) {
      W.row(i) = W.row(same[i]);
      t(i) = t(same[i]);
      continue;
    }
    W.row(i) = J.row(i);
    rightSolveTree(rd.L, model.dofParent(), W.row(i));
    t(i) = W.row(i).dot(bias);
  }
  if (supported) projectOnSupports(*ss, k, W);
  // A row of W is zero outside its link's ancestors (the solve pushes y_i into ancestors only;
  // with supports, wherever the projection leaves it zero): W_i . W_j runs over the overlap of
  // the two rows' nonzero columns [lo, hi). Rows on branches that share no joint give exact
  // zeros without a product, as the full dot of their exact-zero terms does.
  for (int i = 0; i < k; ++i) {
    const double* w = W.row(i).data();
    int a = 0, b = nv;
    while (a < nv && w[a] == 0.0) ++a;
    while (b > a && w[b - 1] == 0.0) --b;
    lo[i] = a, hi[i] = b;
  }
  for (int i = 0; i < k; ++i) {
    if (copyOf(i) >= 0) {  // M's row i is row same[i]'s (j < i read back by symmetry)
      const int p = same[i];
      for (int j = 0; j < i; ++j) M(i, j) = M(j, i) = M(p, j);
      M(i, i) = M(p, p);
      continue;
    }
    for (int j = 0; j <= i; ++j) M(i, j) = M(j, i) = overlapDot(W, i, lo[i], hi[i], W, j, lo[j], hi[j]);
  }
}

void computeContactSpace(const RobotModel& model, const RobotData& rd, ContactSpace& cs,
                         const RankOptions& rank, SupportSpace* ss) {
  const int m = cs.m;
  if (m == 0) {
    cs.report = RankReport{};
    return;
  }
  auto t = cs.tmp.head(m);
  auto Linv = cs.Lambda_inv.topLeftCorner(m, m);
  projectRows(model, rd, m, cs.Jc, cs.W, Linv, t, cs.lo, cs.hi, ss);  // eq. 6, and J_c A^-1 (b + g)
  auto Lambda = cs.Lambda.topLeftCorner(m, m);
  auto max_size = cs.max_size.head(m);
  for (int i = 0; i < m; ++i) max_size(i) = cs.angular(i) > 0 ? rank.max_inertia : rank.max_mass;
  // rows scaled by their own size: pivots = sin^2 of the angle to the rows before
  cs.size.head(m) = Linv.diagonal();  // contiguous copy: a strided Ref would allocate
  cs.report = robustInverse(Linv, Lambda, cs.inv, rank.strategy, rank.tolerance, cs.size.head(m), max_size);
  t -= cs.Jc_dot_qdot.head(m);
  cs.mu_p.head(m).noalias() = Lambda.lazyProduct(t);        // eq. 9 + 10
}

void contactControlForce(ContactSpace& cs, RankStrategy strategy) {
  const int m = cs.m;
  if (m == 0) return;
  auto F = cs.F.head(m);
  F.noalias() = cs.Lambda.topLeftCorner(m, m).lazyProduct(cs.f_star.head(m));  // eq. 11
  F += cs.mu_p.head(m) + cs.f_hat.head(m);
  // A dropped row (DropRows) has zero rows and columns in Lambda_c, so F_c = f_c_hat there:
  // its force is no longer controlled, but the force that acts along it is still
  // compensated (as F_m's term Jbar_mc^T J_c^T (f_c_hat - F_c) assumes), so that the kept
  // rows get exactly their f_c^*.
}

}  // namespace multicontact

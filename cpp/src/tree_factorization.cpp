#include "multicontact/tree_factorization.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace multicontact {

namespace {
std::atomic<int> g_override{static_cast<int>(Factorization::Auto)};

// x[s..e] -= a y[s..e]: a plain loop over one run, vectorised by the compiler
inline void axpyRun(double* __restrict x, const double* __restrict y, double a, int s, int e) {
  for (int j = s; j <= e; ++j) x[j] -= a * y[j];
}

// Dense L^T L in place: reversing the row-major storage of H and reading it column-major
// gives B with B(i, j) = H(n-1-j, n-1-i), i.e. the lower triangle of P A P (P: the reversal).
// P A P = K K^T (Eigen's blocked Cholesky, lower K) gives L = P K^T P, which the second
// reversal puts back in H's lower triangle. The strict upper triangle is not touched.
bool factorDense(RowMatrixXd& H) {
  const Eigen::Index n = H.rows();
  std::reverse(H.data(), H.data() + n * n);
  Eigen::Map<Eigen::MatrixXd> B(H.data(), n, n);
  const bool ok = Eigen::internal::llt_inplace<double, Eigen::Lower>::blocked(B) == -1;
  std::reverse(H.data(), H.data() + n * n);
  return ok;
}
}  // namespace

DofTree::DofTree(std::vector<int> parent) : parent_(std::move(parent)) {
  const int n = size();
  run_start_.assign(n, 0);
  std::vector<int> depth(n, 0);
  double tree_work = 0.0, chain_work = 0.0;
  for (int i = 0; i < n; ++i) {
    if (parent_[i] >= i || parent_[i] < -1)
      throw std::invalid_argument("DofTree: the parent of degree of freedom " + std::to_string(i) + " is " +
                                  std::to_string(parent_[i]) + ", not an earlier one");
    run_start_[i] = (i > 0 && parent_[i] == i - 1) ? run_start_[i - 1] : i;
    depth[i] = parent_[i] < 0 ? 0 : depth[parent_[i]] + 1;  // number of ancestors
    tree_work += 0.5 * depth[i] * (depth[i] + 1.0);         // entries the rank-1 update of k touches
    chain_work += 0.5 * i * (i + 1.0);
  }
  fill_ratio_ = chain_work > 0 ? tree_work / chain_work : 0.0;
}

void setFactorizationOverride(Factorization how) { g_override.store(static_cast<int>(how)); }
Factorization factorizationOverride() { return static_cast<Factorization>(g_override.load()); }

// 1 / L(i, i) into the super-diagonal H(i, i + 1), i < n - 1 (see the header)
void storeReciprocalPivots(RowMatrixXd& H) {
  const int n = static_cast<int>(H.rows());
  for (int i = 0; i + 1 < n; ++i) H(i, i + 1) = 1.0 / H(i, i);
}

bool factorTreeLTL(RowMatrixXd& H, const DofTree& tree, Factorization how) {
  if (how == Factorization::Auto) how = factorizationOverride();
  if (how == Factorization::Auto) how = tree.preferred();
  if (how == Factorization::Dense) {
    if (!factorDense(H)) return false;
    storeReciprocalPivots(H);
    return true;
  }
  const int n = static_cast<int>(H.rows());
  // Featherstone's right-looking form, from the leaves up: row k of L is row k of H over k's
  // ancestors divided by the pivot; then H_ij -= L_ki L_kj for all ancestors j <= i of k
  // (lower triangle only). The ancestors of k, and of each ancestor i, are whole runs.
  for (int k = n - 1; k >= 0; --k) {
    const double d = H(k, k);
    if (!(d > 0.0)) return false;
    const double lkk = std::sqrt(d), rk = 1.0 / lkk;
    H(k, k) = lkk;
    if (k + 1 < n) H(k, k + 1) = rk;
    double* hk = H.row(k).data();
    for (int a = tree[k]; a >= 0; a = tree[tree.runStart(a)])
      for (int j = tree.runStart(a); j <= a; ++j) hk[j] *= rk;
    for (int a = tree[k]; a >= 0;) {
      const int s = tree.runStart(a);
      for (int i = a; i >= s; --i) {
        double* hi = H.row(i).data();
        const double hki = hk[i];
        axpyRun(hi, hk, hki, s, i);  // i's own run, up to i
        for (int b = tree[s]; b >= 0; b = tree[tree.runStart(b)]) axpyRun(hi, hk, hki, tree.runStart(b), b);
      }
      a = tree[s];
    }
  }
  return true;
}

void rightSolveTree(const RowMatrixXd& L, const DofTree& tree, Eigen::Ref<Eigen::RowVectorXd> x) {
  // y L = x, column i of L has entries only at i and its descendants: solve from the
  // leaves up, pushing each y_i into its ancestors (whole runs at a time).
  const int n = static_cast<int>(x.size());
  double* xp = x.data();
  if (factorizationOverride() == Factorization::Dense) {  // the dense comparator: no structure
    for (int i = n - 1; i >= 0; --i) {
      const double yi = xp[i] / L(i, i);
      xp[i] = yi;
      axpyRun(xp, L.row(i).data(), yi, 0, i - 1);
    }
    return;
  }
  for (int i = n - 1; i >= 0; --i) {
    if (xp[i] == 0.0) continue;  // keeps the row's sparsity (exact: y_i = 0 then)
    // the stored reciprocal pivot: a multiplication instead of a division on the critical path
    const double yi = i + 1 < n ? xp[i] * L(i, i + 1) : xp[i] / L(i, i);
    xp[i] = yi;
    const double* li = L.row(i).data();
    for (int a = tree[i]; a >= 0; a = tree[tree.runStart(a)]) axpyRun(xp, li, yi, tree.runStart(a), a);
  }
}

void solveTree(const RowMatrixXd& L, const DofTree& tree, Eigen::Ref<Eigen::VectorXd> x) {
  Eigen::Map<Eigen::RowVectorXd> xt(x.data(), x.size());
  rightSolveTree(L, tree, xt);  // x <- L^-T x (as the row vector x^T L^-1)
  // L z = x from the root down: row i of L has entries at i and its ancestors only
  const int n = static_cast<int>(x.size());
  const bool dense = factorizationOverride() == Factorization::Dense;
  for (int i = 0; i < n; ++i) {
    double acc = x(i);
    if (dense) {
      acc -= L.row(i).head(i).dot(x.head(i).transpose());
    } else {
      for (int a = tree[i]; a >= 0; a = tree[tree.runStart(a)]) {
        const int s = tree.runStart(a);
        acc -= L.row(i).segment(s, a - s + 1).dot(x.segment(s, a - s + 1).transpose());
      }
    }
    x(i) = acc / L(i, i);
  }
}

void multiplyTree(const RowMatrixXd& L, const DofTree& tree,
                  const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) {
  const int n = static_cast<int>(x.size());
  if (factorizationOverride() == Factorization::Dense) {  // the dense comparator
    for (int i = 0; i < n; ++i) y(i) = L.row(i).head(i + 1).dot(x.head(i + 1).transpose());
    return;
  }
  for (int i = 0; i < n; ++i) {
    double acc = L(i, i) * x(i);
    for (int a = tree[i]; a >= 0; a = tree[tree.runStart(a)]) {
      const int s = tree.runStart(a);
      acc += L.row(i).segment(s, a - s + 1).dot(x.segment(s, a - s + 1).transpose());
    }
    y(i) = acc;
  }
}

}  // namespace multicontact

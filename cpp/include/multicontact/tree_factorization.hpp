// A = L^T L for the joint-space inertia of a kinematic tree (Featherstone, "Efficient
// factorization of the joint-space inertia matrix for branched kinematic trees", IJRR
// 24(6), 2005). With the degrees of freedom numbered so that every parent comes before its
// children (Pinocchio's order), L is lower triangular with L(i, j) != 0 only when j is i
// or an ancestor of i: no fill-in, O(n d^2) work for depth d instead of O(n^3).
//
// The projected inverse inertias then need only right-solves with rows that live on
// root-to-link paths (contact and task Jacobian rows):
//   J A^-1 J^T = (J L^-1)(J L^-1)^T,        J A^-1 h = (J L^-1)(h^T L^-1)^T,
// and x L^-1 keeps the sparsity of x (zero entries are skipped), O(path length x depth).
//
// Speed: the ancestors of a DOF are a few unbranched runs of consecutive indices (a chain
// is one run), so every inner loop is a contiguous, vectorised loop over a run instead of
// a walk along parent pointers. Where the tree is large and mostly one chain (its
// factorisation does at least half the work of a dense one), the dense blocked Cholesky is
// used instead: it gives the same L (the L^T L factor is unique and has no fill-in) at
// cache-blocked speed.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace multicontact {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// How A is factored: by the model's structure (Auto), or forced (benchmarks and tests).
enum class Factorization { Auto = 0, Tree = 1, Dense = 2 };

/// The degree-of-freedom tree: parent[i] < i (-1: root) and its unbranched runs.
class DofTree {
 public:
  DofTree() = default;
  /// Throws std::invalid_argument if a parent does not come before its child.
  explicit DofTree(std::vector<int> parent);
  int size() const { return static_cast<int>(parent_.size()); }
  int operator[](int i) const { return parent_[i]; }
  const std::vector<int>& parent() const { return parent_; }
  /// First DOF of the unbranched run that ends at i: parent[x] = x - 1 for x in (s, i].
  int runStart(int i) const { return run_start_[i]; }
  /// Work of the tree factorisation relative to a dense one (sum of squared depths / (n^3 / 3)).
  double fillRatio() const { return fill_ratio_; }
  /// The factorisation Auto picks: Dense when fillRatio() >= 0.5 (mostly one chain) and the
  /// tree has at least 64 DOF (measured, bench_cycle: below, the run-wise loop is 2-8 % faster
  /// than Eigen's Cholesky even on a pure chain; at 96 DOF the cache-blocked Cholesky wins).
  Factorization preferred() const {
    return fill_ratio_ >= 0.5 && size() >= 64 ? Factorization::Dense : Factorization::Tree;
  }

 private:
  std::vector<int> parent_, run_start_;
  double fill_ratio_ = 0.0;
};

/// In place: on entry the lower triangle of H holds A (symmetric positive definite), on
/// exit L with A = L^T L, and the super-diagonal H(i, i + 1) holds 1 / L(i, i) for the
/// solves (a multiplication instead of a division on their critical path); the rest of the
/// strict upper triangle is left as it was. Returns false if a pivot is not positive (A not
/// positive definite). Allocation-free.
bool factorTreeLTL(RowMatrixXd& H, const DofTree& tree, Factorization how = Factorization::Auto);

/// In place: x <- x L^-1 (x is a row vector of size n; L as left by factorTreeLTL).
void rightSolveTree(const RowMatrixXd& L, const DofTree& tree, Eigen::Ref<Eigen::RowVectorXd> x);

/// In place: x <- A^-1 x = L^-1 (L^-T x) (x a column vector of size n; L as left by
/// factorTreeLTL): a right-solve with x^T, then a forward substitution over each row's
/// ancestors. O(n d), allocation-free.
void solveTree(const RowMatrixXd& L, const DofTree& tree, Eigen::Ref<Eigen::VectorXd> x);

/// y = L x (x, y column vectors of size n; y must not alias x). Row i of L has entries only
/// at i and its ancestors: O(n d).
void multiplyTree(const RowMatrixXd& L, const DofTree& tree,
                  const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y);

/// Process-wide choice of factorisation for benchmarks and tests (the dense comparator):
/// Auto (default) follows each model's structure.
void setFactorizationOverride(Factorization how);
Factorization factorizationOverride();

}  // namespace multicontact

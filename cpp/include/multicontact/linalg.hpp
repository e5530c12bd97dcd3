// Rank-robust inversion of the small symmetric matrices Lambda_c^-1 (eq. 6) and
// Lambda_mc^-1 (eq. 19), section 2.4 of the seed paper.
//
// The rows of Lambda^-1 are first scaled to a unit diagonal (C = S Lambda^-1 S), so that
// force rows [N] and moment rows [N m] are comparable. A Cholesky factorisation of C in
// row order (= priority order) then gives, for each row k, the pivot
//     d_k = sin^2(angle between row k and the rows before it), in the metric A^-1,
// which is exactly the test "does row k conflict with higher-priority rows". If every
// pivot is >= tolerance, Lambda = S C^-1 S exactly. Otherwise (rank deficient):
//  * RankStrategy::Damped (default): singularity-robust inverse (Nakamura & Hanafusa,
//    Wampler; refs 17, 27). With C = V diag(s) V^T, each eigenvalue below tolerance e is
//    inverted as s / (s^2 + lambda^2) with lambda^2 = e^2 - s^2, i.e. s / e^2: continuous
//    at s = e, zero for s = 0, so a singular direction gets no force.
//  * RankStrategy::DropRows: rows whose pivot fails are removed in priority order
//    (the lowest-priority conflicting rows go); the inverse of the remaining principal
//    sub-matrix is returned with zeros in the dropped rows and columns.
// Allocation-free once the workspace is sized.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace multicontact {

enum class RankStrategy { Damped = 0, DropRows = 1 };

/// What the inversion found, reported every cycle.
struct RankReport {
  int rows = 0;             ///< rows of the matrix
  int rank = 0;             ///< numerical rank at the tolerance
  double condition = 1.0;   ///< condition number of the row-normalised matrix (see below)
  double min_pivot = 1.0;   ///< smallest normalised Cholesky pivot d_k (1 = orthogonal rows)
  bool regularized = false; ///< the damped inverse or row dropping was used
  std::uint64_t dropped = 0;///< bit k set: row k was dropped (DropRows) or is degenerate
};
// condition: exact (eigenvalues) when rank deficient; otherwise the pivot ratio
// max d_k / min d_k = 1 / min d_k, a cheap lower bound of the true condition number.

struct RobustInverseWorkspace {
  explicit RobustInverseWorkspace(int max_rows = 0) { resize(max_rows); }
  void resize(int max_rows);
  Eigen::VectorXd s, eig, tmp;
  Eigen::MatrixXd C, L, V;
};

/// Minv = robust inverse of the symmetric positive semi-definite M (m x m), m <= the
/// workspace size. Returns the report; never produces NaN for finite M.
RankReport robustInverse(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> Minv,
                         RobustInverseWorkspace& ws, RankStrategy strategy, double tolerance);

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations (small m,
/// allocation-free): on return A is overwritten, eig holds the eigenvalues and V the
/// eigenvectors (columns).
void symmetricEigen(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> eig,
                    Eigen::Ref<Eigen::MatrixXd> V);

}  // namespace multicontact

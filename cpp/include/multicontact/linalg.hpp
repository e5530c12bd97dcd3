// Rank-robust inversion of the small symmetric matrices Lambda_c^-1 (eq. 6) and
// Lambda_mc^-1 (eq. 19), section 2.4 of the seed paper.
//
// Each row i of M = Lambda^-1 is scaled by s_i = 1 / sqrt(max(r_i, f_i)), C = S M S, where
//  * r_i is the row's reference size: M_ii itself for the contact rows (then the Cholesky
//    pivot of row k below is sin^2 of the angle between row k and the rows before it, in
//    the metric A^-1: "does row k conflict with higher-priority rows"), and for the motion
//    rows the diagonal of the unprojected J_m A^-1 J_m^T (then the pivot also measures how
//    much of the row is left outside the contact space);
//  * f_i = 1 / (tolerance x max_i) is an absolute floor from the largest effective mass
//    (or inertia) max_i the row may have: a row that fades out (a singular arm pose, where
//    the link can no longer move along it) gets a small C_ii instead of looking perfect.
// So a row is degenerate when its Cholesky pivot (unscaled: the inverse of its effective
// mass given the rows before it) falls below tolerance x max(r_i, f_i). Then:
//  * RankStrategy::Damped (default): singularity-robust inverse (Nakamura & Hanafusa,
//    Wampler; refs 17, 27). With C = V diag(e) V^T, each eigenvalue below the tolerance t
//    is inverted as e / (e^2 + lambda^2) with lambda^2 = t^2 - e^2, i.e. e / t^2:
//    continuous at e = t, zero for e = 0, so a singular direction gets no force. The exact
//    inverse is used only where it equals this function: when trace(C^-1) <= 1 / t, which
//    guarantees every eigenvalue >= t; otherwise the eigenvalues decide. Lambda_ii never
//    exceeds max_i. Rows with no nonzero entry of C between them (contacts on branches of a
//    fixed-base tree that share no joint) form independent blocks, each factorised and
//    inverted (exactly or damped) on its own (the Cholesky, the inverse and g of a block-diagonal
//    matrix are the blocks'). Rows of C that are bit for bit equal (a contact duplicated: same link,
//    point and normal) are merged first, exactly: the differences of equal rows are exact
//    zero eigenvalues (f(0) = 0), so g(C) = E P^-1/2 g(P^1/2 Cr P^1/2) P^-1/2 E^T with Cr
//    the distinct rows, E their indicator and P the copies per row; the merged matrix is
//    often regular (then its exact inverse). Rows that are only nearly equal are not merged
//    (the subspace or eigen path below); the two agree to rounding as the rows meet (tests/test_linalg.py). One or two
//    rows: the eigen-decomposition in closed form (one Jacobi rotation); three or four:
//    cyclic Jacobi in local storage (cheaper than the set-up below at that size). Three to
//    24 rows whose spectrum splits far from t (rows nearly equal to others): from the rows
//    that pass the Cholesky in priority order, g(C) = Q K^-1 Q^T + P C P / t^2 with Q an
//    orthonormal basis of the large set's span, K = Q^T C Q, P = I - Q Q^T (the second
//    formula below with any basis of that span); three to eight rows (sizes compiled in) by
//    orthogonal iteration Q <- orth(C Q), 9-24 rows in blocks of the kept rows K and the
//    failed ones F: span [I; X^T] with X = A^-1 B (A = C_KK, B = C_KF) refined by one Newton
//    step, its complement [-X; I] and the Schur complement of A; taken only when the kept
//    eigenvalues are provably >= t, the others < t and the span's residual bounds g's error
//    (f's divided differences times the coupling left out) below the eigen path's own rounding
//    (eps |C| / t^2) and (9-24 rows) the bases [I; X^T], [-X; I] are well conditioned
//    (1 + |X|^2 <= 8); otherwise, and above 24 rows, the eigen
//    path. One or two rows: closed form; three or four: cyclic Jacobi; five to eight: the
//    tridiagonalisation and implicit QR below with every rotation applied to the vectors
//    (the full decomposition), the rows compiled in, in local storage. Nine to 48 rows
//    (fixed-capacity storage: no heap): C = Q T Q^T by Householder tridiagonalisation; a
//    Sturm count of T - t I tells how many eigenvalues lie below t; with about as many on
//    each side (4 min(k_small, k_large) >= m) the full decomposition of T (implicit QR with
//    vectors) is the cheaper one, otherwise the eigenvalues of T by QR without vectors, then
//    eigenvectors only for the smaller of the two sets, by inverse iteration on T
//    (Gram-Schmidt inside clusters), back-transformed by the Householder reflectors:
//      k small ones (e < t): H = C + sum (t - e) v v^T has eigenvalues t and the large e,
//                            g(C) = H^-1 - sum (t - e) / t^2 v v^T;
//      k large ones:         g(C) = sum v v^T / e + P C P / t^2, P = I - sum v v^T,
//                            projected on both sides last, so that its rounding (of size
//                            eps |C| / t^2) stays in the small directions, as the full
//                            decomposition's does.
//    All equal V f(diag(e)) V^T; which one runs is chosen by the work it takes. Above 48
//    rows: the full decomposition by cyclic Jacobi.
//  * RankStrategy::DropRows: rows whose pivot fails are removed in priority order
//    (the lowest-priority conflicting rows go); the inverse of the remaining principal
//    sub-matrix is returned with zeros in the dropped rows and columns.
// Allocation-free once the workspace is sized.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstdint>

namespace multicontact {

enum class RankStrategy { Damped = 0, DropRows = 1 };

/// How Lambda_c^-1 / Lambda_mc^-1 are inverted (see above).
struct RankOptions {
  RankStrategy strategy = RankStrategy::Damped;
  double tolerance = 1e-4;     ///< pivot / eigenvalue threshold of the scaled matrix
  double max_mass = 1e4;       ///< largest effective mass of a translational row [kg]
  double max_inertia = 1e3;    ///< largest effective inertia of a rotational row [kg m^2]
};

/// What the inversion found, reported every cycle.
struct RankReport {
  int rows = 0;             ///< rows of the matrix
  int rank = 0;             ///< numerical rank at the tolerance
  double condition = 1.0;   ///< condition number of the scaled matrix C (see below)
  double min_pivot = 1.0;   ///< smallest relative pivot: sin^2 of a row's angle to the rows before it (1 = orthogonal)
  bool regularized = false; ///< the damped inverse or row dropping was used
  std::uint64_t dropped = 0;///< bit k set: row k was dropped (DropRows) or is degenerate
};
// condition: exact (eigenvalues) whenever the eigen-decomposition ran (near or at a
// singularity); on the subspace paths a lower bound (1 / trace(K^-1)) / trace(P C P);
// otherwise trace(C) trace(C^-1), a cheap upper bound; with independent blocks, the largest
// of the blocks' largest eigenvalues (or bounds) over the smallest of their smallest.

/// Rows up to which the damped inverse uses the tridiagonal eigen-solver below.
constexpr int kTridiagonalEigenRows = 48;

struct RobustInverseWorkspace {
  using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kTridiagonalEigenRows,
                                    kTridiagonalEigenRows>;
  using Solver = Eigen::SelfAdjointEigenSolver<SmallMatrix>;
  explicit RobustInverseWorkspace(int max_rows = 0) { resize(max_rows); }
  void resize(int max_rows);
  Eigen::VectorXd s, eig, tmp;
  Eigen::MatrixXd C, L, V;
  // fixed capacity: compute() never allocates
  Eigen::Tridiagonalization<SmallMatrix> tri;
  Solver eigen;
  Solver::RealVectorType diag;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kTridiagonalEigenRows - 1, 1> subdiag;
  // inverse iteration on the tridiagonal: LU of T - sigma I with partial pivoting (u0, u1,
  // u2: U's diagonals, l: multipliers, swap: row i and i + 1 exchanged), right-hand side
  Eigen::VectorXd u0, u1, u2, l, swap, b;
  Eigen::MatrixXd W;  // m x k: C times the selected eigenvectors
  Eigen::VectorXd subspace;  // the subspace paths' arrays (up to 24 rows)
  Eigen::VectorXi group, first;  // identical rows merged: row i's group, a group's first row
  Eigen::VectorXi block, order;  // independent blocks of C: row i's block, the rows block by block
  Eigen::MatrixXd Cb, Gb;        // one block's C and g(C)
  Eigen::VectorXd sb;            // its rows' scaling
  Eigen::VectorXd count;         // rows per group
};

/// Minv = robust inverse of the symmetric positive semi-definite M (m x m), m <= the
/// workspace size. `reference` (r_i) and `max_size` (max_i, the largest effective mass or
/// inertia of row i) as above. Returns the report; never produces NaN for finite M.
RankReport robustInverse(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> Minv,
                         RobustInverseWorkspace& ws, RankStrategy strategy, double tolerance,
                         const Eigen::Ref<const Eigen::VectorXd>& reference,
                         const Eigen::Ref<const Eigen::VectorXd>& max_size);

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations (small m,
/// allocation-free): on return A is overwritten, eig holds the eigenvalues and V the
/// eigenvectors (columns).
void symmetricEigen(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> eig,
                    Eigen::Ref<Eigen::MatrixXd> V);

}  // namespace multicontact

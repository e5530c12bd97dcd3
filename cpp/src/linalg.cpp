#include "multicontact/linalg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace multicontact {

// Rows up to which the damped inverse tries the subspace paths (their arrays are sized for it;
// above, the eigen path; at 24 rows the complement path still took 0.8x its time: bench_inverse).
constexpr int kSubspaceRows = 24;

void RobustInverseWorkspace::resize(int n) {
  s.setZero(n);
  eig.setZero(n);
  tmp.setZero(n);
  C.setZero(n, n);
  L.setZero(n, n);
  V.setZero(n, n);
  const int k = std::min(n, kTridiagonalEigenRows);
  u0.setZero(k);
  u1.setZero(k);
  u2.setZero(k);
  l.setZero(k);
  swap.setZero(k);
  b.setZero(k);
  W.setZero(n, n);
  subspace.setZero(n >= 3 ? 12 * kSubspaceRows * kSubspaceRows + 3 * kSubspaceRows : 0);  // the subspace paths' arrays (55 kB)
  group.setZero(n);
  first.setZero(n);
  count.setZero(n);
  block.setZero(n);
  order.setZero(n);
  Cb.setZero(n, n);
  sb.setZero(n);
  Gb.setZero(n, n);
}

namespace {

using SmallMatrix = RobustInverseWorkspace::SmallMatrix;

// a . b over n contiguous entries: Eigen's vectorised dot on plain maps (nested block
// expressions cost more than the arithmetic at these lengths, a few to 48)
inline double dot(const double* a, const double* b, int n) {
  if (n <= 0) return 0.0;
  return Eigen::Map<const Eigen::VectorXd>(a, n).dot(Eigen::Map<const Eigen::VectorXd>(b, n));
}

// Lt = L^T of C = L L^T (upper half of Lt, column i = row i of L), in priority order; a pivot
// below t fails: with `drop`, its column stays zero and its bit is set in *dropped, otherwise
// the factorisation stops and returns false. pivot(k) receives each pivot.
bool factorInOrder(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> Lt, double t,
                   bool drop, std::uint64_t* dropped, double* pivots) {
  const int m = static_cast<int>(C.rows());
  const Eigen::Index ld = Lt.outerStride();
  double* lt = Lt.data();
  for (int k = 0; k < m; ++k) {
    double* lk = lt + k * ld;
    const double p = C(k, k) - dot(lk, lk, k);
    if (pivots) pivots[k] = p;
    if (!(p >= t)) {  // also catches NaN
      if (!drop) return false;
      *dropped |= (std::uint64_t(1) << (k & 63));
      for (int i = k; i < m; ++i) lt[k + i * ld] = 0.0;
      continue;
    }
    const double lkk = std::sqrt(p), inv = 1.0 / lkk;
    lk[k] = lkk;
    for (int i = k + 1; i < m; ++i) {
      double* li = lt + i * ld;
      li[k] = (C(i, k) - dot(li, lk, k)) * inv;
    }
  }
  return true;
}

// Linv = L^-1 (lower; rows and columns of failed pivots zero) from Lt above; returns
// trace(C^-1) on the kept rows (the sum of squares of Linv).
double invertFactor(const Eigen::Ref<const Eigen::MatrixXd>& Lt, Eigen::Ref<Eigen::MatrixXd> Linv, int m) {
  const Eigen::Index ld = Lt.outerStride(), lv = Linv.outerStride();
  const double* lt = Lt.data();
  double* li = Linv.data();
  double trace_inv = 0.0;
  for (int j = 0; j < m; ++j) {
    double* lj = li + j * lv;
    for (int i = 0; i < m; ++i) lj[i] = 0.0;
    if (lt[j + j * ld] == 0.0) continue;
    lj[j] = 1.0 / lt[j + j * ld];
    for (int i = j + 1; i < m; ++i) {
      const double* ri = lt + i * ld;  // row i of L: sum_k L(i, k) Linv(k, j), k = j .. i-1
      if (ri[i] == 0.0) continue;
      lj[i] = -dot(ri + j, lj + j, i - j) / ri[i];
    }
    trace_inv += dot(lj + j, lj + j, m - j);
  }
  return trace_inv;
}

// G = w_i w_j (L^-T L^-1)_ij, exactly symmetric.
void productFromInverse(const Eigen::Ref<const Eigen::MatrixXd>& Linv, const double* w, int m,
                        Eigen::Ref<Eigen::MatrixXd> G) {
  const Eigen::Index lv = Linv.outerStride();
  const double* li = Linv.data();
  for (int j = 0; j < m; ++j)
    for (int i = j; i < m; ++i) {
      const double acc = dot(li + i * lv + i, li + j * lv + i, m - i);
      G(i, j) = G(j, i) = (w ? w[i] * w[j] : 1.0) * acc;
    }
}

// LU with partial pivoting of T - sigma I, T symmetric tridiagonal (diagonal d, off-diagonal
// e), n > 0: U has two super-diagonals (u1, u2; u0 holds the reciprocal pivots). A pivot below pivmin is set to pivmin
// (keeping its sign): inverse iteration wants T - sigma I nearly singular, not singular.
void factorShifted(const double* d, const double* e, int n, double sigma, double pivmin,
                   RobustInverseWorkspace& ws) {
  double a = d[0] - sigma, b = n > 1 ? e[0] : 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double c = e[i], dn = d[i + 1] - sigma, en = i + 2 < n ? e[i + 1] : 0.0;
    if (std::abs(a) >= std::abs(c)) {  // keep row i
      if (std::abs(a) < pivmin) a = a < 0 ? -pivmin : pivmin;
      const double li = c / a;
      ws.u0(i) = a, ws.u1(i) = b, ws.u2(i) = 0.0, ws.l(i) = li, ws.swap(i) = 0.0;
      a = dn - li * b;
      b = en;
    } else {  // exchange rows i and i + 1
      const double li = a / c;
      ws.u0(i) = c, ws.u1(i) = dn, ws.u2(i) = en, ws.l(i) = li, ws.swap(i) = 1.0;
      a = b - li * dn;
      b = -li * en;
    }
  }
  if (std::abs(a) < pivmin) a = a < 0 ? -pivmin : pivmin;
  ws.u0(n - 1) = a;
  for (int i = 0; i < n; ++i) ws.u0(i) = 1.0 / ws.u0(i);  // the solves multiply
}

// x <- (T - sigma I)^-1 x with the factorisation above.
void solveShifted(int n, const RobustInverseWorkspace& ws, double* x) {
  const double *u0 = ws.u0.data(), *u1 = ws.u1.data(), *u2 = ws.u2.data(), *l = ws.l.data(), *sw = ws.swap.data();
  for (int i = 0; i + 1 < n; ++i) {  // branch-free row exchange
    const double a = x[i], b = x[i + 1];
    const double top = sw[i] != 0.0 ? b : a, bottom = sw[i] != 0.0 ? a : b;
    x[i] = top;
    x[i + 1] = bottom - l[i] * top;
  }
  x[n - 1] *= u0[n - 1];
  if (n > 1) x[n - 2] = (x[n - 2] - u1[n - 2] * x[n - 1]) * u0[n - 2];
  for (int i = n - 3; i >= 0; --i) x[i] = (x[i] - u1[i] * x[i + 1] - u2[i] * x[i + 2]) * u0[i];
}

// Columns of X (n x k): the eigenvectors of T for the ascending eigenvalues lam[0 .. k-1],
// by inverse iteration (three solves from a fixed pseudo-random start, as LAPACK's dstein
// does it); eigenvalues closer than 1e-3 |T|_1 to the previous one form a cluster, whose
// vectors are orthogonalised against each other after every solve.
void tridiagonalEigenvectors(const double* d, const double* e, int n, const double* lam, int k,
                             Eigen::Ref<Eigen::MatrixXd> X, RobustInverseWorkspace& ws) {
  double tnorm = 0.0;
  for (int i = 0; i < n; ++i)
    tnorm = std::max(tnorm, std::abs(d[i]) + (i > 0 ? std::abs(e[i - 1]) : 0.0) + (i + 1 < n ? std::abs(e[i]) : 0.0));
  const double eps = std::numeric_limits<double>::epsilon();
  const double pivmin = std::max(eps * tnorm, std::numeric_limits<double>::min());
  const double ortol = 1e-3 * tnorm;
  int cluster = 0;  // first column of the current cluster
  double sigma = 0.0;
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;
  for (int j = 0; j < k; ++j) {
    double shift = lam[j];
    if (j > 0 && lam[j] - lam[j - 1] < ortol) {
      shift = std::max(shift, sigma + 10.0 * eps * std::abs(lam[j]));  // dstein's perturbation
    } else {
      cluster = j;
    }
    sigma = shift;
    factorShifted(d, e, n, sigma, pivmin, ws);
    double* x = X.col(j).data();
    for (int i = 0; i < n; ++i) {  // xorshift: deterministic, roughly uniform in [-1, 1]
      seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
      x[i] = static_cast<double>(seed >> 11) * (2.0 / 9007199254740992.0) - 1.0;
    }
    for (int it = 0; it < 3; ++it) {
      solveShifted(n, ws, x);
      for (int c = cluster; c < j; ++c) {  // plain loops: tiny vectors, many of them
        const double* y = X.col(c).data();
        double dot = 0.0;
        for (int i = 0; i < n; ++i) dot += x[i] * y[i];
        for (int i = 0; i < n; ++i) x[i] -= dot * y[i];
      }
      double norm = 0.0;
      for (int i = 0; i < n; ++i) norm += x[i] * x[i];
      norm = std::sqrt(norm);
      if (!(norm > 0.0) || !std::isfinite(norm)) {  // cannot happen for finite T; keep a unit vector
        for (int i = 0; i < n; ++i) x[i] = 0.0;
        x[j % n] = 1.0;
        break;
      }
      for (int i = 0; i < n; ++i) x[i] /= norm;
    }
  }
}

// X <- Q X, Q = H_0 ... H_{n-2} of the tridiagonalisation (H_i = I - h_i v_i v_i^T, v_i = 1 at
// i + 1 and the matrix's column i below it).
void applyQ(const SmallMatrix& packed, const Eigen::Ref<const Eigen::VectorXd>& h, int n,
            Eigen::Ref<Eigen::MatrixXd> X) {
  for (int i = n - 2; i >= 0; --i) {
    const double hi = h(i);
    if (hi == 0.0) continue;
    const double* v = packed.col(i).data();  // v[i + 1] = 1 implied
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      double* x = X.col(j).data();
      double w = x[i + 1];
      for (int r = i + 2; r < n; ++r) w += v[r] * x[r];
      w *= hi;
      x[i + 1] -= w;
      for (int r = i + 2; r < n; ++r) x[r] -= w * v[r];
    }
  }
}

// Number of eigenvalues of T (diagonal d, off-diagonal e) below x: negative pivots of the
// LDL^T factorisation of T - x I (Sturm count).
int sturmCount(const double* d, const double* e, int n, double x) {
  int count = 0;
  double q = d[0] - x;
  const double tiny = std::numeric_limits<double>::min();
  for (int i = 0;; ++i) {
    if (q == 0.0) q = -tiny;
    count += q < 0.0;
    if (i + 1 >= n) break;
    q = d[i + 1] - x - e[i] * e[i] / q;
  }
  return count;
}

// G = C^-1 when every eigenvalue of C is >= t (then the damped inverse is the exact one):
// Cholesky, and trace(C^-1) <= 1 / t as the test (1 / e_min <= trace(C^-1)). False otherwise.
bool exactInverse(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G,
                  RobustInverseWorkspace& ws, double t) {
  const int m = static_cast<int>(C.rows());
  auto Lt = ws.L.topLeftCorner(m, m);
  if (!factorInOrder(C, Lt, t, false, nullptr, nullptr)) return false;
  auto Linv = ws.V.topLeftCorner(m, m);
  const double ti = invertFactor(Lt, Linv, m);
  if (!(ti * t <= 1.0)) return false;
  productFromInverse(Linv, nullptr, m, G);
  return true;
}

// The damped inverse's filter on the eigenvalues e (clamped at 0): inv = 1 / e where e >= t,
// e / t^2 below (see the header). Returns the rank; emin, emax: the extreme eigenvalues.
int filterEigenvalues(const Eigen::Ref<const Eigen::VectorXd>& eig, double t, Eigen::Ref<Eigen::VectorXd> inv,
                      double& emin, double& emax) {
  int rank = 0;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    const double e = std::max(eig(i), 0.0);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
    if (e >= t) {
      inv(i) = 1.0 / e;
      ++rank;
    } else {
      inv(i) = e / (t * t);
    }
  }
  return rank;
}

// G = V diag(inv) V^T, exactly symmetric (the lower half copied); E: m x m scratch.
void assemble(const Eigen::Ref<const Eigen::MatrixXd>& V, const Eigen::Ref<const Eigen::VectorXd>& inv,
              Eigen::Ref<Eigen::MatrixXd> E, Eigen::Ref<Eigen::MatrixXd> G) {
  const Eigen::Index m = V.rows();
  E = V * inv.asDiagonal();
  G.noalias() = E * V.transpose();
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = j + 1; i < m; ++i) G(j, i) = G(i, j);
}

// g(C) for m <= 2 in closed form: one Jacobi rotation diagonalises a 2 x 2 matrix (the
// tridiagonal path's set-up costs several times the arithmetic at this size).
int dampedEigenSmall(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G, double t,
                     double& emin, double& emax) {
  const int m = static_cast<int>(C.rows());
  double e[2], c = 1.0, s = 0.0;
  if (m == 1) {
    e[0] = C(0, 0);
  } else {
    const double a = C(0, 0), b = C(1, 0), d = C(1, 1);
    double r = 0.0;  // tan of the rotation that zeroes b (as symmetricEigen's)
    if (b != 0.0) {
      const double theta = (d - a) / (2.0 * b);
      r = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
      c = 1.0 / std::sqrt(r * r + 1.0), s = r * c;
    }
    e[0] = a - r * b, e[1] = d + r * b;  // eigenvectors (c, -s) and (s, c)
  }
  Eigen::Vector2d eig(e[0], m == 2 ? e[1] : 0.0), inv;
  const int rank = filterEigenvalues(eig.head(m), t, inv.head(m), emin, emax);
  if (m == 1) {
    G(0, 0) = inv(0);
  } else {
    G(0, 0) = c * c * inv(0) + s * s * inv(1);
    G(1, 1) = s * s * inv(0) + c * c * inv(1);
    G(1, 0) = G(0, 1) = c * s * (inv(1) - inv(0));
  }
  return rank;
}

// g(C) for 3 <= m <= kJacobiRows in local storage: cyclic Jacobi on the symmetric matrix (the
// lower half of C), each rotation updating rows and columns p, q once. At this size the
// tridiagonal path's set-up (Householder objects, QR with vector updates) costs several
// times the rotations.
constexpr int kJacobiRows = 4;
int dampedEigenJacobi(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G, double t,
                      double& emin, double& emax) {
  const int m = static_cast<int>(C.rows());
  double a[kJacobiRows][kJacobiRows], v[kJacobiRows][kJacobiRows];
  double scale = 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      a[i][j] = i >= j ? C(i, j) : C(j, i);
      v[i][j] = i == j ? 1.0 : 0.0;
      scale += a[i][j] * a[i][j];
    }
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < m; ++p)
      for (int q = p + 1; q < m; ++q) off += a[p][q] * a[p][q];
    if (off <= 1e-30 * scale || off == 0.0) break;  // as symmetricEigen
    for (int p = 0; p < m; ++p)
      for (int q = p + 1; q < m; ++q) {
        const double apq = a[p][q];
        if (apq == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);  // the rotation that zeroes a_pq
        const double r = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(r * r + 1.0), s = r * c;
        for (int k = 0; k < m; ++k) {
          if (k == p || k == q) continue;
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = a[p][k] = c * akp - s * akq;
          a[k][q] = a[q][k] = s * akp + c * akq;
        }
        a[p][p] -= r * apq;
        a[q][q] += r * apq;
        a[p][q] = a[q][p] = 0.0;
        for (int k = 0; k < m; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  Eigen::Matrix<double, kJacobiRows, 1> eig, inv;
  for (int i = 0; i < m; ++i) eig(i) = a[i][i];
  const int rank = filterEigenvalues(eig.head(m), t, inv.head(m), emin, emax);
  for (int j = 0; j < m; ++j)  // G = V diag(inv) V^T, exactly symmetric
    for (int i = j; i < m; ++i) {
      double acc = 0.0;
      for (int k = 0; k < m; ++k) acc += v[i][k] * inv(k) * v[j][k];
      G(i, j) = G(j, i) = acc;
    }
  return rank;
}

// g(C) from the large invariant subspace alone, for a spectrum that splits far from t (rows
// nearly equal to others, e.g. contacts 1 um apart: eigenvalues ~1e-12 beside ~0.1). The rows
// that pass the Cholesky in priority order span it to first order; orthogonal iteration
// Q <- orth(C Q) closes in by sigma / lambda per step (sigma: the largest eigenvalue left out,
// lambda: the smallest one kept). With K = Q^T C Q,
//   g(C) = Q K^-1 Q^T + P C P / t^2,  P = I - Q Q^T,
// the eigen path's second formula with the large set's eigenvectors replaced by any
// orthonormal basis of their span. Taken only when every kept eigenvalue is >= t
// (1 / trace(K^-1) >= t, or K - t I positive definite), every other one < t (trace(P C P) < t)
// and the residual |C Q - Q K| bounds the error in g below the rounding of P C P / t^2,
// eps |C| / t^2 (spanAccurate); otherwise -1 (the eigen path decides). emin, emax: the bounds
// sigma and lambda (their ratio a lower bound on the condition number).
// The coupling left out, R = P C Q with |R| = res, moves g to first order by |R| times f's divided
// differences between the two sets (Daleckii-Krein): at most f's slope, 1 / t^2, and at most g's
// largest value (1 / max(lambda, t) on the large set, sigma / t^2 on the small one) over the gap
// lambda - sigma (f > 0), i.e. the span's angle theta <= res / (lambda - sigma) times that value.
// A span is accurate enough when that stays within the eigen path's own rounding, eps |C| / t^2
// (|C| <= trace C), and theta <= 1e-9 (the second-order terms, theta |R| / t^2, far below it). The
// slope bound decides where the gap is narrower than about t: there a residual at rounding
// (eps |C|) is enough.
bool spanAccurate(double res, double lambda, double sigma, double t, double trace_c) {
  const double gap = lambda - sigma;
  if (!(gap > 0.0)) return false;
  const double theta = res / gap, t2 = t * t;
  const double moved = std::min(res / t2, theta * std::max(1.0 / std::max(lambda, t), sigma / t2));
  return theta <= 1e-9 && moved <= std::numeric_limits<double>::epsilon() * trace_c / t2;
}

// Its rows are known at compile time (M = m, three to kSubspaceExactRows): every product's inner
// loop runs over a column's M rows, unrolled. With the size known only at run time the loops'
// set-up costs more than the arithmetic (m = 6: 1.31 against 0.45 us; bench_inverse); above
// eight rows the path below, in blocks of the kept and failed rows, does less work.
constexpr int kSubspaceExactRows = 8;
//
// L L^T = K (n x n, lower halves, leading dimension M); false on a pivot that is not positive.
template <int M>
[[gnu::always_inline]] inline bool smallCholesky(const double* K, double* L, int n) {
  const double tiny = std::numeric_limits<double>::min();
  for (int j = 0; j < n; ++j) {
    double p = K[j + j * M];
    for (int k = 0; k < j; ++k) p -= L[j + k * M] * L[j + k * M];
    if (!(p >= tiny)) return false;  // also catches NaN
    const double d = std::sqrt(p), inv = 1.0 / d;
    L[j + j * M] = d;
    for (int i = j + 1; i < n; ++i) {
      double a = K[i + j * M];
      for (int k = 0; k < j; ++k) a -= L[i + k * M] * L[j + k * M];
      L[i + j * M] = a * inv;
    }
  }
  return true;
}

// Q = W L^-T (columns: W = Q L^T, L lower n x n), i.e. Q orthonormal when L L^T = W^T W.
template <int M>
[[gnu::always_inline]] inline void rightSolveLowerTransposed(const double* __restrict W, const double* __restrict L, int n, double* __restrict Q) {
  for (int j = 0; j < n; ++j) {
    double* q = Q + j * M;
    for (int i = 0; i < M; ++i) q[i] = W[i + j * M];
    for (int p = 0; p < j; ++p) {
      const double l = L[j + p * M];
      const double* qp = Q + p * M;
      for (int i = 0; i < M; ++i) q[i] -= l * qp[i];
    }
    const double inv = 1.0 / L[j + j * M];
    for (int i = 0; i < M; ++i) q[i] *= inv;
  }
}

// O = A B (A M x k, B k x n), or O -= A B^T (B n x k), column by column. No argument overlaps
// another (__restrict: the column updates then run without the overlap checks).
template <int M, bool transB = false, bool subtract = false>
void productInto(double* __restrict O, const double* __restrict A, const double* __restrict B, int k, int n) {
  for (int j = 0; j < n; ++j) {
    double* o = O + j * M;
    if (!subtract)
      for (int i = 0; i < M; ++i) o[i] = 0.0;
    for (int p = 0; p < k; ++p) {
      const double b = (subtract ? -1.0 : 1.0) * (transB ? B[j + p * M] : B[p + j * M]);
      const double* a = A + p * M;
      for (int i = 0; i < M; ++i) o[i] += b * a[i];
    }
  }
}

// O = A^T B (A M x k, B M x n; O k x n): dots of columns; `lower`: only i >= j (a Gram matrix
// whose Cholesky reads its lower half).
template <int M>
void transposedProduct(double* __restrict O, const double* __restrict A, const double* __restrict B, int k, int n,
                       bool lower = false) {
  for (int j = 0; j < n; ++j)
    for (int i = lower ? j : 0; i < k; ++i) {
      double acc = 0.0;
      for (int r = 0; r < M; ++r) acc += A[r + i * M] * B[r + j * M];
      O[i + j * M] = acc;
    }
}

// Orthogonal-iteration steps at most: with the PUMA560's contacts copied 3 mm away, four left 86 %
// of its states to the eigen path, eight take all of them (bench_inverse ... offset=3e-3: the
// inverse 1.25-1.31x Eigen's full decomposition before, 0.72-0.79x now).
constexpr int kSubspaceSteps = 8;

// Where 1 / trace(K^-1) < t (a bound only; K kl x kl, both halves; L scratch): true when K - t I
// is positive definite (its Cholesky), i.e. every Ritz value >= t, with lambda = t + 1 /
// trace((K - t I)^-1), a lower bound on the smallest (and by interlacing on the eigenvalue it
// stands for). Out of line: the loop takes it only where that bound fails.
template <int M>
[[gnu::noinline]] bool keptAboveT(const double* K, double* L, int kl, double t, double& lambda) {
  double a[M * M];
  for (int j = 0; j < kl; ++j)
    for (int i = j; i < kl; ++i) a[i + j * M] = K[i + j * M] - (i == j ? t : 0.0);
  if (!smallCholesky<M>(a, L, kl)) return false;
  double tr = 0.0, y[M];  // trace((K - t I)^-1) = |L^-1|_F^2, L^-1 column by column
  for (int j = 0; j < kl; ++j)
    for (int i = j; i < kl; ++i) {
      double acc = i == j ? 1.0 : 0.0;
      for (int k = j; k < i; ++k) acc -= L[i + k * M] * y[k];
      y[i] = acc / L[i + i * M];
      tr += y[i] * y[i];
    }
  lambda = t + 1.0 / tr;
  return true;
}

// The orthogonal iteration on a basis of kl columns: W on entry the start (C times it), X the
// fallback start C E; on acceptance (1) Q, W = C Q, K's factor L, X = L^-1, lambda and sigma;
// -1: leave.
template <int M>
int orthogonalIteration(const double* __restrict C, double* __restrict W, double* __restrict Q, double* __restrict K,
                        double* __restrict L, double* __restrict X, const int kl, double t, double trace_c,
                        double& lambda, double& sigma) {
  if (kl <= 0 || kl >= M) __builtin_unreachable();  // (the loops' trip counts bounded for the compiler)
  double res_prev = 0.0;
  for (int it = 0;; ++it) {
    // Q = orth(W) by Cholesky QR (W^T W = L L^T, Q = W L^-T): the columns are far from dependent
    transposedProduct<M>(K, W, W, kl, kl, true);
    if (!smallCholesky<M>(K, L, kl)) {
      if (it > 0) return -1;
      for (int i = 0; i < M * kl; ++i) W[i] = X[i];  // from C E (X is free until the residual)
      transposedProduct<M>(K, W, W, kl, kl, true);
      if (!smallCholesky<M>(K, L, kl)) return -1;
    }
    rightSolveLowerTransposed<M>(W, L, kl, Q);
    if (it == 0) {  // the start's columns far from orthogonal: a second Cholesky QR (above)
      transposedProduct<M>(K, Q, Q, kl, kl, true);
      if (!smallCholesky<M>(K, L, kl)) return -1;
      rightSolveLowerTransposed<M>(Q, L, kl, W);
      for (int i = 0; i < M * kl; ++i) Q[i] = W[i];
    }
    productInto<M>(W, C, Q, M, kl);               // W = C Q
    transposedProduct<M>(K, Q, W, kl, kl, true);  // K = Q^T C Q (lower half)
    double res = 0.0, trace_k = 0.0;
    for (int j = 0; j < kl; ++j) {
      trace_k += K[j + j * M];
      for (int i = 0; i < j; ++i) K[i + j * M] = K[j + i * M];  // the upper half mirrored
    }
    for (int j = 0; j < kl; ++j) {  // |C Q - Q K|^2, the residual in X's column 0
      double* r = X;
      for (int i = 0; i < M; ++i) r[i] = W[i + j * M];
      for (int p = 0; p < kl; ++p) {
        const double k = K[p + j * M];
        const double* qp = Q + p * M;
        for (int i = 0; i < M; ++i) r[i] -= k * qp[i];
      }
      for (int i = 0; i < M; ++i) res += r[i] * r[i];
    }
    if (!smallCholesky<M>(K, L, kl)) return -1;
    // X = L^-1 (lower), trace(K^-1) = |L^-1|_F^2
    double trace_kinv = 0.0;
    for (int j = 0; j < kl; ++j) {
      X[j + j * M] = 1.0 / L[j + j * M];
      for (int i = j + 1; i < kl; ++i) {
        double acc = 0.0;
        for (int k = j; k < i; ++k) acc += L[i + k * M] * X[k + j * M];
        X[i + j * M] = -acc / L[i + i * M];
      }
      for (int i = j; i < kl; ++i) trace_kinv += X[i + j * M] * X[i + j * M];
    }
    lambda = 1.0 / trace_kinv;                  // <= the smallest kept eigenvalue
    sigma = std::max(trace_c - trace_k, 0.0);   // about the sum of the others
    if (!(lambda > 0.0) || !(sigma < t)) return -1;
    res = std::sqrt(res);
    if (!(lambda >= t) && !keptAboveT<M>(K, L, kl, t, lambda)) return -1;  // a kept eigenvalue below t
    if (spanAccurate(res, lambda, sigma, t, trace_c)) return 1;
    if (it >= kSubspaceSteps - 1) return -1;
    // A spectrum that splits near t converges slowly or not within the steps, and the eigen path
    // runs after them (the failed steps cost about as much as the eigen path). Leave as soon as
    // the residual, shrinking at its last observed rate (the fast components decay first, so
    // later steps shrink it less), would still be 10x above the accuracy bound after the steps
    // left; not near the rounding floor, where the residual only fluctuates (a review's case:
    // 5e-16, 2e-15, 8e-16, 2e-16, accepted at the fourth step). A wrong guess costs only time
    // and rounding: the eigen path's result meets the same bound (the bench_inverse set-ups,
    // copies 1 um to 10 cm away, counted: this path accepted the same matrices with the exit
    // as without it).
    if (it > 0 && res > 1e3 * std::numeric_limits<double>::epsilon() * trace_c) {
      const double rate = res / res_prev;
      double reach = res;
      for (int k = it; k < kSubspaceSteps - 1; ++k) reach *= rate;
      if (!(rate < 1.0) || !spanAccurate(0.1 * reach, lambda, sigma, t, trace_c)) return -1;
    }
    res_prev = res;
  }
}

// `dropped`: the rows that failed the Cholesky; `scratch`: six M x M arrays.
template <int M>
int dampedSubspace(const Eigen::Ref<const Eigen::MatrixXd>& Cin, Eigen::Ref<Eigen::MatrixXd> G, double t,
                   double& emin, double& emax, std::uint64_t dropped, double* scratch) {
  const int kl = M - __builtin_popcountll(dropped);
  if (kl <= 0 || kl >= M) return -1;
  double* const C = scratch, * const W = C + M * M, * const Q = W + M * M, * const K = Q + M * M,
         * const L = K + M * M, * const X = L + M * M;
  double trace_c = 0.0;
  for (int j = 0; j < M; ++j)
    for (int i = 0; i < M; ++i) C[i + j * M] = Cin(i, j);
  for (int j = 0; j < M; ++j) trace_c += C[j + j * M];
  // The start: two power steps from the kept rows' coordinates, W = C^2 E (X = C E, the kept
  // columns of C): the first residual smaller by sigma / lambda than from C E, a step saved for
  // one product (the PUMA560's contacts copied 1 cm away: 5.1 -> 4.1 steps per inverse, 1 um:
  // 1.4 -> 1.0). W's condition number is about the kept eigenvalues' spread s squared, so one
  // Cholesky QR leaves Q^T Q - I at about eps s^4 (up to 2e-10 at 1 um); a second one at the
  // first step brings the first basis to rounding (Cholesky QR twice; later steps, from C Q, keep
  // about eps s^2), so that K is a Rayleigh quotient and the residual |C Q - Q K| measures the span (with Q^T Q - I left, an error |Q^T Q - I|^2
  // lambda_max lambda / t^2 of |g| in the large directions: a review's estimate up to ~1e-10).
  // Where W fails the Cholesky (s >~ 1e4), the start is C E.
  for (int j = 0, c = 0; j < M; ++j)
    if (!((dropped >> j) & 1)) {
      for (int i = 0; i < M; ++i) X[i + c * M] = C[i + j * M];
      ++c;
    }
  productInto<M>(W, C, X, M, kl);
  double lambda = 0.0, sigma = 0.0;
  if (orthogonalIteration<M>(C, W, Q, K, L, X, kl, t, trace_c, lambda, sigma) < 0) return -1;
  for (int j = 0; j < kl; ++j)  // L^-1 into K (X is needed below)
    for (int i = j; i < kl; ++i) K[i + j * M] = X[i + j * M];
  // Y = Q L^-T (M x kl): Q K^-1 Q^T = Y Y^T; into L (free now)
  double* Y = L;
  for (int j = 0; j < kl; ++j) {
    double* y = Y + j * M;
    for (int i = 0; i < M; ++i) y[i] = 0.0;
    for (int p = 0; p <= j; ++p) {  // (L^-T)(p, j) = (L^-1)(j, p)
      const double l = K[j + p * M];
      const double* qp = Q + p * M;
      for (int i = 0; i < M; ++i) y[i] += l * qp[i];
    }
  }
  // P C P with P = I - Q Q^T, projected on both sides last (as the eigen path's): X = C P, X = P X, X = X P
  for (int i = 0; i < M * M; ++i) X[i] = C[i];
  productInto<M, true, true>(X, W, Q, kl, M);   // X = C - (C Q) Q^T
  transposedProduct<M>(K, Q, X, kl, M);          // R = Q^T X (kl x M, in K)
  for (int j = 0; j < M; ++j)                    // X -= Q R
    for (int p = 0; p < kl; ++p) {
      const double r = K[p + j * M];
      const double* qp = Q + p * M;
      double* x = X + j * M;
      for (int i = 0; i < M; ++i) x[i] -= r * qp[i];
    }
  productInto<M>(W, X, Q, M, kl);                // W = X Q
  productInto<M, true, true>(X, W, Q, kl, M);    // X -= W Q^T
  sigma = 0.0;
  for (int i = 0; i < M; ++i) sigma += X[i + i * M];
  if (!(sigma < t)) return -1;
  const double t2 = t * t;
  for (int j = 0; j < M; ++j)
    for (int i = j; i < M; ++i) {
      double acc = 0.0;
      for (int p = 0; p < kl; ++p) acc += Y[i + p * M] * Y[j + p * M];
      G(i, j) = G(j, i) = 0.5 * (X[i + j * M] + X[j + i * M]) / t2 + acc;
    }
  emin = std::max(sigma, 0.0);
  emax = lambda;
  return kl;
}

// Dense helpers on compact column-major blocks (leading dimension = rows) for the path below,
// written as column updates (contiguous, independent lanes) or short dots with four chains: at
// a few rows the adds' latency, not their count, bounds the work. Output and inputs never overlap
// (__restrict: without it every column update reloads and rechecks; the 12-row case 4.3 -> 3.6 us
// with the lower-half G below, a microbenchmark of this path alone).
inline double shortDot(const double* a, const double* b, int n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

// O (m x n) = (accumulate ? O : 0) + alpha A B, A m x k, B k x n.
void multiplyNN(double* __restrict O, const double* __restrict A, const double* __restrict B, int m, int k, int n,
                double alpha, bool accumulate) {
  for (int j = 0; j < n; ++j) {
    double* o = O + j * m;
    if (!accumulate)
      for (int i = 0; i < m; ++i) o[i] = 0.0;
    for (int p = 0; p < k; ++p) {
      const double b = alpha * B[p + j * k];
      const double* a = A + p * m;
      for (int i = 0; i < m; ++i) o[i] += b * a[i];
    }
  }
}

// O (k x n) = (accumulate ? O : 0) + alpha A^T B, A m x k, B m x n.
void multiplyTN(double* __restrict O, const double* __restrict A, const double* __restrict B, int m, int k, int n,
                double alpha, bool accumulate) {
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < k; ++i) {
      const double v = alpha * shortDot(A + i * m, B + j * m, m);
      O[i + j * k] = accumulate ? O[i + j * k] + v : v;
    }
}

// Symmetric part of the n x n S, in place (exactly symmetric).
void symmetrize(double* S, int n) {
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i) S[i + j * n] = S[j + i * n] = 0.5 * (S[i + j * n] + S[j + i * n]);
}

// S = L L^T in place (n x n, lower; the upper half zeroed), r: the reciprocal pivots; false on a
// pivot that is not positive (also NaN).
bool choleskyInPlace(double* S, double* r, int n) {
  for (int j = 0; j < n; ++j) {
    double* sj = S + j * n;
    for (int k = 0; k < j; ++k) {  // column j -= L(j, k) column k (rows j..n-1)
      const double l = S[j + k * n];
      const double* sk = S + k * n;
      for (int i = j; i < n; ++i) sj[i] -= l * sk[i];
    }
    if (!(sj[j] > 0.0)) return false;
    const double d = std::sqrt(sj[j]);
    r[j] = 1.0 / d;
    sj[j] = d;
    for (int i = j + 1; i < n; ++i) sj[i] *= r[j];
    for (int i = 0; i < j; ++i) sj[i] = 0.0;
  }
  return true;
}

// B (n x k) <- L^-1 B (forward substitution as column updates); r: L's reciprocal pivots. Each
// step p runs over all k columns (independent chains: a substitution is a chain of n steps).
void solveLower(const double* __restrict L, const double* __restrict r, double* __restrict B, int n, int k) {
  for (int p = 0; p < n; ++p) {
    const double* l = L + p * n;
    for (int j = 0; j < k; ++j) {
      double* b = B + j * n;
      const double v = (b[p] *= r[p]);
      for (int i = p + 1; i < n; ++i) b[i] -= v * l[i];
    }
  }
}

// B (n x k) <- L^-T B (back substitution: dots with L's columns), all columns per step.
void solveLowerTransposed(const double* __restrict L, const double* __restrict r, double* __restrict B, int n,
                          int k) {
  for (int p = n - 1; p >= 0; --p) {
    const double* l = L + p * n + p + 1;
    for (int j = 0; j < k; ++j) {
      double* b = B + j * n;
      b[p] = (b[p] - shortDot(l, b + p + 1, n - p - 1)) * r[p];
    }
  }
}

// The same g(C) from the Cholesky's complement, for m rows at run time. With the kept rows K
// (kl of them) and the failed ones F (ks) of the priority-order Cholesky, A = C_KK, B = C_KF,
// D = C_FF, X = A^-1 B: the large set's first estimate span(C E_K) is span [I; X^T] (K rows
// first), its orthogonal complement span [-X; I] =: N0, and C N0 = [0; S], S = D - B^T A^-1 B
// (the Schur complement, small). One Newton step on the invariant-subspace equation (the same
// as one power step) gives X1 = X + A^-1 X Z, Z = Mn^-1 S, Mn = N0^T N0 = I + X^T X, after which
// C N1 = N0 Z for N1 = [-X1; I], so the span's residual is at most |A^-1 X Z| |Z| (quadratic:
// sigma^2 / lambda^2 against the first estimate's sigma / lambda) and N1^T C N1 = S + Z^T X^T A^-1 X Z.
// Then, with Q1 = [I; X1^T], K1 = Q1^T C Q1 and Mn1 = N1^T N1,
//   g(C) = Q1 K1^-1 Q1^T + N1 Mn1^-1 (N1^T C N1) Mn1^-1 N1^T / t^2
// (the formula above in these bases), taken when every kept eigenvalue is >= t (1 / trace as
// above), every other one < t (trace(Mn1^-1 N1^T C N1)) and the residual bounds the span's angle
// as above (spanAccurate), and its bases are well conditioned (below); otherwise -1. Its work is in blocks of kl and ks rows, not m x m projections; the
// small part is N1 (...) N1^T, so its rounding (S's, of size eps |C|) stays in the small directions.
constexpr double kMaxBasisCondition2 = 8.0;  // rounding grown at most ~64x: the accuracy test's 64 eps
int dampedComplement(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G, double t,
                     double& emin, double& emax, std::uint64_t dropped, double* scratch) {
  const int m = static_cast<int>(C.rows());
  const int ks = __builtin_popcountll(dropped), kl = m - ks;
  if (kl <= 0 || ks <= 0) return -1;
  int ki[kSubspaceRows], fi[kSubspaceRows];
  for (int i = 0, a = 0, b = 0; i < m; ++i) {
    if ((dropped >> i) & 1) fi[b++] = i; else ki[a++] = i;
  }
  const int n2 = m * m;
  double *A = scratch, *La = A + n2, *B = La + n2, *D = B + n2, *X = D + n2, *S = X + n2, *Z = S + n2,
         *T1 = Z + n2, *T2 = T1 + n2, *Y = T2 + n2, *U = Y + n2, *ra = U + n2, *rn = ra + m, *rk = rn + m;
  for (int j = 0; j < kl; ++j)
    for (int i = 0; i < kl; ++i) A[i + j * kl] = La[i + j * kl] = C(ki[i], ki[j]);
  for (int j = 0; j < ks; ++j) {
    for (int i = 0; i < kl; ++i) B[i + j * kl] = C(ki[i], fi[j]);
    for (int i = 0; i < ks; ++i) D[i + j * ks] = C(fi[i], fi[j]);
  }
  if (!choleskyInPlace(La, ra, kl)) return -1;
  double* H = T1;  // La^-1 B; X = La^-T H; S = D - H^T H
  for (int i = 0; i < kl * ks; ++i) H[i] = B[i];
  solveLower(La, ra, H, kl, ks);
  for (int i = 0; i < kl * ks; ++i) X[i] = H[i];
  solveLowerTransposed(La, ra, X, kl, ks);
  for (int i = 0; i < ks * ks; ++i) S[i] = D[i];
  multiplyTN(S, H, H, kl, ks, ks, -1.0, true);
  symmetrize(S, ks);
  // Mn = I + X^T X = Ln Ln^T (>= I); Z = Mn^-1 S
  double* Ln = T2;
  multiplyTN(Ln, X, X, kl, ks, ks, 1.0, false);
  for (int i = 0; i < ks; ++i) Ln[i + i * ks] += 1.0;
  // The bases [I; X^T] and [-X; I] are not orthonormal: K1 below is formed in the first, whose
  // condition number squared, 1 + |X|^2, is at most Mn's largest row sum; rounding grows by about
  // its square. A failed row nearly equal to one kept row gives X near a selection, Mn near 2 I;
  // nearly parallel kept rows (A ill-conditioned) give a large X: then the eigen path.
  double mn_norm = 0.0;
  for (int i = 0; i < ks; ++i) {
    double row = 0.0;
    for (int j = 0; j < ks; ++j) row += std::abs(Ln[i + j * ks]);
    mn_norm = std::max(mn_norm, row);
  }
  if (!(mn_norm <= kMaxBasisCondition2)) return -1;
  if (!choleskyInPlace(Ln, rn, ks)) return -1;
  for (int i = 0; i < ks * ks; ++i) Z[i] = S[i];
  solveLower(Ln, rn, Z, ks, ks);
  solveLowerTransposed(Ln, rn, Z, ks, ks);
  double trace_z = 0.0;  // the small eigenvalues' sum to first order (sigma below): no split, no path
  for (int i = 0; i < ks; ++i) trace_z += Z[i + i * ks];
  if (!(trace_z < t)) return -1;
  // the Newton step: dX = A^-1 X Z = La^-T P, P = La^-1 X Z (kept in Y); the residual's bound
  // |dX| |Z|; S1 = N1^T C N1 = S + Z^T X^T A^-1 X Z = S + P^T P
  double *dX = T1, *P = Y;
  multiplyNN(dX, X, Z, kl, ks, ks, 1.0, false);
  solveLower(La, ra, dX, kl, ks);
  for (int i = 0; i < kl * ks; ++i) P[i] = dX[i];
  solveLowerTransposed(La, ra, dX, kl, ks);
  const double res = std::sqrt(shortDot(dX, dX, kl * ks) * shortDot(Z, Z, ks * ks));
  multiplyTN(S, P, P, kl, ks, ks, 1.0, true);
  symmetrize(S, ks);
  for (int i = 0; i < kl * ks; ++i) X[i] += dX[i];  // X1
  // Mn1 = I + X1^T X1 = Ln Ln^T; Ts = Ln^-1 S1 Ln^-T (in Z; V = Ln^-1 S1 in T1); sigma = trace(Ts)
  multiplyTN(Ln, X, X, kl, ks, ks, 1.0, false);
  for (int i = 0; i < ks; ++i) Ln[i + i * ks] += 1.0;
  if (!choleskyInPlace(Ln, rn, ks)) return -1;
  double *V = T1, *Ts = Z;
  for (int i = 0; i < ks * ks; ++i) V[i] = S[i];
  solveLower(Ln, rn, V, ks, ks);
  for (int j = 0; j < ks; ++j)
    for (int i = 0; i < ks; ++i) Ts[i + j * ks] = V[j + i * ks];
  solveLower(Ln, rn, Ts, ks, ks);
  symmetrize(Ts, ks);
  double sigma = 0.0;
  for (int i = 0; i < ks; ++i) sigma += Ts[i + i * ks];
  if (!(std::max(sigma, 0.0) < t)) return -1;
  // K1 = A + B X1^T + X1 F1, F1 = B^T + D X1^T (ks x kl, in T1; X1^T in Y)
  double *X1t = Y, *F1 = T1;
  for (int j = 0; j < ks; ++j)
    for (int i = 0; i < kl; ++i) X1t[j + i * ks] = X[i + j * kl];
  for (int j = 0; j < kl; ++j)
    for (int i = 0; i < ks; ++i) F1[i + j * ks] = B[j + i * kl];
  multiplyNN(F1, D, X1t, ks, ks, kl, 1.0, true);
  multiplyNN(A, B, X1t, kl, ks, kl, 1.0, true);
  multiplyNN(A, X, F1, kl, ks, kl, 1.0, true);
  symmetrize(A, kl);
  double* Lk = A;
  if (!choleskyInPlace(Lk, rk, kl)) return -1;
  // Yt = Lk^-1 Q1^T (kl x m; the rows of Y = Q1 Lk^-T as columns): column ki[i] = Lk^-1 e_i,
  // column fi[j] = Lk^-1 X1(:, j); |Y|^2 = trace(K1^-1 Q1^T Q1) >= 1 / lambda_min
  double* Yt = T1;  // (F1 is no longer needed; Ln, in T2, is)
  for (int c = 0; c < m; ++c) {
    double* y = Yt + c * kl;
    for (int i = 0; i < kl; ++i) y[i] = 0.0;
  }
  for (int i = 0; i < kl; ++i) Yt[i + ki[i] * kl] = 1.0;
  for (int j = 0; j < ks; ++j)
    for (int i = 0; i < kl; ++i) Yt[i + fi[j] * kl] = X[i + j * kl];
  solveLower(Lk, rk, Yt, kl, m);
  const double lambda = 1.0 / shortDot(Yt, Yt, kl * m);  // <= the smallest kept eigenvalue
  double trace_c = 0.0;
  for (int i = 0; i < m; ++i) trace_c += C(i, i);
  if (!(lambda >= t) || !spanAccurate(res, lambda, sigma, t, trace_c)) return -1;
  // Ut = Ln^-1 N1^T (ks x m): column ki[i] = -Ln^-1 X1(i, :)^T, column fi[j] = Ln^-1 e_j
  double* Ut = U;
  for (int i = 0; i < kl; ++i)
    for (int c = 0; c < ks; ++c) Ut[c + ki[i] * ks] = -X1t[c + i * ks];
  for (int j = 0; j < ks; ++j)
    for (int c = 0; c < ks; ++c) Ut[c + fi[j] * ks] = c == j ? 1.0 : 0.0;
  solveLower(Ln, rn, Ut, ks, m);
  // G = Y Y^T + W U^T / t^2, W = U Ts (U Ts U^T: symmetric but for rounding), its lower half
  // column by column from the m-row columns of Y, U and W (transposed into B, D, S) in a local
  // accumulator (no aliasing: the compiler keeps it in registers), then copied to the upper half
  double *Ym = B, *Um = D, *Wm = S;
  for (int c = 0; c < m; ++c) {
    for (int i = 0; i < kl; ++i) Ym[c + i * m] = Yt[i + c * kl];
    for (int i = 0; i < ks; ++i) Um[c + i * m] = Ut[i + c * ks];
  }
  multiplyNN(Wm, Um, Ts, m, ks, ks, 1.0, false);
  const double h = 1.0 / (t * t);
  for (int j = 0; j < m; ++j) {
    double g[kSubspaceRows];
    for (int i = j; i < m; ++i) g[i] = 0.0;
    for (int c = 0; c < kl; ++c) {
      const double y = Ym[j + c * m];
      const double* yc = Ym + c * m;
      for (int i = j; i < m; ++i) g[i] += y * yc[i];
    }
    for (int c = 0; c < ks; ++c) {
      const double u = h * Um[j + c * m];
      const double* wc = Wm + c * m;
      for (int i = j; i < m; ++i) g[i] += u * wc[i];
    }
    for (int i = j; i < m; ++i) G(i, j) = G(j, i) = g[i];
  }
  emin = std::max(sigma, 0.0);
  emax = lambda;
  return kl;
}

// The subspace path for 3 <= m <= kSubspaceRows, -1 otherwise (or when it does not apply).
int dampedSubspaceRows(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G,
                       RobustInverseWorkspace& ws, double t, double& emin, double& emax, const std::uint64_t* failed) {
  const int m = static_cast<int>(C.rows());
  if (m > kSubspaceRows || ws.subspace.size() < 12 * kSubspaceRows * kSubspaceRows) return -1;
  std::uint64_t dropped = 0;
  if (failed) {
    dropped = *failed;
  } else {
    factorInOrder(C, ws.L.topLeftCorner(m, m), t, true, &dropped, nullptr);
  }
  double* scratch = ws.subspace.data();
  if (m > kSubspaceExactRows) return dampedComplement(C, G, t, emin, emax, dropped, scratch);
  switch (m) {
    case 3: return dampedSubspace<3>(C, G, t, emin, emax, dropped, scratch);
    case 4: return dampedSubspace<4>(C, G, t, emin, emax, dropped, scratch);
    case 5: return dampedSubspace<5>(C, G, t, emin, emax, dropped, scratch);
    case 6: return dampedSubspace<6>(C, G, t, emin, emax, dropped, scratch);
    case 7: return dampedSubspace<7>(C, G, t, emin, emax, dropped, scratch);
    case 8: return dampedSubspace<8>(C, G, t, emin, emax, dropped, scratch);
    default: return -1;
  }
}

// g(C) for M rows (5 to kSubspaceExactRows, compiled in) in local storage: Householder
// tridiagonalisation with Q accumulated, then implicit symmetric QR with Wilkinson shifts, each
// Givens rotation applied to Q (Golub & Van Loan, Matrix Computations, alg. 8.3.1-8.3.3). At
// these sizes the run-time-sized tridiagonal path below (Eigen's objects, the back-transform,
// the assembly) takes more than twice the instructions (6 rows: 15.8k against 6.9k, callgrind
// over bench_inverse). -1 if the QR does not converge in 30 M steps (a block whose entries
// square to below DBL_MIN makes no progress; C's rows are scaled to about 1, and it was not
// seen in the tests or benchmarks) or an eigenvalue is not finite: the general path then runs.
template <int M>
int dampedEigenFixed(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G, double t,
                     double& emin, double& emax) {
  constexpr int n = M;
  double a[M * M], q[M * M], d[M], e[M], v[M], p[M];
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i >= j) a[i + j * n] = C(i, j);  // the lower half is read and kept
      q[i + j * n] = i == j ? 1.0 : 0.0;
    }
  // A = Q T Q^T: H_k = I - beta v v^T maps column k below the diagonal onto alpha e_{k+1}
  for (int k = 0; k + 2 < n; ++k) {
    const double* x = a + k * n;
    double sigma = 0.0;
    for (int i = k + 2; i < n; ++i) sigma += x[i] * x[i];
    const double x0 = x[k + 1];
    if (sigma <= std::numeric_limits<double>::min()) {  // reduced already (to below DBL_MIN): H_k = I
      e[k] = x0;
      continue;
    }
    const double norm = std::sqrt(x0 * x0 + sigma);
    const double alpha = x0 > 0.0 ? -norm : norm;  // the sign that keeps v_0 = x0 - alpha from cancelling
    const double beta = 1.0 / (norm * norm - x0 * alpha);  // 2 / v^T v
    e[k] = alpha;
    v[k + 1] = x0 - alpha;
    for (int i = k + 2; i < n; ++i) v[i] = x[i];
    // trailing block B <- H B H = B - v w^T - w v^T, w = p - (beta / 2) (v^T p) v, p = beta B v
    // (B on its lower half: p by columns, each entry below the diagonal used twice)
    for (int i = k + 1; i < n; ++i) p[i] = 0.0;
    for (int j = k + 1; j < n; ++j) {
      const double* bj = a + j * n;
      double acc = bj[j] * v[j];
      for (int i = j + 1; i < n; ++i) {
        p[i] += bj[i] * v[j];
        acc += bj[i] * v[i];
      }
      p[j] += acc;
    }
    double vp = 0.0;
    for (int i = k + 1; i < n; ++i) {
      p[i] *= beta;
      vp += v[i] * p[i];
    }
    const double half = 0.5 * beta * vp;
    for (int i = k + 1; i < n; ++i) p[i] -= half * v[i];
    for (int j = k + 1; j < n; ++j)
      for (int i = j; i < n; ++i) a[i + j * n] -= v[i] * p[j] + p[i] * v[j];
    // Q <- Q H_k (row 0 of Q stays e_0: every H_k leaves coordinate 0 alone)
    for (int r = 1; r < n; ++r) {
      double s = 0.0;
      for (int j = k + 1; j < n; ++j) s += q[r + j * n] * v[j];
      s *= beta;
      for (int j = k + 1; j < n; ++j) q[r + j * n] -= s * v[j];
    }
  }
  for (int i = 0; i < n; ++i) d[i] = a[i + i * n];
  e[n - 2] = a[(n - 1) + (n - 2) * n];
  // T = G^T T G, Q <- Q G, chasing the bulge down the unreduced block [l, h]
  const double eps = std::numeric_limits<double>::epsilon(), tiny = std::numeric_limits<double>::min();
  auto negligible = [&](int i) {
    const double ei = std::abs(e[i]);
    return ei <= eps * (std::abs(d[i]) + std::abs(d[i + 1])) || ei < tiny || !(ei == ei);
  };
  int h = n - 1, steps = 0;
  while (h > 0) {
    if (negligible(h - 1)) {
      e[h - 1] = 0.0;
      --h;
      continue;
    }
    int l = h - 1;
    while (l > 0 && !negligible(l - 1)) --l;
    if (l > 0) e[l - 1] = 0.0;  // the split above the block, made exact (as LAPACK's dsteqr)
    if (++steps > 30 * n) return -1;
    const double dd = 0.5 * (d[h - 1] - d[h]), eh = e[h - 1];
    const double rh = std::sqrt(dd * dd + eh * eh);
    const double mu = d[h] - eh * eh / (dd + (dd >= 0.0 ? rh : -rh));  // Wilkinson's shift
    double x = d[l] - mu, z = e[l];
    for (int k = l; k < h; ++k) {
      const double r = std::sqrt(x * x + z * z);
      double c = 1.0, s = 0.0;
      if (r > 0.0) {
        const double inv = 1.0 / r;
        c = x * inv, s = -z * inv;  // G = [c s; -s c]: G^T (x, z) = (r, 0)
      }
      if (k > l) e[k - 1] = r;
      const double a0 = d[k], b0 = e[k], d1 = d[k + 1], cs = c * s;
      d[k] = c * c * a0 - 2.0 * cs * b0 + s * s * d1;
      d[k + 1] = s * s * a0 + 2.0 * cs * b0 + c * c * d1;
      e[k] = cs * (a0 - d1) + (c * c - s * s) * b0;
      if (k + 1 < h) {  // the bulge at (k + 2, k)
        x = e[k];
        z = -s * e[k + 1];
        e[k + 1] *= c;
      }
      double* qk = q + k * n;
      double* qn = qk + n;
      for (int i = 0; i < n; ++i) {
        const double u = qk[i], w = qn[i];
        qk[i] = c * u - s * w;
        qn[i] = s * u + c * w;
      }
    }
  }
  // g = Q f(D) Q^T (lower half, mirrored)
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(d[i])) return -1;
  }
  const int rank = filterEigenvalues(Eigen::Map<const Eigen::VectorXd>(d, n), t, Eigen::Map<Eigen::VectorXd>(p, n),
                                     emin, emax);
  for (int j = 0; j < n; ++j) {
    for (int c = 0; c < n; ++c) v[c] = q[j + c * n] * p[c];
    for (int i = j; i < n; ++i) {
      double acc = 0.0;
      for (int c = 0; c < n; ++c) acc += q[i + c * n] * v[c];
      G(i, j) = G(j, i) = acc;
    }
  }
  return rank;
}

// g(C) for the symmetric C (m x m) into G: the damped inverse's eigen path (see the header).
// Returns the rank (eigenvalues >= t); emin, emax: the extreme eigenvalues, clamped at 0.
int dampedEigen(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G,
                RobustInverseWorkspace& ws, double t, double& emin, double& emax,
                const std::uint64_t* failed = nullptr) {
  const int m = static_cast<int>(C.rows());
  emax = 0.0, emin = std::numeric_limits<double>::infinity();
  if (m <= 2) return dampedEigenSmall(C, G, t, emin, emax);
  if (m <= kSubspaceRows) {  // from three rows: a spectrum split far from t takes the subspace path
    const int split = dampedSubspaceRows(C, G, ws, t, emin, emax, failed);
    if (split >= 0) return split;
    emax = 0.0, emin = std::numeric_limits<double>::infinity();
  }
  if (m <= kJacobiRows) return dampedEigenJacobi(C, G, t, emin, emax);
  if (m <= kSubspaceExactRows) {  // five to eight rows (three and four: Jacobi, above)
    int fixed = -1;
    switch (m) {
      case 5: fixed = dampedEigenFixed<5>(C, G, t, emin, emax); break;
      case 6: fixed = dampedEigenFixed<6>(C, G, t, emin, emax); break;
      case 7: fixed = dampedEigenFixed<7>(C, G, t, emin, emax); break;
      case 8: fixed = dampedEigenFixed<8>(C, G, t, emin, emax); break;
      default: break;
    }
    if (fixed >= 0) return fixed;
    emax = 0.0, emin = std::numeric_limits<double>::infinity();
  }
  int rank = 0;
  if (m <= kTridiagonalEigenRows) {
    // C = Q T Q^T, eigenvalues of T (ascending), no vectors yet
    ws.tri.compute(C);
    ws.diag = ws.tri.diagonal();
    ws.subdiag = ws.tri.subDiagonal();
    // how many eigenvalues lie below t (Sturm count of T - t I, O(m)): with about as many
    // on each side, the full decomposition of T is the cheaper one (measured, bench/)
    const int below = sturmCount(ws.diag.data(), ws.subdiag.data(), m, t);
    if (4 * std::min(below, m - below) >= m) {
      ws.eigen.computeFromTridiagonal(ws.diag, ws.subdiag, Eigen::ComputeEigenvectors);
      auto V = ws.V.topLeftCorner(m, m);
      V = ws.eigen.eigenvectors();
      applyQ(ws.tri.packedMatrix(), ws.tri.householderCoefficients(), m, V);
      rank = filterEigenvalues(ws.eigen.eigenvalues(), t, ws.tmp.head(m), emin, emax);
      assemble(V, ws.tmp.head(m), ws.L.topLeftCorner(m, m), G);
      return rank;
    }
    ws.eigen.computeFromTridiagonal(ws.diag, ws.subdiag, Eigen::EigenvaluesOnly);
    auto eig = ws.eig.head(m);
    eig = ws.eigen.eigenvalues();
    int small = 0;
    for (int i = 0; i < m; ++i) {
      const double e = std::max(eig(i), 0.0);
      emax = std::max(emax, e);
      emin = std::min(emin, e);
      if (e >= t) ++rank; else ++small;
    }
    // the work of each formula (flops / m^2): vectors 2 k (back-transform) each, then
    // small: H k, its Cholesky and inverse ~m, the correction 2 k; large: three projections
    // 12 k and the sum 2 k
    const bool use_large = 16 * rank < m + 5 * small;
    const int first = use_large ? small : 0, k = use_large ? rank : small;
    auto Vk = ws.V.topLeftCorner(m, k);
    tridiagonalEigenvectors(ws.diag.data(), ws.subdiag.data(), m, eig.data() + first, k, Vk, ws);
    applyQ(ws.tri.packedMatrix(), ws.tri.householderCoefficients(), m, Vk);
    auto X = ws.L.topLeftCorner(m, m);
    if (!use_large) {
      // H = C + sum (t - e) v v^T (lower half), factored in place: H = L L^T, L^T in the upper
      // half. Plain loops on raw columns: at these sizes Eigen's block expressions cost more
      // than the arithmetic.
      const Eigen::Index ldx = X.outerStride(), ldv = Vk.outerStride(), ldw = ws.W.outerStride();
      double* x = X.data();
      const double* v = Vk.data();
      double* li = ws.W.data();  // L^-1, lower
      auto coef = ws.tmp.head(m);
      for (int c = 0; c < k; ++c) coef(c) = t - eig(c);
      for (int j = 0; j < m; ++j)
        for (int i = j; i < m; ++i) {
          double acc = C(i, j);
          for (int c = 0; c < k; ++c) acc += coef(c) * v[i + c * ldv] * v[j + c * ldv];
          x[i + j * ldx] = acc;
        }
      for (int c = 0; c < m; ++c) {
        const double* xc = x + c * ldx;  // column c: L^T's column c above the diagonal
        double p = xc[c];
        for (int r = 0; r < c; ++r) p -= xc[r] * xc[r];
        p = std::max(p, t * std::numeric_limits<double>::epsilon());  // H >= t: only rounding can fail
        const double lcc = std::sqrt(p);
        x[c + c * ldx] = lcc;
        for (int i = c + 1; i < m; ++i) {
          const double* xi = x + i * ldx;
          double acc = x[i + c * ldx];  // H(i, c), lower half
          for (int r = 0; r < c; ++r) acc -= xi[r] * xc[r];
          x[c + i * ldx] = acc / lcc;
        }
      }
      for (int j = 0; j < m; ++j) {
        double* lj = li + j * ldw;
        lj[j] = 1.0 / x[j + j * ldx];
        for (int i = j + 1; i < m; ++i) {
          const double* xi = x + i * ldx;
          double acc = 0.0;
          for (int r = j; r < i; ++r) acc += xi[r] * lj[r];
          lj[i] = -acc / xi[i];
        }
      }
      // g = L^-T L^-1 - sum (t - e) / t^2 v v^T
      for (int c = 0; c < k; ++c) coef(c) = (t - std::max(eig(c), 0.0)) / (t * t);
      for (int j = 0; j < m; ++j)
        for (int i = j; i < m; ++i) {
          const double *a = li + i * ldw, *b = li + j * ldw;
          double acc = 0.0;
          for (int r = i; r < m; ++r) acc += a[r] * b[r];
          for (int c = 0; c < k; ++c) acc -= coef(c) * v[i + c * ldv] * v[j + c * ldv];
          G(i, j) = G(j, i) = acc;
        }
    } else {
      // P C P with P = I - Vk Vk^T: X = C P, X = P X, X = X P
      auto W = ws.W.topLeftCorner(m, k);
      auto K = ws.W.topLeftCorner(k, m);
      W.noalias() = C * Vk;
      X = C;
      X.noalias() -= W * Vk.transpose();
      K.noalias() = Vk.transpose() * X;
      X.noalias() -= Vk * K;
      W.noalias() = X * Vk;
      X.noalias() -= W * Vk.transpose();
      // g = P C P / t^2 + sum v v^T / e
      for (int j = 0; j < m; ++j)
        for (int i = j; i < m; ++i) {
          double acc = 0.5 * (X(i, j) + X(j, i)) / (t * t);
          for (int c = 0; c < k; ++c) acc += Vk(i, c) * Vk(j, c) / eig(first + c);
          G(i, j) = G(j, i) = acc;
        }
    }
  } else {
    auto E = ws.L.topLeftCorner(m, m);
    E = C;
    auto V = ws.V.topLeftCorner(m, m);
    auto eig = ws.eig.head(m);
    symmetricEigen(E, eig, V);
    rank = filterEigenvalues(eig, t, ws.tmp.head(m), emin, emax);
    assemble(V, ws.tmp.head(m), E, G);  // E is free again: no temporary
  }
  return rank;
}

// S g(C) S for the scaled, symmetric C (m x m; overwritten) into G, S = diag(scale). Rows of C that are
// bit for bit equal (a duplicated contact) are merged first: with E the m x mr indicator of the
// groups (p_a rows each), C = E Cr E^T and g(C) = E P^-1/2 g(P^1/2 Cr P^1/2) P^-1/2 E^T exactly
// (the m - mr differences of equal rows are exact zero eigenvalues, and f(0) = 0), so the
// eigen-solver sees mr rows only. failed: C's failed pivots (priority order). Returns the rank;
// emin, emax: the extreme eigenvalues (or bounds; emin 0 when rows were merged).
int dampedMerged(Eigen::Ref<Eigen::MatrixXd> C, Eigen::Ref<Eigen::MatrixXd> G, RobustInverseWorkspace& ws,
                 double t, const std::uint64_t* failed, const double* scale, double& emin, double& emax) {
  const int m = static_cast<int>(C.rows());
  auto group = ws.group.head(m);
  auto first = ws.first.head(m);
  auto count = ws.count.head(m);
  int mr = 0;
  for (int i = 0; i < m; ++i) {
    int a = 0;
    for (; a < mr; ++a) {
      const int j = first(a);
      const double *ci = C.col(i).data(), *cj = C.col(j).data();
      if (ci[i] != cj[j]) continue;
      int k = 0;
      while (k < m && ci[k] == cj[k]) ++k;
      if (k == m) break;
    }
    if (a == mr) {
      first(mr) = i;
      count(mr) = 0.0;
      ++mr;
    }
    group(i) = a;
    count(a) += 1.0;
  }
  emin = 0.0, emax = 0.0;
  if (mr == m) {
    const int rank = dampedEigen(C, G, ws, t, emin, emax, failed);
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) G(i, j) *= scale[i] * scale[j];
    return rank;
  }
  // Cr' = P^1/2 Cr P^1/2 in place in C (row a of Cr' reads row first(a) >= a of C)
  for (int b = 0; b < mr; ++b)
    for (int a = 0; a < mr; ++a) C(a, b) = std::sqrt(count(a) * count(b)) * C(first(a), first(b));
  auto Cr = C.topLeftCorner(mr, mr);
  auto Gr = G.topLeftCorner(mr, mr);
  // the merged matrix is often regular: the exact inverse when it is the damped one
  const int rank = exactInverse(Cr, Gr, ws, t) ? mr : dampedEigen(Cr, Gr, ws, t, emin, emax);
  emin = 0.0;  // the merged differences
  Cr = Gr;
  double* w = ws.tmp.data();
  const int* grp = group.data();
  for (int i = 0; i < m; ++i) w[i] = scale[i] / std::sqrt(count(grp[i]));
  const Eigen::Index lg = G.outerStride(), lc = C.outerStride();
  for (int j = 0; j < m; ++j) {  // plain loops: the matrix is as large as m x m here, Cr mr x mr
    double* g = G.data() + j * lg;
    const double* cr = C.data() + grp[j] * lc;
    const double wj = w[j];
    for (int i = 0; i < m; ++i) g[i] = w[i] * wj * cr[grp[i]];
  }
  return rank;
}

}  // namespace

void symmetricEigen(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> eig,
                    Eigen::Ref<Eigen::MatrixXd> V) {
  const Eigen::Index n = A.rows();
  V.setIdentity();
  const double scale = A.squaredNorm();
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0.0;
    for (Eigen::Index p = 0; p < n; ++p)
      for (Eigen::Index q = p + 1; q < n; ++q) off += A(p, q) * A(p, q);
    if (off <= 1e-30 * scale || off == 0.0) break;
    for (Eigen::Index p = 0; p < n; ++p) {
      for (Eigen::Index q = p + 1; q < n; ++q) {
        const double apq = A(p, q);
        if (apq == 0.0) continue;
        // rotation that zeroes A(p, q)
        const double theta = (A(q, q) - A(p, p)) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (Eigen::Index k = 0; k < n; ++k) {  // A <- A J
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (Eigen::Index k = 0; k < n; ++k) {  // A <- J^T A
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        for (Eigen::Index k = 0; k < n; ++k) {  // V <- V J
          const double vkp = V(k, p), vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
  eig = A.diagonal();
}

RankReport robustInverse(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> Minv,
                         RobustInverseWorkspace& ws, RankStrategy strategy, double tol,
                         const Eigen::Ref<const Eigen::VectorXd>& reference,
                         const Eigen::Ref<const Eigen::VectorXd>& max_size) {
  const int m = static_cast<int>(M.rows());
  RankReport r;
  r.rows = m;
  if (m == 0) return r;
  auto s = ws.s.head(m);
  auto C = ws.C.topLeftCorner(m, m);

  // C = S M S with s_i = 1 / sqrt(max(r_i, f_i)), f_i = 1 / (tol max_i).
  for (int i = 0; i < m; ++i) {
    const double f = (std::isfinite(max_size(i)) && max_size(i) > 0) ? 1.0 / (tol * max_size(i)) : 1e-300;
    const double ref = std::isfinite(reference(i)) ? reference(i) : 0.0;
    s(i) = 1.0 / std::sqrt(std::max(std::max(ref, f), 1e-300));
  }
  // plain loops: these matrices are small (a few rows), where expression overhead dominates
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) C(i, j) = s(i) * M(i, j) * s(j);

  // Independent blocks: rows with no nonzero entry of C between them (contacts on branches of a
  // fixed-base tree that share no joint: exact zeros of A^-1). C is block diagonal in them, so
  // its priority-order Cholesky, its inverse and its damped inverse g are the blocks' (exactly:
  // the entries between blocks stay zero), each block in O(mb^3). Components of C's pattern,
  // breadth first (`order` the queue), scanning only the rows not yet reached (`left`, in
  // ws.first until the merge uses it): O(m^2) once, not per row reached.
  auto block = ws.block.head(m);
  auto order = ws.order.head(m);
  int blocks = 0;
  auto left = ws.first.head(m);
  int n_left = m;
  for (int i = 0; i < m; ++i) left(i) = i;
  while (n_left > 0) {
    int head = 0, end = 0;
    order(end++) = left(--n_left);
    block(order(0)) = blocks;
    while (head < end) {
      const int k = order(head++);
      for (int a = 0; a < n_left;) {
        const int j = left(a);
        if (C(j, k) != 0.0) {
          block(j) = blocks, order(end++) = j;
          left(a) = left(--n_left);
        } else {
          ++a;
        }
      }
    }
    ++blocks;
  }
  for (int b = 0, end = 0; b < blocks; ++b)  // the rows block by block, each in priority order
    for (int i = 0; i < m; ++i)
      if (block(i) == b) order(end++) = i;

  // Per block: the Cholesky in priority order; a failed pivot leaves its column at zero. The
  // reported min_pivot is relative to the row's reference size (sin^2 of its angle to the rows
  // before it), whatever the floor did to the scaling. With no failed pivot (or DropRows) the
  // exact inverse S (L L^T)^+ S on the kept rows, when every eigenvalue is >= tol (1 / lambda_min
  // <= trace(C^-1) <= 1 / tol; DropRows: always); otherwise the damped inverse g(C) = V f(diag(e))
  // V^T, f(e) = 1 / e (e >= t), e / t^2 (e < t). One block: C itself, in place.
  const double t = tol;
  const bool one = blocks == 1;
  if (!one) Minv.setZero();
  double emin = std::numeric_limits<double>::infinity(), emax = 0.0, min_pivot = 1.0;
  int rank = 0;
  for (int first = 0; first < m;) {
    int mb = 1;
    while (first + mb < m && block(order(first + mb)) == block(order(first))) ++mb;
    const auto rows = order.segment(first, mb);
    auto Cb = one ? C : ws.Cb.topLeftCorner(mb, mb);
    Eigen::Ref<Eigen::MatrixXd> Gb = one ? Minv : Eigen::Ref<Eigen::MatrixXd>(ws.Gb.topLeftCorner(mb, mb));
    auto sb = one ? s : ws.sb.head(mb);
    double trace = 0.0;
    if (!one) {
      for (int j = 0; j < mb; ++j) {
        for (int i = 0; i < mb; ++i) Cb(i, j) = C(rows(i), rows(j));
        sb(j) = s(rows(j));
      }
    }
    for (int j = 0; j < mb; ++j) trace += Cb(j, j);
    // Lt = L^T (column i of Lt is row i of L: contiguous in this column-major storage)
    auto Lt = ws.L.topLeftCorner(mb, mb);
    auto pivots = ws.tmp.head(mb);
    std::uint64_t failed = 0;  // bit j: the block's row j (rows from 64 on alias: the mask below)
    factorInOrder(Cb, Lt, t, true, &failed, pivots.data());
    int kept = 0;
    for (int j = 0; j < mb; ++j) {
      const int k = rows(j);
      const double p = pivots(j);
      const double ref = reference(k) * s(k) * s(k);  // r_k / max(r_k, f_k), in [0, 1]
      min_pivot = std::min(min_pivot, (ref > 0 && std::isfinite(p)) ? std::max(p, 0.0) / ref : 0.0);
      if (p >= t) ++kept; else r.dropped |= std::uint64_t(1) << (k & 63);  // factorInOrder's test
    }
    double lo = 0.0, hi = 0.0;
    bool done = false;
    if (failed == 0 || strategy == RankStrategy::DropRows) {
      auto Linv = ws.V.topLeftCorner(mb, mb);
      const double trace_inv = invertFactor(Lt, Linv, mb);  // trace(C^-1) on the kept rows
      if (strategy == RankStrategy::DropRows || trace_inv * t <= 1.0) {
        productFromInverse(Linv, sb.data(), mb, Gb);  // S L^-T L^-1 S
        rank += kept, lo = 1.0 / trace_inv, hi = trace, done = true;
      }
    }
    if (!done)  // the same C, the same pivots (the mask only for blocks of up to 64 rows)
      rank += dampedMerged(Cb, Gb, ws, t, mb <= 64 ? &failed : nullptr, sb.data(), lo, hi);
    emin = std::min(emin, lo), emax = std::max(emax, hi);
    if (!one)
      for (int j = 0; j < mb; ++j)
        for (int i = 0; i < mb; ++i) Minv(rows(i), rows(j)) = Gb(i, j);
    first += mb;
  }
  r.min_pivot = min_pivot;
  r.rank = rank;
  r.condition = emin > 0 ? emax / emin : std::numeric_limits<double>::infinity();
  r.regularized = strategy == RankStrategy::DropRows ? r.dropped != 0 : rank < m;
  return r;
}

}  // namespace multicontact

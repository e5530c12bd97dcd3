#include "multicontact/linalg.hpp"

#include <cmath>
#include <limits>

namespace multicontact {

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
  Q.setZero(n, n);
  K.setZero(n, n);
  KL.setZero(n, n);
  Ki.setZero(n, n);
  group.setZero(n);
  first.setZero(n);
  count.setZero(n);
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
  if (!(invertFactor(Lt, Linv, m) * t <= 1.0)) return false;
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

// O (=, or += sign x) A B for column-major blocks (O m x n, A m x k, B k x n, or B^T with
// transB): O's columns as sums of A's columns, each a contiguous axpy (Eigen's lazy products
// walk A's rows, strided, at these shapes).
template <class MO, class MA, class MB>
void multiply(MO&& O, const MA& A, const MB& B, bool transB, double sign, bool accumulate) {
  const Eigen::Index m = O.rows(), n = O.cols(), k = A.cols();
  for (Eigen::Index j = 0; j < n; ++j) {
    double* o = O.col(j).data();
    if (!accumulate)
      for (Eigen::Index i = 0; i < m; ++i) o[i] = 0.0;
    for (Eigen::Index p = 0; p < k; ++p) {
      const double b = sign * (transB ? B(j, p) : B(p, j));
      const double* a = A.col(p).data();
      for (Eigen::Index i = 0; i < m; ++i) o[i] += b * a[i];
    }
  }
}

// O = A^T B (O k x n, A m x k, B m x n): dots of contiguous columns.
template <class MO, class MA, class MB>
void multiplyTransposed(MO&& O, const MA& A, const MB& B) {
  const int m = static_cast<int>(A.rows());
  for (Eigen::Index j = 0; j < O.cols(); ++j)
    for (Eigen::Index i = 0; i < O.rows(); ++i) O(i, j) = dot(A.col(i).data(), B.col(j).data(), m);
}

// g(C) from the large invariant subspace alone, for a spectrum that splits far from t (rows
// nearly equal to others, e.g. contacts 1 um apart: eigenvalues ~1e-12 beside ~0.1). The rows
// that pass the Cholesky in priority order span it to first order; orthogonal iteration
// Q <- orth(C Q) closes in by sigma / lambda per step (sigma: the largest eigenvalue left out,
// lambda: the smallest one kept). With K = Q^T C Q,
//   g(C) = Q K^-1 Q^T + P C P / t^2,  P = I - Q Q^T,
// the eigen path's second formula with the large set's eigenvectors replaced by any
// orthonormal basis of their span. Taken only when every kept eigenvalue is >= t
// (1 / trace(K^-1) >= t), every other one < t (trace(P C P) < t) and the residual
// |C Q - Q K| bounds the subspace's angle below 1e-9 (its error in g then stays below the
// rounding of P C P / t^2, eps |C| / t^2); otherwise -1 (the eigen path decides). emin, emax:
// the bounds sigma and lambda (their ratio a lower bound on the condition number).
constexpr int kSubspaceRows = 8;  // above, the eigen path below is the cheaper one (bench_inverse)
int dampedSubspace(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G,
                   RobustInverseWorkspace& ws, double t, double& emin, double& emax, const std::uint64_t* failed) {
  const int m = static_cast<int>(C.rows());
  std::uint64_t dropped = 0;
  if (failed) {
    dropped = *failed;
  } else {
    factorInOrder(C, ws.L.topLeftCorner(m, m), t, true, &dropped, nullptr);
  }
  const int kl = m - __builtin_popcountll(dropped);
  if (kl == 0 || kl == m) return -1;
  auto Q = ws.Q.topLeftCorner(m, kl);
  auto W = ws.W.topLeftCorner(m, kl);
  auto K = ws.K.topLeftCorner(kl, kl);
  auto KL = ws.KL.topLeftCorner(kl, kl);
  auto Ki = ws.Ki.topLeftCorner(kl, kl);
  for (int j = 0, c = 0; j < m; ++j)  // the kept columns of C: one power step from their coordinates
    if (!((dropped >> j) & 1)) W.col(c++) = C.col(j);
  const double tiny = std::numeric_limits<double>::min();
  double trace_c = 0.0;
  for (int i = 0; i < m; ++i) trace_c += C(i, i);
  double lambda = 0.0, sigma = 0.0;
  auto r = ws.tmp.head(m);
  for (int it = 0;; ++it) {
    // Q = orth(W) by Cholesky QR (W^T W = R^T R, Q = W R^-1): the columns are far from dependent
    multiplyTransposed(K, W, W);
    if (!factorInOrder(K, KL, tiny, false, nullptr, nullptr)) return -1;
    invertFactor(KL, Ki, kl);  // R^-T, lower
    multiply(Q, W, Ki, true, 1.0, false);
    multiply(W, C, Q, false, 1.0, false);
    multiplyTransposed(K, Q, W);
    double res = 0.0, trace_k = 0.0;
    for (int j = 0; j < kl; ++j) {
      trace_k += K(j, j);
      for (int i = 0; i < j; ++i) K(i, j) = K(j, i) = 0.5 * (K(i, j) + K(j, i));
    }
    for (int j = 0; j < kl; ++j) {  // |C Q - Q K|^2
      r = W.col(j);
      for (int p = 0; p < kl; ++p) r -= K(p, j) * Q.col(p);
      res += r.squaredNorm();
    }
    if (!factorInOrder(K, KL, tiny, false, nullptr, nullptr)) return -1;
    lambda = 1.0 / invertFactor(KL, Ki, kl);  // <= the smallest kept eigenvalue
    sigma = std::max(trace_c - trace_k, 0.0);   // about the sum of the others
    if (!(lambda >= t) || !(sigma < t)) return -1;
    if (std::sqrt(res) <= 1e-9 * (lambda - sigma)) break;
    if (it == 3) return -1;
  }
  // P C P with P = I - Q Q^T, projected on both sides last (as the eigen path's): X = C P, X = P X, X = X P
  auto X = ws.L.topLeftCorner(m, m);
  auto R = ws.V.topLeftCorner(kl, m);
  X = C;
  multiply(X, W, Q, true, -1.0, true);
  multiplyTransposed(R, Q, X);
  multiply(X, Q, R, false, -1.0, true);
  multiply(W, X, Q, false, 1.0, false);
  multiply(X, W, Q, true, -1.0, true);
  sigma = 0.0;
  for (int i = 0; i < m; ++i) sigma += X(i, i);
  if (!(sigma < t)) return -1;
  productFromInverse(Ki, nullptr, kl, KL);  // K^-1
  multiply(W, Q, KL, false, 1.0, false);
  auto V = ws.V.topLeftCorner(m, m);
  multiply(V, W, Q, true, 1.0, false);  // Q K^-1 Q^T
  const double t2 = t * t;
  for (int j = 0; j < m; ++j)
    for (int i = j; i < m; ++i) G(i, j) = G(j, i) = 0.5 * ((X(i, j) + X(j, i)) / t2 + V(i, j) + V(j, i));
  emin = std::max(sigma, 0.0);
  emax = lambda;
  return kl;
}

// g(C) for the symmetric C (m x m) into G: the damped inverse's eigen path (see the header).
// Returns the rank (eigenvalues >= t); emin, emax: the extreme eigenvalues, clamped at 0.
int dampedEigen(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Ref<Eigen::MatrixXd> G,
                RobustInverseWorkspace& ws, double t, double& emin, double& emax,
                const std::uint64_t* failed = nullptr) {
  const int m = static_cast<int>(C.rows());
  emax = 0.0, emin = std::numeric_limits<double>::infinity();
  if (m <= 2) return dampedEigenSmall(C, G, t, emin, emax);
  if (m <= kJacobiRows) return dampedEigenJacobi(C, G, t, emin, emax);
  if (m <= kSubspaceRows) {
    const int split = dampedSubspace(C, G, ws, t, emin, emax, failed);
    if (split >= 0) return split;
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
  auto L = ws.L.topLeftCorner(m, m);

  // C = S M S with s_i = 1 / sqrt(max(r_i, f_i)), f_i = 1 / (tol max_i).
  for (int i = 0; i < m; ++i) {
    const double f = (std::isfinite(max_size(i)) && max_size(i) > 0) ? 1.0 / (tol * max_size(i)) : 1e-300;
    const double ref = std::isfinite(reference(i)) ? reference(i) : 0.0;
    s(i) = 1.0 / std::sqrt(std::max(std::max(ref, f), 1e-300));
  }
  // plain loops: these matrices are small (a few rows), where expression overhead dominates
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) C(i, j) = s(i) * M(i, j) * s(j);

  // Cholesky in priority order; a failed pivot leaves its column at zero. The reported
  // min_pivot is relative to the row's reference size (sin^2 of its angle to the rows
  // before it), whatever the floor did to the scaling.
  // Lt = L^T (column i of Lt is row i of L: contiguous in this column-major storage)
  auto Lt = L;
  auto pivots = ws.tmp.head(m);
  factorInOrder(C, Lt, tol, true, &r.dropped, pivots.data());
  double min_pivot = 1.0;
  for (int k = 0; k < m; ++k) {
    const double p = pivots(k);
    const double ref = reference(k) * s(k) * s(k);  // r_k / max(r_k, f_k), in [0, 1]
    const double rel = (ref > 0 && std::isfinite(p)) ? std::max(p, 0.0) / ref : 0.0;
    min_pivot = std::min(min_pivot, rel);
  }
  r.min_pivot = min_pivot;
  r.rank = m - __builtin_popcountll(r.dropped);

  if (r.dropped == 0 || strategy == RankStrategy::DropRows) {
    // Minv = S (L L^T)^+ S on the kept rows: invert the (column-skipping) lower factor,
    // then C^-1 = L^-T L^-1.
    auto Linv = ws.V.topLeftCorner(m, m);
    const double trace_inv = invertFactor(Lt, Linv, m);  // trace(C^-1) on the kept rows
    double trace = 0.0;
    for (int j = 0; j < m; ++j) trace += C(j, j);
    if (strategy == RankStrategy::DropRows || trace_inv * tol <= 1.0) {
      // DropRows, or every eigenvalue of C is >= tol (1 / lambda_min <= trace(C^-1) <= 1 / tol):
      // the exact inverse is the damped one. Minv = S L^-T L^-1 S.
      productFromInverse(Linv, s.data(), m, Minv);
      r.condition = trace * trace_inv;
      r.regularized = r.dropped != 0;
      return r;
    }
  }

  // Damped inverse: g(C) = V f(diag(e)) V^T, f(e) = 1 / e (e >= t), e / t^2 (e < t).
  // Rows of C that are bit for bit equal (a duplicated contact) are merged first: with E the
  // m x mr indicator of the groups (p_a rows each), C = E Cr E^T and g(C) = E P^-1/2
  // g(P^1/2 Cr P^1/2) P^-1/2 E^T exactly (the m - mr differences of equal rows are exact
  // zero eigenvalues, and f(0) = 0), so the eigen-solver sees mr rows only.
  const double t = tol;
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
  double emin = 0.0, emax = 0.0;
  int rank = 0;
  if (mr == m) {
    rank = dampedEigen(C, Minv, ws, t, emin, emax, &r.dropped);  // the same C, the same pivots
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) Minv(i, j) *= s(i) * s(j);
  } else {
    // Cr' = P^1/2 Cr P^1/2 in place in C (row a of Cr' reads row first(a) >= a of C)
    for (int b = 0; b < mr; ++b)
      for (int a = 0; a < mr; ++a) C(a, b) = std::sqrt(count(a) * count(b)) * C(ws.first(a), ws.first(b));
    auto Cr = ws.C.topLeftCorner(mr, mr);
    auto Gr = Minv.topLeftCorner(mr, mr);
    // the merged matrix is often regular: the exact inverse when it is the damped one
    if (!exactInverse(Cr, Gr, ws, t)) {
      rank = dampedEigen(Cr, Gr, ws, t, emin, emax);
    } else {
      rank = mr;
    }
    emin = 0.0;  // the merged differences
    Cr = Gr;
    auto w = ws.tmp.head(m);
    for (int i = 0; i < m; ++i) w(i) = s(i) / std::sqrt(count(group(i)));
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) Minv(i, j) = w(i) * w(j) * Cr(group(i), group(j));
  }
  r.rank = rank;
  r.condition = emin > 0 ? emax / emin : std::numeric_limits<double>::infinity();
  r.regularized = rank < m;
  return r;
}

}  // namespace multicontact

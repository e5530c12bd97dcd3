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
}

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
                         RobustInverseWorkspace& ws, RankStrategy strategy, double tol) {
  const int m = static_cast<int>(M.rows());
  RankReport r;
  r.rows = m;
  if (m == 0) return r;
  auto s = ws.s.head(m);
  auto C = ws.C.topLeftCorner(m, m);
  auto L = ws.L.topLeftCorner(m, m);

  // C = S M S with S = diag(M)^-1/2; a zero (or non-finite) diagonal marks a row that the
  // robot cannot move at all in this state: degenerate from the start.
  for (int i = 0; i < m; ++i) {
    const double d = M(i, i);
    s(i) = (std::isfinite(d) && d > 1e-300) ? 1.0 / std::sqrt(d) : 0.0;
  }
  C = s.asDiagonal() * M * s.asDiagonal();

  // Cholesky in priority order; a failed pivot leaves its column at zero.
  L.setZero();
  double min_pivot = 1.0;
  for (int k = 0; k < m; ++k) {
    double p = s(k) > 0 ? C(k, k) - L.row(k).head(k).squaredNorm() : 0.0;
    if (!(p >= tol)) {  // also catches NaN
      r.dropped |= (std::uint64_t(1) << (k & 63));
      min_pivot = std::min(min_pivot, std::isfinite(p) ? std::max(p, 0.0) : 0.0);
      continue;
    }
    min_pivot = std::min(min_pivot, p);
    const double lkk = std::sqrt(p);
    L(k, k) = lkk;
    for (int i = k + 1; i < m; ++i)
      L(i, k) = (C(i, k) - L.row(i).head(k).dot(L.row(k).head(k))) / lkk;
  }
  r.min_pivot = min_pivot;
  r.rank = m - __builtin_popcountll(r.dropped);

  if (r.dropped == 0 || strategy == RankStrategy::DropRows) {
    // Minv = S (L L^T)^+ S on the kept rows: invert the (column-skipping) lower factor
    // in place of a dense solve, then C^-1 = L^-T L^-1.
    auto Linv = ws.V.topLeftCorner(m, m);
    Linv.setZero();
    for (int j = 0; j < m; ++j) {
      if (L(j, j) == 0.0) continue;
      Linv(j, j) = 1.0 / L(j, j);
      for (int i = j + 1; i < m; ++i) {
        if (L(i, i) == 0.0) continue;
        double acc = 0.0;
        for (int k = j; k < i; ++k) acc += L(i, k) * Linv(k, j);
        Linv(i, j) = -acc / L(i, i);
      }
    }
    Minv.noalias() = Linv.transpose() * Linv;
    Minv = s.asDiagonal() * Minv * s.asDiagonal();
    r.condition = min_pivot > 0 ? 1.0 / min_pivot : std::numeric_limits<double>::infinity();
    r.regularized = r.dropped != 0;
    return r;
  }

  // Damped inverse: C = V diag(e) V^T, e_i < tol inverted as e_i / tol^2.
  auto E = ws.L.topLeftCorner(m, m);  // reuse L as scratch
  E = C;
  auto V = ws.V.topLeftCorner(m, m);
  auto eig = ws.eig.head(m);
  symmetricEigen(E, eig, V);
  double emax = 0.0, emin = std::numeric_limits<double>::infinity();
  int rank = 0;
  auto inv = ws.tmp.head(m);
  for (int i = 0; i < m; ++i) {
    const double e = std::max(eig(i), 0.0);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
    if (e >= tol) {
      inv(i) = 1.0 / e;
      ++rank;
    } else {
      inv(i) = e / (tol * tol);
    }
  }
  E = V * inv.asDiagonal();  // E is free again: no temporary below
  Minv.noalias() = E * V.transpose();
  Minv = s.asDiagonal() * Minv * s.asDiagonal();
  r.rank = rank;
  r.condition = emin > 0 ? emax / emin : std::numeric_limits<double>::infinity();
  r.regularized = true;
  return r;
}

}  // namespace multicontact

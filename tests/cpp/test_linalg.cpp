// The damped inverse of linalg.hpp (section 2.4) against the full eigen-decomposition it
// replaces (Eigen's SelfAdjointEigenSolver with vectors, on the same scaled matrix C):
// random matrices with clustered eigenvalues, exactly duplicated rows, eigenvalues on both
// sides of (and very close to) the tolerance, of 1-48 rows, each of its paths (few small or
// few large eigenvalues, about as many of each: the full decomposition of the tridiagonal,
// rows copied exactly: merged first; independent blocks, split first). Prints one line per family and "OK" when every case is within
// the bound; and that none of its paths allocates once the workspace is sized (every heap
// allocation of the process counted). Driven by tests/test_linalg.py.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <random>
#include <vector>

#include "multicontact/linalg.hpp"

#include "alloc_counter.hpp"

using namespace multicontact;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::mt19937 gen(7);

MatrixXd randomOrthogonal(int m, std::mt19937& g = gen) {
  std::normal_distribution<double> n(0.0, 1.0);
  MatrixXd X(m, m);
  for (int i = 0; i < m * m; ++i) X.data()[i] = n(g);
  return Eigen::HouseholderQR<MatrixXd>(X).householderQ();
}

// the reference: C = S M S, C = V diag(e) V^T (full decomposition), f(e), S g S
MatrixXd reference(const MatrixXd& M, const VectorXd& ref, const VectorXd& max_size, double tol, double* cond) {
  const int m = M.rows();
  VectorXd s(m);
  for (int i = 0; i < m; ++i) s(i) = 1.0 / std::sqrt(std::max(std::max(ref(i), 1.0 / (tol * max_size(i))), 1e-300));
  const MatrixXd C = s.asDiagonal() * M * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(C);
  VectorXd f(m);
  double emax = 0, emin = INFINITY;
  for (int i = 0; i < m; ++i) {
    const double e = std::max(es.eigenvalues()(i), 0.0);
    emax = std::max(emax, e), emin = std::min(emin, e);
    f(i) = e >= tol ? 1.0 / e : e / (tol * tol);
  }
  *cond = emin > 0 ? emax / emin : INFINITY;
  return s.asDiagonal() * (es.eigenvectors() * f.asDiagonal() * es.eigenvectors().transpose()) * s.asDiagonal();
}

int failures = 0;

// one case, in the scaled coordinates (g(C)): |g - reference| <= 1e-10 |reference| + the
// rounding of any backward-stable eigen-solver, 64 eps |C| / t^2 (f has slope 1 / t^2 below
// t; it lands in the small directions), and 1e-10 |reference| in the large directions;
// worst[]: error / bound, error / |reference|, the same in the large directions, and the
// difference of two full decompositions (QR, Jacobi) / |reference|
// Returns true when the report's condition number is below 0.9x the exact one: on 3-8 rows
// only a subspace path reports a lower bound (the eigen paths report the exact one, the exact
// inverse an upper bound), so that counts the matrices the subspace path took.
bool check(const MatrixXd& M, double tol, const char* what, double* worst, RankReport* report = nullptr) {
  const int m = M.rows();
  VectorXd ref = M.diagonal(), max_size = VectorXd::Constant(m, 1e4);
  RobustInverseWorkspace ws(std::max(48, m));
  MatrixXd Minv(m, m);
  const RankReport r = robustInverse(M, Minv, ws, RankStrategy::Damped, tol, ref, max_size);
  double cond;
  const MatrixXd g = reference(M, ref, max_size, tol, &cond);
  VectorXd s(m);
  for (int i = 0; i < m; ++i) s(i) = 1.0 / std::sqrt(std::max(ref(i), 1.0 / (tol * max_size(i))));
  // compare in the scaled coordinates: G = S^-1 Minv S^-1
  const MatrixXd G = s.cwiseInverse().asDiagonal() * Minv * s.cwiseInverse().asDiagonal();
  const MatrixXd Gref = s.cwiseInverse().asDiagonal() * g * s.cwiseInverse().asDiagonal();
  const MatrixXd C = s.asDiagonal() * M * s.asDiagonal();
  const double err = (G - Gref).cwiseAbs().maxCoeff();
  const double bound = 1e-10 * Gref.cwiseAbs().maxCoeff() + 64 * 2.2e-16 * C.norm() / (tol * tol);
  // the directions that carry force (eigenvalues >= 2 t, where g = 1 / e): 1e-10 relative
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(C);
  int lo = 0, hi = 0, big = 0;
  for (int i = 0; i < m; ++i) {
    const double e = es.eigenvalues()(i);
    lo += e >= tol * (1 + 1e-9), hi += e >= tol * (1 - 1e-9), big += e >= 2 * tol;
  }
  const MatrixXd Vb = es.eigenvectors().rightCols(big);
  const double err_big = big ? (Vb.transpose() * (G - Gref) * Vb).cwiseAbs().maxCoeff() : 0.0;
  // two full decompositions (QR and Jacobi) of the same C differ by as much
  MatrixXd A = C, V2(m, m);
  VectorXd e2(m);
  symmetricEigen(A, e2, V2);
  for (int i = 0; i < m; ++i) e2(i) = e2(i) >= tol ? 1.0 / e2(i) : std::max(e2(i), 0.0) / (tol * tol);
  const double jacobi = (V2 * e2.asDiagonal() * V2.transpose() - Gref).cwiseAbs().maxCoeff();
  const double scale = Gref.cwiseAbs().maxCoeff();
  worst[0] = std::max(worst[0], err / bound);
  worst[1] = std::max(worst[1], err / scale);
  worst[2] = std::max(worst[2], err_big / scale);
  worst[3] = std::max(worst[3], jacobi / scale);
  const bool ok = err <= bound && err_big <= 1e-10 * scale && Minv.allFinite() &&
                  (Minv - Minv.transpose()).cwiseAbs().maxCoeff() == 0.0 &&
                  (!r.regularized || (r.rank >= lo && r.rank <= hi));
  if (!ok) {
    ++failures;
    std::printf("FAILED %s m=%d: |error| %.3e bound %.3e, in the large directions %.3e, rank %d (reference %d-%d)\n",
                what, m, err, bound, err_big, r.rank, lo, hi);
  }
  if (report) *report = r;
  return r.condition < 0.9 * cond;
}

MatrixXd fromSpectrum(const VectorXd& e, std::mt19937& g = gen) {
  const MatrixXd V = randomOrthogonal(e.size(), g);
  MatrixXd M = V * e.asDiagonal() * V.transpose();
  return 0.5 * (M + M.transpose());
}

// 6 rows, four kept (their pivots >= t) spanning eigenvalues 1, 1, 1 and one below t (A = I - (1 - t / 2)
// u u^T, u = (1, 1, 1, 1) / 2: its last pivot about 2 t), two rows nearly their combinations (C = B^T A B
// with B = [I E], plus 1e-12 on their diagonal): the eigen path, after the 3-8-row subspace path's first
// step (K - t I not positive definite)
MatrixXd keptBelowT(double t) {
  const Eigen::Vector4d u = Eigen::Vector4d::Constant(0.5);
  const Eigen::Matrix4d A = Eigen::Matrix4d::Identity() - (1.0 - 0.5 * t) * u * u.transpose();
  Eigen::Matrix<double, 4, 6> B = Eigen::Matrix<double, 4, 6>::Zero();
  B.leftCols(4).setIdentity();
  B.col(4) << 0.1, -0.05, 0.08, 0.02;
  B.col(5) << -0.03, 0.07, 0.04, -0.1;
  MatrixXd C = B.transpose() * A * B;
  C(4, 4) += 1e-12, C(5, 5) += 2e-12;
  return 0.5 * (C + C.transpose());
}

}  // namespace

int main() {
  const double t = 1e-4;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  struct Family {
    const char* name;
    int cases;
    double worst[4] = {0, 0, 0, 0};
  };
  Family fam[] = {{"clusters", 0}, {"duplicated rows", 0}, {"straddling t", 0}, {"few large", 0}, {"few small", 0},
                  {"small cluster", 0}, {"identical rows", 0}, {"independent blocks", 0}, {"split near t", 0}};
  std::mt19937 gen8(8);
  int split_small = 0, split_subspace = 0;
  for (int m = 1; m <= 48; ++m) {
    for (int rep = 0; rep < 3; ++rep) {
      VectorXd e(m);
      // (0) clusters: a few values, each repeated, some of them below t (exactly 0, 1e-12, t/2)
      const double values[] = {0.0, 1e-12, 0.5 * t, 0.3, 1.0, 1.7};
      for (int i = 0; i < m; ++i) e(i) = values[(i * 7 + rep) % 6] * (1.0 + 1e-13 * (i % 3));
      check(fromSpectrum(e), t, fam[0].name, fam[0].worst);
      ++fam[0].cases;
      // (1) duplicated rows: J (r x n) with rows copied, M = J J^T scaled by random row sizes
      const int rows = std::max(1, m / 2 + rep);
      MatrixXd J(m, m + 3);
      for (int i = 0; i < J.size(); ++i) J.data()[i] = n(gen);
      for (int i = rows; i < m; ++i) J.row(i) = J.row(static_cast<int>(u(gen) * rows) % rows);
      VectorXd size(m);
      for (int i = 0; i < m; ++i) size(i) = std::pow(10.0, 2 * u(gen) - 1);
      MatrixXd M = size.asDiagonal() * J * J.transpose() * size.asDiagonal();
      check(0.5 * (M + M.transpose()), t, fam[1].name, fam[1].worst);
      ++fam[1].cases;
      // (2) straddling t: eigenvalues t (1 +- 1e-3, 1e-8, 1e-14) and t exactly, the rest in [0.1, 2]
      const double near[] = {1 - 1e-3, 1 + 1e-3, 1 - 1e-8, 1 + 1e-8, 1.0, 1 - 1e-14, 1 + 1e-14};
      for (int i = 0; i < m; ++i) e(i) = i % 2 ? t * near[(i / 2 + rep) % 7] : 0.1 + 1.9 * u(gen);
      check(fromSpectrum(e), t, fam[2].name, fam[2].worst);
      ++fam[2].cases;
      // (3) few large (<= 3 above t, the rest 0 or tiny): the second formula
      for (int i = 0; i < m; ++i) e(i) = i < 3 ? 0.2 + u(gen) : (i % 2 ? 0.0 : t * 1e-3 * u(gen));
      check(fromSpectrum(e), t, fam[3].name, fam[3].worst);
      ++fam[3].cases;
      // (4) few small (1-2 below t): the first formula
      for (int i = 0; i < m; ++i) e(i) = i == 0 ? 0.0 : (i == 1 ? 0.3 * t : 0.05 + u(gen));
      check(fromSpectrum(e), t, fam[4].name, fam[4].worst);
      ++fam[4].cases;
      // (5) fewer than a quarter small, exactly repeated (0), the rest in two clusters: the
      // first formula with clusters on both sides
      for (int i = 0; i < m; ++i) e(i) = 5 * i < m - 1 ? 0.0 : (i % 2 ? 0.5 : 0.5 + 1e-12);
      check(fromSpectrum(e), t, fam[5].name, fam[5].worst);
      ++fam[5].cases;
      // (6) rows and columns copied exactly (a duplicated contact): merged before the eigen-solver
      const int distinct = std::max(1, (m * (rep + 1)) / 4);
      MatrixXd B = fromSpectrum(VectorXd::LinSpaced(distinct, 0.01, 1.0 + rep)), D(m, m);
      Eigen::VectorXi pick(m);
      for (int i = 0; i < m; ++i) pick(i) = i < distinct ? i : static_cast<int>(u(gen) * distinct) % distinct;
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) D(i, j) = B(pick(i), pick(j));
      check(D, t, fam[6].name, fam[6].worst);
      ++fam[6].cases;
      // (7) independent blocks (contacts on branches of a fixed-base tree that share no joint):
      // exact zeros between them, their rows interleaved; each block nearly duplicated rows
      // (copies 1e-6 away), half its eigenvalues 0, or regular
      const int nb = 1 + (m + rep) % 4;
      MatrixXd Bd = MatrixXd::Zero(m, m);
      for (int b = 0, at = 0; b < nb; ++b) {
        const int mb = (m * (b + 1)) / nb - (m * b) / nb;
        if (mb == 0) continue;
        MatrixXd K;
        if ((b + rep) % 3 == 0) {
          MatrixXd Jb(mb, mb + 2);
          for (int i = 0; i < Jb.size(); ++i) Jb.data()[i] = n(gen);
          for (int i = (mb + 1) / 2; i < mb; ++i)
            for (int j = 0; j < Jb.cols(); ++j) Jb(i, j) = Jb(i - (mb + 1) / 2, j) + 1e-6 * n(gen);
          K = Jb * Jb.transpose();
        } else {
          VectorXd eb = VectorXd::LinSpaced(mb, 0.1, 1.0 + rep);
          if ((b + rep) % 3 == 1) eb.head(mb / 2).setZero();
          K = fromSpectrum(eb);
        }
        Bd.block(at, at, mb, mb) = 0.5 * (K + K.transpose());
        at += mb;
      }
      std::vector<int> perm(m);
      for (int i = 0; i < m; ++i) perm[i] = i;
      std::shuffle(perm.begin(), perm.end(), gen);
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) D(i, j) = Bd(perm[i], perm[j]);
      check(D, t, fam[7].name, fam[7].worst);
      ++fam[7].cases;
      // (8) a split near t: half the eigenvalues in [t / 100, t / 2], the rest in [2 t, 100 t]
      // (contacts copied a few mm away): the subspace paths converge slowly or not at all (the
      // 3-8-row one needs more than four steps for some, and leaves early for others); drawn
      // from a generator of its own, so that the other families keep their matrices
      for (int i = 0; i < m; ++i)
        e(i) = t * (i % 2 ? std::pow(10.0, -2.0 + 1.7 * u(gen8)) : std::pow(10.0, 0.3 + 1.7 * u(gen8)));
      const bool subspace = check(fromSpectrum(e, gen8), t, fam[8].name, fam[8].worst);
      if (m >= 3 && m <= 8) split_small += 1, split_subspace += subspace;
      ++fam[8].cases;
    }
  }
  std::printf("split near t, 3-8 rows: %d of %d cases on the subspace path\n", split_subspace, split_small);
  // a wide spread of the kept eigenvalues (10 t - 1e4 t) beside tiny ones (1e-10 t - 1e-8 t, as of
  // nearly duplicated rows), 3-8 rows: the 3-8-row subspace path's start C^2 E is then far from orthogonal (its
  // first Q's Q^T Q - I far above rounding), which must not reach g: the path takes them all, and
  // the large directions stay at rounding (worst[2], the large directions / |reference|)
  {
    std::mt19937 gen9(9);
    double worst_w[4] = {0, 0, 0, 0};
    int taken = 0, cases = 0;
    for (int m = 3; m <= 8; ++m)
      for (int rep = 0; rep < 10; ++rep, ++cases) {
        VectorXd e(m);
        for (int i = 0; i < m; ++i)
          e(i) = t * (i % 2 ? std::pow(10.0, -10.0 + 2.0 * u(gen9)) : std::pow(10.0, 1.0 + 3.0 * u(gen9)));
        taken += check(fromSpectrum(e, gen9), t, "wide kept spread", worst_w);
      }
    std::printf("wide kept spread, 3-8 rows: %d of %d cases on the subspace path; |error| / bound %.1e, in the large "
                "directions %.1e\n", taken, cases, worst_w[0], worst_w[2]);
  }
  // a kept eigenvalue below t (0.3 t - 0.9 t) beside kept ones >= 10 t and tiny ones (1e-10 t - 1e-8 t), 3-8
  // rows (contacts copied a few cm away: the rows that pass the Cholesky span a set with one eigenvalue
  // below t): the 3-8-row subspace path leaves them to the eigen path (K - t I not positive definite)
  // unless the row below t failed the Cholesky (then it is a normal split)
  {
    std::mt19937 gen10(10);
    double worst_b[4] = {0, 0, 0, 0};
    int taken = 0, cases = 0;
    for (int m = 3; m <= 8; ++m)
      for (int rep = 0; rep < 10; ++rep, ++cases) {
        VectorXd e(m);
        for (int i = 0; i < m; ++i)
          e(i) = t * (i % 2 ? std::pow(10.0, -10.0 + 2.0 * u(gen10))
                            : (i == 0 ? 0.3 + 0.6 * u(gen10) : std::pow(10.0, 1.0 + 2.0 * u(gen10))));
        taken += check(fromSpectrum(e, gen10), t, "kept below t", worst_b);
      }
    RankReport r;
    const bool on = check(keptBelowT(t), t, "kept below t", worst_b, &r);
    taken += on, ++cases;
    std::printf("kept eigenvalue below t, 3-8 rows: %d of %d cases on the subspace path; |error| / bound %.1e, in "
                "the large directions %.1e\n", taken, cases, worst_b[0], worst_b[2]);
    std::printf("kept eigenvalue below t, the 6-row case: %s, rank %d of %d kept rows\n",
                on ? "subspace path" : "eigen path", r.rank, 6 - __builtin_popcountll(r.dropped));
  }
  // every kept eigenvalue just above t (1.5 t - 3 t) beside tiny ones (1e-10 t - 1e-8 t), 3-8 rows: the bound
  // 1 / trace(K^-1) falls below t wherever two or more are kept, and the 3-8-row subspace path takes them
  // only through the exact test (K - t I positive definite)
  {
    std::mt19937 gen11(11);
    double worst_a[4] = {0, 0, 0, 0};
    int taken = 0, cases = 0;
    for (int m = 3; m <= 8; ++m)
      for (int rep = 0; rep < 10; ++rep, ++cases) {
        VectorXd e(m);
        for (int i = 0; i < m; ++i)
          e(i) = t * (i % 2 ? std::pow(10.0, -10.0 + 2.0 * u(gen11)) : 1.5 + 1.5 * u(gen11));
        taken += check(fromSpectrum(e, gen11), t, "kept just above t", worst_a);
      }
    std::printf("kept eigenvalues just above t, 3-8 rows: %d of %d cases on the subspace path; |error| / bound %.1e, "
                "in the large directions %.1e\n", taken, cases, worst_a[0], worst_a[2]);
  }
  // nearly parallel kept rows (an ill-conditioned kept block, its pivots still >= t) beside five
  // failed rows: the 9-24-row path's bases are ill-conditioned there (|A^-1 B| ~ 2e3; a code
  // review's case, which that path once took, 12.7x over the bound): it must leave it to the eigen path
  {
    const double v[] = {
      0.096871168105661543, -0.31117805516404101, 0.0012440511631524459, -0.11406437814020347, -0.11406437837582456, 0.31118922955483275, -0.032932252033373854, 0.0010430844346374017, -0.3111936228308973,
      -0.31117805516404101, 1.0000000233586985, -0.003601714081231641, 0.35693142449294563, 0.35693142520884313, -0.99991492776861213, 0.11115400645532178, -0.0034708585154112743, 0.99992924213770762,
      0.0012440511631524459, -0.003601714081231641, 0.0006356246836366938, 0.0016016272294185896, 0.0016016271801140337, 0.0035611383410504584, -0.0052816261470411598, 0.00020364748600848993, -0.0035613310944507086,
      -0.11406437814020347, 0.35693142449294563, 0.0016016272294185896, 0.99999999999999989, 1.0000000007824459, -0.3680233897341722, -0.53733778099898344, 0.015460642950871141, 0.36800675744294487,
      -0.11406437837582456, 0.35693142520884313, 0.0016016271801140337, 1.0000000007824459, 1.0000000015648915, -0.36802339045701271, -0.53733778197419291, 0.01546064297457754, 0.36800675816589784,
      0.31118922955483275, -0.99991492776861213, 0.0035611383410504584, -0.3680233897341722, -0.36802339045701271, 0.99997193235129, -0.10334809368586723, 0.0032448184771797853, -0.99998596552692454,
      -0.032932252033373854, 0.11115400645532178, -0.0052816261470411598, -0.53733778099898344, -0.53733778197419291, -0.10334809368586723, 0.99999999960804609, -0.028964506523546867, 0.10336708548903509,
      0.0010430844346374017, -0.0034708585154112743, 0.00020364748600848993, 0.015460642950871141, 0.01546064297457754, 0.0032448184771797853, -0.028964506523546867, 0.00084316693019800674, -0.0032453762728080456,
      -0.3111936228308973, 0.99992924213770762, -0.0035613310944507086, 0.36800675744294487, 0.36800675816589784, -0.99998596552692454, 0.10336708548903509, -0.0032453762728080456, 1};
    const MatrixXd M9 = Eigen::Map<const MatrixXd>(v, 9, 9);
    double worst9[4] = {0, 0, 0, 0};
    check(0.5 * (M9 + M9.transpose()), t, "ill-conditioned kept rows", worst9);
    std::printf("ill-conditioned kept rows: |error| / bound %.1e\n", worst9[0]);
  }
  // more than 64 rows (the failed-pivot mask names rows up to 64: the blocks then go without it):
  // five independent blocks of 14 rows, their rows interleaved, three with nearly duplicated rows
  {
    MatrixXd Bd = MatrixXd::Zero(70, 70);
    for (int b = 0; b < 5; ++b) {
      MatrixXd K;
      if (b % 2 == 0) {
        MatrixXd J(14, 16);
        for (int i = 0; i < J.size(); ++i) J.data()[i] = n(gen);
        for (int i = 9; i < 14; ++i) J.row(i) = J.row(i - 9) + 1e-6 * J.row(i - 4);
        K = J * J.transpose();
      } else {
        K = fromSpectrum(VectorXd::LinSpaced(14, 0.1, 1.0));
      }
      Bd.block(14 * b, 14 * b, 14, 14) = 0.5 * (K + K.transpose());
    }
    std::vector<int> perm(70);
    for (int i = 0; i < 70; ++i) perm[i] = (i * 37) % 70;  // 37 and 70 coprime: a permutation
    MatrixXd D70(70, 70);
    for (int j = 0; j < 70; ++j)
      for (int i = 0; i < 70; ++i) D70(i, j) = Bd(perm[i], perm[j]);
    double worst70[4] = {0, 0, 0, 0};
    check(D70, t, "70 rows in five blocks", worst70);
    std::printf("70 rows in five blocks: |error| / bound %.1e\n", worst70[0]);
  }
  // DropRows on independent blocks, factorised one by one: two blocks, their rows interleaved
  // (even rows: 4 rows and a copy of its row 1, odd rows: 3 rows and a copy of its row 0). The
  // copies come last in priority order, so rows 7 and 8 are dropped: the result is the kept
  // rows' exact inverse with zero rows and columns for them, rank 7, their bits set.
  {
    MatrixXd P = fromSpectrum(VectorXd::LinSpaced(4, 0.2, 1.0)), Q = fromSpectrum(VectorXd::LinSpaced(3, 0.3, 0.9));
    const int even[] = {0, 1, 2, 3, 1}, odd[] = {0, 1, 2, 0};  // block row -> source row
    MatrixXd D9 = MatrixXd::Zero(9, 9);
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < 5; ++b) D9(2 * a, 2 * b) = P(even[a], even[b]);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) D9(2 * a + 1, 2 * b + 1) = Q(odd[a], odd[b]);
    MatrixXd ref = MatrixXd::Zero(9, 9);
    ref.topLeftCorner(7, 7) = D9.topLeftCorner(7, 7).inverse();
    RobustInverseWorkspace ws9(9);
    MatrixXd G9(9, 9);
    const RankReport r = robustInverse(D9, G9, ws9, RankStrategy::DropRows, t, D9.diagonal(), VectorXd::Constant(9, 1e4));
    const double err = (G9 - ref).norm() / ref.norm();
    std::printf("DropRows on two blocks: |error| / |reference| %.1e, rank %d, dropped bits %llx\n", err, r.rank,
                static_cast<unsigned long long>(r.dropped));
    if (!(err <= 1e-12) || r.rank != 7 || r.dropped != ((1ull << 7) | (1ull << 8)) || !r.regularized) {
      ++failures;
      std::printf("FAILED DropRows on two blocks\n");
    }
  }
  // continuity through the merge: a copied row moved by eps (general path) against eps = 0
  // (merged): |g(eps) - g(0)| <= |C(eps) - C(0)| / t^2 (f's slope is at most 1 / t^2) + rounding
  double worst_cont = 0.0;
  for (int m : {2, 6, 13, 24, 40}) {
    MatrixXd J(m, m + 2);
    for (int i = 0; i < J.size(); ++i) J.data()[i] = n(gen);
    for (int i = m / 2; i < m; ++i) J.row(i) = J.row(i - m / 2);
    VectorXd ms = VectorXd::Constant(m, 1e4);
    RobustInverseWorkspace ws(48);
    MatrixXd G0(m, m), G(m, m);
    MatrixXd M0 = J * J.transpose();
    for (int j = 0; j < m; ++j)  // exactly symmetric, copied rows exactly equal
      for (int i = 0; i < j; ++i) M0(i, j) = M0(j, i);
    robustInverse(M0, G0, ws, RankStrategy::Damped, t, M0.diagonal(), ms);
    for (double eps : {1e-4, 1e-7, 1e-10, 1e-13}) {
      MatrixXd Je = J;
      Je(m - 1, 0) += eps;
      MatrixXd M = Je * Je.transpose();
      M = 0.5 * (M + M.transpose());
      robustInverse(M, G, ws, RankStrategy::Damped, t, M.diagonal(), ms);
      // in the scaled coordinates the row sizes are about |J_i|^2 ~ m: compare relative to |M|
      const double dC = (M - M0).cwiseAbs().maxCoeff() / M0.diagonal().minCoeff();
      const double diff = (G - G0).cwiseAbs().maxCoeff() * M0.diagonal().minCoeff();
      const double bound = 10 * m * dC / (t * t) + 64 * m * 2.2e-16 / (t * t);
      worst_cont = std::max(worst_cont, diff / bound);
      if (!(diff <= bound)) {
        ++failures;
        std::printf("FAILED continuity m=%d eps=%g: |g(eps) - g(0)| %.3e > %.3e\n", m, eps, diff, bound);
      }
    }
  }
  std::printf("continuity through the merge: worst |g(eps) - g(0)| / bound %.1e\n", worst_cont);
  // no heap allocation on any path, the workspace sized once (as the controller does): the
  // exact inverse, few small, few large, balanced, rows merged (to the exact inverse and to
  // the eigen-solver), one or two rows (closed form), three or four straddling t (Jacobi in
  // local storage), three to eight split far from t (the subspace path), 9-24 split far from t (the
  // complement path), independent blocks, Jacobi above 48 rows, DropRows
  {
    struct Case {
      MatrixXd M;
      RankStrategy strategy;
    };
    std::vector<Case> cases;
    VectorXd e(24);
    for (int i = 0; i < 24; ++i) e(i) = 0.1 + 0.05 * i;
    cases.push_back({fromSpectrum(e), RankStrategy::Damped});  // regular
    e(0) = 0.0;
    cases.push_back({fromSpectrum(e), RankStrategy::Damped});  // one small
    VectorXd e43 = VectorXd::Zero(43);
    e43.head(3) << 0.5, 0.7, 1.1;
    cases.push_back({fromSpectrum(e43), RankStrategy::Damped});  // few large
    for (int i = 0; i < 12; ++i) e(i) = 1e-3 * t * i;
    cases.push_back({fromSpectrum(e), RankStrategy::Damped});  // balanced
    cases.push_back({fromSpectrum(e), RankStrategy::DropRows});
    MatrixXd B = fromSpectrum(VectorXd::LinSpaced(12, 0.1, 1.0)), D(24, 24), B2 = B;
    B2.col(0).setZero(), B2.row(0).setZero();
    for (const MatrixXd* src : {&B, &B2}) {
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) D(i, j) = (*src)(i % 12, j % 12);
      cases.push_back({D, RankStrategy::Damped});  // merged: exact inverse, then eigen-solver
    }
    VectorXd e2(2);
    e2 << 0.0, 0.5;
    cases.push_back({fromSpectrum(e2), RankStrategy::Damped});  // 2 rows, one small: closed form
    cases.push_back({MatrixXd::Zero(1, 1), RankStrategy::Damped});  // 1 row, degenerate
    VectorXd e3(3), e4(4);
    e3 << 0.0, 0.4, 0.9;
    e4 << 1e-9, 0.2, 0.6, 1.3;
    cases.push_back({fromSpectrum(e3), RankStrategy::Damped});  // 3 rows, split far from t: the subspace path
    cases.push_back({fromSpectrum(e4), RankStrategy::Damped});  // 4 rows: the same
    VectorXd e4j(4);
    e4j << 0.9 * t, 1.1 * t, 0.6, 1.3;
    cases.push_back({fromSpectrum(e4j), RankStrategy::Damped});  // 4 rows straddling t: Jacobi in local storage
    VectorXd e6(6);
    e6 << 1e-12, 2e-12, 0.3, 0.5, 0.8, 1.2;
    cases.push_back({fromSpectrum(e6), RankStrategy::Damped});  // 6 rows, split far from t: the subspace path
    cases.push_back({keptBelowT(t), RankStrategy::Damped});     // a kept eigenvalue below t: subspace, then eigen path
    VectorXd e16(16);
    e16 << 1e-12, 2e-12, 3e-12, 5e-12, 8e-12, VectorXd::LinSpaced(11, 0.2, 1.0);
    cases.push_back({fromSpectrum(e16), RankStrategy::Damped});  // 16 rows, split far from t: the complement path
    MatrixXd Bk = MatrixXd::Zero(10, 10);  // two independent blocks, one degenerate: split first
    Bk.topLeftCorner(6, 6) = fromSpectrum(e6);
    Bk.bottomRightCorner(4, 4) = fromSpectrum(e4);
    cases.push_back({Bk, RankStrategy::Damped});
    VectorXd e60 = VectorXd::LinSpaced(60, 0.0, 1.0);
    cases.push_back({fromSpectrum(e60), RankStrategy::Damped});  // Jacobi
    RobustInverseWorkspace ws(64);
    MatrixXd out(64, 64);
    VectorXd ms = VectorXd::Constant(64, 1e4);
    std::vector<VectorXd> refs;
    for (const auto& c : cases) refs.push_back(c.M.diagonal());
    g_allocs = 0;
    g_counting = true;
    { volatile double* probe = new double[8]; delete[] probe; }  // the counter sees allocations
    g_counting = false;
    if (g_allocs.load() < 1) {
      std::printf("FAILED: the allocation counter is not working\n");
      ++failures;
    }
    g_allocs = 0;
    g_counting = true;
    for (int rep = 0; rep < 3; ++rep)
      for (size_t i = 0; i < cases.size(); ++i) {
        const int m = cases[i].M.rows();
        robustInverse(cases[i].M, out.topLeftCorner(m, m), ws, cases[i].strategy, t, refs[i], ms.head(m));
      }
    g_counting = false;
    std::printf("every path (%zu matrices, 3 times): %ld heap allocations\n", cases.size(), g_allocs.load());
    if (g_allocs.load() != 0) ++failures;
  }
  for (const auto& f : fam)
    std::printf("%-16s %4d cases: |error| / bound %.1e; / |reference| %.1e, in the large directions %.1e; "
                "Jacobi vs QR / |reference| %.1e\n", f.name, f.cases, f.worst[0], f.worst[1], f.worst[2], f.worst[3]);
  if (failures) {
    std::printf("%d cases FAILED\n", failures);
    return 1;
  }
  std::printf("OK: damped inverse equals the full eigen-decomposition's\n");
  return 0;
}

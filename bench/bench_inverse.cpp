// The damped inverse alone (linalg.hpp), on the matrices the controller inverts: for each
// rank-deficient set-up of bench/setups.hpp, Lambda_c^-1 (and Lambda_mc^-1) of every state
// is captured from a full update, then robustInverse is timed on them, against Eigen's full
// SelfAdjointEigenSolver of the same scaled matrix C (the code before issue 13) in the same
// run, and against one full update of the set-up (the share of the cycle); the share of the
// states where each of the two inverses is regularized (a degenerate row: the eigen path).
//   cmake --build build/bench --target bench_inverse && build/bench/bench_inverse [rounds] [filter] [offset=D]
// (offset=D: the nearly degenerate copies D m away instead of 1 um)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "setups.hpp"

using Clock = std::chrono::steady_clock;
using namespace multicontact;

namespace {

volatile double sink = 0.0;

template <class Body>
double timed(Body body) {
  const auto t0 = Clock::now();
  body();
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct Captured {
  Eigen::MatrixXd M;
  Eigen::VectorXd ref, max_size;
};

void run(const std::string& name, mcbench::Setup& s, int rounds) {
  Controller& c = *s.ctrl;
  const RankOptions rank;  // the controller's defaults
  std::vector<Captured> contact, motion;
  std::vector<double> cycle;
  for (size_t i = 0; i < s.q.size(); ++i) {
    mcbench::measure(s, static_cast<long>(i));
    c.update(s.q[i], s.v[i], s.f_measured, s.f_desired);
  }
  for (int r = 0; r < rounds; ++r)
    for (size_t i = 0; i < s.q.size(); ++i) {
      mcbench::measure(s, static_cast<long>(i));
      cycle.push_back(timed([&] { c.update(s.q[i], s.v[i], s.f_measured, s.f_desired); }));
      if (r == 0) {
        const ContactSpace& cs = c.data().contact;
        contact.push_back({cs.Lambda_inv.topLeftCorner(cs.m, cs.m), cs.size.head(cs.m), cs.max_size.head(cs.m)});
        const MotionSpace& ms = c.data().motion;
        motion.push_back({ms.Lambda_inv.topLeftCorner(ms.k, ms.k), ms.free_size.head(ms.k), ms.max_size.head(ms.k)});
      }
    }
  const int m = static_cast<int>(contact[0].M.rows());
  RobustInverseWorkspace ws(std::max<int>(m, motion[0].M.rows()));
  Eigen::MatrixXd out(ws.C.rows(), ws.C.cols());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  Eigen::MatrixXd C(m, m), G(m, m);
  std::vector<double> t_inv, t_full, t_motion;
  int regularized = 0, motion_regularized = 0;
  for (int r = 0; r < rounds; ++r) {
    for (const auto& k : contact) {
      RankReport rep;
      t_inv.push_back(timed([&] {
        rep = robustInverse(k.M, out.topLeftCorner(m, m), ws, rank.strategy, rank.tolerance, k.ref, k.max_size);
      }));
      regularized += rep.regularized;
      sink = sink + out(0, 0);
    }
    for (const auto& k : motion) {
      const int n = static_cast<int>(k.M.rows());
      RankReport rep;
      t_motion.push_back(timed([&] {
        rep = robustInverse(k.M, out.topLeftCorner(n, n), ws, rank.strategy, rank.tolerance, k.ref, k.max_size);
      }));
      motion_regularized += rep.regularized;
      sink = sink + out(0, 0);
    }
    for (const auto& k : contact) {  // the full decomposition of C (scaling and filter included)
      t_full.push_back(timed([&] {
        const double tol = rank.tolerance;
        for (int j = 0; j < m; ++j) {
          const double sj = 1.0 / std::sqrt(std::max(k.ref(j), 1.0 / (tol * k.max_size(j))));
          for (int i = 0; i < m; ++i)
            C(i, j) = k.M(i, j) * sj / std::sqrt(std::max(k.ref(i), 1.0 / (tol * k.max_size(i))));
        }
        es.compute(C);
        Eigen::VectorXd f = es.eigenvalues();
        for (int i = 0; i < m; ++i) f(i) = f(i) >= tol ? 1.0 / f(i) : std::max(f(i), 0.0) / (tol * tol);
        G.noalias() = es.eigenvectors() * f.asDiagonal() * es.eigenvectors().transpose();
      }));
      sink = sink + G(0, 0);
    }
  }
  const double inv = median(t_inv), full = median(t_full), cyc = median(cycle), mot = median(t_motion);
  std::printf("%-60s m = %2d (%3.0f %% regularized): inverse %6.2f us, full decomposition %6.2f us (ratio %.2f), "
              "Lambda_mc^-1 (%d rows, %3.0f %% regularized) %5.2f us; full cycle %6.2f us: the contact inverse is "
              "%4.1f %% of it\n",
              name.c_str(), m, 100.0 * regularized / t_inv.size(), inv, full, inv / full,
              static_cast<int>(motion[0].M.rows()), 100.0 * motion_regularized / t_motion.size(), mot, cyc,
              100.0 * inv / cyc);
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 20;
  const std::string filter = argc > 2 ? argv[2] : "";
  double near = 1e-6;  // the nearly degenerate copies' offset
  for (int a = 3; a < argc; ++a)
    if (a > 3 || !mcbench::parseOffset(argv[a], near)) {
      std::fprintf(stderr, "bench_inverse: unknown argument '%s' (one offset=METRES, finite and > 0)\n", argv[a]);
      return 2;
    }
  const std::string models = MULTICONTACT_MODELS_DIR;
  auto one = [&](const std::string& name, auto make, int rows, double offset) {
    if (name.find(filter) == std::string::npos) return;
    auto s = make();
    if (rows < 0) rows = s.ctrl->contactRows();  // half the rows: copies of all contacts
    if (rows > 0) mcbench::addDuplicateRows(s, rows, offset);
    run(name, s, rounds);
  };
  one("PUMA560, nominal", [&] { return mcbench::puma(models); }, 0, 0.0);
  one("humanoid31, nominal", [&] { return mcbench::humanoid(models); }, 0, 0.0);
  one("UR5, nominal", [&] { return mcbench::ur5(); }, 0, 0.0);
  one("tree6, nominal", [&] { return mcbench::generated("tree", 6); }, 0, 0.0);
  for (const double offset : {near, 0.0}) {
    char away[48];
    std::snprintf(away, sizeof away, ", half nearly degenerate (offset %g m)", offset);
    const std::string kind = offset > 0 ? std::string(away) : ", half degenerate";
    one("PUMA560" + kind, [&] { return mcbench::puma(models); }, -1, offset);
    one("humanoid31" + kind, [&] { return mcbench::humanoid(models); }, -1, offset);
    one("Panda" + kind, [&] { return mcbench::panda(models); }, -1, offset);
    one("UR5" + kind, [&] { return mcbench::ur5(); }, -1, offset);
    one("G1 fixed" + kind, [&] { return mcbench::g1(false); }, -1, offset);
    one("Talos fixed" + kind, [&] { return mcbench::talos(false); }, -1, offset);
  }
  one("chain48, 40 degenerate rows", [&] { return mcbench::generated("chain", 48); }, 40, 0.0);
  return 0;
}

// Per-cycle cost of the full multi-contact update against Pinocchio's own dynamics pass
// (crba + nonLinearEffects + computeJointJacobians, the floor) and against the dense
// comparator (the same controller with A factored by a dense Cholesky and every row solved
// densely: the first implementation's linear algebra, O(n^3)), on the same states, in one
// process; set-ups of bench/setups.hpp: the robots (the floating G1 also with its scene's joint
// friction compensation), the generated chains and trees of 6-96 DOF, and their rank-deficient
// variants (one degenerate row, half the rows degenerate: copies of contacts, and half the rows
// nearly degenerate: copies 1 um away).
//   cmake -S . -B build/bench -G Ninja -DMULTICONTACT_CPP_TESTS=ON && \
//   cmake --build build/bench --target bench_cycle && build/bench/bench_cycle [rounds] [filter]
// (bench/run_cpp_bench.sh does exactly this; filter: all, or a set-up group (puma, humanoid,
// floating humanoid, panda, ur5, g1, talos, chain, tree, chain48, ...; "=humanoid": that group
// alone, not "floating humanoid"), nominal only, or
// the group followed by " rank" for its rank variants too;
// a later argument "profile" leaves the dense comparator's timing loop out, "offset=D" moves the
// nearly degenerate copies D m away instead of 1 um: a scan of how near a degeneracy is).
// Prints per set-up median and p99 per cycle, ratios full / floor, full / dense (medians),
// p99 / median and, for rank-deficient variants, the cost relative to the nominal set-up
// ((full / floor) / (full / floor of the nominal set-up)), and the tail: the share of the cycles
// above twice the median (full and floor) and how many states they fall on; how many states
// reach the torque limits (the limit path, torque_limits.hpp) and how many of those are clipped; checks that
// the full and dense torques agree to 1e-10 and prints a digest of the full torques' bits (two
// builds that compute the same results print the same digests); fits the scaling exponent over each series.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "multicontact/robot_model_pinocchio.hpp"
#include "setups.hpp"

using Clock = std::chrono::steady_clock;
using namespace multicontact;

namespace {

struct Stats {
  double median, p99;
};

Stats stats(std::vector<double>& t) {
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], t[static_cast<size_t>(0.99 * (t.size() - 1))]};
}

// The tail: the share of the cycles above twice the median, and how they spread over the
// states (a slow path of the update would put them on the states that take it, every round).
struct Tail {
  double share = 0.0;    // cycles above 2x the median
  int states = 0;        // distinct states among them
  int most = 0;          // the most of them on one state (of `rounds`)
  int which = 0;         // that state (0: the first of a round, right after the other loop)
};

Tail tail(const std::vector<double>& t, const std::vector<int>& state, size_t n) {
  std::vector<double> sorted = t;
  std::sort(sorted.begin(), sorted.end());
  const double limit = 2.0 * sorted[sorted.size() / 2];
  std::vector<int> per(n, 0);
  Tail r;
  for (size_t j = 0; j < t.size(); ++j)
    if (t[j] > limit) r.share += 1.0, ++per[state[j]];
  r.share /= static_cast<double>(t.size());
  for (size_t i = 0; i < n; ++i) {
    r.states += per[i] > 0;
    if (per[i] > r.most) r.most = per[i], r.which = static_cast<int>(i);
  }
  return r;
}

struct Result {
  std::string name;
  int nv = 0;
  Stats floor{}, full{}, dense{};
  Tail floor_tail{}, full_tail{};
  double nominal = 0.0;  // (rank variants) the nominal set-up's full / floor, else 0
  double torque_diff = 0.0;
  std::uint64_t digest = 0;  // FNV-1a of the full torques' bits over the states (equal builds, equal digest)
  std::uint32_t status = 0;  // status bits seen over the timed cycles
  int limited = 0, clipped = 0;  // states whose last timed cycle reached the torque limits / clipped
};

volatile double sink = 0.0;
int failures = 0;
bool with_dense = true;  // false (third argument "profile"): no comparator loop, for profilers

// Largest |tau_full - tau_dense| / (1 + |tau|_inf) over the states, with the law's inputs
// given (computeTorques: no force-controller state in between).
double compareWithDense(mcbench::Setup& s, std::uint64_t& digest) {
  Controller& c = *s.ctrl;
  double worst = 0.0;
  digest = 1469598103934665603ull;
  for (size_t i = 0; i < s.q.size(); ++i) {
    setFactorizationOverride(Factorization::Auto);
    c.computeTorques(s.q[i], s.v[i], s.f_desired, s.f_measured);
    const VectorXd tau = c.torque();
    const auto* bytes = reinterpret_cast<const unsigned char*>(tau.data());
    for (size_t b = 0; b < sizeof(double) * static_cast<size_t>(tau.size()); ++b)
      digest = (digest ^ bytes[b]) * 1099511628211ull;
    setFactorizationOverride(Factorization::Dense);
    c.computeTorques(s.q[i], s.v[i], s.f_desired, s.f_measured);
    worst = std::max(worst, (c.torque() - tau).cwiseAbs().maxCoeff() / (1.0 + tau.cwiseAbs().maxCoeff()));
  }
  setFactorizationOverride(Factorization::Auto);
  return worst;
}

template <class Body>
double timed(Body body) {
  const auto t0 = Clock::now();
  body();
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

Result run(mcbench::Setup& s, int rounds, double nominal = 0.0) {
  const pinocchio::Model& model = s.robot->pinocchio().model;
  pinocchio::Data data(model);
  Controller& c = *s.ctrl;
  const size_t n = s.q.size();
  Result r;
  r.name = s.name;
  r.nv = s.robot->nv();
  r.nominal = nominal;
  r.torque_diff = compareWithDense(s, r.digest);
  std::vector<double> floor_t, full_t, dense_t;
  std::vector<int> state_of;  // the state of each timed cycle (the same order in both loops)
  state_of.reserve(rounds * n);
  floor_t.reserve(rounds * n);
  full_t.reserve(rounds * n);
  dense_t.reserve(rounds * n);
  long k = 0;
  for (size_t i = 0; i < n; ++i, ++k) {  // warm-up
    mcbench::measure(s, k);
    c.update(s.q[i], s.v[i], s.f_measured, s.f_desired);
  }
  // Each loop starts with one untimed cycle: the loop before it has evicted this one's data, and
  // a servo loop's cycle follows its own previous cycle (timed, the first cycle of every round
  // was slow in most rounds on the larger set-ups: 0.8 % of the cycles, most of a 1 % tail).
  const Eigen::Ref<const Eigen::VectorXd> q_last(s.q[n - 1]), v_last(s.v[n - 1]);
  for (int round = 0; round < rounds; ++round) {
    pinocchio::crba(model, data, q_last);
    pinocchio::nonLinearEffects(model, data, q_last, v_last);
    pinocchio::computeJointJacobians(model, data, q_last);
    for (size_t i = 0; i < n; ++i) {  // the floor
      const Eigen::Ref<const Eigen::VectorXd> q(s.q[i]), v(s.v[i]);
      state_of.push_back(static_cast<int>(i));
      floor_t.push_back(timed([&] {
        pinocchio::crba(model, data, q);
        pinocchio::nonLinearEffects(model, data, q, v);
        pinocchio::computeJointJacobians(model, data, q);
      }));
      sink = sink + data.M(0, 0);
    }
    mcbench::measure(s, k++);
    c.update(s.q[n - 1], s.v[n - 1], s.f_measured, s.f_desired);
    for (size_t i = 0; i < n; ++i, ++k) {  // the full cycle
      mcbench::measure(s, k);
      std::uint32_t st = 0;
      full_t.push_back(timed([&] { st = c.update(s.q[i], s.v[i], s.f_measured, s.f_desired); }));
      r.status |= st;
      if (round == rounds - 1) {  // the torque-limit path (torque_limits.hpp) on this state
        r.limited += (st & (kPostureLimited | kTaskLimited | kContactLimited | kTorqueClipped)) != 0;
        r.clipped += (st & kTorqueClipped) != 0;
      }
      sink = sink + c.torque()(0);
    }
    setFactorizationOverride(Factorization::Dense);
    if (with_dense) {
      mcbench::measure(s, k++);
      c.update(s.q[n - 1], s.v[n - 1], s.f_measured, s.f_desired);
    }
    for (size_t i = 0; i < n && with_dense; ++i, ++k) {  // the dense comparator
      mcbench::measure(s, k);
      dense_t.push_back(timed([&] { c.update(s.q[i], s.v[i], s.f_measured, s.f_desired); }));
      sink = sink + c.torque()(0);
    }
    setFactorizationOverride(Factorization::Auto);
  }
  r.floor_tail = tail(floor_t, state_of, n);
  r.full_tail = tail(full_t, state_of, n);
  r.floor = stats(floor_t);
  r.full = stats(full_t);
  if (dense_t.empty()) dense_t.push_back(0.0);
  r.dense = stats(dense_t);
  std::printf("%s\n", s.name.c_str());
  std::printf("  nv = %d (%d actuated, factorisation %s), support rows = %d, contact rows = %d, task rows = %d, "
              "%zu states x %d rounds\n",
              s.robot->nv(), s.robot->na(), s.robot->dofParent().preferred() == Factorization::Dense ? "dense" : "tree",
              c.supportRows(), c.contactRows(), c.taskRows(), n, rounds);
  std::printf("  floor  crba + nonLinearEffects + computeJointJacobians: median %8.3f us  p99 %8.3f us\n",
              r.floor.median, r.floor.p99);
  std::printf("  full   multicontact update:                           median %8.3f us  p99 %8.3f us\n",
              r.full.median, r.full.p99);
  std::printf("  dense  the same update, dense factorisation and solves: median %8.3f us  p99 %8.3f us\n",
              r.dense.median, r.dense.p99);
  std::printf("  ratio full / floor %.2f, full / dense %.2f, p99 / median %.2f", r.full.median / r.floor.median,
              r.full.median / r.dense.median, r.full.p99 / r.full.median);
  // against the nominal set-up through each one's own floor (the same robot, so the same floor
  // work), which cancels the machine's load drift between the two measurements
  if (nominal > 0) std::printf(", cost / nominal set-up's %.2f", r.full.median / r.floor.median / nominal);
  std::printf("\n  tail: %.2f %% of the full cycles above 2x their median (floor %.2f %%), on %d of the %zu states, "
              "at most %d of %d rounds on one (state %d)\n",
              100.0 * r.full_tail.share, 100.0 * r.floor_tail.share, r.full_tail.states, n, r.full_tail.most, rounds,
              r.full_tail.which);
  std::printf("  torque limits reached on %d of the %zu states (%d clipped: the compensation alone beyond a limit)\n",
              r.limited, n, r.clipped);
  std::printf("  torques full vs dense: max |difference| / (1 + |tau|) = %.1e%s; torque digest %016llx\n\n",
              r.torque_diff, r.torque_diff <= 1e-10 ? "" : "  FAILED (> 1e-10)",
              static_cast<unsigned long long>(r.digest));
  if (!(r.torque_diff <= 1e-10)) ++failures;
  // a benchmark of the safe stop or of a faulted reading would not measure the control law
  if (r.status & (kSafeStop | kSensorFault)) {
    std::printf("  FAILED: status 0x%x seen (safe stop or sensor fault): not the nominal cycle\n\n", r.status);
    ++failures;
  }
  return r;
}

// least-squares slope of log(t) over log(n)
double exponent(const std::vector<int>& n, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(n.size());
  for (size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(t[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

// filter: "all" (every set-up and its rank variants), "NAME" (the set-ups whose group
// contains NAME, nominal only), "=NAME" (the group NAME only: "=humanoid" is humanoid31
// without its floating variant) or "NAME rank" (those and their rank variants)
bool wanted(const std::string& filter, const std::string& group) {
  if (filter == "all") return true;
  const bool rank = filter.size() > 5 && filter.compare(filter.size() - 5, 5, " rank") == 0;
  const std::string base = rank ? filter.substr(0, filter.size() - 5) : filter;
  const bool variant = group.size() > 5 && group.compare(group.size() - 5, 5, " rank") == 0;
  const std::string g = variant ? group.substr(0, group.size() - 5) : group;
  const bool match = !base.empty() && base[0] == '=' ? g == base.substr(1) : g.find(base) != std::string::npos;
  return match && (rank || !variant);
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::string filter = argc > 2 ? argv[2] : "all";
  double offset = 1e-6;  // the nearly degenerate variants' copies
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "profile") {
      with_dense = false;
    } else if (!mcbench::parseOffset(arg, offset)) {
      std::fprintf(stderr, "bench_cycle: unknown argument '%s' (profile, offset=METRES, finite and > 0)\n", arg.c_str());
      return 2;
    }
  }
  std::vector<Result> results;
  // a robot set-up, then (rank) its variants with one degenerate row and with half its rows degenerate
  auto robot = [&](const std::string& group, auto make) {
    if (!wanted(filter, group)) return;
    auto s = make();
    const Result nominal = run(s, rounds);
    results.push_back(nominal);
    if (!wanted(filter, group + " rank")) return;
    for (const int extra : {1, s.ctrl->contactRows()}) {
      auto d = make();
      mcbench::addDuplicateRows(d, extra);
      results.push_back(run(d, rounds, nominal.full.median / nominal.floor.median));
    }
    {  // half the rows nearly degenerate: copies `offset` away, 1 um by default (the eigen-solver, not the merge)
      auto d = make();
      mcbench::addDuplicateRows(d, s.ctrl->contactRows(), offset);
      results.push_back(run(d, rounds, nominal.full.median / nominal.floor.median));
    }
  };
  const std::string models = MULTICONTACT_MODELS_DIR;
  robot("puma", [&] { return mcbench::puma(models); });
  robot("humanoid", [&] { return mcbench::humanoid(models); });
  robot("floating humanoid", [&] { return mcbench::floatingHumanoid(models); });
  robot("panda", [&] { return mcbench::panda(models); });
  robot("ur5", [&] { return mcbench::ur5(); });
  robot("g1 fixed", [&] { return mcbench::g1(false); });
  robot("g1 floating", [&] { return mcbench::g1(true); });
  if (wanted(filter, "g1 floating friction")) {  // the same with the G1 scene's joint friction compensation
    auto s = mcbench::g1(true);                     // (nominal only: its rank variants are the G1's)
    const int na = s.robot->nv() - 6;
    JointFrictionModel f;
    f.coulomb = VectorXd::Constant(na, 0.1);  // the G1 MJCF's frictionloss and damping
    f.viscous = VectorXd::Constant(na, 0.1);
    s.ctrl->setJointFriction(f);
    s.name += ", joint friction compensation";
    results.push_back(run(s, rounds));
  }
  robot("talos fixed", [&] { return mcbench::talos(false); });
  robot("talos floating", [&] { return mcbench::talos(true); });
  const std::vector<int> sizes = {6, 12, 24, 48, 96};
  for (const std::string kind : {"chain", "tree"}) {
    std::vector<double> full, floor_, dense;
    for (const int n : sizes) robot(kind + std::to_string(n), [&] { return mcbench::generated(kind, n); });
    if (kind == "chain" && wanted(filter, "chain48 rank")) {  // the case: 40 degenerate rows on 48 DOF
      auto d = mcbench::generated(kind, 48);
      mcbench::addDuplicateRows(d, 40);
      double nominal = 0.0;
      for (const auto& r : results)
        if (r.name.rfind("chain48 ", 0) == 0 && r.nominal == 0) nominal = r.full.median / r.floor.median;
      results.push_back(run(d, rounds, nominal));
    }
    for (const auto& r : results)
      if (r.name.rfind(kind, 0) == 0 && r.nominal == 0) {
        full.push_back(r.full.median);
        floor_.push_back(r.floor.median);
        dense.push_back(r.dense.median);
      }
    if (full.size() == sizes.size())
      std::printf("scaling over the %s series (6-96 DOF), median ~ n^k: full k = %.2f, floor k = %.2f, dense k = %.2f\n\n",
                  kind.c_str(), exponent(sizes, full), exponent(sizes, floor_), exponent(sizes, dense));
  }
  std::printf("%-100s %4s %9s %9s %9s %6s %6s %6s %7s\n", "set-up", "nv", "floor", "full", "full p99",
              "/floor", "/dense", "p99/med", "/nominal");
  for (const auto& r : results) {
    std::printf("%-100s %4d %9.2f %9.2f %9.2f %6.2f %6.2f %6.2f", r.name.c_str(), r.nv, r.floor.median,
                r.full.median, r.full.p99, r.full.median / r.floor.median, r.full.median / r.dense.median,
                r.full.p99 / r.full.median);
    if (r.nominal > 0) std::printf(" %7.2f", r.full.median / r.floor.median / r.nominal);
    std::printf("\n");
  }
  // issue 13's goals, judged on this run (printed, not the exit status: a loaded machine moves them)
  struct Goal {
    const char* what;
    int met = 0, of = 0;
    std::string missed;
  };
  Goal floor_goal{"full / floor <= 2.0 (floating base: 3.0), nominal set-ups"},
      dense_goal{"full / dense <= 1.0 (never slower than the dense comparator)"},
      rank_goal{"cost / nominal <= 1.5 on the robots, 2.0 on the chains and trees, rank-deficient variants"},
      tail_goal{"p99 / median <= 2 (a quiet machine's goal)"};
  auto judge = [](Goal& g, const std::string& name, double value, double bound) {
    ++g.of;
    if (value <= bound) {
      ++g.met;
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, " (%.2f)", value);
      g.missed += (g.missed.empty() ? "" : "; ") + name + buf;
    }
  };
  for (const auto& r : results) {
    const bool generated = r.name.rfind("chain", 0) == 0 || r.name.rfind("tree", 0) == 0;
    const bool floating = r.name.find("floating") != std::string::npos;
    if (r.nominal == 0) {
      judge(floor_goal, r.name, r.full.median / r.floor.median, floating ? 3.0 : 2.0);
    } else {
      judge(rank_goal, r.name, r.full.median / r.floor.median / r.nominal, generated ? 2.0 : 1.5);
    }
    if (r.dense.median > 0) judge(dense_goal, r.name, r.full.median / r.dense.median, 1.0);  // ("profile": none)
    judge(tail_goal, r.name, r.full.p99 / r.full.median, 2.0);
  }
  std::printf("\ngoals (issue 13) on this run:\n");
  for (const Goal* g : {&floor_goal, &dense_goal, &rank_goal, &tail_goal})
    std::printf("  %s: %s, %d of %d%s%s\n", g->what, g->met == g->of ? "met" : "MISSED", g->met, g->of,
                g->missed.empty() ? "" : "; missed: ", g->missed.c_str());
  if (failures) std::printf("%d set-ups FAILED (torque check or status)\n", failures);
  return failures ? 1 : 0;
}

// Zero heap allocations per servo cycle (issue 5): every malloc/new in the process is
// counted (glibc's allocator is interposed below) while the controller runs many cycles
// with changing states, sliding contact points, contacts switched off and on, rejected
// (NaN) measurements, a non-finite state and a rank-deficient contact set; and on a floating
// base with rigid supports (every internal-force choice, a support switched off and on,
// supports that cannot hold the base); (issue 10) a contact's life cycle through every
// phase, torque limits with priority, the safe stop and the anti-windup wiring; and (issue
// 13) the generated 96-DOF chain (dense factorisation, more than 64 DOF with the default
// sizes) and tree (run-wise tree factorisation), half the rows of the humanoid degenerate and
// 40 degenerate rows on the 48-DOF chain (identical rows merged, damped inverse). It
// also checks that the tree and the dense factorisation give the same torques to 1e-10 on
// random chains and trees.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "setups.hpp"

#include "alloc_counter.hpp"

using namespace multicontact;

static int failures = 0;

static void check(const char* what, long allocs, long cycles) {
  std::printf("%-58s %6ld cycles  %ld heap allocations\n", what, cycles, allocs);
  if (allocs != 0) ++failures;
}

template <class Body>
static void counted(const char* what, long cycles, Body body) {
  g_allocs = 0;
  g_counting = true;
  for (long k = 0; k < cycles; ++k) body(k);
  g_counting = false;
  check(what, g_allocs.load(), cycles);
}

int main() {
  // sanity: the counter sees allocations
  g_allocs = 0;
  g_counting = true;
  volatile double* probe = new double[8];
  Eigen::VectorXd probe2(100);
  g_counting = false;
  delete[] probe;
  if (g_allocs.load() < 2) {
    std::printf("allocation counter is not working\n");
    return 2;
  }

  auto a = mcbench::puma(MULTICONTACT_MODELS_DIR, 64);
  auto b = mcbench::humanoid(MULTICONTACT_MODELS_DIR, 64);
  const std::string board = "board", head = "head";
  const int forearm = a.ctrl->contactIndex("forearm");

  // the first cycle of a fresh controller is not special
  counted("PUMA560: states, sliding forearm contact, NaN y, off/on", 3000, [&](long k) {
    Controller& c = *a.ctrl;
    const size_t i = k % a.q.size();
    c.setContactGeometry(forearm, Vector3d(0.06, 0.15 + 0.0001 * (k % 500), 0.15),
                         Vector3d(-1, 0.001 * (k % 7), -1).normalized(), Vector3d::UnitX(), Vector3d::UnitY());
    if (k % 200 == 100) c.setContactActive(board, false);
    if (k % 200 == 150) c.setContactActive(board, true);
    const int m = c.contactRows();
    auto fm = a.f_measured.head(m);
    auto fd = a.f_desired.head(m);
    a.f_measured(0) = (k % 97 == 0) ? std::nan("") : 5.0 + 0.01 * (k % 13);
    c.update(a.q[i], a.v[i], fm, fd);
  });
  a.f_measured(0) = 5.0;

  // tangential friction compensation (tangential_friction.hpp): the measured f_t per cycle, an
  // absurd one now and then; then the model source with its on-line coefficient estimate
  for (TangentialSource src : {TangentialSource::Measured, TangentialSource::Model}) {
    TangentialFrictionModel tf;
    tf.source = src;
    a.ctrl->setTangentialFriction(tf);
    counted(src == TangentialSource::Measured ? "PUMA560: tangential friction compensation (measured f_t)"
                                              : "PUMA560: tangential friction compensation (mu_hat f_n)",
            1000, [&](long k) {
      Controller& c = *a.ctrl;
      const size_t i = k % a.q.size();
      for (int ci = 0; ci < static_cast<int>(c.contacts().size()); ++ci)
        c.setTangentialForce(ci, (k % 89 == 0) ? Vector3d(std::nan(""), 0, 0) : Vector3d(1.0 + 0.01 * (k % 5), -0.5, 0.2));
      const int m = c.contactRows();
      c.update(a.q[i], a.v[i], a.f_measured.head(m), a.f_desired.head(m));
    });
  }
  a.ctrl->clearTangentialFriction();

  counted("PUMA560: non-finite state, compute_torques", 200, [&](long k) {
    VectorXd& q = a.q[k % a.q.size()];
    const double keep = q(1);
    if (k % 2) q(1) = std::nan("");
    a.ctrl->computeTorques(q, a.v[0], a.f_measured, a.f_desired);
    q(1) = keep;
  });

  // wrong sizes (the C++ API: Python checks them before): never a throw, kBadSize; a wrong q or
  // q_dot holds the last torque (bad_state_hold_cycles), a wrong force vector runs the safe-stop law
  VectorXd held = a.ctrl->data().tau;
  counted("PUMA560: wrong-size q / q_dot / f (kBadSize, no throw)", 300, [&](long k) {
    Controller& c = *a.ctrl;
    const int m = c.contactRows();
    std::uint32_t s = 0;
    held = c.data().tau;
    try {
      if (k % 3 == 0) s = c.update(a.q[0].head(5), a.v[0], a.f_measured.head(m), a.f_desired.head(m));
      if (k % 3 == 1) s = c.update(a.q[0], a.v[0].head(4), a.f_measured.head(m), a.f_desired.head(m));
      if (k % 3 == 2) s = c.update(a.q[0], a.v[0], a.f_measured.head(m - 1), a.f_desired.head(m));
    } catch (...) {
      std::printf("update threw on a wrong size\n");
      ++failures;
    }
    const bool as_expected = k % 3 == 2 ? c.data().tau.allFinite() && c.data().tau.cwiseAbs().maxCoeff() > 0.0
                                        : (c.data().tau - held).cwiseAbs().maxCoeff() == 0.0;
    if (!(s & kBadSize) || !as_expected) {
      std::printf("wrong size (case %ld): status %u, |tau| %g\n", k % 3, s, c.data().tau.cwiseAbs().maxCoeff());
      ++failures;
    }
  });
  {  // (outside the counting) a wrong force vector's cycle is the safe stop's law: gravity held, damping only,
     // tau = h - safe_stop_damping A q_dot on this fixed-base arm (no contact, no task in the safe stop)
    Controller& c = *a.ctrl;
    const int m = c.contactRows();
    const std::uint32_t s = c.update(a.q[1], a.v[1], a.f_measured.head(m - 1), a.f_desired.head(m));
    const RobotData& rd = c.data().robot;
    const VectorXd want = rd.h - c.options().safe_stop_damping * (rd.A * a.v[1]);
    const double err = (c.data().tau - want).cwiseAbs().maxCoeff() / (1.0 + want.cwiseAbs().maxCoeff());
    if (!(err <= 1e-9) || (s & kTorqueClipped)) {
      std::printf("wrong-size force vector: tau differs from the safe stop's law by %g (status %u)\n", err, s);
      ++failures;
    }
  }
  {  // the servo loop's reference and geometry updates (a trajectory's samples, a geometry estimate)
    Controller& c = *a.ctrl;
    c.clearSafeStop();
    VectorXd x(2), zero = VectorXd::Zero(2);
    const Vector3d p0 = c.contactState(1).point, n0 = c.contactState(1).normal;
    counted("PUMA560: per-cycle task reference and contact geometry updates", 300, [&](long k) {
      x(0) = c.taskReference(1).x_d(0) + 1e-5 * (k % 3);  // the joint-4 task
      c.updateTaskReference(1, x.head(1), zero.head(1), zero.head(1));
      c.updateTaskReference(0, x.head(2), zero.head(2), zero.head(2));  // a wrong size: refused, no throw
      c.updateContactGeometry(1, p0 + Vector3d(1e-6 * (k % 5), 0, 0), n0);
      c.update(a.q[k % a.q.size()], a.v[0], a.f_measured, a.f_desired);
    });
  }
  {  // the wrong-size force vector's cycle is the latched safe stop's law, without latching it
    Controller& c = *a.ctrl;
    const int m = c.contactRows();
    c.clearSafeStop();  // (the NaN readings above may have latched it)
    c.update(a.q[0], a.v[0], a.f_measured.head(m - 1), a.f_desired.head(m));
    const VectorXd bad = c.data().tau;
    const bool latched = c.data().safe_stop;
    c.requestSafeStop();
    c.update(a.q[0], a.v[0], a.f_measured.head(m), a.f_desired.head(m));
    const double diff = (c.data().tau - bad).cwiseAbs().maxCoeff();
    c.clearSafeStop();
    if (latched || !(diff <= 1e-9 * (1.0 + bad.cwiseAbs().maxCoeff())) || !(bad.cwiseAbs().maxCoeff() > 0.0)) {
      std::printf("wrong-size force vector: latched %d, |tau - safe stop's| %g, |tau| %g\n", latched, diff,
                  bad.cwiseAbs().maxCoeff());
      ++failures;
    }
  }

  counted("humanoid31: states, head contact off/on", 2000, [&](long k) {
    Controller& c = *b.ctrl;
    if (k % 100 == 30) c.setContactActive(head, false);
    if (k % 100 == 60) c.setContactActive(head, true);
    const int m = c.contactRows();
    c.update(b.q[k % b.q.size()], b.v[k % b.v.size()], b.f_measured.head(m), b.f_desired.head(m));
  });

  // rank-deficient: the left forearm contact made parallel to ... itself at the hand
  auto d = mcbench::puma(MULTICONTACT_MODELS_DIR, 16);
  d.ctrl->addContact("table2", ContactType::Point, "link6", Vector3d(0, 0, 0.165), Vector3d(0, 0, -1));
  d.ctrl->setForceController("table2", 0, mcbench::makeAob(6000));
  VectorXd fm = VectorXd::Constant(4, 5.0), fd = VectorXd::Constant(4, 10.0);
  d.ctrl->update(d.q[0], d.v[0], fm, fd);
  const bool deficient = d.ctrl->data().status & kContactRankDeficient;
  counted("PUMA560: parallel contacts (damped inverse path)", 500, [&](long k) {
    d.ctrl->update(d.q[k % d.q.size()], d.v[k % d.v.size()], fm, fd);
  });
  d.ctrl->setRankStrategy(RankStrategy::DropRows, RankStrategy::DropRows);
  counted("PUMA560: parallel contacts (drop-rows path)", 500, [&](long k) {
    d.ctrl->update(d.q[k % d.q.size()], d.v[k % d.v.size()], fm, fd);
  });
  if (!deficient) {
    std::printf("the rank-deficient case was not rank deficient\n");
    ++failures;
  }

  // floating base (issue 8): two foot supports, hand contacts, CoM + chest, posture; every
  // internal-force choice, a foot lifted and put down, and supports that cannot hold the base
  auto f = mcbench::floatingHumanoid(MULTICONTACT_MODELS_DIR, 64);
  std::uint32_t seen = 0;
  counted("humanoid31_floating: 2 feet, hands, CoM, least tangential", 2000, [&](long k) {
    seen |= f.ctrl->update(f.q[k % f.q.size()], f.v[k % f.v.size()], f.f_measured, f.f_desired);
  });
  f.ctrl->setInternalForceMode(InternalForceMode::MinimumTorque);
  counted("humanoid31_floating: minimum torque", 500, [&](long k) {
    f.ctrl->update(f.q[k % f.q.size()], f.v[k % f.v.size()], f.f_measured, f.f_desired);
  });
  f.ctrl->setInternalForceMode(InternalForceMode::Commanded);
  f.ctrl->setInternalForceTarget(VectorXd::Constant(12, 1.0));
  counted("humanoid31_floating: commanded internal force", 500, [&](long k) {
    f.ctrl->update(f.q[k % f.q.size()], f.v[k % f.v.size()], f.f_measured, f.f_desired);
  });
  f.ctrl->setInternalForceMode(InternalForceMode::LeastTangential);
  {  // joint friction compensation on the floating base: its at-rest direction with the supports' forces
    auto fj = mcbench::floatingHumanoid(MULTICONTACT_MODELS_DIR, 16);
    JointFrictionModel jf;
    jf.coulomb = VectorXd::Constant(31, 0.5);
    jf.viscous = VectorXd::Constant(31, 0.1);
    fj.ctrl->setJointFriction(jf);
    std::uint32_t st = 0;
    counted("humanoid31_floating: joint friction compensation", 500, [&](long k) {
      mcbench::measure(fj, k);  // readings with a ripple: no stuck-sensor fault, no safe stop
      st |= fj.ctrl->update(fj.q[k % fj.q.size()], fj.v[k % fj.v.size()], fj.f_measured, fj.f_desired);
    });
    if ((st & kSafeStop) || !(fj.ctrl->data().tau_friction.cwiseAbs().maxCoeff() > 0.0)) {
      std::printf("the floating humanoid's joint friction compensation gave no torque (status 0x%x)\n", st);
      ++failures;
    }
  }
  counted("humanoid31_floating: right foot lifted and put down", 1000, [&](long k) {
    if (k % 100 == 20) f.ctrl->setSupportActive("right_sole", false);
    if (k % 100 == 70) f.ctrl->setSupportActive("right_sole", true);
    f.ctrl->update(f.q[k % f.q.size()], f.v[k % f.v.size()], f.f_measured, f.f_desired);
  });
  auto p = mcbench::floatingHumanoid(MULTICONTACT_MODELS_DIR, 16);
  p.ctrl->removeSupport("left_sole");
  p.ctrl->removeSupport("right_sole");
  p.ctrl->addSupport("left_point", SupportType::Point, "left_foot", Vector3d(0.02, 0, -0.1));
  p.ctrl->addSupport("right_point", SupportType::Point, "right_foot", Vector3d(0.02, 0, -0.1));
  std::uint32_t point_status = 0;
  counted("humanoid31_floating: two point feet (base not restrained)", 500, [&](long k) {
    point_status |= p.ctrl->update(p.q[k % p.q.size()], p.v[k % p.v.size()], p.f_measured, p.f_desired);
  });
  if (!(point_status & kBaseNotRestrained) || !p.ctrl->torque().allFinite()) {
    std::printf("two point feet were not reported as not restraining the base\n");
    ++failures;
  }
  if (f.ctrl->torque().size() != 31) {
    std::printf("the floating humanoid's torque does not have 31 entries\n");
    ++failures;
  }
  // --- issue 10, controller: the contact life cycle through every phase, torque limits
  // with priority (every scaling path and the clip), the safe stop (requested, and entered
  // on a lasting sensor fault), and the anti-windup wiring: a force controller whose command
  // was scaled is told u_applied = s u.
  {
    struct Probe : ForceController {
      double f = 0.0, u_last = 0.0, applied = 0.0;
      long applied_calls = 0;
      std::uint32_t faults = 0;
      void reset(double y) override { f = std::isfinite(y) ? y : 0.0; }
      ForceStatus update(double y, double fd, double, double& u) override {
        if (std::isfinite(y)) f = y;
        u = 2.0 * (fd - f);
        u_last = u;
        return ForceStatus::Ok;
      }
      double forceEstimate() const override { return f; }
      void setAppliedCommand(double u_applied) override {
        applied = u_applied;
        ++applied_calls;
      }
      std::uint32_t sensorFaults() const override { return faults; }
    };
    auto L = mcbench::puma(MULTICONTACT_MODELS_DIR, 16);
    for (auto& v : L.v) v *= 0.01;  // slow states: the life cycle sees a still link
    Controller& c = *L.ctrl;
    const std::string table = "table";
    const int table_idx = c.contactIndex(table);
    auto probe = std::make_shared<Probe>();
    c.setForceController(table, 0, probe);
    ContactLifecycle life;
    life.enabled = true;
    life.return_time = 0.3;       // the posture's return after each release (150 cycles)
    life.reapproach_speed = 0.02;  // a loss held for hold_time is approached again by the controller
    life.hold_time = 0.1;          // (50 cycles: inside the lost stretch of each 600)
    c.setContactLifecycle(table, life);
    long return_cycles = 0, reapproaches = 0;
    const VectorXd loose = VectorXd::Constant(6, 1e6), tight = VectorXd::Constant(6, 8.0),
                   tiny = VectorXd::Constant(6, 0.5);
    unsigned phases = 0;
    long scaled_cycles = 0, wiring_errors = 0, beyond = 0;
    std::uint32_t seen = 0, reasons = 0;
    counted("PUMA560: life cycle, torque limits, safe stop, anti-windup", 6000, [&](long k) {
      const long t = k % 600;
      const ContactPhase ph = c.contactPhase(table);
      const bool can_approach = ph == ContactPhase::Free || ph == ContactPhase::Lost;
      if ((t == 0 || t == 460) && can_approach) c.approach(table, 0.02);
      if (t == 350) c.release(table);
      if (k % 900 == 0) c.setTorqueLimits(loose);
      if (k % 900 == 300) c.setTorqueLimits(tight);
      if (k % 900 == 600) c.setTorqueLimits(tiny);
      if (k == 4000) c.requestSafeStop();
      if (k == 4200 || k == 5300) c.clearSafeStop();
      probe->faults = (k >= 5000 && k < 5100) ? kSensorStuck : 0u;
      const double y = (t < 100) ? 0.0 : (t < 350) ? 8.0 : (t < 460) ? 1.0 : (t < 520) ? 8.0 : 0.0;
      L.f_measured(1) = y;
      // the other contacts' readings vary as a real sensor's do (bit-identical readings are stuck)
      L.f_measured(0) = 5.0 + 1e-3 * std::sin(0.37 * static_cast<double>(k));
      L.f_measured(2) = 5.0 + 1e-3 * std::cos(0.41 * static_cast<double>(k));
      L.f_desired(1) = 10.0;
      const long calls = probe->applied_calls;
      const std::uint32_t st = c.update(L.q[k % L.q.size()], L.v[k % L.v.size()], L.f_measured, L.f_desired);
      return_cycles += c.data().posture_return.cycles >= 0 ? 1 : 0;
      reapproaches += (ph == ContactPhase::Lost && c.contactPhase(table) == ContactPhase::Approaching) ? 1 : 0;
      seen |= st;
      reasons |= c.data().safe_stop_reason;
      phases |= 1u << static_cast<int>(c.contactPhase(table));
      for (int a = 0; a < 6; ++a) beyond += std::abs(c.torque()(a)) > c.torqueLimits()(a) ? 1 : 0;
      const double s = c.data().scaling.contact;
      if (s < 1.0 && !(st & kSafeStop) && inContactSpace(c.contacts()[table_idx], c.contactState(table_idx))) {
        ++scaled_cycles;
        // a re-contact's ramp (recontact_ramp_time, on by default) tells the observer its share first:
        // applied = s x authority x u, in one call more
        const double a = commandAuthority(life, c.contactState(table_idx).life);
        const long want_calls = calls + (a < 1.0 ? 2 : 1);
        if (probe->applied_calls != want_calls || std::abs(probe->applied - s * a * probe->u_last) > 1e-12)
          ++wiring_errors;
      }
    });
    if (return_cycles == 0 || reapproaches == 0) {
      std::printf("the posture's return (%ld cycles) or the re-approach (%ld) did not run\n", return_cycles,
                  reapproaches);
      ++failures;
    }
    if (phases != 0x3F) {
      std::printf("the life cycle did not pass through every phase (seen 0x%x)\n", phases);
      ++failures;
    }
    const std::uint32_t want = kPostureLimited | kTaskLimited | kContactLimited | kTorqueClipped | kSafeStop |
                               kContactLost | kSensorFault;
    if ((seen & want) != want || !(reasons & kSafeStopSensorFault) || !(reasons & kSafeStopRequested)) {
      std::printf("not every limit / safe-stop path ran (status seen 0x%x, reasons 0x%x)\n", seen, reasons);
      ++failures;
    }
    if (beyond != 0 || scaled_cycles == 0 || wiring_errors != 0) {
      std::printf("torque limits: %ld entries beyond; anti-windup: %ld scaled cycles, %ld wiring errors\n", beyond,
                  scaled_cycles, wiring_errors);
      ++failures;
    }
  }

  // issue 13: deep chains, wide trees, many degenerate rows
  for (const char* kind : {"chain", "tree"}) {
    auto g = mcbench::generated(kind, 96, 32);
    const std::string what = std::string(kind) + "96 (96 DOF, default sizes): states";
    std::uint32_t g_status = 0;
    counted(what.c_str(), 300, [&](long k) {
      mcbench::measure(g, k);
      g_status |= g.ctrl->update(g.q[k % g.q.size()], g.v[k % g.v.size()], g.f_measured, g.f_desired);
    });
    if (g_status & (kSafeStop | kSensorFault)) {
      std::printf("%s: safe stop or sensor fault (0x%x): not the nominal cycle\n", what.c_str(), g_status);
      ++failures;
    }
  }
  auto hd = mcbench::humanoid(MULTICONTACT_MODELS_DIR, 32);
  mcbench::addDuplicateRows(hd, hd.ctrl->contactRows());
  std::uint32_t hd_status = 0;
  counted("humanoid31: half the 24 contact rows degenerate", 300, [&](long k) {
    mcbench::measure(hd, k);
    hd_status |= hd.ctrl->update(hd.q[k % hd.q.size()], hd.v[k % hd.v.size()], hd.f_measured, hd.f_desired);
  });
  auto cd = mcbench::generated("chain", 48, 32);
  mcbench::addDuplicateRows(cd, 40);
  counted("chain48: 40 degenerate contact rows", 200, [&](long k) {
    mcbench::measure(cd, k);
    hd_status |= cd.ctrl->update(cd.q[k % cd.q.size()], cd.v[k % cd.v.size()], cd.f_measured, cd.f_desired);
  });
  auto pn = mcbench::puma(MULTICONTACT_MODELS_DIR, 32);  // the damped inverse's subspace path
  mcbench::addDuplicateRows(pn, pn.ctrl->contactRows(), 1e-6);
  counted("PUMA560: half the 6 contact rows nearly degenerate (copies 1 um away)", 200, [&](long k) {
    mcbench::measure(pn, k);
    hd_status |= pn.ctrl->update(pn.q[k % pn.q.size()], pn.v[k % pn.v.size()], pn.f_measured, pn.f_desired);
  });
  if (!(hd_status & kContactRankDeficient) || (hd_status & (kSafeStop | kSensorFault))) {
    std::printf("the degenerate-row set-ups were not rank deficient, or faulted (0x%x)\n", hd_status);
    ++failures;
  }
  // tree and dense factorisation paths: the same torques on random chains and trees
  for (const char* kind : {"chain", "tree"})
    for (const int n : {6, 12, 24, 48, 96}) {
      auto g = mcbench::generated(kind, n, 8);
      double worst = 0.0;
      for (size_t i = 0; i < g.q.size(); ++i) {
        setFactorizationOverride(Factorization::Tree);
        g.ctrl->computeTorques(g.q[i], g.v[i], g.f_desired, g.f_measured);
        const VectorXd tau = g.ctrl->torque();
        setFactorizationOverride(Factorization::Dense);
        g.ctrl->computeTorques(g.q[i], g.v[i], g.f_desired, g.f_measured);
        worst = std::max(worst, (g.ctrl->torque() - tau).cwiseAbs().maxCoeff() / (1.0 + tau.cwiseAbs().maxCoeff()));
      }
      setFactorizationOverride(Factorization::Auto);
      std::printf("%s%d: tree vs dense factorisation, max |tau difference| / (1 + |tau|) = %.1e\n", kind, n, worst);
      if (!(worst <= 1e-10)) ++failures;
    }

  std::printf(failures ? "FAILED\n" : "OK: zero heap allocations per cycle\n");
  return failures ? 1 : 0;
}

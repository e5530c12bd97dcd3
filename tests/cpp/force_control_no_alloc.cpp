// Zero heap allocations and no exceptions in the force controllers' per-cycle paths (issue
// 10): every fault path of the AOB and the PI (dropouts, out-of-range and huge readings, gate
// rejections and re-acceptance, stuck readings, the bounded recovery, the velocity bound,
// setAppliedCommand), and the on-line stiffness estimate with its re-design and its fallback to the nominal model (issue 11). Built and run by tests/test_force_control_alloc.py against the sources of
// cpp/src/force_control only; every malloc/new of the process is counted while it runs.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>

#include "multicontact/force_control/aob.hpp"
#include "multicontact/force_control/pi_force.hpp"

#include "alloc_counter.hpp"

using namespace multicontact;

// A reading per cycle exercising every path: noise, NaN / huge / out-of-range readings,
// isolated spikes, sustained jumps (re-acceptance), frozen runs (stuck), returns (recovery).
static double reading(long k, double f) {
  const double noise = 0.7 * std::sin(1.7 * k) * std::cos(0.3 * k);
  const long c = k % 1000;
  if (c >= 100 && c < 200) return std::nan("");            // dropout, then recovery
  if (c == 250) return 1e160;                              // absurd
  if (c == 260) return -std::numeric_limits<double>::infinity();
  if (c == 300) return f + 1000.0;                         // isolated spike
  if (c >= 400 && c < 420) return f + 50.0 + noise;        // sustained change
  if (c >= 500 && c < 540) return 12.345;                  // frozen
  return f + noise;
}

int main() {
  g_allocs = 0;
  g_counting = true;
  volatile double* probe = new double[8];
  g_counting = false;
  delete[] probe;
  if (g_allocs.load() < 1) {
    std::printf("allocation counter is not working\n");
    return 2;
  }
  int failures = 0;
  AobParams pa = aobDesign(0.23, 6000.0, 0.002);
  pa.v_max = 0.01;
  pa.q_p_edge = 3.0;  // command-aware q_p: the command below steps every 700 cycles
  pa.velocity_variance = 1e-6;  // velocity-aided observer: v_normal a second measurement
  Aob aob(pa);
  PiForceController pi(PiForceParams{0.3, 2.7, 76.0, 0.002});
  // model stiffness half the crude plant's: the estimate moves and the AOB re-designs
  AobParams ps = aobDesign(0.23, 3000.0, 0.002);
  ps.stiffness.enabled = true;
  Aob aob_k(ps);
  // the velocity aid with its k_v from the estimate (aob.md sec. 13), the same crude plant
  AobParams pv = aobDesign(0.23, 3000.0, 0.002);
  pv.velocity_variance = 1e-6;
  pv.velocity_stiffness = true;
  Aob aob_v(pv);
  ForceController* ctrls[4] = {&aob, &pi, &aob_k, &aob_v};
  const char* names[4] = {"AOB (gate, stuck, dropout, recovery, velocity bound, velocity aid)", "PI (stuck, dropout)",
                          "AOB (stiffness estimation and re-design, faults)",
                          "AOB (velocity aid with the estimated stiffness, faults)"};
  for (int i = 0; i < 4; ++i) {
    ForceController& c = *ctrls[i];
    double f = 10.0, v = 0.0, checksum = 0.0;
    long faults = 0, raised = 0;
    g_allocs = 0;
    g_counting = true;
    try {
      for (long k = 0; k < 5000; ++k) {
        if (k % 2500 == 0) c.reset(f);
        double u = 0.0;
        c.update(reading(k, f), 10.0 + (k / 700 % 2) * 5.0, v, u);
        if (k % 3 == 0) {
          c.setAppliedCommand(0.5 * u);
          u *= 0.5;
        }
        if (k % 777 == 0) c.setAppliedCommand(std::nan(""));
        if (i >= 2 && k % 1000 == 650) v = std::nan("");  // a broken velocity reading
        faults += c.sensorFaults() != 0;
        if (i == 0 && k % 700 == 0 && k > 0) raised += aob.activeWeight() > pa.Q(3);  // the edge raised q_p
        checksum += u + c.forceEstimate();
        if (!std::isfinite(v)) v = 0.0;
        v += 0.002 * u;                // a crude plant, only to move the inputs
        f += 6000.0 * 0.002 * v;
        if (!std::isfinite(f) || std::abs(f) > 1e6) f = 10.0, v = 0.0;
      }
    } catch (...) {
      g_counting = false;
      std::printf("%s: threw\n", names[i]);
      ++failures;
      continue;
    }
    g_counting = false;
    std::printf("%-55s 5000 cycles  %ld faulty readings  %ld heap allocations  (checksum %s)\n", names[i], faults,
                g_allocs.load(), std::isfinite(checksum) ? "finite" : "NOT FINITE");
    if (g_allocs.load() != 0 || faults == 0 || !std::isfinite(checksum)) ++failures;
    if (i == 0 && raised == 0) {
      std::printf("the command-aware raise was not exercised\n");
      ++failures;
    }
  }
  const AobCounts& n = aob.counts();
  std::printf("AOB counts since the last reset: dropout %ld rejected %ld accepted %ld stuck %ld recovering %ld velocity_limited %ld\n",
              n.dropout, n.rejected, n.accepted, n.stuck, n.recovering, n.velocity_limited);
  if (n.dropout == 0 || n.rejected == 0 || n.accepted == 0 || n.stuck == 0 || n.recovering == 0 || n.velocity_limited == 0) {
    std::printf("a fault path was not exercised\n");
    ++failures;
  }
  std::printf("AOB with stiffness estimation: re-designs %ld, fallbacks %ld, model stiffness %.0f N/m, estimate %.0f N/m\n",
              aob_k.counts().redesigned, aob_k.counts().fallbacks, aob_k.modelStiffness(), aob_k.stiffnessEstimate());
  // counts restart at reset: both paths within the last 2500 cycles
  if (aob_k.counts().redesigned == 0 || aob_k.counts().fallbacks == 0) {
    std::printf("the re-design or the fallback path was not exercised\n");
    ++failures;
  }
  std::printf("AOB with the estimated stiffness in the velocity aid: k_v %.0f N/m (model %.0f N/m)\n",
              aob_v.velocityStiffness(), aob_v.modelStiffness());
  if (aob_v.velocityStiffness() == 3000.0) {
    std::printf("the velocity stiffness never moved\n");
    ++failures;
  }
  std::printf(failures ? "FAILED\n" : "OK: zero heap allocations per cycle\n");
  return failures ? 1 : 0;
}

// Two controllers in two threads, the loop in C++ (issue 13): the humanoid31 set-up of
// setups.hpp twice (independent controllers, the same states and readings), N cycles each,
// one after the other and then in two std::threads at once, interleaved over rounds; prints
// the speed-up. Beside bench_threads.py (the same from Python threads), it separates what
// the core gives two threads from what the Python loop's GIL-held part takes.
//   cmake --build build/bench --target bench_threads && build/bench/bench_threads [cycles] [rounds]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "setups.hpp"

using Clock = std::chrono::steady_clock;

namespace {

unsigned loop(mcbench::Setup& s, long n) {
  unsigned status = 0;
  for (long k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(k) % s.q.size();
    mcbench::measure(s, k);
    status |= s.ctrl->update(s.q[i], s.v[i], s.f_measured, s.f_desired);
  }
  return status;
}

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 20000;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 5;
  const std::string models = MULTICONTACT_MODELS_DIR;
  mcbench::Setup a = mcbench::humanoid(models), b = mcbench::humanoid(models);
  unsigned status = loop(a, 256) | loop(b, 256);  // warm up
  std::vector<double> one, two;
  for (int r = 0; r < rounds; ++r) {
    auto t0 = Clock::now();
    status |= loop(a, n);
    status |= loop(b, n);
    one.push_back(seconds(t0));
    unsigned sa = 0, sb = 0;
    t0 = Clock::now();
    std::thread ta([&] { sa = loop(a, n); }), tb([&] { sb = loop(b, n); });
    ta.join();
    tb.join();
    two.push_back(seconds(t0));
    status |= sa | sb;
  }
  const double t1 = median(one), t2 = median(two);
  std::printf("%s; 2 x %ld cycles in C++, median of %d rounds\n", a.name.c_str(), n, rounds);
  std::printf("  one thread, the two loops in turn: %7.3f s (%6.2f us per cycle)\n", t1, 1e6 * t1 / (2 * n));
  std::printf("  two threads at once:               %7.3f s (%6.2f us per cycle)\n", t2, 1e6 * t2 / (2 * n));
  std::printf("  speed-up two threads / one: %.2fx\n", t1 / t2);
  if (status & (multicontact::kSafeStop | multicontact::kSensorFault)) {
    std::printf("FAILED: status 0x%x seen (safe stop or sensor fault): not the nominal cycle\n", status);
    return 1;
  }
  return 0;
}

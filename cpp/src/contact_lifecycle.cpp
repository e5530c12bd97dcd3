#include "multicontact/contact_lifecycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace multicontact {

namespace {
constexpr double kFastLossPeriods = 5.0;  // time constant of y_slow [servo periods]
constexpr double kSqrt2 = 1.4142135623730951;
}  // namespace

const char* phaseName(ContactPhase p) {
  switch (p) {
    case ContactPhase::Free: return "free";
    case ContactPhase::Approaching: return "approaching";
    case ContactPhase::Touching: return "touching";
    case ContactPhase::Loaded: return "loaded";
    case ContactPhase::Releasing: return "releasing";
    case ContactPhase::Lost: return "lost";
  }
  return "";
}

void validateLifecycle(const std::string& c, const ContactLifecycle& p) {
  auto positive = [&](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument("contact '" + c + "': life cycle " + what + " must be finite and > 0");
  };
  positive(p.period, "period");
  positive(p.noise_variance, "noise_variance");
  positive(p.k_sigma, "k_sigma");
  positive(p.approach_gain, "approach_gain");
  positive(p.max_approach_speed, "max_approach_speed");
  positive(p.ramp_time, "ramp_time");
  positive(p.release_time, "release_time");
  positive(p.loss_speed, "loss_speed");
  positive(p.max_normal_speed, "max_normal_speed");
  positive(p.normal_damping, "normal_damping");
  positive(p.hold_time, "hold_time");
  positive(p.hold_speed, "hold_speed");
  auto nonneg = [&](double v, const char* what) {
    if (!(std::isfinite(v) && v >= 0))
      throw std::invalid_argument("contact '" + c + "': life cycle " + what + " must be finite and >= 0");
  };
  nonneg(p.loss_confirm_speed, "loss_confirm_speed");
  nonneg(p.reapproach_speed, "reapproach_speed");
  nonneg(p.approach_timeout, "approach_timeout");
  nonneg(p.recontact_ramp_time, "recontact_ramp_time");
  nonneg(p.return_time, "return_time");
  if (!(p.fast_loss_fraction >= 0 && p.fast_loss_fraction < 1))
    throw std::invalid_argument("contact '" + c + "': life cycle fast_loss_fraction must lie in [0, 1) (0: off)");
  if (p.reapproach_speed > p.max_approach_speed)
    throw std::invalid_argument("contact '" + c + "': life cycle reapproach_speed must not exceed max_approach_speed");
  if (!(std::isfinite(p.touch_speed_tol) && p.touch_speed_tol >= 0))
    throw std::invalid_argument("contact '" + c + "': life cycle touch_speed_tol must be finite and >= 0");
  if (!(p.loss_fraction > 0 && p.loss_fraction < 1))
    throw std::invalid_argument("contact '" + c + "': life cycle loss_fraction must lie in (0, 1)");
  if (!(p.hold_speed < p.loss_speed))
    throw std::invalid_argument("contact '" + c + "': life cycle hold_speed must be below loss_speed");
}

double touchThreshold(const ContactLifecycle& p) { return p.k_sigma * std::sqrt(p.noise_variance); }

std::uint32_t lifecycleStep(const ContactLifecycle& p, LifecycleState& s, double y, double v_n, double f_cmd) {
  std::uint32_t ev = kLifeNone;
  const bool y_ok = std::isfinite(y);
  // the mean of the last two readings (a missing one: the other alone)
  double mean = y;
  if (y_ok && s.y_prev_valid) mean = 0.5 * (y + s.y_prev);
  const double thr = touchThreshold(p);
  const bool v_ok = std::isfinite(v_n);
  if (!std::isfinite(f_cmd)) f_cmd = s.f_d;
  // a held loss is approached again (reapproach_speed): the last cycle judged the hold at hold_time (a
  // failed one is the safe stop, which steps no life cycle), this one approaches
  if (s.phase == ContactPhase::Lost && s.held && p.reapproach_speed > 0) {
    s.phase = ContactPhase::Approaching;
    s.speed = p.reapproach_speed;
    s.t = 0.0;
    s.held = false;
    ev |= kLifeReapproached;
  }
  s.t += p.period;
  const double y_slow = s.y_slow;  // before this cycle's reading: the fast loss test's reference
  switch (s.phase) {
    case ContactPhase::Free:
      s.f_d = 0.0;
      break;
    case ContactPhase::Approaching:
      s.f_d = 0.0;
      if (y_ok && mean > thr && v_ok && v_n >= -p.touch_speed_tol) {
        s.phase = ContactPhase::Touching;
        s.t = 0.0;
        s.f_from = mean;
        s.f_d = mean;
        s.f_slow = mean;
        s.y_slow = mean;
        // a re-contact's ramp starts at the share of the commanded approach speed the link still has:
        // an impact at that speed needs the row's full braking, a surface that came back onto a link
        // held at rest (v_n ~ 0) gets the ramp from 0 (continuous in v_n between the two)
        s.authority_from = s.speed > 0 ? std::clamp(v_n / s.speed, 0.0, 1.0) : 0.0;
        ev |= kLifeJoined;
      } else if (p.approach_timeout > 0 && s.t >= p.approach_timeout) {
        ev |= kLifeApproachFailed;
      }
      break;
    case ContactPhase::Touching:
      s.phase = ContactPhase::Loaded;
      s.t = p.period;
      [[fallthrough]];
    case ContactPhase::Loaded: {
      const double a = std::min(s.t / p.ramp_time, 1.0);
      s.f_d = s.f_from + a * (f_cmd - s.f_from);
      const double tau = 0.25 * p.ramp_time;
      s.f_slow += p.period / (tau + p.period) * (s.f_d - s.f_slow);
      // the reading low-passed over a few periods: a controlled unloading (a commanded step down, a
      // returning surface pushed back) falls slower than it follows, a vanished force faster
      const double tau_y = kFastLossPeriods * p.period;
      // (rising by at most k sigma a cycle: one spike, 1e160 N, must not make the next reading a "fall")
      if (y_ok) s.y_slow += p.period / (tau_y + p.period) * (std::min(mean, s.y_slow + thr) - s.y_slow);
      break;
    }
    case ContactPhase::Releasing: {
      const double a = std::min(s.t / p.release_time, 1.0);
      s.f_d = (1.0 - a) * s.f_from;
      // leave once the force is below the threshold (bumpless: little force is left to stop
      // compensating), at the latest one release_time after the ramp
      const bool gone = y_ok && mean < thr;
      if (gone || s.t >= 2.0 * p.release_time) {
        s.phase = ContactPhase::Free;
        s.after_loss = false;
        s.t = 0.0;
        s.f_d = 0.0;
        ev |= kLifeLeft;
      }
      break;
    }
    case ContactPhase::Lost:
      s.f_d = 0.0;
      if (s.t >= p.hold_time && v_ok) {
        if (std::abs(v_n) > p.hold_speed) ev |= kLifeHoldFailed;
        else s.held = true;
      }
      break;
  }
  // loss: force far below a command above the threshold, or the link moving away
  if (s.phase == ContactPhase::Loaded) {
    const double f_ref = std::min(s.f_d, s.f_slow);
    const bool weak = y_ok && f_ref > thr && mean < p.loss_fraction * f_ref;
    // moving away while the force exceeds the command is being pushed (a returning surface), not lost
    const bool away = v_ok && v_n < -p.loss_speed && !(y_ok && mean > f_ref);
    // the fast test on the mean of two readings at k sigma, and on this reading alone at sqrt(2) k sigma:
    // the same false-alarm rate per sample, Q(sqrt(2) k); the single reading sees a fall one cycle
    // earlier when the reading before it still carried force (a load cell ringing under a retracting mount)
    const bool fast_armed = p.fast_loss_fraction > 0 && s.t >= p.ramp_time && y_ok && y_slow > thr && v_ok &&
                            v_n >= -p.loss_confirm_speed;
    const double fast_level = std::min(p.fast_loss_fraction * y_slow, y_slow - thr);
    const double single_level = std::min(p.fast_loss_fraction * y_slow, y_slow - kSqrt2 * thr);
    const bool fast = fast_armed && (mean < fast_level || y < single_level);
    if (weak || away || fast) {
      s.phase = ContactPhase::Lost;
      s.t = 0.0;
      s.f_d = 0.0;
      s.after_loss = true;
      s.held = false;
      ev |= kLifeLost | kLifeLeft;
    }
  }
  s.y_prev = y;
  s.y_prev_valid = y_ok;
  // the re-contact's ramp-in of f^* (commandAuthority): a0 in the touching cycle, a0 + (1 - a0) t / T
  // while loaded, held through a release (a step back to 1 there would jump the command by (1 - share) f^*)
  if (!s.after_loss || !(p.recontact_ramp_time > 0)) s.authority = 1.0;
  else if (s.phase == ContactPhase::Touching) s.authority = s.authority_from;
  else if (s.phase == ContactPhase::Loaded)
    s.authority = s.authority_from + (1.0 - s.authority_from) * std::min(s.t / p.recontact_ramp_time, 1.0);
  else if (s.phase != ContactPhase::Releasing) s.authority = 1.0;
  return ev;
}

double guardedAcceleration(const ContactLifecycle& p, const LifecycleState& s, double v_n) {
  if (!std::isfinite(v_n)) return 0.0;
  if (s.phase == ContactPhase::Approaching) return p.approach_gain * (s.speed - v_n);
  if (s.phase == ContactPhase::Lost) return -p.approach_gain * v_n;
  return 0.0;
}

double commandAuthority(const ContactLifecycle& p, const LifecycleState& s) {
  if (!s.after_loss || !(p.recontact_ramp_time > 0)) return 1.0;
  if (s.phase == ContactPhase::Touching || s.phase == ContactPhase::Loaded || s.phase == ContactPhase::Releasing)
    return s.authority;  // lifecycleStep's, this cycle
  return 1.0;
}

}  // namespace multicontact

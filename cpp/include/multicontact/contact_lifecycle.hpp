// Contact life cycle (issue 10, item 1): making, loading, releasing and losing a contact.
//
//   free --approach(v)--> approaching --force above threshold, not moving away--> touching
//   touching --(next cycle)--> loaded --release()--> releasing --ramp done--> free
//   loaded --force far below the command, or moving away--> lost
//   lost --approach(v)--> approaching;   lost / approaching --release()--> free
//
// * approaching: a guarded move under motion control: a motion row n^T J_v at the contact
//   point (in the contacts' null space, after the tasks) with f^* = k_a (v - v_n).
// * touching: detected when the mean of the last two readings exceeds k sigma (sigma^2 the
//   reading's noise variance) while v_n >= -v_tol. The mean of two halves the variance, so
//   a false alarm per sample has probability Q(sqrt(2) k): k = 4 gives 7.6e-9, i.e. 0.008
//   expected in 10^6 samples; a force step is seen one sample after it (two at most).
//   The row joins the contact space, its force controllers are reset with the reading.
// * loaded: force control on; the desired force ramps from the touch force to the command
//   over ramp_time. |v_n| above max_normal_speed adds a damping -d (v_n - v_max) along the
//   normal (kNormalVelocityLimit).
// * releasing: the desired force ramps from its value to 0 over release_time; as soon as the
//   mean reading is below the threshold (at the latest release_time after the ramp), the row
//   leaves the contact space (free: no row; the link is under the tasks and the posture).
// * lost: mean of two readings < loss_fraction f_ref, or v_n < -loss_speed, with f_ref =
//   min(f_d, f_d low-passed over the force loop's own time scale, ramp_time / 4) above the
//   touch threshold: a commanded step up is not a force the contact can carry at once (a
//   5 -> 15 N step on a contact carrying 3 N is no loss), a step down counts at once. The row leaves the contact space in that cycle, its force controllers
//   are reset when it rejoins, the link is held by a damping row (f^* = -k_a v_n), kContactLost
//   is set every cycle it lasts. A force that vanishes is declared lost one or two samples
//   later. If after hold_time the link still moves faster than hold_speed along the normal,
//   the hold failed: the controller enters its safe stop; else, with reapproach_speed > 0, the
//   contact is approached again at that speed from the next cycle (kLifeReapproached; the cycle that
//   reaches hold_time judges the hold, the next acts on the verdict, as an approach() between them).
//   This is the one re-approach: the simulation's scenario key `reapproach` sets reapproach_speed.
// * fast loss: the slow level loss_fraction f_ref sits within the noise of a small command (0.1 x
//   5 N = 0.5 N against sigma 0.77 N), so a vanishing force was declared 3-4 periods late. Once the
//   ramp is done, a force that FELL is a loss too: the mean reading below min(fast_loss_fraction
//   y_slow, y_slow - k_sigma sigma), y_slow = the reading low-passed over 5 periods (a vanished force
//   falls faster than that, a controlled unloading, e.g. from a returning surface's push, slower),
//   above the threshold (a false alarm per sample Q(sqrt(2) k_sigma), as the touch), while the link
//   does not move away (v_n >= -loss_confirm_speed: a commanded step down moves it away). Against
//   the command instead of y_slow it declared a contact still loading through the joints' stiction
//   lost; with y_slow over ramp_time / 4 the unloading after a re-contact. The reading alone below
//   min(fast_loss_fraction y_slow, y_slow - sqrt(2) k_sigma sigma) counts too (same false-alarm rate per
//   sample as the mean at k_sigma): a load cell under a retracting mount rings for 4 ms after the step
//   (3.5, 32, 12, then -1.9 N), and the mean of the last two first falls a cycle after the reading.
// * re-contact after a loss: the surface that went away comes back by itself (lose_contact: the
//   board's mount steps back onto the held tip) and its force rises faster than any command made it:
//   7.5 -> 10.8 N within 10 ms while the ramp starts at the touch force. The row's observer, restarted
//   at the touch with its active state 0, takes that rise as an input disturbance (p_hat 0 -> 7 m/s^2
//   in 8 ms) and, at full authority, commanded the link away from the board (joint 1's torque +80 N m),
//   which broke joints 1 and 6 loose; with the other joints partly stuck (the PUMA's Coulomb friction;
//   the sensor noise dithers joint 2 loose in half the cycles, joint 3 stays stuck) the decoupling of
//   the model's A no longer holds on the plant and the other contact's force dipped 0.6-0.9 N
//   (lose_contact, paired; 0.00 N with the noise off: every joint of the table's chain then stays stuck).
//   After a loss the re-made row's force-control command therefore ramps in over recontact_ramp_time
//   (0.2 s), from the share a0 = v_n / approach speed (in [0, 1]) the link still has at the touch:
//   f^* x (a0 + (1 - a0) min(t / T, 1)), t from the touch, the observer told the applied command
//   (anti-windup); the compensation J^T f_hat acts in full at once (bumpless as any join). A link that
//   hits the surface at the approach speed needs the row's braking at once (a first approach:
//   make_contact's first peak; the fault campaign's 5 cm/s re-approaches onto a table that came back,
//   where a ramp from 0 moved the stiction's end states by up to 0.6 N), so there a0 = 1 and f^* is
//   in full as without the ramp; a surface that comes back onto a link held at rest gets the ramp
//   from 0. 0 turns it off.
// * the posture's return after a release (return_time > 0, fixed base): once a released row has left
//   (releasing -> free; not a loss), the posture's reference moves from the pose in that cycle back to
//   the one it had, along the smooth step 3 s^2 - 2 s^3, s = t / return_time: the freed DOF returns
//   without the step of the posture's PD by the whole offset (2 cm x kp on make_contact's tool, which
//   moved the other contact 1.0 N). The controller runs it in update() between the life-cycle step
//   and the law (ControllerData::posture_return); setPosture() ends it (the caller's reference wins).
// A row joining or leaving changes Gamma by what that row's force starts or stops being
// compensated (J_c,i^T f_c_hat,i, the touch force at a join, the ramped-out force at a
// release) plus the switch of its commanded acceleration; the rows of the other contacts,
// the tasks and the posture are decoupled from it (tests/test_core_lifecycle.py bounds the
// jump).
//
// Model/Data split: ContactLifecycle (the constants, validated when set) lives in the
// contact's model (Contact::lifecycle); LifecycleState (phase, timers, ramp) in its
// ContactState. A managed contact's rows stay in update()'s inputs (f_measured, f_desired:
// one per row of every active contact, whatever the phase); only the rows of touching,
// loaded and releasing contacts are in the contact space. Point contacts only.
#pragma once

#include <cstdint>
#include <string>

namespace multicontact {

enum class ContactPhase { Free = 0, Approaching = 1, Touching = 2, Loaded = 3, Releasing = 4, Lost = 5 };

const char* phaseName(ContactPhase p);

/// The constant description of a contact's life cycle (per contact).
struct ContactLifecycle {
  bool enabled = false;
  double period = 0.002;           ///< servo period [s]
  double noise_variance = 0.6;     ///< variance of the force reading [N^2]
  double k_sigma = 4.0;            ///< touch threshold = k_sigma sigma (on the mean of two readings)
  double touch_speed_tol = 0.005;  ///< touch confirmed while v_n >= -tol [m/s] (not moving away)
  double approach_gain = 20.0;     ///< k_a [1/s]: approach f^* = k_a (v - v_n), hold f^* = -k_a v_n
  double max_approach_speed = 0.1; ///< approach() refuses faster commands [m/s]
  double ramp_time = 0.2;          ///< touch force -> command [s]
  double release_time = 0.2;       ///< desired force -> 0 [s]
  double loss_fraction = 0.2;      ///< lost when the mean reading < loss_fraction f_ref (see above)
  double loss_speed = 0.05;        ///< lost when v_n < -loss_speed [m/s]
  double max_normal_speed = 0.05;  ///< in force control, |v_n| beyond this is damped [m/s]
  double normal_damping = 50.0;    ///< d [1/s] of that damping
  double hold_time = 0.2;          ///< lost this long [s] and still |v_n| > hold_speed: hold failed
  double hold_speed = 0.01;        ///< [m/s]
  /// the fast loss test (after the ramp): the mean reading below min(fast_loss_fraction y_slow,
  /// y_slow - k_sigma sigma) (y_slow: the reading low-passed over 5 periods) while the link does not
  /// move away (v_n >= -loss_confirm_speed); 0 turns it off
  double fast_loss_fraction = 0.5;
  double loss_confirm_speed = 0.005; ///< [m/s]
  /// > 0: a lost contact held still (|v_n| <= hold_speed) for hold_time is approached again at this
  /// speed by the life cycle itself [m/s]; 0: it stays lost until approach() / release()
  double reapproach_speed = 0.0;
  /// > 0: an approach that has not touched after this long failed (the controller's safe stop) [s];
  /// 0: no bound. A guarded move must not run on into whatever the pose reaches (campaign: a table 50 mm
  /// farther than assumed drove the PUMA's wrist into its singularity, q5 -> 0, and stalled there)
  double approach_timeout = 0.0;
  /// > 0: after a loss, the re-made row's force-control command f^* ramps in over this time from
  /// the touch [s], from the share v_n / approach speed; 0: in full at once (the re-contact note above)
  double recontact_ramp_time = 0.2;
  /// > 0: once the released row has left, the posture's reference returns from the pose then to the
  /// one it had along 3 s^2 - 2 s^3 over this time [s] (fixed base only); 0: at once (the PD's step)
  double return_time = 0.0;
};

/// Throws std::invalid_argument naming the contact and the parameter (non-finite, <= 0,
/// loss_fraction outside (0, 1), hold_speed above loss_speed...).
void validateLifecycle(const std::string& contact, const ContactLifecycle& p);

/// k_sigma sqrt(noise_variance) [N].
double touchThreshold(const ContactLifecycle& p);

/// A contact's life-cycle state (per cycle, in ContactState).
struct LifecycleState {
  ContactPhase phase = ContactPhase::Free;
  double speed = 0.0;    ///< approach speed [m/s]
  double t = 0.0;        ///< time in the phase [s]
  double f_from = 0.0;   ///< ramp start: touch force (loaded), desired force at release()
  double f_d = 0.0;      ///< the desired force handed to the force controller this cycle
  double f_slow = 0.0;   ///< f_d low-passed (time constant ramp_time / 4), for the loss test's reference
  double y_slow = 0.0;   ///< the reading low-passed over 5 periods (while loaded), for the fast loss test
  double y_prev = 0.0;   ///< previous reading (NaN: none)
  bool y_prev_valid = false;
  bool after_loss = false;  ///< lost since the last release / free approach: the next touch is a re-contact
  double authority = 1.0;   ///< commandAuthority's share this cycle (held through a release)
  double authority_from = 0.0;  ///< a re-contact's share at the touch: v_n / approach speed in [0, 1]
  bool held = false;  ///< lost, and the hold passed its check at hold_time (re-approached next cycle)
};

/// Events of one lifecycleStep.
enum LifecycleEvent : std::uint32_t {
  kLifeNone = 0,
  kLifeJoined = 1u << 0,      ///< the row enters the contact space this cycle
  kLifeLeft = 1u << 1,        ///< the row leaves it this cycle
  kLifeLost = 1u << 2,        ///< declared lost this cycle
  kLifeHoldFailed = 1u << 3,  ///< lost for hold_time and still moving
  kLifeReapproached = 1u << 4,  ///< lost, held for hold_time: approached again (reapproach_speed)
  kLifeApproachFailed = 1u << 5,  ///< approaching for approach_timeout without a touch
};

/// The rows of a contact in this phase are in the contact space (force controlled).
inline bool inContactSpace(ContactPhase p) {
  return p == ContactPhase::Touching || p == ContactPhase::Loaded || p == ContactPhase::Releasing;
}
/// A motion row holds the contact point along the normal (approach, or the lost hold).
inline bool guardedRow(ContactPhase p) { return p == ContactPhase::Approaching || p == ContactPhase::Lost; }

/// One cycle: reading y [N] (row 0), normal velocity v_n [m/s], the user's command f_cmd [N].
/// Updates the phase, timers and s.f_d; returns LifecycleEvent bits. Never throws.
std::uint32_t lifecycleStep(const ContactLifecycle& p, LifecycleState& s, double y, double v_n, double f_cmd);

/// The guarded row's commanded acceleration (approach: k_a (v - v_n); lost: -k_a v_n).
double guardedAcceleration(const ContactLifecycle& p, const LifecycleState& s, double v_n);

/// The share of its force-control command f^* a row in the contact space applies this cycle: < 1
/// only while a re-contact after a loss ramps in (recontact_ramp_time), else 1; a release during the
/// ramp keeps the share it had (the release ramps f_d down from there: no step in f^*). In [0, 1].
double commandAuthority(const ContactLifecycle& p, const LifecycleState& s);

}  // namespace multicontact

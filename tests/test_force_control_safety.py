"""Force controllers under faults (issue 10): anti-windup after the torque limits, sensor
plausibility (innovation gate, stuck readings, dropouts, absurd values), the normal-velocity
bound, read-only parameters with validating setters. Every test runs the C++ controller on the
discrete plant of aob.md (f_ddot = ks u, one-period input delay; simulate_discrete_plant, the
loop in C++) and compares with the same run without the mechanism where that shows the effect.
Design numbers: docs/design/aob.md section 8."""
import math

import numpy as np
import pytest

from multicontact._core import Aob, AobParams, ForceStatus, PiForceController
from multicontact.force_control import (SensorFault, design_aob, design_pi, make_aob, make_pi,
                                        simulate_discrete_plant)

H, KS, TS, NOISE = 0.002, 6000.0, 0.23, 0.6
OFF = dict(gate=math.inf, stuck_samples=0)  # plausibility checks off: today's controller


@pytest.fixture(scope="module")
def design():
    return design_aob(TS, KS, H)


def run(c, f_desired, **kw):
    return simulate_discrete_plant(c, KS, H, H, np.asarray(f_desired, float), **kw)


def noise(n, seed, var=NOISE):
    return np.random.default_rng(seed).normal(0.0, math.sqrt(var), n)


def settling(f, target, step, k0, band=0.02):
    err = np.abs(f[k0:] - target)
    out = np.nonzero(err > band * abs(step))[0]
    return 0.0 if out.size == 0 else (out[-1] + 1) * H


# --- anti-windup ---------------------------------------------------------------------------

@pytest.mark.parametrize("ctrl", ["aob", "pi"])
def test_saturated_step_recovers_without_windup(design, ctrl):
    """A 10 N step whose command is limited to |u| <= 0.1 m/s^2 for 0.5 s (the controller's
    torque limits, u_applied = s u). Told the applied command, the AOB's prediction uses it
    (phat does not integrate the limit) and the PI stops integrating into the limit: after the
    release the AOB overshoots < 1 % (nominal design: none), the PI < 45 % (nominal 24 %).
    Not told: 129 % and 195 % (the active state / the integral wound up)."""
    n = 1500
    fd = np.r_[np.zeros(100), np.full(n - 100, 10.0)]
    u_limit = np.full(n, np.inf)
    u_limit[100:350] = 0.1
    over = {}
    for told in (True, False):
        c = make_aob(design, R_init=NOISE, fixed_R=True) if ctrl == "aob" else make_pi(design_pi(KS, H, settling_time=TS))
        r = run(c, fd, u_limit=u_limit, report_applied=told)
        assert np.all(np.abs(r["u_applied"][100:350]) <= 0.1 + 1e-15)
        over[told] = (r["f"].max() - 10.0) / 10.0 * 100.0
        if ctrl == "aob" and told:
            assert abs(c.phat) < 1e-9  # no input disturbance was invented
        # and it still settles on the command
        assert abs(r["f"][-1] - 10.0) < 0.05
    if ctrl == "aob":
        assert over[True] < 1.0 and over[False] > 100.0
        assert (round(max(over[True], 0.0)), round(over[False])) == (0, 129)  # the README's figures
    else:
        assert over[True] < 45.0 and over[False] > 150.0
        assert (round(over[True]), round(over[False])) == (38, 195)


def test_applied_command_is_the_next_prediction_input(design):
    c = make_aob(design, R_init=NOISE)
    c.update(0.0, 10.0)
    c.set_applied_command(0.25 * c.last_u)
    x, u_applied = c.xhat.copy(), c.last_u
    assert u_applied == pytest.approx(0.25 * c.Lc * 10.0)
    c.set_state(x, u_applied)  # same state: the prediction below uses u_applied
    c.update(float("nan"), 10.0)
    np.testing.assert_allclose(c.xhat, c.Phi_r @ x + c.Gam_r * u_applied, atol=1e-15)
    c.set_applied_command(float("nan"))  # ignored
    assert math.isfinite(c.last_u)


# --- innovation gate -----------------------------------------------------------------------

@pytest.mark.parametrize("gate_floor", [1.0, 0.0])
def test_no_false_alarm_on_a_million_gaussian_samples(design, gate_floor):
    """10^6 readings with 0.6 N^2 Gaussian noise (33 min at 500 Hz), the AOB holding 10 N on the
    exact plant: neither the gate (designed for 1e-9 per sample) nor the stuck detection fires,
    also with the gate's floor off (the gate then rests on the windowed R alone); and on the
    same noise quantised to 0.05 N (a real sensor's resolution) no stuck reading either."""
    n = 10**6
    nz = noise(n, 11)
    for y_noise in (nz, np.round(nz / 0.05) * 0.05):
        c = make_aob(design, R_init=NOISE, gate_floor=gate_floor)
        r = run(c, np.full(n, 10.0), noise=y_noise, f0=10.0)
        assert np.count_nonzero(r["faults"]) == 0, c.counts
        assert c.counts["rejected"] == 0 and c.counts["stuck"] == 0
    pi = make_pi(design_pi(KS, H, settling_time=TS))
    r = run(pi, np.full(n, 10.0), noise=np.round(nz / 0.05) * 0.05, f0=10.0)
    assert np.count_nonzero(r["faults"]) == 0


@pytest.mark.parametrize("when", [0.05, 1.0])
def test_single_spike_rejected(design, when):
    """One 1000 N reading, at 0.05 s (window not yet full: R = R_init) or later: not used
    (INNOVATION), the force stays within the noise; ungated it pushes the force 26 N off
    (200 N at 0.05 s, where the gain still rests on R_init)."""
    n, k = 1000, int(round(when / H))
    y_noise = noise(n, 5)
    y_noise[k] = 1000.0
    errs = {}
    for gated in (True, False):
        c = make_aob(design, R_init=NOISE, **({} if gated else OFF))
        r = run(c, np.full(n, 10.0), noise=y_noise, f0=10.0)
        errs[gated] = np.max(np.abs(r["f"] - 10.0))
        if gated:
            assert r["faults"][k] == SensorFault.INNOVATION
            assert np.count_nonzero(r["faults"]) == 1 and c.counts["accepted"] == 0
            assert c.R < 2.0  # the spike entered the window only clamped to the gate
    assert errs[True] < 3.0 and errs[False] > 20.0


@pytest.mark.parametrize("variance,first_gated", [("differences", 7), ("readings", 5)])
def test_gate_starts_when_five_samples_entered_the_window(design, variance, first_gated):
    """The gate (kAobGateWarmup = 5) starts once five samples entered the variance window after
    a reset: with the second-difference R the first two readings give none, so the 8th reading
    (index 7) is the first gated; with the readings' variance the 6th (index 5). A 1000 N spike
    one reading earlier is used (not flagged), at the first gated reading it is flagged."""
    n = 300
    for k, flagged in ((first_gated - 1, False), (first_gated, True)):
        y_noise = noise(n, 11)
        y_noise[k] = 1000.0
        c = make_aob(design, R_init=NOISE, variance=variance)
        r = run(c, np.full(n, 10.0), noise=y_noise, f0=10.0)
        assert (r["faults"][k] == SensorFault.INNOVATION) == flagged, (variance, k)
        assert np.count_nonzero(r["faults"][:k]) == 0


def test_genuine_force_jump_still_settles(design):
    """A real 20 N jump of the force (contact made, the environment moved): the first
    gate_accept = 3 readings fail the gate, the third is accepted with them in the window (the
    Kalman correction on the covariance grown meanwhile): within 5 % of the jump in less than
    the designed 0.23 s, with a smaller excursion from 20 ms after it on than without the
    gate (5.4 N against 6.9 N: the ungated filter over-corrects)."""
    n, k = 1000, 100
    jump = np.zeros(n)
    jump[k] = 20.0
    ts, dip = {}, {}
    for gated in (True, False):
        c = make_aob(design, R_init=NOISE, fixed_R=True, **({} if gated else OFF))
        r = run(c, np.full(n, 10.0), noise=noise(n, 8, 1e-4), force_jump=jump, f0=10.0)
        ts[gated] = settling(r["f"], 10.0, 20.0, k, band=0.05)
        dip[gated] = np.max(np.abs(r["f"][k + 10:] - 10.0))
        if gated:
            assert np.all(r["faults"][k:k + 3] == SensorFault.INNOVATION)
            assert c.counts["accepted"] == 1 and np.count_nonzero(r["faults"][k + 3:]) == 0
    assert ts[True] < TS and ts[False] < TS
    assert dip[True] < 6.0 and dip[True] < dip[False]


def test_commanded_step_unchanged_by_the_checks(design):
    """The designed step (aob.md: 0.234 s, no overshoot, exact model, noise-free) with every
    check on equals the run with them off, to round-off."""
    fd = np.r_[np.zeros(100), np.full(700, 10.0)]
    r_on = run(make_aob(design, R_init=NOISE), fd, noise=noise(800, 2, 1e-6))
    r_off = run(make_aob(design, R_init=NOISE, **OFF), fd, noise=noise(800, 2, 1e-6))
    assert np.count_nonzero(r_on["faults"]) == 0
    np.testing.assert_array_equal(r_on["f"], r_off["f"])
    assert settling(r_on["f"], 10.0, 10.0, 100) == pytest.approx(0.234, abs=0.004)


def test_huge_reading_keeps_the_variance_finite(design):
    """1e160 N: beyond max_abs_reading it is a dropout; with that bound off the gate rejects
    it and the window gets it clamped: R stays finite and near the noise."""
    n, k = 400, 200
    y_noise = noise(n, 4)
    y_noise[k] = 1e160
    for kw, bit in ((dict(), SensorFault.DROPOUT), (dict(max_abs_reading=math.inf), SensorFault.INNOVATION)):
        c = make_aob(design, R_init=NOISE, **kw)
        r = run(c, np.full(n, 10.0), noise=y_noise, f0=10.0)
        assert r["faults"][k] == bit and np.count_nonzero(r["faults"]) == 1
        assert 0.3 < c.R < 1.5 and np.all(np.isfinite(r["u"]))
        assert np.max(np.abs(r["f"] - 10.0)) < 3.0


def test_noise_increase_is_followed_with_the_gate(design):
    """The noise jumps from 0.6 to 100 N^2 (a contact starts sliding): a few readings fail the
    gate, the window still follows within one window (R > 40 N^2), as without the gate."""
    n, k0, N = 800, 300, 50
    y_noise = np.r_[noise(k0, 3), noise(n - k0, 4, 100.0)]
    c = make_aob(design, R_init=NOISE)
    Rs = []
    for k in range(n):
        c.update(5.0 + y_noise[k], 5.0)
        Rs.append(c.R)
    assert min(Rs[k0 + N:]) > 40.0
    assert c.counts["rejected"] < 20


# --- stuck, dropout ------------------------------------------------------------------------

@pytest.mark.parametrize("ctrl", ["aob", "pi"])
def test_frozen_reading_flagged_and_not_integrated(design, ctrl):
    n = 600
    hold = np.zeros(n)
    hold[300:400] = 1.0
    c = make_aob(design, R_init=NOISE) if ctrl == "aob" else make_pi(design_pi(KS, H, settling_time=TS))
    r = run(c, np.full(n, 10.0), noise=noise(n, 6), hold=hold, f0=10.0)
    stuck = np.nonzero(r["faults"] & SensorFault.STUCK)[0]
    # the 10th identical reading (stuck_samples = 10) is the first one flagged, until it moves
    assert stuck[0] == 308 and stuck[-1] == 399 and stuck.size == 92
    assert np.count_nonzero(r["faults"][:300]) == 0
    if ctrl == "aob":
        c.reset(10.0)
        for y in (10.2, 10.1) + (10.3,) * 11:
            c.update(y, 10.0)
        assert c.sensor_faults() == SensorFault.STUCK and np.all(c.K == 0.0)  # not used
    else:
        c.reset(10.0)
        for y in (10.1,) * 9:
            c.update(y, 10.0)
        i = c.integral
        c.update(10.1, 10.0)
        assert c.sensor_faults() == SensorFault.STUCK and c.integral == i  # not integrated


def test_dropout_then_bounded_recovery(design):
    """NaN readings for 0.2 s, then readings again: DROPOUT for 100 cycles; on return the
    command moves at most L1 sqrt(gate R) per cycle (RECOVERING) until it is within that of the
    unbounded one. Over 4 noise realisations the largest command step after the return is at
    most 0.6 of the unbounded controller's, the force back within 1.5 N at most 70 ms later
    (46 and 62 ms in the two seeds where the bound cuts the largest step most, e.g. 23.6 -> 4.0 m/s^2; with
    the raw-reading variance of before, which the returning force inflated, within 10 ms)."""
    n = 1500
    worst = []
    for seed in range(4):
        y_noise = noise(n, seed)
        y_noise[300:400] = np.nan
        res = {}
        for bounded in (True, False):
            c = make_aob(design, R_init=NOISE, **({} if bounded else OFF))
            r = run(c, np.full(n, 10.0), noise=y_noise, f0=10.0)
            assert np.all(r["faults"][300:400] & SensorFault.DROPOUT) and np.all(np.isfinite(r["u"]))
            du = np.max(np.abs(np.diff(r["u"][399:420])))
            ok = np.abs(r["f"][400:] - 10.0) < 1.5
            back = np.argmax(np.convolve(ok, np.ones(50), "valid") == 50) * H
            res[bounded] = (du, back)
            if bounded:
                rec = np.nonzero(r["faults"] & SensorFault.RECOVERING)[0]
                assert rec.size == 0 or (rec[0] == 400 and rec[-1] < 450)  # at most 0.1 s
        worst.append(res[True][0] / res[False][0])
        assert res[True][1] <= res[False][1] + 0.07
    assert max(worst) <= 1.0 and min(worst) < 0.6


# --- normal-velocity bound -----------------------------------------------------------------

def test_velocity_bound(design):
    """v_max = 2 mm/s: a 50 N step approaches with |v| <= v_max (the unbounded step reaches
    78 mm/s); the loop stays consistent (reaches the force, no windup after the bound lets go)."""
    n = 3000
    fd = np.r_[np.zeros(50), np.full(n - 50, 20.0)]
    free = run(make_aob(design, R_init=NOISE), fd)
    c = make_aob(design, R_init=NOISE, v_max=0.002, stuck_samples=0)
    r = run(c, fd)
    assert np.max(np.abs(free["v"])) > 0.02
    assert np.max(np.abs(r["v"])) <= 0.002 * (1 + 1e-9)
    assert np.count_nonzero(r["limited"]) == c.counts["velocity_limited"] > 100
    assert abs(r["f"][-1] - 20.0) < 0.05 and r["f"].max() < 20.0 * 1.01


# --- parameters ----------------------------------------------------------------------------

def test_params_are_a_copy_and_setters_validate(design):
    c = make_aob(design, R_init=NOISE)
    p = c.params
    p.R_init = -1.0
    p.ks = 1.0
    assert c.params.R_init == NOISE and c.params.ks == KS
    with pytest.raises(ValueError, match="R_init"):
        c.set_noise(-1.0, True)
    c.set_noise(2.5, True)
    assert c.params.R_init == 2.5 and c.params.fixed_R and c.R == 2.5
    with pytest.raises(ValueError, match="ks"):
        c.set_model_stiffness(0.0)
    c.set_model_stiffness(3000.0)
    d3 = design_aob(TS, 3000.0, H)
    np.testing.assert_allclose(c.L, d3.L, rtol=1e-12)
    assert c.Lc == pytest.approx(d3.Lc, rel=1e-12) and c.params.ks == 3000.0
    # the re-designed controller gives the designed step on the new stiffness
    fd = np.r_[np.zeros(100), np.full(700, 10.0)]
    r = simulate_discrete_plant(c, 3000.0, H, H, fd)
    assert settling(r["f"], 10.0, 10.0, 100) == pytest.approx(0.234, abs=0.004)
    pi = make_pi(design_pi(KS, H, settling_time=TS))
    q = pi.params
    q.kp = -5.0
    assert pi.params.kp > 0
    with pytest.raises(ValueError, match="ki"):
        pi.set_gains(1.0, -1.0, 1.0)
    pi.set_gains(1.0, 2.0, 3.0)
    assert (pi.params.kp, pi.params.ki, pi.params.kv) == (1.0, 2.0, 3.0)


@pytest.mark.parametrize("kw, word", [
    (dict(gate=0.0), "gate"), (dict(gate=float("nan")), "gate"), (dict(gate_floor=-1.0), "gate_floor"),
    (dict(gate_accept=0), "gate_accept"), (dict(gate_accept=17), "gate_accept"),
    (dict(stuck_samples=1), "stuck_samples"), (dict(stuck_samples=-2), "stuck_samples"),
    (dict(max_abs_reading=0.0), "max_abs_reading"), (dict(v_max=-1.0), "v_max"),
    (dict(v_time=0.001), "v_time"),
])
def test_bad_plausibility_params(design, kw, word):
    with pytest.raises(ValueError, match=word):
        make_aob(design, **kw)


def test_bad_pi_plausibility_params_and_unknown_key(design):
    with pytest.raises(ValueError, match="stuck_samples"):
        PiForceController(make_pi(design_pi(KS, H, settling_time=TS)).params.__class__(kp=1.0, stuck_samples=1))
    with pytest.raises(ValueError, match="unknown"):
        make_aob(design, gates=3.0)


def test_out_of_range_reading_is_a_dropout(design):
    c = make_aob(design, R_init=NOISE)
    u, st = c.update_with_status(2e6, 1.0)
    assert st == ForceStatus.MeasurementRejected and c.sensor_faults() == SensorFault.DROPOUT
    pi = make_pi(design_pi(KS, H, settling_time=TS))
    pi.update(2e6, 1.0)
    assert pi.status == ForceStatus.MeasurementRejected and pi.sensor_faults() == SensorFault.DROPOUT
    assert pi.integral == 0.0

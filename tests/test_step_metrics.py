"""The step metric's rules (metrics.step_metrics; README "the metric"), on synthetic smoothed
forces whose answer is known: the band is max(2 % of the step, 3 sigma of the pre-step window),
a band above 5 % of the step or a force outside the band at the next edge is "not settled",
settling is the last exit from the band (toward the final value, and toward the command),
overshoot and steady-state error from the segment's last 30 %; and a life-cycle event's window."""
import math

import numpy as np
import pytest

from multicontact.metrics import FOLLOW_FRAC, MAX_BAND_FRAC, SMOOTH_SAMPLES, smooth, smooth_until, step_metrics

H = 0.002
N0, N1 = 500, 1000  # pre-step samples, step segment samples (1 s, 2 s)


def _log(pre_sigma=0.0, tau=0.05, final_offset=0.0, seed=0, overshoot=0.0):
    """5 -> 15 N at sample N0: the force a first-order response of time constant tau toward
    15 + final_offset (plus an overshoot bump of the given peak at 4 tau), the pre-step level
    with white noise of std pre_sigma (already "smoothed": step_metrics takes the smoothed force)."""
    t = np.arange(N0 + N1) * H
    fd = np.r_[np.full(N0, 5.0), np.full(N1, 15.0)]
    rng = np.random.default_rng(seed)
    f = np.full(t.size, 5.0)
    f[:N0] += pre_sigma * rng.standard_normal(N0)
    s = t[N0:] - t[N0]
    f[N0:] = 5.0 + (10.0 + final_offset) * (1 - np.exp(-s / tau)) + overshoot * (s / (4 * tau)) * np.exp(1 - s / (4 * tau))
    return t, fd, f


def _first_inside(t, f, i0, target, band):
    out = np.nonzero(np.abs(f[i0:] - target) > band)[0]
    return t[i0 + out[-1] + 1] - t[i0]


def test_band_is_two_percent_without_ripple_and_settling_is_the_last_exit():
    t, fd, f = _log()
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    assert s["band"] == pytest.approx(0.2) and s["band_pct"] == pytest.approx(2.0)
    # first-order: |f - 15| = 10 exp(-s / tau) <= 0.2 from s = tau ln 50 (to one sample)
    assert s["settling_time"] == pytest.approx(0.05 * math.log(50.0), abs=H)
    assert s["settling_time_command"] == pytest.approx(s["settling_time"], abs=H)
    assert s["overshoot_pct"] == pytest.approx(0.0, abs=1e-9) and s["ss_error_true"] == pytest.approx(0.0, abs=1e-9)


def test_band_is_three_sigma_of_the_pre_step_window():
    """Pre-step std 0.1 N: band 0.3 N = 3 %; the window ends SMOOTH_SAMPLES // 2 before the edge."""
    t, fd, f = _log(pre_sigma=0.1)
    p0 = N0 - 150
    s = step_metrics(t, fd, f, N0, N0 + N1, p0)
    sigma = np.std(f[p0:N0 - SMOOTH_SAMPLES // 2])
    assert s["ripple_std_pre"] == pytest.approx(sigma) and s["band"] == pytest.approx(3.0 * sigma)
    assert 2.5 < s["band_pct"] < 3.5
    assert s["settling_time"] == pytest.approx(_first_inside(t, f, N0, 15.0, 3.0 * sigma), abs=1e-12)


def test_a_band_above_five_percent_is_not_settled():
    t, fd, f = _log(pre_sigma=0.2)  # 3 sigma ~ 0.6 N = 6 % of the step
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    assert s["band_pct"] > 100 * MAX_BAND_FRAC
    assert s["settling_time"] is None and s["settling_time_command"] is None


def test_not_inside_by_the_next_edge_is_not_settled():
    t, fd, f = _log(tau=0.6)  # 10 exp(-2 / 0.6) = 0.36 N from 15 N at the next edge: outside the 0.2 N band
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    # toward the final value (the mean of the last 30 %, still rising) it also leaves at the end
    assert s["settling_time"] is None and s["settling_time_command"] is None


def test_steady_state_error_settles_to_final_but_not_to_the_command():
    t, fd, f = _log(final_offset=-0.5)  # settles 0.5 N below the 15 N command: 5 %, band 0.2 N
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    assert s["ss_error_true"] == pytest.approx(-0.5, abs=1e-6)
    assert s["settling_time"] is not None and s["settling_time_command"] is None


def test_a_force_that_does_not_follow_the_step_is_not_settled():
    # held by stiction: the force stays near 5 N while the command steps to 15 N; it is "inside a band
    # around its own final value" from the first sample, which is no step response
    t, fd, f = _log(final_offset=-9.0)  # moves 1 N of the 10 N step
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    assert not s["followed"] and s["settling_time"] is None and s["settling_time_command"] is None
    # half the step (just above FOLLOW_FRAC): followed, and it settles toward its final value
    t, fd, f = _log(final_offset=-10.0 * (1 - FOLLOW_FRAC) + 0.1)
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    assert s["followed"] and s["settling_time"] is not None and s["settling_time_command"] is None


def test_overshoot_is_measured_against_the_final_value():
    t, fd, f = _log(tau=0.05, overshoot=1.5)  # a bump of 1.5 N peak above the exponential
    s = step_metrics(t, fd, f, N0, N0 + N1, N0 - 150)
    seg = f[N0:]
    final = np.mean(seg[int(0.7 * len(seg)):])
    assert s["overshoot_pct"] == pytest.approx((seg.max() - final) / 10.0 * 100.0)
    assert 12.0 < s["overshoot_pct"] < 15.0  # the 1.5 N bump at 4 tau, where the response is 98 % in


def test_smooth_is_a_centred_moving_average():
    x = np.r_[np.zeros(50), np.ones(50)]
    y = smooth(x)
    assert y[49 - SMOOTH_SAMPLES // 2] == 0.0 and y[50 + SMOOTH_SAMPLES // 2] == 1.0
    assert y[49] == pytest.approx(12 / 25) and y[50] == pytest.approx(13 / 25)
    np.testing.assert_allclose(smooth(np.full(80, 3.0)), 3.0)


def test_a_segment_is_smoothed_from_its_own_samples():
    # a step is judged before the next edge: the segment's smoothed force reads no sample from i1 on (the
    # centred mean's window shrinks there, as at a log's end), and inside it equals the centred mean
    rng = np.random.default_rng(1)
    x = rng.standard_normal(400)
    i0, i1 = 100, 300
    a = smooth_until(x, i0, i1)
    y = x.copy()
    y[i1:] += 100.0  # the answer to the next command
    np.testing.assert_array_equal(a, smooth_until(y, i0, i1))
    h = SMOOTH_SAMPLES // 2
    np.testing.assert_allclose(a[: i1 - i0 - h], smooth(x)[i0:i1 - h], rtol=0, atol=1e-12)
    assert a[-1] == pytest.approx(np.mean(x[i1 - 1 - h:i1]))
    assert abs(smooth(y)[i1 - 1] - a[-1]) > 40  # the centred mean reached into it


def test_a_life_cycle_events_window_ends_at_the_next_event():
    """metrics._window_end: 0.5 s after the event, cut at the next phase change into approaching,
    touching, releasing, free or lost of any contact (touching -> loaded is part of the join; a
    contact without a life cycle, -1, never cuts)."""
    from multicontact.metrics import APPROACHING, LOADED, LOST, TOUCHING, _window_end
    n = 1000
    ph = np.full((n, 2), -1.0)
    ph[:, 0] = LOADED
    ph[100:, 0] = LOST          # the event at 100
    ph[300:, 0] = APPROACHING   # the next event at 300 (0.4 s later)
    ph[340:, 0] = TOUCHING
    ph[341:, 0] = LOADED
    L = {"contact_phase": ph}
    assert _window_end(L, 100, n, H) == 300
    assert _window_end(L, 340, n, H) == 340 + 250  # the touch's own loaded step does not cut it
    assert _window_end(L, 900, n, H) == n


def test_paired_and_excess_force_readings_on_synthetic_logs():
    # metrics.paired_force_difference / excess_force_error (the fault campaign's recovery readings): two
    # contacts, the run 1.5 N below its command on contact 0 where the fault-free run is 1.0 N above it
    from multicontact.metrics import excess_force_error, paired_force_difference
    t = np.arange(0, 3.0, 0.002)
    fd = np.tile([10.0, 5.0], (t.size, 1))
    run = {"t": t, "f_desired": fd, "f_true": fd + [-1.5, 0.2]}
    ref = {"t": t, "f_desired": fd, "f_true": fd + [1.0, 0.0]}
    assert paired_force_difference(run, ref, 2.0, 0.25) == pytest.approx(2.5)
    assert excess_force_error(run, ref, 2.0, 0.25) == pytest.approx(0.5)  # |-1.5| - |1.0|
    assert np.isnan(paired_force_difference(run, ref, 2.9, 0.25))  # the logs end inside the window
    assert np.isnan(excess_force_error({**run, "t": t * 0.9}, ref, 2.5, 0.25))

"""Noise-aware observer design (issue 11 item 3, aob.md section 9): the on-line R from the
readings' second differences does not see a commanded step (the nominal noisy step settles as
with the true R), still follows a true change of the noise; the rule that picks q_p from R
(observer_design: steady-state Kalman gain -> true-force ripple per sensor sigma and the
rejection time of an expected disturbance) checked on its limits and against the C++ AOB on the
discrete plant; the trade-off figure."""
import math

import numpy as np
import pytest

from multicontact.force_control import (augment, design_aob, make_aob, noise_aware_q, observer_tradeoff,
                                        simulate_discrete_plant, steady_state_kalman_gain)
from multicontact.force_control.report import main as report_main
from multicontact.force_control.tradeoff import mean_step_settling, plot_tradeoff

H, KS, TS, NOISE = 0.002, 6000.0, 0.23, 0.6


@pytest.fixture(scope="module")
def design():
    return design_aob(TS, KS, H)


def _step_runs(design, q_p, fixed, runs=100, ratio=0.5):
    """Mean true force after the step over `runs` realisations: 5 -> 15 N at k = 100, true
    stiffness ratio x the model's."""
    fd = np.r_[np.full(100, 5.0), np.full(600, 15.0)]
    fs = []
    for seed in range(runs):
        c = make_aob(design, Q=(1e-3, 1e-12, 1e-12, q_p), R_init=NOISE, fixed_R=fixed)
        y_noise = np.random.default_rng(seed).normal(0.0, math.sqrt(NOISE), fd.size)
        r = simulate_discrete_plant(c, ratio * KS, H, H, fd, noise=y_noise, f0=5.0)
        fs.append(r["f"][100:])
    return np.mean(fs, axis=0)


@pytest.mark.parametrize("q_p", [0.01, 1.0])
def test_online_r_does_not_slow_the_noisy_step(design, q_p):
    """0.6 N^2 noise, true stiffness 0.5x the model (the active state has work to do): the
    mean force of 100 runs settles with the on-line R within 4 ms of the fixed true R
    (measured: 0.454 / 0.458 s at q_p = 0.01, 0.266 / 0.266 s at q_p = 1; the raw-reading variance
    of before gave 0.588 and 0.286 s: a 10 N step raised it to ~8 N^2)."""
    t = {}
    for fixed in (True, False):
        f = _step_runs(design, q_p, fixed)
        t[fixed] = mean_step_settling(f, 5.0, 15.0, H)
    assert abs(t[False] - t[True]) <= 0.004, t
    # R through a step: readings of a critically damped 10 N step (wn = 25.4 rad/s) + noise;
    # the raw readings' variance over a 50-sample window of it peaks at 6.1 N^2
    c = make_aob(design, Q=(1e-3, 1e-12, 1e-12, q_p), R_init=NOISE)
    rng = np.random.default_rng(7)
    wn, peak = design.wn, 0.0
    for k in range(700):
        t = max(k - 100, 0) * H
        y = 5.0 + (10.0 * (1 - (1 + wn * t) * math.exp(-wn * t)) if k >= 100 else 0.0)
        c.update(y + rng.normal(0.0, math.sqrt(NOISE)), 5.0 if k < 100 else 15.0)
        if k >= 100:
            peak = max(peak, c.R)
    assert peak < 1.2


def test_readings_variance_is_raised_by_the_step_and_slows_it(design):
    """README: with the paper's windowed variance of the readings a 10 N step raises R (to
    ~8 N^2: median peak 7.7 N^2 over 20 runs) and slows the nominal step (true stiffness = model;
    mean force of 100 runs) to 0.33 s; the second-difference R stays near 0.6 N^2 (peak < 1.3)
    and keeps 0.25 s, as with the fixed true R."""
    fd = np.r_[np.full(100, 5.0), np.full(600, 15.0)]
    t, peak = {}, {}
    for var in ("differences", "readings"):
        fs, pk = [], []
        for seed in range(100):
            c = make_aob(design, R_init=NOISE, variance=var)
            y_noise = np.random.default_rng(seed).normal(0.0, math.sqrt(NOISE), fd.size)
            fs.append(simulate_discrete_plant(c, KS, H, H, fd, noise=y_noise, f0=5.0)["f"][100:])
        t[var] = mean_step_settling(np.mean(fs, axis=0), 5.0, 15.0, H)
        for seed in range(20):  # R's peak after the step (the same loop, stepped here to read R)
            c = make_aob(design, R_init=NOISE, variance=var)
            rng, x, p = np.random.default_rng(seed), np.array([5.0, 0.0, 0.0]), 0.0
            for k in range(700):
                u = c.update(x[0] + rng.normal(0.0, math.sqrt(NOISE)), 5.0 if k < 100 else 15.0, x[1] / KS)
                x = design.Phi_d @ x + design.Gam_d * u
                p = max(p, c.R) if k >= 100 else p
            pk.append(p)
        peak[var] = float(np.median(pk))
    assert t["differences"] == pytest.approx(0.25, abs=0.006) and t["readings"] == pytest.approx(0.33, abs=0.01), t
    assert peak["differences"] < 1.3 and 6.0 < peak["readings"] < 9.5, peak


def test_online_r_tracks_a_true_noise_change(design):
    """0.6 -> 100 N^2 (the paper's static and sliding variances) at rest, on the closed loop:
    R's median 0.5-0.7 before (measured 0.58), 70-130 one window after (85, never below 47)."""
    n0, n = 500, 1500
    rng = np.random.default_rng(3)
    y_noise = np.r_[rng.normal(0, math.sqrt(0.6), n0), rng.normal(0, 10.0, n - n0)]
    c = make_aob(design, R_init=NOISE, gate=math.inf)
    R = []
    Phi, Gam = design.Phi_d, design.Gam_d
    x = np.array([5.0, 0.0, 0.0])
    for k in range(n):
        u = c.update(x[0] + y_noise[k], 5.0, x[1] / KS)
        R.append(c.R)
        x = Phi @ x + Gam * u
    R = np.array(R)
    assert 0.5 < np.median(R[100:n0]) < 0.7
    assert 70.0 < np.median(R[n0 + 52:]) < 130.0 and np.all(R[n0 + 52:] > 40.0)


def test_kalman_gain_limits_and_the_rules_invariance(design):
    Phi_r, _, C_r = augment(design.Phi_d, design.Gam_d)
    K = lambda Q, R: steady_state_kalman_gain(Phi_r, C_r, Q, R)[0]  # noqa: E731
    # q_p -> 0: the active state's gain vanishes
    assert abs(K((1e-3, 1e-12, 1e-12, 1e-12), 0.6)[3]) < 1e-4
    # R -> 0: the force is read as is (K_f -> 1); R -> inf: the readings are ignored (slowly:
    # K_f 0.47 at 0.6 N^2, 0.056 at 1e6, 0.039 at 1e7)
    assert K((1e-3, 1e-12, 1e-12, 1.0), 1e-7)[0] > 0.9999
    kf = [K((1e-3, 1e-12, 1e-12, 1.0), R)[0] for R in (0.6, 1e3, 1e5, 1e7)]
    assert np.all(np.diff(kf) < 0) and kf[-1] < 0.05
    # the rule's basis: K depends on Q / R only
    np.testing.assert_allclose(K((1e-3, 1e-12, 1e-12, 1.0), 0.6), K((1e-1, 1e-10, 1e-10, 100.0), 60.0), rtol=1e-6)
    # the rule: the same ripple per sigma and rejection time whatever R, q_p proportional to R
    a = noise_aware_q(design, 0.6, ripple_per_sigma=0.45)
    b = noise_aware_q(design, 100.0, ripple_per_sigma=0.45)
    assert a.ripple_per_sigma == pytest.approx(0.45, abs=1e-4) and b.ripple_per_sigma == pytest.approx(0.45, abs=1e-4)
    assert b.Q[3] / 100.0 == pytest.approx(a.Q[3] / 0.6, rel=1e-3)
    assert b.Q[0] / 100.0 == pytest.approx(a.Q[0] / 0.6, rel=1e-12)
    # monotone trade-off: more q_p, more ripple, faster rejection, lower error peak
    pts = [observer_tradeoff(design, (1e-3, 1e-12, 1e-12, q), 0.6) for q in (1e-3, 1e-1, 10.0)]
    assert pts[0].ripple_per_sigma < pts[1].ripple_per_sigma < pts[2].ripple_per_sigma
    assert pts[0].rejection_time > pts[1].rejection_time > pts[2].rejection_time
    assert pts[0].peak_per_disturbance > pts[1].peak_per_disturbance > pts[2].peak_per_disturbance
    # a rejection-time target is met to a servo period
    c = noise_aware_q(design, 0.6, rejection_time=0.2)
    assert abs(c.rejection_time - 0.2) <= H + 1e-12


@pytest.mark.parametrize("R", [0.6, 100.0])
@pytest.mark.parametrize("q_p_per_R", [0.01 / 0.6, 1.0 / 0.6, 100.0 / 0.6])
def test_predicted_ripple_matches_the_discrete_plant(design, R, q_p_per_R):
    """The rule's true-force ripple vs the C++ AOB on the discrete plant with white reading
    noise of variance R (50 000 samples, seeded), with the fixed and with the on-line R: within 1 % and
    8 % as the README says (measured 0.2-0.9 % fixed, 2.4-7.8 % on-line: the on-line R's scatter adds some)."""
    Q = (1e-3 / 0.6 * R, 1e-12, 1e-12, q_p_per_R * R)
    pred = observer_tradeoff(design, Q, R).ripple_per_sigma * math.sqrt(R)
    n = 50000
    for fixed in (True, False):
        y_noise = np.random.default_rng(11).normal(0.0, math.sqrt(R), n)
        c = make_aob(design, Q=Q, R_init=R, fixed_R=fixed)
        r = simulate_discrete_plant(c, KS, H, H, np.full(n, 5.0), noise=y_noise, f0=5.0)
        meas = float(np.std(r["f"][2000:]))
        assert meas == pytest.approx(pred, rel=0.01 if fixed else 0.08), (fixed, meas, pred)


def test_predicted_rejection_matches_the_discrete_plant(design):
    """A step input disturbance of 0.5 m/s^2 (fixed R, noise-free, the observer in steady state):
    the force error's peak and the time it needs back into 0.2 N as the rule says (peak within
    5 %, time within 10 ms)."""
    for q_p in (0.01, 1.0):
        Q = (1e-3, 1e-12, 1e-12, q_p)
        t = observer_tradeoff(design, Q, NOISE)
        c = make_aob(design, Q=Q, R_init=NOISE, fixed_R=True, stuck_samples=0)
        x = np.array([5.0, 0.0, 0.0])
        err = []
        for k in range(7500):  # 5000 cycles at rest (the Riccati to steady state), then d = 0.5
            u = c.update(x[0], 5.0, x[1] / KS)
            err.append(x[0] - 5.0)
            x = design.Phi_d @ x + design.Gam_d * (u + (0.5 if k >= 5000 else 0.0))
        err = np.abs(err[5000:])
        assert err.max() == pytest.approx(0.5 * t.peak_per_disturbance, rel=0.05)
        out = np.nonzero(err > 0.2)[0]
        assert abs((out[-1] + 1) * H - t.rejection_time) <= 0.01


def test_rule_bad_input(design):
    with pytest.raises(ValueError, match="exactly one"):
        noise_aware_q(design, 0.6)
    with pytest.raises(ValueError, match="exactly one"):
        noise_aware_q(design, 0.6, ripple_per_sigma=0.4, rejection_time=0.2)
    with pytest.raises(ValueError, match="outside"):
        noise_aware_q(design, 0.6, ripple_per_sigma=5.0)
    with pytest.raises(ValueError, match="R must"):
        noise_aware_q(design, -1.0, ripple_per_sigma=0.4)
    with pytest.raises(ValueError, match="q_p must be > 0"):
        observer_tradeoff(design, (1e-3, 1e-12, 1e-12, 0.0), 0.6)
    with pytest.raises(ValueError, match="band"):
        observer_tradeoff(design, (1e-3, 1e-12, 1e-12, 1.0), 0.6, band=0.0)
    with pytest.raises(ValueError, match="series"):
        plot_tradeoff({"x": [(0.0, 0.3, 0.4)]}, "unused.png")


def test_tradeoff_figure_command(tmp_path, capsys):
    """python -m multicontact.force_control.report --tradeoff FILE: the q_p scan's table
    (settling grows as q_p falls, ripple grows with q_p; rule within 20 % of the measured
    ripple) and the PNG."""
    png = tmp_path / "tradeoff.png"
    assert report_main(["--tradeoff", str(png)]) == 0
    assert png.stat().st_size > 10000
    rows = [l.split() for l in capsys.readouterr().out.splitlines() if l.strip()[:1].isdigit()]
    qp, ts, rip, rip_pred = (np.array([float(r[i]) for r in rows]) for i in range(4))
    assert len(rows) == 11 and np.all(np.diff(qp) > 0)
    assert np.all(np.diff(rip) > 0) and ts[0] > 2 * ts[-1]
    np.testing.assert_allclose(rip_pred, rip, rtol=0.2)
    assert report_main(["--tradeoff", str(png), "--noise", "0"]) == 2


def test_scene_ripple_is_the_rms_about_each_segments_line():
    """scene_ripple: a known noise on top of steps and slow drifts comes back as its sigma (the
    drift and the step transients, before each segment's last 30 %, are not ripple)."""
    from multicontact.force_control.tradeoff import scene_ripple
    rng = np.random.default_rng(3)
    t = np.arange(6000) * H
    fd = np.column_stack([np.where((t // 2.0) % 2 == 0, 5.0, 15.0), np.full(t.size, 8.0)])
    ft = fd + 0.4 * t[:, None] + np.where(t % 2.0 < 0.5, 3.0, 0.0)[:, None] + rng.normal(0.0, 0.3, fd.shape)
    assert scene_ripple({"t": t, "f_desired": fd, "f_true": ft}) == pytest.approx(0.3, rel=0.05)


def test_scene_tradeoff_ripple_grows_with_q_p(tmp_path, capsys):
    """In the closed-loop 4.2 static scene (plant, friction and noise as shipped) a larger
    active-state weight passes more of the sensor noise onto the true force (full run: 0.11 N
    at q_p = 0.1, 0.41 N at 100), as on the discrete plant; and the command's scene option."""
    from multicontact.force_control.tradeoff import scene_scan
    rows = scene_scan("paper_4_2_static", (0.1, 100.0), duration=6.0)
    assert all(r["steps"] > 0 and math.isfinite(r["ripple"]) for r in rows)
    assert rows[1]["ripple"] > 2.0 * rows[0]["ripple"]
    assert report_main(["--scene", "paper_4_2_static"]) == 2
    assert report_main(["--tradeoff", str(tmp_path / "x.png"), "--scene", "no_such_scene"]) == 2
    assert "no_such_scene" in capsys.readouterr().err

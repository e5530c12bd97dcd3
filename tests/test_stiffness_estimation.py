"""On-line stiffness estimation and re-design of the AOB (issue 11 item 4, aob.md section 10):
k_s from the readings against the integrated normal velocity (f = k s + b, RLS with forgetting
while the contact moves, clipped residual, bounded), the design re-scaled (poles kept) when the
estimate leaves the model by more than redesign_fraction. Every run is the C++ AOB in closed loop
with the discrete plant (simulate_discrete_plant), reading noise 0.6 N^2."""
import math

import numpy as np
import pytest

from multicontact.force_control import design_aob, make_aob, simulate_discrete_plant
from multicontact.force_control.tradeoff import mean_step_settling

H, KS, TS, NOISE = 0.002, 6000.0, 0.23, 0.6
SEG = 400                      # 0.8 s per force level
LEVELS = (5.0, 15.0, 5.0, 15.0, 5.0)  # f0 = 5 N, then four 10 N steps
RUNS = 200


@pytest.fixture(scope="module")
def design():
    return design_aob(TS, KS, H)


def _fd():
    return np.concatenate([np.full(SEG, v) for v in LEVELS])


def _runs(design, ratio, estimate, runs=RUNS, stiffness=None, **kw):
    """True forces of `runs` noise realisations, the controllers' final model stiffness
    and their re-design counts (the final estimates in _runs.estimates)."""
    fd = _fd()
    fs, ks, redesigns, est = [], [], [], []
    for seed in range(runs):
        c = make_aob(design, R_init=NOISE, stiffness_estimation=estimate)
        y_noise = np.random.default_rng(seed).normal(0.0, math.sqrt(NOISE), fd.size)
        r = simulate_discrete_plant(c, ratio * KS, H, H, fd, noise=y_noise, f0=LEVELS[0], stiffness=stiffness, **kw)
        fs.append(r["f"])
        ks.append(c.model_stiffness)
        redesigns.append(c.counts["redesigned"])
        est.append(c.stiffness_estimate)
    _runs.estimates = np.array(est)
    return np.array(fs), np.array(ks), np.array(redesigns)


def _settling(f_mean):
    return [mean_step_settling(f_mean[i * SEG:(i + 1) * SEG], LEVELS[i - 1], LEVELS[i], H)
            for i in range(1, len(LEVELS))]


def test_settling_over_the_stiffness_range(design):
    """Settling (2 %, mean force of 200 runs) of each of the four 10 N steps, true/model
    stiffness 0.25x .. 4x. Measured: with the estimation 0.226-0.252 s for every step, the first
    included (the estimate is in within it; nominal 0.228-0.252 s); without it 0.25x does not
    settle in 0.8 s, 0.5x takes 0.26-0.27 s, 2x 0.33-0.71 s, and 3x, 4x diverge."""
    table = {}
    for ratio in (0.25, 0.5, 1.0, 2.0, 3.0, 4.0):
        on, ks, _ = _runs(design, ratio, True)
        off, _, _ = _runs(design, ratio, False)
        table[ratio] = (_settling(on.mean(axis=0)), _settling(off.mean(axis=0)))
        print(ratio, table[ratio], np.median(ks))
        assert max(table[ratio][0]) <= 0.26, (ratio, table[ratio][0])  # README 0.23-0.25 (the goal: 0.30)
        assert np.median(ks) == pytest.approx(ratio * KS, rel=0.05)
    assert min(table[2.0][1]) > 0.30
    assert all(math.isnan(t) for t in table[3.0][1]) and all(math.isnan(t) for t in table[4.0][1])
    assert all(math.isinf(t) for t in table[0.25][1])


def test_nominal_case_unchanged(design):
    """True = model stiffness: in none of 200 runs does the estimate leave the 10 % band with
    the confidence that re-designs, so every force sample is bit-identical to the AOB without
    estimation (the bound on the change of the nominal case: none)."""
    on, ks, redesigns = _runs(design, 1.0, True)
    off, _, _ = _runs(design, 1.0, False)
    assert np.all(redesigns == 0) and np.all(ks == KS)
    assert np.array_equal(on, off)


@pytest.mark.parametrize("new_ratio", [2.0, 0.25])
def test_estimate_follows_a_stiffness_change(design, new_ratio):
    """The true stiffness changes from the model's to new_ratio times it after the second step
    (at rest, force and velocity continuous): the estimate converges to it within 5 % by the end
    (two more steps), the model follows (re-designed; within redesign_fraction = 10 % of the
    estimate), the steps after the change settle."""
    k_true = np.full(_fd().size, KS)
    k_true[2 * SEG - 50:] = new_ratio * KS
    f, ks, redesigns = _runs(design, 1.0, True, runs=50, stiffness=k_true)
    assert np.median(_runs.estimates) == pytest.approx(new_ratio * KS, rel=0.05)
    assert np.all(np.abs(ks / _runs.estimates - 1.0) <= 0.1 + 1e-9)
    assert np.all(redesigns >= 1)
    assert max(_settling(f.mean(axis=0))[2:]) <= 0.30


def test_estimate_with_velocity_noise_bounds_and_rest(design):
    """With noise on the normal velocity (std 2e-4 m/s, the step's peak velocity is ~4 mm/s at
    4x) the model still lands within 10 %; a true stiffness beyond k_max ends at k_max; at rest
    (noise-free readings, v = 0 < v_min) the regression does not update. (With noisy readings the
    loop moves the contact a little at rest; that motion is valid data and is used.)"""
    fd = _fd()
    rng = np.random.default_rng(5)
    for ratio, bound, tol in ((4.0, None, 0.10), (0.5, None, 0.10), (20.0, 4.0, 1e-12)):
        opts = {} if bound is None else {"k_max": bound * KS}
        c = make_aob(design, R_init=NOISE, stiffness_estimation=opts or True)
        r = simulate_discrete_plant(c, ratio * KS, H, H, fd, noise=rng.normal(0, math.sqrt(NOISE), fd.size),
                                    v_noise=rng.normal(0, 2e-4, fd.size), f0=5.0)
        target = (bound or ratio) * KS
        assert c.model_stiffness == pytest.approx(target, rel=tol), ratio
        assert np.all(np.isfinite(r["f"]))
    c = make_aob(design, R_init=NOISE, stiffness_estimation=True, stuck_samples=0)
    r = simulate_discrete_plant(c, 2 * KS, H, H, np.full(1000, 5.0), f0=5.0)
    assert c.stiffness_updates == 0 and c.stiffness_estimate == KS and np.all(np.abs(r["v"]) < 5e-4)


def test_estimation_off_by_default_and_bad_options(design):
    c = make_aob(design)
    assert not c.params.stiffness.enabled and math.isnan(c.stiffness_estimate)
    c = make_aob(design, stiffness_estimation=True)
    s = c.params.stiffness
    assert s.enabled and s.k_min == pytest.approx(0.2 * KS) and s.k_max == pytest.approx(5 * KS)
    assert c.stiffness_estimate == KS and c.stiffness_stddev == pytest.approx(KS)
    for opts, word in (({"k_min": -1.0}, "k_min"), ({"k_min": 5000.0, "k_max": 4000.0}, "k_max"),
                       ({"time_constant": 0.001}, "time_constant"), ({"v_min": 0.0}, "v_min"),
                       ({"redesign_fraction": 1.0}, "redesign_fraction"), ({"significance": math.nan}, "significance"),
                       ({"f_min": math.inf}, "f_min"), ({"consistency": 1.0}, "consistency"),
                       ({"speed": 1.0}, "speed")):
        with pytest.raises(ValueError, match=word):
            make_aob(design, stiffness_estimation=opts)
    with pytest.raises(ValueError, match="stiffness_estimation"):
        make_aob(design, stiffness_estimation="yes")
    with pytest.raises(ValueError, match="stiffness"):
        simulate_discrete_plant(make_aob(design), KS, H, H, np.zeros(10), stiffness=np.r_[np.full(9, KS), 0.0])


def test_reset_keeps_the_model_and_restarts_the_estimate(design):
    c = make_aob(design, R_init=NOISE, stiffness_estimation=True)
    fd = _fd()
    simulate_discrete_plant(c, 2 * KS, H, H, fd, noise=np.random.default_rng(1).normal(0, 0.77, fd.size), f0=5.0)
    k = c.model_stiffness
    assert k == pytest.approx(2 * KS, rel=0.05)
    c.reset(5.0)
    assert c.model_stiffness == k and c.stiffness_estimate == k and c.stiffness_updates == 0
    assert c.L[0] == pytest.approx(design.L[0] * KS / k, rel=1e-12)  # poles kept: L1 ~ 1/ks
    assert c.Lc == pytest.approx(c.L[0], rel=1e-12)


def test_no_update_out_of_contact(design):
    """A tip approaching its surface (5 mm/s toward it, zero force: only the noise is read, the
    command 5 N): the spring does not act yet, so no reading enters the regression and the model
    stays (before the loaded gate the estimate fell to its lower bound within 16 cycles in the scene and the AOB
    re-designed for it: the gains x10 at the impact)."""
    c = make_aob(design, R_init=NOISE, stiffness_estimation=True)
    c.reset(0.0)
    noise = np.random.default_rng(3).normal(0.0, math.sqrt(NOISE), 500)
    for y in noise:
        c.update(float(y), 5.0, 5e-3)
    assert c.stiffness_updates == 0 and c.model_stiffness == KS and c.counts["redesigned"] == 0


def test_nominal_model_while_the_data_do_not_fit_the_spring(design):
    """Readings that carry a force the spring does not make (8 N at 3 Hz for 1 s, e.g. another
    contact's friction leaking into a shared sensor) while the contact is pushed in and out (1 cm/s
    at 1 Hz, true stiffness 2x, open loop: the regression alone): the model, re-designed for 2x
    before, falls back to the nominal within 0.05 s of the onset and stays there while the
    disturbance lasts; once the data fit again it returns to within 10 % of 2x."""
    c = make_aob(design, R_init=NOISE, stiffness_estimation=True)
    c.reset(10.0)
    rng = np.random.default_rng(0)
    s, ks, u = 0.0, [], []
    for k in range(2500):
        t = k * H
        v = 0.01 * math.cos(2 * math.pi * t)
        s += v * H
        extra = 8.0 * math.sin(2 * math.pi * 3 * t) if 1000 <= k < 1500 else 0.0
        u.append(c.update(2 * KS * s + 10.0 + extra + rng.normal(0.0, math.sqrt(NOISE)), 10.0, v))
        ks.append(c.model_stiffness)
    ks = np.array(ks)
    assert ks[999] == pytest.approx(2 * KS, rel=0.1)
    assert np.all(ks[1025:1500] == KS)
    assert c.counts["fallbacks"] == 1
    assert ks[-1] == pytest.approx(2 * KS, rel=0.1) and c.stiffness_residual < 2.0
    # the fallback changes the gains (2x -> nominal), not the command's continuity: the command's change
    # in the switching cycle is within the noise's own cycle-to-cycle changes around it (measured 1.6
    # against a p99 of 3.9)
    (k_sw,) = np.where((ks[1:] == KS) & (ks[:-1] != KS) & (np.arange(1, ks.size) >= 1000))[0] + 1
    du = np.abs(np.diff(np.asarray(u, float)))
    around = np.r_[du[k_sw - 200:k_sw - 2], du[k_sw + 1:k_sw + 200]]
    assert du[k_sw - 1] <= np.percentile(around, 99), (du[k_sw - 1], np.percentile(around, 99))


@pytest.mark.parametrize("surface_speed", [2e-3, 5e-3, 1e-2])
def test_surface_moving_along_the_normal(design, surface_speed):
    """The surface under the tip moves along the normal (a slope slid over: the tip's normal
    velocity is not the spring's compression rate), true stiffness = model: the held force reads
    as a soft spring, the estimate falls, the residual rises and the AOB returns to its nominal
    model. Peak force over 5 runs at most 30 N for steps to 15 N (measured 16-28 N; before the
    consistency check 18-73 N at 2-5 mm/s and up to 1126 N at 10 mm/s)."""
    fd = _fd()
    peaks = []
    for seed in range(5):
        c = make_aob(design, R_init=NOISE, stiffness_estimation=True)
        y_noise = np.random.default_rng(seed).normal(0.0, math.sqrt(NOISE), fd.size)
        r = simulate_discrete_plant(c, KS, H, H, fd, noise=y_noise, v_noise=np.full(fd.size, surface_speed),
                                    f0=LEVELS[0])
        peaks.append(np.abs(r["f"]).max())
        assert c.counts["fallbacks"] >= 1 and c.model_stiffness == KS
    assert max(peaks) <= 30.0, peaks

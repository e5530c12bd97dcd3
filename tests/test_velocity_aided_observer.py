"""Velocity-aided observer of the AOB (issue 11; aob.md section 12): the contact's normal velocity from the
encoders is a second measurement, v = f_dot / k_s. From the force readings alone the observer infers f_dot
and the active state from the readings' noisy curvature, and that estimate's noise makes a held force
wander (fidelity_steps: the dominant cause of the late steps); the velocity carries the rate without the
force sensor's noise. Discrete plant (the C++ AOB with simulate_discrete_plant, which passes f_dot /
ks_true as the velocity) and 4.2 static (plant and noise as shipped)."""
import copy
import math
import tomllib

import numpy as np
import pytest

from multicontact import fidelity as F
from multicontact.experiment import run_scenario
from multicontact.force_control import design_aob, make_aob, simulate_discrete_plant
from multicontact.metrics import compute_metrics, smooth
from multicontact.scenario import ScenarioError, load_scenario, parse_scenario

H, KS, NOISE = 0.002, 6000.0, 0.6
HOLD = dict(Q=F.COMMAND_AWARE_Q, q_p_edge=F.COMMAND_AWARE_EDGE_Q)


@pytest.fixture(scope="module")
def design():
    return design_aob(0.23, KS, H)


def test_exact_model_without_noise_is_the_plain_aob(design):
    """With an exact model and exact readings the velocity agrees with the observer's f_dot every cycle
    (a zero innovation): the step response is the plain AOB's, the nominal design, to round-off."""
    fd = np.r_[np.full(200, 5.0), np.full(600, 15.0), np.full(600, 5.0)]
    runs = [simulate_discrete_plant(make_aob(design, R_init=NOISE, stuck_samples=0, **HOLD, **kw), KS, H, H, fd,
                                    f0=5.0) for kw in ({}, {"velocity_variance": 1e-6})]
    f0, f1 = (np.asarray(r["f"]) for r in runs)
    assert np.max(np.abs(f1 - f0)) < 1e-9
    assert abs(f1[200 + 300] - 15.0) < 0.01  # and it is the designed step (2 % in 0.23 s)


@pytest.mark.parametrize("ratio", [1.0, 0.8])
def test_the_held_force_wanders_less_and_a_disturbance_is_rejected_faster(design, ratio):
    """Hold at 5 N with 0.6 N^2 reading noise: the true force's 50 ms-smoothed std (the metric's ripple)
    0.23 N without, 0.06 N with the velocity (means of 5 runs, true stiffness 1x and 0.8x the model); a
    constant input disturbance of 0.3 m/s^2 (noise free): the force's peak error 0.69-0.73 N without,
    0.14-0.17 N with."""
    def ripple(**kw):
        out = []
        for seed in range(5):
            n = 5000
            r = simulate_discrete_plant(make_aob(design, R_init=NOISE, **HOLD, **kw), ratio * KS, H, H,
                                        np.full(n, 5.0), noise=np.random.default_rng(seed).normal(0, math.sqrt(NOISE), n),
                                        f0=5.0)
            out.append(np.std(smooth(np.asarray(r["f"]))[500:]))
        return float(np.mean(out))

    def peak(**kw):
        r = simulate_discrete_plant(make_aob(design, R_init=NOISE, stuck_samples=0, **HOLD, **kw), ratio * KS, H, H,
                                    np.full(1500, 5.0), disturbance=0.3, f0=5.0)
        return float(np.max(np.abs(np.asarray(r["f"]) - 5.0)))

    plain, aided = ripple(), ripple(velocity_variance=1e-6)
    assert 0.22 < plain < 0.24 and 0.05 < aided < 0.07  # the docstring's 0.23 / 0.06 N (measured 0.230-0.231 / 0.055-0.062)
    p0, p1 = peak(), peak(velocity_variance=1e-6)
    assert 0.68 < p0 < 0.74 and 0.13 < p1 < 0.18  # measured 0.69-0.73 / 0.135-0.169 N


@pytest.mark.parametrize("q_f", [1e-7, 1e-3])
@pytest.mark.parametrize("q_p", [1e-4, 1e-2, 1.0])
def test_the_plain_aob_wanders_for_every_q(design, q_f, q_p):
    """The cause (aob.md section 12): from the readings alone the observer infers the rate and the active
    state from the readings' noisy curvature; the 50 ms-smoothed held force wanders by 0.21-0.25 N at
    0.6 N^2 whatever Q (q_p 1e-4 .. 1, q_f 1e-7 .. 1e-3), above the 2 % band's 0.2 N of a 10 N step;
    with the velocity under 0.1 N for the same Q."""
    n = 20000
    noise = np.random.default_rng(1).normal(0, math.sqrt(NOISE), n)
    out = []
    for kw in ({}, {"velocity_variance": 1e-6}):
        r = simulate_discrete_plant(make_aob(design, R_init=NOISE, Q=[q_f, 1e-12, 1e-12, q_p], **kw), KS, H, H,
                                    np.full(n, 5.0), noise=noise, f0=5.0)
        out.append(float(np.std(smooth(np.asarray(r["f"]))[2000:])))
    assert 0.205 < out[0] < 0.255  # the docstring's 0.21-0.25 N (measured 0.212-0.247)
    assert out[1] < 0.1


def test_a_non_finite_velocity_is_not_used(design):
    c = make_aob(design, R_init=NOISE, velocity_variance=1e-6)
    c.reset(5.0)
    for k in range(50):
        u = c.update(5.0 + 0.1 * math.sin(k), 15.0, math.nan)
        assert math.isfinite(u)


@pytest.mark.parametrize("bad", [0.0, -1e-6, math.inf])
def test_bad_velocity_variance_is_rejected(design, bad):
    with pytest.raises(ValueError, match="velocity_variance"):
        make_aob(design, velocity_variance=bad)


def _scene(name, velocity, seed=None):
    sc0 = load_scenario(name)
    d = tomllib.loads(open(sc0.path).read())
    if seed is not None:
        d["seed"] = seed
    for f in (F._compensate, F._extract, F._command_aware) + ((F._velocity_aided,) if velocity else ()):
        f(d)
    return d, sc0.path


def test_scenario_key_only_with_the_aob():
    d, path = _scene("paper_4_2_static", True)
    d = copy.deepcopy(d)
    d["contacts"][0]["controller"] = "pi"
    d["contacts"][0].pop("observer_edge_q")
    d["contacts"][0].pop("observer_q")
    with pytest.raises(ScenarioError, match="observer_velocity_variance"):
        parse_scenario(d, path)


def test_4_2_static_settles_to_the_command_with_less_coupling():
    """4.2 static, the scene's seed, on top of friction compensation, extraction and the command-aware
    observer (the fidelity table's rows): 12 of 12 steps settle to the command with the velocity aid
    against 10 without, the largest coupling peak 0.44 against 1.15 N, the largest steady-state error
    0.13 against 0.27 N."""
    rows = []
    for velocity in (False, True):
        d, path = _scene("paper_4_2_static", velocity)
        rows.append(F.row(compute_metrics(run_scenario(parse_scenario(d, path)).log)))
    without, with_ = rows
    assert with_["settled"] >= 11 and without["settled"] <= 10
    assert with_["coupling"] <= 0.6 and without["coupling"] > 1.0
    assert with_["ss_error"] <= 0.2 and without["ss_error"] > 0.25

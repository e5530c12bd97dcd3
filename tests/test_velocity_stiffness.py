"""The velocity-aided observer with the stiffness the controller estimates itself (issue 11; aob.md section 13):
the velocity measurement v = f_dot / k_v takes k_v from the AOB's on-line stiffness estimate (trusted and
confident only, low-passed, bounded to 0.5-2x the model), the gains stay the design's. With the model's k_s in
the measurement and the contact softer (or stiffer) than the model, the observer's rate runs ahead of (behind)
the readings' and every step ends in a slow tail; with k_v estimated the tail goes. Discrete plant (the C++
AOB with simulate_discrete_plant, which passes f_dot / ks_true as the velocity) and 4.2 static."""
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
AIDED = dict(Q=F.COMMAND_AWARE_Q, q_p_edge=F.COMMAND_AWARE_EDGE_Q, velocity_variance=1e-6, R_init=NOISE)
STEPS = 12  # 10 N steps every second, 5 <-> 15 N
FD = np.concatenate([np.full(500, 5.0 if i % 2 == 0 else 15.0) for i in range(STEPS)])


@pytest.fixture(scope="module")
def design():
    return design_aob(0.23, KS, H)


def _run(design, ratio, estimated, noise_seed=1):
    c = make_aob(design, **AIDED, velocity_stiffness=estimated)
    noise = np.random.default_rng(noise_seed).normal(0, math.sqrt(NOISE), FD.size)
    r = simulate_discrete_plant(c, ratio * KS, H, H, FD, noise=noise, f0=5.0)
    f = np.asarray(r["f"])
    tail = [abs(f[500 * i + 150] - FD[500 * i + 150]) for i in range(STEPS - 4, STEPS)]  # 0.3 s after the edge
    return c, float(np.mean(tail))


@pytest.mark.parametrize("ratio", [0.8, 1.25])
def test_the_estimate_converges_and_the_tail_goes(design, ratio):
    """True stiffness 0.8x / 1.25x the model, 0.6 N^2 reading noise: k_v ends within 3 % of the true stiffness,
    and the true force's error 0.3 s after the last four steps is 0.05 N with it against 0.94 / 0.50 N with
    the model's k_s in the measurement (the tail; the 2 % band of a 10 N step is 0.2 N)."""
    c, tail = _run(design, ratio, True)
    assert abs(c.velocity_stiffness / (ratio * KS) - 1.0) < 0.03
    assert c.model_stiffness == KS  # the gains stay the design's
    assert tail < 0.07  # the docstring's 0.05 N (measured 0.050 / 0.037)
    c0, tail0 = _run(design, ratio, False)
    assert c0.velocity_stiffness == KS
    assert tail0 > 0.45  # 0.94 / 0.50 N


def test_bounded_around_the_model(design):
    """A contact at 0.25x the model: the estimate finds it (1500 N/m), k_v stops at its bound 0.5x."""
    c, _ = _run(design, 0.25, True)
    assert abs(c.stiffness_estimate / (0.25 * KS) - 1.0) < 0.05
    assert c.velocity_stiffness == pytest.approx(0.5 * KS)


def test_not_moved_before_the_estimate_is_confident(design):
    """A held force: the contact does not move, the regression has no data, k_v stays the model's; one step
    later (still unconfident in its first cycles) it has not jumped: low-passed."""
    c = make_aob(design, **AIDED, velocity_stiffness=True)
    simulate_discrete_plant(c, 0.8 * KS, H, H, np.full(1000, 5.0), f0=5.0)
    assert c.velocity_stiffness == KS
    c = make_aob(design, **AIDED, velocity_stiffness=True)
    simulate_discrete_plant(c, 0.8 * KS, H, H, np.r_[np.full(100, 5.0), np.full(20, 15.0)], f0=5.0)
    assert c.velocity_stiffness > 0.9 * KS


def test_exact_model_is_the_velocity_aided_observer(design):
    """With an exact model the estimate is the model: the force follows the model-k_s observer's to 1 mN."""
    runs = [simulate_discrete_plant(make_aob(design, **AIDED, stuck_samples=0, velocity_stiffness=vs), KS, H, H,
                                    FD, f0=5.0) for vs in (False, True)]
    assert np.max(np.abs(np.asarray(runs[1]["f"]) - np.asarray(runs[0]["f"]))) < 1e-3


@pytest.mark.parametrize("kw, what", [(dict(velocity_variance=math.nan), "velocity_variance"),
                                      (dict(velocity_stiffness_time=0.0), "velocity_stiffness_time"),
                                      (dict(velocity_stiffness_confidence=-1.0), "velocity_stiffness_confidence"),
                                      (dict(velocity_stiffness_range=[1.2, 2.0]), "velocity_stiffness_range"),
                                      (dict(velocity_stiffness_range=[0.5, 0.9]), "velocity_stiffness_range")])
def test_bad_set_up_is_rejected(design, kw, what):
    args = dict(AIDED, velocity_stiffness=True)
    args.update(kw)
    with pytest.raises(ValueError, match=what):
        make_aob(design, **args)


def _scene(name, estimated, seed=None):
    sc0 = load_scenario(name)
    d = tomllib.loads(open(sc0.path).read())
    if seed is not None:
        d["seed"] = seed
    for f in (F._compensate, F._extract, F._command_aware, F._velocity_aided) + ((F._velocity_stiffness,) if
                                                                                   estimated else ()):
        f(d)
    return d, sc0.path


def test_scenario_key_only_with_the_velocity_aid():
    d, path = _scene("paper_4_2_static", True)
    d = copy.deepcopy(d)
    d["contacts"][0].pop("observer_velocity_variance")
    with pytest.raises(ScenarioError, match="observer_velocity_stiffness"):
        parse_scenario(d, path)


def test_4_2_static_settles_faster_with_the_estimated_stiffness():
    """4.2 static, the scene's seed, the velocity-aided variant: every step settles to the command either way;
    the median falls from 0.48 to 0.34 s with k_v estimated (the tail), coupling and steady-state error stay
    within the goals."""
    rows = []
    for estimated in (False, True):
        d, path = _scene("paper_4_2_static", estimated)
        rows.append(F.row(compute_metrics(run_scenario(parse_scenario(d, path)).log)))
    model, est = rows
    assert est["settled"] >= 11 and model["settled"] >= 11
    assert est["median"] < model["median"] - 0.08
    assert est["coupling"] <= 1.0 and est["ss_error"] <= 0.25


def test_4_2_static_meets_its_goals_with_the_faster_hold_force_state():
    """The fidelity table's last variant (the estimated stiffness and the hold's q_f = 1e-2): on 4.2 static's
    own seed every goal of the issue holds (>= 11 of 12 settled to the command, median <= 0.30 s, steady-state
    error <= 0.25 N, coupling <= 1 N); with the command-aware Q's q_f = 1e-4 the median misses (0.34 s)."""
    rows = []
    for fast in (False, True):
        d, path = _scene("paper_4_2_static", True)
        if fast:
            F._velocity_hold_qf(d)
        rows.append(F.row(compute_metrics(run_scenario(parse_scenario(d, path)).log)))
    slow, fast = rows
    assert fast["settled"] >= 11 and fast["median"] <= 0.30
    assert fast["ss_error"] <= 0.25 and fast["coupling"] <= 1.0
    assert slow["median"] > 0.30

"""Command-aware process noise of the AOB (issue 11; aob.md section 11): the controller knows when its
force command changes, so the active-state weight q_p is raised at a command edge (q_p_edge) and decays
back to Q's with edge_time: fast for the transient, quiet for the hold. Discrete plant (the C++ AOB in
closed loop with simulate_discrete_plant, reading noise 0.6 N^2) and 4.2 static (the scene where it
settles more steps; the plant and noise as shipped)."""
import copy
import math
import tomllib

import numpy as np
import pytest

from multicontact import fidelity as F
from multicontact.experiment import run_scenario
from multicontact.force_control import design_aob, make_aob, simulate_discrete_plant
from multicontact.force_control.tradeoff import mean_step_settling
from multicontact.metrics import compute_metrics
from multicontact.scenario import load_scenario, parse_scenario

H, KS, TS, NOISE = 0.002, 6000.0, 0.23, 0.6
SEG = 400
LEVELS = (5.0, 15.0, 5.0, 15.0, 5.0)
HOLD_Q = [1e-4, 1e-12, 1e-12, 0.1]
EDGE_Q = 3.0


@pytest.fixture(scope="module")
def design():
    return design_aob(TS, KS, H)


def _fd():
    return np.concatenate([np.full(SEG, v) for v in LEVELS])


def _runs(design, ratio, runs=100, **kw):
    fd = _fd()
    out = []
    for seed in range(runs):
        c = make_aob(design, R_init=NOISE, **kw)
        noise = np.random.default_rng(seed).normal(0.0, math.sqrt(NOISE), fd.size)
        out.append(simulate_discrete_plant(c, ratio * KS, H, H, fd, noise=noise, f0=LEVELS[0]))
    return out


def test_the_weight_is_raised_at_an_edge_and_decays(design):
    c = make_aob(design, R_init=NOISE, Q=HOLD_Q, q_p_edge=EDGE_Q, edge_time=0.2)
    c.reset(5.0)
    w = []
    emin = 3 * math.sqrt(NOISE)  # the default edge_min: 3 sqrt(R_init)
    for k in range(800):
        fd = 5.0 + (0.5 if 50 <= k < 100 else 0.0) + (10.0 if k >= 100 else 0.0)  # 0.5 N < edge_min: in part
        c.update(5.0, fd, 0.0)
        w.append(c.active_weight)
    w = np.array(w)
    assert np.all(w[:50] == HOLD_Q[3])
    assert w[50] == pytest.approx(HOLD_Q[3] + (EDGE_Q - HOLD_Q[3]) * 0.5 / emin, rel=1e-12)  # in proportion
    assert w[99] == pytest.approx(w[50] - (w[50] - HOLD_Q[3]) * (1 - math.exp(-49 * H / 0.2)), rel=1e-9)
    assert w[100] == EDGE_Q
    assert w[200] == pytest.approx(HOLD_Q[3] + (EDGE_Q - HOLD_Q[3]) * math.exp(-100 * H / 0.2), rel=1e-9)
    assert np.all(np.diff(w[100:]) <= 0) and w[-1] == pytest.approx(HOLD_Q[3], abs=0.01)
    c.reset(5.0)
    assert c.active_weight == HOLD_Q[3]
    off = make_aob(design, Q=HOLD_Q)
    off.update(5.0, 15.0, 0.0)
    assert off.active_weight == HOLD_Q[3]  # off by default (q_p_edge NaN)


def test_a_step_is_an_edge_however_noisy_the_readings(design):
    """The edge is the command's change against the designed noise (3 sqrt(R_init)), not the on-line R:
    with 100 N^2 readings (4.1's roughness while sliding) R grows to ~100 N^2, and a 5 N step must still
    raise q_p in full (with 3 sqrt(R) = 30 N it never did)."""
    c = make_aob(design, R_init=NOISE, Q=HOLD_Q, q_p_edge=EDGE_Q, edge_time=0.2)
    c.reset(5.0)
    rng = np.random.default_rng(4)
    for k in range(400):
        c.update(5.0 + rng.normal(0.0, 10.0), 5.0, 0.0)
    assert c.R > 50.0
    c.update(5.0 + rng.normal(0.0, 10.0), 10.0, 0.0)
    assert c.active_weight == EDGE_Q


def test_fast_for_the_transient_quiet_for_the_hold(design):
    """At half the model stiffness (a model error the active state must absorb at every step) the
    command-aware AOB settles as the default q_p = 1 does (measured 0.25-0.27 s; the quiet hold Q
    alone 0.30 s), and at the model stiffness its true-force ripple in the hold is below the
    default's (measured 0.375 against 0.401 N rms; the hold Q alone 0.361), the nominal steps
    unchanged (0.22-0.26 s)."""
    def settling(runs):
        fm = np.mean([r["f"] for r in runs], axis=0)
        return [mean_step_settling(fm[i * SEG:(i + 1) * SEG], LEVELS[i - 1], LEVELS[i], H) for i in range(1, 5)]

    def ripple(runs):  # true force, last 0.3 s of every level
        return np.mean([np.std(r["f"][(i + 1) * SEG - 150:(i + 1) * SEG]) for r in runs for i in range(5)])

    ca, hold = dict(Q=HOLD_Q, q_p_edge=EDGE_Q), dict(Q=HOLD_Q)
    soft = {k: settling(_runs(design, 0.5, **kw)) for k, kw in (("ca", ca), ("hold", hold), ("default", {}))}
    assert max(soft["ca"]) <= 0.28 and max(soft["ca"]) <= max(soft["default"]) + 0.01, soft
    assert min(soft["hold"]) > max(soft["ca"]), soft
    nominal = {k: _runs(design, 1.0, **kw) for k, kw in (("ca", ca), ("default", {}))}
    assert max(settling(nominal["ca"])) <= 0.26
    assert ripple(nominal["ca"]) < 0.97 * ripple(nominal["default"])
    # the README's figures
    assert (round(min(soft["ca"]), 2), round(max(soft["ca"]), 2), round(max(soft["hold"]), 2)) == (0.25, 0.27, 0.30), soft
    assert (round(ripple(nominal["ca"]), 3), round(ripple(nominal["default"]), 3)) == (0.375, 0.401)


def test_the_raise_adds_no_torque_jump(design):
    """The raised weight enters through the Riccati step (the gain, not the state, changes at the
    edge), so the command moves in the edge cycle as it does with the hold Q alone, up to less than
    the noise moves it in one cycle of the hold (measured: at most 0.54 of that, 6 % of the step's
    own change of u)."""
    for a, b in zip(_runs(design, 1.0, runs=20, Q=HOLD_Q, q_p_edge=EDGE_Q), _runs(design, 1.0, runs=20, Q=HOLD_Q)):
        noise_du = np.std(np.diff(b["u"][SEG - 150:SEG]))
        for i in range(1, 5):
            e = i * SEG
            du_a, du_b = a["u"][e] - a["u"][e - 1], b["u"][e] - b["u"][e - 1]
            assert abs(du_a - du_b) <= noise_du


def test_bad_options(design):
    for kw, word in ((dict(q_p_edge=-1.0), "q_p_edge"), (dict(q_p_edge=math.inf), "q_p_edge"),
                     (dict(q_p_edge=1.0, edge_time=0.0), "edge_time"), (dict(q_p_edge=1.0, edge_min=-1.0), "edge_min")):
        with pytest.raises(ValueError, match=word):
            make_aob(design, **kw)


def test_scene_settles_more_steps():
    """4.2 static with joint friction compensation and friction extraction, as `multicontact
    fidelity` runs it: the command-aware observer settles 10 of 12 steps to the command (measured;
    7 with the default observer, 9 with its hold Q alone; one-off over seeds 1-12: 7.8, 5.4 and 6.0
    on average)."""
    sc0 = load_scenario("paper_4_2_static")
    data = tomllib.loads(open(sc0.path).read())
    V = dict(F.VARIANTS)

    def settled(mods, extra=None):
        d = copy.deepcopy(data)
        for f in mods:
            f(d)
        for c in d["contacts"]:
            c.update(extra or {})
        return F.row(compute_metrics(run_scenario(parse_scenario(d, sc0.path)).log))["settled"]

    ca = settled(V["extraction + command-aware observer"])
    base = settled(V["+ friction extraction"])
    hold = settled(V["+ friction extraction"], {"observer_q": list(F.COMMAND_AWARE_Q)})
    assert ca >= 10 and ca >= base + 2 and ca >= hold, (ca, base, hold)


def test_scenario_key_only_for_the_aob():
    from multicontact.scenario import ScenarioError
    sc0 = load_scenario("paper_4_2_static")
    d = tomllib.loads(open(sc0.path).read())
    d["contacts"][0].update(controller="pi", observer_edge_q=3.0)
    with pytest.raises(ScenarioError, match=r"contacts\[0\]\.observer_edge_q"):
        parse_scenario(d, sc0.path)
    d["contacts"][0].update(controller="aob", observer_edge_q=-1.0)
    with pytest.raises(ScenarioError, match="observer_edge_q"):
        parse_scenario(d, sc0.path)
    d["contacts"][0].update(observer_edge_q=3.0, observer_edge_time=0.001)
    with pytest.raises(ScenarioError, match=r"contacts\[0\]\.observer_edge_time.*control_dt"):
        parse_scenario(d, sc0.path)
    del d["contacts"][0]["observer_edge_q"]
    d["contacts"][0]["observer_edge_time"] = 0.3
    with pytest.raises(ScenarioError, match=r"contacts\[0\]\.observer_edge_time.*only with observer_edge_q"):
        parse_scenario(d, sc0.path)


def test_the_coupling_is_the_joint_friction_the_compensation_leaves():
    """Why a step moves the OTHER contacts (aob.md section 11, "Coupling"): 4.2 static with the
    command-aware observer, noise free (deterministic). With an exact plant the decoupled law keeps the
    other contacts within 0.01 N (the paper's decoupling); with the PUMA's joint friction compensated at
    s = 0.8 the step moves the joints and the 20 % of the Coulomb friction left over pushes the other
    contacts (0.62 N peak, measured); compensating 0.9 of it leaves 0.50 N, and the command-aware
    compensation (s = 1 right after a command's step, back to 0.8 with 0.2 s) 0.43 N, all steps still
    settling in about the designed time. With the sensor noise the peaks add the noise's excursions
    (README "Fidelity")."""
    from multicontact import attribution as A
    sc0 = load_scenario("paper_4_2_static")
    data = tomllib.loads(open(sc0.path).read())
    V = dict(F.VARIANTS)

    def run(mods):
        d = copy.deepcopy(data)
        for f in mods:
            f(d)
        A._no_noise(d)
        return F.row(compute_metrics(run_scenario(parse_scenario(d, sc0.path)).log))

    def s09(d):
        d["compensation"]["joint_friction_fraction"] = 0.9

    ca = V["extraction + command-aware observer"]
    exact, s08, s09, edge = (run(ca + (A._exact,)), run(ca), run(ca + (s09,)),
                             run(V["... + command-aware friction compensation"]))
    assert exact["coupling"] < 0.015, exact  # the README's figures: 0.01 / 0.62 / 0.50 / 0.43 N
    assert (round(s08["coupling"], 2), round(s09["coupling"], 2), round(edge["coupling"], 2)) == (0.62, 0.50, 0.43)
    for r in (s08, s09, edge):
        assert r["settled"] == 12 and r["median"] < 0.28, r


def test_command_aware_friction_bad_options():
    import multicontact as mc
    from multicontact.scenario import ScenarioError
    fc, b = np.ones(6), np.zeros(6)
    for kw, word in ((dict(edge_fraction=0.5), "edge_fraction"), (dict(edge_fraction=1.1), "edge_fraction"),
                     (dict(edge_fraction=1.0, fraction=0.0), "edge_fraction"),
                     (dict(edge_fraction=1.0, edge_time=0.001), "edge_time"),
                     (dict(edge_fraction=1.0, edge_min=0.0), "edge_min")):
        with pytest.raises(ValueError, match=word):
            mc._core.JointFrictionModel(coulomb=fc, viscous=b, **kw)
    assert math.isnan(mc._core.JointFrictionModel(coulomb=fc, viscous=b).edge_fraction)
    sc0 = load_scenario("paper_4_2_static")
    d = tomllib.loads(open(sc0.path).read())
    d["compensation"] = {"joint_friction_edge_fraction": 1.0}
    with pytest.raises(ScenarioError, match="joint_friction_edge_fraction"):
        parse_scenario(d, sc0.path)
    d["compensation"] = {"joint_friction": "identify", "joint_friction_edge_fraction": 0.5}
    with pytest.raises(ScenarioError, match="joint_friction_edge_fraction"):
        parse_scenario(d, sc0.path)

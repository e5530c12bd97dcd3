"""fidelity_steps (issue 11): the cause of each late or unsettled step, on a synthetic log whose steps
each have one known behaviour, and on the scene (the causes account for every late step)."""
import math

import numpy as np
import pytest

from multicontact import fidelity as F
from multicontact import fidelity_steps as FS

H = 0.002


def _log():
    """One contact, steps 5 -> 15 -> 5 ... at t = 1, 2, 3, 4, 5 (end 6 s):
    the force answers each edge 30 ms late (the smoothing's half window is 24 ms, a real loop's delay and
    double integrator are slower still); 1: first-order with tau = 0.03 s (settled early); 2: first-order
    with tau = 0.12 s (a slow mean);
    3: fast, then a 40 ms excursion of 1 N at 3.6 s, joint 1 stuck before it and slipping from 3.57 s
    (stick-slip); 4: fast, then from 4.7 s a square ripple of 0.3 N (ripple); 5: fast, but that ripple is
    the 0.3 s before its edge (a band over 5 % of the step)."""
    t = np.arange(int(6.0 / H)) * H
    fd = np.where(t < 1, 5.0, np.where(((t - 1) // 1) % 2 == 0, 15.0, 5.0))
    f = np.full_like(t, 5.0)
    taus = {1: 0.03, 2: 0.12, 3: 0.03, 4: 0.03, 5: 0.03}
    for e, tau in taus.items():
        sel = (t >= e + 0.03) & (t < e + 1.03)
        f0, f1 = fd[np.searchsorted(t, e) - 1], fd[np.searchsorted(t, e)]
        f[(t >= e) & (t < e + 0.03)] = f0
        f[sel] = f1 + (f0 - f1) * np.exp(-(t[sel] - e - 0.03) / tau)
    f[(t >= 3.6) & (t < 3.64)] += 1.0
    rng = np.random.default_rng(0)
    wob = (t >= 4.7) & (t < 5.0)
    f[wob] += 0.3 * np.sign(np.sin(2 * math.pi * 8 * t[wob])) + 0.05 * rng.standard_normal(wob.sum())
    qd = np.zeros((len(t), 6))
    qd[(t >= 3.57) & (t < 3.62), 0] = 0.05
    return {"t": t, "f_desired": fd[:, None], "f_true": f[:, None], "active_state": np.zeros((len(t), 1)),
            "qd": qd, "contact_names": np.array(["c"])}


def test_each_synthetic_step_gets_its_cause():
    steps = FS.step_causes(_log())
    assert [s["t"] for s in steps] == pytest.approx([1, 2, 3, 4, 5])
    assert [s["cause"] for s in steps] == [None, "drift", "stick-slip", "ripple", "band"]
    assert steps[0]["settling_time_command"] <= FS.LATE_AFTER
    assert steps[2]["joint"] == 1
    assert steps[4]["band_pct"] > 5.0
    # the slow mean dominates the remainder at the drift step's last exit, the other way round at the ripple's
    assert abs(steps[1]["drift"]) > abs(steps[1]["ripple"]) and abs(steps[3]["ripple"]) > abs(steps[3]["drift"])
    assert steps[1]["last_exit"] == pytest.approx(0.03 + 0.12 * math.log(10 / 0.2), abs=0.03)
    s = FS.summary(steps, [steps[0]["_slip_base_rate"]])
    assert (s["fast"], s["late"] + s["unsettled"]) == (1, 4)
    assert s["causes"]["drift"] == 1 and s["joints"][1] == 1


def test_a_step_is_judged_before_the_next_edge():
    """5 -> 15 at 1 s, 15 -> 5 at 2 s (end 3 s), the force answering each edge at once (tau = 0.03 s): the
    first step is at 15 N long before 2 s and settles under the metric (its smoothing reads no sample past the
    next edge, metrics.smooth_until); a centred 50 ms mean at its last sample took 12 samples past the edge,
    where the force is already falling, and left it unsettled (the metric before the fix)."""
    t = np.arange(int(3.0 / H)) * H
    fd = np.where(t < 1, 5.0, np.where(t < 2, 15.0, 5.0))
    f = np.full_like(t, 5.0)
    up, dn = (t >= 1) & (t < 2), t >= 2
    f[up] = 15.0 - 10.0 * np.exp(-(t[up] - 1) / 0.03)
    f[dn] = 5.0 + 10.0 * np.exp(-(t[dn] - 2) / 0.03)
    L = {"t": t, "f_desired": fd[:, None], "f_true": f[:, None], "active_state": np.zeros((len(t), 1)),
         "qd": np.zeros((len(t), 6)), "contact_names": np.array(["c"])}
    s1, s2 = FS.step_causes(L)
    # settled when the exponential is inside 0.2 N (plus the mean's half window)
    assert s1["settling_time_command"] == pytest.approx(0.03 * math.log(10 / 0.2), abs=0.03)
    assert s1["settled_centred"] is None and s1["cause"] is None
    # the centred mean's shift: 12 of the 25 samples past the edge, the force falling 10 (1 - e^-t/tau) there
    tau, n = 0.03, np.arange(12) * H
    assert s1["lookahead"] == pytest.approx(-np.sum(10 * (1 - np.exp(-n / tau))) / 25, rel=0.05)
    assert s2["cause"] is None and s2["lookahead"] == 0.0  # the last step: no next edge
    s = FS.summary([s1, s2])
    assert (s["settled"], s["settled_centred"]) == (2, 1)


def test_the_scene_causes_are_the_readmes():
    """4.2 static, the scene's seed: under the command-aware observer the force's slow wander (drift) is
    the largest cause of the late steps; with the rate from the encoders (velocity aid) no band and no
    stick-slip cause is left, the joints stay at rest (slip base rate 0) and the late steps approach the
    command from below (the tail of the model k_s in the rate: README "Fidelity")."""
    s = FS.run_steps(scenes=("paper_4_2_static",), seeds=(2,))["paper_4_2_static"]["summary"]
    assert s["steps"] == 12 and s["fast"] + s["late"] + s["unsettled"] == 12
    assert sum(s["causes"].values()) == s["late"] + s["unsettled"]
    assert s["causes"]["drift"] > max(n for c, n in s["causes"].items() if c != "drift")
    base = (F._compensate, F._extract, F._command_aware, F._velocity_aided)
    v = FS.run_steps(scenes=("paper_4_2_static",), seeds=(2,), mods=base)["paper_4_2_static"]["summary"]
    assert v["unsettled"] == 0 and v["causes"]["band"] == v["causes"]["stick-slip"] == 0
    assert v["base_rate"] == 0.0 and v["offset"] > 0.05


def test_cli_steps(capsys):
    assert F.main(["--steps", "--seeds", "2-2"]) == 0
    out = capsys.readouterr().out
    assert "| paper_4_2_static | 12 |" in out and "| paper_4_2_moving | 12 |" in out


def test_cli_bad_seeds():
    with pytest.raises(SystemExit) as e:
        F.main(["--steps", "--seeds", "6-1"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        F.main(["--steps", "--seeds", "2-2", "--stiffness-scale", "0"])
    assert e.value.code == 2


@pytest.mark.parametrize("opt", [["--seeds", "1-2"], ["--velocity-aided"], ["--velocity-stiffness", "estimated"],
                                 ["--per-step"], ["--scene", "paper_4_1"], ["--variant", "2"], ["--sensing"]])
def test_cli_step_options_without_steps_are_an_error(opt, capsys):
    """The per-step options mean nothing to the table: one line and exit 2 before anything runs, not a
    26 s run that drops them."""
    with pytest.raises(SystemExit) as e:
        F.main(opt)
    assert e.value.code == 2
    assert f"{opt[0]} needs --steps" in capsys.readouterr().err


def test_scene_the_next_edge_shifted_the_last_sample_and_cost_the_tail_free_steps():
    """4.2 static, the scene's seed, velocity-aided observer: the force's answer to the next edge moves a
    centred 50 ms mean at the last sample of every step that a same-contact edge ends by 0.1-0.25 N toward the
    next command (half the 2 % band of the 10 N steps or more); with the model stiffness nearer the scene's
    system stiffness (x 0.9, the tail gone) all 12 steps settle under the metric (median <= 0.31 s), while a
    centred mean would have lost some of them (README "Fidelity", aob.md section 12)."""
    base = (F._compensate, F._extract, F._command_aware, F._velocity_aided)
    for mods in (base, base + (F._stiffness_scale(0.9),)):
        r = FS.run_steps(scenes=("paper_4_2_static",), seeds=(2,), mods=mods)["paper_4_2_static"]
        followed = [s for s in r["steps"] if round(s["t"]) % 4 != 0]  # t = 4, 8, 12: another contact's edge next
        assert len(followed) == 9
        for s in followed:
            assert 0.1 <= -np.sign(s["to"] - s["from"]) * s["lookahead"] <= 0.25, s
    sm = r["summary"]
    assert sm["settled"] == 12 and sm["median"] <= 0.31
    assert sm["settled_centred"] <= 10


def test_4_1_steps_are_lost_while_the_tips_hold_not_while_they_slide():
    """4.1 under the fidelity table's last variant, the scene's seed: the seven steps before the wrist moves are
    held (mean slip < 1 mm/s over the segment), their observer's R above the sensor's 0.6 N^2 only by the
    roughness of the slow slip (< 5 N^2); the last board step's segment runs to the log's end, through the
    wrist-x sinusoid (slip > 10 mm/s, R > 20 N^2), so it cannot stay in a 0.1 N band (README "Fidelity")."""
    r = FS.run_steps(scenes=("paper_4_1",), seeds=(1,), mods=F.VARIANTS[-1][1])["paper_4_1"]
    st, s = r["steps"], r["summary"]
    assert [round(x["t"]) for x in st] == [1, 3, 5, 7, 9, 11, 13, 15]
    assert sum(s["causes"].values()) == s["late"] + s["unsettled"]
    for x in st[:7]:
        assert x["slip"] < 1.0 and 0.6 < x["R"] < 5.0, x
    assert st[7]["slip"] > 10.0 and st[7]["R"] > 20.0 and st[7]["cause"] is not None
    g = s["sensing"]
    assert sum(m["n"] for m in g.values()) == 8


def test_cli_steps_scene_and_variant(capsys):
    assert F.main(["--steps", "--scene", "paper_4_1", "--variant", str(len(F.VARIANTS)), "--seeds", "1-1"]) == 0
    out = capsys.readouterr().out
    assert "| paper_4_1 | 8 |" in out and "paper_4_2" not in out and "on-line R [N^2]" in out
    for bad in (["--variant", "0"], ["--variant", "x"], ["--variant", "2", "--velocity-aided"],
                ["--scene", "nope"]):
        with pytest.raises(SystemExit) as e:
            F.main(["--steps", "--seeds", "1-1"] + bad)
        assert e.value.code == 2

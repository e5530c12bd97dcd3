"""The README's figures of the shipped scenes beyond the paper's (the G1 humanoid's table, the Panda's
whole-arm sentence, the life-cycle scenes' table) are what today's full, seeded runs give: a change that moves one fails here until
the README says the new figure (`multicontact run g1_hands`, `multicontact run panda_whole_arm`)."""
import numpy as np
import pytest

from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics
from multicontact.runlog import annotate
from multicontact.scenario import load_scenario


def _run(name):
    sc = load_scenario(name)
    L = annotate(run_scenario(sc, progress=False).log, sc)  # the full run (3-4 s wall)
    return compute_metrics(L), L


def _metrics(name):
    return _run(name)[0]


def _steps(c):
    st = c["steps"]
    ts = [s["settling_time"] for s in st if s["settling_time"] is not None]
    return {"settled": len(ts), "steps": len(st), "median": float(np.median(ts)) if ts else None, "ts": ts,
            "os": [s["overshoot_pct"] for s in st], "ss": max(abs(s["ss_error_true"]) for s in st),
            "coupling": max(max(s["coupling_peak"].values()) for s in st)}


def test_g1_hands_figures():
    m, L = _run("g1_hands")
    b = m["balance"]
    assert not b["fell"] and b["com_drop"] < 0.45e-3
    assert b["max_slip"] <= 0.245e-3 and b["max_tilt_deg"] <= 0.0065
    assert round(b["max_friction_ratio"], 2) == 0.21 and round(b["max_friction_ratio_true"], 2) == 0.17
    assert round(b["min_normal_force"]) == 52 and round(b["min_normal_force_true"]) == 50
    assert round(1e3 * b["min_cop_margin"], 1) == 7.4 and round(1e3 * b["min_cop_margin_true"], 1) == 30.5
    t = m["tasks"]
    assert round(1e3 * t["com_lateral[0]"]["rms_error"], 2) == 0.14 and 1e3 * t["com_lateral[0]"]["max_error"] <= 0.765
    assert round(1e3 * t["right_hand_tangent[0]"]["rms_error"], 1) == 10.7
    assert round(1e3 * max(t[f"right_hand_tangent[{i}]"]["max_error"] for i in range(2))) == 17
    assert round(1e3 * max(t[f"left_hand_tangent[{i}]"]["rms_error"] for i in range(2)), 1) == 0.1
    assert max(t[f"pelvis_orientation[{i}]"]["max_error"] for i in range(3)) <= 3.85e-3
    table, wall = _steps(m["contacts"]["table"]), _steps(m["contacts"]["wall"])
    assert (table["settled"], table["steps"]) == (4, 4) and round(table["median"], 3) == 0.265
    assert round(max(table["ts"]), 2) == 0.38  # every table step
    assert round(max(table["os"]), 1) == 2.6 and round(table["coupling"], 2) == 0.61
    assert (wall["settled"], wall["steps"]) == (4, 4) and round(wall["median"], 3) == 0.175
    assert round(max(wall["ts"][:3]), 2) == 0.18 and round(wall["ts"][3], 1) == 2.9  # the last: the sway stops at 19 s
    assert round(max(wall["os"]), 1) == 3.8 and round(wall["coupling"], 2) == 0.25
    assert max(table["ss"], wall["ss"]) <= 0.09
    # the table's 10 N hold while the wall pushes 25 N dips at the sway's reversals (12 and 16 s)
    t, e = L["t"], L["f_true"][:, 0] - L["f_desired"][:, 0]
    dips = [(round(float(e[(t > a) & (t < b)].min()), 1), round(float(t[(t > a) & (t < b)][np.argmin(e[(t > a) & (t < b)])]), 1))
            for a, b in ((11, 13), (15, 17))]
    assert dips == [(-3.2, 12.1), (-4.2, 16.0)], dips
    ft, fn = np.linalg.norm(L["f_tangential_true"][:, 0], axis=-1), L["f_true"][:, 0]
    near = [(t > c - 0.3) & (t < c + 0.3) for c in (12.1, 16.0)]
    assert [round(float(ft[w].max()), 2) for w in near] == [1.25, 1.82]
    assert max(ft[(t > 9.3) & (t < 11)].max(), ft[(t > 13.3) & (t < 15)].max()) < 1.17  # the other holds: 0.95-1.16 N
    assert round((ft[near[1]] / fn[near[1]]).max(), 2) >= 0.30 and 1e3 * np.abs(L["slip_speed"][near[1], 0]).max() > 2.9
    # no status bit in the whole run, and no joint nearer its range than 0.22 rad (the robot file's limits)
    import multicontact as mc
    assert (L["status"] == 0).all()
    robot = mc.RobotModel.from_file(mc.model_path("g1"))
    q = L["q"][:, 7:]
    lo, hi = np.asarray(robot.lower_limits)[7:], np.asarray(robot.upper_limits)[7:]
    assert round(float(np.minimum(q - lo, hi - q).min()), 2) == 0.22


def test_panda_whole_arm_figures():
    m = _metrics("panda_whole_arm")
    c = m["contacts"]
    assert all(x["contact_loss_fraction"] == 0 for x in c.values())
    st = [_steps(x) for x in c.values()]
    assert sum(s["steps"] - s["settled"] for s in st) == 1
    os_ = [o for s in st for o in s["os"]]
    assert round(min(os_), 1) == 1.9 and round(max(os_), 1) == 4.7
    assert max(s["ss"] for s in st) <= 0.15 and round(max(s["coupling"] for s in st), 2) == 0.41
    ts = [x for s in st for x in s["ts"]]
    assert round(min(ts), 2) == 0.20 and round(max(ts), 2) == 0.87
    assert max(tm["max_error"] for tm in m["tasks"].values()) == pytest.approx(3.9e-3, abs=0.05e-3)


def test_g1_hands_without_the_friction_compensation():
    """The README's comparison: the same scene with [compensation] joint_friction = "off" (the Coulomb joint
    friction flips at the sway's reversals): the steps settled in 1.19 / 1.30 s (medians), overshoot 6.6 / 10.1 %,
    the table's hold dipped -2.2 / -3.4 N at the reversals; with robot.joint_coulomb = false as well, 0.21 /
    0.18 s."""
    import copy
    import tomllib
    from multicontact.scenario import parse_scenario
    sc0 = load_scenario("g1_hands")
    d = tomllib.loads(open(sc0.path).read())
    d["compensation"]["joint_friction"] = "off"
    sc = parse_scenario(copy.deepcopy(d), sc0.path)
    L = annotate(run_scenario(sc, progress=False).log, sc)
    m = compute_metrics(L)
    table, wall = _steps(m["contacts"]["table"]), _steps(m["contacts"]["wall"])
    assert (round(table["median"], 2), round(wall["median"], 2)) == (1.19, 1.30)
    assert (round(max(table["os"]), 1), round(max(wall["os"]), 1)) == (6.6, 10.1)
    t, e = L["t"], L["f_true"][:, 0] - L["f_desired"][:, 0]
    assert [round(float(e[(t > a) & (t < b)].min()), 1) for a, b in ((11, 13), (15, 17))] == [-2.2, -3.4]
    # the cause: without the plant's Coulomb joint friction (and no compensation) the steps meet the design
    d["robot"]["joint_coulomb"] = False
    sc = parse_scenario(copy.deepcopy(d), sc0.path)
    m = compute_metrics(annotate(run_scenario(sc, progress=False).log, sc))
    table, wall = _steps(m["contacts"]["table"]), _steps(m["contacts"]["wall"])
    assert (round(table["median"], 2), round(wall["median"], 2)) == (0.21, 0.18)


def test_the_lifecycle_scenes_figures():
    """The README's life-cycle table (make_contact, lose_contact; the scenes' own seeds, noise on): the
    figures of its default runs, as quoted (the variants it quotes beside them, without noise, other seeds,
    the command in full at once, are one-off runs; tests/test_lifecycle_scenarios.py checks the goals)."""
    from multicontact.counterfactual import paired_lifecycle_metrics
    from multicontact.experiment import Experiment

    def run(name, contact):
        sc = load_scenario(name)
        L = Experiment(sc).run().log
        return L, compute_metrics(L), paired_lifecycle_metrics(sc, L)["lifecycle"][contact]

    def r2(x):
        return round(float(x), 2)

    L, m, life = run("make_contact", "table")
    (join,), (rel,) = life["detections"], life["releases"]
    assert join["delay_periods"] == -1 and r2(join["peak_ratio"]) == 1.10 and round(join["first_peak"], 1) == 11.0
    assert [r2(join[k]["board"]) for k in ("others_paired", "others_paired_before", "others")] == [0.14, 0.11, 0.68]
    assert [r2(rel[k]["board"]) for k in ("others_paired", "others_paired_before", "others")] == [0.05, 0.01, 0.03]
    assert r2(m["torque_limits"]["max_ratio"]) == 0.83 and (L["torque_scaling"] == 1.0).all()
    L, m, life = run("lose_contact", "board")
    (first, re), (loss,) = life["detections"], life["losses"]
    assert (first["delay_periods"], re["delay_periods"], loss["delay_periods"]) == (1, 0, 0) and loss["remade"]
    assert (r2(first["peak_ratio"]), r2(re["peak_ratio"])) == (1.10, 1.09)
    assert [r2(loss[k]["table"]) for k in ("others_paired", "others_paired_before", "others")] == [0.30, 0.00, 0.27]
    assert [r2(re[k]["table"]) for k in ("others_paired", "others_paired_before", "others")] == [0.33, 0.03, 0.54]
    last = L["t"] > L["t"][-1] - 0.3
    assert (round(L["f_true"][last, 1].mean(), 1), round(L["f_true"][last, 0].mean(), 1)) == (9.4, 9.9)
    assert r2(m["torque_limits"]["max_ratio"]) == 0.85

"""The README's figures of the shipped scenes beyond the paper's (the G1 humanoid's table, the Panda's
whole-arm sentence) are what today's full, seeded runs give: a change that moves one fails here until
the README says the new figure (`multicontact run g1_hands`, `multicontact run panda_whole_arm`)."""
import numpy as np
import pytest

from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics
from multicontact.runlog import annotate
from multicontact.scenario import load_scenario


def _metrics(name):
    sc = load_scenario(name)
    return compute_metrics(annotate(run_scenario(sc, progress=False).log, sc))  # the full run (3-4 s wall)


def _steps(c):
    st = c["steps"]
    ts = [s["settling_time"] for s in st if s["settling_time"] is not None]
    return {"settled": len(ts), "steps": len(st), "median": float(np.median(ts)) if ts else None, "ts": ts,
            "os": [s["overshoot_pct"] for s in st], "ss": max(abs(s["ss_error_true"]) for s in st),
            "coupling": max(max(s["coupling_peak"].values()) for s in st)}


def test_g1_hands_figures():
    m = _metrics("g1_hands")
    b = m["balance"]
    assert not b["fell"] and b["com_drop"] < 0.45e-3
    assert b["max_slip"] <= 0.245e-3 and b["max_tilt_deg"] <= 0.0065
    assert round(b["max_friction_ratio"], 2) == 0.21 and round(b["max_friction_ratio_true"], 2) == 0.18
    assert round(b["min_normal_force"]) == 51 and round(b["min_normal_force_true"]) == 50
    assert round(1e3 * b["min_cop_margin"], 1) == 6.8 and round(1e3 * b["min_cop_margin_true"], 1) == 31.5
    t = m["tasks"]
    assert round(1e3 * t["com_lateral[0]"]["rms_error"], 1) == 0.4 and 1e3 * t["com_lateral[0]"]["max_error"] <= 0.555
    assert round(1e3 * t["right_hand_tangent[0]"]["rms_error"], 1) == 10.5
    assert round(1e3 * max(t[f"right_hand_tangent[{i}]"]["max_error"] for i in range(2))) == 17
    assert round(1e3 * max(t[f"left_hand_tangent[{i}]"]["rms_error"] for i in range(2)), 1) == 0.4
    assert max(t[f"pelvis_orientation[{i}]"]["max_error"] for i in range(3)) <= 9.65e-3
    table, wall = _steps(m["contacts"]["table"]), _steps(m["contacts"]["wall"])
    assert (table["settled"], table["steps"]) == (4, 4) and round(table["median"], 2) == 1.19
    assert round(max(table["os"]), 1) == 6.6 and round(table["coupling"], 2) == 1.65
    assert (wall["settled"], wall["steps"]) == (4, 4) and round(wall["median"], 2) == 1.30
    assert round(max(wall["os"]), 1) == 10.1 and round(wall["coupling"], 2) == 0.37
    assert max(table["ss"], wall["ss"]) <= 0.135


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

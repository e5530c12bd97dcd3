"""The terminal summary's warnings (multicontact.summary) on crafted inputs."""
import copy
import tomllib
from pathlib import Path

import numpy as np

import multicontact as mc
from multicontact.scenario import parse_scenario
from multicontact.summary import run_summary

SC = Path(__file__).parents[1] / "python" / "multicontact" / "scenarios" / "paper_4_2_static.toml"


def _met(loss=0.0, unsettled=0):
    step = {"settling_time": 0.3, "overshoot_pct": 5.0, "ss_error_true": 0.1, "coupling_peak": {"x": 0.2}}
    return {"contacts": {n: {"steps": [step], "unsettled": unsettled, "contact_loss_fraction": loss}
                         for n in ("forearm", "table", "board")}}


def test_stiffness_margin_status_bits_and_strict():
    d = tomllib.loads(SC.read_text())
    d2 = copy.deepcopy(d)
    d2["objects"]["table"]["stiffness"] = 15000.0  # 2.5x the table contact's 6000 N/m model
    d2["objects"]["board"].update(mount="fixed")
    del d2["objects"]["board"]["stiffness"], d2["objects"]["board"]["tangential_stiffness"]
    status = np.zeros(100)
    status[:3] = int(mc.Status.CONTACT_RANK_DEFICIENT)
    lines, warn, fail = run_summary(_met(), {"status": status}, parse_scenario(d2, SC))
    assert len(lines) == 4
    assert any("'table': object stiffness 15000 N/m is 2.5x" in w for w in warn)
    assert any("'board': object 'board' is fixed" in w for w in warn)
    assert any("CONTACT_RANK_DEFICIENT in 3 of 100" in w for w in warn)
    assert fail == []  # reported, not a failure
    status[5] = int(mc.Status.MEASUREMENT_REJECTED)
    _, warn, fail = run_summary(_met(loss=0.01, unsettled=1), {"status": status}, parse_scenario(d, SC))
    assert any("1 of 1 force steps did not settle" in w for w in warn)
    assert len(fail) == 3 + 1  # three contacts lost + the fault bit


def test_balance_line_and_a_fall_is_a_strict_failure():
    d = tomllib.loads(SC.read_text())
    met = _met()
    met["balance"] = {"fell": True, "com_drop": 0.3, "max_slip": 0.002, "max_tilt_deg": 12.0,
                      "max_friction_ratio": 0.9, "min_cop_margin": -0.01, "min_normal_force": 0.0}
    lines, warn, fail = run_summary(met, {"status": np.zeros(10)}, parse_scenario(d, SC))
    assert lines[-1].startswith("balance: FELL (CoM drop 300.0 mm)")
    assert fail == ["the robot fell (CoM dropped 300 mm)"]


def test_a_detection_before_the_true_crossing_reads_before():
    """A delay of -1 period (the noisy reading crossed the threshold first) reads '1 period before'."""
    from multicontact.summary import _periods
    assert _periods(-1) == "1 period before"
    assert _periods(0) == "0 periods after" and _periods(2.0) == "2 periods after"
    assert _periods(None) == _periods(float("nan")) == "- periods after"

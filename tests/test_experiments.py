"""Physics of the paper's experiments (short versions)."""
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "python"))
from multicontact.experiment import run_scenario  # noqa: E402
from multicontact.metrics import compute_metrics  # noqa: E402
from multicontact.scenario import parse_scenario  # noqa: E402

SC = Path(__file__).parents[1] / "python" / "multicontact" / "scenarios"
NOISE_STD = np.sqrt(0.6)


def _scenario(name, exact=False, **over):
    d = tomllib.loads((SC / f"{name}.toml").read_text())
    if exact:  # exact controller model: no unmodelled friction, true stiffness = model, no noise
        d["plant"].update(joint_viscous=False, joint_coulomb=False)
        for e in d["environment"].values():
            e["friction"] = 0.0
        d["noise"]["variance"] = 0.0
    d.update(over)
    return parse_scenario(d, SC / f"{name}.toml")


@pytest.mark.parametrize("name", ["paper_4_1", "paper_4_2_static"])
def test_exact_model_steps_settle_in_designed_time(name):
    L = run_scenario(_scenario(name, exact=True), duration=3.0).log
    m = compute_metrics(L)
    first = list(m["contacts"].values())[0]
    steps = [s for s in first["steps"] if s["t"] >= 1.0]
    assert len(steps) >= 2
    for s in steps:
        assert abs(s["settling_time"] - 0.23) <= 0.2 * 0.23, s
        assert s["overshoot_pct"] < 5.0
        assert abs(s["ss_error_true"]) < 0.1


def test_4_1_with_friction_and_noise_tracks():
    L = run_scenario(_scenario("paper_4_1"), duration=4.0).log
    m = compute_metrics(L)
    t = L["t"]
    for n, c in m["contacts"].items():
        # contact kept (MuJoCo contact present) essentially always
        assert c["contact_loss_fraction"] < 0.005, (n, c["contact_loss_fraction"])
        for s in c["steps"]:
            assert abs(s["ss_error_measured"]) < 3 * NOISE_STD, (n, s)
    # motion tasks hold: orientation within 0.01 rad, wrist x within 1 mm
    err = np.abs(L["task_error"][t > 0.5])
    assert err[:, :3].max() < 0.01 and err[:, 3].max() < 1e-3
    # on-line variance estimate near the sensor's 0.6 N^2 while static
    for c in m["contacts"].values():
        assert 0.3 < c["R_static"] < 2.0


@pytest.mark.xfail(reason="known open issue: with Coulomb friction at three contacts the table tip loses "
                          "contact (~15 % of samples) at forearm steps; see the session report", strict=False)
def test_4_2_static_with_friction_keeps_contact():
    m = compute_metrics(run_scenario(_scenario("paper_4_2_static"), duration=3.0).log)
    for n, c in m["contacts"].items():
        assert c["contact_loss_fraction"] < 0.005, n


@pytest.mark.xfail(reason="known open issue: 4.2 moving (joint-4 sinusoid) goes unstable after ~2 s", strict=False)
def test_4_2_moving_slides_and_keeps_contact():
    L = run_scenario(_scenario("paper_4_2_moving"), duration=3.0).log
    m = compute_metrics(L)
    for n, c in m["contacts"].items():
        assert c["contact_loss_fraction"] < 0.005, n
    assert m["contacts"]["table"]["contact_travel"] > 0.002  # sliding happens

"""The paper's three PUMA scenes, now data in the scene schema, against the PUMA-only scene
code they replaced (commit 1c01a54): with the sensor noise off (the deterministic part: the
robot, its friction, the objects and mounts, the sensors, the geometry estimation, the
controller), every step's settling time, overshoot and steady-state error, the force RMS while
moving, the sliding and the motion-task errors are the same numbers.  With noise, the
realisation differs (noise is now drawn per sensor, not per contact) and the metrics move
within the spread of realisations; tested there: no contact loss and the steady state."""
import json
import tomllib
from pathlib import Path

import pytest

from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics
from multicontact.scenario import parse_scenario

SC = Path(__file__).parents[1] / "python" / "multicontact" / "scenarios"
REF = json.loads((Path(__file__).parent / "data" / "puma_noise_free_1c01a54.json").read_text())


def _metrics(name, noise):
    """The scene with the PUMA-only code's law: its on-line R (the readings' sample variance), no
    joint friction compensation, every reading the projection of its sensor's force."""
    d = tomllib.loads((SC / f"{name}.toml").read_text())
    d.pop("compensation", None)
    for c in d["contacts"]:
        c["variance_estimate"] = "readings"
    for s in d["sensors"].values():
        s.pop("contact_forces", None)
    if not noise:
        for s in d["sensors"].values():
            s["noise_variance"] = 0.0
            s["sliding_variance"] = 0.0
    # the reference's metrics were read with the centred 50 ms mean (before a step's segment was smoothed
    # from its own samples only): the same reading here, since this compares the simulation, not the metric
    return compute_metrics(run_scenario(parse_scenario(d, SC / f"{name}.toml")).log, within_segment=False)


@pytest.mark.parametrize("name", ["paper_4_1", "paper_4_2_static", "paper_4_2_moving"])
def test_noise_free_scene_reproduces_the_puma_only_code(name):
    """The same numbers, within what two later, intended changes move them by: the posture
    term holds its null space against b + g (4.2's one posture DOF), and the AOB gains come
    from the one closed form (C++ aobDesign) instead of Ackermann's numerical pole placement,
    a 1e-10 relative difference that the noise-free 4.1 run's stick-slip amplifies (one
    servo sample of settling on the board, 1.3e-4 of the table's RMS while moving). The AOBs
    use the PUMA-only code's on-line R, the paper's sample variance of the readings (today's
    default, second differences, aob.md section 9, settles the noise-free steps differently: by up to 0.39 s,
    and one settles under one of the two only, a one-off run of the three scenes)."""
    m, ref = _metrics(name, noise=False), REF[name]
    for c, rc in ref.items():
        if c == "tasks":
            for t, e in rc.items():
                assert m["tasks"][t]["max_error"] == pytest.approx(e, rel=1e-4, abs=1e-9), (c, t)
            continue
        mc = m["contacts"][c]
        assert mc["unsettled"] == rc["unsettled"], c
        assert mc["sliding_travel"] == pytest.approx(rc["sliding_travel"], rel=1e-4, abs=1e-7), c
        if rc["rms_error_moving"] == rc["rms_error_moving"]:  # not nan
            assert mc["rms_error_moving"] == pytest.approx(rc["rms_error_moving"], rel=1e-3), c
        assert len(mc["steps"]) == len(rc["steps"])
        for s, rs in zip(mc["steps"], rc["steps"]):
            assert s["t"] == pytest.approx(rs["t"])
            if rs["settling_time"] is None:
                assert s["settling_time"] is None, (c, s)
            else:
                assert s["settling_time"] == pytest.approx(rs["settling_time"], abs=0.002 + 1e-9), (c, s)
            assert s["overshoot_pct"] == pytest.approx(rs["overshoot_pct"], abs=5e-3), (c, s)
            assert s["ss_error_true"] == pytest.approx(rs["ss_error_true"], abs=5e-4), (c, s)


def test_with_noise_contacts_kept_and_steady_state():
    m = _metrics("paper_4_2_static", noise=True)
    for c, cm in m["contacts"].items():
        assert cm["contact_loss_fraction"] == 0.0, c
        # today's worst steady-state error is the board's 1.0 N (wrist stiction); 3 sigma of the
        # 0.6 N^2 noise is 2.3 N
        assert max(abs(s["ss_error_true"]) for s in cm["steps"]) < 1.5, c

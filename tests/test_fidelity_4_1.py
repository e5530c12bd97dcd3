"""Why 4.1's steps settle late under the velocity-aided observer (issue 11, README "Fidelity"): measured on the
scene without sensor noise (the plant's friction kept), where the cause is deterministic. A step moves the tool,
the OTHER tip slides over its surface (friction 0.3), and the one wrench cannot resolve that tip's friction from
the stepping tip's normal force exactly (the pair along the line between the tips): during the step the
extracted normal force runs ahead of the true one, so the readings against the contact point's travel look
3-4 % stiffer than the spring (the on-line k_v of the velocity aid learns from those samples), and the steps
end in a tail; without the surface friction neither the bias nor the table steps' tail is there (the board's
steps keep one)."""
import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

from multicontact import fidelity as F
from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics, step_edges
from multicontact.scenario import load_scenario, parse_scenario

VARIANT = F.VARIANTS[-2]  # "... + estimated stiffness in the velocity aid" (q_f = 1e-4)


def _run(surface_friction=True):
    sc0 = load_scenario("paper_4_1")
    d = tomllib.loads(Path(sc0.path).read_text())
    for f in VARIANT[1]:
        f(d)
    for s in d["sensors"].values():
        s["noise_variance"] = s["sliding_variance"] = 0.0
    if not surface_friction:
        for o in d["objects"].values():
            o["friction"] = 0.0
    return run_scenario(parse_scenario(copy.deepcopy(d), sc0.path)).log


@pytest.fixture(scope="module")
def logs():
    return {True: _run(True), False: _run(False)}


def _slopes(L, i):
    """The contact's force against its point's travel along the normal [N/m]: (true, measured) in its own steps'
    first 0.3 s, and (true, measured) in the holds before the wrist moves."""
    t = L["t"]
    x = L["contact_point"][:, i, :] @ L["normal"][int(np.searchsorted(t, 0.5)), i, :]
    tr = np.zeros(len(t), bool)
    for a in step_edges(t, L["f_desired"][:, i]):
        if t[a] < 16.0:
            tr[a:a + int(round(0.3 / (t[1] - t[0])))] = True
    hold = ~tr & (t > 0.5) & (t < 17.0)
    out = []
    for m in (tr, hold):
        A = np.c_[x[m], np.ones(m.sum())]
        out += [np.linalg.lstsq(A, L[k][m, i], rcond=None)[0][0] for k in ("f_true", "f_measured")]
    return out


def test_the_other_tips_friction_biases_the_extracted_stiffness_in_the_steps(logs):
    for i in range(2):
        kt, km, kt_hold, km_hold = _slopes(logs[True], i)
        assert kt == pytest.approx(kt_hold, rel=0.01)  # the contact is a spring (about 5280 N/m): a valid reference
        assert 1.02 <= km / kt <= 1.06, (i, km, kt)     # measured: 1.036 (table), 1.034 (board)
        assert km_hold == pytest.approx(kt_hold, rel=0.01)
        kt0, km0, _, _ = _slopes(logs[False], i)
        assert km0 == pytest.approx(kt0, rel=0.01)      # no surface friction: no bias


def test_without_the_surface_friction_the_table_steps_have_no_tail(logs):
    """Per contact: the table's steps settle in about 0.51 s with the surface friction and 0.27 s without it. The
    board's keep a tail without it (0.39 s with; 1.10, 0.25, 1.13 s without, the cause not investigated), so the
    median of all 8 steps rests on one board step: a rounding-level change of the controller (a first build of the
    dot products over the rows' nonzero columns) once made that step settle at 1.08 s and the median 0.68 s
    instead of 0.28 s."""
    med = {}
    for fr, L in logs.items():
        for name, c in compute_metrics(L)["contacts"].items():
            ts = [s["settling_time_command"] for s in c["steps"]]
            assert all(x is not None for x in ts), (fr, name, ts)
            med[fr, name] = float(np.median(ts))
    assert med[True, "table"] >= 0.40 and med[False, "table"] <= 0.30, med  # measured 0.51 / 0.27 s (seed 1)
    # the board's tail without the surface friction, not explained: this pins the observation (a fix of it
    # would fail here, and should then say what it found)
    assert med[False, "board"] > med[True, "board"], med                    # measured 1.10 / 0.39 s

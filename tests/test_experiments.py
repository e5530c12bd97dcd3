"""Physics of the paper's experiments (short versions)."""
import tomllib
from pathlib import Path

import numpy as np
import pytest

from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics
from multicontact.scenario import parse_scenario

SC = Path(__file__).parents[1] / "python" / "multicontact" / "scenarios"
NOISE_STD = np.sqrt(0.6)


def _scenario(name, exact=False, **over):
    d = tomllib.loads((SC / f"{name}.toml").read_text())
    if exact:  # exact controller model: no unmodelled friction, true stiffness = model, no noise
        d["robot"].update(joint_viscous=False, joint_coulomb=False)
        for o in d["objects"].values():
            o["friction"] = 0.0
        _no_roughness(d, noise=True)
    d.update(over)
    return parse_scenario(d, SC / f"{name}.toml")


def _no_roughness(d, noise=False):
    for s in d["sensors"].values():
        s["sliding_variance"] = 0.0
        if noise:
            s["noise_variance"] = 0.0


def _assert_exact_steps(steps):
    """README: with the exact model every step settles in 0.23 s (measured 0.232-0.236 s: the
    2 % band of the 50 ms smoothed force), no overshoot, inside the strict 2 % band."""
    for s in steps:
        assert s["band_pct"] == pytest.approx(2.0), s  # no noise: no ripple, the strict 2 % band
        assert s["settling_time"] is not None and abs(s["settling_time"] - 0.234) <= 0.004, s
        assert s["overshoot_pct"] < 0.1
        assert abs(s["ss_error_true"]) < 0.01


def test_exact_model_steps_settle_in_designed_time_4_1():
    """Two steps of the table's square (period 4 s) and two of the board's (its square moved
    to 1 s, the table holding its 10 N)."""
    sc = _scenario("paper_4_1", exact=True)
    m = compute_metrics(run_scenario(sc, duration=5.5).log)
    steps = [s for s in m["contacts"]["table"]["steps"] if s["t"] >= 1.0]
    assert len(steps) >= 2
    _assert_exact_steps(steps)
    cmd = {c.name: c.command for c in sc.contacts}
    cmd["table"].start = cmd["table"].stop = 100.0
    cmd["board"].start, cmd["board"].stop = 1.0, 9.0
    m = compute_metrics(run_scenario(sc, duration=4.5).log)
    steps = [s for s in m["contacts"]["board"]["steps"] if s["t"] >= 1.0]
    assert len(steps) >= 2
    _assert_exact_steps(steps)


def test_exact_model_every_contact_settles_4_2_static():
    """Every contact's steps of 4.2 static, shortened: each contact's square has two edges
    (1 s apart) in turn: forearm 1, 2 s; table 3, 4 s; board 5, 6 s."""
    sc = _scenario("paper_4_2_static", exact=True)
    for i, c in enumerate(sc.contacts):
        c.command.start, c.command.stop = 1.0 + 2 * i, 3.0 + 2 * i
    m = compute_metrics(run_scenario(sc, duration=7.0).log)
    for n, c in m["contacts"].items():
        assert len(c["steps"]) == 2 and c["unsettled"] == 0, (n, c["steps"])
        _assert_exact_steps(c["steps"])


@pytest.mark.parametrize("name", ["paper_4_1", "paper_4_2_static", "paper_4_2_moving"])
def test_exact_model_every_step_of_the_full_scenes(name):
    """README: with the exact model every step of every contact settles in 0.232-0.236 s inside the strict
    2 % band, no overshoot (< 0.1 %): the three scenes in full, the moving one too."""
    m = compute_metrics(run_scenario(_scenario(name, exact=True), progress=False).log)
    for n, c in m["contacts"].items():
        assert c["steps"] and c["unsettled"] == 0, (n, c["steps"])
        for st in c["steps"]:
            assert st["band_pct"] == pytest.approx(2.0) and st["overshoot_pct"] < 0.1, (n, st)
            assert 0.232 - 1e-9 <= st["settling_time"] <= 0.236 + 1e-9, (n, st)


def test_4_1_with_friction_and_noise_tracks():
    d = tomllib.loads((SC / "paper_4_1.toml").read_text())
    _no_roughness(d)  # static part: sensor noise only (roughness: motion test)
    L = run_scenario(parse_scenario(d, SC / "paper_4_1.toml"), duration=5.5).log
    m = compute_metrics(L)
    t = L["t"]
    for n, c in m["contacts"].items():
        assert c["contact_loss_fraction"] == 0.0, (n, c["contact_loss_fraction"])  # never loses contact
        for s in c["steps"]:
            assert abs(s["ss_error_measured"]) < 3 * NOISE_STD, (n, s)
    # motion tasks hold: orientation within 0.01 rad, wrist x within 1 mm
    err = np.abs(L["task_error"][t > 0.5])
    assert err[:, :3].max() < 0.01 and err[:, 3].max() < 1e-3
    # on-line variance estimate near the sensor's 0.6 N^2 while the contacts do not slide
    for c in m["contacts"].values():
        assert 0.3 < c["R_not_sliding"] < 2.0


def _assert_tracks(m, L):
    for n, c in m["contacts"].items():
        assert c["contact_loss_fraction"] == 0.0, (n, c["contact_loss_fraction"])  # never loses contact
        assert c["min_true_force"] > 0.5, n
        for s in c["steps"]:
            assert abs(s["ss_error_measured"]) < 3 * NOISE_STD, (n, s)
            assert abs(s["ss_error_true"]) < 3 * NOISE_STD, (n, s)


def test_4_2_static_with_friction_keeps_contact_and_tracks():
    # forearm square 5 -> 15 -> 5 N (edges at 1, 2 s), table step at 3.0 s
    d = tomllib.loads((SC / "paper_4_2_static.toml").read_text())
    d["contacts"][0]["command"]["stop"] = 3.0
    d["contacts"][1]["command"].update(start=3.0, stop=4.0)
    L = run_scenario(parse_scenario(d, SC / "paper_4_2_static.toml"), duration=4.0).log
    m = compute_metrics(L)
    _assert_tracks(m, L)
    err = np.abs(L["task_error"][L["t"] > 0.5])
    assert err[:, 0].max() < 2e-3 and err[:, 1].max() < 1e-3  # forearm point along Z3 [m], joint 4 [rad]


def test_4_2_moving_slides_keeps_contact_and_tracks():
    d = tomllib.loads((SC / "paper_4_2_moving.toml").read_text())
    _no_roughness(d)  # tracking with sensor noise only (roughness: next test)
    L = run_scenario(parse_scenario(d, SC / "paper_4_2_moving.toml"), duration=3.0).log
    assert np.isfinite(L["tau"]).all()
    m = compute_metrics(L)
    _assert_tracks(m, L)
    mov = L["moving"].astype(bool)
    err = np.abs(L["task_error"][mov])
    assert err[:, 0].max() < 2e-3  # forearm contact point held along Z3 within 2 mm
    assert err[:, 1].max() < 5e-3  # joint 4 within 5 mrad of its 0.05 rad sinusoid
    # sliding (relative to the surface, tangential): the tips slide clearly farther than in the
    # static experiment over the same 3 s (there they slide only during the forearm's force steps); the forearm contact point barely moves along the link in either
    # (joint 4 does not move link3)
    d = tomllib.loads((SC / "paper_4_2_static.toml").read_text())
    ms = compute_metrics(run_scenario(parse_scenario(d, SC / "paper_4_2_static.toml"), duration=3.0).log)
    for name in ("table", "board"):
        mv, st = m["contacts"][name], ms["contacts"][name]
        assert mv["sliding_path"] > 1.5 * st["sliding_path"], (name, mv["sliding_path"], st["sliding_path"])
    for mm in (m, ms):
        assert mm["contacts"]["forearm"]["link_travel"] < 2e-3


def test_4_2_moving_roughness_R_follows_and_contacts_kept():
    """4.2 moving with the paper's ~100 N^2 sliding roughness (4.1's value) and 4.1's force
    levels (10 <-> 15 N; at 5 N the 10 N noise std loses contact): the on-line variance estimate
    rises by an order of magnitude once the contacts slide, no divergence, all three contacts
    kept (first 3 s: forearm square + the joint-4 sinusoid ramping up)."""
    d = tomllib.loads((SC / "paper_4_2_moving.toml").read_text())
    for s_ in d["sensors"].values():
        s_["sliding_variance"] = 100.0
    for c in d["contacts"]:
        c["command"].update(low=10.0, value=10.0)
    L = run_scenario(parse_scenario(d, SC / "paper_4_2_moving.toml"), duration=3.0).log
    assert np.isfinite(L["tau"]).all()
    m = compute_metrics(L)
    t = L["t"]
    ref = float(L["sliding_speed_ref"][0])
    static_var = float(L["noise_variance"][0])  # 0.6 N^2: R ~ 0.8 N^2 in 4.2 static (no motion, no slip)
    for j, (n, c) in enumerate(m["contacts"].items()):
        assert c["contact_loss_fraction"] == 0.0, (n, c["contact_loss_fraction"])
        assert c["min_true_force"] > 0.5, (n, c["min_true_force"])
        if n != "forearm":  # the forearm contact barely slides (Y3 travel < 1 mm)
            slide = (t > 1.0) & (L["slip_speed"][:, j] >= 0.5 * ref)  # roughness variance >= 50 N^2
            assert slide.sum() > 25, n
            R_slide = float(np.mean(L["R"][slide, j]))
            assert R_slide > 10 * static_var, (n, R_slide)  # an order of magnitude above static
            assert R_slide > 0.5 * float(np.mean(L["sensing_variance"][slide, j])), n  # follows the model

def _stacked_pivots(ctrl):
    """Normalised Cholesky pivots of [J_c; J_m] A^-1 [J_c; J_m]^T in priority order (contacts
    first): pivot of a row = sin^2 of its angle to all rows before it (metric A^-1)."""
    J = np.vstack([ctrl.Jc, ctrl.Jm])
    M = J @ np.linalg.solve(ctrl.A, J.T)
    s = 1.0 / np.sqrt(np.diag(M))
    C = s[:, None] * M * s[None, :]
    piv = []
    Lc = np.zeros_like(C)
    for k in range(len(C)):
        p = C[k, k] - Lc[k, :k] @ Lc[k, :k]
        piv.append(p)
        Lc[k, k] = np.sqrt(max(p, 1e-300))
        for i in range(k + 1, len(C)):
            Lc[i, k] = (C[i, k] - Lc[i, :k] @ Lc[k, :k]) / Lc[k, k]
    return np.array(piv)


def test_4_2_stacked_problem_well_conditioned():
    """Tool tips off the joint-6 axis (models/puma560.xml): over the joint-4 range the three
    contacts + forearm Z3 + joint 4 stay well conditioned (the old on-axis tip gave pivot 0)."""
    from multicontact.experiment import Experiment
    ex = Experiment(_scenario("paper_4_2_moving"), duration=0.01)
    ctrl = ex.ctrl
    q0, _ = ex.plant.state()
    fd = np.full(3, 5.0)
    worst = []
    for a in np.linspace(-0.2, 0.2, 9):  # covers the +-0.05 rad sinusoid with margin
        q = q0.copy()
        q[3] += a
        ex.plant.data.qpos[:6] = q
        import mujoco
        mujoco.mj_forward(ex.plant.model, ex.plant.data)
        for i, c in enumerate(ex.sc.contacts):
            pl, n, _ = ex.sensing.geometry(i)
            ctrl.set_contact_geometry(c.name, pl, n)
        ctrl.update(q, np.zeros(6), fd, fd)
        assert ctrl.status == 0
        cr, tr = ctrl.contact_report, ctrl.task_report
        assert cr["rank"] == 3 and tr["rank"] == 2 and not cr["regularized"] and not tr["regularized"]
        assert cr["min_pivot"] > 0.1 and tr["min_pivot"] > 0.1, (a, cr, tr)
        worst.append(_stacked_pivots(ctrl).min())
    assert min(worst) > 0.1, worst


def test_4_2_with_the_table_tip_on_the_joint_6_axis_the_task_is_flagged_rank_deficient(tmp_path):
    """README (The tool differs): with the table tip on the joint-6 axis, tool straight down, the wrist cannot
    move either tip along its normal, so joint 4 conflicts with the contacts in the null space: the controller
    flags TASK_RANK_DEFICIENT (task rank 1 of 2), where the shipped tool (tip 0.1 m off the axis) is regular."""
    import multicontact as mc
    from multicontact.experiment import Experiment
    src = (Path(__file__).parents[1] / "python" / "multicontact" / "models" / "puma560.xml").read_text()
    edits = (('fromto="0.01 0 0.045  0.10 0 0.15"', 'fromto="0 0 0.045  0 0 0.15"'),
             ('name="tip_table" class="tool" type="sphere" pos="0.10 0 0.15"',
              'name="tip_table" class="tool" type="sphere" pos="0 0 0.15"'),
             ('<site name="tip_table" pos="0.10 0 0.15"', '<site name="tip_table" pos="0 0 0.15"'))
    for old, new in edits:
        assert src.count(old) == 1, old
        src = src.replace(old, new)
    (tmp_path / "puma_onaxis.xml").write_text(src)
    d = tomllib.loads((SC / "paper_4_2_moving.toml").read_text())
    d["robot"]["model"] = str(tmp_path / "puma_onaxis.xml")
    ex = Experiment(parse_scenario(d, SC / "paper_4_2_moving.toml"), duration=0.01)
    q0, _ = ex.plant.state()
    for i, c in enumerate(ex.sc.contacts):
        pl, n, _ = ex.sensing.geometry(i)
        ex.ctrl.set_contact_geometry(c.name, pl, n)
    fd = np.full(3, 5.0)
    status = ex.ctrl.update(q0, np.zeros(6), fd, fd)
    assert status & mc.Status.TASK_RANK_DEFICIENT, mc.describe_status(status)
    assert ex.ctrl.task_report["rank"] == 1 and ex.ctrl.contact_report["rank"] == 3


def test_4_1_motion_tracks_with_friction_and_roughness():
    """Wrist-x sinusoid (3 cm, 4 s) from 1 s with both forces held at 10 N.  Tolerances: the
    joints' Coulomb friction and the tips' friction are PD disturbances (paper 4.2); at
    wn = 50 rad/s they leave ~1.5 mm / ~3 mrad (8.9 mm / 17 mrad at the old kp 400)."""
    d = tomllib.loads((SC / "paper_4_1.toml").read_text())
    d["tasks"][1]["command"]["start"] = 1.0
    for c in d["contacts"]:
        c["command"] = {"type": "hold", "value": 10.0}
    L = run_scenario(parse_scenario(d, SC / "paper_4_1.toml"), duration=3.5).log
    m = compute_metrics(L)
    mov = L["moving"].astype(bool)
    err = np.abs(L["task_error"][mov])
    assert err[:, 3].max() < 3e-3 and err[:, :3].max() < 6e-3, (err[:, 3].max(), err[:, :3].max())
    for n, c in m["contacts"].items():
        # surface roughness (100 N^2 while sliding): the on-line estimate follows it
        assert c["R_sliding"] > 10 * c["R_not_sliding"], (n, c["R_not_sliding"], c["R_sliding"])
        assert c["contact_loss_fraction"] < 0.03, (n, c["contact_loss_fraction"])
    assert np.isfinite(L["tau"]).all()


def test_inertia_scale_scales_the_controllers_model_only(tmp_path, monkeypatch):
    """robot.inertia_scale: the controller's A(q) (links + rotor armature) is the plant's x the
    factor; the plant keeps the file's; no temporary model file is left behind."""
    import tempfile
    from multicontact.experiment import Experiment
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    base = Experiment(_scenario("paper_4_2_static"), duration=0.01)
    d = tomllib.loads((SC / "paper_4_2_static.toml").read_text())
    d["robot"]["inertia_scale"] = 1.2
    ex = Experiment(parse_scenario(d, SC / "paper_4_2_static.toml"), duration=0.01)
    q, qd = ex.plant.state()
    f = np.full(3, 5.0)
    for e in (base, ex):
        e.ctrl.update(q, qd, f, f)
    # (to 1e-5: the scaled model passes through an MJCF, whose numbers MuJoCo prints to 6-9 digits)
    np.testing.assert_allclose(ex.ctrl.A, 1.2 * base.ctrl.A, rtol=1e-5, atol=1e-12)
    np.testing.assert_array_equal(ex.plant.model.body_mass, base.plant.model.body_mass)
    assert list(tmp_path.iterdir()) == []

"""The campaign / render / plot commands' user errors: one line on stderr, exit status 2; a
diverged run keeps its log and figures up to the divergence."""
import json

import numpy as np
import pytest

from multicontact.cli import main
from test_cli import ROOT, _cli


def _one_line_exit_2(capsys, args, entry=main):
    capsys.readouterr()
    try:
        rc = entry(args)
    except SystemExit as e:  # argparse
        rc = e.code
    err = capsys.readouterr().err
    assert rc == 2, (args, rc, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, (args, err)
    return err


def test_campaign_render_plot_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('scenario = "paper_4_2_static"\n[parameters.x]\npath = "robot.nothing"\nvalues = [1.0]\n')
    notoml = tmp_path / "no.toml"
    notoml.write_text("scenario = [")
    afile = tmp_path / "a_file"
    afile.write_text("x")
    pickled = tmp_path / "objects.npz"
    np.savez(pickled, t=np.array([{"not": "a log"}], dtype=object))
    partial, notlog, older = tmp_path / "partial.npz", tmp_path / "notlog.npz", tmp_path / "older.npz"
    np.savez(partial, t=np.zeros(3), f_desired=np.zeros((3, 1)), f_true=np.zeros((3, 1)), f_measured=np.zeros((3, 1)),
             contact_names=np.array(["c"]))
    np.savez(notlog, x=np.zeros(3))
    n = 3  # the core keys of a run's log (runlog.CORE_KEYS), nothing else
    np.savez(older, t=np.arange(n) * 0.002, q=np.zeros((n, 6)), qd=np.zeros((n, 6)), tau=np.zeros((n, 6)),
             f_desired=np.zeros((n, 1)), f_measured=np.zeros((n, 1)), f_true=np.zeros((n, 1)), contact_names=np.array(["c"]))
    cases = [
        (["campaign", str(tmp_path / "missing.toml")], "not found"),
        (["campaign", str(bad)], "robot.nothing"),
        (["campaign", str(notoml)], "TOML"),
        (["campaign", "paper_4_2_static_robustness", "--workers", "-1"], "--workers"),
        (["campaign", "paper_4_2_static_robustness", "--limit", "0"], "--limit"),
        (["campaign", "paper_4_2_static_robustness", "--format", "xls"], "--format"),
        (["campaign", "paper_4_2_static_robustness", "--report-only", "-o", str(tmp_path / "empty")], "no results"),
        (["campaign", "paper_4_2_static_robustness", "--limit", "1", "--workers", "0", "--quiet", "-o", str(afile)],
         "cannot write"),
        (["render", "paper_4_2_static", "--fps", "0"], "--fps"),
        (["render", "paper_4_2_static", "--duration", "-1"], "--duration"),
        (["render", "nothing_here"], "not found"),
        (["render", "paper_4_1", "--log", str(tmp_path / "missing.npz")], "cannot read the log"),
        (["plot"], "log"),
        (["plot", str(tmp_path / "missing.npz")], "cannot read the log"),
        (["plot", str(pickled)], "not a multicontact log.npz"),
        (["plot", str(partial)], "not a multicontact run's log (no "),  # a log without the core keys
        (["plot", str(older)], "lacks 'R', which this command reads"),  # the core keys, not every figure's
        (["render", "paper_4_1", "--log", str(notlog), "--still", str(tmp_path / "s.png")], "not a multicontact run"),
        (["run", "paper_4_1", "--duration", "0.002", "-o", str(tmp_path / "r"), "--quiet"],
         "rounds to fewer than the two servo cycles"),
        (["design", "--tradeoff", str(afile / "t.png"), "--runs", "1", "--duration", "0.3"], "cannot write"),
    ]
    for args, what in cases:
        err = _one_line_exit_2(capsys, args)
        assert what in err, (args, err)


def test_render_log_of_another_scenario(tmp_path, capsys):
    from multicontact.experiment import run_scenario
    from multicontact.runlog import save_log
    from multicontact.scenario import load_scenario
    save_log(tmp_path / "log.npz", run_scenario(load_scenario("paper_4_2_static"), duration=0.01).log)
    err = _one_line_exit_2(capsys, ["render", "paper_4_1", "--log", str(tmp_path / "log.npz")])
    assert "not of scenario" in err


def test_diverged_run_keeps_log_and_figures(tmp_path):
    """The unstable wrist-x gain of test_cli's divergence test: exit 3, no metrics.json, but the log
    up to the divergence (names from the scenario, diverged_at set) and the figures."""
    text = (ROOT / "python/multicontact/scenarios/paper_4_1.toml").read_text()
    marker = 'axes = [[1.0, 0.0, 0.0]]   # world x\nkp = 2500.0'
    assert marker in text
    p = tmp_path / "unstable.toml"
    p.write_text(text.replace(marker, 'axes = [[1.0, 0.0, 0.0]]   # world x\nkp = 1.0e8'))
    out = tmp_path / "o"
    r = _cli("run", str(p), "--duration", "2", "--quiet", "-o", str(out))
    assert r.returncode == 3 and "diverged" in r.stderr and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert not (out / "metrics.json").exists()
    with np.load(out / "log.npz") as z:
        assert list(z["contact_names"]) == ["table", "board"] and len(z["task_names"]) == 4
        t_div = float(z["diverged_at"])
        assert 0 < t_div < 2 and 0 < len(z["t"]) and z["t"][-1] < t_div and np.isfinite(z["q"]).all()
    assert {f.name for f in (out / "figures").iterdir()} >= {"forces.png", "motion.png", "variance.png"}


def test_friction_id_errors_are_one_line(capsys):
    from multicontact.friction_id import main as fid_main
    for args, what in ((["nosuch"], "not found"), (["g1_hands"], "fixed-base"), (["a", "b"], "unrecognized")):
        assert what in _one_line_exit_2(capsys, args, fid_main), args


def test_render_duration_under_one_servo_cycle(tmp_path, capsys):
    """(after the rendering check: needs offscreen rendering)"""
    from multicontact import render
    try:
        render.check_available()
    except render.RenderUnavailable as e:
        pytest.skip(f"no offscreen rendering here: {e}")
    err = _one_line_exit_2(capsys, ["render", "paper_4_2_static", "--duration", "0.0009", "-o", str(tmp_path / "v.mp4"),
                                    "--quiet"])
    assert "rounds to no servo cycle" in err, err

"""Command line: user errors exit 2 without traceback; run writes log, metrics, figures."""
import json
import os
import subprocess
import sys
from pathlib import Path

import multicontact

ROOT = Path(__file__).parents[1]
# the subprocess imports the same multicontact as this process (installed, or the source
# tree with PYTHONPATH=python in a developer build)
_PKG_PARENT = str(Path(multicontact.__file__).resolve().parents[1])
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (_PKG_PARENT, os.environ.get("PYTHONPATH")) if p),
           MPLBACKEND="Agg")


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "multicontact.cli", *args], capture_output=True, text=True,
                          env=ENV, cwd=cwd or ROOT, timeout=300)


def test_bad_scenario_exit_2(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text((ROOT / "python/multicontact/scenarios/paper_4_1.toml").read_text().replace(
        "stiffness = 6000.0", "stiffness = -1.0", 1))
    r = _cli("run", str(p))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "objects.table.stiffness" in r.stderr and str(p) in r.stderr
    r = _cli("run", str(tmp_path / "missing.toml"))
    assert r.returncode == 2 and "Traceback" not in r.stderr and "not found" in r.stderr


def test_run_writes_outputs(tmp_path):
    r = _cli("run", "paper_4_1", "--duration", "0.4", "-o", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert "real time" in r.stdout
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert m["speed"]["sim_over_wall"] > 0
    assert (tmp_path / "o" / "log.npz").exists()
    assert {f.name for f in (tmp_path / "o" / "figures").iterdir()} >= {"forces.png", "motion.png", "variance.png"}


import pytest  # noqa: E402


def test_diverging_run_exit_3(tmp_path):
    """A deliberately unstable set-up: a wrist-x task gain far beyond what a 500 Hz loop can
    hold (kp h^2 >> 4 for the unit-mass task, eq. 24): the run must end with exit status 3
    and a message, no traceback, and no summary of a blown-up log."""
    text = (ROOT / "python/multicontact/scenarios/paper_4_1.toml").read_text()
    marker = 'axes = [[1.0, 0.0, 0.0]]   # world x\nkp = 2500.0'
    assert marker in text
    p = tmp_path / "unstable.toml"
    p.write_text(text.replace(marker, 'axes = [[1.0, 0.0, 0.0]]   # world x\nkp = 1.0e8'))
    r = _cli("run", str(p), "--duration", "2", "--no-figures", "--quiet", "-o", str(tmp_path / "o"))
    assert r.returncode == 3, (r.returncode, r.stderr[-2000:])
    assert "diverged" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o" / "metrics.json").exists()


def test_bad_duration_and_output_exit_2(tmp_path):
    for dur in ("-1", "nan"):
        for cmd in ("run", "reproduce"):
            args = [cmd, "paper_4_1"] if cmd == "run" else [cmd]
            r = _cli(*args, "--duration", dur, "--quiet", "-o", str(tmp_path / "o"))
            assert r.returncode == 2 and "Traceback" not in r.stderr and "duration" in r.stderr, (cmd, dur, r.stderr)
    f = tmp_path / "a_file"
    f.write_text("x")
    r = _cli("run", "paper_4_1", "--duration", "0.02", "--quiet", "--no-figures", "-o", str(f))
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_list_validate_version(tmp_path):
    r = _cli("list")
    assert r.returncode == 0, r.stderr
    for name in ("paper_4_1", "paper_4_2_static", "paper_4_2_moving"):
        assert name in r.stdout
    assert "forearm object + table + board" in r.stdout  # the one-line description
    r = _cli("validate", "paper_4_2_static.toml")
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr
    p = tmp_path / "bad.toml"
    p.write_text((ROOT / "python/multicontact/scenarios/paper_4_2_static.toml").read_text().replace(
        'site = "wrist_ft"', 'site = "wrist"', 1))
    r = _cli("validate", str(p))
    assert r.returncode == 2 and "Traceback" not in r.stderr and "sensors.wrist.site" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = _cli("--version")
    assert r.returncode == 0 and multicontact.__version__ in r.stdout


def test_own_robot_scenario_in_a_folder_of_its_own(tmp_path):
    """The README's "Simulate your own robot" example: a robot file and a scenario beside it,
    copied to a folder of the user's, run through the command line."""
    import shutil
    for f in ("arm.xml", "scenario.toml"):
        shutil.copy(ROOT / "examples" / "own_robot" / f, tmp_path / f)
    r = _cli("run", "scenario", "--quiet", "-o", str(tmp_path / "out"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())
    tip = m["contacts"]["tip"]
    assert tip["contact_loss_fraction"] == 0.0 and len(tip["steps"]) == 3
    assert all(abs(s["ss_error_true"]) < 0.5 for s in tip["steps"])
    assert m["tasks"]["tip_x[0]"]["max_error"] < 2e-3
    assert {f.name for f in (tmp_path / "out" / "figures").iterdir()} >= {"forces.png", "variance.png"}


def test_the_readme_shows_the_example_scenario_as_it_is():
    """The README's "Simulate your own robot" shows examples/own_robot/scenario.toml, the file the test above runs."""
    text = (ROOT / "README.md").read_text()
    head = "`scenario.toml`:\n\n```toml\n"
    i = text.index(head) + len(head)
    assert text[i:text.index("```", i)] == (ROOT / "examples" / "own_robot" / "scenario.toml").read_text()


def test_design_and_output_errors_are_one_line(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    for args in (["design", "--runs", "0"], ["design", "--noise", "-1"], ["design", "--duration", "-1"],
                 ["design", "--window", "x"], ["frob"], ["run"], ["reproduce", "-o", str(f)]):
        r = _cli(*args)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)


def test_run_prints_metrics_and_warns_strict_exits_4(tmp_path):
    """A crafted contact-loss run: the table commanded to 0 N lets go of it."""
    text = (ROOT / "python/multicontact/scenarios/paper_4_2_static.toml").read_text()
    old = 'command = { type = "square", low = 5.0, high = 15.0, period = 2.0, start = 5.0, stop = 9.0, value = 5.0 }'
    assert old in text
    p = tmp_path / "loss.toml"
    p.write_text(text.replace(old, 'command = { type = "hold", value = 0.0 }'))
    args = ("run", str(p), "--quiet", "--no-figures", "--duration", "1.5", "-o", str(tmp_path / "o"))
    r = _cli(*args)
    assert r.returncode == 0, r.stderr
    assert "loss [%]" in r.stdout and "warning: contact 'table' lost in 100.00 %" in r.stdout
    assert "warning: contact 'forearm'" not in r.stdout.replace("did not settle", "")  # the others keep contact
    assert "(log.npz, metrics.json)" in r.stdout and not (tmp_path / "o" / "figures").exists()  # --no-figures
    r = _cli(*args, "--strict")
    assert r.returncode == 4 and "Traceback" not in r.stderr


def test_progress_into_a_file_is_lines_not_one_redrawn_line(tmp_path):
    r = _cli("run", "paper_4_2_static", "--duration", "0.5", "--no-figures", "-o", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("paper_4_2_static:")]
    assert 5 <= len(lines) <= 11 and lines[-1].split()[1] == "100.0"


def test_run_pairs_the_life_cycle_events(tmp_path):
    """`multicontact run` of a scene with a loss (lose_contact) reads the other contact's change
    also against the run without the event's cause (counterfactual.py): metrics.json and the
    printed line carry both; the paired one differs from the unpaired (the noise ripple cancels)."""
    r = _cli("run", "lose_contact", "--no-figures", "-o", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    (loss,) = m["lifecycle"]["board"]["losses"]
    assert set(loss["others_paired"]) == {"table"} and loss["others_paired_before"]["table"] < 0.05
    assert loss["others_paired"]["table"] != loss["others"]["table"]
    assert "lost at" in r.stdout and "paired with the run without it" in r.stdout


def test_scene_errors_are_one_line(tmp_path):
    """Scene files MuJoCo or the estimators refuse: one line naming the file and the key, exit 2 (an audit found
    tracebacks): a box on the robot against a box object (no estimator for that pair), a capsule whose two ends
    coincide (MuJoCo's compile error, two lines of its own), a robot file MuJoCo cannot parse (a multi-line
    message)."""
    import shutil
    src = (ROOT / "examples" / "own_robot" / "scenario.toml").read_text()
    sphere = 'type = "sphere"\npos = [0.17, 0.0, 0.0]       # in the link frame\nradius = 0.02'
    assert sphere in src
    cases = {"box": (src.replace(sphere, 'type = "box"\npos = [0.17, 0.0, 0.0]\nhalf_sizes = [0.02, 0.02, 0.02]'),
                     "[contacts[0]] contact 'tip', geometry 'tip' on object 'table': no contact estimator for a robot "
                     "box against an object box"),
             "capsule": (src.replace(sphere, 'type = "capsule"\nfromto = [0.17, 0, 0, 0.17, 0, 0]\nradius = 0.02'),
                         "[geometry] MuJoCo cannot compile the scene: Error: fromto points too close in geom"),
             "xml": (src, "[robot.model] MuJoCo cannot load")}
    for name, (text, want) in cases.items():
        d = tmp_path / name
        d.mkdir()
        shutil.copy(ROOT / "examples" / "own_robot" / "arm.xml", d / "arm.xml")
        if name == "xml":
            (d / "arm.xml").write_text('<mujoco><worldbody><body name="a"><geom size="0.1" size="0.2"/></body>'
                                       '</worldbody></mujoco>')
        (d / "scenario.toml").write_text(text)
        r = _cli("validate", str(d / "scenario.toml"))
        assert r.returncode == 2, (name, r.returncode, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, (name, r.stderr)
        assert want in r.stderr and str(d / "scenario.toml") in r.stderr, (name, r.stderr)

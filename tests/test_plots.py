"""Figures from a log: step views (designed response, band, settling instant, coupling), units
and titles of the motion figure, the paper's sign convention, the log's documentation."""
from pathlib import Path

import numpy as np
import pytest

from multicontact import plots
from multicontact.runlog import LOG_KEYS, META_KEYS, RUN_KEYS, annotate, load_log, reference_markdown, save_log

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def log42():
    from multicontact.experiment import run_scenario
    from multicontact.scenario import load_scenario
    sc = load_scenario("paper_4_2_static")
    return sc, annotate(run_scenario(sc, duration=1.6).log, sc)


def test_log_has_the_documented_keys(log42):
    sc, L = log42
    assert set(L) == set(RUN_KEYS) | set(META_KEYS)
    assert list(L["task_types"]) == ["point", "joint"] and list(L["controller"]) == ["aob"] * 3
    assert len({k for k, *_ in LOG_KEYS}) == len(LOG_KEYS)


def test_log_reference_is_current():
    assert (ROOT / "docs" / "log_reference.md").read_text() == reference_markdown(), \
        "regenerate: python -m multicontact.runlog --reference > docs/log_reference.md"


def test_designed_response_is_the_design():
    h = 0.002
    y = plots.designed_step_response("aob", 0.23, h, 6000.0, 600)
    t = np.arange(600) * h
    outside = np.nonzero(np.abs(y - 1.0) > 0.02)[0]
    assert 0.22 <= t[outside[-1] + 1] <= 0.25 and y.max() < 1.0 + 1e-9  # 2 % settling at the design, no overshoot
    assert abs(y[-1] - 1.0) < 1e-6
    yp = plots.designed_step_response("pi", 0.23, h, 6000.0, 600)
    assert abs(yp[-1] - 1.0) < 0.02


def test_step_view_and_figures_from_a_saved_log(log42, tmp_path):
    sc, L = log42
    save_log(tmp_path / "log.npz", L)
    L2 = load_log(tmp_path / "log.npz")
    files = plots.make_figures(L2, tmp_path / "fig", title=sc.name)
    names = {f.name for f in files}
    assert names == {"forces.png", "motion.png", "variance.png", "steps_forearm.png"}  # one step in 1.6 s
    assert all(f.stat().st_size > 10000 for f in files)
    assert "orientation" not in plots.motion_title(L2, sc.name)  # 4.2 has no orientation task
    assert "point" in plots.motion_title(L2, sc.name) and "joint" in plots.motion_title(L2, sc.name)
    assert plots.row_label(L2, 0).endswith("[m]") and plots.row_label(L2, 1).endswith("[rad]")
    files = plots.step_view_figures(L2, tmp_path / "fig", sc.name, paper_signs=True)
    assert [f.name for f in files] == ["steps_forearm.png"]


def test_plot_cli_and_its_errors(log42, tmp_path, capsys):
    from multicontact.cli import main
    sc, L = log42
    save_log(tmp_path / "log.npz", L)
    assert main(["plot", str(tmp_path), "--paper-signs"]) == 0
    assert (tmp_path / "figures" / "steps_forearm.png").exists()
    (tmp_path / "not_a_log.npz").write_text("x")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    for args in (["plot", str(tmp_path / "missing.npz")], ["plot", str(tmp_path / "not_a_log.npz")],
                 ["plot", str(tmp_path / "other.npz")]):
        capsys.readouterr()
        assert main(args) == 2, args
        err = capsys.readouterr().err
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, (args, err)


def test_lifecycle_figure_for_a_managed_contact(tmp_path):
    """A log with a contact under a life cycle (make_contact, through its touch) gets
    lifecycle.png beside the others; a paper scene (no life cycle, no limits) does not."""
    from multicontact.experiment import run_scenario
    from multicontact.scenario import load_scenario
    sc = load_scenario("make_contact")
    L = annotate(run_scenario(sc, duration=2.0).log, sc)
    assert (np.asarray(L["contact_phase"])[:, 0] >= 0).any()
    files = plots.make_figures(L, tmp_path / "fig", title=sc.name, steps=False)
    life = [f for f in files if f.name == "lifecycle.png"]
    assert len(life) == 1 and life[0].stat().st_size > 10000

"""Campaigns: parameter paths, sampling, the runner in-process and on a Dask LocalCluster (same
rows), resuming a partial table, the report's files, the shipped campaign."""
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from multicontact.campaign import (CampaignError, ResultsTable, apply_parameter, have_pyarrow, load_campaign,
                                   resolve, run_campaign, Parameter, table_path)
from multicontact.scenario import SCENARIO_DIR, parse_scenario

SCEN = SCENARIO_DIR / "paper_4_2_static.toml"

TINY = f'''
name = "tiny"
scenario = "{SCEN}"
duration = 0.3
seeds = [1]
sampling = "grid"

[parameters.stiffness_ratio]
path = "objects.*.stiffness"
op = "scale"
values = [0.5, 2.0]

[parameters.noise_variance]
path = "sensors.*.noise_variance"
values = [0.3, 3.0]

[parameters.step_start]            # the forearm's first force step at 0.1 s, inside the 0.3 s runs
path = "contacts.0.command.start"
values = [0.1]
'''

#: columns that must agree between two runs of the same campaign (wall time excluded)
SAME = ("run_id", "point", "seed", "stiffness_ratio", "noise_variance", "status", "steps", "overshoot_max",
        "ss_error_max", "coupling_max", "task_error_max", "forearm.overshoot_max", "table.ss_error_max")


def _tiny(tmp_path, text=TINY):
    p = tmp_path / "tiny.toml"
    p.write_text(text)
    return load_campaign(p)


def _same(a, b):
    for k in SAME:
        x, y = a.get(k), b.get(k)
        if isinstance(x, float) and math.isnan(x):
            assert isinstance(y, float) and math.isnan(y), k
        else:
            assert x == y, (k, x, y)


def test_paths_wildcards_defaults_and_directions():
    import tomllib
    data = tomllib.loads(SCEN.read_text())
    rng = np.random.default_rng(0)
    n = apply_parameter(data, Parameter("k", "objects.*.stiffness", op="scale"), 0.5, rng)
    assert n == 3 and data["objects"]["board"]["stiffness"] == 1500.0
    # a key the file omits: scaled from the schema's default, created under a missing table
    assert apply_parameter(data, Parameter("f", "robot.friction_scale", op="scale"), 1.5, rng) == 1
    assert data["robot"]["friction_scale"] == 1.5
    apply_parameter(data, Parameter("e", "geometry.*.model_error", direction="random"), 0.004, rng)
    errs = [np.asarray(g["model_error"]) for g in data["geometry"].values()]
    assert all(abs(np.linalg.norm(e) - 0.004) < 1e-12 for e in errs) and not np.allclose(errs[0], errs[1])
    apply_parameter(data, Parameter("d", "timing.delay_steps", integer=True), 2, rng)
    sc = parse_scenario(data, SCEN)  # every value validated
    assert sc.timing.delay_steps == 2 and sc.objects["table"].stiffness == 3000.0
    assert np.allclose(sc.geometry["forearm"].model_error, errs[2])
    assert len(resolve(data, "contacts.*.model_stiffness")) == 3
    # a fixed object has no stiffness: a wildcard leaves it alone
    data["objects"]["wall"] = {"type": "box", "half_sizes": [0.1, 0.1, 0.1], "pos": [2.0, 0.0, 0.0]}
    assert apply_parameter(data, Parameter("k", "objects.*.stiffness", op="scale"), 2.0, rng) == 3
    assert "stiffness" not in data["objects"]["wall"]


def test_campaign_file_errors(tmp_path):
    for bad, key in ((TINY.replace('path = "objects.*.stiffness"', 'path = "objects.*.stifness"'), "parameters"),
                     (TINY.replace("seeds = [1]", "seeds = [1]\nfrob = 2"), "frob"),
                     (TINY.replace('sampling = "grid"', 'sampling = "lhs"'), "samples"),
                     (TINY.replace('path = "objects.*.stiffness"', 'path = "nothing.*.stiffness"'), "path"),
                     (TINY.replace("values = [0.3, 3.0]", "values = [-1.0, 3.0]"), "parameters")):
        with pytest.raises(CampaignError) as e:
            _tiny(tmp_path, bad)
        assert key in str(e.value)
    with pytest.raises(CampaignError, match="not found"):
        load_campaign(tmp_path / "missing.toml")


def test_shipped_campaign_sampling():
    c = load_campaign("paper_4_2_static_robustness")
    runs = c.runs()
    assert len(runs) == 10000 and len(c.parameters) == 6
    P = {p.name: np.array([r["params"][p.name] for r in runs]) for p in c.parameters}
    assert set(np.unique(P["delay_steps"])) == {0, 1, 2, 3}
    for name, (lo, hi) in (("stiffness_ratio", (0.25, 4.0)), ("noise_variance", (0.1, 10.0)),
                           ("inertia_scale", (0.8, 1.2)), ("friction_scale", (0.0, 1.5)),
                           ("contact_point_error", (0.0, 0.005))):
        assert lo <= P[name].min() and P[name].max() <= hi, name
        # Latin hypercube: every tenth of the range holds a tenth of the points
        u = (np.log(P[name] / lo) / np.log(hi / lo)) if name in ("stiffness_ratio", "noise_variance") else \
            (P[name] - lo) / (hi - lo)
        assert np.all(np.bincount((u * 10).astype(int).clip(0, 9), minlength=10) == 1000), name
    sc = c.scenario(runs[7])
    assert sc.seed == 2 and sc.timing.delay_steps == int(P["delay_steps"][7])
    assert np.isclose(sc.objects["board"].stiffness, 3000.0 * P["stiffness_ratio"][7])


def test_runner_in_process_and_on_dask_agree(tmp_path):
    pytest.importorskip("distributed")
    camp = _tiny(tmp_path)
    a = run_campaign(camp, tmp_path / "a", workers=0, progress=False, report=False, fmt="csv")
    b = run_campaign(camp, tmp_path / "b", workers=2, progress=False, fmt="parquet" if have_pyarrow() else "csv")
    assert a["new"] == b["new"] == 4 and len(a["rows"]) == len(b["rows"]) == 4
    for x, y in zip(a["rows"], b["rows"]):
        _same(x, y)
        assert x["status"] == "ok" and x["steps"] == 1  # the forearm's step at 0.1 s
    assert len({r["forearm.overshoot_max"] for r in a["rows"]}) == 4  # the parameters change the runs
    # the table read back is what was run
    t = ResultsTable(b["table"], camp)
    for r in b["rows"]:
        _same(t.rows[r["run_id"]], r)
    # the report: markdown and one PNG per metric, non-empty
    out = tmp_path / "b"
    assert b["report"] == out / "report.md" and "success" in b["report"].read_text()
    pngs = sorted(out.glob("*.png"))
    assert {p.name for p in pngs} >= {"heatmap_success.png", "heatmap_diverged.png", "heatmap_settling_median.png",
                                      "heatmap_overshoot_max.png", "heatmap_ss_error_max.png", "marginals.png"}
    assert all(p.stat().st_size > 1000 for p in pngs)


def test_resume_runs_only_the_missing_rows(tmp_path):
    camp = _tiny(tmp_path)
    out = tmp_path / "r"
    out.mkdir()
    # an interrupted campaign: runs 0 and 2 done (marked, to see that they are kept, not re-run)
    part = ResultsTable(table_path(out, "csv"), camp)
    for rid in (0, 2):
        run = camp.runs()[rid]
        part.add({"run_id": rid, "point": run["point"], "seed": run["seed"], **run["params"], "status": "ok",
                  "message": "from before", "wall_s": -1.0})
    part.write()
    res = run_campaign(camp, out, workers=0, progress=False, report=False)
    assert res["new"] == 2 and res["skipped"] == 2 and res["table"].suffix == ".csv"
    rows = {r["run_id"]: r for r in res["rows"]}
    assert sorted(rows) == [0, 1, 2, 3]
    assert rows[0]["message"] == rows[2]["message"] == "from before" and rows[0]["wall_s"] == -1.0
    assert rows[1]["wall_s"] > 0 and rows[3]["status"] == "ok"
    again = run_campaign(camp, out, workers=0, progress=False, report=False)
    assert again["new"] == 0 and again["skipped"] == 4
    # a table of another campaign is refused, not mixed
    other = _tiny(tmp_path, TINY.replace("values = [0.3, 3.0]", "values = [0.4, 3.0]"))
    with pytest.raises(CampaignError, match="does not match"):
        run_campaign(other, out, workers=0, progress=False, report=False)


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_table_round_trip_with_failed_rows(tmp_path, fmt):
    if fmt == "parquet" and not have_pyarrow():
        pytest.skip("pyarrow not installed")
    camp = _tiny(tmp_path)
    runs = camp.runs()
    t = ResultsTable(table_path(tmp_path, fmt), camp)
    t.add({"run_id": 0, "point": 0, "seed": 1, **runs[0]["params"], "status": "diverged", "message": "at 0.1 s"})
    t.add({"run_id": 1, "point": 1, "seed": 1, **runs[1]["params"], "status": "ok", "steps": 1,
           "forearm.unsettled": 1, "overshoot_max": 3.5})
    t.write()
    back = ResultsTable(t.path, camp).rows
    assert back[0]["status"] == "diverged" and back[0]["forearm.unsettled"] is None
    assert math.isnan(back[0]["overshoot_max"]) and back[1]["forearm.unsettled"] == 1
    assert back[1]["overshoot_max"] == 3.5 and back[1]["steps"] == 1


def test_table_is_rewritten_during_the_campaign(tmp_path, monkeypatch):
    """README: the results table is rewritten while the campaign runs (every flush_every, 2 s by
    default), so that an interruption loses at most that much: with flush_every = 0 after every
    run, with a huge one only at the end."""
    camp = _tiny(tmp_path)
    writes = []
    real = ResultsTable.write

    def spy(self):
        writes.append(len(self.rows))
        return real(self)
    monkeypatch.setattr(ResultsTable, "write", spy)
    run_campaign(camp, tmp_path / "a", workers=0, progress=False, report=False, fmt="csv", flush_every=0.0)
    assert writes[:4] == [1, 2, 3, 4]
    writes.clear()
    run_campaign(camp, tmp_path / "b", workers=0, progress=False, report=False, fmt="csv", flush_every=1e9)
    assert writes == [4]
    import inspect
    assert inspect.signature(run_campaign).parameters["flush_every"].default == 2.0


def test_random_sampling_is_seeded_in_range_and_not_stratified(tmp_path):
    """sampling = "random": `samples` independent uniform points (log-uniform with log = true, a uniform
    choice of `values`), the same for the same sampling_seed and others for another; unlike "lhs" the
    tenths of a range do not each hold a tenth of the points."""
    text = TINY.replace('sampling = "grid"', 'sampling = "random"\nsamples = 400\nsampling_seed = 3').replace(
        "values = [0.5, 2.0]", "range = [0.25, 4.0]\nlog = true").replace("values = [0.3, 3.0]", "range = [0.1, 10.0]")
    a, b = _tiny(tmp_path, text), _tiny(tmp_path, text.replace("sampling_seed = 3", "sampling_seed = 4"))
    pa, pb = a.points(), b.points()
    assert len(pa) == 400 and pa == _tiny(tmp_path, text).points() and pa != pb
    k = np.array([p["stiffness_ratio"] for p in pa])
    v = np.array([p["noise_variance"] for p in pa])
    assert 0.25 <= k.min() and k.max() <= 4.0 and 0.1 <= v.min() and v.max() <= 10.0
    u = np.log(k / 0.25) / np.log(16.0)  # log-uniform: uniform in log k; median near the geometric mean 1.0
    assert abs(np.median(k) - 1.0) < 0.2 and abs(u.mean() - 0.5) < 0.05
    assert abs(np.median(v) - 5.05) < 1.0  # linear: the median near the range's middle
    assert {p["step_start"] for p in pa} == {0.1}
    counts = np.bincount((u * 10).astype(int), minlength=10)
    assert not np.all(counts == 40)  # random, not a Latin hypercube
    lhs = _tiny(tmp_path, text.replace('sampling = "random"', 'sampling = "lhs"')).points()
    ul = np.log(np.array([p["stiffness_ratio"] for p in lhs]) / 0.25) / np.log(16.0)
    assert np.all(np.bincount((ul * 10).astype(int), minlength=10) == 40)
    assert len(a.runs()) == 400  # times one seed


def test_runner_on_an_existing_scheduler(tmp_path, monkeypatch):
    """--scheduler ADDRESS: the runs go to that cluster (not a new LocalCluster), with the same rows as in
    this process; an address nobody listens on is a CampaignError naming --scheduler."""
    distributed = pytest.importorskip("distributed")
    camp = _tiny(tmp_path)
    ref = run_campaign(camp, tmp_path / "ref", workers=0, progress=False, report=False, fmt="csv")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        res = run_campaign(camp, tmp_path / "s", scheduler=cl.scheduler_address, progress=False, report=False,
                           fmt="csv")
        seen = {str(e[0]) for e in cl.scheduler.transition_log}  # the scheduler runs in this process
    assert {f"tiny-run-{i}" for i in range(4)} <= seen
    assert res["new"] == 4
    for x, y in zip(sorted(ref["rows"], key=lambda r: r["run_id"]), sorted(res["rows"], key=lambda r: r["run_id"])):
        _same(x, y)
    import multicontact.campaign as C
    monkeypatch.setattr(C, "CONNECT_TIMEOUT", 1.0)  # (10 s by default)
    with pytest.raises(CampaignError, match="--scheduler.*cannot connect"):
        run_campaign(camp, tmp_path / "x", scheduler="tcp://127.0.0.1:9", progress=False, report=False, fmt="csv")

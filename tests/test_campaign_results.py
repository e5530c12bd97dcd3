"""The README's campaign results: the shipped campaign's first 600 points, whose table is
docs/data/campaign_4_2_static_600.csv. The figures the README quotes are computed here from that
table (with the report's own success rule and bins), and a sample of its rows is re-run with today's
code: a change that moves them fails here, and the table is regenerated with
`multicontact campaign paper_4_2_static_robustness --limit 600 --format csv -o DIR` (DIR/results.csv)."""
import math
from pathlib import Path

import numpy as np
import pytest

from multicontact.campaign import ResultsTable, load_campaign, run_one
from multicontact.campaign_report import _bins, success

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "docs" / "data" / "campaign_4_2_static_600.csv"
#: columns that are the run's outcome (not its timing)
SKIP = {"wall_s", "cpu_s", "message"}


@pytest.fixture(scope="module")
def table():
    camp = load_campaign("paper_4_2_static_robustness")
    assert TABLE.is_file(), f"{TABLE} is missing (committed? .gitignore ignores results/)"
    rows = ResultsTable(TABLE, camp).rows
    return camp, [rows[i] for i in sorted(rows)]


def _col(rows, k):
    return np.array([math.nan if r.get(k) is None else float(r[k]) for r in rows])


def _readme_paragraph():
    text = (ROOT / "README.md").read_text()
    i = text.index("Its first 600 points")
    return " ".join(text[i:text.index("Success rate over every pair of parameters", i)].split())


def test_the_readme_campaign_figures_are_the_tables(table):
    camp, rows = table
    assert [r["run_id"] for r in rows] == list(range(600))
    crit = camp.report
    ok = np.array([success(r, crit) for r in rows])
    par = {p.name: p for p in camp.parameters}
    text = _readme_paragraph()
    diverged = [r for r in rows if r["status"] == "diverged"]
    assert [r["run_id"] for r in diverged] == [476] and round(diverged[0]["diverged_at"], 1) == 8.4
    assert "run 476, diverged at 8.4 s" in text
    # the runs that lose their contact for more than half of the run (a diverged run's loss counts
    # as total): the delays and mounts named
    lost = (_col(rows, "contact_loss_max") > 0.5) | np.array([x["status"] == "diverged" for x in rows])
    d, k = _col(rows, "delay_steps")[lost], _col(rows, "stiffness_ratio")[lost]
    assert lost.sum() == 20 and set(d) == {2.0, 3.0} and round(k.min(), 1) == 2.8 and round(k.max(), 1) == 3.9
    assert "20 runs, all with 2-3 periods of delay and the mounts 2.8-3.9x" in text and "19 of them in a limit cycle" in text
    assert f"{np.nanmax(_col(rows, 'overshoot_max')[lost]) / 100:.1f}" == "59.9" and "up to 59.9x the step" in text
    assert f"{100 * ok.mean():.1f} %" == "24.8 %" and "24.8 % succeed" in text

    def by_bin(name):
        idx, labels, _ = _bins(par[name], _col(rows, name))
        return [100 * ok[idx == b].mean() for b in range(len(labels))], idx
    noise, _ = by_bin("noise_variance")  # bins 0.1-0.215, 0.215-0.464, 0.464-1, then three above 1 N^2
    assert [round(x) for x in noise[:3]] == [67, 60, 22] and max(noise[3:]) <= 1.0
    assert "67 % succeed at 0.1-0.2 N^2, 60 % at 0.2-0.5, 22 % at 0.5-1, at most 1 % above 1 N^2" in text
    delay, _ = by_bin("delay_steps")  # 0, 1, 2, 3 periods
    assert 30 <= min(delay[:2]) and max(delay[:2]) <= 35.5 and 16 <= min(delay[2:]) and max(delay[2:]) <= 20.5
    assert "(16-20 % against 30-35 %)" in text
    _, fi = by_bin("friction_scale")  # six bins of 0.25 over 0-1.5: the last two above 1x
    ss = _col(rows, "ss_error_max")
    med = [np.nanmedian(ss[fi == b]) for b in range(6)]
    assert all(1.4 <= m < 1.55 for m in med[4:]) and max(med[:4]) < 0.85 and "(1.4-1.5 N)" in text
    stiff, _ = by_bin("stiffness_ratio")  # the last bin 2.52-4x
    assert round(stiff[-1]) == 10 and "the mounts 2.5-4x the model's leave 10 %" in text


def test_a_sample_of_the_table_is_todays(table):
    """Every 25th run, the three that earlier builds saw diverge (40, 475, 336: now limit cycles) and the one
    that diverges now (476), re-run: the same status and every metric to rounding."""
    camp, rows = table
    runs = camp.runs()
    for rid in sorted(set(range(0, 600, 25)) | {40, 336, 475, 476}):
        ref, now = rows[rid], run_one(camp, runs[rid])
        assert now["status"] == ref["status"], rid
        for key, v in now.items():
            if key in SKIP:
                continue
            r = ref.get(key)
            if isinstance(v, float) and (r is None or math.isnan(v)):
                assert r is None or math.isnan(r), (rid, key, v, r)
            elif isinstance(v, float):
                assert v == pytest.approx(r, rel=1e-9, abs=1e-12), (rid, key, v, r)
            else:
                assert v == r, (rid, key, v, r)

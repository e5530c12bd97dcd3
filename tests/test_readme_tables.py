"""The README's results tables are what the code gives today: the condensed table of the paper's
three experiments is summary.paper_table of `multicontact reproduce`'s runs (seeded: the same numbers
on this machine), the same text as results/summary.md's; a change of the physics, the controller or
the metric that moves a number fails here until the README is regenerated (`multicontact reproduce`,
then copy results/summary.md's first table)."""
from pathlib import Path

import pytest

from multicontact.experiment import run_scenario
from multicontact.metrics import compute_metrics
from multicontact.runlog import annotate
from multicontact.scenario import load_scenario
from multicontact.summary import PAPER_EXPERIMENTS, paper_table

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture(scope="module")
def paper_metrics():
    out = {}
    for name in PAPER_EXPERIMENTS:  # 0.4-0.7 s wall each
        sc = load_scenario(name)
        out[name] = compute_metrics(annotate(run_scenario(sc, progress=False).log, sc))
    return out


def test_the_readme_paper_table_is_todays(paper_metrics):
    table = paper_table(paper_metrics)
    assert table.count("\n") == 2 + 8  # header, rule, 2 + 3 + 3 contacts
    text = README.read_text()
    if table not in text:
        want = "\n".join(table.splitlines()[2:])
        have = "\n".join(l for l in text.splitlines() if l.startswith(("| 4.1 |", "| 4.2 static |", "| 4.2 moving |")))
        pytest.fail(f"README's paper table is stale; today:\n{want}\nREADME:\n{have}")

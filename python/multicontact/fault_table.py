"""The README's fault table (issue 10): the fault campaign `paper_4_2_static_faults` with issue 10's
protections on ("after": the shipped file) and off ("before": the same file without the six [set] keys that
turn them on), one row per case, both on today's code.

    python -m multicontact.fault_table [--workers N]

runs the two campaigns (72 runs on Dask, about 20 s on 2 cores; ``--workers 0``: in this process) and
prints the table's rows; ``tests/test_readme_tables.py`` checks the README's against them.  Outcome: the
paired reading of multicontact.metrics.fault_metrics (recovered: within 1 N of the case without its faults,
1 s after they end), "safe stop" when one was reported, "(unpaired: ...)" where the unpaired reading
disagrees, and, with the protections, "(lost, made again)" where CONTACT_LOST was set and no safe stop
followed (a lost contact is held and approached again; an approach that finds no surface within its
approach_timeout ends in the safe stop).
"""
from __future__ import annotations

import argparse
import copy
import math
import sys
import tempfile
from pathlib import Path

from multicontact.campaign import Campaign, load_campaign, run_campaign

CAMPAIGN = "paper_4_2_static_faults"
# the campaign's [set] keys that turn issue 10's protections on (the "before" column is the file without them)
PROTECTIONS = ("robot.torque_limits", "contacts.*.lifecycle", "contacts.*.approach_speed",
               "contacts.*.approach_gain", "contacts.*.loss_fraction", "contacts.*.approach_timeout")
HEADER = ("| case | before: max abs tau [N m] | before: OK cycles beyond limits | before: outcome | after: max abs "
          "tau [N m] | after: OK cycles beyond limits | after: outcome | after: excess [N] |")


def without_protections(campaign: Campaign) -> Campaign:
    """The campaign without issue 10's protections (KeyError if one of the keys is not in its [set])."""
    c = copy.deepcopy(campaign)
    for k in PROTECTIONS:
        c.base.pop(k)
    c.name = campaign.name + "_before"
    return c


def _num(r: dict, k: str) -> float:
    v = r.get(k)
    return float(v) if v is not None else math.nan


def outcome(r: dict, lifecycle: bool) -> str:
    """One run's outcome cell (see the module's docstring)."""
    if r.get("case") == "none":
        return "reference"
    if _num(r, "safe_stop") == 1.0:
        return "safe stop"
    paired = _num(r, "paired_after")
    if math.isnan(paired):
        return "no fault end"
    yes = {1.0: "yes", 0.0: "no"}
    rec, unp = _num(r, "recovered"), _num(r, "recovered_unpaired")
    s = ("recovered" if rec == 1.0 else "**not recovered**") + f", {paired:.2f} N"
    if unp != rec:
        s += f" (unpaired: {yes.get(unp, '-')})"
    if lifecycle and "CONTACT_LOST" in (r.get("status_seen") or ""):
        s += " (lost, made again)"
    return s


def rows(before: list[dict], after: list[dict]) -> list[str]:
    """The table's rows, in the campaign's order of cases (``after``'s)."""
    by_case = {r["case"]: r for r in before}
    out = []
    for a in after:
        b = by_case[a["case"]]
        excess = "-" if outcome(a, True) in ("reference", "safe stop") else format(_num(a, "excess_after"), ".2f")
        out.append(f"| {a['case']} | {_num(b, 'max_tau'):.3g} | {_num(b, 'ok_beyond_limits'):.0f} | {outcome(b, False)} | "
                   f"{_num(a, 'max_tau'):.3g} | {_num(a, 'ok_beyond_limits'):.0f} | {outcome(a, True)} | {excess} |")
    return out


def fault_table(workers: int | None = None) -> list[str]:
    """Run the campaign with and without its protections and return the table (header and rows)."""
    after_c = load_campaign(CAMPAIGN)
    before_c = without_protections(after_c)
    with tempfile.TemporaryDirectory() as d:
        res = {c.name: run_campaign(c, Path(d) / c.name, workers=workers, progress=False, report=False)["rows"]
               for c in (before_c, after_c)}
    for name, rs in res.items():
        bad = [r for r in rs if r.get("status") != "ok"]
        if bad:
            raise RuntimeError(f"{name}: {len(bad)} runs not ok, first: {bad[0].get('case')}: {bad[0].get('message')}")
    return [HEADER, "|---|---|---|---|---|---|---|---|"] + rows(res[before_c.name], res[after_c.name])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m multicontact.fault_table", description=__doc__.split("\n\n")[0])
    ap.add_argument("--workers", type=int, default=None, help="Dask worker processes (default: one per core; 0: "
                    "in this process)")
    a = ap.parse_args(argv)
    print("\n".join(fault_table(a.workers)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The README's results tables are what the code gives today: the condensed table of the paper's
three experiments is summary.paper_table of `multicontact reproduce`'s runs (seeded: the same numbers
on this machine), the same text as results/summary.md's, and the numbers the README quotes beside it
(task errors, RMS while moving, sliding, 4.1's sensing variance) are its other tables'; a change of the
physics, the controller or the metric that moves a number fails here until the README is regenerated
(`multicontact reproduce`, then copy results/summary.md's first table and those numbers)."""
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


def _span(values, fmt, unit=""):
    """'lo-hi' as the README writes a range (one value when both round the same)."""
    lo, hi = format(min(values), fmt), format(max(values), fmt)
    return (lo if lo == hi else f"{lo}-{hi}") + unit


def test_the_readme_numbers_beside_the_table_are_todays(paper_metrics):
    """The task errors, the RMS error while moving, the sliding and the 4.1 sensing variance that the
    README quotes under and above the paper table (results/summary.md's per-experiment tables)."""
    m41, m42s, m42m = (paper_metrics[n] for n in PAPER_EXPERIMENTS)

    def task_max(m, prefix):
        return max(t["max_error"] for k, t in m["tasks"].items() if k.startswith(prefix))

    def contacts(m, names, key):
        return [m["contacts"][n][key] for n in names]

    tips = ("table", "board")
    want = [
        f"4.1 while the wrist moves, orientation {1e3 * task_max(m41, 'orientation'):.1f} mrad and wrist x "
        f"{1e3 * task_max(m41, 'wrist_x'):.1f} mm",
        f"4.2 static, forearm point along Z3 {1e3 * task_max(m42s, 'forearm_z3'):.2f} mm and joint 4 "
        f"{1e6 * task_max(m42s, 'joint4'):.1f} urad",
        f"4.2 moving, {1e3 * task_max(m42m, 'forearm_z3'):.2f} mm and {1e3 * task_max(m42m, 'joint4'):.1f} mrad",
        f"{_span(contacts(m41, tips, 'rms_error_moving'), '.2f')} N in 4.1",
        f"{_span(contacts(m42m, ('forearm',) + tips, 'rms_error_moving'), '.2f')} N in 4.2 moving",
        "the tips slide " + " and ".join(
            f"{_span([1e3 * x for x in contacts(m, tips, 'sliding_travel')], '.0f', ' mm')} / "
            f"{_span([1e3 * x for x in contacts(m, tips, 'sliding_path')], '.0f', ' mm')} in {label}"
            for m, label in ((m41, "4.1"), (m42m, "4.2 moving"))),
        f"against {_span([1e3 * x for x in contacts(m42s, tips, 'sliding_travel')], '.0f', ' mm')} / "
        f"{_span([1e3 * x for x in contacts(m42s, tips, 'sliding_path')], '.0f', ' mm')} in 4.2 static",
        f"the forearm contact point moves "
        f"{_span([1e3 * m['contacts']['forearm']['link_travel'] for m in (m42s, m42m)], '.1f', ' mm')} along the link",
        f"in 4.1 the \"not sliding\" R is {_span(contacts(m41, tips, 'R_not_sliding'), '.1f')} N^2",
        f"its own variance over those samples is {_span(contacts(m41, tips, 'sensing_variance_not_sliding'), '.1f')} N^2",
    ]
    # the 'Where and why' section's first points: settling, overshoot, the bands, the board's steady-state error
    def steps(m):
        return [st for c in m["contacts"].values() for st in c["steps"]]

    def unsettled(m):
        return f"{sum(st['settling_time'] is None for st in steps(m))} of {len(steps(m))}"

    def medians(m):
        out = []
        for c in m["contacts"].values():
            ts = sorted(st["settling_time"] for st in c["steps"] if st["settling_time"] is not None)
            if ts:
                out.append(ts[len(ts) // 2] if len(ts) % 2 else 0.5 * (ts[len(ts) // 2 - 1] + ts[len(ts) // 2]))
        return out

    allm = (m41, m42s, m42m)
    want += [
        f"overshoots up to {max(st['overshoot_pct'] for m in allm for st in steps(m)):.0f} %",
        f"The steps that settle take {_span([x for m in allm for x in medians(m)], '.2f')} s (medians); "
        f"{unsettled(m41)} steps in 4.1, {unsettled(m42s)} in 4.2 static and {unsettled(m42m)} in 4.2 moving do not settle",
        f"(3 sigma up to {max(st['band_pct'] for m in allm for st in steps(m)):.0f} % in 4.1",
        f"({_span([max(abs(st['ss_error_true']) for st in m['contacts']['board']['steps']) for m in (m42s, m42m)], '.2f')}"
        f" N in the table above)",
    ]
    text = " ".join(README.read_text().split())
    stale = [w for w in want if w not in text]
    assert not stale, "README's numbers beside the paper table are stale; today:\n" + "\n".join(stale)


def _attribution_cell(c: dict) -> str:
    """A cell of the README's attribution table: ts med / max (not settled), OS med, ss err max."""
    def f(v, spec):
        return "-" if v != v else format(v, spec)
    ts = "-" if c["settling_median"] != c["settling_median"] else \
        f"{c['settling_median']:.2f} / {c['settling_max']:.2f}"
    return (f"{ts} ({c['n_unsettled']} of {c['n_steps']}), {f(c['overshoot_median'], '.0f')}, "
            f"{f(c['ss_error_max'], '.2f')}")


@pytest.fixture(scope="module")
def attributions():
    from multicontact.attribution import attribute
    return {name: attribute(name) for name in ("paper_4_1", "paper_4_2_static")}  # ~5 s each


def test_the_readme_attribution_table_is_todays(attributions):
    """The README's '4.2 static, one effect off' table is `multicontact attribute paper_4_2_static`'s rows
    of the same labels (the remedies' rows, skipped in that scene, are not in it)."""
    res = attributions["paper_4_2_static"]
    rows = {r["variant"]: r for r in res["rows"] if r["status"] == "ok"}
    lines = [ln.strip() for ln in README.read_text().splitlines()]
    i = next(k for k, ln in enumerate(lines) if ln.startswith("| 4.2 static, one effect off |"))
    rest = lines[i + 2:]
    have = rest[:next((k for k, ln in enumerate(rest) if not ln.startswith("| ")), len(rest))]
    assert len(have) >= 8
    stale = []
    for ln in have:
        label = ln.strip("|").split("|")[0].strip()
        assert label in rows, f"README attribution row {label!r} is not a row of `multicontact attribute`"
        want = "| " + " | ".join([label] + [_attribution_cell(rows[label]["contacts"][n])
                                            for n in res["contacts"]]) + " |"
        if want != ln:
            stale.append(f"README: {ln}\ntoday:  {want}")
    assert not stale, "README's attribution table is stale:\n" + "\n".join(stale)


def test_the_readme_fidelity_table_is_todays():
    """The README's fidelity table is `multicontact fidelity`'s (the three scenes under the paper's law and
    each remedy in turn, seeded): the Fidelity section's numbers quote it."""
    from multicontact.fidelity import fidelity, markdown
    table = markdown(fidelity())  # ~26 s
    text = README.read_text()
    if table not in text:
        have = {ln for ln in text.splitlines() if ln.startswith("| paper_4_")}
        stale = [ln for ln in table.splitlines()[2:] if ln not in have]
        pytest.fail("README's fidelity table is stale (`multicontact fidelity -o FILE`); today's rows not in it:\n"
                    + "\n".join(stale))


def test_the_readme_fault_table_is_todays():
    """The README's fault table (issue 10) is `python -m multicontact.fault_table`'s: the fault campaign with
    and without its protections, both on today's code (~8 s on 2 cores). Its 'before' cases that diverge
    without the limits are chaotic: a change of the code's rounding moves them, and this fails until the
    README says the new figures."""
    from multicontact.fault_table import HEADER, fault_table
    table = fault_table()
    lines = README.read_text().splitlines()
    i = lines.index(HEADER)
    have = lines[i:i + len(table)]
    stale = [f"README: {h}\ntoday:  {t}" for h, t in zip(have, table) if h != t]
    assert not stale, "README's fault table is stale (`python -m multicontact.fault_table`):\n" + "\n".join(stale)
    # the summary below it: the 'before' column's cycles that returned OK beyond the limits, in all
    cells = [row.split("|") for row in table[2:]]
    before = sum(int(c[3]) for c in cells)
    after = sum(int(c[6]) for c in cells)
    largest = (max(float(c[2]) for c in cells), max(float(c[5]) for c in cells))
    summary = " ".join(README.read_text().split("Summary: no case diverges in either column.", 1)[1].split()[:60])
    assert f"Before, the largest abs(tau) was {largest[0]:.1e} N m and {before} cycles returned status OK".replace(
        "e+0", "e") in summary, summary
    assert after == 0 and f"after, the largest is {largest[1]:.1f} N m (the limits) and there are 0 such cycles" in summary


def test_the_readme_where_and_why_numbers_are_todays(attributions):
    """The numbers the 'Where and why' section quotes from `multicontact attribute` of 4.2 static and 4.1 (an
    audit found them unchecked): the rows without sensor noise, without Coulomb friction, q_p = 10, the exact model."""
    def rows(name):
        return {r["variant"]: r["contacts"] for r in attributions[name]["rows"] if r["status"] == "ok"}

    def meds(cs):
        return [c["settling_median"] for c in cs.values() if c["settling_median"] == c["settling_median"]]

    def unsettled(cs):
        return sum(c["n_unsettled"] for c in cs.values())

    def steps(cs):
        return sum(c["n_steps"] for c in cs.values())

    s42, s41 = rows("paper_4_2_static"), rows("paper_4_1")
    quiet, coulomb, exact = s42["no sensor noise"], s42["no joint Coulomb friction"], s42["exact model"]
    assert max(c["overshoot_median"] for c in quiet.values()) < 0.5
    assert max(c["overshoot_median"] for c in exact.values()) < 0.5
    others41 = [v for v in s41 if v not in ("no sensor noise", "exact model")]
    assert all(unsettled(s41[v]) == steps(s41[v]) for v in others41), others41
    base, q10 = s42["baseline"]["board"], s42["q_p = 10"]["board"]
    want = [
        f"without sensor noise the steps settle in {_span(meds(quiet), '.2f')} s (medians) with no overshoot, even "
        f"with all the friction ({unsettled(quiet)} of {steps(quiet)} not settled)",
        f"without the joints' Coulomb friction the overshoot drops to "
        f"{_span([c['overshoot_median'] for c in coulomb.values()], '.0f')} % and the medians are "
        f"{_span(meds(coulomb), '.2f')} s, but {unsettled(coulomb)} of {steps(coulomb)} still do not settle",
        f"the exact model settles in {_span(meds(exact), '.2f')} s",
        f"only the no-noise ({_span(meds(s41['no sensor noise']), '.2f')} s, {unsettled(s41['no sensor noise'])} of "
        f"{steps(s41['no sensor noise'])} not settled) and exact-model ({_span(meds(s41['exact model']), '.2f')} s) rows",
        f"Without joint Coulomb friction the error drops from {base['ss_error_max']:.2f} to "
        f"{coulomb['board']['ss_error_max']:.2f} N (4.2 static)",
        f"q_p = 10 brings it to {q10['ss_error_max']:.2f} N with {q10['overshoot_median']:.0f} % overshoot in 4.2 static "
        f"but {s41['q_p = 10']['table']['overshoot_median']:.0f} % (table) and "
        f"{s41['q_p = 10']['board']['overshoot_median']:.0f} % (board) in 4.1",
    ]
    text = " ".join(README.read_text().split())
    stale = [w for w in want if w not in text]
    assert not stale, "README's 'Where and why' numbers are stale; today:\n" + "\n".join(stale)


def test_the_readme_step_tables_are_todays():
    """The Fidelity section's two step tables (4.2 and 4.1 step by step) are `python -m multicontact.fidelity_steps`'s
    (~50 s on 2 cores; an audit found 13 of their 22 rows stale after a change of the code's rounding)."""
    from multicontact.fidelity_steps import readme_tables
    r42, r41 = readme_tables()
    lines = README.read_text().splitlines()

    def table(head):  # the README's rows under the header line that starts so
        i = next(k for k, ln in enumerate(lines) if ln.startswith(head)) + 2
        j = next(k for k in range(i, len(lines)) if not lines[k].startswith("| "))
        return lines[i:j]
    have = table("| variant | seeds | scene | settled <= 0.30 s") + table("| variant | seeds | settled <= 0.30 s")
    stale = [f"README: {h}\ntoday:  {t}" for h, t in zip(have, r42 + r41) if h != t]
    assert len(have) == len(r42 + r41) and not stale, (
        "README's step tables are stale (`python -m multicontact.fidelity_steps`):\n" + "\n".join(stale))


@pytest.fixture(scope="module")
def remedy_attributions():
    """`multicontact attribute` of 4.2 static with the keys of fidelity table rows 5, 6, 8 and 9 (the scene's
    seed; ~6 s each): {row: {variant: {contact: row}}}."""
    import tomllib
    from pathlib import Path

    from multicontact import attribution as A
    from multicontact import fidelity as F
    from multicontact.scenario import load_scenario
    sc0 = load_scenario("paper_4_2_static")
    out = {}
    for v in (5, 6, 8, 9):
        data = tomllib.loads(Path(sc0.path).read_text())
        for f in F.VARIANTS[v - 1][1]:
            f(data)
        real = A.load_scenario_dict
        A.load_scenario_dict = lambda s, data=data: (data, Path(sc0.path))
        try:
            res = A.attribute("paper_4_2_static")
        finally:
            A.load_scenario_dict = real
        out[v] = {r["variant"]: r["contacts"] for r in res["rows"] if r["status"] == "ok"}
    return out


def test_the_readme_attribute_figures_under_the_remedies(remedy_attributions):
    """The Fidelity section's `multicontact attribute` figures of 4.2 static with the remedies' keys (an audit found
    them unchecked): with the tangential compensation (row 5) switching it off leaves 1 instead of 4 of the table's 4
    steps unsettled; the command-aware observer (row 6) 2 of 12 not at the command, 3 without it, none unsettled
    without noise; the velocity aid (row 8) 0 and 2 without it, medians 0.40-0.53 s without noise; its estimated
    stiffness (row 9) every step at the command, the command medians 0.30 / 0.32 / 0.35, 0.48 / 0.47 / 0.50 with the
    model's stiffness, 0.27 / 0.29 / 0.30 without noise, 0.27 / 0.27 / 0.25 s with the exact model."""
    R = remedy_attributions

    def not_at_command(v, row):
        return sum(c["n_unsettled_command"] for c in R[v][row].values())

    def medians(v, row, key="settling_command_median"):
        return tuple(round(R[v][row][n][key], 2) for n in ("forearm", "table", "board"))
    assert R[5]["baseline"]["table"]["n_unsettled"] == 4 and R[5]["no tangential friction compensation"]["table"][
        "n_unsettled"] == 1
    assert not_at_command(6, "baseline") == 2 and not_at_command(6, "no command-aware observer") == 3
    assert sum(c["n_unsettled"] for c in R[6]["no sensor noise"].values()) == 0
    assert not_at_command(8, "baseline") == 0 and not_at_command(8, "no velocity aid") == 2
    m = medians(8, "no sensor noise", "settling_median")
    assert min(m) == 0.40 and max(m) == 0.53, m
    assert not_at_command(9, "baseline") == 0
    assert medians(9, "baseline") == (0.30, 0.32, 0.35)
    assert medians(9, "model stiffness in the velocity aid") == (0.48, 0.47, 0.50)
    assert medians(9, "no sensor noise") == (0.27, 0.29, 0.30)
    assert medians(9, "exact model") == (0.27, 0.27, 0.25)


def test_the_readme_design_table_is_todays():
    """The step-response table of 'Force control' is `python -m multicontact.force_control.report`'s (the C++
    controllers on the discrete plant, 100 noise realisations, ~3 s), and the figures the text beside it quotes
    are its rows: the AOB at half the model stiffness against state feedback, the noise each passes, 2x unsettled."""
    import contextlib
    import io
    from multicontact.force_control.report import main as report_main
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert report_main([]) in (0, None)
    today = out.getvalue().splitlines()
    head = next(i for i, l in enumerate(today) if l.startswith("controller       ks_true/ks"))
    table = today[head:head + 10]
    lines = README.read_text().splitlines()
    i = lines.index(table[0])
    assert lines[i:i + 10] == table, "README's design table is stale (`python -m multicontact.force_control.report`)"
    rows = {(" ".join(r.split()[:-5]), r.split()[-5]): r.split()[-4:] for r in table[1:]}  # settling, OS, ss error, rms
    text = " ".join(README.read_text().split("What it shows: the active state makes the response", 1)[1].split()[:60])
    aob_half, sf_half = float(rows[("AOB", "0.5")][0]), float(rows[("state feedback", "0.5")][0])
    assert f"({aob_half:.2f} s at half the stiffness, against {sf_half:.2f} s without it)" in text, text
    rms = lambda c: [float(rows[(c, k)][3]) for k in ("0.5", "1")]
    assert "(0.3-0.4 N rms against 0.05-0.07 N)" in text and 0.3 <= min(rms("AOB")) <= max(rms("AOB")) <= 0.45
    assert 0.05 <= min(rms("state feedback")) <= max(rms("state feedback")) <= 0.075
    assert rows[("AOB", "2")][0] == ">run" and "at 2x it never settles to 2 %" in text

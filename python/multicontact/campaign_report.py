"""The report of a campaign's results table: ``report.md`` and PNG figures in the campaign's folder.

* ``heatmap_<metric>.png``: for every pair of parameters a heat map of the metric over their
  bins, aggregated over the runs in each cell (so over every other parameter and seed): success
  and divergence rates (the success regions), median settling time of the settled steps,
  fraction of steps settled, largest overshoot, largest steady-state error.  One parameter: a
  line instead; grey cells: no run (or no settled step) there.
* ``marginals.png``: each metric against each parameter alone (binned; median and quartiles).
* ``report.md``: the counts by status, the success criteria (the campaign's ``[report]``) and
  rate, per parameter a table by bin, and the figures.

A success: status ok, no contact lost, no fault bit, and the campaign's criteria
(``settled_min``, ``settling_median_max``, ``overshoot_max``, ``ss_error_max``).
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

#: (column or derived metric, label, aggregate, colormap, value range or None)
METRICS = (
    ("success", "success rate", "mean", "RdYlGn", (0.0, 1.0)),
    ("diverged", "divergence rate", "mean", "Reds", (0.0, 1.0)),
    ("settling_median", "median settling time of the settled steps [s]", "median", "viridis_r", None),
    ("settled_fraction", "fraction of force steps settled", "mean", "RdYlGn", (0.0, 1.0)),
    ("overshoot_max", "largest overshoot [%]", "median", "magma_r", None),
    ("ss_error_max", "largest |steady-state error| [N]", "median", "magma_r", None),
)
MAX_BINS = 6


def _f(row, k):
    v = row.get(k)
    try:
        return float(v) if v is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def success(row: dict, crit: dict) -> bool:
    if row.get("status") != "ok":
        return False
    checks = (_f(row, "contact_loss_max") == 0.0, _f(row, "fault_cycles") == 0.0,
              _f(row, "settled_fraction") >= crit["settled_min"],
              _f(row, "settling_median") <= crit["settling_median_max"],
              _f(row, "overshoot_max") <= crit["overshoot_max"], _f(row, "ss_error_max") <= crit["ss_error_max"])
    return all(checks)


def metric_values(rows, crit) -> dict[str, np.ndarray]:
    out = {"success": np.array([float(success(r, crit)) for r in rows]),
           "diverged": np.array([float(r.get("status") == "diverged") for r in rows])}
    for k, *_ in METRICS[2:]:
        out[k] = np.array([_f(r, k) for r in rows])
    return out


def _bins(p, x: np.ndarray):
    """(bin index per run, bin labels, bin centres) of a parameter's values."""
    u = np.unique(x[np.isfinite(x)])
    if len(u) <= MAX_BINS + 2:
        idx = np.searchsorted(u, x)
        return idx, [f"{v:g}" for v in u], u
    lo, hi = (float(p.range[0]), float(p.range[1])) if p.range is not None else (float(np.min(u)), float(np.max(u)))
    edges = np.geomspace(lo, hi, MAX_BINS + 1) if p.log and lo > 0 else np.linspace(lo, hi, MAX_BINS + 1)
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, MAX_BINS - 1)
    labels = [f"{edges[i]:.3g}-{edges[i + 1]:.3g}" for i in range(MAX_BINS)]
    cen = np.sqrt(edges[:-1] * edges[1:]) if p.log and lo > 0 else 0.5 * (edges[:-1] + edges[1:])
    return idx, labels, cen


def _agg(v: np.ndarray, how: str) -> float:
    v = v[np.isfinite(v)]
    if not len(v):
        return math.nan
    return float(np.mean(v) if how == "mean" else np.median(v))


def _heatmap(campaign, X, B, vals, key, label, how, cmap, vrange, path):
    ps = campaign.parameters
    n = len(ps)
    if n == 1:
        fig, ax = plt.subplots(figsize=(5, 3.5))
        idx, labels, _ = B[0]
        y = [_agg(vals[idx == i], how) for i in range(len(labels))]
        ax.plot(range(len(labels)), y, "o-")
        ax.set_xticks(range(len(labels)), labels, rotation=45, fontsize=7)
        ax.set_xlabel(_plabel(ps[0]))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        fig.suptitle(f"{campaign.name}: {label}", fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        return path
    k = n - 1
    fig, axs = plt.subplots(k, k, figsize=(2.3 * k + 1.5, 2.1 * k + 0.8), squeeze=False)
    grids = {}
    allv = []
    for i in range(1, n):
        for j in range(i):
            (bi, li, _), (bj, lj, _) = B[i], B[j]
            G = np.full((len(li), len(lj)), np.nan)
            for a in range(len(li)):
                for b in range(len(lj)):
                    sel = (bi == a) & (bj == b)
                    if sel.any():
                        G[a, b] = _agg(vals[sel], how)
            grids[i, j] = G
            allv += list(G[np.isfinite(G)])
    vmin, vmax = vrange if vrange else ((min(allv), max(allv)) if allv else (0.0, 1.0))
    if vmax <= vmin:
        vmax = vmin + 1e-9
    cm = plt.get_cmap(cmap).with_extremes(bad="0.85")
    im = None
    for r in range(k):
        for c in range(k):
            ax = axs[r, c]
            i, j = r + 1, c
            if j >= i:
                ax.axis("off")
                continue
            G = grids[i, j]
            im = ax.imshow(np.ma.masked_invalid(G), origin="lower", aspect="auto", cmap=cm, vmin=vmin, vmax=vmax)
            li, lj = B[i][1], B[j][1]
            ax.set_yticks(range(len(li)), li if c == 0 else [""] * len(li), fontsize=6)
            ax.set_xticks(range(len(lj)), lj if r == k - 1 else [""] * len(lj), fontsize=6, rotation=60)
            if c == 0:
                ax.set_ylabel(_plabel(ps[i]), fontsize=7)
            if r == k - 1:
                ax.set_xlabel(_plabel(ps[j]), fontsize=7)
    if im is not None:
        fig.colorbar(im, ax=axs.ravel().tolist(), shrink=0.6, label=label)
    fig.suptitle(f"{campaign.name}: {label} ({how} over the runs in each cell; grey: none)", fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _plabel(p) -> str:
    return f"{p.name} [{p.unit}]" if p.unit else p.name


def _marginals(campaign, B, M, path):
    ps = campaign.parameters
    mets = [m for m in METRICS if m[0] in M]
    fig, axs = plt.subplots(len(mets), len(ps), figsize=(2.4 * len(ps) + 0.8, 1.9 * len(mets) + 0.6), squeeze=False,
                            sharey="row")
    for r, (key, label, how, _, _) in enumerate(mets):
        v = M[key]
        for c, p in enumerate(ps):
            ax = axs[r, c]
            idx, labels, _ = B[c]
            xs = np.arange(len(labels))
            med = [_agg(v[idx == i], how) for i in xs]
            if how == "median":
                q1 = [np.nanpercentile(v[idx == i], 25) if np.isfinite(v[idx == i]).any() else np.nan for i in xs]
                q3 = [np.nanpercentile(v[idx == i], 75) if np.isfinite(v[idx == i]).any() else np.nan for i in xs]
                ax.fill_between(xs, q1, q3, alpha=0.25)
            ax.plot(xs, med, "o-", ms=3)
            ax.grid(alpha=0.3)
            ax.set_xticks(xs, labels if r == len(mets) - 1 else [""] * len(xs), rotation=60, fontsize=6)
            ax.tick_params(axis="y", labelsize=7)
            if c == 0:
                ax.set_ylabel(label, fontsize=7)
            if r == len(mets) - 1:
                ax.set_xlabel(_plabel(p), fontsize=7)
    fig.suptitle(f"{campaign.name}: each metric against each parameter (line: mean or median, band: quartiles)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _fmt(v, spec=".2f"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def case_table(campaign, rows: list[dict]) -> list[str]:
    """A campaign of cases (faults): one markdown row per run (multicontact.metrics.fault_metrics)."""
    lim = campaign.report.get("tau_limit")
    lines = ["## Cases", "",
             "Force error: the largest |mean(f_true - f_desired)| over the contacts in a 0.2 s window 1 s after "
             "the case's faults end, and in the same window of the case without its faults (its steady state). "
             "Paired: the largest |mean(f_true - f_true without the faults)| over the contacts in that window, per "
             "contact (same commands, same seeds); recovered: paired within 1 N (in brackets the unpaired "
             "reading: the two errors within 1 N). Excess: the largest |mean(f_true - f_desired)| minus the same of "
             "the case without its faults, per contact (how much farther from its command; < 0: closer). OK beyond limits: cycles with status 0 and some |tau_j| above "
             + (f"`tau_limit` = {lim} N m" if lim else "a limit (none given: `[report] tau_limit`)") + ".", "",
             "| case | seed | status | diverged at [s] | max abs tau [N m] | status bits seen | OK cycles beyond "
             "limits | force error after / reference [N] | paired [N] | recovered | excess [N] | safe stop |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ss = _f(r, "safe_stop")
        lines.append(f"| {r.get('case', '')} | {r.get('seed')} | {r.get('status')} | "
                     f"{_fmt(_f(r, 'diverged_at'), '.3f')} | "
                     f"{_fmt(_f(r, 'max_tau'), '.3g')} | {r.get('status_seen') or '-'} | "
                     f"{_fmt(_f(r, 'ok_beyond_limits'), '.0f')} | {_fmt(_f(r, 'error_after'))} / "
                     f"{_fmt(_f(r, 'error_reference'))} | {_fmt(_f(r, 'paired_after'))} | "
                     f"{ {1.0: 'yes', 0.0: 'no'}.get(_f(r, 'recovered'), '-') } "
                     f"({ {1.0: 'yes', 0.0: 'no'}.get(_f(r, 'recovered_unpaired'), '-') }) | "
                     f"{_fmt(_f(r, 'excess_after'))} | "
                     f"{'n/a (no safe-stop bit)' if math.isnan(ss) else ('yes' if ss else 'no')} |")
    lines.append("")
    return lines


def write_report(campaign, rows: list[dict], out) -> Path:
    """report.md and the PNGs into ``out``; returns the report's path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    crit = campaign.report
    ps = campaign.parameters
    M = metric_values(rows, crit)
    X = [np.array([_f(r, p.name) for r in rows]) for p in ps]
    B = [_bins(p, x) for p, x in zip(ps, X)]
    figs = []
    if rows and ps:
        for key, label, how, cmap, vr in METRICS:
            figs.append(_heatmap(campaign, X, B, M[key], key, label, how, cmap, vr, out / f"heatmap_{key}.png"))
        figs.append(_marginals(campaign, B, M, out / "marginals.png"))
    counts = {}
    for r in rows:
        counts[r.get("status", "?")] = counts.get(r.get("status", "?"), 0) + 1
    n = len(rows)
    planned = len(campaign.runs())
    lines = [f"# Campaign {campaign.name}", "", campaign.description, "",
             f"Scenario `{Path(campaign.scenario_file).name}`, sampling {campaign.sampling}"
             + (f" ({campaign.samples} points)" if campaign.samples else "") + f", seeds {campaign.seeds}; "
             f"{n} of {planned} runs in the table.", "",
             "| status | runs |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in sorted(counts.items())]
    rate = float(np.mean(M["success"])) if n else math.nan
    lines += ["", f"**Success** (status ok, no contact lost, no fault bit, at least {100 * crit['settled_min']:.0f} % of "
              f"the force steps settled, their median settling time <= {crit['settling_median_max']:g} s, overshoot <= "
              f"{crit['overshoot_max']:g} %, |steady-state error| <= {crit['ss_error_max']:g} N): "
              f"{_fmt(100 * rate, '.1f')} % of the runs.", "",
              "Parameters: " + "; ".join(f"`{p.name}` = {p.op} `{p.path}`"
                                         + (f" in [{p.range[0]:g}, {p.range[1]:g}]" if p.range else f" in {p.values}")
                                         + (" (log)" if p.log else "") + (f" [{p.unit}]" if p.unit else "")
                                         for p in ps), ""]
    for p, (idx, labels, _) in zip(ps, B):
        lines += [f"## {_plabel(p)}", "", "| bin | runs | success [%] | diverged [%] | settled steps [%] | "
                  "settling median [s] | overshoot max, median [%] | ss error max, median [N] |",
                  "|---|---|---|---|---|---|---|---|"]
        for i, lab in enumerate(labels):
            sel = idx == i
            if not sel.any():
                continue
            lines.append(f"| {lab} | {int(sel.sum())} | {_fmt(100 * _agg(M['success'][sel], 'mean'), '.0f')} | "
                         f"{_fmt(100 * _agg(M['diverged'][sel], 'mean'), '.0f')} | "
                         f"{_fmt(100 * _agg(M['settled_fraction'][sel], 'mean'), '.0f')} | "
                         f"{_fmt(_agg(M['settling_median'][sel], 'median'))} | "
                         f"{_fmt(_agg(M['overshoot_max'][sel], 'median'), '.1f')} | "
                         f"{_fmt(_agg(M['ss_error_max'][sel], 'median'))} |")
        lines.append("")
    if campaign.cases:
        lines += case_table(campaign, rows)
    if figs:
        lines += ["## Figures", ""]
        lines += [f"![{f.stem}]({f.name})" for f in figs]
        lines.append("")
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path

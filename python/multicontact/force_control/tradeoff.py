"""The observer's trade-off on the discrete plant (aob.md section 9): for a scan of q_p, the
settling time of a force step under a stiffness mismatch and the true force's ripple, measured
with the C++ AOB (on-line R) in closed loop with the plant, beside the rule's prediction
(:func:`multicontact.force_control.observer_design.observer_tradeoff`), and a figure of it.

    python -m multicontact.force_control.report --tradeoff tradeoff.png

:func:`plot_tradeoff` takes any series of (q_p, settling [s], ripple [N]) points; :func:`scene_scan`
measures them in a closed-loop scene (the scenario's every contact given observer_q =
[q_f, 1e-12, 1e-12, q_p]), drawn beside the plant's with

    python -m multicontact.force_control.report --tradeoff tradeoff.png --scene paper_4_2_static
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from multicontact._core import simulate_discrete_plant

from .design import AobDesign, make_aob
from .observer_design import observer_tradeoff

#: The q_p scan of the figure (the defaults' q_f = 1e-3, R = 0.6 N^2).
QP_SCAN = tuple(float(q) for q in np.logspace(-3, 2, 11))


def mean_step_settling(f_mean: np.ndarray, f_from: float, f_to: float, h: float, band: float = 0.02) -> float:
    """2 % settling time [s] of an ensemble-mean force after a step at index 0 (inf: not
    settled by the end, nan: diverged)."""
    if not np.all(np.isfinite(f_mean)) or np.max(np.abs(f_mean - f_to)) > 1e3 * abs(f_to - f_from):
        return math.nan
    out = np.nonzero(np.abs(f_mean - f_to) > band * abs(f_to - f_from))[0]
    if out.size == 0:
        return 0.0
    return math.inf if out[-1] >= f_mean.size - 1 else float((out[-1] + 1) * h)


def measure(design: AobDesign, Q: Sequence[float], R: float = 0.6, ratio: float = 0.5, runs: int = 100,
            seed: int = 0, f_low: float = 5.0, f_high: float = 15.0, t_step: float = 1.0,
            n_ripple: int = 50000, **aob_kw) -> dict:
    """On the discrete plant with reading noise of variance R, the AOB with on-line R:
    settling of the ensemble-mean force (``runs`` realisations) after a step f_low -> f_high
    with the true stiffness ``ratio`` times the model's, and the std of the true force at a
    constant desired force on the exact model (the ripple, ``n_ripple`` samples)."""
    h = design.h
    n = int(round(t_step / h))
    fd = np.r_[np.full(n // 4, f_low), np.full(n, f_high)]
    sd = math.sqrt(R)
    fs = []
    for i in range(runs):
        rng = np.random.default_rng(seed + i)
        c = make_aob(design, Q=Q, R_init=R, **aob_kw)
        r = simulate_discrete_plant(c, ratio * design.ks, h, design.Td, fd, noise=sd * rng.standard_normal(fd.size),
                                    f0=f_low)
        fs.append(r["f"][n // 4:])
    settling = mean_step_settling(np.mean(fs, axis=0), f_low, f_high, h)
    rng = np.random.default_rng(seed + runs)
    c = make_aob(design, Q=Q, R_init=R, **aob_kw)
    r = simulate_discrete_plant(c, design.ks, h, design.Td, np.full(n_ripple, f_low),
                                noise=sd * rng.standard_normal(n_ripple), f0=f_low)
    ripple = float(np.std(r["f"][2000:]))
    return dict(settling=settling, ripple=ripple)


def tradeoff_scan(design: AobDesign, q_ps: Sequence[float] = QP_SCAN, R: float = 0.6, q_f: float = 1e-3,
                  ratio: float = 0.5, runs: int = 100, seed: int = 0) -> list[dict]:
    """Per q_p: measured settling / ripple (:func:`measure`) and the rule's prediction
    (ripple_per_sigma sqrt(R), rejection time of the default disturbance)."""
    rows = []
    for qp in q_ps:
        Q = (q_f, 1e-12, 1e-12, float(qp))
        m = measure(design, Q, R, ratio, runs, seed)
        t = observer_tradeoff(design, Q, R)
        rows.append(dict(q_p=float(qp), settling=m["settling"], ripple=m["ripple"],
                         predicted_ripple=t.ripple_per_sigma * math.sqrt(R),
                         predicted_rejection_time=t.rejection_time))
    return rows


#: the scene scan's q_p values (the plant's; a 4.2 static run takes about a second)
SCENE_QP_SCAN = QP_SCAN


def scene_ripple(L: dict) -> float:
    """The true force's ripple in a scene log [N]: over the last 30 % of every segment between
    command edges (any contact's; the steady state, where the discrete plant's ripple is
    measured too), the rms of the raw true normal force about its least-squares line (a slow
    drift, e.g. a step still creeping in through stiction, is not ripple), pooled over the
    contacts and segments."""
    from multicontact.metrics import step_edges
    t, fd, ft = L["t"], np.asarray(L["f_desired"]), np.asarray(L["f_true"])
    edges = sorted({e for k in range(fd.shape[1]) for e in step_edges(t, fd[:, k])})
    bounds = [0] + edges + [len(t)]
    sq, n = 0.0, 0
    for a, b in zip(bounds[:-1], bounds[1:]):
        seg = ft[a + int(0.7 * (b - a)):b]
        if len(seg) < 10:
            continue
        x = np.arange(len(seg), dtype=float)
        coef = np.polyfit(x, seg, 1)
        sq += float(np.sum((seg - (np.outer(x, coef[0]) + coef[1])) ** 2))
        n += seg.size
    return math.sqrt(sq / n) if n else math.nan


def scene_scan(scenario="paper_4_2_static", q_ps: Sequence[float] = SCENE_QP_SCAN, q_f: float = 1e-3,
               duration: float | None = None, progress=None) -> list[dict]:
    """Per q_p, the scenario run with every contact's observer_q = [q_f, 1e-12, 1e-12, q_p]
    (plant, noise and seed unchanged): ``settling`` = median settling time [s] of the true
    force toward each step's final value over all contacts' steps that settle (metrics.py:
    50 ms smoothing, band max(2 %, 3 sigma), <= 5 %), ``settled`` / ``steps`` the count,
    ``settling_command`` the median toward the commanded force and ``settled_command`` its
    count, ``ripple`` = :func:`scene_ripple`. A diverged run gives NaN settling and ripple."""
    from multicontact.attribution import load_scenario_dict, variant_dict
    from multicontact.experiment import SimulationDiverged, run_scenario
    from multicontact.metrics import InvalidLog, compute_metrics
    from multicontact.scenario import parse_scenario

    data, path = load_scenario_dict(scenario)
    rows = []
    for qp in q_ps:
        def _set_q(d, qp=float(qp)):
            for c in d.get("contacts", []):
                c["observer_q"] = [float(q_f), 1e-12, 1e-12, qp]
        sc = parse_scenario(variant_dict(data, _set_q), path)
        row = dict(q_p=float(qp), settling=math.nan, settled=0, steps=0, settling_command=math.nan,
                   settled_command=0, ripple=math.nan)
        try:
            res = run_scenario(sc, duration=duration)
            met = compute_metrics(res.log)
        except (SimulationDiverged, InvalidLog):
            rows.append(row)
            continue
        steps = [s for cm in met["contacts"].values() for s in cm["steps"]]
        ts = [v for v in (s["settling_time"] for s in steps) if v is not None and math.isfinite(v)]
        tc = [v for v in (s.get("settling_time_command") for s in steps) if v is not None and math.isfinite(v)]
        row.update(settling=float(np.median(ts)) if ts else math.inf, settled=len(ts), steps=len(steps),
                   settling_command=float(np.median(tc)) if tc else math.inf, settled_command=len(tc),
                   ripple=scene_ripple(res.log))
        rows.append(row)
        if progress is not None:
            print(f"  q_p = {qp:g}: {len(ts)} of {len(steps)} settled", file=progress, flush=True)
    return rows


def plot_tradeoff(series: Mapping[str, Sequence[tuple]], path, title: str | None = None):
    """Settling time and true-force ripple against q_p, one line per series; each series a
    sequence of (q_p, settling [s], ripple [N]) points. Writes a PNG to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not series:
        raise ValueError("plot_tradeoff needs at least one series")
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(13, 4))
    for name, pts in series.items():
        p = np.asarray(pts, dtype=float).reshape(-1, 3)
        if p.size == 0 or np.any(p[:, 0] <= 0):
            raise ValueError(f"series {name!r}: points must be (q_p > 0, settling, ripple)")
        o = np.argsort(p[:, 0])
        a1.semilogx(p[o, 0], p[o, 1], "o-", label=name)
        a2.semilogx(p[o, 0], p[o, 2], "o-", label=name)
        a3.plot(p[o, 2], p[o, 1], "o-", label=name)
    a1.set(xlabel="q_p", ylabel="settling time [s]", title="speed")
    a2.set(xlabel="q_p", ylabel="true-force ripple std [N]", title="noise passed on")
    a3.set(xlabel="true-force ripple std [N]", ylabel="settling time [s]", title="trade-off")
    for a in (a1, a2, a3):
        a.grid(True, which="both", alpha=0.3)
    handles, labels = a1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(3, len(labels)), fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

"""Why a step settles late or not at all (issue 11): every force step of a log, its band, when the smoothed
true force first enters it, its last exit and what the force did there.

    multicontact fidelity --steps [--scene NAME ...] [--variant N] [--seeds 1-6] [--velocity-aided]
                          [--stiffness-scale S] [--per-step] [--sensing] [--out FILE]

Per step (metrics.py's step_metrics, the band around the COMMANDED force; "late": settled after
LATE_AFTER, the issue's 0.30 s; "unsettled": not settled to the command) one cause:

==================  ===========================================================================
band                the pre-edge band (3 sigma of the 0.3 s before the edge) is over 5 % of the
                    step: the step cannot count, whatever it does (``pre_trend``: the part of
                    that window's std that is a straight line, i.e. the previous step's mean
                    still moving, against the part that is ripple)
never               the force is not inside the band before the next edge
drift               at the last exit the slow mean (median over SLOW_WINDOW, 0.2 s, centred) of
                    the force error is larger than the remainder: the mean was off the command there (not
                    yet converged, or wandering on the 0.2-0.5 s scale)
stick-slip          otherwise (a ripple excursion), and one of the robot's joints 1-3 was stuck
                    (|q_dot| < STUCK for STUCK_TIME) and broke free (|q_dot| > SLIP) within
                    SLIP_WINDOW before the exit (the base rate, how often that holds at any
                    sample of the holds, is reported next to it)
ripple              otherwise: a noise excursion about a converged mean
coupling            another contact's command edge within COUPLING_WINDOW before the exit (none
                    in the paper scenes: a step's segment ends at the next edge of any contact)
==================  ===========================================================================

Per step also: the mean offset of the force from the command over the hold (HOLD_FROM after the
edge to the next edge) and the active state p_hat's mean and std there; the contact's mean slip speed,
the observer's on-line R and the sensing model's variance (noise + surface roughness) over the segment
and over its first LATE_AFTER (``--sensing``: their medians per group of steps; 4.1's tips slide over a rough surface).
"""
from __future__ import annotations

import copy
import sys
import tomllib
from pathlib import Path

import numpy as np

from multicontact.metrics import PRE_STEP_WINDOW, SMOOTH_SAMPLES, smooth, smooth_until, step_edges, step_metrics

LATE_AFTER = 0.30   # [s] the median goal: a step settled later is "late"
SLOW_WINDOW = 0.2   # [s] centred median that is the force's "slow mean" at the last exit
STUCK, SLIP = 1e-3, 1e-2   # [rad/s] a joint at rest / slipping
STUCK_TIME = 0.02   # [s] at rest at least this long before it slips
SLIP_WINDOW = 0.1   # [s] a slip this long before the excursion's peak counts as its cause
COUPLING_WINDOW = 0.5  # [s]
HOLD_FROM = 0.3     # [s] the hold's mean offset is read from this long after the edge
JOINTS = (0, 1, 2)  # the PUMA's big joints (joint 4 is a motion task, 5 vibrates with the noise, 6 carries nothing)
CAUSES = ("band", "never", "drift", "stick-slip", "ripple", "coupling")


def _slip_events(qd: np.ndarray, dt: float) -> np.ndarray:
    """Per sample and joint: True where the joint slips (|q_dot| > SLIP) having been stuck (|q_dot| <
    STUCK) over the STUCK_TIME just before its last sample below SLIP."""
    a = np.abs(qd)
    n = max(1, int(round(STUCK_TIME / dt)))
    stuck = a < STUCK
    # stuck over the n samples ending at k: a run-length test by cumulative sums
    c = np.cumsum(np.vstack([np.zeros((1, a.shape[1])), stuck]), axis=0)
    held = np.zeros_like(stuck)
    held[n - 1:] = (c[n:] - c[:-n]) == n
    ev = np.zeros_like(stuck)
    # a slip at k: |q_dot| > SLIP now, and within the last n samples the joint was held
    for k in range(1, len(a)):
        ev[k] = (a[k] > SLIP) & held[max(0, k - n):k].any(axis=0)
    return ev


def _slipped_before(ev: np.ndarray, k: int, dt: float, joints=JOINTS) -> int | None:
    """The joint (0-based) of the latest slip event within SLIP_WINDOW before sample k, or None."""
    k0 = max(0, k - int(round(SLIP_WINDOW / dt)))
    hit = [(np.nonzero(ev[k0:k + 1, j])[0].max(), j) for j in joints if ev[k0:k + 1, j].any()]
    return max(hit)[1] if hit else None


def step_causes(L: dict) -> list[dict]:
    """One dict per force step of log ``L`` (experiment.py's log): contact, t, band_pct, settling_time_command,
    first_in [s after the edge], last_exit [s], cause (CAUSES, or None for a step settled within LATE_AFTER),
    joint (1-based, for stick-slip), offset [N] (the hold's mean force error), drift / ripple [N] (the slow
    mean and the remainder of the error at the last exit), pre_trend (the straight line's share
    of the pre-edge window's std), p_hat_mean / p_hat_std over the hold; and the base rate of the slip test
    over the holds as ``L``'s entry "_slip_base_rate" (on the first dict)."""
    t = np.asarray(L["t"], float)
    dt = float(t[1] - t[0])
    fd, ft = np.asarray(L["f_desired"], float), np.asarray(L["f_true"], float)
    ph = np.asarray(L["active_state"], float)
    names = [str(x) for x in L["contact_names"]]
    fs0 = np.column_stack([smooth(ft[:, j]) for j in range(ft.shape[1])])  # centred (for the comparison)
    fs = fs0.copy()  # each step's segment replaced by the metric's smoothing below
    ev = _slip_events(np.asarray(L["qd"], float), dt)
    edges_of = [step_edges(t, fd[:, j]) for j in range(fd.shape[1])]
    all_edges = sorted({e for es in edges_of for e in es})
    bounds = [0] + all_edges + [len(t)]
    npre, nslow, nhold = (int(round(x / dt)) for x in (PRE_STEP_WINDOW, SLOW_WINDOW, HOLD_FROM))
    out, base_hits, base_n = [], 0, 0
    for j, n in enumerate(names):
        for a in edges_of[j]:
            b = next(e for e in bounds if e > a)
            prev = max(e for e in bounds if e < a)
            if b - a < 10:
                continue
            p0 = max(prev, a - npre)
            # the metric's: the segment smoothed up to the next edge, not past it (metrics.smooth_until);
            # beside it, what a centred 50 ms mean read there (the metric until the fix: 24 ms into the
            # answer to the next command; ``lookahead``: its shift of the last sample)
            fs[p0:b, j] = smooth_until(ft[:, j], p0, b)
            s_centred = step_metrics(t, fd[:, j], fs0[:, j], a, b, p0)
            s = step_metrics(t, fd[:, j], fs[:, j], a, b, p0)
            cmd, band = s["to"], s["band"]
            e = fs[a:b, j] - cmd
            inside = np.abs(e) <= band
            pre = fs[p0:max(p0 + 2, a - SMOOTH_SAMPLES // 2), j]
            x = np.arange(len(pre), dtype=float)
            line = np.polyval(np.polyfit(x, pre, 1), x) if len(pre) > 2 else np.full(len(pre), pre.mean())
            tot = float(np.std(pre))
            r = {"contact": n, "t": s["t"], "from": s["from"], "to": cmd, "band_pct": s["band_pct"],
                 "settling_time_command": s["settling_time_command"],
                 "first_in": float(np.argmax(inside) * dt) if inside.any() else None,
                 "last_exit": None, "cause": None, "joint": None, "drift": float("nan"), "ripple": float("nan"),
                 "pre_trend": float(np.std(line) / tot) if tot > 0 else 0.0,
                 "lookahead": float(fs0[b - 1, j] - fs[b - 1, j]),
                 "settled_centred": s_centred["settling_time_command"],
                 "offset": float(np.mean(e[nhold:])) if b - a > nhold else float("nan"),
                 "p_hat_mean": float(np.mean(ph[a + nhold:b, j])) if b - a > nhold else float("nan"),
                 "p_hat_std": float(np.std(ph[a + nhold:b, j])) if b - a > nhold else float("nan")}
            # the sensing at this step (4.1's tips slide and the roughness model adds to the readings): the
            # contact's mean slip speed, the observer's on-line R and the sensing model's variance (noise +
            # roughness) over the segment, and the same over its first LATE_AFTER (the transient)
            nfast = min(b, a + int(round(LATE_AFTER / dt)))
            for key, col, scale in (("slip", "slip_speed", 1e3), ("R", "R", 1.0), ("sensing_var", "sensing_variance", 1.0)):
                x = np.asarray(L[col], float)[:, j] * scale if col in L else None
                r[key] = float(np.mean(x[a:b])) if x is not None else float("nan")
                r[key + "_transient"] = float(np.mean(x[a:nfast])) if x is not None else float("nan")
            hold = np.arange(a + nhold, b)
            base_n += len(hold)
            base_hits += sum(_slipped_before(ev, int(k), dt) is not None for k in hold[::5]) * 5
            ts = s["settling_time_command"]
            out.append(r)
            if ts is not None and ts <= LATE_AFTER:
                continue
            if s["band_pct"] > 100.0 * 0.05 + 1e-9:
                r["cause"] = "band"
                continue
            if not inside.any():
                r["cause"] = "never"
                continue
            outside = np.nonzero(~inside)[0]
            last = outside[-1]
            r["last_exit"] = float(last * dt)
            # what the force did at the last exit: its slow mean there against the remainder
            k = int(last)
            lo, hi = max(0, k - nslow // 2), min(len(e), k + nslow // 2 + 1)
            m = float(np.median(e[lo:hi]))  # a median: a short excursion does not move it
            r["drift"], r["ripple"] = m, float(e[k] - m)
            others = [o for i, es in enumerate(edges_of) if i != j for o in es
                      if a + k - int(round(COUPLING_WINDOW / dt)) <= o <= a + k]
            if others:
                r["cause"] = "coupling"
            elif abs(m) >= abs(e[k] - m):
                r["cause"] = "drift"
            else:
                jt = _slipped_before(ev, a + k, dt)
                r["cause"], r["joint"] = ("stick-slip", jt + 1) if jt is not None else ("ripple", None)
    if out:
        out[0]["_slip_base_rate"] = base_hits / base_n if base_n else float("nan")
    return out


def summary(steps: list[dict], base_rates=()) -> dict:
    """Counts over ``steps`` (step_causes' dicts of several runs): steps, settled within LATE_AFTER, late,
    unsettled, per cause the number of late or unsettled steps, the median settling time of the settled ones,
    the mean |offset| over the hold, the mean base rate of the slip test; and the steps that a centred 50 ms
    mean would have settled (reaching past the next edge), their median, and the mean |shift| of the last
    sample by it."""
    ts = [s["settling_time_command"] for s in steps if s["settling_time_command"] is not None]
    tc = [s["settled_centred"] for s in steps if s["settled_centred"] is not None]
    return {"steps": len(steps), "settled": len(ts), "fast": sum(t <= LATE_AFTER for t in ts),
            "settled_centred": len(tc), "median_centred": float(np.median(tc)) if tc else float("nan"),
            "lookahead": float(np.mean([abs(s["lookahead"]) for s in steps])),
            "late": sum(t > LATE_AFTER for t in ts), "unsettled": len(steps) - len(ts),
            "median": float(np.median(ts)) if ts else float("nan"),
            "causes": {c: sum(s["cause"] == c for s in steps) for c in CAUSES},
            "joints": {j: sum(s["cause"] == "stick-slip" and s["joint"] == j for s in steps) for j in (1, 2, 3)},
            "offset": float(np.mean([abs(s["offset"]) for s in steps])),
            "band_trend": float(np.mean([s["pre_trend"] for s in steps if s["cause"] == "band"] or [np.nan])),
            "base_rate": float(np.mean(base_rates)) if len(base_rates) else float("nan"),
            "sensing": {g: _sensing_means([s for s in steps if _group(s) == g]) for g in SENSING_GROUPS}}


#: the step groups of the sensing table: settled within LATE_AFTER, and per cause of the others
SENSING_GROUPS = ("settled <= 0.30 s",) + CAUSES


def _group(s: dict) -> str:
    return s["cause"] if s["cause"] is not None else SENSING_GROUPS[0]


def _sensing_means(steps: list[dict]) -> dict:
    keys = ("slip", "slip_transient", "R", "R_transient", "sensing_var", "sensing_var_transient")
    # medians: 4.1's last board step runs through the wrist's sinusoid (tens of mm/s, R ~50 N^2) and would set a mean
    return {"n": len(steps), **{k: float(np.median([s.get(k, np.nan) for s in steps])) if steps else float("nan")
                                for k in keys}}


def run_steps(scenes=("paper_4_2_static", "paper_4_2_moving"), seeds=range(1, 7), mods=None, progress=None) -> dict:
    """step_causes of every scene and seed (the scenario's TOML with ``mods`` applied, default the
    fidelity table's best variant: compensation, extraction, command-aware observer)."""
    from multicontact import fidelity as F
    from multicontact.experiment import run_scenario
    from multicontact.scenario import load_scenario, parse_scenario
    mods = (F._compensate, F._extract, F._command_aware) if mods is None else mods
    res = {}
    for name in scenes:
        sc0 = load_scenario(name)
        data = tomllib.loads(Path(sc0.path).read_text())
        steps, rates = [], []
        for seed in seeds:
            d = copy.deepcopy(data)
            d["seed"] = int(seed)
            for f in mods:
                f(d)
            st = step_causes(run_scenario(parse_scenario(d, sc0.path)).log)
            rates.append(st[0].pop("_slip_base_rate"))
            for s in st:
                s["seed"] = int(seed)
            steps += st
            if progress is not None:
                print(f"  {name} seed {seed}", file=progress, flush=True)
        res[name] = {"steps": steps, "summary": summary(steps, rates)}
    return res


def markdown(res: dict, per_step: bool = False, sensing: bool = False) -> str:
    """The summary table per scene; ``sensing``: also the mean slip speed, on-line R and sensing variance of the
    steps per group (settled early, or the cause of the others); ``per_step``: one row per step."""
    head = ("| scene | steps | settled <= 0.30 s | late | unsettled | median [s] | band | never | drift | "
            "stick-slip (joints 1/2/3) [base rate] | ripple | coupling | mean abs hold offset [N] | settled with a "
            "centred mean past the next edge (median [s]) | mean abs shift of the last sample by it [N] |")
    lines = [head, "|" + "---|" * 15]
    for name, r in res.items():
        s = r["summary"]
        c, jt = s["causes"], s["joints"]
        lines.append(f"| {name} | {s['steps']} | {s['fast']} | {s['late']} | {s['unsettled']} | {s['median']:.2f} | "
                     f"{c['band']} | {c['never']} | {c['drift']} | {c['stick-slip']} "
                     f"({jt[1]}/{jt[2]}/{jt[3]}) [{100 * s['base_rate']:.0f} %] | {c['ripple']} | {c['coupling']} | "
                     f"{s['offset']:.3f} | {s['settled_centred']} ({s['median_centred']:.2f}) | "
                     f"{s['lookahead']:.3f} |")
    if sensing:
        lines += ["", "| scene | steps (medians over them:) | slip speed [mm/s], segment / first 0.3 s | on-line R "
                  "[N^2], segment / first 0.3 s | sensing model's variance (noise + roughness) [N^2], segment / first "
                  "0.3 s |", "|" + "---|" * 5]
        for name, r in res.items():
            for g, m in r["summary"]["sensing"].items():
                if m["n"]:
                    lines.append(f"| {name} | {g}: {m['n']} | {m['slip']:.1f} / {m['slip_transient']:.1f} | "
                                 f"{m['R']:.2f} / {m['R_transient']:.2f} | {m['sensing_var']:.2f} / "
                                 f"{m['sensing_var_transient']:.2f} |")
    if per_step:
        lines += ["", "| scene | seed | contact | t [s] | band [%] | first in [s] | settled [s] | last exit [s] | cause | "
                  "drift / ripple at the exit [N] | hold offset [N] | p_hat mean / std | shift of the last sample [N] | "
                  "settled with the centred mean [s] |" + (" slip [mm/s] / R [N^2], segment |" if sensing else ""),
                  "|" + "---|" * (15 if sensing else 14)]
        f = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        for name, r in res.items():
            for s in r["steps"]:
                cause = s["cause"] or "-"
                if s["cause"] == "stick-slip":
                    cause += f" (joint {s['joint']})"
                lines.append(f"| {name} | {s['seed']} | {s['contact']} | {s['t']:.1f} | {s['band_pct']:.1f} | "
                             f"{f(s['first_in'])} | {f(s['settling_time_command'])} | {f(s['last_exit'])} | {cause} | "
                             f"{s['drift']:+.2f} / {s['ripple']:+.2f} | {s['offset']:+.3f} | "
                             f"{s['p_hat_mean']:+.3f} / {s['p_hat_std']:.3f} | {s['lookahead']:+.3f} | "
                             f"{f(s['settled_centred'])} |" +
                             (f" {s.get('slip', np.nan):.1f} / {s.get('R', np.nan):.2f} |" if sensing else ""))
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------------------
# The README's two step tables (section "Fidelity": 4.2 and 4.1 step by step), as the README prints them:
#   python -m multicontact.fidelity_steps   (about 50 s on 2 quiet cores, 1.5 min on one)

#: 4.2: (label of the first row, of the others, the options of `multicontact fidelity --steps` as fidelity.steps_mods')
README_VARIANTS_42 = (
    ("command-aware observer", "command-aware observer", {}),
    ("+ velocity-aided observer", "+ velocity-aided observer", {"velocity_aided": True}),
    ("... + estimated stiffness in the velocity aid (`--velocity-stiffness estimated`)",
     "... + estimated stiffness in the velocity aid", {"velocity_aided": True, "velocity_stiffness": "estimated"}),
    ("... with k_s x 0.9 (`--stiffness-scale 0.9`, a diagnostic)", "... with k_s x 0.9",
     {"velocity_aided": True, "stiffness_scale": 0.9}))


#: 4.1: the rows of the fidelity table (1-based) and their labels
README_VARIANTS_41 = ((1, "paper law"), (9, "... + estimated stiffness in the velocity aid"),
                      (10, "... + hold q_f = 1e-2"))
README_SEEDS = (range(1, 7), range(7, 13))


def _cells(s: dict) -> list[str]:
    """settled <= 0.30 s | late | not settled | median | band | drift (never) | stick-slip (joints) [base rate] |
    ripple | mean abs hold offset of one summary, as the README's tables print them."""
    c, jt = s["causes"], s["joints"]
    drift = f"{c['drift']}" + (f" ({c['never']} never)" if c["never"] else "")
    joints = [str(j) for j in (1, 2, 3) if jt[j]]
    stick = f"{c['stick-slip']}" + (f" (joint{'s' if len(joints) > 1 else ''} {', '.join(joints)})" if joints else "")
    return [f"{s['fast']} of {s['steps']}", f"{s['late']}", f"{s['unsettled']}", f"{s['median']:.2f}", f"{c['band']}",
            drift, f"{stick} [{100 * s['base_rate']:.0f} %]", f"{c['ripple']}", f"{s['offset']:.3f}"]


def _seeds_label(seeds) -> str:
    return f"{seeds[0]}-{seeds[-1]}"


def _readme_job(job):
    """(kind, index, seeds) -> summaries by scene, in a worker process (the mods are rebuilt there: closures do
    not pickle)."""
    from multicontact import fidelity as F
    kind, i, seeds = job
    if kind == "4.2":
        res = run_steps(seeds=seeds, mods=F.steps_mods(**README_VARIANTS_42[i][2]))
    else:
        res = run_steps(scenes=("paper_4_1",), seeds=seeds, mods=F.steps_mods(README_VARIANTS_41[i][0]))
    return {scene: r["summary"] for scene, r in res.items()}


def readme_tables(workers: int | None = None) -> tuple[list[str], list[str]]:
    """The rows (without the header) of the README's 4.2 and 4.1 step tables, today's; the runs in ``workers``
    processes (default one per core)."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor
    jobs = [("4.2", i, seeds) for i in range(len(README_VARIANTS_42)) for seeds in README_SEEDS]
    jobs += [("4.1", i, seeds) for i in range(len(README_VARIANTS_41)) for seeds in README_SEEDS]
    # spawned, not forked: the caller may have threads (a test process with Dask or EGL before it)
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1, mp_context=multiprocessing.get_context("spawn")) as ex:
        out = dict(zip(jobs, ex.map(_readme_job, jobs)))
    rows42, rows41 = [], []
    for i, (first, label, _) in enumerate(README_VARIANTS_42):
        for k, seeds in enumerate(README_SEEDS):
            for scene, s in out[("4.2", i, seeds)].items():
                if s["causes"]["coupling"]:  # the README leaves the column out: it cannot happen in these scenes
                    raise AssertionError(f"{scene}: a step late by coupling")
                name = first if k == 0 and scene == "paper_4_2_static" else label
                rows42.append("| " + " | ".join([name, _seeds_label(seeds), "4.2 " + scene.split("_")[-1]] + _cells(s)
                                                + [f"{s['settled_centred']} ({s['median_centred']:.2f})"]) + " |")
    for i, (_, label) in enumerate(README_VARIANTS_41):
        for seeds in README_SEEDS:
            s = out[("4.1", i, seeds)]["paper_4_1"]
            rows41.append("| " + " | ".join([label, _seeds_label(seeds)] + _cells(s)) + " |")
    return rows42, rows41


if __name__ == "__main__":  # python -m multicontact.fidelity_steps: the README's step tables
    r42, r41 = readme_tables()
    print("\n".join(r42) + "\n\n" + "\n".join(r41))

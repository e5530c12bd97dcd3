"""The paper's steps at the paper's speed despite the PUMA's friction (issue "Fidelity"): the
three paper experiments under the paper's law and with each remedy added in turn, against the
issue's goals.

    multicontact fidelity [--duration S] [--out FILE]
    multicontact fidelity --steps [--scene NAME ...] [--variant N | --velocity-aided [--velocity-stiffness estimated]]
                          [--seeds 1-6] [--stiffness-scale S] [--per-step] [--sensing] [--out FILE]

``--steps``: why each step of 4.2 static / moving (``--scene``: the scenes named, e.g. paper_4_1) settles
late or not at all (fidelity_steps.py), under the variant of row N of the table (``--variant N``) or
the command-aware observer's variant (with ``--velocity-aided``: the velocity-aided one, ``--velocity-stiffness
estimated``: with its stiffness estimated) over the seeds;
``--stiffness-scale``: every contact's model_stiffness times S (a diagnostic, not a remedy: the scenes'
system stiffness is 0.86-0.92x the paper's k_s, and a controller is not given it).

Variants (cumulative down to stiffness estimation; the next two add the tangential compensation or the
command-aware observer to friction extraction, not to stiffness estimation, so that each is measured on
its own, and the last two the command-aware friction compensation or the velocity-aided observer to the
command-aware observer; each a change of the scenario's TOML dict, the plant and noise unchanged):

==============================================  ==============================================================
paper law                                       the scenario as shipped
+ joint friction compensation                   ``[compensation] joint_friction = "identify"`` (friction_id.py)
+ friction extraction                           the wrist sensor's ``contact_forces = "extraction"``
+ stiffness estimation                          every contact's ``stiffness_estimation = true``
extraction + tangential friction compensation   ``[compensation] tangential_friction = "measured"`` on top of
                                                friction extraction: J_p^T f_t of the extracted tangential
                                                force in the law (tangential_friction.hpp)
extraction + command-aware observer             on top of friction extraction, every contact's observer quiet
                                                for the hold (``observer_q`` = COMMAND_AWARE_Q: q_f = 1e-4,
                                                q_p = 0.1) and fast for the transient (``observer_edge_q`` = 3,
                                                decaying with 0.2 s after each command edge; aob.md sec. 11)
... + command-aware friction compensation      the same with ``[compensation] joint_friction_edge_fraction``
                                                = 1: the whole identified friction compensated right after a
                                                force command's step, decaying to the hold's 0.8 with 0.2 s;
                                                less friction left to push the OTHER contacts while the step
                                                moves the joints (the coupling, aob.md sec. 11)
extraction + command-aware + velocity-aided     the command-aware observer's variant with every contact's
observer                                        ``observer_velocity_variance`` = VELOCITY_VARIANCE: the contact's
                                                normal velocity (encoders) a second measurement of f_dot / k_s,
                                                so that the active state is not inferred from the readings'
                                                noise (aob.md sec. 12; the cause: ``fidelity --steps``)
... + estimated stiffness in the velocity aid   the same with ``observer_velocity_stiffness = "estimated"``: the
                                                velocity measurement's k_v the AOB's own on-line estimate
                                                (guarded, low-passed, bounded; the gains stay the design's), not
                                                the model's k_s above the scenes' system stiffness (aob.md sec. 13)
... + hold q_f = 1e-2                           the same with the observer's force-state weight q_f = VELOCITY_HOLD_QF
                                                (1e-4 in the command-aware Q): with the rate from the encoders the
                                                force state can follow the readings faster without the wander
                                                (chosen on seeds 1-6 from a scan of q_f 1e-4-3e-2, q_p 0.1-1, edge
                                                q_p 3 / 10; README "Fidelity")
==============================================  ==============================================================

Per experiment and variant: the steps that settle to the COMMANDED force (metrics.py's
``settling_time_command``: the true force, 50 ms mean, inside max(2 % of the step, 3 sigma of the
pre-step ripple), at most 5 % of the step, before the next edge) and their median, the largest
steady-state error of the true force, the largest coupling peak on the other contacts, for
4.1 the force RMS error while the wrist moves, and the largest RMS error of the point tasks (while
moving where the scene moves: the null-space motion, not a goal of the issue); then the goals of
the issue, met or missed.
"""
from __future__ import annotations

import copy
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from multicontact._args import Parser, number, write_table
from multicontact._args import cell as _f

EXPERIMENTS = ("paper_4_1", "paper_4_2_static", "paper_4_2_moving")


def _compensate(d):
    d.setdefault("compensation", {})["joint_friction"] = "identify"


def _extract(d):
    for s in d.get("sensors", {}).values():
        if s.get("type") == "force_torque":
            s["contact_forces"] = "extraction"


def _tangential(d):
    d.setdefault("compensation", {})["tangential_friction"] = "measured"


#: the command-aware observer's hold Q and the q_p right after a command edge (aob.md section 11): chosen on
#: 4.2 static / moving over seeds 1-6 (README "Fidelity"), checked on seeds 7-12
COMMAND_AWARE_Q = [1e-4, 1e-12, 1e-12, 0.1]
COMMAND_AWARE_EDGE_Q = 3.0


def _command_aware(d):
    for c in d.get("contacts", []):
        c["observer_q"] = list(COMMAND_AWARE_Q)
        c["observer_edge_q"] = COMMAND_AWARE_EDGE_Q


#: the compensated fraction of the identified joint friction right after a force command's step and its
#: decay time (aob.md section 11, "Coupling"): chosen on 4.2 static over seeds 1-6 (decay 0.1 or 0.2 s),
#: checked on seeds 7-12
EDGE_FRACTION, EDGE_FRACTION_TIME = 1.0, 0.2


def _command_aware_friction(d):
    d.setdefault("compensation", {}).update(joint_friction_edge_fraction=EDGE_FRACTION,
                                            joint_friction_edge_time=EDGE_FRACTION_TIME)


#: the velocity-aided observer's variance of the normal velocity as a measurement of f_dot / k_s [(m/s)^2]
#: (aob.md section 12): chosen on 4.2 static / moving over seeds 1-6 (1e-7, 1e-6, 3e-6, 1e-5), checked on
#: seeds 7-12
VELOCITY_VARIANCE = 1e-6


def _velocity_aided(d):
    for c in d.get("contacts", []):
        c["observer_velocity_variance"] = VELOCITY_VARIANCE


VELOCITY_STIFFNESS = "estimated"


def _velocity_stiffness_as(mode: str):
    """every contact's ``observer_velocity_stiffness = mode``"""
    def mod(d):
        for c in d.get("contacts", []):
            c["observer_velocity_stiffness"] = mode
    return mod


def _velocity_stiffness(d):
    _velocity_stiffness_as(VELOCITY_STIFFNESS)(d)


#: the velocity-aided observer's hold q_f (the command-aware Q's first entry, 1e-4 there)
VELOCITY_HOLD_QF = 1e-2


def _velocity_hold_qf(d):
    for c in d.get("contacts", []):
        q = list(c.get("observer_q", COMMAND_AWARE_Q))
        q[0] = VELOCITY_HOLD_QF
        c["observer_q"] = q


def _stiffness_scale(scale: float):
    """every contact's model_stiffness x ``scale`` (fidelity --steps --stiffness-scale: a diagnostic)"""
    def mod(d):
        for c in d.get("contacts", []):
            c["model_stiffness"] = scale * float(c.get("model_stiffness", 6000.0))
    return mod


def _stiffness(d):
    for c in d.get("contacts", []):
        c["stiffness_estimation"] = True


def steps_mods(variant: int | None = None, velocity_aided: bool = False, velocity_stiffness: str = "model",
               stiffness_scale: float | None = None) -> tuple:
    """The scenario changes of `multicontact fidelity --steps`: the fidelity table's row ``variant`` (1-based), or
    the command-aware observer's (compensation, extraction, command-aware Q) with the velocity aid and its
    stiffness; then every model stiffness x ``stiffness_scale`` (a diagnostic)."""
    base = tuple(VARIANTS[variant - 1][1]) if variant is not None else \
        (_compensate, _extract, _command_aware) + ((_velocity_aided,) if velocity_aided else ()) + \
        ((_velocity_stiffness_as(velocity_stiffness),) if velocity_stiffness != "model" else ())
    return base + ((_stiffness_scale(stiffness_scale),) if stiffness_scale is not None else ())


#: (label, the changes applied on top of the scenario, cumulative)
VARIANTS = [
    ("paper law", ()),
    ("+ joint friction compensation", (_compensate,)),
    ("+ friction extraction", (_compensate, _extract)),
    ("+ stiffness estimation", (_compensate, _extract, _stiffness)),
    ("extraction + tangential friction compensation", (_compensate, _extract, _tangential)),
    ("extraction + command-aware observer", (_compensate, _extract, _command_aware)),
    ("... + command-aware friction compensation", (_compensate, _extract, _command_aware, _command_aware_friction)),
    ("extraction + command-aware + velocity-aided observer", (_compensate, _extract, _command_aware, _velocity_aided)),
    ("... + estimated stiffness in the velocity aid", (_compensate, _extract, _command_aware, _velocity_aided,
                                                       _velocity_stiffness)),
    ("... + hold q_f = 1e-2", (_compensate, _extract, _command_aware, _velocity_aided, _velocity_stiffness,
                               _velocity_hold_qf)),
]

#: the issue's goals per experiment: (least settled, of, largest median [s] or None, largest ss error [N] or
#: None, largest coupling [N] or None, largest RMS error while moving [N] or None)
GOALS = {"paper_4_2_static": (11, 12, 0.30, 0.25, 1.0, None),
         "paper_4_2_moving": (10, 12, None, None, None, None),
         "paper_4_1": (7, 8, 0.30, None, None, 0.8)}


def row(metrics: dict, point_tasks=()) -> dict:
    """The issue's numbers from compute_metrics' output; and the largest RMS error [m] of the
    point tasks named in ``point_tasks`` (while moving where the scene moves: the null-space
    motion that the tangential friction disturbs)."""
    steps = [s for c in metrics["contacts"].values() for s in c["steps"]]
    ts = [s["settling_time_command"] for s in steps if s["settling_time_command"] is not None]
    coupling = [v for s in steps for v in s["coupling_peak"].values()]
    moving = [c["rms_error_moving"] for c in metrics["contacts"].values()
              if c.get("rms_error_moving_samples", 0) > 0 and math.isfinite(c["rms_error_moving"])]
    return {"steps": len(steps), "settled": len(ts),
            "median": float(np.median(ts)) if ts else float("nan"),
            "ss_error": max((abs(s["ss_error_true"]) for s in steps), default=float("nan")),
            "coupling": max(coupling, default=float("nan")),
            "rms_moving": max(moving, default=float("nan")),
            "task_rms": max((t["rms_error"] for n, t in metrics.get("tasks", {}).items()
                             if n.split("[")[0] in point_tasks), default=float("nan"))}


def goals_met(name: str, r: dict) -> list[str]:
    """The goals of experiment ``name`` that row ``r`` misses (empty: all met)."""
    n, of, med, ss, cp, rms = GOALS[name]
    miss = []
    if r["settled"] < n:
        miss.append(f"settled {r['settled']} of {r['steps']} (goal >= {n} of {of})")
    if med is not None and not r["median"] <= med:
        got = f"{r['median']:.2f} s" if r["median"] == r["median"] else "none settled"
        miss.append(f"median {got} (goal <= {med:.2f})")
    if ss is not None and not r["ss_error"] <= ss:
        miss.append(f"ss error {r['ss_error']:.2f} N (goal <= {ss:.2f})")
    if cp is not None and not r["coupling"] <= cp:
        miss.append(f"coupling {r['coupling']:.2f} N (goal <= {cp:.1f})")
    if rms is not None and not r["rms_moving"] <= rms:
        miss.append(f"RMS while moving {r['rms_moving']:.2f} N (goal <= {rms:.1f})")
    return miss


def fidelity(experiments=EXPERIMENTS, variants=VARIANTS, duration=None, progress=None) -> dict:
    from multicontact.experiment import SimulationDiverged, run_scenario
    from multicontact.metrics import InvalidLog, compute_metrics
    from multicontact.scenario import load_scenario, parse_scenario

    out = {"duration": duration, "rows": []}
    for name in experiments:
        sc0 = load_scenario(name)
        data = tomllib.loads(Path(sc0.path).read_text())
        for label, mods in variants:
            d = copy.deepcopy(data)
            for f in mods:
                f(d)
            t0 = time.perf_counter()
            r = {"experiment": name, "variant": label}
            try:
                sc = parse_scenario(d, sc0.path)
                points = {t.name for t in sc.tasks if t.type == "point"}
                r.update(row(compute_metrics(run_scenario(sc, duration=duration).log), points))
                r["status"] = "ok"
            except (SimulationDiverged, InvalidLog) as e:  # a diverged run is a row, not an abort
                r.update(status="failed", note=str(e))
            r["wall_s"] = time.perf_counter() - t0
            out["rows"].append(r)
            if progress is not None:
                print(f"  {name}, {label}: {r['status']} ({r['wall_s']:.1f} s wall)", file=progress, flush=True)
    return out


def markdown(res: dict) -> str:
    lines = ["| experiment | variant | settled to command | median [s] | max ss err [N] | max coupling [N] | "
             "RMS while moving [N] | point task RMS [mm] | goals missed |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        if r["status"] != "ok":
            lines.append(f"| {r['experiment']} | {r['variant']} | FAILED: {r['note']} | | | | | | |")
            continue
        miss = goals_met(r["experiment"], r) if res.get("duration") is None else []
        lines.append(f"| {r['experiment']} | {r['variant']} | {r['settled']} of {r['steps']} | "
                     f"{_f(r['median'], '.2f')} | {_f(r['ss_error'], '.2f')} | {_f(r['coupling'], '.2f')} | "
                     f"{_f(r['rms_moving'], '.2f')} | {_f(1e3 * r['task_rms'], '.2f')} | {'; '.join(miss) or ('none' if res.get('duration') is None else '-')} |")
    return "\n".join(lines) + "\n"


def _seeds(text: str) -> range:
    """FIRST-LAST (or one seed) as a range; a bad one is one line from argparse, exit 2."""
    import argparse
    parts = text.split("-")
    try:
        lo, hi = (int(parts[0]), int(parts[-1])) if len(parts) <= 2 else (None, None)
    except ValueError:
        lo = hi = None
    if lo is None or lo < 0 or hi < lo:
        raise argparse.ArgumentTypeError(f"must be FIRST-LAST with 0 <= FIRST <= LAST, got {text!r}")
    return range(lo, hi + 1)


def _variant(text: str) -> int:
    """A row of VARIANTS, 1-based; a bad one is one line from argparse, exit 2."""
    import argparse
    try:
        i = int(text)
    except ValueError:
        i = 0
    if not 1 <= i <= len(VARIANTS):
        raise argparse.ArgumentTypeError(f"must be a row of the fidelity table, 1-{len(VARIANTS)}, got {text!r}")
    return i


def main(argv=None) -> int:
    ap = Parser(prog="multicontact fidelity",
                description="The paper's experiments under the paper's law and with each remedy of the Fidelity "
                            "issue added in turn (the variants of multicontact.fidelity.VARIANTS: joint friction "
                            "compensation, friction extraction, stiffness estimation, tangential friction "
                            "compensation, the command-aware observer and friction compensation, the velocity-aided "
                            "observer and its estimated stiffness), against the issue's goals.")
    ap.add_argument("--duration", type=number(positive=True, unit="seconds"), default=None,
                    help="simulated time per run [s] (default: each scenario's; goals are judged only then)")
    ap.add_argument("-o", "--out", type=Path, default=None, help="also write the table to this markdown file")
    ap.add_argument("--steps", action="store_true", help="instead: why each step of 4.2 static / moving (or the --scene "
                    "named) settles late or not at all (multicontact.fidelity_steps), per cause")
    ap.add_argument("--seeds", type=_seeds, default=None, help="--steps: noise seeds, FIRST-LAST (default 1-6)")
    ap.add_argument("--velocity-aided", action="store_true", help="--steps: the velocity-aided observer's variant")
    ap.add_argument("--velocity-stiffness", choices=("model", "estimated"), default=None,
                    help="--steps (with --velocity-aided): the velocity measurement's stiffness (the scenario key "
                    "observer_velocity_stiffness)")
    ap.add_argument("--stiffness-scale", type=number(positive=True, unit=""), default=None,
                    help="--steps: every contact's model stiffness times this (a diagnostic)")
    ap.add_argument("--per-step", action="store_true", help="--steps: also one row per step")
    ap.add_argument("--scene", action="append", choices=EXPERIMENTS, default=None,
                    help="--steps: the scene (repeat for several; default paper_4_2_static and paper_4_2_moving)")
    ap.add_argument("--variant", type=_variant, default=None,
                    help="--steps: the variant of the fidelity table by its row, 1-%d (1 = paper law; instead of "
                    "--velocity-aided / --velocity-stiffness)" % len(VARIANTS))
    ap.add_argument("--sensing", action="store_true", help="--steps: also the slip speed, on-line R and sensing "
                    "variance per group of steps (implied by --scene paper_4_1)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    if not a.steps:  # the per-step options mean nothing to the table: say so rather than drop them
        for opt in ("seeds", "velocity_aided", "velocity_stiffness", "stiffness_scale", "per_step", "scene",
                    "variant", "sensing"):
            if getattr(a, opt) not in (None, False):
                ap.error(f"--{opt.replace('_', '-')} needs --steps")
    a.seeds = a.seeds if a.seeds is not None else range(1, 7)
    a.velocity_stiffness = a.velocity_stiffness or "model"
    if a.steps:
        from multicontact import fidelity_steps as FS
        if a.velocity_stiffness != "model" and not a.velocity_aided:
            ap.error("--velocity-stiffness needs --velocity-aided")
        if a.variant is not None and a.velocity_aided:
            ap.error("--variant and --velocity-aided exclude each other")
        mods = steps_mods(a.variant, a.velocity_aided, a.velocity_stiffness, a.stiffness_scale)
        scenes = tuple(a.scene) if a.scene else ("paper_4_2_static", "paper_4_2_moving")
        text = FS.markdown(FS.run_steps(scenes=scenes, seeds=a.seeds, mods=mods, progress=sys.stderr),
                           per_step=a.per_step, sensing=a.sensing or "paper_4_1" in scenes)
        sys.stdout.write(text)
        if a.out is not None and not write_table(a.out, text):
            return 2
        print(f"fidelity --steps: {len(a.seeds)} seeds in {time.perf_counter() - t0:.1f} s wall", file=sys.stderr)
        return 0
    res = fidelity(duration=a.duration, progress=sys.stderr)
    text = markdown(res)
    sys.stdout.write(text)
    if a.out is not None and not write_table(a.out, text):
        return 2
    print(f"fidelity: {len(res['rows'])} runs in {time.perf_counter() - t0:.1f} s wall", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

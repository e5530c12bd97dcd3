"""What a run says on the terminal: one line per contact (its force steps) and the warnings a
user of a force controller needs before trusting the numbers.

Warnings:
* a contact lost (no MuJoCo contact between its geometry and its object after 0.5 s; a contact under
  a life cycle: while loaded);
* per-cycle status bits, counted by kind (a fault, or a rank-deficient contact / task set);
* force steps that did not settle (metrics.py's band);
* a floating base that fell (its balance line: foot slip, tilt, friction ratio, CoP margin);
* a model stiffness outside the observer's margin: the AOB tolerates a true stiffness up to
  about twice its model (it no longer settles at 2x: ``multicontact design``) and slows down
  far below it; a fixed object's stiffness is MuJoCo's contact compliance, far above any model.
``strict_failures`` are the ones ``--strict`` turns into a non-zero exit: a lost contact, a
per-cycle fault bit (a limit hit) or a fall.
"""
from __future__ import annotations

import numpy as np

#: the AOB's stability margin on the true / model stiffness (see the README's design report)
STIFFNESS_MARGIN = (0.25, 2.0)
#: status bits that are faults (the rank bits are reported, not failures)
FAULT_BITS = ("NON_FINITE_STATE", "BAD_SIZE", "DYNAMICS_FAILED", "NON_FINITE_COMMAND", "MEASUREMENT_REJECTED",
              "MISSING_FORCE_CONTROLLER", "NON_FINITE_TORQUE")


def _f(v, spec):
    return "-" if v is None or (isinstance(v, float) and np.isnan(v)) else format(v, spec)


def run_summary(met: dict, log: dict, sc) -> tuple[list[str], list[str], list[str]]:
    """(table lines, warnings, strict failures) of one run."""
    import multicontact as mc
    lines = [f"{'contact':<12} {'steps':>5} {'settled':>7} {'ts median [s]':>13} {'OS max [%]':>10} "
             f"{'|ss err| max [N]':>16} {'coupling max [N]':>16} {'loss [%]':>8}"]
    warn, fail = [], []
    for name, c in met["contacts"].items():
        steps = c["steps"]
        ts = [s["settling_time"] for s in steps if s["settling_time"] is not None]
        os_ = max((s["overshoot_pct"] for s in steps), default=float("nan"))
        ss = max((abs(s["ss_error_true"]) for s in steps), default=float("nan"))
        cp = max((max(s["coupling_peak"].values(), default=0.0) for s in steps), default=float("nan"))
        loss = 100 * c["contact_loss_fraction"]
        lines.append(f"{name:<12} {len(steps):>5} {len(ts):>7} {_f(float(np.median(ts)) if ts else None, '.3f'):>13} "
                     f"{_f(os_, '.1f'):>10} {_f(ss, '.2f'):>16} {_f(cp, '.2f'):>16} {loss:>8.2f}")
        if loss > 0:
            msg = f"contact {name!r} lost in {loss:.2f} % of the samples after 0.5 s"
            warn.append(msg)
            fail.append(msg)
        if c["unsettled"]:
            warn.append(f"contact {name!r}: {c['unsettled']} of {len(steps)} force steps did not settle")
    lines += lifecycle_lines(met)
    bal = met.get("balance")
    if bal:  # a floating base on supports
        lines.append(f"balance: {'FELL' if bal['fell'] else 'standing'} (CoM drop {1e3 * bal['com_drop']:.1f} mm), "
                     f"foot slip {1e3 * bal['max_slip']:.2f} mm, tilt {bal['max_tilt_deg']:.3f} deg, friction ratio "
                     f"{bal['max_friction_ratio']:.2f}, CoP margin {1e3 * bal['min_cop_margin']:.1f} mm, "
                     f"least normal force {bal['min_normal_force']:.0f} N")
        if bal["fell"]:
            msg = f"the robot fell (CoM dropped {1e3 * bal['com_drop']:.0f} mm)"
            warn.append(msg)
            fail.append(msg)
    status = np.asarray(log["status"]).astype(np.int64)
    for flag in mc.Status:
        n = int(np.count_nonzero(status & int(flag)))
        if n:
            msg = f"status {flag.name} in {n} of {len(status)} cycles"
            warn.append(msg)
            if flag.name in FAULT_BITS:
                fail.append(msg)
    lo, hi = STIFFNESS_MARGIN
    for c in sc.contacts:
        o = sc.objects[c.object]
        if o.mount != "spring":
            warn.append(f"contact {c.name!r}: object {c.object!r} is fixed, so the stiffness it sees is MuJoCo's "
                        f"contact compliance, far above the model's {c.model_stiffness:g} N/m")
        elif not lo <= o.stiffness / c.model_stiffness <= hi:
            warn.append(f"contact {c.name!r}: object stiffness {o.stiffness:g} N/m is {o.stiffness / c.model_stiffness:.2g}x "
                        f"the model's {c.model_stiffness:g} N/m, outside the observer's margin {lo:g}-{hi:g}x")
    return lines, warn, fail


#: the paper's experiments as the README's condensed table names them
PAPER_EXPERIMENTS = {"paper_4_1": "4.1", "paper_4_2_static": "4.2 static", "paper_4_2_moving": "4.2 moving"}


def _range(v: list, spec: str, median: bool) -> str:
    """'m (lo-hi)' (median) or 'lo-hi'; one value or all equal: that value; none: '-'."""
    if not v:
        return "-"
    lo, hi = format(min(v), spec), format(max(v), spec)
    span = lo if lo == hi else f"{lo}-{hi}"
    if not median:
        return span
    m = format(float(np.median(v)), spec)
    return m if lo == hi else f"{m} ({span})"


def paper_table(results: dict) -> str:
    """The README's condensed table of the paper's experiments (one row per contact), from the
    metrics of `reproduce`'s runs: the same text in results/summary.md and in the README (a test
    holds the README to it)."""
    rows = ["| experiment | contact | settling (2 % or 3 sigma of the pre-step ripple, <= 5 %) [s], median (range) | "
            "not settled | band [% of step] | overshoot [%], median (range) | max steady-state error [N] | "
            "max coupling peak on the others [N] | contact loss | R not sliding / sliding [N^2] |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for name, label in PAPER_EXPERIMENTS.items():
        if name not in results:
            continue
        for c, cm in results[name]["contacts"].items():
            st = cm["steps"]
            ts = [s["settling_time"] for s in st if s["settling_time"] is not None]
            ss = max((abs(s["ss_error_true"]) for s in st), default=float("nan"))
            cp = max((max(s["coupling_peak"].values(), default=0.0) for s in st), default=float("nan"))
            rows.append(f"| {label} | {c} | {_range(ts, '.2f', True)} | {cm['unsettled']} of {len(st)} | "
                        f"{_range([s['band_pct'] for s in st], '.0f', False)} | "
                        f"{_range([s['overshoot_pct'] for s in st], '.0f', True)} | {_f(ss, '.2f')} | "
                        f"{_f(cp, '.1f')} | {100 * cm['contact_loss_fraction']:.0f} % | "
                        f"{_f(cm.get('R_not_sliding'), '.2f')} / {_f(cm.get('R_sliding'), '.1f')} |")
    return "\n".join(rows) + "\n" if len(rows) > 2 else ""


def _others(e) -> str:
    """The other contacts' largest change [N]; with the paired reading (the run without the event's
    cause, counterfactual.py) beside it."""
    s = f"{_f(max(e['others'].values()), '.2f')} N" if e["others"] else "-"
    p = e.get("others_paired")
    if p:
        s += f" (paired with the run without it: {_f(max(p.values()), '.2f')} N)"
    return s


def _periods(k) -> str:
    """A detection delay in servo periods; < 0: the noisy reading crossed the threshold first."""
    if k is None or (isinstance(k, float) and np.isnan(k)):
        return "- periods after"
    k = int(k)
    return f"{abs(k)} period{'' if abs(k) == 1 else 's'} {'before' if k < 0 else 'after'}"


def lifecycle_lines(met: dict) -> list[str]:
    """One line per life-cycle event of each managed contact, and |tau| against the torque limits."""
    out = []
    for n, c in met.get("lifecycle", {}).items():
        for d in c["detections"]:
            out.append(f"{n}: touch at {d['t']:.3f} s, detected {_periods(d['delay_periods'])} the true "
                       f"force crossed the threshold, first peak {d['first_peak']:.2f} N = {_f(d['peak_ratio'], '.2f')}x "
                       f"the command, others moved {_others(d)}")
        for d in c["losses"]:
            out.append(f"{n}: lost at {d['t']:.3f} s, {_f(d['delay_periods'], 'd')} periods after the true force fell, "
                       f"others moved {_others(d)}, {'made again' if d['remade'] else 'not made again'}")
        for d in c["releases"]:
            out.append(f"{n}: released, free at {d['t']:.3f} s, others moved {_others(d)}")
    tl = met.get("torque_limits")
    if tl:
        out.append(f"torque limits: max |tau_j| / limit_j = {tl['max_ratio']:.3f}, {tl['cycles_beyond']} cycles beyond, "
                   f"{tl.get('limited_cycles', 0)} cycles scaled")
    return out


def lifecycle_markdown(results: dict) -> str:
    """summary.md's life-cycle table (experiments with a managed contact or torque limits); '' if none."""
    rows = []
    for name, met in results.items():
        tl = met.get("torque_limits", {})
        lim = (f"{tl['max_ratio']:.2f} ({tl['cycles_beyond']} beyond, {tl.get('limited_cycles', 0)} scaled)"
               if tl else "-")
        for n, c in met.get("lifecycle", {}).items():
            det = "; ".join(f"{_f(d['delay_periods'], 'd')} / {_f(d['peak_ratio'], '.2f')}x / {_others(d)}"
                            for d in c["detections"]) or "-"
            loss = "; ".join(f"{_f(d['delay_periods'], 'd')} / {_others(d)} / {'yes' if d['remade'] else 'no'}"
                             for d in c["losses"]) or "-"
            rel = "; ".join(_others(d) for d in c["releases"]) or "-"
            rows.append(f"| {name} | {n} | {det} | {loss} | {rel} | {lim} |")
    if not rows:
        return ""
    return "\n" + "\n".join(["## Contact life cycle and torque limits", "",
                      "Per detection: delay after the true force crossed the touch threshold [servo periods], first "
                      "force peak / command, the other contacts' largest change within 0.5 s [N]; per loss: delay "
                      "after the true force fell below loss_fraction x the desired force [periods], the others' "
                      "change [N], made again; per release: the others' change [N]; max |tau_j| / limit_j.", "",
                      "| experiment | contact | detections: delay / peak / others | losses: delay / others / made "
                      "again | releases: others | torque limits |", "|---|---|---|---|---|---|", *rows, ""])

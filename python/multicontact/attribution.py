"""Attribution of the simulated step response: switch one effect off at a time.

    multicontact attribute [SCENARIO] [--duration S] [--out FILE]
    python -m multicontact.attribution [SCENARIO] [--duration S] [--out FILE]

Runs the scenario (a shipped name or a TOML path, default ``paper_4_2_static``) once per
variant below and prints one markdown table: a row per variant, and for every contact the
median and max settling time [s] of the steps that settle, how many steps do not, the
median overshoot [%] and the max |steady-state error| of the TRUE normal force [N] over the
contact's force steps (as ``multicontact.metrics.compute_metrics`` measures them: true force
smoothed by a 50 ms moving average that reads no sample past the step's next edge, band max(2 % of the step, 3 std of the force over
the 0.3 s before the edge); a step whose band would exceed 5 % of the step, or that is not
inside it by the next edge, is "not settled"), plus the contact's loss of contact [% of the
samples after 0.5 s].  The designed settling time is 0.23 s.
A run that diverges is listed as such (exit status 3); the other rows are still printed.

Every variant is a pure function of the scenario's TOML dict (a modified deep copy),
parsed with ``parse_scenario`` and run with ``run_scenario`` with the scenario's seed:

===================  ==================================================================
baseline             the scenario as it is
no joint Coulomb     ``robot.joint_coulomb = false`` (the robot file's frictionloss off)
no joint viscous     ``robot.joint_viscous = false`` (the robot file's joint damping off)
no surface friction  ``objects.*.friction = 0``
no sensor noise      ``sensors.*.noise_variance = 0`` and ``sliding_variance = 0``
no torque delay      ``timing.delay_steps = 0`` (torque applied in the period it is computed)
fixed R              ``contacts[*].variance_estimate = "fixed"``, ``fixed_variance`` =
                     its sensor's ``noise_variance`` (the true static variance; with
                     surface roughness the true variance while sliding is larger)
q_p = 10             ``contacts[*].observer_q = [1e-3, 1e-12, 1e-12, 10]`` (active-state
                     weight 10x the default ``force_control.DEFAULT_Q``)
no friction comp.    ``compensation.joint_friction = "off"`` (skipped when the scenario does not
                     compensate: the controller's identified joint friction compensation)
no tangential comp.  ``compensation.tangential_friction = "off"`` (skipped when the scenario does not
                     compensate: J_p^T f_t of the extracted tangential force, tangential_friction.hpp)
R of the readings    ``contacts[*].variance_estimate = "readings"`` where it is "online": the
                     paper's windowed sample variance of the readings instead of the second
                     differences (which a commanded step does not raise)
no extraction       ``sensors.*.contact_forces = "projection"`` where it is "extraction" (the wrench
                     projected on each normal instead of split by the geometry; the tangential
                     compensation, which needs the extraction, off with it; skipped when no sensor
                     extracts)
no stiffness est.    ``contacts[*].stiffness_estimation = false`` (skipped when none estimates)
no command-aware     ``contacts[*].observer_edge_q`` removed: q_p stays at Q's (the hold value) after a
                     command edge (skipped when no contact raises it; aob.md section 11)
no velocity aid      ``contacts[*].observer_velocity_variance`` removed: the observer reads the force
                     only (skipped when no contact's observer reads the velocity; aob.md section 12)
model stiffness in   ``contacts[*].observer_velocity_stiffness = "model"`` where it is "estimated": the
the velocity aid     velocity measurement's k_v is model_stiffness (skipped when none estimates it;
                     aob.md section 13)
default observer     ``contacts[*].observer_design = "default"`` (skipped when none is noise-aware)
exact model          no joint friction (Coulomb, viscous), no surface friction, no noise:
                     the ``exact=True`` set-up of tests/test_experiments.py
===================  ==================================================================

"fixed R" is skipped (with a note) when the scenario has no sensor noise, since a
fixed R must be > 0.  Not covered: the stiffness of the contact (a property of the
scene, not a switch).
"""
from __future__ import annotations

import copy
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from multicontact._args import Parser, number, write_table
from multicontact._args import cell as _f

DEFAULT_SCENARIO = "paper_4_2_static"
#: active-state weight of the "q_p = 10" variant (default q_p = 1, force_control.DEFAULT_Q)
LARGE_QP = [1e-3, 1e-12, 1e-12, 10.0]


class Skip(Exception):
    """A variant that does not apply to this scenario (the message says why)."""


def _no_coulomb(d):
    d.setdefault("robot", {})["joint_coulomb"] = False


def _no_viscous(d):
    d.setdefault("robot", {})["joint_viscous"] = False


def _no_surface_friction(d):
    for o in d.get("objects", {}).values():
        o["friction"] = 0.0


def _no_noise(d):
    for s in d.get("sensors", {}).values():
        s["noise_variance"] = 0.0
        s["sliding_variance"] = 0.0


def _no_delay(d):
    d.setdefault("timing", {})["delay_steps"] = 0


def _fixed_R(d):
    from multicontact.scenario import SENSOR
    for c in d.get("contacts", []):
        s = d.get("sensors", {}).get(c.get("sensor"), {})
        var = s.get("noise_variance", SENSOR["noise_variance"].default)
        if isinstance(var, (int, float)) and not isinstance(var, bool) and var <= 0:
            raise Skip(f"contact {c.get('name')!r} has no sensor noise (noise_variance = 0): a fixed R must be > 0")
        c["variance_estimate"] = "fixed"
        c["fixed_variance"] = var


def _large_qp(d):
    for c in d.get("contacts", []):
        c["observer_q"] = list(LARGE_QP)


def _no_friction_compensation(d):
    comp = d.get("compensation", {})
    if comp.get("joint_friction", "off") == "off":
        raise Skip("the scenario does not compensate joint friction ([compensation] joint_friction = \"off\")")
    comp["joint_friction"] = "off"


def _no_command_aware_friction(d):
    comp = d.get("compensation", {})
    if comp.get("joint_friction_edge_fraction") is None:
        raise Skip("no command-aware joint friction compensation ([compensation] joint_friction_edge_fraction)")
    comp.pop("joint_friction_edge_fraction")
    comp.pop("joint_friction_edge_time", None)


def _no_tangential_compensation(d):
    comp = d.get("compensation", {})
    if comp.get("tangential_friction", "off") == "off":
        raise Skip("the scenario does not compensate tangential friction ([compensation] tangential_friction = "
                   "\"off\")")
    comp["tangential_friction"] = "off"


def _no_extraction(d):
    on = [s for s in d.get("sensors", {}).values() if s.get("contact_forces", "projection") == "extraction"]
    if not on:
        raise Skip("no sensor extracts its contacts' forces (sensors.*.contact_forces = \"projection\")")
    for s in on:
        s["contact_forces"] = "projection"
    comp = d.get("compensation", {})
    if comp.get("tangential_friction", "off") != "off":
        comp["tangential_friction"] = "off"


def _paper_variance(d):
    for c in d.get("contacts", []):
        if c.get("variance_estimate", "online") == "online":
            c["variance_estimate"] = "readings"


def _contacts_where(d, pred, why: str) -> list:
    """The scene's contacts for which ``pred`` holds; none: the row is skipped (Skip(why))."""
    on = [c for c in d.get("contacts", []) if pred(c)]
    if not on:
        raise Skip(why)
    return on


def _no_stiffness_estimation(d):
    on = _contacts_where(d, lambda c: c.get("stiffness_estimation", False),
                         "no contact estimates its stiffness (contacts[*].stiffness_estimation = false)")
    for c in on:
        c["stiffness_estimation"] = False
        c.pop("stiffness_range", None)


def _no_velocity_aid(d):
    on = _contacts_where(d, lambda c: c.get("observer_velocity_variance") is not None,
                         "no contact's observer reads the normal velocity (contacts[*].observer_velocity_variance)")
    for c in on:
        c.pop("observer_velocity_variance")
        c.pop("observer_velocity_stiffness", None)


def _no_velocity_stiffness(d):
    on = _contacts_where(d, lambda c: c.get("observer_velocity_stiffness", "model") == "estimated",
                         "no contact's velocity aid estimates its stiffness "
                         "(contacts[*].observer_velocity_stiffness)")
    for c in on:
        c["observer_velocity_stiffness"] = "model"


def _no_command_aware(d):
    on = _contacts_where(d, lambda c: c.get("observer_edge_q") is not None,
                         "no contact raises q_p after a command edge (contacts[*].observer_edge_q)")
    for c in on:
        c.pop("observer_edge_q")
        c.pop("observer_edge_time", None)


def _default_observer(d):
    on = _contacts_where(d, lambda c: c.get("observer_design", "default") == "noise_aware",
                         "no contact uses the noise-aware observer design")
    for c in on:
        c["observer_design"] = "default"
        c.pop("ripple_per_sigma", None)
        c.pop("rejection_time", None)


def _exact(d):
    _no_coulomb(d)
    _no_viscous(d)
    _no_surface_friction(d)
    _no_noise(d)


#: (row label, modification of the scenario dict in place; None = unchanged)
VARIANTS = [
    ("baseline", None),
    ("no joint Coulomb friction", _no_coulomb),
    ("no joint viscous friction", _no_viscous),
    ("no surface friction", _no_surface_friction),
    ("no sensor noise", _no_noise),
    ("no torque delay", _no_delay),
    ("fixed R = noise variance", _fixed_R),
    ("q_p = 10", _large_qp),
    ("no joint friction compensation", _no_friction_compensation),
    ("no tangential friction compensation", _no_tangential_compensation),
    ("no friction extraction", _no_extraction),
    ("R = windowed variance of the readings", _paper_variance),
    ("no stiffness estimation", _no_stiffness_estimation),
    ("no command-aware observer", _no_command_aware),
    ("no command-aware friction compensation", _no_command_aware_friction),
    ("no velocity aid", _no_velocity_aid),
    ("model stiffness in the velocity aid", _no_velocity_stiffness),
    ("default observer design", _default_observer),
    ("exact model", _exact),
]


def variant_dict(data: dict, modify) -> dict:
    """A deep copy of the scenario dict with ``modify`` applied (the original is untouched)."""
    d = copy.deepcopy(data)
    if modify is not None:
        modify(d)
    return d


def load_scenario_dict(scenario) -> tuple[dict, Path]:
    """The TOML dict and file of a scenario (shipped name or path), validated by
    ``load_scenario`` (a user error raises ScenarioError)."""
    from multicontact.scenario import load_scenario
    sc = load_scenario(scenario)
    p = Path(sc.path)
    return tomllib.loads(p.read_text()), p


def _contact_row(cm: dict) -> dict:
    ts = np.array([s["settling_time"] for s in cm["steps"]], float)
    tc = np.array([s.get("settling_time_command") for s in cm["steps"]], float)
    os_ = np.array([s["overshoot_pct"] for s in cm["steps"]], float)
    ess = np.array([abs(s["ss_error_true"]) for s in cm["steps"]], float)
    nan = float("nan")
    fin = ts[np.isfinite(ts)]
    fin_c = tc[np.isfinite(tc)]
    return {"n_steps": len(ts), "n_unsettled": int(np.sum(~np.isfinite(ts))),
            "n_unsettled_command": int(np.sum(~np.isfinite(tc))),
            "settling_command_median": float(np.median(fin_c)) if len(fin_c) else nan,
            "settling_median": float(np.median(fin)) if len(fin) else nan,
            "settling_max": float(np.max(fin)) if len(fin) else nan,
            "overshoot_median": float(np.median(os_)) if len(os_) else nan,
            "ss_error_max": float(np.max(ess)) if len(ess) else nan,
            "contact_loss_pct": 100.0 * cm["contact_loss_fraction"]}


def attribute(scenario=DEFAULT_SCENARIO, duration=None, progress=None) -> dict:
    """Run every variant; returns {"scenario", "file", "duration", "contacts", "rows": [
    {"variant", "status" (ok | skipped | diverged), "note", "wall_s", "contacts": {name: row}}]}."""
    from multicontact.experiment import SimulationDiverged, run_scenario
    from multicontact.metrics import InvalidLog, compute_metrics
    from multicontact.scenario import ScenarioError, parse_scenario

    data, path = load_scenario_dict(scenario)
    base = parse_scenario(data, path)
    dur = float(duration if duration is not None else base.duration)
    out = {"scenario": base.name, "file": str(path), "duration": dur,
           "contacts": [c.name for c in base.contacts], "rows": []}
    for label, modify in VARIANTS:
        row = {"variant": label, "status": "ok", "note": "", "wall_s": 0.0, "contacts": {}}
        try:
            d = variant_dict(data, modify)
            sc = parse_scenario(d, path)
            t0 = time.perf_counter()
            res = run_scenario(sc, duration=dur)
            met = compute_metrics(res.log)
            row["wall_s"] = time.perf_counter() - t0
            row["contacts"] = {n: _contact_row(cm) for n, cm in met["contacts"].items()}
            unsettled = sum(r["n_unsettled"] for r in row["contacts"].values())
            if unsettled:
                row["note"] = f"{unsettled} step(s) not settled (left out of ts)"
        except Skip as e:
            row.update(status="skipped", note=str(e))
        except ScenarioError as e:  # the variant's keys are not valid for this scenario
            if modify is None:  # the scenario itself cannot run: a user error
                raise
            row.update(status="skipped", note=f"not applicable: {e}")
        except (SimulationDiverged, InvalidLog) as e:
            row.update(status="diverged", note=str(e))
        out["rows"].append(row)
        if progress is not None:
            print(f"  {label}: {row['status']} ({row['wall_s']:.1f} s wall)", file=progress, flush=True)
    return out


def markdown(res: dict) -> str:
    names = res["contacts"]
    cols = ["ts med [s]", "ts max [s]", "not settled", "not at command", "OS med [%]", "max abs ss err [N]",
            "loss [%]"]
    head = ["variant"] + [f"{n} {c}" for n in names for c in cols] + ["note"]
    lines = [f"## Attribution: {res['scenario']} ({res['duration']:g} s simulated per variant)", "",
             "One effect off per row (python/multicontact/attribution.py). ts = settling time of the "
             "true normal force (2 % or 3 sigma of the pre-step ripple, <= 5 %; designed 0.23 s) over the steps "
             "that settle; not settled = steps whose band would exceed 5 % or that are not inside it by the next "
             "edge; not at command = steps that do not settle into the band around the commanded force (the "
             "paper's 'reached the commanded force'); OS = overshoot, ss err = steady-state error of the true "
             "force, over each contact's force steps; loss = samples without contact after 0.5 s.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in res["rows"]:
        cells = [r["variant"]]
        for n in names:
            c = r["contacts"].get(n)
            if c is None:
                cells += ["-"] * len(cols)
            else:
                cells += [_f(c["settling_median"], ".2f"), _f(c["settling_max"], ".2f"),
                          f"{c['n_unsettled']} of {c['n_steps']}", f"{c['n_unsettled_command']} of {c['n_steps']}",
                          _f(c["overshoot_median"], ".0f"), _f(c["ss_error_max"], ".2f"),
                          _f(c["contact_loss_pct"], ".1f")]
        note = r["note"] if r["status"] == "ok" else f"{r['status'].upper()}: {r['note']}"
        cells.append(note.replace("|", "/"))
        lines.append("| " + " | ".join(cells) + " |")
    wall = sum(r["wall_s"] for r in res["rows"])
    lines += ["", f"Wall time of the runs: {wall:.1f} s."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = Parser(prog="multicontact attribute",
                                 description="Switch one effect off at a time and tabulate settling, "
                                             "overshoot, steady-state error and contact loss per contact.")
    ap.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO,
                    help=f"shipped scenario name or TOML path (default {DEFAULT_SCENARIO})")
    ap.add_argument("--duration", type=number(positive=True, unit="seconds"), default=None, help="simulated time per variant [s] "
                    "(default: the scenario's)")
    ap.add_argument("-o", "--out", type=Path, default=None, help="also write the table to this markdown file")
    a = ap.parse_args(argv)
    from multicontact.scenario import ScenarioError
    t0 = time.perf_counter()
    try:
        res = attribute(a.scenario, a.duration, progress=sys.stderr)
    except ScenarioError as e:
        print(f"multicontact: error: {e}", file=sys.stderr)
        return 2
    text = markdown(res)
    sys.stdout.write(text)
    if a.out is not None:
        if not write_table(a.out, text):
            return 2
        print(f"wrote {a.out}", file=sys.stderr)
    print(f"attribution of {res['scenario']}: {len(res['rows'])} variants in "
          f"{time.perf_counter() - t0:.1f} s wall", file=sys.stderr)
    return 3 if any(r["status"] == "diverged" for r in res["rows"]) else 0


if __name__ == "__main__":
    sys.exit(main())

"""The log of a run: what :class:`multicontact.experiment.Experiment` records every servo cycle
(``RunResult.log``, saved as ``log.npz`` by ``multicontact run``), key by key.

``LOG_KEYS`` is the one table (key, shape, unit, meaning); ``docs/log_reference.md`` is generated
from it (``python -m multicontact.runlog --reference``) and a test checks that it is current and
that a run's log has exactly these keys.  N = servo cycles, m = contacts (scenario order), K =
motion-task rows (tasks in order; an orientation task has 3 rows, a joint task 1, a point task one
per axis; a CoM task one per axis), nq, nv = the controller's configuration / velocity sizes (a
fixed base: the joints; a floating base: Pinocchio's free flyer, 7 + na and 6 + na), na = the
actuated joints, s = supports (scenario order).

Sign convention: a contact force is the one the robot exerts on the environment along the
contact normal, which points from the robot into the object: positive = the robot pushes (the
paper plots the same forces as negative numbers).

:func:`annotate` adds what a plot or a replay needs from the scenario (the ``meta`` keys: the
controllers, the task types, the timing) and, for the log of a run that diverged
(``SimulationDiverged.log``, cut at the divergence), the per-contact and per-task names that
the experiment adds only at the end of a complete run.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

#: (key, shape, unit, meaning); "meta" rows are written by :func:`annotate`
LOG_KEYS = (
    ("t", "(N,)", "s", "time of the servo cycle (k * control_dt)"),
    ("q", "(N, nq)", "rad (m for slide joints)", "robot joint positions read at the cycle, the controller's "
     "coordinates (a floating base first: base position [m] and quaternion x y z w)"),
    ("qd", "(N, nv)", "rad/s", "robot joint velocities (a floating base first: base linear and angular velocity, "
     "base frame [m/s, rad/s])"),
    ("tau", "(N, na)", "N m", "torque the controller computed at the cycle for the actuated joints (applied "
     "delay_steps periods later)"),
    ("f_desired", "(N, m)", "N", "commanded normal force per contact"),
    ("f_measured", "(N, m)", "N", "normal force the controller read: its sensor's wrench (noise, roughness) "
     "projected on the estimated normal"),
    ("f_true", "(N, m)", "N", "ground truth: MuJoCo's contact force between the contact's geometry and its "
     "object, projected on the estimated normal (never fed back)"),
    ("f_hat", "(N, m)", "N", "the force controller's estimate of the force (AOB / state feedback: observer "
     "state; PI: the measurement)"),
    ("R", "(N, m)", "N^2", "the AOB's on-line (or fixed) measurement-variance estimate; 0 without one"),
    ("active_state", "(N, m)", "m/s^2", "the AOB's active state (estimated input disturbance); 0 without one"),
    ("design_stiffness", "(N, m)", "N/m", "the environment stiffness k_s of the AOB's design in use (the "
     "contact's model_stiffness until on-line stiffness estimation re-designs it or falls back to it); 0 without "
     "an AOB"),
    ("contact_point", "(N, m, 3)", "m", "estimated contact point, world frame"),
    ("normal", "(N, m, 3)", "", "estimated contact normal (unit, world, robot -> object)"),
    ("contact_point_link", "(N, m, 3)", "m", "estimated contact point in its robot link's frame"),
    ("surface_pos", "(N, m, 3)", "m", "origin of the contact's object body, world (its surface point at zero "
     "mount deflection; moves with a spring mount)"),
    ("task_ref", "(N, K)", "m / rad", "motion-task reference per row (point: position along the axis [m]; "
     "joint: angle [rad]; orientation: 0, the error is the signal)"),
    ("task_actual", "(N, K)", "m / rad", "motion-task value per row (orientation: rotation error vector "
     "log(R_d R^T), world [rad])"),
    ("task_error", "(N, K)", "m / rad", "the controller's task error per row, reference - actual "
     "(orientation: the rotation error vector)"),
    ("moving", "(N,)", "0/1", "1 while a motion command moves (a sinusoid running)"),
    ("status", "(N,)", "bit set", "the controller's per-cycle status bits (multicontact.Status; 0 = nominal)"),
    ("ncontacts", "(N, m)", "count", "MuJoCo contacts between the contact's geometry and its object (0 = lost)"),
    ("slip_speed", "(N, m)", "m/s", "tangential speed of the contact point relative to the object"),
    ("sensing_variance", "(N, m)", "N^2", "the sensing model's variance on the normal force: sensor noise + "
     "surface roughness at the current slip"),
    ("com", "(N, 3)", "m", "ground truth: the robot's centre of mass, world (MuJoCo)"),
    ("support_normal_force", "(N, s)", "N", "per support: the controller's predicted normal force f_n"),
    ("support_friction", "(N, s)", "", "per support: the predicted |f_t| / (mu f_n) (> 1: outside the friction "
     "cone)"),
    ("support_cop", "(N, s, 2)", "m", "per support (plane): the predicted centre of pressure in the sole (support "
     "frame x, y)"),
    ("support_pos", "(N, s, 3)", "m", "ground truth: the support frame's origin, world (MuJoCo; slip = its drift)"),
    ("support_z", "(N, s, 3)", "", "ground truth: the support frame's z axis (out of the object), world (tilt = "
     "its angle to the start)"),
    ("support_wrench_true", "(N, s, 6)", "N, N m", "ground truth: the wrench (f, m) the robot applies at the "
     "support point, support frame, from MuJoCo's contact forces on the support's geometry (f_n = -f_z)"),
    ("f_tangential", "(N, m, 3)", "N", "the contact's force across its estimated normal, world, from its sensor's "
     "wrench split by the geometry (sensors with contact_forces = \"extraction\"; NaN for the others)"),
    ("f_tangential_true", "(N, m, 3)", "N", "ground truth: MuJoCo's contact force across the estimated normal, world"),
    ("f_measured_clean", "(N, m)", "N", "the reading before the scenario's reading faults (= f_measured without "
     "faults)"),
    ("q_input", "(N, nq)", "rad (m)", "the joint positions the controller got: q through the encoder faults "
     "(= q without them)"),
    ("qd_input", "(N, nv)", "rad/s", "the joint velocities the controller got (= qd without encoder faults)"),
    ("tau_applied", "(N, na)", "N m", "the torque the plant applied during the period after the cycle (the "
     "delayed tau, clipped by a torque_limit fault)"),
    ("t_servo", "(N,)", "s", "MuJoCo's time at the cycle's reading (= t up to rounding without jitter)"),
    ("fault_active", "(N, F)", "0/1", "per scenario fault (F = [[faults]] entries, in file order): 1 in the "
     "cycles of its window"),
    ("fault_names", "(F,)", "", "each fault as kind:target"),
    ("fault_kinds", "(F,)", "", "each fault's kind"),
    ("fault_windows", "(F, 2)", "s", "each fault's window [t_start, t_end) (inf: to the end; start_gap: 0, 0)"),
    ("contact_phase", "(N, m)", "", "each contact's life-cycle phase after the cycle (mc.ContactPhase: 0 free, "
     "1 approaching, 2 touching, 3 loaded, 4 releasing, 5 lost; -1: no life cycle, always in contact)"),
    ("f_desired_applied", "(N, m)", "N", "the desired force the contact's force controller was handed (a life "
     "cycle: 0 until loaded, the ramps; else f_desired)"),
    ("torque_scaling", "(N, 3)", "", "the factors the controller's torque limits applied to the contact, task and "
     "posture commands (1: not limited)"),
    ("torque_limits", "(na,)", "N m", "the controller's |tau| limits (robot.torque_limits; inf: none; a diverged "
     "run's log with \"model\": NaN)"),
    ("touch_threshold", "(m,)", "N", "each contact's touch threshold k_sigma sigma (NaN: no life cycle)"),
    ("loss_fraction", "(m,)", "", "each contact's loss_fraction (lost below it x the desired force; NaN: no life "
     "cycle)"),
    ("contact_names", "(m,)", "", "contact names, in the column order of every (N, m) array"),
    ("support_names", "(s,)", "", "support names, in the column order of every (N, s) array"),
    ("support_half_sizes", "(s, 2)", "m", "each support's sole half sizes along its x, y (CoP limits; 0 for a "
     "point support)"),
    ("support_mu", "(s,)", "", "each support's friction coefficient (of the friction-cone check)"),
    ("task_names", "(K,)", "", "task row names: TASK[row]"),
    ("designed_settling_time", "(m,)", "s", "each contact's designed 2 % settling time"),
    ("noise_variance", "(m,)", "N^2", "each contact's sensor noise variance (scenario)"),
    ("sliding_variance", "(m,)", "N^2", "each contact's sensor roughness variance at full slip (scenario)"),
    ("sliding_speed_ref", "(m,)", "m/s", "slip speed at which the roughness variance is reached (scenario)"),
    # meta (annotate)
    ("scenario_name", "()", "", "meta: the scenario's name"),
    ("control_dt", "()", "s", "meta: servo period"),
    ("delay_steps", "()", "periods", "meta: torque delay of the plant"),
    ("controller", "(m,)", "", "meta: each contact's force controller (aob, state_feedback, pi)"),
    ("model_stiffness", "(m,)", "N/m", "meta: each contact's model stiffness k_s (its controller's design)"),
    ("task_types", "(K,)", "", "meta: each task row's task type (point, joint, orientation, com)"),
    ("diverged_at", "()", "s", "meta: time at which the run diverged (NaN: it did not)"),
)

#: the keys every complete log from Experiment.run has (the rest are annotate's)
RUN_KEYS = tuple(k for k, _, _, doc in LOG_KEYS if not doc.startswith("meta:"))
#: the keys a log must hold to be a run's at all (every build wrote them; a reader of more says which is missing)
CORE_KEYS = ("t", "q", "qd", "tau", "f_desired", "f_measured", "f_true", "contact_names")
META_KEYS = tuple(k for k, _, _, doc in LOG_KEYS if doc.startswith("meta:"))

#: unit of a task row's value by task type
TASK_UNITS = {"point": "m", "joint": "rad", "orientation": "rad", "com": "m"}


def task_rows(sc) -> list[tuple[str, str]]:
    """(row name, task type) per motion-task row of a scenario, in the log's order."""
    out = []
    for t in sc.tasks:
        n = 3 if t.type == "orientation" else (1 if t.type == "joint" else len(t.axes))
        out += [(f"{t.name}[{j}]", t.type) for j in range(n)]
    return out


def annotate(log: dict, sc, diverged_at: float | None = None) -> dict:
    """The log with the meta keys from the scenario ``sc`` (and, for a log cut at a divergence,
    the names and per-contact constants that a complete run's log carries).  A new dict; the
    arrays are not copied."""
    L = dict(log)
    rows = task_rows(sc)
    sens = [sc.sensors[c.sensor] for c in sc.contacts]
    fill = {
        "contact_names": np.array([c.name for c in sc.contacts]),
        "support_names": np.array([s.name for s in getattr(sc, "supports", [])], dtype=str),
        "support_half_sizes": np.array([s.half_sizes if s.half_sizes is not None else (np.nan, np.nan)
                                        for s in getattr(sc, "supports", [])], float).reshape(-1, 2),
        "support_mu": np.array([s.mu for s in getattr(sc, "supports", [])], float),
        "task_names": np.array([r for r, _ in rows], dtype=str),
        "designed_settling_time": np.array([c.settling_time for c in sc.contacts], float),
        "noise_variance": np.array([s.noise_variance for s in sens], float),
        "sliding_variance": np.array([s.sliding_variance for s in sens], float),
        "sliding_speed_ref": np.array([s.sliding_speed_ref for s in sens], float),
    }
    fl = getattr(sc, "faults", [])
    fill["fault_names"] = np.array([f"{f.kind}:{f.target if isinstance(f.target, str) else ','.join(f.target)}"
                                    if f.kind != "jitter" else "jitter" for f in fl], dtype=str)
    fill["fault_kinds"] = np.array([f.kind for f in fl], dtype=str)
    fill["fault_windows"] = np.array([(0.0, 0.0) if f.kind == "start_gap" else (f.t_start, f.t_end) for f in fl],
                                     float).reshape(-1, 2)
    # issue 10 (a complete run has the controller's own values): the scenario's limits and life cycles
    lim = sc.robot.torque_limits if hasattr(sc.robot, "torque_limits") else "none"
    na = np.asarray(L["tau"]).shape[1] if "tau" in L and np.ndim(L["tau"]) == 2 else 0
    fill["torque_limits"] = (np.asarray(lim, float) if isinstance(lim, list) else
                             np.full(na, np.inf if lim == "none" else np.nan))
    from multicontact import ContactLifecycle
    life = [c if getattr(c, "lifecycle", False) else None for c in sc.contacts]
    var = [(c.lifecycle_noise_variance or s.noise_variance or ContactLifecycle().noise_variance) if c else np.nan
           for c, s in zip(life, sens)]
    fill["touch_threshold"] = np.array([c.k_sigma * np.sqrt(v) if c else np.nan for c, v in zip(life, var)], float)
    fill["loss_fraction"] = np.array([c.loss_fraction if c else np.nan for c in life], float)
    for k, v in fill.items():
        L.setdefault(k, v)
    L["scenario_name"] = np.array(sc.name)
    L["control_dt"] = np.array(float(sc.timing.control_dt))
    L["delay_steps"] = np.array(int(sc.timing.delay_steps))
    L["controller"] = np.array([c.controller for c in sc.contacts])
    L["model_stiffness"] = np.array([c.model_stiffness for c in sc.contacts], float)
    L["task_types"] = np.array([ty for _, ty in rows], dtype=str)
    L["diverged_at"] = np.array(float("nan") if diverged_at is None else float(diverged_at))
    return L


def save_log(path, log: dict) -> Path:
    """``log.npz`` (compressed)."""
    path = Path(path)
    np.savez_compressed(path, **log)
    return path


def load_log(path) -> dict:
    """A saved log as a dict of arrays (0-d arrays for the scalars)."""
    with np.load(path, allow_pickle=False) as z:
        try:
            return {k: z[k] for k in z.files}
        except ValueError:  # numpy's "Object arrays cannot be loaded when allow_pickle=False"
            raise ValueError("not a multicontact log.npz (it holds pickled objects)") from None


def reference_markdown() -> str:
    out = ["# Run log reference", "",
           "Generated from `multicontact.runlog.LOG_KEYS` (`python -m multicontact.runlog --reference`); do not "
           "edit by hand. `RunResult.log` and `log.npz` (written by `multicontact run` / `reproduce`, re-drawn "
           "by `multicontact plot LOG`) hold these arrays. N = servo cycles, m = contacts (scenario order), "
           "K = motion-task rows, nq / nv = the controller's configuration / velocity sizes, na = actuated "
           "joints, s = supports. Forces are positive when the robot pushes; every normal "
           "points from the robot into the environment. The `meta:` keys come from the scenario "
           "(`multicontact.runlog.annotate`, done by the command line); a run that diverged keeps its log up "
           "to the divergence, with `diverged_at` set.", "",
           "| key | shape | unit | meaning |", "|---|---|---|---|"]
    out += [f"| `{k}` | {s} | {u} | {d} |" for k, s, u, d in LOG_KEYS]
    return "\n".join(out) + "\n"


if __name__ == "__main__":  # python -m multicontact.runlog --reference
    import sys
    if sys.argv[1:] == ["--reference"]:
        sys.stdout.write(reference_markdown())
    else:
        sys.exit("usage: python -m multicontact.runlog --reference")

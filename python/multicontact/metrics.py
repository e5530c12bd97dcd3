"""Metrics of a logged experiment (experiment.py log dict / log.npz).

All force metrics use the TRUE normal force (MuJoCo's contact force projected on the contact
normal, noise free) smoothed by a 50 ms moving average (SMOOTH_SAMPLES), centred except at a
step's segment end (below): the loop turns the sensor noise into a ripple on the true force.

Per step of a contact's force command (an edge of its square wave; the segment runs to the
next command edge of any contact; the segment's smoothed force reads no sample past that edge,
``smooth_until``: a step is judged before the next edge, not on the answer to the next command):
  settling_time  last time |f - f_final| leaves the band (f_final = mean of the segment's last
                 30 %).  band = max(2 % of |step|, 3 std of f over the PRE-STEP window: the
                 steady state of the previous level, PRE_STEP_WINDOW before the edge, cut at
                 the previous command edge of any contact).  ``band_pct`` = band / |step| in %.
                 If the band needed exceeds MAX_BAND_FRAC (5 %) of the step, or f has not
                 entered the band by the next edge, or f_final has not moved by half the step from
                 the pre-step mean (``followed`` False: a force held by stiction is "inside a band
                 around its own final value" at once, which is no step response), the step is NOT
                 SETTLED: settling_time is None (left out of medians, counted in ``unsettled``).
  settling_time_command  the same with the band around the COMMANDED force f_d instead of
                 f_final (the paper's "reached the commanded force"): a step with a steady-state
                 error beyond the band never settles by this measure.
  overshoot      % of the step size beyond the final value.
  ss_error       mean(f_true - f_d) and mean(f_measured - f_d) over the segment's last 30 %.
  coupling_peak  per other contact: largest |(f - f_d) - baseline| within COUPLING_WINDOW
                 after the edge (cut at the next command edge of any contact), baseline =
                 mean of (f - f_d) over the BASELINE_WINDOW before the edge: the disturbance
                 the step causes, not the offset the other contact already had.
Per contact: force RMS error while a motion command moves, leaving out EXCLUDE_AFTER_EDGE
(0.7 s) after every force-command edge of any contact (else the step transients dominate);
loss of contact (fraction of samples with no MuJoCo contact after 0.5 s); the on-line
variance estimate R while not sliding (slip speed < NOT_SLIDING_FRAC * sliding_speed_ref)
and while sliding (slip speed >= sliding_speed_ref); the sensing model's variance (sensor
noise + surface roughness) in the same two sets; sliding = the contact point's tangential
travel relative to the surface body (normal component and the surface's own motion removed)
after 0.5 s: largest distance from the point at 0.5 s (sliding_travel) and path length of its
50 ms smoothed track (sliding_path), the fraction of the samples sliding (slip speed >=
sliding_speed_ref), and the contact point's largest travel in the robot link's frame
(link_travel; the forearm: along the link).
Per motion task row: RMS and max tracking error while moving.
Per support (a floating base's feet; logs with support_* arrays): foot slip = largest
horizontal travel of the support point (the component across its start normal) and sink =
largest travel along it (MuJoCo ground truth); tilt = largest angle of the support frame's z to
its start [deg]; from the controller's predicted support forces: the worst friction ratio
|f_t| / (mu f_n), the least normal force, the least centre-of-pressure margin (sole half size
minus |CoP| along x and y; plane supports); the same three from MuJoCo's true support wrench
(``*_true``, after SETTLE_SUPPORTS: the start's contact transient left out).  ``fell``: the
robot's centre of mass dropped more than FALL_DROP below its start height.
"""
from __future__ import annotations

import numpy as np


def step_edges(t, fd, tol=1e-9):
    d = np.abs(np.diff(fd)) > tol
    return [int(i) + 1 for i in np.where(d)[0]]


#: centred moving average [samples] applied to the true force before the force metrics are
#: read: the sensor noise that the loop feeds back makes a ~0.3 N std ripple on the TRUE force
#: (an exact-model run with 0.6 N^2 noise showed "7 % overshoot" and 0.16-0.8 s "settling" that
#: were ripple peaks, not the step response); 25 samples = 50 ms, short against the 0.23 s design.
SMOOTH_SAMPLES = 25
PRE_STEP_WINDOW = 0.3  # [s] ripple estimate before the edge (steady state of the previous level)
MAX_BAND_FRAC = 0.05  # a band above 5 % of the step: "not settled"
FOLLOW_FRAC = 0.5  # a step whose final force moved less than half of it from the pre-step mean: "not settled"
COUPLING_WINDOW = 0.5  # [s]
BASELINE_WINDOW = 0.2  # [s]
EXCLUDE_AFTER_EDGE = 0.7  # [s] left out of the force RMS error while moving
NOT_SLIDING_FRAC = 0.1  # "not sliding": slip speed < 10 % of sliding_speed_ref
FALL_DROP = 0.1  # [m] a centre-of-mass drop below the start height that counts as a fall
SETTLE_SUPPORTS = 0.5  # [s] the true support wrench's metrics start after this


def support_metrics(L: dict) -> dict:
    """Per support: slip, sink, tilt, friction, normal force and CoP margin (see the module doc);
    and the robot's centre-of-mass drop.  Empty without supports."""
    names = [str(x) for x in L.get("support_names", [])]
    if not names:
        return {}
    P, Z = np.asarray(L["support_pos"], float), np.asarray(L["support_z"], float)
    half = np.asarray(L.get("support_half_sizes", np.zeros((len(names), 2))), float).reshape(-1, 2)
    out = {}
    for i, n in enumerate(names):
        d = P[:, i] - P[0, i]
        z0 = Z[0, i] / np.linalg.norm(Z[0, i])
        along = d @ z0
        across = d - along[:, None] * z0
        cosang = np.clip(Z[:, i] @ z0 / np.linalg.norm(Z[:, i], axis=1), -1.0, 1.0)
        cop = np.asarray(L["support_cop"][:, i], float)
        c = {"slip_max": float(np.max(np.linalg.norm(across, axis=1))), "sink_max": float(np.max(np.abs(along))),
             "tilt_max_deg": float(np.degrees(np.max(np.arccos(cosang)))),
             "friction_ratio_max": float(np.max(L["support_friction"][:, i])),
             "normal_force_min": float(np.min(L["support_normal_force"][:, i]))}
        if np.all(half[i] > 0):
            c["cop_margin_min"] = float(np.min(np.minimum(half[i, 0] - np.abs(cop[:, 0]), half[i, 1] - np.abs(cop[:, 1]))))
        if "support_wrench_true" in L and "support_mu" in L:
            t = np.asarray(L["t"], float)
            after = t >= min(SETTLE_SUPPORTS, 0.5 * t[-1])
            w = np.asarray(L["support_wrench_true"][:, i], float)[after]
            fn = -w[:, 2]
            c["normal_force_true_min"] = float(np.min(fn))
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(fn > 0, np.linalg.norm(w[:, :2], axis=1) / (float(L["support_mu"][i]) * fn), np.inf)
                if np.all(half[i] > 0):
                    px, py = np.where(fn > 0, w[:, 4] / fn, np.inf), np.where(fn > 0, -w[:, 3] / fn, np.inf)
                    c["cop_margin_true_min"] = float(np.min(np.minimum(half[i, 0] - np.abs(px), half[i, 1] - np.abs(py))))
            c["friction_ratio_true_max"] = float(np.max(ratio))
        out[n] = c
    return out


def smooth(x, n=SMOOTH_SAMPLES):
    """Centred moving average (edges: shrinking window)."""
    x = np.asarray(x, float)
    if n <= 1 or len(x) < n:
        return x.copy()
    c = np.cumsum(np.concatenate([[0.0], x]))
    h = n // 2
    i = np.arange(len(x))
    lo, hi = np.maximum(0, i - h), np.minimum(len(x), i + h + 1)
    return (c[hi] - c[lo]) / (hi - lo)


def smooth_until(x, i0, i1, n=SMOOTH_SAMPLES):
    """``smooth`` of x over the samples [i0, i1) that reads no sample from i1 on: a step is judged
    before the next edge, and a centred mean at its last samples would reach 24 ms into the answer
    to the next command (its shrinking window there, as at a log's end)."""
    lo = max(0, i0 - n)
    return smooth(np.asarray(x[lo:i1], float), n)[i0 - lo:]


def _settling(t, seg, i0, target, band, max_band):
    """Time after sample i0 from which the segment stays within band of target; None if the band
    exceeds max_band or the segment leaves it at its last sample."""
    if band > max_band + 1e-12:
        return None
    idx = np.where(np.abs(seg - target) > band)[0]
    if not len(idx):
        return 0.0
    return float(t[i0 + idx[-1] + 1] - t[i0]) if idx[-1] + 1 < len(seg) else None


def step_metrics(t, fd, fs, i0, i1, p0, band_frac=0.02, max_band_frac=MAX_BAND_FRAC):
    """One step at sample i0 (segment to i1) of the SMOOTHED true force ``fs``; ``p0`` = first
    sample of the pre-step ripple window (the window is [p0, i0 - SMOOTH_SAMPLES // 2), so the
    centred average does not reach over the edge)."""
    f0, f1 = fd[i0 - 1], fd[i0]
    step = f1 - f0
    seg = fs[i0:i1]
    tail = seg[int(0.7 * len(seg)):]
    pre = fs[p0:max(p0 + 2, i0 - SMOOTH_SAMPLES // 2)]
    ripple = float(np.std(pre)) if len(pre) > 1 else 0.0
    band = max(band_frac * abs(step), 3.0 * ripple)
    final = float(np.mean(tail))  # settling towards the final value (ss error reported separately)
    pre_mean = float(np.mean(pre)) if len(pre) else float(fs[max(i0 - 1, 0)])
    followed = bool((final - pre_mean) * np.sign(step) >= FOLLOW_FRAC * abs(step))
    ts = _settling(t, seg, i0, final, band, max_band_frac * abs(step)) if followed else None
    ts_cmd = _settling(t, seg, i0, f1, band, max_band_frac * abs(step))
    over = (np.max((seg - final) * np.sign(step))) / abs(step) * 100.0
    return {"t": float(t[i0]), "from": float(f0), "to": float(f1), "settling_time": ts,
            "settling_time_command": ts_cmd, "band": band, "followed": followed,
            "band_pct": 100.0 * band / abs(step), "ripple_std_pre": ripple,
            "overshoot_pct": float(max(0.0, over)), "ss_error_true": float(np.mean(tail - f1))}


class InvalidLog(ValueError):
    """A log with non-finite signals (a blown-up run): it must not be summarised."""


def _travel(p):
    """Largest distance of a point track (N, 3) from its first sample [m]."""
    return float(np.max(np.linalg.norm(p - p[0], axis=1))) if len(p) else 0.0


def _path(p):
    """Path length of a point track (N, 3) smoothed like the forces (50 ms) [m]."""
    if len(p) < 2:
        return 0.0
    ps = np.column_stack([smooth(p[:, i]) for i in range(p.shape[1])])
    return float(np.sum(np.linalg.norm(np.diff(ps, axis=0), axis=1)))


def compute_metrics(L: dict, within_segment: bool = True) -> dict:
    """The metrics of a log (module doc). ``within_segment`` False: a step's smoothed force is the centred
    mean of the whole log, reaching 24 ms past the next edge (the metric until 2026-12-16; only for
    comparing with reference data read that way, tests/test_puma_regression.py)."""
    t = L["t"]
    if len(t) < 2:
        raise InvalidLog("log too short to compute metrics")
    # (a reading fault's NaN is not a blown-up run: the reading before the faults is checked then)
    for k in ("q", "qd", "tau", "f_true", "f_measured_clean" if "f_measured_clean" in L else "f_measured",
              "task_error"):
        if k in L and not np.isfinite(L[k]).all():
            first = int(np.where(~np.isfinite(L[k]).reshape(len(t), -1).all(axis=1))[0][0])
            raise InvalidLog(f"log signal {k!r} is not finite from t = {t[first]:.3f} s: the run diverged")
    names = [str(x) for x in L["contact_names"]]
    fd, ft, fm = L["f_desired"], L["f_true"], L["f_measured"]
    fs = np.column_stack([smooth(ft[:, j]) for j in range(ft.shape[1])])
    moving = L["moving"].astype(bool)
    ts_design = L["designed_settling_time"]
    dt = t[1] - t[0]
    res = {"contacts": {}, "tasks": {}}
    win = int(round(COUPLING_WINDOW / dt))
    nbase = int(round(BASELINE_WINDOW / dt))
    npre = int(round(PRE_STEP_WINDOW / dt))
    # a step's segment ends at the next command edge of ANY contact (else the last edge of
    # a square would be judged over the other contacts' steps that follow it)
    all_edges = sorted({e for k in range(fd.shape[1]) for e in step_edges(t, fd[:, k])})
    bounds = [0] + all_edges + [len(t)]
    # per contact (its sensor's roughness model); a scalar in older logs
    vrefs = np.broadcast_to(np.asarray(L.get("sliding_speed_ref", 0.005), float), (len(names),))
    slip = L["slip_speed"] if "slip_speed" in L else np.zeros_like(ft)
    after = t > min(0.5, 0.5 * t[-1])
    near_edge = np.zeros(len(t), bool)
    for e in all_edges:
        near_edge[e:e + int(round(EXCLUDE_AFTER_EDGE / dt))] = True
    for j, n in enumerate(names):
        steps = []
        for a in step_edges(t, fd[:, j]):
            b = next(e for e in bounds if e > a)
            prev = max(e for e in bounds if e < a)
            if b - a < 10:
                continue
            p0 = max(prev, a - npre)
            fsj = fs[:, j].copy()  # the segment smoothed up to its end, not past the next edge
            if within_segment:
                fsj[p0:b] = smooth_until(ft[:, j], p0, b)
            s = step_metrics(t, fd[:, j], fsj, a, b, p0)
            tail = slice(a + int(0.7 * (b - a)), b)
            s["ss_error_measured"] = float(np.mean(fm[tail, j] - fd[tail, j]))
            w1 = min(a + win, b)
            w0 = max(prev, a - nbase)
            s["coupling_peak"] = {}
            for k, o in enumerate(names):
                if k != j:  # the other's force error from the baseline's start to the cut, not past it
                    e = (smooth_until(ft[:, k], w0, w1) if within_segment else fs[w0:w1, k]) - fd[w0:w1, k]
                    s["coupling_peak"][o] = float(np.max(np.abs(e[a - w0:] - np.mean(e[:a - w0]))))
            s["designed_settling_time"] = float(ts_design[j])
            steps.append(s)
        c = {"steps": steps, "unsettled": sum(s["settling_time"] is None for s in steps)}
        # a contact under a life cycle is expected off its surface while free, approaching or lost: it
        # counts as lost only while loaded
        ph = L["contact_phase"][:, j] if "contact_phase" in L else np.full(len(t), -1.0)
        expect = after & ((ph == -1) | (ph == LOADED))
        c["contact_loss_fraction"] = float(np.mean(L["ncontacts"][expect, j] == 0)) if expect.any() else 0.0
        c["min_true_force"] = float(np.min(ft[after, j]))
        sel = moving & ~near_edge
        c["rms_error_moving"] = (float(np.sqrt(np.mean((ft[sel, j] - fd[sel, j]) ** 2))) if sel.any()
                                 else float("nan"))
        c["rms_error_moving_samples"] = int(sel.sum())
        vref = float(vrefs[j])
        still = after & (slip[:, j] < NOT_SLIDING_FRAC * vref)
        slide = after & (slip[:, j] >= vref)
        R = L["R"][:, j]
        c["R_not_sliding"] = float(np.mean(R[still])) if still.any() else float("nan")
        c["R_sliding"] = float(np.mean(R[slide])) if slide.any() else float("nan")
        c["sliding_fraction"] = float(np.mean(slide[after])) if after.any() else 0.0
        if "sensing_variance" in L:  # the sensing model's variance (sensor noise + roughness)
            sv = L["sensing_variance"][:, j]
            c["sensing_variance_not_sliding"] = float(np.mean(sv[still])) if still.any() else float("nan")
            c["sensing_variance_sliding"] = float(np.mean(sv[slide])) if slide.any() else float("nan")
        # sliding: the contact point relative to the surface body, normal component removed
        p = L["contact_point"][:, j]
        if "surface_pos" in L:
            p = p - L["surface_pos"][:, j]
        nrm = L["normal"][:, j]
        pt = p - np.sum(p * nrm, axis=1, keepdims=True) * nrm
        c["sliding_travel"] = _travel(pt[after])
        c["sliding_path"] = _path(pt[after])
        if "contact_point_link" in L:
            c["link_travel"] = _travel(L["contact_point_link"][after, j])
        res["contacts"][n] = c
    for r, n in enumerate([str(x) for x in L["task_names"]]):
        e = L["task_error"][:, r]
        sel = moving if moving.any() else after
        res["tasks"][n] = {"rms_error": float(np.sqrt(np.mean(e[sel] ** 2))), "max_error": float(np.max(np.abs(e[sel]))),
                           "while": "moving" if moving.any() else "static"}
    sup = support_metrics(L)
    if sup:
        res["supports"] = sup
        com_z = np.asarray(L["com"], float)[:, 2]
        drop = float(com_z[0] - np.min(com_z))
        res["balance"] = {"com_drop": drop, "fell": bool(drop > FALL_DROP),
                          "max_slip": max(c["slip_max"] for c in sup.values()),
                          "max_tilt_deg": max(c["tilt_max_deg"] for c in sup.values()),
                          "max_friction_ratio": max(c["friction_ratio_max"] for c in sup.values()),
                          "min_normal_force": min(c["normal_force_min"] for c in sup.values()),
                          "min_cop_margin": min((c["cop_margin_min"] for c in sup.values() if "cop_margin_min" in c),
                                                default=float("nan"))}
        for k, f, key in (("max_friction_ratio_true", max, "friction_ratio_true_max"),
                          ("min_normal_force_true", min, "normal_force_true_min"),
                          ("min_cop_margin_true", min, "cop_margin_true_min")):
            vals = [c[key] for c in sup.values() if key in c]
            if vals:
                res["balance"][k] = f(vals)
    settle = [s["settling_time"] for c in res["contacts"].values() for s in c["steps"]]
    done = [x for x in settle if x is not None]
    cmd = [s["settling_time_command"] for c in res["contacts"].values() for s in c["steps"]]
    cmd_done = [x for x in cmd if x is not None]
    res["summary"] = {"median_settling_time": float(np.median(done)) if done else float("nan"),
                      "max_settling_time": float(np.max(done)) if done else float("nan"),
                      "steps": len(settle), "unsettled": len(settle) - len(done),
                      "median_settling_time_command": float(np.median(cmd_done)) if cmd_done else float("nan"),
                      "unsettled_command": len(cmd) - len(cmd_done)}
    for c in res["contacts"].values():
        c["unsettled_command"] = sum(s["settling_time_command"] is None for s in c["steps"])
    life = lifecycle_metrics(L)
    if life:
        res["lifecycle"] = life
    tl = torque_limit_metrics(L)
    if tl:
        res["torque_limits"] = tl
    return res


# ---------------------------------------------------------------------------- life cycle (issue 10)
FREE, APPROACHING, TOUCHING, LOADED, RELEASING, LOST = range(6)  # mc.ContactPhase, as logged
PEAK_WINDOW = 0.5  # [s] after a detection: the first force peak is the largest true force in it


def _window_end(L: dict, k: int, n: int, dt: float) -> int:
    """End (exclusive) of an event's window: COUPLING_WINDOW after cycle k, cut at the next life-cycle
    event of any contact (a phase change into approaching, touching, releasing, free or lost; the
    touch -> loaded step is part of the join), as a step's segment is cut at the next command edge:
    what the next event does is its own reading, not this one's."""
    ph = np.asarray(L["contact_phase"])
    k1 = min(n, k + int(round(COUPLING_WINDOW / dt)))
    change = (ph[k + 1:k1] != ph[k:k1 - 1]) & np.isin(ph[k + 1:k1], (APPROACHING, TOUCHING, RELEASING, FREE, LOST))
    hit = np.nonzero(change.any(axis=1))[0]
    return k + 1 + int(hit[0]) if hit.size else k1


def _others_change(L: dict, j: int, k: int, fs: np.ndarray, dt: float) -> dict:
    """The other contacts' change of their smoothed true force within COUPLING_WINDOW after cycle
    k (a contact joins or leaves; cut at the next event, _window_end), from their mean over
    BASELINE_WINDOW before it; only contacts in contact then (no life cycle, or loaded) over the
    whole baseline and window."""
    ph = np.asarray(L["contact_phase"])
    names = [str(x) for x in L["contact_names"]]
    k0, k1 = k - int(round(BASELINE_WINDOW / dt)), _window_end(L, k, len(fs), dt)
    out = {}
    for o, n in enumerate(names):
        if o == j or k0 < 0 or not np.all((ph[k0:k1, o] == -1) | (ph[k0:k1, o] == LOADED)):
            continue
        out[n] = float(np.max(np.abs(fs[k:k1, o] - np.mean(fs[k0:k, o]))))
    return out


def _others_paired(L: dict, L0: dict, j: int, k: int, dt: float) -> tuple[dict, dict]:
    """The event's effect on the other contacts, paired: d = smoothed true force of this run minus
    that of ``L0`` (the same scene and seeds without the event's cause); per other contact in contact
    (as in _others_change) the largest |d - mean(d over BASELINE_WINDOW before k)| within
    COUPLING_WINDOW after k (cut at the next event, _window_end), and the largest |d| over the
    baseline (~0 unless the loop is chaotic or the cause acted before the event, e.g. the approach
    before a touch)."""
    ph = np.asarray(L["contact_phase"])
    names = [str(x) for x in L["contact_names"]]
    n = min(len(L["t"]), len(L0["t"]))
    k0, k1 = k - int(round(BASELINE_WINDOW / dt)), (_window_end(L, k, n, dt) if k < n else n)
    change, before = {}, {}
    for o, name in enumerate(names):
        if o == j or k0 < 0 or k >= n or not np.all((ph[k0:k1, o] == -1) | (ph[k0:k1, o] == LOADED)):
            continue
        d = smooth(np.asarray(L["f_true"])[:n, o]) - smooth(np.asarray(L0["f_true"])[:n, o])
        change[name] = float(np.max(np.abs(d[k:k1] - np.mean(d[k0:k]))))
        before[name] = float(np.max(np.abs(d[k0:k])))
    return change, before


def lifecycle_metrics(L: dict, paired=None) -> dict:
    """Per contact under a life cycle (``contact_phase`` >= 0), its events:

    * ``detections``: each approach that ended in a touch: ``delay_periods`` (cycles from the first
      true force above the touch threshold to the cycle that saw the touch; < 0: the reading
      crossed it first, e.g. a load cell's damper term at the impact), ``first_peak`` (the largest true force within PEAK_WINDOW of the
      touch, before a release or a loss) and ``peak_ratio`` (over the command then), ``others``
      (the other contacts' largest change when it joined, N);
    * ``losses``: each loss: ``delay_periods`` (cycles from the true force falling below
      loss_fraction x the desired force of that cycle, for good, to the cycle that declared it lost; NaN:
      it had not fallen, e.g. lost by moving away, or a fading force caught by the fast test), ``others``
      (N), ``remade`` (loaded again later);
    * ``releases``: each release that ended free: ``others`` (N);
    * ``phase_time``: seconds spent in each phase.
    ``paired(kind, contact, t)`` (optional: "join" / "recontact" (a join after a loss) / "loss" / "release",
    the contact's name, the event's
    time) returns the log of the same scene without the event's cause, or None; each event then also has
    ``others_paired`` and ``others_paired_before`` (_others_paired: what the event causes)."""
    if "contact_phase" not in L or not len(L["t"]):
        return {}
    t = np.asarray(L["t"])
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    ph = np.asarray(L["contact_phase"])
    ft = np.asarray(L["f_true"])
    fs = np.column_stack([smooth(ft[:, j]) for j in range(ft.shape[1])]) if ft.size else ft
    fd = np.asarray(L["f_desired"])
    fda = np.asarray(L.get("f_desired_applied", fd))
    thr = np.asarray(L.get("touch_threshold", np.full(ft.shape[1], np.nan)), float)
    names = [str(x) for x in L["contact_names"]]
    out = {}
    for j, n in enumerate(names):
        p = ph[:, j]
        if not (p >= 0).any():
            continue
        det, loss, rel = [], [], []

        def _pair(ev, kind, k, j=j, n=n):
            L0 = paired(kind, n, float(t[k])) if paired is not None else None
            if L0 is not None:
                ev["others_paired"], ev["others_paired_before"] = _others_paired(L, L0, j, k, dt)
        prev = np.concatenate([[p[0]], p[:-1]])
        for k in np.where((p == TOUCHING) & (prev == APPROACHING))[0]:
            k_app = k - 1
            while k_app > 0 and p[k_app - 1] == APPROACHING:
                k_app -= 1
            end = k + int(round(PEAK_WINDOW / dt))
            above = np.where(ft[k_app:end, j] > thr[j])[0]  # may come after the detection (delay < 0)
            k_cross = k_app + int(above[0]) if above.size else None
            stop = np.where((p[k:end] == LOST) | (p[k:end] == RELEASING) | (p[k:end] == FREE))[0]
            end = k + int(stop[0]) if stop.size else min(end, len(t))
            peak = float(np.max(ft[k:end, j]))
            cmd = float(fd[min(end, len(t)) - 1, j])
            det.append({"t": float(t[k]), "delay_periods": (int(k - k_cross) if k_cross is not None else
                                                            float("nan")),
                        "first_peak": peak, "command": cmd, "peak_ratio": peak / cmd if cmd > 0 else float("nan"),
                        "others": _others_change(L, j, int(k), fs, dt)})
            _pair(det[-1], "recontact" if (p[:k] == LOST).any() else "join", int(k))
        for k in np.where((p == LOST) & (prev != LOST))[0]:
            k_l = k - 1
            while k_l > 0 and p[k_l - 1] == LOADED:
                k_l -= 1
            frac = float(L["loss_fraction"][j]) if "loss_fraction" in L else 0.2
            # per sample the desired force then (a square's 15 N is not 5 N's); at the loss the one before
            level = frac * np.r_[fda[k_l:k, j], fda[max(k - 1, 0), j]]
            held = np.where(ft[k_l:k + 1, j] >= level)[0]  # the force's last sample at or above the level
            k_gone = k_l + int(held[-1]) + 1 if held.size and k_l + int(held[-1]) < k else None
            loss.append({"t": float(t[k]), "delay_periods": (int(k - k_gone) if k_gone is not None else float("nan")),
                         "others": _others_change(L, j, int(k), fs, dt),
                         "remade": bool((p[k:] == LOADED).any())})
            _pair(loss[-1], "loss", int(k))
        for k in np.where((p == FREE) & (prev == RELEASING))[0]:
            rel.append({"t": float(t[k]), "others": _others_change(L, j, int(k), fs, dt)})
            _pair(rel[-1], "release", int(k))
        names_ph = ("free", "approaching", "touching", "loaded", "releasing", "lost")
        out[n] = {"detections": det, "losses": loss, "releases": rel,
                  "phase_time": {names_ph[i]: float(np.count_nonzero(p == i) * dt) for i in range(6)}}
    return out


def torque_limit_metrics(L: dict) -> dict:
    """|tau| against the controller's limits (``torque_limits``, finite entries): ``max_ratio`` (the
    largest |tau_j| / limit_j), ``cycles_beyond`` (cycles with some |tau_j| > limit_j), ``limited_cycles``
    (cycles whose torque scaling is below 1)."""
    if "torque_limits" not in L:
        return {}
    lim = np.asarray(L["torque_limits"], float)
    tau = np.asarray(L["tau"])
    fin = np.isfinite(lim)
    if not fin.any() or not tau.size:
        return {}
    r = np.abs(tau[:, fin]) / lim[fin]
    out = {"max_ratio": float(np.max(r)), "cycles_beyond": int(np.count_nonzero((r > 1 + 1e-12).any(axis=1)))}
    if "torque_scaling" in L:
        out["limited_cycles"] = int(np.count_nonzero((np.asarray(L["torque_scaling"]) < 1).any(axis=1)))
    return out


# ---------------------------------------------------------------------------- faults
RECOVERY_DELAY = 1.0    # [s] after the fault ends: the force error is read then ...
RECOVERY_WINDOW = 0.2   # [s] ... as the mean over this window centred there


def status_names(bits: int) -> list[str]:
    """The names of the status bits set in ``bits`` (multicontact.Status; a bit without a name: bit<N>),
    so that bits a newer controller adds are shown too."""
    import multicontact as mc
    named = 0
    out = []
    for f in mc.Status:
        if int(f) and bits & int(f):
            out.append(f.name)
        named |= int(f)
    out += [f"bit{b}" for b in range(64) if bits & ~named & (1 << b)]
    return out


def window_force_error(L: dict, t_mid: float, half: float = RECOVERY_WINDOW / 2) -> float:
    """The largest |mean(f_true - f_desired)| over the contacts in [t_mid - half, t_mid + half]
    (NaN if the log does not reach it)."""
    t = np.asarray(L["t"])
    sel = (t >= t_mid - half) & (t < t_mid + half)
    if not sel.any() or t[-1] < t_mid + half - 1e-9:
        return float("nan")
    e = np.asarray(L["f_true"])[sel] - np.asarray(L["f_desired"])[sel]
    return float(np.max(np.abs(e.mean(axis=0))))


def _window_mean(X: dict, f: np.ndarray, t_mid: float, half: float):
    """Per contact, the mean of ``f`` (rows of log X) over [t_mid - half, t_mid + half); None if the log
    does not reach the window's end."""
    t = np.asarray(X["t"])
    if t[-1] < t_mid + half - 1e-9:
        return None
    return f[(t >= t_mid - half) & (t < t_mid + half)].mean(axis=0)


def paired_force_difference(L: dict, ref: dict, t_mid: float, half: float = RECOVERY_WINDOW / 2) -> float:
    """The largest |mean(f_true - f_true of ``ref``)| over the contacts in [t_mid - half, t_mid + half]:
    per contact, the run against the same case without its faults (same commands, same seeds); NaN if
    either log does not reach the window."""
    a, b = (_window_mean(X, np.asarray(X["f_true"]), t_mid, half) for X in (L, ref))
    return float("nan") if a is None or b is None else float(np.max(np.abs(a - b)))


def excess_force_error(L: dict, ref: dict, t_mid: float, half: float = RECOVERY_WINDOW / 2) -> float:
    """The largest |mean(f_true - f_desired)| - |the same of ``ref``| over the contacts in [t_mid - half,
    t_mid + half]: per contact, how much farther from its command this run's force is than the run
    without the faults (< 0: closer). The PUMA's joint stiction leaves a fault-free contact up to 1.3 N off
    its command (4.2 static, compressed squares), and a fault can leave it stuck elsewhere, nearer the
    command: the paired difference counts that as harm, this does not. NaN if either log does not reach it."""
    a, b = (_window_mean(X, np.asarray(X["f_true"]) - np.asarray(X["f_desired"]), t_mid, half) for X in (L, ref))
    return float("nan") if a is None or b is None else float(np.max(np.abs(a) - np.abs(b)))


def fault_end(sc) -> float | None:
    """When the scenario's faults are over: the latest finite window end (a start gap: 0); None
    without a fault or if one lasts to the end."""
    ends = [0.0 if f.kind == "start_gap" else f.t_end for f in getattr(sc, "faults", [])]
    if not ends or not all(np.isfinite(ends)):
        return None
    return float(max(ends))


def fault_metrics(L: dict, sc, tau_limit=None, reference: dict | None = None, diverged: bool = False) -> dict:
    """A fault run's safety and recovery (also of a log cut at a divergence):
    ``max_tau`` (largest |tau| the controller commanded [N m]), ``status_seen`` (the status bits of any
    cycle, '|'-joined), ``ok_beyond_limits`` (cycles with status 0 and some |tau_j| > tau_limit_j; NaN
    without limits), ``safe_stop`` (a status bit named *SAFE* seen: 1 / 0; NaN if the controller has
    none), ``fault_end`` [s], ``error_after`` (window_force_error RECOVERY_DELAY after the fault's end)
    and ``error_reference`` (the same window of ``reference``, the run without the faults: its
    steady state), ``paired_after`` (paired_force_difference there: per contact, this run's force against
    the reference's) and ``recovered`` (``paired_after`` <= 1 N and not ``diverged``), ``recovered_unpaired``
    (|error_after - error_reference| <= 1 N: it compares the worst contact of each run, not necessarily
    the same one, and a window on a command edge reads the edge's transient in both), ``excess_after``
    (excess_force_error there: per contact, how much farther from the command than the reference) and
    ``recovered_excess`` (``excess_after`` <= 1 N and not ``diverged``)."""
    import multicontact as mc
    tau = np.asarray(L["tau"])
    st = np.asarray(L["status"]).astype(np.int64)
    seen = int(np.bitwise_or.reduce(st)) if len(st) else 0
    r = {"max_tau": float(np.max(np.abs(tau))) if tau.size else float("nan"),
         "status_seen": "|".join(status_names(seen))}
    if tau_limit is not None and tau.size:
        lim = np.broadcast_to(np.asarray(tau_limit, float), tau.shape[1:])
        r["ok_beyond_limits"] = int(np.count_nonzero((st == 0) & (np.abs(tau) > lim).any(axis=1)))
    else:
        r["ok_beyond_limits"] = float("nan")
    safe = [int(f) for f in mc.Status if "SAFE" in f.name]
    r["safe_stop"] = float(bool(seen & sum(safe))) if safe else float("nan")
    te = fault_end(sc)
    r["fault_end"] = float("nan") if te is None else te
    if te is not None:
        r["error_after"] = window_force_error(L, te + RECOVERY_DELAY)
        r["error_reference"] = (window_force_error(reference, te + RECOVERY_DELAY) if reference is not None
                                else float("nan"))
        r["paired_after"] = (paired_force_difference(L, reference, te + RECOVERY_DELAY) if reference is not None
                             else float("nan"))
        r["excess_after"] = (excess_force_error(L, reference, te + RECOVERY_DELAY) if reference is not None
                             else float("nan"))
        if diverged or not np.isfinite(r["error_after"]):  # diverged (before or after)
            r["recovered"] = r["recovered_unpaired"] = r["recovered_excess"] = 0.0
        elif not np.isfinite(r["error_reference"]):
            r["recovered"] = r["recovered_unpaired"] = r["recovered_excess"] = float("nan")
        else:
            r["recovered"] = float(r["paired_after"] <= 1.0)
            r["recovered_unpaired"] = float(abs(r["error_after"] - r["error_reference"]) <= 1.0)
            r["recovered_excess"] = float(r["excess_after"] <= 1.0)
    else:
        r["error_after"] = r["error_reference"] = r["paired_after"] = r["excess_after"] = float("nan")
        r["recovered"] = r["recovered_unpaired"] = r["recovered_excess"] = float("nan")
    return r

"""Metrics of a logged experiment (experiment.py log dict / log.npz).

Per step of a contact's force command (an edge of its square wave; the segment runs to the
next command edge of any contact):
  settling_time  2 % settling of the TRUE normal force (sensor under the surface,
                 noise free; smoothed by a centred 50 ms moving average, SMOOTH_SAMPLES): last time |f - f_final| (f_final = mean of the segment's last 30 %) leaves max(2 % of |step|, 3 std
                 of f over the segment's last 30 %) — with sensor noise in the loop a
                 pure 2 % band (0.2 N for 10 N) is below the force ripple the noise causes.
  overshoot      % of the step size beyond the final value (same smoothed force).
  ss_error       mean(f_true - f_d) and mean(f_measured - f_d) over the segment's last 30 %.
  coupling_peak  largest |f_true - f_d| of every other contact within 0.5 s of the edge.
Per contact: force RMS error (true) while a motion command moves; loss of contact
(fraction of samples with no MuJoCo contact); on-line variance estimate R mean while
static vs while moving; the sensing model's variance (sensor noise + surface roughness)
static vs while the contact slides (slip speed >= sliding_speed_ref).  Per motion task row: RMS and max tracking error while moving.
"""
from __future__ import annotations

import numpy as np


def step_edges(t, fd, tol=1e-9):
    d = np.abs(np.diff(fd)) > tol
    return [int(i) + 1 for i in np.where(d)[0]]


#: centred moving average [samples] applied to the true force before settling / overshoot are
#: read: the sensor noise that the loop feeds back makes a ~0.3 N std ripple on the TRUE force
#: (an exact-model run with 0.6 N^2 noise showed "7 % overshoot" and 0.16-0.8 s "settling" that
#: were ripple peaks, not the step response); 25 samples = 50 ms, short against the 0.23 s design.
SMOOTH_SAMPLES = 25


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


def step_metrics(t, fd, f, i0, i1, band_frac=0.02):
    f0, f1 = fd[i0 - 1], fd[i0]
    step = f1 - f0
    seg = smooth(f[i0:i1])
    tail = seg[int(0.7 * len(seg)):]
    band = max(band_frac * abs(step), 3.0 * float(np.std(tail)))
    final = float(np.mean(tail))  # settling towards the final value (ss error reported separately)
    out = np.abs(seg - final) > band
    idx = np.where(out)[0]
    ts = float(t[i0 + idx[-1] + 1] - t[i0]) if len(idx) and idx[-1] + 1 < len(seg) else (0.0 if not len(idx) else float("nan"))
    over = (np.max((seg - final) * np.sign(step))) / abs(step) * 100.0
    return {"t": float(t[i0]), "from": float(f0), "to": float(f1), "settling_time": ts, "band": band,
            "overshoot_pct": float(max(0.0, over)), "ss_error_true": float(np.mean(tail - f1))}


class InvalidLog(ValueError):
    """A log with non-finite signals (a blown-up run): it must not be summarised."""


def compute_metrics(L: dict) -> dict:
    t = L["t"]
    if len(t) < 2:
        raise InvalidLog("log too short to compute metrics")
    for k in ("q", "qd", "tau", "f_true", "f_measured", "task_error"):
        if k in L and not np.isfinite(L[k]).all():
            first = int(np.where(~np.isfinite(L[k]).reshape(len(t), -1).all(axis=1))[0][0])
            raise InvalidLog(f"log signal {k!r} is not finite from t = {t[first]:.3f} s: the run diverged")
    names = [str(x) for x in L["contact_names"]]
    fd, ft, fm = L["f_desired"], L["f_true"], L["f_measured"]
    moving = L["moving"].astype(bool)
    ts_design = L["designed_settling_time"]
    res = {"contacts": {}, "tasks": {}}
    win = int(round(0.5 / (t[1] - t[0]))) if len(t) > 1 else 1
    for j, n in enumerate(names):
        edges = step_edges(t, fd[:, j])
        # a step's segment ends at the next command edge of ANY contact (else the last edge of
        # a square would be judged over the other contacts' steps that follow it)
        all_edges = sorted({e for k in range(fd.shape[1]) for e in step_edges(t, fd[:, k])} | {len(t)})
        steps = []
        for a in edges:
            b = next(e for e in all_edges if e > a)
            if b - a < 10:
                continue
            s = step_metrics(t, fd[:, j], ft[:, j], a, b)
            tail = slice(a + int(0.7 * (b - a)), b)
            s["ss_error_measured"] = float(np.mean(fm[tail, j] - fd[tail, j]))
            s["coupling_peak"] = {o: float(np.max(np.abs(ft[a:a + win, k] - fd[a:a + win, k])))
                                  for k, o in enumerate(names) if k != j}
            s["designed_settling_time"] = float(ts_design[j])
            steps.append(s)
        c = {"steps": steps}
        after = t > min(0.5, 0.5 * t[-1])
        c["contact_loss_fraction"] = float(np.mean(L["ncontacts"][after, j] == 0))
        c["min_true_force"] = float(np.min(ft[after, j]))
        if moving.any():
            c["rms_error_moving"] = float(np.sqrt(np.mean((ft[moving, j] - fd[moving, j]) ** 2)))
            c["R_moving"] = float(np.mean(L["R"][moving & after, j]))
        static = (~moving) & after
        c["R_static"] = float(np.mean(L["R"][static, j])) if static.any() else float("nan")
        if "sensing_variance" in L:  # the sensing model's variance (sensor noise + roughness)
            sv = L["sensing_variance"][:, j]
            c["sensing_variance_static"] = float(np.mean(sv[static])) if static.any() else float(np.min(sv))
            slide = after & (L["slip_speed"][:, j] >= float(L.get("sliding_speed_ref", 0.005)))
            c["sensing_variance_sliding"] = float(np.mean(sv[slide])) if slide.any() else float("nan")
            c["R_sliding"] = float(np.mean(L["R"][slide, j])) if slide.any() else float("nan")
        p = L["contact_point"][:, j]
        c["contact_travel"] = float(np.max(np.linalg.norm(p - p[0], axis=1)))
        res["contacts"][n] = c
    for r, n in enumerate([str(x) for x in L["task_names"]]):
        e = L["task_error"][:, r]
        sel = moving if moving.any() else (t > min(0.5, 0.5 * t[-1]))
        res["tasks"][n] = {"rms_error": float(np.sqrt(np.mean(e[sel] ** 2))), "max_error": float(np.max(np.abs(e[sel]))),
                           "while": "moving" if moving.any() else "static"}
    settle = [s["settling_time"] for c in res["contacts"].values() for s in c["steps"]]
    res["summary"] = {"median_settling_time": float(np.nanmedian(settle)) if settle else float("nan"),
                      "max_settling_time": float(np.nanmax(settle)) if settle else float("nan")}
    return res

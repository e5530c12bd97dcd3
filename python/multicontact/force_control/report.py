"""Design report for the per-contact force controllers.

For a specification (2 % settling time, model stiffness k_s, servo period h, input delay
Td) print the gains of the AOB (aob.md section 4) and of the PI baseline (section 6), then
a table of step-response metrics (2 % settling time, overshoot, steady-state error) of

* AOB (active observer),
* state feedback with a plain Kalman observer (the same C++ class with q_p = 0),
* PI force control with normal velocity damping,

on the discrete plant of aob.md (f_ddot = ks_true u, one-sample input delay as a state)
with the true stiffness at 0.5x, 1x, 2x the model and measurement noise of variance
--noise. The controllers simulated are the C++ classes of multicontact._core.

    python -m multicontact.force_control.report --settling-time 0.23 --ks 6000 --h 0.002

``--tradeoff FILE.png`` writes instead the observer's trade-off figure (aob.md section 9,
multicontact.force_control.tradeoff): settling under a 0.5x stiffness mismatch and the true
force's ripple against q_p, measured on the discrete plant with --noise, beside the rule;
with ``--scene SCENARIO`` also measured in that closed-loop scene (tradeoff.scene_scan: every
contact's observer_q scanned, the plant and noise as the scenario has them).

Metrics are taken on the true plant force (not the measurement) after the commanded step.
With noise a single realisation of the force never stays inside a 2 % band of a 10 N step
(0.2 N against a noise of 0.77 N rms that the loop partly passes on), so the step metrics
are those of the ensemble-mean force over --runs noise realisations (seeds seed, seed+1,
...), each realisation with its own on-line R; the last column is the rms deviation of a
single realisation's force from the desired force at steady state (noise passed on to the
force). Settling time: the time after the step from which |f - f_d| stays within 2 % of
the step (``>run`` if never in the simulated time, ``diverged`` if the loop blew up).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .design import (DEFAULT_Q, design_aob, design_pi, discretize, make_aob, make_pi,
                     make_state_feedback)


@dataclass
class StepResult:
    t: np.ndarray          # time since the step [s]
    f: np.ndarray          # true plant force [N]
    y: np.ndarray          # measurements [N]
    u: np.ndarray          # commands
    f_desired: np.ndarray  # desired force [N]
    f_hat: np.ndarray      # controller's force estimate [N]
    R: np.ndarray          # controller's R (nan if it has none)
    phat: np.ndarray       # active state (nan if none)


def simulate(ctrl, ks_true: float, h: float, Td: float | None = None, *, f0: float = 0.0,
             step: float = 10.0, t_pre: float = 0.2, t_post: float = 1.5,
             noise_var: float = 0.0, disturbance: float = 0.0, seed: int | None = 0,
             noise_var_after: float | None = None, reset: bool = True) -> StepResult:
    """Closed loop of one C++ force controller ``ctrl`` with the discrete plant.

    Plant x = [f, f_dot, u_{k-1}] (Td > 0) of f_ddot = ks_true (u + disturbance), at rest
    at f0. Desired force f0 for ``t_pre`` seconds, then f0 + step for ``t_post`` seconds.
    Measurement y_k = f_k + N(0, noise_var) (noise_var_after from the step on, if given).
    Normal velocity passed to the controller: f_dot / ks_true.
    """
    Phi, Gam = discretize(h, ks_true, Td)
    n_pre = int(round(t_pre / h))
    n = n_pre + int(round(t_post / h)) + 1
    rng = np.random.default_rng(seed)
    x = np.zeros(Phi.shape[0])
    x[0] = f0
    if reset:
        ctrl.reset(f0)
    has_obs = hasattr(ctrl, "active_state")
    out = {k: np.empty(n) for k in ("f", "y", "u", "fd", "fh", "R", "p")}
    sd0 = math.sqrt(noise_var)
    sd1 = sd0 if noise_var_after is None else math.sqrt(noise_var_after)
    with np.errstate(all="ignore"):
        for k in range(n):
            fd = f0 + (step if k >= n_pre else 0.0)
            sd = sd1 if k >= n_pre else sd0
            f = x[0]
            y = f + (sd * rng.standard_normal() if sd > 0 else 0.0)
            u = ctrl.update(y, fd, x[1] / ks_true)
            out["f"][k], out["y"][k], out["u"][k], out["fd"][k] = f, y, u, fd
            out["fh"][k] = ctrl.force_estimate()
            out["R"][k] = ctrl.R if has_obs else math.nan
            out["p"][k] = ctrl.active_state if has_obs else math.nan
            x = Phi @ x + Gam * (u + disturbance)
    t = (np.arange(n) - n_pre) * h
    return StepResult(t=t, f=out["f"], y=out["y"], u=out["u"], f_desired=out["fd"],
                      f_hat=out["fh"], R=out["R"], phat=out["p"])


@dataclass
class StepMetrics:
    settling_time: float   # 2 % [s] (inf: never settles in the run, nan: diverged)
    overshoot: float       # [% of the step]
    steady_state_error: float  # mean(f_d - f) over the last 20 % of the run [N]


def step_metrics(res: StepResult, band: float = 0.02) -> StepMetrics:
    after = res.t >= 0.0
    t, f, fd = res.t[after], res.f[after], res.f_desired[after]
    f_start = res.f[~after][-1] if np.any(~after) else f[0]
    step = fd[-1] - f_start
    if not np.all(np.isfinite(f)) or np.max(np.abs(f - fd)) > 1e3 * max(abs(step), 1.0):
        return StepMetrics(math.nan, math.nan, math.nan)
    err = np.abs(f - fd)
    outside = np.nonzero(err > band * abs(step))[0]
    if outside.size == 0:
        ts = 0.0
    elif outside[-1] == len(t) - 1:
        ts = math.inf
    else:
        ts = float(t[outside[-1] + 1])
    over = max(0.0, float(np.max((f - fd[-1]) * np.sign(step)))) / abs(step) * 100.0
    tail = max(1, len(t) // 5)
    sse = float(np.mean(fd[-tail:] - f[-tail:]))
    return StepMetrics(ts, over, sse)


def _fmt(v: float, spec: str) -> str:
    if math.isnan(v):
        return "diverged"
    if math.isinf(v):
        return ">run"
    return format(v, spec)


def run_report(settling_time: float = 0.23, ks: float = 6000.0, h: float = 0.002,
               Td: float | None = None, noise: float = 0.6, seed: int = 0,
               step: float = 10.0, q: tuple = DEFAULT_Q, window: int = 50,
               ratios: tuple = (0.5, 1.0, 2.0), t_post: float = 1.5, runs: int = 100,
               out=None) -> list[dict]:
    """Print the report to ``out`` (default stdout); return the table rows as dicts."""
    out = sys.stdout if out is None else out
    Td = h if Td is None else Td
    aob_d = design_aob(settling_time, ks, h, Td)
    pi_d = design_pi(ks, h, settling_time=settling_time)
    pr = lambda *a: print(*a, file=out)  # noqa: E731
    pr(f"Specification: 2 % settling {settling_time} s, k_s = {ks} N/m, h = {h} s, "
       f"Td = {Td} s, step {step} N, noise variance {noise} N^2, seed {seed}")
    pr(f"AOB / state feedback: wn = {aob_d.wn:.6g} rad/s, poles = "
       + ", ".join(f"{complex(p).real:.6g}" if complex(p).imag == 0 else str(p) for p in aob_d.poles))
    pr("  L  = [" + ", ".join(f"{v:.7g}" for v in aob_d.L) + f"],  Lc = {aob_d.Lc:.7g}")
    pr(f"  Q  = diag({', '.join(f'{v:g}' for v in q)}), window N = {window}, "
       "R on line from the readings' second differences over the window (state feedback: same with q_p = 0)")
    pr(f"PI + velocity damping: triple pole at -{pi_d.wn:.6g} rad/s: kp = {pi_d.kp:.6g}, "
       f"ki = {pi_d.ki:.6g}, kv = {pi_d.kv:.6g}")
    makers = {
        "AOB": lambda: make_aob(aob_d, Q=q, window=window, R_init=max(noise, 1e-4)),
        "state feedback": lambda: make_state_feedback(aob_d, Q=q, window=window,
                                                      R_init=max(noise, 1e-4)),
        "PI": lambda: make_pi(pi_d),
    }
    rows = []
    pr("")
    pr(f"Step metrics of the mean force over {runs} noise realisation(s):")
    pr(f"{'controller':<16}{'ks_true/ks':>11}{'settling [s]':>14}{'overshoot [%]':>15}"
       f"{'ss error [N]':>14}{'ss force rms [N]':>18}")
    for name, make in makers.items():
        for r in ratios:
            fs = []
            for i in range(runs):
                res = simulate(make(), ks * r, h, Td, step=step, noise_var=noise,
                               seed=seed + i, t_post=t_post)
                fs.append(res.f)
            mean = StepResult(**{**res.__dict__, "f": np.mean(fs, axis=0)})
            m = step_metrics(mean)
            tail = max(1, int(np.sum(res.t >= 0)) // 5)
            dev = np.array(fs)[:, -tail:] - res.f_desired[-1]
            rms = float(np.sqrt(np.mean(dev**2))) if np.all(np.isfinite(dev)) else math.nan
            if not math.isfinite(m.overshoot):
                rms = math.nan
            rows.append(dict(controller=name, ratio=r, settling_time=m.settling_time,
                             overshoot=m.overshoot, steady_state_error=m.steady_state_error,
                             force_rms=rms))
            pr(f"{name:<16}{r:>11g}{_fmt(m.settling_time, '.3f'):>14}"
               f"{_fmt(m.overshoot, '.1f'):>15}{_fmt(m.steady_state_error, '+.3f'):>14}"
               f"{_fmt(rms, '.3f'):>18}")
    return rows


def build_parser() -> argparse.ArgumentParser:
    from multicontact._args import Parser, number
    p = Parser(
        prog="multicontact design",
        description="Force-controller design report (AOB, state feedback, PI) for one contact.")
    pos, nonneg = number(positive=True), number(nonneg=True)
    p.add_argument("--settling-time", type=pos, default=0.23, help="2 %% settling time [s]")
    p.add_argument("--ks", type=pos, default=6000.0, help="model stiffness [N/m]")
    p.add_argument("--h", type=pos, default=0.002, help="servo period [s]")
    p.add_argument("--delay", type=nonneg, default=None, help="input delay Td [s] (default h)")
    p.add_argument("--noise", type=nonneg, default=0.6, help="measurement noise variance [N^2]")
    p.add_argument("--seed", type=number(int, nonneg=True), default=0, help="noise seed")
    p.add_argument("--step", type=number(), default=10.0, help="commanded force step [N]")
    p.add_argument("--q", type=nonneg, nargs=4, default=list(DEFAULT_Q),
                   metavar=("Q_F", "Q_FDOT", "Q_U", "Q_P"), help="observer Q diagonal")
    p.add_argument("--window", type=number(int, positive=True), default=50, help="variance window N [samples]")
    p.add_argument("--runs", type=number(int, positive=True), default=100, help="noise realisations averaged")
    p.add_argument("--duration", type=pos, default=1.5, help="simulated time after the step [s]")
    p.add_argument("--tradeoff", metavar="PNG", default=None,
                   help="write the q_p trade-off figure (settling and ripple vs q_p) to PNG and print its table")
    p.add_argument("--scene", metavar="SCENARIO", default=None,
                   help="with --tradeoff: also scan q_p in this scenario (shipped name or TOML path)")
    return p


def run_tradeoff(path, settling_time: float = 0.23, ks: float = 6000.0, h: float = 0.002,
                 noise: float = 0.6, runs: int = 100, seed: int = 0, q_f: float = 1e-3, out=None,
                 scene=None, scene_qps=None) -> list[dict]:
    """The trade-off scan (tradeoff.tradeoff_scan), printed and drawn to ``path``; with
    ``scene`` the scene's scan (tradeoff.scene_scan) beside it."""
    from .tradeoff import SCENE_QP_SCAN, plot_tradeoff, scene_scan, tradeoff_scan
    out = sys.stdout if out is None else out
    if noise <= 0.0:
        raise ValueError("--tradeoff needs --noise > 0 (the ripple is the noise passed on)")
    if scene is not None:  # a bad scenario is reported before the plant's scan runs
        from multicontact.attribution import load_scenario_dict
        load_scenario_dict(scene)
    Path(path).resolve().parent.mkdir(parents=True, exist_ok=True)  # an unwritable place fails before the runs too
    d = design_aob(settling_time, ks, h)
    rows = tradeoff_scan(d, R=noise, q_f=q_f, runs=min(runs, 100), seed=seed)
    print(f"q_p scan, R = {noise} N^2, q_f = {q_f}: measured = discrete plant, on-line R (settling of the "
          f"mean force of {min(runs, 100)} runs, 5 -> 15 N, true stiffness 0.5x; ripple on the exact model); "
          "predicted = steady-state rule (rejection of 0.5 m/s^2 into 0.2 N)", file=out)
    print(f"{'q_p':>10}{'settling [s]':>14}{'ripple [N]':>12}{'rule ripple [N]':>17}{'rule rejection [s]':>20}",
          file=out)
    for r in rows:
        print(f"{r['q_p']:>10.3g}{_fmt(r['settling'], '.3f'):>14}{r['ripple']:>12.3f}"
              f"{r['predicted_ripple']:>17.3f}{_fmt(r['predicted_rejection_time'], '.3f'):>20}", file=out)
    series = {"discrete plant, measured (step at 0.5x stiffness)":
              [(r["q_p"], r["settling"], r["ripple"]) for r in rows],
              "rule, predicted (disturbance rejection)":
              [(r["q_p"], r["predicted_rejection_time"], r["predicted_ripple"]) for r in rows]}
    if scene is not None:
        srows = scene_scan(scene, SCENE_QP_SCAN if scene_qps is None else scene_qps, q_f=q_f)
        print(f"\nscene {scene}: every contact's observer_q = [{q_f:g}, 1e-12, 1e-12, q_p] (plant and noise "
              "of the scenario); settling = median over the steps that settle (to the final value / to the "
              "command), ripple = rms of the raw true force about each segment's line over its last 30 %", file=out)
        print(f"{'q_p':>10}{'settling [s]':>14}{'settled':>10}{'to command [s]':>16}{'settled':>10}{'ripple [N]':>12}",
              file=out)
        for r in srows:
            print(f"{r['q_p']:>10.3g}{_fmt(r['settling'], '.3f'):>14}{r['settled']:>5} of {r['steps']:<2}"
                  f"{_fmt(r['settling_command'], '.3f'):>16}{r['settled_command']:>5} of {r['steps']:<2}"
                  f"{_fmt(r['ripple'], '.3f'):>12}", file=out)
        series[f"scene {scene}, measured (median of the steps that settle)"] = [
            (r["q_p"], r["settling"], r["ripple"]) for r in srows]
    plot_tradeoff(series, path, title=f"AOB observer trade-off (R = {noise} N^2, settling {settling_time} s design)")
    print(f"wrote {path}", file=out)
    return rows


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.tradeoff:
            run_tradeoff(args.tradeoff, args.settling_time, args.ks, args.h, args.noise, args.runs, args.seed,
                         q_f=args.q[0], scene=args.scene)
            return 0
        if args.scene:
            print("multicontact: error: --scene needs --tradeoff", file=sys.stderr)
            return 2
        run_report(args.settling_time, args.ks, args.h, args.delay, args.noise, args.seed,
                   args.step, tuple(args.q), args.window, t_post=args.duration,
                   runs=args.runs)
    except ValueError as e:
        print(f"multicontact: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # the figure's folder cannot be made or written (a file in its path, no permission)
        print(f"multicontact: error: cannot write the figure: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Command line: ``multicontact run SCENARIO [--video] [--paper-signs]``, ``multicontact reproduce``,
``multicontact design [args]``, ``multicontact attribute [SCENARIO] [--duration S] [--out FILE]``
(one effect switched off at a time: multicontact.attribution), ``multicontact validate FILE``
(parse the scenario and build its scene and controller, no simulation), ``multicontact list``
(the shipped scenarios), ``multicontact campaign FILE`` (a sweep over scenario keys on Dask:
multicontact.campaign), ``multicontact render SCENARIO`` (an MP4 of the run, or ``--still`` a PNG
of the set-up: multicontact.render), ``multicontact plot LOG`` (the figures again from a saved
log.npz), ``multicontact --version``.  SCENARIO is a shipped name or a path, with or without ``.toml``.

User errors (bad scenario, missing file, invalid controller set-up from the scenario:
ScenarioError; an output path that cannot be written: OSError) print one line on stderr and exit with status 2, without a traceback.
A run that diverges (non-finite state/torque/log) is a failed experiment: its log up to the
divergence and its figures are still written (no metrics.json), a message on
stderr and exit status 3 (``reproduce`` runs the others, lists the failure in
summary.md and exits 3).  A campaign file error (CampaignError) and rendering that this machine
cannot do (RenderUnavailable: no EGL, no imageio-ffmpeg) are one line and exit status 2 as well.  After a run the terminal shows its metrics and warnings
(multicontact.summary); with ``--strict`` a lost contact or a fault bit exits with status 4.  Anything else is a bug and shows its traceback.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

#: what `reproduce` runs: the paper's three experiments, then the humanoid it was written for
REPRODUCE = ["paper_4_1", "paper_4_2_static", "paper_4_2_moving", "g1_hands", "make_contact", "lose_contact"]


def _json_default(o):
    import numpy as np
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o))


def run_one(scenario, out: Path | None, duration=None, progress=True, figures=True, video=False,
            paper_signs=False):
    """Run one scenario into ``out``: log.npz, metrics.json, figures/ (and video.mp4).  A run that
    diverges still leaves its log (cut at the divergence, ``diverged_at`` set) and figures, then
    raises SimulationDiverged."""
    from multicontact.experiment import SimulationDiverged, run_scenario
    from multicontact.metrics import compute_metrics
    from multicontact.runlog import annotate, save_log
    from multicontact.scenario import load_scenario

    sc = load_scenario(scenario)
    d = sc.duration if duration is None else duration
    if math.isfinite(d) and d > 0 and round(d / sc.timing.control_dt) < 2:  # (others: Experiment's error)
        from multicontact.scenario import ScenarioError
        raise ScenarioError(sc.path, "duration", f"{d:g} s rounds to fewer than the two servo cycles the metrics "
                            f"need (control_dt {sc.timing.control_dt:g} s)")
    out = Path(out) if out is not None else Path("results") / sc.name
    out.mkdir(parents=True, exist_ok=True)  # an output that cannot be written fails before the run
    try:
        res = run_scenario(sc, duration=duration, progress=progress)
    except SimulationDiverged as e:
        if e.log is not None and len(e.log.get("t", ())):
            log = annotate(e.log, sc, diverged_at=e.t)
            save_log(out / "log.npz", log)
            wrote = "log.npz"
            if figures:
                from multicontact.plots import make_figures
                make_figures(log, out / "figures", title=f"{sc.name} (diverged at {e.t:.3f} s)",
                             paper_signs=paper_signs)
                wrote += ", figures/"
            print(f"{sc.name}: diverged at t = {e.t:.3f} s; wrote {out}/ ({wrote}) up to the divergence")
        raise
    log = annotate(res.log, sc)
    save_log(out / "log.npz", log)
    met = compute_metrics(log)
    if any(c["detections"] or c["losses"] or c["releases"] for c in met.get("lifecycle", {}).values()):
        # a join / leave / loss: the other contacts' change also paired with the run without its cause
        from multicontact.counterfactual import paired_runs
        from multicontact.metrics import lifecycle_metrics
        met["lifecycle"] = lifecycle_metrics(log, paired_runs(sc if duration is None else sc.replace(duration=duration)))
    met["speed"] = {"sim_time_s": res.sim_time, "wall_time_s": res.wall_time, "sim_over_wall": res.speed}
    met["scenario"] = {"name": sc.name, "file": sc.path, "description": sc.description}
    (out / "metrics.json").write_text(json.dumps(met, indent=2, default=_json_default))
    if figures:
        from multicontact.plots import make_figures
        make_figures(log, out / "figures", title=sc.name, paper_signs=paper_signs)
    wrote = "log.npz, metrics.json" + (", figures/" if figures else "") + (", video.mp4" if video else "")
    print(f"{sc.name}: wrote {out}/ ({wrote})  "
          f"simulated {res.sim_time:.2f} s in {res.wall_time:.2f} s wall = {res.speed:.1f}x real time")
    from multicontact.summary import run_summary
    lines, warnings, failures = run_summary(met, log, sc)
    print("\n".join(lines))
    for w in warnings:
        print(f"warning: {w}")
    met["strict_failures"] = failures
    if video:
        from multicontact.render import write_video
        write_video(sc, log, out / "video.mp4", progress=progress)
    return met


def _fmt(v, spec=".2f") -> str:
    import math
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


SETTLING_LABEL = "settling (2 % or 3 sigma of the pre-step ripple, <= 5 %)"


def summary_markdown(results: dict) -> str:
    lines = ["# multicontact: the paper's experiments (Park & Khatib 2008, section 4) and the humanoid", "",
             "Forces positive = robot pushes. All force metrics read the TRUE normal force (MuJoCo's contact "
             "force, noise free) smoothed by a 50 ms moving average, centred except that a step's segment reads no "
             "sample past the next command edge (the loop turns sensor noise into a ripple on the true force). "
             f"Settling: {SETTLING_LABEL}: the band is max(2 % of the step, 3 std of the smoothed force over the "
             "0.3 s before the edge, i.e. the steady ripple of the previous level); band = that band in % of the "
             "step; '-' = not settled (band above 5 % of the step, or not inside it by the next edge: left out "
             "of medians, counted). Designed 0.23 s. Coupling peak: the largest change of another contact's "
             "force error within 0.5 s of the edge (cut at the next edge), relative to its mean over the 0.2 s "
             "before the edge.",
             "Force RMS error while moving: the samples with a motion command moving, leaving out 0.7 s after "
             "every force-command edge of any contact ('-': no motion). R = the AOB's on-line variance estimate "
             "(window 50), mean over the samples after 0.5 s while the contact does not slide (slip speed < 10 % "
             "of sliding_speed_ref) / while it slides faster than sliding_speed_ref ('-': never); sensing variance "
             "= the sensing model's (sensor noise + surface roughness) over the same samples. Sliding: largest "
             "tangential travel of the contact point relative to the surface body (normal component and the "
             "surface's own motion removed) after 0.5 s: max = largest distance from the point at 0.5 s, path = "
             "path length of its 50 ms smoothed track; % of samples = slip speed >= sliding_speed_ref; on link: largest travel of the contact point in the link's frame "
             "(the forearm: along the link).", ""]
    from multicontact.summary import paper_table
    table = paper_table(results)
    if table:  # the README's condensed table, the same text
        lines += ["## The paper's experiments, one row per contact", "", table]
    for name, met in results.items():
        lines += [f"## {name}", "", met["scenario"]["description"], "",
                  f"| contact | step | {SETTLING_LABEL} [s] (design) | band [% of step] | overshoot [%] | "
                  "ss error true [N] | ss error meas. [N] | coupling peak on others [N] |",
                  "|---|---|---|---|---|---|---|---|"]
        for c, cm in met["contacts"].items():
            for s in cm["steps"]:
                cp = ", ".join(f"{k} {v:.2f}" for k, v in s["coupling_peak"].items())
                lines.append(f"| {c} | {s['from']:.0f}->{s['to']:.0f} N @ {s['t']:.1f} s | {_fmt(s['settling_time'], '.3f')} "
                             f"({s['designed_settling_time']:.2f}) | {s['band_pct']:.1f} | {s['overshoot_pct']:.1f} | "
                             f"{s['ss_error_true']:+.2f} | {s['ss_error_measured']:+.2f} | {cp} |")
        lines += ["", "| contact | not settled | contact loss [%] | min true force [N] | force RMS error while moving, "
                  "> 0.7 s after force steps [N] | R not sliding [N^2] | R sliding [N^2] | sensing variance not sliding "
                  "/ sliding [N^2] | sliding [% of samples] | sliding on the surface: max / path [mm] | travel on the link [mm] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for c, cm in met["contacts"].items():
            lines.append(f"| {c} | {cm['unsettled']} of {len(cm['steps'])} | {100 * cm['contact_loss_fraction']:.2f} | "
                         f"{cm['min_true_force']:.2f} | {_fmt(cm.get('rms_error_moving'))} | "
                         f"{_fmt(cm.get('R_not_sliding'))} | {_fmt(cm.get('R_sliding'), '.1f')} | "
                         f"{_fmt(cm.get('sensing_variance_not_sliding'))} / {_fmt(cm.get('sensing_variance_sliding'), '.1f')} | "
                         f"{100 * cm['sliding_fraction']:.0f} | "
                         f"{1000 * cm['sliding_travel']:.1f} / {1000 * cm['sliding_path']:.0f} | {_fmt(1000 * cm.get('link_travel', float('nan')), '.1f')} |")
        if met.get("supports"):  # a floating base: its feet and its balance
            lines += ["", "| support | slip max [mm] | sink max [mm] | tilt max [deg] | friction ratio max, predicted / "
                      "true | least normal force, predicted / true [N] | least CoP margin, predicted / true [mm] |",
                      "|---|---|---|---|---|---|---|"]
            for n, sm in met["supports"].items():
                lines.append(f"| {n} | {1e3 * sm['slip_max']:.2f} | {1e3 * sm['sink_max']:.3f} | {sm['tilt_max_deg']:.3f} | "
                             f"{sm['friction_ratio_max']:.2f} / {_fmt(sm.get('friction_ratio_true_max'))} | "
                             f"{sm['normal_force_min']:.0f} / {_fmt(sm.get('normal_force_true_min'), '.0f')} | "
                             f"{1e3 * sm['cop_margin_min']:.1f} / {_fmt(1e3 * sm.get('cop_margin_true_min', float('nan')), '.1f')} |")
            b = met["balance"]
            lines += ["", f"Balance: {'FELL' if b['fell'] else 'no fall'}, centre of mass dropped {1e3 * b['com_drop']:.1f} mm.", ""]
        lines += ["", "| task row | RMS error | max error | while |", "|---|---|---|---|"]
        for n, tm in met["tasks"].items():
            lines.append(f"| {n} | {tm['rms_error']:.2e} | {tm['max_error']:.2e} | {tm['while']} |")
        sp = met["speed"]
        lines += ["", f"Speed: {sp['sim_time_s']:.1f} s simulated in {sp['wall_time_s']:.1f} s wall "
                  f"({sp['sim_over_wall']:.1f}x real time).", ""]
    return "\n".join(lines)


def _campaign(a) -> int:
    from multicontact.campaign import load_campaign, run_campaign
    camp = load_campaign(a.campaign)
    out = a.out if a.out is not None else Path("results") / "campaigns" / camp.name
    if a.report_only:
        from multicontact.campaign import ResultsTable, table_path
        from multicontact.campaign_report import write_report
        t = ResultsTable(table_path(out, a.format), camp)
        if not t.path.exists():
            print(f"multicontact: error: no results table in {out}", file=sys.stderr)
            return 2
        t.check(camp.runs())
        rep = write_report(camp, [t.rows[k] for k in sorted(t.rows)], out)
        print(f"{camp.name}: wrote {rep} from {len(t.rows)} runs in {t.path}")
        return 0
    res = run_campaign(camp, out, workers=a.workers, scheduler=a.scheduler, progress=not a.quiet, limit=a.limit,
                       fmt=a.format)
    n = len(res["rows"])
    counts = {}
    for r in res["rows"]:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    st = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
    rate = res["new"] / res["wall_s"] * 60 if res["wall_s"] > 0 and res["new"] else 0.0
    print(f"{camp.name}: {res['new']} runs now, {res['skipped']} already in the table; {n} of {len(camp.runs())} "
          f"in {res['table']} ({st}); {rate:.1f} runs/min; report {res['report']}")
    return 0


def _render_cmd(a) -> int:
    from multicontact.render import FPS, write_still, write_video
    from multicontact.scenario import load_scenario
    sc = load_scenario(a.scenario)
    log = None
    if a.log is not None:
        lp, log = _read_log(a.log)
        if log is None:
            return 2
        if [str(x) for x in log["contact_names"]] != [c.name for c in sc.contacts]:
            print(f"multicontact: error: the log {lp} is not of scenario {sc.name!r} (contacts "
                  f"{', '.join(str(x) for x in log['contact_names'])})", file=sys.stderr)
            return 2
    from multicontact.render import check_available
    check_available()  # after the inputs' checks, before a run: a machine that cannot render fails now
    try:
        if a.still is not None:
            p = write_still(sc, a.still, log)
            print(f"{sc.name}: wrote {p}")
            return 0
        if log is None:
            from multicontact.experiment import run_scenario
            log = run_scenario(sc, duration=a.duration, progress=not a.quiet).log
        out = a.out if a.out is not None else Path("results") / sc.name / "video.mp4"
        p = write_video(sc, log, out, fps=a.fps or FPS, duration=a.duration, progress=not a.quiet)
    except KeyError as e:  # (only a given log can lack a key)
        if a.log is None:
            raise
        return _missing_key(lp, e)
    print(f"{sc.name}: wrote {p}")
    return 0


def _count(n: int, what: str) -> str:
    return f"{n} {what}" + ("" if n == 1 else "s")


def _read_log(path):
    """(file, log) of a run's log.npz or its folder, holding runlog.CORE_KEYS; (file, None) after a one-line error."""
    from multicontact.runlog import CORE_KEYS, load_log
    lp = path / "log.npz" if path.is_dir() else path
    try:
        log = load_log(lp)
    except (OSError, ValueError) as e:
        print(f"multicontact: error: cannot read the log {lp}: {e}", file=sys.stderr)
        return lp, None
    missing = [k for k in CORE_KEYS if k not in log]
    if missing:
        print(f"multicontact: error: {lp} is not a multicontact run's log (no {', '.join(missing)}; "
              "docs/log_reference.md)", file=sys.stderr)
        return lp, None
    return lp, log


def _missing_key(lp, e: KeyError) -> int:
    """A log that lacks a key the command reads (an older build's, or edited): one line, exit 2."""
    print(f"multicontact: error: {lp} lacks {e.args[0]!r}, which this command reads (docs/log_reference.md)",
          file=sys.stderr)
    return 2


def _plot(a) -> int:
    from multicontact.plots import make_figures
    lp, log = _read_log(a.log)
    if log is None:
        return 2
    out = a.out if a.out is not None else lp.parent / "figures"
    title = a.title if a.title is not None else (str(log["scenario_name"]) if "scenario_name" in log else lp.parent.name)
    try:
        files = make_figures(log, out, title=title, paper_signs=a.paper_signs)
    except KeyError as e:
        return _missing_key(lp, e)
    print(f"wrote {len(files)} figures to {out}/: {', '.join(f.name for f in files)}")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["design"]:
        from multicontact.force_control.report import main as design_main
        return design_main(argv[1:]) or 0
    if argv[:1] == ["attribute"]:
        from multicontact.attribution import main as attribute_main
        return attribute_main(argv[1:]) or 0
    if argv[:1] == ["fidelity"]:
        from multicontact.fidelity import main as fidelity_main
        return fidelity_main(argv[1:]) or 0
    if argv[:1] == ["compare"]:
        from multicontact.compare import main as compare_main
        return compare_main(argv[1:]) or 0
    from multicontact._args import Parser, number
    seconds = number(positive=True, unit="seconds")
    ap = Parser(prog="multicontact", description="Multiple contact control (Park & Khatib 2008)")
    from multicontact import __version__
    ap.add_argument("--version", action="version", version=f"multicontact {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True)
    v = sub.add_parser("validate", help="check a scenario file: schema, robot-file names, start pose, controller "
                       "set-up (no simulation)")
    v.add_argument("scenario", help="scenario file (TOML) or shipped name (multicontact list)")
    sub.add_parser("list", help="the shipped scenarios, one line each")
    r = sub.add_parser("run", help="run one scenario (TOML file or shipped name)")
    r.add_argument("scenario", help="scenario file (TOML) or shipped name (multicontact list)")
    r.add_argument("-o", "--out", type=Path, default=None, help="output folder (default results/<name>)")
    r.add_argument("--duration", type=seconds, default=None, help="override the scenario duration [s]")
    r.add_argument("--no-figures", action="store_true", help="write log.npz and metrics.json only")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--strict", action="store_true", help="exit status 4 if a contact was lost or a fault bit was set")
    r.add_argument("--video", action="store_true", help="also write video.mp4 of the run (MuJoCo offscreen, EGL)")
    r.add_argument("--paper-signs", action="store_true", help="figures in the paper's convention (negative = pushing)")
    p = sub.add_parser("reproduce", help="the paper's experiments and the humanoid scenario into one results folder")
    p.add_argument("-o", "--out", type=Path, default=Path("results"), help="results folder (default results)")
    p.add_argument("--duration", type=seconds, default=None, help="override every scenario's duration [s]")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--strict", action="store_true", help="exit status 4 if a contact was lost or a fault bit was set")
    p.add_argument("--video", action="store_true", help="also write each experiment's video.mp4")
    p.add_argument("--paper-signs", action="store_true", help="figures in the paper's convention (negative = pushing)")
    c = sub.add_parser("campaign", help="a sweep over scenario keys on Dask: results table, report (multicontact.campaign)")
    c.add_argument("campaign", help="campaign file (TOML) or shipped name")
    c.add_argument("-o", "--out", type=Path, default=None, help="output folder (default results/campaigns/<name>)")
    c.add_argument("--workers", type=number(int, nonneg=True), default=None,
                   help="Dask LocalCluster worker processes (default: one per core); 0: in this process, no Dask")
    c.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:port)")
    c.add_argument("--limit", type=number(int, positive=True), default=None, help="run at most this many more runs")
    c.add_argument("--format", choices=("parquet", "csv"), default=None,
                   help="results table (default: parquet with pyarrow, else csv; an existing table keeps its own)")
    c.add_argument("--report-only", action="store_true", help="only (re)write the report from the table")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    v2 = sub.add_parser("render", help="an MP4 of a scenario's run (or --still: a PNG of its set-up)")
    v2.add_argument("scenario", help="scenario file (TOML) or shipped name (multicontact list)")
    v2.add_argument("-o", "--out", type=Path, default=None, help="video file (default results/<name>/video.mp4)")
    v2.add_argument("--duration", type=seconds, default=None, help="simulated and rendered time [s]")
    v2.add_argument("--fps", type=number(int, positive=True), default=None, help="frames per second (default 30)")
    v2.add_argument("--log", type=Path, default=None, help="replay this log.npz of the scenario instead of running it")
    v2.add_argument("--still", type=Path, default=None, metavar="PNG",
                    help="write a still of the set-up (the contacts loaded, before the first step) instead")
    v2.add_argument("--quiet", action="store_true", help="no progress bars")
    pl = sub.add_parser("plot", help="the figures again from a saved log.npz")
    pl.add_argument("log", type=Path, help="log.npz (or the folder that holds it)")
    pl.add_argument("-o", "--out", type=Path, default=None, help="figure folder (default: figures/ beside the log)")
    pl.add_argument("--paper-signs", action="store_true", help="the paper's convention (negative = pushing)")
    pl.add_argument("--title", default=None)
    sub.add_parser("design", help="force-controller design report (multicontact.force_control.report)")
    sub.add_parser("attribute", help="switch one effect off at a time: settling / overshoot / ss error table "
                   "(multicontact.attribution)")
    sub.add_parser("fidelity", help="the paper's experiments with each remedy of the Fidelity issue, against its "
                   "goals (multicontact.fidelity)")
    sub.add_parser("compare", help="AOB vs state feedback vs PI on the same scene: overlaid figures and a table "
                   "(multicontact.compare)")
    a = ap.parse_args(argv)
    if (a.cmd == "render" or getattr(a, "video", False)) and "mujoco" not in sys.modules:
        import os
        os.environ.setdefault("MUJOCO_GL", "egl")  # MuJoCo reads it at its first import
    from multicontact.campaign import CampaignError
    from multicontact.experiment import SimulationDiverged
    from multicontact.metrics import InvalidLog
    from multicontact.render import RenderUnavailable
    from multicontact.scenario import ScenarioError
    try:
        if getattr(a, "video", False):
            from multicontact.render import check_available
            check_available()  # before a run: a machine that cannot render fails now (render: after its inputs' checks)
        if a.cmd == "list":
            from multicontact.scenario import load_scenario, shipped_scenarios
            for f in shipped_scenarios():
                sc = load_scenario(f)
                print(f"{f.stem:<24} {sc.description}")
        elif a.cmd == "validate":
            from multicontact.experiment import Experiment
            from multicontact.scenario import load_scenario
            sc = load_scenario(a.scenario)
            ex = Experiment(sc, duration=sc.timing.control_dt)
            base = f"floating base, {ex.robot.na} actuated joints" if ex.robot.floating_base else f"{ex.robot.nv} joints"
            counts = ", ".join(_count(len(x), what) for x, what in [
                (sc.contacts, "contact"), (getattr(sc, "supports", []), "support"), (sc.tasks, "task"),
                (sc.objects, "object"), (sc.sensors, "sensor")])
            print(f"{sc.path}: ok ({base}, {counts})")
        elif a.cmd == "run":
            met = run_one(a.scenario, a.out, a.duration, progress=not a.quiet, figures=not a.no_figures,
                          video=a.video, paper_signs=a.paper_signs)
            if a.strict and met["strict_failures"]:
                return 4
        elif a.cmd == "campaign":
            return _campaign(a)
        elif a.cmd == "render":
            return _render_cmd(a)
        elif a.cmd == "plot":
            return _plot(a)
        else:
            a.out.mkdir(parents=True, exist_ok=True)
            results, failed = {}, {}
            for name in REPRODUCE:
                try:
                    results[name] = run_one(name, a.out / name, a.duration, progress=not a.quiet, video=a.video,
                                            paper_signs=a.paper_signs)
                except (SimulationDiverged, InvalidLog) as e:
                    print(f"multicontact: {name} FAILED: {e}", file=sys.stderr)
                    failed[name] = str(e)
            from multicontact.summary import lifecycle_markdown
            text = summary_markdown(results) + lifecycle_markdown(results)
            if failed:
                text += "\n## FAILED\n\n" + "\n".join(f"* {n}: {msg}" for n, msg in failed.items()) + "\n"
            (a.out / "summary.md").write_text(text)
            sim = sum(m["speed"]["sim_time_s"] for m in results.values())
            wall = sum(m["speed"]["wall_time_s"] for m in results.values())
            print(f"wrote {a.out / 'summary.md'}; total simulated {sim:.1f} s in {wall:.1f} s wall = "
                  f"{sim / max(wall, 1e-9):.1f}x real time")
            if failed:
                return 3
            if a.strict and any(m["strict_failures"] for m in results.values()):
                return 4
    except (ScenarioError, CampaignError, RenderUnavailable) as e:
        print(f"multicontact: error: {e}", file=sys.stderr)
        return 2
    except (SimulationDiverged, InvalidLog) as e:
        print(f"multicontact: experiment failed: {e}", file=sys.stderr)
        return 3
    except OSError as e:  # e.g. -o naming an existing file, an unwritable folder
        print(f"multicontact: error: cannot write the results: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

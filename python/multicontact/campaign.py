"""Campaigns: one scenario run many times over a sweep of its keys, on Dask.

A campaign file (TOML; the shipped ones are ``campaigns/*.toml``)::

    name = "my_sweep"
    description = "one line"
    scenario = "paper_4_2_static"    # a shipped scenario name, or a path relative to this file
    duration = 13.0                  # optional: override the scenario's [s]
    seeds = [0, 1]                   # the scenario's seed of each run: every point runs with every seed
                                     # (or a count: seeds = 3 is [0, 1, 2]; default [the scenario's seed])
    sampling = "lhs"                 # grid | random | lhs (Latin hypercube, scipy.stats.qmc)
    samples = 200                    # random / lhs: number of points
    sampling_seed = 0                # random / lhs / random directions

    [parameters.stiffness_ratio]     # one table per parameter (the name is a column of the table)
    path = "objects.*.stiffness"     # a scenario key by dotted path; * = every entry of a table / list
    op = "scale"                     # scale: x the scenario's value (its default if the file has none); set
    range = [0.25, 4.0]              # sampled in [lo, hi]; or values = [...] (grid: those; random / lhs: a choice)
    points = 5                       # grid with a range: points per axis
    log = true                       # sample the range in log space
    # integer = true                 # whole numbers (e.g. timing.delay_steps)
    # direction = [0, 0, 1]          # a vector key set from a scalar: value x this unit vector;
    #                                # "random": a unit vector per matched key and point, from sampling_seed

    [set]                            # optional: scenario keys set in every run (dotted paths as below)
    "contacts.0.command.period" = 1.0

    [[cases]]                        # optional, instead of [parameters]: named runs, each with its own
    name = "table_retracts"          # changes: set / scale = { "dotted.path" = value }, and [[faults]]
    faults = [{ kind = "surface_motion", target = "table", amplitude = 0.005, t_start = 2.0, duration = 0.3 }]

    [report]                         # a success in the report: not diverged, no contact lost, no fault bit, and
    settled_min = 1.0                # this fraction of the force steps settled (metrics.py's band),
    settling_median_max = 1.0        # [s] their median settling time within this,
    overshoot_max = 25.0             # [%] the largest overshoot within this,
    ss_error_max = 1.0               # [N] the largest steady-state error within this

Every run applies its parameter values to the scenario's TOML dict (a copy) and parses it with
:func:`multicontact.scenario.parse_scenario`, so every value is validated as in a file; a
wildcard skips the entries that lack a key with no default (e.g. ``objects.*.stiffness`` leaves a
fixed object alone).  A run's row of the results table: ``run_id``, ``point``, ``seed``, the
parameter values, ``status`` (ok / diverged / invalid / error), ``message``, ``wall_s``, ``cpu_s``, and the
metrics (:data:`METRIC_COLUMNS`, overall and per contact ``<contact>.<metric>``).  A campaign of cases
adds ``case`` and the fault columns (:data:`FAULT_COLUMNS`, :func:`multicontact.metrics.fault_metrics`:
largest |tau|, the status bits seen, cycles with status OK beyond ``[report] tau_limit``, a safe stop,
the force error 1 s after the faults end against the same case without its faults); the report then
has one table row per case.

``multicontact campaign FILE`` runs the rows missing from ``<out>/results.parquet`` (or
``results.csv`` without pyarrow), so an interrupted campaign resumes where it was, then writes the
report (:mod:`multicontact.campaign_report`).
"""
from __future__ import annotations

import copy
import csv
import itertools
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CAMPAIGN_DIR = Path(__file__).resolve().parent / "campaigns"


class CampaignError(ValueError):
    """A campaign that cannot run: the message names the file and the key."""

    def __init__(self, file, key: str, message: str):
        self.file, self.key, self.message = str(file), key, message
        super().__init__(f"{file}: [{key}] {message}" if str(file) != "-" else f"[{key}] {message}")


#: campaign file keys (top level) and parameter keys, with their meaning
TOP_KEYS = {"name": "campaign name (default: the file name)", "description": "one line",
            "scenario": "shipped scenario name or path (relative to the campaign file)",
            "duration": "override of the scenario's duration [s]", "seeds": "list of seeds, or a count",
            "sampling": "grid | random | lhs", "samples": "random / lhs: number of points",
            "sampling_seed": "seed of the random / lhs sampling and of random directions",
            "parameters": "[parameters.NAME] tables", "report": "[report] success criteria",
            "set": "scenario keys (dotted paths) set in every run", "cases": "[[cases]]: named runs"}
CASE_KEYS = {"name": "case name (a row of the report)", "description": "one line",
             "set": "{ dotted path = value }", "scale": "{ dotted path = factor }",
             "faults": "[[faults]] tables appended to the scenario's"}
PARAM_KEYS = {"path": "dotted scenario key, * = every entry", "op": "set | scale", "range": "[lo, hi]",
              "values": "explicit values", "points": "grid: points in the range", "log": "log-spaced range",
              "integer": "whole numbers", "direction": "vector keys: [x, y, z] or \"random\"",
              "unit": "unit shown in the report"}
REPORT_KEYS = {"settled_min": 1.0, "settling_median_max": 1.0, "overshoot_max": 25.0, "ss_error_max": 1.0,
               "tau_limit": None}
#: the fault columns of a case's row (multicontact.metrics.fault_metrics)
FAULT_COLUMNS = ("max_tau", "status_seen", "ok_beyond_limits", "safe_stop", "fault_end", "error_after",
                 "error_reference", "paired_after", "recovered", "recovered_unpaired", "excess_after",
                 "recovered_excess")

#: metric columns of a row (overall; per contact the same with a "<contact>." prefix, except steps)
METRIC_COLUMNS = ("steps", "unsettled", "settled_fraction", "settling_median", "settling_max", "overshoot_max",
                  "ss_error_max", "coupling_max", "contact_loss_max", "fault_cycles", "task_error_max", "sim_time")
CONTACT_METRICS = ("settling_median", "settling_max", "unsettled", "overshoot_max", "ss_error_max", "coupling_max",
                   "contact_loss")
STR_COLUMNS = ("status", "message", "case", "status_seen")
INT_COLUMNS = ("run_id", "point", "seed", "steps", "unsettled", "fault_cycles", "ok_beyond_limits")


@dataclass
class Parameter:
    name: str
    path: str
    op: str = "set"
    range: tuple | None = None
    values: list | None = None
    points: int | None = None
    log: bool = False
    integer: bool = False
    direction: object = None
    unit: str = ""

    def grid(self) -> list:
        if self.values is not None:
            return list(self.values)
        lo, hi = self.range
        n = self.points or 2
        v = np.geomspace(lo, hi, n) if self.log else np.linspace(lo, hi, n)
        return [self._cast(x) for x in v]

    def from_unit(self, u: float):
        """The value at u in [0, 1) of the parameter's range (or its list of values)."""
        if self.values is not None:
            return self.values[min(len(self.values) - 1, int(u * len(self.values)))]
        lo, hi = self.range
        if self.integer:
            return int(min(hi, math.floor(lo + u * (hi - lo + 1))))
        if self.log:
            return float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))))
        return float(lo + u * (hi - lo))

    def _cast(self, x):
        return int(round(x)) if self.integer else float(x)


@dataclass
class Campaign:
    name: str
    path: str
    description: str
    scenario_file: Path
    scenario_data: dict
    duration: float | None
    seeds: list
    sampling: str
    samples: int | None
    sampling_seed: int
    parameters: list
    report: dict = field(default_factory=lambda: dict(REPORT_KEYS))
    base: dict = field(default_factory=dict)   # [set]: dotted path -> value, every run
    cases: list = field(default_factory=list)  # [[cases]]: {name, description, set, scale, faults}

    # ---------------------------------------------------------------- the runs
    def points(self) -> list[dict]:
        """Parameter values of every point, in run order."""
        ps = self.parameters
        if not ps:
            return [{}]
        if self.sampling == "grid":
            return [dict(zip([p.name for p in ps], combo)) for combo in itertools.product(*[p.grid() for p in ps])]
        n = int(self.samples)
        if self.sampling == "random":
            U = np.random.default_rng(self.sampling_seed).random((n, len(ps)))
        else:
            from scipy.stats import qmc
            try:
                sampler = qmc.LatinHypercube(d=len(ps), rng=np.random.default_rng(self.sampling_seed))
            except TypeError:  # scipy < 1.15
                sampler = qmc.LatinHypercube(d=len(ps), seed=self.sampling_seed)
            U = sampler.random(n)
        return [{p.name: p.from_unit(float(U[i, j])) for j, p in enumerate(ps)} for i in range(n)]

    def runs(self) -> list[dict]:
        """Every run: {run_id, point, seed, params} (a case: point = the case's index, and ``case``);
        run_id = point * len(seeds) + seed index."""
        out = []
        if self.cases:
            for i, c in enumerate(self.cases):
                for s in self.seeds:
                    out.append({"run_id": len(out), "point": i, "seed": int(s), "params": {}, "case": c["name"]})
            return out
        for i, pt in enumerate(self.points()):
            for s in self.seeds:
                out.append({"run_id": len(out), "point": i, "seed": int(s), "params": pt})
        return out

    def scenario_dict(self, run: dict, faults: bool = True) -> dict:
        """The scenario's TOML dict with the campaign's [set], the run's values (or case) applied and
        its seed; ``faults=False``: without the case's [[faults]] (its reference)."""
        data = copy.deepcopy(self.scenario_data)
        for path, v in self.base.items():
            apply_parameter(data, Parameter("set", path, "set"), copy.deepcopy(v), None, self.path)
        if "case" in run:
            c = self.cases[run["point"]]
            for op in ("set", "scale"):
                for path, v in c.get(op, {}).items():
                    apply_parameter(data, Parameter(op, path, op), copy.deepcopy(v), None, self.path)
            if faults:
                data["faults"] = list(data.get("faults", [])) + copy.deepcopy(c.get("faults", []))
        for p in self.parameters:
            rng = np.random.default_rng([self.sampling_seed, run["point"], self.parameters.index(p)])
            apply_parameter(data, p, run["params"][p.name], rng, self.path)
        data["seed"] = int(run["seed"])
        if self.duration is not None:
            data["duration"] = float(self.duration)
        return data

    def scenario(self, run: dict, faults: bool = True):
        from multicontact.scenario import parse_scenario
        return parse_scenario(self.scenario_dict(run, faults), self.scenario_file)


# ---------------------------------------------------------------------------- paths
def _schema_default(segs: list):
    """The scenario schema's default of a key path (None if it has none / is not a schema key)."""
    from multicontact.scenario import REQUIRED, SCHEMA
    tables = {t: (keys, how) for t, keys, how in SCHEMA}
    if len(segs) == 1 and segs[0] in tables[""][0]:
        k = tables[""][0][segs[0]]
    elif segs[0] in tables and tables[segs[0]][1] == "table" and len(segs) == 2:
        k = tables[segs[0]][0].get(segs[1])
    elif segs[0] in tables and tables[segs[0]][1] in ("named", "array") and len(segs) == 3:
        k = tables[segs[0]][0].get(segs[2])
    else:
        return None
    if k is None or k.default is None or k.default is REQUIRED:
        return None
    return copy.deepcopy(k.default)


def resolve(data: dict, path: str, file="<campaign>", key="path") -> list[tuple[object, object, list, bool]]:
    """Every (container, key, segments, via_wildcard) that ``path`` names in the TOML dict; missing
    literal tables on the way are created (the parser rejects what is not a schema key)."""
    segs = path.split(".")
    if not all(segs):
        raise CampaignError(file, key, f"bad path {path!r}")
    found = []

    def walk(node, i, done, wild):
        s = segs[i]
        last = i == len(segs) - 1
        if isinstance(node, list):
            if s == "*":
                idx = list(range(len(node)))
            elif s.isdigit() and int(s) < len(node):
                idx = [int(s)]
            else:
                raise CampaignError(file, key, f"{path!r}: {'.'.join(done) or 'the scenario'} is a list of "
                                    f"{len(node)}: {s!r} is not an index")
            keys = idx
        elif isinstance(node, dict):
            if s == "*":
                keys = list(node)
            else:
                if not last and s not in node:
                    node[s] = {}
                keys = [s]
        else:
            raise CampaignError(file, key, f"{path!r}: {'.'.join(done)} is a value, not a table")
        for k in keys:
            w = wild or s == "*"
            if last:
                found.append((node, k, done + [str(k)], w))
            else:
                walk(node[k], i + 1, done + [str(k)], w)

    walk(data, 0, [], False)
    return found


def apply_parameter(data: dict, p: Parameter, value, rng: np.random.Generator, file="<campaign>") -> int:
    """Apply one parameter value to the scenario dict; returns the number of keys changed."""
    n = 0
    for node, k, segs, wild in resolve(data, p.path, file, f"parameters.{p.name}.path"):
        present = (k in node) if isinstance(node, dict) else True
        cur = node[k] if present else _schema_default(segs)
        if cur is None and not present:
            if wild:
                continue  # this entry has no such key (e.g. the stiffness of a fixed object)
            if p.op == "scale":
                raise CampaignError(file, f"parameters.{p.name}", f"{'.'.join(segs)} has no value to scale "
                                    "(not in the scenario, no default)")
        v = value
        if p.direction is not None:
            if p.direction == "random":
                d = rng.normal(size=3)
            else:
                d = np.asarray(p.direction, float)
            d = d / np.linalg.norm(d)
            v = [float(value) * float(x) for x in d]
        if p.op == "scale":
            if isinstance(cur, list):
                v = [float(c) * float(value) for c in cur]
            elif isinstance(cur, bool) or not isinstance(cur, (int, float)):
                raise CampaignError(file, f"parameters.{p.name}", f"{'.'.join(segs)} is {cur!r}: only numbers "
                                    "and vectors scale")
            else:
                v = float(cur) * float(value)
                if p.integer:
                    v = int(round(v))
        node[k] = v
        n += 1
    return n


# ---------------------------------------------------------------------------- loading
def shipped_campaigns() -> list[Path]:
    return sorted(CAMPAIGN_DIR.glob("*.toml"))


def _need(cond, f, key, msg):
    if not cond:
        raise CampaignError(f, key, msg)


def _number(f, key, v, positive=False, nonneg=False, integer=False):
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ok = ok and (not positive or v > 0) and (not nonneg or v >= 0) and (not integer or float(v) == int(v))
    what = "a whole number" if integer else "a number"
    cond = " > 0" if positive else (" >= 0" if nonneg else "")
    _need(ok, f, key, f"must be {what}{cond}, got {v!r}")
    return int(v) if integer else float(v)


def load_campaign(path) -> Campaign:
    """Read and check a campaign file (a path, with or without .toml, or a shipped name); every
    parameter is applied at its range's ends to the scenario and parsed, so a bad path or value
    fails here, before a run."""
    from multicontact.scenario import SCENARIO_DIR, ScenarioError, parse_scenario
    p = Path(path)
    if not p.exists():
        cands = [p.with_name(p.name + ".toml")] if p.suffix != ".toml" else []
        if len(p.parts) == 1:
            cands.append(CAMPAIGN_DIR / (p.name if p.suffix == ".toml" else p.name + ".toml"))
        p = next((c for c in cands if c.exists()), p)
    f = str(p)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise CampaignError(f, "-", "file not found (shipped campaigns: " +
                            ", ".join(x.stem for x in shipped_campaigns()) + ")") from None
    except (OSError, UnicodeDecodeError) as e:
        raise CampaignError(f, "-", f"cannot read the file: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f, "-", f"not valid TOML: {e}") from None
    for k in data:
        _need(k in TOP_KEYS, f, k, f"unknown key (allowed: {', '.join(sorted(TOP_KEYS))})")
    _need(isinstance(data.get("scenario"), str) and data["scenario"], f, "scenario",
          "missing: scenario = \"<shipped name or path>\"")
    sp = Path(data["scenario"])
    cands = [p.parent / sp, p.parent / (data["scenario"] + ".toml")] if not sp.is_absolute() else [sp]
    if len(sp.parts) == 1:
        cands += [SCENARIO_DIR / sp.name, SCENARIO_DIR / (sp.name + ".toml")]
    sfile = next((c for c in cands if c.is_file()), None)
    _need(sfile is not None, f, "scenario", f"scenario {data['scenario']!r} not found (beside the campaign or shipped)")
    try:
        sdata = tomllib.loads(sfile.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise CampaignError(f, "scenario", f"cannot read {sfile}: {e}") from None
    duration = None if "duration" not in data else _number(f, "duration", data["duration"], positive=True)
    seeds = data.get("seeds", [int(sdata.get("seed", 0))])
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        _need(seeds >= 1, f, "seeds", f"a count must be >= 1, got {seeds}")
        seeds = list(range(seeds))
    _need(isinstance(seeds, list) and seeds, f, "seeds", f"must be a list of seeds or a count, got {seeds!r}")
    seeds = [_number(f, f"seeds[{i}]", s, nonneg=True, integer=True) for i, s in enumerate(seeds)]
    sampling = data.get("sampling", "grid")
    _need(sampling in ("grid", "random", "lhs"), f, "sampling", f"unknown value {sampling!r} (grid, random, lhs)")
    samples = data.get("samples")
    if sampling != "grid":
        _need(samples is not None, f, "samples", f"sampling = {sampling!r} needs samples = N")
        samples = _number(f, "samples", samples, positive=True, integer=True)
    sseed = _number(f, "sampling_seed", data.get("sampling_seed", 0), nonneg=True, integer=True)
    params = []
    ptab = data.get("parameters", {})
    _need(isinstance(ptab, dict), f, "parameters", "must be [parameters.NAME] tables")
    for name, t in ptab.items():
        key = f"parameters.{name}"
        _need(isinstance(t, dict), f, key, "must be a table")
        for k in t:
            _need(k in PARAM_KEYS, f, f"{key}.{k}", f"unknown key (allowed: {', '.join(sorted(PARAM_KEYS))})")
        _need(isinstance(t.get("path"), str), f, f"{key}.path", "missing: path = \"table.key\" (dotted, * = every entry)")
        op = t.get("op", "set")
        _need(op in ("set", "scale"), f, f"{key}.op", f"unknown value {op!r} (set, scale)")
        integer, log = bool(t.get("integer", False)), bool(t.get("log", False))
        rng_, vals = t.get("range"), t.get("values")
        _need((rng_ is None) != (vals is None), f, key, "give range = [lo, hi] or values = [...]")
        if rng_ is not None:
            _need(isinstance(rng_, list) and len(rng_) == 2, f, f"{key}.range", f"must be [lo, hi], got {rng_!r}")
            lo, hi = (_number(f, f"{key}.range", x, integer=integer) for x in rng_)
            _need(lo <= hi, f, f"{key}.range", f"lo > hi: {rng_!r}")
            _need(not log or lo > 0, f, f"{key}.range", "a log range needs lo > 0")
            rng_ = (lo, hi)
        else:
            _need(isinstance(vals, list) and vals, f, f"{key}.values", f"must be a non-empty list, got {vals!r}")
        points = t.get("points")
        if sampling == "grid" and rng_ is not None:
            _need(points is not None, f, f"{key}.points", "a grid over a range needs points = N")
        if points is not None:
            points = _number(f, f"{key}.points", points, positive=True, integer=True)
        direction = t.get("direction")
        if direction is not None and direction != "random":
            _need(isinstance(direction, list) and len(direction) == 3 and
                  np.linalg.norm([_number(f, f"{key}.direction", x) for x in direction]) > 0,
                  f, f"{key}.direction", f"must be a non-zero [x, y, z] or \"random\", got {direction!r}")
        params.append(Parameter(name, t["path"], op, rng_, vals, points, log, integer, direction, str(t.get("unit", ""))))
    rep = dict(REPORT_KEYS)
    rtab = data.get("report", {})
    _need(isinstance(rtab, dict), f, "report", "must be a table")
    for k, v in rtab.items():
        _need(k in REPORT_KEYS, f, f"report.{k}", f"unknown key (allowed: {', '.join(REPORT_KEYS)})")
        if k == "tau_limit":
            _need(isinstance(v, list) and v, f, "report.tau_limit", f"must be a list of torques [N m], got {v!r}")
            rep[k] = [_number(f, f"report.tau_limit[{i}]", x, positive=True) for i, x in enumerate(v)]
        else:
            rep[k] = _number(f, f"report.{k}", v, nonneg=True)
    base = data.get("set", {})
    _need(isinstance(base, dict), f, "set", "must be a table of \"dotted.path\" = value")
    cases = data.get("cases", [])
    _need(isinstance(cases, list) and all(isinstance(c, dict) for c in cases), f, "cases",
          "must be [[cases]] tables")
    _need(not (cases and params), f, "cases", "give [[cases]] or [parameters], not both")
    names = set()
    for i, c in enumerate(cases):
        key = f"cases[{i}]"
        for k in c:
            _need(k in CASE_KEYS, f, f"{key}.{k}", f"unknown key (allowed: {', '.join(sorted(CASE_KEYS))})")
        _need(isinstance(c.get("name"), str) and c["name"], f, f"{key}.name", "missing: name = \"...\"")
        _need(c["name"] not in names, f, f"{key}.name", f"duplicate case name {c['name']!r}")
        names.add(c["name"])
        for k in ("set", "scale"):
            _need(isinstance(c.get(k, {}), dict), f, f"{key}.{k}", "must be a table of \"dotted.path\" = value")
        _need(isinstance(c.get("faults", []), list), f, f"{key}.faults", "must be a list of fault tables")
    camp = Campaign(name=str(data.get("name", p.stem)), path=f, description=str(data.get("description", "")),
                    scenario_file=sfile, scenario_data=sdata, duration=duration, seeds=seeds, sampling=sampling,
                    samples=samples, sampling_seed=sseed, parameters=params, report=rep, base=base, cases=cases)
    for i, c in enumerate(cases):  # every case parsed now: a bad key or value fails before a run
        try:
            camp.scenario({"run_id": 0, "point": i, "seed": seeds[0], "params": {}, "case": c["name"]})
        except ScenarioError as e:
            raise CampaignError(f, f"cases[{i}]", f"case {c['name']!r}: {e}") from None
    # every parameter at its ends, parsed: bad paths and values fail now
    ends = []
    for pp in params:
        ends.append([pp.grid()[0], pp.grid()[-1]] if pp.values is not None else list(pp.range))
    for combo in ({pp.name: e[i] for pp, e in zip(params, ends)} for i in (0, 1)):
        run = {"run_id": 0, "point": 0, "seed": seeds[0], "params": combo}
        d = copy.deepcopy(sdata)
        for j, pp in enumerate(params):
            if apply_parameter(d, pp, combo[pp.name], np.random.default_rng(j), f) == 0:
                raise CampaignError(f, f"parameters.{pp.name}.path", f"{pp.path!r} names no key of the scenario")
        try:
            parse_scenario(camp.scenario_dict(run), sfile)
        except ScenarioError as e:
            raise CampaignError(f, "parameters", f"the scenario with {combo} is invalid: {e}") from None
    return camp


# ---------------------------------------------------------------------------- one run
def _nanmax(xs):
    xs = [x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return float(max(xs)) if xs else float("nan")


def row_metrics(met: dict, log: dict) -> dict:
    """The table's metric columns from compute_metrics' result and the log."""
    from multicontact.summary import FAULT_BITS
    import multicontact as mc
    r = {}
    steps_all, ts_all = [], []
    for c, cm in met["contacts"].items():
        st = cm["steps"]
        ts = [s["settling_time"] for s in st if s["settling_time"] is not None]
        steps_all += st
        ts_all += ts
        r[f"{c}.settling_median"] = float(np.median(ts)) if ts else float("nan")
        r[f"{c}.settling_max"] = float(max(ts)) if len(ts) == len(st) and st else float("nan")
        r[f"{c}.unsettled"] = int(cm["unsettled"])
        r[f"{c}.overshoot_max"] = _nanmax([s["overshoot_pct"] for s in st])
        r[f"{c}.ss_error_max"] = _nanmax([abs(s["ss_error_true"]) for s in st])
        r[f"{c}.coupling_max"] = _nanmax([max(s["coupling_peak"].values(), default=0.0) for s in st])
        r[f"{c}.contact_loss"] = float(cm["contact_loss_fraction"])
    n = len(steps_all)
    r["steps"] = n
    r["unsettled"] = n - len(ts_all)
    r["settled_fraction"] = len(ts_all) / n if n else float("nan")
    r["settling_median"] = float(np.median(ts_all)) if ts_all else float("nan")
    # the slowest step, NaN unless every step settled (an unsettled step has no settling time)
    r["settling_max"] = float(max(ts_all)) if n and len(ts_all) == n else float("nan")
    r["overshoot_max"] = _nanmax([s["overshoot_pct"] for s in steps_all])
    r["ss_error_max"] = _nanmax([abs(s["ss_error_true"]) for s in steps_all])
    r["coupling_max"] = _nanmax([max(s["coupling_peak"].values(), default=0.0) for s in steps_all])
    r["contact_loss_max"] = _nanmax([cm["contact_loss_fraction"] for cm in met["contacts"].values()])
    fault = 0
    for flag in mc.Status:
        if flag.name in FAULT_BITS:
            fault |= int(flag)
    r["fault_cycles"] = int(np.count_nonzero(np.asarray(log["status"]).astype(np.int64) & fault))
    r["task_error_max"] = _nanmax([t["max_error"] for t in met["tasks"].values()])
    return r


_REFERENCES: dict = {}  # per process: the fault-free reference log of a case (by its scenario)


def _reference_log(campaign: Campaign, run: dict) -> dict | None:
    """The log of the run's case without its faults (its steady state), once per process."""
    import json
    from multicontact.experiment import Experiment, SimulationDiverged
    key = json.dumps(campaign.scenario_dict(run, faults=False), sort_keys=True, default=str)
    if key not in _REFERENCES:
        try:
            _REFERENCES[key] = Experiment(campaign.scenario(run, faults=False)).run().log
        except SimulationDiverged as e:
            _REFERENCES[key] = e.log
    return _REFERENCES[key]


def run_one(campaign: Campaign, run: dict) -> dict:
    """One run's row (never raises for a failed run: the status says what happened)."""
    from multicontact.experiment import Experiment, SimulationDiverged
    from multicontact.metrics import InvalidLog, compute_metrics, fault_metrics
    from multicontact.scenario import ScenarioError
    row = {"run_id": run["run_id"], "point": run["point"], "seed": run["seed"]}
    row.update({k: float(v) for k, v in run["params"].items()})
    if "case" in run:
        row["case"] = run["case"]
    t0, c0 = time.perf_counter(), time.process_time()
    sc = log = None
    try:
        sc = campaign.scenario(run)
        res = Experiment(sc).run()
        log = res.log
        met = compute_metrics(res.log)
        row.update(row_metrics(met, res.log))
        row["sim_time"] = float(res.sim_time)
        row["status"], row["message"] = "ok", ""
    except SimulationDiverged as e:
        row["status"], row["message"] = "diverged", str(e)
        row["diverged_at"] = float(e.t)
        log = e.log
    except InvalidLog as e:
        row["status"], row["message"] = "diverged", str(e)
    except ScenarioError as e:
        row["status"], row["message"] = "invalid", str(e)
    except Exception as e:  # noqa: BLE001 - a bug in one run must not stop a campaign; it is reported
        row["status"], row["message"] = "error", f"{type(e).__name__}: {e}"
    if "case" in run and log is not None and sc is not None:
        ref = _reference_log(campaign, run) if sc.faults else None
        row.update(fault_metrics(log, sc, campaign.report.get("tau_limit"), ref, row["status"] == "diverged"))
    row["wall_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0  # below wall_s when other processes share the cores
    return row


# ---------------------------------------------------------------------------- results table
def have_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
        return True
    except ImportError:
        return False


def _columns(campaign: Campaign, rows) -> list[str]:
    head = ["run_id", "point", "seed"] + (["case"] if campaign.cases else []) + [p.name for p in campaign.parameters]
    head += ["status", "message", "wall_s", "cpu_s", "diverged_at"]
    head += list(FAULT_COLUMNS) if campaign.cases else []
    head += list(METRIC_COLUMNS)
    names = [c["name"] for c in campaign.scenario_data.get("contacts", [])]
    head += [f"{c}.{m}" for c in names for m in CONTACT_METRICS]
    extra = sorted({k for r in rows for k in r} - set(head))
    return head + extra


def _is_int(col) -> bool:
    return col in INT_COLUMNS or col.endswith(".unsettled")


def _normal(col, v):
    """A cell as its column's type: str, int (None when missing) or float (NaN when missing)."""
    if col in STR_COLUMNS:
        return "" if v is None else str(v)
    if v is None or (isinstance(v, str) and v == ""):
        return None if _is_int(col) else float("nan")
    if _is_int(col):
        try:
            return int(float(v))
        except (TypeError, ValueError, OverflowError):
            return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


class ResultsTable:
    """One row per run, kept in ``path`` (.parquet with pyarrow, else .csv); written whole to a
    temporary file and renamed, so an interruption leaves the last complete table."""

    def __init__(self, path: Path, campaign: Campaign):
        self.path, self.campaign = Path(path), campaign
        self.rows: dict[int, dict] = {}
        if self.path.exists():
            for r in self._read():
                self.rows[int(r["run_id"])] = r

    def _read(self) -> list[dict]:
        try:
            if self.path.suffix == ".parquet":
                import pyarrow.parquet as pq
                rows = pq.read_table(self.path).to_pylist()
            else:
                with open(self.path, newline="") as fh:
                    rows = list(csv.DictReader(fh))
        except Exception as e:  # noqa: BLE001 - a damaged table is a user-facing error
            raise CampaignError(self.path, "-", f"cannot read the results table: {type(e).__name__}: {e}") from None
        cols = set().union(*[r.keys() for r in rows]) if rows else set()
        if rows and "run_id" not in cols:
            raise CampaignError(self.path, "-", "not a campaign results table (no run_id column)")
        return [{k: _normal(k, v) for k, v in r.items()} for r in rows]

    def check(self, runs: list[dict]) -> None:
        """The rows in the table must be this campaign's runs (same point, seed, values)."""
        by_id = {r["run_id"]: r for r in runs}
        for rid, row in self.rows.items():
            r = by_id.get(rid)
            ok = r is not None and row.get("seed") == r["seed"] and row.get("case", "") == r.get("case", "") and all(
                row.get(k) is not None and math.isclose(float(row[k]), float(v), rel_tol=1e-9, abs_tol=1e-12)
                for k, v in r["params"].items())
            if not ok:
                raise CampaignError(self.path, "-", f"run {rid} in the table does not match this campaign's run "
                                    f"{rid} (another campaign, or its file changed): use another --out or delete it")

    def add(self, row: dict) -> None:
        self.rows[int(row["run_id"])] = row

    def write(self) -> Path:
        rows = [self.rows[k] for k in sorted(self.rows)]
        cols = _columns(self.campaign, rows)
        norm = [{c: _normal(c, r.get(c)) for c in cols} for r in rows]
        tmp = self.path.with_name(self.path.name + ".tmp")
        if self.path.suffix == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq
            types = {c: (pa.string() if c in STR_COLUMNS else pa.int64() if _is_int(c) else pa.float64()) for c in cols}
            table = pa.table({c: pa.array([r[c] for r in norm], type=types[c]) for c in cols})
            pq.write_table(table, tmp)
        else:
            with open(tmp, "w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=cols)
                w.writeheader()
                for r in norm:
                    w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        os.replace(tmp, self.path)
        return self.path


def table_path(out: Path, fmt: str | None = None) -> Path:
    """``results.parquet`` (pyarrow) or ``results.csv``; an existing table of either kind is kept."""
    out = Path(out)
    if fmt is None:
        for ext in ("parquet", "csv"):
            if (out / f"results.{ext}").exists():
                fmt = ext
                break
    if fmt is None:
        fmt = "parquet" if have_pyarrow() else "csv"
    if fmt == "parquet" and not have_pyarrow():
        raise CampaignError(out / "results.parquet", "-", "a Parquet table needs pyarrow (pip install pyarrow); "
                            "use --format csv")
    return out / f"results.{fmt}"


# ---------------------------------------------------------------------------- running
class Progress:
    def __init__(self, name: str, total: int, done: int, enabled: bool):
        self.name, self.total, self.done0, self.enabled = name, total, done, enabled
        self.done, self.t0, self.counts = done, time.perf_counter(), {}

    def update(self, row: dict) -> None:
        self.done += 1
        self.counts[row["status"]] = self.counts.get(row["status"], 0) + 1
        if not self.enabled:
            return
        el = time.perf_counter() - self.t0
        new = self.done - self.done0
        rate = new / el * 60 if el > 0 else 0.0
        left = (self.total - self.done) / (new / el) if new and el > 0 else float("nan")
        eta = "-" if math.isnan(left) else time.strftime("%H:%M:%S", time.gmtime(left))
        frac = self.done / max(1, self.total)
        bar = "#" * int(30 * frac)
        st = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        sys.stderr.write(f"\r{self.name} [{bar:<30}] {self.done}/{self.total} runs  {st}  {rate:.1f} runs/min  "
                         f"ETA {eta}   ")
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


#: seconds to wait for an existing Dask scheduler (--scheduler) before the one-line error
CONNECT_TIMEOUT = 10.0


def _scheduler_client(scheduler, workers):
    """(client, cluster or None): an existing scheduler, or a LocalCluster of ``workers``
    single-threaded processes on this machine."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise CampaignError("-", "--scheduler" if scheduler else "--workers",
                            "running on Dask needs dask and distributed (pip install dask distributed); "
                            "--workers 0 runs in this process") from None
    import logging
    logging.getLogger("distributed").setLevel(logging.ERROR)
    if scheduler:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT), None
        except (OSError, TimeoutError, ValueError) as e:
            raise CampaignError("-", "--scheduler", f"cannot connect to the Dask scheduler {scheduler!r}: {e}") from None
    cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _worker_run(campaign, run):
    return run_one(campaign, run)


def run_campaign(campaign: Campaign, out, workers: int | None = None, scheduler: str | None = None,
                 progress: bool = True, limit: int | None = None, fmt: str | None = None,
                 flush_every: float = 2.0, report: bool = True) -> dict:
    """Run the campaign's runs missing from ``out``'s results table, on Dask (a LocalCluster of
    ``workers`` processes, default one per core, or the cluster at ``scheduler``) or, with
    ``workers == 0``, one after the other in this process.  ``limit``: at most this many new runs.
    Returns {table, rows, new, skipped, wall_s, report}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = ResultsTable(table_path(out, fmt), campaign)
    runs = campaign.runs()
    table.check(runs)
    todo = [r for r in runs if r["run_id"] not in table.rows]
    skipped = len(runs) - len(todo)
    if limit is not None:
        todo = todo[:int(limit)]
    bar = Progress(campaign.name, len(runs) if limit is None else skipped + len(todo), skipped, progress)
    t0 = time.perf_counter()
    last = time.perf_counter()
    if workers is None:
        workers = os.cpu_count() or 1
    try:
        if todo and workers == 0 and not scheduler:
            for r in todo:
                row = run_one(campaign, r)
                table.add(row)
                bar.update(row)
                if time.perf_counter() - last > flush_every:
                    table.write()
                    last = time.perf_counter()
        elif todo:
            from distributed import as_completed
            client, cluster = _scheduler_client(scheduler, workers)
            try:
                camp = client.scatter(campaign, broadcast=True)
                futs = [client.submit(_worker_run, camp, r, key=f"{campaign.name}-run-{r['run_id']}", pure=False)
                        for r in todo]
                by_key = {f.key: r for f, r in zip(futs, todo)}
                for fut in as_completed(futs):
                    try:
                        row = fut.result()
                    except Exception as e:  # noqa: BLE001 - a lost worker: the run is reported as an error
                        r = by_key[fut.key]
                        row = {"run_id": r["run_id"], "point": r["point"], "seed": r["seed"],
                               **{k: float(v) for k, v in r["params"].items()},
                               "status": "error", "message": f"{type(e).__name__}: {e}"}
                    table.add(row)
                    bar.update(row)
                    fut.release()
                    if time.perf_counter() - last > flush_every:
                        table.write()
                        last = time.perf_counter()
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    finally:
        if todo or not table.path.exists():
            table.write()
        bar.close()
    wall = time.perf_counter() - t0
    res = {"table": table.path, "rows": [table.rows[k] for k in sorted(table.rows)], "new": len(todo),
           "skipped": skipped, "wall_s": wall, "report": None}
    if report:
        from multicontact.campaign_report import write_report
        res["report"] = write_report(campaign, res["rows"], out)
    return res

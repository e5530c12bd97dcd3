"""Scenario files (TOML, stdlib tomllib) for the closed-loop experiments.

A scenario names the robot file, the environments (spring-mounted surfaces of the
MuJoCo scene), the contacts with their model stiffness and force controller, the
motion tasks with gains, the commands, the sensor noise, the duration and the seed.
See python/multicontact/scenarios/paper_4_1.toml for a commented example.

Sign convention: every contact normal points from the robot INTO the environment and
a contact force is POSITIVE WHEN THE ROBOT PUSHES.  The paper plots the same forces
as negative numbers (-5 N .. -15 N); here they are +5 N .. +15 N.

Errors are raised as :class:`ScenarioError` naming the file, the key and the problem.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
ENVIRONMENTS = ("table", "board", "forearm_object")
#: robot-side geometry that touches each environment (robot file, helper notes)
ENV_ROBOT_SIDE = {"table": ("link6", "tip"), "board": ("link6", "tip"), "forearm_object": ("link3", "capsule")}
#: link6 frame, sphere centres (sites tip_table / tip_board of models/puma560.xml; the experiment
#: reads them from the model file, these are the documented values)
TIP_CENTRES = {"table": (0.10, 0.0, 0.15), "board": (0.0, -0.12, 0.03)}


class ScenarioError(ValueError):
    def __init__(self, file, key: str, message: str):
        self.file, self.key, self.message = str(file), key, message
        super().__init__(f"{file}: [{key}] {message}")


# ---------------------------------------------------------------------------- commands
@dataclass
class Command:
    """A scalar signal: hold / step / square / sinusoid.  For motion tasks the value
    is an offset added to the task's initial value; for contacts it is the force [N]."""

    type: str = "hold"
    value: float = 0.0  # hold value; step/square initial level; sinusoid offset
    to: float = 0.0  # step final level
    at: float = 0.0  # step time [s]
    low: float = 0.0
    high: float = 0.0
    period: float = 1.0
    start: float = 0.0  # square / sinusoid start time [s]
    stop: float = math.inf
    amplitude: float = 0.0
    ramp: float = 0.0  # sinusoid: amplitude ramps up over this time [s]

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(value, rate, acceleration) at time t."""
        if self.type == "hold":
            return self.value, 0.0, 0.0
        if self.type == "step":
            return (self.to if t >= self.at else self.value), 0.0, 0.0
        if self.type == "square":
            if t < self.start or t >= self.stop:
                return self.value, 0.0, 0.0
            phase = ((t - self.start) % self.period) / self.period
            return (self.high if phase < 0.5 else self.low), 0.0, 0.0
        if self.type == "sinusoid":
            if t < self.start or t >= self.stop:
                return self.value, 0.0, 0.0
            w = 2 * math.pi / self.period
            s = t - self.start
            a = self.amplitude * (min(1.0, s / self.ramp) if self.ramp > 0 else 1.0)
            da = self.amplitude / self.ramp if (self.ramp > 0 and s < self.ramp) else 0.0
            return (self.value + a * math.sin(w * s), a * w * math.cos(w * s) + da * math.sin(w * s),
                    -a * w * w * math.sin(w * s) + 2 * da * w * math.cos(w * s))
        raise AssertionError(self.type)

    def moving(self, t: float) -> bool:
        return self.type == "sinusoid" and self.start <= t < self.stop and self.amplitude != 0.0

    def sample(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(value, rate, acceleration, moving) at the times of array ``t``: the same numbers as
        calling the command at each time (hold / step / square vectorised with the same float
        operations, sinusoids through the scalar formula)."""
        t = np.asarray(t, float)
        z = np.zeros_like(t)
        if self.type == "hold":
            return np.full_like(t, self.value), z, z.copy(), np.zeros(t.shape, bool)
        if self.type == "step":
            return np.where(t >= self.at, self.to, self.value).astype(float), z, z.copy(), np.zeros(t.shape, bool)
        if self.type == "square":
            on = (t >= self.start) & (t < self.stop)
            phase = np.remainder(t - self.start, self.period) / self.period
            v = np.where(on, np.where(phase < 0.5, self.high, self.low), self.value).astype(float)
            return v, z, z.copy(), np.zeros(t.shape, bool)
        vals = np.array([self(float(x)) for x in t], float).reshape(len(t), 3)
        mov = np.array([self.moving(float(x)) for x in t], bool)
        return vals[:, 0].copy(), vals[:, 1].copy(), vals[:, 2].copy(), mov


_CMD_KEYS = {"hold": {"value"}, "step": {"value", "to", "at"},
             "square": {"value", "low", "high", "period", "start", "stop"},
             "sinusoid": {"value", "amplitude", "period", "start", "stop", "ramp"}}


# ---------------------------------------------------------------------------- scenario
@dataclass
class SurfaceSpec:
    stiffness: float = 6000.0
    damping_ratio: float = 0.7
    mass: float = 0.01
    friction: float = 0.3
    tangential_stiffness: float | None = 1500.0
    gap: float = 0.0


@dataclass
class ContactSpec:
    name: str
    environment: str
    link: str
    model_stiffness: float = 6000.0
    controller: str = "aob"  # aob | state_feedback | pi
    settling_time: float = 0.23
    window: int = 50
    # observer noise Q = [q_f, q_fdot, q_u, q_p] of the AOB (aob.md sections 3, 7); None = the
    # package default multicontact.force_control.DEFAULT_Q
    observer_q: list | None = None
    # "online": R = windowed sample variance of the last `window` measurements (the paper);
    # "fixed": R held at `fixed_variance` [N^2] (ablation baseline)
    variance_estimate: str = "online"
    fixed_variance: float = 0.6
    command: Command = field(default_factory=lambda: Command(value=5.0))


@dataclass
class TaskSpec:
    name: str
    type: str  # orientation | point | joint
    kp: float = 400.0
    kd: float = 40.0
    link: str = ""
    point: tuple = (0.0, 0.0, 0.0)
    axes: list = field(default_factory=list)
    joint: str = ""
    contact: str = ""  # point task on a contact point (e.g. the forearm contact along Z3)
    command: Command = field(default_factory=Command)


@dataclass
class Scenario:
    name: str
    path: str
    description: str = ""
    robot: str = "puma560"
    duration: float = 10.0
    seed: int = 0
    q0: list | None = None  # start configuration; default nominal + q0_offset
    q0_offset: list = field(default_factory=lambda: [0.0] * 6)
    joint_viscous: bool = True
    joint_coulomb: bool = True
    delay_steps: int = 1
    # controller-side model error: the controller's masses, link inertias and rotor armature
    # are all scaled by this factor (the plant keeps the robot file's values)
    inertia_scale: float = 1.0
    noise_variance: float = 0.6
    # surface-roughness sensing model (simulation/sensors.roughness_variance): extra zero-mean
    # noise along a contact's normal on its sensed force, variance rising with the contact's
    # tangential sliding speed v_t: sliding_variance * min(1, v_t / sliding_speed_ref) [N^2]
    sliding_variance: float = 0.0
    sliding_speed_ref: float = 0.005  # [m/s]
    # [s] time constant of a first-order low-pass on the contact's slip VELOCITY before its
    # tangential speed enters the roughness model (0 = instantaneous): roughness noise comes from
    # travelling over the surface profile; a contact vibrating in place (the loop's own reaction
    # to the noise) does not travel, and without the filter that vibration fed the noise back
    sliding_speed_filter: float = 0.0
    environments: dict = field(default_factory=dict)  # name -> SurfaceSpec
    contacts: list = field(default_factory=list)
    tasks: list = field(default_factory=list)
    posture_kp: float = 0.0
    posture_kd: float = 10.0
    forearm_contact_y: float = 0.20


def _num(file, key, v, *, positive=False, nonneg=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(file, key, f"must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise ScenarioError(file, key, f"must be finite, got {v}")
    if positive and v <= 0:
        raise ScenarioError(file, key, f"must be > 0, got {v:g}")
    if nonneg and v < 0:
        raise ScenarioError(file, key, f"must be >= 0, got {v:g}")
    if integer:
        if v != int(v):
            raise ScenarioError(file, key, f"must be an integer, got {v:g}")
        return int(v)
    return v


def _check_keys(file, prefix, table, allowed):
    if not isinstance(table, dict):
        raise ScenarioError(file, prefix, f"must be a table, got {type(table).__name__}")
    for k in table:
        if k not in allowed:
            raise ScenarioError(file, f"{prefix}.{k}" if prefix else k,
                                f"unknown key (allowed: {', '.join(sorted(allowed))})")


def _vector(file, key, v, n=None):
    if not isinstance(v, list) or (n is not None and len(v) != n):
        raise ScenarioError(file, key, f"must be a list of {n or 'some'} numbers, got {v!r}")
    return [_num(file, f"{key}[{i}]", x) for i, x in enumerate(v)]


def _command(file, key, t) -> Command:
    _check_keys(file, key, t, {"type"} | set().union(*_CMD_KEYS.values()))
    typ = t.get("type", "hold")
    if typ not in _CMD_KEYS:
        raise ScenarioError(file, f"{key}.type", f"unknown command type {typ!r} (one of {', '.join(_CMD_KEYS)})")
    for k in t:
        if k != "type" and k not in _CMD_KEYS[typ]:
            raise ScenarioError(file, f"{key}.{k}", f"not a parameter of a {typ!r} command "
                                f"(allowed: {', '.join(sorted(_CMD_KEYS[typ]))})")
    c = Command(type=typ)
    for k in t:
        if k == "type":
            continue
        setattr(c, k, _num(file, f"{key}.{k}", t[k], positive=k == "period", nonneg=k in ("ramp", "start", "at")))
    if typ == "square" and "value" not in t:
        c.value = c.low
    return c


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file (a path, or the name of a shipped scenario)."""
    p = Path(path)
    if not p.exists() and not p.suffix:
        shipped = SCENARIO_DIR / f"{path}.toml"
        if shipped.exists():
            p = shipped
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise ScenarioError(p, "-", "file not found (shipped scenarios: " +
                            ", ".join(sorted(x.stem for x in SCENARIO_DIR.glob("*.toml"))) + ")") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(p, "-", f"cannot read the file: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(p, "-", f"not valid TOML: {e}") from None
    return parse_scenario(data, p)


def parse_scenario(data: dict, file="<scenario>") -> Scenario:
    f = file
    _check_keys(f, "", data, {"name", "description", "robot", "duration", "seed", "plant", "controller_model",
                              "noise", "environment", "contacts", "tasks", "posture"})
    sc = Scenario(name=str(data.get("name", Path(str(f)).stem)), path=str(f))
    sc.description = str(data.get("description", ""))
    sc.robot = str(data.get("robot", "puma560"))
    sc.duration = _num(f, "duration", data.get("duration", 10.0), positive=True)
    sc.seed = _num(f, "seed", data.get("seed", 0), integer=True, nonneg=True)
    plant = data.get("plant", {})
    _check_keys(f, "plant", plant, {"q0", "q0_offset", "joint_viscous", "joint_coulomb", "delay_steps",
                                    "forearm_contact_y"})
    if "q0" in plant:
        sc.q0 = _vector(f, "plant.q0", plant["q0"], 6)
    if "q0_offset" in plant:
        sc.q0_offset = _vector(f, "plant.q0_offset", plant["q0_offset"], 6)
    for k in ("joint_viscous", "joint_coulomb"):
        if k in plant:
            if not isinstance(plant[k], bool):
                raise ScenarioError(f, f"plant.{k}", f"must be true or false, got {plant[k]!r}")
            setattr(sc, k, plant[k])
    sc.delay_steps = _num(f, "plant.delay_steps", plant.get("delay_steps", 1), integer=True, nonneg=True)
    sc.forearm_contact_y = _num(f, "plant.forearm_contact_y", plant.get("forearm_contact_y", 0.20), positive=True)
    cm = data.get("controller_model", {})
    _check_keys(f, "controller_model", cm, {"inertia_scale"})
    sc.inertia_scale = _num(f, "controller_model.inertia_scale", cm.get("inertia_scale", 1.0), positive=True)
    noise = data.get("noise", {})
    _check_keys(f, "noise", noise, {"variance", "sliding_variance", "sliding_speed_ref", "sliding_speed_filter"})
    sc.noise_variance = _num(f, "noise.variance", noise.get("variance", 0.6), nonneg=True)
    sc.sliding_variance = _num(f, "noise.sliding_variance", noise.get("sliding_variance", 0.0), nonneg=True)
    sc.sliding_speed_ref = _num(f, "noise.sliding_speed_ref", noise.get("sliding_speed_ref", 0.005), positive=True)
    sc.sliding_speed_filter = _num(f, "noise.sliding_speed_filter", noise.get("sliding_speed_filter", 0.0),
                                   nonneg=True)
    envs = data.get("environment", {})
    _check_keys(f, "environment", envs, set(ENVIRONMENTS))
    for name, t in envs.items():
        key = f"environment.{name}"
        _check_keys(f, key, t, set(SurfaceSpec.__dataclass_fields__))
        s = SurfaceSpec()
        for k, v in t.items():
            setattr(s, k, _num(f, f"{key}.{k}", v, positive=k in ("stiffness", "mass", "tangential_stiffness"),
                               nonneg=k in ("damping_ratio", "friction")))
        sc.environments[name] = s
    post = data.get("posture", {})
    _check_keys(f, "posture", post, {"kp", "kd"})
    sc.posture_kp = _num(f, "posture.kp", post.get("kp", 0.0), nonneg=True)
    sc.posture_kd = _num(f, "posture.kd", post.get("kd", 10.0), nonneg=True)

    contacts = data.get("contacts", [])
    if not isinstance(contacts, list) or not contacts:
        raise ScenarioError(f, "contacts", "need at least one [[contacts]] entry")
    names = set()
    for i, t in enumerate(contacts):
        key = f"contacts[{i}]"
        _check_keys(f, key, t, {"name", "environment", "link", "model_stiffness", "controller", "settling_time",
                                "window", "observer_q", "variance_estimate", "fixed_variance", "command"})
        env = t.get("environment")
        if env not in ENVIRONMENTS:
            raise ScenarioError(f, f"{key}.environment", f"unknown environment {env!r} (one of {', '.join(ENVIRONMENTS)})")
        if env not in sc.environments:
            raise ScenarioError(f, f"{key}.environment", f"environment {env!r} has no [environment.{env}] table")
        link = str(t.get("link", ENV_ROBOT_SIDE[env][0]))
        c = ContactSpec(name=str(t.get("name", env)), environment=env, link=link)
        if c.name in names:
            raise ScenarioError(f, f"{key}.name", f"duplicate contact name {c.name!r}")
        names.add(c.name)
        c.model_stiffness = _num(f, f"{key}.model_stiffness", t.get("model_stiffness", 6000.0), positive=True)
        c.controller = str(t.get("controller", "aob"))
        if c.controller not in ("aob", "state_feedback", "pi"):
            raise ScenarioError(f, f"{key}.controller", f"unknown controller {c.controller!r} (aob, state_feedback, pi)")
        c.settling_time = _num(f, f"{key}.settling_time", t.get("settling_time", 0.23), positive=True)
        c.window = _num(f, f"{key}.window", t.get("window", 50), integer=True, positive=True)
        if "observer_q" in t:
            c.observer_q = _vector(f, f"{key}.observer_q", t["observer_q"], 4)
            if any(x < 0 for x in c.observer_q):
                raise ScenarioError(f, f"{key}.observer_q", f"entries must be >= 0, got {c.observer_q}")
        c.variance_estimate = str(t.get("variance_estimate", "online"))
        if c.variance_estimate not in ("online", "fixed"):
            raise ScenarioError(f, f"{key}.variance_estimate",
                                f"unknown variance estimate {c.variance_estimate!r} (online, fixed)")
        c.fixed_variance = _num(f, f"{key}.fixed_variance", t.get("fixed_variance", 0.6), positive=True)
        if "command" in t:
            c.command = _command(f, f"{key}.command", t["command"])
        sc.contacts.append(c)
    tasks = data.get("tasks", [])
    if not isinstance(tasks, list):
        raise ScenarioError(f, "tasks", f"must be a list of [[tasks]] tables, got {tasks!r}")
    for i, t in enumerate(tasks):
        key = f"tasks[{i}]"
        _check_keys(f, key, t, {"name", "type", "kp", "kd", "link", "point", "axes", "joint", "contact", "command"})
        typ = t.get("type")
        if typ not in ("orientation", "point", "joint"):
            raise ScenarioError(f, f"{key}.type", f"unknown task type {typ!r} (orientation, point, joint)")
        ts = TaskSpec(name=str(t.get("name", f"task{i}")), type=typ)
        ts.kp = _num(f, f"{key}.kp", t.get("kp", 400.0), nonneg=True)
        ts.kd = _num(f, f"{key}.kd", t.get("kd", 40.0), nonneg=True)
        ts.link = str(t.get("link", ""))
        ts.joint = str(t.get("joint", ""))
        ts.contact = str(t.get("contact", ""))
        if typ == "joint" and not ts.joint:
            raise ScenarioError(f, f"{key}.joint", "a joint task needs 'joint'")
        if typ in ("orientation", "point") and not ts.link and not ts.contact:
            raise ScenarioError(f, f"{key}.link", f"a {typ} task needs 'link'")
        if ts.contact and ts.contact not in names:
            raise ScenarioError(f, f"{key}.contact", f"unknown contact {ts.contact!r}")
        if "point" in t:
            ts.point = tuple(_vector(f, f"{key}.point", t["point"], 3))
        if typ == "point":
            if "axes" not in t or not isinstance(t["axes"], list) or not t["axes"]:
                raise ScenarioError(f, f"{key}.axes", "a point task needs 'axes' (list of 3-vectors, world)")
            ts.axes = [_vector(f, f"{key}.axes[{j}]", a, 3) for j, a in enumerate(t["axes"])]
            if len(ts.axes) != 1 and "command" in t:
                raise ScenarioError(f, f"{key}.command", "commands are supported for one-axis point tasks only")
        if "command" in t:
            if not isinstance(t["command"], dict):
                raise ScenarioError(f, f"{key}.command", f"must be a table, got {t['command']!r}")
            if typ == "orientation" and t["command"].get("type", "hold") != "hold":
                raise ScenarioError(f, f"{key}.command.type", "orientation tasks only support 'hold'")
            ts.command = _command(f, f"{key}.command", t["command"])
        sc.tasks.append(ts)
    return sc


def validate_against_robot(sc: Scenario, robot) -> None:
    """Names that need the robot model: links and joints."""
    links, joints = set(robot.link_names), set(robot.joint_names)
    for i, c in enumerate(sc.contacts):
        if c.link not in links:
            raise ScenarioError(sc.path, f"contacts[{i}].link", f"unknown link {c.link!r} of robot {sc.robot!r} "
                                f"(links: {', '.join(sorted(links))})")
        if c.link != ENV_ROBOT_SIDE[c.environment][0]:
            raise ScenarioError(sc.path, f"contacts[{i}].link", f"the {c.environment} touches "
                                f"{ENV_ROBOT_SIDE[c.environment][0]} in this scene, not {c.link!r}")
    for i, t in enumerate(sc.tasks):
        if t.link and t.link not in links:
            raise ScenarioError(sc.path, f"tasks[{i}].link", f"unknown link {t.link!r} (links: {', '.join(sorted(links))})")
        if t.joint and t.joint not in joints:
            raise ScenarioError(sc.path, f"tasks[{i}].joint", f"unknown joint {t.joint!r} (joints: {', '.join(sorted(joints))})")


def shipped_scenarios() -> list[Path]:
    return sorted(SCENARIO_DIR.glob("*.toml"))

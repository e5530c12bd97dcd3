"""Scenario files (TOML): a robot, a scene around it, the contacts to control, motion tasks,
commands.  Every key, its type, unit, default and meaning is declared once, in the tables
below (``SCHEMA``); the parser, the defaults and the reference (``docs/scenario_reference.md``,
``python -m multicontact.scenario --reference``) all come from them.

A scenario has these tables (see the shipped ``scenarios/*.toml`` for commented examples):

* ``[robot]``: the robot file (MJCF, or URDF), its start pose, plant-only friction switches;
* ``[timing]``: physics step, control period, torque delay;
* ``[geometry.NAME]``: a robot contact primitive on a link (the model's own geom by name, or
  a sphere / capsule / box given here);
* ``[objects.NAME]``: an environment object (plane, box, capsule, cylinder), placed at a world
  pose or so that it just touches a robot geometry at the start pose; fixed, or on a spring
  mount of known stiffness [N/m];
* ``[sensors.NAME]``: a 6-axis force/torque sensor at a site of the robot, or a load cell under
  a spring-mounted object, with its noise and surface-roughness models;
* ``[[contacts]]``: a controlled contact = (robot geometry, object) read by a sensor, with its
  model stiffness, force controller and force command;
* ``[[supports]]`` (a floating base): rigid supports, e.g. the soles on the floor: a robot
  geometry resting on a fixed object, 6 rows (plane) or 3 (point), with the friction and
  centre-of-pressure limits the controller checks its predicted support forces against;
* ``[[tasks]]``, ``[posture]``: motion in the contacts' null space.

Sign convention: every contact normal points from the robot INTO the environment and a
contact force is POSITIVE WHEN THE ROBOT PUSHES.  The paper plots the same forces as negative
numbers (-5 N .. -15 N); here they are +5 N .. +15 N.

Errors are raised as :class:`ScenarioError` naming the file, the key and the problem.
"""
from __future__ import annotations

import dataclasses
import copy
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from multicontact._core import ContactLifecycle as _Lifecycle
#: life-cycle keys that may be 0 (the others must be > 0)
_LIFE_NONNEG = ("touch_speed_tol", "fast_loss_fraction", "loss_confirm_speed", "approach_timeout",
                "recontact_ramp_time")

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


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


_CMD_KEYS = {"hold": ("value",), "step": ("value", "to", "at"),
             "square": ("value", "low", "high", "period", "start", "stop"),
             "sinusoid": ("value", "amplitude", "period", "start", "stop", "ramp")}
_CMD_DOC = {"value": "hold value; step / square initial level (square: default `low`); sinusoid offset",
            "to": "step: final level", "at": "step: time of the step [s]", "low": "square: low level",
            "high": "square: high level (first half period)", "period": "square / sinusoid period [s]",
            "start": "square / sinusoid: start time [s]", "stop": "square / sinusoid: stop time [s]",
            "amplitude": "sinusoid amplitude", "ramp": "sinusoid: the amplitude ramps up over this time [s]"}


# ---------------------------------------------------------------------------- the schema
REQUIRED = object()


@dataclass(frozen=True)
class Key:
    """One scenario key: ``kind`` in number, integer, bool, string, choice, vector (``n``
    entries, or any number if n is None), vectors (a list of 3-vectors), command."""

    name: str
    kind: str
    default: object = None  # None: optional, no value; REQUIRED: must be given
    unit: str = ""
    doc: str = ""
    n: int | None = None
    choices: tuple = ()
    positive: bool = False
    nonneg: bool = False


def _keys(*ks: Key) -> dict[str, Key]:
    return {k.name: k for k in ks}


TOP = _keys(
    Key("name", "string", None, doc="scenario name (default: the file name)"),
    Key("description", "string", "", doc="one line, shown by `multicontact list`"),
    Key("duration", "number", 10.0, "s", "simulated time", positive=True),
    Key("seed", "integer", 0, doc="seed of the sensor noise", nonneg=True),
    Key("force_controller", "choice", None, choices=("aob", "state_feedback", "pi"),
        doc="every contact's force controller (one switch for the scene; default: each contact's `controller`)"),
)
ROBOT = _keys(
    Key("model", "string", REQUIRED, doc="shipped model name (`puma560`, `panda`, ...) or a path to an MJCF (.xml) "
        "or URDF (.urdf) file, relative to the scenario file"),
    Key("q0", "vector", None, "rad", "start pose, one value per joint (default: `keyframe`, else the model's "
        "reference pose); checked against the joint limits. A floating base (a free joint at the root): "
        "MuJoCo's qpos, [x y z, qw qx qy qz, joints] (m, unit quaternion, rad)"),
    Key("keyframe", "string", None, doc="start pose from a named <key> of the MJCF"),
    Key("joint_viscous", "bool", True, doc="plant-only viscous joint friction (the robot file's joint damping)"),
    Key("joint_coulomb", "bool", True, doc="plant-only Coulomb joint friction (the robot file's frictionloss)"),
    Key("friction_scale", "number", 1.0, doc="the robot file's joint damping and frictionloss times this (plant only)",
        nonneg=True),
    Key("inertia_scale", "number", 1.0, doc="controller-side model error: the controller's masses, link inertias "
        "and rotor armature times this (the plant keeps the file's)", positive=True),
    # issue 10: the controller's torque limits (the plant's actuators: a torque_limit fault)
    Key("torque_limits", "limits", "model", "N m", "the controller's |tau| limits, applied with priority (posture, "
        "then tasks, then contacts scaled; Controller.set_torque_limits): \"model\" (the controller's default: the "
        "robot file's actuatorfrcrange / URDF effort, Controller.use_model_torque_limits; the shipped PUMA560 has "
        "none), \"none\" (no limits) or one value per actuated joint (> 0)"),
)
TIMING = _keys(
    Key("physics_dt", "number", 0.0005, "s", "MuJoCo time step", positive=True),
    Key("control_dt", "number", 0.002, "s", "servo period (a whole number of physics steps)", positive=True),
    Key("delay_steps", "integer", 1, doc="the torque is applied this many servo periods late, held (ZOH)",
        nonneg=True),
    Key("impratio", "number", 1.0, "", "MuJoCo's frictional-to-normal constraint impedance ratio (elliptic cones): "
        "above 1 the soft friction creeps less under a steady tangential force (rigid supports: feet that "
        "stay put)", positive=True),
)
GEOMETRY = _keys(
    Key("geom", "string", None, doc="a sphere, capsule or box geom of the robot file, by name (its link is the "
        "geom's body); or give `link` + `type` and the shape keys"),
    Key("link", "string", None, doc="the link (body) the primitive is fixed to"),
    Key("type", "choice", None, choices=("sphere", "capsule", "box"), doc="primitive added to `link`"),
    Key("pos", "vector", None, "m", "sphere / box centre in the link frame", n=3),
    Key("fromto", "vector", None, "m", "capsule axis end points in the link frame", n=6),
    Key("radius", "number", None, "m", "sphere / capsule radius", positive=True),
    Key("half_sizes", "vector", None, "m", "box half sizes along the link axes", n=3),
    Key("model_error", "vector", [0.0, 0.0, 0.0], "m", "controller-side error: the contact geometry estimation "
        "believes the primitive shifted by this (link frame); the plant keeps it where it is", n=3),
)
OBJECT = _keys(
    Key("type", "choice", REQUIRED, choices=("plane", "box", "capsule", "cylinder"),
        doc="shape (a plane is infinite and must be fixed)"),
    Key("half_sizes", "vector", None, "m", "box: half sizes along the world axes; plane: drawn half size", n=3),
    Key("radius", "number", None, "m", "capsule / cylinder radius", positive=True),
    Key("half_length", "number", None, "m", "capsule / cylinder half length", positive=True),
    Key("axis", "vector", None, "", "capsule / cylinder axis direction (in `normal_frame`)", n=3),
    Key("pos", "vector", None, "m", "centre in world (or give `touch`)", n=3),
    Key("touch", "string", None, doc="a robot geometry: the object is placed so that its face (box, plane) or "
        "side (capsule, cylinder) just touches it at the start pose, along `normal`"),
    Key("touch_at", "vector", None, "m", "with `touch` on a capsule: the touch point is the axis point nearest "
        "to this point (link frame; default the axis middle)", n=3),
    Key("normal", "vector", None, "", "contact normal, from the robot into the object (in `normal_frame`); "
        "also the axis of a spring mount", n=3),
    Key("normal_frame", "choice", "world", choices=("world", "link"),
        doc="frame of `normal` and `axis`: world, or the touched geometry's link at the start pose"),
    Key("gap", "number", 0.0, "m", "with `touch`: distance left between the surfaces (< 0: preload)"),
    Key("offset", "vector", [0.0, 0.0, 0.0], "m", "shift of the object's centre across the normal (world)", n=3),
    Key("mount", "choice", "fixed", choices=("fixed", "spring"),
        doc="fixed to the world, or on a slide joint along `normal` with a spring behind it"),
    Key("stiffness", "number", None, "N/m", "spring mount: the environment stiffness along the normal",
        positive=True),
    Key("damping_ratio", "number", 0.7, "", "spring mount: damping = ratio * 2 sqrt(k m)", nonneg=True),
    Key("mass", "number", 0.01, "kg", "spring mount: moving mass (gravity compensated)", positive=True),
    Key("tangential_stiffness", "number", 0.0, "N/m", "spring mount: compliance across the normal (two slide "
        "joints; 0 = rigid)", nonneg=True),
    Key("tangential_damping_ratio", "number", 0.7, "", "spring mount: damping ratio across the normal",
        nonneg=True),
    Key("friction", "number", 0.3, "", "Coulomb friction coefficient with the robot", nonneg=True),
)
SENSOR = _keys(
    Key("type", "choice", REQUIRED, choices=("force_torque", "load_cell"),
        doc="force_torque: 6-axis at a robot site (the wrench of the site's body and its children on the "
        "environment, their weight compensated); load_cell: under a spring-mounted object (reads the force "
        "its mount transmits, k x + c x')"),
    Key("site", "string", None, doc="force_torque: a site of the robot file"),
    Key("link", "string", None, doc="force_torque: or a link (body) of the robot file: the sensor sits at its "
        "origin and reads that link and everything beyond it"),
    Key("object", "string", None, doc="load_cell: the object it carries"),
    Key("noise_variance", "number", 0.6, "N^2", "Gaussian noise on every force component (paper: ~0.6 N^2)",
        nonneg=True),
    Key("sliding_variance", "number", 0.0, "N^2", "surface roughness: extra variance along a contact's normal "
        "while it slides (paper 4.1: ~100 N^2), times min(1, v_t / sliding_speed_ref)", nonneg=True),
    Key("sliding_speed_ref", "number", 0.005, "m/s", "slip speed at which sliding_variance is reached",
        positive=True),
    Key("sliding_speed_filter", "number", 0.0, "s", "time constant of a low-pass on the slip velocity before "
        "the roughness model (0: none)", nonneg=True),
    Key("contact_forces", "choice", "projection", choices=("projection", "extraction"),
        doc="force_torque: each contact's reading = the sensor's force projected on its normal (the paper's), or "
        "extraction: the wrench (force and moment) split into its contacts' forces by the geometry, the least "
        "tangential split (the paper's proposal; a contact's friction no longer leaks into another's reading)"),
    Key("torque_noise_variance", "number", None, "N^2 m^2", "force_torque with extraction: Gaussian noise on "
        "every moment component (default: noise_variance x (0.1 m)^2, a 0.1 m lever)", nonneg=True),
)
CONTACT = _keys(
    Key("name", "string", REQUIRED, doc="contact name (the controller's)"),
    Key("geometry", "string", REQUIRED, doc="the robot geometry that touches (a [geometry.NAME])"),
    Key("object", "string", REQUIRED, doc="the object it touches (an [objects.NAME])"),
    Key("sensor", "string", REQUIRED, doc="the sensor whose force, projected on the normal, is the measurement"),
    Key("model_stiffness", "number", 6000.0, "N/m", "k_s of the force controller's design (eq. 15)",
        positive=True),
    Key("controller", "choice", "aob", choices=("aob", "state_feedback", "pi"), doc="force controller"),
    Key("settling_time", "number", 0.23, "s", "designed 2 % settling time", positive=True),
    Key("window", "integer", 50, "samples", "on-line variance window", positive=True),
    Key("observer_q", "vector", None, "", "AOB process noise [q_f, q_fdot, q_u, q_p] (default "
        "force_control.DEFAULT_Q)", n=4, nonneg=True),
    Key("variance_estimate", "choice", "online", choices=("online", "readings", "fixed"),
        doc="R on line from the readings' second differences over the window (a commanded step does not raise "
        "it; docs/design/aob.md section 9), or readings: the paper's windowed sample variance of the readings, "
        "or held at fixed_variance"),
    Key("fixed_variance", "number", 0.6, "N^2", "R with variance_estimate = fixed", positive=True),
    Key("observer_design", "choice", "default", choices=("default", "noise_aware"),
        doc="AOB process noise: default (force_control.DEFAULT_Q, or observer_q), or noise_aware: Q scaled with "
        "the sensor's noise variance and q_p chosen for ripple_per_sigma or rejection_time (aob.md section 9)"),
    Key("ripple_per_sigma", "number", None, "", "noise_aware: the true-force ripple per sensor sigma to design "
        "for", positive=True),
    Key("rejection_time", "number", None, "s", "noise_aware: the rejection time of a step input disturbance to "
        "design for", positive=True),
    Key("observer_edge_q", "number", None, "", "AOB: command-aware process noise, the active-state weight q_p "
        "right after a command edge, decaying back to Q's with observer_edge_time (aob.md section 11)", nonneg=True),
    Key("observer_edge_time", "number", None, "s", "observer_edge_q: decay time constant of the raised q_p "
        "(none: the AOB's, 0.2 s), at least timing.control_dt", positive=True),
    Key("observer_velocity_variance", "number", None, "(m/s)^2", "AOB: velocity-aided observer, the variance of "
        "the contact's normal velocity (from the joint encoders) as a measurement of f_dot / k_s (aob.md section 12)",
        positive=True),
    Key("observer_velocity_stiffness", "choice", "model", choices=("model", "estimated"),
        doc="observer_velocity_variance: the stiffness k_v of the velocity measurement v = f_dot / k_v: "
        "model_stiffness, or the on-line estimate (trusted and confident only, low-passed, within 0.5-2x "
        "model_stiffness; the gains stay the design's) (aob.md section 13)"),
    Key("stiffness_estimation", "bool", False, doc="AOB: estimate the environment's stiffness on line and "
        "re-design the gains as it changes (aob.md section 10)"),
    Key("stiffness_range", "vector", None, "N/m", "stiffness_estimation: [k_min, k_max] (default: the "
        "estimator's own, around model_stiffness)", n=2, positive=True),
    Key("command", "command", {"type": "hold", "value": 5.0}, "N", "force command"),
    # issue 10: the contact's life cycle (Controller.set_contact_lifecycle; the defaults are the controller's)
    Key("lifecycle", "bool", False, doc="manage the contact's life cycle: it starts free, approaches at "
        "`approach_at`, is detected, loaded (the desired force ramps to the command), released at `release_at`; "
        "a lost contact is held and approached again after `hold_time` (`reapproach`)"),
    Key("approach_at", "number", 0.0, "s", "life cycle: start of the guarded approach along the normal",
        nonneg=True),
    Key("approach_speed", "number", 0.02, "m/s", "life cycle: approach speed (also of a re-approach)",
        positive=True),
    Key("release_at", "number", None, "s", "life cycle: release (force ramps to 0, the row leaves; default never)",
        nonneg=True),
    Key("reapproach", "bool", True, doc="life cycle: the controller approaches a lost contact again at "
        "`approach_speed` once it has been held for `hold_time` and the hold did not fail into the safe stop "
        "(ContactLifecycle.reapproach_speed = approach_speed; false: 0, it stays lost)"),
    Key("return_time", "number", float(_Lifecycle().return_time), "s", "life cycle: once the released row has "
        "left, the controller moves the posture's reference from the pose then back to its own along a smooth "
        "step 3 s^2 - 2 s^3 over this time (fixed base; 0: at once) (ContactLifecycle.return_time)", nonneg=True),
    Key("lifecycle_noise_variance", "number", None, "N^2", "life cycle: the reading's variance behind the touch "
        "threshold (default: the sensor's `noise_variance`, or the controller's default where that is 0)",
        positive=True),
    *(Key(k, "number", float(getattr(_Lifecycle(), k)), u, f"life cycle: {d} (ContactLifecycle.{k})",
          nonneg=k in _LIFE_NONNEG, positive=k not in _LIFE_NONNEG)
      for k, u, d in (("k_sigma", "", "touch threshold = k_sigma sigma on the mean of two readings"),
                      ("touch_speed_tol", "m/s", "a touch counts while v_n >= -tol (not moving away)"),
                      ("approach_gain", "1/s", "k_a of the approach f^* = k_a (v - v_n) and the hold -k_a v_n"),
                      ("max_approach_speed", "m/s", "fastest approach the controller accepts"),
                      ("ramp_time", "s", "desired force: touch force -> command"),
                      ("release_time", "s", "desired force -> 0 at a release"),
                      ("loss_fraction", "", "lost when the mean reading < loss_fraction x the desired force"),
                      ("loss_speed", "m/s", "lost when moving away faster"),
                      ("max_normal_speed", "m/s", "in force control, a faster normal speed is damped"),
                      ("normal_damping", "1/s", "that damping"),
                      ("hold_time", "s", "a lost contact still moving faster than hold_speed after this: safe stop; "
                       "also the re-approach delay"),
                      ("hold_speed", "m/s", "see hold_time"),
                      ("fast_loss_fraction", "", "after the ramp, also lost when the mean reading < min(this x y, "
                       "y - k_sigma sigma), or the reading alone < min(this x y, y - sqrt(2) k_sigma sigma), y the "
                       "reading low-passed over 5 periods, while not moving away (0: off)"),
                      ("loss_confirm_speed", "m/s", "the fast loss test needs v_n >= -this (not moving away)"),
                      ("approach_timeout", "s", "> 0: an approach without a touch after this long enters the safe stop "
                       "(0: no bound)"),
                      ("recontact_ramp_time", "s", "> 0: after a loss, the re-made row's force-control command f^* "
                       "ramps in over this time from the touch, from the share v_n / approach speed the link still "
                       "has (a surface coming back onto a held link: from 0; an impact at the approach speed: in "
                       "full; 0: in full at once)"))),
)
#: the CONTACT keys that are ContactLifecycle fields (handed to Controller.set_contact_lifecycle)
LIFECYCLE_PARAMS = ("k_sigma", "touch_speed_tol", "approach_gain", "max_approach_speed", "ramp_time", "release_time",
                    "loss_fraction", "loss_speed", "max_normal_speed", "normal_damping", "hold_time", "hold_speed",
                    "fast_loss_fraction", "loss_confirm_speed", "approach_timeout",
                    "recontact_ramp_time", "return_time")
#: the CONTACT keys handed to it under another name: reapproach_speed = approach_speed if `reapproach` else 0
TASK = _keys(
    Key("name", "string", None, doc="task name (default task<i>)"),
    Key("type", "choice", REQUIRED, choices=("orientation", "point", "joint", "com"),
        doc="task kind (com: the robot's centre of mass along `axes`, a floating base's balance)"),
    Key("kp", "number", 400.0, "1/s^2", "stiffness of the unit-mass task (eq. 24)", nonneg=True),
    Key("kd", "number", 40.0, "1/s", "damping of the unit-mass task", nonneg=True),
    Key("link", "string", None, doc="orientation / point task: the link"),
    Key("point", "vector", [0.0, 0.0, 0.0], "m", "point task: the point in the link frame", n=3),
    Key("contact", "string", None, doc="point task on a contact's point (its link and point, e.g. the forearm "
        "contact along the link)"),
    Key("axes", "vectors", None, "", "point / com task: world axes (unit after normalisation)"),
    Key("joint", "string", None, doc="joint task: the joint"),
    Key("command", "command", {"type": "hold"}, "m, rad", "offset from the task's start value (orientation: hold "
        "only)"),
)
SUPPORT = _keys(
    Key("name", "string", None, doc="support name (default support<i>)"),
    Key("geometry", "string", REQUIRED, doc="the robot geometry resting on the object (a [geometry.NAME]; a box "
        "for kind = plane, e.g. a sole); its link is the supported link"),
    Key("object", "string", REQUIRED, doc="the fixed object it rests on (an [objects.NAME] with a normal: a plane, "
        "or a box placed by `touch` / given `normal`)"),
    Key("kind", "choice", "plane", choices=("plane", "point"),
        doc="plane: 6 rows (force and moment at the centre of the box face on the object: a flat foot); point: "
        "3 rows (force at the geometry's point on the object)"),
    Key("mu", "number", None, "", "friction coefficient of the friction-cone check (default: the object's "
        "`friction`)", positive=True),
    Key("half_sizes", "vector", None, "m", "plane: the sole's half sizes along the support frame's x, y for the "
        "centre-of-pressure check (default: the box face's). The support frame: origin at the face centre, z "
        "out of the object into the robot, x along the face's first box axis", n=2, nonneg=True),
    Key("f_min", "number", 0.0, "N", "least normal force of the unilateral check", nonneg=True),
)
FAULT_KINDS = ("noise_burst", "dropout", "frozen", "zero", "bias", "spike", "surface_motion", "start_gap",
               "torque_limit", "encoder_noise", "encoder_quantization", "jitter")
#: per fault kind: what `target` names, and the kind-specific keys it takes (besides kind, target, t_start,
#: duration, t_end)
READING_FAULTS = ("noise_burst", "dropout", "frozen", "zero", "bias", "spike")
FAULT_TARGETS = {**{k: "sensor" for k in READING_FAULTS}, "surface_motion": "object", "start_gap": "object",
                 "torque_limit": "joint", "encoder_noise": "joint", "encoder_quantization": "joint", "jitter": None}
FAULT_KEYS = {"noise_burst": ("std",), "dropout": (), "frozen": (), "zero": (), "bias": ("value",),
              "spike": ("value",), "surface_motion": ("amplitude", "profile", "ramp"), "start_gap": ("distance",),
              "torque_limit": ("limit",), "encoder_noise": ("std", "velocity_std"),
              "encoder_quantization": ("resolution", "bits", "velocity_resolution"), "jitter": ("amplitude",)}
FAULT = _keys(
    Key("kind", "choice", REQUIRED, choices=FAULT_KINDS,
        doc="readings (every contact force read by `target`, after the physics): noise_burst (std x N(0, 1) on every "
        "force component of the sensor), "
        "dropout (NaN), frozen (the last reading before, held), zero, bias (+ value), spike (the reading = "
        "value); surface_motion (a spring-mounted object's mount anchor moves `amplitude` away along its "
        "normal and back); start_gap (the object starts `distance` farther along its normal than the controller "
        "assumes); torque_limit (the plant's actuators saturate at `limit`); encoder_noise, encoder_quantization "
        "(on the q, q_dot the controller sees); jitter (the servo instant moves by whole physics steps, up to "
        "`amplitude`; the physics keeps its step)"),
    Key("target", "target", "all", doc="reading faults: a sensor (its contacts' readings) or \"all\"; surface_motion, "
        "start_gap: an object; torque_limit, encoder_*: a joint, a list of joints or \"all\" (the actuated ones); "
        "jitter: -"),
    Key("t_start", "number", 0.0, "s", "start of the window (not for start_gap)", nonneg=True),
    Key("duration", "number", None, "s", "length of the window (default: to the end; a spike: one servo cycle)",
        positive=True),
    Key("t_end", "number", None, "s", "or the end of the window (not with `duration`)", nonneg=True),
    Key("std", "number", None, "N, rad", "noise_burst: std of the added noise per force component [N]; "
        "encoder_noise: on q [rad]",
        nonneg=True),
    Key("velocity_std", "number", 0.0, "rad/s", "encoder_noise: std of the noise on q_dot", nonneg=True),
    Key("value", "number", None, "N", "bias: added to the reading; spike: the reading"),
    Key("amplitude", "number", None, "m, s", "surface_motion: how far the anchor moves away from the robot [m] "
        "(< 0: toward it); jitter: the largest shift of the servo instant [s]"),
    Key("profile", "choice", "smooth", choices=("step", "ramp", "smooth"),
        doc="surface_motion: how it moves out over `ramp` after t_start and back over `ramp` before the end "
        "(step: at once; ramp: linear; smooth: (1 - cos) / 2)"),
    Key("ramp", "number", 0.05, "s", "surface_motion: the time out (and back) with profile ramp / smooth "
        "(<= half the window)", nonneg=True),
    Key("distance", "number", None, "m", "start_gap: how much farther the object starts (< 0: pushed in)"),
    Key("limit", "vector", None, "N m", "torque_limit: the largest torque magnitude per target joint, or one value "
        "for all", nonneg=True),
    Key("resolution", "number", None, "rad", "encoder_quantization: q rounded to this step", positive=True),
    Key("bits", "integer", None, "", "encoder_quantization: or counts per turn = 2^bits (resolution 2 pi / 2^bits)",
        positive=True),
    Key("velocity_resolution", "number", 0.0, "rad/s", "encoder_quantization: q_dot rounded to this step "
        "(0: not)", nonneg=True),
)
POSTURE = _keys(
    Key("kp", "number", 0.0, "1/s^2", "posture stiffness to the start pose (lowest priority)", nonneg=True),
    Key("kd", "number", 10.0, "1/s", "posture damping", nonneg=True),
)

# What the controller compensates beyond the paper's law (issue "Fidelity"); every default
# None = the C++ default (JointFrictionModel in joint_friction.hpp: one place for each default).
COMPENSATION = _keys(
    Key("joint_friction", "choice", "off", choices=("off", "identify", "stated"),
        doc="joint friction compensation: identify = run the identification segment (the scene's robot in free "
        "space, multicontact.friction_id; fixed-base robots) before the experiment and compensate what it "
        "measured; stated = compensate the robot file's own friction (its frictionloss and damping, as a data "
        "sheet states them; also floating-base robots, which the identification cannot move in free space); "
        "the plant keeps its friction"),
    Key("joint_friction_fraction", "number", None, "", "compensated fraction of the identified (or stated) friction, "
        "in [0, 1]",
        nonneg=True),
    Key("joint_friction_v_s", "number", None, "rad/s", "velocity scale of the Coulomb switch and of the at-rest "
        "blend", positive=True),
    Key("joint_friction_a_s", "number", None, "rad/s^2", "acceleration scale of the at-rest direction "
        "(the commanded acceleration)", positive=True),
    Key("joint_friction_edge_fraction", "number", None, "", "command-aware compensation: the compensated fraction "
        "right after a contact's force command steps, in [joint_friction_fraction, 1], decaying back with "
        "joint_friction_edge_time (the coupling, aob.md section 11)", nonneg=True),
    Key("joint_friction_edge_time", "number", None, "s", "joint_friction_edge_fraction: decay time constant",
        positive=True),
    Key("tangential_friction", "choice", "off", choices=("off", "measured", "model"),
        doc="tangential (surface) friction compensation J_p^T f_t at the contacts whose sensor splits its wrench "
        "(contact_forces = \"extraction\"; tangential_friction.hpp): measured = the extracted f_t, model = "
        "mu_hat f_n along the slip, mu_hat estimated on line from the extracted f_t while sliding"),
    Key("tangential_friction_fraction", "number", None, "", "compensated fraction of the tangential force, "
        "in [0, 1]", nonneg=True),
    Key("tangential_friction_v_s", "number", None, "m/s", "model: slip speed scale of the direction's switch "
        "(and the estimator's least sliding speed)", positive=True),
)

#: (table name in the file, keys, how it appears: table / named tables / array of tables)
SCHEMA = (("", TOP, "top"), ("robot", ROBOT, "table"), ("timing", TIMING, "table"),
          ("geometry", GEOMETRY, "named"), ("objects", OBJECT, "named"), ("sensors", SENSOR, "named"),
          ("contacts", CONTACT, "array"), ("supports", SUPPORT, "array"), ("tasks", TASK, "array"),
          ("posture", POSTURE, "table"), ("faults", FAULT, "array"), ("compensation", COMPENSATION, "table"))


# ---------------------------------------------------------------------------- parsing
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
        raise ScenarioError(file, prefix or "-", f"must be a table, got {type(table).__name__}")
    for k in table:
        if k not in allowed:
            raise ScenarioError(file, f"{prefix}.{k}" if prefix else k,
                                f"unknown key (allowed: {', '.join(sorted(allowed))})")


def _vector(file, key, v, n=None, nonneg=False):
    if not isinstance(v, list) or (n is not None and len(v) != n):
        raise ScenarioError(file, key, f"must be a list of {n or 'some'} numbers, got {v!r}")
    return [_num(file, f"{key}[{i}]", x, nonneg=nonneg) for i, x in enumerate(v)]


def _command(file, key, t) -> Command:
    _check_keys(file, key, t, {"type"} | set(_CMD_DOC))
    typ = t.get("type", "hold")
    if typ not in _CMD_KEYS:
        raise ScenarioError(file, f"{key}.type", f"unknown command type {typ!r} (one of {', '.join(_CMD_KEYS)})")
    for k in t:
        if k != "type" and k not in _CMD_KEYS[typ]:
            raise ScenarioError(file, f"{key}.{k}", f"not a parameter of a {typ!r} command "
                                f"(allowed: {', '.join(sorted(_CMD_KEYS[typ]))})")
    c = Command(type=typ)
    for k in t:
        if k != "type":
            setattr(c, k, _num(file, f"{key}.{k}", t[k], positive=k == "period", nonneg=k in ("ramp", "start", "at")))
    if typ == "square" and "value" not in t:
        c.value = c.low
    return c


def _value(file, key, spec: Key, v):
    if spec.kind == "number":
        return _num(file, key, v, positive=spec.positive, nonneg=spec.nonneg)
    if spec.kind == "integer":
        return _num(file, key, v, positive=spec.positive, nonneg=spec.nonneg, integer=True)
    if spec.kind == "bool":
        if not isinstance(v, bool):
            raise ScenarioError(file, key, f"must be true or false, got {v!r}")
        return v
    if spec.kind == "string":
        if not isinstance(v, str) or not v:
            raise ScenarioError(file, key, f"must be a non-empty string, got {v!r}")
        return v
    if spec.kind == "choice":
        if v not in spec.choices:
            raise ScenarioError(file, key, f"unknown value {v!r} (one of {', '.join(spec.choices)})")
        return v
    if spec.kind == "vector":
        return _vector(file, key, v, spec.n, nonneg=spec.nonneg)
    if spec.kind == "vectors":
        if not isinstance(v, list) or not v:
            raise ScenarioError(file, key, f"must be a list of 3-vectors, got {v!r}")
        return [_vector(file, f"{key}[{j}]", a, 3) for j, a in enumerate(v)]
    if spec.kind == "target":
        vs = v if isinstance(v, list) else [v]
        if not vs or not all(isinstance(x, str) and x for x in vs):
            raise ScenarioError(file, key, f"must be a name, a list of names or \"all\", got {v!r}")
        return v
    if spec.kind == "limits":  # "none", "model" or one value > 0 per joint
        if v in ("none", "model"):
            return v
        if not isinstance(v, list) or not v:
            raise ScenarioError(file, key, f"must be \"none\", \"model\" or a list of limits > 0 [N m], got {v!r}")
        out = _vector(file, key, v)
        for i, x in enumerate(out):
            if x <= 0:
                raise ScenarioError(file, f"{key}[{i}]", f"must be > 0, got {x:g}")
        return out
    if spec.kind == "command":
        if not isinstance(v, dict):
            raise ScenarioError(file, key, f"must be a table, got {v!r}")
        return _command(file, key, v)
    raise AssertionError(spec.kind)


def _table(file, prefix, t, keys: dict[str, Key]) -> SimpleNamespace:
    """A table's values, checked, with every absent key at its default (REQUIRED: an error)."""
    _check_keys(file, prefix, t, keys)
    out = SimpleNamespace()
    for name, spec in keys.items():
        key = f"{prefix}.{name}" if prefix else name
        if name in t:
            setattr(out, name, _value(file, key, spec, t[name]))
        elif spec.default is REQUIRED:
            raise ScenarioError(file, key, "missing (required)")
        elif spec.kind == "command":
            setattr(out, name, _value(file, key, spec, spec.default))
        else:
            setattr(out, name, list(spec.default) if isinstance(spec.default, list) else spec.default)
    return out


@dataclass
class Scenario:
    """A parsed scenario: namespaces with every key of the schema (defaults filled)."""

    name: str
    path: str
    description: str
    duration: float
    seed: int
    robot: SimpleNamespace
    timing: SimpleNamespace
    geometry: dict
    objects: dict
    sensors: dict
    contacts: list
    tasks: list
    posture: SimpleNamespace
    supports: list = dataclasses.field(default_factory=list)
    faults: list = dataclasses.field(default_factory=list)
    force_controller: str | None = None
    data: dict | None = None  # the TOML dict it was parsed from (a derived run, e.g. friction_id's segment)
    compensation: SimpleNamespace = dataclasses.field(default_factory=lambda: SimpleNamespace(
        **{k: v.default for k, v in COMPENSATION.items()}))

    @property
    def dir(self) -> Path:
        return Path(self.path).resolve().parent

    def replace(self, **kw) -> "Scenario":
        return dataclasses.replace(self, **kw)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file: a path (with or without ``.toml``) or the name of a
    shipped scenario."""
    p = Path(path)
    if not p.exists():  # "name" or "name.toml": a file beside, else a shipped scenario
        cands = [p.with_name(p.name + ".toml")] if p.suffix != ".toml" else []
        if len(p.parts) == 1:
            cands.append(SCENARIO_DIR / (p.name if p.suffix == ".toml" else p.name + ".toml"))
        p = next((c for c in cands if c.exists()), p)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise ScenarioError(p, "-", "file not found (shipped scenarios: " +
                            ", ".join(x.stem for x in shipped_scenarios()) + ")") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(p, "-", f"cannot read the file: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(p, "-", f"not valid TOML: {e}") from None
    return parse_scenario(data, p)


def _named(f, data, name, keys):
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise ScenarioError(f, name, f"must be a table of [{name}.NAME] tables, got {t!r}")
    return {k: _table(f, f"{name}.{k}", v, keys) for k, v in t.items()}


def _array(f, data, name, keys):
    t = data.get(name, [])
    if not isinstance(t, list):
        raise ScenarioError(f, name, f"must be a list of [[{name}]] tables, got {t!r}")
    return [_table(f, f"{name}[{i}]", v, keys) for i, v in enumerate(t)]


def parse_scenario(data: dict, file="<scenario>") -> Scenario:
    """Validate a scenario's TOML dict: types, ranges, and every name that the file itself
    defines (geometries, objects, sensors, contacts).  Names in the robot file (links, joints,
    geoms, sites) and the start pose are checked when the scene is built."""
    f = file
    _check_keys(f, "", data, {k for k in TOP} | {t for t, _, how in SCHEMA if how != "top"})
    top = _table(f, "", {k: v for k, v in data.items() if k in TOP}, TOP)
    for t in ("robot", "timing", "posture", "compensation"):
        if t in data and not isinstance(data[t], dict):
            raise ScenarioError(f, t, f"must be a table, got {data[t]!r}")
    if "robot" not in data:
        raise ScenarioError(f, "robot", "missing: a [robot] table with model = ...")
    sc = Scenario(name=top.name or Path(str(f)).stem, path=str(f), description=top.description,
                  duration=top.duration, seed=top.seed, robot=_table(f, "robot", data["robot"], ROBOT),
                  timing=_table(f, "timing", data.get("timing", {}), TIMING),
                  geometry=_named(f, data, "geometry", GEOMETRY), objects=_named(f, data, "objects", OBJECT),
                  sensors=_named(f, data, "sensors", SENSOR), contacts=_array(f, data, "contacts", CONTACT),
                  tasks=_array(f, data, "tasks", TASK), posture=_table(f, "posture", data.get("posture", {}), POSTURE),
                  supports=_array(f, data, "supports", SUPPORT), faults=_array(f, data, "faults", FAULT),
                  force_controller=top.force_controller, data=copy.deepcopy(data),
                  compensation=_table(f, "compensation", data.get("compensation", {}), COMPENSATION))
    if sc.force_controller is not None:  # the scene's one switch
        for c in sc.contacts:
            c.controller = sc.force_controller
    for k in ("joint_friction_fraction", "tangential_friction_fraction"):
        v = getattr(sc.compensation, k)
        if v is not None and v > 1.0:
            raise ScenarioError(f, f"compensation.{k}", f"must be in [0, 1], got {v:g}")
    ef = sc.compensation.joint_friction_edge_fraction
    if ef is not None:
        s = 0.8 if sc.compensation.joint_friction_fraction is None else sc.compensation.joint_friction_fraction
        if sc.compensation.joint_friction == "off" or not (0.0 < s <= ef <= 1.0):
            raise ScenarioError(f, "compensation.joint_friction_edge_fraction", f"needs joint_friction = \"identify\" "
                                f"or \"stated\" and joint_friction_fraction (0.8 if not given) > 0, <= it <= 1 "
                                f"(got {ef:g})")
    for i, raw in enumerate(data.get("faults", [])):  # kind-specific keys: only those the file gives
        kind = raw.get("kind")
        for k in raw:
            if k not in ("kind", "target", "t_start", "duration", "t_end") and k not in FAULT_KEYS[kind]:
                raise ScenarioError(f, f"faults[{i}].{k}", f"not a parameter of a {kind!r} fault (its keys: "
                                    f"{', '.join(FAULT_KEYS[kind]) or 'none'})")
        if kind == "start_gap":
            for k in ("t_start", "duration", "t_end"):
                if k in raw:
                    raise ScenarioError(f, f"faults[{i}].{k}", "not for a start_gap (it is the start placement)")
        if kind == "jitter" and "target" in raw:
            raise ScenarioError(f, f"faults[{i}].target", "not for jitter (the servo loop's instant)")
    _check_cross(sc)
    return sc


def _check_cross(sc: Scenario) -> None:
    f = sc.path
    r = sc.robot
    if r.q0 is not None and r.keyframe is not None:
        raise ScenarioError(f, "robot.keyframe", "give q0 or keyframe, not both")
    tm = sc.timing
    ratio = tm.control_dt / tm.physics_dt
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ScenarioError(f, "timing.control_dt", f"must be a whole multiple of physics_dt "
                            f"({tm.control_dt:g} / {tm.physics_dt:g} = {ratio:g})")
    for n, g in sc.geometry.items():
        key = f"geometry.{n}"
        if g.geom is not None:
            extra = [k for k in ("type", "pos", "fromto", "radius", "half_sizes") if getattr(g, k) is not None]
            if extra:
                raise ScenarioError(f, f"{key}.{extra[0]}", "not with 'geom' (the shape is the robot file's)")
            continue
        if g.type is None or g.link is None:
            raise ScenarioError(f, key, "give 'geom' (a geom of the robot file), or 'link' and 'type'")
        need = {"sphere": ("pos", "radius"), "capsule": ("fromto", "radius"), "box": ("pos", "half_sizes")}[g.type]
        for k in need:
            if getattr(g, k) is None:
                raise ScenarioError(f, f"{key}.{k}", f"a {g.type} needs '{k}'")
        for k in {"pos", "fromto", "radius", "half_sizes"} - set(need):
            if getattr(g, k) is not None:
                raise ScenarioError(f, f"{key}.{k}", f"not a parameter of a {g.type}")
    for n, o in sc.objects.items():
        key = f"objects.{n}"
        need = {"plane": ("normal",), "box": ("half_sizes",), "capsule": ("radius", "half_length", "axis"),
                "cylinder": ("radius", "half_length", "axis")}[o.type]
        for k in need:
            if getattr(o, k) is None:
                raise ScenarioError(f, f"{key}.{k}", f"a {o.type} needs '{k}'")
        if (o.pos is None) == (o.touch is None):
            raise ScenarioError(f, key, "give exactly one of 'pos' (a world pose) and 'touch' (a robot geometry)")
        if o.touch is not None:
            if o.touch not in sc.geometry:
                raise ScenarioError(f, f"{key}.touch", f"unknown robot geometry {o.touch!r} "
                                    f"(defined: {', '.join(sc.geometry) or 'none'})")
            if o.normal is None:
                raise ScenarioError(f, f"{key}.normal", "an object placed by 'touch' needs the contact 'normal'")
        elif o.touch_at is not None or o.gap != 0.0:
            raise ScenarioError(f, f"{key}.{'touch_at' if o.touch_at is not None else 'gap'}", "only with 'touch'")
        for k in ("normal", "axis"):
            v = getattr(o, k)
            if v is not None and np.linalg.norm(v) < 1e-9:
                raise ScenarioError(f, f"{key}.{k}", "must not be zero")
        if o.normal is not None and o.axis is not None:
            nn, aa = np.asarray(o.normal) / np.linalg.norm(o.normal), np.asarray(o.axis) / np.linalg.norm(o.axis)
            if abs(nn @ aa) > 1e-6:
                raise ScenarioError(f, f"{key}.axis", "must be perpendicular to the normal")
        if o.mount == "spring":
            if o.type == "plane":
                raise ScenarioError(f, f"{key}.mount", "a plane cannot be spring-mounted (use a box)")
            if o.stiffness is None:
                raise ScenarioError(f, f"{key}.stiffness", "a spring mount needs 'stiffness' [N/m]")
            if o.normal is None:
                raise ScenarioError(f, f"{key}.normal", "a spring mount needs 'normal' (the mount's axis)")
        else:
            bad = [k for k in ("stiffness",) if getattr(o, k) is not None] + \
                  (["tangential_stiffness"] if o.tangential_stiffness else [])
            if bad:
                raise ScenarioError(f, f"{key}.{bad[0]}", "only with mount = \"spring\"")
    for n, s in sc.sensors.items():
        key = f"sensors.{n}"
        if s.type == "force_torque":
            if (s.site is None) == (s.link is None) or s.object is not None:
                raise ScenarioError(f, f"{key}.site", "a force_torque sensor needs 'site' or 'link' (one of them, "
                                    "and no 'object')")
        else:
            if s.object is None or s.site is not None or s.link is not None:
                raise ScenarioError(f, f"{key}.object", "a load_cell needs 'object' (and no 'site' or 'link')")
            if s.object not in sc.objects:
                raise ScenarioError(f, f"{key}.object", f"unknown object {s.object!r} "
                                    f"(defined: {', '.join(sc.objects) or 'none'})")
            if sc.objects[s.object].mount != "spring":
                raise ScenarioError(f, f"{key}.object", f"a load cell needs a spring-mounted object; "
                                    f"{s.object!r} is fixed")
    if not sc.contacts and not sc.tasks:
        raise ScenarioError(f, "contacts", "need at least one [[contacts]] or [[tasks]] entry")
    names, pairs = set(), {}
    for i, c in enumerate(sc.contacts):
        key = f"contacts[{i}]"
        if c.name in names:
            raise ScenarioError(f, f"{key}.name", f"duplicate contact name {c.name!r}")
        names.add(c.name)
        for k, where in (("geometry", sc.geometry), ("object", sc.objects), ("sensor", sc.sensors)):
            v = getattr(c, k)
            if v not in where:
                raise ScenarioError(f, f"{key}.{k}", f"unknown {k} {v!r} (defined: {', '.join(where) or 'none'})")
        if (c.geometry, c.object) in pairs:
            raise ScenarioError(f, f"{key}.object", f"contacts {pairs[(c.geometry, c.object)]!r} and {c.name!r} "
                                f"both control {c.geometry!r} on {c.object!r}")
        pairs[(c.geometry, c.object)] = c.name
        _check_lifecycle(sc, key, c)
        s = sc.sensors[c.sensor]
        if s.type == "load_cell" and s.object != c.object:
            raise ScenarioError(f, f"{key}.sensor", f"load cell {c.sensor!r} carries {s.object!r}, not {c.object!r}")
        if c.observer_design == "noise_aware":
            if c.observer_q is not None:
                raise ScenarioError(f, f"{key}.observer_q", "not with observer_design = \"noise_aware\" (it picks Q)")
            if (c.ripple_per_sigma is None) == (c.rejection_time is None):
                raise ScenarioError(f, f"{key}.observer_design", "noise_aware needs exactly one of ripple_per_sigma "
                                    "and rejection_time")
            if c.variance_estimate != "fixed" and not s.noise_variance > 0:
                raise ScenarioError(f, f"{key}.observer_design", f"noise_aware needs a noisy sensor (sensor "
                                    f"{c.sensor!r} has noise_variance = 0; or give variance_estimate = \"fixed\")")
        else:
            for k in ("ripple_per_sigma", "rejection_time"):
                if getattr(c, k) is not None:
                    raise ScenarioError(f, f"{key}.{k}", "only with observer_design = \"noise_aware\"")
        if c.observer_edge_q is not None and c.controller != "aob":
            raise ScenarioError(f, f"{key}.observer_edge_q", f"only with controller = \"aob\" (got {c.controller!r})")
        if c.observer_velocity_variance is not None and c.controller != "aob":
            raise ScenarioError(f, f"{key}.observer_velocity_variance", f"only with controller = \"aob\" (got "
                                f"{c.controller!r})")
        if c.observer_velocity_stiffness != "model":
            if c.observer_velocity_variance is None:
                raise ScenarioError(f, f"{key}.observer_velocity_stiffness", "only with observer_velocity_variance")
        if c.observer_edge_time is not None:
            if c.observer_edge_q is None:
                raise ScenarioError(f, f"{key}.observer_edge_time", "only with observer_edge_q")
            if c.observer_edge_time < sc.timing.control_dt:
                raise ScenarioError(f, f"{key}.observer_edge_time", f"must be at least timing.control_dt "
                                    f"({c.observer_edge_time:g} < {sc.timing.control_dt:g} s)")
        if c.stiffness_range is not None:
            if not c.stiffness_estimation:
                raise ScenarioError(f, f"{key}.stiffness_range", "only with stiffness_estimation = true")
            if not c.stiffness_range[0] < c.stiffness_range[1]:
                raise ScenarioError(f, f"{key}.stiffness_range", f"must be [k_min, k_max] with k_min < k_max, "
                                    f"got {c.stiffness_range}")
    snames, sgeoms = set(), {}
    for i, s in enumerate(sc.supports):
        key = f"supports[{i}]"
        s.name = s.name or f"support{i}"
        if s.name in snames:
            raise ScenarioError(f, f"{key}.name", f"duplicate support name {s.name!r}")
        snames.add(s.name)
        for k, where in (("geometry", sc.geometry), ("object", sc.objects)):
            v = getattr(s, k)
            if v not in where:
                raise ScenarioError(f, f"{key}.{k}", f"unknown {k} {v!r} (defined: {', '.join(where) or 'none'})")
        if s.geometry in sgeoms:
            raise ScenarioError(f, f"{key}.geometry", f"supports {sgeoms[s.geometry]!r} and {s.name!r} both on "
                                f"{s.geometry!r}")
        sgeoms[s.geometry] = s.name
        o = sc.objects[s.object]
        if o.mount != "fixed":
            raise ScenarioError(f, f"{key}.object", f"a support is rigid: object {s.object!r} must be fixed, not "
                                f"{o.mount}-mounted")
        if s.kind == "point" and s.half_sizes is not None:
            raise ScenarioError(f, f"{key}.half_sizes", "only with kind = \"plane\"")
        if s.mu is None:
            if o.friction <= 0:
                raise ScenarioError(f, f"{key}.mu", f"object {s.object!r} has no friction: give mu > 0")
            s.mu = float(o.friction)
        used = [c.name for c in sc.contacts if c.geometry == s.geometry]
        if used:
            raise ScenarioError(f, f"{key}.geometry", f"{s.geometry!r} is also the geometry of contact {used[0]!r}")
    for i, t in enumerate(sc.tasks):
        key = f"tasks[{i}]"
        t.name = t.name or f"task{i}"
        if t.type == "joint" and t.joint is None:
            raise ScenarioError(f, f"{key}.joint", "a joint task needs 'joint'")
        if t.type in ("orientation", "point") and t.link is None and t.contact is None:
            raise ScenarioError(f, f"{key}.link", f"a {t.type} task needs 'link'")
        if t.contact is not None and t.contact not in names:
            raise ScenarioError(f, f"{key}.contact", f"unknown contact {t.contact!r}")
        if t.type == "com" and (t.link is not None or t.contact is not None):
            raise ScenarioError(f, f"{key}.{'link' if t.link is not None else 'contact'}", "not for a com task "
                                "(the whole robot's centre of mass)")
        if t.type in ("point", "com"):
            if t.axes is None:
                raise ScenarioError(f, f"{key}.axes", f"a {t.type} task needs 'axes' (list of 3-vectors, world)")
            if any(np.linalg.norm(a) < 1e-9 for a in t.axes):
                raise ScenarioError(f, f"{key}.axes", "an axis has zero length")
            if len(t.axes) != 1 and t.command.type != "hold":
                raise ScenarioError(f, f"{key}.command", f"commands are supported for one-axis {t.type} tasks only")
        if t.type == "orientation" and t.command.type != "hold":
            raise ScenarioError(f, f"{key}.command.type", "orientation tasks only support 'hold'")
    for i, flt in enumerate(sc.faults):
        _check_fault(sc, f"faults[{i}]", flt)


def _check_lifecycle(sc: Scenario, key: str, c) -> None:
    """A contact's life-cycle keys: only with lifecycle = true, a release after the approach, an
    approach speed the controller accepts (its own checks run when the controller is built)."""
    f = sc.path
    if not c.lifecycle:
        for k in ("release_at", "lifecycle_noise_variance"):
            if getattr(c, k) is not None:
                raise ScenarioError(f, f"{key}.{k}", "only with lifecycle = true")
        return
    if c.release_at is not None and c.release_at <= c.approach_at:
        raise ScenarioError(f, f"{key}.release_at", f"must be after approach_at ({c.release_at:g} <= "
                            f"{c.approach_at:g})")
    if c.approach_speed > c.max_approach_speed:
        raise ScenarioError(f, f"{key}.approach_speed", f"{c.approach_speed:g} m/s exceeds max_approach_speed "
                            f"({c.max_approach_speed:g} m/s)")


def _check_fault(sc: Scenario, key: str, flt) -> None:
    """A fault's window, its target (names the file defines; joints are checked at scene time) and the
    keys its kind needs; fills ``t_end`` (infinity: to the end)."""
    f, kind = sc.path, flt.kind
    if flt.duration is not None and flt.t_end is not None:
        raise ScenarioError(f, f"{key}.t_end", "give duration or t_end, not both")
    if flt.t_end is not None and flt.t_end <= flt.t_start:
        raise ScenarioError(f, f"{key}.t_end", f"must be after t_start ({flt.t_end:g} <= {flt.t_start:g})")
    if flt.duration is not None:
        flt.t_end = flt.t_start + flt.duration
    elif flt.t_end is None:
        flt.t_end = flt.t_start + sc.timing.control_dt if kind == "spike" else math.inf
    what = FAULT_TARGETS[kind]
    targets = flt.target if isinstance(flt.target, list) else [flt.target]
    if what in ("sensor", "object") and isinstance(flt.target, list):
        raise ScenarioError(f, f"{key}.target", f"one {what} name (or \"all\"), got a list")
    if what == "sensor" and flt.target != "all" and flt.target not in sc.sensors:
        raise ScenarioError(f, f"{key}.target", f"unknown sensor {flt.target!r} (defined: {', '.join(sc.sensors)}, "
                            "or \"all\")")
    if what == "object":
        if flt.target not in sc.objects:
            raise ScenarioError(f, f"{key}.target", f"a {kind} needs an object (defined: "
                                f"{', '.join(sc.objects) or 'none'}), got {flt.target!r}")
        o = sc.objects[flt.target]
        if kind == "surface_motion" and o.mount != "spring":
            raise ScenarioError(f, f"{key}.target", f"object {flt.target!r} is fixed: a surface moves through a "
                                "spring mount's anchor (mount = \"spring\")")
        if kind == "start_gap" and o.normal is None:
            raise ScenarioError(f, f"{key}.target", f"object {flt.target!r} has no normal to move along")
    if what == "joint" and "all" in targets and len(targets) > 1:
        raise ScenarioError(f, f"{key}.target", "\"all\" or joint names, not both")
    need = {"noise_burst": ("std",), "bias": ("value",), "spike": ("value",), "surface_motion": ("amplitude",),
            "start_gap": ("distance",), "torque_limit": ("limit",), "encoder_noise": ("std",),
            "jitter": ("amplitude",)}.get(kind, ())
    for k in need:
        if getattr(flt, k) is None:
            raise ScenarioError(f, f"{key}.{k}", f"a {kind} fault needs {k!r}")
    if kind == "encoder_quantization":
        if (flt.resolution is None) == (flt.bits is None):
            raise ScenarioError(f, f"{key}.resolution", "give resolution [rad] or bits (one of them)")
        if flt.bits is not None:
            if flt.bits > 62:
                raise ScenarioError(f, f"{key}.bits", f"must be <= 62, got {flt.bits}")
            flt.resolution = 2.0 * math.pi / 2.0 ** flt.bits
    if kind == "torque_limit" and (not flt.limit or any(x <= 0 for x in flt.limit)):
        raise ScenarioError(f, f"{key}.limit", f"must be one or more values > 0 [N m], got {flt.limit!r}")
    if kind == "torque_limit" and len(flt.limit) > 1 and "all" not in targets and len(flt.limit) != len(targets):
        raise ScenarioError(f, f"{key}.limit", f"one value per target joint ({len(targets)}) or one for all, got "
                            f"{len(flt.limit)}")
    if kind == "surface_motion" and flt.profile != "step" and math.isfinite(flt.t_end) and \
            2 * flt.ramp > flt.t_end - flt.t_start + 1e-12:
        raise ScenarioError(f, f"{key}.ramp", f"out and back take 2 x {flt.ramp:g} s, longer than the window "
                            f"({flt.t_end - flt.t_start:g} s)")
    if kind == "jitter":
        tm = sc.timing
        steps = int(math.floor(abs(flt.amplitude) / tm.physics_dt + 1e-9))
        sub = int(round(tm.control_dt / tm.physics_dt))
        if steps < 1:
            raise ScenarioError(f, f"{key}.amplitude", f"below one physics step ({tm.physics_dt:g} s): the servo "
                                "instant moves by whole physics steps")
        if sub - 2 * steps < 1:
            raise ScenarioError(f, f"{key}.amplitude", f"{flt.amplitude:g} s leaves a servo period without a "
                                f"physics step (at most {(sub - 1) // 2} steps of {tm.physics_dt:g} s)")


def shipped_scenarios() -> list[Path]:
    return sorted(SCENARIO_DIR.glob("*.toml"))


# ---------------------------------------------------------------------------- reference
def _fmt_default(k: Key) -> str:
    if k.default is REQUIRED:
        return "required"
    if k.default is None:
        return "-"
    if isinstance(k.default, bool):
        return str(k.default).lower()
    if isinstance(k.default, dict):
        return "{ " + ", ".join(f"{a} = {b!r}".replace("'", '"') for a, b in k.default.items()) + " }"
    return f"`{k.default!r}`".replace("'", '"')


def reference_markdown() -> str:
    """The scenario reference: every table and key with type, unit, default and meaning."""
    out = ["# Scenario file reference", "",
           "Generated from `multicontact.scenario.SCHEMA` (`python -m multicontact.scenario --reference`); "
           "do not edit by hand. Forces are positive when the robot pushes; every normal points from the "
           "robot into the environment.", ""]
    heads = {"top": "top level", "table": "[{t}]", "named": "[{t}.NAME]", "array": "[[{t}]]"}
    for t, keys, how in SCHEMA:
        out += [f"## {heads[how].format(t=t)}", "", "| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
        for k in keys.values():
            kind = k.kind if k.kind != "choice" else " / ".join(f"`{c}`" for c in k.choices)
            if k.kind == "vector" and k.n:
                kind = f"vector[{k.n}]"
            if k.kind == "target":
                kind = "string / list of strings"
            if k.kind == "limits":
                kind = "`\"none\"` / `\"model\"` / vector"
            rng = " (> 0)" if k.positive else (" (>= 0)" if k.nonneg else "")
            out.append(f"| `{k.name}` | {kind}{rng} | {k.unit} | {_fmt_default(k)} | {k.doc} |")
        out.append("")
    out += ["## commands", "", "A command is an inline table `{ type = ..., ... }`; its time is the scenario's.", "",
            "| type | keys |", "|---|---|"]
    out += [f"| `{t}` | {', '.join(f'`{k}`' for k in ks)} |" for t, ks in _CMD_KEYS.items()]
    defaults = {f.name: f.default for f in dataclasses.fields(Command)}
    out += ["", "| key | default | meaning |", "|---|---|---|"]
    out += [f"| `{k}` | `{defaults[k]}` | {d} |" for k, d in _CMD_DOC.items()]
    return "\n".join(out) + "\n"


if __name__ == "__main__":  # python -m multicontact.scenario --reference
    import sys
    if sys.argv[1:] == ["--reference"]:
        sys.stdout.write(reference_markdown())
    else:
        sys.exit("usage: python -m multicontact.scenario --reference")

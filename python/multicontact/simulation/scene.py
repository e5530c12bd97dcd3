"""The MuJoCo scene of a scenario: the robot file, its contact geometry, the environment
objects and the sensors, compiled into one model (``Scene.model``).

Objects.  A spring-mounted object is a body on a slide joint along its contact normal with a
spring ``stiffness`` [N/m] and a damper (gravity compensated with ``gravcomp``), plus two
tangential slide joints when it has a tangential compliance: the environment stiffness in
N/m is then known, and the force the robot exerts along the normal equals stiffness x mount
deflection at rest.  A fixed object is a body welded to the world.  The robot-object contact
itself is MuJoCo's contact solver with stiff settings (CONTACT_SOLREF / CONTACT_SOLIMP).
Every object body has its origin at its contact surface point (where it was placed) and the
world's orientation; its geom sits relative to that.

Robot geometry.  The robot file's own sphere / capsule / box geoms (by name), or primitives
added to a link.  Each one's shape in its link frame is what the controller side may know
(``RobotGeometry.shape``); each object's NOMINAL world shape likewise (``ObjectInfo.shape``:
the controller does not know the mount's deflection).

Conventions: every contact normal points from the robot INTO the object; mount deflection
(slide qpos) is positive when the robot pushes the object along the normal.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from . import contact_geometry as cg

# Robot-object contacts: time constant 4 physics steps, critically damped, impedance 0.9-0.95.
# Stiffer settings (0.001 s, 0.99-0.999) made light (0.01 kg) plates chatter off the PUMA's tips
# whenever a tip slid under Coulomb friction (single-sample contact losses, 1-2 % of the samples
# in 4.2); with these the contact itself stays >~10x stiffer than the mount springs (k in N/m).
CONTACT_SOLREF = (0.002, 1.0)
CONTACT_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
# Joint dry friction (frictionloss): stiff, else MuJoCo's soft frictionloss creeps under sub-Coulomb torque.
JOINT_FRICTION_SOLREF = (0.001, 1.0)
JOINT_FRICTION_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
# robot geoms: contype 1, conaffinity 0 (never collide with each other); objects the reverse
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 1, 0
OBJECT_CONTYPE, OBJECT_CONAFFINITY = 0, 1


class SceneError(ValueError):
    """A scene that cannot be built: ``key`` names the scenario key at fault."""

    def __init__(self, key: str, message: str):
        self.key, self.message = key, message
        super().__init__(f"[{key}] {message}")


def _one_line(e) -> str:
    """An error's message on one line (MuJoCo's messages name the element on a line of their own)."""
    return "; ".join(x.strip() for x in str(e).splitlines() if x.strip())


def _compile(spec, key: str):
    """spec.compile(), MuJoCo's refusal as a SceneError on ``key`` (e.g. a capsule whose ends coincide)."""
    try:
        return spec.compile()
    except ValueError as e:
        raise SceneError(key, f"MuJoCo cannot compile the scene: {_one_line(e)}") from None


@dataclass
class RobotGeometry:
    name: str
    link: str  # body of the robot file (= the controller's link)
    geom: str  # MuJoCo geom name
    shape: object  # contact_geometry Sphere / Capsule / Box in the link frame (the plant's)
    model_shape: object  # what the controller side believes (shape shifted by geometry.model_error)


@dataclass
class ObjectInfo:
    """What the controller side may know about an object (at mount deflection 0)."""

    name: str
    body: str
    geom: str
    shape: object  # contact_geometry Plane / Box / Capsule in world, nominal pose
    point: np.ndarray  # world: the body origin (the surface point it was placed at, or its centre)
    normal: np.ndarray | None  # world unit normal robot -> object (touch / plane / spring mount), or None
    mount: str
    stiffness: float | None
    joints: list = field(default_factory=list)  # [(qpos adr, dof adr, k, c, world axis)], spring mounts


@dataclass
class SupportInfo:
    """A rigid support (scenario [[supports]]) as the controller takes it: the supported link,
    the support frame in the link frame (origin ``point``; ``rotation`` columns x, y in the
    surface, z out of the object into the robot), the checks' limits."""
    name: str
    kind: str  # plane (6 rows) | point (3 rows)
    link: str
    geometry: str
    object: str
    point: np.ndarray
    rotation: np.ndarray
    mu: float
    half_sizes: tuple  # plane: the sole's half sizes along x, y
    f_min: float


@dataclass
class SensorInfo:
    name: str
    type: str  # force_torque | load_cell
    spec: object  # the scenario's sensor table (noise, roughness)
    site: str | None = None
    force_adr: int = -1  # sensordata address of the force sensor (force_torque)
    subtree_mass: float = 0.0  # force_torque: the mass beyond the site (weight compensated)
    object: str | None = None


def resolve_robot_file(model: str, base: Path | None = None) -> Path:
    """A shipped model name or a path (relative paths: to ``base``, the scenario's folder)."""
    from multicontact import MODELS_DIR
    p = Path(model)
    for cand in ([base / p] if base is not None and not p.is_absolute() else []) + [p]:
        if cand.suffix and cand.exists():
            return cand.resolve()
    shipped = MODELS_DIR / f"{model}.xml"
    if not p.suffix and shipped.exists():
        return shipped
    known = ", ".join(sorted(f.stem for f in MODELS_DIR.glob("*.xml")))
    raise SceneError("robot.model", f"robot {model!r} not found: not a file, and not a shipped model ({known})")


def _resolve_uri(uri: str, urdf: Path) -> Path:
    """A URDF mesh reference as a file: ``package://PKG/rest`` is looked up in the folders of
    ROS_PACKAGE_PATH and then in the URDF's own ancestors named PKG; a relative path is relative
    to the URDF's folder."""
    import os
    if uri.startswith("file://"):
        return Path(uri[7:])
    if not uri.startswith("package://"):
        return (urdf.parent / uri).resolve()
    pkg, _, rest = uri[len("package://"):].partition("/")
    roots = [Path(d) / pkg for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    roots += [a for a in urdf.resolve().parents if a.name == pkg]
    for r in roots:
        if (r / rest).exists():
            return (r / rest).resolve()
    raise SceneError("robot.model", f"{urdf.name}: cannot resolve {uri!r} (no folder {pkg!r} in ROS_PACKAGE_PATH "
                     "or above the URDF)")


def _urdf_for_mujoco(urdf: Path) -> str:
    """The text of a URDF that MuJoCo's URDF importer loads as the controller sees it: mesh
    references resolved to absolute paths (``package://``), visual geometry dropped (its meshes
    may be in formats MuJoCo does not read, or not shipped), links joined by fixed joints kept as bodies
    (``fusestatic="false"``: their names are the controller's link names and sites' parents)."""
    import re
    text = re.sub(r"<visual\b.*?</visual>", "", urdf.read_text(), flags=re.S)  # MuJoCo would discard them
    text = re.sub(r'filename\s*=\s*"([^"]+)"', lambda mt: f'filename="{_resolve_uri(mt.group(1), urdf)}"', text)
    ext = '<mujoco><compiler discardvisual="true" fusestatic="false" strippath="false"/></mujoco>'
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda mt: mt.group(1) + ext, text, count=1)
    if n != 1:
        raise SceneError("robot.model", f"{urdf}: no <robot> element")
    return text


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _quat_z_to(v) -> np.ndarray:
    """Quaternion (w, x, y, z) rotating +z onto unit v."""
    v = _unit(v)
    c = float(v[2])
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.array([1.0 + c, -v[1], v[0], 0.0])
    return q / np.linalg.norm(q)


def _geom_shape(m, gid):
    """Shape of geom ``gid`` in its body's frame."""
    p = m.geom_pos[gid].copy()
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.geom_quat[gid])
    R = R.reshape(3, 3)
    size = m.geom_size[gid]
    t = m.geom_type[gid]
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return cg.Sphere(p, float(size[0]))
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return cg.Capsule(p - size[1] * R[:, 2], p + size[1] * R[:, 2], float(size[0]))
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return cg.Box(p, R, size.copy())
    return None


def _shifted(shape, d):
    """A link-frame shape moved by d (the controller side's belief with a geometry error)."""
    if not d.any():
        return shape
    if isinstance(shape, cg.Sphere):
        return cg.Sphere(np.asarray(shape.centre) + d, shape.radius)
    if isinstance(shape, cg.Capsule):
        return cg.Capsule(np.asarray(shape.p0) + d, np.asarray(shape.p1) + d, shape.radius)
    return cg.Box(np.asarray(shape.centre) + d, shape.rotation, shape.half_sizes)


def _shape_world(shape, p, R):
    if isinstance(shape, cg.Sphere):
        return cg.Sphere(p + R @ shape.centre, shape.radius)
    if isinstance(shape, cg.Capsule):
        return cg.Capsule(p + R @ shape.p0, p + R @ shape.p1, shape.radius)
    return cg.Box(p + R @ shape.centre, R @ shape.rotation, shape.half_sizes)


def _support(shape_w, n, near=None):
    """Where an object touching a world shape along unit n touches it: the shape's point
    farthest along n; for a capsule with ``near`` given, the axis point nearest to it (+ r n:
    the user says where along the axis), else the axis middle when the axis is across n
    (|cos| < 1e-6) and the deeper end otherwise; a box's face / edge / vertex centre."""
    if isinstance(shape_w, cg.Sphere):
        return np.asarray(shape_w.centre) + shape_w.radius * n
    if isinstance(shape_w, cg.Capsule):
        a0, a1 = np.asarray(shape_w.p0), np.asarray(shape_w.p1)
        u = a1 - a0
        if near is not None:
            a = a0 + float(np.clip((near - a0) @ u / (u @ u), 0.0, 1.0)) * u
        elif abs(n @ u) > 1e-6 * np.linalg.norm(u):
            a = a1 if n @ u > 0 else a0
        else:
            a = a0 + 0.5 * u
        return a + shape_w.radius * n
    R, h = np.asarray(shape_w.rotation), np.asarray(shape_w.half_sizes)
    d = R.T @ n
    sgn = np.where(np.abs(d) > 1e-9, np.sign(d), 0.0)
    return shape_w.centre + R @ (h * sgn)


class Scene:
    """Robot + objects + sensors of a scenario compiled to a MuJoCo model (``self.model``).

    ``sc`` is a parsed :class:`multicontact.scenario.Scenario`; ``robot_file`` overrides its
    robot file (e.g. a model-error copy is for the controller only: never here).  Errors in
    names of the robot file or in the start pose raise :class:`SceneError`."""

    def __init__(self, sc, robot_file: Path | None = None):
        self.sc = sc
        self.robot_file = Path(robot_file) if robot_file else resolve_robot_file(sc.robot.model, sc.dir)
        try:
            if self.robot_file.suffix == ".urdf":
                spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(self.robot_file))
            else:
                spec = mujoco.MjSpec.from_file(str(self.robot_file))
            m0 = spec.compile()
        except SceneError:
            raise
        except (ValueError, OSError) as e:
            raise SceneError("robot.model", f"MuJoCo cannot load {self.robot_file}: {_one_line(e)}") from None
        self.robot_model = m0  # the robot file alone, as written (before the scenario's plant-only changes)
        self.nq, self.nv = int(m0.nq), int(m0.nv)
        # a floating base: a free joint on a child of the world, first in qpos / qvel; the
        # actuated joints (hinge / slide) follow.  MuJoCo's free joint: qpos [p, qw qx qy qz],
        # qvel [v (world), omega (body)]; the controller's Pinocchio free flyer differs
        # (freejoint_to_pinocchio in plant.py, converted in the C++ loop)
        self.floating = bool(m0.njnt > 0 and int(m0.jnt_type[0]) == int(mujoco.mjtJoint.mjJNT_FREE)
                             and m0.body_parentid[m0.jnt_bodyid[0]] == 0)
        self.dof0 = 6 if self.floating else 0  # the first actuated DOF (qvel / qfrc_applied index)
        self.na = self.nv - self.dof0          # actuated joints
        other = [m0.joint(j).name for j in range(1 if self.floating else 0, m0.njnt)
                 if int(m0.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]
        if other or self.nq - self.nv != (1 if self.floating else 0):
            raise SceneError("robot.model", f"{self.robot_file}: only hinge / slide joints, after one free joint at "
                             f"the root for a floating base, are simulated (nq {self.nq}, nv {self.nv}; "
                             f"other joints: {', '.join(other) or 'none'})")
        self.joint_names = [m0.joint(j).name for j in range(m0.njnt)]
        self.q0 = self._start_pose(m0)
        tm = sc.timing
        spec.option.timestep = tm.physics_dt
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = float(tm.impratio)
        fs = sc.robot.friction_scale
        for j in spec.joints:
            j.damping = np.atleast_1d(j.damping) * (fs if sc.robot.joint_viscous else 0.0)
            j.frictionloss = j.frictionloss * (fs if sc.robot.joint_coulomb else 0.0)
            j.solref_friction = JOINT_FRICTION_SOLREF[:2]
            j.solimp_friction = JOINT_FRICTION_SOLIMP
        for g in spec.geoms:  # robot geoms: touch objects only; stiff contact; friction from the object (max rule)
            g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
            g.solref = CONTACT_SOLREF[:2]
            g.solimp = CONTACT_SOLIMP
            g.friction = [0.0, 0.0, 0.0]
        self._add_robot_geometry(spec, m0)
        m1 = _compile(spec, "geometry")
        d1 = mujoco.MjData(m1)
        d1.qpos[:self.nq] = self.q0
        mujoco.mj_kinematics(m1, d1)
        self.geometry = {}
        for name, g in sc.geometry.items():
            gname = g.geom if g.geom is not None else f"{name}_geom"
            gid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_GEOM, gname)
            bid = int(m1.geom_bodyid[gid])
            shape = _geom_shape(m1, gid)
            if shape is None:
                raise SceneError(f"geometry.{name}.geom", f"geom {gname!r} is not a sphere, capsule or box")
            self.geometry[name] = RobotGeometry(name, m1.body(bid).name, gname, shape,
                                                _shifted(shape, np.asarray(g.model_error, float)))
        self.objects = {}
        for name, o in sc.objects.items():
            self._add_object(spec, name, o, d1, m1)
        self.supports = [self._support(i, s, d1, m1) for i, s in enumerate(getattr(sc, "supports", []))]
        self.sensors = {}
        for name, s in sc.sensors.items():
            self._add_sensor(spec, name, s, m1)
        # every contact's pair of shapes has an estimator (the sensing's and the loop's contact point)
        for i, c in enumerate(sc.contacts):
            try:
                cg.check_pair(self.geometry[c.geometry].model_shape, self.objects[c.object].shape)
            except ValueError as e:
                raise SceneError(f"contacts[{i}]", f"contact {c.name!r}, geometry {c.geometry!r} on object "
                                 f"{c.object!r}: {e}") from None
        self.spec = spec
        self.model = _compile(spec, "objects")
        m = self.model
        for name, s in self.sensors.items():
            if s.type == "force_torque":
                s.force_adr = int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{name}__force")])
        for o in self.objects.values():
            bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, o.body)
            for j in range(m.njnt):
                if m.jnt_bodyid[j] == bid:
                    o.joints.append((int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j]), float(m.jnt_stiffness[j]),
                                     float(m.dof_damping[m.jnt_dofadr[j]]), tuple(_unit(m.jnt_axis[j]).tolist())))

    # ------------------------------------------------------------------ start pose
    def _start_pose(self, m0) -> np.ndarray:
        r = self.sc.robot
        if r.q0 is not None:
            q = np.asarray(r.q0, float)
            key = "robot.q0"
            if len(q) != self.nq:
                raise SceneError(key, f"has {len(q)} values; {self.robot_file.name} has {self.nq} joints "
                                 f"({', '.join(self.joint_names)})")
        elif r.keyframe is not None:
            key = "robot.keyframe"
            kid = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_KEY, r.keyframe)
            if kid < 0:
                names = [m0.key(i).name for i in range(m0.nkey)]
                raise SceneError(key, f"no keyframe {r.keyframe!r} in {self.robot_file.name} "
                                 f"(keyframes: {', '.join(names) or 'none'})")
            q = m0.key_qpos[kid].copy()
        else:
            key = "robot.q0"
            q = m0.qpos0.copy()
        if self.floating:
            nrm = float(np.linalg.norm(q[3:7]))
            if not abs(nrm - 1.0) <= 1e-6:
                raise SceneError(key, f"the free joint's quaternion (values 4-7, w x y z) has norm {nrm:.6g}, not 1")
        for j in range(m0.njnt):
            if m0.jnt_limited[j]:
                lo, hi = m0.jnt_range[j]
                v = q[m0.jnt_qposadr[j]]
                if not lo - 1e-9 <= v <= hi + 1e-9:
                    raise SceneError(key, f"joint {self.joint_names[j]!r} starts at {v:.6g} rad, outside its "
                                     f"limits [{lo:.6g}, {hi:.6g}]")
        return q

    # ------------------------------------------------------------------ supports
    def _support(self, i, s, d1, m1) -> SupportInfo:
        """The support frame at the start pose: a plane support at the centre of the box face
        whose outward normal is the object's normal (robot -> object), z = minus that normal; a
        point support at the geometry's point farthest along it."""
        key = f"supports[{i}]"
        if not self.floating:
            raise SceneError(key, f"supports need a floating base (a free joint at the root); "
                             f"{self.robot_file.name} is fixed to the world")
        g, o = self.geometry[s.geometry], self.objects[s.object]
        if o.normal is None:
            raise SceneError(f"{key}.object", f"object {s.object!r} has no normal (give it 'normal' or 'touch')")
        bid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_BODY, g.link)
        Rb, pb = d1.xmat[bid].reshape(3, 3).copy(), d1.xpos[bid].copy()
        n = Rb.T @ np.asarray(o.normal, float)  # robot -> object, link frame
        z = -n
        if s.kind == "plane":
            if not isinstance(g.shape, cg.Box):
                raise SceneError(f"{key}.geometry", f"a plane support needs a box geometry; {s.geometry!r} is a "
                                 f"{type(g.shape).__name__.lower()}")
            R, h = np.asarray(g.shape.rotation), np.asarray(g.shape.half_sizes)
            d = R.T @ n
            a = int(np.argmax(np.abs(d)))
            if abs(d[a]) < 1 - 1e-6:
                raise SceneError(f"{key}.geometry", f"no face of box {s.geometry!r} is parallel to object "
                                 f"{s.object!r}'s surface at the start pose")
            point = np.asarray(g.shape.centre) + R[:, a] * h[a] * np.sign(d[a])
            b, c = [k for k in range(3) if k != a]
            x = R[:, b]
            half = tuple(float(v) for v in (s.half_sizes if s.half_sizes is not None else (h[b], h[c])))
        else:
            point = _support(g.shape, n)
            x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
            x = x - (x @ z) * z
            half = (0.0, 0.0)
        x = _unit(x)
        rot = np.column_stack([x, np.cross(z, x), z])
        # the support point must be on the object's surface (a plane: its distance to it)
        if isinstance(o.shape, cg.Plane):
            gap = float((pb + Rb @ point - np.asarray(o.shape.point)) @ np.asarray(o.normal, float))
            if abs(gap) > 2e-3:
                raise SceneError(f"{key}.geometry", f"{s.geometry!r} is {abs(gap) * 1e3:.1f} mm "
                                 f"{'off' if gap < 0 else 'into'} object {s.object!r} at the start pose")
        return SupportInfo(s.name, s.kind, g.link, s.geometry, s.object, point, rot, float(s.mu), half,
                           float(s.f_min))

    # ------------------------------------------------------------------ robot geometry
    def _add_robot_geometry(self, spec, m0):
        for name, g in self.sc.geometry.items():
            key = f"geometry.{name}"
            if g.geom is not None:
                if mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_GEOM, g.geom) < 0:
                    names = [m0.geom(i).name for i in range(m0.ngeom) if m0.geom(i).name]
                    raise SceneError(f"{key}.geom", f"no geom {g.geom!r} in {self.robot_file.name} "
                                     f"(geoms: {', '.join(names)})")
                if g.link is not None:
                    body = m0.body(int(m0.geom_bodyid[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_GEOM, g.geom)])).name
                    if body != g.link:
                        raise SceneError(f"{key}.link", f"geom {g.geom!r} is on {body!r}, not {g.link!r}")
                continue
            body = spec.body(g.link)
            if body is None or mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, g.link) <= 0:
                names = [m0.body(i).name for i in range(1, m0.nbody)]
                raise SceneError(f"{key}.link", f"no link {g.link!r} in {self.robot_file.name} "
                                 f"(links: {', '.join(names)})")
            kw = dict(name=f"{name}_geom", contype=ROBOT_CONTYPE, conaffinity=ROBOT_CONAFFINITY, condim=3,
                      solref=CONTACT_SOLREF[:2], solimp=CONTACT_SOLIMP, friction=[0.0, 0.0, 0.0],
                      rgba=[0.9, 0.5, 0.1, 1.0], mass=0.0)
            if g.type == "sphere":
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=g.pos, size=[g.radius, 0, 0], **kw)
            elif g.type == "capsule":
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=g.fromto, size=[g.radius, 0, 0], **kw)
            else:
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, pos=g.pos, size=g.half_sizes, **kw)

    # ------------------------------------------------------------------ objects
    def _add_object(self, spec, name, o, d1, m1):
        key = f"objects.{name}"
        n = None if o.normal is None else _unit(o.normal)
        axis = None if o.axis is None else _unit(o.axis)
        if o.touch is not None:
            rg = self.geometry[o.touch]
            bid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_BODY, rg.link)
            Rb, pb = d1.xmat[bid].reshape(3, 3).copy(), d1.xpos[bid].copy()
            if o.normal_frame == "link":
                n = Rb @ n
                axis = None if axis is None else Rb @ axis
            near = None if o.touch_at is None else pb + Rb @ np.asarray(o.touch_at, float)
            point = _support(_shape_world(rg.shape, pb, Rb), n, near) + o.gap * n
        else:
            if o.normal_frame == "link":
                raise SceneError(f"{key}.normal_frame", "'link' needs 'touch' (the link of the touched geometry)")
            point = np.asarray(o.pos, float)
        offset = np.asarray(o.offset, float)
        geom = dict(name=f"{name}_surface", contype=OBJECT_CONTYPE, conaffinity=OBJECT_CONAFFINITY, condim=3,
                    friction=[o.friction, 0.005, 0.0001], solref=CONTACT_SOLREF[:2], solimp=CONTACT_SOLIMP,
                    rgba=[0.4, 0.6, 0.8, 1.0])
        touch = o.touch is not None
        if o.type == "plane":
            hs = o.half_sizes or [1.0, 1.0, 0.01]
            geom.update(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[hs[0], hs[1], 0.01], quat=_quat_z_to(-n), pos=offset)
            shape = cg.Plane(point + offset, n)
        elif o.type == "box":
            h = np.asarray(o.half_sizes, float)
            if touch:
                if np.count_nonzero(np.abs(n) > 1e-9) != 1:
                    raise SceneError(f"{key}.normal", "a box placed by 'touch' is world-aligned: its normal must "
                                     "be along a world axis")
                rel = float(np.abs(n) @ h) * n + offset
            else:
                rel = offset
            geom.update(type=mujoco.mjtGeom.mjGEOM_BOX, size=h, pos=rel)
            shape = cg.Box(point + rel, np.eye(3), h)
        else:
            r, hl = float(o.radius), float(o.half_length)
            c = (r * n if touch else 0.0) + offset
            if o.type == "capsule":
                geom.update(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[r, 0, 0],
                            fromto=np.concatenate([c - hl * axis, c + hl * axis]))
            else:
                geom.update(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, hl, 0], pos=c, quat=_quat_z_to(axis))
            ends = (point + c - hl * axis, point + c + hl * axis)
            shape = cg.Capsule(*ends, r) if o.type == "capsule" else cg.Cylinder(*ends, r)
        # a start_gap fault: the plant's object starts farther along its normal; the controller side
        # (shape, point) keeps the nominal placement
        gap = sum(f.distance for f in getattr(self.sc, "faults", []) if f.kind == "start_gap" and f.target == name)
        placed = point + gap * n if gap else point
        if o.mount == "spring":
            body = spec.worldbody.add_body(name=name, pos=placed, gravcomp=1.0)
            damping = o.damping_ratio * 2.0 * np.sqrt(o.stiffness * o.mass)
            body.add_joint(name=f"{name}_mount", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=n,
                           stiffness=[o.stiffness, 0, 0], damping=[damping, 0, 0])
            if o.tangential_stiffness > 0:
                kt = float(o.tangential_stiffness)
                bt = float(o.tangential_damping_ratio * 2.0 * np.sqrt(kt * o.mass))
                t1 = _unit(np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0]))
                for i, t in enumerate((t1, np.cross(n, t1))):
                    body.add_joint(name=f"{name}_tangent{i + 1}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=t,
                                   stiffness=[kt, 0, 0], damping=[bt, 0, 0])
            body.mass = o.mass
            body.inertia = [1e-3, 1e-3, 1e-3]
            body.explicitinertial = True
        else:
            body = spec.worldbody.add_body(name=name, pos=placed)
        body.add_geom(**geom)
        body.add_site(name=f"{name}_origin", pos=[0, 0, 0], size=[0.01, 0, 0])
        self.objects[name] = ObjectInfo(name=name, body=name, geom=f"{name}_surface", shape=shape,
                                        point=np.asarray(point, float), normal=n, mount=o.mount,
                                        stiffness=o.stiffness)

    # ------------------------------------------------------------------ sensors
    def _add_sensor(self, spec, name, s, m1):
        key = f"sensors.{name}"
        if s.type == "load_cell":
            self.sensors[name] = SensorInfo(name, s.type, s, object=s.object)
            return
        site = s.site
        if s.link is not None:  # a site of our own at the link's origin
            bid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_BODY, s.link)
            if bid <= 0:  # m1 has the robot only (the objects are added later)
                names = [m1.body(i).name for i in range(1, m1.nbody)]
                raise SceneError(f"{key}.link", f"no link {s.link!r} in {self.robot_file.name} "
                                 f"(links: {', '.join(names)})")
            site = f"{name}__site"
            spec.body(s.link).add_site(name=site, pos=[0, 0, 0], size=[0.01, 0, 0])
        else:
            sid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_SITE, site)
            if sid < 0:
                names = [m1.site(i).name for i in range(m1.nsite) if m1.site(i).name]
                raise SceneError(f"{key}.site", f"no site {site!r} in {self.robot_file.name} "
                                 f"(sites: {', '.join(names) or 'none'})")
            bid = int(m1.site_bodyid[sid])
        spec.add_sensor(name=f"{name}__force", type=mujoco.mjtSensor.mjSENS_FORCE,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site)
        spec.add_sensor(name=f"{name}__torque", type=mujoco.mjtSensor.mjSENS_TORQUE,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site)
        self.sensors[name] = SensorInfo(name, s.type, s, site=site, subtree_mass=float(m1.body_subtreemass[bid]))

    # ------------------------------------------------------------------ helpers
    def body_id(self, name: str) -> int:
        return int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name))

"""MuJoCo scene: the PUMA560 robot file plus the optional environments of the
paper's section 4 (table, vertical board, forearm object).

Every environment is a body on a slide joint along its contact normal with a
spring ``stiffness`` [N/m] and ``damping`` [N s/m] (gravity compensated with
``gravcomp``), so that the environment stiffness in N/m is known: at rest the
force the robot exerts along the normal equals stiffness * mount deflection.  The
robot-environment contact itself is made stiff (solref/solimp, see
shared/design/simulation.md); the real MuJoCo contact solver does the rest.

Conventions: every contact normal ``n`` points from the robot INTO the
environment (table: -z world, board: -y world, forearm object: +x of link3 at the
nominal pose = (-0.707, 0, -0.707) world).  Mount deflection (slide qpos) is
positive when the robot pushes the environment along n.

Nominal start configuration (experiments 4.1 and 4.2), see the robot file header:
    Q_NOMINAL = [0, pi/4, -pi, 0, -pi/4, 0]
The environments are placed from the robot's kinematics at ``q_nominal`` so that
each contact just touches there (``gap`` > 0 leaves a gap, < 0 a preload).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

ROBOT_XML = Path(__file__).resolve().parents[1] / "models" / "puma560.xml"

Q_NOMINAL = np.array([0.0, np.pi / 4, -np.pi, 0.0, -np.pi / 4, 0.0])
Q_NOMINAL_41 = Q_NOMINAL.copy()  # both tool tips touching
Q_NOMINAL_42 = Q_NOMINAL.copy()  # both tips + forearm object

TIP_RADIUS = 0.015  # [m], geoms tip_table / tip_board of the robot file
FOREARM_RADIUS = 0.04  # [m], capsule "forearm" on link3
FOREARM_AXIS_LINK3 = (np.array([0.0203, 0.03, 0.15005]), np.array([0.0203, 0.36, 0.15005]))

PHYSICS_DT = 0.0005  # [s], 2 kHz
# Robot-surface contacts: time constant 4 physics steps, critically damped, impedance 0.9-0.95.
# Stiffer settings (0.001 s, 0.99-0.999) made the light (0.01 kg) plates chatter off the tips
# whenever a tip slid under Coulomb friction (single-sample contact losses, 1-2 % of the samples
# in 4.2); with these the contact itself stays >~10x stiffer than the mount springs (k in N/m).
CONTACT_SOLREF = (0.002, 1.0)
CONTACT_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
# Joint dry friction (frictionloss): stiff, else MuJoCo's soft frictionloss creeps under sub-Coulomb torque.
JOINT_FRICTION_SOLREF = (0.001, 1.0)
JOINT_FRICTION_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)

ROBOT_GEOM_GROUP = 0
ENV_CONTYPE, ENV_CONAFFINITY = 0, 1  # robot geoms: contype 1, conaffinity 0


@dataclass
class Surface:
    """One spring-mounted environment surface."""

    stiffness: float = 6000.0  # [N/m] mount spring along the normal
    damping: float | None = None  # [N s/m]; None -> damping_ratio * 2 sqrt(k m)
    damping_ratio: float = 0.7
    mass: float = 0.5  # [kg] moving mass of the environment body (gravity compensated)
    friction: float = 0.3  # Coulomb coefficient robot-surface
    gap: float = 0.0  # [m] distance from the nominal contact (negative = preload)
    # [N/m] tangential compliance of the surface (two slide joints across n); None = rigid.
    # With stiction at a rigid surface the force loops would see an unbounded stiffness
    # through the friction of the other contacts (see experiment notes).
    tangential_stiffness: float | None = None
    tangential_damping_ratio: float = 0.7

    def damping_value(self) -> float:
        if self.damping is not None:
            return float(self.damping)
        return float(self.damping_ratio * 2.0 * np.sqrt(self.stiffness * self.mass))


@dataclass
class SceneConfig:
    table: Surface | None = field(default_factory=Surface)
    board: Surface | None = field(default_factory=Surface)
    forearm_object: Surface | None = None
    q_nominal: np.ndarray = field(default_factory=lambda: Q_NOMINAL.copy())
    forearm_contact_y: float = 0.20  # [m] nominal contact position along the forearm (link3 +y)
    edge_radius: float = 0.01  # [m] radius of the forearm object's edge (a capsule along Y3)
    edge_half_length: float = 0.08  # [m]
    timestep: float = PHYSICS_DT
    joint_viscous: bool = True  # plant joint damping B G^2 (robot file)
    joint_coulomb: bool = True  # plant joint frictionloss (robot file)
    robot_xml: Path = ROBOT_XML


@dataclass
class EnvInfo:
    """What the controller side may know about one environment (at mount deflection 0)."""

    name: str
    normal: np.ndarray  # unit, world, robot -> environment
    point: np.ndarray  # world, a point of the contact surface (undeflected)
    stiffness: float
    body: str
    joint: str
    geom: str
    site: str  # environment F/T site ("<name>_ft"), at `point`
    robot_geom: str  # robot geom expected to touch it
    edge: tuple[np.ndarray, np.ndarray] | None = None  # forearm object: edge axis end points (world)
    edge_radius: float = 0.0


def _robot_kinematics(robot_xml: Path, q: np.ndarray):
    m = mujoco.MjModel.from_xml_path(str(robot_xml))
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    return m, d


def _quat_z_to(v: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) rotating +z onto unit v."""
    z = np.array([0.0, 0.0, 1.0])
    v = v / np.linalg.norm(v)
    c = float(z @ v)
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    a = np.cross(z, v)
    q = np.array([1.0 + c, *a])
    return q / np.linalg.norm(q)


class Scene:
    """Robot + environments compiled to a MuJoCo model (``self.model``)."""

    def __init__(self, config: SceneConfig | None = None):
        self.config = config = config or SceneConfig()
        m0, d0 = _robot_kinematics(config.robot_xml, config.q_nominal)
        site = lambda n: d0.site_xpos[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_SITE, n)].copy()
        b3 = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, "link3")
        R3, p3 = d0.xmat[b3].reshape(3, 3).copy(), d0.xpos[b3].copy()

        spec = mujoco.MjSpec.from_file(str(config.robot_xml))
        spec.compiler.degree = False
        spec.option.timestep = config.timestep
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        for j in spec.joints:
            if not config.joint_viscous:
                j.damping = np.zeros_like(np.atleast_1d(j.damping))
            if not config.joint_coulomb:
                j.frictionloss = 0.0
            # stiff dry friction (MuJoCo's default soft frictionloss creeps under sub-Coulomb torque)
            j.solref_friction = JOINT_FRICTION_SOLREF[:2]
            j.solimp_friction = JOINT_FRICTION_SOLIMP
        for g in spec.geoms:  # robot geoms: stiff contact, friction set by the environment (max rule)
            g.solref = CONTACT_SOLREF[:2]
            g.solimp = CONTACT_SOLIMP
            g.friction = [0.0, 0.0, 0.0]

        self.envs: dict[str, EnvInfo] = {}
        if config.table is not None:
            tip = site("tip_table")
            n = np.array([0.0, 0.0, -1.0])
            point = tip + (TIP_RADIUS + config.table.gap) * n
            self._add_env(spec, "table", config.table, n, point, "tip_table",
                          geom=dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.25, 0.25, 0.02], pos=[0, 0, -0.02]))
        if config.board is not None:
            tip = site("tip_board")
            n = np.array([0.0, -1.0, 0.0])
            point = tip + (TIP_RADIUS + config.board.gap) * n
            self._add_env(spec, "board", config.board, n, point, "tip_board",
                          geom=dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.2, 0.01, 0.15], pos=[0, -0.01, 0.07]))
        if config.forearm_object is not None:
            n = R3[:, 0].copy()  # X3 = link3 +x
            y3 = -R3[:, 2]  # Y3 = link3 -z (edge direction)
            on_axis = p3 + R3 @ np.array([0.0203, config.forearm_contact_y, 0.15005])
            point = on_axis + (FOREARM_RADIUS + config.forearm_object.gap) * n
            centre = point + config.edge_radius * n
            h = config.edge_half_length
            edge_local = (-h * y3, h * y3)  # body frame = world orientation, origin at `point`
            self._add_env(spec, "forearm_object", config.forearm_object, n, point, "forearm",
                          geom=dict(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[config.edge_radius, 0, 0],
                                    fromto=np.concatenate([edge_local[0] + config.edge_radius * n,
                                                           edge_local[1] + config.edge_radius * n])))
            info = self.envs["forearm_object"]
            info.edge = (centre - h * y3, centre + h * y3)
            info.edge_radius = config.edge_radius
        self.spec = spec
        self.model = spec.compile()

    def _add_env(self, spec, name, surf: Surface, n, point, robot_geom, geom):
        body = spec.worldbody.add_body(name=name, pos=point, gravcomp=1.0)
        body.add_joint(name=f"{name}_mount", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=n,
                       stiffness=[surf.stiffness, 0, 0], damping=[surf.damping_value(), 0, 0])
        if surf.tangential_stiffness is not None:
            kt = float(surf.tangential_stiffness)
            bt = float(surf.tangential_damping_ratio * 2.0 * np.sqrt(kt * surf.mass))
            t1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            for i, t in enumerate((t1, t2)):
                body.add_joint(name=f"{name}_tangent{i + 1}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=t,
                               stiffness=[kt, 0, 0], damping=[bt, 0, 0])
        body.mass = surf.mass
        body.inertia = [1e-3, 1e-3, 1e-3]
        body.explicitinertial = True
        body.add_geom(name=f"{name}_surface", contype=ENV_CONTYPE, conaffinity=ENV_CONAFFINITY, condim=3,
                      friction=[surf.friction, 0.005, 0.0001], solref=CONTACT_SOLREF[:2], solimp=CONTACT_SOLIMP,
                      rgba=[0.4, 0.6, 0.8, 1.0], **geom)
        # Reference point of the environment's wrenches (sensors.environment_wrench: the contact
        # force, ground truth); the forearm object's load cell under the plate reads the mount's
        # force instead (sensors.mount_force).
        body.add_site(name=f"{name}_ft", pos=[0, 0, 0], size=[0.01, 0, 0])
        self.envs[name] = EnvInfo(name=name, normal=np.asarray(n, float), point=np.asarray(point, float),
                                  stiffness=surf.stiffness, body=name, joint=f"{name}_mount",
                                  geom=f"{name}_surface", site=f"{name}_ft", robot_geom=robot_geom)

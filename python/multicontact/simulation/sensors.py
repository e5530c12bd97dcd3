"""Force sensing: wrist 6-axis F/T for the tool contacts, a 6-axis sensor under
each environment, projection on the contact normals, additive Gaussian noise.

Sign convention (what the controller uses): a wrench is the one the ROBOT EXERTS
ON THE ENVIRONMENT, in world coordinates, and a contact's normal force is
f = F . n with n pointing from the robot into the environment, so f > 0 when the
robot pushes.

Wrist sensor.  MuJoCo's ``force``/``torque`` sensors at site ``wrist_ft`` measure
the wrench between link6 and the welded body ``tool`` (site frame).  The tool is
massless in the model, so the reading is exactly the contact wrench on the tool
(no tool weight or inertia to compensate).  If a tool mass is ever added, subtract
m_tool (g - a) from the force before projecting (``tool_mass`` argument).  Both tool
contacts share this sensor; as in the paper, the table force is the wrist force
projected on the table normal (world -z) and the board force its projection on
the board normal (world -y).  Friction at one contact therefore leaks into the
other's estimate only through components along the other normal.

Environment sensor (the forearm object's).  A load cell under the plate, between the plate
and the ground: it reads the force the plate's mount transmits, i.e. the spring k x plus the
damper c x_dot of every slide joint of the environment body (normal mount and, where present,
the two tangential ones), along the joint axes (:func:`mount_force`).  It differs from the
contact force (:func:`environment_wrench`, MuJoCo's contact solver: the ground truth) by the
plate's inertia m a (gravity is compensated in the scene).
"""
from __future__ import annotations

import mujoco
import numpy as np

DEFAULT_NOISE_VARIANCE = 0.6  # [N^2], paper's static value


def wrist_wrench(m: mujoco.MjModel, d: mujoco.MjData, tool_mass: float = 0.0) -> np.ndarray:
    """Wrench [force(3) N, torque(3) N m] the tool exerts on the environment, world
    axes, torque about the wrist_ft site.  Needs mj_forward / mj_step results."""
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "wrist_ft")
    R = d.site_xmat[sid].reshape(3, 3)
    f = d.sensor("wrist_force").data
    t = d.sensor("wrist_torque").data
    # MuJoCo: the force the parent (link6) exerts on the child subtree (tool), site frame.
    # For the massless tool in equilibrium, that is what the tool pushes on the environment.
    F = R @ f
    T = R @ t
    if tool_mass:
        F = F - tool_mass * m.opt.gravity  # remove the tool weight (static compensation)
    return np.concatenate([F, T])


def contact_wrench_on_geom(m: mujoco.MjModel, d: mujoco.MjData, geom: int, about: np.ndarray) -> np.ndarray:
    """Sum of the contact wrenches acting on ``geom`` (world axes, torque about ``about``)."""
    W = np.zeros(6)
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if geom not in (c.geom1, c.geom2) or c.efc_address < 0:
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        frame = c.frame.reshape(3, 3)  # rows: normal, tangent1, tangent2 (world)
        F = frame.T @ f6[:3]  # force geom1 exerts on geom2 ... (see sign below)
        Tq = frame.T @ f6[3:]
        if c.geom2 != geom:  # on geom1 the force has the opposite sign
            F, Tq = -F, -Tq
        # MuJoCo: f6 is the force on geom2 from geom1 along the frame whose normal points
        # from geom1 to geom2, with a positive normal component being a push apart:
        # the force on geom2 is +normal*f_n, i.e. along frame[0].
        W[:3] += F
        W[3:] += Tq + np.cross(c.pos - about, F)
    return W


def environment_wrench(m: mujoco.MjModel, d: mujoco.MjData, env) -> np.ndarray:
    """Wrench the robot exerts on environment ``env`` (a scene.EnvInfo), world axes,
    torque about the environment's F/T site."""
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, env.geom)
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, env.site)
    return contact_wrench_on_geom(m, d, gid, d.site_xpos[sid])


def normal_force(wrench_or_force: np.ndarray, normal: np.ndarray) -> float:
    """f = F . n (N), positive when the robot pushes along n (robot -> environment)."""
    F = np.asarray(wrench_or_force)[:3]
    n = np.asarray(normal, float)
    return float(F @ (n / np.linalg.norm(n)))


def add_noise(x: np.ndarray, rng: np.random.Generator | None, variance: float) -> np.ndarray:
    """x + N(0, variance) on every component (no noise when rng is None or variance 0)."""
    x = np.asarray(x, float)
    if rng is None or variance <= 0:
        return x.copy()
    return x + rng.normal(0.0, np.sqrt(variance), size=x.shape)


def roughness_variance(slip_speed: float, sliding_variance: float, speed_ref: float) -> float:
    """Surface-roughness sensing model (seed paper 4.1: ~0.6 N^2 static, ~100 N^2 while the
    contacts slid).  Extra variance [N^2] of a zero-mean force along a contact's normal that
    the force sensor reads while the contact point slides at tangential speed ``slip_speed``
    [m/s] over the surface: sliding_variance * min(1, slip_speed / speed_ref).  It is added
    to the sensed wrench only (the true contact force stays smooth): the paper attributes the
    rise to the measurement ("roughness ... created larger magnitude of noise in the
    measurement").  Our model; the paper gives only the two variance levels."""
    if sliding_variance <= 0.0:
        return 0.0
    return float(sliding_variance) * min(1.0, max(0.0, float(slip_speed)) / float(speed_ref))


def mount_joints(m: mujoco.MjModel, d: mujoco.MjData, env) -> list:
    """The slide joints of environment ``env``'s body: [(qpos adr, dof adr, stiffness,
    damping, world axis tuple)] (the body does not rotate: its axes are world axes)."""
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, env.body)
    out = []
    for j in range(m.njnt):
        if m.jnt_bodyid[j] != bid:
            continue
        ax = np.asarray(m.jnt_axis[j], float)
        ax = ax / np.linalg.norm(ax)
        out.append((int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j]), float(m.jnt_stiffness[j]),
                    float(m.dof_damping[m.jnt_dofadr[j]]), tuple(float(x) for x in ax)))
    return out


def mount_force(m: mujoco.MjModel, d: mujoco.MjData, env) -> np.ndarray:
    """Force [N, world] a load cell under environment ``env``'s plate reads: what the plate
    pushes on the ground through its mount, sum over its slide joints of (k x + c x_dot) axis;
    positive along n when the robot pushes the plate in."""
    F = np.zeros(3)
    for qa, da, k, c, ax in mount_joints(m, d, env):
        F += (k * d.qpos[qa] + c * d.qvel[da]) * np.asarray(ax)
    return F

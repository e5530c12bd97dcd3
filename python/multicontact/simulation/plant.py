"""The simulated plant: MuJoCo physics at 2 kHz, 500 Hz control, one servo period
of torque delay with zero-order hold, joint friction (damping + frictionloss of
the robot file) present only here.

Control loop (k = control step, T = 2 ms):
    q, qd = plant.state(); y = plant.measure(rng)      # at t_k
    tau_k = controller(q, qd, y)
    plant.step(tau_k)                                  # simulates [t_k, t_k + T]
with ``delay_steps=1`` (default) the period [t_k, t_k + T] is driven by tau_{k-1}
and tau_k is applied during the next period [t_{k+1}, t_{k+2}].
"""
from __future__ import annotations

import mujoco
import numpy as np

from . import sensors
from .scene import Scene, SceneConfig

CONTROL_DT = 0.002  # [s], 500 Hz
SUBSTEPS = 4  # physics steps per control period (0.5 ms each)


class Plant:
    def __init__(self, scene: Scene | SceneConfig | None = None, substeps: int = SUBSTEPS,
                 delay_steps: int = 1, noise_variance: float = sensors.DEFAULT_NOISE_VARIANCE,
                 tool_mass: float = 0.0):
        if not isinstance(scene, Scene):
            scene = Scene(scene)
        self.scene = scene
        self.model = scene.model
        self.data = mujoco.MjData(self.model)
        self.substeps = int(substeps)
        self.control_dt = self.substeps * self.model.opt.timestep
        self.delay_steps = int(delay_steps)
        self.noise_variance = float(noise_variance)
        self.tool_mass = float(tool_mass)
        self.nq = 6  # robot joints are qpos[0:6] / qvel[0:6]
        self._env_qadr = {n: self.model.jnt_qposadr[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, e.joint)]
                          for n, e in scene.envs.items()}
        self._env_dadr = {n: self.model.jnt_dofadr[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, e.joint)]
                          for n, e in scene.envs.items()}
        self._pending: list[np.ndarray] = []
        self.step_count = 0
        # mj_rnePostConstraint after each period's mj_forward (bodies' cfrc_ext etc.).  The
        # force / torque sensors make mj_forward call it already, so with them it only repeats it.
        self.rne_post_constraint = True
        self._fwd_state = None
        self.reset()

    # ------------------------------------------------------------------ state
    @property
    def envs(self):
        return self.scene.envs

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, q0=None, qd0=None, tau0=None):
        """Set the robot state (environments at rest, undeflected).  ``tau0`` is the
        torque held during the first ``delay_steps`` periods; default g(q0)."""
        mujoco.mj_resetData(self.model, self.data)
        q0 = self.scene.config.q_nominal if q0 is None else q0
        self.data.qpos[:6] = q0
        self.data.qvel[:6] = 0.0 if qd0 is None else qd0
        self.forward()
        if tau0 is None:
            tau0 = self.gravity()
        self._pending = [np.array(tau0, float)] * self.delay_steps
        self.applied_tau = np.array(tau0, float)
        self.step_count = 0

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, qd) of the robot joints [rad, rad/s] (copies)."""
        return self.data.qpos[:6].copy(), self.data.qvel[:6].copy()

    def gravity(self) -> np.ndarray:
        """g(q) of the robot [N m] from MuJoCo at the current state (zero velocity part
        not included: this is qfrc_bias at qd = 0)."""
        d = mujoco.MjData(self.model)
        d.qpos[:] = self.data.qpos
        mujoco.mj_forward(self.model, d)
        return d.qfrc_bias[:6].copy()

    # ------------------------------------------------------------------ stepping
    def step(self, tau) -> None:
        """Advance one control period (``substeps`` physics steps) under the torque
        computed ``delay_steps`` periods ago (zero-order hold); queue ``tau``.

        The state was left forwarded (mj_forward) by the previous period, and the applied
        torque enters only MuJoCo's acceleration stage, so the first physics step of the period
        is ``mj_step2`` (actuation, constraint solve, integration) on the position / velocity
        stages that mj_forward already computed: the same numbers as a full mj_step, one
        kinematics + collision pass fewer.  If qpos / qvel / time were changed since (by a
        caller, without mj_forward) it falls back to a full mj_step."""
        tau = np.asarray(tau, float).reshape(6)
        if self.delay_steps > 0:
            self._pending.append(tau.copy())
            tau_now = self._pending.pop(0)
        else:
            tau_now = tau.copy()
        self.applied_tau = tau_now
        m, d = self.model, self.data
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[:6] = tau_now
        n = self.substeps
        if n > 0 and self._forwarded():
            mujoco.mj_step2(m, d)
            n -= 1
        for _ in range(n):
            mujoco.mj_step(m, d)
        # make sensors / contacts consistent with the state the controller sees next
        self.forward()
        self.step_count += 1

    def forward(self) -> None:
        """mj_forward (+ mj_rnePostConstraint: cacc / cfrc_int / cfrc_ext) at the current state;
        remembers the state it was computed at (see :meth:`step`)."""
        mujoco.mj_forward(self.model, self.data)
        if self.rne_post_constraint:
            mujoco.mj_rnePostConstraint(self.model, self.data)
        d = self.data
        self._fwd_state = (d.time, d.qpos.tobytes(), d.qvel.tobytes())

    def _forwarded(self) -> bool:
        st = self._fwd_state
        d = self.data
        return st is not None and st[0] == d.time and st[1] == d.qpos.tobytes() and st[2] == d.qvel.tobytes()

    # ------------------------------------------------------------------ sensing
    def measure(self, rng: np.random.Generator | None = None) -> dict:
        """Sensor readings at the current time.  Wrenches: the robot on the
        environment, world axes [N, N m].  Normal forces f = F . n [N] (n robot ->
        environment) for every contact of the scene: 'table' and 'board' from the
        wrist sensor, 'forearm_object' from the load cell under that environment's plate
        (the force its mount transmits, sensors.mount_force).
        Gaussian noise of ``noise_variance`` on each wrench component (rng None:
        noise free)."""
        m, d = self.model, self.data
        var = self.noise_variance
        out = {"time": self.time}
        q, qd = self.state()
        out["q"], out["qd"] = q, qd
        wrist = sensors.add_noise(sensors.wrist_wrench(m, d, self.tool_mass), rng, var)
        out["wrist_wrench"] = wrist
        normal_forces = {}
        for name, env in self.envs.items():
            if name in ("table", "board"):
                normal_forces[name] = sensors.normal_force(wrist, env.normal)
            else:
                # load cell under the plate: the mount's force (sensors.mount_force), no torque part
                W = np.concatenate([sensors.mount_force(m, d, env), np.zeros(3)])
                w = sensors.add_noise(W, rng, var)
                out[f"{name}_wrench"] = w
                normal_forces[name] = sensors.normal_force(w, env.normal)
        out["normal_forces"] = normal_forces
        return out

    # ------------------------------------------------------------------ ground truth
    def true_contact_forces(self) -> dict:
        """Per environment: total contact wrench the robot exerts (world, about the
        environment site, from mj_contactForce), its normal force, the list of
        contact points and the mount's spring force k * deflection."""
        out = {}
        m, d = self.model, self.data
        for name, env in self.envs.items():
            gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, env.geom)
            W = sensors.environment_wrench(m, d, env)
            pts = [d.contact[i].pos.copy() for i in range(d.ncon) if gid in (d.contact[i].geom1, d.contact[i].geom2)]
            out[name] = {"wrench": W, "normal_force": sensors.normal_force(W, env.normal), "points": pts,
                         "deflection": self.mount_deflection(name),
                         "spring_force": env.stiffness * self.mount_deflection(name)}
        return out

    def mount_deflection(self, name: str) -> float:
        """Environment displacement along its normal [m] (positive = pushed in)."""
        return float(self.data.qpos[self._env_qadr[name]])

    def contacts(self) -> list[dict]:
        """All active contacts: geom names, world position, frame (rows: normal first),
        force in the contact frame [normal, t1, t2] (force geom1 exerts on geom2)."""
        m, d = self.model, self.data
        f6 = np.zeros(6)
        res = []
        for i in range(d.ncon):
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, f6)
            res.append({"geom1": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom1),
                        "geom2": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom2),
                        "pos": c.pos.copy(), "frame": c.frame.reshape(3, 3).copy(),
                        "dist": float(c.dist), "force": f6[:3].copy()})
        return res

    # ------------------------------------------------------------------ kinematics helpers (MuJoCo's own)
    def site_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        sid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name)
        return self.data.site_xpos[sid].copy(), self.data.site_xmat[sid].reshape(3, 3).copy()

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        return self.data.xpos[bid].copy(), self.data.xmat[bid].reshape(3, 3).copy()

    def jacobian_point(self, body: str, point_world) -> np.ndarray:
        """3x6 translational Jacobian of a point fixed to ``body`` (world axes)."""
        bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, body)
        jp = np.zeros((3, self.model.nv))
        mujoco.mj_jac(self.model, self.data, jp, None, np.asarray(point_world, float), bid)
        return jp[:, :6].copy()

    def jacobian_site(self, name: str) -> np.ndarray:
        """6x6 [linear; angular] Jacobian of a site (world axes)."""
        sid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name)
        jp = np.zeros((3, self.model.nv))
        jr = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jp, jr, sid)
        return np.vstack([jp[:, :6], jr[:, :6]])

"""Closed-loop experiment: MuJoCo plant (simulation/) + the C++ multi-contact
controller, built from a :class:`~multicontact.scenario.Scenario`.

Per servo cycle (500 Hz): read q, qd and the noisy F/T sensors; re-estimate the
sliding contacts' points and normals from geometry (forearm capsule vs the
object's edge; spherical tool tips: centre + radius n); add the surface-roughness
sensing noise of sliding contacts (``[noise] sliding_variance``, see
sensors.roughness_variance); project the measured wrenches on the normals; ``ctrl.update``; ``plant.step(tau)`` (applied one period
late, zero-order hold).  Every signal is logged into numpy arrays.
"""
from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

import multicontact as mc
from multicontact.force_control import design_aob, design_pi, make_aob, make_pi, make_state_feedback
from multicontact.scenario import Scenario, ScenarioError, validate_against_robot
from multicontact.simulation import (FOREARM_AXIS_LINK3, FOREARM_RADIUS, Q_NOMINAL, TIP_RADIUS, Plant,
                                     SceneConfig, Surface, sensors)
from multicontact.simulation import contact_geometry as cg

H = 0.002


def _scaled_robot_file(path: str, scale: float) -> str:
    """Copy of an MJCF with all masses and inertias scaled (controller-side model error)."""
    spec = mujoco.MjSpec.from_file(path)
    for b in spec.bodies:
        if b.mass > 0:
            b.mass = b.mass * scale
            b.inertia = np.asarray(b.inertia) * scale
            b.fullinertia = np.asarray(b.fullinertia) * scale
    out = Path(tempfile.mkdtemp(prefix="mc_model_")) / Path(path).name
    out.write_text(spec.to_xml())
    return str(out)


@dataclass
class RunResult:
    scenario: Scenario
    log: dict
    wall_time: float
    sim_time: float

    @property
    def speed(self) -> float:
        return self.sim_time / max(self.wall_time, 1e-9)


class Experiment:
    def __init__(self, sc: Scenario, duration: float | None = None):
        self.sc = sc
        self.duration = float(duration if duration is not None else sc.duration)
        try:
            path = mc.model_path(sc.robot)
        except FileNotFoundError as e:
            raise ScenarioError(sc.path, "robot", str(e)) from None
        robot = mc.RobotModel.from_file(path)
        validate_against_robot(sc, robot)
        if sc.inertia_scale != 1.0:
            robot = mc.RobotModel.from_file(_scaled_robot_file(path, sc.inertia_scale))
        self.robot = robot
        q_nom = np.array(sc.q0 if sc.q0 is not None else Q_NOMINAL + np.asarray(sc.q0_offset), float)
        surf = {n: Surface(stiffness=s.stiffness, damping_ratio=s.damping_ratio, mass=s.mass, friction=s.friction,
                           gap=s.gap, tangential_stiffness=s.tangential_stiffness)
                for n, s in sc.environments.items()}
        cfg = SceneConfig(table=surf.get("table"), board=surf.get("board"), forearm_object=surf.get("forearm_object"),
                          q_nominal=q_nom, joint_viscous=sc.joint_viscous, joint_coulomb=sc.joint_coulomb,
                          forearm_contact_y=sc.forearm_contact_y, robot_xml=Path(path))
        self.plant = Plant(cfg, delay_steps=sc.delay_steps, noise_variance=sc.noise_variance)
        self.ctrl = ctrl = mc.Controller(robot)
        # spherical tip centres in link6 from the robot file (tool body welded to link6 at identity)
        mm = self.plant.model
        tool = mm.body("tool")
        assert np.allclose(tool.pos, 0) and np.allclose(tool.quat, [1, 0, 0, 0]), "tool body must sit at the link6 origin"
        self.tip_centres = {e: mm.site(f"tip_{e}").pos.copy() for e in ("table", "board")}
        self.names = [c.name for c in sc.contacts]
        self.fcs = []
        for i, c in enumerate(sc.contacts):
            try:
                g = self._geometry(c)
                ctrl.add_point_contact(c.name, c.link, g[0], g[1])
                if c.controller == "pi":
                    fc = make_pi(design_pi(c.model_stiffness, H, settling_time=c.settling_time))
                else:
                    d = design_aob(c.settling_time, c.model_stiffness, H)
                    kw = dict(window=c.window)
                    if c.observer_q is not None:
                        kw["Q"] = c.observer_q
                    if c.variance_estimate == "fixed":
                        kw.update(fixed_R=True, R_init=c.fixed_variance)
                    fc = (make_aob if c.controller == "aob" else make_state_feedback)(d, **kw)
                ctrl.set_force_controller(c.name, 0, fc)
            except ValueError as e:  # invalid set-up from the scenario's values: a user error
                raise ScenarioError(sc.path, f"contacts[{i}]", f"cannot build contact {c.name!r}: {e}") from None
            self.fcs.append(fc)
        q0, _ = self.plant.state()
        self.task_x0 = {}
        for i, t in enumerate(sc.tasks):
            try:
                self._add_task(t, q0)
            except ValueError as e:
                raise ScenarioError(sc.path, f"tasks[{i}]", f"cannot build task {t.name!r}: {e}") from None
        try:
            ctrl.set_posture(q0, sc.posture_kp, sc.posture_kd)
        except ValueError as e:
            raise ScenarioError(sc.path, "posture", str(e)) from None
        self.rng = np.random.default_rng(sc.seed)

    def _add_task(self, t, q0):
        ctrl, robot, sc = self.ctrl, self.robot, self.sc
        if t.type == "orientation":
            ctrl.add_orientation_task(t.name, t.link, t.kp, t.kd)
            R0 = self.plant.body_pose(t.link)[1]
            ctrl.set_orientation_reference(t.name, R0)
            self.task_x0[t.name] = R0
        elif t.type == "joint":
            ctrl.add_joint_task(t.name, [t.joint], t.kp, t.kd)
            j = list(robot.joint_names).index(t.joint)
            self.task_x0[t.name] = np.array([q0[j]])
        else:
            if t.contact:  # a point task on a contact point (the forearm contact along Z3)
                c = sc.contacts[self.names.index(t.contact)]
                link, point = c.link, self._geometry(c)[0]
                t.link = link
            else:
                link, point = t.link, np.asarray(t.point, float)
            axes = np.asarray(t.axes, float)
            nrm = np.linalg.norm(axes, axis=1, keepdims=True)
            if np.any(nrm < 1e-9):
                raise ValueError("an axis of a point task has zero length")
            axes = axes / nrm
            ctrl.add_point_task(t.name, link, point, axes, t.kp, t.kd)
            pw = cg.to_world(point, self.plant.body_pose(link))
            self.task_x0[t.name] = axes @ pw
            ctrl.set_task_reference(t.name, self.task_x0[t.name])
            t._axes, t._point, t._link = axes, point, link

    # ------------------------------------------------------------------ geometry
    def _geometry(self, c):
        """(point in link frame, normal world) of contact c from the current plant state."""
        env = self.plant.envs[c.environment]
        pose = self.plant.body_pose(c.link)
        if c.environment == "forearm_object":
            shift = 0.0 * env.normal  # the controller does not know the mount deflection
            g = cg.capsule_edge_contact(FOREARM_AXIS_LINK3, FOREARM_RADIUS, pose, [p + shift for p in env.edge],
                                        env.edge_radius)
            return g["point_link"], g["normal"], g["point_world"]
        pl, pw = cg.sphere_tip_contact(self.tip_centres[c.environment], TIP_RADIUS, env.normal, pose)
        return pl, env.normal, pw

    # ------------------------------------------------------------------ loop
    def run(self, progress: bool = False) -> RunResult:
        """Run the closed loop; raises :class:`SimulationDiverged` if the state or the
        torque stops being finite (the log up to there is attached to the error)."""
        sc, plant, ctrl = self.sc, self.plant, self.ctrl
        N = int(round(self.duration / H))
        m = len(self.names)
        task_rows = [len(t.axes) if t.type == "point" else (3 if t.type == "orientation" else 1) for t in sc.tasks]
        K = int(sum(task_rows))
        L = {k: np.zeros((N,) + s) for k, s in dict(
            t=(), q=(6,), qd=(6,), tau=(6,), f_desired=(m,), f_measured=(m,), f_true=(m,), f_hat=(m,),
            R=(m,), active_state=(m,), contact_point=(m, 3), normal=(m, 3), task_ref=(K,), task_actual=(K,),
            task_error=(K,), moving=(), status=(), ncontacts=(m,), slip_speed=(m,), sensing_variance=(m,)).items()}
        envs = [plant.envs[c.environment] for c in sc.contacts]
        mj_m, mj_d = plant.model, plant.data
        env_gid = np.array([mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_GEOM, e.geom) for e in envs])
        env_site = [mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SITE, e.site) for e in envs]
        wrist_sid = mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SITE, "wrist_ft")
        fadr = mj_m.sensor_adr[mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SENSOR, "wrist_force")]
        tadr = mj_m.sensor_adr[mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SENSOR, "wrist_torque")]
        on_wrist = np.array([c.environment in ("table", "board") for c in sc.contacts])
        # sensor noise drawn up front (same distribution as sensors.add_noise): wrist F/T + one F/T per
        # environment-side sensor, 6 components each
        std = float(np.sqrt(sc.noise_variance))
        noise_w = self.rng.normal(0.0, std, size=(N, 3)) if std > 0 else np.zeros((N, 3))
        noise_e = self.rng.normal(0.0, std, size=(N, m, 3)) if std > 0 else np.zeros((N, m, 3))
        # surface-roughness sensing model ([noise] sliding_variance), standard normals drawn up front
        rough = sc.sliding_variance > 0
        rough_z = self.rng.normal(0.0, 1.0, size=(N, m)) if rough else None
        var_r = np.zeros(m)
        Fenv_meas = np.zeros((m, 3))
        link_bid = [mj_m.body(c.link).id for c in sc.contacts]
        env_bid = [mj_m.body(e.body).id for e in envs]
        prev_pl, prev_pw, prev_env = [None] * m, [None] * m, [None] * m
        fm = np.zeros(m)
        fd = np.zeros(m)
        tau = np.zeros(6)
        f6 = np.zeros(6)
        Fenv = np.zeros((m, 3))
        ncon = np.zeros(m)
        jn = list(self.robot.joint_names)
        task_plan = []
        for t_, nr in zip(sc.tasks, task_rows):
            task_plan.append((t_, nr, jn.index(t_.joint) if t_.type == "joint" else -1,
                              mj_m.body(t_.link).id if t_.type != "joint" else -1))
        has_R = [hasattr(fc, "R") for fc in self.fcs]
        bad_qacc = int(mujoco.mjtWarning.mjWARN_BADQACC)
        n_bad0 = mj_d.warning[bad_qacc].number
        wall0 = time.perf_counter()
        tick = max(1, N // 50)
        k = 0
        try:
            for k in range(N):
                t = k * H
                q = mj_d.qpos[:6].copy()
                qd = mj_d.qvel[:6].copy()
                # contact forces on every environment surface (ground truth + environment F/T)
                Fenv[:] = 0.0
                ncon[:] = 0.0
                for j in range(mj_d.ncon):
                    con = mj_d.contact[j]
                    g1, g2 = con.geom1, con.geom2
                    for i in range(m):
                        gi = env_gid[i]
                        if gi == g1 or gi == g2:
                            ncon[i] += 1
                            if con.efc_address >= 0:
                                mujoco.mj_contactForce(mj_m, mj_d, j, f6)
                                F = con.frame.reshape(3, 3).T @ f6[:3]
                                Fenv[i] += F if g2 == gi else -F
                Rw = mj_d.site_xmat[wrist_sid].reshape(3, 3)
                Fw = Rw @ mj_d.sensordata[fadr:fadr + 3] + noise_w[k]
                geo = [self._geometry(c) for c in sc.contacts]
                if rough:
                    # surface roughness: zero-mean force along each contact's normal, variance rising
                    # with the tangential slip speed (robot material point vs surface body)
                    for i, c in enumerate(sc.contacts):
                        pl, n, pw = geo[i]
                        pose = (mj_d.xpos[link_bid[i]], mj_d.xmat[link_bid[i]].reshape(3, 3))
                        p_env = mj_d.xpos[env_bid[i]]
                        if k > 0:
                            v = (cg.to_world(prev_pl[i], pose) - prev_pw[i] - (p_env - prev_env[i])) / H
                            vt = float(np.linalg.norm(v - (v @ n) * n))
                        else:
                            vt = 0.0
                        prev_pl[i], prev_pw[i], prev_env[i] = pl, pw, p_env.copy()
                        var_r[i] = sensors.roughness_variance(vt, sc.sliding_variance, sc.sliding_speed_ref)
                        xi = np.sqrt(var_r[i]) * rough_z[k, i]
                        if on_wrist[i]:
                            Fw = Fw + xi * n
                        else:
                            Fenv_meas[i] = xi * n
                        L["slip_speed"][k, i] = vt
                for i, c in enumerate(sc.contacts):
                    pl, n, pw = geo[i]
                    ctrl.set_contact_geometry(c.name, pl, n)
                    Fi = Fw if on_wrist[i] else Fenv[i] + noise_e[k, i] + Fenv_meas[i]
                    fm[i] = Fi[0] * n[0] + Fi[1] * n[1] + Fi[2] * n[2]
                    L["sensing_variance"][k, i] = sc.noise_variance + var_r[i]
                    fd[i] = c.command(t)[0]
                    L["contact_point"][k, i] = pw
                    L["normal"][k, i] = n
                    L["f_true"][k, i] = Fenv[i] @ n
                L["ncontacts"][k] = ncon
                moving = False
                r = 0
                for t_, nr, jidx, bid in task_plan:
                    v, vd, va = t_.command(t)
                    moving |= t_.command.moving(t)
                    if t_.type == "joint":
                        x0 = self.task_x0[t_.name]
                        ctrl.set_task_reference(t_.name, x0 + v, np.array([vd]), np.array([va]))
                        L["task_ref"][k, r] = x0[0] + v
                        L["task_actual"][k, r] = q[jidx]
                    elif t_.type == "point":
                        x0 = self.task_x0[t_.name]
                        ctrl.set_task_reference(t_.name, x0 + v, np.full(nr, vd), np.full(nr, va))
                        L["task_ref"][k, r:r + nr] = x0 + v
                        pw = mj_d.xpos[bid] + mj_d.xmat[bid].reshape(3, 3) @ t_._point
                        L["task_actual"][k, r:r + nr] = t_._axes @ pw
                    else:
                        R = mj_d.xmat[bid].reshape(3, 3)
                        Rd = self.task_x0[t_.name]
                        E = Rd.T @ R  # rotation error vector (world) as actual, reference 0
                        ang = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]]) * 0.5
                        L["task_actual"][k, r:r + 3] = Rd @ ang
                    r += nr
                s = ctrl.update_into(q, qd, fm, fd, tau)
                if not (np.isfinite(tau).all() and np.isfinite(q).all()):
                    raise SimulationDiverged(t, k)
                L["t"][k] = t
                L["q"][k], L["qd"][k], L["tau"][k] = q, qd, tau
                L["f_desired"][k], L["f_measured"][k] = fd, fm
                L["f_hat"][k] = ctrl.f_hat
                if K:
                    L["task_error"][k] = ctrl.task_error
                L["status"][k] = s
                L["moving"][k] = moving
                for i, fc in enumerate(self.fcs):
                    if has_R[i]:
                        L["R"][k, i], L["active_state"][k, i] = fc.R, fc.active_state
                plant.step(tau)
                if mj_d.warning[bad_qacc].number > n_bad0:
                    # MuJoCo found a non-finite / huge acceleration and RESET the state itself:
                    # the run is invalid (without this check it continued from the reset state)
                    raise SimulationDiverged(t + H, k + 1, "MuJoCo reported an unstable simulation (bad qacc)")
                if progress and (k % tick == 0 or k == N - 1):
                    frac = (k + 1) / N
                    bar = "#" * int(40 * frac)
                    sys.stderr.write(f"\r{sc.name} [{bar:<40}] {100 * frac:5.1f}%  t = {t + H:6.2f} s")
                    sys.stderr.flush()
        except SimulationDiverged as e:
            if progress:
                sys.stderr.write("\n")
            e.log = {key: v[:k] for key, v in L.items()}
            raise
        wall = time.perf_counter() - wall0
        if progress:
            sys.stderr.write("\n")
        L["contact_names"] = np.array(self.names)
        L["task_names"] = np.array([f"{t.name}[{j}]" for t, nr in zip(sc.tasks, task_rows) for j in range(nr)])
        L["designed_settling_time"] = np.array([c.settling_time for c in sc.contacts])
        L["noise_variance"] = np.array(sc.noise_variance)
        L["sliding_variance"] = np.array(sc.sliding_variance)
        L["sliding_speed_ref"] = np.array(sc.sliding_speed_ref)
        return RunResult(sc, L, wall, N * H)


class SimulationDiverged(RuntimeError):
    """The closed loop blew up (non-finite state or torque): a failed experiment."""

    def __init__(self, t: float, k: int, why: str = "non-finite state or torque"):
        self.t, self.k, self.log = t, k, None
        super().__init__(f"simulation diverged at t = {t:.3f} s (step {k}): {why}")


def run_scenario(sc: Scenario, duration: float | None = None, progress: bool = False) -> RunResult:
    return Experiment(sc, duration).run(progress=progress)

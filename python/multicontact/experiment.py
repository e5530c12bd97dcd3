"""Closed-loop experiment: MuJoCo plant (simulation/) + the C++ multi-contact
controller, built from a :class:`~multicontact.scenario.Scenario`.

Per servo cycle (500 Hz): read q, qd and the noisy F/T sensors; re-estimate the
sliding contacts' points and normals from geometry (forearm capsule vs the
object's edge; spherical tool tips: centre + radius n) and the tangential slip speed of each
contact over its surface; add the surface-roughness
sensing noise of sliding contacts (``[noise] sliding_variance``, see
sensors.roughness_variance); project the measured wrenches on the normals; ``ctrl.update``; ``plant.step(tau)`` (applied one period
late, zero-order hold).  Every signal is logged into numpy arrays.
"""
from __future__ import annotations

import math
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
    """Copy of an MJCF with all masses, link inertias AND the joints' rotor armature scaled
    (controller-side model error: the controller's A(q) = the links' inertia + armature, both
    scaled by ``[controller_model] inertia_scale``)."""
    spec = mujoco.MjSpec.from_file(path)
    for b in spec.bodies:
        if b.mass > 0:
            b.mass = b.mass * scale
            b.inertia = np.asarray(b.inertia) * scale
            b.fullinertia = np.asarray(b.fullinertia) * scale
    for j in spec.joints:
        j.armature = j.armature * scale
    out = Path(tempfile.mkdtemp(prefix="mc_model_")) / Path(path).name
    out.write_text(spec.to_xml())
    return str(out)


#: what the scene and the experiment need from the robot file (the PUMA560's tool and forearm)
REQUIRED_BODIES = ("link3", "link6", "tool")
REQUIRED_SITES = ("wrist_ft", "tip_table", "tip_board")
REQUIRED_SENSORS = ("wrist_force", "wrist_torque")
REQUIRED_GEOMS = ("forearm", "tip_table", "tip_board")


def _check_robot_file(sc: Scenario, path: str) -> None:
    """A robot file the scene can be built on: it must load in MuJoCo and carry the PUMA560's
    tool (body 'tool' at link6, tip sites / geoms, wrist F/T sensor) and forearm capsule."""
    try:
        m = mujoco.MjModel.from_xml_path(str(path))
    except (ValueError, OSError) as e:
        raise ScenarioError(sc.path, "robot", f"MuJoCo cannot load {path}: {e}") from None
    missing = []
    for kind, obj, names in (("body", mujoco.mjtObj.mjOBJ_BODY, REQUIRED_BODIES),
                             ("site", mujoco.mjtObj.mjOBJ_SITE, REQUIRED_SITES),
                             ("sensor", mujoco.mjtObj.mjOBJ_SENSOR, REQUIRED_SENSORS),
                             ("geom", mujoco.mjtObj.mjOBJ_GEOM, REQUIRED_GEOMS)):
        missing += [f"{kind} {n!r}" for n in names if mujoco.mj_name2id(m, obj, n) < 0]
    if m.nq < 6 or m.nv < 6:
        missing.append("6 robot joints")
    if missing:
        raise ScenarioError(sc.path, "robot", f"{path} lacks what the PUMA560 scene needs: {', '.join(missing)} "
                            "(see models/puma560.xml: tool body with tip sites / geoms, wrist F/T sensor, "
                            "forearm capsule)")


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
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ScenarioError(sc.path, "duration", f"must be a positive number of seconds, got {self.duration}")
        try:
            path = mc.model_path(sc.robot)
            robot = mc.RobotModel.from_file(path)
        except (FileNotFoundError, ValueError, OSError, RuntimeError) as e:
            raise ScenarioError(sc.path, "robot", f"cannot load robot {sc.robot!r}: {e}") from None
        _check_robot_file(sc, path)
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
    def _fast_geometry(self, c):
        """Servo-rate version of :meth:`_geometry`: a callable (p, R9) -> float tuples
        (point_link, normal, point_world), same formulas in plain floats."""
        env = self.plant.envs[c.environment]
        if c.environment == "forearm_object":
            return cg.CapsuleEdgeFast(FOREARM_AXIS_LINK3, FOREARM_RADIUS, env.edge)
        return cg.SphereTipFast(self.tip_centres[c.environment], TIP_RADIUS, env.normal)

    def run(self, progress: bool = False) -> RunResult:
        """Run the closed loop; raises :class:`SimulationDiverged` if the state or the
        torque stops being finite (the log up to there is attached to the error).

        The servo loop works on plain floats and preallocated arrays: the commands are
        sampled for the whole run up front (Command.sample, the same numbers), the contact
        forces (ground truth, f_true) are read from efc_force (elliptic cones: what mj_contactForce
        copies); the forearm object's sensor reads its mount's force (k x + c xdot, sensors.mount_force), the
        geometry is cg.SphereTipFast / cg.CapsuleEdgeFast, the controller's nanobind methods
        are called directly with rows of the log arrays (no conversion), and a motion task's
        reference is sent only when it changes (the controller keeps it)."""
        sc, plant, ctrl = self.sc, self.plant, self.ctrl
        wall0 = time.perf_counter()
        N = int(round(self.duration / H))
        m = len(self.names)
        task_rows = [len(t.axes) if t.type == "point" else (3 if t.type == "orientation" else 1) for t in sc.tasks]
        K = int(sum(task_rows))
        L = {k: np.zeros((N,) + s) for k, s in dict(
            t=(), q=(6,), qd=(6,), tau=(6,), f_desired=(m,), f_measured=(m,), f_true=(m,), f_hat=(m,),
            R=(m,), active_state=(m,), contact_point=(m, 3), normal=(m, 3), task_ref=(K,), task_actual=(K,),
            task_error=(K,), moving=(), status=(), ncontacts=(m,), slip_speed=(m,), sensing_variance=(m,),
            surface_pos=(m, 3), contact_point_link=(m, 3)).items()}
        envs = [plant.envs[c.environment] for c in sc.contacts]
        mj_m, mj_d = plant.model, plant.data
        env_gid = [int(mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_GEOM, e.geom)) for e in envs]
        gid_to_i = {g: i for i, g in enumerate(env_gid)}
        wrist_sid = mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SITE, "wrist_ft")
        fadr = int(mj_m.sensor_adr[mujoco.mj_name2id(mj_m, mujoco.mjtObj.mjOBJ_SENSOR, "wrist_force")])
        on_wrist = [c.environment in ("table", "board") for c in sc.contacts]
        elliptic = mj_m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        # sensor noise drawn up front (same distribution as sensors.add_noise): wrist F/T + one F/T per
        # environment-side sensor, 6 components each
        std = float(np.sqrt(sc.noise_variance))
        noise_w = self.rng.normal(0.0, std, size=(N, 3)) if std > 0 else np.zeros((N, 3))
        noise_e = self.rng.normal(0.0, std, size=(N, m, 3)) if std > 0 else np.zeros((N, m, 3))
        # surface-roughness sensing model ([noise] sliding_variance), standard normals drawn up front
        rough = sc.sliding_variance > 0
        rough_z = self.rng.normal(0.0, 1.0, size=(N, m)) if rough else None
        noise_w_l, noise_e_l = noise_w.tolist(), noise_e.tolist()
        rough_z_l = rough_z.tolist() if rough else None
        sv, vref, nvar = float(sc.sliding_variance), float(sc.sliding_speed_ref), float(sc.noise_variance)
        link_bid = [int(mj_m.body(c.link).id) for c in sc.contacts]
        env_bid = [int(mj_m.body(e.body).id) for e in envs]
        geo_fn = [self._fast_geometry(c) for c in sc.contacts]
        pl_buf = np.zeros((m, 3))  # contact points in the link frames (sent to the controller)
        tf = float(sc.sliding_speed_filter)
        alpha = H / (tf + H) if tf > 0 else 1.0
        vfilt = [[0.0, 0.0, 0.0] for _ in range(m)]
        prev = [None] * m  # (point_link, point_world, env body position) of the previous cycle
        # commands sampled for the whole run (exactly the values of Command.__call__ at t = k H)
        tt = np.arange(N) * H
        L["t"][:] = tt
        for i, c in enumerate(sc.contacts):
            L["f_desired"][:, i] = c.command.sample(tt)[0]
        moving = np.zeros(N, bool)
        jn = list(self.robot.joint_names)
        # per task: (type, name, body or joint index, rows, reference rows x/xd/xdd (N, nr), changed[k])
        plan = []
        r = 0
        for t_, nr in zip(sc.tasks, task_rows):
            if t_.type == "orientation":
                R_d = np.asarray(self.task_x0[t_.name], float)
                plan.append(("orientation", t_.name, int(mj_m.body(t_.link).id), r, nr, R_d, None, None, None, None))
            else:
                v, vd, va, mv = t_.command.sample(tt)
                moving |= mv
                x0 = np.asarray(self.task_x0[t_.name], float)
                X = x0[None, :] + v[:, None]
                XD = np.repeat(vd[:, None], nr, axis=1)
                XA = np.repeat(va[:, None], nr, axis=1)
                L["task_ref"][:, r:r + nr] = X
                chg = np.ones(N, bool)
                chg[1:] = (X[1:] != X[:-1]).any(1) | (XD[1:] != XD[:-1]).any(1) | (XA[1:] != XA[:-1]).any(1)
                if t_.type == "joint":
                    plan.append(("joint", t_.name, jn.index(t_.joint), r, nr, None, X, XD, XA, chg))
                else:
                    plan.append(("point", t_.name, int(mj_m.body(t_.link).id), r, nr,
                                 (tuple(float(x) for x in t_._point), np.asarray(t_._axes, float).tolist()),
                                 X, XD, XA, chg))
            r += nr
        L["moving"][:] = moving
        has_R = [hasattr(fc, "R") for fc in self.fcs]
        fcs_R = [(i, fc) for i, fc in enumerate(self.fcs) if has_R[i]]
        core = mc._core.Controller
        set_geo, set_ref, update_into = core.set_contact_geometry, core.set_task_reference, core.update_into
        f_hat_of = core.f_hat.fget
        task_err_of = core.task_error.fget
        names = self.names
        qpos6, qvel6 = mj_d.qpos[:6], mj_d.qvel[:6]
        xpos, xmat, sdata, site_xmat = mj_d.xpos, mj_d.xmat, mj_d.sensordata, mj_d.site_xmat
        Lq, Lqd, Ltau, Lfd, Lfm, Lft = L["q"], L["qd"], L["tau"], L["f_desired"], L["f_measured"], L["f_true"]
        Lfh, Lerr, LR, Las, Lcp, Ln = L["f_hat"], L["task_error"], L["R"], L["active_state"], L["contact_point"], L["normal"]
        Lta, Lst, Lnc, Lslip, Lsv = L["task_actual"], L["status"], L["ncontacts"], L["slip_speed"], L["sensing_variance"]
        Lsp, Lcpl = L["surface_pos"], L["contact_point_link"]
        qpos_all, qvel_all = mj_d.qpos, mj_d.qvel
        mounts = [sensors.mount_joints(mj_m, mj_d, e) for e in envs]
        warn = mj_d.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)]
        n_bad0 = warn.number
        f6 = np.zeros(6)
        zero3 = (0.0, 0.0, 0.0)
        var_r = [0.0] * m
        isfinite = math.isfinite
        tick = max(1, N // 50)
        k = 0
        try:
            for k in range(N):
                t = k * H
                q, qd = Lq[k], Lqd[k]
                q[:] = qpos6
                qd[:] = qvel6
                # contact forces on every environment surface (ground truth + environment F/T)
                Fenv = [[0.0, 0.0, 0.0] for _ in range(m)]
                ncon = [0] * m
                nc = mj_d.ncon
                if nc:
                    con = mj_d.contact
                    cgeom, cadr = con.geom.tolist(), con.efc_address.tolist()
                    frames = None
                    efc_force = mj_d.efc_force  # a view sized nefc of this step
                    for j in range(nc):
                        g1, g2 = cgeom[j]
                        i = gid_to_i.get(g2, -1)
                        sign = 1.0
                        if i < 0:
                            i = gid_to_i.get(g1, -1)
                            sign = -1.0
                            if i < 0:
                                continue
                        ncon[i] += 1
                        a = cadr[j]
                        if a >= 0:
                            if frames is None:
                                frames = con.frame.tolist()
                            if elliptic:  # mj_contactForce copies efc_force[adr:adr+dim] for elliptic cones
                                f0, f1, f2 = efc_force[a:a + 3].tolist()
                            else:
                                mujoco.mj_contactForce(mj_m, mj_d, j, f6)
                                f0, f1, f2 = f6[:3].tolist()
                            fr = frames[j]
                            Fi = Fenv[i]
                            Fi[0] += sign * (fr[0] * f0 + fr[3] * f1 + fr[6] * f2)
                            Fi[1] += sign * (fr[1] * f0 + fr[4] * f1 + fr[7] * f2)
                            Fi[2] += sign * (fr[2] * f0 + fr[5] * f1 + fr[8] * f2)
                Rw = site_xmat[wrist_sid].tolist()
                fs = sdata[fadr:fadr + 3].tolist()
                nw = noise_w_l[k]
                Fw = [Rw[0] * fs[0] + Rw[1] * fs[1] + Rw[2] * fs[2] + nw[0],
                      Rw[3] * fs[0] + Rw[4] * fs[1] + Rw[5] * fs[2] + nw[1],
                      Rw[6] * fs[0] + Rw[7] * fs[1] + Rw[8] * fs[2] + nw[2]]
                geo = []
                for i in range(m):
                    b = link_bid[i]
                    p, Rl = xpos[b].tolist(), xmat[b].tolist()
                    g = geo_fn[i](p, Rl)
                    geo.append(g)
                    # tangential slip speed (robot material point vs surface body), logged; with
                    # surface roughness: zero-mean force along each contact's normal, variance rising
                    # with it
                    pl, n, pw = g
                    pe = xpos[env_bid[i]].tolist()
                    Lsp[k, i] = pe
                    if k > 0:
                        ppl, ppw, ppe = prev[i]
                        x = cg._mv(Rl, ppl)
                        v0 = (p[0] + x[0] - ppw[0] - (pe[0] - ppe[0])) / H
                        v1 = (p[1] + x[1] - ppw[1] - (pe[1] - ppe[1])) / H
                        v2 = (p[2] + x[2] - ppw[2] - (pe[2] - ppe[2])) / H
                        if alpha < 1.0:  # [noise] sliding_speed_filter: low-passed slip velocity
                            vf = vfilt[i]
                            vf[0] += alpha * (v0 - vf[0])
                            vf[1] += alpha * (v1 - vf[1])
                            vf[2] += alpha * (v2 - vf[2])
                            v0, v1, v2 = vf
                        vn = v0 * n[0] + v1 * n[1] + v2 * n[2]
                        vt = ((v0 - vn * n[0]) ** 2 + (v1 - vn * n[1]) ** 2 + (v2 - vn * n[2]) ** 2) ** 0.5
                    else:
                        vt = 0.0
                    prev[i] = (pl, pw, pe)
                    Lslip[k, i] = vt
                    if rough:
                        var_r[i] = var = sv * min(1.0, vt / vref)  # sensors.roughness_variance
                        xi = var ** 0.5 * rough_z_l[k][i]
                        if on_wrist[i]:
                            Fw[0] += xi * n[0]
                            Fw[1] += xi * n[1]
                            Fw[2] += xi * n[2]
                        else:
                            geo[i] = (pl, n, pw, (xi * n[0], xi * n[1], xi * n[2]))
                fm = Lfm[k]
                ft = Lft[k]
                for i in range(m):
                    g = geo[i]
                    pl, n, pw = g[0], g[1], g[2]
                    nrow = Ln[k, i]
                    nrow[:] = n
                    Lcp[k, i] = pw
                    Lcpl[k, i] = pl
                    plb = pl_buf[i]
                    plb[:] = pl
                    set_geo(ctrl, names[i], plb, nrow)
                    Fe = Fenv[i]
                    if on_wrist[i]:
                        Fi = Fw
                    else:
                        # F/T sensor under the plate: the force its mount transmits to the ground
                        # (spring k x + damper c xdot of each slide joint, along the joint axis)
                        Fm = [0.0, 0.0, 0.0]
                        for qa, da, kk, cc, ax in mounts[i]:
                            fj = kk * qpos_all[qa] + cc * qvel_all[da]
                            Fm[0] += fj * ax[0]
                            Fm[1] += fj * ax[1]
                            Fm[2] += fj * ax[2]
                        ne = noise_e_l[k][i]
                        xr = g[3] if len(g) > 3 else zero3
                        Fi = (Fm[0] + ne[0] + xr[0], Fm[1] + ne[1] + xr[1], Fm[2] + ne[2] + xr[2])
                    fm[i] = Fi[0] * n[0] + Fi[1] * n[1] + Fi[2] * n[2]
                    ft[i] = Fe[0] * n[0] + Fe[1] * n[1] + Fe[2] * n[2]
                    Lsv[k, i] = nvar + var_r[i]
                Lnc[k] = ncon
                for typ, name, idx, r, nr, extra, X, XD, XA, chg in plan:
                    if typ == "joint":
                        if chg[k]:
                            set_ref(ctrl, name, X[k], XD[k], XA[k])
                        Lta[k, r] = qpos6[idx]
                    elif typ == "point":
                        if chg[k]:
                            set_ref(ctrl, name, X[k], XD[k], XA[k])
                        pt, axes = extra
                        pb, Rb = xpos[idx].tolist(), xmat[idx].tolist()
                        x = cg._mv(Rb, pt)
                        pw = (pb[0] + x[0], pb[1] + x[1], pb[2] + x[2])
                        for jr in range(nr):
                            ax = axes[jr]
                            Lta[k, r + jr] = ax[0] * pw[0] + ax[1] * pw[1] + ax[2] * pw[2]
                    else:
                        R = xmat[idx].reshape(3, 3)
                        E = extra.T @ R  # rotation error vector (world) as actual, reference 0
                        ang = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]]) * 0.5
                        Lta[k, r:r + 3] = extra @ ang
                tau = Ltau[k]
                s = update_into(ctrl, q, qd, fm, Lfd[k], tau)
                # a sum is finite iff every term is (or it overflowed, |x| > 1e307: diverged as well)
                if not isfinite(float(tau.sum()) + float(q.sum())):
                    raise SimulationDiverged(t, k)
                Lfh[k] = f_hat_of(ctrl)
                if K:
                    Lerr[k] = task_err_of(ctrl)
                Lst[k] = s
                for i, fc in fcs_R:
                    LR[k, i] = fc.R
                    Las[k, i] = fc.active_state
                plant.step(tau)
                if warn.number > n_bad0:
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

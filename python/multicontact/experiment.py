"""Closed-loop experiment: the MuJoCo simulation of a scenario (simulation/: scene, plant,
sensing) driving the C++ multi-contact controller.  This module builds the controller from the
scenario, schedules the commands, steps and logs; everything measured comes from
:class:`~multicontact.simulation.Sensing` (the one sensing path).

Per servo cycle: ``sensing.read(k)`` (sensors with noise, contact points and normals from
geometry, ground truth); the contacts' geometry and the task references go to the controller;
``Controller::update``; ``plant.step(tau)`` (applied ``delay_steps`` periods late, zero-order
hold).  The cycles run in C++ (cpp/simulation/closed_loop.cpp, on the C++ objects behind the
plant and the sensing), every signal logged into numpy arrays preallocated here; the noise and
the commands are drawn / sampled up front in Python.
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
from multicontact.force_control.observer_design import noise_aware_q
from multicontact.scenario import LIFECYCLE_PARAMS, Scenario, ScenarioError
from multicontact.simulation import Plant, Scene, SceneError, Sensing
from multicontact.simulation import contact_geometry as cg
from multicontact.simulation.faults import FaultPlan

_sim = mc._core.simulation


def _scaled_robot(path: str, scale: float):
    """The controller's robot model with all masses, link inertias AND the joints' rotor armature
    scaled (controller-side model error: the controller's A(q) = the links' inertia + armature,
    both scaled by ``robot.inertia_scale``), loaded from a temporary MJCF that is removed again."""
    spec = mujoco.MjSpec.from_file(path)
    for b in spec.bodies:
        if b.mass > 0:
            b.mass = b.mass * scale
            b.inertia = np.asarray(b.inertia) * scale
            b.fullinertia = np.asarray(b.fullinertia) * scale
    for j in spec.joints:
        j.armature = j.armature * scale
    with tempfile.TemporaryDirectory(prefix="mc_model_") as d:
        out = Path(d) / (Path(path).stem + ".xml")
        out.write_text(spec.to_xml())
        return mc.RobotModel.from_file(str(out))


def _check_names(sc: Scenario, scene: Scene, robot) -> None:
    """Names the controller needs from the robot model: contact links, task links and joints."""
    links, joints = set(robot.link_names), set(robot.joint_names)
    for n, g in scene.geometry.items():
        if g.link not in links:
            raise ScenarioError(sc.path, f"geometry.{n}", f"its link {g.link!r} is not a link of the controller's "
                                f"model (links: {', '.join(sorted(links))})")
    for i, t in enumerate(sc.tasks):
        if t.link is not None and t.link not in links:
            raise ScenarioError(sc.path, f"tasks[{i}].link", f"unknown link {t.link!r} (links: {', '.join(sorted(links))})")
        if t.joint is not None and t.joint not in joints:
            raise ScenarioError(sc.path, f"tasks[{i}].joint", f"unknown joint {t.joint!r} "
                                f"(joints: {', '.join(sorted(joints))})")


def build_scene(sc: Scenario) -> Scene:
    """The scenario's MuJoCo scene; errors as :class:`ScenarioError` naming the key."""
    try:
        return Scene(sc)
    except SceneError as e:
        raise ScenarioError(sc.path, e.key, e.message) from None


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
        self.h = H = sc.timing.control_dt
        if round(self.duration / H) < 1:
            raise ScenarioError(sc.path, "duration", f"{self.duration:g} s rounds to no servo cycle (control_dt {H:g} s)")
        self.scene = scene = build_scene(sc)
        path = str(scene.robot_file)
        try:
            robot = mc.RobotModel.from_file(path)
        except (ValueError, OSError, RuntimeError) as e:
            raise ScenarioError(sc.path, "robot.model", f"cannot load {path}: {e}") from None
        _check_names(sc, scene, robot)
        if robot.nv != scene.nv or robot.floating_base != scene.floating:
            raise ScenarioError(sc.path, "robot.model", f"the controller's model has {robot.nv} DOF "
                                f"({'floating' if robot.floating_base else 'fixed'} base), MuJoCo's {scene.nv} "
                                f"({'floating' if scene.floating else 'fixed'} base)")
        if sc.robot.inertia_scale != 1.0:
            robot = _scaled_robot(path, sc.robot.inertia_scale)
        self.robot = robot
        self.plant = Plant(scene)
        self.n_steps = N = int(round(self.duration / H))
        self.rng = np.random.default_rng(sc.seed)
        self.faults = FaultPlan(sc, scene, N, H)  # the scenario's [[faults]] (simulation/faults.py)
        self.sensing = Sensing(scene, self.plant.data, N, H, self.rng, faults=self.faults)
        self.ctrl = ctrl = mc.Controller(robot)
        self.names = [c.name for c in sc.contacts]
        self.links = [scene.geometry[c.geometry].link for c in sc.contacts]
        self.fcs = []
        for i, c in enumerate(sc.contacts):
            try:
                pl, n, _ = self.sensing.geometry(i)
                ctrl.add_point_contact(c.name, self.links[i], pl, n)
                if c.controller == "pi":
                    fc = make_pi(design_pi(c.model_stiffness, H, settling_time=c.settling_time))
                else:
                    d = design_aob(c.settling_time, c.model_stiffness, H)
                    kw = dict(window=c.window)
                    if c.observer_q is not None:
                        kw["Q"] = c.observer_q
                    if c.observer_design == "noise_aware":  # Q from the noise the sensor has (aob.md sec. 9)
                        R = c.fixed_variance if c.variance_estimate == "fixed" else sc.sensors[c.sensor].noise_variance
                        kw["Q"] = noise_aware_q(d, R=R, ripple_per_sigma=c.ripple_per_sigma,
                                                rejection_time=c.rejection_time).Q
                    if c.variance_estimate == "fixed":
                        kw.update(fixed_R=True, R_init=c.fixed_variance)
                    elif c.variance_estimate == "readings":
                        kw["variance"] = "readings"
                    if c.observer_edge_q is not None:  # command-aware q_p (aob.md sec. 11)
                        kw["q_p_edge"] = c.observer_edge_q
                        if c.observer_edge_time is not None:
                            kw["edge_time"] = c.observer_edge_time
                    if c.observer_velocity_variance is not None:  # velocity-aided observer (aob.md sec. 12)
                        kw["velocity_variance"] = c.observer_velocity_variance
                        if c.observer_velocity_stiffness == "estimated":  # its k_s from the estimate (sec. 13)
                            kw["velocity_stiffness"] = True
                    if c.stiffness_estimation:
                        kw["stiffness_estimation"] = (True if c.stiffness_range is None else
                                                      {"k_min": c.stiffness_range[0], "k_max": c.stiffness_range[1]})
                    fc = (make_aob if c.controller == "aob" else make_state_feedback)(d, **kw)
                ctrl.set_force_controller(c.name, 0, fc)
            except ValueError as e:  # invalid set-up from the scenario's values: a user error
                raise ScenarioError(sc.path, f"contacts[{i}]", f"cannot build contact {c.name!r}: {e}") from None
            self.fcs.append(fc)
        self._apply_safety()
        self.friction_estimate = self._compensate_joint_friction()
        self._compensate_tangential_friction()
        q0, _ = self.plant.controller_state()  # Pinocchio's coordinates (a free flyer: [p, qx qy qz qw, joints])
        self._add_supports(q0)
        self.task_x0, self.task_rows, self._task_geo = {}, [], {}
        for i, t in enumerate(sc.tasks):
            try:
                self._add_task(t, q0)
            except ValueError as e:
                raise ScenarioError(sc.path, f"tasks[{i}]", f"cannot build task {t.name!r}: {e}") from None
        try:
            ctrl.set_posture(q0, sc.posture.kp, sc.posture.kd)
        except ValueError as e:
            raise ScenarioError(sc.path, "posture", str(e)) from None

    # ------------------------------------------------------------ issue 10: life cycles, torque limits
    def _apply_safety(self):
        """The contacts' life cycles (scenario CONTACT keys: the controller's set_contact_lifecycle,
        its noise variance the sensor's) and the controller's torque limits (robot.torque_limits)."""
        sc, ctrl = self.sc, self.ctrl
        for i, c in enumerate(sc.contacts):
            if not c.lifecycle:
                continue
            var = c.lifecycle_noise_variance
            if var is None:
                var = sc.sensors[c.sensor].noise_variance or mc.ContactLifecycle().noise_variance
            try:
                ctrl.set_contact_lifecycle(c.name, period=self.h, noise_variance=var,
                                           reapproach_speed=c.approach_speed if c.reapproach else 0.0,
                                           **{k: getattr(c, k) for k in LIFECYCLE_PARAMS})
            except ValueError as e:
                raise ScenarioError(sc.path, f"contacts[{i}]", str(e)) from None
        lim = sc.robot.torque_limits
        if lim == "model":
            ctrl.use_model_torque_limits()
        elif lim == "none":
            ctrl.set_torque_limits(np.full(self.robot.na, np.inf))
        else:
            try:
                ctrl.set_torque_limits(lim)
            except ValueError as e:
                raise ScenarioError(sc.path, "robot.torque_limits", f"{e} (the robot has {self.robot.na} actuated "
                                    "joints)") from None

    def _safety_meta(self) -> dict:
        """Per run: the controller's torque limits (inf: none) and each contact's touch threshold
        (NaN: no life cycle)."""
        thr = [self.ctrl.contact_lifecycle(n).touch_threshold if c.lifecycle else np.nan
               for n, c in zip(self.names, self.sc.contacts)]
        lim = np.asarray(self.ctrl.torque_limits, float).reshape(-1)
        if lim.size == 0:
            lim = np.full(self.robot.na, np.inf)
        frac = [self.ctrl.contact_lifecycle(n).loss_fraction if c.lifecycle else np.nan
                for n, c in zip(self.names, self.sc.contacts)]
        return {"torque_limits": lim, "touch_threshold": np.array(thr, float), "loss_fraction": np.array(frac, float)}

    def _schedule_lifecycles(self, loop):
        """Each managed contact's approach / release cycles (its re-approach after a held loss and the
        posture's return after its release are the controller's life cycle: reapproach_speed, return_time)."""
        H = self.h
        for c in self.sc.contacts:
            if c.lifecycle:
                k_rel = -1 if c.release_at is None else int(round(c.release_at / H))
                loop.set_lifecycle_schedule(c.name, int(round(c.approach_at / H)), c.approach_speed, k_rel)

    def _root_body(self) -> int:
        """MuJoCo id of the robot's root body (the child of the world its first joint hangs from)."""
        m = self.plant.model
        b = int(m.jnt_bodyid[0]) if m.njnt else 1
        while m.body_parentid[b] != 0:
            b = int(m.body_parentid[b])
        return b

    def _com(self) -> np.ndarray:
        """The robot's centre of mass now (MuJoCo, world; the plant's state is forwarded)."""
        return self.plant.data.subtree_com[self._root_body()].copy()

    def _add_supports(self, q0):
        """The scenario's [[supports]] at the scene's support frames (the geometry's face / point
        on the object at the start pose); a floating base needs them and they must restrain it."""
        sc, ctrl = self.sc, self.ctrl
        if self.scene.floating and not self.scene.supports:
            raise ScenarioError(sc.path, "supports", "a floating-base robot needs [[supports]] (e.g. its soles on "
                                "the floor): its base is not actuated")
        for i, s in enumerate(self.scene.supports):
            try:
                if s.kind == "plane":
                    ctrl.add_plane_support(s.name, s.link, s.point, s.rotation, mu=s.mu, half_size=s.half_sizes,
                                           f_min=s.f_min)
                else:
                    ctrl.add_point_support(s.name, s.link, s.point, s.rotation, mu=s.mu, f_min=s.f_min)
            except ValueError as e:
                raise ScenarioError(sc.path, f"supports[{i}]", f"cannot add support {s.name!r}: {e}") from None
        if self.scene.supports:
            try:
                ctrl.check_supports(q0)
            except ValueError as e:
                raise ScenarioError(sc.path, "supports", str(e)) from None

    def _add_task(self, t, q0):
        ctrl, robot = self.ctrl, self.robot
        if t.type == "orientation":
            ctrl.add_orientation_task(t.name, t.link, t.kp, t.kd)
            R0 = self.plant.body_pose(t.link)[1]
            ctrl.set_orientation_reference(t.name, R0)
            self.task_x0[t.name] = R0
            self.task_rows.append(3)
            self._task_geo[t.name] = (t.link, None, None)
        elif t.type == "com":
            axes = np.asarray(t.axes, float)
            axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
            ctrl.add_com_task(t.name, axes, t.kp, t.kd)
            self.task_x0[t.name] = axes @ self._com()
            ctrl.set_task_reference(t.name, self.task_x0[t.name])
            self.task_rows.append(len(axes))
            self._task_geo[t.name] = (None, None, axes)
        elif t.type == "joint":
            ctrl.add_joint_task(t.name, [t.joint], t.kp, t.kd)
            j = list(robot.joint_names).index(t.joint) + (7 if robot.floating_base else 0)  # q / qpos index
            self.task_x0[t.name] = np.array([q0[j]])
            self.task_rows.append(1)
            self._task_geo[t.name] = (None, j, None)
        else:
            if t.contact is not None:  # a point task on a contact point (the forearm contact along Z3)
                i = self.names.index(t.contact)
                link, point = self.links[i], self.sensing.geometry(i)[0]
            else:
                link, point = t.link, np.asarray(t.point, float)
            axes = np.asarray(t.axes, float)
            axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
            ctrl.add_point_task(t.name, link, point, axes, t.kp, t.kd)
            pw = cg.to_world(point, self.plant.body_pose(link))
            self.task_x0[t.name] = axes @ pw
            ctrl.set_task_reference(t.name, self.task_x0[t.name])
            self.task_rows.append(len(axes))
            self._task_geo[t.name] = (link, point, axes)

    # ------------------------------------------------------------------ loop
    def closed_loop(self):
        """The closed loop of a run, not started: ``(loop, log)``, the C++ ClosedLoop
        (:mod:`multicontact._core.simulation`: the plant's and the sensing's C++ objects, the
        controller) and the preallocated log arrays it writes row k of in ``loop.run(k0, k1)``.

        The commands are sampled for the whole run up front (Command.sample, the same
        numbers); a motion task's reference is sent only when it changes (the controller keeps
        it)."""
        sc, plant, ctrl, sensing = self.sc, self.plant, self.ctrl, self.sensing
        H, N = self.h, self.n_steps
        nq, nv, na = self.robot.nq, self.robot.nv, plant.na  # q, qd logged in the controller's coordinates
        m = len(self.names)
        task_rows = self.task_rows
        K = int(sum(task_rows))
        ns = len(self.scene.supports)
        L = {k: np.zeros((N,) + s) for k, s in dict(
            com=(3,), support_normal_force=(ns,), support_friction=(ns,), support_cop=(ns, 2), support_pos=(ns, 3),
            support_z=(ns, 3), support_wrench_true=(ns, 6), t=(), q=(nq,), qd=(nv,), tau=(na,), f_desired=(m,), f_measured=(m,), f_true=(m,), f_hat=(m,),
            R=(m,), active_state=(m,), contact_point=(m, 3), normal=(m, 3), task_ref=(K,), task_actual=(K,),
            task_error=(K,), moving=(), status=(), ncontacts=(m,), slip_speed=(m,), sensing_variance=(m,),
            surface_pos=(m, 3), contact_point_link=(m, 3), q_input=(nq,), qd_input=(nv,), tau_applied=(na,),
            t_servo=(), fault_active=(len(self.faults.names),), f_measured_clean=(m,), f_tangential=(m, 3),
            f_tangential_true=(m, 3), contact_phase=(m,), f_desired_applied=(m,), torque_scaling=(3,),
            design_stiffness=(m,)).items()}
        mj_m = plant.model
        # commands sampled for the whole run (exactly the values of Command.__call__ at t = k H)
        tt = np.arange(N) * H
        L["t"][:] = tt
        for i, c in enumerate(sc.contacts):
            L["f_desired"][:, i] = c.command.sample(tt)[0]
        moving = np.zeros(N, bool)
        # the C++ servo loop (cpp/simulation/closed_loop.cpp) on this plant, sensing and controller,
        # writing into the log arrays; task references (N, rows) sent when they change
        loop = _sim.ClosedLoop(ctrl, plant.cpp, sensing.cpp, self.names, N)
        self.faults.apply(plant, loop)  # surfaces and torque limits in the plant; encoders, jitter in the loop
        self._schedule_lifecycles(loop)
        for s in self.scene.supports:
            loop.add_support(s.name, int(mj_m.body(s.link).id), int(mj_m.geom(self.scene.geometry[s.geometry].geom).id),
                             tuple(float(x) for x in s.point), np.asarray(s.rotation, float).reshape(-1).tolist())
        for key in loop.log_names:
            loop.set_log(key, L[key])
        r = 0
        for t_, nr in zip(sc.tasks, task_rows):
            if t_.type == "orientation":
                R_d = np.asarray(self.task_x0[t_.name], float)
                loop.add_orientation_task(r, int(mj_m.body(self._task_geo[t_.name][0]).id), R_d.reshape(-1).tolist())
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
                    loop.add_joint_task(t_.name, r, self._task_geo[t_.name][1], X, XD, XA, chg)
                elif t_.type == "com":
                    axes = self._task_geo[t_.name][2]
                    loop.add_com_task(t_.name, r, self._root_body(), [tuple(a) for a in axes.tolist()], X, XD, XA, chg)
                else:
                    link, point, axes = self._task_geo[t_.name]
                    loop.add_point_task(t_.name, r, int(mj_m.body(link).id), tuple(float(x) for x in point),
                                        [tuple(a) for a in axes.tolist()], X, XD, XA, chg)
            r += nr
        L["moving"][:] = moving
        return loop, L

    def _compensate_joint_friction(self):
        """[compensation] joint_friction = "identify": run the identification segment
        (multicontact.friction_id) and hand the controller what it measured; "stated": the robot
        file's own friction (friction_id.stated_friction)."""
        sc = self.sc
        if sc.compensation.joint_friction == "off":
            return None
        from multicontact.friction_id import identify, stated_friction
        try:
            stated = sc.compensation.joint_friction == "stated"
            est = stated_friction(sc, robot=self.robot, scene=self.scene) if stated else identify(sc, robot=self.robot)
            self.ctrl.set_joint_friction(_joint_friction_model(sc, est))
        except ValueError as e:
            raise ScenarioError(sc.path, "compensation.joint_friction", str(e)) from None
        return est

    def _compensate_tangential_friction(self):
        """[compensation] tangential_friction: J_p^T f_t at the contacts whose sensor extracts the
        tangential force (the closed loop feeds it every cycle)."""
        sc = self.sc
        cp = sc.compensation
        if cp.tangential_friction == "off":
            return
        if not any(sc.sensors[c.sensor].contact_forces == "extraction" for c in sc.contacts):
            raise ScenarioError(sc.path, "compensation.tangential_friction",
                                "needs a measured tangential force: no contact's sensor has "
                                "contact_forces = \"extraction\"")
        kw = {k: getattr(cp, f"tangential_friction_{k}") for k in ("fraction", "v_s")
              if getattr(cp, f"tangential_friction_{k}") is not None}
        try:
            self.ctrl.set_tangential_friction(mc._core.TangentialFrictionModel(source=cp.tangential_friction, **kw))
        except ValueError as e:
            raise ScenarioError(sc.path, "compensation.tangential_friction", str(e)) from None

    def run(self, progress: bool = False) -> RunResult:
        """Run the closed loop (:meth:`closed_loop`) in C++, in chunks with the GIL released and
        the progress bar in between; raises :class:`SimulationDiverged` if the state or the
        torque stops being finite or MuJoCo resets the state (the log up to there is attached to
        the error)."""
        sc, H, N = self.sc, self.h, self.n_steps
        wall0 = time.perf_counter()
        loop, L = self.closed_loop()
        tick = max(1, N // 50)
        tty = sys.stderr.isatty()  # a bar redrawn in place on a terminal, plain lines into a file
        k0 = 0
        while k0 < N:
            k1 = min(N, k0 + tick)
            k, why = loop.run(k0, k1)
            if why:
                if progress and tty:
                    sys.stderr.write("\n")
                if why == 1:
                    e = SimulationDiverged(k * H, k)
                else:  # MuJoCo found a non-finite / huge number in its state and RESET it itself
                    bad = {2: "qpos", 3: "qvel", 4: "qacc"}[why]
                    e = SimulationDiverged(k * H + H, k + 1, f"MuJoCo reported an unstable simulation (bad {bad})")
                e.log = {key: v[:k] for key, v in L.items()}
                raise e
            k0 = k1
            if progress:
                frac = k1 / N
                if tty:
                    bar = "#" * int(40 * frac)
                    sys.stderr.write(f"\r{sc.name} [{bar:<40}] {100 * frac:5.1f}%  t = {k1 * H:6.2f} s")
                elif int(10 * frac) > int(10 * (k1 - tick) / N) or k1 == N:  # a file: a line every 10 %
                    sys.stderr.write(f"{sc.name}: {100 * frac:5.1f} %  t = {k1 * H:6.2f} s\n")
                sys.stderr.flush()
        wall = time.perf_counter() - wall0
        if progress and tty:
            sys.stderr.write("\n")
        L["contact_names"] = np.array(self.names)
        L["support_names"] = np.array([s.name for s in self.scene.supports], dtype=str)
        L["support_half_sizes"] = np.array([s.half_sizes for s in self.scene.supports], float).reshape(-1, 2)
        L["support_mu"] = np.array([s.mu for s in self.scene.supports], float)
        L["task_names"] = np.array([f"{t.name}[{j}]" for t, nr in zip(sc.tasks, self.task_rows) for j in range(nr)])
        L["designed_settling_time"] = np.array([c.settling_time for c in sc.contacts])
        L["noise_variance"] = np.array([sc.sensors[c.sensor].noise_variance for c in sc.contacts])
        L["sliding_variance"] = np.array([sc.sensors[c.sensor].sliding_variance for c in sc.contacts])
        L["sliding_speed_ref"] = np.array([sc.sensors[c.sensor].sliding_speed_ref for c in sc.contacts])
        L["fault_names"] = np.array(self.faults.names, dtype=str)
        L["fault_kinds"] = np.array(self.faults.kinds, dtype=str)
        L["fault_windows"] = np.array(self.faults.times, float).reshape(-1, 2)
        L.update(self._safety_meta())
        return RunResult(sc, L, wall, N * H)


def _joint_friction_model(sc: Scenario, est):
    """The controller's JointFrictionModel from an identification (the scenario's keys, the C++
    defaults for those it does not give)."""
    cp = sc.compensation
    kw = {k: getattr(cp, f"joint_friction_{k}") for k in ("fraction", "v_s", "a_s", "edge_fraction", "edge_time")
          if getattr(cp, f"joint_friction_{k}") is not None}
    return mc._core.JointFrictionModel(coulomb=est.coulomb, viscous=est.viscous, h=sc.timing.control_dt, **kw)


class SimulationDiverged(RuntimeError):
    """The closed loop blew up (non-finite state or torque, or MuJoCo reset its state): a failed
    experiment."""

    def __init__(self, t: float, k: int, why: str = "non-finite state or torque"):
        self.t, self.k, self.log = t, k, None
        super().__init__(f"simulation diverged at t = {t:.3f} s (step {k}): {why}")


def run_scenario(sc: Scenario, duration: float | None = None, progress: bool = False) -> RunResult:
    return Experiment(sc, duration).run(progress=progress)

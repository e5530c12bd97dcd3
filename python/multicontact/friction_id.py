"""Joint friction identification for the controller's compensation (issue "Fidelity", item 2).

The plant keeps its friction; the controller only gets what an identification segment measures,
as one would on a real robot: every actuated joint tracks a slow sinusoid of its own period
(joint tasks, PD with feed-forward, no contacts: the scenario's robot, start pose and timing,
its objects removed), and per servo interval [t_k, t_k+1] the torque the motors applied
(computed ``delay_steps`` periods earlier) is compared with the controller's rigid-body model:

    r_k = tau_applied - (A(q) q_ddot + b(q, q_dot) + g(q)),   q_ddot = (q_dot_k+1 - q_dot_k) / h,

at the interval's midpoint state. r is what the joints' friction took; per joint a Coulomb
level and a viscous coefficient are fitted, r_j = Fc_j sign(q_dot_j) + B_j q_dot_j, by
non-negative least squares over the samples that move (|q_dot_j| >= ``min_speed``; near rest
stiction takes any value up to Fc, so those samples say nothing about it).

    python -m multicontact.friction_id [SCENARIO]    prints the estimate against the robot file's
"""
from __future__ import annotations

import copy
import sys
from dataclasses import dataclass

import numpy as np

#: identification segment: sinusoid amplitude [rad or m], periods 2.0 + 0.37 j [s], duration [s]
AMPLITUDE = 0.2
DURATION = 8.0
#: samples slower than this are left out of the fit [rad/s or m/s]
MIN_SPEED = 0.05
#: joint tasks of the segment (wn = 50 rad/s, critically damped)
KP, KD = 2500.0, 100.0


@dataclass
class JointFrictionEstimate:
    joints: list          # actuated joint names
    coulomb: np.ndarray   # Fc per joint [N m]
    viscous: np.ndarray   # B per joint [N m s/rad]
    residual_rms: np.ndarray  # rms of r - fit over the samples used [N m]
    samples: np.ndarray   # samples used per joint


def identification_dict(data: dict, joints: list, amplitude: float = AMPLITUDE,
                        duration: float = DURATION) -> dict:
    """The identification segment of a scenario (its TOML dict): the same robot, start pose,
    plant friction and timing; no objects, sensors, contacts or supports; one joint task per
    joint in ``joints`` (the actuated ones) on a sinusoid about its start value, periods
    2.0 + 0.37 i s so that no two joints move in step."""
    d = copy.deepcopy(data)
    for k in ("geometry", "objects", "sensors", "contacts", "supports", "posture", "tasks", "faults",
              "compensation", "force_controller"):
        d.pop(k, None)
    d["duration"] = float(duration)
    d["name"] = f"{d.get('name', 'scenario')}_friction_id"
    d["tasks"] = [{"name": f"friction_id_{n}", "type": "joint", "joint": n, "kp": KP, "kd": KD,
                   "command": {"type": "sinusoid", "amplitude": float(amplitude), "period": 2.0 + 0.37 * i,
                               "ramp": 0.5}} for i, n in enumerate(joints)]
    return d


def fit(log: dict, robot, delay_steps: int, min_speed: float = MIN_SPEED) -> JointFrictionEstimate:
    """Fit Coulomb + viscous per actuated joint from a log of the segment (see the module doc)."""
    from scipy.optimize import nnls
    t, q, qd, tau = (np.asarray(log[k], float) for k in ("t", "q", "qd", "tau"))
    h = float(t[1] - t[0])
    n = len(t)
    act = list(robot.actuated_dofs)
    rows = []
    for k in range(max(delay_steps, 1), n - 1):
        tau_applied = tau[k - delay_steps] if delay_steps > 0 else tau[k]
        qm, vm = 0.5 * (q[k] + q[k + 1]), 0.5 * (qd[k] + qd[k + 1])
        A, b, g = robot.dynamics(qm, vm)
        acc = (qd[k + 1] - qd[k]) / h
        full = np.zeros(robot.nv)
        full[act] = tau_applied
        rows.append((vm[act], (full - (A @ acc + b + g))[act]))
    v = np.array([r[0] for r in rows])
    r = np.array([r[1] for r in rows])
    na = v.shape[1]
    Fc, B, rms, used = np.zeros(na), np.zeros(na), np.zeros(na), np.zeros(na, int)
    for j in range(na):
        sel = np.abs(v[:, j]) >= min_speed
        used[j] = int(sel.sum())
        if used[j] < 10:
            continue
        X = np.column_stack([np.sign(v[sel, j]), v[sel, j]])
        (Fc[j], B[j]), _ = nnls(X, r[sel, j])
        rms[j] = float(np.sqrt(np.mean((X @ [Fc[j], B[j]] - r[sel, j]) ** 2)))
    return JointFrictionEstimate(joints=[f"dof{j}" for j in act], coulomb=Fc, viscous=B, residual_rms=rms, samples=used)


def identify(scenario, robot=None) -> JointFrictionEstimate:
    """Run a scenario's identification segment and fit (scenario: a shipped name, a path, or a
    parsed Scenario; robot: the controller's RobotModel, default: the segment's)."""
    import tomllib

    from multicontact.experiment import Experiment, run_scenario
    from multicontact.scenario import Scenario, load_scenario, parse_scenario
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    data = copy.deepcopy(sc.data) if sc.data is not None else tomllib.loads(open(sc.path).read())
    if robot is None:  # the controller's model of the scene (without compensation: no recursion)
        data.pop("compensation", None)
        robot = Experiment(parse_scenario(data, sc.path), duration=sc.timing.control_dt).robot
    if robot.nq != robot.nv or robot.floating_base:
        raise ValueError(f"{sc.name}: friction identification needs a fixed-base robot with nq == nv")
    names = [str(x) for x in robot.joint_names]
    seg = parse_scenario(identification_dict(data, names), sc.path)
    res = run_scenario(seg)
    est = fit(res.log, robot, seg.timing.delay_steps)
    est.joints = names
    return est


def stated_friction(scenario, robot=None, scene=None) -> JointFrictionEstimate:
    """The robot file's own joint friction per actuated joint (MuJoCo's frictionloss as the Coulomb level,
    damping as the viscous coefficient; a URDF's <dynamics friction damping> as MuJoCo imports them), as a
    data sheet states it: without the scenario's plant-only changes (robot.friction_scale, joint_coulomb,
    joint_viscous), which the controller does not know. For [compensation] joint_friction = "stated",
    e.g. on a floating-base robot, which the identification segment cannot move in free space. With
    ``robot`` (the controller's RobotModel) in its joint order; ``scene``: the experiment's, if built."""
    from multicontact.experiment import build_scene
    from multicontact.scenario import Scenario, load_scenario
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    scene = scene if scene is not None else build_scene(sc)
    f, m = scene.robot_file, scene.robot_model  # the file as MuJoCo loads it, before the plant-only changes
    dofs = range(m.nv - scene.na, m.nv)  # the robot's actuated joints: after a free joint's 6, if any
    stated = {str(m.joint(int(m.dof_jntid[k])).name): (float(m.dof_frictionloss[k]), float(m.dof_damping[k]))
              for k in dofs}
    names = list(robot.joint_names) if robot is not None else list(stated)
    missing = [n for n in names if n not in stated]
    if missing:
        raise ValueError(f"{sc.name}: joint_friction = \"stated\": {f.name}'s last {scene.na} joints "
                         f"({', '.join(stated)}) do not include the controller's {', '.join(missing)}")
    n = len(names)
    return JointFrictionEstimate(joints=names, coulomb=np.array([stated[j][0] for j in names]),
                                 viscous=np.array([stated[j][1] for j in names]),
                                 residual_rms=np.zeros(n), samples=np.zeros(n, int))


def plant_friction(scenario) -> tuple[np.ndarray, np.ndarray]:
    """The plant's joint friction per actuated joint (MuJoCo's frictionloss and damping of the scene,
    the scenario's scaling applied): what the identification should find, read here only to print it."""
    from multicontact.scenario import Scenario, load_scenario
    from multicontact.experiment import build_scene
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    scene = build_scene(sc)
    dofs = slice(scene.dof0, scene.dof0 + scene.na)
    return np.array(scene.model.dof_frictionloss[dofs]), np.array(scene.model.dof_damping[dofs])


def main(argv=None) -> int:
    from multicontact._args import Parser
    from multicontact.scenario import ScenarioError
    p = Parser(prog="python -m multicontact.friction_id",
               description="identify a scene's joint friction (its identification segment) and print it beside "
                           "the plant's (the robot file's frictionloss and damping, which the controller never reads)")
    p.add_argument("scenario", nargs="?", default="paper_4_2_static", help="shipped name or scenario file")
    a = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        est = identify(a.scenario)
        fc, b = plant_friction(a.scenario)
    except (ScenarioError, ValueError) as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"joint friction identified from {a.scenario}'s segment ({DURATION:g} s), beside the plant's:")
    print(f"{'joint':>10} {'Fc [N m]':>10} {'plant':>10} {'B [N m s]':>10} {'plant':>10} {'rms [N m]':>10} {'samples':>8}")
    for j, n in enumerate(est.joints):
        print(f"{n:>10} {est.coulomb[j]:10.3f} {fc[j]:10.3f} {est.viscous[j]:10.3f} {b[j]:10.3f} "
              f"{est.residual_rms[j]:10.3f} {est.samples[j]:8d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Closed-loop decoupling with an exact model: the robot's dynamics integrated under the
control law, contact forces from ideal springs along the normals (eq. 3, 14). Each contact's
normal acceleration equals its commanded f_c^* (eq. 13) and each motion task follows f_m^*
(eq. 24), to integration accuracy. The plant side uses Pinocchio's Python ABA, not the core."""
import numpy as np
import pinocchio as pin

import multicontact as mc
from reference import PUMA, Reference

K_SPRING = [6000.0, 6000.0, 3000.0]


def setup():
    robot = mc.load_robot("puma560")
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 5.0)
    # near the paper-like start pose, off its symmetric plane (there, with the tool straight
    # down, joint 4 and the forearm point along Z3 conflict in the contact null space)
    q0 = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
    contacts = [("forearm", "link3", np.array([0.06, 0.20, 0.15]), np.array([-1.0, 0.0, -1.0]) / np.sqrt(2)),
                ("table", "link6", np.array([0.0, 0.0, 0.165]), np.array([0.0, 0.0, -1.0])),
                ("board", "link6", np.array([0.0, -0.135, 0.08]), np.array([0.0, -1.0, 0.0]))]
    for name, link, p, n in contacts:
        ctrl.add_point_contact(name, link, p, n)
    ctrl.add_joint_task("j4", ["joint4"], 400.0, 40.0)
    # as in the paper's 4.2: hold the forearm contact point along the link (Z3 = link3 +y)
    R3, _ = robot.link_pose(q0, "link3")
    ctrl.add_point_task("fa", "link3", [0.06, 0.20, 0.15], [R3[:, 1]], 400.0, 40.0)
    return robot, ctrl, q0, contacts


def test_closed_loop_decoupling():
    robot, ctrl, q0, contacts = setup()
    ref = Reference(PUMA)
    model, data = ref.model, ref.data

    def contact_state(q, v):
        ref._q, ref._v = q, v
        rows = [ref.point_rows(link, p) for _, link, p, _ in contacts]
        pos = np.array([n @ r[2] for (_, _, _, n), r in zip(contacts, rows)])
        return pos, rows

    pos0, _ = contact_state(q0, np.zeros(6))
    anchors = pos0 - np.array([5.0, 5.0, 5.0]) / np.array(K_SPRING)  # 5 N preload

    def spring_forces(q, v):
        pos, _ = contact_state(q, v)
        return np.array(K_SPRING) * (pos - anchors)

    def f_star(t):  # commanded contact accelerations [m/s^2], one per row
        return np.array([0.02 * np.sin(6 * t), -0.03 * np.cos(4 * t), 0.01 * np.sin(9 * t + 1)])

    ctrl.set_task_reference("j4", [0.0])
    R3, _ = robot.link_pose(q0, "link3")
    x_fa = R3[:, 1] @ robot.point_kinematics(q0, np.zeros(6), "link3", np.array([0.06, 0.20, 0.15]))[1]
    ctrl.set_task_reference("fa", [x_fa + 0.01])

    def qdd_closed(t, q, v):
        f = spring_forces(q, v)
        ctrl.compute_torques(q, v, f_star(t), f)  # f_c_hat = true forces: exact model
        tau = ctrl.tau.copy()
        # plant: A qdd + b + g + J_c^T f = tau, with ABA on the contact-free dynamics
        Jc = ctrl.Jc
        return pin.aba(model, data, q, v, tau - Jc.T @ f), tau

    h, T = 1e-3, 0.4
    q, v, t = q0.copy(), np.zeros(6), 0.0
    worst_c, worst_m = 0.0, 0.0
    pos_log, t_log = [], []
    while t < T - 1e-12:
        # check the instantaneous accelerations at the current state
        qdd, _ = qdd_closed(t, q, v)
        _, rows = contact_state(q, v)
        acc_c = np.array([n @ (r[0] @ qdd + r[1]) for (_, _, _, n), r in zip(contacts, rows)])
        worst_c = max(worst_c, np.abs(acc_c - f_star(t)).max())
        acc_m = ctrl.Jm @ qdd + ctrl.Jm_dot_qdot
        worst_m = max(worst_m, np.abs(acc_m - ctrl.f_m_star).max())
        pos_log.append(contact_state(q, v)[0])
        t_log.append(t)
        # RK4
        k1v, _ = qdd_closed(t, q, v); k1q = v
        k2v, _ = qdd_closed(t + h / 2, q + h / 2 * k1q, v + h / 2 * k1v); k2q = v + h / 2 * k1v
        k3v, _ = qdd_closed(t + h / 2, q + h / 2 * k2q, v + h / 2 * k2v); k3q = v + h / 2 * k2v
        k4v, _ = qdd_closed(t + h, q + h * k3q, v + h * k3v); k4q = v + h * k3v
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += h
    assert ctrl.contact_report["regularized"] is False and ctrl.task_report["regularized"] is False
    assert worst_c < 1e-9, worst_c
    assert worst_m < 1e-9, worst_m
    # the contact coordinates are the double integrals of f_c^* (unit-mass systems, eq. 12)
    t_log = np.array(t_log)
    pos_log = np.array(pos_log)
    analytic = np.stack([
        -0.02 / 36 * np.sin(6 * t_log) + 0.02 / 6 * t_log,
        0.03 / 16 * (np.cos(4 * t_log) - 1.0),
        -0.01 / 81 * (np.sin(9 * t_log + 1) - np.sin(1.0)) + 0.01 / 9 * np.cos(1.0) * t_log,
    ], axis=1) + pos_log[0]
    np.testing.assert_allclose(pos_log, analytic, atol=1e-9)
    # the joint-4 task converges as x'' = kp e + kd e' predicts (critically damped here)
    assert abs(q[3]) < 1e-3

"""Rows of J_c equal to earlier ones (duplicated contacts) share the earlier row's solve and
products in projectRows (cpp/src/contact_space.cpp): Lambda_c^-1 and J_c A^-1 (b + g) must
still be the true J_c A^-1 J_c^T and its bias for every row, whatever the order of the
copies (a copy right after its original, after other contacts, a copy of a copy), and the
copies' rows of Lambda_c^-1 equal their originals' bit for bit (so the damped inverse merges
them exactly)."""
import numpy as np
import pytest

import multicontact as mc

Q = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
V = np.array([0.1, -0.2, 0.1, 0.3, 0.0, -0.1])


def add(ctrl, kind, name):
    if kind == "tip":
        ctrl.add_point_contact(name, "link6", [0, 0.02, 0.165], [0, 0, -1])
    elif kind == "line":
        ctrl.add_line_contact(name, "link6", [0.01, 0, 0.15], [1, 0, 0], [0, 1, 0])
    else:
        ctrl.add_point_contact(name, "link3", [0.2, 0, 0.05], [0, 1, 0])


@pytest.mark.parametrize("order", [
    ["tip", "tip", "arm"],                   # copy right after its original
    ["line", "arm", "line"],                 # a copy after another contact
    ["arm", "tip", "arm", "arm", "tip"],     # a copy of a copy
])
def test_copied_rows_are_the_true_inverse_inertia(order):
    robot = mc.load_robot("puma560")
    ctrl = mc.Controller(robot)
    for i, kind in enumerate(order):
        add(ctrl, kind, f"{kind}{i}")
    m = sum(2 if k == "line" else 1 for k in order)
    ctrl.compute_torques(Q, V, np.ones(m), np.full(m, 5.0))
    Jc, A = ctrl.Jc, ctrl.A
    ref = Jc @ np.linalg.solve(A, Jc.T)
    G = ctrl.Lambda_c_inv
    assert np.abs(G - ref).max() <= 1e-10 * np.abs(ref).max()
    # every row equal in J_c has the same row of Lambda_c^-1, bit for bit
    for i in range(m):
        for j in range(i):
            if np.array_equal(Jc[i], Jc[j]):
                assert np.array_equal(G[i], G[j]) and G[i, i] == G[j, j]
    assert ctrl.contact_report["rank"] < m and np.isfinite(ctrl.tau).all()


def test_copied_rows_with_supports_are_the_support_consistent_inverse_inertia():
    """With supports the rows go through the support projection (projectRows' supported
    branch): Lambda_c^-1 must be J_c P J_c^T, P = A^-1 - A^-1 J_s^T (J_s A^-1 J_s^T)^-1 J_s A^-1
    (numpy, from the controller's A and J_s), for a hand contact and its copy."""
    X, Y, Z = np.eye(3)
    robot = mc.RobotModel.from_file(mc.model_path("humanoid31_floating"))
    ctrl = mc.Controller(robot)
    for foot, side in (("left_foot", "left"), ("right_foot", "right")):
        ctrl.add_plane_support(f"{side}_sole", foot, [0.02, 0, -0.1], mu=0.8, half_size=(0.1, 0.05))
    ctrl.add_point_contact("lh", "left_hand", [0, 0, -0.06], X)
    ctrl.add_line_contact("rh", "right_hand", [0, 0, -0.06], -Y, X)
    ctrl.add_point_contact("lh_copy", "left_hand", [0, 0, -0.06], X)
    ctrl.add_line_contact("rh_copy", "right_hand", [0, 0, -0.06], -Y, X)
    rng = np.random.default_rng(3)
    q = robot.neutral() + np.concatenate([np.zeros(7), rng.normal(0, 0.2, robot.nq - 7)])
    v = rng.normal(0, 0.3, robot.nv)
    m = 6
    ctrl.compute_torques(q, v, np.ones(m), np.full(m, 5.0))
    Jc, A, Js = ctrl.Jc, ctrl.A, ctrl.Js
    Ai = np.linalg.inv(A)
    P = Ai - Ai @ Js.T @ np.linalg.solve(Js @ Ai @ Js.T, Js @ Ai)
    ref = Jc @ P @ Jc.T
    G = ctrl.Lambda_c_inv
    assert np.array_equal(Jc[0], Jc[3]) and np.array_equal(Jc[1], Jc[4])
    assert np.abs(G - ref).max() <= 1e-10 * np.abs(ref).max()
    assert ctrl.contact_report["rank"] == 3 and np.isfinite(ctrl.tau).all()

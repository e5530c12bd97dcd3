"""Section 2.4: rank deficiency is detected, reported and handled; torques stay finite."""
import numpy as np
import pytest

import multicontact as mc

Q = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
V = np.array([0.1, -0.2, 0.1, 0.3, 0.0, -0.1])


@pytest.fixture
def robot():
    return mc.load_robot("puma560")


@pytest.mark.parametrize("strategy", ["damped", "drop"])
def test_two_parallel_contacts(robot, strategy):
    """Two point contacts at the same point with the same normal: Lambda_c^-1 is singular."""
    ctrl = mc.Controller(robot, rank_strategy=strategy)
    ctrl.add_point_contact("a", "link6", [0, 0, 0.165], [0, 0, -1])
    ctrl.add_point_contact("b", "link6", [0, 0, 0.165], [0, 0, -1])
    status = ctrl.compute_torques(Q, V, np.array([1.0, 1.0]), np.array([5.0, 5.0]))
    assert status & mc.Status.CONTACT_RANK_DEFICIENT
    rep = ctrl.contact_report
    assert rep["rank"] == 1 and rep["regularized"] and rep["degenerate_rows"] == [1]
    assert np.isfinite(ctrl.tau).all() and np.isfinite(ctrl.Lambda_c).all()
    Jc, A, L = ctrl.Jc, ctrl.A, ctrl.Lambda_c
    if strategy == "drop":
        # row b is removed: Lambda_c and F_c have zeros there, row a is controlled exactly
        assert np.all(L[1] == 0) and np.all(L[:, 1] == 0) and ctrl.F_c[1] == 0.0
        acc = Jc @ np.linalg.solve(A, Jc.T @ (L @ np.array([1.0, 0.0])))
        assert acc[0] == pytest.approx(1.0, rel=1e-9)
    else:
        # damped inverse: the shared direction gets a bounded, compromised force
        e = np.linalg.eigvalsh(L)
        assert e.min() > -1e-9 and e.max() < 1e6 * np.abs(np.linalg.inv(ctrl.Lambda_c_inv[:1, :1])).max()


def test_nearly_parallel_contacts_transition_smoothly(robot):
    """The damped inverse is continuous as two contacts become parallel."""
    ctrl = mc.Controller(robot)
    ctrl.add_point_contact("a", "link6", [0, 0, 0.165], [0, 0, -1])
    ctrl.add_point_contact("b", "link6", [0, 0, 0.165], [0, 0, -1])
    taus = []
    for eps in [1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 0.0]:
        n = np.array([eps, 0, -1.0])
        ctrl.set_contact_geometry("b", [0, 0, 0.165], n / np.linalg.norm(n))
        ctrl.compute_torques(Q, V, np.array([1.0, 1.0]), np.zeros(2))
        taus.append(ctrl.tau.copy())
        assert np.isfinite(ctrl.tau).all()
    norms = [np.linalg.norm(t) for t in taus]
    assert max(norms) < 1e3 * norms[0]  # bounded through the singularity


def test_one_dof_link_accepts_only_one_row(robot):
    ctrl = mc.Controller(robot)
    ctrl.add_point_contact("a", "link1", [0.1, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="link1.*only 1 joint"):
        ctrl.add_point_contact("b", "link1", [0.0, 0.1, 0], [1, 0, 0])
    # a row on link1 and two on link2 need three joints, link2 has two
    ctrl2 = mc.Controller(robot)
    ctrl2.add_point_contact("a", "link1", [0.1, 0, 0], [0, 0, 1])
    ctrl2.add_point_contact("b", "link2", [0.1, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="link2"):
        ctrl2.add_point_contact("c", "link2", [0.2, 0, 0], [0, 1, 0])


def test_more_rows_than_dof(robot):
    ctrl = mc.Controller(robot)
    ctrl.add_plane_contact("p1", "link6", [0, 0, 0.1], [0, 0, -1], [1, 0, 0], [0, 1, 0])
    ctrl.add_plane_contact("p2", "link6", [0, 0.1, 0.1], [0, -1, 0], [1, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="7 rows.*6 degrees of freedom"):
        ctrl.add_point_contact("x", "link6", [0, 0, 0], [1, 0, 0])
    # re-activating a contact is checked the same way
    ctrl.set_contact_active("p2", False)
    ctrl.add_point_contact("x", "link6", [0, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="degrees of freedom"):
        ctrl.set_contact_active("p2", True)


def test_singular_arm_pose_for_a_motion_task(robot):
    """Wrist singularity (q5 = 0: joints 4 and 6 aligned): the orientation task's
    Lambda_mc^-1 is singular. Reported, regularised, finite torques; the contact stays exact."""
    ctrl = mc.Controller(robot)
    ctrl.add_point_contact("table", "link6", [0, 0, 0.165], [0, 0, -1])
    ctrl.add_orientation_task("ori", "link6", 100.0, 20.0)
    ctrl.add_point_task("wrist", "link6", [0, 0, 0], np.eye(3)[:2], 100.0, 20.0)
    q = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
    status = ctrl.compute_torques(q, V, np.array([0.5]), np.array([5.0]))
    assert status & mc.Status.TASK_RANK_DEFICIENT
    assert ctrl.task_report["rank"] < ctrl.task_report["rows"]
    assert ctrl.task_report["condition"] > 1e8
    assert np.isfinite(ctrl.tau).all()
    # the null-space projection still protects the contact
    acc = ctrl.Jc @ np.linalg.solve(ctrl.A, ctrl.tau - ctrl.h) + ctrl.Jc_dot_qdot
    f_hat = np.array([5.0])
    acc_expected = np.array([0.5]) + ctrl.Jc @ np.linalg.solve(ctrl.A, ctrl.Jc.T @ f_hat)
    np.testing.assert_allclose(acc, acc_expected, rtol=1e-8, atol=1e-8)


def test_contact_at_a_pose_where_the_link_cannot_move_along_its_normal(robot):
    """Joint 1 turns about world z: a point on link1 cannot move along z, so a contact row
    with that normal is a zero row. Reported as rank deficient, finite torque."""
    ctrl = mc.Controller(robot)
    ctrl.add_point_contact("a", "link1", [0.1, 0, 0], [0, 0, 1])  # along the joint-1 axis
    status = ctrl.compute_torques(np.zeros(6), np.zeros(6), np.array([1.0]), np.array([0.0]))
    assert status & mc.Status.CONTACT_RANK_DEFICIENT
    assert ctrl.contact_report["rank"] == 0
    assert np.isfinite(ctrl.tau).all()

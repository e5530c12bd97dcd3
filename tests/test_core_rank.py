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
        # row b is removed: Lambda_c has zeros there and F_c is its measured force (still
        # compensated, not controlled); row a is controlled exactly
        assert np.all(L[1] == 0) and np.all(L[:, 1] == 0) and ctrl.F_c[1] == 5.0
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
    assert max(norms) < 10 * norms[0]  # bounded through the singularity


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
    with pytest.raises(ValueError, match=r"the active contacts \[p1 \(3\), p2 \(3\), x \(1\)\] have 7 rows.*6 degrees of freedom"):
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


def elbow_singular_setup(robot, q3):
    """PUMA at the elbow singularity: a contact at the wrist centre pushing along the
    shoulder-wrist line, which the arm cannot move along when it is stretched."""
    q = np.array([0.2, -0.5, q3, 0.3, 0.4, 0.1])
    _, p_w = robot.link_pose(q, "link5")
    _, p_s = robot.link_pose(q, "link2")
    n = (p_w - p_s) / np.linalg.norm(p_w - p_s)
    ctrl = mc.Controller(robot)
    ctrl.set_posture(q, 0.0, 0.0)
    ctrl.add_point_contact("a", "link5", [0, 0, 0], n)
    return ctrl, q


def test_a_row_that_fades_out_is_regularised_not_trusted(robot):
    """A single row whose size goes to zero at a singular pose (no dependent rows at all):
    Lambda_c must stay bounded by max_effective_mass, the status must say so, and the
    torque must go continuously to zero instead of blowing up."""
    from scipy.optimize import minimize_scalar

    def size(q3):
        c, q = elbow_singular_setup(robot, q3)
        c.compute_torques(q, np.zeros(6), np.array([1.0]), np.array([0.0]))
        return c.Lambda_c_inv[0, 0]

    q3s = minimize_scalar(size, bounds=(-2.0, -1.0), method="bounded", options={"xatol": 1e-12}).x
    assert size(q3s) < 1e-12  # really singular there
    taus = []
    for dq in [3e-1, 1e-1, 3e-2, 1e-2, 1e-3, 1e-5, 0.0, -1e-5, -1e-3, -1e-2, -1e-1]:
        c, q = elbow_singular_setup(robot, q3s + dq)
        status = c.compute_torques(q, np.zeros(6), np.array([1.0]), np.array([0.0]))
        assert c.Lambda_c[0, 0] <= 1e4 * (1 + 1e-9)  # max_effective_mass
        assert np.isfinite(c.tau).all() and np.linalg.norm(c.tau) < 1e4
        if abs(dq) <= 1e-2:
            assert status & mc.Status.CONTACT_RANK_DEFICIENT, dq
        taus.append(np.linalg.norm(c.tau - c.tau_posture))  # the contact's part (posture: N^T h)
    assert taus[6] < 1e-6  # at the singularity the row gets no force
    # regular far away: the exact inverse, no flag
    c, q = elbow_singular_setup(robot, q3s + 0.8)
    assert c.compute_torques(q, np.zeros(6), np.array([1.0]), np.array([0.0])) == 0


def test_a_task_row_inside_the_contact_space_is_flagged(robot):
    """A point task whose first axis is the contact's normal at the contact point: that row
    has nothing left in the contact null space. Flagged, bounded, and the contact is still
    decoupled (the null-space projection protects it)."""
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 0.0)
    n = np.array([0.0, 0.0, -1.0])
    ctrl.add_point_contact("table", "link6", [0, 0, 0.165], n)
    ctrl.add_point_task("tip", "link6", [0, 0, 0.165], [n, [1.0, 0.0, 0.0]], 100.0, 20.0)
    ctrl.set_task_reference("tip", [0.05, 0.3])
    status = ctrl.compute_torques(Q, V, np.array([0.5]), np.array([5.0]))
    assert status & mc.Status.TASK_RANK_DEFICIENT
    assert ctrl.task_report["degenerate_rows"] == [0] and ctrl.task_report["rank"] == 1
    assert np.abs(ctrl.Lambda_mc).max() <= 1e4 * (1 + 1e-9)
    assert np.isfinite(ctrl.tau).all()
    acc = ctrl.Jc @ np.linalg.solve(ctrl.A, ctrl.tau - ctrl.h) + ctrl.Jc_dot_qdot
    expected = np.array([0.5]) + ctrl.Jc @ np.linalg.solve(ctrl.A, ctrl.Jc.T @ np.array([5.0]))
    np.testing.assert_allclose(acc, expected, rtol=1e-8, atol=1e-8)


def test_damped_inverse_is_continuous_through_the_tolerance(robot):
    """Two contacts turning parallel: the torque is a continuous function of the angle, also
    where the damping switches on (decided on eigenvalues, not on a pivot): refining the
    sweep 4x shrinks the largest step about 4x (a jump would not shrink)."""
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 0.0)
    ctrl.add_point_contact("a", "link6", [0, 0, 0.165], [0, 0, -1])
    ctrl.add_point_contact("b", "link6", [0, 0, 0.165], [0, 0, -1])

    def sweep(n):
        taus, flags = [], []
        for th in np.linspace(0.2, 0.0, n):
            ctrl.set_contact_geometry("b", [0, 0, 0.165], [np.sin(th), 0, -np.cos(th)])
            st = ctrl.compute_torques(Q, V, np.array([1.0, 1.0]), np.zeros(2))
            flags.append(bool(st & mc.Status.CONTACT_RANK_DEFICIENT))
            assert np.abs(ctrl.Lambda_c).max() <= 1e4 * (1 + 1e-9)  # max_effective_mass
            taus.append(ctrl.tau.copy())
        return np.linalg.norm(np.diff(np.array(taus), axis=0), axis=1).max(), flags

    coarse, flags = sweep(201)
    fine, _ = sweep(801)
    assert not flags[0] and flags[-1]  # the damping does switch on in the sweep
    assert fine < 0.4 * coarse, (fine, coarse)


def test_row_capacity_limits(robot):
    with pytest.raises(ValueError, match="max_task_rows must be at most 64"):
        mc.Controller(robot, max_task_rows=100)
    with pytest.raises(ValueError, match="max_effective_mass"):
        mc.Controller(robot, max_effective_mass=0.0)


def test_max_effective_inertia_bounds_joint_rows_and_only_them(robot):
    """max_effective_inertia (1e3 kg m^2 by default) bounds Lambda along joint / moment / orientation
    rows, max_effective_mass along point rows: a joint-1 task (its effective inertia 3.67 kg m^2 here)
    is exact under the default, flagged and bounded below it, continuously (Lambda shrinks with the
    bound, no jump), and the bound does not touch a point task's row."""
    def lam(task, **opt):
        c = mc.Controller(robot, **opt)
        c.set_posture(Q, 0.0, 0.0)
        if task == "joint":
            c.add_joint_task("t", [robot.joint_names[0]], [100.0], [20.0])
        else:
            c.add_point_task("t", "link6", [0, 0, 0.165], np.eye(3)[:1], [100.0], [20.0])
        c.set_task_reference("t", [0.2])
        st = c.compute_torques(Q, np.zeros(6), np.zeros(0), np.zeros(0))
        return c.Lambda_mc[0, 0], bool(st & mc.Status.TASK_RANK_DEFICIENT)

    exact, flagged = lam("joint")
    assert not flagged and 1.0 < exact < 1e3
    prev = exact
    for bound in [exact * 1.01, exact * 0.99, 2.0, 0.5]:
        val, flagged = lam("joint", max_effective_inertia=bound)
        assert val <= bound * (1 + 1e-9) and flagged == (bound < exact), (bound, val, flagged)
        assert val <= prev * (1 + 1e-9)
        prev = val
    assert lam("joint", max_effective_inertia=exact * 0.99)[0] > 0.97 * exact  # no jump at the bound
    point, _ = lam("point")
    assert lam("point", max_effective_inertia=0.01) == (point, False)
    val, flagged = lam("point", max_effective_mass=point / 2)
    assert flagged and val <= point / 2
    with pytest.raises(ValueError, match="max_effective_inertia"):
        mc.Controller(robot, max_effective_inertia=-1.0)


def test_contacts_on_branches_that_share_no_joint_are_damped_block_by_block():
    """On a fixed-base tree, contact rows on branches that share no joint have exact zeros between
    them in Lambda_c^-1 (the tree's solves touch only a row's own branch), which is what lets the
    damped inverse run block by block (linalg.hpp); with half the rows nearly degenerate (copies
    1 um away: not merged) Lambda_c is the damped inverse of the whole matrix (numpy: scaled as the
    header says, eigh, 1 / e above the tolerance and e / t^2 below)."""
    robot = mc.load_robot("humanoid31")
    ctrl = mc.Controller(robot)
    contacts = [("lf", "left_foot", [0.02, 0, -0.1], [0, 0, -1.0]), ("rf", "right_foot", [0.02, 0, -0.1], [0, 0, -1.0]),
                ("lh", "left_hand", [0, 0, -0.06], [1.0, 0, 0]), ("rh", "right_hand", [0, 0, -0.06], [0, -1.0, 0])]
    for name, link, p, n in contacts:  # rows in this order: lf, lf copy, rf, rf copy, lh, lh copy, rh, rh copy
        ctrl.add_point_contact(name, link, p, n)
        ctrl.add_point_contact(name + "_copy", link, np.array(p) + 1e-6, n)
    rng = np.random.default_rng(3)
    t, max_mass, eps = 1e-4, 1e4, np.finfo(float).eps  # the default RankOptions
    for _ in range(5):
        q, v = rng.normal(0, 0.3, robot.nq), rng.normal(0, 0.5, robot.nv)
        status = ctrl.compute_torques(q, v, rng.normal(0, 1, 8), rng.normal(5, 1, 8))
        assert status & mc.Status.CONTACT_RANK_DEFICIENT
        M = ctrl.Lambda_c_inv
        assert np.all(M[0:2, 2:] == 0.0) and np.all(M[2:4, 4:] == 0.0)  # each foot its own block
        assert np.all(M[4:6, 6:8] != 0.0)  # the hands share the torso: one block
        s = 1.0 / np.sqrt(np.maximum(np.diag(M), 1.0 / (t * max_mass)))
        C = s[:, None] * M * s[None, :]
        e, V = np.linalg.eigh(0.5 * (C + C.T))
        f = np.where(e >= t, 1.0 / np.where(e >= t, e, 1.0), np.maximum(e, 0.0) / t**2)
        G_ref = (V * f) @ V.T
        G = ctrl.Lambda_c / (s[:, None] * s[None, :])
        bound = 1e-10 * np.abs(G_ref).max() + 64 * eps * np.linalg.norm(C) / t**2
        assert np.abs(G - G_ref).max() <= bound, (np.abs(G - G_ref).max(), bound)

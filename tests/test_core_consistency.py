"""Dynamic consistency (eq. 8, 16-25): torques in the contact null space produce no
contact-space acceleration, the posture term disturbs neither contacts nor tasks, and the
contact rows are decoupled (eq. 12-13)."""
import numpy as np
import pytest

from core_cases import make, random_state


def accelerations(ctrl, tau):
    """Joint acceleration caused by a torque alone: A^-1 tau (velocity terms aside)."""
    return np.linalg.solve(ctrl.A, tau)


@pytest.mark.parametrize("rows", [1, 2, 3, 4, 5, 6])
def test_null_space_torques_do_not_reach_the_contacts(rows):
    rng = np.random.default_rng(rows)
    robot, ctrl, _, _ = make(rows, 0, rng)
    for _ in range(5):
        q, v = random_state(rng, robot)
        ctrl.compute_torques(q, v, np.zeros(rows), np.zeros(rows))
        if ctrl.contact_report["regularized"]:
            continue
        Jc, A, NcT = ctrl.Jc, ctrl.A, ctrl.Nc_T
        # J_c A^-1 N_c^T = 0, on the scale of J_c A^-1
        lhs = Jc @ np.linalg.solve(A, NcT)
        assert np.abs(lhs).max() < 1e-10 * np.abs(Jc @ np.linalg.inv(A)).max()
        # and for arbitrary torques pushed through N_c^T
        tau0 = rng.normal(0, 10, robot.nv)
        assert np.abs(Jc @ accelerations(ctrl, NcT @ tau0)).max() < 1e-10 * np.abs(Jc @ accelerations(ctrl, tau0)).max()


def test_contact_rows_are_decoupled():
    """Lambda_c f* through J_c^T gives each row exactly its own commanded acceleration."""
    rng = np.random.default_rng(11)
    robot, ctrl, _, _ = make(3, 0, rng)
    q, v = random_state(rng, robot)
    ctrl.compute_torques(q, v, np.zeros(3), np.zeros(3))
    Jc, A, Lc = ctrl.Jc, ctrl.A, ctrl.Lambda_c
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1.0
        acc = Jc @ np.linalg.solve(A, Jc.T @ (Lc @ e))
        np.testing.assert_allclose(acc, e, atol=1e-10)


@pytest.mark.parametrize("rows,task_rows", [(2, 2), (3, 2), (1, 4), (0, 3)])
def test_posture_term_disturbs_neither_contacts_nor_tasks(rows, task_rows):
    rng = np.random.default_rng(40 + rows)
    robot, ctrl, _, _ = make(rows, task_rows, rng, posture=(25.0, 10.0))
    q, v = random_state(rng, robot)
    ctrl.compute_torques(q, v, np.zeros(rows), np.zeros(rows))
    tp = ctrl.tau_posture
    assert np.linalg.norm(tp) > 1e-3  # the term is really there
    qdd = accelerations(ctrl, tp)
    if rows:
        assert np.abs(ctrl.Jc @ qdd).max() < 1e-10 * np.abs(qdd).max()
    assert np.abs(ctrl.Jm @ qdd).max() < 1e-10 * np.abs(qdd).max()
    # and it does act on the remaining freedom
    assert np.abs(qdd).max() > 1e-6

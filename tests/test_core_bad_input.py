"""Bad input gets a clear error that names the problem; per-cycle faults are statuses and
never NaN torques."""
import numpy as np
import pytest

import multicontact as mc

Q = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])


@pytest.fixture
def ctrl():
    c = mc.Controller(mc.load_robot("puma560"))
    c.add_point_contact("table", "link6", [0, 0, 0.165], [0, 0, -1])
    return c


def test_unknown_names(ctrl):
    with pytest.raises(ValueError, match="unknown link 'link9'.*known links: .*link6"):
        ctrl.add_point_contact("x", "link9", [0, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="unknown joint 'joint7'"):
        ctrl.add_joint_task("j", ["joint7"], 1.0, 1.0)
    with pytest.raises(ValueError, match="unknown contact 'nope'"):
        ctrl.set_contact_active("nope", False)
    with pytest.raises(ValueError, match="unknown motion task 'nope'"):
        ctrl.set_task_reference("nope", [0.0])
    with pytest.raises(FileNotFoundError, match="robot model 'puma561' not found"):
        mc.load_robot("puma561")
    with pytest.raises(ValueError, match="cannot be read"):
        mc.RobotModel.from_file("/nonexistent/robot.urdf")


def test_bad_geometry(ctrl):
    with pytest.raises(ValueError, match="contact 'z': normal is zero"):
        ctrl.add_point_contact("z", "link6", [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="moment axis 1 is not orthogonal to the normal"):
        ctrl.add_line_contact("l", "link6", [0, 0, 0], [0, 0, 1], [0, 0.1, 1])
    with pytest.raises(ValueError, match="moment axis 2 is not orthogonal to moment axis 1"):
        ctrl.add_plane_contact("p", "link6", [0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 1, 0])
    with pytest.raises(ValueError, match="point is not finite"):
        ctrl.add_point_contact("n", "link6", [np.nan, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="normal is zero"):
        ctrl.set_contact_geometry("table", [0, 0, 0.1], [0, 0, 0])
    with pytest.raises(ValueError, match="already exists"):
        ctrl.add_point_contact("table", "link6", [0, 0, 0], [0, 0, 1])


def test_wrong_sizes(ctrl):
    with pytest.raises(ValueError, match="q has 5 values, expected 6"):
        ctrl.compute_torques(Q[:5], np.zeros(6), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match="qdot has 7 values"):
        ctrl.compute_torques(Q, np.zeros(7), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match="f_star has 2 values, expected 1 .one per active contact row"):
        ctrl.compute_torques(Q, np.zeros(6), np.zeros(2), np.zeros(1))
    with pytest.raises(ValueError, match="f_measured has 0 values"):
        ctrl.update(Q, np.zeros(6), np.zeros(0), np.zeros(1))
    ctrl.add_point_task("w", "link6", [0, 0, 0], [[1, 0, 0], [0, 1, 0]], 1.0, 1.0)
    with pytest.raises(ValueError, match="motion task 'w': x_d has 1 values, expected 2"):
        ctrl.set_task_reference("w", [0.1])
    with pytest.raises(ValueError, match="kp needs 1 or 2 values"):
        ctrl.set_task_gains("w", [1.0, 2.0, 3.0], [1.0])
    with pytest.raises(ValueError, match="posture: q has 3 values"):
        ctrl.set_posture([0, 0, 0], 1.0, 1.0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_state_gives_status_and_zero_torque(ctrl, bad):
    q = Q.copy()
    q[2] = bad
    status = ctrl.compute_torques(q, np.zeros(6), np.zeros(1), np.zeros(1))
    assert status & mc.Status.NON_FINITE_STATE
    assert "NON_FINITE_STATE" in mc.describe_status(status)
    assert np.all(ctrl.tau == 0.0)
    v = np.zeros(6)
    v[0] = bad
    assert ctrl.compute_torques(Q, v, np.zeros(1), np.zeros(1)) & mc.Status.NON_FINITE_STATE
    with pytest.raises(ValueError, match="not finite"):
        ctrl.robot.dynamics(q, np.zeros(6))


def test_non_finite_commands_are_zeroed(ctrl):
    status = ctrl.compute_torques(Q, np.zeros(6), np.array([np.nan]), np.array([5.0]))
    assert status & mc.Status.NON_FINITE_COMMAND
    assert np.isfinite(ctrl.tau).all()


def test_update_without_force_controller_reports_it(ctrl):
    status = ctrl.update(Q, np.zeros(6), np.array([5.0]), np.array([5.0]))
    assert status & mc.Status.MISSING_FORCE_CONTROLLER
    assert np.isfinite(ctrl.tau).all()


def test_bad_task_definitions(ctrl):
    with pytest.raises(ValueError, match="axis 0 is zero"):
        ctrl.add_point_task("p", "link6", [0, 0, 0], [[0, 0, 0]], 1.0, 1.0)
    with pytest.raises(ValueError, match="gains must be non-negative"):
        ctrl.add_joint_task("j", ["joint1"], -1.0, 1.0)
    with pytest.raises(ValueError, match="appears twice"):
        ctrl.add_joint_task("j", ["joint1", "joint1"], 1.0, 1.0)
    ctrl.add_orientation_task("o", "link6", 1.0, 1.0)
    with pytest.raises(ValueError, match="not a rotation matrix"):
        ctrl.set_orientation_reference("o", 2 * np.eye(3))
    with pytest.raises(ValueError, match="is an orientation task"):
        ctrl.set_task_reference("o", [0, 0, 0])

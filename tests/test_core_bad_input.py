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


def test_an_encoder_glitch_holds_the_last_torque_then_gives_zero():
    """A cycle whose state cannot be used (NaN q) does not drop the arm: the last torque is held for
    bad_state_hold_cycles cycles in a row, then zero (motors off); a good cycle resets the count."""
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot, bad_state_hold_cycles=3)
    c.set_posture(Q, 0.0, 10.0)
    v = np.array([0.1, -0.2, 0.1, 0.3, 0.0, -0.1])
    assert c.compute_torques(Q, v, np.zeros(0), np.zeros(0)) == 0
    good = c.tau.copy()
    assert np.abs(good).max() > 1.0  # gravity
    bad = Q.copy()
    bad[1] = np.nan
    for _ in range(3):
        assert c.compute_torques(bad, v, np.zeros(0), np.zeros(0)) & mc.Status.NON_FINITE_STATE
        np.testing.assert_array_equal(c.tau, good)
    c.compute_torques(bad, v, np.zeros(0), np.zeros(0))
    assert np.all(c.tau == 0.0)
    assert c.compute_torques(Q, v, np.zeros(0), np.zeros(0)) == 0  # the state is back
    np.testing.assert_allclose(c.tau, good, rtol=0, atol=1e-12)
    c.compute_torques(bad, v, np.zeros(0), np.zeros(0))
    np.testing.assert_array_equal(c.tau, good)  # counted afresh
    with pytest.raises(ValueError, match="bad_state_hold_cycles"):
        mc.Controller(robot, bad_state_hold_cycles=-1)


def test_a_position_beyond_the_joint_limits_is_flagged_not_obeyed():
    """q beyond its joint limits by more than 10 % of the range is no reading the robot can give:
    INPUT_OUT_OF_RANGE, the torque that of the state as given (nothing to clamp a measurement to);
    a floating base's quaternion off unit norm likewise, and its position entries have no bound."""
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot)
    lo, hi = np.array(robot.lower_limits), np.array(robot.upper_limits)
    for j, margin, flagged in [(1, 0.05, False), (1, 0.15, True), (4, -0.15, True)]:
        q = Q.copy()
        q[j] = (hi[j] + margin * (hi[j] - lo[j])) if margin > 0 else (lo[j] + margin * (hi[j] - lo[j]))
        st = c.compute_torques(q, np.zeros(6), np.zeros(0), np.zeros(0))
        assert bool(st & mc.Status.INPUT_OUT_OF_RANGE) == flagged, (j, margin)
        assert np.isfinite(c.tau).all() and np.abs(c.tau).max() > 0
    assert c.compute_torques(Q + 1e6, np.zeros(6), np.zeros(0), np.zeros(0)) & mc.Status.INPUT_OUT_OF_RANGE
    g1 = mc.load_robot("g1")
    cf = mc.Controller(g1)
    q = np.array(g1.neutral())
    q[:3] = [5.0, -3.0, 0.8]  # the base far from the origin: no bound
    assert not cf.compute_torques(q, np.zeros(g1.nv), np.zeros(0), np.zeros(0)) & mc.Status.INPUT_OUT_OF_RANGE
    q[3:7] *= 0.42
    assert cf.compute_torques(q, np.zeros(g1.nv), np.zeros(0), np.zeros(0)) & mc.Status.INPUT_OUT_OF_RANGE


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


def test_parts_designed_for_another_servo_period_are_refused():
    """Force controllers, life cycles and the joint friction compensation each carry a servo period; a
    part left at another one (the 0.002 s default on a 1 kHz robot) is refused, naming both, and the
    controller keeps its previous part."""
    from multicontact.force_control import design_aob, make_aob
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot)
    c.add_point_contact("a", "link6", [0, 0, 0.165], [0, 0, -1])
    c.add_point_contact("b", "link6", [0, -0.135, 0.03], [0, -1, 0])
    ok = make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.001))
    c.set_force_controller("a", 0, ok)
    with pytest.raises(ValueError, match=r"contact 'b' row 0's force controller assumes a servo period of 0.002 s, "
                                         r"contact 'a' row 0's force controller 0.001 s"):
        c.set_force_controller("b", 0, make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.002)))
    c.set_force_controller("b", 0, make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.001)))
    with pytest.raises(ValueError, match="contact 'a''s life cycle assumes a servo period of 0.002 s"):
        c.set_contact_lifecycle("a", noise_variance=0.6)  # its period left at the default
    c.set_contact_lifecycle("a", period=0.001, noise_variance=0.6)
    fc = np.array([26.0, 10.6, 6.4, 1.07, 0.85, 0.55])
    with pytest.raises(ValueError, match="the joint friction compensation assumes a servo period of 0.002 s"):
        c.set_joint_friction(mc._core.JointFrictionModel(coulomb=fc, viscous=0 * fc))
    c.set_joint_friction(mc._core.JointFrictionModel(coulomb=fc, viscous=0 * fc, h=0.001))
    assert c.update(Q, np.zeros(6), np.array([5.0, 5.0]), np.array([5.0, 5.0])) & mc.Status.NON_FINITE_STATE == 0


def test_the_per_cycle_geometry_update_never_raises_and_keeps_the_last_good_geometry():
    """update_contact_geometry (the servo loop's form of set_contact_geometry, which raises): a point or
    normal not finite, or a zero normal, keeps the previous geometry and flags the next update only; the
    normal is normalised; a line contact's moment axis follows the normal (orthogonal to it, nearest the
    previous one). A per-cycle method: numpy arrays, as update."""
    c = mc.Controller(mc.load_robot("puma560"))
    c.add_point_contact("p", "link6", [0, 0, 0.165], [0, 0, -1])
    c.add_line_contact("l", "link6", [0, -0.135, 0.03], [0, -1, 0], [1, 0, 0])
    f = np.zeros(3)
    assert c.update_contact_geometry("p", np.array([0.0, 0.0, 0.16]), np.array([0.0, 0.1, -2.0])) == 0
    good = c.contact_info("p")
    np.testing.assert_allclose(good["normal"], np.array([0.0, 0.1, -2.0]) / np.hypot(0.1, 2.0), atol=1e-15)
    for point, normal in (([0, 0, 0.16], [np.nan, 0, 1]), ([0, 0, 0.16], [0.0, 0.0, 0.0]), ([np.inf, 0, 0], [0, 0, -1])):
        assert c.update_contact_geometry("p", np.array(point, float), np.array(normal, float)) == mc.Status.INPUT_OUT_OF_RANGE
        info = c.contact_info("p")
        np.testing.assert_array_equal(info["normal"], good["normal"])
        np.testing.assert_array_equal(info["point"], good["point"])
        assert c.compute_torques(Q, np.zeros(6), f, f) & mc.Status.INPUT_OUT_OF_RANGE
    assert not c.compute_torques(Q, np.zeros(6), f, f) & mc.Status.INPUT_OUT_OF_RANGE  # flagged once
    n = np.array([0.3, -1.0, 0.2])
    assert c.update_contact_geometry("l", np.array([0, -0.135, 0.03]), n) == 0
    info = c.contact_info("l")
    a1 = np.array([1.0, 0.0, 0.0]) - (n / np.linalg.norm(n)) * (n[0] / np.linalg.norm(n))  # Gram-Schmidt
    np.testing.assert_allclose(info["axis1"], a1 / np.linalg.norm(a1), atol=1e-12)
    assert abs(info["axis1"] @ info["normal"]) < 1e-12
    with pytest.raises(ValueError):  # the set-up form still refuses it
        c.set_contact_geometry("p", [0.0, 0.0, 0.16], [0.0, 0.0, 0.0])


def test_an_inertia_that_is_not_positive_definite_is_dynamics_failed_and_the_default_hold(tmp_path):
    """A robot whose A is singular (a massless last link: no inertia behind its joint) gives DYNAMICS_FAILED
    every cycle, the torque zero (nothing to hold yet); after a good cycle on the PUMA a NaN state holds the
    last torque for the default bad_state_hold_cycles = 10 cycles, then zero."""
    urdf = tmp_path / "massless.urdf"
    urdf.write_text(
        '<robot name="m"><link name="base"/><link name="l1"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link><link name="l2"/>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="10" velocity="5"/></joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/>'
        '<axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint></robot>')
    c = mc.Controller(mc.RobotModel.from_file(str(urdf)))
    for _ in range(3):
        status = c.compute_torques(np.array([0.1, 0.2]), np.zeros(2), np.zeros(0), np.zeros(0))
        assert status & mc.Status.DYNAMICS_FAILED, mc.describe_status(status)
        assert np.all(c.tau == 0.0)
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot)
    assert c.compute_torques(Q, np.zeros(6), np.zeros(0), np.zeros(0)) == 0
    good = c.tau.copy()
    bad = Q.copy()
    bad[1] = np.nan
    for _ in range(10):
        c.compute_torques(bad, np.zeros(6), np.zeros(0), np.zeros(0))
        np.testing.assert_array_equal(c.tau, good)
    c.compute_torques(bad, np.zeros(6), np.zeros(0), np.zeros(0))
    assert np.all(c.tau == 0.0)

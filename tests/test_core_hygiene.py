"""API hygiene (issue 10, item 4): unset task references hold the current value, one force
controller per row, update_into checks its output before touching any state, absurd but
finite inputs are flagged and clamped, not obeyed."""
from pathlib import Path

import numpy as np
import pytest

import multicontact as mc
from multicontact.force_control import design_aob, make_aob

Q0 = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
ROBOT = mc.load_robot("puma560")


def aob():
    return make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.002))


def test_a_task_switched_on_again_holds_where_it_is_then():
    """A task whose reference was only held (never set) and that is switched off and on again holds the
    value at the new start, not its first cycle's (a step of the whole motion meanwhile); a reference the
    caller set is kept."""
    none = np.zeros(0)
    c = mc.Controller(ROBOT)
    c.add_joint_task("j4", ["joint4"], 100.0, 20.0)
    c.add_joint_task("j5", ["joint5"], 100.0, 20.0)
    c.update(Q0, np.zeros(6), none, none)
    c.set_task_reference("j5", [Q0[4] + 0.1])  # set by the caller
    for name in ("j4", "j5"):
        c.set_task_active(name, False)
    q1 = Q0 + 0.2
    c.update(q1, np.zeros(6), none, none)
    for name in ("j4", "j5"):
        c.set_task_active(name, True)
    c.update(q1, np.zeros(6), none, none)
    np.testing.assert_allclose(c.task_error, [0.0, Q0[4] + 0.1 - q1[4]], atol=1e-12)


def test_an_unset_reference_holds_the_current_value():
    """A point task whose reference was never set tracked the world origin (1403 N m on the
    first cycle, status OK); now its first cycle takes the current value: zero error, and the
    same torque as with the reference set to the current value by hand."""
    def ctrl():
        c = mc.Controller(ROBOT)
        c.add_point_task("wrist", "link6", [0, 0, 0], np.eye(3), 400.0, 40.0)
        c.add_orientation_task("tool", "link6", 100.0, 20.0)
        return c
    unset, by_hand = ctrl(), ctrl()
    _, p, _, _ = ROBOT.point_kinematics(Q0, np.zeros(6), "link6", np.zeros(3))
    R, _ = ROBOT.link_pose(Q0, "link6")
    by_hand.set_task_reference("wrist", p)
    by_hand.set_orientation_reference("tool", R)
    none = np.zeros(0)
    assert unset.update(Q0, np.zeros(6), none, none) == 0
    by_hand.update(Q0, np.zeros(6), none, none)
    np.testing.assert_allclose(unset.task_error, 0.0, atol=1e-12)
    np.testing.assert_allclose(unset.tau, by_hand.tau, atol=1e-9)
    g = ROBOT.dynamics(Q0, np.zeros(6))[2]
    np.testing.assert_allclose(unset.tau, g, atol=1e-9)  # at rest: gravity only, not 1403 N m
    # the held value stays: the robot moved away, the task pulls it back
    q1 = Q0 + 0.05
    unset.update(q1, np.zeros(6), none, none)
    assert np.abs(unset.task_error).max() > 1e-3
    # a joint task too (a later set reference is obeyed)
    c = mc.Controller(ROBOT)
    c.add_joint_task("j4", ["joint4"], 100.0, 20.0)
    c.update(Q0, np.zeros(6), none, none)
    assert c.task_error[0] == 0.0
    c.set_task_reference("j4", [Q0[3] + 0.1])
    c.update(Q0, np.zeros(6), none, none)
    assert c.task_error[0] == pytest.approx(0.1)


def test_one_force_controller_per_row():
    c = mc.Controller(ROBOT)
    c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
    c.add_point_contact("board", "link6", [0, -0.135, 0.03], [0, -1, 0])
    a = aob()
    c.set_force_controller("table", 0, a)
    c.set_force_controller("table", 0, a)  # the same row again: fine
    with pytest.raises(ValueError, match="contact 'board' row 0: this force controller is already the "
                                         "controller of contact 'table' row 0"):
        c.set_force_controller("board", 0, a)
    assert c.force_controller("board", 0) is None
    c.set_force_controller("board", 0, aob())


def test_update_into_checks_its_output_first():
    c = mc.Controller(ROBOT)
    c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
    a = aob()
    c.set_force_controller("table", 0, a)
    fm, fd = np.array([4.0]), np.array([10.0])
    out = np.zeros(6)
    c.update_into(Q0, np.zeros(6), fm, fd, out)
    before = (a.force_estimate(), a.last_u, c.tau.copy())
    for bad in (np.zeros(5), np.zeros(6, dtype=np.float32), np.zeros((6, 1))):
        with pytest.raises((ValueError, TypeError)):
            c.update_into(Q0, np.zeros(6), np.array([9.0]), fd, bad)
        assert (a.force_estimate(), a.last_u) == before[:2]  # the observer did not advance
        np.testing.assert_array_equal(c.tau, before[2])
    with pytest.raises(ValueError, match="out has 5 values, expected n_a = 6"):
        c.update_into(Q0, np.zeros(6), fm, fd, np.zeros(5))


def test_per_cycle_inputs_refuse_lists_and_convert_other_dtypes():
    """README: the per-cycle methods take numpy arrays and refuse lists; a float32 array is
    converted (the same torque as with float64, Q0 being exact in float32)."""
    def ctrl():
        c = mc.Controller(ROBOT)
        c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
        c.set_force_controller("table", 0, aob())
        return c
    q = Q0.astype(np.float32).astype(np.float64)
    with pytest.raises(TypeError):
        ctrl().update(list(q), np.zeros(6), np.array([4.0]), np.array([10.0]))
    c64, c32 = ctrl(), ctrl()
    c64.update(q, np.zeros(6), np.array([4.0]), np.array([10.0]))
    c32.update(q.astype(np.float32), np.zeros(6, np.float32), np.array([4.0], np.float32), np.array([10.0]))
    np.testing.assert_array_equal(c32.tau, c64.tau)


def test_absurd_speeds_are_clamped_and_flagged():
    """|q_dot| beyond its bound (twice the file's velocity limit, or max_joint_speed = 100
    rad/s where the file has none): INPUT_OUT_OF_RANGE, and the cycle runs on the clamped
    value."""
    def ctrl():
        c = mc.Controller(ROBOT)
        c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
        c.set_force_controller("table", 0, aob())
        return c
    fm, fd = np.array([4.0]), np.array([10.0])
    v = np.array([0.1, 1e4, -0.2, 0.0, -300.0, 0.3])
    a, b = ctrl(), ctrl()
    sa = a.update(Q0, v, fm, fd)
    sb = b.update(Q0, np.clip(v, -100, 100), fm, fd)
    assert sa & mc.Status.INPUT_OUT_OF_RANGE and not sb & mc.Status.INPUT_OUT_OF_RANGE
    np.testing.assert_array_equal(a.tau, b.tau)
    assert not ctrl().update(Q0, np.full(6, 99.0), fm, fd) & mc.Status.INPUT_OUT_OF_RANGE


def test_speed_bound_is_twice_the_files_velocity_limit():
    """A URDF with <limit velocity> (the UR5 of the benchmark, 3.15 / 3.2 rad/s): |q_dot_i| up
    to twice it is obeyed, beyond it INPUT_OUT_OF_RANGE and the cycle runs on the clamped value."""
    robot = mc.load_robot(str(Path(__file__).parents[1] / "bench" / "models" / "ur5.urdf"))
    lim = np.asarray(robot.velocity_limit)
    assert np.all(np.isfinite(lim))

    def ctrl():
        c = mc.Controller(robot)
        c.add_point_contact("tip", "wrist_3_link", [0, 0.1, 0], [0, 0, -1])
        c.set_force_controller("tip", 0, aob())
        return c
    q, fm, fd = np.array([0.1, -1.2, 1.4, -1.7, -1.5, 0.2]), np.array([4.0]), np.array([10.0])
    assert not ctrl().update(q, 1.99 * lim, fm, fd) & mc.Status.INPUT_OUT_OF_RANGE
    v = 3.0 * lim * np.array([1, -1, 0, 0, 0, 0])
    a, b = ctrl(), ctrl()
    sa, sb = a.update(q, v, fm, fd), b.update(q, np.clip(v, -2 * lim, 2 * lim), fm, fd)
    assert sa & mc.Status.INPUT_OUT_OF_RANGE and not sb & mc.Status.INPUT_OUT_OF_RANGE
    np.testing.assert_array_equal(a.tau, b.tau)


def test_absurd_force_commands_are_clamped_and_flagged():
    def ctrl():
        c = mc.Controller(ROBOT)
        c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
        c.set_force_controller("table", 0, aob())
        return c
    a, b = ctrl(), ctrl()
    sa = a.update(Q0, np.zeros(6), np.array([4.0]), np.array([1e9]))
    sb = b.update(Q0, np.zeros(6), np.array([4.0]), np.array([1e4]))
    assert sa & mc.Status.INPUT_OUT_OF_RANGE and not sb & mc.Status.INPUT_OUT_OF_RANGE
    np.testing.assert_array_equal(a.tau, b.tau)


def test_the_per_cycle_reference_updates_never_raise_and_keep_the_last_good_reference():
    """update_task_reference / update_orientation_reference (the servo loop's forms; the set_ forms raise):
    a value that is not finite, of the wrong size, or an R that is no rotation keeps the previous reference
    and flags the next update only (NON_FINITE_COMMAND); a good one is obeyed as set_task_reference's."""
    none = np.zeros(0)
    c = mc.Controller(ROBOT)
    c.add_joint_task("j4", ["joint4"], 100.0, 20.0)
    c.add_orientation_task("tool", "link6", 100.0, 20.0)
    z = np.zeros(1)
    assert c.update_task_reference("j4", np.array([Q0[3] + 0.1]), z, z) == 0
    R, _ = ROBOT.link_pose(Q0, "link6")
    assert c.update_orientation_reference("tool", R, np.zeros(3), np.zeros(3)) == 0
    assert c.update(Q0, np.zeros(6), none, none) == 0
    good = c.task_error.copy()
    np.testing.assert_allclose(good, [0.1, 0.0, 0.0, 0.0], atol=1e-12)
    flag = mc.Status.NON_FINITE_COMMAND
    for x in (np.array([np.nan]), np.array([0.1, 0.2])):
        assert c.update_task_reference("j4", x, np.zeros(x.size), np.zeros(x.size)) == flag
    assert c.update_orientation_reference("tool", 2.0 * R, np.zeros(3), np.zeros(3)) == flag
    assert c.update_task_reference("tool", z, z, z) == flag  # an orientation task
    assert c.update(Q0, np.zeros(6), none, none) & flag
    np.testing.assert_allclose(c.task_error, good, atol=1e-12)  # the previous references
    assert c.update(Q0, np.zeros(6), none, none) == 0  # flagged once
    # the set_ forms raise, naming the task and the value, and keep the reference too
    for x, xd, what in ((np.array([np.nan]), z, "x_d"), (np.array([0.1]), np.array([np.inf]), "xdot_d")):
        with pytest.raises(ValueError, match=f"motion task 'j4': {what} is not finite"):
            c.set_task_reference("j4", x, xd, z)
    with pytest.raises(ValueError, match="motion task 'tool'"):
        c.set_orientation_reference("tool", np.full((3, 3), np.nan), np.zeros(3), np.zeros(3))
    assert c.update(Q0, np.zeros(6), none, none) == 0
    np.testing.assert_allclose(c.task_error, good, atol=1e-12)


def test_status_names_are_one_table_of_single_bits():
    """status.hpp's kStatusNames is the one table: every bit 0-23 named once, in bit order (the Python Status
    flags and the support reports' "violated" names come from it)."""
    from multicontact import _core
    bits = [v for _, v in _core.STATUS_FLAGS]
    assert bits == [1 << k for k in range(24)]
    assert len({n for n, _ in _core.STATUS_FLAGS}) == 24
    assert mc.describe_status(int(mc.Status.SUPPORT_COP | mc.Status.SAFE_STOP)) == "SUPPORT_COP|SAFE_STOP"

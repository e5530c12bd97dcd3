"""The safe stop (issue 10, item 2): latched, gravity held, damping only, within the limits.
On the true dynamics (Pinocchio's ABA; the G1's constrained dynamics on its soles):
q'' = -kd q_dot (kd = safe_stop_damping = 10 1/s), so that at rest q'' = 0."""
import numpy as np
import pinocchio as pin
import pytest

import multicontact as mc
from floating_cases import G1, FloatingReference, floating_controller, gamma_of, hold_references
from multicontact.force_control import design_aob, make_aob
from reference import PUMA

Q0 = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])


def puma():
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot)
    c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
    a = make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.002))
    c.set_force_controller("table", 0, a)
    c.add_point_task("wrist_x", "link6", [0, 0, 0], [[1, 0, 0]], 100.0, 20.0)
    c.set_task_reference("wrist_x", [0.2])
    return robot, c, a


def test_safe_stop_holds_gravity_and_damps():
    robot, c, a = puma()
    model = pin.buildModelFromMJCF(str(PUMA))
    data = model.createData()
    fm, fd = np.array([8.0]), np.array([10.0])
    v = np.array([0.3, -0.2, 0.4, 0.5, -0.6, 0.2])
    assert not c.update(Q0, v, fm, fd) & mc.Status.SAFE_STOP
    c.request_safe_stop()
    for _ in range(3):  # latched
        status = c.update(Q0, v, fm, fd)
        assert status & mc.Status.SAFE_STOP and c.safe_stop and c.safe_stop_reason == ["requested"]
        assert c.Jc.shape[0] == 0 and c.Jm.shape[0] == 0  # no force control, no tasks
        qdd = pin.aba(model, data, Q0, v, c.tau)  # the contact force no longer compensated: left out
        np.testing.assert_allclose(qdd, -10.0 * v, atol=1e-9)
    c.update(Q0, np.zeros(6), fm, fd)
    np.testing.assert_allclose(pin.aba(model, data, Q0, np.zeros(6), c.tau), 0.0, atol=1e-9)
    # within the limits
    c.set_torque_limits(np.abs(c.tau) * 0.9 + 0.01)
    status = c.update(Q0, v, fm, fd)
    assert np.all(np.abs(c.tau) <= c.torque_limits * (1 + 1e-12)) and status & mc.Status.TORQUE_CLIPPED
    c.set_torque_limits(np.full(6, np.inf))
    c.clear_safe_stop()
    status = c.update(Q0, np.zeros(6), np.array([3.0]), fd)
    assert not status & mc.Status.SAFE_STOP and c.Jc.shape[0] == 1
    assert abs(a.force_estimate() - 3.0) < 1.0  # restarted on the reading


def test_safe_stop_on_a_floating_base_keeps_the_soles_still():
    g1ref = FloatingReference(G1)
    robot, ctrl = floating_controller(robot_set=G1)
    import mujoco
    m = mujoco.MjModel.from_xml_path(G1.path)
    stand = m.key("stand").qpos.copy()
    q = np.r_[stand[:3], stand[4:7], stand[3], stand[7:]]
    hold_references(ctrl, robot, q)
    ctrl.request_safe_stop()
    f_hat = np.full(3, 5.0)
    status = ctrl.update(q, np.zeros(robot.nv), f_hat, f_hat)
    assert status & mc.Status.SAFE_STOP
    st = g1ref.state(q, np.zeros(robot.nv))
    vd, fs = g1ref.kkt(st, gamma_of(robot, ctrl.tau), np.zeros(3))  # the hands no longer pushed
    np.testing.assert_allclose(vd, 0.0, atol=1e-8)  # gravity held through the soles


def test_safe_stop_after_sensor_fault_cycles_in_a_row():
    """A force controller reporting a sensor fault (here: no reading, NaN) for
    sensor_fault_cycles = 50 cycles in a row: SENSOR_FAULT on each, SAFE_STOP from the 50th
    (reason "sensor_fault"), latched; 49 in a row and a good reading restart the count."""
    _, c, _ = puma()
    v, fd, good, bad = np.zeros(6), np.array([10.0]), np.array([9.0]), np.array([np.nan])
    for k in range(20):
        c.update(Q0, v, good + 0.1 * np.sin(k), fd)
    for _ in range(49):
        s = c.update(Q0, v, bad, fd)
        assert s & mc.Status.SENSOR_FAULT and not s & mc.Status.SAFE_STOP
    for k in range(5):
        s = c.update(Q0, v, good + 0.1 * np.sin(k), fd)
    assert not s & mc.Status.SAFE_STOP
    for k in range(50):
        s = c.update(Q0, v, bad, fd)
        assert bool(s & mc.Status.SAFE_STOP) == (k == 49), k
    assert c.safe_stop_reason == ["sensor_fault"]
    assert c.update(Q0, v, good, fd) & mc.Status.SAFE_STOP  # latched


def test_safe_stop_and_bound_options_from_python():
    """Controller(..., safe_stop_damping, sensor_fault_cycles, max_joint_speed, max_force_command):
    the safe stop damps at the given rate (ABA), trips after the given count, the bounds clamp
    where given; bad values are refused naming the option."""
    model = pin.buildModelFromMJCF(str(PUMA))
    data = model.createData()
    c = mc.Controller(mc.load_robot("puma560"), safe_stop_damping=4.0, sensor_fault_cycles=3,
                      max_joint_speed=2.0, max_force_command=50.0)
    c.add_point_contact("table", "link6", [0.1, 0, 0.165], [0, 0, -1])
    c.set_force_controller("table", 0, make_aob(design_aob(settling_time=0.23, ks=6000.0, h=0.002)))
    v, fd = np.array([0.3, -0.2, 0.4, 0.5, -0.6, 0.2]), np.array([10.0])
    for k in range(10):
        s = c.update(Q0, v, np.array([9.0 + 0.1 * np.sin(k)]), fd)
    assert not s & mc.Status.INPUT_OUT_OF_RANGE
    assert c.update(Q0, v, np.array([9.0]), np.array([60.0])) & mc.Status.INPUT_OUT_OF_RANGE
    assert c.update(Q0, 3.0 * v / np.abs(v).max() * 2.0, np.array([9.0]), fd) & mc.Status.INPUT_OUT_OF_RANGE
    for k in range(3):
        s = c.update(Q0, v, np.array([np.nan]), fd)
        assert bool(s & mc.Status.SAFE_STOP) == (k == 2)
    np.testing.assert_allclose(pin.aba(model, data, Q0, v, c.tau), -4.0 * v, atol=1e-9)
    robot = mc.load_robot("puma560")
    for kw, word in ((dict(safe_stop_damping=-1.0), "safe_stop_damping"), (dict(sensor_fault_cycles=-1), "sensor_fault"),
                     (dict(max_joint_speed=0.0), "max_joint_speed"), (dict(max_force_command=-5.0), "max_force")):
        with pytest.raises(ValueError, match=word):
            mc.Controller(robot, **kw)

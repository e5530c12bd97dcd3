"""Joint friction compensation in the controller (issue "Fidelity", item 2; joint_friction.hpp), and
the scene's [compensation] keys that identify and apply it.

On the PUMA with no contact and no task, the posture is the whole law: Gamma = A q''_p + h, so the
commanded acceleration the compensation reads at rest is the posture's own q''_p. Moving, the
compensation is the identified Coulomb + viscous law times the fraction; on a plant whose friction is
exactly that law (Pinocchio's ABA with the friction torque subtracted), the acceleration is the
frictionless one up to the uncompensated (1 - fraction) part."""
import tomllib

import numpy as np
import pinocchio as pin
import pytest

import multicontact as mc
from multicontact import _core
from multicontact.experiment import Experiment
from multicontact.scenario import ScenarioError, load_scenario, parse_scenario
from reference import PUMA

Q0 = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
FC = np.array([26.0, 10.6, 6.4, 1.07, 0.85, 0.55])
B = np.array([5.8, 9.5, 4.0, 0.41, 0.43, 0.22])


def _controller(friction=None):
    c = mc.Controller(mc.load_robot("puma560"))
    c.set_posture(Q0 + 0.05, 100.0, 20.0)
    if friction is not None:
        c.set_joint_friction(friction)
    return c


def test_moving_the_compensation_cancels_the_friction_on_the_true_dynamics():
    f = _core.JointFrictionModel(coulomb=FC, viscous=B, v_s=0.002, a_s=0.05, fraction=0.8)
    v = np.array([0.3, -0.2, 0.4, 0.5, -0.6, 0.2])  # every |v| >> v_s
    plain, comp = _controller(), _controller(f)
    plain.update(Q0, v, np.zeros(0), np.zeros(0))
    comp.update(Q0, v, np.zeros(0), np.zeros(0))
    friction = FC * np.sign(v) + B * v  # what the plant's joints take
    np.testing.assert_allclose(comp.tau - plain.tau, 0.8 * friction, rtol=1e-6)
    np.testing.assert_allclose(comp.friction_torque, 0.8 * friction, rtol=1e-6)
    model = pin.buildModelFromMJCF(str(PUMA))
    data = model.createData()
    frictionless = pin.aba(model, data, Q0, v, plain.tau)
    with_friction = pin.aba(model, data, Q0, v, comp.tau - friction)
    residual = pin.aba(model, data, Q0, v, plain.tau - 0.2 * friction)
    np.testing.assert_allclose(with_friction, residual, atol=1e-9)
    assert np.linalg.norm(with_friction - frictionless) < np.linalg.norm(
        pin.aba(model, data, Q0, v, plain.tau - friction) - frictionless) * 0.25


def test_at_rest_the_compensation_follows_the_commanded_acceleration():
    f = _core.JointFrictionModel(coulomb=FC, viscous=B, v_s=0.002, a_s=0.05, fraction=0.8)
    c = _controller(f)
    c.update(Q0, np.zeros(6), np.zeros(0), np.zeros(0))
    qdd_p = 100.0 * 0.05  # the posture's q''_p = kp (q_p - q) on every joint
    np.testing.assert_allclose(c.friction_torque, 0.8 * FC * np.tanh(qdd_p / 0.05), rtol=1e-9)


def test_no_compensation_in_the_safe_stop():
    f = _core.JointFrictionModel(coulomb=FC, viscous=B)
    c = _controller(f)
    c.request_safe_stop()
    c.update(Q0, np.full(6, 0.3), np.zeros(0), np.zeros(0))
    assert np.all(c.friction_torque == 0.0)
    with pytest.raises(ValueError, match="coulomb has 3 entries"):
        _controller().set_joint_friction(_core.JointFrictionModel(coulomb=np.ones(3), viscous=np.ones(3)))


@pytest.mark.parametrize("robot_set", ["humanoid31", "g1"])
def test_on_a_floating_base_the_at_rest_direction_is_the_support_consistent_acceleration(robot_set):
    """At rest on two feet, with hand contacts, CoM and chest tasks: the direction the compensation reads is the
    acceleration that the law's torque (tau without the compensation) gives the frictionless robot with the
    supports holding (the constrained dynamics' KKT solve in numpy, floating_cases.py), f_c = f_c_hat acting.
    a_s is large here so that tanh is nearly linear and the comparison sees the acceleration's size, not only
    its sign; without the supports' forces in it (the fixed-base formula) it is far off."""
    from floating_cases import G1, HUMANOID31, FloatingReference, floating_controller, gamma_of, hold_references, \
        random_floating_state
    rs = {"humanoid31": HUMANOID31, "g1": G1}[robot_set]
    fref = FloatingReference(rs)
    rng = np.random.default_rng(7)
    robot, ctrl = floating_controller(robot_set=rs)
    ctrl.set_torque_limits(np.full(robot.na, np.inf))  # random commands ask more than the G1's motors give
    fc = rng.uniform(0.5, 2.0, robot.na)
    a_s = 200.0
    ctrl.set_joint_friction(_core.JointFrictionModel(coulomb=fc, viscous=np.ones(robot.na), a_s=a_s, fraction=0.8))
    act = list(robot.actuated_dofs)
    for _ in range(4):
        q, _v = random_floating_state(rng, robot, fref)
        v = np.zeros(robot.nv)  # at rest: the direction is the whole law (w = 1)
        hold_references(ctrl, robot, q, rng)
        f_star, f_hat = rng.normal(0, 1, 3), rng.normal(5, 1, 3)
        status = ctrl.compute_torques(q, v, f_star, f_hat)
        assert status & int(mc.Status.POSTURE_LIMITED | mc.Status.TASK_LIMITED | mc.Status.CONTACT_LIMITED
                            | mc.Status.TORQUE_CLIPPED | mc.Status.SAFE_STOP) == 0, mc.describe_status(status)
        st = fref.state(q, v)
        vd, _fs = fref.kkt(st, gamma_of(robot, ctrl.tau - ctrl.friction_torque), f_hat)
        want = 0.8 * fc * np.tanh(vd[act] / a_s)
        assert np.abs(ctrl.friction_torque - want).max() < 1e-8 * np.abs(want).max(), robot_set
        # the fixed-base formula, A^-1 (Gamma - h - J_c^T f_c_hat), without the supports' forces
        free = np.linalg.solve(st["A"], ctrl.Gamma - st["h"] - st["Jc"].T @ f_hat)
        assert np.abs(0.8 * fc * np.tanh(free[act] / a_s) - want).max() > 0.1 * np.abs(want).max()


def _scene(**extra):
    sc0 = load_scenario("paper_4_2_static")
    d = tomllib.loads(open(sc0.path).read())
    d.update(extra)
    return parse_scenario(d, sc0.path)


def test_the_scene_identifies_and_compensates():
    sc = _scene(compensation={"joint_friction": "identify", "joint_friction_fraction": 0.7})
    ex = Experiment(sc, duration=0.1)
    assert ex.ctrl.joint_friction_on
    jf = ex.ctrl.joint_friction
    assert jf.fraction == 0.7
    np.testing.assert_allclose(jf.coulomb, ex.friction_estimate.coulomb)
    assert np.all(jf.coulomb > 0.5)  # the PUMA's joints all have Coulomb friction
    assert not Experiment(_scene(), duration=0.1).ctrl.joint_friction_on


def test_compensation_keys_are_checked():
    with pytest.raises(ScenarioError, match=r"compensation.joint_friction_fraction"):
        _scene(compensation={"joint_friction": "identify", "joint_friction_fraction": 1.5})
    with pytest.raises(ScenarioError, match=r"compensation.joint_friction"):
        _scene(compensation={"joint_friction": "always"})
    with pytest.raises(ScenarioError, match=r"compensation.joint"):
        _scene(compensation={"joint": 1})


def test_one_switch_for_every_contacts_force_controller():
    sc = _scene(force_controller="pi")
    assert {c.controller for c in sc.contacts} == {"pi"}
    with pytest.raises(ScenarioError, match="force_controller"):
        _scene(force_controller="lqr")


def test_command_aware_fraction_is_raised_at_a_force_step_and_decays():
    """edge_fraction (the coupling, aob.md sec. 11): moving, the compensation is s times the identified
    law; s = fraction until a contact's force command steps, edge_fraction in that cycle (a step of
    edge_min or more; a smaller one in proportion: 0.5 N raises it half-way), then back to fraction as
    exp(-t / edge_time)."""
    from multicontact._core import PiForceController
    f = _core.JointFrictionModel(coulomb=FC, viscous=B, fraction=0.8, edge_fraction=1.0, edge_time=0.02,
                                 edge_min=1.0, h=0.002)
    c = _controller(f)
    c.add_point_contact("a", "link6", [0, 0, 0.165], [0, 0, -1])
    c.set_force_controller("a", 0, PiForceController(1.0, 10.0, 0.0, 0.002))
    v = np.array([0.3, -0.2, 0.4, 0.5, -0.6, 0.2])  # every |v| >> v_s: the torque is s (Fc sign v + B v)
    friction = FC * np.sign(v) + B * v
    s = []
    for fd in (5.0, 5.0, 5.5, 15.0, 15.0, 15.0, 15.0):
        c.update(Q0, v, np.array([5.0]), np.array([fd]))
        s.append(np.linalg.lstsq(friction[:, None], c.friction_torque, rcond=None)[0][0])
    d = np.exp(-0.002 / 0.02)
    np.testing.assert_allclose(s, [0.8, 0.8, 0.8 + 0.2 * 0.5, 1.0, 0.8 + 0.2 * d, 0.8 + 0.2 * d ** 2,
                                   0.8 + 0.2 * d ** 3], rtol=1e-9)


def test_stated_friction_is_the_robot_files_in_the_controllers_joint_order():
    """joint_friction = "stated": the robot file's frictionloss / damping per actuated joint, named in the
    controller's joint order, without the scenario's plant-only changes (which the controller cannot know)."""
    import copy
    import mujoco
    from multicontact.friction_id import plant_friction, stated_friction
    sc0 = load_scenario("g1_hands")
    d = tomllib.loads(open(sc0.path).read())
    d["robot"].update(friction_scale=0.5, joint_viscous=False)
    sc = parse_scenario(copy.deepcopy(d), sc0.path)
    est = stated_friction(sc)
    robot = mc.load_robot("g1")
    assert est.joints == list(robot.joint_names)
    m = mujoco.MjModel.from_xml_path(mc.model_path("g1"))
    np.testing.assert_array_equal(est.coulomb, m.dof_frictionloss[6:])
    np.testing.assert_array_equal(est.viscous, m.dof_damping[6:])
    fl, dm = plant_friction(sc)  # the plant's: halved, no damping
    np.testing.assert_allclose(fl, 0.5 * est.coulomb) and np.testing.assert_array_equal(dm, 0.0)
    assert np.all(est.coulomb > 0) and np.all(est.viscous > 0)
    assert Experiment(sc, duration=0.01).friction_estimate.coulomb.tolist() == est.coulomb.tolist()  # the scene's
    off = parse_scenario(copy.deepcopy(d) | {"compensation": {"joint_friction": "off"}}, sc0.path)
    assert Experiment(off, duration=0.01).friction_estimate is None


def test_on_a_floating_base_nothing_holds_the_direction_is_the_applied_torques():
    """Both soles lifted (BASE_NOT_RESTRAINED): Gamma's base rows are not applied, so the at-rest direction is
    the acceleration of S^T tau alone, A^-1 (S^T tau - h - J_c^T f_c_hat); with supports that do not restrain the
    base (two point feet) the compensation is off rather than wrong."""
    from floating_cases import G1, FloatingReference, floating_controller, gamma_of, hold_references, \
        random_floating_state
    fref = FloatingReference(G1)
    rng = np.random.default_rng(3)
    robot, ctrl = floating_controller(robot_set=G1)
    ctrl.set_torque_limits(np.full(robot.na, np.inf))
    fc, a_s = rng.uniform(0.5, 2.0, robot.na), 200.0
    ctrl.set_joint_friction(_core.JointFrictionModel(coulomb=fc, viscous=np.ones(robot.na), a_s=a_s, fraction=0.8))
    act = list(robot.actuated_dofs)
    q, _v = random_floating_state(rng, robot, fref)
    v = np.zeros(robot.nv)
    hold_references(ctrl, robot, q, rng)
    f_star, f_hat = rng.normal(0, 1, 3), rng.normal(5, 1, 3)
    for side in ("left_sole", "right_sole"):
        ctrl.set_support_active(side, False)
    status = ctrl.compute_torques(q, v, f_star, f_hat)
    assert status & int(mc.Status.BASE_NOT_RESTRAINED)
    st = fref.state(q, v)
    vd = np.linalg.solve(st["A"], gamma_of(robot, ctrl.tau - ctrl.friction_torque) - st["h"] - st["Jc"].T @ f_hat)
    want = 0.8 * fc * np.tanh(vd[act] / a_s)
    assert np.abs(ctrl.friction_torque - want).max() < 1e-8 * np.abs(want).max()
    for side in ("left_sole", "right_sole"):
        ctrl.remove_support(side)
    for side, foot in zip(("left", "right"), G1.feet):
        ctrl.add_point_support(f"{side}_point", foot, G1.sole)
    status = ctrl.compute_torques(q, v, f_star, f_hat)
    assert status & int(mc.Status.BASE_NOT_RESTRAINED) and np.all(ctrl.friction_torque == 0.0)

"""Tangential friction compensation in the controller (issue "Fidelity", item 1; tangential_friction.hpp):
tau_t = J_p^T f_t per contact, f_t the force the robot applies to the environment (as f_c).

The physics check runs on the true dynamics: Pinocchio's ABA with the contact forces as external
forces on the links. With the friction present and compensated, the accelerations are those of
the same robot with the normal forces alone."""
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
V0 = np.array([0.3, -0.2, 0.4, 0.5, -0.6, 0.2])
# (name, link, point in the link frame, world normal)
CONTACTS = [("tip", "link6", np.array([0.0, 0.0, 0.165]), np.array([0.0, 0.0, -1.0])),
            ("forearm", "link3", np.array([0.0, 0.0, 0.2]), np.array([1.0, 0.0, -1.0]) / np.sqrt(2))]
F_N = np.array([10.0, 6.0])
F_T = [np.array([3.0, -1.5, 0.0]), np.array([1.0, 2.0, 1.0])]  # made tangential below


def _tangential(f, n):
    return f - n * (n @ f)


def _controller(model=None):
    c = mc.Controller(mc.load_robot("puma560"))
    for name, link, p, n in CONTACTS:
        c.add_point_contact(name, link, p, n)
    c.set_posture(Q0 + 0.05, 100.0, 20.0)
    if model is not None:
        c.set_tangential_friction(model)
    return c


def _true_acceleration(tau, forces):
    """Pinocchio ABA at (Q0, V0) with world forces `forces[i]` that the robot applies at contact i
    (so -forces[i] acts on its link)."""
    model = pin.buildModelFromMJCF(str(PUMA))
    data = model.createData()
    pin.forwardKinematics(model, data, Q0)
    pin.updateFramePlacements(model, data)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for (name, link, p, n), f in zip(CONTACTS, forces):
        fr = model.frames[model.getFrameId(link, pin.BODY)]
        j = fr.parentJoint
        p_world = data.oMf[model.getFrameId(link, pin.BODY)].act(p)
        oMi = data.oMi[j]
        on_robot = -np.asarray(f, float)
        lin = oMi.rotation.T @ on_robot
        mom = oMi.rotation.T @ np.cross(p_world - oMi.translation, on_robot)
        fext[j] = fext[j] + pin.Force(lin, mom)
    return pin.aba(model, data, Q0, V0, tau, fext)


def test_the_compensation_cancels_the_friction_on_the_true_dynamics():
    plain, comp = _controller(), _controller(_core.TangentialFrictionModel("measured"))
    ft = [_tangential(f, n) for f, (_, _, _, n) in zip(F_T, CONTACTS)]
    for (name, *_), f in zip(CONTACTS, ft):
        comp.set_tangential_force(name, f)
    f_star = np.array([1.0, -2.0])
    assert plain.compute_torques(Q0, V0, f_star, F_N) == 0
    assert comp.compute_torques(Q0, V0, f_star, F_N) == 0
    np.testing.assert_allclose(comp.tau - plain.tau, comp.tangential_torque, atol=1e-12)
    normal = [fn * n for fn, (_, _, _, n) in zip(F_N, CONTACTS)]
    with_friction = [fn + f for fn, f in zip(normal, ft)]
    frictionless = _true_acceleration(plain.tau, normal)
    compensated = _true_acceleration(comp.tau, with_friction)
    uncompensated = _true_acceleration(plain.tau, with_friction)
    np.testing.assert_allclose(compensated, frictionless, atol=1e-8)
    assert np.linalg.norm(uncompensated - frictionless) > 0.1  # the friction matters here
    # the sign is the physics' one: the opposite compensation doubles the error
    wrong = _true_acceleration(2 * plain.tau - comp.tau, with_friction)
    np.testing.assert_allclose(wrong - frictionless, 2 * (uncompensated - frictionless), rtol=1e-6, atol=1e-9)
    for (name, *_), f in zip(CONTACTS, ft):
        np.testing.assert_allclose(comp.tangential_state(name)["applied"], f, atol=1e-12)


def test_the_measured_force_is_taken_across_the_normal_times_the_fraction():
    c = _controller(_core.TangentialFrictionModel("measured", fraction=0.6))
    n = CONTACTS[0][3]
    raw = F_T[0] + 4.0 * n  # a normal part: not friction
    c.set_tangential_force("tip", raw)
    c.compute_torques(Q0, V0, np.zeros(2), F_N)
    np.testing.assert_allclose(c.tangential_state("tip")["applied"], 0.6 * _tangential(raw, n), atol=1e-12)
    assert np.all(c.tangential_state("forearm")["applied"] == 0.0)  # no input given: not compensated


def test_model_source_estimates_mu_and_pushes_along_the_slip():
    c = _controller(_core.TangentialFrictionModel("model", v_s=0.002))
    c.compute_torques(Q0, V0, np.zeros(2), F_N)  # the tip's point velocity, from the data
    # the tip's velocity across its normal, by Pinocchio
    model = pin.buildModelFromMJCF(str(PUMA))
    data = model.createData()
    fid = model.getFrameId("link6", pin.BODY)
    fr = model.frames[fid]
    pid = model.addFrame(pin.Frame("tip", fr.parentJoint, fid, fr.placement * pin.SE3(np.eye(3), CONTACTS[0][2]),
                                   pin.OP_FRAME))
    data = model.createData()
    pin.forwardKinematics(model, data, Q0, V0)
    pin.updateFramePlacements(model, data)
    v = pin.getFrameVelocity(model, data, pid, pin.LOCAL_WORLD_ALIGNED).linear
    n = CONTACTS[0][3]
    vt = _tangential(v, n)
    assert np.linalg.norm(vt) > 0.05  # sliding, far above v_s
    mu = 0.3
    measured = mu * F_N[0] * vt / np.linalg.norm(vt)  # Coulomb: along the robot's slip (on the environment)
    c.set_tangential_force("tip", measured + np.array([0.2, -0.1, 0.0]))  # first sample off by noise
    c.compute_torques(Q0, V0, np.zeros(2), F_N)
    for _ in range(300):
        c.set_tangential_force("tip", measured)
        c.compute_torques(Q0, V0, np.zeros(2), F_N)
    st = c.tangential_state("tip")
    assert st["samples"] == 301 and abs(st["mu"] - mu) < 1e-3
    np.testing.assert_allclose(st["applied"], measured, rtol=3e-3)
    # at rest nothing is pushed: stiction's force is undetermined
    c.compute_torques(Q0, np.zeros(6), np.zeros(2), F_N)
    assert np.all(c.tangential_state("tip")["applied"] == 0.0)


@pytest.mark.parametrize("bad", [np.nan, 1e6])
def test_an_absurd_measurement_is_flagged_and_not_obeyed(bad):
    c = _controller(_core.TangentialFrictionModel("measured"))
    c.set_tangential_force("tip", np.array([bad, 0.0, 0.0]))
    c.set_tangential_force("forearm", _tangential(F_T[1], CONTACTS[1][3]))
    st = c.compute_torques(Q0, V0, np.zeros(2), F_N)
    assert st & int(mc.Status.INPUT_OUT_OF_RANGE)
    assert np.all(c.tangential_state("tip")["applied"] == 0.0)
    assert np.any(c.tangential_state("forearm")["applied"] != 0.0)
    assert np.all(np.isfinite(c.tau))


def test_a_reading_not_set_again_is_stale_and_not_obeyed():
    """A measured f_t serves one cycle: a sensor that falls silent is not compensated with its last
    reading forever (flagged, 0 for the measured source; the model source keeps acting on its estimate
    without feeding it the stale sample)."""
    c = _controller(_core.TangentialFrictionModel("measured"))
    f = _tangential(F_T[0], CONTACTS[0][3])
    c.set_tangential_force("tip", f)
    assert not c.compute_torques(Q0, V0, np.zeros(2), F_N) & int(mc.Status.INPUT_OUT_OF_RANGE)
    np.testing.assert_allclose(c.tangential_state("tip")["applied"], f, atol=1e-12)
    st = c.compute_torques(Q0, V0, np.zeros(2), F_N)  # not set again
    assert st & int(mc.Status.INPUT_OUT_OF_RANGE)
    assert np.all(c.tangential_state("tip")["applied"] == 0.0)
    c.set_tangential_force("tip", f)
    assert not c.compute_torques(Q0, V0, np.zeros(2), F_N) & int(mc.Status.INPUT_OUT_OF_RANGE)
    m = _controller(_core.TangentialFrictionModel("model"))
    m.set_tangential_force("tip", f)
    m.compute_torques(Q0, V0, np.zeros(2), F_N)
    n = m.tangential_state("tip")["samples"]
    m.compute_torques(Q0, V0, np.zeros(2), F_N)
    assert m.tangential_state("tip")["samples"] == n  # the stale sample is not fed to the estimate


def test_off_in_the_safe_stop_never_scaled_and_bad_set_up():
    c = _controller(_core.TangentialFrictionModel("measured"))
    c.set_tangential_force("tip", _tangential(F_T[0], CONTACTS[0][3]))
    c.request_safe_stop()
    c.compute_torques(Q0, V0, np.zeros(2), F_N)
    assert np.all(c.tangential_torque == 0.0)
    c.clear_safe_stop()
    # with tight torque limits the commands are scaled, the compensation kept whole
    c.compute_torques(Q0, V0, np.array([50.0, 50.0]), F_N)
    full = c.tangential_torque.copy()
    c.set_torque_limits(np.abs(c.tau) * 0.5 + np.abs(full) + 80.0)
    st = c.compute_torques(Q0, V0, np.array([5000.0, 5000.0]), F_N)
    assert st & int(mc.Status.CONTACT_LIMITED)
    np.testing.assert_allclose(c.tangential_torque, full, atol=1e-12)
    g1 = mc.Controller(mc.load_robot("g1"))
    with pytest.raises(ValueError, match="floating-base"):
        g1.set_tangential_friction(_core.TangentialFrictionModel())
    with pytest.raises(ValueError, match="fraction"):
        _core.TangentialFrictionModel(fraction=1.5)
    with pytest.raises(ValueError, match="source"):
        _core.TangentialFrictionModel("oracle")
    with pytest.raises(ValueError, match="v_s"):
        _core.TangentialFrictionModel("model", v_s=0.0)
    with pytest.raises(ValueError, match="unknown contact"):
        c.set_tangential_force("nose", np.zeros(3))


def _scene(name="paper_4_2_moving", extract=True, **comp):
    sc0 = load_scenario(name)
    d = tomllib.loads(open(sc0.path).read())
    if extract:
        for s in d["sensors"].values():
            if s.get("type") == "force_torque":
                s["contact_forces"] = "extraction"
    d["compensation"] = comp
    return parse_scenario(d, sc0.path)


def test_the_scene_feeds_the_extracted_force_of_the_extracting_contacts():
    ex = Experiment(_scene(tangential_friction="measured", tangential_friction_fraction=0.7), duration=0.3)
    assert ex.ctrl.tangential_friction_on and ex.ctrl.tangential_friction.fraction == 0.7
    res = ex.run()
    L = res.log
    extracting = [i for i, c in enumerate(ex.sc.contacts) if ex.sc.sensors[c.sensor].contact_forces == "extraction"]
    assert extracting and len(extracting) < len(ex.names)  # the forearm's load cell has no f_t
    for i, name in enumerate(ex.names):
        applied = ex.ctrl.tangential_state(name)["applied"]
        if i in extracting:  # the last cycle's input, across the last normal, times the fraction
            n = L["normal"][-1, i]
            np.testing.assert_allclose(applied, 0.7 * _tangential(L["f_tangential"][-1, i], n), atol=1e-9)
        else:
            assert np.all(applied == 0.0)
    assert not np.any(L["status"].astype(np.int64) & int(mc.Status.INPUT_OUT_OF_RANGE))


def test_compensation_keys_are_checked():
    with pytest.raises(ScenarioError, match=r"compensation.tangential_friction.*extraction"):
        Experiment(_scene(extract=False, tangential_friction="measured"), duration=0.1)
    with pytest.raises(ScenarioError, match=r"compensation.tangential_friction_fraction"):
        _scene(tangential_friction="model", tangential_friction_fraction=1.2)
    with pytest.raises(ScenarioError, match=r"compensation.tangential_friction"):
        _scene(tangential_friction="oracle")
    assert not Experiment(_scene(), duration=0.05).ctrl.tangential_friction_on


@pytest.mark.parametrize("size, flagged", [(0.99e3, False), (1.01e3, True)])
def test_the_absurd_measurement_bound_is_max_force(size, flagged):
    """|f_t| beyond TangentialFrictionModel.max_force (1 kN by default, the README's figure) is not obeyed; below it is."""
    assert _core.TangentialFrictionModel("measured").max_force == 1e3
    c = _controller(_core.TangentialFrictionModel("measured"))
    c.set_tangential_force("tip", np.array([size, 0.0, 0.0]))  # tangential to the tip's normal -z
    c.set_tangential_force("forearm", _tangential(F_T[1], CONTACTS[1][3]))
    st = c.compute_torques(Q0, V0, np.zeros(2), F_N)
    assert bool(st & int(mc.Status.INPUT_OUT_OF_RANGE)) == flagged
    assert np.any(c.tangential_state("tip")["applied"] != 0.0) != flagged

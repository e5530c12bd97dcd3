"""Joint friction: identification from a segment of the simulated PUMA (the plant's friction is
MuJoCo's frictionloss + damping; the controller never reads it) and the compensation torque.

The identification compares the torque the motors applied with the controller's rigid-body model
(Pinocchio, its own A, b, g) over each servo interval of a free-space sinusoid segment: what is
left is the friction. Reported against the robot file's parameters (the issue asks for a report,
not an exact match); with exact encoders and the same rigid-body model it comes out within 2 %."""
import re

import numpy as np
import pytest

import multicontact as mc
from multicontact import _core
from multicontact.friction_id import fit, identify, plant_friction


@pytest.fixture(scope="module")
def puma_estimate():
    return identify("paper_4_2_static")


def _file_friction():
    text = open(mc.model_path("puma560")).read()
    damping = [float(x) for x in re.findall(r'damping="([0-9.eE+-]+)"', text)]
    coulomb = [float(x) for x in re.findall(r'frictionloss="([0-9.eE+-]+)"', text)]
    return np.array(coulomb[-6:]), np.array(damping[-6:])


def test_identified_friction_matches_the_plant(puma_estimate):
    Fc, B = _file_friction()
    est = puma_estimate
    assert est.joints == [f"joint{i}" for i in range(1, 7)]
    assert (est.samples > 1000).all()
    np.testing.assert_allclose(est.coulomb, Fc, rtol=1e-3)  # the README: within 0.1 % (measured: 3 decimals)
    np.testing.assert_allclose(est.viscous, B, rtol=1e-3)   # (measured: at most 0.05 %, joint 2)
    # what `python -m multicontact.friction_id` prints beside the fit is the robot file's (the plant's)
    fc_plant, b_plant = plant_friction("paper_4_2_static")
    np.testing.assert_allclose(fc_plant, Fc, rtol=1e-12)
    np.testing.assert_allclose(b_plant, B, rtol=1e-12)


def test_fit_recovers_known_friction_from_synthetic_data():
    """The fit on a synthetic log of a 1-DOF 'robot' whose dynamics are known exactly."""
    class Robot:
        nq = nv = 1
        actuated_dofs = [0]

        def dynamics(self, q, v):
            return np.array([[2.0]]), np.zeros(1), np.array([3.0 * np.cos(q[0])])

    h = 0.002
    t = np.arange(0, 4, h)
    q = 0.3 * np.sin(2 * np.pi * t / 2.0)
    qd = np.gradient(q, h)
    Fc, B = 1.5, 0.4
    # tau applied over [t_k, t_k+1] = what the model and friction need there (delay 1)
    tau = np.zeros(len(t))
    for k in range(len(t) - 1):
        qm, vm = 0.5 * (q[k] + q[k + 1]), 0.5 * (qd[k] + qd[k + 1])
        tau[k - 1] = 2.0 * (qd[k + 1] - qd[k]) / h + 3.0 * np.cos(qm) + Fc * np.sign(vm) + B * vm
    log = {"t": t, "q": q[:, None], "qd": qd[:, None], "tau": tau[:, None]}
    est = fit(log, Robot(), delay_steps=1)
    assert est.coulomb[0] == pytest.approx(Fc, rel=1e-3)
    assert est.viscous[0] == pytest.approx(B, rel=1e-3)


def test_compensation_torque():
    f = _core.JointFrictionModel(coulomb=np.array([2.0, 1.0]), viscous=np.array([0.5, 0.0]), v_s=0.01, a_s=0.1,
                                 fraction=0.8)
    # moving fast: the Coulomb level in the direction of motion + viscous, times the fraction
    tau = f.torque(np.array([1.0, -1.0]), np.array([-5.0, 5.0]))
    np.testing.assert_allclose(tau, 0.8 * np.array([2.0 + 0.5, -1.0]), rtol=1e-9)
    # at rest: in the direction of the commanded acceleration
    tau = f.torque(np.zeros(2), np.array([1.0, -1.0]))
    np.testing.assert_allclose(tau, 0.8 * np.array([2.0, -1.0]) * np.tanh(10.0), rtol=1e-9)
    # continuous across zero velocity (no chatter on a noisy velocity)
    v = np.linspace(-0.05, 0.05, 2001)
    out = np.array([f.torque(np.array([x, x]), np.array([0.0, 0.0]))[0] for x in v])
    assert np.max(np.abs(np.diff(out))) < 0.02
    # the blend everywhere (the header's formula; the code's single expm1 form of w and tanh(v / v_s)),
    # from near rest (where 1 - w cancels) to fully moving, both signs
    v = np.concatenate([-np.geomspace(1e-12, 2.0, 400), [0.0], np.geomspace(1e-12, 2.0, 400)])
    a = np.linspace(-0.3, 0.3, v.size)
    got = np.array([f.torque(np.array([x, x]), np.array([y, y])) for x, y in zip(v, a)])
    w = np.exp(-np.abs(v) / 0.01)
    phi = (1.0 - w) * np.tanh(v / 0.01) + w * np.tanh(a / 0.1)
    np.testing.assert_allclose(got[:, 0], 0.8 * (2.0 * phi + 0.5 * v), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got[:, 1], 0.8 * phi, rtol=1e-12, atol=1e-15)
    # non-finite input: zero on that joint
    assert f.torque(np.array([np.nan, 0.0]), np.array([0.0, 1.0]))[0] == 0.0


@pytest.mark.parametrize("kw, what", [({"coulomb": np.array([-1.0])}, "coulomb"),
                                      ({"viscous": np.array([1.0, 2.0])}, "viscous"),
                                      ({"v_s": 0.0}, "v_s"), ({"fraction": 1.5}, "fraction")])
def test_bad_model_is_rejected(kw, what):
    args = {"coulomb": np.array([1.0]), "viscous": np.array([0.1])} | kw
    with pytest.raises(ValueError, match=what):
        _core.JointFrictionModel(**args)

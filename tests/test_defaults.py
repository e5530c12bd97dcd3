"""One place for each default: the values the README states are the C++ structs' defaults,
and the Python constructors (make_aob, the bindings' keyword defaults) hand over exactly those
(a default changed in one place and not the other fails here)."""
import numpy as np
import pytest

import multicontact as mc
from multicontact._core import AobParams, PiForceParams
from multicontact.force_control import DEFAULT_Q, design_aob, make_aob

AOB_FIELDS = ("Q", "window", "R_floor", "R_init", "fixed_R", "gate", "gate_accept", "gate_floor", "stuck_samples",
              "max_abs_reading", "v_max", "v_time", "variance_from_readings")


def test_aob_defaults_are_the_structs_and_the_readmes():
    p = AobParams()
    # README "Force control": Q = diag(1e-3, 1e-12, 1e-12, q_p = 1), N = 50, floor 1e-4 N^2, the
    # second-difference R; "Under faults": gate 56.7, 3 in a row accepted, 10 identical readings
    # stuck, |y| > 1e6 N a dropout, the normal-velocity bound optional (off)
    np.testing.assert_array_equal(p.Q, [1e-3, 1e-12, 1e-12, 1.0])
    assert (p.window, p.R_floor, p.variance_from_readings, p.fixed_R) == (50, 1e-4, False, False)
    assert (p.gate, p.gate_accept, p.stuck_samples, p.max_abs_reading) == (56.7, 3, 10, 1e6)
    assert p.v_max == np.inf
    np.testing.assert_array_equal(DEFAULT_Q, p.Q)
    made = make_aob(design_aob(0.23, 6000.0, 0.002)).params
    for k in AOB_FIELDS:
        np.testing.assert_array_equal(getattr(made, k), getattr(p, k), err_msg=k)


def test_pi_plausibility_defaults_match_the_aobs():
    p, a = PiForceParams(), AobParams()
    assert (p.stuck_samples, p.max_abs_reading) == (a.stuck_samples, a.max_abs_reading)


def test_lifecycle_and_posture_defaults():
    life = mc.ContactLifecycle()
    # README "Contact life cycle": k_sigma = 4, loss below 20 % of the command or moving away
    # faster than 5 cm/s, hold_time 0.2 s, approach_gain 20 1/s; off unless set
    assert (life.k_sigma, life.loss_fraction, life.loss_speed, life.hold_time, life.approach_gain) == \
        (4.0, 0.2, 0.05, 0.2, 20.0)
    assert not life.enabled
    # README "Conventions": posture kp = 0, kd = 10 1/s
    c = mc.Controller(mc.load_robot("puma560"))
    assert tuple(c.posture_gains) == (0.0, 10.0)
    # README "Safe stop" / "Hygiene": safe_stop_damping 10 1/s, sensor_fault_cycles 50, speeds
    # beyond 100 rad/s (no file limit) and commands beyond 1e4 N clamped: the binding's keyword
    # defaults are the C++ ControllerOptions' (the signature shows them)
    sig = mc.Controller.__init__.__doc__ or ""
    for k, v in (("safe_stop_damping", "10.0"), ("sensor_fault_cycles", "50"), ("max_joint_speed", "100.0"),
                 ("max_force_command", "10000.0"), ("contact_tolerance", "0.0001")):
        assert f"{k}: " in sig and v in sig.split(f"{k}: ", 1)[1].split(",", 1)[0], (k, sig)
    # a contact's life cycle set with only the period and noise takes the struct's constants
    c.add_point_contact("tip", "link6", [0, 0, 0.165], [0, 0, -1])
    c.set_force_controller("tip", 0, make_aob(design_aob(0.23, 6000.0, 0.002)))
    c.set_contact_lifecycle("tip", period=0.002, noise_variance=0.6)
    got = c.contact_lifecycle("tip")
    for k in ("k_sigma", "loss_fraction", "loss_speed", "hold_time", "approach_gain", "ramp_time", "release_time",
              "hold_speed", "max_approach_speed", "max_normal_speed", "normal_damping", "touch_speed_tol"):
        assert getattr(got, k) == pytest.approx(getattr(life, k)), k
    assert got.touch_threshold == pytest.approx(4.0 * np.sqrt(0.6))

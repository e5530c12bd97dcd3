"""Every quantity of eq. 1-25 against an independent dense computation (tests/reference.py)
with Pinocchio's Python bindings and numpy, at random states and contact sets."""
import numpy as np
import pytest

import multicontact as mc
from core_cases import make, random_state
from reference import Reference, rel_err

TOL = 1e-9
QUANTITIES_C = ["Jc", "Jc_dot_qdot", "Lambda_c_inv", "Lambda_c", "Jbar_c", "Nc_T", "mu_c", "p_c", "F_c"]
QUANTITIES_M = ["Jm", "Jm_dot_qdot", "Lambda_mc_inv", "Lambda_mc", "Jbar_mc", "mu_mc", "p_mc", "F_m"]


def well_conditioned_state(rng, robot, ctrl, m):
    for _ in range(200):
        q, v = random_state(rng, robot)
        ctrl.compute_torques(q, v, np.zeros(m), np.zeros(m))
        if ctrl.status == 0 and ctrl.contact_report["min_pivot"] > 1e-2 and (
                ctrl.task_report["rows"] == 0 or ctrl.task_report["min_pivot"] > 1e-2):
            return q, v
    pytest.skip("no well-conditioned state found")


@pytest.mark.parametrize("rows,task_rows", [(1, 0), (2, 2), (3, 2), (2, 4), (4, 1), (5, 1), (6, 0), (0, 3)])
def test_matches_reference(rows, task_rows):
    rng = np.random.default_rng(100 + 10 * rows + task_rows)
    ref = Reference()
    for trial in range(3):
        robot, ctrl, crefs, trefs = make(rows, task_rows, rng)
        m, k = ctrl.Jc.shape[0] if rows else 0, task_rows
        q, v = well_conditioned_state(rng, robot, ctrl, rows)
        f_star = rng.normal(0, 2.0, rows)
        f_hat = rng.normal(5.0, 1.0, rows)
        status = ctrl.compute_torques(q, v, f_star, f_hat)
        assert status == 0, mc.describe_status(status)
        out = ref.compute(q, v, crefs, trefs, f_star, f_hat, fm_star=ctrl.f_m_star)
        for name in QUANTITIES_C + (QUANTITIES_M if k else []) + ["Gamma"]:
            # N_c^T is exactly 0 for 6 rows on 6 DOF: compare it on the scale of I
            err = rel_err(getattr(ctrl, name), out[name], floor=1.0 if name == "Nc_T" else 1e-12)
            assert err < TOL, f"{name}: relative error {err:.2e} (rows={rows}, task rows={k}, trial {trial})"


def test_motion_command_is_pd_with_feedforward():
    rng = np.random.default_rng(7)
    robot, ctrl, crefs, trefs = make(2, 2, rng)
    q, v = random_state(rng, robot)
    ctrl.compute_torques(q, v, np.zeros(2), np.zeros(2))
    # joint4 row: x_dd + kp (x_d - q4) + kd (xd_d - v4) with the references of core_cases
    expected = 0.2 + 50.0 * (0.3 - q[3]) + 10.0 * (0.1 - v[3])
    assert ctrl.f_m_star[0] == pytest.approx(expected, rel=1e-12)
    assert ctrl.task_error[0] == pytest.approx(0.3 - q[3], rel=1e-12)


def test_dynamics_and_point_kinematics_match_pinocchio():
    import pinocchio as pin
    rng = np.random.default_rng(3)
    ref = Reference()
    robot = mc.load_robot("puma560")
    for _ in range(5):
        q, v = random_state(rng, robot)
        A, b, g = robot.dynamics(q, v)
        A_ref, h_ref, g_ref = ref.state(q, v)
        assert rel_err(A, A_ref) < 1e-12
        assert rel_err(b + g, h_ref) < 1e-12
        assert rel_err(g, g_ref) < 1e-12
        p_link = rng.uniform(-0.1, 0.1, 3)
        J, p, vel, bias = robot.point_kinematics(q, v, "link3", p_link)
        ref._q, ref._v = q, v
        Jv, av, p_ref, v_ref, *_ = ref.point_rows("link3", p_link)
        for a, b_ in ((J, Jv), (p, p_ref), (vel, v_ref), (bias, av)):
            assert rel_err(a, b_) < 1e-12

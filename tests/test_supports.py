"""Supports: the per-support checks (unilaterality, friction ratio, centre of pressure, yaw
moment) as numbers and status bits on crafted infeasible cases; supports that cannot hold
the base; bad input named in the error; handles."""
import numpy as np
import pytest

import multicontact as mc
from floating_cases import FloatingReference, floating_controller, gamma_of, hold_references

S = mc.Status
INFEASIBLE = S.SUPPORT_UNILATERAL | S.SUPPORT_FRICTION | S.SUPPORT_COP | S.SUPPORT_YAW


@pytest.fixture(scope="module")
def fref():
    return FloatingReference()


def standing(mode="least_tangential"):
    """The floating humanoid at its neutral pose, at rest, both soles flat at one height (the
    support frames are the world's), CoM and chest held where they are."""
    robot, ctrl = floating_controller(mode, hands=False)
    q = robot.neutral()
    for side in ("left", "right"):  # knees bent (straight legs cannot move the CoM up), soles flat
        for j, a in (("hip_pitch", -0.3), ("knee", 0.6), ("ankle_pitch", -0.3)):
            q[7 + robot.joint_names.index(f"{side}_{j}")] = a
    hold_references(ctrl, robot, q)
    return robot, ctrl, q


def run(ctrl, q):
    return ctrl.compute_torques(q, np.zeros(37), np.zeros(0), np.zeros(0))


def test_standing_default_is_feasible_and_shares_the_load(fref):
    robot, ctrl, q = standing()
    assert run(ctrl, q) == 0
    w = ctrl.support_wrenches
    weight = robot.total_mass * 9.81
    assert sum(x["normal_force"] for x in w) == pytest.approx(weight, rel=1e-9)
    for x in w:
        assert x["normal_force"] == pytest.approx(weight / 2, rel=1e-6)  # symmetric robot, symmetric stance
        assert x["friction_ratio"] < 1e-9 and abs(x["cop"][0]) < 0.1 and abs(x["cop"][1]) < 0.05
        assert x["violations"] == 0 and x["violated"] == []


def crafted(ctrl, q, delta):
    """Command f_s = (the default's f_s) + delta, delta an internal force (zero net wrench on
    the base), and return the status."""
    ctrl.set_internal_force_mode("least_tangential")
    run(ctrl, q)
    f0 = ctrl.support_forces.copy()
    Yb = ctrl.internal_force_basis
    np.testing.assert_allclose(Yb @ (Yb.T @ delta), delta, atol=1e-9 * np.abs(delta).max())  # internal
    ctrl.set_internal_force_mode("commanded")
    ctrl.set_internal_force_target(f0 + delta)
    status = run(ctrl, q)
    np.testing.assert_allclose(ctrl.support_forces, f0 + delta, atol=1e-8 * np.abs(f0 + delta).max())
    return status


def test_friction_bit_and_ratio(fref):
    """Tension along the line between the feet (f_y = +-T): zero net wrench, no motion change,
    |f_t| / (mu f_n) = T / (0.8 f_n) > 1 on both feet."""
    robot, ctrl, q = standing()
    run(ctrl, q)
    st = fref.state(q, np.zeros(37), hands=False)
    vd0, _ = fref.kkt(st, gamma_of(robot, ctrl.tau), np.zeros(0))
    fn = ctrl.support_wrenches[0]["normal_force"]
    T = 1.5 * 0.8 * fn
    delta = np.zeros(12)
    delta[1], delta[7] = T, -T
    status = crafted(ctrl, q, delta)
    assert status & S.SUPPORT_FRICTION and not status & (S.SUPPORT_UNILATERAL | S.SUPPORT_COP)
    for x in ctrl.support_wrenches:
        assert x["friction_ratio"] == pytest.approx(1.5, rel=1e-6)
        assert "SUPPORT_FRICTION" in x["violated"]
    vd, fs = fref.kkt(st, gamma_of(robot, ctrl.tau), np.zeros(0))
    np.testing.assert_allclose(vd, vd0, atol=1e-8)  # internal: the motion is the same
    np.testing.assert_allclose(fs, ctrl.support_forces, atol=1e-8 * np.abs(fs).max())


def test_centre_of_pressure_bit(fref):
    """Opposite pitch moments (m_y = +-M) move each CoP by p_x = m_y / f_n past X = 0.1 m."""
    robot, ctrl, q = standing()
    run(ctrl, q)
    fn = ctrl.support_wrenches[0]["normal_force"]
    cop0 = [np.array(x["cop"]) for x in ctrl.support_wrenches]
    assert all(abs(c[0]) < 0.05 for c in cop0)
    delta = np.zeros(12)
    delta[4], delta[10] = 0.15 * fn, -0.15 * fn
    status = crafted(ctrl, q, delta)
    assert status & S.SUPPORT_COP
    cops = [np.array(x["cop"]) for x in ctrl.support_wrenches]
    np.testing.assert_allclose(cops[0] - cop0[0], [0.15, 0.0], atol=1e-9)
    np.testing.assert_allclose(cops[1] - cop0[1], [-0.15, 0.0], atol=1e-9)
    assert all("SUPPORT_COP" in x["violated"] for x in ctrl.support_wrenches)
    # and p_y = -m_x / f_n within Y = 0.05 m is fine
    delta = np.zeros(12)
    delta[3], delta[9] = 0.04 * fn, -0.04 * fn
    assert not crafted(ctrl, q, delta) & S.SUPPORT_COP
    assert ctrl.support_wrenches[0]["cop"][1] - cop0[0][1] == pytest.approx(-0.04, abs=1e-9)


def test_unilateral_bit(fref):
    """Load moved from the right foot to the left one (balanced by roll moments at the
    ankles): past what the right foot carries it would have to pull."""
    robot, ctrl, q = standing()
    run(ctrl, q)
    fn = ctrl.support_wrenches[1]["normal_force"]
    Yb = ctrl.internal_force_basis
    e = np.zeros(12)
    e[2], e[8] = -1.0, 1.0  # more push on the left (f_z = -f_n), less on the right
    delta = Yb @ (Yb.T @ e)
    delta *= 1.3 * fn / delta[8]
    status = crafted(ctrl, q, delta)
    assert status & S.SUPPORT_UNILATERAL
    w = ctrl.support_wrenches
    assert w[1]["normal_force"] < 0 and "SUPPORT_UNILATERAL" in w[1]["violated"]
    assert w[0]["normal_force"] > 0 and "SUPPORT_UNILATERAL" not in w[0]["violated"]


def caron_yaw_bounds(w, mu=0.8, X=0.1, Y=0.05):
    """Bounds on the robot's m_z from Caron, Pham & Nakamura (ICRA 2015) on the floor's
    wrench (F, T) = -(f, m), F_z = f_n (docs/design/floating_base.md)."""
    F, T = -w[:3], -w[3:]
    tmin = -mu * (X + Y) * F[2] + abs(Y * F[0] - mu * T[0]) + abs(X * F[1] - mu * T[1])
    tmax = mu * (X + Y) * F[2] - abs(Y * F[0] + mu * T[0]) - abs(X * F[1] + mu * T[1])
    return -tmax, -tmin


def test_yaw_bit(fref):
    """Opposite yaw moments (m_z = +-M): inside, then beyond the yaw bounds of the wrench cone."""
    robot, ctrl, q = standing()
    run(ctrl, q)
    fn = ctrl.support_wrenches[0]["normal_force"]
    bound = 0.8 * (0.1 + 0.05) * fn  # with f_t = 0 and the CoP at the centre
    for scale, violated in ((0.5, False), (1.2, True)):
        delta = np.zeros(12)
        delta[5], delta[11] = scale * bound, -scale * bound
        status = crafted(ctrl, q, delta)
        assert bool(status & S.SUPPORT_YAW) == violated
        assert not status & (S.SUPPORT_FRICTION | S.SUPPORT_COP | S.SUPPORT_UNILATERAL)
        f = ctrl.support_forces
        for i, x in enumerate(ctrl.support_wrenches):
            lo, hi = caron_yaw_bounds(f[6 * i: 6 * i + 6])
            assert x["yaw_bounds"] == pytest.approx((lo, hi), rel=1e-9)
            assert x["yaw_moment"] == pytest.approx(f[6 * i + 5])
            assert ("SUPPORT_YAW" in x["violated"]) == (not lo <= x["yaw_moment"] <= hi) == violated


def test_f_min_is_the_unilateral_threshold():
    robot = mc.RobotModel.from_file(mc.model_path("humanoid31_floating"))
    ctrl = mc.Controller(robot)
    ctrl.add_plane_support("l", "left_foot", [0.02, 0, -0.1], half_size=(0.1, 0.05), f_min=400.0)
    ctrl.add_plane_support("r", "right_foot", [0.02, 0, -0.1], half_size=(0.1, 0.05), f_min=300.0)
    q = robot.neutral()
    status = run(ctrl, q)  # each foot carries about 342 N (no tasks: the posture holds the robot)
    assert status & S.SUPPORT_UNILATERAL
    assert [x["violated"] for x in ctrl.support_wrenches] == [["SUPPORT_UNILATERAL"], []]


def test_supports_that_do_not_restrain_the_base():
    robot = mc.RobotModel.from_file(mc.model_path("humanoid31_floating"))
    q = robot.neutral()
    ctrl = mc.Controller(robot)
    # no support at all
    with pytest.raises(ValueError, match=r"do not restrain the floating base.*rank 0 < 6"):
        ctrl.check_supports(q)
    assert run(ctrl, q) & S.BASE_NOT_RESTRAINED and np.isfinite(ctrl.tau).all()
    # two point feet: the roll about the line through them is free (rank 5)
    ctrl.add_point_support("l", "left_foot", [0.02, 0, -0.1])
    ctrl.add_point_support("r", "right_foot", [0.02, 0, -0.1])
    with pytest.raises(ValueError, match=r"supports \[l, r\] do not restrain the floating base.*rank 5 < 6"):
        ctrl.check_supports(q)
    status = run(ctrl, q)
    assert status & S.BASE_NOT_RESTRAINED and not ctrl.base_restrained
    assert np.isfinite(ctrl.tau).all() and np.isfinite(ctrl.support_forces).all()
    # a third point off that line (a hand on a rail) restrains it
    ctrl.add_point_support("hand", "left_hand", [0, 0, -0.06])
    ctrl.check_supports(q)
    assert not run(ctrl, q) & S.BASE_NOT_RESTRAINED and ctrl.base_restrained
    # one flat foot alone does
    one = mc.Controller(robot)
    one.add_plane_support("l", "left_foot", [0.02, 0, -0.1], half_size=(0.1, 0.05))
    one.check_supports(q)
    assert not run(one, q) & S.BASE_NOT_RESTRAINED


def test_bad_support_input_is_named():
    robot = mc.RobotModel.from_file(mc.model_path("humanoid31_floating"))
    ctrl = mc.Controller(robot)
    with pytest.raises(ValueError, match=r"support 'l': unknown link 'left_toe'.*known links: .*left_foot"):
        ctrl.add_plane_support("l", "left_toe", [0, 0, 0], half_size=(0.1, 0.05))
    with pytest.raises(ValueError, match=r"support 'l': a plane support needs the sole's half sizes"):
        ctrl.add_plane_support("l", "left_foot", [0, 0, 0])
    with pytest.raises(ValueError, match=r"support 'l': friction coefficient mu"):
        ctrl.add_plane_support("l", "left_foot", [0, 0, 0], mu=0.0, half_size=(0.1, 0.05))
    with pytest.raises(ValueError, match=r"support 'l': the support frame is not a rotation"):
        ctrl.add_plane_support("l", "left_foot", [0, 0, 0], rotation=np.diag([1, 1, -1.0]), half_size=(0.1, 0.05))
    with pytest.raises(ValueError, match=r"support 'l': f_min"):
        ctrl.add_point_support("l", "left_foot", [0, 0, 0], f_min=-1.0)
    ctrl.add_point_support("p", "left_foot", [0.1, 0, -0.1])
    with pytest.raises(ValueError, match=r"supports 'p' and 'q' are both on link 'left_foot'.*one plane support"):
        ctrl.add_point_support("q", "left_foot", [-0.1, 0, -0.1])
    with pytest.raises(ValueError, match=r"support 'p' already exists"):
        ctrl.add_point_support("p", "right_foot", [0, 0, 0])
    ctrl.remove_support("p")
    ctrl.add_plane_support("l", "left_foot", [0.02, 0, -0.1], half_size=(0.1, 0.05))
    with pytest.raises(ValueError, match=r"contact 'c' is on link 'left_foot', which support 'l' holds still"):
        ctrl.add_point_contact("c", "left_foot", [0, 0, 0], [0, 0, -1])
    with pytest.raises(ValueError, match=r"internal force target has 3 values, expected one per active support row \(6\)"):
        ctrl.set_internal_force_target([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"internal force mode 'qp' unknown"):
        ctrl.set_internal_force_mode("qp")
    with pytest.raises(ValueError, match=r"unknown support 'x'; supports: \[l\]"):
        ctrl.set_support_active("x", False)


def test_per_cycle_faults_are_bits_and_tau_is_finite():
    robot, ctrl = floating_controller()
    q = robot.neutral()
    q[9] = np.nan
    assert ctrl.compute_torques(q, np.zeros(37), np.zeros(3), np.zeros(3)) & S.NON_FINITE_STATE
    assert np.all(ctrl.tau == 0) and ctrl.tau.shape == (31,)
    q = robot.neutral()
    assert ctrl.compute_torques(q, np.zeros(37), np.array([np.inf, 0, 0]), np.zeros(3)) & S.NON_FINITE_COMMAND
    assert np.isfinite(ctrl.tau).all()


# --- handles -------------------------------------------------------------------------------

def test_handles_are_accepted_where_names_are():
    robot, ctrl = floating_controller(hands=False, tasks=False)
    hc = ctrl.add_point_contact("lh", "left_hand", [0, 0, -0.06], [1, 0, 0])
    ht = ctrl.add_com_task("com", [[0, 0, 1]], 10.0, 2.0)
    hs = ctrl.add_point_support("rail", "right_hand", [0, 0, -0.06])
    assert isinstance(hc, mc.ContactHandle) and isinstance(ht, mc.TaskHandle) and isinstance(hs, mc.SupportHandle)
    assert len({hc.id, ht.id, hs.id}) == 3
    ctrl.set_contact_geometry(hc, [0, 0, -0.05], [0, 1, 0])
    assert ctrl.contact_info(hc)["point"][2] == pytest.approx(-0.05)
    ctrl.set_task_reference(ht, [0.7])
    ctrl.set_task_gains(ht, 20.0, 4.0)
    assert ctrl.support_info(hs)["link"] == "right_hand"
    ctrl.set_support_active(hs, False)
    assert ctrl.support_rows[-1][0] == "right_sole"
    ctrl.remove_task(ht)
    with pytest.raises(ValueError, match=r"the motion task handle .* does not refer to a motion task of this controller"):
        ctrl.set_task_reference(ht, [0.7])
    # a new task does not take the removed one's handle
    ht2 = ctrl.add_com_task("com", [[0, 0, 1]], 10.0, 2.0)
    assert ht2.id != ht.id


def test_dependent_support_rows_are_reported():
    """SUPPORT_RANK_DEFICIENT: at the neutral pose every limb hangs straight, so both soles' and both hands'
    vertical velocities are the base's v_z + (w x r)_z alone, four rows in a 3-dimensional span: the support
    matrix (two plane feet, two hand points, 18 rows) has rank 17. The bit is set, the damped inverse
    keeps everything finite; bent elbows make the hands' rows independent and the bit goes."""
    robot = mc.RobotModel.from_file(mc.model_path("humanoid31_floating"))

    def four_supports(q):
        c = mc.Controller(robot)
        for side in ("left", "right"):
            c.add_plane_support(side[0], f"{side}_foot", [0.02, 0, -0.1], half_size=(0.1, 0.05))
            c.add_point_support(f"{side}_hand", f"{side}_hand", [0, 0, -0.06])
        return run(c, q), c

    q = robot.neutral()
    status, c = four_supports(q)
    assert status & S.SUPPORT_RANK_DEFICIENT, mc.describe_status(status)
    r = c.support_report
    assert (r["rows"], r["rank"]) == (18, 17) and r["regularized"]
    assert np.isfinite(c.tau).all() and np.isfinite(c.support_forces).all()
    for side in ("left", "right"):
        q[7 + robot.joint_names.index(f"{side}_elbow")] = -1.0
    status, c = four_supports(q)
    assert not status & S.SUPPORT_RANK_DEFICIENT and c.support_report["rank"] == 18, mc.describe_status(status)

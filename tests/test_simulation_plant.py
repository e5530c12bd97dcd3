"""Physics checks of the MuJoCo plant (multicontact.simulation)."""
from pathlib import Path

import numpy as np
import pytest

from multicontact.simulation import (FOREARM_AXIS_LINK3, FOREARM_RADIUS, Q_NOMINAL, TIP_RADIUS,
                                     Plant, SceneConfig, Surface)
from multicontact.simulation import contact_geometry as cg


def push_torque(plant, pushes, kd=2.0):
    """g(q) + sum J_i^T f_i n_i - kd qd, with MuJoCo's own Jacobians.
    pushes: list of (kind, name, f): kind 'site' (tool tips) or 'forearm'."""
    q, qd = plant.state()
    tau = plant.gravity() - kd * qd
    for kind, name, f in pushes:
        env = plant.envs[name]
        if kind == "site":
            J = plant.jacobian_site(env.robot_geom)[:3]
            tau += J.T @ (f * env.normal)
        else:
            c = forearm_estimate(plant)
            tau += plant.jacobian_point("link3", c["point_world"]).T @ (f * c["normal"])
    return tau


def forearm_estimate(plant):
    env = plant.envs["forearm_object"]
    shift = plant.mount_deflection("forearm_object") * env.normal
    edge = [p + shift for p in env.edge]
    return cg.capsule_edge_contact(FOREARM_AXIS_LINK3, FOREARM_RADIUS, plant.body_pose("link3"), edge, env.edge_radius)


def run(plant, pushes, steps):
    for _ in range(steps):
        plant.step(push_torque(plant, pushes))


def test_table_push_10N_settles():
    plant = Plant(SceneConfig(board=None, joint_coulomb=False))
    run(plant, [("site", "table", 10.0)], 750)  # 1.5 s
    y = plant.measure()  # noise free
    f = y["normal_forces"]["table"]
    assert f == pytest.approx(10.0, rel=0.03)
    tr = plant.true_contact_forces()["table"]
    assert tr["normal_force"] == pytest.approx(10.0, rel=0.03)
    # known N/m environment stiffness: mount deflection * k = force
    assert plant.envs["table"].stiffness * plant.mount_deflection("table") == pytest.approx(tr["normal_force"], rel=0.01)
    assert plant.mount_deflection("table") == pytest.approx(10.0 / 6000.0, rel=0.03)
    # wrist sensor sign: the robot pushes down on the table
    assert y["wrist_wrench"][2] == pytest.approx(-f, abs=1e-6)
    # spherical tip contact point estimate vs MuJoCo's contact
    pose = plant.body_pose("link6")
    _, p_est = cg.sphere_tip_contact(plant.model.site('tip_table').pos, TIP_RADIUS, plant.envs["table"].normal, pose)
    assert len(tr["points"]) == 1
    assert np.linalg.norm(tr["points"][0] - p_est) < 1e-3


def test_sensor_noise_variance():
    plant = Plant(SceneConfig(board=None, forearm_object=Surface(), joint_coulomb=False), noise_variance=0.6)
    clean = plant.measure()["normal_forces"]
    rng = np.random.default_rng(42)
    samples = np.array([[plant.measure(rng)["normal_forces"][k] - clean[k] for k in ("table", "forearm_object")]
                        for _ in range(4000)])
    np.testing.assert_allclose(samples.var(axis=0), 0.6, rtol=0.08)
    np.testing.assert_allclose(samples.mean(axis=0), 0.0, atol=0.05)
    # seeded: reproducible
    a = plant.measure(np.random.default_rng(1))["wrist_wrench"]
    b = plant.measure(np.random.default_rng(1))["wrist_wrench"]
    np.testing.assert_array_equal(a, b)
    plant.noise_variance = 2.0
    s = np.array([plant.measure(rng)["wrist_wrench"][:3] for _ in range(3000)])
    np.testing.assert_allclose(s.var(axis=0), 2.0, rtol=0.1)


@pytest.mark.parametrize("dq1", [0.0, 0.03])
def test_forearm_contact_estimate_matches_mujoco(dq1):
    plant = Plant(SceneConfig(table=None, board=None, forearm_object=Surface(stiffness=3000.0), joint_coulomb=False))
    plant.reset(Q_NOMINAL + np.array([dq1, 0, 0, 0, 0, 0]))
    run(plant, [("forearm", "forearm_object", 8.0)], 500)
    tr = plant.true_contact_forces()["forearm_object"]
    assert len(tr["points"]) == 1
    c = forearm_estimate(plant)
    assert np.linalg.norm(c["point_world"] - tr["points"][0]) < 3e-3
    con = [x for x in plant.contacts() if x["geom2"] == "forearm_object_surface"][0]
    assert con["geom1"] == "forearm"
    assert con["frame"][0] @ c["normal"] > 0.999
    # the pushed force is reached and matches the mount spring
    assert tr["normal_force"] == pytest.approx(8.0, rel=0.05)
    assert tr["spring_force"] == pytest.approx(tr["normal_force"], rel=0.02)
    # the sensor under the plate reads the force its mount transmits (k x + c xdot): at rest the
    # contact force up to the plate's inertia, and exactly sensors.mount_force
    from multicontact.simulation import sensors
    env = plant.envs["forearm_object"]
    meas = plant.measure()["normal_forces"]["forearm_object"]
    assert meas == pytest.approx(sensors.mount_force(plant.model, plant.data, env) @ env.normal, rel=1e-9)
    assert meas == pytest.approx(tr["normal_force"], rel=0.02)
    # contact point on the link (link3 frame): on the +x side of the forearm capsule
    np.testing.assert_allclose(c["point_link"][[0, 2]], [0.0203 + FOREARM_RADIUS, 0.15005], atol=2e-3)


def test_joint_coulomb_friction_holds_small_torque():
    cfg = dict(table=None, board=None)
    for coulomb, moves in ((True, False), (False, True)):
        plant = Plant(SceneConfig(joint_coulomb=coulomb, **cfg))
        q0 = plant.state()[0]
        fl = plant.model.dof_frictionloss[0] if coulomb else 25.9836
        for _ in range(250):  # 0.5 s
            tau = plant.gravity()
            tau[0] += 0.5 * fl  # half the Coulomb level on joint 1
            plant.step(tau)
        dq = abs(plant.state()[0][0] - q0[0])
        if moves:
            assert dq > 0.02
        else:
            assert dq < 1e-3
    assert np.all(Plant(SceneConfig(**cfg)).model.dof_frictionloss[:6] > 0)


def test_torque_applied_one_period_late():
    plant = Plant(SceneConfig(table=None, board=None, joint_coulomb=False))
    g = plant.gravity()
    kick = g + np.array([0, 0, 0, 0, 0, 1.0])
    plant.step(kick)  # period 0 runs on tau0 = g(q0)
    np.testing.assert_allclose(plant.applied_tau, g)
    assert abs(plant.state()[1][5]) < 1e-6
    plant.step(g)  # period 1 runs on the kick
    np.testing.assert_allclose(plant.applied_tau, kick)
    assert plant.state()[1][5] > 1e-3
    assert plant.time == pytest.approx(0.004)

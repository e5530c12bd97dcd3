"""The core on a branched tree (humanoid31: 31 DOF, five branches): the L^T L tree
factorisation and the sparse row solves must give the same quantities as the dense
reference, with 12 contact rows spread over feet, hands, forearm, head and chest."""
import numpy as np
import pytest

import multicontact as mc
from core_cases import add_contacts
from reference import RefTask, Reference, rel_err
from test_core_reference import QUANTITIES_C, QUANTITIES_M

X, Y, Z = np.eye(3)
CONTACTS = [  # name, kind, link, point, normal, axes  (as bench/setups.hpp)
    ("left_foot", "plane", "left_foot", [0.02, 0, -0.1], -Z, [X, Y]),
    ("right_foot", "plane", "right_foot", [0.02, 0, -0.1], -Z, [X, Y]),
    ("left_hand", "point", "left_hand", [0, 0, -0.06], X, []),
    ("right_hand", "line", "right_hand", [0, 0, -0.06], -Y, [X]),
    ("left_forearm", "point", "left_elbow_link", [0, 0, -0.03], Y, []),
    ("head", "point", "head", [0.05, 0, 0.05], X, []),
    ("chest", "point", "chest", [0.1, 0, 0.0], X, []),
]


@pytest.fixture(scope="module")
def setup():
    robot = mc.load_robot("humanoid31")
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 0.0)
    refs = add_contacts(ctrl, CONTACTS)
    ctrl.add_joint_task("joints", ["neck_yaw", "right_wrist_yaw"], 100.0, 20.0)
    ctrl.add_point_task("left_hand_yz", "left_hand", [0, 0, -0.06], [[0, 1, 0], [0, 0, 1]], 100.0, 20.0)
    ctrl.set_task_reference("joints", [0.1, -0.2], [0.3, 0.0], [1.0, 0.5])
    ctrl.set_task_reference("left_hand_yz", [0.3, 1.1])
    trefs = [RefTask("joint", joints=[robot.joint_names.index(j) for j in ("neck_yaw", "right_wrist_yaw")]),
             RefTask("point", link="left_hand", point=np.array([0, 0, -0.06]), axes=np.array([[0, 1, 0], [0, 0, 1.0]]))]
    ref = Reference(mc.model_path("humanoid31"))
    return robot, ctrl, refs, trefs, ref


def test_branched_tree_matches_dense_reference(setup):
    robot, ctrl, crefs, trefs, ref = setup
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(20):
        q = rng.normal(0, 0.3, robot.nq)
        v = rng.normal(0, 0.5, robot.nv)
        m = len(ctrl.contact_rows)
        assert m == 12
        f_star, f_hat = rng.normal(0, 1, m), rng.normal(5, 1, m)
        status = ctrl.compute_torques(q, v, f_star, f_hat)
        if status:  # skip the rare ill-conditioned draw
            continue
        out = ref.compute(q, v, crefs, trefs, f_star, f_hat, fm_star=ctrl.f_m_star)
        for name in QUANTITIES_C + QUANTITIES_M + ["Gamma"]:  # every quantity, as on the PUMA560
            err = rel_err(getattr(ctrl, name), out[name], floor=1.0 if name == "Nc_T" else 1e-12)
            assert err < 1e-9, f"{name}: {err:.2e}"
        checked += 1
    assert checked >= 10


def test_floating_base_matches_dense_reference(tmp_path):
    """humanoid31 with a free-flyer root (MJCF freejoint: nq = 38, nv = 37): the 6-DOF root
    joint is a chain of six dofs in the tree factorisation. Without supports the paper's law
    is computed as on a fixed base (Gamma includes a base wrench); no motor can produce that
    part, which the status says (BASE_NOT_RESTRAINED), and tau is the 31 actuated entries."""
    src = open(mc.model_path("humanoid31")).read()
    path = tmp_path / "humanoid31_free.xml"
    path.write_text(src.replace('<body name="pelvis" pos="0 0 1.0">',
                                '<body name="pelvis" pos="0 0 1.0">\n      <freejoint name="root"/>'))
    robot = mc.RobotModel.from_file(str(path))
    assert (robot.nq, robot.nv) == (38, 37)
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 0.0)
    crefs = add_contacts(ctrl, CONTACTS[:3])
    ctrl.add_orientation_task("head", "head", 10.0, 5.0)
    trefs = [RefTask("orientation", link="head")]
    ref = Reference(str(path))
    rng = np.random.default_rng(1)
    q = robot.neutral()
    q[7:] += rng.normal(0, 0.2, robot.nq - 7)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)  # Pinocchio's x, y, z, w
    v = rng.normal(0, 0.3, robot.nv)
    m = len(ctrl.contact_rows)
    f_star, f_hat = rng.normal(0, 1, m), rng.normal(5, 1, m)
    assert ctrl.compute_torques(q, v, f_star, f_hat) == mc.Status.BASE_NOT_RESTRAINED
    assert robot.floating_base and robot.na == 31 and list(robot.actuated_dofs) == list(range(6, 37))
    np.testing.assert_array_equal(ctrl.tau, ctrl.Gamma[6:])
    out = ref.compute(q, v, crefs, trefs, f_star, f_hat, fm_star=ctrl.f_m_star)
    # p_mc is zero here (free fall, A^-1 g a uniform translation, does not turn the head): measured on 1.0
    for name in QUANTITIES_C + QUANTITIES_M + ["Gamma"]:
        err = rel_err(getattr(ctrl, name), out[name], floor=1.0 if name in ("Nc_T", "p_mc") else 1e-12)
        assert err < 1e-9, f"{name}: {err:.2e}"

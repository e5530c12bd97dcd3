"""Contact point / normal estimation from geometry (simulation/contact_geometry.py).

* The servo-rate estimators (make_estimator: C++, cpp/simulation/contact_geometry.cpp) agree
  with the numpy references (ref_*) to 1e-12 at random poses, deep penetrations and line / face
  contacts included.
* Each supported pair agrees with MuJoCo's own collision of the same two geoms at slightly
  penetrating poses (0.5-2 mm).  MuJoCo's contact.pos is the midpoint between the surfaces,
  our point is on the robot's surface: p_est - pen/2 n is compared.  MuJoCo 4.0.1's analytic
  primitive pairs (everything here but capsule-cylinder) agree to round-off (measured ~1e-14 rad
  and ~1e-16 m); capsule-cylinder goes through its general convex solver (measured 1.5e-5 rad,
  8.4e-7 m over 400 poses).
"""
import dataclasses
import zlib

import mujoco
import numpy as np
import pytest

from multicontact import _core
from multicontact.simulation import contact_geometry as cg

# ---------------------------------------------------------------------------- helpers


def _rand_rot(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


def _rotvec(v):
    v = np.asarray(v, float)
    th = np.linalg.norm(v)
    q = np.r_[1.0, 0, 0, 0] if th == 0 else np.r_[np.cos(th / 2), np.sin(th / 2) * v / th]
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


def _align(a, t, spin=0.0):
    """A rotation mapping the direction a to the direction t, then spun by ``spin`` about t."""
    a, t = np.asarray(a, float) / np.linalg.norm(a), np.asarray(t, float) / np.linalg.norm(t)
    c, ax = a @ t, np.cross(a, t)
    if np.linalg.norm(ax) < 1e-12:
        ax = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
        R0 = _rotvec(np.pi * ax / np.linalg.norm(ax)) if c < 0 else np.eye(3)
    else:
        R0 = _rotvec(np.arctan2(np.linalg.norm(ax), c) * ax / np.linalg.norm(ax))
    return _rotvec(spin * t) @ R0


def _angle(a, b):
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


def _f3(v):
    return " ".join(repr(float(x)) for x in v)


def _quat(R):
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, float).reshape(-1))
    return q


def _geom_xml(shape, name):
    if isinstance(shape, cg.Sphere):
        return f'<geom name="{name}" type="sphere" size="{shape.radius!r}" pos="{_f3(shape.centre)}"/>'
    if isinstance(shape, (cg.Capsule, cg.Cylinder)):
        kind = "capsule" if isinstance(shape, cg.Capsule) else "cylinder"
        return (f'<geom name="{name}" type="{kind}" size="{shape.radius!r}" '
                f'fromto="{_f3(shape.p0)} {_f3(shape.p1)}"/>')
    if isinstance(shape, cg.Box):
        return (f'<geom name="{name}" type="box" size="{_f3(shape.half_sizes)}" pos="{_f3(shape.centre)}" '
                f'quat="{_f3(_quat(shape.rotation))}"/>')
    if isinstance(shape, cg.Plane):   # MuJoCo's plane faces +z of its frame: the robot's side, -normal
        return (f'<geom name="{name}" type="plane" size="0 0 1" pos="{_f3(shape.point)}" '
                f'zaxis="{_f3(-np.asarray(shape.normal))}"/>')
    raise TypeError(shape)


class _Scene:
    """The robot primitive on a free body, the object primitive fixed in the world."""

    def __init__(self, robot, obj):
        xml = (f'<mujoco><option gravity="0 0 0"/><worldbody>{_geom_xml(obj, "object")}'
               f'<body name="robot"><freejoint/>{_geom_xml(robot, "robot")}</body></worldbody></mujoco>')
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        self.gid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, "robot")
        self.bid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, "robot")

    def contacts(self, p, R):
        """mj_forward at the robot pose (p, R); (xpos, xmat9, [(pos, normal robot->object, dist)])."""
        d = self.d
        d.qpos[:3], d.qpos[3:7] = p, _quat(R)
        mujoco.mj_forward(self.m, d)
        out = []
        for c in d.contact[:d.ncon]:
            sign = 1.0 if c.geom[0] == self.gid else -1.0        # frame[:3] points geom1 -> geom2
            out.append((np.array(c.pos), sign * np.array(c.frame[:3]), float(c.dist)))
        return d.xpos[self.bid].tolist(), d.xmat[self.bid].tolist(), out


# ---------------------------------------------------------------------------- shapes and pairs
ROBOT = {
    "sphere": cg.Sphere([0.01, 0.02, 0.1], 0.02),
    "capsule": cg.Capsule([0.0, 0.0, 0.05], [0.02, 0.0, 0.3], 0.03),
    "box": cg.Box([0.01, 0.0, 0.1], _rotvec([0.3, -0.2, 0.5]), [0.05, 0.03, 0.02]),
}
OBJECT = {
    "plane": cg.Plane([0.1, -0.2, 0.2], [0.1, 0.2, -1.0]),
    "box": cg.Box([0.1, 0.0, 0.3], _rotvec([0.2, 0.4, -0.1]), [0.1, 0.07, 0.05]),
    "capsule": cg.Capsule([0.0, -0.2, 0.3], [0.1, 0.2, 0.35], 0.025),
    "cylinder": cg.Cylinder([0.0, -0.2, 0.3], [0.1, 0.2, 0.35], 0.025),
}
PAIRS = [f"{r}-{o}" for r in ROBOT for o in OBJECT if f"{r}-{o}" in cg.SUPPORTED_PAIRS]

# MuJoCo agreement per pair: (normal [rad], midpoint-corrected point [m], dist [m]); see the module
# docstring for the measured values.
MJ_TOL = {pair: (1e-8, 1e-8, 1e-9) for pair in PAIRS}
MJ_TOL["capsule-cylinder"] = (1e-4, 1e-5, 1e-6)


def _shapes(pair):
    r, o = pair.split("-")
    return ROBOT[r], OBJECT[o]


def _centre_of(obj):
    if isinstance(obj, cg.Plane):
        return np.zeros(3)
    if isinstance(obj, cg.Box):
        return np.asarray(obj.centre)
    return 0.5 * (np.asarray(obj.p0) + np.asarray(obj.p1))


def _random_start(rng, obj):
    v = rng.normal(size=3)
    return _centre_of(obj) + 0.45 * v / np.linalg.norm(v)


def _penetrating_pose(rng, robot, obj, pen):
    """A random pose at which the nominal shapes penetrate by ``pen`` at a single, well-defined
    point: random orientation and position, the gap measured by the reference, the link moved
    along the normal (that keeps the closest features).  Rejected: starts inside the object,
    line / face contacts (the blend band) and, for MuJoCo to see one point, any second support
    point less than pen + 1 mm above the deepest; for a cylinder, contacts off its round side."""
    for _ in range(1000):
        R, p = _rand_rot(rng), _random_start(rng, obj)
        ref = cg.reference_contact(robot, obj, p, R)
        if not isinstance(obj, cg.Plane) and ref.gap <= 0.0:
            continue
        p = p + (ref.gap + pen) * ref.normal
        ref = cg.reference_contact(robot, obj, p, R)
        wide = cg.reference_contact(robot, obj, p, R, tol=pen + 1e-3)
        sharp = cg.reference_contact(robot, obj, p, R, tol=0.0)
        if abs(ref.gap + pen) > 1e-9 or np.abs(wide.point_world - sharp.point_world).max() > 1e-12:
            continue
        if isinstance(obj, cg.Cylinder):
            b0, v = np.asarray(obj.p0), np.subtract(obj.p1, obj.p0)
            if not 0.15 < (ref.point_world - b0) @ v / (v @ v) < 0.85:
                continue
        return p, R
    raise AssertionError("no pose found")


# ---------------------------------------------------------------------------- fast == reference

def _special_poses(pair, rng):
    """Poses for the branches random ones rarely reach: deep penetration, line / face contacts."""
    robot, obj = _shapes(pair)
    poses = []
    if isinstance(obj, cg.Plane):
        n = np.asarray(obj.normal)
        if isinstance(robot, cg.Capsule):                 # nearly parallel: inside the blend band
            axis = np.subtract(robot.p1, robot.p0)
            for tilt in (0.0, 1e-3, -2e-3, 3e-3, 5e-3):
                perp = np.cross(n, rng.normal(size=3))
                R = _rotvec(tilt * np.cross(perp, n) / np.linalg.norm(perp)) @ _align(axis, perp)
                poses.append((rng.normal(0, 0.1, 3), R))
        if isinstance(robot, cg.Box):                     # faces and edges nearly flat
            Rb = np.asarray(robot.rotation)
            for k in range(3):
                for tilt in (0.0, 2e-3, 8e-3):
                    R = _rotvec(tilt * Rb[:, (k + 1) % 3]) @ _align(Rb[:, k], n, rng.uniform(0, 6))
                    poses.append((rng.normal(0, 0.1, 3), R))
    if isinstance(obj, cg.Box):
        b, Rb, h = np.asarray(obj.centre), np.asarray(obj.rotation), np.asarray(obj.half_sizes)
        for _ in range(10):                               # the robot's centre / axis end inside
            R = _rand_rot(rng)
            inside = b + Rb @ (h * rng.uniform(-0.95, 0.95, 3))
            ref_pt = robot.centre if isinstance(robot, cg.Sphere) else robot.p1
            poses.append((inside - R @ np.asarray(ref_pt), R))
        if isinstance(robot, cg.Capsule):                 # lying (nearly) flat on a face
            axis = np.subtract(robot.p1, robot.p0)
            mid = 0.5 * np.add(robot.p0, robot.p1)
            for tilt in (0.0, 1e-3, -3e-3, 0.2):
                R = _rotvec(tilt * Rb[:, 1]) @ _align(axis, Rb @ [1.0, 0.1, 0.0], 0.4)
                poses.append((b + Rb @ [0.0, 0.0, h[2] + robot.radius + 1e-3] - R @ mid, R))
    return poses


@pytest.mark.parametrize("pair", PAIRS)
def test_fast_estimator_matches_numpy_reference(pair):
    rng = np.random.default_rng(zlib.crc32(pair.encode()))
    robot, obj = _shapes(pair)
    est = cg.make_estimator(robot, obj)
    poses = [(_centre_of(obj) + rng.normal(0, 0.25, 3), _rand_rot(rng)) for _ in range(300)]
    poses += _special_poses(pair, rng)
    for p, R in poses:
        ref = cg.reference_contact(robot, obj, p, R)
        pl, n, pw = est(p.tolist(), R.reshape(-1).tolist())
        assert all(type(x) is float for v in (pl, n, pw) for x in v) and len(pl) == len(n) == len(pw) == 3
        np.testing.assert_allclose(pl, ref.point_link, atol=1e-12, rtol=0)
        np.testing.assert_allclose(n, ref.normal, atol=1e-12, rtol=0)
        np.testing.assert_allclose(pw, ref.point_world, atol=1e-12, rtol=0)
        np.testing.assert_allclose(np.linalg.norm(n), 1.0, atol=1e-12)
        np.testing.assert_allclose(pw, p + R @ ref.point_link, atol=1e-12, rtol=0)


# ---------------------------------------------------------------------------- against MuJoCo

def _check_against_mujoco(pair, robot, obj, p, R, contacts_used, tol, scene=None):
    scene = scene or _Scene(robot, obj)
    est = cg.make_estimator(robot, obj)
    xpos, xmat, cons = scene.contacts(p, R)
    assert cons, f"{pair}: MuJoCo sees no contact"
    ref = cg.reference_contact(robot, obj, xpos, xmat)
    pen = -ref.gap
    pl, n, pw = est(xpos, xmat)
    n, pw = np.array(n), np.array(pw)
    use = contacts_used(cons)
    n_mj = np.mean([c[1] for c in use], axis=0)
    p_mj = np.mean([c[0] for c in use], axis=0)
    tol_n, tol_p, tol_d = tol
    assert _angle(n, n_mj) <= tol_n, (pair, _angle(n, n_mj))
    assert np.linalg.norm(pw - 0.5 * pen * n - p_mj) <= tol_p, (pair, np.linalg.norm(pw - 0.5 * pen * n - p_mj))
    assert np.linalg.norm(pw - p_mj) <= pen + 1e-4                      # the plain criterion
    assert max(abs(c[2] + pen) for c in use) <= tol_d, (pair, [c[2] for c in use], pen)


@pytest.mark.parametrize("pair", PAIRS)
def test_single_point_contact_matches_mujoco(pair):
    rng = np.random.default_rng(1 + zlib.crc32(pair.encode()))
    robot, obj = _shapes(pair)
    scene = _Scene(robot, obj)

    def the_contact(cons):
        # MuJoCo's capsule-box emits some edge / vertex contacts twice (identical copies)
        for c in cons[1:]:
            np.testing.assert_allclose(c[0], cons[0][0], atol=1e-12)
            np.testing.assert_allclose(c[1], cons[0][1], atol=1e-12)
        if pair != "capsule-box":
            assert len(cons) == 1, (pair, len(cons))
        return cons[:1]

    for _ in range(20):
        pen = rng.uniform(5e-4, 2e-3)
        p, R = _penetrating_pose(rng, robot, obj, pen)
        _check_against_mujoco(pair, robot, obj, p, R, the_contact, MJ_TOL[pair], scene)


def _settle(robot, obj, R, p, pen=1e-3):
    ref = cg.reference_contact(robot, obj, p, R)
    return p + (ref.gap + pen) * ref.normal


def _flat_cases():
    rng = np.random.default_rng(5)
    cap, box, plane = ROBOT["capsule"], ROBOT["box"], OBJECT["plane"]
    n = np.asarray(plane.normal)
    axis, mid = np.subtract(cap.p1, cap.p0), 0.5 * np.add(cap.p0, cap.p1)
    cases = []
    perp = np.cross(n, rng.normal(size=3))
    R = _align(axis, perp)
    cases.append(("capsule-plane parallel (2 contacts)", cap, plane, R, _settle(cap, plane, R, np.zeros(3)), 2))
    for rot in (np.eye(3), _rotvec([0.2, 0.4, -0.1])):
        top = cg.Box([0.1, 0.0, 0.3], rot, [0.3, 0.1, 0.05])
        R = _align(axis, rot @ [1.0, 0.3, 0.0], 0.3)
        p0 = np.asarray(top.centre) + rot @ [0.0, 0.0, 0.2] - R @ mid
        cases.append(("capsule flat on a box face (2 contacts)", cap, top, R, _settle(cap, top, R, p0), 2))
    Rb = np.asarray(box.rotation)
    for k, sg in ((2, 1.0), (0, -1.0), (1, 1.0)):
        R = _align(sg * Rb[:, k], n, rng.uniform(0, 6))
        cases.append((f"box-plane face {k}{sg:+.0f} (4 contacts)", box, plane, R,
                      _settle(box, plane, R, np.zeros(3)), 4))
    R = _align(Rb[:, 2], n, 0.4) @ _rotvec(0.5 * Rb[:, 0])
    cases.append(("box-plane edge (2 contacts)", box, plane, R, _settle(box, plane, R, np.zeros(3)), 2))
    return cases


@pytest.mark.parametrize("case", _flat_cases(), ids=lambda c: c[0])
def test_line_and_face_contacts_match_mean_of_mujoco_contacts(case):
    """A capsule lying on a plane or a box face (MuJoCo: one contact per end), a box face or edge
    on a plane (one per vertex): the estimate is the mean of MuJoCo's contacts."""
    name, robot, obj, R, p, ncon = case
    pair = f"{type(robot).__name__.lower()}-{type(obj).__name__.lower()}"

    def all_of_them(cons):
        assert len(cons) == ncon, (name, len(cons))
        return cons

    _check_against_mujoco(pair, robot, obj, p, R, all_of_them, MJ_TOL[pair])


def test_sphere_centre_inside_box_matches_mujoco():
    """Deep penetration (centre inside the box): the face of least penetration, as MuJoCo."""
    rng = np.random.default_rng(11)
    robot, obj = ROBOT["sphere"], OBJECT["box"]
    scene, est = _Scene(robot, obj), cg.make_estimator(robot, obj)
    b, Rb, h = np.asarray(obj.centre), np.asarray(obj.rotation), np.asarray(obj.half_sizes)
    for _ in range(10):
        R = _rand_rot(rng)
        p = b + Rb @ (h * rng.uniform(-0.9, 0.9, 3)) - R @ np.asarray(robot.centre)
        xpos, xmat, cons = scene.contacts(p, R)
        assert len(cons) == 1
        ref = cg.reference_contact(robot, obj, xpos, xmat)
        assert ref.gap < -robot.radius
        pl, n, pw = est(xpos, xmat)
        assert _angle(np.array(n), cons[0][1]) < 1e-8
        np.testing.assert_allclose(np.array(pw) + 0.5 * ref.gap * np.array(n), cons[0][0], atol=1e-8)
        assert abs(cons[0][2] - ref.gap) < 1e-9


# ---------------------------------------------------------------------------- smooth line contacts

def _sweep(robot, obj, make_pose, tilts):
    """The estimated contact point (link frame) along a sweep of poses; for a capsule, as the
    parameter s of its axis point (the surface point less radius * normal) instead."""
    est = cg.make_estimator(robot, obj)
    out = []
    for t in tilts:
        p, R = make_pose(t)
        pl, n, _ = est(p.tolist(), R.reshape(-1).tolist())
        if isinstance(robot, cg.Capsule):
            axis = np.subtract(robot.p1, robot.p0)
            a = np.array(pl) - robot.radius * R.T @ np.array(n)
            out.append((a - np.asarray(robot.p0)) @ axis / (axis @ axis))
        else:
            out.append(pl)
    return np.array(out)


def test_capsule_plane_line_contact_is_smooth():
    """Parallel axis: the middle of the axis; ends more than tol apart in depth: the deeper end
    exactly; in between the point slides without a jump (unlike capsule_plane_contact)."""
    cap, plane = ROBOT["capsule"], OBJECT["plane"]
    n = np.asarray(plane.normal)
    axis = np.subtract(cap.p1, cap.p0)
    L = np.linalg.norm(axis)
    perp = np.cross(n, [1.0, 0.0, 0.0])
    perp /= np.linalg.norm(perp)
    R0 = _align(axis, perp)
    tilt_axis = np.cross(perp, n)
    tilts = np.linspace(-3 * cg.LINE_TOL / L, 3 * cg.LINE_TOL / L, 601)
    s = _sweep(cap, plane, lambda t: (np.zeros(3), _rotvec(t * tilt_axis) @ R0), tilts)
    np.testing.assert_allclose(s[300], 0.5, atol=1e-12)
    assert np.ptp(s[:150]) < 1e-12 and np.ptp(s[-150:]) < 1e-12 and abs(s[0] - s[-1]) == pytest.approx(1.0)
    assert np.abs(np.diff(s)).max() < 0.02               # 601 samples: no jump along the way
    # where it is not blended, the point is the deeper end's surface point
    p, R = np.zeros(3), _rotvec(tilts[0] * tilt_axis) @ R0
    old = cg.capsule_plane_contact((cap.p0, cap.p1), cap.radius, (p, R), plane.point, plane.normal)
    np.testing.assert_allclose(cg.make_estimator(cap, plane)(p.tolist(), R.reshape(-1).tolist())[0],
                               old["point_link"], atol=1e-12)


def test_box_plane_contact_moves_continuously():
    box, plane = ROBOT["box"], OBJECT["plane"]
    n = np.asarray(plane.normal)
    Rb, h, c = np.asarray(box.rotation), np.asarray(box.half_sizes), np.asarray(box.centre)
    R0 = _align(Rb[:, 2], n, 0.3)                        # face +z flat: its centre
    tilt_axis = R0 @ Rb[:, 0]
    tilts = np.linspace(0.0, 4 * cg.LINE_TOL / (2 * h[1]), 401)
    pts = _sweep(box, plane, lambda t: (np.zeros(3), _rotvec(t * tilt_axis) @ R0), tilts)
    np.testing.assert_allclose(pts[0], c + Rb @ [0.0, 0.0, h[2]], atol=1e-12)
    assert np.abs(np.diff(pts, axis=0)).max() < 0.03 * h[1]
    # tilted past the band about one box axis: the middle of the deepest edge
    edge_mid = [c + Rb @ [0.0, sy * h[1], h[2]] for sy in (-1.0, 1.0)]
    assert min(np.linalg.norm(pts[-1] - e) for e in edge_mid) < 1e-12


def test_capsule_box_flat_on_face_is_smooth():
    cap = ROBOT["capsule"]
    rot = _rotvec([0.2, 0.4, -0.1])
    top = cg.Box([0.1, 0.0, 0.3], rot, [0.3, 0.1, 0.05])
    axis, mid = np.subtract(cap.p1, cap.p0), 0.5 * np.add(cap.p0, cap.p1)
    L = np.linalg.norm(axis)
    R0 = _align(axis, rot @ [1.0, 0.2, 0.0], 0.5)
    tilt_axis = np.cross(R0 @ axis, rot[:, 2])
    tilt_axis /= np.linalg.norm(tilt_axis)

    def pose(t):
        R = _rotvec(t * tilt_axis) @ R0
        return np.asarray(top.centre) + rot @ [0.0, 0.0, 0.2] - R @ mid, R

    tilts = np.linspace(-3 * cg.LINE_TOL / L, 3 * cg.LINE_TOL / L, 601)
    s = _sweep(cap, top, pose, tilts)
    np.testing.assert_allclose(s[300], 0.5, atol=1e-9)
    assert np.ptp(s[:150]) < 1e-12 and np.ptp(s[-150:]) < 1e-12 and abs(s[0] - s[-1]) == pytest.approx(1.0)
    assert np.abs(np.diff(s)).max() < 0.02


# ---------------------------------------------------------------------------- API

def test_unsupported_pair_raises_naming_both_kinds():
    with pytest.raises(ValueError, match=r"robot box against an object box.*sphere-plane.*box-plane"):
        cg.make_estimator(ROBOT["box"], OBJECT["box"])
    with pytest.raises(ValueError, match=r"robot plane against an object sphere"):
        cg.make_estimator(OBJECT["plane"], ROBOT["sphere"])
    with pytest.raises(ValueError, match=r"robot capsule against an object tuple"):
        cg.reference_contact(ROBOT["capsule"], (0, 0, 1), [0, 0, 0], np.eye(3))
    with pytest.raises(ValueError, match="tol"):
        cg.make_estimator(ROBOT["capsule"], OBJECT["plane"], tol=-1.0)


def test_shapes_are_immutable_and_validated():
    plane = cg.Plane([0, 0, 1], [0, 0, -2])
    assert plane.normal == (0.0, 0.0, -1.0) and plane.point == (0.0, 0.0, 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        plane.point = (0, 0, 0)
    box = cg.Box([0, 0, 0], np.eye(3).reshape(-1), [0.1, 0.2, 0.3])
    assert box.rotation == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert cg.Box([0, 0, 0], np.eye(3), [0.1, 0.2, 0.3]) == box and hash(box) == hash(cg.Box(*dataclasses.astuple(box)))
    for bad in (lambda: cg.Capsule([0, 0, 0], [0, 0, 0], 0.1), lambda: cg.Sphere([0, 0], 0.1),
                lambda: cg.Sphere([0, 0, 0], 0.0), lambda: cg.Box([0, 0, 0], 2 * np.eye(3), [1, 1, 1]),
                lambda: cg.Box([0, 0, 0], np.diag([1.0, 1.0, -1.0]), [1, 1, 1]),
                lambda: cg.Box([0, 0, 0], np.eye(3), [1, 0, 1]), lambda: cg.Plane([0, 0, 0], [0, 0, 0]),
                lambda: cg.Cylinder([0, 0, 0], [0, 0, 1], -1)):
        with pytest.raises(ValueError):
            bad()


def test_estimators_are_the_cpp_ones_and_agree_with_the_older_functions():
    """make_estimator gives the C++ estimator (the one the sensing uses) of the pair; sphere-plane
    and capsule-capsule / capsule-cylinder agree with the older sphere_tip_contact /
    capsule_edge_contact."""
    s, c = ROBOT["sphere"], ROBOT["capsule"]
    for pair in PAIRS:
        est = cg.make_estimator(*_shapes(pair))
        assert isinstance(est, _core.simulation.ContactEstimator)
        assert est.pair == pair.replace("cylinder", "capsule")
    rng = np.random.default_rng(2)
    R, p = _rand_rot(rng), rng.normal(0, 0.2, 3)
    old_pl, old_pw = cg.sphere_tip_contact(s.centre, s.radius, OBJECT["plane"].normal, (p, R))
    pl, n, pw = cg.make_estimator(s, OBJECT["plane"])(p.tolist(), R.reshape(-1).tolist())
    np.testing.assert_allclose(pl, old_pl, atol=1e-12)
    np.testing.assert_allclose(pw, old_pw, atol=1e-12)
    for obj in (OBJECT["capsule"], OBJECT["cylinder"]):
        old = cg.capsule_edge_contact((c.p0, c.p1), c.radius, (p, R), (obj.p0, obj.p1), obj.radius)
        pl, n, pw = cg.make_estimator(c, obj)(p.tolist(), R.reshape(-1).tolist())
        for a, b in ((pl, old["point_link"]), (n, old["normal"]), (pw, old["point_world"])):
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_a_centre_on_the_object_axis_gives_a_finite_unit_normal():
    """At a penetration as deep as the radii the closest-point direction vanishes (a sphere centre on the
    capsule's axis, two capsule axes that cross): the normal stays a finite unit vector across the axes
    (it divided by a zero length)."""
    s, cap = ROBOT["sphere"], OBJECT["capsule"]
    mid = 0.5 * (np.asarray(cap.p0) + np.asarray(cap.p1))
    axis = np.asarray(cap.p1) - np.asarray(cap.p0)
    pl, n, pw = cg.make_estimator(s, cap)((mid - np.asarray(s.centre)).tolist(), np.eye(3).reshape(-1).tolist())
    n = np.asarray(n)
    assert np.isfinite(n).all() and abs(np.linalg.norm(n) - 1.0) < 1e-12 and abs(n @ axis) < 1e-12
    assert np.isfinite(pl).all() and np.isfinite(pw).all()
    c = ROBOT["capsule"]  # its axis point a0 put on the object's axis, the axes crossing there
    a0 = np.asarray(c.p0)
    pl, n, pw = cg.make_estimator(c, cap)((mid - a0).tolist(), np.eye(3).reshape(-1).tolist())
    n = np.asarray(n)
    u = np.asarray(c.p1) - a0
    assert np.isfinite(n).all() and abs(np.linalg.norm(n) - 1.0) < 1e-12
    assert abs(n @ axis) < 1e-9 and abs(n @ u) < 1e-9

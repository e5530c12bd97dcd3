"""Contact point / normal re-estimation from geometry alone (never MuJoCo's contacts).

Poses are (p, R): position [m] and rotation matrix of a link frame in world, from
either MuJoCo (xpos/xmat) or Pinocchio (oMf).  Normals are unit vectors in world
pointing from the robot INTO the environment; contact points lie on the robot
geometry's surface (its point deepest towards / closest to the object).

* Primitives: robot side in the link frame (Sphere, Capsule, Box), object side in world
  at its nominal pose (Plane, Box, Capsule, Cylinder ~ capsule).
* ``make_estimator(robot_shape, object_shape)``: the servo-rate estimator, C++
  (cpp/simulation/contact_geometry.cpp, the one the sensing and the closed loop use), a callable
  ``est(p, R9) -> (point_link, normal, point_world)`` of float 3-tuples; SUPPORTED_PAIRS.
* ``ref_<robot>_<object>`` / ``reference_contact``: the numpy specification of each pair (the
  tests' independent reference for the C++ estimators).
* The older per-use numpy functions (sphere_tip_contact, capsule_edge_contact, ...) are kept.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from multicontact import _core


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def to_link(p_world, pose) -> np.ndarray:
    """World point -> link frame."""
    p, R = pose
    return np.asarray(R).T @ (np.asarray(p_world, float) - np.asarray(p))


def to_world(p_link, pose) -> np.ndarray:
    p, R = pose
    return np.asarray(p) + np.asarray(R) @ np.asarray(p_link, float)


def sphere_tip_contact(centre_link, radius, normal_world, pose):
    """Spherical tool tip against a plane of normal n (robot -> environment):
    contact point = centre + radius * n.  Returns (point_link, point_world)."""
    n = _unit(normal_world)
    c_w = to_world(centre_link, pose)
    p_w = c_w + radius * n
    return to_link(p_w, pose), p_w


def closest_points_segments(a0, a1, b0, b1):
    """Closest points between segments [a0, a1] and [b0, b1]: (pa, pb, s, t) with
    pa = a0 + s (a1 - a0), pb = b0 + t (b1 - b0), s, t in [0, 1]."""
    a0, a1, b0, b1 = (np.asarray(x, float) for x in (a0, a1, b0, b1))
    u, v, w0 = a1 - a0, b1 - b0, a0 - b0
    A, B, C, D, E = u @ u, u @ v, v @ v, u @ w0, v @ w0
    den = A * C - B * B
    s = np.clip((B * E - C * D) / den, 0.0, 1.0) if den > 1e-12 * A * C else 0.0
    t = (B * s + E) / C
    if t < 0.0 or t > 1.0:
        t = np.clip(t, 0.0, 1.0)
        s = np.clip((B * t - D) / A, 0.0, 1.0)
    return a0 + s * u, b0 + t * v, float(s), float(t)


def capsule_edge_contact(axis_link, radius, pose, edge_world, edge_radius=0.0):
    """Link capsule (axis end points ``axis_link`` in the link frame, ``radius``)
    touching an environment edge (a capsule/cylinder of axis ``edge_world`` end
    points in world, ``edge_radius``), e.g. the forearm object.

    Returns dict: point_link (contact point on the capsule surface, link frame),
    point_world, normal (world, from the link into the environment), gap (signed
    surface distance, < 0 = penetration), s (position along the link axis, 0..1)."""
    a0, a1 = (to_world(x, pose) for x in axis_link)
    pa, pb, s, _ = closest_points_segments(a0, a1, *edge_world)
    n = _unit(pb - pa)
    p_w = pa + radius * n
    gap = float(np.linalg.norm(pb - pa) - radius - edge_radius)
    return {"point_link": to_link(p_w, pose), "point_world": p_w, "normal": n, "gap": gap, "s": s}


def capsule_plane_contact(axis_link, radius, pose, plane_point, plane_normal, tol=1e-6):
    """Link capsule against a plane; ``plane_normal`` points from the robot into the
    environment (the robot is on the -n side).  The contact point is the capsule
    surface point deepest along n; if the axis is parallel to the plane (line
    contact) the foot of ``plane_point`` on the axis is used.  Returns the same dict
    as capsule_edge_contact."""
    n = _unit(plane_normal)
    a0, a1 = (to_world(x, pose) for x in axis_link)
    d0, d1 = n @ a0, n @ a1
    if abs(d1 - d0) < tol:
        u = a1 - a0
        s = float(np.clip((np.asarray(plane_point) - a0) @ u / (u @ u), 0.0, 1.0))
    else:
        s = 1.0 if d1 > d0 else 0.0
    pa = a0 + s * (a1 - a0)
    p_w = pa + radius * n
    gap = float(n @ (np.asarray(plane_point, float) - p_w))
    return {"point_link": to_link(p_w, pose), "point_world": p_w, "normal": n, "gap": gap, "s": s}


# ============================================================================ shapes
# Immutable primitive descriptions.  Robot-side shapes are given in the LINK frame, object-side
# shapes in WORLD at their nominal pose (the controller does not know a mount's deflection).

def _vec3(x, what):
    v = tuple(float(c) for c in x)
    if len(v) != 3 or not all(np.isfinite(v)):
        raise ValueError(f"{what} must be 3 finite numbers, got {x!r}")
    return v


def _positive(x, what):
    x = float(x)
    if not (np.isfinite(x) and x > 0.0):
        raise ValueError(f"{what} must be a finite number > 0, got {x!r}")
    return x


def _segment(p0, p1, what):
    a, b = _vec3(p0, f"{what}.p0"), _vec3(p1, f"{what}.p1")
    if a == b:
        raise ValueError(f"{what}: p0 and p1 coincide (use Sphere for a point-like primitive)")
    return a, b


@dataclass(frozen=True)
class Sphere:
    """Sphere of ``radius`` about ``centre``."""
    centre: tuple
    radius: float

    def __post_init__(self):
        object.__setattr__(self, "centre", _vec3(self.centre, "Sphere.centre"))
        object.__setattr__(self, "radius", _positive(self.radius, "Sphere.radius"))


@dataclass(frozen=True)
class Capsule:
    """Capsule: the points within ``radius`` of the segment [p0, p1]."""
    p0: tuple
    p1: tuple
    radius: float

    def __post_init__(self):
        a, b = _segment(self.p0, self.p1, "Capsule")
        object.__setattr__(self, "p0", a)
        object.__setattr__(self, "p1", b)
        object.__setattr__(self, "radius", _positive(self.radius, "Capsule.radius"))


@dataclass(frozen=True)
class Cylinder:
    """Object-side cylinder of axis [p0, p1] (flat ends) and ``radius``.

    Approximation: the estimators treat it as the Capsule of the same axis and radius, which is
    exact while the contact is on the round side with its foot on the axis strictly between p0
    and p1 (e.g. a link resting across a bar); near an end the flat disc and its rim are
    rounded off into a hemisphere."""
    p0: tuple
    p1: tuple
    radius: float

    def __post_init__(self):
        a, b = _segment(self.p0, self.p1, "Cylinder")
        object.__setattr__(self, "p0", a)
        object.__setattr__(self, "p1", b)
        object.__setattr__(self, "radius", _positive(self.radius, "Cylinder.radius"))

    def as_capsule(self) -> Capsule:
        return Capsule(self.p0, self.p1, self.radius)


@dataclass(frozen=True)
class Box:
    """Box of ``half_sizes`` along the columns of ``rotation`` (3x3, or 9 row-major entries:
    the box frame's axes in the parent frame), centred at ``centre``."""
    centre: tuple
    rotation: tuple
    half_sizes: tuple

    def __post_init__(self):
        object.__setattr__(self, "centre", _vec3(self.centre, "Box.centre"))
        Rm = np.asarray(self.rotation, float).reshape(-1)
        if Rm.size != 9 or not np.all(np.isfinite(Rm)):
            raise ValueError(f"Box.rotation must be a 3x3 matrix (or 9 row-major entries), got {self.rotation!r}")
        Rm = Rm.reshape(3, 3)
        if np.abs(Rm @ Rm.T - np.eye(3)).max() > 1e-6 or np.linalg.det(Rm) < 0.0:
            raise ValueError(f"Box.rotation must be a proper rotation matrix, got {Rm.tolist()}")
        object.__setattr__(self, "rotation", tuple(tuple(float(x) for x in row) for row in Rm))
        h = _vec3(self.half_sizes, "Box.half_sizes")
        for x in h:
            _positive(x, "Box.half_sizes")
        object.__setattr__(self, "half_sizes", h)


@dataclass(frozen=True)
class Plane:
    """Object-side plane through ``point``; ``normal`` points from the robot INTO the object
    (the robot is on the -normal side; the object's outward surface normal is -normal).
    The normal is normalised on construction."""
    point: tuple
    normal: tuple

    def __post_init__(self):
        object.__setattr__(self, "point", _vec3(self.point, "Plane.point"))
        n = _vec3(self.normal, "Plane.normal")
        ln = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) ** 0.5
        if ln < 1e-12:
            raise ValueError("Plane.normal must be non-zero")
        object.__setattr__(self, "normal", (n[0] / ln, n[1] / ln, n[2] / ln))


LINE_TOL = 1e-3
"""Default depth band [m] of the line / face contact blend (capsule-plane, capsule-box,
box-plane): support points (segment ends, box vertices) less than LINE_TOL shallower than the
deepest one share the contact point with a smooth weight.  About the expected penetration or
compliant deflection of the contact: that is the tilt range over which a real pressure centre
moves from the middle of a line / face contact to its deepest end."""

_TOUCH = 1e-12  # [m] a segment / centre closer than this to a box counts as inside it


def _weight(excess, tol):
    """Blend weight of a support point ``excess`` [m] shallower than the deepest one: 1 at the
    deepest, falling with a C1 smoothstep to 0 at ``tol``."""
    if excess <= 0.0:
        return 1.0
    if excess >= tol:
        return 0.0
    x = 1.0 - excess / tol
    return x * x * (3.0 - 2.0 * x)


class ContactEstimate(NamedTuple):
    """A numpy reference result: the first three fields are what the servo-rate estimators return;
    ``gap`` is the signed surface distance of the nominal shapes (< 0: penetration)."""
    point_link: np.ndarray
    normal: np.ndarray
    point_world: np.ndarray
    gap: float


# ============================================================================ numpy references
# One function per shape pair: clear, vectorised where that is simpler, and the specification of
# the C++ servo-rate estimators (make_estimator; tests check those against these to 1e-12).  Arguments:
# (robot_shape, object_shape, p, R[, tol]) with p the link origin in world and R the link
# rotation (3x3 or 9 row-major entries).

def _pose(p, R):
    return np.asarray(p, float).reshape(3), np.asarray(R, float).reshape(3, 3)


def _estimate(point_world, normal, p, R, gap):
    pw = np.asarray(point_world, float)
    return ContactEstimate(R.T @ (pw - p), np.asarray(normal, float), pw, float(gap))


def _box_frame(box):
    return np.asarray(box.centre), np.asarray(box.rotation), np.asarray(box.half_sizes)


def _least_translation_face(x0, x1, h):
    """(axis i, side sg, end k) of the box face whose plane the segment [x0, x1] (box frame,
    x1 = x0 for a point) must be pushed out through the least, the face normal sg e_i, and its
    end k deepest behind that face.  Ties: first in the order (x,+), (x,-), (y,+), ... / end 0."""
    faces = [(i, sg) for i in range(3) for sg in (1.0, -1.0)]
    need = [h[i] - min(sg * x0[i], sg * x1[i]) for i, sg in faces]
    i, sg = faces[int(np.argmin(need))]
    return i, sg, (0 if sg * x0[i] <= sg * x1[i] else 1), float(min(need))


def ref_sphere_plane(sphere, plane, p, R):
    """Sphere - plane: the sphere point deepest along the plane normal, centre + radius n;
    the normal is the plane's."""
    p, R = _pose(p, R)
    n = np.asarray(plane.normal)
    c = p + R @ np.asarray(sphere.centre)
    return _estimate(c + sphere.radius * n, n, p, R, n @ (np.asarray(plane.point) - c) - sphere.radius)


def ref_sphere_box(sphere, box, p, R):
    """Sphere - box: q = the box point closest to the sphere centre c; normal = (q - c)/|q - c|
    and point = c + radius normal.  With c inside the box, the face of least penetration:
    normal = the inward normal of the face nearest to c (continuous with the outside case
    across that face)."""
    p, R = _pose(p, R)
    b, Rb, h = _box_frame(box)
    c = p + R @ np.asarray(sphere.centre)
    x = Rb.T @ (c - b)
    q = np.clip(x, -h, h)
    d = np.linalg.norm(q - x)
    if d > _TOUCH:
        n = Rb @ (q - x) / d
        gap = d - sphere.radius
    else:
        i, sg, _, depth = _least_translation_face(x, x, h)
        n = -sg * Rb[:, i]
        gap = -depth - sphere.radius
    return _estimate(c + sphere.radius * n, n, p, R, gap)


def ref_sphere_capsule(sphere, capsule, p, R):
    """Sphere - capsule (or cylinder side): q = the point of the object's axis segment closest
    to the sphere centre c; normal = (q - c)/|q - c|, point = c + radius normal.  (Undefined if
    c lies on the object's axis.)"""
    p, R = _pose(p, R)
    c = p + R @ np.asarray(sphere.centre)
    b0, b1 = np.asarray(capsule.p0), np.asarray(capsule.p1)
    v = b1 - b0
    q = b0 + np.clip((c - b0) @ v / (v @ v), 0.0, 1.0) * v
    d = np.linalg.norm(q - c)
    n = (q - c) / d
    return _estimate(c + sphere.radius * n, n, p, R, d - sphere.radius - capsule.radius)


def ref_capsule_plane(capsule, plane, p, R, tol=LINE_TOL):
    """Capsule - plane: the capsule surface point deepest along the plane normal n: the axis
    point a(s) = a0 + s (a1 - a0) plus radius n; the normal is the plane's.

    Smooth line-contact choice (a controller needs a point that does not jump): s is the
    weighted mean of the two axis ends, s = w1 / (w0 + w1), weight 1 at the deeper end and a
    smoothstep from 1 to 0 as an end rises from 0 to ``tol`` above the deeper one.  So a tilted
    capsule (ends more than tol apart in depth) touches at its deeper end exactly, a parallel one
    at the middle of its axis, and the point slides continuously in between.  (The older
    :func:`capsule_plane_contact` jumps from an end to the foot of the plane point instead.)"""
    p, R = _pose(p, R)
    n = np.asarray(plane.normal)
    a = p + (R @ np.array([capsule.p0, capsule.p1]).T).T        # the two axis ends, world
    depth = a @ n
    w = [_weight(x, tol) for x in depth.max() - depth]
    s = w[1] / (w[0] + w[1])
    pw = a[0] + s * (a[1] - a[0]) + capsule.radius * n
    return _estimate(pw, n, p, R, n @ np.asarray(plane.point) - depth.max() - capsule.radius)


def _segment_box_closest(x0, x1, h):
    """Closest points of the segment [x0, x1] and the box |x_i| <= h_i (box frame):
    (s, distance), or (s, 0.0) with s unspecified if the segment meets the box.  By candidates:
    each end against the box, the segment against each of the 12 box edges (the closest box
    point lies on a face only for a segment end, or for a segment parallel to that face when an
    edge or end candidate is as close), plus a slab test for a segment crossing the box."""
    u = x1 - x0
    lo, hi = 0.0, 1.0
    for i in range(3):
        if u[i] == 0.0:
            if abs(x0[i]) > h[i]:
                lo, hi = 1.0, 0.0
        else:
            t1, t2 = sorted(((-h[i] - x0[i]) / u[i], (h[i] - x0[i]) / u[i]))
            lo, hi = max(lo, t1), min(hi, t2)
    if lo <= hi:
        return lo, 0.0
    cands = [(np.linalg.norm(np.clip(x, -h, h) - x), s) for s, x in ((0.0, x0), (1.0, x1))]
    for k in range(3):
        for sj in (-1.0, 1.0):
            for sl in (-1.0, 1.0):
                e0 = np.empty(3)
                j, l = (k + 1) % 3, (k + 2) % 3
                e0[j], e0[l] = sj * h[j], sl * h[l]
                e0[k] = -h[k]
                e1 = e0.copy()
                e1[k] = h[k]
                pa, pb, s, _ = closest_points_segments(x0, x1, e0, e1)
                cands.append((np.linalg.norm(pb - pa), s))
    d, s = min(cands)
    return s, d


def ref_capsule_box(capsule, box, p, R, tol=LINE_TOL):
    """Capsule - box: the closest points of the capsule axis segment and the box; normal from
    the segment point towards the box point, point = segment point + radius normal.

    Line contact: as in :func:`ref_capsule_plane`, the axis ends within ``tol`` of the minimal
    distance d_min share the contact: s = (w0*0 + w1*1 + (1 - max(w0, w1)) s*) /
    (w0 + w1 + 1 - max(w0, w1)), w_k = smoothstep weight of (distance of end k - d_min), s* the
    exact closest segment parameter, and the normal is the direction from a(s) to its closest box
    point.  A capsule lying flat on a face (the whole axis over it) thus touches at the middle of
    its axis, a tilted one at its closest point exactly.  Not smoothed: a flat capsule whose ends
    hang over opposite edges of a face (there the exact closest point is ill-defined and jumps).

    Deep penetration (the axis segment meets the box): the face through whose plane the segment
    must be pushed out the least; normal = that face's inward normal, point = the segment end
    deepest behind it + radius normal."""
    p, R = _pose(p, R)
    b, Rb, h = _box_frame(box)
    a0, a1 = p + R @ np.asarray(capsule.p0), p + R @ np.asarray(capsule.p1)
    x0, x1 = Rb.T @ (a0 - b), Rb.T @ (a1 - b)
    s_star, dmin = _segment_box_closest(x0, x1, h)
    if dmin > _TOUCH:
        phi = [np.linalg.norm(np.clip(x, -h, h) - x) for x in (x0, x1)]
        w0, w1 = (_weight(f - dmin, tol) for f in phi)
        ws = 1.0 - max(w0, w1)
        s = (w1 + ws * s_star) / (w0 + w1 + ws)
        x = x0 + s * (x1 - x0)
        q = np.clip(x, -h, h)
        n = Rb @ (q - x) / np.linalg.norm(q - x)
        pa, gap = a0 + s * (a1 - a0), dmin - capsule.radius
    else:
        i, sg, k, depth = _least_translation_face(x0, x1, h)
        n = -sg * Rb[:, i]
        pa, gap = (a0, a1)[k], -depth - capsule.radius
    return _estimate(pa + capsule.radius * n, n, p, R, gap)


def ref_capsule_capsule(capsule, other, p, R):
    """Capsule - capsule (or cylinder side): the closest points of the two axis segments
    (:func:`capsule_edge_contact`); normal from the link's axis point towards the object's,
    point = link axis point + radius normal.  Parallel axes: the existing
    :func:`closest_points_segments` choice (s = 0 end, clipped), not smoothed."""
    p, R = _pose(p, R)
    g = capsule_edge_contact((capsule.p0, capsule.p1), capsule.radius, (p, R), (other.p0, other.p1), other.radius)
    return _estimate(g["point_world"], g["normal"], p, R, g["gap"])


def _box_vertices(box):
    b, Rb, h = _box_frame(box)
    signs = np.array([(i, j, k) for i in (-1.0, 1.0) for j in (-1.0, 1.0) for k in (-1.0, 1.0)])
    return b + (signs * h) @ Rb.T


def ref_box_plane(box, plane, p, R, tol=LINE_TOL):
    """Box (robot) - plane: the weighted centroid of the 8 box vertices, weight 1 for the
    deepest along the plane normal, a smoothstep from 1 to 0 for vertices 0..``tol`` shallower,
    0 beyond; normal = the plane's.  A face lying flat gives its centre, an edge its middle, a
    tilted box its deepest vertex, and the point moves continuously in between."""
    p, R = _pose(p, R)
    n = np.asarray(plane.normal)
    v = p + _box_vertices(box) @ R.T
    depth = v @ n
    w = np.array([_weight(x, tol) for x in depth.max() - depth])
    pw = w @ v / w.sum()
    return _estimate(pw, n, p, R, n @ np.asarray(plane.point) - depth.max())



# ---------------------------------------------------------------------------- servo-rate estimators
# The servo-rate estimators are C++ (cpp/simulation/contact_geometry.cpp, the ones the closed
# loop and the sensing use): make_estimator builds one from the shapes.  A cylinder object is
# estimated as the capsule of its axis and radius.

_sim = _core.simulation


def _primitive(shape):
    """The C++ primitive of a shape (a Cylinder as the Capsule of the same axis and radius)."""
    P = _sim.Primitive
    if isinstance(shape, Sphere):
        return P.sphere(shape.centre, shape.radius)
    if isinstance(shape, (Capsule, Cylinder)):
        return P.capsule(shape.p0, shape.p1, shape.radius)
    if isinstance(shape, Box):
        return P.box(shape.centre, tuple(x for row in shape.rotation for x in row), shape.half_sizes)
    return P.plane(shape.point, shape.normal)


# (robot kind, object kind) -> numpy reference(robot, obj, p, R, tol)
_PAIRS = {
    (Sphere, Plane): lambda a, o, p, R, tol: ref_sphere_plane(a, o, p, R),
    (Sphere, Box): lambda a, o, p, R, tol: ref_sphere_box(a, o, p, R),
    (Sphere, Capsule): lambda a, o, p, R, tol: ref_sphere_capsule(a, o, p, R),
    (Sphere, Cylinder): lambda a, o, p, R, tol: ref_sphere_capsule(a, o.as_capsule(), p, R),
    (Capsule, Plane): ref_capsule_plane,
    (Capsule, Box): ref_capsule_box,
    (Capsule, Capsule): lambda a, o, p, R, tol: ref_capsule_capsule(a, o, p, R),
    (Capsule, Cylinder): lambda a, o, p, R, tol: ref_capsule_capsule(a, o.as_capsule(), p, R),
    (Box, Plane): ref_box_plane,
}

SUPPORTED_PAIRS = tuple(f"{a.__name__.lower()}-{o.__name__.lower()}" for a, o in _PAIRS)
"""The (robot shape)-(object shape) pairs that make_estimator / reference_contact accept."""


def _lookup(robot_shape, object_shape):
    try:
        return _PAIRS[(type(robot_shape), type(object_shape))]
    except KeyError:
        raise ValueError(f"no contact estimator for a robot {type(robot_shape).__name__.lower()} against an "
                         f"object {type(object_shape).__name__.lower()}; supported pairs (robot-object): "
                         f"{', '.join(SUPPORTED_PAIRS)}") from None


def check_pair(robot_shape, object_shape) -> None:
    """ValueError naming both kinds and the supported pairs if no estimator handles this pair."""
    _lookup(robot_shape, object_shape)


def _check_tol(tol):
    tol = float(tol)
    if not (np.isfinite(tol) and tol >= 0.0):
        raise ValueError(f"tol must be a finite number >= 0, got {tol!r}")
    return tol


def make_estimator(robot_shape, object_shape, *, tol=LINE_TOL):
    """The servo-rate contact estimator of a robot primitive (link frame: Sphere, Capsule, Box)
    against an object primitive (world, nominal pose: Plane, Box, Capsule, Cylinder): a callable
    ``est(p, R9) -> (point_link, normal, point_world)`` of float 3-tuples, with p the link origin
    in world and R9 the 9 row-major entries of the link rotation (MuJoCo's
    ``data.xpos[b].tolist(), data.xmat[b].tolist()``).  The normal is a world unit vector from
    the robot into the object; the point lies on the robot shape's surface.  ``tol`` [m] is the
    line / face contact blend band (capsule-plane, capsule-box, box-plane; see LINE_TOL).
    Raises ValueError for an unsupported pair (see SUPPORTED_PAIRS)."""
    _lookup(robot_shape, object_shape)
    return _sim.ContactEstimator(_primitive(robot_shape), _primitive(object_shape), _check_tol(tol))


def reference_contact(robot_shape, object_shape, p, R, *, tol=LINE_TOL) -> ContactEstimate:
    """The numpy reference (ref_* per pair) of ``make_estimator(robot_shape, object_shape)(p, R)``,
    plus the signed gap of the nominal shapes; R as 3x3 or 9 row-major entries."""
    ref = _lookup(robot_shape, object_shape)
    return ref(robot_shape, object_shape, p, R, _check_tol(tol))

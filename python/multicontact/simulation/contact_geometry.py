"""Contact point / normal re-estimation from geometry, pure numpy.

Poses are (p, R): position [m] and rotation matrix of a link frame in world, from
either MuJoCo (xpos/xmat) or Pinocchio (oMf).  Normals are unit vectors in world
pointing from the robot INTO the environment.
"""
from __future__ import annotations

import numpy as np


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


# ---------------------------------------------------------------------------- servo-rate versions
# The same formulas in plain Python floats for the 500 Hz loop (numpy calls on 3-vectors cost
# ~1 us each; these cost a few us per contact in all).  Poses as (p, R) with p a 3-sequence and
# R the 9 row-major entries of the rotation matrix (MuJoCo's xpos / xmat rows, ``.tolist()``).

def _mv(R, x):
    return (R[0] * x[0] + R[1] * x[1] + R[2] * x[2],
            R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
            R[6] * x[0] + R[7] * x[1] + R[8] * x[2])


def _mtv(R, x):
    return (R[0] * x[0] + R[3] * x[1] + R[6] * x[2],
            R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
            R[2] * x[0] + R[5] * x[1] + R[8] * x[2])


def _clip01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


class SphereTipFast:
    """:func:`sphere_tip_contact` for a fixed centre (link frame), radius and unit normal."""

    def __init__(self, centre_link, radius, normal_world):
        self.c = tuple(float(x) for x in centre_link)
        self.n = tuple(float(x) for x in _unit(normal_world))
        self.r = float(radius)

    def __call__(self, p, R):
        """(point_link, normal, point_world) as float tuples."""
        c, n, r = self.c, self.n, self.r
        cw = _mv(R, c)
        pw = (p[0] + cw[0] + r * n[0], p[1] + cw[1] + r * n[1], p[2] + cw[2] + r * n[2])
        return _mtv(R, (pw[0] - p[0], pw[1] - p[1], pw[2] - p[2])), n, pw


class CapsuleEdgeFast:
    """:func:`capsule_edge_contact` (point_link, normal, point_world) for a fixed link capsule
    axis and a fixed world edge (the controller's estimate: the edge at zero mount deflection)."""

    def __init__(self, axis_link, radius, edge_world):
        self.a0 = tuple(float(x) for x in axis_link[0])
        self.ul = tuple(float(y) - float(x) for x, y in zip(axis_link[0], axis_link[1]))
        self.b0 = tuple(float(x) for x in edge_world[0])
        self.v = tuple(float(y) - float(x) for x, y in zip(edge_world[0], edge_world[1]))
        self.C = sum(x * x for x in self.v)
        self.r = float(radius)

    def __call__(self, p, R):
        a0l, b0, v, C = self.a0, self.b0, self.v, self.C
        ra = _mv(R, a0l)
        a0 = (p[0] + ra[0], p[1] + ra[1], p[2] + ra[2])
        u = _mv(R, self.ul)
        w0 = (a0[0] - b0[0], a0[1] - b0[1], a0[2] - b0[2])
        A = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
        B = u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
        D = u[0] * w0[0] + u[1] * w0[1] + u[2] * w0[2]
        E = v[0] * w0[0] + v[1] * w0[1] + v[2] * w0[2]
        den = A * C - B * B
        s = _clip01((B * E - C * D) / den) if den > 1e-12 * A * C else 0.0
        t = (B * s + E) / C
        if t < 0.0 or t > 1.0:
            t = _clip01(t)
            s = _clip01((B * t - D) / A)
        pa = (a0[0] + s * u[0], a0[1] + s * u[1], a0[2] + s * u[2])
        d = (b0[0] + t * v[0] - pa[0], b0[1] + t * v[1] - pa[1], b0[2] + t * v[2] - pa[2])
        ln = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) ** 0.5
        n = (d[0] / ln, d[1] / ln, d[2] / ln)
        r = self.r
        pw = (pa[0] + r * n[0], pa[1] + r * n[1], pa[2] + r * n[2])
        return _mtv(R, (pw[0] - p[0], pw[1] - p[1], pw[2] - p[2])), n, pw

"""Shared set-ups for the core tests: random PUMA560 states and contact/task sets."""
import numpy as np

import multicontact as mc
from reference import RefContact, RefTask

PUMA_LINKS_WITH_POINTS = ["link2", "link3", "link4", "link5", "link6"]


def random_state(rng, robot):
    lo, hi = robot.lower_limits, robot.upper_limits
    q = lo + (hi - lo) * rng.uniform(0.15, 0.85, robot.nq)
    v = rng.normal(0, 1.0, robot.nv)
    return q, v


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def orthogonal_to(n, rng):
    a = np.cross(n, rng.normal(size=3))
    return unit(a)


def random_contacts(rng, rows, links=("link3", "link6", "link6", "link5", "link4", "link6")):
    """Contacts totalling `rows` rows spread over several links (point + line + plane)."""
    specs = []
    left, i = rows, 0
    while left > 0:
        link = links[i % len(links)]
        kind = "point"
        if left >= 3 and link == "link6" and rng.uniform() < 0.4:
            kind = "plane"
        elif left >= 2 and link in ("link6", "link5") and rng.uniform() < 0.4:
            kind = "line"
        n = unit(rng.normal(size=3))
        p = rng.uniform(-0.1, 0.1, 3)
        axes = []
        if kind in ("line", "plane"):
            a1 = orthogonal_to(n, rng)
            axes.append(a1)
            if kind == "plane":
                axes.append(np.cross(n, a1))
        specs.append((f"c{i}", kind, link, p, n, axes))
        left -= 1 + len(axes)
        i += 1
    return specs


def add_contacts(ctrl, specs):
    refs = []
    for name, kind, link, p, n, axes in specs:
        if kind == "point":
            ctrl.add_point_contact(name, link, p, n)
        elif kind == "line":
            ctrl.add_line_contact(name, link, p, n, axes[0])
        else:
            ctrl.add_plane_contact(name, link, p, n, axes[0], axes[1])
        refs.append(RefContact(link, p, n, list(axes)))
    return refs


def standard_tasks(ctrl, robot, k):
    """A motion-task stack of k rows (k in 0..4): joint4, wrist point along x, y, ..."""
    refs = []
    if k >= 1:
        ctrl.add_joint_task("j4", ["joint4"], 50.0, 10.0)
        ctrl.set_task_reference("j4", [0.3], [0.1], [0.2])
        refs.append(RefTask("joint", joints=[3]))
    if k >= 2:
        axes = np.eye(3)[: k - 1]
        ctrl.add_point_task("wrist", "link5", [0.01, 0.02, 0.0], axes, 80.0, 15.0)
        ctrl.set_task_reference("wrist", 0.3 * np.ones(k - 1), 0.05 * np.ones(k - 1), 0.1 * np.ones(k - 1))
        refs.append(RefTask("point", link="link5", point=np.array([0.01, 0.02, 0.0]), axes=axes))
    return refs


def make(rows, task_rows, rng, posture=(0.0, 0.0)):
    robot = mc.load_robot("puma560")
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), *posture)
    specs = random_contacts(rng, rows)
    crefs = add_contacts(ctrl, specs)
    trefs = standard_tasks(ctrl, robot, task_rows)
    return robot, ctrl, crefs, trefs

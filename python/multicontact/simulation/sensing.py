"""What the controller measures, every servo cycle, and the ground truth beside it: the one
sensing path of the simulation.

Sign convention (what the controller uses): a force is the one the ROBOT EXERTS ON THE
ENVIRONMENT, in world coordinates, and a contact's normal force is f = F . n with n pointing
from the robot into the object, so f > 0 when the robot pushes.

* **Force/torque sensor** at a robot site: MuJoCo's ``force`` sensor there reads the force the
  parent body exerts on the site's body and everything beyond it, in the site frame.  For that
  subtree (mass m) the force it exerts on the environment is F = R f + m g - m a; the reading
  is compensated for the static weight (F = R f + m g, as an F/T user calibrates a tool): exact
  for a massless tool (the PUMA's), the inertial part m a left in otherwise.  Every contact read
  by the sensor gets its projection on its own normal, so friction at one contact leaks into
  another's measurement through the components along the other normal (as in the paper);
  or, with ``contact_forces = "extraction"``, the wrench (MuJoCo's torque sensor at the site
  too, the weight's moment compensated at the subtree's COM, moment noise of its own) is split
  into the contacts' forces by their estimated points and normals, the least tangential split
  (friction_extraction.hpp): the normal readings and the tangential forces (``f_tangential``).
* **Load cell** under a spring-mounted object: the force the object's mount transmits to the
  ground, k x + c x' of each of its slide joints along the joint axis.  It differs from the
  contact force by the object's inertia m a (gravity is compensated in the scene).
* **Noise**: Gaussian, ``noise_variance`` on every force component of every sensor; plus the
  **surface-roughness model** (``sliding_variance``): a zero-mean force along a contact's
  normal added to its sensor's reading, variance sliding_variance * min(1, v_t /
  sliding_speed_ref), v_t the contact point's tangential slip speed relative to the object
  (optionally low-passed, ``sliding_speed_filter``).  The paper reports ~0.6 N^2 static and
  ~100 N^2 while the contacts slid (4.1), and attributes the rise to the measurement; the
  dependence on v_t is our model.  All noise is drawn up front from the scenario's seed.
* **Contact geometry**: each contact's point on the link and normal, re-estimated from the
  link's pose and the object's NOMINAL shape (contact_geometry.make_estimator); the controller
  never reads MuJoCo's contact points or forces.
* **Ground truth** (logged, never fed back): the contact force between the contact's robot geom
  and its object (MuJoCo's constraint forces) projected on the estimated normal, and the number
  of MuJoCo contacts between them.

The per-cycle work is C++ (cpp/simulation/sensing.cpp, the object the closed loop of
multicontact.experiment reads too); this class sets it up from the scene, draws the noise up front
and exposes its per-contact outputs as numpy arrays (views that every ``read`` updates in place).
"""
from __future__ import annotations

import mujoco
import numpy as np

from multicontact import _core

from . import contact_geometry as cg
from .scene import Scene

_sim = _core.simulation


#: default moment noise of a force/torque sensor that extracts: its force noise on this lever [m]
TORQUE_NOISE_LEVER = 0.1


def extraction_moment_noise(spec, seed: int, index: int, n_steps: int, noise: bool = True):
    """The moment noise of an extracting force/torque sensor, ``n_steps`` x 3 [N m], or None:
    Gaussian with the sensor's ``torque_noise_variance``, or its force noise on a
    :data:`TORQUE_NOISE_LEVER` lever (``noise_variance`` x 0.1^2) when that is not given. From a
    generator of its own, (seed, 7919, sensor index), so that the force noise and the roughness
    draws stay the numbers they always were."""
    var = spec.torque_noise_variance
    var = spec.noise_variance * TORQUE_NOISE_LEVER ** 2 if var is None else var
    if not (noise and var > 0):
        return None
    return np.random.default_rng([int(seed), 7919, int(index)]).normal(0.0, np.sqrt(var), size=(int(n_steps), 3))


class Sensing:
    """Sensors, contact geometry and ground truth of a scene for the scenario's contacts,
    for ``n_steps`` servo cycles of length ``h`` (noise drawn up front with ``rng``).

    ``read(k)`` fills the per-cycle arrays (attributes, one row per contact):
    ``f_measured``, ``f_true``, ``point_link``, ``normal``, ``point_world``, ``slip_speed``,
    ``sensing_variance``, ``ncontacts``, ``surface_pos``.  ``noise=False``: ideal sensors.
    ``faults``: the scenario's :class:`~multicontact.simulation.faults.FaultPlan` (reading faults,
    load cells under moving mounts), or None.
    ``cpp``: the C++ sensing behind it (what the closed loop uses)."""

    def __init__(self, scene: Scene, data: mujoco.MjData, n_steps: int, h: float,
                 rng: np.random.Generator | None = None, noise: bool = True, faults=None):
        self.scene, self.data, self.h = scene, data, float(h)
        m = scene.model
        sc = scene.sc
        self.names = [c.name for c in sc.contacts]
        nc = len(self.names)
        N = int(n_steps)
        spec = _sim.SensingSpec()
        spec.h, spec.n_steps = self.h, N
        # sensors: force_torque (site, sensordata address, weight) or load cell (mount joints);
        # the noise is drawn here, per sensor in order, then the roughness draws (the same
        # numbers from the same seed as ever)
        sensors = list(scene.sensors.values())
        sidx = {s.name: i for i, s in enumerate(sensors)}
        noise = noise and rng is not None
        g = m.opt.gravity
        extraction = []
        for s in sensors:
            nz = (rng.normal(0.0, np.sqrt(s.spec.noise_variance), size=(N, 3))
                  if noise and s.spec.noise_variance > 0 else None)
            if s.type == "force_torque":
                sid = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s.site))
                i = spec.add_force_torque(sid, s.force_adr, tuple(float(s.subtree_mass * x) for x in g), nz)
                if s.spec.contact_forces == "extraction":
                    extraction.append((i, s, sid))
            else:
                spec.add_load_cell(scene.objects[s.object].joints, nz)
        for i, s, sid in extraction:  # their moment noise
            tn = extraction_moment_noise(s.spec, sc.seed, i, N, noise)
            tadr = int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{s.name}__torque")])
            spec.set_extraction(i, tadr, int(m.site_bodyid[sid]), tn)
        gid = lambda n: int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n))
        rough = False
        for c in sc.contacts:
            rg, ob = scene.geometry[c.geometry], scene.objects[c.object]
            ss = sensors[sidx[c.sensor]].spec
            spec.add_contact(cg.make_estimator(rg.model_shape, ob.shape), scene.body_id(rg.link), scene.body_id(ob.body),
                             gid(rg.geom), gid(ob.geom), sidx[c.sensor],
                             float(ss.noise_variance) if noise else 0.0, float(ss.sliding_variance),
                             float(ss.sliding_speed_ref), float(ss.sliding_speed_filter))
            rough = rough or ss.sliding_variance > 0
        if noise and rough:
            spec.set_roughness(rng.normal(0.0, 1.0, size=(N, nc)))
        if faults is not None:  # a FaultPlan (faults.py): readings corrupted last, load cells on moved anchors
            for f in faults.reading:
                spec.add_reading_fault(*f)
            for sm in faults.surfaces:
                spec.add_surface_motion(sm)
        self.cpp = _sim.Sensing(m, data, spec)
        cpp = self.cpp
        self.f_measured, self.f_true = cpp.f_measured, cpp.f_true
        self.point_link, self.normal, self.point_world = cpp.point_link, cpp.normal, cpp.point_world
        self.surface_pos, self.slip_speed = cpp.surface_pos, cpp.slip_speed
        self.f_tangential, self.f_tangential_true = cpp.f_tangential, cpp.f_tangential_true
        self.sensing_variance, self.ncontacts = cpp.sensing_variance, cpp.ncontacts

    # ------------------------------------------------------------------ per cycle
    def read(self, k: int) -> None:
        """Sensors, geometry and ground truth at servo cycle k (the data must be forwarded)."""
        self.cpp.read(k)

    def geometry(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(point_link, normal, point_world) of contact i at the current state (numpy)."""
        pl, n, pw = self.cpp.geometry(i)
        return np.array(pl), np.array(n), np.array(pw)

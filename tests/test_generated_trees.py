"""Deep chains and wide trees (issue 13): the generated models of bench/models (6-96 DOF)
factored by the dense Cholesky (chains) or the run-vectorised tree factorisation (trees) give
the dense reference's quantities; a robot of more than 64 DOF works without passing sizes;
the per-cycle calls release the GIL."""
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import multicontact as mc
from core_cases import add_contacts
from reference import RefTask, Reference, rel_err

MODELS = Path(__file__).resolve().parents[1] / "bench" / "models"


def setup_for(kind, n):
    """As mcbench::generated in bench/setups.hpp."""
    limb, trunk = n // 4, n - 3 * (n // 4)
    links = ([f"l{n // 3 - 1}", f"l{2 * n // 3 - 1}", f"l{n - 1}"] if kind == "chain"
             else [f"a{limb - 1}", f"b{limb - 1}", f"c{limb - 1}"])
    robot = mc.load_robot(str(MODELS / f"{kind}{n}.xml"))
    ctrl = mc.Controller(robot)
    ctrl.set_posture(robot.neutral(), 0.0, 0.0)
    specs = [(f"c{i}", "point", links[i], [0, 0, 0.1], np.eye(3)[i], []) for i in range(3)]
    crefs = add_contacts(ctrl, specs)
    task_link = links[2] if kind == "chain" else f"t{trunk - 1}"
    axes = [[1.0, 0, 0], [0, 1.0, 0]]
    ctrl.add_point_task("task", task_link, [0.05, 0, 0.1], axes, 100.0, 20.0)
    ctrl.set_task_reference("task", [0.1, -0.1])
    trefs = [RefTask("point", link=task_link, point=np.array([0.05, 0, 0.1]), axes=np.array(axes))]
    return robot, ctrl, crefs, trefs, Reference(MODELS / f"{kind}{n}.xml")


@pytest.mark.parametrize("kind,n", [("chain", 6), ("chain", 24), ("chain", 96), ("tree", 12), ("tree", 48), ("tree", 96)])
def test_generated_model_matches_dense_reference(kind, n):
    robot, ctrl, crefs, trefs, ref = setup_for(kind, n)
    rng = np.random.default_rng(n)
    checked = 0
    for _ in range(6):
        q = rng.normal(0, 0.6, robot.nq)
        v = rng.normal(0, 0.5, robot.nv)
        f_star, f_hat = rng.normal(0, 1, 3), rng.normal(5, 1, 3)
        if ctrl.compute_torques(q, v, f_star, f_hat):
            continue  # a rare ill-conditioned draw
        out = ref.compute(q, v, crefs, trefs, f_star, f_hat, fm_star=ctrl.f_m_star)
        # A's condition number grows with the chain (about 1e7 at 96 DOF): the tolerance
        # covers the reference's own rounding through its explicit inverse of A
        tol = 1e-9 if n <= 48 else 1e-7
        for name in ["Lambda_c", "mu_c", "p_c", "F_c", "Lambda_mc", "mu_mc", "p_mc", "F_m", "Gamma"]:
            # floor 1 N: p_mc is ~1e-10 N where gravity hardly acts along the task axes
            err = rel_err(getattr(ctrl, name), out[name], floor=1.0)
            assert err < tol, f"{kind}{n} {name}: {err:.2e}"
        checked += 1
    assert checked >= 4


def test_more_than_64_dof_without_sizes():
    robot = mc.load_robot(str(MODELS / "chain96.xml"))
    ctrl = mc.Controller(robot)  # raised "max_contact_rows must be at most 64" before
    ctrl.add_point_contact("tip", "l95", [0, 0, 0.1], [0, 0, 1])
    status = ctrl.compute_torques(np.full(96, 0.1), np.zeros(96), np.array([1.0]), np.array([2.0]))
    assert status == 0 and np.isfinite(ctrl.tau).all()


def test_update_releases_the_gil():
    """While one thread is inside time_update (a C++ loop of cycles), another Python thread
    keeps running: with the GIL held it could not run in the middle third of the call."""
    robot, ctrl, _, _, _ = setup_for("tree", 48)
    q, v, f = np.full(robot.nq, 0.1), np.zeros(robot.nv), np.full(3, 5.0)
    span, stamps, done = [], [], threading.Event()

    def work():
        span.append(time.monotonic())
        ctrl.time_update(q, v, f, f, 5000)
        span.append(time.monotonic())
        done.set()

    def spin():
        while not done.is_set():
            stamps.append(time.monotonic())

    threads = [threading.Thread(target=spin), threading.Thread(target=work)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    t0, t1 = span
    middle = [t for t in stamps if t0 + (t1 - t0) / 3 < t < t1 - (t1 - t0) / 3]
    assert t1 - t0 > 0.02 and len(middle) > 100, (t1 - t0, len(middle))


def test_each_update_call_releases_the_gil():
    """The per-cycle call itself (not only time_update's C++ loop): with a switch interval too long for the
    interpreter to hand the GIL over on its own, a thread that yields at every step (sleep(0)) still runs
    between a Python loop's update calls only because each call releases the GIL."""
    import sys
    robot, ctrl, _, _, _ = setup_for("tree", 96)
    q, v, f = np.full(robot.nq, 0.1), np.zeros(robot.nv), np.full(3, 5.0)
    span, stamps, done = [], [], threading.Event()

    def work():
        try:
            span.append(time.monotonic())
            for _ in range(3000):
                ctrl.update(q, v, f, f)
            span.append(time.monotonic())
        finally:
            done.set()

    def spin():
        while not done.is_set():
            stamps.append(time.monotonic())
            time.sleep(0)

    old = sys.getswitchinterval()
    sys.setswitchinterval(2.0)  # ~10x the loop's 0.1-0.2 s: no forced hand-over inside it
    try:
        threads = [threading.Thread(target=spin), threading.Thread(target=work)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
    finally:
        sys.setswitchinterval(old)
        done.set()
    assert len(span) == 2, "the update loop did not finish"
    t0, t1 = span
    middle = [t for t in stamps if t0 + (t1 - t0) / 3 < t < t1 - (t1 - t0) / 3]
    assert len(middle) > 100, (t1 - t0, len(middle))


def test_default_row_capacities_are_min_nv_64():
    """Without sizes the workspaces hold min(nv, 64) contact rows: on a 96-DOF chain 64 rows are taken and
    the 65th is refused naming the capacity (below 64 DOF the robot's DOF bound the rows first)."""
    robot = mc.load_robot(str(MODELS / "chain96.xml"))
    ctrl = mc.Controller(robot)
    for i in range(64):
        ctrl.add_point_contact(f"c{i}", f"l{i + 32}", [0, 0, 0.1], [0, 0, 1])
    with pytest.raises(ValueError, match=r"max_contact_rows = 64"):
        ctrl.add_point_contact("c64", "l95", [0, 0, 0.1], [0, 0, 1])

"""Two controllers in two threads (issue 13): the per-cycle calls release the GIL, so two
servo loops driven from Python threads run side by side on two cores. Measures, in one
process, interleaved over rounds: the same work (2 x N cycles of update_into from a Python
loop, on two independent humanoid31 controllers with 12 contact rows) done by one thread
after the other, and by two threads at once; prints throughput(two threads) / throughput(one).
The same comparison, in the same rounds, for a job that is known to scale (SHA-256 over a 1 MiB
buffer: hashlib releases the GIL and the job touches no shared state) says what the machine itself
gives two threads; a VM whose two vCPUs share a physical core shows it there, not only here.
build/bench/bench_threads (bench_threads.cpp) runs the same cycles in two std::threads, so the
Python loop's own serial part (argument conversion under the GIL) shows as the difference.

    python bench/bench_threads.py [cycles]
"""
import hashlib
import sys
import threading
import time

import numpy as np

import multicontact as mc
from multicontact.force_control import design_aob, make_aob

X, Y, Z = np.eye(3)


def humanoid_controller():
    """The humanoid31 set-up of bench/setups.hpp (12 contact rows, 4-row task)."""
    robot = mc.load_robot("humanoid31")
    c = mc.Controller(robot)
    c.add_plane_contact("left_foot", "left_foot", [0.02, 0, -0.1], -Z, X, Y)
    c.add_plane_contact("right_foot", "right_foot", [0.02, 0, -0.1], -Z, X, Y)
    c.add_point_contact("left_hand", "left_hand", [0, 0, -0.06], X)
    c.add_line_contact("right_hand", "right_hand", [0, 0, -0.06], -Y, X)
    c.add_point_contact("left_forearm", "left_elbow_link", [0, 0, -0.03], Y)
    c.add_point_contact("head", "head", [0.05, 0, 0.05], X)
    c.add_point_contact("chest", "chest", [0.1, 0, 0.0], X)
    for name, row in c.contact_rows:
        c.set_force_controller(name, row, make_aob(design_aob(0.23, 6000.0 if row == 0 else 300.0, 0.002)))
    c.add_joint_task("joints", ["neck_yaw", "right_wrist_yaw"], 100.0, 20.0)
    c.add_point_task("left_hand_yz", "left_hand", [0, 0, -0.06], [[0, 1, 0], [0, 0, 1]], 100.0, 20.0)
    return robot, c


def loop(robot, c, states, n):
    out = np.zeros(robot.na)
    m = len(c.contact_rows)
    fm, fd = np.full(m, 5.0), np.full(m, 10.0)
    qd = np.zeros(robot.nv)
    update_into = c.update_into
    # readings with a small ripple: no force controller sees a bit-identical (stuck) reading
    fms = [fm + 1e-3 * ((np.arange(m) * 7 + i) % 13) for i in range(13)]
    for i in range(n):
        update_into(states[i % len(states)], qd, fms[i % 13], fd, out)
    assert not c.status & (mc.Status.SAFE_STOP | mc.Status.SENSOR_FAULT), mc.describe_status(c.status)


def machine_job(buf, n):
    """The machine's baseline: pure compute outside the GIL, nothing shared."""
    for _ in range(n):
        hashlib.sha256(buf).digest()


def one_vs_two(jobs):
    """Seconds for the jobs one after the other, and for the jobs in threads at once."""
    t0 = time.perf_counter()
    for f, args in jobs:
        f(*args)
    one = time.perf_counter() - t0
    threads = [threading.Thread(target=f, args=args) for f, args in jobs]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return one, time.perf_counter() - t0


def main(n=20000, rounds=5):
    pairs = [humanoid_controller() for _ in range(2)]
    rng = np.random.default_rng(2)
    states = [rng.normal(0, 0.3, pairs[0][0].nq) for _ in range(64)]
    buf = bytes(1 << 20)
    n_hash = max(1, n // 200)  # about as long as the controllers' loops
    one, two, m_one, m_two = [], [], [], []
    for _ in range(rounds):
        a, b = one_vs_two([(loop, (robot, c, states, n)) for robot, c in pairs])
        one.append(a)
        two.append(b)
        a, b = one_vs_two([(machine_job, (buf, n_hash))] * 2)
        m_one.append(a)
        m_two.append(b)
    t1, t2 = float(np.median(one)), float(np.median(two))
    print(f"humanoid31, 12 contact rows, update_into from Python; 2 x {n} cycles, median of {rounds} rounds")
    print(f"  one thread, the two loops in turn: {t1:7.3f} s  ({1e6 * t1 / (2 * n):6.2f} us per cycle)")
    print(f"  two threads at once:               {t2:7.3f} s  ({1e6 * t2 / (2 * n):6.2f} us per cycle)")
    print(f"  speed-up two threads / one: {t1 / t2:.2f}x")
    m = float(np.median(m_one)) / float(np.median(m_two))
    print(f"the machine's own two-thread speed-up (SHA-256 outside the GIL, same rounds): {m:.2f}x")
    print(f"  the controllers' speed-up relative to the machine's: {t1 / t2 / m:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20000)

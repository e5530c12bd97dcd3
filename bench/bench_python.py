"""Python call overhead of one servo cycle (issue 5): the same Controller.update on the
same state, called (a) in a loop inside C++ (Controller.time_update) and (b) from Python
with preallocated float64 arrays (update_into writes the torque into a preallocated
array), in one process, interleaved over several rounds.

    python bench/bench_python.py
"""
import time

import numpy as np

import multicontact as mc
from multicontact.force_control import design_aob, make_aob


def puma_controller():
    robot = mc.load_robot("puma560")
    c = mc.Controller(robot)
    c.add_point_contact("forearm", "link3", [0.06, 0.20, 0.15], np.array([-1.0, 0, -1.0]) / np.sqrt(2))
    c.add_point_contact("table", "link6", [0, 0, 0.165], [0, 0, -1])
    c.add_point_contact("board", "link6", [0, -0.135, 0.08], [0, -1, 0])
    for name, ks in (("forearm", 6000.0), ("table", 6000.0), ("board", 3000.0)):
        c.set_force_controller(name, 0, make_aob(design_aob(0.23, ks, 0.002)))
    c.add_point_task("forearm_z3", "link3", [0.06, 0.20, 0.15], [[0.7071, 0, -0.7071]], 400.0, 40.0)
    c.add_joint_task("joint4", ["joint4"], 400.0, 40.0)
    return c


def main(rounds=7, n=20000):
    c = puma_controller()
    q = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
    qd = np.zeros(6)
    fm = np.full(3, 5.0)
    fd = np.full(3, 10.0)
    out = np.zeros(6)
    cpp, py, py_plain = [], [], []
    update_into, update = c.update_into, c.update
    for _ in range(rounds):
        cpp.append(c.time_update(q, qd, fm, fd, n))
        t0 = time.perf_counter()
        for _ in range(n):
            update_into(q, qd, fm, fd, out)
        py.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        for _ in range(n):
            update(q, qd, fm, fd)
            c.tau
        py_plain.append((time.perf_counter() - t0) / n)
    cpp_us, py_us, plain_us = (1e6 * float(np.median(x)) for x in (cpp, py, py_plain))
    print("PUMA560, 3 contact rows with AOBs, 2-row motion task; median of", rounds, "rounds x", n, "calls")
    print(f"  C++ loop (Controller.time_update):                 {cpp_us:7.3f} us per update")
    print(f"  Python loop, update_into(..., out) (preallocated):  {py_us:7.3f} us per update")
    print(f"  Python loop, update() then .tau (fresh array):      {plain_us:7.3f} us per update")
    print(f"  Python overhead, preallocated:                      {py_us - cpp_us:7.3f} us per call")
    print(f"  Python overhead, update() + .tau:                   {plain_us - cpp_us:7.3f} us per call")


if __name__ == "__main__":
    main()

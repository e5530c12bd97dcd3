"""Closed-loop speed (MuJoCo step + controller) for the 4.2 static experiment:
prints sim/wall time and where the wall time goes.  PYTHONPATH=python python bench/bench_closed_loop.py"""
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from multicontact.experiment import Experiment  # noqa: E402
from multicontact.scenario import load_scenario  # noqa: E402

dur = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
ex = Experiment(load_scenario("paper_4_2_static"), duration=dur)
pr = cProfile.Profile()
t0 = time.perf_counter()
pr.enable()
res = ex.run()
pr.disable()
print(f"4.2 static: {res.sim_time:.2f} s simulated in {res.wall_time:.2f} s (profiled) = {res.speed:.1f}x real time")
pstats.Stats(pr).sort_stats("tottime").print_stats(12)

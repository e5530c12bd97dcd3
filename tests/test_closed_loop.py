"""The C++ closed loop (cpp/simulation/closed_loop.cpp, driven by Experiment.run) and the C++
sensing / plant behind simulation/sensing.py and plant.py.

* The sensing's attributes are numpy views that read() updates in place; the plant falls back
  to a full mj_step when the state was edited since its last forward.
* Running the loop in chunks changes nothing; divergence (a non-finite state, MuJoCo resetting its
  state) stops it at the cycle where it happens and Experiment.run raises SimulationDiverged
  with the log up to there; a MuJoCo error raises mujoco.FatalError.
* No heap allocation per cycle: every malloc of the process is counted (an LD_PRELOAD library
  built here) while the loop runs 1 and 400 cycles; the counts are equal (and 0), also with every
  kind of scenario fault active.
"""
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import multicontact
from multicontact.experiment import Experiment, SimulationDiverged
from multicontact.scenario import SCENARIO_DIR, load_scenario
from multicontact.simulation import Sensing

SCENARIOS = ("paper_4_1", "paper_4_2_static", "paper_4_2_moving")


def test_chunks_change_nothing():
    a = Experiment(load_scenario("paper_4_2_moving"), duration=0.2)
    loop, La = a.closed_loop()
    assert loop.run(0, a.n_steps) == (a.n_steps, 0)
    b = Experiment(load_scenario("paper_4_2_moving"), duration=0.2)
    loop, Lb = b.closed_loop()
    for k0 in range(0, b.n_steps, 7):
        k1 = min(b.n_steps, k0 + 7)
        assert loop.run(k0, k1) == (k1, 0)
    for key in La:
        np.testing.assert_array_equal(La[key], Lb[key], err_msg=key)


def test_sensing_attributes_are_views_updated_by_read():
    ex = Experiment(load_scenario("paper_4_2_static"), duration=0.1)
    s = ex.sensing
    assert isinstance(s, Sensing) and s.f_measured.shape == (3,) and s.point_link.shape == (3, 3)
    fm = s.f_measured
    s.read(0)
    a = fm.copy()
    s.read(1)  # the same state, other noise
    assert s.f_measured is fm and not np.array_equal(a, fm)
    np.testing.assert_array_equal(s.geometry(1)[0], s.point_link[1])
    with pytest.raises(IndexError):
        s.read(ex.n_steps)


def test_plant_steps_from_an_edited_state_with_a_full_mj_step():
    import mujoco
    ex = Experiment(load_scenario("paper_4_2_static"), duration=0.1)
    plant, ref = ex.plant, ex.plant.scene.model
    assert plant.cpp.forwarded
    plant.data.qpos[3] += 0.01                 # edited without mj_forward: not forwarded any more
    assert not plant.cpp.forwarded
    d = mujoco.MjData(ref)                     # what a full mj_step per substep gives
    d.qpos[:], d.qvel[:], d.time = plant.data.qpos, plant.data.qvel, plant.data.time
    d.qfrc_applied[:plant.nq] = plant.applied_tau
    for _ in range(plant.substeps):
        mujoco.mj_step(ref, d)
    plant.step(plant.applied_tau)
    assert plant.cpp.forwarded and plant.step_count == 1
    np.testing.assert_array_equal(plant.data.qpos, d.qpos)
    np.testing.assert_array_equal(plant.data.qvel, d.qvel)


def test_divergence_stops_the_loop_where_it_happens():
    ex = Experiment(load_scenario("paper_4_2_static"), duration=0.1)
    loop, L = ex.closed_loop()
    assert loop.run(0, 10) == (10, 0)
    ex.plant.data.qvel[2] = np.nan           # a non-finite state: cycle 10 stops before its step
    assert loop.run(10, 20) == (10, 1)
    ex = Experiment(load_scenario("paper_4_2_static"), duration=0.1)
    loop, L = ex.closed_loop()
    assert loop.run(0, 10) == (10, 0)
    ex.plant.data.qvel[2] = 1e12              # finite, but MuJoCo resets it in cycle 10's step
    assert loop.run(10, 20) == (10, 3)


@pytest.mark.parametrize("value, k, why", [(np.nan, 0, "non-finite"), (1e12, 1, "bad qvel")])
def test_run_raises_simulation_diverged_with_the_log(value, k, why):
    ex = Experiment(load_scenario("paper_4_2_static"), duration=0.1)
    ex.plant.data.qvel[2] = value
    with pytest.raises(SimulationDiverged, match=why) as e:
        ex.run()
    assert e.value.k == k and e.value.t == pytest.approx(k * ex.h)
    assert all(len(v) == 0 for v in e.value.log.values())


def test_mujoco_error_raises_fatal_error():
    """A MuJoCo error in a C++ call (here: its arena too small for the contacts) raises
    mujoco.FatalError, as from the mujoco module, instead of MuJoCo exiting the process."""
    import mujoco
    from multicontact import _core
    balls = "".join(f'<body pos="{0.01 * i} 0 0.05"><freejoint/><geom size="0.05"/></body>' for i in range(20))
    m = mujoco.MjModel.from_xml_string(f'<mujoco><size memory="40K"/><worldbody><geom type="plane" size="1 1 1"/>'
                                       f'{balls}</worldbody></mujoco>')
    d = mujoco.MjData(m)
    plant = _core.simulation.Plant(m, d, 0, 2, 0)
    with pytest.raises(mujoco.FatalError, match="mj_stackAlloc"):
        plant.step(np.zeros(0))
    with pytest.raises(mujoco.FatalError, match="mj_stackAlloc"):  # and again
        plant.forward()


def test_mujoco_errors_outside_the_cpp_calls_keep_mujocos_behaviour(tmp_path):
    """The hook throws only inside the C++ calls: MuJoCo called directly from native code (here
    through ctypes, after a C++ call installed the hook) still prints the error and exits."""
    code = textwrap.dedent("""
        import ctypes, os, mujoco, numpy as np
        from multicontact import _core
        balls = "".join(f'<body pos="{0.01 * i} 0 0.05"><freejoint/><geom size="0.05"/></body>' for i in range(20))
        m = mujoco.MjModel.from_xml_string(f'<mujoco><size memory="40K"/><worldbody><geom type="plane" '
                                           f'size="1 1 1"/>{balls}</worldbody></mujoco>')
        d = mujoco.MjData(m)
        try:
            _core.simulation.Plant(m, d, 0, 2, 0).step(np.zeros(0))
        except mujoco.FatalError:
            print("raised", flush=True)
        lib = ctypes.CDLL(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so.4.0.1"))
        lib.mj_step(ctypes.c_void_p(m._address), ctypes.c_void_p(d._address))
        print("not reached")
    """)
    pkg = str(Path(multicontact.__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([pkg, os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 1 and r.stdout.startswith("raised") and "ERROR: mj_stackAlloc" in r.stdout, (r.stdout, r.stderr)
    assert "not reached" not in r.stdout and "mj_stackAlloc" in (tmp_path / "MUJOCO_LOG.TXT").read_text()


# ---------------------------------------------------------------------------- heap allocations

_COUNTER_C = r"""
#include <stddef.h>
extern void* __libc_malloc(size_t);
extern void* __libc_calloc(size_t, size_t);
extern void* __libc_realloc(void*, size_t);
extern void* __libc_memalign(size_t, size_t);
extern void __libc_free(void*);
static volatile long count_ = 0;
static volatile int on_ = 0;
void mc_count_start(void) { count_ = 0; on_ = 1; }
long mc_count_stop(void) { on_ = 0; return count_; }
#define COUNT() do { if (on_) __atomic_add_fetch(&count_, 1, __ATOMIC_RELAXED); } while (0)
void* malloc(size_t n) { COUNT(); return __libc_malloc(n); }
void* calloc(size_t a, size_t b) { COUNT(); return __libc_calloc(a, b); }
void* realloc(void* p, size_t n) { COUNT(); return __libc_realloc(p, n); }
void free(void* p) { __libc_free(p); }
void* memalign(size_t a, size_t n) { COUNT(); return __libc_memalign(a, n); }
void* aligned_alloc(size_t a, size_t n) { COUNT(); return __libc_memalign(a, n); }
int posix_memalign(void** p, size_t a, size_t n) { COUNT(); *p = __libc_memalign(a, n); return *p ? 0 : 12; }
"""

_DRIVER = textwrap.dedent("""
    import ctypes, sys
    from multicontact.experiment import Experiment
    from multicontact.scenario import SCENARIO_DIR, load_scenario
    lib = ctypes.CDLL(sys.argv[1])
    lib.mc_count_stop.restype = ctypes.c_long
    for name in sys.argv[2:]:
        ex = Experiment(load_scenario(name), duration=1.0)
        loop, L = ex.closed_loop()
        assert loop.run(0, 50) == (50, 0)          # warm-up
        counts = []
        for k0, k1 in ((50, 51), (51, 451)):
            lib.mc_count_start()
            r = loop.run(k0, k1)
            counts.append(lib.mc_count_stop())
            assert r == (k1, 0), r
        print(name, *counts)
""")


#: every kind of fault active in the counted cycles (0.1-0.9 s), appended to 4.2 static
FAULTS_TOML = """
[[faults]]
kind = "noise_burst"
target = "wrist"
std = 1.0
[[faults]]
kind = "frozen"
target = "forearm_load_cell"
t_start = 0.2
duration = 0.05
[[faults]]
kind = "dropout"
target = "wrist"
t_start = 0.3
duration = 0.01
[[faults]]
kind = "zero"
t_start = 0.35
duration = 0.01
[[faults]]
kind = "bias"
value = 0.5
t_start = 0.4
[[faults]]
kind = "spike"
value = 20.0
t_start = 0.5
[[faults]]
kind = "surface_motion"
target = "forearm_object"
amplitude = 0.001
t_start = 0.1
duration = 0.8
[[faults]]
kind = "torque_limit"
limit = [200.0]
[[faults]]
kind = "encoder_noise"
std = 1e-5
velocity_std = 1e-3
[[faults]]
kind = "encoder_quantization"
bits = 20
t_start = 0.6
[[faults]]
kind = "jitter"
amplitude = 0.0005
t_start = 0.05
"""


def test_no_heap_allocation_per_cycle(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.fail("a C compiler is needed to build the allocation counter")
    lib = tmp_path / "libmccount.so"
    (tmp_path / "count.c").write_text(_COUNTER_C)
    subprocess.run([cc, "-O1", "-shared", "-fPIC", "-o", str(lib), str(tmp_path / "count.c")], check=True)
    pkg = str(Path(multicontact.__file__).resolve().parents[1])  # this multicontact, installed or not
    env = dict(os.environ, LD_PRELOAD=str(lib), PYTHONPATH=os.pathsep.join([pkg, os.environ.get("PYTHONPATH", "")]))
    faults = tmp_path / "faults.toml"
    faults.write_text((SCENARIO_DIR / "paper_4_2_static.toml").read_text() + FAULTS_TOML)
    # the issue-11 per-cycle paths: the wrist wrench split by the geometry, the joint friction compensation,
    # the tangential friction compensation fed every cycle (measured f_t; mu_hat f_n along the slip)
    text = (SCENARIO_DIR / "paper_4_2_static.toml").read_text()
    assert "[sensors.wrist]\n" in text
    extracted = text.replace("[sensors.wrist]\n", "[sensors.wrist]\ncontact_forces = \"extraction\"\n")
    fidelity, tangential = tmp_path / "fidelity.toml", tmp_path / "tangential.toml"
    # (and the command-aware joint friction compensation, the forearm's first edge moved into the counted cycles)
    assert extracted.count("start = 1.0, stop = 5.0") == 1
    fidelity.write_text(extracted.replace("start = 1.0, stop = 5.0", "start = 0.5, stop = 5.0") +
                        '\n[compensation]\njoint_friction = "identify"\ntangential_friction = "measured"\n'
                        'joint_friction_edge_fraction = 1.0\n')
    tangential.write_text(extracted + '\n[compensation]\ntangential_friction = "model"\n')
    names = (*SCENARIOS, str(faults), str(fidelity), str(tangential))
    r = subprocess.run([sys.executable, "-c", _DRIVER, str(lib), *names], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    lines = [l.split() for l in r.stdout.splitlines()]
    assert [l[0] for l in lines] == list(names), r.stdout
    for name, one, many in lines:
        # 1 cycle and 400 cycles: the same count, whatever the call itself costs (measured: 0 and 0)
        assert int(one) == int(many) == 0, (name, one, many)

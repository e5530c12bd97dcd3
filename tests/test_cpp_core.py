"""The C++ core on its own: build and install the library with CMake (no Python module),
build a C++ consumer through the installed CMake package, and run its zero-allocation
test (issue 5: no heap allocation per servo cycle, counted by interposing malloc/new)."""
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "cpp-tests"


def cmeel_prefixes():
    return [str(Path(p) / "cmeel.prefix") for p in sys.path if (Path(p) / "cmeel.prefix").is_dir()]


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))} failed:\n{r.stdout[-4000:]}\n{r.stderr[-4000:]}")
    return r.stdout


@pytest.fixture(scope="module")
def installed_prefix():
    if shutil.which("cmake") is None and not Path(sysconfig.get_path("scripts"), "cmake").exists():
        pytest.fail("cmake is needed for the C++ tests (pip install cmake)")
    prefixes = cmeel_prefixes()
    assert prefixes, "libpinocchio's cmeel.prefix not found on sys.path"
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    lib_build, prefix = BUILD / "lib", BUILD / "prefix"
    run(["cmake", "-S", str(ROOT), "-B", str(lib_build), *gen, "-DCMAKE_BUILD_TYPE=Release",
         "-DMULTICONTACT_PYTHON=OFF", f"-DPython_EXECUTABLE={sys.executable}",
         f"-DCMAKE_INSTALL_PREFIX={prefix}"])
    run(["cmake", "--build", str(lib_build), "-j", "2"])
    run(["cmake", "--install", str(lib_build)])
    return prefix, prefixes, gen


def test_zero_heap_allocations_per_cycle(installed_prefix):
    prefix, prefixes, gen = installed_prefix
    consumer = BUILD / "consumer"
    run(["cmake", "-S", str(ROOT / "tests" / "cpp"), "-B", str(consumer), *gen, "-DCMAKE_BUILD_TYPE=Release",
         f"-DCMAKE_PREFIX_PATH={';'.join([str(prefix)] + prefixes)}",
         f"-DMODELS_DIR={ROOT / 'python' / 'multicontact' / 'models'}"])
    run(["cmake", "--build", str(consumer), "-j", "2"])
    env = dict(os.environ, LD_LIBRARY_PATH=":".join(p + "/lib" for p in prefixes))
    out = run([str(consumer / "test_no_alloc")], env=env)
    print(out)
    assert "OK: zero heap allocations per cycle" in out
    lines = [l for l in out.splitlines() if "cycles" in l]
    assert len(lines) >= 15 and all(l.rstrip().endswith(" 0 heap allocations") for l in lines)
    # the set-ups the README names (Performance's heap-allocation row, Tests): each ran
    for name in ("sliding forearm contact, NaN y, off/on", "tangential friction compensation (measured f_t)",
                 "non-finite state", "wrong-size q", "parallel contacts (damped inverse path)",
                 "parallel contacts (drop-rows path)", "humanoid31_floating: 2 feet, hands", "minimum torque",
                 "commanded internal force", "humanoid31_floating: joint friction compensation",
                 "right foot lifted and put down", "two point feet", "life cycle, torque limits, safe stop, anti-windup",
                 "chain96 (96 DOF, default sizes)", "tree96 (96 DOF, default sizes)",
                 "humanoid31: half the 24 contact rows degenerate", "chain48: 40 degenerate contact rows",
                 "half the 6 contact rows nearly degenerate"):
        assert any(name in l for l in lines), name
    # the README's C++ example runs one cycle with full-rank contact and task spaces
    out = run([str(consumer / "cpp_quickstart"), str(ROOT / "python" / "multicontact" / "models")], env=env)
    assert out.startswith("status 0, contact rank 2/2") and "task rank 4/4" in out, out

"""The force controllers' per-cycle paths under every sensor fault allocate nothing and never
throw (issue 10): tests/cpp/force_control_no_alloc.cpp, compiled here against the sources of
cpp/src/force_control (Eigen only), counts every heap allocation of the process while an AOB
and a PI run 5000 cycles of dropouts, absurd readings, spikes, sustained jumps, frozen
readings, recoveries, velocity-bounded and externally limited commands, the first AOB with the
command-aware q_p (raised at the command's edges); a third controller, an
AOB with the on-line stiffness estimate, re-designs itself on the way and falls back to its nominal
model when the faulty readings stop fitting the spring (issue 11); a fourth, the velocity-aided AOB, takes its
velocity measurement's stiffness from that estimate (aob.md section 13)."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _eigen_include():
    for p in sys.path:
        inc = Path(p) / "cmeel.prefix" / "include" / "eigen3"
        if inc.is_dir():
            return inc
    pytest.fail("Eigen headers (cmeel-eigen's cmeel.prefix/include/eigen3) not found on sys.path")


def test_force_controllers_allocate_nothing_under_faults(tmp_path):
    cxx = shutil.which("c++") or shutil.which("g++") or shutil.which("clang++")
    assert cxx, "a C++17 compiler is needed for this test"
    exe = tmp_path / "force_control_no_alloc"
    src = [ROOT / "tests" / "cpp" / "force_control_no_alloc.cpp",
           *sorted((ROOT / "cpp" / "src" / "force_control").glob("*.cpp"))]
    r = subprocess.run([cxx, "-std=c++17", "-O1", "-DNDEBUG", f"-I{ROOT / 'cpp' / 'include'}",
                        f"-I{_eigen_include()}", *map(str, src), "-o", str(exe)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-4000:]
    out = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    print(out.stdout)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "OK: zero heap allocations per cycle" in out.stdout
    lines = [l for l in out.stdout.splitlines() if "cycles" in l]
    assert len(lines) == 4 and all(" 0 heap allocations" in l for l in lines)
